"""analysis.study.search on a synthetic frontier whose cheapest feasible point is worked out by hand.

Knobs a in {1, 2, 4, 8} and b in {1, 2, 3}; cost = 100 / (a b) s. Quantities:
R_c: bias = 0.001 a + 0.0005 b^2 m, se = 0.0002 m;  nu: bias = 0.002 b, se = 0.0005.
With margin 2, tol_R_c = 0.006 m needs 0.001 a + 0.0005 b^2 <= 0.0056 and tol_nu = 0.006 needs b <= 2.5:
(a, b) = (4, 1): R_c 0.0045 ok, nu ok, cost 25 s, scores R_c 0.817, nu 0.5;
(2, 2): R_c 0.004 ok, nu ok, cost 25 s, scores R_c 0.733, nu 0.833;
(4, 2): R_c 0.006 > 0.0056, (8, b): R_c >= 0.0085, (2, 3), (4, 3): b = 3 fails nu (and R_c): every
setting cheaper than 25 s fails. Two tie at 25 s; (4, 1) has the smaller largest score (0.817 < 0.833).
"""
import math

import numpy as np
import pytest

from analysis.study.search import PlanResult, Prediction, plan

OPTIONS = {"a": [1, 2, 4, 8], "b": [1, 2, 3]}
TOL = {"R_c": 0.006, "nu": 0.006}


def predict(s):
    return {"R_c": (0.001 * s["a"] + 0.0005 * s["b"] ** 2, 0.0002), "nu": (0.002 * s["b"], 0.0005),
            "C": (math.nan, math.nan)}  # an untolerated quantity, NaN, is ignored


def cost(s):
    return 100.0 / (s["a"] * s["b"])


def test_picks_the_hand_computed_cheapest_feasible_point():
    r = plan(OPTIONS, predict, cost, TOL)
    assert isinstance(r, PlanResult) and r.feasible
    assert r.settings == {"a": 4, "b": 1} and r.cost == 25.0
    assert r.binding == "R_c" and r.scores["R_c"] == pytest.approx((0.0045 + 0.0004) / 0.006)
    assert r.predictions["nu"] == (0.002, 0.0005) and "C" not in r.predictions
    assert "a = 4, b = 1" in r.message


def test_margin_zero_and_a_prediction_object():
    # margin 0: (4, 2) meets R_c (0.006 <= 0.006) and nu (0.004), cost 12.5 s
    r = plan(OPTIONS, lambda s: Prediction(predict(s)), cost, TOL, margin_sigmas=0.0)
    assert r.feasible and r.settings == {"a": 4, "b": 2} and r.cost == 12.5


def test_within_budget_is_kept():
    r = plan(OPTIONS, predict, cost, TOL, budget=25.0)
    assert r.feasible and r.cost == 25.0 and r.cheapest_all_unbudgeted == (25.0, {"a": 4, "b": 1})


def test_refuses_an_unreachable_tolerance_naming_it():
    # smallest R_c error: a = 1, b = 1: 0.001 + 0.0005 + 2 * 0.0002 = 0.0019 > 0.001
    r = plan(OPTIONS, predict, cost, {"R_c": 0.001, "nu": 0.006})
    assert not r.feasible and r.settings is None and r.cost == math.inf
    assert r.binding == "R_c" and "R_c" in r.message and "0.0019" in r.message
    assert r.cheapest_meeting["R_c"] == (math.inf, None)
    assert r.cheapest_meeting["nu"] == (6.25, {"a": 8, "b": 2})  # nu alone: b <= 2
    # both unreachable: the binding one has the larger best score (nu: 0.003 / 0.001 = 3 > R_c: 0.0019 / 0.001)
    both = plan(OPTIONS, predict, cost, {"R_c": 0.001, "nu": 0.001})
    assert both.binding == "nu" and "R_c" in both.message


def test_refuses_a_budget_too_small_naming_the_binding_tolerance():
    r = plan(OPTIONS, predict, cost, TOL, budget=20.0)
    assert not r.feasible
    # meeting nu alone costs 6.25 s (a = 8, b = 2); R_c alone 25 s: R_c binds
    assert r.binding == "R_c" and r.cheapest_meeting["R_c"][0] == 25.0 and r.cheapest_meeting["nu"][0] == 6.25
    assert r.cheapest_all_unbudgeted == (25.0, {"a": 4, "b": 1})
    assert "25 s" in r.message and "20 s" in r.message


def test_refuses_tolerances_met_alone_but_never_together():
    opts = {"a": [1, 2, 4, 8]}

    def pred(s):
        return {"u": (0.001 * s["a"], 0.0), "v": (0.008 / s["a"], 0.0)}

    r = plan(opts, pred, lambda s: 100.0 / s["a"], {"u": 0.0025, "v": 0.0025})
    # u needs a <= 2 (cheapest 50 s), v needs a >= 4 (cheapest 12.5 s at a = 8): u binds
    assert not r.feasible and r.binding == "u" and r.cheapest_all_unbudgeted == (math.inf, None)
    assert r.cheapest_meeting == {"u": (50.0, {"a": 2}), "v": (12.5, {"a": 8})}
    assert "never" in r.message or "no setting meets all" in r.message


def test_nan_prediction_is_infeasible():
    def pred(s):
        out = predict(s)
        if s == {"a": 4, "b": 1}:
            out["R_c"] = (math.nan, 0.0002)
        return out

    r = plan(OPTIONS, pred, cost, TOL)
    assert r.settings == {"a": 2, "b": 2} and r.cost == 25.0


def test_a_tighter_tolerance_never_gives_a_cheaper_plan():
    costs = []
    for f in np.linspace(3.0, 0.2, 29):
        r = plan(OPTIONS, predict, cost, {"R_c": 0.006 * f, "nu": 0.006 * f})
        costs.append(r.cost)
    assert all(c2 >= c1 for c1, c2 in zip(costs, costs[1:], strict=False))
    assert costs[0] < costs[-1] == math.inf and len(set(costs)) >= 3  # the sequence does move


@pytest.mark.parametrize("bad", [0.0, -0.001, math.nan, math.inf, None, "0.1"])
def test_invalid_tolerance_names_the_quantity(bad):
    with pytest.raises(ValueError, match=r"tolerances\['nu'\]"):
        plan(OPTIONS, predict, cost, {"R_c": 0.006, "nu": bad})


def test_missing_tolerated_quantity_names_it():
    with pytest.raises(ValueError, match="'W'"):
        plan(OPTIONS, predict, cost, {"R_c": 0.006, "W": 0.002})


def test_bad_options_margin_budget_name_the_field():
    with pytest.raises(ValueError, match=r"options\['b'\]"):
        plan({"a": [1], "b": []}, predict, cost, TOL)
    with pytest.raises(ValueError, match="margin_sigmas"):
        plan(OPTIONS, predict, cost, TOL, margin_sigmas=-1.0)
    with pytest.raises(ValueError, match="budget"):
        plan(OPTIONS, predict, cost, TOL, budget=-5.0)
    with pytest.raises(ValueError, match="tolerances"):
        plan(OPTIONS, predict, cost, {})
