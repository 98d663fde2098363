"""How the step's threads wait between the passes of a step: the one choice, made for every process.

Contract: ``THREAD_ENVIRONMENT`` is the environment the engine's threads run with, and
``use_thread_environment()`` puts each of its variables into ``os.environ`` unless the user set it
already; the command line, the workflow's jobs and the benchmarks call it before the first parallel
step (OpenMP reads its wait policy when numba first loads it).

The choice, measured (``benchmarks/bench_threads.py``, the paper packing, mu = 0.4, 2026-12-21): with
OpenMP's default wait (threads spin before they sleep) two threads ran at 1.84-2.13x one thread on a
quiet 2-core host but at 0.53-0.66x beside another busy job; with ``OMP_WAIT_POLICY=passive`` (idle
threads sleep at once) 1.76-1.86x quiet and 0.91x loaded; numba's ``workqueue`` layer 1.68-1.86x and
0.90-0.92x. Passive keeps OpenMP's quiet speed and does not collapse beside another job.
"""
from __future__ import annotations

import os

#: the engine's thread environment (module docstring: how it was chosen)
THREAD_ENVIRONMENT = {"OMP_WAIT_POLICY": "passive"}


def use_thread_environment() -> dict[str, str]:
    """Set each variable of THREAD_ENVIRONMENT that the environment does not set yet; returns those in force."""
    for key, value in THREAD_ENVIRONMENT.items():
        os.environ.setdefault(key, value)
    return {key: os.environ[key] for key in THREAD_ENVIRONMENT}
