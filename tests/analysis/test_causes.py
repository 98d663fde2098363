"""The causes of unreproduced claims: measured from the accuracy study's models, or the table's hypothesis."""
import json
import math
from pathlib import Path

import pytest

from analysis.study.predict import bias_bound, knob_x
from analysis.causes import RATE_SCENES_NOTE, STUDY_QUANTITY, TABLE, Finding, cause_lines, explain, run_settings
from analysis.report_rows import Measure
from analysis.verdicts import assess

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


# ----------------------------------------------------------------------------- the rate measured at the row's scene

def _linear(knob, q, b, se, x_ref):
    """A study model dict: dev = b (x - x_ref), with b's SE ``se``."""
    return {"knob": knob, "quantity": q, "form": "linear", "x_ref": x_ref, "params": {"b": b},
            "params_se": {"b": se}, "n_points": 4, "chi2": 1.0, "chi2_per_dof": 0.5, "note": "",
            "covariance": [[se * se]]}


#: MODELS with more quantities and a second knob: at f_o = 0.05 (I = 5e-3) the rate moves C by -0.04 ± 0.004,
#: R_c by 2e-4 ± 2e-5 m and W by 4e-5 ± 4e-6 m; a 30° wedge (x_ref 15°) moves C by -0.015 ± 0.0015 and R_c by
#: 1.5e-4 ± 1.5e-5 m
STUDY = dict(MODELS, bias={
    "rate": {"C": MODELS["bias"]["rate"]["C"], "R_c": _linear("rate", "R_c", 0.05, 0.005, 1e-3),
             "W": _linear("rate", "W", 0.01, 0.001, 1e-3)},
    "wedge_angle_deg": {"C": _linear("wedge_angle_deg", "C", -1e-3, 1e-4, 15.0),
                        "R_c": _linear("wedge_angle_deg", "R_c", 1e-5, 1e-6, 15.0)}})
SETTINGS = {"f_o": 0.05, "wedge_angle_deg": 30.0}
#: a = (R_s − R_c)/R_s / (H/R_s)^(5/2) at R_s = 0.085 m, H = 0.039 m: dR_c moves a by −dR_c × 82.5 m-1
PREFACTOR_CONTEXT = {"R_s": 0.085, "H": 0.039, "fill_height": 0.038}
FINDINGS = [
    Finding(0.4, "C", "C range", "disagrees", 0.05, {"fill_height": 0.038}),
    Finding(0.0, "C", "C range", "disagrees", 0.05, {"fill_height": 0.038}),
    Finding(0.4, "C", "C range", "disagrees", 1.5, {"fill_height": 0.038}),
    Finding(0.4, "C", "C range", "inconclusive", 0.05, {"fill_height": 0.038}),
    Finding(0.0, "g2", "g2", "disagrees", 0.1, {"fill_height": 0.038}),
    Finding(0.4, "prefactor", "prefactor a", "disagrees", 0.02, PREFACTOR_CONTEXT),
    Finding(0.0, "prefactor", "prefactor a", "disagrees", 0.02, PREFACTOR_CONTEXT),
    Finding("0.4 − 0", "narrower", "narrower", "disagrees", 2e-5, {"fill_height": 0.038}),
    Finding(0.4, "tau_I_vs_p", "|τ|/p against I at fixed p", "disagrees", 0.1, {"fill_height": 0.038}),
    Finding(0.0, "H", "H", "agrees", -0.1, {"fill_height": 0.038}),
]

#: cause_lines(FINDINGS, …) without rate_scenes, made by running cause_lines on these fixtures: "study" with
#: STUDY and SETTINGS, "rate_only" with MODELS and SETTINGS, "none" without models
BEFORE_RATE_SCENES = json.loads((Path(__file__).parent / "causes_without_rate_scenes.json").read_text())


def test_without_rate_scenes_every_line_is_unchanged():
    assert cause_lines(FINDINGS, STUDY, SETTINGS) == BEFORE_RATE_SCENES["study"]
    assert cause_lines(FINDINGS, MODELS, SETTINGS) == BEFORE_RATE_SCENES["rate_only"]
    assert cause_lines(FINDINGS, None, None) == BEFORE_RATE_SCENES["none"]
    # settings per μ change nothing where a finding's μ has none; rate_scenes without the rows' statistics
    # change only the intro
    assert cause_lines(FINDINGS, STUDY, SETTINGS, {0.7: {"f_o": 0.01}}) == BEFORE_RATE_SCENES["study"]
    empty = dict(STUDY, rate_scenes={"definition": "", "scenes": {}})
    lines = cause_lines(FINDINGS, empty, SETTINGS)
    assert lines[2] == BEFORE_RATE_SCENES["study"][2] + RATE_SCENES_NOTE
    assert lines[:2] + lines[3:] == BEFORE_RATE_SCENES["study"][:2] + BEFORE_RATE_SCENES["study"][3:]


