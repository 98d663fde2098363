"""The report fixture, tests/data/report_fixture/: outputs of a real tiny run of the pipeline.

Made by ``tests/data/make_fixtures.py`` (see tests/data/README.md): the bands of every scene, the scaling of
every mu, the fields and (reduced) snapshots of each mu's reference scene, and the stages' Snakemake-format
benchmark files. ``MANIFEST.json`` names the scenes, the commit and the sha256 of every file.
"""
import json
from pathlib import Path

from simcore.ncio import check_file

FIXTURE = Path(__file__).resolve().parents[1] / "data" / "report_fixture"
MANIFEST = json.loads((FIXTURE / "MANIFEST.json").read_text())
SCENES = list(MANIFEST["scenes"])
GROUPS = dict(MANIFEST["groups"])
#: mu -> the scene whose fields the figures and tables use (analysis.report.reference_scenes)
REFERENCE = {float(mu): name for mu, name in MANIFEST["reference_scenes"].items()}


def fields_paths() -> dict:
    return {name: FIXTURE / name / "fields.nc" for name in REFERENCE.values()}


def bands_paths() -> dict:
    return {name: FIXTURE / name / "bands.nc" for name in SCENES}


def scaling_paths() -> dict:
    """group ('mu0.4') -> path, as the workflow's figures rule passes them."""
    return {group: FIXTURE / "scaling" / f"{group}.nc" for group in GROUPS}


def scaling_by_mu() -> dict:
    """mu -> path, as the workflow's report rule passes them."""
    return {float(group.removeprefix("mu")): path for group, path in scaling_paths().items()}


def snapshot_paths() -> dict:
    return {name: FIXTURE / name / "shear.nc" for name in REFERENCE.values()}


def benchmark_paths() -> list:
    return sorted(FIXTURE.glob("benchmarks/*/*.tsv"))


def load(path, stage: str):
    """A fixture file as an in-memory Dataset (schema checked), free to modify.

    Read from a private in-memory copy of the file: xarray shares one netCDF4 handle between the Datasets it
    opens from one path, and when one of them was garbage-collected while another (a test's fixture) still
    used the handle, the next open of that path crashed netCDF4 (HDF error or segfault). The analysis code
    under test opens the files themselves."""
    import netCDF4
    import xarray as xr
    from xarray.backends import NetCDF4DataStore

    check_file(path, stage)
    nc = netCDF4.Dataset(str(path), memory=Path(path).read_bytes())
    ds = xr.open_dataset(NetCDF4DataStore(nc)).load()
    nc.close()
    return ds
