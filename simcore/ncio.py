"""NetCDF files of ringshear: one schema table drives writing, reading and docs.

Contract: every variable of every ringshear file is a row (:class:`Var`: name,
dims, dtype, units, long_name) of the table of its **file kind**
(:class:`FileKind`, one per stage: ``packing``, ``shear``, ``fields``, ...),
and every file kind is registered in :data:`FILE_KINDS`. This module holds the
table type and registers the engine's kinds (``packing``, ``shear``: the
snapshot variables :data:`VARIABLES`); ``analysis`` registers all the kinds it
writes into the same table with :func:`register`, in one module
(``analysis.schema``: fields, bands, scaling, ensemble, accuracy), because
simcore may not import analysis.

- Writing: ``SnapshotWriter`` creates exactly the rows of its kind (those whose
  ``needs`` effect is on) and refuses a record with a name outside them;
  ``write_dataset_atomic`` sets ``units`` and ``long_name`` of every variable
  and coordinate from the table at write time (:func:`annotate`) and raises
  :class:`UnknownVariableError` (naming the variable and the file kind) for a
  name not in the table, or dims / dtype kind other than the row's.
- Reading: ``check_file(path, stage)`` / ``open_checked`` check the schema
  name, version and completeness, and that every variable is a row of the
  kind's table; a kind not registered in the process is refused (never checked
  by halves), naming the module that registers it.
- Docs: ``docs/make_outputs.py`` renders :data:`FILE_KINDS` as docs/outputs.md.

``SnapshotWriter`` appends snapshots along an unlimited ``time`` dimension with
netCDF4 (zlib), writing to ``PATH.part`` and renaming on ``close()``, so no
half-written file ever carries the final name. :class:`NetCDFSchemaError`
names the file on a mismatch or a truncated/corrupt file.

Coordinates: Cartesian x, y, z in m; the cell axis is z (up), the wedge spans
azimuth phi in [0, wedge_angle). Tensor components are stored Cartesian; the
analysis rotates them to cylindrical components.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import os
import platform
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import netCDF4
import numpy as np

SCHEMA_VERSION = "1"

# glued-particle groups (variable "glued")
GLUED_NONE, GLUED_INNER, GLUED_OUTER, GLUED_BOTTOM_STATIC, GLUED_BOTTOM_ROTATING = 0, 1, 2, 3, 4
GLUED_MEANING = "0 mobile, 1 inner cylinder, 2 outer cylinder, 3 bottom r<R_s (static), 4 bottom r>R_s (rotating)"


@dataclass(frozen=True)
class Var:
    """One row of the schema table: a variable (or coordinate) of a file kind.

    ``dims`` are dimension names (``()``: a scalar); ``dtype`` a NumPy dtype string
    (``f8``, ``i4``, ``i1``, ``U`` for text); ``units`` a UDUNITS string; ``needs``
    the effect that must be on for the variable to exist (``""``: always). A
    ``long_name`` with ``{key}`` fields is a template filled from the file's
    ``settings`` (JSON) attribute at write time.
    """
    name: str
    dims: tuple
    dtype: str
    units: str
    long_name: str
    needs: str = ""  # effect that must be on for the variable to exist ("" = always)


def standard_error_of(var: Var, name: str | None = None) -> Var:
    """The row of ``<name>_se``: same dims, dtype and units, long_name 'standard error of ...'."""
    return Var(name or var.name + "_se", var.dims, var.dtype, var.units, "standard error of " + var.long_name,
               var.needs)


class UnknownVariableError(KeyError):
    """A variable outside the schema table of its file kind (or with other dims / dtype than its row)."""

    def __str__(self) -> str:  # KeyError would print the repr of the message
        return str(self.args[0])


@dataclass(frozen=True)
class FileKind:
    """The schema table of one file kind (``schema_name`` ``ringshear.<stage>``): its variables, in order.

    ``path`` is where the workflow writes such files (for the docs), ``title`` one line saying what they
    hold, ``writer`` the function that writes them.
    """
    stage: str
    title: str
    path: str
    writer: str
    variables: tuple[Var, ...]

    def __post_init__(self):
        names = [v.name for v in self.variables]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"file kind {self.stage!r}: variables {twice} have two rows")

    @property
    def schema_name(self) -> str:
        return f"ringshear.{self.stage}"

    @property
    def names(self) -> list[str]:
        return [v.name for v in self.variables]

    def var(self, name: str) -> Var:
        """The row of ``name``; :class:`UnknownVariableError` naming the variable and the file kind if none."""
        for v in self.variables:
            if v.name == name:
                return v
        raise UnknownVariableError(f"variable {name!r} is not in the schema table of file kind {self.stage!r} "
                                   f"({self.schema_name}); add a row (simcore.ncio.Var) where the kind is "
                                   "registered")


#: stage -> FileKind, in registration order (the order of docs/outputs.md)
FILE_KINDS: dict[str, FileKind] = {}
#: where the kinds this module does not register come from
KIND_REGISTRY_HINT = "the analysis kinds are registered by importing analysis.schema"


def register(kind: FileKind) -> FileKind:
    """Add a file kind to :data:`FILE_KINDS` (again with the same rows: no-op; with other rows: error)."""
    old = FILE_KINDS.get(kind.stage)
    if old is not None and old != kind:
        raise ValueError(f"file kind {kind.stage!r} is registered twice with different rows")
    FILE_KINDS[kind.stage] = kind
    return kind


def file_kind(stage: str) -> FileKind:
    """The registered FileKind of ``stage``; UnknownVariableError listing the registered kinds if none."""
    if stage not in FILE_KINDS:
        raise UnknownVariableError(f"file kind {stage!r} has no schema table; registered: {', '.join(FILE_KINDS)} "
                                   f"({KIND_REGISTRY_HINT})")
    return FILE_KINDS[stage]


VARIABLES = {v.name: v for v in [
    Var("id", ("particle",), "i4", "1", "particle identifier"),
    Var("radius", ("particle",), "f8", "m", "particle radius"),
    Var("mass", ("particle",), "f8", "kg", "particle mass"),
    Var("glued", ("particle",), "i1", "1", f"glued-particle group: {GLUED_MEANING}"),
    Var("time", ("time",), "f8", "s", "simulated time since the start of shearing"),
    Var("position", ("time", "particle", "vec3"), "f8", "m", "particle centre (x, y, z)"),
    Var("velocity", ("time", "particle", "vec3"), "f8", "m s-1", "particle velocity (x, y, z)"),
    Var("spin", ("time", "particle", "vec3"), "f8", "rad s-1", "particle angular velocity (x, y, z)", "rotation"),
    Var("contacts_particle", ("time", "particle"), "i2", "1",
        "number of contacts with other particles (mobile or glued)"),
    Var("contacts_wall", ("time", "particle"), "i2", "1", "number of contacts with the smooth walls"),
    Var("fabric", ("time", "particle", "sym6"), "f8", "1",
        "sum over the particle's contacts of n (x) n, components xx yy zz xy xz yz"),
    Var("stress_moment_normal", ("time", "particle", "sym6"), "f8", "N m",
        "sum over the particle's contacts of f_n (x) l (normal forces only, l from centre to contact point), "
        "compressive positive, components xx yy zz xy xz yz"),
    Var("stress_moment", ("time", "particle", "tens9"), "f8", "N m",
        "sum over the particle's contacts of f (x) l (normal + tangential forces), compressive positive, "
        "components f_a l_b row-major xx xy xz yx yy yz zx zy zz", "friction"),
    Var("overlap_max", ("time",), "f8", "m", "largest overlap at the snapshot"),
    # energy records (dimension energy_time)
    Var("energy_time", ("energy_time",), "f8", "s", "time of the energy record"),
    Var("kinetic_energy", ("energy_time",), "f8", "J", "translational + rotational kinetic energy of mobile particles"),
    Var("potential_energy", ("energy_time",), "f8", "J", "gravitational potential energy of mobile particles, m g z"),
    Var("elastic_energy", ("energy_time",), "f8", "J", "energy stored in normal (and tangential) springs"),
    Var("wall_work", ("energy_time",), "f8", "J",
        "work done on mobile particles by moving walls and glued particles since t = 0"),
    Var("dissipated_energy", ("energy_time",), "f8", "J", "energy dissipated by damping and sliding since t = 0"),
    Var("n_contacts", ("energy_time",), "i4", "1", "number of contacts (pairs and walls)"),
]}

SNAPSHOT_VARS = ["time", "position", "velocity", "spin", "contacts_particle", "contacts_wall", "fabric",
                 "stress_moment_normal", "stress_moment", "overlap_max"]
ENERGY_VARS = ["energy_time", "kinetic_energy", "potential_energy", "elastic_energy", "wall_work",
               "dissipated_energy", "n_contacts"]
STATIC_VARS = ["id", "radius", "mass", "glued"]
DIM_SIZES = {"vec3": 3, "sym6": 6, "tens9": 9}


for _stage, _title, _writer in (
        ("packing", "settled packing before shearing: particles, one snapshot", "simcore.prepare.prepare_packing"),
        ("shear", "shear run: particles per snapshot, energy records", "simcore.shear.run_shear")):
    register(FileKind(_stage, _title, f"results/{{scene}}/{_stage}.nc", _writer, tuple(VARIABLES.values())))


class NetCDFSchemaError(RuntimeError):
    """A ringshear NetCDF file is missing, truncated, corrupt, or of the wrong stage/version.

    ``path`` is set (and ``corrupt`` is True) when the file exists but is unreadable or incomplete:
    such a file can only be regenerated, and the workflow removes it so that its stage reruns.
    """

    def __init__(self, message: str, path: str | os.PathLike | None = None, corrupt: bool = False):
        super().__init__(message)
        self.path = Path(path) if path is not None else None
        self.corrupt = corrupt


def code_version() -> str:
    """``git describe --always --dirty`` of the source tree, or the package version outside git."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=here,
                             capture_output=True, text=True, timeout=10)
        if out.returncode == 0 and out.stdout.strip():
            return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    from simcore import __version__
    return f"v{__version__}-nogit"


