"""The accuracy-cost study (issue 7): what each speed knob costs in accuracy and saves in time.

Contract:
- ``measure_point(fields, bands, shear, ...)`` reads one study point's
  ``ringshear.fields`` / ``ringshear.bands`` datasets (or paths) and its shear
  file and returns the measured quantities with standard errors
  (:data:`QUANTITIES`) plus the largest overlap and the energy-balance error.
- ``compare(records, reference, settings)`` turns per-point records (dicts:
  name, knob, value, wall_time, particle_steps, the quantities and their
  ``_se``) into a ``ringshear.accuracy`` xarray Dataset (dim ``point``):
  deviation from the reference, its standard error (point and reference
  combined in quadrature), |deviation|/se, within-noise and within-tolerance
  flags, a tolerance-normalised error score and the Pareto front in
  (wall time, score).
- ``classify_knobs(ds)`` / ``summary_paragraph(ds)`` say from the numbers
  which knobs are cheap (a setting that costs less than ``cheap_cost_ratio``
  of the reference with every deviation within noise) and which are not;
  ``markdown_table(ds)`` and ``plot_study(ds, path)`` render the study;
  ``collect_study(spec, ...)`` does all of it from the workflow's spec
  (workflow/lib/accuracy_study.study_spec) and writes the files.

Statistical notes: the standard errors are the block-jackknife errors of the
fields (``*_se``) and the fit errors of the bands; a point's deviation is
``Q_point - Q_ref`` with ``se = sqrt(se_point^2 + se_ref^2)``. Analysis-only
points (window, bin size) share particles with the reference, so their
errors are correlated and the quadrature sum over-states the noise (a
conservative "within noise"). Cell averages take ``se = sqrt(sum se^2)/n``
(cells treated as independent).
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

#: quantity -> (units, long name, tolerance key, tolerance is relative)
QUANTITIES: dict[str, tuple[str, str, str, bool]] = {
    "R_c": ("m", "surface shear-band centre R_c (erf fit, eq. 2)", "tol_R_c", False),
    "W": ("m", "surface shear-band width W (erf fit, eq. 2)", "tol_W", False),
    "tau_over_p": ("1", "band |tau|/p (mu_eff): mean over cells with gamma_dot above a fraction of its maximum",
                   "tol_tau_over_p", True),
    "nu": ("1", "bulk volume fraction: mean over interior cells", "tol_nu", False),
    "C": ("1", "bulk coordination number: mean over interior cells", "tol_C", False),
}
DEFAULTS = {"gamma_dot_fraction": 0.5, "interior_margin": 0.006, "noise_sigmas": 2.0, "cheap_cost_ratio": 0.8,
            "tol_R_c": 0.002, "tol_W": 0.002, "tol_tau_over_p": 0.1, "tol_nu": 0.01, "tol_C": 0.2,
            "goal_R_c": 0.002, "goal_tau_over_p": 0.1, "goal_cost_ratio": 0.1}
#: knob value of combination rows and of the reference
COMBINATION, REFERENCE_KNOB = "combination", "reference"


def settings_with_defaults(settings: dict | None) -> dict:
    return {**DEFAULTS, **(settings or {})}


# ----------------------------------------------------------------------------- per point


def read_benchmark_seconds(path, column: str = "s") -> float:
    """Seconds in ``column`` of a Snakemake benchmark file (``s``: wall, ``cpu_time``: CPU), mean over
    its repeats; nan if missing."""
    path = Path(path)
    if not path.is_file():
        return math.nan
    with open(path) as fh:
        rows = list(csv.DictReader(fh, delimiter="\t"))
    values = [float(r[column]) for r in rows if r.get(column) not in (None, "", "NA")]
    return float(np.mean(values)) if values else math.nan


def cell_mean(values, se, select) -> tuple[float, float]:
    """Mean of ``values`` over the finite selected cells and its standard error sqrt(sum se^2)/n."""
    values, select = np.asarray(values, float), np.asarray(select, bool)
    se = np.full_like(values, np.nan) if se is None else np.asarray(se, float)
    ok = select & np.isfinite(values)
    n = int(ok.sum())
    if n == 0:
        return math.nan, math.nan
    s = se[ok]
    err = float(np.sqrt(np.sum(s[np.isfinite(s)] ** 2)) / n) if np.any(np.isfinite(s)) else math.nan
    return float(values[ok].mean()), err


def band_cells(gamma_dot, fraction: float) -> np.ndarray:
    """Cells with gamma_dot > fraction * max(gamma_dot) (NaN cells excluded)."""
    g = np.asarray(gamma_dot, float)
    if not np.any(np.isfinite(g)):
        return np.zeros(g.shape, bool)
    with np.errstate(invalid="ignore"):
        return np.isfinite(g) & (g > fraction * np.nanmax(g))


def interior_cells(r, z, surface_height, R_i: float, R_o: float, margin: float) -> np.ndarray:
    """Cells (r, z) at least ``margin`` from the cylinders, the bottom and the free surface of their column."""
    r, z, h = np.asarray(r, float), np.asarray(z, float), np.asarray(surface_height, float)
    rr, zz = np.meshgrid(r, z, indexing="ij")
    hh = np.broadcast_to(h[:, None], rr.shape)
    with np.errstate(invalid="ignore"):
        return (rr >= R_i + margin) & (rr <= R_o - margin) & (zz >= margin) & np.isfinite(hh) & (zz <= hh - margin)


def energy_balance_error(time, kinetic, potential, elastic, wall_work, dissipated, t_max: float = math.inf) -> float:
    """|W - D - dE| / |W| between the first record and the last with time <= t_max (W, D cumulative)."""
    t = np.asarray(time, float)
    keep = np.flatnonzero(t <= t_max + 1e-12)
    if keep.size < 2:
        return math.nan
    i, j = keep[0], keep[-1]
    e = np.asarray(kinetic, float) + np.asarray(potential, float) + np.asarray(elastic, float)
    w = float(np.asarray(wall_work, float)[j] - np.asarray(wall_work, float)[i])
    d = float(np.asarray(dissipated, float)[j] - np.asarray(dissipated, float)[i])
    if not (abs(w) > 0 and math.isfinite(w)):
        return math.nan
    return abs(w - d - float(e[j] - e[i])) / abs(w)


def _open(data, stage):
    if isinstance(data, xr.Dataset):
        return data
    from simcore.ncio import open_checked

    return open_checked(Path(data), stage)


def measure_point(fields, bands, shear=None, *, t_max: float = math.inf, gamma_dot_fraction: float = 0.5,
                  interior_margin: float = 0.006) -> dict:
    """Quantities (with ``_se``) of one point, its largest overlap and energy-balance error, from its files."""
    f, b = _open(fields, "fields"), _open(bands, "bands")
    out: dict = {}
    for q in ("R_c", "W"):
        usable = int(b["surface_usable"].values) if "surface_usable" in b else 1
        out[q] = float(b[f"surface_{q}"].values) if usable else math.nan
        out[q + "_se"] = float(b[f"surface_{q}_se"].values) if usable else math.nan
    se = lambda name: f[name + "_se"].values if name + "_se" in f else None  # noqa: E731
    out["tau_over_p"], out["tau_over_p_se"] = cell_mean(f["tau_over_p"].values, se("tau_over_p"),
                                                        band_cells(f["gamma_dot"].values, gamma_dot_fraction))
    inner = interior_cells(f["r"].values, f["z"].values, f["surface_height"].values, float(f.attrs["R_i"]),
                           float(f.attrs["R_o"]), interior_margin)
    for q in ("nu", "C"):
        out[q], out[q + "_se"] = cell_mean(f[q].values, se(q), inner)
    out["n_band_cells"] = int(band_cells(f["gamma_dot"].values, gamma_dot_fraction).sum())
    out["n_interior_cells"] = int(inner.sum())
    if shear is not None:
        s = _open(shear, "shear")
        t = s["time"].values
        ov = s["overlap_max"].values[t <= t_max + 1e-12] if "overlap_max" in s else np.array([])
        out["overlap_max"] = float(np.nanmax(ov)) if ov.size else math.nan
        mobile = s["glued"].values == 0
        out["overlap_rel"] = out["overlap_max"] / float(np.min(s["radius"].values[mobile]))
        names = ("energy_time", "kinetic_energy", "potential_energy", "elastic_energy", "wall_work",
                 "dissipated_energy")
        out["energy_error"] = (energy_balance_error(*(s[n].values for n in names), t_max=t_max)
                               if all(n in s for n in names) else math.nan)
        n = int(s.attrs.get("n_mobile", 0)) + int(s.attrs.get("n_glued", 0))
        steps = float(s.attrs.get("particle_steps_per_second", math.nan)) * float(s.attrs.get("wall_seconds", math.nan))
        out["n_particles"] = n
        out["particle_steps_run"] = steps
        out["shear_wall_seconds"] = float(s.attrs.get("wall_seconds", math.nan))
    return out


# ----------------------------------------------------------------------------- the study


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


def compare(records: list[dict], reference: str, settings: dict | None = None) -> xr.Dataset:
    """The study dataset (dim point) from per-point records; see the module docstring."""
    st = settings_with_defaults(settings)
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
    for q, (_, _, tol_key, relative) in QUANTITIES.items():
        v, se = col(q), col(q + "_se")
        rv, rse = float(ref.get(q, math.nan)), float(ref.get(q + "_se", math.nan))
        dev = v - rv
        dev_se = np.sqrt(np.nan_to_num(se, nan=0.0) ** 2 + (0.0 if math.isnan(rse) else rse) ** 2)
        is_ref = np.array([n == reference for n in names])
        dev_se[is_ref] = np.where(np.isfinite(se[is_ref]), se[is_ref], 0.0)  # the reference against itself: 0 +- its se
        with np.errstate(invalid="ignore", divide="ignore"):
            sig = np.where(dev_se > 0, np.abs(dev) / dev_se, np.where(dev == 0, 0.0, np.inf))
            tol = st[tol_key] * (abs(rv) if relative else 1.0)
            score = np.abs(dev) / tol
        noise = within_noise(dev, dev_se, st["noise_sigmas"])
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
    data.update(goal_checks(data, float(ref.get("tau_over_p", math.nan)), st))
    ds = xr.Dataset({k: (("point",), np.asarray(v)) for k, v in data.items()},
                    coords={"point": names, "knob": ("point", [r["knob"] for r in records]),
                            "value": ("point", col("value")),
                            "value_units": ("point", [r.get("unit", "") for r in records]),
                            "settings": ("point", [r.get("settings", "") for r in records])})
    _annotate(ds, st)
    combos = {r["name"]: [[k, float(v)] for k, v in r.get("combination", [])] for r in records
              if r["knob"] == COMBINATION}
    ds.attrs.update(reference=reference, settings=json.dumps(st, sort_keys=True),
                    combinations=json.dumps(combos, sort_keys=True),
                    goal_definition=f"|R_c deviation| <= {st['goal_R_c']:g} m, |tau_over_p deviation| <= "
                                    f"{st['goal_tau_over_p']:g} x the reference's, cost_ratio <= "
                                    f"{st['goal_cost_ratio']:g} (deviations by their value, not their noise)",
                    deviation_definition="Q_point - Q_reference; _dev_se = sqrt(se_point^2 + se_reference^2)",
                    score_definition="max over quantities of |deviation| / tolerance (tolerance relative to the "
                                     "reference value for tau_over_p); <= 1: within every tolerance",
                    within_noise_definition=f"|deviation| <= {st['noise_sigmas']} _dev_se for every quantity",
                    pareto_definition="no other point has wall_time <= and score <= with one strictly less")
    return ds


def goal_checks(data: dict, tau_ref: float, st: dict) -> dict:
    """Per point, the default profile's goal (issue 7) as numbers: the ratios of |dR_c| to goal_R_c,
    |d(tau/p)| to goal_tau_over_p x tau/p of the reference, and cost_ratio to goal_cost_ratio, each met
    where <= 1; ``goal_met`` where all three are (a NaN, e.g. a failed fit, is not met)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        tol = {"R_c": st["goal_R_c"], "tau_over_p": st["goal_tau_over_p"] * abs(tau_ref)}
        ratios = {f"goal_{q}_ratio": np.abs(data[q + "_dev"]) / t for q, t in tol.items()}
        ratios["goal_cost_ratio"] = np.asarray(data["cost_ratio"], float) / st["goal_cost_ratio"]
        met = np.ones(len(data["cost_ratio"]), bool)
        for r in ratios.values():
            met &= np.isfinite(r) & (r <= 1.0)
        spare = met.copy()   # also with one standard error added to each deviation
        for q, t in tol.items():
            spare &= (np.abs(data[q + "_dev"]) + np.nan_to_num(data[q + "_dev_se"], nan=np.inf)) <= t
    return {**ratios, "goal_met": met.astype(np.int8), "goal_met_1se": spare.astype(np.int8)}


