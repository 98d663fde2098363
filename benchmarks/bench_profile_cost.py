"""What a whole profile costs: CPU and wall time of a run from empty results, and each stage's share.

Usage:  .venv/bin/python benchmarks/bench_profile_cost.py [--profile profiles/default] [--warm profiles/smoke]
                                                          [--move-results DIR] [--json FILE]

Runs, in this checkout, ``./run.sh --workflow-profile WARM`` (to fill numba's cache for the kernels the
profile compiles; not counted) and then ``./run.sh --workflow-profile PROFILE`` from an empty ``results/``,
and prints
- the measured run's wall time and its total CPU time: user + system time of every process it started
  (snakemake and all its jobs, from ``os.wait4``, exact);
- per rule, from the jobs' Snakemake benchmark files (``results/benchmarks/<rule>/*.tsv``): the number of
  jobs, the sum of their wall times ``s`` and of ``cpu_time``, and the largest ``max_rss``. Snakemake
  samples ``cpu_time`` every 0.5 s for the first 15 s of a job and every 30 s after that, so for jobs longer
  than 15 s it undercounts (by up to 30 s a job): the per-rule wall sums are the breakdown to read, the
  total CPU time the figure to compare;
- the load average before and after (a figure taken while other jobs share the cores is noise).
``results/`` must be absent or empty, or be moved aside with ``--move-results DIR``.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_timed(cmd: list[str], log_path: Path) -> dict:
    """Run ``cmd`` in ROOT with its output to log_path; wall time and the CPU time of all its processes."""
    t0 = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"{' '.join(cmd)} failed with exit code {code}; see {log_path}")
    return {"wall_s": wall, "user_s": usage.ru_utime, "system_s": usage.ru_stime,
            "cpu_s": usage.ru_utime + usage.ru_stime}


def _values(rows: list[dict], key: str) -> list[float]:
    """The column ``key`` of benchmark rows as numbers, without Snakemake's "NA" (nothing sampled)."""
    return [float(r[key]) for r in rows if r.get(key) not in (None, "", "NA")]


def benchmark_sums(results: Path) -> dict:
    """Per rule: jobs, sum of s and cpu_time, largest max_rss (MB), from results/benchmarks/<rule>/*.tsv."""
    out = {}
    for rule_dir in sorted((results / "benchmarks").glob("*")):
        rows = []
        for f in sorted(rule_dir.glob("*.tsv")):
            with open(f) as fh:
                rows += list(csv.DictReader(fh, delimiter="\t"))

        out[rule_dir.name] = {"jobs": len(rows), "wall_s": sum(_values(rows, "s")),
                              "cpu_time_s": sum(_values(rows, "cpu_time")),
                              "max_rss_mb": max(_values(rows, "max_rss"), default=0.0)}
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--profile", default="profiles/default", help="the profile measured")
    ap.add_argument("--warm", default="profiles/smoke",
                    help="profile run first to warm numba's cache ('none': no warm-up)")
    ap.add_argument("--move-results", type=Path, help="move an existing results/ here first")
    ap.add_argument("--json", type=Path, help="also write the figures to this file")
    args = ap.parse_args(argv)
    results = ROOT / "results"
    if results.exists() and any(results.iterdir()):
        if args.move_results is None:
            sys.exit(f"{results} is not empty: move it aside with --move-results DIR (this benchmark runs "
                     "from empty results)")
        if args.move_results.exists():
            sys.exit(f"--move-results {args.move_results} exists already")
        shutil.move(str(results), str(args.move_results))
    logs = ROOT / "benchmarks" / "results"
    logs.mkdir(parents=True, exist_ok=True)
    git = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    commit = git.stdout.strip() + (" + uncommitted changes" if dirty else "")
    if args.warm != "none":
        print(f"warm-up: ./run.sh --workflow-profile {args.warm} (progress: {logs / 'profile_cost_warm.log'})",
              flush=True)
        run_timed(["./run.sh", "--workflow-profile", args.warm], logs / "profile_cost_warm.log")
        shutil.rmtree(results)
    load0 = os.getloadavg()
    print(f"measuring: ./run.sh --workflow-profile {args.profile} from empty results at {commit} "
          f"(load average {load0[0]:.2f}; progress: {logs / 'profile_cost_run.log'})", flush=True)
    run = run_timed(["./run.sh", "--workflow-profile", args.profile], logs / "profile_cost_run.log")
    load1 = os.getloadavg()
    rules = benchmark_sums(results)
    print(f"\n{args.profile} at {commit}: wall {run['wall_s']:.0f} s ({run['wall_s'] / 60:.1f} min), "
          f"CPU {run['cpu_s']:.0f} s (user {run['user_s']:.0f} s, system {run['system_s']:.0f} s) on "
          f"{os.cpu_count()} cores; load average {load0[0]:.2f} before, {load1[0]:.2f} after")
    print(f"{'rule':<10} {'jobs':>5} {'sum of wall s':>14} {'sum of cpu_time':>16} {'max_rss MB':>11}")
    for name, r in rules.items():
        print(f"{name:<10} {r['jobs']:>5} {r['wall_s']:>14.1f} {r['cpu_time_s']:>16.1f} {r['max_rss_mb']:>11.0f}")
    jobs = sum(r["jobs"] for r in rules.values())
    print(f"{'all':<10} {jobs:>5} {sum(r['wall_s'] for r in rules.values()):>14.1f} "
          f"{sum(r['cpu_time_s'] for r in rules.values()):>16.1f}")
    if args.json:
        args.json.write_text(json.dumps({"profile": args.profile, "commit": commit, "run": run, "rules": rules,
                                         "load_before": load0[0], "load_after": load1[0]}, indent=1))


if __name__ == "__main__":
    main()
