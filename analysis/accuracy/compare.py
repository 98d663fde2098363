"""Comparing the study points with the reference, and the verdicts the numbers give.

Contract: ``compare(records, reference, settings)`` turns per-point records (dicts: name, knob,
value, unit, wall_time, cpu_time, particle_steps, the quantities of measure.QUANTITIES and their
``_se``) into a ``ringshear.accuracy`` xarray Dataset (dim ``point``, rows in
analysis.accuracy.variables): deviation from the reference, its standard error (point and
reference in quadrature), |deviation|/se, within-noise and within-tolerance flags, a
tolerance-normalised error score, the Pareto front in (wall time, score) and the default
profile's goal checks. ``classify_knobs(ds)`` judges each knob (cheap, cheap within tolerance,
inconclusive, not cheap, no saving) and ``chosen_combination(ds)`` picks the combination the goal
asks for.

Statistical notes: a point's deviation is ``Q_point - Q_ref`` with ``se = sqrt(se_point^2 +
se_ref^2)``. Analysis-only points (window, bin size) share particles with the reference, so their
errors are correlated and the quadrature sum over-states the noise (a conservative "within noise").
"""
from __future__ import annotations

import json
import math

import numpy as np

from simcore.ncio import annotate

from . import variables  # noqa: F401  (registers the accuracy file kind)
from .measure import QUANTITIES
from .point import COMBINATION, REFERENCE_KNOB

DEFAULTS = {"gamma_dot_fraction": 0.5, "interior_margin": 0.006, "noise_sigmas": 2.0, "cheap_cost_ratio": 0.8,
            "tol_R_c": 0.002, "tol_W": 0.002, "tol_tau_over_p": 0.1, "tol_nu": 0.01, "tol_C": 0.2,
            "goal_R_c": 0.002, "goal_tau_over_p": 0.1, "goal_cost_ratio": 0.1}
#: goal ratio variable -> the quantity it speaks of, in prose
GOAL_RATIOS = {"goal_R_c_ratio": "R_c", "goal_tau_over_p_ratio": "|τ|/p", "goal_cost_ratio": "cost"}


def settings_with_defaults(settings: dict | None) -> dict:
    return {**DEFAULTS, **(settings or {})}


def pareto_front(cost, error) -> np.ndarray:
    """True where no other point has cost <= and error <= with one of them strictly less (NaN: never)."""
    c, e = np.asarray(cost, float), np.asarray(error, float)
    ok = np.isfinite(c) & np.isfinite(e)
    front = np.zeros(c.shape, bool)
    for i in np.flatnonzero(ok):
        dominated = ok & (c <= c[i]) & (e <= e[i]) & ((c < c[i]) | (e < e[i]))
        front[i] = not dominated.any()
    return front


def within_noise(deviation, deviation_se, sigmas: float) -> np.ndarray:
    """|d| <= sigmas * se; a NaN deviation (a failed fit) is not within noise; se NaN counts as 0."""
    d, s = np.asarray(deviation, float), np.nan_to_num(np.asarray(deviation_se, float), nan=0.0)
    with np.errstate(invalid="ignore"):
        return np.isfinite(d) & (np.abs(d) <= sigmas * s)


