"""Make the report fixture (tests/data/report_fixture/) from a real tiny run of the pipeline.

Usage (from the repository root, a few minutes on one core):

    NUMBA_CACHE_DIR=.numba_cache .venv/bin/python tests/data/make_fixtures.py

Runs, with the code of one commit (``--commit``, default HEAD, exported with ``git archive``, so that
uncommitted edits of the working tree stay out), every stage of the workflow for each scene of
``tests/data/fixture_config.yaml`` through the same library calls as the rules' scripts
(``workflow/scripts/*.py``): ``simcore.prepare.prepare_packing`` → ``simcore.shear.run_shear`` →
``analysis.fields.compute_fields`` → ``analysis.bands.compute_bands`` → ``analysis.ensemble.compute_ensemble``
→ ``analysis.scaling.compute_scaling``
(per mu), then ``analysis.figures.make_figures``, with the scenes,
settings and config hashes of ``workflow/lib/ringshear_workflow/``. Each stage is timed with
Snakemake's own benchmark recorder (``snakemake.benchmark.benchmarked``) and written in the format of a
rule's ``benchmark:`` file, at the workflow's path relative to ``results/benchmarks/`` (CPU time: the
stage's own share of this one process; Snakemake gives each job a process of its own).

Kept in the fixture (what the figures and the report read, small):
  <scene>/bands.nc of every scene and scaling/<group>.nc of every mu;
  <scene>/fields.nc of the reference scene of each mu (``analysis.paper_measures.reference_scenes``: the only
  fields that Figs. 2-6 and the report's tables read), every variable;
  <scene>/shear.nc of the same scenes (the one Fig. 1 draws), reduced to the static variables, time and
  position of the last ``--keep-seconds`` of snapshots, every ``--every``-th one;
  the NetCDF files re-encoded without compression and contiguous (HDF5 chunks of ~120 tiny variables
  cost more than the data), values unchanged; the attribute ``fixture_reduction`` of each says what was done;
  benchmarks/<stage>/<name>.tsv; MANIFEST.json (command, commit, config hash, files with sha256).
The packings and full snapshot files stay in the work folder (deleted unless ``--work`` is given).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import netCDF4
import numpy as np
import yaml

#: the repository this script belongs to (git, default paths); the code that runs is SOURCE (see main)
ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
DEFAULT_CONFIG = HERE / "fixture_config.yaml"
DEFAULT_OUT = HERE / "report_fixture"
#: what Fig. 1 reads of a snapshot file (analysis.figures.tangential_displacement_rate, fig1)
SHEAR_KEEP_STATIC = ("id", "radius", "mass", "glued")
SHEAR_KEEP_TIME = ("time", "position")


def _git(*args: str, binary: bool = False):
    out = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=not binary)
    if out.returncode != 0:
        raise RuntimeError(f"git {' '.join(args)} failed: {out.stderr}")
    return out.stdout if binary else out.stdout.strip()


def export_commit(commit: str, dest: Path) -> str:
    """The files of ``commit`` (``git archive``) in ``dest``: the code the fixture is made with, whatever
    uncommitted edits the working tree holds. Returns the full commit hash."""
    sha = _git("rev-parse", "--verify", f"{commit}^{{commit}}")
    dest.mkdir(parents=True, exist_ok=True)
    subprocess.run(["tar", "-x", "-C", str(dest)], input=_git("archive", sha, binary=True), check=True)
    return sha


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


class Stages:
    """Runs one stage at a time, timed with Snakemake's benchmark recorder, and writes its .tsv."""

    def __init__(self, bench_dir: Path, log):
        self.bench_dir, self.log = bench_dir, log

    def run(self, stage: str, name: str, fn, *args, **kwargs):
        from snakemake.benchmark import benchmarked, write_benchmark_records

        import psutil

        me = psutil.Process()
        t0, cpu0 = time.perf_counter(), sum(me.cpu_times()[:2])
        with benchmarked() as record:
            out = fn(*args, **kwargs)
        # Snakemake runs each job in its own process and records that process's CPU time; all stages run in
        # this one process here, so the CPU time (and the mean load made from it) is this stage's share only
        if record.data_collected:
            cpu = sum(me.cpu_times()[:2]) - cpu0
            record.cpu_time, record.cpu_usage = cpu, 100.0 * cpu
        path = self.bench_dir / stage / f"{name}.tsv"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_benchmark_records([record], str(path), False)
        self.log(f"{stage} {name}: {time.perf_counter() - t0:.1f} s")
        return out


