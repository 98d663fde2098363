"""Measure what a prepare + shear job of one scene needs: peak memory and throughput.

    .venv/bin/python workflow/cluster/measure_job_resources.py 0.005 0.2

Each fill height runs in a fresh process (prepare, then a short shear in the smoke
geometry, config/smoke.yaml), and the peak resident memory of that process
(getrusage RUSAGE_CHILDREN ru_maxrss) is reported with its particle count N. The
slope between two sizes is the memory per particle (RESOURCE_BYTES_PER_PARTICLE in
workflow/lib/ringshear_workflow/resources.py), the intercept the base (Python, numpy, numba,
compiled kernels); the shear's particle-steps/s is the throughput per thread.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CHILD = r"""
import json, sys, time, yaml
sys.path[:0] = [{root!r}, {root!r} + '/workflow/lib']
import ringshear_workflow as rw
from simcore.scene import load_scene
from simcore.prepare import prepare_packing
from simcore.shear import run_shear
cfg = yaml.safe_load(open({root!r} + '/config/smoke.yaml'))
sd = rw.deep_merge(cfg['scene_defaults'], {{'name': 'measure', 'filling': {{'fill_height': {h}}},
                   'preparation': {{'max_time': {prep}}},
                   'shear': {{'duration': {duration}, 'snapshot_interval': {duration} / 2,
                   'energy_interval': {duration} / 2, 'checkpoint_interval': {duration} / 2}}}})
scene = load_scene(sd)
t0 = time.perf_counter()
prepare_packing(scene, {out!r} + '/packing.nc', log=lambda m: None)
t1 = time.perf_counter()
run_shear(scene, {out!r} + '/packing.nc', {out!r} + '/shear.nc', {out!r} + '/ckpt', log=lambda m: None)
t2 = time.perf_counter()
import xarray as xr
with xr.open_dataset({out!r} + '/shear.nc') as ds:
    n, rate = int(ds.sizes.get('particle', 0)), float(ds.attrs['particle_steps_per_second'])
print(json.dumps({{'n_total': n, 'prepare_s': t1 - t0, 'shear_s': t2 - t1, 'shear_particle_steps_per_s': rate}}))
"""


def measure(h: float, duration: float = 0.004, prep: float = 0.02) -> dict:
    """Peak RSS (os.wait4: this child's own rusage) of prepare + short shear at fill height h."""
    with tempfile.TemporaryDirectory() as out:
        code = CHILD.format(root=str(ROOT), h=h, duration=duration, prep=prep, out=out)
        child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                                 env={"NUMBA_NUM_THREADS": "1", "PATH": "/usr/bin:/bin",
                                      "NUMBA_CACHE_DIR": str(ROOT / ".numba_cache")})
        text = child.stdout.read()
        _, status, usage = os.wait4(child.pid, 0)
        child.returncode = os.waitstatus_to_exitcode(status)
        if child.returncode:
            raise RuntimeError(f"measurement at H = {h} failed ({child.returncode})")
        res = json.loads(text.strip().splitlines()[-1])
        res.update(fill_height=h, peak_rss_mb=usage.ru_maxrss / 1024)
        return res


if __name__ == "__main__":
    rows = [measure(float(h)) for h in sys.argv[1:] or ("0.005", "0.2")]
    for r in rows:
        print(json.dumps(r))
    if len(rows) >= 2:
        a, b = rows[0], rows[-1]
        slope = (b["peak_rss_mb"] - a["peak_rss_mb"]) * 2**20 / (b["n_total"] - a["n_total"])
        print(json.dumps({"bytes_per_particle": slope,
                          "base_mb": a["peak_rss_mb"] - slope * a["n_total"] / 2**20}))
