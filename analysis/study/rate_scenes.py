"""The rate knob measured on the claim rows' own statistics at a scene (H, μ), seed-paired.

Contract: every claim row's value is a mean over seeds of a per-seed value (``E.stat`` rows average
``<q>_per_seed``, a range averages its ends, γ̇_c is exp(mean ln), ``tau_I_vs_p`` is the mean of per-seed
differences, a friction row the difference of the two μ's means). So the report's own row code run on one seed
alone (``analysis.ensemble.seed_subset``) gives that seed's value of every row, and a row's rate bias is the
paired mean of its per-seed values; no statistic is re-implemented here.

* ``per_seed_rows(mu, ens)`` -> :class:`SeedRows`: {row key: (n_seeds, n_ends)} from
  ``row_measures(mu, seed_subset(ens, [s]))``: one end for a value row, two (low, high) for a range; the rows of
  ``LOG_KEYS`` (γ̇_c, the peak's p) in ln; with ``surface_R_c`` and ``surface_W`` (m) per seed beside them.
  ``per_seed_friction_rows(e0, e4)``: the "0.4 − 0" rows over the seeds both ensembles hold.
* ``paired_bias(slow, fast)`` -> {key: :class:`RowBias`}: per end the mean of d_s = fast_s − slow_s over the seeds
  both hold (matched by seed number, not position), its SE sd/√n (``compare.paired_deviation``).
  ``paired_row_bias(slow, fast)`` and ``paired_friction_bias(slow0, slow4, fast0, fast4)`` do it for ensembles,
  after ``check_pair`` refused scenes that differ in fill_height, μ, wedge_angle_deg, R_i or R_o, share the rate,
  or differ in a ``shared_fields`` value (the window in turns and its snapshots, the scene's material, geometry,
  effects, filling but its seed, preparation and dt).
* ``fit_scene(bias, f_slow, f_fast)``: per key and end ``two_rate_model``, the linear ``ErrorModel`` in f_o (s-1)
  through (f_slow, 0) and (f_fast, dev): predict(f_fast) = dev, predict_difference_se(f_fast, f_slow) = dev_se.
* ``scene_entry``, ``friction_entry``, ``study_entry`` (the accuracy study's own rate axis at H = 12 mm, μ = 0.4,
  for R_c and W, in its variable I_band) and ``rate_scene_section(entries)`` build the ``rate_scenes`` section of
  the study's models.json (strict JSON: NaN written as null); ``rate_scenes_from_dirs(slow_dir, fast_dir,
  models)`` builds it from two folders of ensemble files (``common_ensembles``) and ``write_rate_scenes``
  writes it beside models.json (rate_scenes.json).
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
import xarray as xr

from ..ensemble import seed_subset
from ..files import fill_height_of, mu_of, open_output, scene_of
from ..paper_reference import LOG_KEYS
from ..report_rows import friction_row_measures, per_seed, row_measures
from .compare import paired_deviation
from .models import ErrorModel, fit_model

RATE_SCENES_DEFINITION = (
    "dev = Q(f_fast) - Q(f_slow) of each claim row's statistic at one scene (H, mu), seed-paired: the mean over the "
    "packing seeds of the per-seed differences (the same seed shares its packing), dev_se = sd/sqrt(n) with n - 1 "
    "dof; Q of one seed is the row's statistic that the report's own row code gives on that seed alone (ln of it "
    "for gamma_dot_c and tau_peak_p; for the friction entry the seed's mu = 0.4 minus mu = 0 row); each model is "
    "linear in its variable through (x_slow, 0) and (x_fast, dev)")
#: the quantities kept per seed beside the rows (m): the surface band's R_c and W, that the causes map rows onto
SURFACE_KEYS = ("surface_R_c", "surface_W")
#: the scene attributes two rates of one scene share (relative tolerance TOLERANCE)
SCENE_ATTRS = ("fill_height", "mu", "wedge_angle_deg", "R_i", "R_o")
TOLERANCE = 1e-9
#: the sections of the ensemble's ``scene`` attribute (its first seed's simcore Scene) that two rates of one scene
#: share whole, and the keys of a section that may differ (the packing seed: the seeds are paired by number)
SHARED_SECTIONS = {"material": (), "geometry": (), "effects": (), "filling": ("seed",), "preparation": ()}
#: the keys of the scene's numerics that two rates share (the time step; the rest says how to run, not what)
SHARED_NUMERICS = ("dt",)
#: the accuracy study's scene (config/accuracy.yaml accuracy_cost.reference): fill height (m) and μ
STUDY_FILL_HEIGHT, STUDY_MU = 0.012, 0.4
#: the friction coefficients of the friction rows (analysis.report_rows.friction_rows)
FRICTION_MUS = (0.0, 0.4)
#: the study's models of the surface band on its rate axis -> the key they are kept under here
STUDY_KEYS = {"R_c": "surface_R_c", "W": "surface_W"}


class SeedRows(NamedTuple):
    """Every row's statistic per seed: ``seeds`` (packing seed numbers) and {key: array (n_seeds, n_ends)}."""
    seeds: tuple
    rows: dict


