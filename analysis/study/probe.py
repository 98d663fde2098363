"""A short probe of the shearing step on the machine that plans: the cost model's throughput measured here.

Contract: ``probe_rates(threads, steps, repeats, cache)`` times ``simcore.simulator.Simulator.run`` on the probe
packing (PROBE_SCENE: a settled, periodic 15° wedge of 5 390 particles of the default material, H ≈ 30 mm; prepared
once per machine into ``cache``, about a minute on 2 cores, then read back) for μ = 0.4 (friction and rotations
compiled in) and μ = 0 (the frictionless kernel), with each thread count of ``threads``, and returns
{(frictional, threads): particle-steps/s}, the median of ``repeats`` timings after a warm-up. It needs the
engine's kernels compiled (from numba's cache: about 2 s per kernel set; cold, about a minute).

The step's cost per particle-step stays within ±7 % of its median from 5 400 to 32 300 particles (bench_engine.py
--sizes, docs/performance.md); at 64 700 it was 1.5–1.7× the median on one of the two machines measured and
within ±4 % on the other, and nothing was measured in between. A scene of tens of thousands of particles is
therefore predicted from the probe's rate within −10 % / +50 % of its time (PROBE_SIZE_ERROR), the host's
load during the run aside. ``scene_wall(scene, rates, threads)`` is the calibrated prediction of one scene: its
settling and shearing steps at the probe's rate for its friction and thread count (the snapshots' and the job's
fixed costs, minutes at most, are left out). ``probe_lines`` prints both. The committed cost model
(analysis.study.fit) is μ-blind and was measured on one machine at one thread; the probe measures the host at
hand, both kernels and the thread count the config asks for.
"""
from __future__ import annotations

import statistics
import time
from pathlib import Path

#: the probe packing: bench_engine.py's 15-degree wedge (its quick case)
PROBE_SCENE = {"name": "probe_wedge15", "filling": {"n_mobile": 5000, "seed": 3},
               "geometry": {"R_i": 0.0314, "wedge_angle_deg": 15.0},
               "preparation": {"max_time": 1.5, "skin": 0.35}}
PROBE_CACHE = Path("results") / "probe"
PROBE_STEPS, PROBE_REPEATS = 300, 3
#: relative error (low, high) of a scene's time predicted from the probe's rate (the cost per particle-step
#: against N, above)
PROBE_SIZE_ERROR = (-0.10, 0.50)


def probe_packing(cache: Path = PROBE_CACHE, log=print) -> Path:
    """The probe packing's file in folder ``cache``, named by the probe scene's hash (a changed scene or default
    material gets a packing of its own), prepared when it is not there yet (written whole or not at all)."""
    from simcore.prepare import prepare_packing
    from simcore.scene import load_scene

    scene = load_scene(PROBE_SCENE)
    cache = Path(cache) / f"packing_{scene.name}_{scene.hash[:16]}.nc"
    if not cache.exists():
        cache.parent.mkdir(parents=True, exist_ok=True)
        log(f"probe: preparing its packing once on this machine ({cache}, about a minute)")
        prepare_packing(scene, cache, log=lambda m: None)
    return cache


def probe_rates(threads=(1, 2), steps: int = PROBE_STEPS, repeats: int = PROBE_REPEATS,
                cache: Path = PROBE_CACHE, log=print) -> dict[tuple[bool, int], float]:
    """{(frictional, threads): median particle-steps/s} of the step on the probe packing (module docstring)."""
    from simcore.prepare import load_packing
    from simcore.scene import load_scene
    from simcore.simulator import Simulator
    from simcore.threads import use_thread_environment

    use_thread_environment()
    path = probe_packing(cache, log)
    out = {}
    for frictional in (True, False):
        scene = load_scene({**PROBE_SCENE, "material": {"mu": 0.4 if frictional else 0.0}})
        for n_threads in threads:
            state, _ = load_packing(path)
            sim = Simulator(scene, state, threads=n_threads)
            sim.run(50)                                       # warm-up: compiled kernels loaded, lists built
            rates = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                sim.run(steps)
                rates.append(steps * state.n / (time.perf_counter() - t0))
            out[(frictional, int(n_threads))] = float(statistics.median(rates))
    return out


def scene_steps(scene) -> tuple[float, float]:
    """(settling, shearing) particle-steps of a Scene: its particles (mobile and glued, as the probe counts them)
    times the preparation's maximum settling time over its settling dt, and times its shearing duration over dt."""
    from simcore.prepare import initial_state

    state, _ = initial_state(scene)
    dt = scene.numerics.dt
    settle = state.n * scene.preparation.max_time / (dt * scene.preparation.dt_factor)
    return settle, state.n * scene.shear.duration / dt


def scene_wall(scene, rates: dict, threads: int = 1) -> dict[str, float]:
    """The calibrated wall time of a scene's settling and shearing at the probe's rate for its friction (μ > 0)
    and ``threads``, in s: {'settle': .., 'shear': .., 'rate': particle-steps/s, 'error': relative}. Settling is
    at most its ``max_time`` (an upper bound: a packing that settles earlier stops earlier). A thread count the
    probe did not time is predicted at its single-thread rate (no speed-up assumed)."""
    frictional = scene.material.mu > 0
    rate = rates.get((frictional, int(threads))) or rates[(frictional, 1)]
    settle, shear = scene_steps(scene)
    return {"settle": settle / rate, "shear": shear / rate, "rate": rate, "error": PROBE_SIZE_ERROR}


def probe_lines(rates: dict, scenes: dict, threads: int = 1) -> list[str]:
    """The probe's rates and, per scene (name -> Scene, run on ``threads``), the calibrated prediction."""
    import os

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = ["probe of the step on this machine (load average {:.2f}): ".format(load) + ", ".join(
        f"{'μ = 0.4' if f else 'μ = 0'}, {t} thread{'s' if t > 1 else ''}: {r:.3g} particle-steps/s"
        for (f, t), r in sorted(rates.items(), key=lambda kv: (not kv[0][0], kv[0][1])))]
    for name, scene in scenes.items():
        w = scene_wall(scene, rates, threads)
        lo, hi = w["error"]
        lines.append(f"  {name}: settling ≤ {w['settle'] / 60:.0f} min, shearing {w['shear'] / 60:.0f} min "
                     f"({lo * 100:+.0f} % / {hi * 100:+.0f} %) at {w['rate']:.3g} particle-steps/s")
    return lines


__all__ = ["PROBE_CACHE", "PROBE_SCENE", "PROBE_SIZE_ERROR", "probe_lines", "probe_packing", "probe_rates",
           "scene_steps", "scene_wall"]
