"""The ringshear command line: run, validate, info, export-vtk on a tiny scene."""
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import netCDF4
import numpy as np
import pytest
import xarray as xr
import yaml

from simcore import ncio
from simcore.cli import main
from simcore.scene import load_scene
from simcore.shear import run_shear
from simcore.step import steps_for

REPO = Path(__file__).resolve().parents[2]

TINY = {"name": "tiny", "geometry": {"R_i": 0.01, "R_s": 0.022, "R_o": 0.03, "wedge_angle_deg": 90.0},
        "filling": {"n_mobile": 150, "seed": 7}, "preparation": {"max_time": 0.05},
        "shear": {"duration": 0.01, "snapshot_interval": 0.005, "energy_interval": 0.001,
                  "checkpoint_interval": 0.005, "f_o": 0.5},
        "numerics": {"threads": 1}}


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """One CLI run of the tiny scene: (folder, scene path, run file, stdout of the run)."""
    d = tmp_path_factory.mktemp("cli")
    scene_path = d / "tiny.yaml"
    scene_path.write_text(yaml.safe_dump(TINY))
    out = d / "run.nc"
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["run", str(scene_path), "-o", str(out), "--threads", "1"])
    assert rc == 0, buf.getvalue()
    return d, scene_path, out, buf.getvalue()


def test_help_through_the_module_entry_point():
    res = subprocess.run([sys.executable, "-m", "simcore.cli", "--help"], capture_output=True, text=True,
                         cwd=REPO, timeout=60, env={**os.environ, "PYTHONPATH": str(REPO)})
    assert res.returncode == 0, res.stderr
    for cmd in ("run", "validate", "info", "export-vtk"):
        assert cmd in res.stdout


def test_run_writes_a_complete_file_a_packing_and_a_summary(tiny_run):
    d, _, out, text = tiny_run
    assert ncio.check_file(out, "shear")["complete"] == 1
    ncio.check_file(d / "run.packing.nc", "packing")
    assert not (d / "run.nc.part").exists() and not (d / "run.nc.checkpoint").exists()
    assert "particle-steps per second" in text and "largest overlap" in text and "|W - D - dE| / W" in text
    with netCDF4.Dataset(out) as ds:
        assert len(ds.dimensions["time"]) == 3
        ov = float(np.max(ds["overlap_max"][:]))
    assert f"{ov:.4g}" in text


def test_run_refuses_resume_without_an_interrupted_run_and_a_bad_scene(tiny_run, tmp_path, capsys):
    d, scene_path, _, _ = tiny_run
    assert main(["run", str(scene_path), "-o", str(tmp_path / "x.nc"), "--resume"]) == 1
    assert "nothing to resume" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**TINY, "shear": {**TINY["shear"], "f_o": -1.0}}))
    assert main(["run", str(bad), "-o", str(tmp_path / "y.nc")]) == 1
    err = capsys.readouterr().err
    assert "shear.f_o" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == [bad]


def test_resume_continues_an_interrupted_run(tiny_run, tmp_path, capsys):
    d, scene_path, _, _ = tiny_run
    scene = load_scene(scene_path)
    out = tmp_path / "r.nc"
    with pytest.raises(KeyboardInterrupt):  # killed after the checkpoint at 0.005 s
        run_shear(scene, d / "run.packing.nc", out, log=lambda *a: None,
                  stop_after_steps=steps_for(0.0075, scene.numerics.dt))
    assert (tmp_path / "r.nc.part").exists() and (tmp_path / "r.nc.checkpoint" / "checkpoint.npz").exists()
    # without --resume the interrupted run is not thrown away silently
    assert main(["run", str(scene_path), "-o", str(out), "--packing", str(d / "run.packing.nc")]) == 1
    assert "--resume" in capsys.readouterr().err
    assert main(["run", str(scene_path), "-o", str(out), "--packing", str(d / "run.packing.nc"), "--resume"]) == 0
    assert "resuming tiny" in capsys.readouterr().out
    with netCDF4.Dataset(out) as ds, netCDF4.Dataset(d / "run.nc") as ref:
        assert int(ds.getncattr("resumed")) == 1
        np.testing.assert_allclose(ds["time"][:], ref["time"][:])