def _scene_stat(key, ends, rates=(0.01, 0.05), n=3):
    """A rate_scenes statistic: per end (dev, dev_se), its model the two-rate line through the pair
    (analysis.study.rate_scenes.two_rate_model)."""
    from analysis.study.rate_scenes import two_rate_model

    return {"log": False, "ends": [
        {"dev": d, "dev_se": e, "n": n, "per_seed": [d] * n,
         "model": two_rate_model(key, d, e, rates[0], rates[1]).to_dict()}
        for d, e in ends]}


def _scene(H, mu, stats, friction=False, n=3):
    return {"fill_height": H, "mu": mu, "friction": friction, "variable": "f_o", "rate_inertial": None,
            "f_o": [0.01, 0.05], "seeds": [1, 2, 3], "wedge_angle_deg": 30.0, "R_i": 0.016,
            "statistics": {k: _scene_stat(k, ends, n=n) for k, ends in stats.items()}}


#: the rate measured at the campaign's H = 38 mm (f_o = 0.05 against 0.01 s-1): the C range's ends move by
#: −0.41 ± 0.05 and −0.22 ± 0.06 at μ = 0 and by −0.01 ± 0.005 (both) at μ = 0.4; the surface R_c by
#: 3e-4 ± 2e-5 m at μ = 0; the friction rows' narrower by 5e-5 ± 1e-5 m and inward by 6e-5 ± 5e-6 m; |τ|/p
#: against I by 1e-3 ± 2e-3
SCENES = dict(STUDY, rate_scenes={"definition": "synthetic", "scenes": {
    "H0.038_mu0": _scene(0.038, 0.0, {"C": [(-0.41, 0.05), (-0.22, 0.06)], "surface_R_c": [(3e-4, 2e-5)]}),
    "H0.038_mu0.4": _scene(0.038, 0.4, {"C": [(-0.01, 0.005), (-0.01, 0.005)],
                                        "tau_I_vs_p": [(1e-3, 2e-3)]}),
    "H0.038_friction": _scene(0.038, None, {"narrower": [(5e-5, 1e-5)], "inward": [(6e-5, 5e-6)]},
                              friction=True)}})
AT38 = {"fill_height": 0.038}
#: the paper's C range of the synthetic rows: its tolerance is 0.25 × its span = 0.5 at each end
C_PAPER = (4.0, 6.0)


def _with(name, entry):
    """SCENES with its entry ``name`` replaced."""
    return dict(SCENES, rate_scenes=dict(SCENES["rate_scenes"], scenes=dict(SCENES["rate_scenes"]["scenes"],
                                                                               **{name: entry})))


def _row(mu, key, value, se, paper, context=AT38, quantity=None):
    """The Finding of a row of ``value`` ± ``se`` against ``paper``, its verdict and excess as the report assesses
    them (analysis.verdicts.assess), its Measure in its context."""
    _, verdict, excess = assess(key, value, se, paper)
    return Finding(mu, key, quantity or key, verdict, excess, dict(context, measure=Measure(value, se, paper, 3)))


def _c_low(excess, se=0.03, context=AT38, mu=0.0):
    """A C range whose low end lies ``excess`` beyond the tolerance, its high end on the paper's."""
    return _row(mu, "C", (C_PAPER[0] - 0.5 - excess, C_PAPER[1]), se, C_PAPER, context, "C range")