def compare(records: list[dict], reference: str, settings: dict | None = None):
    """The study dataset (dim point) from per-point records; see the module docstring."""
    import xarray as xr

    options = settings_with_defaults(settings)
    names = [r["name"] for r in records]
    if reference not in names:
        raise ValueError(f"compare: reference {reference!r} not among the points {names}")
    ref = records[names.index(reference)]
    col = lambda key, default=math.nan: np.array([float(r.get(key, default)) for r in records])  # noqa: E731
    data: dict = {}
    wall = col("wall_time")
    data["wall_time"] = wall
    data["cost_ratio"] = wall / float(ref.get("wall_time", math.nan))
    data["cpu_time"] = col("cpu_time")
    data["cpu_cost_ratio"] = data["cpu_time"] / float(ref.get("cpu_time", math.nan))
    data["particle_steps"] = col("particle_steps")
    for key in ("dt", "dt_over_tc", "R_i", "t_max", "overlap_max", "overlap_rel", "energy_error"):
        data[key] = col(key)
    scores, noise_all, sig_max = [], np.ones(len(records), bool), np.zeros(len(records))
    is_ref = np.array([n == reference for n in names])
    for q, quantity in QUANTITIES.items():
        v, se = col(q), col(q + "_se")
        rv, rse = float(ref.get(q, math.nan)), float(ref.get(q + "_se", math.nan))
        dev = v - rv
        dev_se = np.sqrt(np.nan_to_num(se, nan=0.0) ** 2 + (0.0 if math.isnan(rse) else rse) ** 2)
        dev_se[is_ref] = np.where(np.isfinite(se[is_ref]), se[is_ref], 0.0)  # the reference against itself: 0 +- its se
        with np.errstate(invalid="ignore", divide="ignore"):
            sig = np.where(dev_se > 0, np.abs(dev) / dev_se, np.where(dev == 0, 0.0, np.inf))
            tol = options[quantity.tolerance] * (abs(rv) if quantity.relative else 1.0)
            score = np.abs(dev) / tol
        noise = within_noise(dev, dev_se, options["noise_sigmas"])
        data.update({q: v, q + "_se": se, q + "_dev": dev, q + "_dev_se": dev_se, q + "_sigmas": sig,
                     q + "_within_noise": noise.astype(np.int8), q + "_score": score})
        noise_all &= noise
        scores.append(np.where(np.isfinite(score), score, np.inf))
        sig_max = np.maximum(sig_max, np.where(np.isfinite(sig), sig, np.inf))
    score = np.max(scores, axis=0)
    data["score"] = score
    data["max_sigmas"] = sig_max
    data["within_noise"] = noise_all.astype(np.int8)
    data["within_tolerance"] = (score <= 1.0).astype(np.int8)
    data["pareto"] = pareto_front(wall, np.where(np.isfinite(score), score, np.nan)).astype(np.int8)
    data.update(goal_checks(data, float(ref.get("tau_over_p", math.nan)), options))
    ds = xr.Dataset({k: (("point",), np.asarray(v)) for k, v in data.items()},
                    coords={"point": names, "knob": ("point", [r["knob"] for r in records]),
                            "value": ("point", col("value")),
                            "value_units": ("point", [r.get("unit", "") for r in records]),
                            "settings": ("point", [r.get("settings", "") for r in records])})
    annotate(ds, "accuracy", options)
    combos = {r["name"]: [[k, float(v)] for k, v in r.get("combination", [])] for r in records
              if r["knob"] == COMBINATION}
    ds.attrs.update(reference=reference, settings=json.dumps(options, sort_keys=True),
                    combinations=json.dumps(combos, sort_keys=True),
                    goal_definition=f"|R_c deviation| <= {options['goal_R_c']:g} m, |tau_over_p deviation| <= "
                                    f"{options['goal_tau_over_p']:g} x the reference's, cost_ratio <= "
                                    f"{options['goal_cost_ratio']:g} (deviations by their value, not their noise)",
                    deviation_definition="Q_point - Q_reference; _dev_se = sqrt(se_point^2 + se_reference^2)",
                    score_definition="max over quantities of |deviation| / tolerance (tolerance relative to the "
                                     "reference value for tau_over_p); <= 1: within every tolerance",
                    within_noise_definition=f"|deviation| <= {options['noise_sigmas']} _dev_se for every quantity",
                    pareto_definition="no other point has wall_time <= and score <= with one strictly less")
    return ds


