"""Reproduction report: the paper's numbers next to the ones ringshear measures.

Contract: small pure functions turn ringshear outputs (``ringshear.fields``,
``ringshear.bands``, ``ringshear.scaling`` datasets) into the quantities the
paper quotes (``paper_window_stats``, ``plateau_onset``, ``band_friction``,
``band_shape``, ``viscosity_exponent``, ``viscosity_pressure_exponent``,
``measured_height``), each with a standard error; ``judge`` compares each with
the paper's value under the row's ``TOLERANCES`` entry and gives a verdict
(``VERDICT_RULE``); ``stage_timings`` reads the Snakemake benchmark files of
the jobs. ``write_report`` lays them out as one Markdown table per friction
coefficient (and a plain HTML copy): quantity | paper | ringshear (± SE) |
deviation | tolerance | verdict, under a header with the run's configuration,
scenes and stage wall times. Nothing here reads a simulation result that was
not passed in; the paper's values are the constants of ``PAPER`` (S. Luding,
"The effect of friction on wide shear bands", text and Figs. 1–6), the
tolerances are ours and the report states why each was chosen.

Scale conventions for runs that are smaller or faster than the paper's
(R_o = 0.110 m, f_o = 0.01 s-1): the paper's analysis window is scaled by
R_o/0.110 (``paper_scale``), the strain-rate thresholds (0.02 s-1 for the band,
0.08 s-1 for Fig. 2) by Omega_o/(2 pi 0.01 s-1) (``rate_scale``), so that they
keep their meaning relative to the driving.
"""
from __future__ import annotations

import html
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from simcore.ncio import open_checked

from .scaling import AGREEMENT_DEFINITION, BETA_EXPERIMENT

PAPER_R_O = 0.110          # m, outer radius of the paper's cell
PAPER_F_O = 0.01           # s-1, rotation rate of the paper's outer cylinder
PAPER_WINDOW_R = (0.03, 0.10)    # m, Fig. 2 window in r
PAPER_WINDOW_Z = (0.005, 0.030)  # m, Fig. 2 window in z
GAMMA_DOT_BAND = 0.02      # s-1, threshold of the constant |tau|/p (text before Fig. 4)
GAMMA_DOT_FIG2 = 0.08      # s-1, filled symbols of Fig. 2 (right)
PAPER_MU = (0.0, 0.4)
PAPER_N_MOBILE = 34518
PAPER_DURATION = 50.0      # s, "more than 50 s"

#: the paper's numbers, per mu (text, captions of Figs. 1, 2, 4 and section 3)
PAPER = {
    0.0: {"nu": (0.64, 0.68), "C": (6.3, 7.1), "g2": 1.1, "tau_over_p": 0.14, "psi_deg": 8.0, "A": (0.51, 0.01),
          "B": (0.51, 0.01), "beta": BETA_EXPERIMENT, "alpha": 1.0, "agreement": 0.80, "H": 0.037,
          "viscosity_exponent": -1.0, "viscosity_p_exponent": 1.0},
    0.4: {"nu": (0.58, 0.66), "C": (5.2, 6.0), "g2": 1.1, "tau_over_p": 0.33, "psi_deg": 19.0, "A": (0.51, 0.01),
          "B": (0.51, 0.01), "beta": BETA_EXPERIMENT, "alpha": 1.0, "agreement": 0.90, "H": 0.039,
          "viscosity_exponent": -1.0, "viscosity_p_exponent": 1.0},
}


# ----------------------------------------------------------------------------- inputs

#: stages whose files are read whole into memory and closed at once (small); others stay lazy (snapshots)
EAGER_STAGES = ("fields", "bands", "scaling")


def open_output(data, stage: str) -> xr.Dataset | None:
    """A ringshear output as a Dataset: passes Datasets and None through, opens paths (schema checked).

    Files of EAGER_STAGES are loaded and closed at once: xarray shares one netCDF4 handle between the
    Datasets of a path, and a lazy one garbage-collected while another still read the handle made the next
    open of that path crash netCDF4 (HDF error or segfault; seen when the figures and the report are made in
    one process, as in the tests)."""
    if data is None or isinstance(data, xr.Dataset):
        return data
    ds = open_checked(Path(data), stage)
    if stage not in EAGER_STAGES:
        return ds
    with ds:
        return ds.load()


def scene_of(ds: xr.Dataset) -> dict:
    """The scene dictionary stored in a dataset's ``scene`` attribute ({} if absent)."""
    text = ds.attrs.get("scene", "")
    return json.loads(text) if text else {}


def mu_of(ds: xr.Dataset) -> float:
    """Friction coefficient of a dataset: attribute ``mu`` or the scene's material.mu (NaN if unknown)."""
    if "mu" in ds.attrs:
        return float(ds.attrs["mu"])
    return float(scene_of(ds).get("material", {}).get("mu", math.nan))


def fill_height_of(ds: xr.Dataset) -> float:
    """Configured fill height (m): attribute ``fill_height`` or the scene's filling.fill_height."""
    if "fill_height" in ds.attrs:
        return float(ds.attrs["fill_height"])
    return float(scene_of(ds).get("filling", {}).get("fill_height", math.nan))


def paper_scale(ds: xr.Dataset) -> float:
    """Geometric scale of the run, R_o / 0.110 m (1 for the paper's cell)."""
    return float(ds.attrs.get("R_o", PAPER_R_O)) / PAPER_R_O


def rate_scale(ds: xr.Dataset) -> float:
    """Driving scale of the run, Omega_o / (2 pi 0.01 s-1) (1 for the paper's f_o)."""
    omega_o = float(ds.attrs.get("Omega_o", 2 * math.pi * PAPER_F_O))
    return omega_o / (2 * math.pi * PAPER_F_O) if omega_o > 0 else 1.0


def window_mask(fields: xr.Dataset, scale: float | None = None) -> np.ndarray:
    """(r, z) mask of the paper's window 0.03 <= r <= 0.10 m, 0.005 <= z <= 0.030 m, times ``scale``."""
    s = paper_scale(fields) if scale is None else float(scale)
    r, z = fields["r"].values[:, None], fields["z"].values[None, :]
    return ((r >= PAPER_WINDOW_R[0] * s) & (r <= PAPER_WINDOW_R[1] * s)
            & (z >= PAPER_WINDOW_Z[0] * s) & (z <= PAPER_WINDOW_Z[1] * s))


def _values(ds: xr.Dataset, name: str) -> np.ndarray:
    """Variable ``name`` as a float array of shape (r, z) (NaN everywhere if absent)."""
    if name not in ds:
        return np.full((ds.sizes["r"], ds.sizes["z"]), np.nan)
    return ds[name].transpose("r", "z").values.astype(float)


# ----------------------------------------------------------------------------- statistics