def _annotate(ds: xr.Dataset, st: dict) -> None:
    table = {
        "wall_time": ("s", "wall time to produce the point alone: packing + (share of) shear run + fields + bands"),
        "cost_ratio": ("1", "wall_time / wall_time of the reference"),
        "cpu_time": ("s", "CPU time to produce the point alone (benchmark cpu_time, same parts as wall_time)"),
        "cpu_cost_ratio": ("1", "cpu_time / cpu_time of the reference (less sensitive to other load)"),
        "particle_steps": ("1", "particle-steps of the shear run the point needs (share of the reference's for "
                                "analysis-only points)"),
        "dt": ("s", "time step"), "dt_over_tc": ("1", "dt / t_c,min"), "R_i": ("m", "inner cylinder radius"),
        "t_max": ("s", "shearing time the point needs"),
        "overlap_max": ("m", "largest overlap over the snapshots"),
        "overlap_rel": ("1", "largest overlap / smallest mobile radius"),
        "energy_error": ("1", "energy-balance error |W - D - dE| / |W| over the run (wall work W, dissipation D)"),
        "score": ("1", "max over quantities of |deviation| / tolerance"),
        "max_sigmas": ("1", "max over quantities of |deviation| / its standard error"),
        "within_noise": ("1", f"1 if every deviation is within {st['noise_sigmas']} standard errors"),
        "within_tolerance": ("1", "1 if score <= 1"),
        "pareto": ("1", "1 if on the Pareto front of (wall_time, score)"),
        "goal_R_c_ratio": ("1", f"|R_c deviation| / {st['goal_R_c']:g} m (goal of the default profile)"),
        "goal_tau_over_p_ratio": ("1", f"|tau_over_p deviation| / ({st['goal_tau_over_p']:g} x the reference's)"),
        "goal_cost_ratio": ("1", f"cost_ratio / {st['goal_cost_ratio']:g}"),
        "goal_met": ("1", "1 if every goal ratio is <= 1"),
        "goal_met_1se": ("1", "1 if the goal is met also with one standard error added to the R_c and tau_over_p "
                              "deviations"),
        "settings": ("1", "knobs of a combination, in the point-name tags ('' for one-knob points)"),
        "value": ("1", "value of the knob (units in value_units)"),
        "knob": ("1", "the knob changed at this point ('reference' for the reference)"),
        "point": ("1", "name of the study point"),
        "value_units": ("1", "units of value"),
    }
    for q, (units, long, _, _) in QUANTITIES.items():
        table.update({q: (units, long), q + "_se": (units, "standard error of " + long),
                      q + "_dev": (units, "deviation from the reference of " + long),
                      q + "_dev_se": (units, "standard error of the deviation (quadrature with the reference)"),
                      q + "_sigmas": ("1", "|deviation| / its standard error, " + q),
                      q + "_within_noise": ("1", f"1 if |deviation| <= {st['noise_sigmas']} standard errors, " + q),
                      q + "_score": ("1", "|deviation| / tolerance, " + q)})
    for name in list(ds.data_vars) + list(ds.coords):
        units, long = table.get(name, ("1", name))
        ds[name].attrs.update(units=units, long_name=long)