def goal_checks(data: dict, tau_ref: float, options: dict) -> dict:
    """Per point, the default profile's goal (issue 7) as numbers: the ratios of |dR_c| to goal_R_c,
    |d(tau/p)| to goal_tau_over_p x tau/p of the reference, and cost_ratio to goal_cost_ratio, each met
    where <= 1; ``goal_met`` where all three are (a NaN, e.g. a failed fit, is not met)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        tol = {"R_c": options["goal_R_c"], "tau_over_p": options["goal_tau_over_p"] * abs(tau_ref)}
        ratios = {f"goal_{q}_ratio": np.abs(data[q + "_dev"]) / t for q, t in tol.items()}
        ratios["goal_cost_ratio"] = np.asarray(data["cost_ratio"], float) / options["goal_cost_ratio"]
        met = np.ones(len(data["cost_ratio"]), bool)
        for r in ratios.values():
            met &= np.isfinite(r) & (r <= 1.0)
        spare = met.copy()   # also with one standard error added to each deviation
        for q, t in tol.items():
            spare &= (np.abs(data[q + "_dev"]) + np.nan_to_num(data[q + "_dev_se"], nan=np.inf)) <= t
    return {**ratios, "goal_met": met.astype(np.int8), "goal_met_1se": spare.astype(np.int8)}


# ----------------------------------------------------------------------------- verdicts


def one_knob_names(ds) -> list[str]:
    """The knobs of the one-knob points, in study order (not the reference, not combinations)."""
    return [k for k in dict.fromkeys(ds["knob"].values.tolist()) if k not in (REFERENCE_KNOB, COMBINATION)]


def combination_points(ds) -> list[str]:
    return [str(p) for p in ds["point"].values[ds["knob"].values == COMBINATION]]


def component_points(ds) -> list[str]:
    """One-knob points at a (knob, value) that some combination uses: the parts of the combinations."""
    used = {(k, float(v)) for pairs in json.loads(ds.attrs.get("combinations", "{}")).values() for k, v in pairs}
    return [str(p) for p, k, v in zip(ds["point"].values, ds["knob"].values, ds["value"].values, strict=True)
            if (str(k), float(v)) in used]


def classify_knobs(ds) -> dict[str, dict]:
    """Per knob, judged on its settings below cheap_cost_ratio of the reference's wall time:
    'cheap' (one has every deviation within noise and within tolerance), 'cheap_within_tolerance'
    (within tolerance, not within noise), 'inconclusive' (within noise only: the noise exceeds the
    tolerance), 'not_cheap' (every one leaves noise and tolerance) or 'no_saving' (none is cheaper)."""
    options = json.loads(ds.attrs["settings"])
    out: dict[str, dict] = {}
    for knob in one_knob_names(ds):
        sel = ds.where(ds["knob"] == knob, drop=True)
        ratio = sel["cost_ratio"].values
        cheaper = np.isfinite(ratio) & (ratio < options["cheap_cost_ratio"])
        info = {"points": sel["point"].values.tolist()}
        if not cheaper.any():
            info.update(verdict="no_saving", best=None, min_cost_ratio=float(np.nanmin(ratio)) if np.any(
                np.isfinite(ratio)) else math.nan)
        else:
            idx = np.flatnonzero(cheaper)
            noise = idx[sel["within_noise"].values[idx] == 1]
            tol = idx[sel["within_tolerance"].values[idx] == 1]

            def pick(ii, ratio=ratio):
                return int(ii[np.argmin(ratio[ii])])

            both = np.intersect1d(noise, tol)
            if both.size:
                info.update(verdict="cheap", best=pick(both))
            elif tol.size:
                info.update(verdict="cheap_within_tolerance", best=pick(tol))
            elif noise.size:
                info.update(verdict="inconclusive", best=pick(noise))
            else:
                info.update(verdict="not_cheap", best=pick(idx))
        if info["best"] is not None:
            i = info["best"]
            info.update(best_point=str(sel["point"].values[i]), best_value=float(sel["value"].values[i]),
                        best_cost_ratio=float(ratio[i]), best_score=float(sel["score"].values[i]),
                        best_sigmas=float(sel["max_sigmas"].values[i]))
            info["worst_quantity"] = max(QUANTITIES,
                                         key=lambda q: np.nan_to_num(sel[q + "_score"].values[i], nan=np.inf))
        out[knob] = info
    return out


def chosen_combination(ds) -> dict:
    """The cheapest combination that meets the goal with one standard error to spare, else the cheapest
    that meets it, else the one whose largest goal ratio is smallest."""
    combos = combination_points(ds)
    if not combos:
        return {"point": None, "meets_goal": False, "with_1se": False}
    sel = ds.sel(point=combos)
    met, spare = sel["goal_met"].values == 1, sel["goal_met_1se"].values == 1
    ratios = np.stack([np.nan_to_num(sel[k].values, nan=np.inf) for k in GOAL_RATIOS])
    worst = ratios.max(axis=0)
    pool = spare if spare.any() else met
    if pool.any():
        i = int(np.flatnonzero(pool)[np.argmin(sel["cost_ratio"].values[pool])])
    else:
        i = int(np.argmin(worst))
    return {"point": combos[i], "meets_goal": bool(met[i]), "with_1se": bool(spare[i]),
            "cost_ratio": float(sel["cost_ratio"].values[i]),
            "wall_time": float(sel["wall_time"].values[i]), "worst_ratio": float(worst[i]),
            "worst_goal": list(GOAL_RATIOS.values())[int(np.argmax(ratios[:, i]))]}
