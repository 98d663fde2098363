"""The shearing run: from a packing to a snapshot file, with checkpoints and progress.

Contract: ``run_shear(scene, packing_path, out_path, checkpoint_dir)`` shears
the packing for ``shear.duration`` seconds at f_o and writes a
``ringshear.shear`` NetCDF (``simcore.ncio``): a snapshot every
``snapshot_interval`` (the first at t = 0), an energy record every
``energy_interval``. The file is written as ``OUT.part`` and renamed when
complete. Every ``checkpoint_interval`` of simulated time the full simulator
state goes to ``checkpoint_dir/checkpoint.npz`` (atomically, after the
snapshot file is synced). A run started again with a checkpoint and the
partial file present resumes from the checkpoint and gives the same file as
an uninterrupted run (bitwise, on any number of threads). A log line every
``progress_seconds`` of wall time reports simulated time, ETA, kinetic
energy, largest overlap, contacts and particle-steps per second.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import signal
import time
from pathlib import Path

import netCDF4
import numpy as np

from simcore import ncio
from simcore.prepare import load_packing
from simcore.scene import Scene, shear_steps
from simcore.simulator import SimulationError, Simulator

CHECKPOINT_NAME = "checkpoint.npz"


def _in_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def save_checkpoint(sim: Simulator, folder: Path, meta: dict) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / CHECKPOINT_NAME
    tmp = folder / (CHECKPOINT_NAME + ".tmp.npz")
    np.savez(tmp, meta=np.array(json.dumps(meta)), **sim.checkpoint_arrays())
    os.replace(tmp, path)
    return path


def save_failure_state(sim: Simulator, folder: Path) -> Path:
    """All simulator arrays at the moment of a failure (numpy .npz), for inspection."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "failure_state.npz"
    np.savez(path, **sim.checkpoint_arrays())
    return path


def _truncate_records(path: Path, n_snap: int, n_energy: int) -> None:
    """Drop records written after the checkpoint: copy the first records into a fresh file."""
    tmp = path.with_name(path.name + ".trunc")
    with netCDF4.Dataset(path) as src, netCDF4.Dataset(tmp, "w", format="NETCDF4") as dst:
        for name, dim in src.dimensions.items():
            dst.createDimension(name, None if dim.isunlimited() else len(dim))
        dst.setncatts({k: src.getncattr(k) for k in src.ncattrs()})
        for name, var in src.variables.items():
            out = dst.createVariable(name, var.dtype, var.dimensions, zlib=True, complevel=1)
            out.setncatts({k: var.getncattr(k) for k in var.ncattrs()})
            if var.dimensions and var.dimensions[0] == "time":
                if n_snap:
                    out[:n_snap] = var[:n_snap]
            elif var.dimensions and var.dimensions[0] == "energy_time":
                if n_energy:
                    out[:n_energy] = var[:n_energy]
            else:
                out[:] = var[:]
    os.replace(tmp, path)


#: the packing's settling record, carried into the shear file (and on into the fields) as packing_<name>
PACKING_RECORD = ("settled", "settle_time", "ke_to_elastic")


def packing_record(pack_attrs: dict) -> dict:
    """``packing_settled`` (1 if the settling met its criterion E_kin < preparation.ke_ratio E_el before
    preparation.max_time, 0 if it stopped at max_time, -1 unknown), ``packing_settle_time`` (s) and
    ``packing_ke_to_elastic`` (1) of a packing's attributes."""
    return {"packing_settled": int(pack_attrs.get("settled", -1)),
            "packing_settle_time": float(pack_attrs.get("settle_time", math.nan)),
            "packing_ke_to_elastic": float(pack_attrs.get("ke_to_elastic", math.nan))}