# ----------------------------------------------------------------------------- verdicts


def one_knob_names(ds: xr.Dataset) -> list[str]:
    """The knobs of the one-knob points, in study order (not the reference, not combinations)."""
    return [k for k in dict.fromkeys(ds["knob"].values.tolist()) if k not in (REFERENCE_KNOB, COMBINATION)]


def combination_points(ds: xr.Dataset) -> list[str]:
    return [str(p) for p in ds["point"].values[ds["knob"].values == COMBINATION]]


def component_points(ds: xr.Dataset) -> list[str]:
    """One-knob points at a (knob, value) that some combination uses: the parts of the combinations."""
    used = {(k, float(v)) for pairs in json.loads(ds.attrs.get("combinations", "{}")).values() for k, v in pairs}
    return [str(p) for p, k, v in zip(ds["point"].values, ds["knob"].values, ds["value"].values, strict=True)
            if (str(k), float(v)) in used]


def classify_knobs(ds: xr.Dataset) -> dict[str, dict]:
    """Per knob, judged on its settings below cheap_cost_ratio of the reference's wall time:
    'cheap' (one has every deviation within noise and within tolerance), 'cheap_within_tolerance'
    (within tolerance, not within noise), 'inconclusive' (within noise only: the noise exceeds the
    tolerance), 'not_cheap' (every one leaves noise and tolerance) or 'no_saving' (none is cheaper)."""
    st = json.loads(ds.attrs["settings"])
    out: dict[str, dict] = {}
    for knob in one_knob_names(ds):
        sel = ds.where(ds["knob"] == knob, drop=True)
        ratio = sel["cost_ratio"].values
        cheaper = np.isfinite(ratio) & (ratio < st["cheap_cost_ratio"])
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
            worst_q = max(QUANTITIES, key=lambda q: np.nan_to_num(sel[q + "_score"].values[i], nan=np.inf))
            info["worst_quantity"] = worst_q
        out[knob] = info
    return out