def fit_through_origin(x, y) -> tuple[float, float, int]:
    """Least squares y = k x through the origin over finite pairs: (k, SE of k, n).

    k = sum x y / sum x^2, SE = sqrt(s^2 / sum x^2) with s^2 = sum (y - k x)^2 / (n - 1); NaN if n < 1
    (SE NaN if n < 2).
    """
    x, y = np.asarray(x, float).ravel(), np.asarray(y, float).ravel()
    ok = np.isfinite(x) & np.isfinite(y)
    x, y, n = x[ok], y[ok], int(ok.sum())
    sxx = float(np.sum(x * x))
    if n < 1 or sxx <= 0:
        return math.nan, math.nan, n
    k = float(np.sum(x * y) / sxx)
    se = math.sqrt(float(np.sum((y - k * x) ** 2)) / (n - 1) / sxx) if n >= 2 else math.nan
    return k, se, n


def _mean_se(values) -> tuple[float, float, int]:
    v = np.asarray(values, float).ravel()
    v = v[np.isfinite(v)]
    n = int(v.size)
    if n == 0:
        return math.nan, math.nan, 0
    return float(v.mean()), (float(v.std(ddof=1) / math.sqrt(n)) if n >= 2 else math.nan), n


def _range(values) -> tuple[float, float]:
    v = np.asarray(values, float).ravel()
    v = v[np.isfinite(v)]
    return (float(v.min()), float(v.max())) if v.size else (math.nan, math.nan)


@dataclass(frozen=True)
class WindowStats:
    """nu, C ranges and g2 = trF/(nu C) in the paper's window (Fig. 2)."""

    nu_min: float
    nu_max: float
    nu_se: float       # median standard error of nu over the window cells
    C_min: float
    C_max: float
    C_se: float
    g2: float          # least squares trF = g2 nu C through the origin
    g2_se: float
    n_cells: int       # window cells with finite nu, C and trF
    scale: float       # window scale R_o/0.110


def paper_window_stats(fields: xr.Dataset, scale: float | None = None) -> WindowStats:
    """nu and C ranges (min–max over cells) and fitted g2 in the paper's window, scaled by ``scale``
    (default R_o/0.110). Cells with a NaN in nu, C or trF are left out."""
    s = paper_scale(fields) if scale is None else float(scale)
    nu, C, trF = _values(fields, "nu"), _values(fields, "C"), _values(fields, "trF")
    sel = window_mask(fields, s) & np.isfinite(nu) & np.isfinite(C) & np.isfinite(trF)
    g2, g2_se, n = fit_through_origin(nu[sel] * C[sel], trF[sel])
    med_se = lambda name: (float(np.nanmedian(_values(fields, name + "_se")[sel]))  # noqa: E731
                           if sel.any() and np.isfinite(_values(fields, name + "_se")[sel]).any() else math.nan)
    return WindowStats(*_range(nu[sel]), med_se("nu"), *_range(C[sel]), med_se("C"), g2, g2_se, n, s)


@dataclass(frozen=True)
class BandFriction:
    """Shear-stress intensity in the band (cells with gamma_dot > threshold), Figs. 4–5."""

    tau_over_p: float      # mean of |tau|/p over band cells
    tau_over_p_se: float   # SE of that mean (cells taken as independent)
    psi_deg: float         # Mohr–Coulomb angle arcsin(|tau|/p), degrees
    psi_deg_se: float
    mu_eff: float          # least squares |tau| = mu_eff p through the origin (line of Fig. 4)
    mu_eff_se: float
    n_cells: int
    gamma_dot_min: float   # s-1, threshold used


def band_friction(fields: xr.Dataset, gamma_dot_min: float = GAMMA_DOT_BAND) -> BandFriction:
    """|tau|/p, psi = arcsin(|tau|/p) and the fitted mu_eff over the cells with gamma_dot > ``gamma_dot_min``
    and p > 0 (paper: |tau|/p ~ 0.14 and 0.33, psi ~ 8 and 19 degrees, for mu = 0 and 0.4)."""
    gd, p, tau = _values(fields, "gamma_dot"), _values(fields, "p"), _values(fields, "tau")
    sel = np.isfinite(gd) & (gd > gamma_dot_min) & np.isfinite(p) & (p > 0) & np.isfinite(tau)
    ratio = tau[sel] / p[sel]
    m, se, n = _mean_se(ratio)
    psi = math.degrees(math.asin(m)) if np.isfinite(m) and abs(m) <= 1 else math.nan
    psi_se = math.degrees(se / math.sqrt(1 - m * m)) if np.isfinite(psi) and np.isfinite(se) and abs(m) < 1 \
        else math.nan
    k, k_se, _ = fit_through_origin(p[sel], tau[sel])
    return BandFriction(m, se, psi, psi_se, k, k_se, n, float(gamma_dot_min))


def _band_loglog_slope(fields: xr.Dataset, gamma_dot_min: float, x_name: str) -> tuple[float, float, int]:
    """Least-squares slope of log(|tau|/gamma_dot) against log(``x_name``) over the band cells
    (gamma_dot > ``gamma_dot_min``, |tau| > 0, x > 0): (slope, SE from the residuals, n); NaN if n < 3."""
    gd, tau, x = _values(fields, "gamma_dot"), _values(fields, "tau"), _values(fields, x_name)
    sel = np.isfinite(gd) & (gd > gamma_dot_min) & np.isfinite(tau) & (tau > 0) & np.isfinite(x) & (x > 0)
    n = int(sel.sum())
    if n < 3:
        return math.nan, math.nan, n
    lx, ly = np.log(x[sel]), np.log(tau[sel] / gd[sel])
    if np.ptp(lx) <= 0:
        return math.nan, math.nan, n
    (slope, icpt), cov = np.polyfit(lx, ly, 1, cov="unscaled")
    resid = ly - (slope * lx + icpt)
    return float(slope), float(math.sqrt(cov[0, 0] * np.sum(resid ** 2) / (n - 2))), n


def viscosity_exponent(fields: xr.Dataset, gamma_dot_min: float = GAMMA_DOT_BAND) -> tuple[float, float, int]:
    """Slope of log(|tau|/gamma_dot) vs log I over band cells (paper: ~ -1, Fig. 6): (slope, SE, n)."""
    return _band_loglog_slope(fields, gamma_dot_min, "I")


def viscosity_pressure_exponent(fields: xr.Dataset, gamma_dot_min: float = GAMMA_DOT_BAND) -> tuple[float, float, int]:
    """Slope of log(|tau|/gamma_dot) vs log p over band cells (paper: "|tau|/gamma_dot ∝ p", i.e. 1; text after
    Fig. 6): (slope, SE, n). One variable, like the I^-1 row: the band's cells vary in p and gamma_dot together."""
    return _band_loglog_slope(fields, gamma_dot_min, "p")


@dataclass(frozen=True)
class PlateauOnset:
    """Where |tau|/p reaches its plateau: the threshold gamma_dot_c of the text before Fig. 4."""

    gamma_dot_c: float        # s-1, in the run's units (NaN: no plateau found)
    gamma_dot_c_paper: float  # s-1, divided by rate_scale: comparable with the paper's 0.02 s-1
    se_log: float             # standard error of ln(gamma_dot_c), bootstrap over cells
    plateau: float            # median |tau|/p of the cells with gamma_dot >= 0.08 s-1 (x rate_scale)
    n_plateau: int            # cells that define the plateau
    n_cells: int              # cells with finite gamma_dot > 0, p > 0 and |tau|/p
    bound: bool               # every class down to the slowest passed: gamma_dot_c is an upper bound


