"""Rebuilding a committed report from its data/ alone (python -m ringshear_workflow rebuild-report DIR)."""
import shutil
from pathlib import Path

import pytest

from analysis import ensemble as E
from analysis.files import open_output
from analysis.number_format import fmt_pm
from analysis.rebuild import REDRAWN, SNAPSHOT_FIGURE
from analysis.report_rows import bare_verdict
from ringshear_workflow.__main__ import main

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "reports" / "default"      # a real run's committed data: 3 seeds per (H, mu)


@pytest.fixture(scope="module")
def rebuilt(tmp_path_factory):
    """The committed default run laid out as a finished run's working directory, collected into a report
    folder (collect-report) and rebuilt from it (rebuild-report)."""
    work, out = tmp_path_factory.mktemp("run"), tmp_path_factory.mktemp("rebuilt") / "default"
    shutil.copytree(COMMITTED / "data", work / "results")
    (work / "results" / "particles.nc").write_bytes(b"not copied")   # snapshots stay behind
    (work / "reports" / "figures").mkdir(parents=True)
    for p in (COMMITTED / "figures").glob(f"{SNAPSHOT_FIGURE}.*"):
        shutil.copy(p, work / "reports" / "figures" / p.name)
    assert main(["collect-report", str(out), "--from", str(work)]) == 0
    assert sorted(p.name for p in (out / "data").iterdir()) == ["benchmarks", "ensemble", "scaling"]
    assert main(["rebuild-report", str(out), "--accuracy-models",
                 str(ROOT / "reports" / "accuracy" / "data" / "models.json")]) == 0
    return out


def test_the_rebuild_draws_every_figure_but_the_particles_and_keeps_fig1(rebuilt):
    for name in REDRAWN:
        png = rebuilt / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and (rebuilt / "figures" / f"{name}.rst").exists()
    assert (rebuilt / "figures" / f"{SNAPSHOT_FIGURE}.png").read_bytes() == \
        (COMMITTED / "figures" / f"{SNAPSHOT_FIGURE}.png").read_bytes()
    assert not list(rebuilt.glob(".rebuild-*")) and not list(rebuilt.glob(".report.rebuild*"))


def test_the_rebuilt_report_is_the_datas(rebuilt):
    text = (rebuilt / "report.md").read_text()
    ens = open_output(rebuilt / "data" / "ensemble" / "H0.03_mu0.4.nc", "ensemble")
    H = E.stat(ens, "H_measured")
    assert f"| H0.03_mu0.4 | 0.4 | 0.03 | {fmt_pm(H.mean, H.se, 4)}" in text
    assert "| prepare | 18 |" in text                       # the committed benchmark files: 18 packings
    # every reading's verdict other than "agrees" (and "not measured") of the tables has its cause (the claim
    # tables: from the first one on, after the findings' list of one verdict per claim)
    tables = text.split("## Why the claims")[0].split("| the paper says |", 1)[1]
    cells = [line.rsplit("|", 2)[-2].strip() for line in tables.splitlines() if line.startswith("| ")]
    verdicts = [bare_verdict(c) for c in cells if bare_verdict(c) in ("agrees", "disagrees", "inconclusive")]
    causes = [line for line in text.split("## Why the claims")[1].split("## Figures")[0].splitlines()
              if line.startswith("- μ")]
    assert len(causes) == sum(v != "agrees" for v in verdicts) > 0
    assert (rebuilt / "report.html").read_text().startswith("<!DOCTYPE html>")


def test_a_folder_without_data_is_refused_by_name(tmp_path, capsys):
    assert main(["rebuild-report", str(tmp_path)]) == 2
    assert "data/ensemble" in capsys.readouterr().err
    assert main(["rebuild-report", str(tmp_path / "missing")]) == 2
    assert main(["collect-report", str(tmp_path / "out"), "--from", str(tmp_path)]) == 2
    assert "results" in capsys.readouterr().err
