"""VTK output of ringshear files for ParaView: particles per snapshot, fields on the (r, z) grid.

Contract:

* ``export_particles(path, out_dir, every=None, times=None)`` writes, for a
  ``ringshear.shear`` or ``ringshear.packing`` file, one VTK unstructured grid
  (``STEM_NNNN.vtu``, one vertex cell per particle, points = particle centres)
  per selected snapshot with point data ``id``, ``radius``, ``velocity``,
  ``spin`` (when the file has spins), ``glued``, ``contacts``
  (contacts_particle + contacts_wall) and ``displacement_rate`` = r dphi/dt
  (m s-1, from the neighbouring snapshots of the file, phi unwrapped across the
  periodic seam of the wedge step by step: simcore.azimuth), plus ``STEM.pvd``,
  a ParaView collection of the files with their simulated times (open it to get
  a time series).
* ``export_fields(path, out_dir, revolve=0)`` writes, for a ``ringshear.fields``
  file, ``STEM_fields.vts``: a VTK structured grid (``vtkStructuredGrid``) whose
  points are the bin centres of the (r, z) grid, dimensions (n_r, n_z, n_phi),
  in the mid-plane of the wedge (n_phi = 1), each (r, z) variable as point
  data; ``revolve = N`` sweeps the grid over the wedge angle in N azimuthal
  steps (n_phi = N + 1), so the fields overlay the particles in 3D. VTK's point
  order is i_r fastest, then i_z, then i_phi.

Particles are written with ``meshio``, fields with ``pyevtk``, into a temporary folder next to ``out_dir``
and moved into place only when all of them are written, so a failure leaves
no half-written output. Coordinates are Cartesian (m), the cell axis is z.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import netCDF4
import numpy as np

from simcore import azimuth, ncio

PARTICLE_STAGES = ("shear", "packing")


class ExportError(ValueError):
    """The input cannot be exported (the message names the file and the reason)."""


def file_stage(path) -> str:
    """The stage (``packing``, ``shear``, ``fields``, ...) of a complete ringshear file; raises otherwise."""
    path = Path(path)
    if not path.is_file():
        raise ncio.NetCDFSchemaError(f"{path}: file not found")
    try:
        with netCDF4.Dataset(path, "r") as ds:
            name = ds.getncattr("schema_name") if "schema_name" in ds.ncattrs() else None
    except OSError as exc:
        raise ncio.NetCDFSchemaError(f"{path}: not a readable NetCDF file (truncated or corrupt?): {exc}") from exc
    if not isinstance(name, str) or not name.startswith("ringshear."):
        raise ncio.NetCDFSchemaError(f"{path}: not a ringshear file (schema_name is {name!r})")
    stage = name.split(".", 1)[1]
    ncio.check_file(path, stage)
    return stage


def wedge_angle_of(attrs: dict, path) -> float:
    """Wedge angle (rad) from the ``scene`` attribute (or ``wedge_angle_deg``) of a file."""
    if "scene" in attrs:
        try:
            return math.radians(float(json.loads(attrs["scene"])["geometry"]["wedge_angle_deg"]))
        except (ValueError, KeyError, TypeError) as exc:
            raise ExportError(f"{path}: attribute 'scene' has no readable geometry.wedge_angle_deg ({exc})") from exc
    if "wedge_angle_deg" in attrs:
        return math.radians(float(attrs["wedge_angle_deg"]))
    raise ExportError(f"{path}: no 'scene' attribute, the wedge angle is unknown")


def select_snapshots(times: np.ndarray, every: int | None = None, wanted=None, path="") -> list[int]:
    """Indices of the snapshots to export: all, every K-th, or the nearest to each requested time."""
    n = times.size
    if n == 0:
        raise ExportError(f"{path}: the file holds no snapshots")
    if wanted:
        if n > 1:
            tol = 0.5 * float(np.min(np.diff(times))) + 1e-12
        else:
            tol = 1e-9 + 1e-9 * abs(float(times[0]))
        out = []
        for t in wanted:
            i = int(np.argmin(np.abs(times - t)))
            if abs(times[i] - t) > tol:
                raise ExportError(f"{path}: --time {t:g} s: no snapshot there; allowed: the snapshot times "
                                  f"{times[0]:g} .. {times[-1]:g} s (nearest snapshot within half an interval)")
            if i not in out:
                out.append(i)
        return sorted(out)
    if every is not None:
        if every < 1:
            raise ExportError(f"--every {every}: allowed: an integer >= 1")
        return list(range(0, n, every))
    return list(range(n))


def displacement_rate(pos: np.ndarray, times: np.ndarray, i: int, wedge: float) -> np.ndarray:
    """r dphi/dt (m s-1) at snapshot ``i`` from its neighbours (central, one-sided at the ends).

    ``pos`` is the (time, particle, 3) position variable (read lazily). dphi is the sum of the
    increments between consecutive snapshots, each unwrapped across the periodic seam of the wedge
    (simcore.azimuth.displacement_rate): one difference from i-1 to i+1 would alias where a particle
    turns by more than half the wedge in two snapshot intervals.
    """
    n = times.size
    if n < 2:
        return np.full(pos.shape[1], np.nan)
    a, b = (i - 1, i + 1) if 0 < i < n - 1 else ((0, 1) if i == 0 else (n - 2, n - 1))
    window = np.stack([np.asarray(pos[k], dtype=float) for k in range(a, b + 1)])
    return azimuth.displacement_rate(window, times[a:b + 1], wedge, at=i - a)


def write_pvd(path: Path, entries) -> None:
    """A ParaView collection: ``entries`` = [(time, relative file name), ...]."""
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for t, name in entries:
        ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part="0", file=str(name))
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


class _StagedDir:
    """Write into a temporary folder, move its files into ``target`` on success, remove it on failure."""

    def __init__(self, target):
        self.target = Path(target)
        if self.target.exists() and not self.target.is_dir():
            raise ExportError(f"{self.target}: exists and is not a folder")
        base = self.target.parent
        while not base.exists():
            base = base.parent
        if not os.access(base, os.W_OK):
            raise ExportError(f"{self.target}: cannot create it ({base} is not writable)")
        self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.tmp-", dir=base))

    def commit(self, last: str | None = None) -> list[Path]:
        names = sorted(p.name for p in self.tmp.iterdir())
        if last in names:  # the index goes last: it never points at a file not yet in place
            names.remove(last)
            names.append(last)
        if not self.target.exists():
            self.target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(self.tmp, self.target)
        else:
            for name in names:
                os.replace(self.tmp / name, self.target / name)
            self.tmp.rmdir()
        return [self.target / n for n in names]

    def abort(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


def _particle_meshes(path: Path, every, times_wanted):
    import meshio

    with netCDF4.Dataset(path, "r") as ds:
        ds.set_auto_mask(False)
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        wedge = wedge_angle_of(attrs, path)
        for name in ("time", "position", "radius", "glued"):
            if name not in ds.variables:
                raise ExportError(f"{path}: variable {name!r} missing")
        times = np.asarray(ds["time"][:], dtype=float)
        sel = select_snapshots(times, every, times_wanted, path)
        n = len(ds.dimensions["particle"])
        cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
        static = {"id": np.asarray(ds["id"][:], dtype=np.int32) if "id" in ds.variables
                  else np.arange(n, dtype=np.int32),
                  "radius": np.asarray(ds["radius"][:], dtype=np.float64),
                  "glued": np.asarray(ds["glued"][:], dtype=np.int8)}
        pos_var = ds["position"]
        for i in sel:
            data = dict(static)
            points = np.asarray(pos_var[i], dtype=np.float64)
            if "velocity" in ds.variables:
                data["velocity"] = np.asarray(ds["velocity"][i], dtype=np.float64)
            if "spin" in ds.variables:
                data["spin"] = np.asarray(ds["spin"][i], dtype=np.float64)
            if "contacts_particle" in ds.variables:
                c = np.asarray(ds["contacts_particle"][i], dtype=np.int32)
                if "contacts_wall" in ds.variables:
                    c = c + np.asarray(ds["contacts_wall"][i], dtype=np.int32)
                data["contacts"] = c
            data["displacement_rate"] = displacement_rate(pos_var, times, i, wedge)
            yield i, float(times[i]), meshio.Mesh(points, cells, point_data=data)


def export_particles(path, out_dir, every: int | None = None, times=None, log=print) -> list[Path]:
    """Write the selected snapshots of a packing/shear file as .vtu + a .pvd (see module docstring)."""
    path = Path(path)
    stage = file_stage(path)
    if stage not in PARTICLE_STAGES:
        raise ExportError(f"{path}: stage {stage!r} has no particles; use a shear or packing file "
                          "(or a fields file for the continuum fields)")
    stem = path.name[:-3] if path.name.endswith(".nc") else path.name
    staged = _StagedDir(out_dir)
    try:
        entries = []
        for i, t, mesh in _particle_meshes(path, every, times):
            name = f"{stem}_{i:04d}.vtu"
            mesh.write(staged.tmp / name, file_format="vtu", binary=True, compression="zlib")
            entries.append((t, name))
        write_pvd(staged.tmp / f"{stem}.pvd", entries)
        written = staged.commit(last=f"{stem}.pvd")
    except BaseException:
        staged.abort()
        raise
    log(f"{len(entries)} snapshot(s) of {path} written to {Path(out_dir)}; open {stem}.pvd in ParaView")
    return written


def export_fields(path, out_dir, revolve: int = 0, log=print) -> list[Path]:
    """Write a fields file as an (r, z) structured grid (optionally revolved over the wedge), .vts (see above)."""
    import xarray as xr
    from pyevtk.hl import gridToVTK

    path = Path(path)
    stage = file_stage(path)
    if stage != "fields":
        raise ExportError(f"{path}: stage {stage!r}, expected 'fields'")
    if revolve < 0:
        raise ExportError(f"--revolve {revolve}: allowed: an integer >= 0")
    with xr.open_dataset(path, engine="netcdf4") as ds:
        if "r" not in ds.dims or "z" not in ds.dims:
            raise ExportError(f"{path}: no (r, z) grid (dims are {dict(ds.sizes)})")
        wedge = wedge_angle_of(ds.attrs, path)
        r = np.asarray(ds["r"].values, dtype=float)
        z = np.asarray(ds["z"].values, dtype=float)
        nr, nz = r.size, z.size
        data = {}
        for name, var in ds.data_vars.items():
            if set(var.dims) == {"r", "z"}:
                arr = np.asarray(var.transpose("r", "z").values)
                data[name] = arr.astype(np.int32) if arr.dtype.kind in "iub" else arr.astype(np.float64)
    if nr < 2 or nz < 2:
        raise ExportError(f"{path}: grid of {nr} x {nz} bins; allowed: at least 2 x 2")
    phi = np.array([0.5 * wedge]) if revolve == 0 else np.linspace(0.0, wedge, revolve + 1)
    R, Z, PHI = np.meshgrid(r, z, phi, indexing="ij")  # (n_r, n_z, n_phi)
    point_data = {name: np.ascontiguousarray(np.repeat(arr[:, :, None], phi.size, axis=2))
                  for name, arr in data.items()}
    point_data["r"] = np.ascontiguousarray(R)
    stem = path.name[:-3] if path.name.endswith(".nc") else path.name
    name = f"{stem}_fields.vts"
    staged = _StagedDir(out_dir)
    try:
        gridToVTK(str(staged.tmp / name[:-4]), np.ascontiguousarray(R * np.cos(PHI)),
                  np.ascontiguousarray(R * np.sin(PHI)), np.ascontiguousarray(Z), pointData=point_data)
        written = staged.commit()
    except BaseException:
        staged.abort()
        raise
    log(f"fields of {path} ({nr} x {nz} grid{f', revolved in {revolve} steps' if revolve else ''}) "
        f"written to {Path(out_dir) / name}")
    return written