def reduce_snapshots(src: Path, dst: Path, keep_seconds: float, every: int) -> dict:
    """Copy of a ``ringshear.shear`` file with only what Fig. 1 reads: static variables, and time and position
    of the snapshots in the last ``keep_seconds`` (every ``every``-th, the last one always kept)."""
    with netCDF4.Dataset(src) as s:
        times = s["time"][:].astype(float)
        keep = np.flatnonzero(times >= times[-1] - keep_seconds - 1e-9)
        keep = keep[::-1][::every][::-1]
        dst.parent.mkdir(parents=True, exist_ok=True)
        with netCDF4.Dataset(dst, "w", format="NETCDF4") as d:
            d.setncatts({k: s.getncattr(k) for k in s.ncattrs()})
            note = (f"report fixture: static variables and time, position of {keep.size} of {times.size} "
                    f"snapshots (t = {times[keep[0]]:.4g}..{times[keep[-1]]:.4g} s, every {every}-th); "
                    "the other variables are left out (tests/data/make_fixtures.py)")
            d.setncattr("fixture_reduction", note)
            d.createDimension("particle", s.dimensions["particle"].size)
            d.createDimension("time", None)
            d.createDimension("vec3", 3)
            for name in SHEAR_KEEP_STATIC + SHEAR_KEEP_TIME:
                v = s[name]
                out = d.createVariable(name, v.dtype, v.dimensions, zlib=True, complevel=9)
                out.setncatts({k: v.getncattr(k) for k in v.ncattrs()})
                out[:] = v[keep] if "time" in v.dimensions else v[:]
    return {"snapshots_kept": int(keep.size), "snapshots_in_run": int(times.size)}


