"""The engine's speed against another commit's, side by side: ``bench_pair.py REV``.

Exports commit REV (``git archive``) beside this checkout and times the step of both engines on the SAME
settled packing (``bench_engine.py``'s 15-degree wedge, 5 390 particles), in separate processes taken in
turns (ABBA order, after one untimed round that fills each tree's numba cache), so that a drift of the
machine's speed hits both alike. Each process reports the median particle-steps per second of
``bench_engine.throughput`` (Simulator.run of ``--steps`` steps, ``--repeats`` times, after a warm-up);
the figure to quote is the median over rounds of the per-round ratio this/REV, printed with the load
average. Both trees must have ``benchmarks/bench_engine.py`` with ``throughput(scene, state, threads,
steps, repeats)`` (every commit since 847ba0f, of 2026-12-13, has it).

    .venv/bin/python benchmarks/bench_pair.py bafbd17 --rounds 6
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path[:0] = [str(ROOT), str(HERE)]

from bench_engine import WEDGE_SCENE, packing  # noqa: E402

CHILD = """
import json, sys
sys.path[:0] = [{tree!r}, {tree!r} + "/benchmarks"]
from bench_engine import throughput
from simcore.prepare import load_packing
from simcore.scene import load_scene
state, _ = load_packing({packing!r})
scene = load_scene({scene!r})
rate, info = throughput(scene, state, {threads}, {steps}, {repeats})
print(json.dumps({{"rate": rate, "rebuilds": info["rebuilds"]}}))
"""


def export(rev: str, dest: Path) -> Path:
    """The tree of commit ``rev`` under ``dest`` (git archive)."""
    dest.mkdir(parents=True, exist_ok=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return dest


def rate_of(tree: Path, cache: Path, packing_path: Path, scene: dict, args) -> float:
    code = CHILD.format(tree=str(tree), packing=str(packing_path), scene=scene, threads=args.threads,
                        steps=args.steps, repeats=args.repeats)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    env.pop("PYTHONPATH", None)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=env,
                         cwd=str(tree)).stdout
    return float(json.loads(out.strip().splitlines()[-1])["rate"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev", help="the commit to compare with (e.g. the one before a change)")
    ap.add_argument("--rounds", type=int, default=6, help="timed rounds (each: both engines, ABBA order)")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--mu", type=float, default=0.4)
    args = ap.parse_args(argv)

    path = packing(WEDGE_SCENE)
    scene = {**WEDGE_SCENE, "material": {"mu": args.mu}, "numerics": {"threads": args.threads}}
    with tempfile.TemporaryDirectory(prefix="bench_pair_") as tmp:
        other = export(args.rev, Path(tmp) / "tree")
        trees = {"this": (ROOT, ROOT / ".numba_cache"), args.rev: (other, Path(tmp) / "numba_cache")}
        for tree, cache in trees.values():  # untimed: compile into each tree's cache
            rate_of(tree, cache, path, scene, args)
        ratios, rates = [], {name: [] for name in trees}
        for r in range(args.rounds):
            order = list(trees) if r % 2 == 0 else list(trees)[::-1]
            got = {name: rate_of(*trees[name], path, scene, args) for name in order}
            for name, value in got.items():
                rates[name].append(value)
            ratios.append(got["this"] / got[args.rev])
            print(f"round {r + 1}: this {got['this']:.3g}, {args.rev} {got[args.rev]:.3g} particle-steps/s, "
                  f"ratio {ratios[-1]:.3f}", flush=True)
    load = os.getloadavg()
    print(f"median over {args.rounds} rounds (mu = {args.mu}, {args.threads} thread(s), {args.steps} steps x "
          f"{args.repeats}): this {statistics.median(rates['this']):.3g}, {args.rev} "
          f"{statistics.median(rates[args.rev]):.3g} particle-steps/s; ratio this/{args.rev} "
          f"{statistics.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f}); "
          f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