def _fmt(x: float, digits: int = 3) -> str:
    return "nan" if not np.isfinite(x) else f"{x:.{digits}g}"


def _pct(ratio: float) -> str:
    return "nan %" if not np.isfinite(ratio) else f"{100 * ratio:.0f} %"


def summary_paragraph(ds: xr.Dataset) -> str:
    """A short paragraph, generated from the numbers, on which knobs are cheap and which are not."""
    st = json.loads(ds.attrs["settings"])
    verdicts = classify_knobs(ds)
    ref = ds.sel(point=ds.attrs["reference"])
    unit = lambda p: {"1": "", "": ""}.get(u := str(ds["value_units"].sel(point=p).values), " " + u)  # noqa: E731
    parts = [f"Against the reference ({ds.attrs['reference']}, {_fmt(float(ref['wall_time']))} s of wall time), "
             f"a setting counts as cheaper below {st['cheap_cost_ratio']:g} of that wall time, and a deviation "
             f"within {st['noise_sigmas']:g} combined standard errors reads as noise."]
    cheap = [k for k, v in verdicts.items() if v["verdict"] == "cheap"]
    if cheap:
        parts.append("Cheap (deviation within noise at lower cost): " + "; ".join(
            f"{k} down to {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])} "
            f"({_pct(verdicts[k]['best_cost_ratio'])} of the reference's wall time, largest deviation "
            f"{_fmt(verdicts[k]['best_sigmas'], 2)} sigma)" for k in cheap) + ".")
    tol = [k for k, v in verdicts.items() if v["verdict"] == "cheap_within_tolerance"]
    if tol:
        parts.append("Cheap within the tolerances but outside the noise: " + "; ".join(
            f"{k} at {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])} "
            f"({_pct(verdicts[k]['best_cost_ratio'])}, {verdicts[k]['worst_quantity']} at "
            f"{_fmt(verdicts[k]['best_score'], 2)} of its tolerance)" for k in tol) + ".")
    unsure = [k for k, v in verdicts.items() if v["verdict"] == "inconclusive"]
    if unsure:
        parts.append("Inconclusive (within the noise, but the noise is wider than a tolerance; average longer): "
                     + "; ".join(f"{k} at {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])} "
                                 f"({_pct(verdicts[k]['best_cost_ratio'])})" for k in unsure) + ".")
    bad = [k for k, v in verdicts.items() if v["verdict"] == "not_cheap"]
    if bad:
        parts.append("Not cheap (every cheaper setting leaves a tolerance): " + "; ".join(
            f"{k} (at {verdicts[k]['best_value']:g}{unit(verdicts[k]['best_point'])}, "
            f"{_pct(verdicts[k]['best_cost_ratio'])} of the cost, {verdicts[k]['worst_quantity']} is off "
            f"by {_fmt(verdicts[k]['best_score'], 2)} tolerances)" for k in bad) + ".")
    none = [k for k, v in verdicts.items() if v["verdict"] == "no_saving"]
    if none:
        parts.append("No saving: " + ", ".join(f"{k} (cheapest setting {_pct(verdicts[k]['min_cost_ratio'])})"
                                               for k in none) + ".")
    front = [str(p) for p in ds["point"].values[ds["pareto"].values == 1]]
    parts.append("Pareto front (wall time, error score): " + (", ".join(front) or "empty (no finite score)") + ".")
    failed = [str(p) for p in ds["point"].values[~np.isfinite(ds["score"].values)]]
    if failed:
        parts.append("Not scored (a fit or a cell selection failed): " + ", ".join(failed) + ".")
    parts += combination_sentences(ds)
    return " ".join(parts)


