"""Comparing the study points with their references, seed by seed.

Contract: ``compare(records, spec)`` turns per-run records (dicts: point, seed, pair_seed, the
quantities of measure.QUANTITIES with ``_se``, the run's cost from measure.run_cost, its
particle-steps) into a ``ringshear.accuracy`` xarray Dataset (dims ``point`` and ``pair``, rows in
analysis.schema). Per point and quantity:

- the value per seed and its mean, sd and across-seed SE over the seeds (analysis.ensemble.seed_statistics,
  the seed axis of the ensembles);
- the **paired deviation**: d_i = Q(point, seed_i) - Q(paired point, pair_seed_i), its mean over the pairs,
  and its SE = sd(d)/sqrt(n) across the pairs. The paired point is the reference (one-knob points,
  combinations, the noise floor: the reference with other seeds), or for the rate axis its slowest rate;
- "within noise" means |mean d| <= noise_sigmas (2) paired SE; the score is |mean d| / tolerance.

The noise floor (point ``acc_noise``) is the reference paired with itself at other seeds: its paired SE
is the smallest deviation the study can resolve, and its mean must be within noise. Costs are medians
over a point's seeds of each run's CPU seconds (whole jobs: packing, the share of the shear run it
needs, fields, bands) and wall seconds, with particle-steps; ``cost_ratio`` is the CPU time over the
reference's. The Pareto front is in (CPU time, score).
"""
from __future__ import annotations

import json
import math

import numpy as np

from simcore.ncio import annotate

from ..ensemble import seed_statistics
from ..settings import compare_defaults
from .measure import QUANTITIES
from .knobs import NOISE, RATE, REFERENCE_KNOB, StudySpec

#: the comparison settings by default: their schema's (analysis/study/compare.schema.yaml)
DEFAULTS = compare_defaults()
COST_STAGES = ("prepare", "shear", "fields", "bands")


def settings_with_defaults(settings: dict | None) -> dict:
    return {**DEFAULTS, **(settings or {})}


def tolerance(q: str, reference_value: float, options: dict) -> float:
    """The absolute tolerance of quantity ``q`` (a relative one times |reference value|); inf if none."""
    quantity = QUANTITIES[q]
    if not quantity.tolerance:
        return math.inf
    t = float(options[quantity.tolerance])
    return t * abs(reference_value) if quantity.relative else t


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


def paired_deviation(values, reference_values) -> tuple[float, float, int]:
    """(mean, SE across pairs, n) of the differences values_i - reference_values_i over the finite pairs;
    SE = sd/sqrt(n) with n - 1 degrees of freedom (NaN for n < 2)."""
    d = np.asarray(values, float) - np.asarray(reference_values, float)
    st = seed_statistics(d[:, None])
    return float(st["mean"][0]), float(st["se"][0]), int(st["n"][0])


def _median(values) -> float:
    v = np.asarray(values, float)
    return float(np.median(v[np.isfinite(v)])) if np.any(np.isfinite(v)) else math.nan


