"""The causes of unreproduced claims: measured from the accuracy study's models, or the table's hypothesis."""
import math

import pytest

from analysis.study.predict import bias_bound, knob_x
from analysis.causes import TABLE, Finding, cause_lines, explain, run_settings

#: a rate model of C, linear in the band's inertial number: C falls by 10 per unit of I, I = 1e-3 (f_o/0.01)
MODELS = {
    "rate_inertial": {"I_slow": 1e-3, "f_o_slow": 0.01, "b": 1.0},
    "bias": {"rate": {"C": {"knob": "rate", "quantity": "C", "form": "linear", "x_ref": 1e-3,
                            "params": {"b": -10.0}, "params_se": {"b": 1.0}, "n_points": 4, "chi2": 1.0,
                            "chi2_per_dof": 0.5, "note": "", "covariance": [[1.0]]}}},
    "reference": {"dt": 1e-5, "dt_over_tc": 0.05, "settings": {"f_o": 0.1, "k_n": 100.0}},
}


def test_the_rate_bias_is_the_model_at_the_runs_inertial_number():
    # f_o = 0.1: I = 1e-2, bias = -10 (1e-2 - 1e-3) = -0.09, SE = 1 x 9e-3
    assert knob_x(MODELS, "rate", 0.1) == pytest.approx(1e-2)
    b = bias_bound(MODELS, {"f_o": 0.1})["C"]
    assert b.signed == pytest.approx(-0.09) and b.bound == pytest.approx(0.09) and b.se == pytest.approx(9e-3)
    assert bias_bound(MODELS, {"f_o": 0.01})["C"].bound == 0.0   # the paper's rate: no reduction


def test_a_deviation_within_the_reductions_reach_is_a_measured_reduction():
    cause, line = explain(Finding(0.4, "C", "C range", "disagrees", 0.05, {}), MODELS, {"f_o": 0.1})
    assert cause.kind == "reduction" and cause.measured and "rate" in cause.text
    assert "0.09" in line


def test_a_deviation_beyond_the_reductions_reach_keeps_the_tables_cause():
    cause, line = explain(Finding(0.4, "C", "C range", "disagrees", 1.5, {}), MODELS, {"f_o": 0.1})
    assert cause == TABLE["C"] and not cause.measured
    assert line.endswith("do not explain it")


def test_without_the_study_every_cause_is_the_tables_and_agreeing_rows_get_none():
    findings = [Finding(0.0, "g2", "g2", "disagrees", 0.1, {}), Finding(0.0, "H", "H", "agrees", -0.1, {})]
    text = "\n".join(cause_lines(findings, None, None))
    assert "g2 (disagrees): **definition**, hypothesis" in text
    assert "H (agrees)" not in text
    assert cause_lines([findings[1]], MODELS, {"f_o": 0.1}) == []


def test_run_settings_translate_the_scene_into_the_studys_knobs():
    scene = {"geometry": {"wedge_angle_deg": 30.0}, "shear": {"f_o": 0.05}, "numerics": {"dt": 2e-5},
             "material": {"k_n": 100.0}}
    s = run_settings(scene, (2.0, 4.0, 21), MODELS, 0.0025)
    # t_c,min = 1e-5 / 0.05 = 2e-4 s: dt = t_c/10; the window starts at 2 s x 0.05/0.1 = 1 s of the study's time
    assert s["dt_fraction"] == pytest.approx(10.0) and s["t_start"] == pytest.approx(1.0)
    assert s["window_snapshots"] == 21 and s["wedge_angle_deg"] == 30 and s["bin_size"] == 0.0025
    softer = run_settings(dict(scene, material={"k_n": 25.0}), (2.0, 4.0, 21), MODELS, None)
    assert softer["dt_fraction"] == pytest.approx(20.0) and "bin_size" not in softer   # t_c grows as 1/sqrt(k_n)
    assert not math.isnan(softer["f_o"])


def test_an_inconclusive_claim_is_unresolved_and_another_mus_explanation_a_hypothesis():
    cause, line = explain(Finding(0.4, "C", "C range", "inconclusive", 0.05, {}), MODELS, {"f_o": 0.1})
    assert cause.kind == "unresolved" and "0.09" in line
    cause, _ = explain(Finding(0.0, "C", "C range", "disagrees", 0.05, {}), MODELS, {"f_o": 0.1})
    assert cause.kind == "reduction" and not cause.measured and "μ = 0.4" in cause.text