def package_versions() -> str:
    import numba
    import scipy
    import xarray
    return json.dumps({"python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
                       "scipy": scipy.__version__, "xarray": xarray.__version__,
                       "netCDF4": netCDF4.__version__}, sort_keys=True)


def file_sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def job_usage() -> dict:
    """What this process has cost so far: ``job_cpu_seconds`` (user + system CPU time of the process and
    its finished children, s) and ``job_wall_seconds`` (wall time since the process started, s; from
    /proc where there is one, else since this module was imported). Every file gets them at the moment
    it is closed, so a job's cost (start-up, imports, kernel loading and the work) travels with its output
    and carries over from machine to machine as CPU seconds."""
    import resource

    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime
    return {"job_cpu_seconds": round(cpu, 3), "job_wall_seconds": round(_process_seconds(), 3)}


_IMPORTED = time.time()


def _process_seconds() -> float:
    try:
        start_ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return time.time() - _IMPORTED


def provenance_attrs(stage: str, scene_json: str | None = None, inputs=(), config_hash: str = "") -> dict:
    """Global attributes every ringshear file carries."""
    attrs = {
        "schema_name": f"ringshear.{stage}",
        "schema_version": SCHEMA_VERSION,
        "code_version": code_version(),
        "package_versions": package_versions(),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "config_hash": config_hash or "",
        "inputs": json.dumps({str(p): file_sha256(p) for p in inputs}, sort_keys=True),
        "Conventions": "CF-1.10",
    }
    if scene_json is not None:
        attrs["scene"] = scene_json
        attrs["scene_hash"] = hashlib.sha256(scene_json.encode()).hexdigest()[:16]
    return attrs


