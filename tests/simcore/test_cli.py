"""The ringshear command line through its installed entry point, and its VTK files read back with VTK.

Every command runs as a subprocess of ``.venv/bin/ringshear`` (the console
script that ``pip install -e .`` writes from pyproject.toml), on a tiny scene
of 278 particles; the VTK files are read with VTK's own XML readers.
"""
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import netCDF4
import numpy as np
import pytest
import xarray as xr
import yaml
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON, VTK_QUAD, VTK_VERTEX
from vtkmodules.vtkIOXML import vtkXMLStructuredGridReader, vtkXMLUnstructuredGridReader
from vtkmodules.vtkIOXMLParser import vtkXMLDataParser

from simcore import ncio

REPO = Path(__file__).resolve().parents[2]
RINGSHEAR = Path(sys.executable).with_name("ringshear")  # the installed console script beside the venv's python

TINY = {"name": "tiny", "geometry": {"R_i": 0.01, "R_s": 0.022, "R_o": 0.03, "wedge_angle_deg": 90.0},
        "filling": {"n_mobile": 150, "seed": 7}, "preparation": {"max_time": 0.05},
        "shear": {"duration": 0.01, "snapshot_interval": 0.005, "energy_interval": 0.001,
                  "checkpoint_interval": 0.005, "f_o": 0.5},
        "numerics": {"threads": 1}}
# long enough (0.1 s, ~1 s wall) that a signal sent after the first checkpoint (0.005 s) lands mid-run
LONG = {**TINY, "name": "tiny_long", "shear": {**TINY["shear"], "duration": 0.1}}
OMEGA_O = 2 * np.pi * TINY["shear"]["f_o"]  # rad s-1