#: a strain-rate class is on the plateau when its median |tau|/p is within this fraction of the plateau's
PLATEAU_DEVIATION = 0.2
#: lower edges of the classes [g, 2 g): 0.02 s-1 x rate_scale x 2^(k/4), k integer (quarter-octave steps)
CLASS_STEPS_PER_OCTAVE = 4
#: classes with fewer cells are not judged
MIN_CLASS_CELLS = 3
PLATEAU_BOOTSTRAP = 200
PLATEAU_ONSET_DEFINITION = (
    "γ̇_c: cells grouped in strain-rate classes [g, 2g) (a factor 2 wide, like those of Fig. 3), lower edges g "
    "= 0.02 s-1 × 2^(k/4) (× f_o/0.01 s-1); plateau P = median |τ|/p of the cells with γ̇ ≥ 0.08 s-1 (× f_o/0.01 "
    "s-1, Fig. 2's high rates); γ̇_c = the lowest g from which every class upward with ≥ 3 cells has its median "
    f"|τ|/p within {PLATEAU_DEVIATION:.0%} of P; SE of ln γ̇_c by bootstrap over cells")


def _onset(gd: np.ndarray, ratio: np.ndarray, g0: float, g_plateau: float, deviation: float):
    """(gamma_dot_c, plateau, n_plateau, bound) of cells (gd, ratio); see PLATEAU_ONSET_DEFINITION."""
    top = gd >= g_plateau
    n_top = int(top.sum())
    if n_top < MIN_CLASS_CELLS:
        return math.nan, math.nan, n_top, False
    plateau = float(np.median(ratio[top]))
    if not plateau > 0:
        return math.nan, plateau, n_top, False
    steps = CLASS_STEPS_PER_OCTAVE
    k_lo = math.floor(math.log2(gd.min() / g0) * steps)
    k_hi = math.floor(math.log2(gd.max() / g0) * steps)
    best, bound = math.nan, True
    for k in range(k_hi, k_lo - 1, -1):
        g = g0 * 2.0 ** (k / steps)
        sel = (gd >= g) & (gd < 2.0 * g)
        if sel.sum() < MIN_CLASS_CELLS:
            continue
        if abs(float(np.median(ratio[sel])) / plateau - 1.0) > deviation:
            bound = False
            break
        best = g
    return best, plateau, n_top, bound and np.isfinite(best)


def plateau_onset(fields: xr.Dataset, *, deviation: float = PLATEAU_DEVIATION, n_boot: int = PLATEAU_BOOTSTRAP,
                  seed: int = 0) -> PlateauOnset:
    """gamma_dot_c, the strain rate above which |tau|/p is on its plateau (paper: ≈ 0.02 s-1), over every cell
    of the fields (the paper's Figs. 4-5 show all cells); see PLATEAU_ONSET_DEFINITION. Deterministic (``seed``)."""
    s = rate_scale(fields)
    gd, p, tau = _values(fields, "gamma_dot"), _values(fields, "p"), _values(fields, "tau")
    ok = np.isfinite(gd) & (gd > 0) & np.isfinite(p) & (p > 0) & np.isfinite(tau)
    gd, ratio = gd[ok], tau[ok] / p[ok]
    n = int(gd.size)
    if n < MIN_CLASS_CELLS:
        return PlateauOnset(math.nan, math.nan, math.nan, math.nan, 0, n, False)
    g0, g_top = GAMMA_DOT_BAND * s, GAMMA_DOT_FIG2 * s
    g_c, plateau, n_top, bound = _onset(gd, ratio, g0, g_top, deviation)
    se_log = math.nan
    if np.isfinite(g_c) and n_boot >= 2:
        rng = np.random.default_rng(seed)
        logs = []
        for _ in range(n_boot):
            idx = rng.integers(0, n, n)
            g = _onset(gd[idx], ratio[idx], g0, g_top, deviation)[0]
            if np.isfinite(g):
                logs.append(math.log(g))
        se_log = float(np.std(logs, ddof=1)) if len(logs) >= 2 else math.nan
    return PlateauOnset(g_c, g_c / s, se_log, plateau, n_top, n, bound)


@dataclass(frozen=True)
class BandShape:
    """A and B of eq. (2): surface fit and median over the usable heights."""

    A: float
    A_se: float
    B: float
    B_se: float
    A_median_z: float
    B_median_z: float
    n_usable_z: int
    surface_usable: bool


def band_shape(bands: xr.Dataset) -> BandShape:
    """A, B of the surface erf fit (± SE) and their medians over the usable heights (paper 0.51 ± 0.01)."""
    get = lambda name: float(bands[name]) if name in bands else math.nan  # noqa: E731
    usable = bands["usable"].values.astype(bool) if "usable" in bands else np.zeros(0, bool)
    med = lambda name: float(np.nanmedian(bands[name].values[usable])) if usable.any() else math.nan  # noqa: E731
    return BandShape(get("surface_A"), get("surface_A_se"), get("surface_B"), get("surface_B_se"),
                     med("A"), med("B"), int(usable.sum()), bool(int(bands.get("surface_usable", 0))))


def measured_height(fields: xr.Dataset | None = None, bands: xr.Dataset | None = None) -> tuple[float, float]:
    """Measured fill height (m): median over r of the free-surface height, with its SE over r
    (from the fields' surface_height; else the bands' surface_height_median with SE NaN)."""
    if fields is not None and "surface_height" in fields:
        return _median_se(fields["surface_height"].values)
    if bands is not None and "surface_height_median" in bands:
        return float(bands["surface_height_median"]), math.nan
    return math.nan, math.nan