def _create_var(ds: netCDF4.Dataset, name: str):
    spec = VARIABLES[name]   # a row of the packing / shear table
    var = ds.createVariable(name, spec.dtype, spec.dims, zlib=True, complevel=1)
    var.units = spec.units
    var.long_name = spec.long_name
    return var


#: snapshots of one variable that its chunk cache may hold while a run appends (the one being written and
#: the one before it); netCDF4's default, 64 MiB a variable, kept up to 64 MiB of written snapshots of each
#: of the 8 per-particle variables: +244 bytes per particle and snapshot, 0.5 GB at 42 000 particles
SNAPSHOT_CACHE_RECORDS = 2
#: the smallest chunk cache of a variable, bytes (a small scene's variables)
SNAPSHOT_CACHE_MIN_BYTES = 1 << 20


def _limit_chunk_cache(var) -> None:
    """Keep a time-appended variable's chunk cache to ``SNAPSHOT_CACHE_RECORDS`` records of it: chunks written
    are flushed to the file and dropped from memory (preemption 1: fully written chunks go first). Changes
    the job's memory, not a byte of the data."""
    if not var.dimensions or var.dimensions[0] not in ("time", "energy_time"):
        return
    record = var.dtype.itemsize * math.prod(len(d) for d in var.get_dims()[1:])
    var.set_var_chunk_cache(size=max(SNAPSHOT_CACHE_MIN_BYTES, SNAPSHOT_CACHE_RECORDS * record), nelems=521,
                            preemption=1.0)