def run_shear(scene: Scene, packing_path, out_path, checkpoint_dir=None, log=print, progress_seconds=30.0,
              config_hash: str = "", stop_after_steps: int | None = None) -> Path:
    """Shear a packing; see the module docstring. ``stop_after_steps`` (tests) simulates a kill.

    A scene whose snapshot or energy interval is not a whole number of steps (one loaded with
    ``unfitted_intervals=True``) is refused with a SceneError before anything is read or written.
    """
    out_path = Path(out_path)
    ckpt_dir = Path(checkpoint_dir) if checkpoint_dir else out_path.with_name(out_path.name + ".checkpoint")
    sh, dt = scene.shear, scene.numerics.dt
    steps = shear_steps(scene)
    n_total, every_snap, every_energy, every_ckpt = steps.total, steps.snapshot, steps.energy, steps.checkpoint

    state, pack_attrs = load_packing(packing_path, scene)
    sim = Simulator(scene, state)
    static = {"id": np.arange(state.n, dtype=np.int32), "radius": state.radius, "mass": state.mass,
              "glued": state.glued}
    attrs = ncio.provenance_attrs("shear", scene.to_json(), inputs=[packing_path], config_hash=config_hash)
    attrs.update({"fill_height": float(pack_attrs.get("fill_height", math.nan)),
                  **packing_record(pack_attrs),
                  "n_mobile": state.n_mobile, "n_glued": state.n_glued, "dt": dt,
                  "omega_o": sh.omega_o, "effects_on": " ".join(scene.effects.names_on())})
    effects_on = set(scene.effects.names_on())
    part = out_path.with_name(out_path.name + ".part")
    ckpt = ckpt_dir / CHECKPOINT_NAME
    resumed = False
    if ckpt.exists() and part.exists():
        try:
            data = dict(np.load(ckpt, allow_pickle=False))
            meta = json.loads(str(data.pop("meta")))
            if meta.get("scene_hash") != scene.hash:
                raise ValueError("the checkpoint belongs to another scene")
            _truncate_records(part, meta["n_snapshots"], meta["n_energy"])
            sim.restore(data)
            writer = ncio.SnapshotWriter(out_path, "shear", static, attrs, effects_on, resume_from=part)
            resumed = True
            log(f"resuming {scene.name} from checkpoint at t = {state.time:.4g} s (step {sim.step_count})")
        except (OSError, RuntimeError, ValueError, KeyError) as exc:
            # a partial file damaged by a hard kill, or a foreign checkpoint: start again from the packing
            log(f"cannot resume from {ckpt} and {part} ({exc}); starting afresh")
            state, _ = load_packing(packing_path, scene)
            sim = Simulator(scene, state)
    if not resumed:
        if ckpt_dir.exists():
            shutil.rmtree(ckpt_dir)
        writer = ncio.SnapshotWriter(out_path, "shear", static, attrs, effects_on)
        writer.append_snapshot(sim.snapshot_record())
        writer.append_energy(sim.energy_record())
    wall0 = time.perf_counter()
    steps0 = sim.step_count
    last_log = wall0
    # a scheduler's SIGTERM (time limit, preemption): stop at the next record, checkpoint, exit cleanly
    terminated = []
    previous = signal.signal(signal.SIGTERM, lambda *_: terminated.append(True)) \
        if _in_main_thread() else None
    try:
        while sim.step_count < n_total:
            if terminated:
                writer.sync()
                save_checkpoint(sim, ckpt_dir, {"scene_hash": scene.hash, "n_snapshots": writer.n_snapshots,
                                                "n_energy": writer.n_energy})
                writer.ds.close()
                log(f"SIGTERM at t = {state.time:.4g} s: checkpoint written to {ckpt_dir}; "
                    "run again (or let the scheduler retry) to resume")
                raise SystemExit(143)
            s = sim.step_count
            nxt = min(n_total, (s // every_energy + 1) * every_energy, (s // every_snap + 1) * every_snap)
            if stop_after_steps is not None:
                if s >= stop_after_steps:
                    writer.ds.close()
                    raise KeyboardInterrupt(f"stopped after {s} steps (test)")
                nxt = min(nxt, stop_after_steps)
            sim.run(nxt - s)
            s = sim.step_count
            if s % every_energy == 0:
                writer.append_energy(sim.energy_record())
            if s % every_snap == 0:
                writer.append_snapshot(sim.snapshot_record())
            if s % every_ckpt == 0 and s < n_total:
                writer.sync()
                save_checkpoint(sim, ckpt_dir, {"scene_hash": scene.hash, "n_snapshots": writer.n_snapshots,
                                                "n_energy": writer.n_energy})
            now = time.perf_counter()
            if now - last_log > progress_seconds:
                last_log = now
                rate = (s - steps0) / (now - wall0)
                eta = (n_total - s) / rate if rate > 0 else math.inf
                ke, _ = sim.kinetic_potential()
                _, overlap_max, n_contacts = sim.contact_state()  # one pass for both
                log(f"shear {scene.name}: t = {state.time:.3f} of {sh.duration:g} s ({100 * s / n_total:.1f} %), "
                    f"ETA {eta / 60:.1f} min, E_kin = {ke:.3g} J, overlap max = {overlap_max:.3g} m, "
                    f"contacts {n_contacts}, {rate * state.n:.3g} particle-steps/s")
        wall = time.perf_counter() - wall0
        rate = (sim.step_count - steps0) * state.n / wall if wall > 0 else math.nan
        path = writer.close({"wall_seconds": wall, "particle_steps_per_second": rate,
                             "neighbour_rebuilds": sim.rebuilds, "resumed": int(resumed)})
    except (KeyboardInterrupt, SystemExit):
        raise
    except SimulationError as exc:
        # keep nothing half-written; keep the failed state for inspection
        writer.abort()
        dump = save_failure_state(sim, ckpt_dir)
        raise SimulationError(f"{exc} The state at failure is in {dump}.", exc.step, exc.particle) from exc
    except BaseException:
        writer.abort()
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    if (ckpt_dir / CHECKPOINT_NAME).exists():
        shutil.rmtree(ckpt_dir)
    log(f"shear run written: {path} ({wall:.1f} s wall, {rate:.3g} particle-steps/s)")
    return path