def _median_se(values) -> tuple[float, float]:
    v = np.asarray(values, float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan
    se = 1.2533 * v.std(ddof=1) / math.sqrt(v.size) if v.size >= 2 else math.nan
    return float(np.median(v)), float(se)


# ----------------------------------------------------------------------------- comparison

def _fmt(x: float, digits: int = 3) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def _pm(x: float, se: float, digits: int = 3) -> str:
    if not np.isfinite(x):
        return "n/a"
    return f"{x:.{digits}g} ± {se:.2g}" if np.isfinite(se) else f"{x:.{digits}g} (SE n/a)"


def deviation(value: float, se: float, paper: float, paper_se: float = 0.0) -> str:
    """'+12 % (1.3 σ)': relative deviation from the paper's value and its size in combined standard errors."""
    if not (np.isfinite(value) and np.isfinite(paper)):
        return "not measured"
    rel = (value - paper) / paper * 100 if paper != 0 else math.nan
    text = f"{rel:+.0f} %" if np.isfinite(rel) else f"{value - paper:+.3g}"
    sig = math.hypot(se if np.isfinite(se) else math.nan, paper_se)
    if np.isfinite(sig) and sig > 0:
        text += f" ({abs(value - paper) / sig:.1f} σ)"
    return text


def range_agreement(lo: float, hi: float, paper_lo: float, paper_hi: float) -> str:
    """How a measured range [lo, hi] relates to the paper's: inside / overlaps / disjoint."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "not measured"
    if paper_lo <= lo and hi <= paper_hi:
        return "inside the paper's range"
    if lo <= paper_lo and paper_hi <= hi:
        return "contains the paper's range (wider)"
    if hi < paper_lo or lo > paper_hi:
        return "disjoint from the paper's range"
    return f"overlaps ({100 * (min(hi, paper_hi) - max(lo, paper_lo)) / (paper_hi - paper_lo):.0f} % of the paper's)"


def reduction_kinds(config_summary: dict | None) -> dict[str, str]:
    """How a run differs from the paper's: kind ('geometry', 'wedge', 'N', 'duration', 'rate') -> sentence;
    empty when it is at the paper's scale.

    ``config_summary`` keys (all optional): geometry {R_i, R_s, R_o} (m), wedge_angle_deg, N (mobile particles),
    duration (s), dt (s), f_o (s-1). dt is shown in the report but does not change comparability by itself.
    """
    c = config_summary or {}
    kinds = {}
    R_o = float(c.get("geometry", {}).get("R_o", PAPER_R_O))
    if not math.isclose(R_o, PAPER_R_O, rel_tol=1e-3):
        kinds["geometry"] = (f"geometry scaled by R_o/0.110 = {R_o / PAPER_R_O:.3g} with particles of the paper's "
                             "size: absolute lengths (H, R_c, W) are not comparable; the window is scaled; the band "
                             "exponents (β, α) and the agreement feel the cell-to-grain ratio")
    wedge = c.get("wedge_angle_deg")
    if wedge is not None and not math.isclose(float(wedge), 90.0):
        kinds["wedge"] = f"wedge {float(wedge):g}° instead of the paper's quarter ring (90°)"
    N = c.get("N")
    if N is not None and int(N) < PAPER_N_MOBILE / 2:
        kinds["N"] = (f"N = {int(N)} mobile particles instead of about {PAPER_N_MOBILE}: fewer particles per cell, "
                      "the ranges of ν and C widen with noise")
    dur = c.get("duration")
    if dur is not None and float(dur) < PAPER_DURATION:
        kinds["duration"] = (f"duration {float(dur):g} s instead of more than {PAPER_DURATION:g} s: the averages "
                             "may include the transient and are not converged; every number is indicative only")
    f_o = c.get("f_o")
    if f_o is not None and not math.isclose(float(f_o), PAPER_F_O, rel_tol=1e-3):
        kinds["rate"] = (f"f_o = {float(f_o):g} s-1 instead of {PAPER_F_O:g} s-1: strain-rate thresholds are scaled "
                         f"by {float(f_o) / PAPER_F_O:.3g}; I and |τ|/γ̇ are not comparable in absolute value")
    return kinds


def reduced_scale_notes(config_summary: dict | None) -> list[str]:
    """The sentences of ``reduction_kinds`` (empty list at the paper's scale)."""
    return list(reduction_kinds(config_summary).values())


#: which reductions make which rows not comparable (row key -> kinds); 'duration' affects every row
NOT_COMPARABLE_UNDER = {
    "H": {"geometry"}, "R_c": {"geometry"}, "W": {"geometry"}, "viscosity": {"rate"}, "viscosity_p": {"rate"},
    "gamma_dot_c": {"rate"},
    "beta": {"geometry"}, "alpha": {"geometry"}, "agreement": {"geometry"},
}


def not_comparable(row_key: str, kinds) -> bool:
    """Whether the row ``row_key`` is not comparable with the paper under the reductions ``kinds``."""
    kinds = set(kinds)
    return "duration" in kinds or bool(NOT_COMPARABLE_UNDER.get(row_key, set()) & kinds)


# ----------------------------------------------------------------------------- tolerances and verdicts

@dataclass(frozen=True)
class Tolerance:
    """How far ringshear's value may lie from the paper's and still agree with it.

    ``kind``: 'rel' |v - p| <= value |p|; 'abs' |v - p| <= value; 'factor' max(v/p, p/v) <= value;
    'range' both ends of the measured range within value x (the paper's span) of the paper's ends;
    'sign' the difference has the sign the paper states (value 0). ``why`` is shown in the report.
    """

    kind: str
    value: float
    why: str
    label: str = ""   # text of the tolerance column instead of the default

    def text(self, paper=None) -> str:
        if self.label:
            return self.label
        if self.kind == "rel":
            return f"± {self.value * 100:g} %"
        if self.kind == "abs":
            return f"± {self.value:g}"
        if self.kind == "factor":
            return f"× or ÷ {self.value:g}"
        if self.kind == "range":
            span = (paper[1] - paper[0]) if paper is not None else math.nan
            return f"ends ± {self.value * span:.2g}" if np.isfinite(span) else f"ends ± {self.value:g} of the span"
        return "sign"

    def excess(self, value, se: float, paper) -> tuple[float, float]:
        """(distance beyond the tolerance, its standard error), both in the metric of ``kind``; <= 0: inside.

        'range': ``value`` and ``paper`` are (low, high), ``se`` the SE of one end; 'sign': ``value`` is the
        difference the paper says is negative (``paper`` unused)."""
        se = float(se) if se is not None and np.isfinite(se) else math.nan
        if self.kind == "range":
            lo, hi = value
            d = max(abs(lo - paper[0]), abs(hi - paper[1]))
            return d - self.value * (paper[1] - paper[0]), se
        if self.kind == "sign":
            return float(value), se
        if self.kind == "factor":
            if not (value > 0 and paper > 0):
                return math.nan, se
            return abs(math.log(value / paper)) - math.log(self.value), se
        d = abs(value - paper)
        return d - (self.value * abs(paper) if self.kind == "rel" else self.value), se


VERDICT_RULE = ("agrees: ringshear's value lies inside the tolerance around the paper's by at least 2 standard "
                "errors; disagrees: outside it by more than 2 SE; inconclusive: within 2 SE of its edge (an unknown "
                "SE counts as 0)")

#: row key -> tolerance; the paper's values it is applied to are those of PAPER
TOLERANCES = {
    "nu": Tolerance("range", 0.25, "ranges of ν and C: each end within a quarter of the paper's span"),
    "C": Tolerance("range", 0.25, "ranges of ν and C: each end within a quarter of the paper's span"),
    "g2": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "tau_over_p": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "psi": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "mu_eff": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "H": Tolerance("rel", 0.10, "values the paper gives as approximate (“≈”, 1–2 digits): 10 %"),
    "gamma_dot_c": Tolerance("factor", 2.0, "γ̇_c: a factor 2, one strain-rate class of Fig. 3 (classes a factor "
                                           "2 apart)"),
    "viscosity": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) and "
                                        "5/2 from 2 or 3"),
    "viscosity_p": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) "
                                          "and 5/2 from 2 or 3"),
    "beta": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) and 5/2 "
                                   "from 2 or 3"),
    "alpha": Tolerance("abs", 0.25, "exponents: ± 0.25, which tells −1 from −2 (the two slopes of Fig. 6) and 5/2 "
                                    "from 2 or 3"),
    "A": Tolerance("abs", 0.02, "A, B: ± 0.02, twice the paper's own ± 0.01"),
    "B": Tolerance("abs", 0.02, "A, B: ± 0.02, twice the paper's own ± 0.01"),
    "AB": Tolerance("abs", 0.02, "A, B: ± 0.02, twice the paper's own ± 0.01"),
    "agreement": Tolerance("abs", 0.10, "agreement with experiment: ± 10 points, the step between the paper's 80 % "
                                        "and 90 %", label="± 10 points"),
    "narrower": Tolerance("sign", 0.0, "friction's effect on the band: the sign of the difference"),
    "inward": Tolerance("sign", 0.0, "friction's effect on the band: the sign of the difference"),
}