def compare(records: list[dict], spec: StudySpec):
    """The study dataset (dims point, pair) from per-run records; see the module docstring."""
    import xarray as xr

    options = settings_with_defaults(spec.compare)
    by_run = {(r["point"], int(r["seed"])): r for r in records}
    names = [p.name for p in spec.points]
    n_pair = max(len(p.runs) for p in spec.points)
    col = lambda p, key: np.array([float(by_run.get((p.name, run.seed), {}).get(key, math.nan))  # noqa: E731
                                   for run in p.runs] + [math.nan] * (n_pair - len(p.runs)))
    ref_point = next(p for p in spec.points if p.name == spec.reference)
    data: dict = {}
    rows: dict[str, list] = {}

    def put(name, value):
        rows.setdefault(name, []).append(value)

    for p in spec.points:
        cost = {k: col(p, k) for k in ("cpu_time", "wall_time", "particle_steps", "prepare_particle_steps",
                                       "n_snapshots", "shear_overhead_seconds", *(f"cpu_{s}" for s in COST_STAGES))}
        for k, v in cost.items():
            put(k, _median(v))
        for k in ("n_particles", "overlap_rel", "energy_error", "overlap_max"):
            v = col(p, k)
            put(k, float(np.nanmax(v)) if np.any(np.isfinite(v)) else math.nan)
        paired = next((o for o in spec.points if o.name == p.paired_with), None)
        for q in QUANTITIES:
            v = col(p, q)
            st = seed_statistics(v[:, None], col(p, q + "_se")[:, None])
            put(q + "_per_seed", v)
            put(q, float(st["mean"][0]))
            put(q + "_sd", float(st["sd"][0]))
            put(q + "_se", float(st["se"][0]))
            put(q + "_run_se", float(st["run_se"][0]))
            if paired is None:
                dev, dev_se, n = 0.0, 0.0, int(st["n"][0])
            else:
                ref_v = np.array([float(by_run.get((paired.name, run.pair_seed), {}).get(q, math.nan))
                                  for run in p.runs] + [math.nan] * (n_pair - len(p.runs)))
                dev, dev_se, n = paired_deviation(v, ref_v)
            put(q + "_dev", dev)
            put(q + "_dev_se", dev_se)
            put(q + "_dev_n", n)
    for k, v in rows.items():
        data[k] = np.asarray(v)
    ref_index = names.index(spec.reference)
    data["cost_ratio"] = data["cpu_time"] / data["cpu_time"][ref_index]
    data["wall_cost_ratio"] = data["wall_time"] / data["wall_time"][ref_index]
    scores, noise_all, sig_max = [], np.ones(len(names), bool), np.zeros(len(names))
    for q in QUANTITIES:
        dev, dev_se = data[q + "_dev"], data[q + "_dev_se"]
        tol = tolerance(q, float(data[q][ref_index]), options)
        with np.errstate(invalid="ignore", divide="ignore"):
            sig = np.where(dev_se > 0, np.abs(dev) / dev_se, np.where(dev == 0, 0.0, np.inf))
            score = np.abs(dev) / tol
        noise = within_noise(dev, dev_se, options["noise_sigmas"])
        data.update({q + "_sigmas": sig, q + "_within_noise": noise.astype(np.int8), q + "_score": score,
                     q + "_tolerance": np.full(len(names), tol)})
        if QUANTITIES[q].tolerance and np.isfinite(data[q][ref_index]):   # measurable in this geometry
            noise_all &= noise
            scores.append(np.where(np.isfinite(score), score, np.inf))
            sig_max = np.maximum(sig_max, np.where(np.isfinite(sig), sig, np.inf))
    score = np.max(scores, axis=0) if scores else np.zeros(len(names))
    data.update(score=score, max_sigmas=sig_max, within_noise=noise_all.astype(np.int8),
                within_tolerance=(score <= 1.0).astype(np.int8))
    data["pareto"] = pareto_front(data["cpu_time"], np.where(np.isfinite(score), score, np.nan)).astype(np.int8)
    for key in ("dt", "dt_over_tc", "R_i"):
        data[key] = np.array([getattr(p, key) for p in spec.points])
    data["t_max"] = np.array([max(r.t_max for r in p.runs) for p in spec.points])
    data["n_seeds"] = np.array([len(p.runs) for p in spec.points], dtype=np.int32)
    dims = {k: (("point", "pair") if k.endswith("_per_seed") else ("point",)) for k in data}
    ds = xr.Dataset({k: (dims[k], np.asarray(v)) for k, v in data.items()},
                    coords={"point": names, "pair": np.arange(n_pair),
                            "knob": ("point", [p.knob for p in spec.points]),
                            "value": ("point", [p.value for p in spec.points]),
                            "value_units": ("point", [p.unit for p in spec.points]),
                            "settings": ("point", [p.settings for p in spec.points]),
                            "paired_with": ("point", [p.paired_with for p in spec.points]),
                            "seeds": ("point", [" ".join(str(r.seed) for r in p.runs) for p in spec.points])})
    annotate(ds, "accuracy", options)
    combos = {p.name: [[k, float(v)] for k, v in p.combination] for p in spec.points}
    ds.attrs.update(reference=spec.reference, settings=json.dumps(options, sort_keys=True),
                    combinations=json.dumps(combos, sort_keys=True),
                    reference_settings=json.dumps(spec.reference_settings, sort_keys=True),
                    reference_seeds=" ".join(str(r.seed) for r in ref_point.runs),
                    deviation_definition="mean over seeds i of Q(point, seed_i) - Q(paired point, pair seed_i); "
                                         "_dev_se = sd of those differences / sqrt(n) (n - 1 dof)",
                    score_definition="max over the quantities with a tolerance of |deviation| / tolerance "
                                     "(relative tolerances times the reference's value); <= 1: within every one",
                    within_noise_definition=f"|deviation| <= {options['noise_sigmas']} _dev_se for every quantity "
                                            "with a tolerance",
                    pareto_definition="no other point has cpu_time <= and score <= with one strictly less")
    return ds


# ----------------------------------------------------------------------------- selections


def points_of(ds, kind: str) -> list[str]:
    return [str(p) for p in ds["point"].values[ds["knob"].values == kind]]


def one_knob_names(ds) -> list[str]:
    """The knobs of the one-knob points, in study order (not the reference, the noise floor, the rate axis
    or combinations)."""
    skip = (REFERENCE_KNOB, NOISE, RATE, "combination")
    return [k for k in dict.fromkeys(ds["knob"].values.tolist()) if k not in skip]


def noise_floor(ds) -> dict[str, tuple[float, float]]:
    """Per quantity, (mean, SE) of the noise floor's paired deviation (the reference against itself at other
    seeds); empty if the study has no noise floor."""
    names = points_of(ds, NOISE)
    if not names:
        return {}
    row = ds.sel(point=names[0])
    return {q: (float(row[q + "_dev"]), float(row[q + "_dev_se"])) for q in QUANTITIES}