def _signed(x: float, digits: int = 2) -> str:
    return "nan" if not np.isfinite(x) else f"{x:+.{digits}g}"


def _dev(row: xr.Dataset, q: str, scale: float) -> str:
    """'+0.31 ± 0.12': a point's deviation of q and its standard error, times scale."""
    return f"{_signed(scale * float(row[q + '_dev']))} ± {_fmt(scale * float(row[q + '_dev_se']), 2)}"


def combination_sentences(ds: xr.Dataset) -> list[str]:
    """One sentence per combination against the default profile's goal, then the verdict: the cheapest
    combination that meets it, or the closest (smallest largest goal ratio) when none does."""
    combos = combination_points(ds)
    if not combos:
        return []
    st = json.loads(ds.attrs["settings"])
    ref = ds.sel(point=ds.attrs["reference"])
    tau_ref = float(ref["tau_over_p"])
    goal = (f"R_c within {1e3 * st['goal_R_c']:g} mm, |τ|/p within {100 * st['goal_tau_over_p']:g} %, "
            f"cost <= {st['goal_cost_ratio']:g}")
    out = [f"Goal of the default profile: {goal} of the reference."]
    for c in combos:
        d = ds.sel(point=c)
        rel = 100.0 / abs(tau_ref) if tau_ref else math.nan
        missed = []
        if not float(d["goal_cost_ratio"]) <= 1.0:
            missed.append(f"cost {_fmt(float(d['cost_ratio']), 3)} > {st['goal_cost_ratio']:g}")
        if not float(d["goal_R_c_ratio"]) <= 1.0:
            missed.append(f"R_c off by {_fmt(1e3 * abs(float(d['R_c_dev'])), 3)} mm > {1e3 * st['goal_R_c']:g} mm")
        if not float(d["goal_tau_over_p_ratio"]) <= 1.0:
            missed.append(f"|τ|/p off by {_fmt(rel * abs(float(d['tau_over_p_dev'])), 3)} % > "
                          f"{100 * st['goal_tau_over_p']:g} %")
        if not int(d["goal_met"]):
            verdict = "does not meet the goal (" + "; ".join(missed) + ")"
        elif int(d["goal_met_1se"]):
            verdict = "meets the goal, also with one standard error added to its deviations"
        else:
            verdict = "meets the goal, but not with one standard error added to its deviations (at the edge)"
        cpu = (f" (CPU time {_fmt(float(d['cpu_time']))} s, {_fmt(float(d['cpu_cost_ratio']), 2)} of the "
               f"reference's)" if np.isfinite(float(d["cpu_cost_ratio"])) else "")
        out.append(f"Combination {c} ({d['settings'].item()}): {_fmt(float(d['wall_time']))} s, "
                   f"{_fmt(float(d['cost_ratio']), 2)} of the reference's wall time{cpu}; "
                   f"R_c {_dev(d, 'R_c', 1e3)} mm, W {_dev(d, 'W', 1e3)} mm, "
                   f"|τ|/p {_dev(d, 'tau_over_p', rel)} %: {verdict}.")
    best = chosen_combination(ds)
    if best["meets_goal"]:
        spare = "with one standard error to spare" if best["with_1se"] else "(none with one standard error to spare)"
        out.append(f"Cheapest combination that meets the goal {spare}: {best['point']} "
                   f"({_pct(best['cost_ratio'])} of the reference's cost).")
    elif best["point"] is not None:
        out.append(f"No combination meets the goal; the closest is {best['point']} (largest goal ratio "
                   f"{_fmt(best['worst_ratio'], 3)}, from {best['worst_goal']}).")
    return out