def verdict(excess: float, se: float = math.nan) -> str:
    """'agrees' / 'disagrees' / 'inconclusive' / 'not measured' for a distance beyond the tolerance (VERDICT_RULE)."""
    if excess is None or not np.isfinite(excess):
        return "not measured"
    margin = 2.0 * (se if se is not None and np.isfinite(se) else 0.0)
    if excess + margin <= 0:
        return "agrees"
    return "disagrees" if excess - margin > 0 else "inconclusive"


def judge(key: str, value, se: float, paper) -> tuple[str, str]:
    """(tolerance text, verdict) of row ``key`` (TOLERANCES) for ringshear's ``value`` ± ``se``."""
    tol = TOLERANCES[key]
    finite = all(np.isfinite(v) for v in (value if isinstance(value, tuple) else (value,)))
    if not finite:
        return tol.text(paper), "not measured"
    return tol.text(paper), verdict(*tol.excess(value, se, paper))


def tolerance_notes() -> list[str]:
    """The distinct reasons of TOLERANCES, in table order."""
    return list(dict.fromkeys(t.why for t in TOLERANCES.values()))


# ----------------------------------------------------------------------------- stage timings

#: the workflow's stages in DAG order (rule names; benchmark files results/benchmarks/<rule>/<job>.tsv)
STAGE_ORDER = ("prepare", "shear", "fields", "bands", "scaling", "figures", "report")


def read_benchmark(path) -> dict | None:
    """One Snakemake ``benchmark:`` file (TSV, header s, h:m:s, max_rss, ..., cpu_time): the means over its rows
    (repeats) of s (wall time, s), cpu_time (s) and max_rss (MB), NaN where Snakemake wrote NA; None if the file is
    missing or has no data row."""
    path = Path(path)
    if not path.is_file():
        return None
    lines = [ln.split("\t") for ln in path.read_text().splitlines() if ln.strip()]
    if len(lines) < 2:
        return None
    head, rows = lines[0], lines[1:]

    def column(name):
        if name not in head:
            return math.nan
        i = head.index(name)
        vals = []
        for row in rows:
            try:
                vals.append(float(row[i]))
            except (IndexError, ValueError):
                vals.append(math.nan)
        return float(np.mean(vals))

    return {"s": column("s"), "cpu_time": column("cpu_time"), "max_rss": column("max_rss")}


@dataclass(frozen=True)
class StageTiming:
    """Wall time of one stage: its jobs' Snakemake benchmark records."""

    stage: str
    n_jobs: int          # benchmark files asked for
    n_missing: int       # of those, missing or empty
    wall_s: float        # sum of the jobs' wall times (jobs may have run in parallel), s
    max_wall_s: float    # longest job, s
    cpu_s: float         # sum of the jobs' CPU times (NaN if any job has none), s
    max_rss_mb: float    # largest resident memory of a job, MB (NaN if none sampled)


def stage_timings(paths) -> list[StageTiming]:
    """Per stage (the folder above each benchmark file: results/benchmarks/<stage>/<job>.tsv), in STAGE_ORDER."""
    by_stage: dict[str, list] = {}
    for p in paths or []:
        by_stage.setdefault(Path(p).parent.name, []).append(read_benchmark(p))
    order = [s for s in STAGE_ORDER if s in by_stage] + sorted(set(by_stage) - set(STAGE_ORDER))
    out = []
    for stage in order:
        recs = [r for r in by_stage[stage] if r is not None]
        wall = [r["s"] for r in recs if np.isfinite(r["s"])]
        cpu = [r["cpu_time"] for r in recs]
        rss = [r["max_rss"] for r in recs if np.isfinite(r["max_rss"])]
        out.append(StageTiming(stage, len(by_stage[stage]), len(by_stage[stage]) - len(recs),
                               float(sum(wall)) if wall else math.nan, max(wall) if wall else math.nan,
                               float(sum(cpu)) if cpu and all(np.isfinite(cpu)) else math.nan,
                               max(rss) if rss else math.nan))
    return out


def _duration(seconds: float) -> str:
    if not np.isfinite(seconds):
        return "n/a"
    if seconds < 60:
        return f"{seconds:.1f} s"
    m, s = divmod(int(round(seconds)), 60)
    return f"{m} min {s:02d} s" if m < 60 else f"{m // 60} h {m % 60:02d} min"


def timing_lines(paths) -> list[str]:
    """The report's table of stage wall times from the benchmark files ``paths`` (empty list if none given)."""
    timings = stage_timings(paths)
    if not timings:
        return []
    out = ["| stage | jobs | wall time, sum | longest job | CPU time, sum | peak RSS / MB |",
           "|---|---|---|---|---|---|"]
    for t in timings:
        jobs = f"{t.n_jobs}" + (f" ({t.n_missing} not recorded)" if t.n_missing else "")
        out.append(f"| {t.stage} | {jobs} | {_duration(t.wall_s)} | {_duration(t.max_wall_s)} | "
                   f"{_duration(t.cpu_s)} | {_fmt(t.max_rss_mb, 4)} |")
    walls = [t.wall_s for t in timings if np.isfinite(t.wall_s)]
    out.append(f"| all stages | {sum(t.n_jobs for t in timings)} | {_duration(sum(walls) if walls else math.nan)} "
               "| | | |")
    return out


# ----------------------------------------------------------------------------- report

def reference_scenes(fields_by_scene: dict, bands_by_scene: dict) -> dict[float, str]:
    """Per mu, the scene whose fill height is closest to the paper's H = 0.037 m times R_o/0.110."""
    best: dict[float, tuple[float, str]] = {}
    for name in sorted(set(fields_by_scene) | set(bands_by_scene)):
        ds = fields_by_scene.get(name)
        ds = ds if ds is not None else bands_by_scene.get(name)
        if ds is None:
            continue
        mu, H = mu_of(ds), fill_height_of(ds)
        target = 0.037 * paper_scale(ds)
        d = abs(H - target) if np.isfinite(H) else math.inf
        if np.isfinite(mu) and (mu not in best or d < best[mu][0]):
            best[mu] = (d, name)
    return {mu: name for mu, (_, name) in sorted(best.items())}