def test_validate_scene_and_workflow_config(tiny_run, tmp_path, capsys):
    _, scene_path, _, _ = tiny_run
    assert main(["validate", str(scene_path)]) == 0
    assert "valid" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**TINY, "geometry": {**TINY["geometry"], "R_i": -0.01}}))
    assert main(["validate", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "geometry.R_i" in err and "-0.01" in err and "allowed" in err
    assert main(["validate", str(REPO / "config" / "smoke.yaml")]) == 0
    assert "valid workflow config" in capsys.readouterr().out
    cfg = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    cfg["grid"]["mu"] = [-0.5]
    badcfg = tmp_path / "badcfg.yaml"
    badcfg.write_text(yaml.safe_dump(cfg))
    assert main(["validate", str(badcfg)]) == 1
    err = capsys.readouterr().err
    assert "mu" in err and "Traceback" not in err
    assert main(["validate", str(tmp_path / "missing.yaml")]) == 1
    assert "missing.yaml" in capsys.readouterr().err


def test_info_on_a_good_file_and_on_a_truncated_copy(tiny_run, tmp_path, capsys):
    _, _, out, _ = tiny_run
    assert main(["info", str(out)]) == 0
    text = capsys.readouterr().out
    for part in ("stage: shear", "version 1", "complete: yes", "scene: tiny", "R_i = 0.01", "code version",
                 "config hash", "run.packing.nc", "snapshots: 3, t = 0 .. 0.01 s", "position", "[m s-1]"):
        assert part in text, part
    trunc = tmp_path / "trunc.nc"
    data = out.read_bytes()
    trunc.write_bytes(data[: len(data) // 2])
    assert main(["info", str(trunc)]) == 1
    err = capsys.readouterr().err
    assert str(trunc) in err and "Traceback" not in err
    other = tmp_path / "other.nc"
    with netCDF4.Dataset(other, "w") as ds:
        ds.createDimension("x", 2)
    assert main(["info", str(other)]) == 1
    assert "not a ringshear file" in capsys.readouterr().err


def test_export_vtk_particles(tiny_run, tmp_path, capsys):
    _, scene_path, out, _ = tiny_run
    target = tmp_path / "vtk"
    assert main(["export-vtk", str(out), str(target)]) == 0
    vtus = sorted(target.glob("*.vtu"))
    assert len(vtus) == 3
    root = ET.parse(target / "run.pvd").getroot()
    entries = root.findall("./Collection/DataSet")
    assert [float(e.get("timestep")) for e in entries] == pytest.approx([0.0, 0.005, 0.01])
    assert all((target / e.get("file")).is_file() for e in entries)
    with netCDF4.Dataset(out) as ds:
        pos = np.asarray(ds["position"][1])
        radius = np.asarray(ds["radius"][:])
    mesh = meshio.read(target / entries[1].get("file"))
    assert mesh.points.shape == pos.shape
    np.testing.assert_allclose(mesh.points, pos)
    np.testing.assert_allclose(mesh.point_data["radius"], radius)
    for name in ("velocity", "spin", "glued", "contacts", "displacement_rate"):
        assert name in mesh.point_data
    # the bottom r > R_s turns with Omega_o: its glued particles move at r Omega_o
    rate = mesh.point_data["displacement_rate"]
    rot = mesh.point_data["glued"] == ncio.GLUED_BOTTOM_ROTATING
    assert rot.any()
    r = np.hypot(pos[rot, 0], pos[rot, 1])
    np.testing.assert_allclose(rate[rot], r * 2 * np.pi * 0.5, rtol=1e-6)
    # a selection, and bad input leaves nothing behind
    sel = tmp_path / "sel"
    assert main(["export-vtk", str(out), str(sel), "--time", "0.01"]) == 0
    assert sorted(p.name for p in sel.iterdir()) == ["run.pvd", "run_0002.vtu"]
    capsys.readouterr()
    assert main(["export-vtk", str(out), str(tmp_path / "none"), "--time", "5"]) == 1
    assert "--time 5" in capsys.readouterr().err
    assert main(["export-vtk", str(scene_path), str(tmp_path / "none")]) == 1
    assert str(scene_path) in capsys.readouterr().err
    assert not (tmp_path / "none").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_export_vtk_fields_grid_and_revolved(tmp_path, capsys):
    r, z = np.linspace(0.011, 0.029, 4), np.linspace(0.001, 0.005, 3)
    ds = xr.Dataset({"nu": (("r", "z"), np.arange(12.0).reshape(4, 3)), "H": (("r",), np.ones(4))},
                    coords={"r": r, "z": z})
    scene_json = load_scene(TINY).to_json()
    path = ncio.write_dataset_atomic(ds, tmp_path / "f.nc", ncio.provenance_attrs("fields", scene_json))
    assert main(["info", str(path)]) == 0
    assert "stage: fields" in capsys.readouterr().out
    assert main(["export-vtk", str(path), str(tmp_path / "v")]) == 0
    mesh = meshio.read(tmp_path / "v" / "f_fields.vtu")
    assert mesh.points.shape == (12, 3) and mesh.cells[0].data.shape == (6, 4)
    k = 2 * 3 + 1  # r index 2, z index 1
    assert mesh.point_data["nu"][k] == 7.0
    np.testing.assert_allclose(np.hypot(*mesh.points[k, :2]), r[2])
    np.testing.assert_allclose(mesh.points[k, 2], z[1])
    assert main(["export-vtk", str(path), str(tmp_path / "w"), "--revolve", "5"]) == 0
    mesh = meshio.read(tmp_path / "w" / "f_fields.vtu")
    assert mesh.points.shape == (12 * 6, 3) and mesh.cells[0].type == "hexahedron"
    phi = np.arctan2(mesh.points[:, 1], mesh.points[:, 0])
    assert phi.min() == pytest.approx(0.0, abs=1e-12) and phi.max() == pytest.approx(np.pi / 2)
    assert json.loads(scene_json)["name"] == "tiny"
