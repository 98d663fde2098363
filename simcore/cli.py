"""The ``ringshear`` command line: one scene by hand, and a look inside any ringshear file.

Subcommands (``ringshear --help``, ``ringshear CMD --help``):

* ``run SCENE.yaml -o RUN.nc [--packing PACK.nc] [--threads N] [--resume]``:
  prepare the packing (written to ``RUN.packing.nc`` unless ``--packing``
  names one) and shear it; checkpoints go to ``RUN.nc.checkpoint/``;
  ``--resume`` continues an interrupted run; a summary at the end.
* ``validate FILE.yaml``: a scene, or a workflow config (a mapping with
  ``grid:``), checked as the engine and the workflow check it.
* ``info FILE.nc``: stage, schema, completeness, scene, provenance,
  snapshots and variables of any ringshear NetCDF file.
* ``export-vtk FILE.nc DIR/``: ParaView files (see :mod:`simcore.vtk_export`).

Bad input is a message on stderr naming the file or key and exit status 1
(2 for a wrong command line), never a traceback; outputs are written under
temporary names and renamed when complete. An interrupted ``run`` exits 130
(Ctrl-C) or 143 (SIGTERM); once the engine's loop runs, both stop it cleanly
at its next record with a checkpoint, and ``--resume`` continues from there.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
from pathlib import Path

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143


class CLIError(Exception):
    """A user error: printed as one message, exit status 1."""


def _say(*parts) -> None:
    print(*parts, flush=True)


def _repo_root() -> Path:
    return Path(__file__).resolve().parent.parent


# ---------------------------------------------------------------- run

def _packing_default(out: Path) -> Path:
    stem = out.name[:-3] if out.name.endswith(".nc") else out.name
    return out.with_name(stem + ".packing.nc")


def run_interval_errors(scene) -> list[str]:
    """The shear run's rules that the scene schema does not check, as messages (empty: none broken).

    ``run_shear`` refuses a snapshot or energy interval that is not a whole
    multiple of dt, but only after the packing is prepared; ``run`` and
    ``validate`` ask the engine's own rule here first, so a refused run costs
    nothing and leaves nothing behind.
    """
    from simcore.shear import _interval_steps

    errors = []
    for what in ("snapshot_interval", "energy_interval"):
        try:
            _interval_steps(getattr(scene.shear, what), scene.numerics.dt, what)
        except ValueError as exc:
            errors.append(str(exc))
    return errors


class Interrupted(CLIError):
    """A run stopped by a signal; ``code`` is its exit status (130 Ctrl-C, 143 SIGTERM)."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def _is_keyboard_interrupt(exc: BaseException) -> bool:
    """A KeyboardInterrupt, also when numba wrapped it (a Ctrl-C inside a jitted call's Python callback
    surfaces as ``SystemError: ... returned a result with an exception set`` caused by it)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _resume_hint(part: Path, ckpt: Path) -> str:
    if part.exists() and ckpt.exists():
        return f"the checkpoint {ckpt} and the partial file {part} are kept; continue with --resume"
    return "no checkpoint yet, nothing to resume; run again to start afresh"


@contextlib.contextmanager
def _ctrl_c_stops_the_engine():
    """While the engine's loop runs, Ctrl-C (SIGINT) makes the same clean stop as SIGTERM.

    ``run_shear`` installs a SIGTERM handler that stops at the next record with
    a checkpoint at that time. A KeyboardInterrupt instead lands wherever
    Python happens to be, possibly inside numba's callbacks, and loses the work
    since the last periodic checkpoint. So, while the engine's SIGTERM handler
    is installed (one that was not there on entry), SIGINT calls it; before
    that (preparation) Ctrl-C raises KeyboardInterrupt as usual. Yields a list
    that holds True once Ctrl-C came.
    """
    import signal
    import threading

    pressed: list[bool] = []
    if threading.current_thread() is not threading.main_thread():
        yield pressed
        return
    outer = signal.getsignal(signal.SIGTERM)

    def on_sigint(signum, frame):
        engine = signal.getsignal(signal.SIGTERM)
        if engine is outer or not callable(engine):
            raise KeyboardInterrupt
        pressed.append(True)
        engine(signal.SIGTERM, frame)

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        yield pressed
    finally:
        signal.signal(signal.SIGINT, previous)


def cmd_run(args) -> int:
    from simcore import ncio
    from simcore.prepare import prepare_packing
    from simcore.scene import load_scene
    from simcore.shear import CHECKPOINT_NAME, run_shear

    scene = load_scene(args.scene)
    errors = run_interval_errors(scene)
    if errors:
        raise CLIError(f"{args.scene}: " + "; ".join(errors))
    if args.threads is not None:
        if args.threads < 1:
            raise CLIError(f"--threads {args.threads}: allowed: an integer >= 1")
        scene = scene.replace(numerics={"threads": args.threads})
    out = Path(args.output)
    if out.is_dir():
        raise CLIError(f"-o {out}: is a folder; allowed: a file name such as RUN.nc")
    if not out.parent.is_dir():
        raise CLIError(f"-o {out}: folder {out.parent} does not exist")
    part = out.with_name(out.name + ".part")
    ckpt_dir = out.with_name(out.name + ".checkpoint")
    ckpt = ckpt_dir / CHECKPOINT_NAME
    interrupted = part.exists() and ckpt.exists()
    if args.resume:
        if not interrupted:
            raise CLIError(f"--resume: nothing to resume for {out}: needs {part} and {ckpt} "
                           "(left by an interrupted run of the same scene)")
        import numpy as np
        try:
            with np.load(ckpt, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
        except (OSError, ValueError, KeyError) as exc:
            raise CLIError(f"--resume: checkpoint {ckpt} is unreadable: {exc}") from exc
        if meta.get("scene_hash") != scene.hash:
            raise CLIError(f"--resume: checkpoint {ckpt} belongs to another scene (hash {meta.get('scene_hash')}, "
                           f"{args.scene} has {scene.hash}); run without --resume to start afresh")
    elif interrupted:
        raise CLIError(f"{out}: an interrupted run is there ({part}, {ckpt}); "
                       "pass --resume to continue it, or delete them to start afresh")

    if args.packing:
        packing = Path(args.packing)
        ncio.check_file(packing, "packing")
    elif args.resume:
        packing = _packing_default(out)
        ncio.check_file(packing, "packing")
        _say(f"using the packing of the interrupted run: {packing}")
    else:
        packing = None
    if not args.resume and part.exists():
        part.unlink()  # a partial file without checkpoint: start afresh (run_shear would too)
    try:
        with _ctrl_c_stops_the_engine() as ctrl_c:
            if packing is None:
                packing = prepare_packing(scene, _packing_default(out), log=_say)
            path = run_shear(scene, packing, out, checkpoint_dir=ckpt_dir, log=_say,
                             progress_seconds=args.progress_seconds)
    except SystemExit as exc:  # the engine's clean stop on SIGTERM (or Ctrl-C): checkpoint written
        if exc.code != EXIT_TERMINATED:
            raise
        how = "Ctrl-C" if ctrl_c else "SIGTERM"
        raise Interrupted(f"stopped by {how}: {_resume_hint(part, ckpt)}",
                          EXIT_INTERRUPTED if ctrl_c else EXIT_TERMINATED) from None
    except BaseException as exc:
        if _is_keyboard_interrupt(exc):  # Ctrl-C before the engine's loop (preparation)
            raise Interrupted(f"interrupted: {_resume_hint(part, ckpt)}", EXIT_INTERRUPTED) from None
        raise
    for line in run_summary(path):
        _say(line)
    return EXIT_OK


def energy_balance(ds) -> tuple[float, float, float, float]:
    """(W, D, dE, residual) over the run from the energy records; residual = |W - D - dE| / |W|."""
    import numpy as np

    def series(name):
        return np.asarray(ds[name][:], dtype=float)

    e = series("kinetic_energy") + series("potential_energy") + series("elastic_energy")
    w, d = series("wall_work"), series("dissipated_energy")
    if e.size < 2:
        return math.nan, math.nan, math.nan, math.nan
    W, D, dE = w[-1] - w[0], d[-1] - d[0], e[-1] - e[0]
    res = abs(W - D - dE) / abs(W) if W != 0 else math.nan
    return W, D, dE, res


def run_summary(path) -> list[str]:
    import netCDF4
    import numpy as np

    with netCDF4.Dataset(path, "r") as ds:
        ds.set_auto_mask(False)
        rate = float(ds.getncattr("particle_steps_per_second")) if "particle_steps_per_second" in ds.ncattrs() \
            else math.nan
        wall = float(ds.getncattr("wall_seconds")) if "wall_seconds" in ds.ncattrs() else math.nan
        resumed = int(ds.getncattr("resumed")) if "resumed" in ds.ncattrs() else 0
        ov = np.asarray(ds["overlap_max"][:], dtype=float)
        times = np.asarray(ds["time"][:], dtype=float)
        radius = np.asarray(ds["radius"][:], dtype=float)
        W, D, dE, res = energy_balance(ds)
    ov_max = float(ov.max()) if ov.size else math.nan
    lines = [f"summary of {path}:",
             f"  snapshots: {times.size}, t = {times.min():g} .. {times.max():g} s" if times.size else
             "  snapshots: 0",
             f"  particle-steps per second: {rate:.4g} ({wall:.1f} s wall{', resumed part only' if resumed else ''})",
             f"  largest overlap: {ov_max:.4g} m ({ov_max / radius.min():.3g} of the smallest radius)",
             f"  energy balance: W = {W:.4g} J (wall work), D = {D:.4g} J (dissipated), dE = {dE:.4g} J "
             f"(kinetic + potential + elastic); |W - D - dE| / W = {res:.3g}"]
    return lines


# ---------------------------------------------------------------- validate

def cmd_validate(args) -> int:
    import yaml

    from simcore.scene import SceneError, load_scene

    path = Path(args.file)
    if not path.is_file():
        raise CLIError(f"{path}: file not found")
    try:
        data = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise CLIError(f"{path}: not valid YAML: {exc}") from exc
    if isinstance(data, dict) and "grid" in data:
        lib = str(_repo_root() / "workflow" / "lib")
        if lib not in sys.path:
            sys.path.insert(0, lib)
        try:
            from ringshear_workflow import ConfigError, scene_names, validate_config
        except ImportError as exc:
            raise CLIError(f"{path}: looks like a workflow config (has 'grid:') but the workflow library "
                           f"({lib}) cannot be imported: {exc}") from exc
        schema = _repo_root() / "workflow" / "schemas" / "config.schema.yaml"
        try:
            cfg = validate_config(data, schema)
        except (ConfigError, SceneError) as exc:
            raise CLIError(f"{path}: invalid workflow config:\n{exc}") from exc
        names = scene_names(cfg)  # validate_config also applied the shear run's interval rule to every scene
        _say(f"{path}: valid workflow config ({len(names)} scenes)")
        return EXIT_OK
    scene = load_scene(path)
    errors = run_interval_errors(scene)
    if errors:
        raise CLIError(f"{path}: invalid scene: " + "; ".join(errors))
    _say(f"{path}: valid scene {scene.name!r} (hash {scene.hash}; effects on: {' '.join(scene.effects.names_on())})")
    return EXIT_OK


# ---------------------------------------------------------------- info

def _scene_lines(text: str) -> list[str]:
    try:
        s = json.loads(text)
    except (TypeError, ValueError):
        return ["  (scene attribute is not JSON)"]
    g, m, f, sh, nu = (s.get(k, {}) for k in ("geometry", "material", "filling", "shear", "numerics"))
    eff = [k for k, v in s.get("effects", {}).items() if v]
    return [f"scene: {s.get('name')}",
            f"  geometry: R_i = {g.get('R_i')} m, R_s = {g.get('R_s')} m, R_o = {g.get('R_o')} m, "
            f"wedge = {g.get('wedge_angle_deg')} deg",
            f"  material: radius {m.get('radius_min')} .. {m.get('radius_max')} m, density {m.get('density')} "
            f"kg m-3, mu = {m.get('mu')}, k_n = {m.get('k_n')} N m-1",
            "  filling: " + (f"n_mobile = {f.get('n_mobile')}" if f.get("n_mobile") is not None
                             else f"target fill_height = {f.get('fill_height')} m") + f", seed = {f.get('seed')}",
            f"  shear: f_o = {sh.get('f_o')} Hz, duration = {sh.get('duration')} s, snapshots every "
            f"{sh.get('snapshot_interval')} s",
            f"  numerics: dt = {nu.get('dt')} s",
            f"  effects on: {' '.join(eff) if eff else '(none)'}"]


def file_info(path) -> list[str]:
    """Lines describing a ringshear NetCDF file; raises NetCDFSchemaError naming the file."""
    import netCDF4
    import numpy as np

    from simcore import ncio

    path = Path(path)
    if not path.is_file():
        raise ncio.NetCDFSchemaError(f"{path}: file not found")
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise ncio.NetCDFSchemaError(f"{path}: not a readable NetCDF file (truncated or corrupt?): {exc}") from exc
    try:
        ds.set_auto_mask(False)
        attrs = {k: ds.getncattr(k) for k in ds.ncattrs()}
        name = attrs.get("schema_name")
        if not isinstance(name, str) or not name.startswith("ringshear."):
            raise ncio.NetCDFSchemaError(f"{path}: not a ringshear file (schema_name is {name!r})")
        stage = name.split(".", 1)[1]
        complete = int(attrs.get("complete", 0)) == 1
        version = str(attrs.get("schema_version"))
        lines = [f"file: {path}",
                 f"stage: {stage} (schema {name}, version {version}"
                 f"{'' if version == ncio.SCHEMA_VERSION else ', this code reads ' + ncio.SCHEMA_VERSION})",
                 f"complete: {'yes' if complete else 'NO (the run that wrote it did not finish)'}"]
        if "scene" in attrs:
            lines += _scene_lines(attrs["scene"])
            if "scene_hash" in attrs:
                lines.append(f"  scene hash: {attrs['scene_hash']}")
        try:
            inputs = json.loads(attrs.get("inputs", "{}") or "{}")
        except ValueError:
            inputs = attrs.get("inputs")
        lines += ["provenance:",
                  f"  code version: {attrs.get('code_version', '?')}",
                  f"  created: {attrs.get('created', '?')}",
                  f"  config hash: {attrs.get('config_hash') or '(none: run outside the workflow)'}"]
        if isinstance(inputs, dict):
            lines.append("  inputs:" + ("" if inputs else " (none)"))
            lines += [f"    {p} sha256 {h[:16]}" for p, h in inputs.items()]
        else:
            lines.append(f"  inputs: {inputs}")
        if "package_versions" in attrs:
            lines.append(f"  packages: {attrs['package_versions']}")
        for key in ("n_mobile", "n_glued", "fill_height", "dt", "omega_o", "effects_on", "wall_seconds",
                    "particle_steps_per_second", "resumed", "window_start", "window_end", "n_snapshots"):
            if key in attrs:
                lines.append(f"  {key}: {attrs[key]}")
        if "time" in ds.variables and ds["time"].dimensions == ("time",):
            t = np.asarray(ds["time"][:], dtype=float)
            lines.append(f"snapshots: {t.size}" + (f", t = {t.min():g} .. {t.max():g} s" if t.size else ""))
        if "energy_time" in ds.variables:
            te = np.asarray(ds["energy_time"][:], dtype=float)
            lines.append(f"energy records: {te.size}" + (f", t = {te.min():g} .. {te.max():g} s" if te.size else ""))
        dims = ", ".join(f"{d} = {len(v)}{' (unlimited)' if v.isunlimited() else ''}" for d, v in ds.dimensions.items())
        lines += [f"dimensions: {dims}", "variables:"]
        width = max((len(v) for v in ds.variables), default=0)
        for vname, var in ds.variables.items():
            units = var.getncattr("units") if "units" in var.ncattrs() else "-"
            lines.append(f"  {vname:<{width}}  ({', '.join(var.dimensions)})  [{units}]  {var.dtype}")
    except ncio.NetCDFSchemaError:
        raise
    except (RuntimeError, OSError, ValueError, KeyError, IndexError) as exc:
        raise ncio.NetCDFSchemaError(f"{path}: cannot be read (truncated or corrupt?): {exc}") from exc
    finally:
        ds.close()
    return lines


def cmd_info(args) -> int:
    for line in file_info(args.file):
        _say(line)
    return EXIT_OK


# ---------------------------------------------------------------- export-vtk

def cmd_export_vtk(args) -> int:
    from simcore import vtk_export

    stage = vtk_export.file_stage(args.file)
    if stage == "fields":
        if args.every is not None or args.time:
            raise CLIError(f"{args.file}: --every/--time select snapshots; a fields file has none")
        vtk_export.export_fields(args.file, args.out_dir, revolve=args.revolve or 0, log=_say)
    elif stage in vtk_export.PARTICLE_STAGES:
        if args.revolve:
            raise CLIError(f"{args.file}: --revolve applies to fields files only (this is a {stage} file)")
        vtk_export.export_particles(args.file, args.out_dir, every=args.every, times=args.time, log=_say)
    else:
        raise CLIError(f"{args.file}: stage {stage!r}: allowed: a shear, packing or fields file")
    return EXIT_OK


# ---------------------------------------------------------------- main

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ringshear", description="DEM of the split-bottom ring shear cell: run one "
                                "scene, validate inputs, inspect and export result files.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    r = sub.add_parser("run", help="prepare and shear one scene", description="Prepare the packing (unless "
                       "--packing is given; it is written to RUN.packing.nc) and shear it; checkpoints go to "
                       "RUN.nc.checkpoint/, a summary is printed at the end.")
    r.add_argument("scene", metavar="SCENE.yaml")
    r.add_argument("-o", "--output", metavar="RUN.nc", required=True, help="shear-run file to write")
    r.add_argument("--packing", metavar="PACK.nc", help="use this packing instead of preparing one")
    r.add_argument("--threads", type=int, help="threads of the step kernel (overrides numerics.threads)")
    r.add_argument("--resume", action="store_true", help="continue an interrupted run from its checkpoint")
    r.add_argument("--progress-seconds", type=float, default=30.0, metavar="S",
                   help="wall seconds between progress lines (default 30)")
    r.set_defaults(func=cmd_run)

    v = sub.add_parser("validate", help="check a scene or workflow config", description="Check a scene file, "
                       "or a workflow config (a mapping with 'grid:'), against its schema and rules; "
                       "exit status 0 when valid, 1 otherwise.")
    v.add_argument("file", metavar="FILE.yaml")
    v.set_defaults(func=cmd_validate)

    i = sub.add_parser("info", help="describe a ringshear NetCDF file", description="Stage, schema version, "
                       "completeness, scene, provenance, snapshots and variables of a ringshear file.")
    i.add_argument("file", metavar="FILE.nc")
    i.set_defaults(func=cmd_info)

    e = sub.add_parser("export-vtk", help="write ParaView (VTK) files", description="Particles of a shear or "
                       "packing file: one .vtu per snapshot + a .pvd time series. Fields file: the (r, z) grid "
                       "as one structured-grid .vts (revolved over the wedge with --revolve N).")
    e.add_argument("file", metavar="FILE.nc")
    e.add_argument("out_dir", metavar="DIR")
    sel = e.add_mutually_exclusive_group()
    sel.add_argument("--every", type=int, metavar="K", help="every K-th snapshot")
    sel.add_argument("--time", type=float, nargs="+", metavar="T", help="the snapshots nearest to these times (s)")
    e.add_argument("--revolve", type=int, metavar="N", help="fields: sweep the grid over the wedge in N steps")
    e.set_defaults(func=cmd_export_vtk)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, message already printed)
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_USAGE
    from simcore.ncio import NetCDFSchemaError
    from simcore.scene import SceneError

    try:
        from simcore.step import SimulationError
    except ImportError:  # pragma: no cover
        SimulationError = RuntimeError
    try:
        from simcore.vtk_export import ExportError
    except ImportError as exc:  # meshio missing
        ExportError = CLIError
        if args.command == "export-vtk":
            print(f"ringshear export-vtk: needs the meshio package ({exc}); pip install -r requirements.txt",
                  file=sys.stderr)
            return EXIT_ERROR
    try:
        return args.func(args)
    except Interrupted as exc:
        print(f"ringshear {args.command}: {exc}", file=sys.stderr)
        return exc.code
    except (CLIError, SceneError, NetCDFSchemaError, ExportError, SimulationError) as exc:
        print(f"ringshear {args.command}: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except (KeyboardInterrupt, SystemError) as exc:  # run's interruptions are handled (and hinted) in cmd_run
        if not _is_keyboard_interrupt(exc):
            raise
        print(f"ringshear {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:
        print(f"ringshear {args.command}: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except ValueError as exc:  # e.g. scene intervals that are not multiples of dt
        print(f"ringshear {args.command}: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