Row = tuple[str, str, str, str, str, str]  # quantity, paper, ringshear ± SE, deviation, tolerance, verdict
TABLE_HEADER = ("quantity", "paper", "ringshear (± SE)", "deviation", "tolerance", "verdict")


def report_rows(mu: float, fields: xr.Dataset | None, bands: xr.Dataset | None,
                scaling: xr.Dataset | None, config_summary: dict | None = None) -> list[Row]:
    """Rows (quantity, paper, ringshear ± SE, deviation, tolerance, verdict) for one friction coefficient;
    tolerances of TOLERANCES, verdicts of ``verdict``; a trailing † on the verdict marks a number that the reduced
    scale of the run (``reduced_scale_notes``) makes not comparable."""
    paper = PAPER.get(float(mu), PAPER[0.4 if mu > 0.2 else 0.0])
    kinds = reduction_kinds(config_summary)
    rows: list[Row] = []

    def add(key, q, p, v, dev, value, se, ref, tol_key=None):
        tol, ver = judge(tol_key or key, value, se, ref)
        rows.append((q, p, v, dev, tol, ver + (" †" if not_comparable(key, kinds) else "")))

    if fields is not None:
        ws = paper_window_stats(fields)
        win = f" (window ×{ws.scale:.3g}, {ws.n_cells} cells)"
        add("nu", "ν range" + win, f"{paper['nu'][0]}–{paper['nu'][1]}",
            f"{_fmt(ws.nu_min)}–{_fmt(ws.nu_max)} (cell SE ~{_fmt(ws.nu_se, 2)})",
            range_agreement(ws.nu_min, ws.nu_max, *paper["nu"]), (ws.nu_min, ws.nu_max), ws.nu_se, paper["nu"])
        add("C", "C range" + win, f"{paper['C'][0]}–{paper['C'][1]}",
            f"{_fmt(ws.C_min)}–{_fmt(ws.C_max)} (cell SE ~{_fmt(ws.C_se, 2)})",
            range_agreement(ws.C_min, ws.C_max, *paper["C"]), (ws.C_min, ws.C_max), ws.C_se, paper["C"])
        add("g2", "g2 = trF/(νC), fit through 0", f"≈ {paper['g2']}", _pm(ws.g2, ws.g2_se),
            deviation(ws.g2, ws.g2_se, paper["g2"]), ws.g2, ws.g2_se, paper["g2"])
        s = rate_scale(fields)
        po = plateau_onset(fields)
        g_run = f"run: {_fmt(po.gamma_dot_c)} s-1; " if s != 1 else ""
        add("gamma_dot_c", "γ̇_c, onset of the |τ|/p plateau / s-1" + (" (÷ f_o/0.01 s-1)" if s != 1 else ""),
            f"≈ {GAMMA_DOT_BAND}",
            ("≤ " if po.bound else "") + _pm(po.gamma_dot_c_paper, po.gamma_dot_c_paper * po.se_log)
            + f" ({g_run}plateau |τ|/p = {_fmt(po.plateau)} from {po.n_plateau} cells)",
            deviation(po.gamma_dot_c_paper, po.gamma_dot_c_paper * po.se_log, GAMMA_DOT_BAND)
            + ("; upper bound: the plateau reaches the slowest class" if po.bound else ""),
            po.gamma_dot_c_paper, po.se_log, GAMMA_DOT_BAND)
        thr = GAMMA_DOT_BAND * s
        bf = band_friction(fields, thr)
        band = f" (γ̇ > {thr:.3g} s-1, {bf.n_cells} cells)"
        add("tau_over_p", "|τ|/p in the band" + band, f"≈ {paper['tau_over_p']}", _pm(bf.tau_over_p, bf.tau_over_p_se),
            deviation(bf.tau_over_p, bf.tau_over_p_se, paper["tau_over_p"]), bf.tau_over_p, bf.tau_over_p_se,
            paper["tau_over_p"])
        add("psi", "ψ = arcsin(|τ|/p) / °", f"≈ {paper['psi_deg']:g}", _pm(bf.psi_deg, bf.psi_deg_se),
            deviation(bf.psi_deg, bf.psi_deg_se, paper["psi_deg"]), bf.psi_deg, bf.psi_deg_se, paper["psi_deg"])
        add("mu_eff", "μ_eff, |τ| = μ_eff p fit (Fig. 4)", f"{paper['tau_over_p']}", _pm(bf.mu_eff, bf.mu_eff_se),
            deviation(bf.mu_eff, bf.mu_eff_se, paper["tau_over_p"]), bf.mu_eff, bf.mu_eff_se, paper["tau_over_p"])
        ve, ve_se, n = viscosity_exponent(fields, thr)
        add("viscosity", f"exponent of |τ|/γ̇ against I in the band ({n} cells)", "≈ −1 (∝ I^-1)", _pm(ve, ve_se),
            deviation(ve, ve_se, paper["viscosity_exponent"]), ve, ve_se, paper["viscosity_exponent"])
        vp, vp_se, n = viscosity_pressure_exponent(fields, thr)
        add("viscosity_p", f"exponent of |τ|/γ̇ against p in the band ({n} cells)", "1 (∝ p)", _pm(vp, vp_se),
            deviation(vp, vp_se, paper["viscosity_p_exponent"]), vp, vp_se, paper["viscosity_p_exponent"])
    if bands is not None:
        bs = band_shape(bands)
        note = "" if bs.surface_usable else " (surface fit not usable)"
        for name, v, se in (("A", bs.A, bs.A_se), ("B", bs.B, bs.B_se)):
            # an unusable surface fit (band at a wall, not converged) shows its numbers but gets no verdict
            add(name, f"{name} of eq. (2), surface{note}", "0.51 ± 0.01", _pm(v, se), deviation(v, se, 0.51, 0.01),
                v if bs.surface_usable else math.nan, se, paper[name][0])
        worst = max((bs.A_median_z, bs.B_median_z), key=lambda x: abs(x - paper["A"][0]) if np.isfinite(x) else -1)
        add("AB", "A, B median over usable heights", "0.51 ± 0.01",
            f"{_fmt(bs.A_median_z)}, {_fmt(bs.B_median_z)} ({bs.n_usable_z} heights)",
            deviation(worst, math.nan, paper["A"][0]) + " (the farther of the two)", worst, math.nan, paper["A"][0])
    if fields is not None or bands is not None:
        H, H_se = measured_height(fields, bands)
        add("H", "H measured", f"{paper['H']} m", _pm(H, H_se) + " m", deviation(H, H_se, paper["H"]), H, H_se,
            paper["H"])
    if scaling is not None:
        beta, lo, hi = (float(scaling[k]) for k in ("beta", "beta_ci_low", "beta_ci_high"))
        beta_se = float(scaling["beta_se"]) if "beta_se" in scaling else math.nan
        inside = ("5/2 inside the 95 % CI" if lo <= BETA_EXPERIMENT <= hi else "5/2 outside the 95 % CI") \
            if np.isfinite(lo) and np.isfinite(hi) else "CI n/a"
        n_used = int(scaling["n_used"]) if "n_used" in scaling else 0
        n_H = int(scaling.sizes.get("H", n_used))
        add("beta", f"β of (R_s−R_c)/R_s = (H/R_s)^β ({n_used} of {n_H} heights)", "5/2 (experiment)",
            f"{_fmt(beta)} [95 % CI {_fmt(lo)}, {_fmt(hi)}]", inside if np.isfinite(beta) else "not measured",
            beta, beta_se, paper["beta"])
        a, alo, ahi = (float(scaling[k]) for k in ("alpha", "alpha_ci_low", "alpha_ci_high"))
        a_se = float(scaling["alpha_se"]) if "alpha_se" in scaling else math.nan
        add("alpha", "α of W ∝ H^α", "≈ 1 (almost linear)", f"{_fmt(a)} [95 % CI {_fmt(alo)}, {_fmt(ahi)}]",
            deviation(a, a_se, paper["alpha"]), a, a_se, paper["alpha"])
        ag = float(scaling["agreement"])
        add("agreement", "agreement with (H/R_s)^(5/2)", f"{paper['agreement'] * 100:.0f} %",
            "n/a" if not np.isfinite(ag) else f"{ag * 100:.0f} %",
            "not measured" if not np.isfinite(ag) else f"{(ag - paper['agreement']) * 100:+.0f} points",
            ag, math.nan, paper["agreement"])
    return rows