def test_a_rate_measured_at_the_rows_own_scene_explains_it_for_mu_0_too():
    cause, line = explain(_c_low(0.30), SCENES, SETTINGS)
    assert cause == ("reduction", True, "the rate carries it across the edge (measured on this row's statistic at "
                                        "H = 38 mm, μ = 0)")
    assert line == ("the rate (f_o = 0.05 against 0.01 s-1, 3 seed pairs; measured on this row's statistic at "
                    "H = 38 mm, μ = 0) moves the low end by -0.41 ± 0.05 and the high end by -0.22 ± 0.06; the other "
                    "reductions (30° wedge; the accuracy study's models at H = 12 mm, μ = 0.4, interior means) "
                    "predict |bias| ≤ 0.015 ± 0.0015, against 0.3 beyond the tolerance; less the rate's shift the "
                    "value is 3.61–6.22, inside the tolerance by 0.11 ± 0.058")
    # the edge: the low end less its shift, 0.41 beyond, within 2 SE = 2 hypot(0.03, 0.05) of the edge, alone
    edge = 0.41 + 2 * math.hypot(0.03, 0.05)
    assert explain(_c_low(edge - 0.005), SCENES, SETTINGS)[0].measured
    # beyond the rate alone, within the rate and the wedge's bound 0.015: the wedge's model is the study's, at
    # μ = 0.4 only: a hypothesis at μ = 0
    cause, _ = explain(_c_low(edge + 0.005), SCENES, SETTINGS)
    assert cause.kind == "reduction" and not cause.measured
    assert "(rate, wedge_angle_deg;" in cause.text and cause.text.endswith("if their effect at H = 12 mm, μ = 0.4 "
                                                                           "holds here")
    together = 0.41 + 0.015 + 2 * math.hypot(0.03, 0.05, 0.0015)
    assert explain(_c_low(together + 0.005), SCENES, SETTINGS)[0] == TABLE["C"]
    # the prefactor reads the surface R_c: a moves by −82.5 m-1 × 3e-4 m = −0.0248 ± 0.0017 at μ = 0, so a value
    # below the paper's is corrected up
    k = 1.0 / (0.085 * (0.039 / 0.085) ** 2.5)
    assert STUDY_QUANTITY["prefactor"][1](PREFACTOR_CONTEXT) == pytest.approx(k)
    a = lambda e, sign=-1: _row(0.0, "prefactor", 0.8 + sign * (0.05 + e), 0.001, 0.8, PREFACTOR_CONTEXT, "a")  # noqa: E731
    cause, line = explain(a(0.02), SCENES, SETTINGS)
    assert cause.measured and "the surface band centre R_c at H = 38 mm, μ = 0" in cause.text
    assert f"moves it by {-3e-4 * k:.2g} ± {2e-5 * k:.2g} (the surface band centre R_c by 0.0003 ± 2e-05)" in line
    assert f"|bias| ≤ {1.5e-4 * k:.2g} ± {1.5e-5 * k:.2g}" in line and "surface erf fit" in line
    cause, _ = explain(a(0.03), SCENES, SETTINGS)                # 0.03 − 0.0248 > 2 SE: with the wedge's bound
    assert cause.kind == "reduction" and not cause.measured and "(rate, wedge_angle_deg;" in cause.text
    assert explain(a(0.02, +1), SCENES, SETTINGS)[0] == TABLE["prefactor"]     # above the paper: moved further
    # the friction rows' difference is measured itself: no √2 of a single run's bias
    cause, line = explain(_row("0.4 − 0", "narrower", 6e-5, 5e-6, None), SCENES, SETTINGS)
    assert cause.measured and "μ = 0.4 − 0" in cause.text and "it by 5e-05 ± 1e-05" in line
    # a height the scene did not measure: held, named, and no longer a measurement there
    cause, line = explain(_c_low(0.30, context={"fill_height": 0.02}), SCENES, SETTINGS)
    assert not cause.measured and "H = 20 mm held at 38 mm" in line and "holds at H = 20 mm" in cause.text


def test_a_rate_of_the_wrong_sign_does_not_explain_the_row():
    # C's ends moved up by the rate: the low end, below the paper's, is moved further from it by the correction
    up = _with("H0.038_mu0", _scene(0.038, 0.0, {"C": [(0.41, 0.05), (0.22, 0.06)]}))
    cause, line = explain(_c_low(0.30), up, SETTINGS)
    assert cause == TABLE["C"] and "less the rate's shift the value is 2.79–5.78, 0.71 ± 0.058 beyond" in line
    assert line.endswith("do not explain it (the rate measured on this row's statistic at its own H and μ)")
    # W(0.4) − W(0) = 6e-5 m where the paper says < 0; a rate that narrowed the frictional band moves it to 1.1e-4
    down = _with("H0.038_friction", _scene(0.038, None, {"narrower": [(-5e-5, 1e-5)]}, friction=True))
    finding = _row("0.4 − 0", "narrower", 6e-5, 5e-6, None)
    assert explain(finding, down, SETTINGS)[0] == TABLE["narrower"]
    assert explain(finding, SCENES, SETTINGS)[0].measured                     # the same size, the right sign


def test_a_rate_that_moves_only_the_end_inside_the_tolerance_does_not_explain_the_row():
    # the high end lies 0.30 beyond and is unmoved; the low end, on the paper's, moves by −0.41
    low_only = _with("H0.038_mu0", _scene(0.038, 0.0, {"C": [(-0.41, 0.05), (0.0, 0.02)]}))
    finding = _row(0.0, "C", (C_PAPER[0], C_PAPER[1] + 0.8), 0.03, C_PAPER, quantity="C range")
    assert finding.verdict == "disagrees" and finding.excess == pytest.approx(0.30)
    cause, line = explain(finding, low_only, SETTINGS)
    assert cause == TABLE["C"] and "the value is 4.41–6.8, 0.3 ± 0.036 beyond the tolerance" in line
    # the scene's high end moved down too: the correction moves it further out
    assert explain(finding, SCENES, SETTINGS)[0] == TABLE["C"]