def ringshear(*args, cwd, timeout=300):
    """Run the installed ``ringshear`` command; returns the CompletedProcess (text stdout/stderr)."""
    return subprocess.run([str(RINGSHEAR), *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


def listing(folder: Path) -> dict:
    """Every file below ``folder`` with its size and modification time (to show nothing was touched)."""
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def assert_refused(res, *words):
    assert res.returncode == 1, (res.returncode, res.stdout, res.stderr)
    assert "Traceback" not in res.stderr, res.stderr
    for w in words:
        assert str(w) in res.stderr, (w, res.stderr)


def write_scene(path: Path, scene: dict) -> Path:
    path.write_text(yaml.safe_dump(scene))
    return path


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """``ringshear run`` of the tiny scene: folder, scene, run and packing files, stdout."""
    if not RINGSHEAR.is_file():
        pytest.fail(f"{RINGSHEAR}: the ringshear command is not installed; run `pip install -e .` "
                    "(./test.sh does) so the tests use the real entry point")
    d = tmp_path_factory.mktemp("cli")
    scene = write_scene(d / "tiny.yaml", TINY)
    res = ringshear("run", scene, "-o", d / "run.nc", "--threads", 1, cwd=d)
    assert res.returncode == 0, res.stderr
    return SimpleNamespace(dir=d, scene=scene, run=d / "run.nc", packing=d / "run.packing.nc", stdout=res.stdout)


@pytest.fixture(scope="module")
def analysed(tiny_run):
    """Fields and bands files of the tiny run (the workflow's analysis functions, coarse bins)."""
    from analysis.bands import compute_bands
    from analysis.fields import FieldSettings, compute_fields

    fields = compute_fields(tiny_run.run, tiny_run.dir / "fields.nc",
                            FieldSettings.whole_file(dr=0.005, dz=0.002, n_blocks=2, min_particles=1.0))
    bands = compute_bands(fields, tiny_run.dir / "bands.nc")
    return SimpleNamespace(fields=fields, bands=bands)


@pytest.fixture(scope="module")
def long_reference(tiny_run):
    """An uninterrupted ``ringshear run`` of the longer scene on the tiny packing."""
    d = tiny_run.dir
    scene = write_scene(d / "long.yaml", LONG)
    res = ringshear("run", scene, "-o", d / "long_ref.nc", "--packing", tiny_run.packing, cwd=d)
    assert res.returncode == 0, res.stderr
    return SimpleNamespace(scene=scene, run=d / "long_ref.nc")


def test_the_packings_settling_record_reaches_the_fields_and_the_ensemble(tiny_run, analysed):
    """Whether a packing met its settling criterion is said by the packing, the shear run, the fields and the
    ensemble (and the report's ensembles table, analysis.report._settled_text)."""
    import netCDF4

    from analysis.ensemble import ensemble_dataset
    from analysis.report import _settled_text

    with netCDF4.Dataset(tiny_run.packing) as pack, netCDF4.Dataset(tiny_run.run) as run, \
            netCDF4.Dataset(analysed.fields) as fields:
        settled = int(pack.getncattr("settled"))
        assert settled in (0, 1)
        for ds in (run, fields):
            assert int(ds.getncattr("packing_settled")) == settled
            assert float(ds.getncattr("packing_settle_time")) == float(pack.getncattr("settle_time"))
    ens = ensemble_dataset([analysed.bands], [analysed.fields])
    assert ens["packing_settled_per_seed"].values.tolist() == [float(settled)]
    assert _settled_text(ens) == f"{settled} of 1"


# ---------------------------------------------------------------- the command itself

def test_help_lists_every_subcommand_and_a_usage_error_exits_2(tmp_path):
    res = subprocess.run([str(RINGSHEAR), "--help"], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    for cmd in ("run", "validate", "info", "export-vtk"):
        assert cmd in res.stdout
    res = ringshear("run", "scene.yaml", cwd=tmp_path)  # -o missing
    assert res.returncode == 2 and "-o/--output" in res.stderr
    res = ringshear("frobnicate", cwd=tmp_path)
    assert res.returncode == 2 and "frobnicate" in res.stderr
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- run, interrupt, resume

def test_run_writes_a_complete_file_a_packing_and_a_summary(tiny_run):
    out, text = tiny_run.run, tiny_run.stdout
    assert ncio.check_file(out, "shear")["complete"] == 1
    ncio.check_file(tiny_run.packing, "packing")
    assert sorted(p.name for p in tiny_run.dir.iterdir() if p.name.startswith("run")) == \
        ["run.nc", "run.packing.nc"]  # no .part, no checkpoint folder left
    assert "particle-steps per second" in text and "largest overlap" in text
    assert "|W - D - dE| / max(|W|, |D|, |dE|)" in text
    with netCDF4.Dataset(out) as ds:
        assert len(ds.dimensions["time"]) == 3
        np.testing.assert_allclose(ds["time"][:], [0.0, 0.005, 0.01])
        ov = float(np.max(ds["overlap_max"][:]))
        assert int(ds.getncattr("resumed")) == 0
    assert f"largest overlap: {ov:.4g} m" in text


def _start(cmd, cwd) -> subprocess.Popen:
    # SIGINT is ignored in processes started in the background (CI, nohup); Ctrl-C's default is restored here
    return subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _interrupt_after_first_checkpoint(cmd, cwd, checkpoint: Path, sig) -> subprocess.CompletedProcess:
    proc = _start(cmd, cwd)
    try:
        deadline = time.monotonic() + 240
        while not checkpoint.exists():
            if proc.poll() is not None or time.monotonic() > deadline:
                out, err = proc.communicate()
                pytest.fail(f"no checkpoint {checkpoint} before the run ended (rc {proc.returncode}): {out} {err}")
            time.sleep(0.005)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


@pytest.mark.slow
@pytest.mark.parametrize("sig, rc, says", [(signal.SIGTERM, 143, "ringshear run: stopped by SIGTERM: the checkpoint"),
                                           (signal.SIGINT, 130, "ringshear run: stopped by Ctrl-C: the checkpoint")],
                         ids=["SIGTERM", "SIGINT"])
def test_interrupted_run_resumes_to_the_uninterrupted_result(tiny_run, long_reference, tmp_path, sig, rc, says):
    out = tmp_path / "r.nc"
    part, ckpt = tmp_path / "r.nc.part", tmp_path / "r.nc.checkpoint" / "checkpoint.npz"
    cmd = [str(RINGSHEAR), "run", str(long_reference.scene), "-o", str(out), "--packing", str(tiny_run.packing)]
    res = _interrupt_after_first_checkpoint(cmd, tmp_path, ckpt, sig)
    assert res.returncode == rc, (res.returncode, res.stdout, res.stderr)
    assert says in res.stderr and "continue with --resume" in res.stderr and "Traceback" not in res.stderr
    assert "checkpoint written to" in res.stdout  # the engine's clean stop, for Ctrl-C as for SIGTERM
    assert part.exists() and ckpt.exists() and not out.exists()

    # the partial file is readable and says it is incomplete; it cannot be exported
    info = ringshear("info", part, cwd=tmp_path)
    assert info.returncode == 0, info.stderr
    assert "stage: shear" in info.stdout and "complete: NO" in info.stdout and "scene: tiny_long" in info.stdout
    assert_refused(ringshear("export-vtk", part, tmp_path / "vtk", cwd=tmp_path), part)

    # without --resume the interrupted run is neither thrown away nor touched
    before = listing(tmp_path)
    assert_refused(ringshear(*cmd[1:], cwd=tmp_path), "--resume", part)
    assert listing(tmp_path) == before

    res = ringshear(*cmd[1:], "--resume", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "resuming tiny_long from checkpoint at t = " in res.stdout and "resumed part only" in res.stdout
    assert not part.exists() and not ckpt.parent.exists()
    # one thread: the resumed file holds exactly the numbers of the uninterrupted run
    with netCDF4.Dataset(out) as ds, netCDF4.Dataset(long_reference.run) as ref:
        assert int(ds.getncattr("resumed")) == 1 and int(ds.getncattr("complete")) == 1
        assert set(ds.variables) == set(ref.variables)
        assert len(ref.dimensions["time"]) == 21
        for name in ref.variables:
            np.testing.assert_array_equal(ds[name][:], ref[name][:], err_msg=name)


def test_ctrl_c_during_preparation_leaves_nothing_behind(tmp_path):
    scene = write_scene(tmp_path / "tiny.yaml", TINY)
    proc = _start([str(RINGSHEAR), "run", str(scene), "-o", str(tmp_path / "p.nc")], tmp_path)
    try:
        first = proc.stdout.readline()  # printed before the settling (~0.7 s wall) starts
        assert first.startswith("preparing tiny"), first
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, (proc.returncode, out, err)
    assert "ringshear run: interrupted: no checkpoint yet, nothing to resume" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tiny.yaml"]


def test_refused_runs_leave_nothing_behind(tiny_run, tmp_path):
    d = tmp_path
    bad = write_scene(d / "bad.yaml", {**TINY, "shear": {**TINY["shear"], "f_o": -1.0}})
    # an interval the engine refuses (not a whole multiple of dt): refused before the packing is prepared
    odd = write_scene(d / "odd.yaml", {**TINY, "shear": {**TINY["shear"], "snapshot_interval": 0.0050001}})
    good = write_scene(d / "good.yaml", TINY)
    before = listing(d)
    assert_refused(ringshear("run", bad, "-o", d / "a.nc", cwd=d), "shear.f_o", "-1.0")
    assert_refused(ringshear("run", odd, "-o", d / "b.nc", cwd=d), "shear.snapshot_interval = 0.0050001 s",
                   "whole multiple of numerics.dt")
    assert_refused(ringshear("run", good, "-o", d / "c.nc", "--resume", cwd=d), "nothing to resume")
    assert_refused(ringshear("run", good, "-o", d / "no" / "d.nc", cwd=d), "does not exist")
    assert_refused(ringshear("run", good, "-o", d / "e.nc", "--threads", 0, cwd=d), "--threads 0")
    # a shear file is not a packing
    assert_refused(ringshear("run", good, "-o", d / "f.nc", "--packing", tiny_run.run, cwd=d), tiny_run.run)
    assert listing(d) == before


# ---------------------------------------------------------------- validate

def test_validate_good_and_bad_files_exit_0_and_1(tiny_run, tmp_path):
    d = tmp_path
    res = ringshear("validate", tiny_run.scene, cwd=d)
    assert res.returncode == 0 and "valid scene 'tiny'" in res.stdout, res.stderr
    bad = write_scene(d / "bad.yaml", {**TINY, "geometry": {**TINY["geometry"], "R_i": -0.01}})
    assert_refused(ringshear("validate", bad, cwd=d), "geometry.R_i", "-0.01", "allowed")
    odd = write_scene(d / "odd.yaml", {**TINY, "shear": {**TINY["shear"], "energy_interval": 0.0010001}})
    assert_refused(ringshear("validate", odd, cwd=d), "shear.energy_interval = 0.0010001 s")
    assert_refused(ringshear("validate", d / "missing.yaml", cwd=d), "missing.yaml", "not found")
    notyaml = d / "notyaml.yaml"
    notyaml.write_text("grid: [unclosed\n")
    assert_refused(ringshear("validate", notyaml, cwd=d), "notyaml.yaml", "not valid YAML")



def test_validate_points_a_workflow_config_to_the_workflows_own_check(tmp_path):
    """A config, with or without grid:, is no scene: no complaint about unknown scene keys, but the command
    that validates configs (the engine imports nothing of the workflow)."""
    cfg = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    nogrid = {k: v for k, v in cfg.items() if k != "grid"}
    for name, data in (("cfg.yaml", cfg), ("nogrid.yaml", nogrid)):
        path = write_scene(tmp_path / name, data)
        res = ringshear("validate", path, cwd=tmp_path)
        assert_refused(res, f"{path}: a workflow config", f"python -m ringshear_workflow validate {path}")
        assert "unexpected" not in res.stderr and "Additional properties" not in res.stderr, res.stderr


def test_validate_refuses_an_empty_file_and_one_that_is_neither_saying_what_it_expected(tmp_path):
    sections = "name, geometry, material, effects, filling, preparation, shear, numerics"
    config_keys = "grid, scene_defaults, scene_overrides, analysis, threads, run_until, accuracy_cost"
    for name, text, says in (("empty.yaml", "", "empty (no YAML content), not valid"),
                             ("comment.yaml", "# nothing here\n", "empty (no YAML content), not valid"),
                             ("other.yaml", "colour: blue\n", "neither a scene nor a workflow config "
                                                               "(top-level keys colour)"),
                             ("list.yaml", "- 1\n- 2\n", "neither a scene nor a workflow config "
                                                          "(top level is a list)")):
        path = tmp_path / name
        path.write_text(text)
        res = ringshear("validate", path, cwd=tmp_path)
        assert_refused(res, says, f"top-level sections {sections}", f"top-level keys {config_keys}")
        assert "valid scene" not in res.stdout


def test_the_named_config_keys_are_the_workflow_schemas():
    from simcore.cli_validate import WORKFLOW_CONFIG_KEYS

    schema = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())
    assert set(WORKFLOW_CONFIG_KEYS) == set(schema["properties"])


def test_the_engine_imports_nothing_of_the_workflow():
    import ast

    for path in (REPO / "simcore").rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            assert not any(n.split(".")[0] in ("ringshear_workflow", "snakemake") for n in names), (path, names)
        assert "sys.path" not in path.read_text(), path


# ---------------------------------------------------------------- info

@pytest.mark.parametrize("stage, variable, units, source", [
    ("packing", "position", "m", None),
    ("shear", "velocity", "m s-1", "run.packing.nc"),
    ("fields", "nu", "1", "run.nc"),
    ("bands", "R_c", "m", "fields.nc"),
])
def test_info_on_each_stage_file(tiny_run, analysed, stage, variable, units, source):
    path = {"packing": tiny_run.packing, "shear": tiny_run.run, "fields": analysed.fields,
            "bands": analysed.bands}[stage]
    res = ringshear("info", path, cwd=tiny_run.dir)
    assert res.returncode == 0, res.stderr
    text = res.stdout
    for part in (f"stage: {stage} (schema ringshear.{stage}, version {ncio.SCHEMA_VERSION})", "complete: yes",
                 "scene: tiny", "R_i = 0.01 m", "code version", "config hash"):
        assert part in text, (part, text)
    assert any(line.split()[:1] == [variable] and f"[{units}]" in line for line in text.splitlines()), text
    if source is not None:  # provenance: the input file the stage was made from, with its checksum
        entry = f"{tiny_run.dir / source} sha256 {ncio.file_sha256(tiny_run.dir / source)[:16]}"
        assert entry in text, (entry, text)
    if stage == "shear":
        assert "snapshots: 3, t = 0 .. 0.01 s" in text and "energy records: 11" in text


def test_info_into_a_reader_that_goes_away_exits_quietly(tiny_run):
    """`ringshear info FILE | head -1`: no 'Broken pipe' message; a reader gone before the first line: 141."""
    res = subprocess.run(["bash", "-c", 'set -o pipefail; "$0" info "$1" | head -1', str(RINGSHEAR),
                          str(tiny_run.run)], capture_output=True, text=True, timeout=120)
    assert res.stdout == f"file: {tiny_run.run}\n" and res.stderr == "", res
    assert res.returncode in (0, 141), res  # 141 when head left before the last line was written
    import os
    read, write = os.pipe()
    os.close(read)  # the reader is gone before the command writes: the first write fails with EPIPE
    try:
        proc = subprocess.run([str(RINGSHEAR), "info", str(tiny_run.run)], stdout=write, stderr=subprocess.PIPE,
                              text=True, timeout=120)
    finally:
        os.close(write)
    assert proc.returncode == 141 and proc.stderr == "", proc


def test_info_refuses_truncated_and_foreign_files(tiny_run, tmp_path):
    trunc = tmp_path / "trunc.nc"
    data = tiny_run.run.read_bytes()
    trunc.write_bytes(data[: len(data) // 2])
    assert_refused(ringshear("info", trunc, cwd=tmp_path), trunc)
    other = tmp_path / "other.nc"
    with netCDF4.Dataset(other, "w") as ds:
        ds.createDimension("x", 2)
    assert_refused(ringshear("info", other, cwd=tmp_path), "not a ringshear file")
    assert_refused(ringshear("info", tmp_path / "missing.nc", cwd=tmp_path), "missing.nc", "not found")


# ---------------------------------------------------------------- export-vtk, read back with VTK

def _read_xml(path: Path, reader_class):
    assert path.is_file(), path
    reader = reader_class()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert grid.GetNumberOfPoints() > 0, f"VTK read no points from {path}"
    return grid


def read_vtu(path: Path):
    """The vtkUnstructuredGrid of a .vtu file, read by VTK's XML reader."""
    return _read_xml(path, vtkXMLUnstructuredGridReader)


def read_vts(path: Path):
    """The vtkStructuredGrid of a .vts file, read by VTK's XML reader."""
    return _read_xml(path, vtkXMLStructuredGridReader)


def dimensions(grid) -> tuple[int, int, int]:
    dims = [0, 0, 0]
    grid.GetDimensions(dims)
    return tuple(dims)


def point_array(grid, name: str) -> np.ndarray:
    arr = grid.GetPointData().GetArray(name)
    assert arr is not None, f"point data {name!r} missing"
    return vtk_to_numpy(arr)


def read_pvd(path: Path) -> list[tuple[float, str]]:
    """(time, file) of each data set of a ParaView collection, parsed by VTK's XML parser."""
    parser = vtkXMLDataParser()
    parser.SetFileName(str(path))
    assert parser.Parse() == 1, f"VTK cannot parse {path}"
    root = parser.GetRootElement()
    assert root.GetName() == "VTKFile" and root.GetAttribute("type") == "Collection"
    coll = root.FindNestedElementWithName("Collection")
    sets = [coll.GetNestedElement(k) for k in range(coll.GetNumberOfNestedElements())]
    return [(float(e.GetAttribute("timestep")), e.GetAttribute("file")) for e in sets]


@pytest.fixture(scope="module")
def particles_vtk(tiny_run):
    target = tiny_run.dir / "vtk"
    res = ringshear("export-vtk", tiny_run.run, target, cwd=tiny_run.dir)
    assert res.returncode == 0, res.stderr
    assert "3 snapshot(s)" in res.stdout
    return target


def test_particle_files_read_back_with_vtk(tiny_run, particles_vtk):
    series = read_pvd(particles_vtk / "run.pvd")
    with netCDF4.Dataset(tiny_run.run) as ds:
        times = np.asarray(ds["time"][:])
        pos = np.asarray(ds["position"][:])
        vel = np.asarray(ds["velocity"][:])
        radius = np.asarray(ds["radius"][:])
        glued = np.asarray(ds["glued"][:])
    n = radius.size
    assert n == TINY["filling"]["n_mobile"] + int(np.count_nonzero(glued))
    # the series: one file per snapshot, at the snapshot's simulated time (s)
    assert [t for t, _ in series] == pytest.approx(times.tolist(), abs=1e-15)
    assert [f for _, f in series] == [f"run_{i:04d}.vtu" for i in range(times.size)]
    assert sorted(p.name for p in particles_vtk.iterdir()) == ["run.pvd"] + [f for _, f in series]
    k = int(np.argmax(radius))  # one particle: the largest
    for i, (_, name) in enumerate(series):
        grid = read_vtu(particles_vtk / name)
        assert grid.GetNumberOfPoints() == n and grid.GetNumberOfCells() == n
        assert grid.GetCellType(0) == VTK_VERTEX
        points = vtk_to_numpy(grid.GetPoints().GetData())
        np.testing.assert_array_equal(points[k], pos[i, k])  # m, float64 both
        assert point_array(grid, "radius")[k] == radius[k]
        np.testing.assert_array_equal(points, pos[i])
        np.testing.assert_array_equal(point_array(grid, "velocity"), vel[i])
        np.testing.assert_array_equal(point_array(grid, "glued"), glued)
        for name_ in ("id", "spin", "contacts", "displacement_rate"):
            point_array(grid, name_)
    # displacement per second: the outer bottom's glued particles move at r Omega_o
    grid = read_vtu(particles_vtk / series[1][1])
    rate = point_array(grid, "displacement_rate")
    rot = glued == ncio.GLUED_BOTTOM_ROTATING
    assert rot.any()
    np.testing.assert_allclose(rate[rot], np.hypot(pos[1, rot, 0], pos[1, rot, 1]) * OMEGA_O, rtol=1e-6)


def test_export_selection_and_refusals_leave_nothing_behind(tiny_run, tmp_path):
    sel = tmp_path / "sel"
    res = ringshear("export-vtk", tiny_run.run, sel, "--time", 0.01, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in sel.iterdir()) == ["run.pvd", "run_0002.vtu"]
    assert read_pvd(sel / "run.pvd") == [(pytest.approx(0.01), "run_0002.vtu")]
    before = listing(tmp_path)
    none = tmp_path / "none"
    assert_refused(ringshear("export-vtk", tiny_run.run, none, "--time", 5, cwd=tmp_path), "--time 5")
    assert_refused(ringshear("export-vtk", tiny_run.run, none, "--every", 0, cwd=tmp_path), "--every 0")
    assert_refused(ringshear("export-vtk", tiny_run.scene, none, cwd=tmp_path), tiny_run.scene)
    assert_refused(ringshear("export-vtk", tiny_run.run, none, "--revolve", 4, cwd=tmp_path), "--revolve")
    assert not none.exists()
    assert listing(tmp_path) == before  # no staging folder (.none.tmp-*) left either
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_fields_grid_read_back_with_vtk(tiny_run, analysed, tmp_path):
    with xr.open_dataset(analysed.fields) as ds:
        r, z = ds["r"].values, ds["z"].values
        nu = ds["nu"].transpose("r", "z").values
        v_phi = ds["v_phi"].transpose("r", "z").values
    nr, nz = r.size, z.size
    assert nr >= 3 and nz >= 3
    res = ringshear("export-vtk", analysed.fields, tmp_path / "f", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    grid = read_vts(tmp_path / "f" / "fields_fields.vts")
    # a structured grid of the nr x nz bin centres (VTK point order: i_r fastest, then i_z, then i_phi)
    assert dimensions(grid) == (nr, nz, 1)
    assert grid.GetNumberOfPoints() == nr * nz
    assert {grid.GetCellType(c) for c in range(grid.GetNumberOfCells())} == {VTK_QUAD}
    pts = vtk_to_numpy(grid.GetPoints().GetData()).reshape(nz, nr, 3).transpose(1, 0, 2)
    np.testing.assert_allclose(np.hypot(pts[..., 0], pts[..., 1]), np.broadcast_to(r[:, None], (nr, nz)))
    np.testing.assert_allclose(pts[..., 2], np.broadcast_to(z[None, :], (nr, nz)))
    np.testing.assert_allclose(np.arctan2(pts[..., 1], pts[..., 0]), np.pi / 4)  # mid-plane of the 90 deg wedge
    i, j = np.unravel_index(np.nanargmax(nu), nu.shape)  # one value: the densest cell
    assert nu[i, j] > 0.3
    assert point_array(grid, "nu").reshape(nz, nr).T[i, j] == nu[i, j]
    np.testing.assert_array_equal(point_array(grid, "v_phi").reshape(nz, nr).T, v_phi)  # NaN where masked, too

    res = ringshear("export-vtk", analysed.fields, tmp_path / "w", "--revolve", 6, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    grid = read_vts(tmp_path / "w" / "fields_fields.vts")
    assert dimensions(grid) == (nr, nz, 7)
    assert grid.GetNumberOfPoints() == 7 * nr * nz and grid.GetNumberOfCells() == 6 * (nr - 1) * (nz - 1)
    assert grid.GetCellType(0) == VTK_HEXAHEDRON
    pts = vtk_to_numpy(grid.GetPoints().GetData()).reshape(7, nz, nr, 3)
    np.testing.assert_allclose(np.arctan2(pts[..., 1], pts[..., 0])[:, 0, 0], np.linspace(0, np.pi / 2, 7),
                               atol=1e-12)
    assert point_array(grid, "nu").reshape(7, nz, nr)[3, j, i] == nu[i, j]
    assert_refused(ringshear("export-vtk", analysed.fields, tmp_path / "x", "--every", 2, cwd=tmp_path),
                   "a fields file has none")
    assert not (tmp_path / "x").exists()


def test_no_stray_files_beside_the_runs(tiny_run):
    """Nothing half-written (.part, .tmp, staging folders) is left in the folder of all the runs above."""
    stray = [p.name for p in tiny_run.dir.iterdir()
             if p.name.endswith((".part", ".tmp", ".trunc")) or p.name.startswith(".") or "checkpoint" in p.name]
    assert stray == []
