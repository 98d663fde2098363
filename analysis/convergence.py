"""Is the band still moving? Sub-windows of a run and the stationarity test of its surface band.

Contract: the paper averages "only larger times ... so that the systems quasi-steady state flow is examined"
(paper, "Material and system parameters"); this module says whether a run's averaging window [t_start, t_end]
is such a state, from the surface band of eq. (2) fitted per sub-window.

``tile_sub_windows(times, t_start, t_end, n_sub)`` -> :class:`SubWindows`: the averaging window split into
``n_sub`` equal sub-windows, and sub-windows of the same length tiled back from t_start towards t = 0,
with the snapshots of each (``SUB_WINDOW_DEFINITION``). :mod:`analysis.fields` averages a surface
profile per sub-window, :mod:`analysis.bands` fits eq. (2) to each and calls ``drift_fit`` (the drift of
R_c(t) or W(t) over the averaging window, m) and ``stationarity_verdict`` (``STATIONARITY_DEFINITION``).
``convergence_arrays(bands_list)`` stacks the per-sub-window fits of the seeds of one ensemble.
Pure functions of arrays (s, m); no I/O.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

SUB_WINDOW_DEFINITION = (
    "the averaging window [t_start, t_end] (t_end = inf: up to the last snapshot) is split into sub_windows equal "
    "sub-windows of length L = (t_end - t_start)/sub_windows, and sub-windows [t_start - k L, t_start - (k - 1) L] "
    "are tiled back towards t = 0 while whole; each holds the snapshots with t0 <= t < t1 (the last one inside "
    "the window also t = t_end; times widened by 1e-9 relative as the window's), so the sub-windows inside the "
    "window hold exactly its snapshots; sub-windows with fewer than 2 snapshots are left out")
STATIONARITY_DEFINITION = (
    "over the sub-windows inside the averaging window whose surface erf fit (eq. 2) is usable: weighted least "
    "squares of R_c and of W on the mean snapshot time of each sub-window (weights 1/SE^2 of the fits); "
    "drift = slope x (t_end - t_start) (m), its SE the slope's from the fit (absolute errors), times the "
    "Birge ratio sqrt(chi2_red) where chi2_red > 1 (n - 2 dof); stationary = 1 where |drift| <= t SE for both "
    "R_c and W, t the two-sided 95 % quantile of Student's t with n - 2 dof (4.30 for 4 sub-windows: a drift SE "
    "from so few points is itself uncertain, and 2 SE would call about 30 % of bands at rest moving), 0 "
    "otherwise, -1 with fewer than 3 usable sub-windows (stationarity_reason says why)")
#: the fewest usable sub-windows of a drift fit: 2 parameters and 1 dof for chi2_red
MIN_WINDOWS = 3
#: |drift| <= t SE is stationary, t the two-sided quantile of this confidence with the fit's n - 2 dof
DRIFT_CONFIDENCE = 0.95
#: windows of two seeds are the same if their edges agree within this (s, relative to max(1 s, |t|))
TIME_TOLERANCE = 1e-9


def _time_tolerance(t_start: float, t_end: float) -> float:
    """The widening of window edges (s): the rounding of summed time steps (as analysis.fields.in_window)."""
    return TIME_TOLERANCE * max(1.0, abs(t_start), abs(t_end) if math.isfinite(t_end) else 0.0)


@dataclass(frozen=True)
class SubWindows:
    """Sub-windows of a run, chronological: edges ``t0``, ``t1`` (s), ``in_average`` (bool), the snapshot
    indices of each (``members``: tuple of int arrays into the run's times), the mean time of each one's
    snapshots ``time`` (s) and the length L (s; NaN when the window has none)."""

    t0: np.ndarray
    t1: np.ndarray
    in_average: np.ndarray
    members: tuple
    time: np.ndarray
    length: float

    @property
    def n(self) -> int:
        return int(self.t0.size)

    @property
    def n_snapshots(self) -> np.ndarray:
        return np.array([m.size for m in self.members], dtype=np.int32)


def tile_sub_windows(times, t_start: float, t_end: float, n_sub: int, min_snapshots: int = 2) -> SubWindows:
    """The sub-windows of ``SUB_WINDOW_DEFINITION`` for snapshot ``times`` (s) and the window [t_start, t_end].

    ``t_end = inf`` means the last snapshot at or after t_start. No sub-window (``n == 0``) when the window has
    no length or none holds ``min_snapshots``. Raises ValueError for ``n_sub`` not an integer >= 1."""
    if int(n_sub) != n_sub or n_sub < 1:
        raise ValueError(f"tile_sub_windows: n_sub = {n_sub!r}, must be an integer >= 1")
    n_sub = int(n_sub)
    times = np.asarray(times, dtype=float)
    tol = _time_tolerance(t_start, t_end)
    end = t_end
    if not math.isfinite(end):
        after = times[times >= t_start - tol]
        end = float(after.max()) if after.size else t_start
    length = (end - t_start) / n_sub
    if not (length > 0 and math.isfinite(length)):
        return SubWindows(np.zeros(0), np.zeros(0), np.zeros(0, bool), (), np.zeros(0), math.nan)
    n_before = int(math.floor(t_start / length + 1e-9))  # whole sub-windows between t = 0 and t_start
    edges = [(t_start - k * length, t_start - (k - 1) * length, False) for k in range(n_before, 0, -1)]
    edges += [(t_start + k * length, end if k == n_sub - 1 else t_start + (k + 1) * length, True)
              for k in range(n_sub)]
    t0, t1, inside, members = [], [], [], []
    for k, (a, b, avg) in enumerate(edges):
        last = k == len(edges) - 1
        take = (times >= a - tol) & ((times <= b + tol) if last else (times < b - tol))
        idx = np.flatnonzero(take)
        if idx.size >= min_snapshots:
            t0.append(a)
            t1.append(b)
            inside.append(avg)
            members.append(idx)
    return SubWindows(np.array(t0, float), np.array(t1, float), np.array(inside, bool), tuple(members),
                      np.array([float(times[m].mean()) for m in members]), length)


@dataclass(frozen=True)
class DriftFit:
    """Weighted straight line y = a + slope (t - t_mean): ``drift`` = slope x span and its SE (units of y),
    ``chi2_red`` (n - 2 dof), ``birge`` (the factor applied to the SE, >= 1), ``n`` points; NaN if n < 3."""

    drift: float = math.nan
    drift_se: float = math.nan
    slope: float = math.nan
    slope_se: float = math.nan
    chi2_red: float = math.nan
    birge: float = math.nan
    n: int = 0


def drift_fit(t, y, se, span: float) -> DriftFit:
    """Weighted least squares of ``y`` (m) on ``t`` (s) with standard errors ``se`` (m), and the drift over
    ``span`` (s): slope x span (m), SE from the fit's covariance (absolute errors) times the Birge ratio
    sqrt(chi2_red) where chi2_red > 1. Points with a non-finite value or a non-finite or non-positive SE are
    left out; with fewer than ``MIN_WINDOWS`` left, everything but ``n`` is NaN."""
    t, y, se = (np.asarray(a, dtype=float) for a in (t, y, se))
    ok = np.isfinite(t) & np.isfinite(y) & np.isfinite(se) & (se > 0)
    n = int(ok.sum())
    if n < MIN_WINDOWS:
        return DriftFit(n=n)
    t, y, w = t[ok], y[ok], 1.0 / se[ok] ** 2
    tm = np.sum(w * t) / np.sum(w)
    dt = t - tm
    sxx = np.sum(w * dt ** 2)
    if not sxx > 0:
        return DriftFit(n=n)
    slope = float(np.sum(w * dt * y) / sxx)
    intercept = float(np.sum(w * y) / np.sum(w))
    chi2_red = float(np.sum(w * (y - intercept - slope * dt) ** 2) / (n - 2))
    birge = max(1.0, math.sqrt(chi2_red))
    slope_se = birge / math.sqrt(sxx)
    return DriftFit(drift=slope * span, drift_se=slope_se * abs(span), slope=slope, slope_se=slope_se,
                    chi2_red=chi2_red, birge=birge, n=n)


def drift_threshold(n: int, confidence: float = DRIFT_CONFIDENCE) -> float:
    """The |drift|/SE above which a drift fit of ``n`` points calls a band moving: the two-sided ``confidence``
    quantile of Student's t with n - 2 degrees of freedom (inf below 3 points)."""
    from scipy.stats import t as student_t

    return float(student_t.ppf(0.5 + confidence / 2, n - 2)) if n >= 3 else math.inf


def stationarity_verdict(fits: dict[str, DriftFit], confidence: float = DRIFT_CONFIDENCE) -> tuple[int, str]:
    """(stationary, reason) of ``STATIONARITY_DEFINITION`` from the drift fits by quantity name (``R_c``, ``W``):
    1 with an empty reason where every |drift| <= t SE (``drift_threshold``); 0 naming each quantity that drifts
    (m, SE); -1 where a fit has fewer than ``MIN_WINDOWS`` points or no finite drift and SE."""
    for name, f in fits.items():
        if f.n < MIN_WINDOWS:
            return -1, (f"{f.n} usable sub-window(s) inside the averaging window; the drift of {name} needs "
                        f">= {MIN_WINDOWS} (2 parameters, 1 dof)")
        if not (math.isfinite(f.drift) and math.isfinite(f.drift_se) and f.drift_se > 0):
            return -1, f"no finite drift of {name} and its SE from {f.n} sub-windows (all at one time?)"
    moving = [f"{name} drifts {f.drift * 1e3:.3g} mm = {abs(f.drift) / f.drift_se:.2g} SE over the window "
              f"(> {drift_threshold(f.n, confidence):.3g} SE)" for name, f in fits.items()
              if abs(f.drift) > drift_threshold(f.n, confidence) * f.drift_se]
    return (0, "; ".join(moving)) if moving else (1, "")


# ----------------------------------------------------------------------------- ensembles

#: variables of a bands file on dim window that the ensemble takes per seed, and those the seeds share
PER_SEED_WINDOW_VARIABLES = ("surface_R_c_t", "surface_R_c_t_se", "surface_W_t", "surface_W_t_se",
                             "surface_usable_t")
SHARED_WINDOW_VARIABLES = ("window_t0", "window_t1", "window_time", "window_snapshots", "window_in_average")


def _seed_name(bands, k: int):
    """The scene's filling.seed of a bands dataset, else ``k``."""
    text = bands.attrs.get("scene", "")
    seed = (json.loads(text).get("filling", {}).get("seed") if text else None)
    return k if seed is None else int(seed)


def convergence_arrays(bands_list, seeds=None) -> dict:
    """Per-seed sub-window fits of one ensemble as ``{name: (dims, array)}`` for an xarray Dataset:
    ``<q>_per_seed`` (seed, window) of ``PER_SEED_WINDOW_VARIABLES`` (``surface_R_c_t_per_seed``,
    ``surface_R_c_t_per_seed_se``, ... , ``surface_usable_t_per_seed`` i1) and the shared ``window_t0``,
    ``window_t1``, ``window_time`` (s), ``window_snapshots``, ``window_in_average`` (window).

    ``bands_list``: ringshear.bands Datasets, one per seed, in the ensemble's order; ``seeds`` names them in
    errors (default: each scene's filling.seed, else the index). {} when no seed has sub-windows (bands of
    fields without them). ValueError naming the seeds when only some have sub-windows or their sub-windows
    (edges, snapshot counts, mean times) differ from the first seed's: the seeds of one ensemble share their
    snapshot times."""
    bands_list = list(bands_list)
    seeds = [_seed_name(b, k) for k, b in enumerate(bands_list)] if seeds is None else list(seeds)
    if len(seeds) != len(bands_list):
        raise ValueError(f"convergence: {len(seeds)} seeds for {len(bands_list)} bands datasets")
    has = ["window_t0" in b.variables for b in bands_list]
    if not any(has):
        return {}
    if not all(has):
        without = [s for s, h in zip(seeds, has, strict=True) if not h]
        with_ = [s for s, h in zip(seeds, has, strict=True) if h]
        raise ValueError(f"convergence: seeds {without} have no sub-windows (bands of fields without them), seeds "
                         f"{with_} have; recompute the fields of the former")
    ref = bands_list[0]
    differ = []
    for seed, b in zip(seeds[1:], bands_list[1:], strict=True):
        for name in SHARED_WINDOW_VARIABLES:
            a, c = np.asarray(ref[name].values, float), np.asarray(b[name].values, float)
            tol = TIME_TOLERANCE * max(1.0, float(np.max(np.abs(a), initial=0.0)))
            if a.shape != c.shape or not np.allclose(a, c, rtol=0.0, atol=tol):
                differ.append(seed)
                break
    if differ:
        raise ValueError(f"convergence: the sub-windows of seeds {differ} differ from those of seed {seeds[0]} "
                         f"({ref.sizes['window']} sub-windows from t = {float(ref['window_t0'][0]):g} s): the seeds "
                         "of one ensemble must share their snapshot times and averaging window")
    out = {}
    for name in PER_SEED_WINDOW_VARIABLES:
        stack = np.stack([np.asarray(b[name].values) for b in bands_list])
        base, se = (name[:-3], "_se") if name.endswith("_se") else (name, "")
        out[f"{base}_per_seed{se}"] = (("seed", "window"), stack.astype(np.int8) if name == "surface_usable_t"
                                       else stack.astype(float))
    for name in SHARED_WINDOW_VARIABLES:
        out[name] = (("window",), np.asarray(ref[name].values))
    return out
