"""The cheapest knob setting that meets stated tolerances, or a refusal that says which tolerance binds.

Contract: ``plan(options, predict, cost, tolerances)`` searches the full Cartesian product of the
candidate values in ``options`` (knob -> values, in dict and list order; the product is small: a few
knobs of a few values each), asks ``predict(settings)`` for each quantity's (bias, se) and
``cost(settings)`` for the predicted cost in s, and returns a frozen :class:`PlanResult`.

A setting is feasible when, for every tolerated quantity q, |bias_q| + margin_sigmas * se_q <= tol_q
(a NaN bias or se is infeasible) and, when a budget is given, cost <= budget (a NaN cost is never
feasible). Its score per quantity is (|bias| + margin_sigmas * se) / tol (<= 1: met). The plan is the
cheapest feasible setting; ties go to the smaller largest score, then to the first in product order.

Refusals (``feasible = False``; ``settings`` None, ``cost`` inf) name a ``binding`` tolerance:

1. some tolerance is met by no setting at all: of those, the one whose best achievable score is the
   largest; the message gives its best |bias| + margin * se;
2. else all tolerances are met together, but not within the budget: the tolerance whose cheapest
   setting meeting it alone costs the most; the message gives the cheapest cost meeting all;
3. else each is met alone but never all together: again the one costliest to meet alone.

``cheapest_meeting`` (q -> (cost, settings) of the cheapest setting meeting that one tolerance, the
budget ignored; (inf, None) when none does) and ``cheapest_all_unbudgeted`` ((cost, settings) meeting
all, the budget ignored) are filled in every result, for reading a refusal.
"""
from __future__ import annotations

import itertools
import math
import numbers
from dataclasses import dataclass, field
from typing import Callable

NONE_FOUND = (math.inf, None)


@dataclass(frozen=True)
class Prediction:
    """Per quantity, (bias, se): the signed deviation from the reference and its standard error (its units)."""
    values: dict[str, tuple[float, float]]


@dataclass(frozen=True)
class PlanResult:
    """The plan: the chosen setting and why, or a refusal naming the binding tolerance (module docstring)."""
    feasible: bool
    settings: dict | None
    cost: float
    predictions: dict[str, tuple[float, float]]
    scores: dict[str, float]
    binding: str
    message: str
    cheapest_meeting: dict[str, tuple[float, dict | None]] = field(default_factory=dict)
    cheapest_all_unbudgeted: tuple[float, dict | None] = NONE_FOUND


@dataclass(frozen=True)
class _Candidate:
    index: int
    settings: dict
    cost: float
    predictions: dict
    scores: dict
    met: dict


def _check(options, tolerances, margin_sigmas, budget):
    if not options:
        raise ValueError("options = {}; allowed: one or more knobs, each with one or more values")
    for knob, values in options.items():
        if len(values) == 0:
            raise ValueError(f"options[{knob!r}] = {list(values)!r}; allowed: one or more candidate values")
    if not tolerances:
        raise ValueError("tolerances = {}; allowed: one or more quantities with a tolerance > 0")
    for q, tol in tolerances.items():
        if not isinstance(tol, numbers.Real) or isinstance(tol, bool) or not (0 < tol < math.inf):
            raise ValueError(f"tolerances[{q!r}] = {tol!r}; allowed: a finite absolute tolerance > 0")
    if not (0 <= margin_sigmas < math.inf):
        raise ValueError(f"margin_sigmas = {margin_sigmas!r}; allowed: finite and >= 0")
    if budget is not None and not (0 <= budget < math.inf):
        raise ValueError(f"budget = {budget!r}; allowed: None or a finite cost >= 0 s")


def _as_values(out) -> dict:
    return out.values if isinstance(out, Prediction) else out


def _evaluate(index, settings, predict, cost, tolerances, margin):
    preds = _as_values(predict(dict(settings)))
    c = float(cost(dict(settings)))
    kept, scores, met = {}, {}, {}
    for q, tol in tolerances.items():
        if q not in preds:
            raise ValueError(f"predict({settings!r}) has no quantity {q!r} (a tolerated quantity); "
                             f"it gave: {sorted(preds)}")
        bias, se = (float(v) for v in preds[q])
        kept[q] = (bias, se)
        err = abs(bias) + margin * se
        ok = math.isfinite(err)
        met[q] = ok and err <= tol
        scores[q] = err / tol if ok else math.inf
    return _Candidate(index, dict(settings), c, kept, scores, met)


