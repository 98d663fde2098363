"""The ``ringshear`` command line: one scene by hand, and a look inside any ringshear file.

Subcommands (``ringshear --help``, ``ringshear CMD --help``):

* ``run SCENE.yaml -o RUN.nc [--packing PACK.nc] [--threads N] [--resume]``:
  prepare the packing (written to ``RUN.packing.nc`` unless ``--packing``
  names one) and shear it; checkpoints go to ``RUN.nc.checkpoint/``;
  ``--resume`` continues an interrupted run; a summary at the end.
* ``validate FILE.yaml``: a scene, checked as the engine checks it
  (``simcore.scene.load_scene``: schema and cross-field rules, the shear
  run's interval rule included). A workflow config (top-level keys such as
  ``grid``, ``scene_defaults``, ``analysis``) is recognised and pointed to the
  workflow's own check, ``python -m ringshear_workflow validate FILE``: the engine
  knows nothing of the workflow. An empty file, or one that is neither, is
  refused with what was expected.
* ``info FILE.nc``: stage, schema, completeness, scene, provenance,
  snapshots and variables of any ringshear NetCDF file
  (:mod:`simcore.cli_info`).
* ``export-vtk FILE.nc DIR/``: ParaView files (see :mod:`simcore.vtk_export`).

Bad input is a message on stderr naming the file or key and exit status 1
(2 for a wrong command line), never a traceback; outputs are written under
temporary names and renamed when complete. An interrupted ``run`` exits 130
(Ctrl-C) or 143 (SIGTERM); once the engine's loop runs, both stop it cleanly
at its next record with a checkpoint, and ``--resume`` continues from there.
When the reader of the output goes away (``ringshear info FILE | head``), the
command stops quietly with exit status 141 (128 + SIGPIPE, what a shell shows
for a C tool killed by SIGPIPE), so ``set -o pipefail`` still sees that the
output was cut short.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from pathlib import Path

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: the reader of stdout went away


class CLIError(Exception):
    """A user error: printed as one message, exit status 1."""


def _say(*parts) -> None:
    print(*parts, flush=True)


# ---------------------------------------------------------------- run

def _packing_default(out: Path) -> Path:
    stem = out.name[:-3] if out.name.endswith(".nc") else out.name
    return out.with_name(stem + ".packing.nc")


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

    scene = load_scene(args.scene)  # every rule of the run, the interval rule included: nothing is made yet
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


def run_summary(path) -> list[str]:
    import netCDF4
    import numpy as np

    from simcore.energy import energy_balance

    with netCDF4.Dataset(path, "r") as ds:
        ds.set_auto_mask(False)
        rate = float(ds.getncattr("particle_steps_per_second")) if "particle_steps_per_second" in ds.ncattrs() \
            else math.nan
        wall = float(ds.getncattr("wall_seconds")) if "wall_seconds" in ds.ncattrs() else math.nan
        resumed = int(ds.getncattr("resumed")) if "resumed" in ds.ncattrs() else 0
        ov = np.asarray(ds["overlap_max"][:], dtype=float)
        times = np.asarray(ds["time"][:], dtype=float)
        radius = np.asarray(ds["radius"][:], dtype=float)
        W, D, dE, res = energy_balance(ds.variables)
    ov_max = float(ov.max()) if ov.size else math.nan
    lines = [f"summary of {path}:",
             f"  snapshots: {times.size}, t = {times.min():g} .. {times.max():g} s" if times.size else
             "  snapshots: 0",
             f"  particle-steps per second: {rate:.4g} ({wall:.1f} s wall{', resumed part only' if resumed else ''})",
             f"  largest overlap: {ov_max:.4g} m ({ov_max / radius.min():.3g} of the smallest radius)",
             f"  energy balance: W = {W:.4g} J (wall work), D = {D:.4g} J (dissipated), dE = {dE:.4g} J "
             f"(kinetic + potential + elastic); |W - D - dE| / max(|W|, |D|, |dE|) = {res:.3g}"]
    return lines


# ---------------------------------------------------------------- validate

def cmd_validate(args) -> int:
    from simcore.cli_validate import NotAScene, validate_yaml_file

    try:
        _say(validate_yaml_file(Path(args.file)))
    except NotAScene as exc:
        raise CLIError(str(exc)) from None
    return EXIT_OK


# ---------------------------------------------------------------- info

def cmd_info(args) -> int:
    from simcore.cli_info import file_info

    for line in file_info(args.file):
        _say(line)
    return EXIT_OK


# ---------------------------------------------------------------- export-vtk

def _register_analysis_file_kinds() -> None:
    """Register the analysis's file kinds (a fields file is one) where the analysis is installed.

    The command line reads every ringshear file; the engine itself never imports the analysis (layers
    import downward only), so this import by name happens here, at the command line's entry, and only
    for the commands that read analysis files.
    """
    import importlib

    with contextlib.suppress(ImportError):
        importlib.import_module("analysis.schema")


def cmd_export_vtk(args) -> int:
    from simcore import vtk_export

    _register_analysis_file_kinds()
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
    from simcore import cli_validate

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

    v = sub.add_parser("validate", help="check a scene file", description="Check a scene file against its "
                       "schema and rules; exit status 0 when valid, 1 otherwise. A workflow config is "
                       "recognised and refused with the command that checks it: "
                       + cli_validate.CONFIG_VALIDATE_COMMAND.format(path="FILE") + ".")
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


def _stdout_to_devnull() -> None:
    """Point stdout at /dev/null, so that the interpreter's final flush finds no broken pipe."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # stdout without a file descriptor (captured in a test)
        pass


def main(argv=None) -> int:
    """The ``ringshear`` command; returns its exit status (see the module docstring)."""
    try:
        code = _main(argv)
        sys.stdout.flush()  # a reader that went away shows here, not in the interpreter's final flush
        return code
    except BrokenPipeError:  # the reader of stdout went away (`ringshear info FILE | head`): stop quietly
        _stdout_to_devnull()
        return EXIT_BROKEN_PIPE


def _main(argv) -> int:
    from simcore.threads import use_thread_environment

    use_thread_environment()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, message already printed)
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_USAGE
    from simcore.ncio import NetCDFSchemaError
    from simcore.scene import SceneError

    try:
        from simcore.simulator import SimulationError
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
    except BrokenPipeError:  # not a user error: main stops quietly
        raise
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
    except ValueError as exc:  # e.g. a packing that does not belong to the scene
        print(f"ringshear {args.command}: {exc}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