def copy_contiguous(src: Path, dst: Path) -> None:
    """Copy of a ringshear output with the same variables, values and attributes, stored contiguous and
    uncompressed (a few kB per file instead of HDF5's chunk overhead per variable)."""
    import xarray as xr

    with xr.open_dataset(src, engine="netcdf4") as ds:
        ds = ds.load()
    enc = {v: {"zlib": False, "contiguous": True} for v in ds.data_vars if ds[v].dtype.kind not in "OUS"}
    ds.attrs["fixture_reduction"] = ("report fixture: every variable of the pipeline's file, re-encoded contiguous "
                                     "without compression (tests/data/make_fixtures.py)")
    dst.parent.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(dst, engine="netcdf4", encoding=enc)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--commit", default="HEAD",
                    help="run the code of this commit (git archive into the work folder; default HEAD), so that "
                         "uncommitted edits of the working tree do not leak into the fixture; 'worktree' runs the "
                         "working tree as it is")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG)
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--work", type=Path, default=None, help="keep the full run here (default: a temporary folder)")
    ap.add_argument("--keep-seconds", type=float, default=0.08, help="snapshots of Fig. 1 kept, s before the end")
    ap.add_argument("--every", type=int, default=2, help="keep every n-th of those snapshots")
    args = ap.parse_args(argv)

    log = lambda msg: print(msg, flush=True)  # noqa: E731
    work = args.work or Path(tempfile.mkdtemp(prefix="ringshear_fixture_"))
    if args.commit == "worktree":
        source, commit = ROOT, _git("rev-parse", "HEAD")
        dirty = bool(_git("status", "--porcelain", "--", "simcore", "analysis", "workflow"))
    else:
        source = work / "source"
        commit, dirty = export_commit(args.commit, source), False
    log(f"code of {'the working tree at ' if args.commit == 'worktree' else 'commit '}{commit} ({source})")
    sys.path[:0] = [str(source), str(source / "workflow" / "lib")]
    import ringshear_workflow as rw
    from analysis.bands import compute_bands
    from analysis.ensemble import compute_ensemble
    from analysis.fields import FieldSettings, compute_fields
    from analysis.figures import make_figures
    from analysis.paper_measures import reference_scenes
    from analysis.scaling import compute_scaling
    from simcore.ncio import open_checked
    from simcore.prepare import prepare_packing
    from simcore.shear import run_shear

    cfg = rw.validate_config(yaml.safe_load(args.config.read_text()),
                             source / "workflow" / "schemas" / "config.schema.yaml")
    res = work / "results"
    stages = Stages(res / "benchmarks", log)
    threads = rw.set_numba_threads(cfg["threads"]["simulation"])
    code = {rule: rw.rule_code_hash(source, module, f"{rule}.py") for rule, module in
            (("prepare", "simcore.prepare"), ("shear", "simcore.shear"), ("fields", "analysis.fields"),
             ("bands", "analysis.bands"), ("ensemble", "analysis.ensemble"), ("scaling", "analysis.scaling"),
             ("figures", "analysis.figures"))}
    field_json = rw.canonical_json(rw.field_settings(cfg))
    band_json = rw.canonical_json(rw.band_settings(cfg))
    scaling_json = rw.canonical_json(rw.scaling_settings(cfg))
    names = rw.scene_names(cfg)
    for name in names:
        d = res / name
        d.mkdir(parents=True, exist_ok=True)
        prep = rw.job_scene(rw.scene_json(cfg, name, "prepare"), threads)
        stages.run("prepare", name, prepare_packing, prep, d / "packing.nc", log=lambda m: None)
        shear_json = rw.scene_json(cfg, name, "shear")
        scene = rw.job_scene(shear_json, threads)
        stages.run("shear", name, run_shear, scene, d / "packing.nc", d / "shear.nc", work / "checkpoints" / name,
                   log=lambda m: None, config_hash=rw.digest(shear_json, code["shear"]))
        stages.run("fields", name, compute_fields, d / "shear.nc", d / "fields.nc",
                   FieldSettings(**json.loads(field_json)), config_hash=rw.digest(field_json, code["fields"]))
        stages.run("bands", name, compute_bands, d / "fields.nc", d / "bands.nc", **json.loads(band_json),
                   config_hash=rw.digest(band_json, code["bands"]))
    ensembles = rw.ensembles(cfg)
    (res / "ensemble").mkdir(exist_ok=True)
    for ens, members in ensembles.items():
        stages.run("ensemble", ens, compute_ensemble, [res / m / "bands.nc" for m in members],
                   [res / m / "fields.nc" for m in members], res / "ensemble" / f"{ens}.nc",
                   config_hash=rw.digest(code["ensemble"]))
    groups = rw.groups(cfg)
    for group, members in groups.items():
        (res / "scaling").mkdir(exist_ok=True)
        stages.run("scaling", group, compute_scaling, [res / "ensemble" / f"{e}.nc" for e in members],
                   res / "scaling" / f"{group}.nc", **json.loads(scaling_json),
                   config_hash=rw.digest(scaling_json, code["scaling"]))
    stages.run("figures", "figures", make_figures, {e: res / "ensemble" / f"{e}.nc" for e in ensembles},
               {g: res / "scaling" / f"{g}.nc" for g in groups},
               {e: res / rw.first_scene(cfg, e) / "shear.nc" for e in ensembles}, work / "figures")

    # ------------------------------------------------------------------ the fixture
    out = args.out
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    refs = reference_scenes({n: open_checked(res / n / "fields.nc", "fields") for n in names}, {})
    reductions = {}
    for name in names:
        copy_contiguous(res / name / "bands.nc", out / name / "bands.nc")
        if name in refs.values():
            copy_contiguous(res / name / "fields.nc", out / name / "fields.nc")
            reductions[name] = reduce_snapshots(res / name / "shear.nc", out / name / "shear.nc",
                                                args.keep_seconds, args.every)
    for group in groups:
        copy_contiguous(res / "scaling" / f"{group}.nc", out / "scaling" / f"{group}.nc")
    shutil.copytree(res / "benchmarks", out / "benchmarks")
    shutil.copy2(args.config, out / "config.yaml")
    files = sorted(p for p in out.rglob("*") if p.is_file())
    manifest = {
        "command": "NUMBA_CACHE_DIR=.numba_cache .venv/bin/python tests/data/make_fixtures.py "
                   + " ".join(argv if argv is not None else sys.argv[1:]),
        "commit": commit, "code_of": "working tree" if args.commit == "worktree" else "git archive of the commit",
        "uncommitted_code_edits": dirty, "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "config": str(args.config.resolve().relative_to(ROOT)) if args.config.resolve().is_relative_to(ROOT)
        else str(args.config), "config_sha256": _sha256(args.config),
        "scenes": names, "groups": {g: list(m) for g, m in groups.items()},
        "reference_scenes": {f"{mu:g}": n for mu, n in refs.items()}, "snapshot_reduction": reductions,
        "code_hashes": code,
        "files": {str(p.relative_to(out)): {"bytes": p.stat().st_size, "sha256": _sha256(p)} for p in files},
    }
    (out / "MANIFEST.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    total = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    log(f"fixture in {out}: {len(files) + 1} files, {total / 1e6:.2f} MB")
    if args.work is None:
        shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
