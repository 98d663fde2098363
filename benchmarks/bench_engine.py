"""Engine throughput benchmark: particle-steps per second of the shearing step.

Usage:  .venv/bin/python benchmarks/bench_engine.py [--steps 2000] [--repeats 5] [--sizes] [--phases]
        .venv/bin/python benchmarks/bench_engine.py --quick   (one case, for side-by-side checks)

Prepares (once, cached under benchmarks/results/) a settled packing of the
paper's size - 34 519 mobile particles in the quarter ring (the original
run's count) plus the glued wall particles - and times the shearing step on
it for mu = 0.4 (friction + rotation compiled in) and mu = 0 (frictionless
kernel), with 1 and 2 threads. ``--sizes`` adds the cost per particle-step
for N from about 5 400 up to the paper's largest 64 000: one settled 15-degree
wedge (periodic in phi) copied 1, 2, 3, 6 and 12 times around the axis into a
15 ... 180-degree wedge, so height, composition and local structure are the
same at every N and the copies join exactly at their seams. Also prints the compile
time cold and from numba's cache, and the peak memory. Medians over repeats;
the machine's load average is printed with the table.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

from simcore.threads import use_thread_environment  # noqa: E402

use_thread_environment()  # the engine's thread environment, as in every job (simcore.threads)

from simcore.geometry import rotated_about_z  # noqa: E402
from simcore.prepare import load_packing, prepare_packing  # noqa: E402
from simcore.scene import load_scene  # noqa: E402
from simcore.simulator import Simulator  # noqa: E402

PAPER_SCENE = {"name": "bench_paper", "filling": {"n_mobile": 34519, "seed": 1},
               "preparation": {"max_time": 1.5, "skin": 0.35}, "numerics": {"threads": 2}}  # skin: the wedge rule
# a 15-degree wedge of about the paper's height (R_i = 0.0314 m: the narrowest wedge the seam allows at R_i)
WEDGE_SCENE = {"name": "bench_wedge15", "filling": {"n_mobile": 5000, "seed": 3},
               "geometry": {"R_i": 0.0314, "wedge_angle_deg": 15.0},
               "preparation": {"max_time": 1.5, "skin": 0.35}, "numerics": {"threads": 2}}  # skin: the wedge rule
SIZE_COPIES = (1, 2, 3, 6, 12)


def packing(scene_dict: dict) -> Path:
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"packing_{scene_dict['name']}.nc"
    if not path.exists():
        t0 = time.perf_counter()
        prepare_packing(load_scene(scene_dict), path, log=lambda m: print("  " + m, flush=True))
        print(f"  prepared {path.name} in {time.perf_counter() - t0:.0f} s", flush=True)
    return path


def replicated_state(state, copies: int, wedge: float):
    """A packing periodic in a wedge of ``wedge`` rad, copied ``copies`` times around the z axis: a packing
    periodic in ``copies * wedge``, whose copies meet exactly as the original met its own images at the seam
    (mobile particles of all copies first, then the glued ones)."""
    from simcore.simulator import State

    blocks = (slice(0, state.n_mobile), slice(state.n_mobile, state.n))
    angles = [c * wedge for c in range(copies)]

    def stack(a, vector):
        if a.shape[0] == 0:
            return a.copy()
        return np.concatenate([rotated_about_z(a[b], t) if vector else a[b] for b in blocks for t in angles])

    return State(pos=stack(state.pos, True), vel=stack(state.vel, True), spin=stack(state.spin, True),
                 radius=stack(state.radius, False), mass=stack(state.mass, False), glued=stack(state.glued, False),
                 n_mobile=state.n_mobile * copies,
                 glued_ref=np.concatenate([rotated_about_z(state.glued_ref, t) for t in angles]),
                 glued_turns=np.zeros(state.n_glued * copies, np.int64))


def median_rate(sim, steps: int, repeats: int) -> float:
    """Median particle-steps per second of sim.run(steps) over repeats, after a 200-step warm-up."""
    sim.run(200)
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.run(steps)
        rates.append(steps * sim.state.n / (time.perf_counter() - t0))
    return float(np.median(rates))


def throughput(scene, state, threads: int, steps: int, repeats: int) -> tuple[float, dict]:
    """Median particle-steps per second of Simulator.run(steps) over repeats (after a warm-up)."""
    sim = Simulator(scene, state, threads=threads)
    rate = median_rate(sim, steps, repeats)
    info = {"contacts_per_particle": 2.0 * sim.n_contacts() / max(state.n, 1), "rebuilds": sim.rebuilds,
            "list_entries_per_particle": sim.nbr.size / max(state.n, 1)}
    return rate, info


def phase_times(scene, state, steps: int) -> dict:
    """Seconds per step of each phase of the step, called one by one from Python (1 thread)."""
    from simcore.kernels import layout

    sim = Simulator(scene, state, threads=1)
    kernels = sim.kernels
    dt = sim.P[layout.DT]
    t = {"kick_drift": 0.0, "glued": 0.0, "forces": 0.0, "reduce_kick": 0.0}
    for s in range(steps):
        particles, buffers = sim.particles(), sim.buffers()
        t0 = time.perf_counter()
        kernels.kick_drift(particles, sim.pos_built, sim.P, dt)
        t1 = time.perf_counter()
        kernels.place_glued(particles, sim.glued(), sim.pos_built, sim.P, (s + 1) * dt)
        t2 = time.perf_counter()
        sim.compute_forces(sim.P)
        t3 = time.perf_counter()
        kernels.reduce_and_kick(particles, buffers, sim.P, 0.5 * dt)
        t4 = time.perf_counter()
        for key, a, b in (("kick_drift", t0, t1), ("glued", t1, t2), ("forces", t2, t3), ("reduce_kick", t3, t4)):
            t[key] += b - a
    t0 = time.perf_counter()
    for _ in range(5):
        sim.rebuild()
    t["rebuild (each)"] = (time.perf_counter() - t0) / 5 * steps  # reported per call below
    return {key: v / steps for key, v in t.items()}


def quick(steps: int, repeats: int) -> float:
    """Median particle-steps/s on the settled 15-degree wedge (5 390 particles), mu = 0.4, 1 thread."""
    state, _ = load_packing(packing(WEDGE_SCENE))
    scene = load_scene({**WEDGE_SCENE, "material": {"mu": 0.4}})
    rate, _ = throughput(scene, state, 1, steps, repeats)
    return rate


def compile_times() -> dict:
    """Seconds to build + first-call the mu = 0.4 kernels in a new process: cold cache, then warm."""
    code = ("import time; t=time.perf_counter(); import numpy as np\n"
            "from simcore.scene import load_scene\nfrom simcore.simulator import Simulator, State\n"
            "sc=load_scene({'effects':{'rough_walls':False}})\n"
            "state=State.from_particles([[0.05,0.02,0.01],[0.05,0.0225,0.01]],1e-3,2000.0)\n"
            "sim=Simulator(sc,state); sim.run(10); print(time.perf_counter()-t)")
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": tmp, "RINGSHEAR_KERNEL_DIR": tmp}
        for label in ("cold", "cached"):
            res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                 check=True, cwd=ROOT)
            out[label] = float(res.stdout.strip().splitlines()[-1])
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=2000, help="time steps per timed repeat")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--sizes", action="store_true", help="also sweep N from ~5 000 to 64 000")
    ap.add_argument("--phases", action="store_true", help="time each phase of the step (mu = 0.4, 1 thread)")
    ap.add_argument("--json", type=Path, help="write the figures to this file as well")
    ap.add_argument("--quick", action="store_true",
                    help="only the 15-degree wedge packing (5 390 particles), mu = 0.4, 1 thread: one line, for "
                         "side-by-side checks of a change (run it alternately with the commit before)")
    args = ap.parse_args(argv)
    if args.quick:
        load = os.getloadavg()[0]
        rate = quick(args.steps, args.repeats)
        print(f"quick: N = 5390, mu = 0.4, 1 thread: {rate:.4g} particle-steps/s (load average {load:.2f} -> "
              f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores)")
        return

    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    state0, attrs = load_packing(packing(PAPER_SCENE))
    print(f"packing: {state0.n_mobile} mobile + {state0.n_glued} glued = {state0.n} particles, "
          f"H = {attrs['fill_height']:.4f} m", flush=True)
    rows = []
    for mu in (0.4, 0.0):
        scene = load_scene({**PAPER_SCENE, "material": {"mu": mu}})
        for threads in (1, 2):
            state, _ = load_packing(packing(PAPER_SCENE))
            rate, info = throughput(scene, state, threads, args.steps, args.repeats)
            rows.append({"N": state.n, "mu": mu, "threads": threads, "rate": rate, **info})
            print(f"  mu={mu} threads={threads}: {rate:.3g} particle-steps/s", flush=True)
    if args.phases:
        state, _ = load_packing(packing(PAPER_SCENE))
        ph = phase_times(load_scene({**PAPER_SCENE, "material": {"mu": 0.4}}), state, 200)
        total = sum(v for k, v in ph.items() if not k.startswith("rebuild"))
        print("\nphases of one step (mu = 0.4, 1 thread, ms per step; rebuild: ms per call)")
        for key, v in ph.items():
            share = "" if key.startswith("rebuild") else f"{100 * v / total:5.1f} %"
            print(f"  {key:<16} {1e3 * v:8.3f} ms  {share}")
    sizes = []
    if args.sizes:
        # copies of one settled periodic wedge: the same height, glued share, free surface and local
        # structure at every N (cut sectors of one big packing collapse sideways at their open faces)
        wedge_state, _ = load_packing(packing(WEDGE_SCENE))
        wedge_deg = WEDGE_SCENE["geometry"]["wedge_angle_deg"]
        for copies in SIZE_COPIES:
            copied = replicated_state(wedge_state, copies, np.radians(wedge_deg))
            geometry = {**WEDGE_SCENE["geometry"], "wedge_angle_deg": copies * wedge_deg}
            scene = load_scene({**WEDGE_SCENE, "geometry": geometry, "material": {"mu": 0.4}})
            rate, info = throughput(scene, copied, 1, args.steps, args.repeats)
            sizes.append({"N": copied.n, "wedge_deg": copies * wedge_deg, "rate": rate,
                          "ns_per_particle_step": 1e9 / rate, "glued_share": (copied.n - copied.n_mobile) / copied.n,
                          "list_entries_per_particle": info["list_entries_per_particle"],
                          "contacts_per_particle": info["contacts_per_particle"], "rebuilds": info["rebuilds"]})
            print(f"  N={copied.n} ({copies} x {wedge_deg:g} deg): {rate:.3g} particle-steps/s", flush=True)
    comp = compile_times()
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0

    print("\nringshear shearing step, packing of the paper's size (medians of "
          f"{args.repeats} x {args.steps} steps)")
    print(f"{'N':>7} {'mu':>5} {'threads':>7} {'particle-steps/s':>17} {'vs 1 thread':>11} {'contacts/p':>10}")
    base = {r["mu"]: r["rate"] for r in rows if r["threads"] == 1}
    for r in rows:
        print(f"{r['N']:>7} {r['mu']:>5} {r['threads']:>7} {r['rate']:>17.3e} {r['rate'] / base[r['mu']]:>11.2f} "
              f"{r['contacts_per_particle']:>10.2f}")
    fr = {r["mu"]: r["rate"] for r in rows if r["threads"] == 1}
    print(f"frictionless / frictional step speed (1 thread): {fr[0.0] / fr[0.4]:.2f}x")
    if sizes:
        print(f"\n{'N':>7} {'wedge':>7} {'glued':>6} {'list/p':>6} {'contacts/p':>10} {'particle-steps/s':>17} "
              f"{'ns per particle-step':>21} {'vs median':>9}   (mu = 0.4, 1 thread)")
        mid = float(np.median([s["ns_per_particle_step"] for s in sizes]))
        for s in sizes:
            print(f"{s['N']:>7} {s['wedge_deg']:>6g}° {100 * s['glued_share']:>5.1f}% "
                  f"{s['list_entries_per_particle']:>6.2f} {s['contacts_per_particle']:>10.2f} {s['rate']:>17.3e} "
                  f"{s['ns_per_particle_step']:>21.1f} "
                  f"{s['ns_per_particle_step'] / mid:>9.2f}")
    print(f"\ncompile time (new process, make kernels + first steps): cold {comp['cold']:.1f} s, "
          f"from cache {comp['cached']:.2f} s")
    print(f"peak memory of this process: {peak_mb:.0f} MB")
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    if args.json:
        args.json.write_text(json.dumps({"rows": rows, "sizes": sizes, "compile": comp, "peak_mb": peak_mb},
                                        indent=1))


if __name__ == "__main__":
    main()
