"""The SLURM profile: resources derived from the scene, and a real single-node SLURM run.

The cheap tests (resources, profile keys) always run. The ``slurm`` test needs a
running SLURM (``.ci/slurm-up.sh``, as root; ``.ci/slurm-down.sh`` stops it) and is
skipped, saying why, when ``sbatch``/``sinfo`` are missing or the cluster does not answer; with
$RINGSHEAR_REQUIRE_SLURM=1 (set by .ci/run once its SLURM is up) that skip is a failure (tests/conftest.py).
Its snakemake finds the SLURM executor plugins in $RINGSHEAR_CLUSTER_PLUGINS (./test.sh installs
requirements-cluster.txt there; they are kept out of .venv's site-packages, see
workflow/cluster/plugins.sh). It runs one smoke scene (prepare, shear, fields through sbatch; bands local), cancels
the shear job with ``scancel`` once it has written a checkpoint, and checks that the
resubmitted job resumed and gives the same snapshots as an uninterrupted local run, and that the
scheduler's own job-completion records (slurm.conf ``JobCompType=jobcomp/filetxt``, written by
.ci/slurm-up.sh) show every submitted job with its state, cpus and memory.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, copy_project, load_yaml

SMOKE = rw.validate_config(load_yaml(ROOT / "config" / "smoke.yaml"), SCHEMA)
PROFILE = load_yaml(ROOT / "profiles" / "slurm" / "profile.yaml")
#: where ./test.sh installs requirements-cluster.txt (workflow/cluster/plugins.sh: CLUSTER_PLUGINS_DIR)
CLUSTER_PLUGINS = Path(os.environ.get("RINGSHEAR_CLUSTER_PLUGINS", ROOT / ".venv" / "cluster-plugins"))


# ----------------------------------------------------------------------------- cheap


def test_profile_keys():
    assert PROFILE["executor"] == "slurm"
    assert PROFILE["slurm-status-command"] == "squeue"  # no slurmdbd: sacct hangs the run
    assert PROFILE["retries"] >= 2  # a job stopped at its time limit is resubmitted and resumes
    assert PROFILE["rerun-triggers"] == load_yaml(ROOT / "profiles" / "smoke" / "profile.yaml")["rerun-triggers"]
    assert "default-resources" not in PROFILE  # partition/account stay the user's (docs/cluster.md)
    local = (ROOT / "workflow" / "rules" / "local.smk").read_text()
    assert all(r in local for r in ("bands", "scaling", "figures", "report"))


def _wants_plugins(*args: str, cluster: str = "") -> bool:
    env = {**os.environ, "RINGSHEAR_CLUSTER": cluster}
    cmd = 'source workflow/cluster/plugins.sh; wants_cluster_plugins "$@"'
    return subprocess.run(["bash", "-c", cmd, "bash", *args], cwd=ROOT, env=env).returncode == 0


def test_executor_plugins_stay_out_of_local_runs():
    """The SLURM plugins (scontrol at import: 10 s per call with SLURM installed and down) are not in the
    default install; run.sh adds them for a cluster command line only."""
    default = (ROOT / "requirements.txt").read_text()
    cluster = (ROOT / "requirements-cluster.txt").read_text()
    assert "snakemake-executor-plugin" not in default
    assert "snakemake-executor-plugin-slurm==" in cluster and "snakemake-executor-plugin-slurm-jobstep==" in cluster
    assert _wants_plugins("--workflow-profile", "profiles/slurm")
    assert _wants_plugins("--executor", "slurm", "-n")
    assert _wants_plugins("-n", cluster="1")
    assert not _wants_plugins("-n")
    assert not _wants_plugins("--workflow-profile", "profiles/smoke", "--cores", "2")


def test_memory_model_covers_the_measurements():
    """The memory model against the peak RSS that workflow/cluster/measure_job_resources.py measured on the
    paper's geometry (benchmarks/README.md): above every measurement, by at most the safety factor, once the
    parts those runs did not have (snakemake processes, compilation) are taken off; and no longer the 14x
    over-request of the first model (525 MB measured at 43 449 particles, 7.3 GB asked)."""
    from ringshear_workflow import resources as res
    from simcore.scene import load_scene

    paper = load_yaml(ROOT / "config" / "paper.yaml")["scene_defaults"]
    dt = paper["numerics"]["dt"]
    # (fill height m, stage, shear steps, snapshots after the initial one, measured peak RSS of the process MB)
    measured = [(0.0035, "prepare", 300, 1, 232.4), (0.012, "prepare", 300, 1, 240.8),
                (0.025, "prepare", 300, 1, 255.1), (0.057, "prepare", 300, 1, 290.4),
                (0.0035, "shear", 300, 1, 236.5), (0.012, "shear", 300, 1, 248.9), (0.025, "shear", 300, 1, 268.0),
                (0.057, "shear", 300, 1, 313.3), (0.012, "shear", 600, 60, 254.0), (0.037, "shear", 500, 500, 312.1)]
    for h, stage, steps, snaps, rss in measured:
        scene = load_scene(rw.deep_merge(paper, {"filling": {"fill_height": h}, "shear": {
            "duration": steps * dt, "snapshot_interval": steps * dt / snaps}}))
        warm = res.stage_mem_mb(scene, stage) - res.RESOURCE_COMPILE_MB - 2 * res.RESOURCE_SNAKEMAKE_MB
        assert rss <= warm <= res.RESOURCE_MEM_SAFETY * rss, (h, stage, snaps, rss, warm)
    big = load_scene(rw.deep_merge(paper, {"filling": {"fill_height": 0.037}}))
    n = rw.estimated_particles(big)
    assert 43_000 < n < 44_000
    assert res.scene_mem_mb(big) < 2_000  # was 7 300 MB: (300 MB + 110 kB x N) x 1.5
    # a 60 s run's 601 snapshots: the writer keeps 2 snapshots of each variable in its cache (the two
    # contact counts: their 1 MiB floor), not netCDF4's 64 MiB a variable (was 384 MiB + 4 bytes x N x 601)
    assert res.snapshot_cache_bytes(big, "shear") == pytest.approx(2 * n * (3 * 24 + 2 * 48 + 72) + 2 * 2**20)
    assert res.snapshot_cache_bytes(big, "prepare") == pytest.approx(n * 244)


def test_resources_follow_the_scene(monkeypatch):
    monkeypatch.delenv(rw.MAX_RUNTIME_ENV, raising=False)
    small, big = "H0.005_mu0_s1", "H0.008_mu0_s1"
    s_small, s_big = rw._resource_scene(SMOKE, small), rw._resource_scene(SMOKE, big)
    from simcore.prepare import mobile_count

    assert rw.estimated_particles(s_small) > mobile_count(s_small) > 0  # glued walls counted
    assert rw.estimated_particles(s_big) > rw.estimated_particles(s_small)
    n = rw.estimated_particles(s_small)
    assert rw.particle_steps(s_small, "shear") == pytest.approx(n * 0.2 / 2e-5)
    mem = rw.job_mem_mb(SMOKE, small, "shear")
    assert mem % 100 == 0
    assert mem >= (rw.RESOURCE_BASE_MB + rw.RESOURCE_BYTES_PER_PARTICLE["shear"] * n / 2**20) * rw.RESOURCE_MEM_SAFETY
    assert rw.job_mem_mb(SMOKE, big, "shear") >= mem
    # each stage asks its own: a prepare job writes one record, not the shear run's snapshots
    assert rw.job_mem_mb(SMOKE, small, "prepare") == rw.scene_mem_mb(s_small, "prepare") <= mem
    # runtime: particle-steps / throughput x safety + start-up, shorter with more threads, capped
    minutes = rw.particle_steps(s_small, "shear") / rw.THROUGHPUT_PER_THREAD * rw.RUNTIME_SAFETY / 60
    assert rw.job_runtime_minutes(SMOKE, small, "shear", 1) == int(np.ceil(minutes)) + rw.RUNTIME_STARTUP_MINUTES
    paper = rw.validate_config(load_yaml(ROOT / "config" / "paper.yaml"), SCHEMA)
    name = rw.scene_names(paper)[-1]
    one, four = (rw.job_runtime_minutes(paper, name, "shear", t) for t in (16, 64))
    assert rw.MAX_RUNTIME_MINUTES > one > four > 60
    assert rw.job_runtime_minutes(paper, name, "shear", 16, cap=120) == 120
    monkeypatch.setenv(rw.MAX_RUNTIME_ENV, "90")
    assert rw.job_runtime_minutes(paper, name, "shear", 16) == 90
    assert rw.job_attempts(paper, name, "shear", 16) >= 2  # resumes over several submissions
    monkeypatch.setenv(rw.MAX_RUNTIME_ENV, "zero")
    with pytest.raises(rw.ConfigError, match=rw.MAX_RUNTIME_ENV):
        rw.max_runtime_minutes()


# ----------------------------------------------------------------------------- real SLURM


def _slurm_missing() -> str:
    for tool in ("sbatch", "squeue", "scancel", "sinfo"):
        if shutil.which(tool) is None:
            return f"{tool} not on PATH (start a cluster with .ci/slurm-up.sh)"
    if not list(CLUSTER_PLUGINS.glob("snakemake_executor_plugin_slurm*")):
        return f"no SLURM executor plugins in {CLUSTER_PLUGINS} (./test.sh installs requirements-cluster.txt there)"
    try:
        out = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, timeout=10)
    except subprocess.TimeoutExpired:
        return "sinfo does not answer (is slurmctld running? .ci/slurm-up.sh)"
    if out.returncode != 0 or not re.search(r"idle|mix|alloc", out.stdout):
        return f"no usable SLURM node (sinfo: {out.stdout.strip() or out.stderr.strip()})"
    return ""


def _jobcomp_file() -> Path:
    """The file of slurmctld's job-completion records, from the running controller's configuration."""
    out = subprocess.run(["scontrol", "show", "config"], capture_output=True, text=True, timeout=30)
    conf = dict(re.findall(r"^(\w+)\s*=\s*(.*?)\s*$", out.stdout, re.M))
    kind, where = conf.get("JobCompType"), conf.get("JobCompLoc")
    assert kind == "jobcomp/filetxt" and where, (
        f"slurm.conf: JobCompType = {kind!r}, JobCompLoc = {where!r}: allowed: JobCompType=jobcomp/filetxt with "
        "a JobCompLoc file (.ci/slurm-up.sh writes them), so that the scheduler records each finished job")
    return Path(where)


def _jobcomp_records(path: Path, ids: list[str], wait_s: float = 15.0) -> dict[str, dict[str, str]]:
    """{job id: {field: value}} of the last record of each of ``ids`` (slurmctld appends one line per
    finished job: JobId=.. JobState=.. ProcCnt=.. WorkDir=.. Tres=cpu=..,mem=..M ...), waiting up to
    ``wait_s`` for records not yet written."""
    deadline = time.monotonic() + wait_s
    while True:
        records = {}
        if path.exists():
            for line in path.read_text().splitlines():
                fields = dict(re.findall(r"(\w+)=(\S*)", line))
                if fields.get("JobId") in ids:
                    records[fields["JobId"]] = fields
        if set(ids) <= set(records) or time.monotonic() > deadline:
            return records
        time.sleep(0.5)


def _tres_mem_mb(tres: str) -> float:
    """The memory of a TRES string (cpu=1,mem=500M,node=1 or mem=2G) in MB (MiB, as SLURM counts)."""
    m = re.search(r"(?:^|,)mem=([\d.]+)([KMGT])", tres)
    assert m, f"no mem in the record's Tres={tres}"
    return float(m.group(1)) * {"K": 2**-10, "M": 1, "G": 2**10, "T": 2**20}[m.group(2)]


def _check_jobcomp_records(project: Path, cfg: dict, scene: str, ids: dict[str, str], cancelled: list[str]) -> None:
    """The scheduler's record of each submitted job: there, run in the project, on one node of the partition
    asked for, with the rule's cpus and memory, and in the state its rule must end in (the shear job that was
    cancelled CANCELLED, its resubmission and every other job COMPLETED with exit code 0)."""
    path = _jobcomp_file()
    records = _jobcomp_records(path, list(ids))
    missing = sorted(set(ids) - set(records), key=int)
    assert not missing, f"no job-completion record in {path} of the submitted jobs {missing} ({ids})"
    threads = {"prepare": cfg["threads"]["simulation"], "shear": cfg["threads"]["simulation"],
               "fields": cfg["threads"]["analysis"]}
    states: dict[str, list[str]] = {}
    for jid, rule in sorted(ids.items(), key=lambda kv: int(kv[0])):
        rec = records[jid]
        print("slurm job", jid, rule, {k: rec.get(k) for k in ("JobState", "ProcCnt", "Tres", "ExitCode")})
        assert Path(rec["WorkDir"]).resolve() == project.resolve(), (jid, rule, rec["WorkDir"])
        assert rec["Partition"] == "debug" and rec["NodeCnt"] == "1", (jid, rule, rec)
        assert rec["ProcCnt"] == str(threads[rule]), (jid, rule, rec["ProcCnt"], threads[rule])
        mem = _tres_mem_mb(rec["Tres"])
        if rule in ("prepare", "shear"):
            assert mem == rw.job_mem_mb(cfg, scene, rule), (jid, rule, rec["Tres"], rw.job_mem_mb(cfg, scene, rule))
        else:
            assert mem > 0, (jid, rule, rec["Tres"])
        if rec["JobState"] == "COMPLETED":
            assert rec["ExitCode"] == "0:0", (jid, rule, rec["ExitCode"])
        states.setdefault(rule, []).append(rec["JobState"])
    assert {r: sorted(s) for r, s in states.items()} == {
        "prepare": ["COMPLETED"], "shear": ["CANCELLED", "COMPLETED"], "fields": ["COMPLETED"]}, states
    assert [j for j in ids if records[j]["JobState"] == "CANCELLED"] == cancelled, (cancelled, records)


def _cluster_config(project: Path) -> Path:
    """One smoke scene, sheared long enough (1 s, checkpoints every snapshot) to be cancelled mid-run."""
    cfg = load_yaml(project / "config" / "smoke.yaml")
    cfg["grid"] = {"fill_height": [0.005], "mu": [0.0]}
    cfg["scene_defaults"]["shear"].update(duration=1.0, checkpoint_interval=0.02)
    cfg["run_until"] = "bands"
    path = project / "config" / "cluster-test.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def _prepare_copy(dest: Path) -> Path:
    project = copy_project(dest)
    snakefile = project / "Snakefile"
    text = snakefile.read_text()
    if "local.smk" not in text:  # until the Snakefile includes it
        local = 'include: "workflow/rules/local.smk"\n'
        snakefile.write_text(text.replace('include: "workflow/rules/simulate.smk"',
                                          local + 'include: "workflow/rules/simulate.smk"'))
    _cluster_config(project)
    return project


def _snakemake_cmd(project: Path, *args: str) -> list[str]:
    return ["timeout", "-k", "10", "420", sys.executable, "-m", "snakemake", "--directory", str(project),
            "--snakefile", str(project / "Snakefile"), "--configfile", "config/cluster-test.yaml",
            "--replace-workflow-config", *args]


def _env() -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["NUMBA_CACHE_DIR"] = os.environ.get("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = str(CLUSTER_PLUGINS)  # the executor plugins; the jobs inherit it (sbatch --export=ALL)
    return env


def _cancel_shear_once(project: Path, scene: str, done: threading.Event, record: dict) -> None:
    """scancel the running shear job as soon as it has written a checkpoint (once)."""
    ckpt_root = project / "results" / "checkpoints" / scene
    part = project / "results" / scene / "shear.nc.part"
    while not done.is_set():
        if part.exists() and list(ckpt_root.glob("*/checkpoint.npz")):
            out = subprocess.run(["squeue", "-h", "-t", "R", "-o", "%i %k"], capture_output=True, text=True)
            ids = [line.split()[0] for line in out.stdout.splitlines() if f"rule_shear_wildcards_{scene}" in line]
            if ids:
                subprocess.run(["scancel", *ids], check=True)
                record["cancelled"] = ids
                return
        time.sleep(0.3)


@pytest.mark.slurm
@pytest.mark.workflow
def test_smoke_scene_through_slurm_resumes_after_scancel(tmp_path):
    missing = _slurm_missing()
    if missing:  # a failure instead where $RINGSHEAR_REQUIRE_SLURM=1 (tests/conftest.py)
        pytest.skip(missing)
    scene = "H0.005_mu0_s1"
    project = _prepare_copy(tmp_path / "slurm")
    done, record = threading.Event(), {}
    killer = threading.Thread(target=_cancel_shear_once, args=(project, scene, done, record), daemon=True)
    killer.start()
    t0 = time.perf_counter()
    proc = subprocess.run(
        _snakemake_cmd(project, "--workflow-profile", "profiles/slurm", "--jobs", "2",
                       "--default-resources", "slurm_partition=debug",
                       "--slurm-init-seconds-before-status-checks", "2", "--seconds-between-status-checks", "2",
                       "--latency-wait", "5"),
        cwd=project, capture_output=True, text=True, env=_env())
    wall = time.perf_counter() - t0
    done.set()
    text = proc.stdout + proc.stderr
    print(f"slurm run: {wall:.0f} s, cancelled {record.get('cancelled')}\n{text[-4000:]}")
    assert proc.returncode == 0, text[-6000:]
    assert record.get("cancelled"), "the shear job was never seen running with a checkpoint"

    # every non-local job went through sbatch; bands ran on the submitting node
    submitted = re.findall(r"submitted with SLURM jobid (\d+) \(log: (\S+)\)", text)
    rules = [re.search(r"rule_(\w+?)/", log).group(1) for _, log in submitted]
    assert sorted(rules) == ["fields", "prepare", "shear", "shear"], submitted
    assert "bands" not in rules
    # the scheduler's own record of each job: state, cpus and memory as the rule asked for
    cfg = rw.validate_config(load_yaml(project / "config" / "cluster-test.yaml"), SCHEMA)
    ids = {jid: rule for (jid, _), rule in zip(submitted, rules, strict=True)}
    assert len(ids) == len(submitted), f"a job id submitted twice: {submitted}"
    _check_jobcomp_records(project, cfg, scene, ids, record["cancelled"])

    # the resubmitted job resumed from the checkpoint; nothing left behind
    assert "resuming" in (project / "logs" / "shear" / f"{scene}.log").read_text()
    assert not list((project / "results").rglob("*.part"))
    assert not list((project / "results" / "checkpoints").rglob("checkpoint.npz"))

    # same snapshots as an uninterrupted local run (same seed), complete and in order
    local = _prepare_copy(tmp_path / "local")
    ref = subprocess.run(_snakemake_cmd(local, "--cores", "1", f"results/{scene}/shear.nc"), cwd=local,
                         capture_output=True, text=True, env=_env())
    assert ref.returncode == 0, ref.stdout[-3000:] + ref.stderr[-3000:]
    import xarray as xr

    with xr.open_dataset(project / "results" / scene / "shear.nc") as a, \
            xr.open_dataset(local / "results" / scene / "shear.nc") as b:
        t = a["time"].values
        assert t.size == 51 and np.all(np.diff(t) > 0), t  # 1 s / 0.02 s + the initial snapshot
        assert set(a.data_vars) == set(b.data_vars)
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
