"""End to end: the real smoke workflow (config/smoke.yaml via profiles/smoke) on a copy of the project.

Runs every stage up to the smoke config's ``run_until`` with the real engine, then checks that every
target exists, that every NetCDF product is a complete file of its kind, that the ensemble with two
seeds aggregates both (a real across-seed scatter) and that a second run has nothing to do.
"""
import math
import os

import pytest

import ringshear_workflow as rw
from conftest import ROOT, SCHEMA, job_counts, load_yaml, snakemake

pytestmark = pytest.mark.workflow

#: file kind of each NetCDF product, by the folder or name it is written to
KIND_OF = {"packing.nc": "packing", "shear.nc": "shear", "fields.nc": "fields", "bands.nc": "bands",
           "ensemble": "ensemble", "scaling": "scaling"}


def test_smoke_workflow_end_to_end(project, monkeypatch):
    # share compiled kernels between test runs (the copy's own cache would start cold)
    monkeypatch.setenv("NUMBA_CACHE_DIR", os.environ.get("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache")))
    proc = snakemake(project, "--workflow-profile", "profiles/smoke")
    assert "Finished" in proc.stdout + proc.stderr
    cfg = rw.validate_config(load_yaml(project / "config" / "smoke.yaml"), project / SCHEMA.relative_to(ROOT))
    assert cfg["run_until"] == "report"
    from simcore.ncio import open_checked

    for target in rw.targets(cfg):
        path = project / target
        assert path.is_file() and path.stat().st_size > 0, target
        kind = KIND_OF.get(path.name) or KIND_OF.get(path.parent.name)
        if kind:
            with open_checked(path, kind) as ds:
                assert ds.attrs["schema_name"] == f"ringshear.{kind}" and int(ds.attrs["complete"]) == 1
    two = [e for e, scenes in rw.ensembles(cfg).items() if len(scenes) == 2]
    assert len(two) == 1
    with open_checked(project / rw.ensemble_path(two[0]), "ensemble") as ens:
        assert list(ens["seed"].values) == rw.seeds_of(cfg, two[0])
        # two packings, two measured heights (the smoke cell's surface band fits touch the inner wall: not used)
        assert int(ens["H_measured_n"]) == 2 and float(ens["H_measured_sd"]) > 0
        assert math.isfinite(float(ens["H_measured_se"]))
    for rule in ("prepare", "shear"):
        assert len(list((project / "results" / "benchmarks" / rule).glob("*.tsv"))) == len(rw.scene_names(cfg))
    assert not list((project / "results").rglob("*.part"))
    report = (project / "reports" / "report.md").read_text()
    assert "seed" in report
    # a second run has nothing to do
    assert job_counts(snakemake(project, "--workflow-profile", "profiles/smoke", "-n")) == {}
