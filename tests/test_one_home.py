"""Each rule has one home: a second copy of it anywhere in the project's code fails here.

The rules: the band's strain-rate threshold (analysis.paper.band_threshold), a sphere's volume and mass
(simcore.spheres), the energy-balance residual (simcore.energy), opening an output with its schema checks
(analysis.files.open_output; simcore.ncio below it), the validator of a closed schema
(simcore.closed_schema), number formatting (one module of analysis), and the small dict helpers of the
workflow and the study (analysis.scene_dicts).
"""
import ast
import functools
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CODE = sorted(p for folder in ("simcore", "analysis", "workflow", "benchmarks", "docs")
              for p in (ROOT / folder).rglob("*.py") if "__pycache__" not in p.parts)


def _where(pattern: str) -> set[str]:
    rx = re.compile(pattern)
    return {p.relative_to(ROOT).as_posix() for p in CODE if rx.search(p.read_text())}


@pytest.mark.parametrize("what, pattern, homes", [
    ("the band threshold", r"GAMMA_DOT_BAND\s*\*|\*\s*GAMMA_DOT_BAND", {"analysis/paper.py"}),
    ("a sphere's volume", r"4(\.0)?\s*/\s*3(\.0)?\s*\*\s*(math|np)\.pi", {"simcore/spheres.py"}),
    ("the energy-balance residual", r"W\s*-\s*D\s*-\s*dE\)", {"simcore/energy.py"}),
    ("opening a checked output", r"open_checked\(", {"simcore/ncio.py", "analysis/files.py"}),
    ("a schema validator", r"Draft202012Validator\(", {"simcore/closed_schema.py"}),
])
def test_one_home(what, pattern, homes):
    assert _where(pattern) == homes, f"{what} is written outside its home {sorted(homes)}"


@functools.lru_cache(maxsize=1)
def _definitions() -> dict[str, list[str]]:
    """Function and class name -> the files that define it (read once)."""
    out: dict[str, list[str]] = {}
    for p in CODE:
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                out.setdefault(node.name, []).append(p.relative_to(ROOT).as_posix())
    return out


def _defined(name: str) -> list[str]:
    return _definitions().get(name, [])


@pytest.mark.parametrize("name", ["fmt_number", "fmt_pm", "deep_merge", "canonical_json", "drop_none",
                                  "energy_balance", "sphere_mass", "sphere_volume", "band_threshold", "in_band",
                                  "open_output", "fill_defaults", "range_text", "schema_errors", "axis_angle_deg"])
def test_defined_once(name):
    assert len(_defined(name)) == 1, f"{name} is defined in {_defined(name)}"
