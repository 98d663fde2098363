"""Does the step slow down as the shear band mixes the particles' memory order?

Usage:  .venv/bin/python benchmarks/bench_mixing.py [--turns 0.3] [--steps 1000] [--repeats 5] [--threads 1]
                                                     [--continue-turns 0.1]

Prepares (once, cached under benchmarks/results/) a settled 30-degree wedge of the reproduction campaign's
deepest reference height (H = 0.038 m, R_i = 0.016 m: about 14 000 mobile particles plus the glued ones,
about 3 MB of particle data: more than this machine's L2 cache), shears it at f_o = 0.1 s-1 for ``--turns``
of the outer wall (0.3 turns = 3 s: the band has mixed; cached too), and times the step (mu = 0.4) on

- ``fresh``: the packing as prepared (mobile particles sorted by cell, simcore.neighbours.spatial_order);
- ``sheared``: the sheared state in the order the run keeps (particle id order = the prepared order);
- ``sheared, re-sorted``: the sheared state with its mobile particles sorted by cell again (what a
  reordering at neighbour-list rebuilds would give).

The three are timed in turns (fresh, sheared, re-sorted, fresh, ...) so that a drift of the machine's speed
falls on all of them; medians over the repeats, and the ratios to fresh. The timings run with the engine's
reordering off (numerics.reorder_every = 0), so each state keeps the order it is given. ``--continue-turns``
then shears the mixed state further with the reordering off and on (its default: every 20 rebuilds) and
compares the wall times: what the reordering buys a run. Each timing starts a new Simulator
(its contact springs start at zero), the same for all three. The load average is printed beside them.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

from bench_engine import packing  # noqa: E402  (prepares once, cached under benchmarks/results/)
from simcore.neighbours import spatial_order  # noqa: E402
from simcore.prepare import load_packing  # noqa: E402
from simcore.scene import load_scene  # noqa: E402
from simcore.simulator import Simulator, State  # noqa: E402

SCENE = {"name": "bench_mixing_wedge30", "filling": {"fill_height": 0.038, "seed": 1},
         "geometry": {"R_i": 0.016, "wedge_angle_deg": 30.0}, "material": {"mu": 0.4},
         "preparation": {"max_time": 0.6, "dt_factor": 1.0, "skin": 0.35},
         "shear": {"f_o": 0.1}, "numerics": {"dt": 2.0e-5, "reorder_every": 0}}   # timings: the order as given


def sheared_state(state: State, turns: float, threads: int) -> State:
    """``state`` sheared at the scene's f_o for ``turns`` of the outer wall (cached as .npz beside the packing)."""
    path = RESULTS / f"sheared_{SCENE['name']}_{turns:g}turns.npz"
    if path.exists():
        d = np.load(path)
        return State(pos=d["pos"], vel=d["vel"], spin=d["spin"], radius=d["radius"], mass=d["mass"],
                     glued=d["glued"], n_mobile=int(d["n_mobile"]), glued_ref=d["glued_ref"],
                     glued_turns=d["glued_turns"], time=float(d["time"]))
    scene = load_scene(SCENE)
    sim = Simulator(scene, state, threads=threads)
    steps = int(round(turns / scene.shear.f_o / scene.numerics.dt))
    t0 = time.perf_counter()
    done = 0
    while done < steps:
        n = min(20000, steps - done)
        sim.run(n)
        done += n
        print(f"  shearing: {done}/{steps} steps, {time.perf_counter() - t0:.0f} s", flush=True)
    s = sim.state
    tmp = path.with_name(path.name + ".part.npz")
    np.savez(tmp, pos=s.pos, vel=s.vel, spin=s.spin, radius=s.radius, mass=s.mass, glued=s.glued,
             n_mobile=s.n_mobile, glued_ref=s.glued_ref, glued_turns=s.glued_turns, time=s.time)
    tmp.replace(path)
    return s


def resorted(state: State, cell: float) -> State:
    """The mobile particles sorted by cell (the prepared order's rule), the glued ones unchanged."""
    order = spatial_order(state.pos[:state.n_mobile], cell)
    perm = np.concatenate([order, np.arange(state.n_mobile, state.n)])
    return State(pos=state.pos[perm], vel=state.vel[perm], spin=state.spin[perm], radius=state.radius[perm],
                 mass=state.mass[perm], glued=state.glued[perm], n_mobile=state.n_mobile,
                 glued_ref=state.glued_ref.copy(), glued_turns=state.glued_turns.copy(), time=state.time)


