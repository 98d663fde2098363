"""analysis.study.models: each error form recovers known parameters from synthetic seeded points."""
import json
import math

import numpy as np
import pytest

from analysis.study.models import FORMS, NOISE_FORMS, ErrorModel, choose_form, fit_model, fit_noise

SE = 2e-4  # m, the standard error of each synthetic deviation
BIAS_FORMS = [f for f in FORMS if f not in NOISE_FORMS]

# form -> (x values, x_ref, true parameters); x spans what the study's knob would take
CASES = {
    "power": (1.0 / np.array([10, 15, 20, 30, 40, 60.0]), 1.0 / 80, {"A": 2.0, "p": 2.0}),
    "linear": (np.array([0.5, 1.0, 2.0, 3.0, 4.0]), 0.25, {"b": 1.5e-3}),
    "inverse": (np.array([1e4, 2e4, 5e4, 1e5]), 1e6, {"A": 50.0}),
    "quadratic": (np.array([1e-3, 2e-3, 3e-3, 4e-3, 6e-3]), 5e-4, {"A": 200.0}),
}


def truth(form, x, x_ref, params):
    if form == "power":
        return params["A"] * (x ** params["p"] - x_ref ** params["p"])
    name = next(iter(params))
    return params[name] * FORMS[form].basis(x, x_ref)


@pytest.mark.parametrize("form", list(CASES))
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_fit_recovers_parameters_within_3_se(form, seed):
    x, x_ref, params = CASES[form]
    rng = np.random.default_rng(seed)
    dev = truth(form, x, x_ref, params) + rng.normal(0.0, SE, x.size)
    m = fit_model(form, x, dev, SE, x_ref, knob="k", quantity="R_c")
    assert m.form == form and m.n_points == x.size and (m.knob, m.quantity) == ("k", "R_c")
    assert set(m.params) == set(params)
    for name, value in params.items():
        assert 0 < m.params_se[name] < abs(value) / 3  # the data constrain it ...
        assert abs(m.params[name] - value) < 3 * m.params_se[name]  # ... and it is recovered


def test_power_exponent_other_than_start_values():
    x, x_ref = CASES["power"][:2]
    dev = 0.7 * (x ** 1.5 - x_ref ** 1.5)  # exact: the fit must land on p = 1.5, not a start value
    m = fit_model("power", x, dev, SE, x_ref)
    assert m.params["p"] == pytest.approx(1.5, abs=1e-6) and m.params["A"] == pytest.approx(0.7, rel=1e-5)


def test_power_exponent_stays_in_bounds():
    x, x_ref = CASES["power"][:2]
    m = fit_model("power", x, 1e3 * (x ** 6 - x_ref ** 6), SE, x_ref)
    assert 0.5 <= m.params["p"] <= 4.0 and m.params["p"] == pytest.approx(4.0) and "bound" in m.note


@pytest.mark.parametrize("form", BIAS_FORMS)
def test_reference_has_zero_deviation_and_zero_se(form):
    x, x_ref, params = CASES[form]
    dev = truth(form, x, x_ref, params) + np.random.default_rng(0).normal(0.0, SE, x.size)
    m = fit_model(form, x, dev, SE, x_ref)
    assert m.predict(x_ref) == 0.0 and m.predict_se(x_ref) == 0.0
    out = m.predict_se(np.array([x_ref, x[0]]))
    assert out[0] == 0.0 and out[1] > 0
    assert np.allclose(m.predict(x), truth(form, x, x_ref, m.params))  # array in, array out


def test_predict_se_is_the_delta_method():
    x, x_ref, params = CASES["linear"]
    m = fit_model("linear", x, truth("linear", x, x_ref, params), SE, x_ref)
    # closed form: var(b) = 1 / sum((x - x_ref)^2 / se^2), no scaling (chi2 = 0)
    se_b = SE / math.sqrt(np.sum((x - x_ref) ** 2))
    assert m.params_se["b"] == pytest.approx(se_b, rel=1e-12)
    assert m.predict_se(3.25) == pytest.approx(3.0 * se_b, rel=1e-12)


def test_se_inflated_by_excess_scatter_only():
    x, x_ref, params = CASES["linear"]
    noise = np.array([1.0, -1.0, 1.0, -1.0, 1.0]) * 10 * SE  # scatter far beyond the stated SE
    m = fit_model("linear", x, truth("linear", x, x_ref, params) + noise, SE, x_ref)
    bare = SE / math.sqrt(np.sum((x - x_ref) ** 2))
    assert m.chi2_per_dof > 1 and m.params_se["b"] == pytest.approx(bare * math.sqrt(m.chi2_per_dof), rel=1e-9)
    exact = fit_model("linear", x, truth("linear", x, x_ref, params), SE, x_ref)
    assert exact.params_se["b"] == pytest.approx(bare, rel=1e-12)  # chi2/dof < 1: never deflated


