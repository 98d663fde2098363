"""The rate's bias of a row's statistic at a scene (H, μ), from the models' rate_scenes (analysis.study.predict)."""
import math

import pytest

from analysis.study import SceneBias, scene_rate_bias
from analysis.study.models import fit_model
from analysis.study.predict import knob_x

#: the study's rate axis at H = 12 mm, μ = 0.4 is fitted in the band's inertial number
RATE_INERTIAL = {"I_slow": 1.5e-3, "f_o_slow": 0.01, "b": 1.0}


def _x(entry_variable, f_o):
    return f_o if entry_variable == "f_o" else knob_x({"rate_inertial": RATE_INERTIAL}, "rate", f_o)


def _statistic(key, ends, variable="f_o", rates=(0.01, 0.05), log=False):
    """A rate_scenes statistic with one end per (dev, dev_se) of ``ends``, each model fitted by the study's own
    fit through the measured pair (x_ref the slow rate's x)."""
    x_slow, x_fast = (_x(variable, f) for f in rates)
    return {"log": log, "ends": [
        {"dev": dev, "dev_se": se, "n": 3, "per_seed": [dev] * 3,
         "model": fit_model("linear", [x_fast], [dev], [se], x_ref=x_slow, knob="rate", quantity=key).to_dict()}
        for dev, se in ends]}


def _entry(H, mu, statistics, variable="f_o", friction=False, rates=(0.01, 0.05)):
    return {"fill_height": H, "mu": mu, "friction": friction, "variable": variable,
            "rate_inertial": RATE_INERTIAL if variable == "I_band" else None, "f_o": list(rates),
            "seeds": [1, 2, 3], "wedge_angle_deg": 30.0, "R_i": 0.016,
            "statistics": {k: _statistic(k, ends, variable, rates) for k, ends in statistics.items()}}


#: surface_R_c moves by 1 mm at 12 mm and 3 mm at 38 mm (μ = 0.4), by −2 mm at 38 mm (μ = 0); the C range's ends
#: by −0.4 and −0.2 at μ = 0; the friction rows' "narrower" by 0.5 mm
MODELS = {"rate_scenes": {"definition": "synthetic", "scenes": {
    "acc_rate": _entry(0.012, 0.4, {"surface_R_c": [(1e-3, 2e-4)]}, variable="I_band"),
    "H0.038_mu0.4": _entry(0.038, 0.4, {"surface_R_c": [(3e-3, 4e-4)]}),
    "H0.038_mu0": _entry(0.038, 0.0, {"surface_R_c": [(-2e-3, 3e-4)], "C": [(-0.4, 0.05), (-0.2, 0.06)]}),
    "H0.038_friction": _entry(0.038, None, {"narrower": [(5e-4, 1e-4)]}, friction=True),
}}}


def test_a_scene_rate_bias_depends_on_H_where_several_heights_exist():
    at38 = scene_rate_bias(MODELS, "surface_R_c", 0.038, 0.4, 0.05)
    assert isinstance(at38, SceneBias)
    assert at38.value == pytest.approx((3e-3,), rel=1e-12) and at38.se == pytest.approx((4e-4,), rel=1e-12)
    assert at38.heights == (0.038,) and at38.held == "" and at38.entries == ("H0.038_mu0.4",)
    # the study's entry predicts in I: I(0.05) = 7.5e-3, its slow rate's I = 1.5e-3 is the model's reference
    at12 = scene_rate_bias(MODELS, "surface_R_c", 0.012, 0.4, 0.05)
    assert at12.value == pytest.approx((1e-3,), rel=1e-12) and at12.se == pytest.approx((2e-4,), rel=1e-12)
    # 25 mm lies halfway: w = (38 − 25)/(38 − 12) = 1/2
    mid = scene_rate_bias(MODELS, "surface_R_c", 0.025, 0.4, 0.05)
    assert mid.value == pytest.approx((2e-3,), rel=1e-12) and mid.heights == (0.012, 0.038)
    assert mid.se == pytest.approx((math.sqrt(0.25 * 2e-4 ** 2 + 0.25 * 4e-4 ** 2),), rel=1e-12)
    assert mid.held == "" and mid.entries == ("acc_rate", "H0.038_mu0.4")
    w = (0.038 - 0.020) / 0.026                                             # not halfway: the weights are w, 1 − w
    assert scene_rate_bias(MODELS, "surface_R_c", 0.020, 0.4, 0.05).value[0] == pytest.approx(
        w * 1e-3 + (1 - w) * 3e-3, rel=1e-12)
    beyond = scene_rate_bias(MODELS, "surface_R_c", 0.050, 0.4, 0.05)
    assert beyond.value == pytest.approx((3e-3,), rel=1e-12) and beyond.heights == (0.038,)
    assert "H = 50 mm held at 38 mm" in beyond.held and "μ = 0.4" in beyond.held
    below = scene_rate_bias(MODELS, "surface_R_c", 0.008, 0.4, 0.05)
    assert below.value == pytest.approx((1e-3,), rel=1e-12) and "held at 12 mm" in below.held
    # μ = 0 has only 38 mm: that value at any H (held and named away from it); μ is never interpolated
    for H in (0.012, 0.025, 0.038):
        mu0 = scene_rate_bias(MODELS, "surface_R_c", H, 0.0, 0.05)
        assert mu0.value == pytest.approx((-2e-3,), rel=1e-12) and mu0.heights == (0.038,)
        assert (mu0.held == "") == (H == 0.038)
    assert scene_rate_bias(MODELS, "surface_R_c", 0.038, 0.2, 0.05) is None
    assert scene_rate_bias(MODELS, "unknown", 0.038, 0.4, 0.05) is None
    assert scene_rate_bias(MODELS, "C", 0.038, 0.4, 0.05) is None          # C is measured at μ = 0 only
    assert scene_rate_bias({}, "C", 0.038, 0.0, 0.05) is None              # no rate_scenes at all
    same = scene_rate_bias(MODELS, "C", 0.038, 0.0, 0.05, f_o_ref=0.05)
    assert same.value == (0.0, 0.0) and same.se == (0.0, 0.0)