def copy_state(s: State) -> State:
    return State(pos=s.pos.copy(), vel=s.vel.copy(), spin=s.spin.copy(), radius=s.radius.copy(), mass=s.mass.copy(),
                 glued=s.glued.copy(), n_mobile=s.n_mobile, glued_ref=s.glued_ref.copy(),
                 glued_turns=s.glued_turns.copy(), time=s.time)


def time_once(scene, state: State, steps: int, threads: int) -> float:
    sim = Simulator(scene, copy_state(state), threads=threads)
    sim.run(200)
    t0 = time.perf_counter()
    sim.run(steps)
    return steps * state.n / (time.perf_counter() - t0)


def continued_runs(state: State, turns: float, threads: int) -> dict:
    """Wall seconds of shearing ``state`` (the mixed band) ``turns`` further, without and with the engine's
    reordering at rebuilds (numerics.reorder_every = 0 and its default), in turns, the same steps."""
    from simcore.neighbours import remap_half_list

    # compile (or load from numba's cache) the renaming before any timing
    remap_half_list(np.array([0, 1, 1]), np.array([1]), np.array([0], np.int8), np.zeros((1, 3)), np.array([1, 0]),
                    0.5)
    out = {}
    for label, every in (("reorder on (default)", None), ("reorder off", 0)):
        num = dict(SCENE["numerics"])
        if every is None:
            num.pop("reorder_every")
        scene = load_scene({**SCENE, "numerics": num})
        sim = Simulator(scene, copy_state(state), threads=threads)
        steps = int(round(turns / scene.shear.f_o / scene.numerics.dt))
        t0 = time.perf_counter()
        sim.run(steps)
        out[label] = (time.perf_counter() - t0, steps * state.n, sim.rebuilds, scene.numerics.reorder_every)
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--turns", type=float, default=0.3, help="turns of the outer wall before timing")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--continue-turns", type=float, default=0.0,
                    help="also shear the mixed state this many turns further with and without the engine's "
                         "reordering, and compare the wall times")
    args = ap.parse_args(argv)
    fresh, _ = load_packing(packing(SCENE))
    sheared = sheared_state(copy_state(fresh), args.turns, threads=2)
    scene = load_scene(SCENE)
    cases = {"fresh": fresh, "sheared": sheared,
             "sheared, re-sorted": resorted(sheared, 2.0 * scene.material.radius_max)}
    load0 = os.getloadavg()[0]
    rates: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(args.repeats):
        for name, st in cases.items():
            rates[name].append(time_once(scene, st, args.steps, args.threads))
    load1 = os.getloadavg()[0]
    base = float(np.median(rates["fresh"]))
    print(f"\nstep on a band mixed by {args.turns:g} turns at f_o = {scene.shear.f_o:g} s-1 (N = {fresh.n}, "
          f"mu = 0.4, {args.threads} thread(s), medians of {args.repeats} x {args.steps} steps, load average "
          f"{load0:.2f} -> {load1:.2f} on {os.cpu_count()} cores)")
    print(f"{'state':<20} {'particle-steps/s':>17} {'ns per particle-step':>21} {'vs fresh':>9}")
    for name, r in rates.items():
        m = float(np.median(r))
        print(f"{name:<20} {m:>17.4g} {1e9 / m:>21.1f} {m / base:>9.3f}")
    if args.continue_turns > 0:
        load0 = os.getloadavg()[0]
        res = continued_runs(sheared, args.continue_turns, args.threads)
        print(f"\nthe mixed state sheared {args.continue_turns:g} turns further ({args.threads} thread(s), "
              f"load average {load0:.2f} -> {os.getloadavg()[0]:.2f})")
        off = res["reorder off"][0]
        for label, (wall, psteps, rebuilds, every) in sorted(res.items(), reverse=True):
            print(f"{label:<22} every {every:>3} rebuilds: {wall:7.1f} s, {psteps / wall:.4g} particle-steps/s, "
                  f"{rebuilds} rebuilds, {off / wall:.3f}x of off")


if __name__ == "__main__":
    main()