def test_the_friction_rows_count_the_rate_alone_the_other_reductions_cancel():
    # R_c(0.4) − R_c(0) = 1e-4 m where the paper says < 0; less the rate's 6e-5 it is 4e-5, beyond 2 SE; the
    # study's R_c wedge bias (√2 × 1.5e-4 m for one run) is shared by both runs and must not close the gap
    finding = _row("0.4 − 0", "inward", 1e-4, 2e-6, None)
    cause, line = explain(finding, SCENES, SETTINGS)
    assert cause == TABLE["inward"]
    assert "(the other reductions are shared by both runs: their bias cancels in the difference)" in line
    assert "predict |bias|" not in line and "wedge" not in line
    # without the rate scene the study's path is unchanged (√2 of a single run, the golden lines)
    assert "predict |bias| ≤" in explain(finding, STUDY, SETTINGS)[1]


def test_a_rate_term_that_cannot_be_used_is_named_and_the_study_used():
    # one finite seed pair: no SE; every seed moved alike by a nonzero shift: SE 0, its precision unknown
    for end, n, why in (((-0.2, math.nan), 1, "an end's SE is not finite (1 seed pair)"),
                        ((-0.2, 0.0), 3, "an end's SE is 0 for a nonzero shift (3 seed pairs): every seed moved "
                                         "alike, so its precision is unknown")):
        models = _with("H0.038_mu0.4", _scene(0.038, 0.4, {"C": [end, end], "mu_eff": [end]}, n=n))
        finding = _c_low(0.05, se=0.01, mu=0.4)
        study = explain(finding, STUDY, SETTINGS)
        cause, line = explain(finding, models, SETTINGS)
        assert finding.verdict == "disagrees" and cause == study[0] and study[1]
        assert line == (study[1] + "; the rate measured on this row's statistic at H = 38 mm, μ = 0.4 is not used: "
                        f"{why}; the rate's term above is the study's model")
        # a row the study does not measure: the note alone
        cause, line = explain(_row(0.4, "mu_eff", 0.45, 0.01, 0.3), models, SETTINGS)
        assert cause == TABLE["mu_eff"] and line.startswith("the rate measured on this row's statistic") and why in line
    # a zero shift with SE 0 (the same two rates) is a measurement: kept
    cause, line = explain(_c_low(0.30), SCENES, dict(SETTINGS, f_o=0.01))
    assert "moves the low end by 0 ± 0" in line and "not used" not in line and cause == TABLE["C"]


def test_a_small_measured_rate_keeps_the_tables_cause():
    cause, line = explain(_c_low(1.5, mu=0.4), SCENES, SETTINGS)
    assert cause == TABLE["C"]
    assert "moves the low end by -0.01 ± 0.005" in line and "0.055" not in line     # the rate is not counted twice
    assert line.endswith(": the measured reductions do not explain it (the rate measured on this row's statistic "
                         "at its own H and μ)")
    # a row the study's models do not measure gets the rate's term alone
    finding = _row(0.4, "tau_I_vs_p", 0.1, 0.02, None, quantity="|τ|/p against I")
    cause, line = explain(finding, SCENES, SETTINGS)
    assert cause == TABLE["tau_I_vs_p"] and "other reductions" not in line and "it by 0.001 ± 0.002" in line
    # an inconclusive row stays unresolved, with the measured terms beside it
    inconclusive = _c_low(0.04)
    assert inconclusive.verdict == "inconclusive"
    cause, line = explain(inconclusive, SCENES, SETTINGS)
    assert cause.kind == "unresolved" and "-0.41 ± 0.05" in line
    # a row without a scene entry (g2) or a finding without its fill height keeps today's path
    assert explain(Finding(0.4, "C", "C range", "disagrees", 0.05, {}), SCENES, SETTINGS) == \
        explain(Finding(0.4, "C", "C range", "disagrees", 0.05, {}), STUDY, SETTINGS)
    # a finding without its value: the rate's sign cannot be applied, nothing is explained by it
    cause, line = explain(Finding(0.0, "C", "C range", "disagrees", 0.30, AT38), SCENES, SETTINGS)
    assert cause == TABLE["C"] and line.endswith("the rate's measured shift cannot be applied to this row's value")
    # each μ's own settings: at μ = 0's f_o = 0.01 the rate adds nothing
    text = "\n".join(cause_lines([_c_low(0.30)], SCENES, SETTINGS, {0.0: {"f_o": 0.01, "wedge_angle_deg": 30.0}}))
    assert RATE_SCENES_NOTE in text and "f_o = 0.01 against 0.01 s-1" in text and "do not explain it" in text