class SnapshotWriter:
    """Append-only writer of a ``ringshear.<stage>`` file (packing or shear run).

    Writes ``path + '.part'``; ``close()`` renames it to ``path``. ``abort()``
    removes the partial file. Variables whose ``needs`` effect is off are not created.
    """

    def __init__(self, path, stage: str, static: dict, attrs: dict, effects_on: set, resume_from=None):
        self.path = Path(path)
        self.stage = file_kind(stage).stage
        self.tmp = self.path.with_name(self.path.name + ".part")
        self.effects_on = set(effects_on)
        if resume_from is not None:
            # continue a partial file written before an interruption (see shear.py)
            self.ds = netCDF4.Dataset(resume_from, "a")
            self.tmp = Path(resume_from)
            for var in self.ds.variables.values():
                _limit_chunk_cache(var)
            return
        if self.tmp.exists():
            self.tmp.unlink()
        self.ds = netCDF4.Dataset(self.tmp, "w", format="NETCDF4")
        n = len(static["id"])
        self.ds.createDimension("particle", n)
        self.ds.createDimension("time", None)
        self.ds.createDimension("energy_time", None)
        for dim, size in DIM_SIZES.items():
            self.ds.createDimension(dim, size)
        for key, value in attrs.items():
            self.ds.setncattr(key, value)
        for name in STATIC_VARS:
            _create_var(self.ds, name)[:] = static[name]
        for name in SNAPSHOT_VARS + ENERGY_VARS:
            if self.wanted(name):
                _limit_chunk_cache(_create_var(self.ds, name))
        self.ds.setncattr("complete", 0)

    def wanted(self, name: str) -> bool:
        need = VARIABLES[name].needs
        return not need or need in self.effects_on

    @property
    def n_snapshots(self) -> int:
        return len(self.ds.dimensions["time"])

    @property
    def n_energy(self) -> int:
        return len(self.ds.dimensions["energy_time"])

    def _check_record(self, record: dict, names: list[str]) -> None:
        unknown = sorted(set(record) - set(names))
        if unknown:
            raise UnknownVariableError(f"{self.tmp}: record variables {unknown} are not in the schema table of "
                                       f"file kind {self.stage!r} (allowed: {', '.join(names)})")

    def append_snapshot(self, record: dict) -> None:
        self._check_record(record, SNAPSHOT_VARS)
        i = self.n_snapshots
        for name in SNAPSHOT_VARS:
            if self.wanted(name):
                self.ds[name][i] = record[name]

    def append_energy(self, record: dict) -> None:
        self._check_record(record, ENERGY_VARS)
        i = self.n_energy
        for name in ENERGY_VARS:
            self.ds[name][i] = record[name]

    def sync(self) -> None:
        self.ds.sync()

    def close(self, extra_attrs: dict | None = None) -> Path:
        for key, value in {**(extra_attrs or {}), **job_usage()}.items():
            self.ds.setncattr(key, value)
        self.ds.setncattr("complete", 1)
        self.ds.close()
        os.replace(self.tmp, self.path)
        return self.path

    def abort(self) -> None:
        try:
            self.ds.close()
        except Exception:
            pass
        if self.tmp.exists():
            self.tmp.unlink()


