"""The report fixture, tests/data/report_fixture/: outputs of a real tiny run of the pipeline.

Made by ``tests/data/make_fixtures.py`` (see tests/data/README.md): the bands of every scene, the scaling of
every mu, the fields and (reduced) snapshots of each mu's reference scene, and the stages' Snakemake-format
benchmark files. ``MANIFEST.json`` names the scenes, the commit and the sha256 of every file.

The fixture's runs have one seed each; the ensemble of every (H, mu) (``analysis.ensemble.compute_ensemble``, n = 1)
and the scaling of every mu from them (``analysis.scaling.compute_scaling``) are built from the fixture's bands
and fields once per test process (``ensemble_paths``, ``scaling_paths``), into a temporary folder: no simulation
is rerun and the committed files stay as the pipeline wrote them (``scaling/*.nc`` are the pre-ensemble scaling
files of that run, kept for provenance, not read).
"""
import functools
import tempfile
import json
from pathlib import Path

from simcore.ncio import check_file

FIXTURE = Path(__file__).resolve().parents[1] / "data" / "report_fixture"
MANIFEST = json.loads((FIXTURE / "MANIFEST.json").read_text())
SCENES = list(MANIFEST["scenes"])
GROUPS = dict(MANIFEST["groups"])
#: mu -> the scene whose fields the figures and tables use (analysis.paper_measures.reference_scenes)
REFERENCE = {float(mu): name for mu, name in MANIFEST["reference_scenes"].items()}


def fields_paths() -> dict:
    return {name: FIXTURE / name / "fields.nc" for name in REFERENCE.values()}


def bands_paths() -> dict:
    return {name: FIXTURE / name / "bands.nc" for name in SCENES}


def ensemble_id(scene: str) -> str:
    """The (H, mu) id of a fixture scene (its runs have one seed and no seed suffix)."""
    return scene.rsplit("_s", 1)[0] if "_s" in scene.rsplit("_mu", 1)[-1] else scene


@functools.lru_cache(maxsize=1)
def _built() -> tuple[dict, dict]:
    from analysis.ensemble import compute_ensemble
    from analysis.scaling import compute_scaling

    out = Path(tempfile.mkdtemp(prefix="ringshear_fixture_ensembles_"))
    ens = {}
    for name in SCENES:
        fields = FIXTURE / name / "fields.nc"
        ens[ensemble_id(name)] = compute_ensemble([FIXTURE / name / "bands.nc"], [fields if fields.exists() else None],
                                                  out / f"{ensemble_id(name)}.nc")
    scal = {group: compute_scaling([ens[ensemble_id(m)] for m in members], out / f"{group}.nc")
            for group, members in GROUPS.items()}
    return ens, scal


def ensemble_paths() -> dict:
    """(H, mu) id -> ringshear.ensemble path of the fixture's runs (n = 1), as the workflow's rules pass them."""
    return dict(_built()[0])


def scaling_paths() -> dict:
    """group ('mu0.4') -> ringshear.scaling path (from ``ensemble_paths``), as the workflow's figures rule passes
    them."""
    return dict(_built()[1])


def scaling_by_mu() -> dict:
    """mu -> path, as the workflow's report rule passes them."""
    return {float(group.removeprefix("mu")): path for group, path in scaling_paths().items()}


def snapshot_paths() -> dict:
    """(H, mu) id -> the first (only) seed's shear.nc of each reference scene."""
    return {ensemble_id(name): FIXTURE / name / "shear.nc" for name in REFERENCE.values()}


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
