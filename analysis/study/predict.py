"""The study's bias models at a setting: what the reductions of a run cost in accuracy, knob by knob.

Contract: ``knob_biases(models, settings)`` reads the fitted models of ``models.json``
(analysis.study.fit) and returns, per quantity, per knob of ``settings`` (the study's knob names, with
``f_o`` for the rate), the model's (bias, SE) at that value: 0 at the study reference's value, and 0 for
the rate at the study's slowest rate (the paper's f_o = 0.01 s-1). ``bias_bound`` sums them: the bound
is the sum of the knobs' |bias| (the knobs were measured one at a time, so their signs are not trusted
to cancel); the signed sum and the root-sum-square SE are given beside it. The planner
(analysis.study.planner) predicts with these; the report (analysis.causes, through the package's
``analysis.study.bias_bound``) asks how much of a deviation from the paper the run's reductions explain.
"""
from __future__ import annotations

import math
from typing import NamedTuple

#: the knob of the rate axis and the setting that carries its value
RATE_KNOB, RATE_SETTING = "rate", "f_o"


class Bias(NamedTuple):
    bound: float     # sum of the knobs' |bias|, the quantity's units
    signed: float    # sum of the knobs' biases with their signs
    se: float        # root-sum-square of the models' prediction SEs
    terms: dict      # knob -> (bias, se)


def knob_x(models: dict, knob: str, value: float) -> float:
    """The variable a knob's model is fitted in: dt/t_c for ``dt_fraction`` (= t_c/dt), the band's inertial
    number I(f_o) for the rate (``rate_inertial``: I = I_slow (f_o/f_o_slow)^b), else the value itself."""
    if knob == "dt_fraction":
        return 1.0 / value
    if knob == RATE_KNOB:
        ri = models["rate_inertial"]
        return ri["I_slow"] * (value / ri["f_o_slow"]) ** ri["b"]
    return value


def knob_biases(models: dict, settings: dict) -> dict[str, dict[str, tuple[float, float]]]:
    """quantity -> knob -> (bias, SE) of the fitted model at ``settings[knob]`` (``f_o`` for the rate);
    knobs absent from ``settings`` are left out."""
    from .models import ErrorModel

    out: dict[str, dict] = {}
    for knob, per_q in models["bias"].items():
        key = RATE_SETTING if knob == RATE_KNOB else knob
        if key not in settings:
            continue
        for q, m in per_q.items():
            model, x = ErrorModel.from_dict(m), knob_x(models, knob, float(settings[key]))
            b, e = float(model.predict(x)), float(model.predict_se(x))
            out.setdefault(q, {})[knob] = (b, e if math.isfinite(e) else 0.0)
    return out


def knob_bias_differences(models: dict, a: dict, b: dict) -> dict[str, dict[str, tuple[float, float]]]:
    """quantity -> knob -> (b(a's value) − b(b's value), its SE) for every knob both settings give a value of,
    the SE of the difference by the delta method on the one fitted model (knobs at equal values: (0, 0))."""
    from .models import ErrorModel

    out: dict[str, dict] = {}
    for knob, per_q in models["bias"].items():
        key = RATE_SETTING if knob == RATE_KNOB else knob
        if key not in a or key not in b:
            continue
        xa, xb = knob_x(models, knob, float(a[key])), knob_x(models, knob, float(b[key]))
        for q, m in per_q.items():
            model = ErrorModel.from_dict(m)
            d = float(model.predict(xa)) - float(model.predict(xb)) if xa != xb else 0.0
            se = model.predict_difference_se(xa, xb)
            out.setdefault(q, {})[knob] = (d, se if math.isfinite(se) else 0.0)
    return out


def bias_bound(models: dict, settings: dict) -> dict[str, Bias]:
    """quantity -> Bias (the module docstring's sum) of ``settings``."""
    out = {}
    for q, terms in knob_biases(models, settings).items():
        out[q] = Bias(sum(abs(b) for b, _ in terms.values()), sum(b for b, _ in terms.values()),
                      math.sqrt(sum(e * e for _, e in terms.values())), terms)
    return out


__all__ = ["Bias", "RATE_KNOB", "RATE_SETTING", "bias_bound", "knob_bias_differences", "knob_biases", "knob_x"]