def test_round_trip_through_json():
    x, x_ref, params = CASES["power"]
    dev = truth("power", x, x_ref, params) + np.random.default_rng(5).normal(0.0, SE, x.size)
    for m in (fit_model("power", x, dev, SE, x_ref, knob="dt_fraction", quantity="R_c"),
              fit_model("power", x[:1], dev[:1], SE, x_ref),  # NaN SE of p, NaN chi2/dof
              fit_noise([10, 20, 40], [0.02, 0.014, 0.01], 40)):
        d = json.loads(json.dumps(m.to_dict(), allow_nan=False))  # strict JSON
        back = ErrorModel.from_dict(d)
        assert back.to_dict() == m.to_dict()
        assert back.predict(x[2]) == m.predict(x[2]) and back.predict_se(x[2]) == m.predict_se(x[2])


def test_single_point_power_fixes_p_at_1_and_says_so():
    x_ref, x = 1.0 / 80, 1.0 / 20
    m = fit_model("power", [x], [3e-3], [SE], x_ref)
    assert m.params["p"] == 1.0 and "p fixed at 1" in m.note and math.isnan(m.chi2_per_dof)
    assert m.params["A"] == pytest.approx(3e-3 / (x - x_ref), rel=1e-12)
    assert m.predict(x) == pytest.approx(3e-3, rel=1e-12)


def test_unusable_points_dropped_and_no_point_gives_zero_model():
    x, x_ref, params = CASES["linear"]
    dev = truth("linear", x, x_ref, params)
    m = fit_model("linear", np.r_[x, np.nan, 1.0, x_ref], np.r_[dev, 1.0, 1.0, 0.0], np.r_[[SE] * 5, SE, 0.0, SE],
                  x_ref)
    assert m.n_points == 5 and m.params["b"] == pytest.approx(params["b"], rel=1e-10) and "3 point(s)" in m.note
    empty = fit_model("linear", [np.nan], [1.0], [SE], x_ref)
    assert empty.params["b"] == 0.0 and math.isnan(empty.params_se["b"]) and "no usable point" in empty.note


def test_noise_form_recovers_s():
    x_ref, s = 8000.0, 3e-4  # particles in the reference; its sd across seeds in m
    x = np.array([1000.0, 2000.0, 4000.0, x_ref])
    sd_se = 0.05 * s * np.sqrt(x_ref / x)
    rng = np.random.default_rng(11)
    sd = s * np.sqrt(x_ref / x) + rng.normal(0.0, sd_se)
    m = fit_noise(x, sd, x_ref, sd_se)
    assert m.is_noise and abs(m.params["s"] - s) < 3 * m.params_se["s"] and m.params_se["s"] < s / 10
    assert m.predict_sd(x_ref / 4) == pytest.approx(2 * m.params["s"], rel=1e-12)
    unweighted = fit_model("inverse_sqrt", x, sd, None, x_ref)
    assert abs(unweighted.params["s"] - s) < 3 * unweighted.params_se["s"]


def test_noise_and_bias_cannot_be_mistaken():
    noise = fit_noise([10, 40], [0.02, 0.01], 40)
    with pytest.raises(TypeError, match="noise"):
        noise.predict_bias(10)
    bias = fit_model("linear", [1.0, 2.0], [1.0, 2.0], [0.1, 0.1], 0.0)
    with pytest.raises(TypeError, match="bias"):
        bias.predict_sd(1.0)
    assert bias.predict_bias(3.0) == pytest.approx(3.0)
    with pytest.raises(ValueError, match="inverse_sqrt"):
        choose_form([1.0, 2.0], [1.0, 2.0], [0.1, 0.1], 0.0, ("linear", "inverse_sqrt"))


def test_bad_form_and_x_ref_name_the_field():
    with pytest.raises(ValueError, match="form = 'cubic'"):
        fit_model("cubic", [1.0], [1.0], [1.0], 0.0)
    with pytest.raises(ValueError, match=r"x_ref = 0\.0 .*> 0"):
        fit_model("inverse", [1.0], [1.0], [1.0], 0.0)


def test_choose_form_picks_quadratic_and_linear():
    x, x_ref = np.array([1e-3, 2e-3, 3e-3, 4e-3, 6e-3]), 5e-4
    forms = ("linear", "quadratic", "power")
    quad = choose_form(x, 200.0 * (x ** 2 - x_ref ** 2), SE, x_ref, forms)
    assert quad.form == "quadratic"  # power fits as well (p = 2) but pays for its second parameter
    lin = choose_form(x, 0.5 * (x - x_ref), SE, x_ref, forms)
    assert lin.form == "linear"
    assert choose_form(x, 0.5 * (x - x_ref), SE, x_ref, ("quadratic", "linear")).form == "linear"
