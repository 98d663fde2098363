"""Helpers of the workflow tests: a temporary copy of the workflow and snakemake runs on it."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
LIB = ROOT / "workflow" / "lib"
if str(LIB) not in sys.path:
    sys.path.insert(0, str(LIB))
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
COPIED = ("Snakefile", "workflow", "config", "simcore", "analysis", "profiles")


def load_yaml(path: Path) -> dict:
    return yaml.safe_load(Path(path).read_text())


def copy_project(dest: Path) -> Path:
    """Copy the workflow, its configs and the packages it imports into ``dest`` (no results)."""
    dest.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        elif src.is_file():
            shutil.copy2(src, dest / name)
    (dest / "analysis").mkdir(exist_ok=True)
    return dest


def snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run ``python -m snakemake`` in ``workdir`` (its profiles/default applies, as for a user)."""
    cmd = [sys.executable, "-m", "snakemake", "--directory", str(workdir), "--snakefile",
           str(workdir / "Snakefile"), *args]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


_STATS_ROW = re.compile(r"^(\w+)\s+(\d+)\s*$")


def job_counts(proc: subprocess.CompletedProcess) -> dict[str, int]:
    """Jobs per rule from the 'Job stats' table of a (dry) run; {} when nothing is to be done."""
    text = proc.stdout + "\n" + proc.stderr
    if "Job stats:" not in text:
        return {}
    table = text.split("Job stats:", 1)[1]
    counts: dict[str, int] = {}
    for line in table.splitlines()[3:]:
        m = _STATS_ROW.match(line.strip())
        if not m:
            break
        if m.group(1) != "total":
            counts[m.group(1)] = int(m.group(2))
    return counts


@pytest.fixture
def project(tmp_path: Path) -> Path:
    return copy_project(tmp_path / "ringshear")
