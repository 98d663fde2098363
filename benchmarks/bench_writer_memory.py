"""Peak memory of a long shear run's snapshot file: the writer's chunk cache, bounded and netCDF4's default.

Usage:  .venv/bin/python benchmarks/bench_writer_memory.py [--particles 42000] [--snapshots 500]

Writes a ``ringshear.shear`` file of ``--particles`` particles (frictional: every per-particle variable)
with ``--snapshots`` snapshots of random values through ``simcore.ncio.SnapshotWriter``, once as the
writer does (each variable's chunk cache bounded to ``SNAPSHOT_CACHE_RECORDS`` records) and once with
netCDF4's default cache (64 MiB a variable), each in a fresh process, and prints each one's peak resident
memory (``ru_maxrss``) before and after the snapshots, the growth per snapshot and the file size. No
simulation runs: what is measured is the writer alone, on top of the process's imports and arrays.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

WORKER = """
import json, resource, sys
from pathlib import Path
import numpy as np
from simcore import ncio

if {default_cache!r}:
    ncio._limit_chunk_cache = lambda var: None  # netCDF4's own cache
n, snapshots, path = {n}, {snapshots}, Path({path!r})
rng = np.random.default_rng(1)
static = {{"id": np.arange(n, dtype=np.int32), "radius": np.full(n, 1e-3), "mass": np.full(n, 8e-6),
          "glued": np.zeros(n, np.int8)}}
effects = {{"friction", "rotation"}}
writer = ncio.SnapshotWriter(path, "shear", static, {{}}, effects)
names = [v for v in ncio.SNAPSHOT_VARS if writer.wanted(v)]
shapes = {{v: writer.ds[v].shape[1:] for v in names}}
record = {{v: (0.0 if not shapes[v] else rng.random(shapes[v]).astype(writer.ds[v].dtype)) for v in names}}
rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
for i in range(snapshots):
    record["time"] = 0.1 * i
    writer.append_snapshot(record)
rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
writer.close()
print(json.dumps({{"rss_before_mb": rss0, "rss_after_mb": rss1, "file_mb": path.stat().st_size / 2**20}}))
"""


def run(n: int, snapshots: int, default_cache: bool) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        code = WORKER.format(n=n, snapshots=snapshots, path=str(Path(tmp) / "shear.nc"), default_cache=default_cache)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                             env={**os.environ, "PYTHONPATH": str(ROOT)})
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--particles", type=int, default=42000)
    ap.add_argument("--snapshots", type=int, default=500)
    args = ap.parse_args(argv)
    print(f"{args.particles} particles, {args.snapshots} snapshots (load average {os.getloadavg()[0]:.2f})")
    for label, default in (("bounded (the writer's)", False), ("netCDF4 default", True)):
        r = run(args.particles, args.snapshots, default)
        growth = r["rss_after_mb"] - r["rss_before_mb"]
        print(f"  {label:24} peak RSS {r['rss_before_mb']:7.0f} -> {r['rss_after_mb']:7.0f} MB "
              f"(+{growth:.0f} MB, {growth * 2**20 / args.snapshots / args.particles:.1f} bytes per particle and "
              f"snapshot), file {r['file_mb']:.0f} MB", flush=True)
        print("   ", json.dumps(r))


if __name__ == "__main__":
    main()