def _cheapest(cands):
    """The cheapest candidate (ties: smaller largest score, then product order) or None."""
    cands = [c for c in cands if not math.isnan(c.cost)]
    return min(cands, key=lambda c: (c.cost, max(c.scores.values()), c.index), default=None)


def _fmt(settings) -> str:
    return ", ".join(f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}" for k, v in settings.items())


def plan(options: dict[str, list[float]], predict: Callable[[dict], dict], cost: Callable[[dict], float],
         tolerances: dict[str, float], *, margin_sigmas: float = 2.0, budget: float | None = None) -> PlanResult:
    """The cheapest setting meeting every tolerance (and the budget, in s), or a refusal (module docstring).

    ``predict(settings)`` returns q -> (bias, se) (or a :class:`Prediction`); quantities without a
    tolerance are ignored. ValueError names the field for an empty option list, a tolerance that is not
    finite and > 0, a tolerated quantity missing from predict's output, a negative margin or budget.
    """
    _check(options, tolerances, margin_sigmas, budget)
    knobs = list(options)
    cands = [_evaluate(i, dict(zip(knobs, combo, strict=True)), predict, cost, tolerances, margin_sigmas)
             for i, combo in enumerate(itertools.product(*(options[k] for k in knobs)))]
    meets_all = [c for c in cands if all(c.met.values())]
    alone = {}
    for q in tolerances:
        best = _cheapest([c for c in cands if c.met[q]])
        alone[q] = NONE_FOUND if best is None else (best.cost, best.settings)
    best_all = _cheapest(meets_all)
    unbudgeted = NONE_FOUND if best_all is None else (best_all.cost, best_all.settings)
    common = {"cheapest_meeting": alone, "cheapest_all_unbudgeted": unbudgeted}

    chosen = _cheapest([c for c in meets_all if budget is None or c.cost <= budget])
    if chosen is not None:
        binding = max(chosen.scores, key=lambda q: chosen.scores[q])  # first of the largest, in tolerance order
        msg = (f"cheapest setting meeting all {len(tolerances)} tolerance(s): {_fmt(chosen.settings)} at "
               f"{chosen.cost:g} s; the closest to its tolerance is {binding} (score "
               f"{chosen.scores[binding]:.3g} of 1, margin {margin_sigmas:g} se)")
        return PlanResult(True, chosen.settings, chosen.cost, chosen.predictions, chosen.scores, binding, msg,
                          **common)

    unmet = [q for q in tolerances if alone[q][1] is None]
    if unmet:
        best_score = {q: min(c.scores[q] for c in cands) for q in unmet}
        binding = max(unmet, key=lambda q: best_score[q])
        at = min(cands, key=lambda c: (c.scores[binding], c.index))
        achieved = best_score[binding] * tolerances[binding]
        msg = (f"no setting reaches the tolerance {tolerances[binding]:g} on {binding}: its best achievable "
               f"|bias| + {margin_sigmas:g} se is {achieved:.3g} (at {_fmt(at.settings)})")
        if len(unmet) > 1:
            msg += f"; also unreachable: {', '.join(q for q in unmet if q != binding)}"
    else:
        binding = max(tolerances, key=lambda q: alone[q][0])
        if best_all is not None:
            msg = (f"all tolerances are met together at {best_all.cost:g} s ({_fmt(best_all.settings)}), over "
                   f"the budget of {budget:g} s; the costliest to meet alone is {binding} at {alone[binding][0]:g} s")
        else:
            msg = (f"each tolerance is met by some setting, but no setting meets all together; the costliest to "
                   f"meet alone is {binding} at {alone[binding][0]:g} s ({_fmt(alone[binding][1])})")
    return PlanResult(False, None, math.inf, {}, {}, binding, msg, **common)
