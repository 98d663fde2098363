"""End to end: the smoke accuracy study (config/accuracy_smoke.yaml) on a copy of the project, then the planner.

Runs every run of the study less two of its knobs (STUDY_CONFIG; 2 seeds per point, the noise floor on 2
more, a 2-rate axis) with the real engine and the collecting rule, checks the seed-paired dataset, the
models and the reports, and plans from the fitted models: a loose tolerance gives a config that validates
and names the planned scene, an impossible one is refused naming its quantity.
"""
import json
import os
import subprocess
import sys

import pytest
import yaml

import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, job_counts, snakemake
from ringshear_workflow import STUDY as acc

pytestmark = pytest.mark.workflow
#: the smoke study less its k_n and bin_size points (12 of its 53 jobs): one analysis-only knob (window_snapshots)
#: and one simulation knob (dt_fraction) keep both paths of the study; the dry-run and rerun tests cover the rest
STUDY_CONFIG = "config/accuracy_smoke_e2e.yaml"
ARGS = ("accuracy_cost", "--configfile", STUDY_CONFIG, "--replace-workflow-config", "--cores", "2")


def write_study_config(project) -> None:
    cfg = yaml.safe_load((project / "config" / "accuracy_smoke.yaml").read_text())
    for knob in ("k_n", "bin_size"):
        del cfg["accuracy_cost"]["knobs"][knob]
    (project / STUDY_CONFIG).write_text(yaml.safe_dump(cfg, sort_keys=False))


def plan(project, *args):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = f"{project}:{project / 'workflow' / 'lib'}"
    return subprocess.run([sys.executable, "-m", "ringshear_workflow", "plan", "--study-config",
                           STUDY_CONFIG, *args], cwd=project, capture_output=True, text=True, env=env)


def test_smoke_study_and_plan(project, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", os.environ.get("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache")))
    write_study_config(project)
    snakemake(project, *ARGS)
    import analysis.schema  # noqa: F401 - registers the analysis file kinds, the accuracy dataset's among them
    from simcore.ncio import open_checked

    with open_checked(project / acc.OUTPUTS["dataset"], "accuracy") as ds:
        assert ds.sizes["pair"] == 2 and "acc_noise" in ds["point"].values
        assert list(ds["paired_with"].sel(point=["acc_dt10", "acc_rate2", "acc_noise"]).values) == \
            ["acc_ref", "acc_rate1", "acc_ref"]
        assert int(ds["R_c_dev_n"].sel(point="acc_dt10")) == 2 and float(ds["cpu_time"].sel(point="acc_ref")) > 0
        # the runs of a point have different packings: the values per seed differ
        per_seed = ds["C_per_seed"].sel(point="acc_ref").values
        assert per_seed[0] != per_seed[1]
    models = json.loads((project / acc.OUTPUTS["models"]).read_text())
    shear = models["cost"]["jobs"]["shear"]
    assert set(models["bias"]) >= {"dt_fraction", "rate"} and min(shear["b"], shear["c"]) >= 0
    assert shear["b"] + shear["c"] > 0      # a longer run costs more (the smoke's terms are nearly collinear)
    for key in ("table", "paragraph", "rate_table", "figure", "rate_figure", "data"):
        assert (project / acc.OUTPUTS[key]).stat().st_size > 0, key
    assert not list((project / "results").rglob("*.part"))
    assert job_counts(snakemake(project, *ARGS[:-2], "-n")) == {}
    # the planner reads the fitted models and writes a ready-to-run config and its prediction
    out = project / "planned.yaml"
    proc = plan(project, "--tolerance", "R_c=50mm", "--tolerance", "mu_eff=90%", "-o", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "predicted CPU time" in proc.stdout and "wall time" in proc.stdout
    cfg = rw.validate_config(yaml.safe_load(out.read_text()), SCHEMA)
    assert cfg["grid"]["seeds"] == [1, 2, 3] and rw.scene_names(cfg) == ["H0.005_mu0.4_s1", "H0.005_mu0.4_s2",
                                                                           "H0.005_mu0.4_s3"]
    assert json.loads(out.with_name("planned.prediction.json").read_text())["tolerances"]["R_c"] == 0.05
    refused = plan(project, "--tolerance", "R_c=1e-9m")
    assert refused.returncode == 1 and "R_c" in refused.stdout
    bad = plan(project, "--tolerance", "speed=1")
    assert bad.returncode == 2 and "allowed" in bad.stderr
