"""docs/outputs.md is the page docs/make_outputs.py renders from the one schema table (regenerate, never edit)."""
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_committed_outputs_page_is_current():
    spec = importlib.util.spec_from_file_location("make_outputs", ROOT / "docs" / "make_outputs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert (ROOT / "docs" / "outputs.md").read_text() == module.markdown(), (
        "docs/outputs.md is stale: run .venv/bin/python docs/make_outputs.py > docs/outputs.md")


def test_every_kind_the_analysis_writes_is_on_the_page():
    text = (ROOT / "docs" / "outputs.md").read_text()
    for kind in ("packing", "shear", "fields", "bands", "scaling", "ensemble", "accuracy"):
        assert f"\n## {kind}\n" in text
