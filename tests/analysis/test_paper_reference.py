"""The comparison of the campaign with the paper-scale run (analysis.paper_reference): errors, corrections, table."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from analysis import paper_reference as PR
from analysis.report_rows import Measure
from analysis.study.predict import knob_biases

ROOT = Path(__file__).resolve().parents[2]
MODELS = json.loads((ROOT / "reports" / "accuracy" / "data" / "models.json").read_text())
CAMPAIGN = {"wedge_angle_deg": 30.0, "dt_fraction": 11.4, "f_o": 0.05, "t_start": 1.0, "window_snapshots": 21.0,
            "k_n": 100.0, "bin_size": 0.0025}
PAPER_SCALE = dict(CAMPAIGN, wedge_angle_deg=90.0, f_o=0.01, t_start=2.0, window_snapshots=61.0, dt_fraction=10.4)


def test_one_seed_error_is_the_larger_of_the_own_se_and_the_campaign_scatter_scaled_by_particle_number():
    campaign = Measure(0.5, 0.01, None, 3)                      # sd = 0.01 sqrt(3)
    scaled = 0.01 * math.sqrt(3) * math.sqrt(1000 / 4000)
    assert PR.one_seed_error(campaign, Measure(0.5, 0.002, None, 1), 1000, 4000) == pytest.approx(scaled)
    assert PR.one_seed_error(campaign, Measure(0.5, 0.02, None, 1), 1000, 4000) == pytest.approx(0.02)
    # one campaign seed has no scatter to scale: the run's own SE
    assert PR.one_seed_error(Measure(0.5, 0.01, None, 1), Measure(0.5, 0.002, None, 1), 1000, 4000) == 0.002
    assert math.isnan(PR.one_seed_error(None, Measure(0.5, math.nan, None, 1), 1000, 4000))


def test_values_beyond_the_studys_range_are_held_at_its_end_and_named():
    ranges = PR.measured_ranges(MODELS)
    assert ranges["f_o"] == (0.01, 0.2) and ranges["wedge_angle_deg"] == (15.0, 30.0)
    held, names = PR.held_settings(PAPER_SCALE, ranges)
    assert held["wedge_angle_deg"] == 30.0 and held["f_o"] == 0.01 and held["window_snapshots"] == 60.0
    assert any(n.startswith("wedge_angle_deg 90") for n in names) and not any(n.startswith("f_o") for n in names)


def test_the_correction_is_the_difference_of_the_two_runs_predicted_biases():
    # the same settings on both sides: nothing to correct, and no error added
    shift, se, held = PR.correction(MODELS, "mu_eff", {}, CAMPAIGN, CAMPAIGN)
    assert shift == 0.0 and se == 0.0 and held == []
    # only the rate differs: the shift is the rate model's bias at the campaign's f_o (0 at the paper's 0.01),
    # its SE that model's prediction SE there (the model's gradient vanishes at its reference)
    shift, se, _ = PR.correction(MODELS, "mu_eff", {}, CAMPAIGN, dict(CAMPAIGN, f_o=0.01))
    b, b_se = knob_biases(MODELS, {"f_o": 0.05})["mu_eff"]["rate"]
    assert shift == pytest.approx(b) and se == pytest.approx(b_se) and shift != 0.0
    # the ranges' ends widen with each cell's noise: the interior mean's bias does not correct them
    assert PR.correction(MODELS, "nu", {}, CAMPAIGN, PAPER_SCALE) is None
    # the prefactor falls as R_c grows: its shift is minus R_c's over R_s (H/R_s)^(5/2)
    ctx = {"R_s": 0.085, "H": 0.036}
    r_c, _, _ = PR.correction(MODELS, "R_c", ctx, CAMPAIGN, dict(CAMPAIGN, f_o=0.01)) or (None, None, None)
    a, _, _ = PR.correction(MODELS, "prefactor_height", ctx, CAMPAIGN, dict(CAMPAIGN, f_o=0.01))
    b_rc = knob_biases(MODELS, {"f_o": 0.05})["R_c"]["rate"][0]
    assert r_c is None                                      # R_c is no row key of its own
    assert a == pytest.approx(-b_rc / (0.085 * (0.036 / 0.085) ** 2.5))
    # rows no model measures, and differences of two runs, are not corrected
    assert PR.correction(MODELS, "g2", ctx, CAMPAIGN, PAPER_SCALE) is None
    assert PR.correction(MODELS, "narrower", ctx, CAMPAIGN, PAPER_SCALE) is None


def test_difference_in_combined_errors_for_values_ranges_and_log_rows():
    assert PR.difference_sigma("mu_eff", 0.30, 0.03, 0.34, 0.04) == pytest.approx(0.04 / 0.05)
    # a range: the end that differs most, with its sign
    assert PR.difference_sigma("nu", (0.60, 0.66), 0.01, (0.58, 0.665), 0.0) == pytest.approx(-2.0)
    # an unknown error on either side: no significance, rather than the other side's alone
    assert math.isnan(PR.difference_sigma("mu_eff", 0.30, math.nan, 0.34, 0.04))
    # relative SEs: compared in logarithms
    assert PR.difference_sigma("gamma_dot_c", 0.01, 0.1, 0.02, 0.0) == pytest.approx(math.log(2) / 0.1)
    assert math.isnan(PR.difference_sigma("mu_eff", math.nan, 0.1, 0.3, 0.1))


def test_the_reference_heights_prefactor_and_agreement_term_with_the_seeds_behind_their_error():
    import xarray as xr

    H = [0.02, 0.0387]
    scaling = xr.Dataset({"shift": ("H", [0.05, 0.18]), "shift_law": ("H", [0.03, 0.2]),
                          "shift_se": ("H", [0.002, 0.01]), "n_seeds": ("H", [3, 3]),
                          "errors_across_seeds": ("H", [1, 1]), "H_nominal": ("H", H)}, coords={"H": H})
    a, agreement = PR.height_entries(0.0, scaling, 0.0387)
    assert a.key == "prefactor_height" and a.measure.value == pytest.approx(0.9)
    assert a.measure.se == pytest.approx(0.05)
    assert a.measure.n == 3 and a.measure.paper == 0.8
    assert agreement.measure.value == pytest.approx(0.9) and agreement.measure.paper == 0.8
    assert a.verdict == "inconclusive"                  # 0.9 ± 0.05 against 0.8 ± 0.05: within 2 SE of the edge
    one = scaling.assign(errors_across_seeds=("H", [0, 0]))
    assert PR.height_entries(0.0, one, 0.0387)[0].measure.n == 1


@pytest.fixture(scope="module")
def default_runs():
    return PR.load_runs(ROOT / "reports" / "default")


def test_a_run_compared_with_itself_differs_by_nothing_in_every_row(default_runs):
    rows = PR.comparison_rows(default_runs, default_runs, MODELS)
    z = np.array([r.difference_sigma for r in rows])
    assert len(rows) > 60 and np.isfinite(z).sum() > 40
    assert np.allclose(z[np.isfinite(z)], 0.0, atol=1e-9)
    assert {r.mu for r in rows} == {0.0, 0.4, "0.4 − 0"}
    heights = [r for r in rows if r.quantity.startswith("a at the reference height")]
    assert len(heights) == 2 and all(r.reference != "not run" for r in heights)


def test_the_comparison_report_is_written_whole_with_a_row_per_claim_row(default_runs, tmp_path):
    report = tmp_path / "paper-reference"
    report.mkdir()
    record = {"scenes": {"H0.03_mu0_s1": {"wall_s": 3600.0, "cpu_s": 7000.0, "peak_rss_mb": 900.0}}}
    md, html = PR.write_comparison(report, ROOT / "reports" / "default", MODELS, run_record=record,
                                   runs=(default_runs, default_runs))
    text = md.read_text()
    assert text.startswith("# ringshear: the reduced chain against a run at the paper's scale")
    assert text.count("\n| ") - 2 >= 60                       # the table's rows and the cost table's
    assert "| H0.03_mu0_s1 | 60 | 1.94 | 900 |" in text
    assert "No row differs by more than 2 combined errors." in text
    assert html.read_text().startswith("<!DOCTYPE html>")
    assert not list(report.glob(".*.part"))


def _fake_run(work: Path) -> None:
    """A finished run's working directory with two heights, their scaling groups, jobs (the figures and report of
    another run of the same directory among them) and per-scene files."""
    for rel in ("ensemble/H0.03_mu0.nc", "ensemble/H0.012_mu0.nc", "ensemble/H0.03_mu0.4.nc", "scaling/mu0.nc",
                "scaling/mu0.4.nc", "benchmarks/shear/H0.03_mu0_s1.tsv", "benchmarks/shear/H0.012_mu0_s1.tsv",
                "benchmarks/scaling/mu0.tsv", "benchmarks/scaling/mu0.4.tsv", "benchmarks/figures/figures.tsv",
                "benchmarks/report/report.tsv", "H0.03_mu0_s1/fields.nc",
                "H0.03_mu0_s1/bands.nc", "H0.03_mu0_s1/shear.nc", "H0.012_mu0_s1/fields.nc"):
        (work / "results" / rel).parent.mkdir(parents=True, exist_ok=True)
        (work / "results" / rel).write_bytes(rel.encode())


def test_collect_only_copies_the_named_ensembles_their_groups_jobs_and_run_files(tmp_path):
    from analysis.rebuild import collect_report_data

    _fake_run(tmp_path / "work")
    out = tmp_path / "report"
    counts = collect_report_data(tmp_path / "work", out, only=["H0.03_mu0"], runs=True)
    files = sorted(str(p.relative_to(out / "data")) for p in (out / "data").rglob("*") if p.is_file())
    assert files == ["benchmarks/scaling/mu0.tsv", "benchmarks/shear/H0.03_mu0_s1.tsv", "ensemble/H0.03_mu0.nc",
                     "runs/H0.03_mu0_s1/bands.nc", "runs/H0.03_mu0_s1/fields.nc", "scaling/mu0.nc"]
    assert counts == {"ensemble": 1, "scaling": 1, "benchmarks": 2, "runs": 2}
    with pytest.raises(FileNotFoundError, match="H9_mu0.*allowed: H0.012_mu0"):
        collect_report_data(tmp_path / "work", tmp_path / "other", only=["H9_mu0"])
    assert not (tmp_path / "other").exists()


def test_a_report_with_a_campaign_is_rebuilt_as_the_comparison(tmp_path, monkeypatch):
    import analysis.figures
    from analysis.rebuild import COMPARISON_FILE, rebuild_report

    monkeypatch.setattr(analysis.figures, "make_figures", lambda **kw: {})     # the figures have tests of their own
    for name in ("reproduction", "paper-reference"):
        for rel in ("ensemble/H0.03_mu0.nc", "scaling/mu0.nc"):
            (tmp_path / name / "data" / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / name / "data" / rel).write_bytes((ROOT / "reports" / "default" / "data" / rel).read_bytes())
    (tmp_path / "paper-reference" / "data" / COMPARISON_FILE).write_text(json.dumps({"campaign": "reproduction"}))
    models = ROOT / "reports" / "accuracy" / "data" / "models.json"
    (tmp_path / "paper-reference" / "data" / COMPARISON_FILE).write_text(json.dumps({"campaign": "nowhere"}))
    with pytest.raises(ValueError, match="campaign = 'nowhere'"):
        rebuild_report(tmp_path / "paper-reference", models)
    (tmp_path / "paper-reference" / "data" / COMPARISON_FILE).write_text(json.dumps({"campaign": "reproduction"}))
    done = rebuild_report(tmp_path / "paper-reference", models)
    text = done["report"].read_text()
    assert text.startswith("# ringshear: the reduced chain against a run at the paper's scale")
    assert "[reproduction](../reproduction/report.md)" in text and "| 0.4 − 0 |" not in text


def _rate_scene(mu, stats):
    """A rate_scenes entry at H = 0.038 m measured at f_o = 0.01 and 0.05 s-1: {key: [(dev, dev_se), ...]}."""
    from analysis.study.rate_scenes import two_rate_model

    return {"fill_height": 0.038, "mu": mu, "friction": mu is None, "variable": "f_o", "rate_inertial": None,
            "f_o": [0.01, 0.05], "seeds": [1, 2, 3], "wedge_angle_deg": 30.0, "R_i": 0.016,
            "statistics": {k: {"log": k in PR.LOG_KEYS, "ends": [
                {"dev": d, "dev_se": e, "n": 3, "per_seed": [], "model": two_rate_model(k, d, e, 0.01, 0.05).to_dict()}
                for d, e in ends]} for k, ends in stats.items()}}


def test_the_rate_measured_at_the_campaigns_scene_corrects_its_rows_per_end_and_replaces_the_study_rate():
    scenes = {"H0.038_mu0": _rate_scene(0.0, {"nu": [(-0.004, 0.001), (0.002, 0.001)], "mu_eff": [(0.01, 0.002)],
                                              "gamma_dot_c": [(math.log(2.0), 0.1)],
                                              "surface_R_c": [(0.001, 0.0002)]}),
              "H0.038_friction": _rate_scene(None, {"g2_friction": [(0.03, 0.01)]})}
    models = dict(MODELS, rate_scenes={"definition": "test", "scenes": scenes})
    ctx = {"R_s": 0.085, "H": 0.036, "fill_height": 0.038}
    paper = dict(CAMPAIGN, f_o=0.01)
    # a range row no study model measures: corrected per end by the rate measured on its own ends
    shift, se, held = PR.correction(models, "nu", ctx, CAMPAIGN, paper, 0.0)
    assert shift == pytest.approx((-0.004, 0.002)) and se == pytest.approx(0.001) and held == []
    assert PR._shifted("nu", (0.64, 0.70), shift) == pytest.approx((0.644, 0.698))
    # γ̇_c in ln: a rate that doubles it is corrected by halving
    shift, _, _ = PR.correction(models, "gamma_dot_c", ctx, CAMPAIGN, paper, 0.0)
    assert PR._shifted("gamma_dot_c", 0.04, shift) == pytest.approx(0.02)
    # a row the study's models measure: the rate is the scene's, the other knobs the study's (no f_o twice)
    shift, se, _ = PR.correction(models, "mu_eff", ctx, CAMPAIGN, dict(paper, wedge_angle_deg=15.0), 0.0)
    others, others_se, _ = PR.correction(MODELS, "mu_eff", ctx, CAMPAIGN, dict(CAMPAIGN, wedge_angle_deg=15.0))
    assert shift == pytest.approx(0.01 + others) and se == pytest.approx(math.hypot(0.002, others_se))
    # the prefactor reads the band centre: minus R_c's shift over R_s (H/R_s)^(5/2)
    a, _, _ = PR.correction(models, "prefactor_height", ctx, CAMPAIGN, paper, 0.0)
    assert a == pytest.approx(-0.001 / (0.085 * (0.036 / 0.085) ** 2.5))
    # the friction rows read the friction entry; another μ, or the same rate on both sides, has no rate term
    assert PR.correction(models, "g2_friction", ctx, CAMPAIGN, paper, "0.4 − 0")[0] == pytest.approx(0.03)
    assert PR.correction(models, "nu", ctx, CAMPAIGN, paper, 0.4) is None
    assert PR.correction(models, "nu", ctx, CAMPAIGN, CAMPAIGN, 0.0)[0] == pytest.approx((0.0, 0.0))


def test_the_correction_reads_the_causes_rate_term_and_falls_back_where_it_cannot_be_used():
    from analysis.causes import row_rate_term

    scenes = {"H0.038_mu0": _rate_scene(0.0, {"nu": [(-0.004, 0.001), (0.002, 0.003)],
                                              "surface_R_c": [(0.001, 0.0002)], "mu_eff": [(0.01, 0.0)]})}
    models = dict(MODELS, rate_scenes={"definition": "test", "scenes": scenes})
    ctx = {"R_s": 0.085, "H": 0.036, "fill_height": 0.038}
    paper = dict(CAMPAIGN, f_o=0.01)
    # one rate term for both: the signed shift per end in the row's units, the larger end's SE as an end's
    for key in ("nu", "prefactor_height"):
        r = row_rate_term(models, key, ctx, 0.0, CAMPAIGN["f_o"], paper["f_o"])
        shift, se, _ = PR.correction(models, key, ctx, CAMPAIGN, paper, 0.0)
        assert np.atleast_1d(shift) == pytest.approx(np.array(r.shift)) and se == pytest.approx(max(r.se))
    assert row_rate_term(models, "prefactor_height", ctx, 0.0, 0.05, 0.01).shift[0] < 0   # a falls as R_c grows
    assert row_rate_term(models, "nu", ctx, 0.0, 0.05, 0.01).se == pytest.approx((0.001, 0.003))
    # every seed moved alike (SE 0) by a nonzero shift: its precision unknown, the study's models correct the row
    r = row_rate_term(models, "mu_eff", ctx, 0.0, 0.05, 0.01)
    assert "SE is 0 for a nonzero shift" in r.unusable
    assert PR.correction(models, "mu_eff", ctx, CAMPAIGN, paper, 0.0) == PR.correction(MODELS, "mu_eff", ctx,
                                                                                      CAMPAIGN, paper, 0.0)


def test_the_cost_table_gives_each_scenes_measured_cost_and_its_note():
    record = {"scenes": {"H0.0387_mu0_s1": {"wall_s": 3600.0, "cpu_s": 7200.0, "peak_rss_mb": 312.0,
                                            "simulated_s": 50.0, "host": "2 cores", "load": "1.1-3.5",
                                            "note": "three segments"}}}
    lines = PR.cost_lines(record)
    assert lines[2] == "| H0.0387_mu0_s1 | 60 | 2 | 312 | 50 | 2 cores | 1.1-3.5 |"
    assert "- H0.0387_mu0_s1: three segments" in lines
    assert PR.cost_lines(None) == [] and PR.cost_lines({"scenes": {}}) == []
