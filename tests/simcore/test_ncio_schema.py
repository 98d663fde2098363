"""simcore.ncio's one schema table: an unknown variable is an error when writing and when reading."""
import numpy as np
import pytest
import xarray as xr

from simcore import ncio


@pytest.fixture
def kind():
    k = ncio.register(ncio.FileKind("probe", "a test kind", "results/probe.nc", "tests", (
        ncio.Var("x", ("x",), "f8", "m", "position"),
        ncio.Var("count", ("x",), "i4", "1", "counts within {radius:g} m"))))
    yield k
    ncio.FILE_KINDS.pop("probe")


def dataset(**extra):
    return xr.Dataset({"count": ("x", np.arange(3, dtype=np.int32)), **extra}, coords={"x": [0.0, 1.0, 2.0]},
                      attrs={"settings": '{"radius": 0.5}'})


def test_write_sets_attrs_from_the_table(kind, tmp_path):
    ds = dataset()
    ds["count"].attrs["units"] = "wrong"
    ncio.write_dataset_atomic(ds, tmp_path / "a.nc", ncio.provenance_attrs("probe"))
    back = ncio.open_checked(tmp_path / "a.nc", "probe")
    assert back["count"].attrs["long_name"] == "counts within 0.5 m" and back["count"].attrs["units"] == "1"
    assert back["x"].attrs["units"] == "m"


def test_unknown_or_misshapen_variables_are_refused(kind, tmp_path):
    with pytest.raises(ncio.UnknownVariableError, match="'extra'.*file kind 'probe'"):
        ncio.write_dataset_atomic(dataset(extra=("x", np.zeros(3))), tmp_path / "b.nc", ncio.provenance_attrs("probe"))
    assert not (tmp_path / "b.nc").exists() and not (tmp_path / "b.nc.part").exists()
    with pytest.raises(ncio.UnknownVariableError, match="dtype"):
        ncio.annotate(dataset().assign(count=("x", np.zeros(3))), "probe")
    with pytest.raises(ncio.UnknownVariableError, match="no schema table"):
        ncio.annotate(dataset(), "nosuchkind")


def test_a_file_with_a_variable_outside_its_table_is_refused(kind, tmp_path):
    path = tmp_path / "c.nc"
    ds = dataset(extra=("x", np.zeros(3)))
    ds.attrs.update(ncio.provenance_attrs("probe"), complete=1)
    ds.to_netcdf(path)                        # written around the table
    with pytest.raises(ncio.NetCDFSchemaError, match="extra"):
        ncio.check_file(path, "probe")


def test_snapshot_writer_refuses_a_record_outside_the_table(tmp_path):
    static = {"id": np.arange(2), "radius": np.ones(2), "mass": np.ones(2), "glued": np.zeros(2, np.int8)}
    w = ncio.SnapshotWriter(tmp_path / "s.nc", "shear", static, ncio.provenance_attrs("shear"), set())
    try:
        with pytest.raises(ncio.UnknownVariableError, match="'temperature'"):
            w.append_energy({"temperature": 1.0})
    finally:
        w.abort()
    assert not hasattr(ncio.SnapshotWriter, "truncate_to")


def test_kinds_and_rows_are_registered_once():
    assert {"packing", "shear"} <= set(ncio.FILE_KINDS)
    with pytest.raises(ValueError, match="two rows"):
        ncio.FileKind("dup", "", "", "", (ncio.Var("a", (), "f8", "1", ""), ncio.Var("a", (), "f8", "1", "")))
    with pytest.raises(ValueError, match="registered twice"):
        ncio.register(ncio.FileKind("shear", "other", "", "", ()))
