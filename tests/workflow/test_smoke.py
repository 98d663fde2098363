"""End to end: the real smoke workflow (config/smoke.yaml via profiles/smoke) on a copy of the project.

Runs every stage up to the smoke config's ``run_until`` with the real engine.
Skipped, saying why, only while a stage's library module does not exist yet
(simcore.prepare / simcore.shear / analysis.*); an import error inside an
existing module fails the test.
"""
import importlib.util
import os

import pytest

import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, job_counts, load_yaml, snakemake

pytestmark = pytest.mark.workflow

SMOKE = rw.validate_config(load_yaml(ROOT / "config" / "smoke.yaml"), SCHEMA, check_scenes=False)
#: library module each stage's rule imports
STAGE_MODULES = {"packing": "simcore.prepare", "shear": "simcore.shear", "fields": "analysis.fields",
                 "bands": "analysis.bands", "scaling": "analysis.scaling", "report": "analysis.report"}
NETCDF_STAGES = {"packing.nc": "packing", "shear.nc": "shear"}


def _missing_modules():
    stages = rw.STAGES[: rw.STAGES.index(SMOKE["run_until"]) + 1]
    mods = [STAGE_MODULES[s] for s in stages] + (["analysis.figures"] if "report" in stages else [])
    return [m for m in mods if importlib.util.find_spec(m) is None]


@pytest.mark.skipif(bool(_missing_modules()), reason=f"engine modules not written yet: {_missing_modules()}")
def test_smoke_workflow_end_to_end(project, monkeypatch):
    # share compiled kernels between test runs (the copy's own cache would start cold)
    monkeypatch.setenv("NUMBA_CACHE_DIR", os.environ.get("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache")))
    proc = snakemake(project, "--workflow-profile", "profiles/smoke")
    assert "Finished" in proc.stdout + proc.stderr
    cfg = rw.validate_config(load_yaml(project / "config" / "smoke.yaml"), project / SCHEMA.relative_to(ROOT))
    from simcore.ncio import open_checked

    for target in rw.targets(cfg):
        path = project / target
        assert path.is_file() and path.stat().st_size > 0, target
        stage = NETCDF_STAGES.get(path.name)
        if stage:
            with open_checked(path, stage) as ds:
                assert ds.attrs["schema_name"] == f"ringshear.{stage}"
    for rule in ("prepare", "shear"):
        assert len(list((project / "results" / "benchmarks" / rule).glob("*.tsv"))) == len(rw.scene_names(cfg))
    assert not list((project / "results").rglob("*.part"))
    # a second run has nothing to do
    assert job_counts(snakemake(project, "--workflow-profile", "profiles/smoke", "-n")) == {}
