"""Threading layers: the frictional step on 2 threads against 1, on a quiet host and beside another job.

Usage:  .venv/bin/python benchmarks/bench_threads.py [--steps 500] [--repeats 5] [--layers omp,omp-passive,workqueue]
                                                      [--no-load] [--quick]

For each threading layer of numba (one fresh process per layer and case: numba picks its layer once per
process) it times ``Simulator.run`` on the paper packing (bench_engine's cached packing, 36 881
particles, mu = 0.4) with 1 and with 2 threads, alternating, and prints the median particle-steps/s of
each, their ratio and the load average. ``omp`` is the OpenMP layer with its own default wait (threads spin a
while before they sleep), ``omp-passive`` the same with ``OMP_WAIT_POLICY=passive`` (idle threads sleep at
once: the engine's default, simcore.threads). Then, unless ``--no-load``, the same while a busy loop occupies
one of the host's cores, as another job on a shared 2-core host does (it is stopped when the case ends).
``--quick`` uses bench_engine's 15-degree wedge (5 390 particles) instead of the paper packing.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: layer -> environment of its process (None: the variable removed, OpenMP's own default)
LAYERS = {"omp": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": None},
          "omp-passive": {"NUMBA_THREADING_LAYER": "omp", "OMP_WAIT_POLICY": "passive"},
          "workqueue": {"NUMBA_THREADING_LAYER": "workqueue", "OMP_WAIT_POLICY": None}}

WORKER = """
import json, sys, time
sys.path.insert(0, {bench!r})
import numba
import numpy as np
import bench_engine as b
from simcore.prepare import load_packing
from simcore.scene import load_scene
from simcore.simulator import Simulator

scene_dict = b.WEDGE_SCENE if {quick!r} else b.PAPER_SCENE
state, _ = load_packing(b.packing(scene_dict))
scene = load_scene({{**scene_dict, "material": {{"mu": 0.4}}}})
rates = {{1: [], 2: []}}
sims = {{t: Simulator(scene, state, threads=t) for t in (1, 2)}}
for t, sim in sims.items():
    numba.set_num_threads(t)
    sim.run(100)  # warm-up: compiled, lists built
for _ in range({repeats}):
    for t, sim in sims.items():
        numba.set_num_threads(t)
        t0 = time.perf_counter()
        sim.run({steps})
        rates[t].append({steps} * state.n / (time.perf_counter() - t0))
print(json.dumps({{"layer": numba.threading_layer(), "n": state.n,
                  "rate_1": float(np.median(rates[1])), "rate_2": float(np.median(rates[2]))}}))
"""


def run_case(layer: str, steps: int, repeats: int, quick: bool, load: bool) -> dict:
    """One layer in a fresh process; with ``load``, beside a busy loop on one core."""
    env = {**os.environ, **{k: v for k, v in LAYERS[layer].items() if v is not None}, "PYTHONPATH": str(ROOT)}
    for key in [k for k, v in LAYERS[layer].items() if v is None]:
        env.pop(key, None)
    env.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
    code = WORKER.format(bench=str(ROOT / "benchmarks"), quick=quick, steps=steps, repeats=repeats)
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if load else None
    try:
        before = os.getloadavg()[0]
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True,
                             cwd=ROOT, timeout=1800)
        result = json.loads(out.stdout.strip().splitlines()[-1])
        result.update(load_before=before, load_after=os.getloadavg()[0])
        return result
    finally:
        if busy is not None:
            busy.kill()
            busy.wait()
            time.sleep(2.0)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=500, help="time steps per timed repeat")
    ap.add_argument("--repeats", type=int, default=5, help="alternating 1- and 2-thread repeats")
    ap.add_argument("--layers", default=",".join(LAYERS), help=f"comma-separated, of {', '.join(LAYERS)}")
    ap.add_argument("--no-load", action="store_true", help="only the quiet host")
    ap.add_argument("--quick", action="store_true", help="the 5 390-particle wedge instead of the paper packing")
    ap.add_argument("--json", type=Path, help="write the figures to this file as well")
    args = ap.parse_args(argv)
    layers = [name for name in args.layers.split(",") if name]
    unknown = [name for name in layers if name not in LAYERS]
    if unknown:
        ap.error(f"--layers: unknown {unknown}; allowed: {', '.join(LAYERS)}")
    rows = []
    print(f"{'host':7} {'layer':12} {'1 thread':>10} {'2 threads':>10} {'2 / 1':>6}  load average", flush=True)
    for load in ([False] if args.no_load else [False, True]):
        for layer in layers:
            r = run_case(layer, args.steps, args.repeats, args.quick, load)
            r.update(host="loaded" if load else "quiet", requested=layer, ratio=r["rate_2"] / r["rate_1"])
            rows.append(r)
            print(f"{r['host']:7} {layer:12} {r['rate_1']:10.3e} {r['rate_2']:10.3e} {r['ratio']:6.2f}  "
                  f"{r['load_before']:.2f} -> {r['load_after']:.2f} (N = {r['n']}, numba layer {r['layer']})",
                  flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