def _table(rows) -> list[str]:
    out = ["| " + " | ".join(TABLE_HEADER) + " |", "|" + "---|" * len(TABLE_HEADER)]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]
    return out


def _qualitative_rows(ref_bands: dict[float, xr.Dataset]) -> list[Row]:
    """'Frictional band narrower and further inward' from the surface fits of the two reference scenes:
    the difference (μ = 0.4 minus μ = 0) must be negative; its SE combines the fits' SEs."""
    b0, b4 = ref_bands.get(0.0), ref_bands.get(0.4)
    if b0 is None or b4 is None:
        return []
    rows = []
    for key, name, what in (("narrower", "W", "band with friction narrower (surface W)"),
                            ("inward", "R_c", "band with friction further inward (surface R_c)")):
        v0, v4 = float(b0[f"surface_{name}"]), float(b4[f"surface_{name}"])
        se = math.hypot(*(float(b[f"surface_{name}_se"]) if f"surface_{name}_se" in b else math.nan
                          for b in (b0, b4)))
        diff = v4 - v0
        tol, ver = judge(key, diff, se, None)
        rows.append((what, "yes", f"{name}(0.4) = {_fmt(v4)} m, {name}(0) = {_fmt(v0)} m",
                     "not measured" if not np.isfinite(diff) else f"{name}(0.4) − {name}(0) = {_pm(diff, se)} m",
                     tol, ver))
    return rows


def config_summary_from(ds: xr.Dataset) -> dict:
    """A config summary (geometry, wedge, duration, dt, f_o; N if stored) from a dataset's scene attribute."""
    s = scene_of(ds)
    g = s.get("geometry", {})
    out = {"geometry": {k: g[k] for k in ("R_i", "R_s", "R_o") if k in g}}
    if "wedge_angle_deg" in g:
        out["wedge_angle_deg"] = g["wedge_angle_deg"]
    for key, (sec, name) in {"duration": ("shear", "duration"), "f_o": ("shear", "f_o"),
                             "dt": ("numerics", "dt"), "N": ("filling", "n_mobile")}.items():
        value = s.get(sec, {}).get(name)
        if value is not None:
            out[key] = value
    if "n_mobile" in ds.attrs:
        out["N"] = int(ds.attrs["n_mobile"])
    return out


def mobile_count(fields: xr.Dataset | None) -> int | None:
    """Mobile particles of a run from its fields: attribute ``n_mobile``, else the sum over the grid of the mean
    particle count per cell (every mobile particle lies on the grid, kernel rows sum to 1); None if unknown."""
    if fields is None:
        return None
    if "n_mobile" in fields.attrs:
        return int(fields.attrs["n_mobile"])
    if "n_particles" not in fields:
        return None
    total = float(np.nansum(fields["n_particles"].values))
    return int(round(total)) if total > 0 else None


def _scene_lines(fields: dict, bands: dict, refs: dict[float, str]) -> list[str]:
    """Table of the scenes: mu, configured and measured fill height, mobile particles, role."""
    names = sorted(set(fields) | set(bands), key=lambda n: (mu_of((fields.get(n) or bands.get(n))),
                                                            fill_height_of((fields.get(n) or bands.get(n)))))
    if not names:
        return []
    out = ["| scene | μ | H set / m | H measured / m | N mobile | used for |", "|---|---|---|---|---|---|"]
    for n in names:
        f, b = fields.get(n), bands.get(n)
        ds = f if f is not None else b
        H, _ = measured_height(f, b)
        N = mobile_count(f)
        role = "tables, Figs. 1–6, scaling" if n in refs.values() else "scaling"
        out.append(f"| {n} | {mu_of(ds):g} | {_fmt(fill_height_of(ds))} | {_fmt(H)} | "
                   f"{N if N is not None else 'n/a'} | {role} |")
    return out


def _averaging(fields: dict, refs: dict[float, str]) -> str:
    """'t = a–b s, n snapshots' of the reference scenes' fields (their window_start/end, n_snapshots attributes)."""
    parts = []
    for name in dict.fromkeys(refs.values()):
        f = fields.get(name)
        if f is not None and "window_start" in f.attrs:
            parts.append(f"{float(f.attrs['window_start']):.3g}–{float(f.attrs['window_end']):.3g} "
                         f"({int(f.attrs.get('n_snapshots', 0))} snapshots)")
    parts = list(dict.fromkeys(parts))
    return "; ".join(parts) if parts else "n/a"


def _verdict_counts(rows) -> str:
    counts: dict[str, int] = {}
    for row in rows:
        key = row[-1].removesuffix(" †")
        counts[key] = counts.get(key, 0) + 1
    plural = {"agrees": "agree", "disagrees": "disagree", "inconclusive": "inconclusive",
              "not measured": "not measured"}
    daggers = sum(row[-1].endswith("†") for row in rows)
    text = ", ".join(f"{counts[k]} {k if counts[k] == 1 else v}" for k, v in plural.items() if counts.get(k))
    return text + (f"; {daggers} of them marked † (not comparable at this scale)" if daggers else "")


