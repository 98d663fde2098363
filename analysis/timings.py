"""Wall time of every workflow stage, from Snakemake's ``benchmark:`` files.

Contract: ``read_benchmark(path)`` reads one file (None if missing);
``stage_timings(paths)`` sums them per stage in DAG order (``STAGE_ORDER``);
``timing_lines`` lays them out as the table of the report's methods.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np


from .products import STAGE_RULES
from .number_format import fmt_duration, fmt_number

# ----------------------------------------------------------------------------- stage timings

#: the workflow's stages in DAG order (rule names; benchmark files results/benchmarks/<rule>/<job>.tsv)
STAGE_ORDER = STAGE_RULES


def read_benchmark(path) -> dict | None:
    """One Snakemake ``benchmark:`` file (TSV, header s, h:m:s, max_rss, ..., cpu_time): the means over its rows
    (repeats) of s (wall time, s), cpu_time (s) and max_rss (MB), NaN where Snakemake wrote NA; None if the file is
    missing or has no data row."""
    path = Path(path)
    if not path.is_file():
        return None
    lines = [ln.split("\t") for ln in path.read_text().splitlines() if ln.strip()]
    if len(lines) < 2:
        return None
    head, rows = lines[0], lines[1:]

    def column(name):
        if name not in head:
            return math.nan
        i = head.index(name)
        vals = []
        for row in rows:
            try:
                vals.append(float(row[i]))
            except (IndexError, ValueError):
                vals.append(math.nan)
        return float(np.mean(vals))

    return {"s": column("s"), "cpu_time": column("cpu_time"), "max_rss": column("max_rss")}


@dataclass(frozen=True)
class StageTiming:
    """Wall time of one stage: its jobs' Snakemake benchmark records."""

    stage: str
    n_jobs: int          # benchmark files asked for
    n_missing: int       # of those, missing or empty
    wall_s: float        # sum of the jobs' wall times (jobs may have run in parallel), s
    max_wall_s: float    # longest job, s
    cpu_s: float         # sum of the jobs' CPU times (NaN if any job has none), s
    max_rss_mb: float    # largest resident memory of a job, MB (NaN if none sampled)


def stage_timings(paths) -> list[StageTiming]:
    """Per stage (the folder above each benchmark file: results/benchmarks/<stage>/<job>.tsv), in STAGE_ORDER."""
    by_stage: dict[str, list] = {}
    for p in paths or []:
        by_stage.setdefault(Path(p).parent.name, []).append(read_benchmark(p))
    order = [s for s in STAGE_ORDER if s in by_stage] + sorted(set(by_stage) - set(STAGE_ORDER))
    out = []
    for stage in order:
        recs = [r for r in by_stage[stage] if r is not None]
        wall = [r["s"] for r in recs if np.isfinite(r["s"])]
        cpu = [r["cpu_time"] for r in recs]
        rss = [r["max_rss"] for r in recs if np.isfinite(r["max_rss"])]
        out.append(StageTiming(stage, len(by_stage[stage]), len(by_stage[stage]) - len(recs),
                               float(sum(wall)) if wall else math.nan, max(wall) if wall else math.nan,
                               float(sum(cpu)) if cpu and all(np.isfinite(cpu)) else math.nan,
                               max(rss) if rss else math.nan))
    return out


def timing_lines(paths) -> list[str]:
    """The report's table of stage wall times from the benchmark files ``paths`` (empty list if none given)."""
    timings = stage_timings(paths)
    if not timings:
        return []
    out = ["| stage | jobs | wall time, sum | longest job | CPU time, sum | peak RSS / MB |",
           "|---|---|---|---|---|---|"]
    for t in timings:
        jobs = f"{t.n_jobs}" + (f" ({t.n_missing} not recorded)" if t.n_missing else "")
        out.append(f"| {t.stage} | {jobs} | {fmt_duration(t.wall_s)} | {fmt_duration(t.max_wall_s)} | "
                   f"{fmt_duration(t.cpu_s)} | {fmt_number(t.max_rss_mb, 4)} |")
    walls = [t.wall_s for t in timings if np.isfinite(t.wall_s)]
    out.append(f"| all stages | {sum(t.n_jobs for t in timings)} | {fmt_duration(sum(walls) if walls else math.nan)} "
               "| | | |")
    return out
