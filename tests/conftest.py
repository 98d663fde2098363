"""Hooks of the whole test suite: the durations file of each run, and SLURM tests that may not skip.

* Every run writes the time of each test (setup + call + teardown), slowest first, with its outcome and
  its lane marks (slow, workflow, slurm), to ``results/test-durations.txt`` (git-ignored); .ci/run prints
  it after ``./test.sh``. With pytest-xdist only the controller writes it, from the workers' reports.
  A test slower than :data:`UNMARKED_SLOW_S` that carries none of the lane marks is listed at the end:
  mark it ``slow`` so that the fast lane (README: ``./test.sh -m "not slow and not workflow and not slurm"``)
  stays fast.
* With ``RINGSHEAR_REQUIRE_SLURM=1`` (.ci/run sets it once its single-node SLURM is up) a test marked
  ``slurm`` that skips fails instead, with the skip's reason: CI cannot lose the cluster test silently.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DURATIONS_FILE = ROOT / "results" / "test-durations.txt"
REQUIRE_SLURM_ENV = "RINGSHEAR_REQUIRE_SLURM"
LANE_MARKS = ("slow", "workflow", "slurm")
#: s: an unmarked test slower than this is named at the end of the durations file
UNMARKED_SLOW_S = 20.0

_tests: dict[str, dict] = {}
_started = time.time()


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    report = yield
    marks = [m for m in LANE_MARKS if item.get_closest_marker(m)]
    report.user_properties.append(("lane_marks", " ".join(marks)))
    if report.skipped and "slurm" in marks and os.environ.get(REQUIRE_SLURM_ENV) == "1":
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = (f"{REQUIRE_SLURM_ENV}=1 (a SLURM was started for this run, .ci/run), "
                           f"but this slurm test skipped: {reason}")
    return report


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """Collect each phase's time (on the controller, with xdist: the reports of every worker)."""
    entry = _tests.setdefault(report.nodeid, {"seconds": 0.0, "outcome": "passed", "marks": ""})
    entry["seconds"] += report.duration
    entry["marks"] = dict(report.user_properties).get("lane_marks", entry["marks"])
    if report.failed:
        entry["outcome"] = "error" if report.when != "call" else "failed"
    elif report.skipped and entry["outcome"] == "passed":
        entry["outcome"] = "skipped"


def durations_text(tests: dict[str, dict], args: list[str], exitstatus: int, wall_s: float) -> str:
    rows = sorted(tests.items(), key=lambda kv: -kv[1]["seconds"])
    total = sum(t["seconds"] for _, t in rows)
    lines = [
        "# test durations of the last pytest run (tests/conftest.py), slowest first; seconds = setup + call + teardown",
        f"# pytest {' '.join(args)}",
        f"# {len(rows)} tests, exit status {exitstatus}, {wall_s:.1f} s wall, {total:.1f} s summed over tests, "
        f"finished {time.strftime('%Y-%m-%d %H:%M:%S')}",
        f"{'seconds':>9}  {'outcome':8} {'marks':16} test",
    ]
    lines += [f"{t['seconds']:9.2f}  {t['outcome']:8} {t['marks'] or '-':16} {nodeid}" for nodeid, t in rows]
    unmarked = [(n, t) for n, t in rows if not t["marks"] and t["seconds"] > UNMARKED_SLOW_S]
    if unmarked:
        lines.append(f"# slower than {UNMARKED_SLOW_S:.0f} s without a lane mark (mark them @pytest.mark.slow):")
        lines += [f"#   {t['seconds']:.1f} s  {n}" for n, t in unmarked]
    return "\n".join(lines) + "\n"


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if hasattr(session.config, "workerinput") or not _tests:  # an xdist worker, or nothing ran
        return
    args = [str(a) for a in session.config.invocation_params.args]
    text = durations_text(_tests, args, int(exitstatus), time.time() - _started)
    try:
        DURATIONS_FILE.parent.mkdir(parents=True, exist_ok=True)
        part = DURATIONS_FILE.with_name(f"{DURATIONS_FILE.name}.{os.getpid()}.part")
        part.write_text(text)
        part.replace(DURATIONS_FILE)  # whole, even with several runs at once
    except OSError as exc:
        print(f"\ncould not write {DURATIONS_FILE}: {exc}", file=sys.stderr)