GOAL_RATIOS = {"goal_R_c_ratio": "R_c", "goal_tau_over_p_ratio": "|τ|/p", "goal_cost_ratio": "cost"}


def chosen_combination(ds: xr.Dataset) -> dict:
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


def combinations_report(ds: xr.Dataset) -> str:
    """Markdown of the combinations: a table of the reference, the combinations and their one-knob parts
    present in the study, and the goal sentences."""
    keep = [ds.attrs["reference"]] + component_points(ds) + combination_points(ds)
    sub = ds.sel(point=list(dict.fromkeys(keep)))
    return ("# Combined settings against the reference\n\n" + markdown_table(sub) + "\n\n"
            + " ".join(combination_sentences(ds)) + "\n")


def markdown_table(ds: xr.Dataset) -> str:
    cols = ["point", "knob", "value", "wall s", "cost", "steps"] + [f"d{q}" for q in QUANTITIES] + [
        "score", "max σ", "noise", "overlap/a", "energy err", "Pareto"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for i, p in enumerate(ds["point"].values):
        value = (str(ds["settings"].values[i]) if str(ds["knob"].values[i]) == COMBINATION
                 else _fmt(float(ds["value"].values[i]), 4))
        row = [str(p), str(ds["knob"].values[i]), value,
               _fmt(float(ds["wall_time"].values[i])), _fmt(float(ds["cost_ratio"].values[i]), 2),
               _fmt(float(ds["particle_steps"].values[i]), 3)]
        for q in QUANTITIES:
            scale = 1e3 if QUANTITIES[q][0] == "m" else 1.0
            row.append(f"{_fmt(scale * float(ds[q + '_dev'].values[i]), 2)} ± "
                       f"{_fmt(scale * float(ds[q + '_dev_se'].values[i]), 2)}")
        row += [_fmt(float(ds["score"].values[i]), 2), _fmt(float(ds["max_sigmas"].values[i]), 2),
                "yes" if ds["within_noise"].values[i] else "no", _fmt(float(ds["overlap_rel"].values[i]), 2),
                _fmt(float(ds["energy_error"].values[i]), 2), "●" if ds["pareto"].values[i] else ""]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append("Deviations from the reference ± their standard error (R_c, W in mm; |τ|/p, ν, C in 1); "
                 "cost = wall time / the reference's; score = largest |deviation| / tolerance; "
                 "noise: every deviation within the noise."
                 + (" A combination's value lists its knobs by point-name tag (dt = t_c,min / n, fo = f_o, "
                    "wedge = opening angle, kn = k_n, tstart = t_start, win = window snapshots, bin = cell size)."
                    if combination_points(ds) else ""))
    return "\n".join(lines)


def plot_study(ds: xr.Dataset, path) -> Path:
    """Error score and |deviation|/sigma against wall time, one curve per knob (through the reference),
    Pareto front marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    st = json.loads(ds.attrs["settings"])
    ref = ds.attrs["reference"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    knobs = one_knob_names(ds)
    combos = combination_points(ds)
    rsel = ds.sel(point=ref)
    finite = lambda a: np.where(np.isfinite(a), a, np.nan)  # noqa: E731 - inf (failed fit) is not drawn
    for name, ax, ylabel, line in (("score", axes[0], "error score (max |deviation| / tolerance)", 1.0),
                                   ("max_sigmas", axes[1], "max |deviation| / standard error",
                                    st["noise_sigmas"])):
        for k in knobs:
            sel = ds.where(ds["knob"] == k, drop=True)
            x = np.append(sel["wall_time"].values, float(rsel["wall_time"]))
            y = finite(np.append(sel[name].values, float(rsel[name])))
            order = np.argsort(x)
            ax.plot(x[order], y[order], "o-", label=k, ms=4)
        for j, c in enumerate(combos):
            csel = ds.sel(point=c)
            x, y = float(csel["wall_time"]), finite(float(csel[name]))
            ax.plot([x], [y], "D", color="crimson", ms=7, mec="k", label="combinations" if j == 0 else None)
            ax.annotate(c.removeprefix("acc_combo"), (x, y), textcoords="offset points", xytext=(5, 4),
                        fontsize=7, color="crimson")
        if combos:
            ax.axvline(st["goal_cost_ratio"] * float(rsel["wall_time"]), color="crimson", lw=0.8, ls="--",
                       label=f"goal: {st['goal_cost_ratio']:g} x the reference's cost")
        ax.plot([float(rsel["wall_time"])], [finite(float(rsel[name]))], "k*", ms=12, label="reference")
        if name == "score" and int(ds["pareto"].sum()) > 0:
            front = ds.where(ds["pareto"] == 1, drop=True)
            order = np.argsort(front["wall_time"].values)
            ax.step(front["wall_time"].values[order], front["score"].values[order], "k--", where="post", lw=1,
                    label="Pareto front")
            ax.plot(front["wall_time"].values, front["score"].values, "o", mfc="none", mec="k", ms=10)
        ax.axhline(line, color="grey", lw=0.8, ls=":")
        if np.any(np.isfinite(ds["wall_time"].values) & (ds["wall_time"].values > 0)):
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())   # minor labels overlap
        ax.set_xlabel("wall time to produce the point, s")
        ax.set_ylabel(ylabel)
    axes[0].legend(fontsize=7)
    fig.suptitle("accuracy against cost, one knob changed per curve"
                 + ("; combined settings as diamonds" if combos else ""))
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------- the workflow's entry


def point_records(spec: dict, measure=measure_point, seconds=read_benchmark_seconds) -> list[dict]:
    """One record per point of the workflow spec: its knob, cost and measured quantities."""
    st = settings_with_defaults(spec.get("compare"))
    records = []
    for row in spec["points"]:
        m = measure(row["fields"], row["bands"], row["shear"], t_max=row["t_max"],
                    gamma_dot_fraction=st["gamma_dot_fraction"], interior_margin=st["interior_margin"])
        wall = sum(seconds(p) * f for p, f in row["cost_parts"])
        cpu = sum(seconds(p, "cpu_time") * f for p, f in row["cost_parts"])
        records.append({**{k: row[k] for k in ("name", "knob", "value", "unit", "dt", "dt_over_tc", "R_i", "t_max")},
                        "settings": row.get("settings", ""), "combination": row.get("combination", []),
                        **m, "wall_time": wall, "cpu_time": cpu,
                        "particle_steps": m.get("particle_steps_run", math.nan) * row["share"]})
    return records


def collect_study(spec: dict, *, dataset, table, figure, paragraph, combinations=None, combinations_figure=None,
                  config_hash: str = "") -> str:
    """Measure every point, compare, write the NetCDF, table, figure and paragraph; return the paragraph."""
    from simcore.ncio import provenance_attrs, write_dataset_atomic

    ds = compare(point_records(spec), spec["reference"], spec.get("compare"))
    ds.attrs["knob_long_names"] = json.dumps(spec.get("knob_long_names", {}), sort_keys=True)
    text = summary_paragraph(ds)
    ds.attrs["summary"] = text
    Path(dataset).parent.mkdir(parents=True, exist_ok=True)
    inputs = sorted({p for row in spec["points"] for p in (row["fields"], row["bands"], row["shear"])})
    write_dataset_atomic(ds, dataset, provenance_attrs("accuracy", None, inputs=inputs, config_hash=config_hash))
    Path(table).parent.mkdir(parents=True, exist_ok=True)
    Path(table).write_text("# Accuracy against cost\n\n" + markdown_table(ds) + "\n\n" + text + "\n")
    Path(paragraph).write_text(text + "\n")
    plot_study(ds, figure)
    if combinations is not None:
        Path(combinations).write_text(combinations_report(ds))
    if combinations_figure is not None:
        keep = [ds.attrs["reference"]] + component_points(ds) + combination_points(ds)
        plot_study(ds.sel(point=list(dict.fromkeys(keep))), combinations_figure)
    return text