class RowBias(NamedTuple):
    """The seed-paired rate bias of one row, per end: ``dev`` and ``dev_se`` (the row's units; ln for ``log``),
    ``n`` the finite pairs, ``per_seed`` the differences per common seed (in ``seeds`` order)."""
    dev: tuple
    dev_se: tuple
    n: tuple
    per_seed: tuple
    log: bool
    seeds: tuple


def _none(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def _ends(key: str, value) -> np.ndarray:
    """A Measure's value as ends (1 or 2), in ln for LOG_KEYS (NaN where not > 0)."""
    v = np.atleast_1d(np.asarray(value, float)).ravel()
    if key in LOG_KEYS:
        with np.errstate(divide="ignore", invalid="ignore"):
            v = np.where(v > 0, np.log(np.where(v > 0, v, 1.0)), math.nan)
    return v


def _stack(seeds, per: list[dict]) -> SeedRows:
    """SeedRows from one {key: ends} per seed; a key a seed lacks is NaN there (as many ends as the others)."""
    keys = list(dict.fromkeys(k for p in per for k in p))
    rows = {}
    for k in keys:
        width = max(p[k].size for p in per if k in p)
        rows[k] = np.array([p[k] if k in p and p[k].size == width else np.full(width, math.nan) for p in per])
    return SeedRows(tuple(int(s) for s in seeds), rows)


def _seeds(ens: xr.Dataset) -> list[int]:
    return [int(s) for s in ens["seed"].values]


def per_seed_rows(mu: float, ens: xr.Dataset) -> SeedRows:
    """Every row of ``row_measures(mu, ·)`` measured on each seed of ``ens`` alone, and SURFACE_KEYS per seed."""
    seeds = _seeds(ens)
    per = []
    for s in seeds:
        one = seed_subset(ens, [s])
        ends = {k: _ends(k, m.value) for k, m in row_measures(mu, one).items()}
        for name in SURFACE_KEYS:
            ends[name] = np.atleast_1d(per_seed(one, name)[0]).astype(float)
        per.append(ends)
    return _stack(seeds, per)


def per_seed_friction_rows(e0: xr.Dataset, e4: xr.Dataset) -> SeedRows:
    """Every "0.4 − 0" row of ``friction_row_measures`` per seed, over the seed numbers both ensembles hold."""
    common = sorted(set(_seeds(e0)) & set(_seeds(e4)))
    per = [{k: _ends(k, m.value) for k, m in friction_row_measures(seed_subset(e0, [s]), seed_subset(e4, [s])).items()}
           for s in common]
    return _stack(common, per)


def paired_bias(slow: SeedRows, fast: SeedRows, *, where: str = "") -> dict[str, RowBias]:
    """{key: RowBias} of fast − slow over the seeds both hold, for the keys both have; ValueError for fewer than 2
    common seeds (``where`` names the files in the message)."""
    common = sorted(set(slow.seeds) & set(fast.seeds))
    if len(common) < 2:
        raise ValueError(f"{where or 'rate pair'}: common seeds {common} (slow {list(slow.seeds)}, fast "
                         f"{list(fast.seeds)}); allowed: at least 2 seeds in both, for an SE across pairs")
    i_slow = [slow.seeds.index(s) for s in common]
    i_fast = [fast.seeds.index(s) for s in common]
    out = {}
    for key, a in slow.rows.items():
        b = fast.rows.get(key)
        if b is None or b.shape[1] != a.shape[1]:
            continue
        a, b = a[i_slow], b[i_fast]
        stats = [paired_deviation(b[:, j], a[:, j]) for j in range(a.shape[1])]
        out[key] = RowBias(tuple(s[0] for s in stats), tuple(s[1] for s in stats), tuple(s[2] for s in stats),
                           tuple(tuple(b[:, j] - a[:, j]) for j in range(a.shape[1])), key in LOG_KEYS,
                           tuple(common))
    return out


def _label(ds: xr.Dataset) -> str:
    """The file an ensemble was read from, else its scene in words (for the messages)."""
    source = ds.encoding.get("source")
    return str(source) if source else f"the ensemble at H = {fill_height_of(ds):g} m, mu = {mu_of(ds):g}"


def rate_of(ens: xr.Dataset) -> float:
    """The scene's f_o (s-1): the scene's shear.f_o, else Omega_o / 2π (to 12 digits); NaN if neither."""
    f = scene_of(ens).get("shear", {}).get("f_o")
    if f is not None:
        return float(f)
    omega = float(ens.attrs.get("Omega_o", math.nan))
    return float(f"{omega / (2 * math.pi):.12g}") if math.isfinite(omega) else math.nan


def _scene_attr(ens: xr.Dataset, name: str) -> float:
    if name == "fill_height":
        return fill_height_of(ens)
    if name == "mu":
        return mu_of(ens)
    return float(ens.attrs.get(name, math.nan))


def shared_fields(ens: xr.Dataset) -> dict[str, object]:
    """What two rates of one scene share beyond SCENE_ATTRS, as far as the ensemble carries it: the averaging
    window in turns, ``window_start × f_o`` and ``window_end × f_o`` (s × s-1, f_o by ``rate_of``), its
    ``n_snapshots``, and from the ``scene`` attribute every key of SHARED_SECTIONS ("material.k_n", ...) but
    the ones named there, and SHARED_NUMERICS ("numerics.dt", s). Keys the ensemble lacks are left out."""
    out: dict[str, object] = {}
    f_o = rate_of(ens)
    for name in ("window_start", "window_end"):
        if name in ens.attrs:
            out[f"{name} × f_o"] = float(ens.attrs[name]) * f_o
    if "n_snapshots" in ens.attrs:
        out["n_snapshots"] = int(ens.attrs["n_snapshots"])
    scene = scene_of(ens)
    for section, free in SHARED_SECTIONS.items():
        for key, value in sorted((scene.get(section) or {}).items()):
            if key not in free:
                out[f"{section}.{key}"] = value
    for key in SHARED_NUMERICS:
        if key in (scene.get("numerics") or {}):
            out[f"numerics.{key}"] = scene["numerics"][key]
    return out


def _same(a, b) -> bool:
    """Equal values: numbers to a relative TOLERANCE, anything else exactly."""
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
    if numbers:
        return math.isclose(float(a), float(b), rel_tol=TOLERANCE, abs_tol=1e-15)
    return a == b


def check_pair(slow: xr.Dataset, fast: xr.Dataset) -> tuple[float, float]:
    """(f_slow, f_fast) in s-1 of two ensembles of one scene at two rates; ValueError, naming both files and the
    field, where they differ in a SCENE_ATTRS value, their rates are not f_slow < f_fast, or they differ in a
    ``shared_fields`` value (the window in turns, its snapshots, the material, geometry, effects, filling but its
    seed, preparation, dt), one of them carrying a field the other lacks included."""
    where = f"{_label(slow)} (slow) against {_label(fast)} (fast)"
    for name in SCENE_ATTRS:
        a, b = _scene_attr(slow, name), _scene_attr(fast, name)
        if not (math.isfinite(a) and math.isfinite(b)) or not math.isclose(a, b, rel_tol=TOLERANCE, abs_tol=1e-15):
            raise ValueError(f"{where}: {name} = {a:g} against {b:g}; allowed: the same scene at two rates (equal "
                             f"{', '.join(SCENE_ATTRS)})")
    f_slow, f_fast = rate_of(slow), rate_of(fast)
    if not (math.isfinite(f_slow) and math.isfinite(f_fast) and f_slow < f_fast):
        raise ValueError(f"{where}: f_o = {f_slow:g} against {f_fast:g} s-1; allowed: two rates, the slow one "
                         "smaller" + (" (these are equal)" if f_slow == f_fast else ""))
    a, b = shared_fields(slow), shared_fields(fast)
    for name in sorted(set(a) | set(b), key=lambda k: (k not in a or k not in b, k)):
        if name not in a or name not in b or not _same(a[name], b[name]):
            raise ValueError(f"{where}: {name} = {a.get(name, 'absent')!r} against {b.get(name, 'absent')!r}; "
                             "allowed: the same scene at two rates (the same window in turns and snapshots, "
                             "material, packing and time step)")
    return f_slow, f_fast


def paired_row_bias(slow: xr.Dataset, fast: xr.Dataset, mu: float | None = None) -> dict[str, RowBias]:
    """The seed-paired rate bias of every row (and SURFACE_KEYS) of one scene, fast − slow (``check_pair``);
    ``mu`` (default: the files') must be theirs."""
    check_pair(slow, fast)
    mu = mu_of(slow) if mu is None else float(mu)
    if not math.isclose(mu, mu_of(slow), abs_tol=1e-12):
        raise ValueError(f"{_label(slow)}: mu = {mu_of(slow):g}, asked for mu = {mu:g}")
    return paired_bias(per_seed_rows(mu, slow), per_seed_rows(mu, fast),
                       where=f"{_label(slow)} (slow) against {_label(fast)} (fast)")


def paired_friction_bias(slow0, slow4, fast0, fast4) -> dict[str, RowBias]:
    """The seed-paired rate bias of every "0.4 − 0" row: each μ's pair checked (``check_pair``), both rates equal
    across the two μ, the same fill height."""
    rates = {check_pair(slow0, fast0), check_pair(slow4, fast4)}
    if len(rates) > 1:
        raise ValueError(f"{_label(slow0)}, {_label(slow4)}: the two mu's rate pairs differ, {sorted(rates)} s-1; "
                         "allowed: one pair of rates for both")
    for ens, mu in ((slow0, 0.0), (slow4, 0.4)):
        if not math.isclose(mu_of(ens), mu, abs_tol=1e-12):
            raise ValueError(f"{_label(ens)}: mu = {mu_of(ens):g}; allowed: {mu:g} for this side of the friction rows")
    if not math.isclose(fill_height_of(slow0), fill_height_of(slow4), rel_tol=TOLERANCE):
        raise ValueError(f"{_label(slow0)}, {_label(slow4)}: fill_height = {fill_height_of(slow0):g} against "
                         f"{fill_height_of(slow4):g} m; allowed: one height for the friction rows")
    return paired_bias(per_seed_friction_rows(slow0, slow4), per_seed_friction_rows(fast0, fast4),
                       where=f"{_label(slow0)}, {_label(slow4)} (slow) against {_label(fast0)}, {_label(fast4)}")


def two_rate_model(key: str, dev: float, dev_se: float, f_slow: float, f_fast: float) -> ErrorModel:
    """The linear model in f_o (s-1) through (f_slow, 0) and (f_fast, dev): ``fit_model("linear", [f_fast], [dev],
    [dev_se], x_ref=f_slow)``, so predict(f_fast) = dev and predict_difference_se(f_fast, f_slow) = dev_se. Where
    that fit has no usable point although dev is finite (dev_se 0: every seed moved alike; NaN: one finite pair),
    the same line with that SE, said in its note; a dev that is not finite gives fit_model's empty model
    (amplitude 0, NaN SEs)."""
    model = fit_model("linear", [f_fast], [dev], [dev_se], x_ref=f_slow, knob="rate", quantity=key)
    if model.n_points or not math.isfinite(dev):
        return model
    span = f_fast - f_slow
    se_b = dev_se / span if math.isfinite(dev_se) else math.nan
    why = ("every seed's difference is the same: SE 0" if math.isfinite(dev_se) else
           "fewer than 2 finite seed pairs: SE unknown")
    return ErrorModel("rate", key, "linear", float(f_slow), {"b": dev / span}, {"b": se_b}, 1, math.nan,
                      f"the line through the measured pair; {why}", 0.0, ((se_b * se_b,),))


def fit_scene(bias: dict[str, RowBias], f_slow: float, f_fast: float) -> dict:
    """{key: {"log", "ends": [{"dev", "dev_se", "n", "per_seed", "model"}]}} (strict JSON): per end
    ``two_rate_model`` (its ``to_dict``), NaN written as null."""
    out = {}
    for key, rb in bias.items():
        ends = []
        for dev, se, n, per in zip(rb.dev, rb.dev_se, rb.n, rb.per_seed, strict=True):
            model = two_rate_model(key, dev, se, f_slow, f_fast)
            ends.append({"dev": _none(dev), "dev_se": _none(se), "n": int(n), "per_seed": [_none(v) for v in per],
                         "model": model.to_dict()})
        out[key] = {"log": bool(rb.log), "ends": ends}
    return out


def _entry(fill_height, mu, friction, variable, rate_inertial, f_o, seeds, wedge, R_i, statistics) -> dict:
    return {"fill_height": _none(fill_height), "mu": None if mu is None else float(mu), "friction": bool(friction),
            "variable": variable, "rate_inertial": rate_inertial, "f_o": [float(f) for f in f_o],
            "seeds": [int(s) for s in seeds], "wedge_angle_deg": None if wedge is None else _none(wedge),
            "R_i": None if R_i is None else _none(R_i), "statistics": statistics}


def _seeds_of(bias: dict[str, RowBias]) -> tuple:
    return next(iter(bias.values())).seeds if bias else ()


def scene_entry(slow, fast) -> dict:
    """The entry of one scene (H, μ) at two rates (ensembles or their paths): its rows' paired bias in f_o."""
    slow, fast = open_output(slow, "ensemble"), open_output(fast, "ensemble")
    f_slow, f_fast = check_pair(slow, fast)
    bias = paired_row_bias(slow, fast)
    return _entry(fill_height_of(slow), mu_of(slow), False, "f_o", None, (f_slow, f_fast), _seeds_of(bias),
                  slow.attrs.get("wedge_angle_deg"), slow.attrs.get("R_i"), fit_scene(bias, f_slow, f_fast))


def friction_entry(slow0, slow4, fast0, fast4) -> dict:
    """The entry of the "0.4 − 0" rows of one height (ensembles or paths of μ = 0 and 0.4 at two rates)."""
    slow0, slow4, fast0, fast4 = (open_output(e, "ensemble") for e in (slow0, slow4, fast0, fast4))
    bias = paired_friction_bias(slow0, slow4, fast0, fast4)
    f_slow, f_fast = check_pair(slow4, fast4)
    return _entry(fill_height_of(slow4), None, True, "f_o", None, (f_slow, f_fast), _seeds_of(bias),
                  slow4.attrs.get("wedge_angle_deg"), slow4.attrs.get("R_i"), fit_scene(bias, f_slow, f_fast))


def _study_point(study: xr.Dataset, f_o: float) -> str | None:
    for name, knob, value in zip(study["point"].values, study["knob"].values, study["value"].values, strict=True):
        if str(knob) == "rate" and math.isclose(float(value), f_o, rel_tol=1e-9):
            return str(name)
    return None


def _study_measured(study: xr.Dataset | None, point: str | None, slow: str | None, q: str) -> dict | None:
    """dev, dev_se, n and the per-pair differences of study quantity ``q`` at ``point`` against ``slow`` (the
    point it is paired with: pair i of one with pair i of the other, as compare.compare pairs them)."""
    if study is None or point is None or slow is None or f"{q}_dev" not in study:
        return None
    p = study.sel(point=point)
    per = study[f"{q}_per_seed"].sel(point=point).values - study[f"{q}_per_seed"].sel(point=slow).values
    return {"dev": _none(p[f"{q}_dev"]), "dev_se": _none(p[f"{q}_dev_se"]), "n": int(p[f"{q}_dev_n"]),
            "per_seed": [_none(v) for v in per]}


def study_entry(models: dict, f_fast: float, study: xr.Dataset | None = None) -> dict:
    """The accuracy study's own rate axis (H = 12 mm, μ = 0.4, its 15° base) in the entry's shape, for the
    statistics it shares with the rows: ``surface_R_c`` and ``surface_W`` (m), each the study's model
    ``bias.rate.R_c`` / ``bias.rate.W`` in the band's inertial number I (``rate_inertial``: I = I_slow
    (f_o/f_o_slow)^b). dev/dev_se: the measured deviation of the point at ``f_fast`` against the slowest rate:
    from ``study`` (the ``ringshear.accuracy`` dataset beside models.json: also its seeds, R_i and wedge), else
    from models.json's ``rate_offset`` where its reference rate is ``f_fast``, else null. ValueError without a
    rate axis in ``models``."""
    ri = models.get("rate_inertial") or {}
    rate = (models.get("bias") or {}).get("rate") or {}
    if not ri or not all(q in rate for q in STUDY_KEYS):
        raise ValueError(f"models: no rate axis (rate_inertial and bias.rate.{', bias.rate.'.join(STUDY_KEYS)}); "
                         "allowed: the accuracy study's models.json")
    f_slow = float(ri["f_o_slow"])
    point = slow = None
    seeds, R_i, wedge = [], None, None
    if study is not None:
        point = _study_point(study, float(f_fast))
        if point is not None:
            slow = str(study["paired_with"].sel(point=point).values) or None   # the study's pairing: its slowest
            seeds = [int(s) for s in str(study["seeds"].sel(point=point).values).replace(",", " ").split()]
            R_i = float(study["R_i"].sel(point=point))
            given = dict(json.loads(study.attrs.get("combinations", "{}")).get(point, []))
            wedge = given.get("wedge_angle_deg", models.get("reference", {}).get("settings", {}).get("wedge_angle_deg"))
    ref_f = models.get("reference", {}).get("settings", {}).get("f_o")
    offset = models.get("rate_offset", {}) if ref_f is not None and math.isclose(float(ref_f), float(f_fast)) else {}
    statistics = {}
    for q, key in STUDY_KEYS.items():
        end = _study_measured(study, point, slow, q)
        if end is None:
            dev, se = (offset.get(q) or [None, None])[:2]
            end = {"dev": dev, "dev_se": se, "n": int(models.get("reference", {}).get("n_seeds", 0)) if dev is not None
                   else 0, "per_seed": []}
        statistics[key] = {"log": False, "ends": [dict(end, model=json.loads(json.dumps(rate[q])))]}   # a copy
    return _entry(STUDY_FILL_HEIGHT, STUDY_MU, False, "I_band", ri, (f_slow, float(f_fast)), seeds, wedge, R_i,
                  statistics)


def rate_scene_section(entries: dict) -> dict:
    """The models.json section ``rate_scenes``: {"definition", "scenes": entries}, checked to be strict JSON."""
    section = {"definition": RATE_SCENES_DEFINITION, "scenes": dict(entries)}
    json.dumps(section, allow_nan=False)
    return section


# ----------------------------------------------------------------------------- from folders of ensemble files

def _ensembles(folder: Path) -> dict[str, Path]:
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: not a directory; allowed: a folder of ensemble files (ringshear.ensemble)")
    return dict(sorted((p.stem, p) for p in folder.glob("*.nc")))


def _friction_name(name: str) -> str:
    return name.rsplit("_mu", 1)[0] + "_friction"


def common_ensembles(slow_dir, fast_dir) -> dict[str, tuple[Path, Path]]:
    """{ensemble name: (slow path, fast path)} of the ``<ensemble>.nc`` files both folders hold, sorted by name;
    FileNotFoundError for a missing folder or no name in both."""
    slow_paths, fast_paths = _ensembles(Path(slow_dir)), _ensembles(Path(fast_dir))
    names = [n for n in slow_paths if n in fast_paths]
    if not names:
        raise FileNotFoundError(f"{slow_dir} and {fast_dir}: no ensemble file name in both (slow: "
                                f"{', '.join(slow_paths) or 'none'}; fast: {', '.join(fast_paths) or 'none'})")
    return {n: (slow_paths[n], fast_paths[n]) for n in names}


def rate_scenes_from_dirs(slow_dir, fast_dir, models: dict, study: xr.Dataset | None = None) -> dict:
    """The ``rate_scenes`` section from two folders of ensemble files (``common_ensembles``): an entry for every
    ensemble name in both, the friction entry "<H>_friction" of each height that has μ = 0 and μ = 0.4 in both,
    and the study's entry "acc_rate" at the fast ensembles' rate (``study_entry``; left out where ``models`` has no
    rate axis). ValueError (naming the files) for a pair that is not one scene at two rates; FileNotFoundError for
    a missing folder or no ensemble name in both."""
    pairs = common_ensembles(slow_dir, fast_dir)
    names = list(pairs)
    slow = {n: open_output(pairs[n][0], "ensemble") for n in names}
    fast = {n: open_output(pairs[n][1], "ensemble") for n in names}
    entries = {n: scene_entry(slow[n], fast[n]) for n in names}
    by_height: dict = {}
    for n in names:
        by_height.setdefault((round(fill_height_of(slow[n]), 12), _friction_name(n)), {})[mu_of(slow[n])] = n
    for (_, label), mus in by_height.items():
        if all(m in mus for m in FRICTION_MUS):
            n0, n4 = (mus[m] for m in FRICTION_MUS)
            entries[label] = friction_entry(slow[n0], slow[n4], fast[n0], fast[n4])
    if models.get("rate_inertial") and "rate" in models.get("bias", {}):
        entries["acc_rate"] = study_entry(models, rate_of(fast[names[0]]), study)
    return rate_scene_section(entries)


def write_rate_scenes(models_path, section: dict) -> Path:
    """Write ``section`` as the RATE_SCENES_FILE beside ``models_path`` (analysis.study.load_models merges it
    as models["rate_scenes"]), atomically (``<file>.part``, then os.replace); models.json itself is not
    touched. Strict JSON (ValueError for NaN)."""
    from .predict import RATE_SCENES_FILE

    path = Path(models_path).with_name(RATE_SCENES_FILE)
    text = json.dumps(section, indent=1, sort_keys=True, allow_nan=False) + "\n"
    tmp = path.with_name(path.name + ".part")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
