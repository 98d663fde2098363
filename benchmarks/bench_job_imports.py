"""What each job pays before it computes: the import time of the library module its script calls.

Usage:  .venv/bin/python benchmarks/bench_job_imports.py [--repeats 5]

For every rule's job script (workflow/scripts/*.py) the module it imports is imported in a fresh
process (``python -c "import ..."``, the interpreter's own start-up subtracted: an empty ``python -c
pass`` timed alike), ``--repeats`` times; prints the median wall seconds per module and the load average.
The job's own start-up on top (snakemake's script preamble, numba's cache load of the kernels) is not in it.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: rule -> the module its script imports (workflow/scripts/<rule>.py)
JOB_MODULES = {"prepare": "simcore.prepare", "shear": "simcore.shear", "fields": "analysis.fields",
               "bands": "analysis.bands", "ensemble": "analysis.ensemble", "scaling": "analysis.scaling",
               "figures": "analysis.figures", "report": "analysis.report", "accuracy_cost": "analysis.study.collect",
               "(every job) ringshear_workflow": "ringshear_workflow"}


def timed(code: str) -> float:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "workflow" / "lib")])}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, check=True)
    return time.perf_counter() - t0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]
    empty = statistics.median(timed("pass") for _ in range(args.repeats))
    print(f"python start-up {empty:.3f} s (subtracted below; load average {load:.2f})")
    for rule, module in JOB_MODULES.items():
        t = statistics.median(timed(f"import {module}") for _ in range(args.repeats)) - empty
        print(f"  {rule:32} {module:24} {t:6.2f} s")
    print(f"(load average after {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()
