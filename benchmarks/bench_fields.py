"""Benchmark of analysis.fields: 60 snapshots of 37 000 particles, both kernels, bins weightings, stress integrations.

Usage: .venv/bin/python benchmarks/bench_fields.py [--particles N] [--snapshots T] [--repeat K]
Prints the median wall time of ContinuumFields(...).compute(ds) on an in-memory synthetic
dataset in the snapshot schema (target: under a minute on 2 cores for the default, stress_integration
'point'). The 'line' rows rebuild every snapshot's contacts from positions and radii and integrate
along the branch vectors (line_points quadrature points each); the synthetic centres are random, so
their contact count per particle (printed) is of the order of a real packing's, not equal to it.
The bins rows are timed with both weightings: 'centre' (whole particle in its centre's cell) and 'volume'
(the default: each sphere's volume fraction per cell by a 48-point quadrature); the weight-matrix build
alone (one snapshot) is printed per weighting too.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time

import numpy as np

from analysis.cg import WEIGHTINGS, make_bin_kernel, make_grid
from analysis.fields import ContinuumFields, FieldSettings

from analysis.synthetic import erf_velocity, make_synthetic_snapshots

whole_file = FieldSettings.whole_file  # every snapshot of the file: the synthetic runs are short


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=37_000)
    ap.add_argument("--snapshots", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    ds = make_synthetic_snapshots(args.particles, args.snapshots, seed=1, velocity_noise=1e-3,
                                  v_phi_fn=erf_velocity(2 * math.pi * 0.01, 0.07, 0.015))
    print(f"{args.particles} mobile particles x {args.snapshots} snapshots, {os.cpu_count()} CPUs")
    cases = [whole_file(method="bins", weighting="centre"), whole_file(method="bins", weighting="volume"),
             whole_file(method="gauss", kernel_width=1.0e-3),
             whole_file(method="bins", stress_integration="line", weighting="centre"),
             whole_file(method="bins", stress_integration="line", weighting="volume"),
             whole_file(method="gauss", kernel_width=1.0e-3, stress_integration="line")]
    _bench_weights(ds, args.repeat)
    for settings in cases:
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            fields = ContinuumFields(settings).compute(ds)
            times.append(time.perf_counter() - t0)
        extra = ""
        if settings.stress_integration == "line":
            contacts = fields.to_dataset().attrs["line_contacts_per_snapshot"]
            extra = (f", {contacts:.0f} contacts per snapshot ({2 * contacts / args.particles:.1f} per particle), "
                     f"{settings.line_points} points per branch")
        weighting = settings.weighting if settings.method == "bins" else "-"
        print(f"method={settings.method:5s} weighting={weighting:6s} stress={settings.stress_integration:5s} median "
              f"{statistics.median(times):.2f} s (min {min(times):.2f}, max {max(times):.2f}, n={len(times)}){extra}")


def _bench_weights(ds, repeat: int) -> None:
    """Median time of one snapshot's bins weight matrix (particle x cell), per weighting."""
    scene = json.loads(ds.attrs["scene"])
    geom = scene["geometry"]
    mobile = ds.glued.values == 0
    pos = ds.position.values[0][mobile]
    radius = ds.radius.values[mobile]
    r, z = np.hypot(pos[:, 0], pos[:, 1]), pos[:, 2]
    grid = make_grid(float(geom["R_i"]), float(geom["R_o"]), 2.5e-3, 0.0, float((z + radius).max()), 2.8e-3,
                     math.radians(float(geom["wedge_angle_deg"])))
    for weighting in WEIGHTINGS:
        kernel = make_bin_kernel(grid, weighting)
        kernel(r, z, radius)  # compile / load the cache
        times = []
        for _ in range(max(repeat, 5)):
            t0 = time.perf_counter()
            w = kernel(r, z, radius)
            times.append(time.perf_counter() - t0)
        print(f"bins weights, weighting={weighting:6s}: {1e3 * statistics.median(times):.1f} ms per snapshot, "
              f"{w.nnz / len(r):.2f} cells per particle")


if __name__ == "__main__":
    main()