def write_report(out_md, fields_by_scene: dict, bands_by_scene: dict, scaling_by_mu: dict,
                 figure_paths, config_summary: dict | None = None, benchmarks=None) -> tuple[Path, Path]:
    """Write the reproduction report ``out_md`` (Markdown) and ``out_md`` with suffix .html.

    ``fields_by_scene``/``bands_by_scene``: scene name -> ringshear.fields / .bands (Dataset or path);
    ``scaling_by_mu``: mu -> ringshear.scaling; ``figure_paths``: PNG paths to show; ``config_summary``:
    see ``reduced_scale_notes`` (N is filled in from the reference scenes' fields when absent);
    ``benchmarks``: Snakemake benchmark files results/benchmarks/<stage>/<job>.tsv (``stage_timings``).
    The numbers of figs. 2–6 come from the reference scene of each mu (``reference_scenes``).
    Returns (markdown path, html path).
    """
    out_md = Path(out_md)
    fields = {k: open_output(v, "fields") for k, v in (fields_by_scene or {}).items()}
    bands = {k: open_output(v, "bands") for k, v in (bands_by_scene or {}).items()}
    scaling = {float(k): open_output(v, "scaling") for k, v in (scaling_by_mu or {}).items()}
    refs = reference_scenes(fields, bands)
    c = dict(config_summary or {})
    ref_counts = [mobile_count(fields.get(name)) for name in refs.values()]
    if "N" not in c and any(n is not None for n in ref_counts):
        c["N"] = max(n for n in ref_counts if n is not None)
    notes = reduced_scale_notes(c)

    sections, all_rows = [], []
    mus = sorted(set(refs) | set(scaling) | set(PAPER_MU))
    for mu in mus:
        scene = refs.get(mu)
        f = fields.get(scene) if scene else None
        b = bands.get(scene) if scene else None
        s = scaling.get(mu)
        lines = [f"## μ = {mu:g}" + (f" (reference scene {scene})" if scene else ""), ""]
        if f is None and b is None and s is None:
            sections += lines + [f"No ringshear output for μ = {mu:g}: nothing to compare.", ""]
            continue
        rows = report_rows(mu, f, b, s, c)
        all_rows += rows
        lines += _table(rows) + [""]
        if s is not None and "H" in s.coords:
            excl = [f"H = {float(h):.4g} m: {str(r)}" for h, r, u in zip(s["H"].values, s["reason"].values,
                                                                         s["used"].values, strict=True) if not u]
            if excl:
                lines += ["Heights excluded from the scaling fits:", ""] + [f"- {e}" for e in excl] + [""]
        sections += lines
    qual = _qualitative_rows({mu: bands.get(name) for mu, name in refs.items() if bands.get(name) is not None})
    if qual:
        all_rows += qual
        sections += ["## Friction: qualitative findings", ""] + _table(qual) + [""]

    title = "reduced-scale reproduction" if notes else "reproduction"
    lines = [f"# ringshear: {title} of Luding, “The effect of friction on wide shear bands”", ""]
    if notes:
        lines += ["**This run is reduced-scale**: every number below is indicative; rows marked † are not "
                  "comparable with the paper (reasons below).", ""]
    geom = ", ".join(_fmt(c.get("geometry", {}).get(k, math.nan)) for k in ("R_i", "R_s", "R_o"))
    lines += ["## Run configuration", "", "| setting | this run | paper |", "|---|---|---|",
              f"| geometry R_i, R_s, R_o / m | {geom} | 0.0147, 0.085, 0.110 |",
              f"| wedge / ° | {c.get('wedge_angle_deg', 'n/a')} | 90 |",
              f"| N mobile (reference scenes) | {c.get('N', 'n/a')} | {PAPER_N_MOBILE} |",
              f"| duration / s | {c.get('duration', 'n/a')} | > 50 |",
              f"| averaging window / s | {_averaging(fields, refs)} | larger times, typically 40–60 snapshots |",
              f"| dt / s | {c.get('dt', 'n/a')} | n/a |",
              f"| f_o / s-1 | {c.get('f_o', 'n/a')} | 0.01 |", ""]
    scenes = _scene_lines(fields, bands, refs)
    if scenes:
        lines += ["Scenes:", ""] + scenes + [""]
    timing = timing_lines(benchmarks)
    if timing:
        lines += ["Wall time of every stage, from the Snakemake benchmark files of the jobs that made these results "
                  "(results/benchmarks/<stage>/; a job shorter than Snakemake's sampling interval has no CPU or "
                  "memory record; the report job's own time is not known while it is written):", ""]
        lines += timing + [""]
    if notes:
        lines += ["Why this run is not comparable with the paper in every row (rows marked †):", ""]
        lines += [f"- {n}" for n in notes] + [""]
    else:
        lines += ["The run is at the paper's scale; every row is comparable.", ""]
    lines += ["Window of Fig. 2: 0.03 ≤ r ≤ 0.10 m, 0.005 ≤ z ≤ 0.030 m times R_o/0.110; band: γ̇ > 0.02 s-1 "
              "times f_o/0.01 s-1 (the paper's γ̇_c; γ̇ is the tensor norm of eq. (3)). SE of cell means treats "
              "cells as independent.",
              "", f"Definition of the measured {PLATEAU_ONSET_DEFINITION}.",
              "", f"Agreement definition (analysis/scaling.py): {AGREEMENT_DEFINITION}.", "",
              f"Verdicts ({VERDICT_RULE}); tolerances:", ""]
    lines += [f"- {t}" for t in tolerance_notes()] + [""]
    if all_rows:
        lines += [f"Verdicts over all rows: {_verdict_counts(all_rows)}.", ""]
    lines += sections
    figs = [Path(p) for p in (figure_paths or [])]
    if figs:
        lines += ["## Figures", ""]
        for p in figs:
            rel = _relative(p, out_md.parent)
            lines += [f"![{p.stem}]({rel})", ""]
            cap = p.with_suffix(".rst")
            if cap.exists():
                lines += [cap.read_text().strip().replace("\\|", "|"), ""]  # the .rst escapes bars
    out_md.parent.mkdir(parents=True, exist_ok=True)
    out_md.write_text("\n".join(lines) + "\n")
    out_html = out_md.with_suffix(".html")
    out_html.write_text(markdown_to_html("\n".join(lines)))
    return out_md, out_html


def _relative(p: Path, base: Path) -> str:
    try:
        return str(p.resolve().relative_to(base.resolve()))
    except ValueError:
        return str(p)


def markdown_to_html(text: str) -> str:
    """The small Markdown subset of the report (headings, tables, lists, images, bold) as HTML."""
    out, in_table, in_list = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>ringshear report</title>"
                              "<style>table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px}"
                              "</style></head><body>"], False, False

    def inline(s):
        s = html.escape(s.replace("\\|", "|"))
        return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)

    for line in text.splitlines():
        if in_table and not line.startswith("|"):
            out.append("</table>")
            in_table = False
        if in_list and not line.startswith("- "):
            out.append("</ul>")
            in_list = False
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{inline(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("|"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if all(set(c) <= set("-") and c for c in cells):
                continue
            tag = "th" if not in_table else "td"
            if not in_table:
                out.append("<table>")
                in_table = True
            out.append("<tr>" + "".join(f"<{tag}>{inline(c)}</{tag}>" for c in cells) + "</tr>")
        elif line.startswith("- "):
            if not in_list:
                out.append("<ul>")
                in_list = True
            out.append(f"<li>{inline(line[2:])}</li>")
        elif m := re.match(r"!\[(.*?)\]\((.*?)\)", line):
            out.append(f"<p><img src='{html.escape(m.group(2))}' alt='{html.escape(m.group(1))}' width='800'></p>")
        elif line.strip():
            out.append(f"<p>{inline(line)}</p>")
    out.append("</table>" if in_table else "")
    out.append("</ul>" if in_list else "")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