def test_a_range_row_has_one_bias_per_end_linear_in_f_o_and_held_beyond_the_measured_rates():
    full = scene_rate_bias(MODELS, "C", 0.038, 0.0, 0.05)
    assert full.value == pytest.approx((-0.4, -0.2), rel=1e-12) and full.se == pytest.approx((0.05, 0.06), rel=1e-12)
    half = scene_rate_bias(MODELS, "C", 0.038, 0.0, 0.03)                  # halfway from 0.01 to 0.05 in f_o
    assert half.value == pytest.approx((-0.2, -0.1), rel=1e-12) and half.se == pytest.approx((0.025, 0.03), rel=1e-12)
    ref = scene_rate_bias(MODELS, "C", 0.038, 0.0, 0.05, f_o_ref=0.03)     # b(0.05) − b(0.03)
    assert ref.value == pytest.approx((-0.2, -0.1), rel=1e-12) and ref.se == pytest.approx((0.025, 0.03), rel=1e-12)
    fast = scene_rate_bias(MODELS, "C", 0.038, 0.0, 0.2)
    assert fast.value == pytest.approx((-0.4, -0.2), rel=1e-12)
    assert "f_o = 0.2 s-1 held at 0.05 s-1, the fastest rate measured at H = 38 mm, μ = 0" in fast.held
    slow = scene_rate_bias(MODELS, "C", 0.038, 0.0, 0.005)
    assert slow.value == (0.0, 0.0) and "held at 0.01 s-1, the slowest" in slow.held


def test_the_friction_rows_read_only_the_friction_entry():
    fr = scene_rate_bias(MODELS, "narrower", 0.038, None, 0.05, friction=True)
    assert fr.value == pytest.approx((5e-4,), rel=1e-12) and fr.entries == ("H0.038_friction",)
    assert scene_rate_bias(MODELS, "narrower", 0.038, 0.4, 0.05) is None
    assert scene_rate_bias(MODELS, "surface_R_c", 0.038, 0.4, 0.05, friction=True) is None
    # the design's other spelling of the friction entry: mu "0.4 − 0"
    alt = {"rate_scenes": {"scenes": {"f": dict(MODELS["rate_scenes"]["scenes"]["H0.038_friction"], mu="0.4 − 0",
                                                friction=False)}}}
    assert scene_rate_bias(alt, "narrower", 0.038, None, 0.05, friction=True).value == pytest.approx((5e-4,))


def test_an_unmeasured_end_is_nan_and_a_mismatch_of_ends_is_refused():
    scenes = dict(MODELS["rate_scenes"]["scenes"])
    gap = _entry(0.038, 0.0, {"C": [(-0.4, 0.05), (None, None)]})
    assert math.isnan(scene_rate_bias({"rate_scenes": {"scenes": {"g": gap}}}, "C", 0.038, 0.0, 0.05).value[1])
    scenes["low_mu0"] = _entry(0.012, 0.0, {"C": [(-0.1, 0.01)]})
    with pytest.raises(ValueError, match="end"):
        scene_rate_bias({"rate_scenes": {"scenes": scenes}}, "C", 0.025, 0.0, 0.05)
    with pytest.raises(ValueError, match="fill_height"):
        scene_rate_bias(MODELS, "C", math.nan, 0.0, 0.05)


def test_the_models_are_read_with_the_rate_scenes_beside_them(tmp_path):
    """models.json alone, then with rate_scenes.json beside it (merged as its rate_scenes section); a file that is
    not JSON is named."""
    import json

    from analysis.study import load_models

    (tmp_path / "models.json").write_text(json.dumps({"bias": {"rate": {}}, "values": {}}))
    assert load_models(tmp_path / "models.json") == {"bias": {"rate": {}}, "values": {}}
    (tmp_path / "rate_scenes.json").write_text(json.dumps({"definition": "d", "scenes": {}}))
    assert load_models(tmp_path / "models.json")["rate_scenes"] == {"definition": "d", "scenes": {}}
    (tmp_path / "rate_scenes.json").write_text("{not json")
    with pytest.raises(ValueError, match="rate_scenes.json: not JSON"):
        load_models(tmp_path / "models.json")
