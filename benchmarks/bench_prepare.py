"""Which settling settings prepare the same packing faster?

Usage:  .venv/bin/python benchmarks/bench_prepare.py [--seeds 1 2 3] [--variants baseline dt2 ...] [--scene default]
                                                     [--max-time S]

Prepares the default profile's deepest scenes (H = 0.03 m, 15-degree wedge, R_i = 0.0314 m, mu = 0 and 0.4;
``--scene standard``: the 30-degree wedge of the reproduction campaign at H = 0.038 m) with each variant of
the settling settings and every seed, and prints per (mu, variant): the wall time of ``prepare_packing``,
the simulated settling time, how many seeds met the kinetic-energy criterion (E_kin < ke_ratio E_el) before
max_time, the measured fill height H and the bulk volume fraction nu (mean +- sd over the seeds), and the
ratios to the baseline: the wall time, and the shifts of H and nu in units of the baseline's across-seed sd
(a variant prepares "the same settled state" when both shifts are within the scatter, |shift| < 2 sd / sqrt(n)
of the difference of two means). Runs one at a time, one thread; the load average is printed beside them.

Variants (preparation and numerics overrides of the scene):

- ``baseline``: the profile's settings (dt_factor 1, damping_factor 10);
- ``dt2``: a settling step twice as large (dt_factor 2; above t_c,min/10, allowed for the settling only);
- ``dt2_damp5``: twice the step with half the extra damping (damping_factor 5), further from the damped
  spring's stability limit;
- ``dt1.5``: dt_factor 1.5.
"""
from __future__ import annotations

import argparse
import copy
import os
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))

from simcore.ncio import check_file  # noqa: E402
from simcore.prepare import prepare_packing  # noqa: E402
from simcore.scene import load_scene  # noqa: E402

SCENES = {
    "default": {"filling": {"fill_height": 0.03}, "geometry": {"R_i": 0.0314, "wedge_angle_deg": 15.0},
                "preparation": {"max_time": 0.6, "dt_factor": 1.0, "skin": 0.35}, "numerics": {"dt": 2.0e-5}},
    "standard": {"filling": {"fill_height": 0.038}, "geometry": {"R_i": 0.016, "wedge_angle_deg": 30.0},
                 "preparation": {"max_time": 0.6, "dt_factor": 1.0, "skin": 0.35}, "numerics": {"dt": 2.0e-5}},
}
VARIANTS = {
    "baseline": {},
    "dt2": {"preparation": {"dt_factor": 2.0}, "numerics": {"allow_unstable_dt": True}},
    "dt2_damp5": {"preparation": {"dt_factor": 2.0, "damping_factor": 5.0}, "numerics": {"allow_unstable_dt": True}},
    "dt1.5": {"preparation": {"dt_factor": 1.5}, "numerics": {"allow_unstable_dt": True}},
}


def merged(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = merged(out.get(k, {}), v) if isinstance(v, dict) else v
    return out


def prepare_once(scene_dict: dict, folder: Path) -> dict:
    scene = load_scene(scene_dict)
    path = folder / f"{scene.name}.nc"
    t0 = time.perf_counter()
    prepare_packing(scene, path, log=lambda m: None)
    wall = time.perf_counter() - t0
    attrs = check_file(path, "packing")
    path.unlink()
    return {"wall": wall, "settle_time": float(attrs["settle_time"]), "settled": int(attrs["settled"]),
            "H": float(attrs["fill_height"]), "nu": float(attrs["bulk_volume_fraction"])}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--scene", default="default", choices=list(SCENES))
    ap.add_argument("--mu", type=float, nargs="+", default=[0.0, 0.4])
    ap.add_argument("--max-time", type=float, help="preparation.max_time of every variant, s (default the scene's "
                    "0.6 s; a longer one lets the frictionless packings meet the criterion, so that settled states "
                    "are compared)")
    args = ap.parse_args(argv)
    if args.max_time is not None:
        SCENES[args.scene] = merged(SCENES[args.scene], {"preparation": {"max_time": args.max_time}})
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    results: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        # compile every variant's kernels first, on a tiny scene, so no timing includes compiling
        for variant in args.variants:
            for mu in args.mu:
                tiny = merged(merged(SCENES[args.scene], VARIANTS[variant]),
                              {"name": "warm", "filling": {"fill_height": 0.004, "seed": 99}, "material": {"mu": mu},
                               "preparation": {"max_time": 0.02}})
                prepare_once(tiny, Path(tmp))
        for mu in args.mu:
            for seed in args.seeds:
                for variant in args.variants:   # variants in turn per seed: a drift of the machine hits all
                    d = merged(merged(SCENES[args.scene], VARIANTS[variant]),
                               {"name": f"bench_{variant}_{mu:g}_{seed}", "filling": {"seed": seed},
                                "material": {"mu": mu}})
                    r = prepare_once(d, Path(tmp))
                    results.setdefault((mu, variant), []).append(r)
                    print(f"  mu={mu:g} seed={seed} {variant}: {r['wall']:.1f} s wall, settled "
                          f"{'yes' if r['settled'] else 'NO'} at {r['settle_time']:.3f} s, H = {r['H'] * 1e3:.2f} mm, "
                          f"nu = {r['nu']:.4f}", flush=True)
    print(f"\nsettling variants, scene {args.scene!r}, seeds {args.seeds}, 1 thread (load average after "
          f"{os.getloadavg()[0]:.2f})")
    print(f"{'mu':>4} {'variant':<10} {'wall / s':>9} {'vs base':>8} {'t_settle / s':>13} {'settled':>8} "
          f"{'H / mm':>14} {'dH / sd':>8} {'nu':>16} {'dnu / sd':>9}")
    for mu in args.mu:
        base = results[(mu, "baseline")] if (mu, "baseline") in results else None
        for variant in args.variants:
            rs = results[(mu, variant)]
            wall = np.median([r["wall"] for r in rs])
            H = np.array([r["H"] for r in rs])
            nu = np.array([r["nu"] for r in rs])
            line = (f"{mu:>4g} {variant:<10} {wall:>9.1f} ")
            if base is not None:
                bw = np.median([r["wall"] for r in base])
                bH, bnu = np.array([r["H"] for r in base]), np.array([r["nu"] for r in base])
                sH, snu = max(bH.std(ddof=1), 1e-12), max(bnu.std(ddof=1), 1e-12)
                line += f"{bw / wall:>7.2f}x "
                dH, dnu = (H.mean() - bH.mean()) / sH, (nu.mean() - bnu.mean()) / snu
            else:
                line += f"{'':>8} "
                dH = dnu = float("nan")
            settled = sum(r["settled"] for r in rs)
            line += (f"{np.mean([r['settle_time'] for r in rs]):>13.3f} {settled:>4}/{len(rs):<3} "
                     f"{H.mean() * 1e3:>7.2f} ± {H.std(ddof=1) * 1e3:<4.2f} {dH:>8.2f} "
                     f"{nu.mean():>8.4f} ± {nu.std(ddof=1):<6.4f} {dnu:>9.2f}")
            print(line)


if __name__ == "__main__":
    main()