def _settings_of(ds) -> dict:
    try:
        out = json.loads(ds.attrs.get("settings", "{}"))
    except (TypeError, ValueError):
        return {}
    return out if isinstance(out, dict) else {}


def annotate(ds, stage: str, settings: dict | None = None):
    """Set ``units`` and ``long_name`` of every data variable and coordinate of ``ds`` from the table of
    ``stage`` (in place; returns ``ds``).

    Raises :class:`UnknownVariableError` naming the variable and the file kind for a name without a row, or
    dims / dtype kind other than its row's. Template long names are filled from ``settings`` (default: the
    dataset's ``settings`` JSON attribute).
    """
    kind = file_kind(stage)
    fill = _settings_of(ds) if settings is None else settings
    for name in list(ds.data_vars) + list(ds.coords):
        spec = kind.var(name)
        var = ds[name]
        if tuple(var.dims) != tuple(spec.dims):
            raise UnknownVariableError(f"variable {name!r} of file kind {stage!r}: dims {tuple(var.dims)}; "
                                       f"the schema table says {tuple(spec.dims)}")
        if var.dtype.kind != np.dtype(spec.dtype).kind:
            raise UnknownVariableError(f"variable {name!r} of file kind {stage!r}: dtype {var.dtype}; "
                                       f"the schema table says {spec.dtype}")
        long_name = spec.long_name.format(**fill) if "{" in spec.long_name else spec.long_name
        var.attrs.update(units=spec.units, long_name=long_name)
    return ds


def write_dataset_atomic(ds, path, attrs: dict) -> Path:
    """Write an xarray Dataset to ``path`` via a temporary name; attributes set here, at write time.

    The file kind is the stage of ``attrs['schema_name']`` (``ringshear.<stage>``): every variable's
    units and long_name come from its table (:func:`annotate`), a variable outside it is an error.
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    ds = ds.copy()
    ds.attrs.update(attrs)
    ds.attrs.update(job_usage())
    ds.attrs["complete"] = 1
    stage = str(attrs.get("schema_name", "")).removeprefix("ringshear.")
    annotate(ds, stage)
    encoding = {name: {"zlib": True, "complevel": 1} for name in ds.data_vars}
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def check_file(path, stage: str) -> dict:
    """Check that ``path`` is a complete ringshear file of ``stage`` whose variables are all rows of the
    kind's table (a kind not registered here is refused); return its global attributes."""
    path = Path(path)
    if not path.is_file():
        raise NetCDFSchemaError(f"{path}: file not found")
    try:
        with netCDF4.Dataset(path, "r") as ds:
            attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
            names = list(ds.variables)
    except OSError as exc:
        raise NetCDFSchemaError(f"{path}: not a readable NetCDF file (truncated or corrupt?): {exc}", path,
                                corrupt=True) from exc
    want = f"ringshear.{stage}"
    if attrs.get("schema_name") != want:
        raise NetCDFSchemaError(f"{path}: schema_name is {attrs.get('schema_name')!r}, expected {want!r}")
    if str(attrs.get("schema_version")) != SCHEMA_VERSION:
        raise NetCDFSchemaError(
            f"{path}: schema_version {attrs.get('schema_version')!r}, this code reads {SCHEMA_VERSION!r}")
    if int(attrs.get("complete", 0)) != 1:
        raise NetCDFSchemaError(f"{path}: file is incomplete (the run that wrote it did not finish)", path,
                                corrupt=True)
    if stage not in FILE_KINDS:
        raise NetCDFSchemaError(f"{path}: file kind {stage!r} has no schema table in this process (registered: "
                                f"{', '.join(FILE_KINDS)}; {KIND_REGISTRY_HINT}), so its variables cannot be checked")
    unknown = [n for n in names if n not in FILE_KINDS[stage].names]
    if unknown:
        raise NetCDFSchemaError(f"{path}: variables {unknown} are not in the schema table of file kind "
                                f"{stage!r} (schema_version {SCHEMA_VERSION})")
    return attrs


def open_checked(path, stage: str):
    """xarray.open_dataset after :func:`check_file`."""
    import xarray as xr
    check_file(path, stage)
    return xr.open_dataset(path, engine="netcdf4")
