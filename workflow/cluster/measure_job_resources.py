"""Measure what the prepare and the shear job of one scene need: peak memory against N.

    .venv/bin/python workflow/cluster/measure_job_resources.py                  # the paper's geometry, 4 sizes
    .venv/bin/python workflow/cluster/measure_job_resources.py --fill-height 0.012 --prep-time 0.1 0.3 \
        --shear-steps 300 1000 --threads 1 2                                    # the checks at one size

Scenes have the paper's geometry and material (config/paper.yaml: quarter ring, R_i =
0.0147 m, radii 0.5-1.5 mm, mu = 0.4, dt = 5e-6 s); N is set by the fill height. Each
stage of each scene runs in a fresh process, as a job does (prepare writes packing.nc;
shear reads it and shears ``--shear-steps`` steps), and that process's own peak
resident memory (os.wait4: the child's rusage ru_maxrss) is reported with its particle
count N (mobile + glued, from the packing) and the model's estimate of N
(ringshear_workflow.estimated_particles, what the resource model sees). Preparation is
capped at ``--prep-time`` s of settling (preparation.max_time); the packing's measured
H against its target says how far it compacted. The per-stage fit (least squares of
RSS on estimated N) is printed last; RESOURCE_* in workflow/lib/ringshear_workflow/resources.py
come from it (benchmarks/README.md: the table and the commands).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / "workflow" / "lib")]

#: fill heights of the paper's quarter ring giving about 5k, 15k, 30k and 65k particles (mobile + glued), m
DEFAULT_FILL_HEIGHTS = (0.0035, 0.012, 0.025, 0.057)

CHILD = r"""
import json, resource, sys, time
sys.path[:0] = [{root!r}, {root!r} + '/workflow/lib']
import ringshear_workflow as rw
threads = rw.set_numba_threads({threads})
scene = rw.job_scene({scene_json!r}, threads)
t0 = time.perf_counter()
if {stage!r} == 'prepare':
    from simcore.prepare import prepare_packing
    prepare_packing(scene, {out!r} + '/packing.nc', log=lambda m: None)
else:
    from simcore.shear import run_shear
    run_shear(scene, {out!r} + '/packing.nc', {out!r} + '/shear.nc', {out!r} + '/ckpt', log=lambda m: None)
wall = time.perf_counter() - t0
from simcore.prepare import load_packing
state, attrs = load_packing({out!r} + '/packing.nc')
print(json.dumps({{'n_total': int(state.n), 'n_mobile': int(state.n_mobile), 'wall_s': wall,
                  'fill_height_measured': float(attrs['fill_height']), 'target_fill_height':
                  float(attrs['target_fill_height']), 'bulk_nu': float(attrs['bulk_volume_fraction']),
                  'settled': bool(attrs['settled'])}}))
"""


def paper_scene(fill_height: float, prep_time: float, shear_steps: int, mu: float = 0.4, snapshots: int = 1) -> dict:
    """The partial scene: config/paper.yaml's defaults at ``fill_height``, settling capped, a short shear
    with ``snapshots`` snapshots after the initial one (shear_steps a multiple of it)."""
    import yaml

    import ringshear_workflow as rw

    cfg = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
    dt = cfg["scene_defaults"]["numerics"]["dt"]
    duration = shear_steps * dt
    return rw.deep_merge(cfg["scene_defaults"], {
        "name": "measure", "filling": {"fill_height": fill_height}, "material": {"mu": mu},
        "preparation": {"max_time": prep_time},
        "shear": {"duration": duration, "snapshot_interval": duration / snapshots, "energy_interval": duration,
                  "checkpoint_interval": duration}})


def run_stage(stage: str, scene_json: str, out: str, threads: int, cold: bool = False) -> dict:
    """Run one stage in a fresh process; its result with the child's own peak RSS (MB).

    ``cold``: an empty numba cache (and kernel folder) of its own, so the process compiles its
    kernels, as the first job on a new cluster does.
    """
    code = CHILD.format(root=str(ROOT), scene_json=scene_json, stage=stage, out=out, threads=threads)
    cache = str(Path(out) / f"numba_cache_{stage}") if cold else \
        os.environ.get("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
    env = {"PATH": "/usr/bin:/bin", "NUMBA_CACHE_DIR": cache}
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=env)
    text = child.stdout.read()
    _, status, usage = os.wait4(child.pid, 0)
    if os.waitstatus_to_exitcode(status):
        raise RuntimeError(f"{stage} failed ({os.waitstatus_to_exitcode(status)})")
    res = json.loads(text.strip().splitlines()[-1])
    res.update(stage=stage, threads=threads, cold_cache=cold, peak_rss_mb=usage.ru_maxrss / 1024)
    return res


def measure(fill_height: float, prep_time: float, shear_steps: list[int], threads: int,
            cold: bool = False, snapshots: list[int] = (1,)) -> list[dict]:
    """Prepare once, then shear each of ``shear_steps`` from that packing, each stage in its own process."""
    import ringshear_workflow as rw
    from simcore.scene import load_scene

    rows = []
    with tempfile.TemporaryDirectory() as out:
        runs = [(steps, snaps) for steps in shear_steps for snaps in snapshots]
        for i, (steps, snaps) in enumerate(runs):
            scene = load_scene(paper_scene(fill_height, prep_time, steps, snapshots=snaps))
            text = rw.stage_scene_json(scene, "shear")
            common = {"fill_height": fill_height, "prep_time": prep_time, "n_estimated": rw.estimated_particles(scene)}
            if i == 0:
                rows.append({**common, **run_stage("prepare", text, out, threads, cold)})
            rows.append({**common, "shear_steps": steps, "snapshots": snaps,
                         **run_stage("shear", text, out, threads, cold)})
            print(json.dumps(rows[-1]), flush=True)
    return rows


def fit(rows: list[dict]) -> dict:
    """Least-squares RSS = base + slope * N (N: the model's estimate) per stage: MB and bytes per particle."""
    import numpy as np

    out = {}
    for stage in ("prepare", "shear"):
        sel = [r for r in rows if r["stage"] == stage and not r["cold_cache"]]
        if len({r["n_estimated"] for r in sel}) < 2:
            continue
        n = np.array([r["n_estimated"] for r in sel], float)
        mb = np.array([r["peak_rss_mb"] for r in sel])
        slope, base = np.polyfit(n, mb, 1)
        ratio = mb / (base + slope * n)
        out[stage] = {"base_mb": base, "bytes_per_particle": slope * 2**20, "max_ratio_to_fit": float(ratio.max())}
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fill-height", type=float, nargs="+", default=list(DEFAULT_FILL_HEIGHTS), help="m")
    ap.add_argument("--prep-time", type=float, nargs="+", default=[0.3],
                    help="preparation.max_time (s of settling), one run per value")
    ap.add_argument("--shear-steps", type=int, nargs="+", default=[300], help="shear steps, one run per value")
    ap.add_argument("--snapshots", type=int, nargs="+", default=[1],
                    help="snapshots written by the shear after its initial one, one run per value")
    ap.add_argument("--threads", type=int, nargs="+", default=[2])
    ap.add_argument("--cold-cache", action="store_true", help="each process compiles its kernels (empty cache)")
    args = ap.parse_args(argv)
    rows = []
    for threads in args.threads:
        for prep in args.prep_time:
            for h in args.fill_height:
                rows += measure(h, prep, args.shear_steps, threads, args.cold_cache, args.snapshots)
    for r in rows:
        if r["stage"] == "prepare":
            print(json.dumps(r))
    print(json.dumps(fit(rows)))


if __name__ == "__main__":
    main()
