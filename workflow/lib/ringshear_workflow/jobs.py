"""Helpers of the job scripts (workflow/scripts/*.py): environment, logging, threads.

Contract: ``set_job_environment(root)`` (called by the Snakefile) makes every
job process import simcore, analysis and this package and share numba's disk
cache; ``job_log(path)`` yields a timestamped logger and records a failure's
traceback (removing a corrupt input so the next run rebuilds it);
``set_numba_threads`` gives numba the job's ``threads:``.
"""
from __future__ import annotations

import contextlib
import os
import time
import traceback
from pathlib import Path
from typing import Callable, Iterator


def set_job_environment(root: str | Path) -> None:
    """Environment of the job processes (called by the Snakefile, inherited by every script).

    PYTHONPATH gets the project root (simcore, analysis) and workflow/lib (this
    module) in front; NUMBA_CACHE_DIR defaults to <root>/.numba_cache, so jitted
    kernels compiled by one job are loaded from disk by the next; the engine's
    thread environment (simcore.threads) is set unless the user set it.
    """
    root = Path(root).resolve()
    paths = [str(root), str(root / "workflow" / "lib")]
    old = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p and p not in paths]
    os.environ["PYTHONPATH"] = os.pathsep.join(paths + old)
    os.environ.setdefault("NUMBA_CACHE_DIR", str(root / ".numba_cache"))
    from simcore.threads import use_thread_environment

    use_thread_environment()  # how the jobs' threads wait (OMP_WAIT_POLICY=passive unless set)



@contextlib.contextmanager
def job_log(path: str | Path) -> Iterator[Callable[[str], None]]:
    """Open a job's log file; yield ``log(msg)`` (timestamped, flushed); log a traceback on failure."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", buffering=1) as fh:
        def log(msg: str) -> None:
            fh.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')} {msg}\n")

        try:
            yield log
        except BaseException as exc:
            fh.write(traceback.format_exc())
            bad = getattr(exc, "path", None) if getattr(exc, "corrupt", False) else None
            if bad is not None and Path(bad).is_file():
                # a truncated or corrupt input can only be regenerated: remove it, so that the next
                # snakemake run rebuilds it (its producer's output is missing) instead of using it
                Path(bad).unlink()
                msg = (f"{exc}\nremoved the corrupt input {bad}; run snakemake again: it rebuilds that file "
                       "and then this job")
                fh.write(msg + "\n")
                raise RuntimeError(msg) from exc
            raise


def set_numba_threads(threads: int) -> int:
    """``numba.set_num_threads(threads)``, capped at numba's maximum; returns the number set."""
    import numba

    n = max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n
