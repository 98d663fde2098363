"""The paper's quantities, measured from ringshear's fields, bands and scaling files.

Contract: small pure functions turn ringshear outputs (``ringshear.fields``,
``ringshear.bands``, ``ringshear.scaling`` datasets) into the quantities the
paper quotes (``paper_window_stats``, ``plateau_onset``, ``band_friction``,
``band_shape``, ``viscosity_exponent``, ``viscosity_pressure_exponent``,
``viscosity_joint``, ``measured_height``), each with a standard error. The paper's values and
the scaling of its window and thresholds to a run are in :mod:`analysis.paper`.

Selections: ``interior_mask(fields)`` the cells away from the free surface (7 mm), both cylinders (10 mm) and
the bottom (5 mm), times R_o/0.110 m, as the paper's window is; ``window_mask`` the interior cells within the
window's r and z limits (Fig. 2); "the band" is one selection everywhere: ``in_band(fields)``, the interior
cells whose strain rate exceeds ``analysis.paper.band_threshold`` (the paper's 0.02 s-1 scaled to the run's
driving); ``in_band(fields, interior=False)`` is the threshold alone, kept only to show what the mask changes.

The paper's further claims are measured per run by groups that return name -> (value, within-run SE; NaN where
none can be had), the names of the rows of ``analysis.schema.ENSEMBLE_SCALARS``: ``unmasked_measures``,
``onset_measures`` (of ``plateau_onsets``, one criterion each), ``viscosity_column_measures``, ``tilt_measures``,
``spin_measures``, ``structure_measures``, ``stress_measures``, ``depth_measures`` and ``carried_from_bands``.
``MEASURE_DEFINITIONS`` says in one sentence what each computes (for the report to quote). Units SI, angles in
degrees.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .files import cell_values, fill_height_of, mu_of
from .paper import (PAPER_R_O, PAPER_WALL_GAP, PAPER_WINDOW_DEPTH, PAPER_WINDOW_R,
                    PAPER_WINDOW_Z, band_threshold, fig2_threshold, paper_scale, rate_scale)


def interior_mask(fields: xr.Dataset, scale: float | None = None) -> np.ndarray:
    """(r, z) mask of the interior cells: away from the free surface, the walls and the bottom, as the paper's
    window is ("data at the walls and the free surface are not included").

    A cell is interior when it lies at least PAPER_WINDOW_DEPTH (7 mm) x ``scale`` below the local free surface
    (``surface_height`` of its r column, where present and finite), at least PAPER_WALL_GAP (10 mm) x ``scale``
    from the inner cylinder R_i and from the outer cylinder R_o (attributes; R_i = 0, R_o = 0.110 m x ``scale``
    if absent), and at z >= PAPER_WINDOW_Z[0] (5 mm) x ``scale`` above the bottom (the slit). ``scale``
    defaults to R_o/0.110 (``paper_scale``).
    """
    s = paper_scale(fields) if scale is None else float(scale)
    r, z = fields["r"].values[:, None], fields["z"].values[None, :]
    R_i = float(fields.attrs.get("R_i", 0.0))
    R_o = float(fields.attrs.get("R_o", PAPER_R_O * s))
    top = np.full(r.shape, np.inf)
    if "surface_height" in fields:
        surface = np.asarray(fields["surface_height"].values, dtype=float)[:, None]
        top = np.where(np.isfinite(surface), surface - PAPER_WINDOW_DEPTH * s, np.inf)
    return ((r >= R_i + PAPER_WALL_GAP * s) & (r <= R_o - PAPER_WALL_GAP * s)
            & (z >= PAPER_WINDOW_Z[0] * s) & (z <= top))


def window_mask(fields: xr.Dataset, scale: float | None = None) -> np.ndarray:
    """(r, z) mask of the paper's window 0.03 <= r <= 0.10 m, z <= 0.030 m (times ``scale``), within the
    interior (``interior_mask``: z >= 0.005 m x ``scale``, 7 mm x ``scale`` below the local free surface, 10 mm x
    ``scale`` from both cylinders). On the paper's cell the wall gaps add nothing (r >= 0.03 m is 15 mm from R_i,
    r <= 0.10 m is 10 mm from R_o); a run with a larger inner cylinder or a lower fill height keeps the paper's
    distance from its wall and its surface."""
    s = paper_scale(fields) if scale is None else float(scale)
    r, z = fields["r"].values[:, None], fields["z"].values[None, :]
    return (interior_mask(fields, s) & (r >= PAPER_WINDOW_R[0] * s) & (r <= PAPER_WINDOW_R[1] * s)
            & (z <= PAPER_WINDOW_Z[1] * s))


def in_band(fields: xr.Dataset, gamma_dot_min: float | None = None, interior: bool = True) -> np.ndarray:
    """(r, z) mask of the band: interior cells (``interior_mask``) with a finite gamma_dot above
    ``gamma_dot_min`` (s-1; default the run's ``band_threshold``, the paper's 0.02 s-1 scaled to its driving).
    ``interior=False`` drops the interior condition (every cell above the threshold, the selection before the
    mask). The one band selection of every measure."""
    gd = cell_values(fields, "gamma_dot")
    threshold = band_threshold(fields) if gamma_dot_min is None else float(gamma_dot_min)
    with np.errstate(invalid="ignore"):
        band = np.isfinite(gd) & (gd > threshold)
    return band & interior_mask(fields) if interior else band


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
    nu, C, trF = cell_values(fields, "nu"), cell_values(fields, "C"), cell_values(fields, "trF")
    sel = window_mask(fields, s) & np.isfinite(nu) & np.isfinite(C) & np.isfinite(trF)
    g2, g2_se, n = fit_through_origin(nu[sel] * C[sel], trF[sel])
    med_se = lambda name: (float(np.nanmedian(cell_values(fields, name + "_se")[sel]))  # noqa: E731
                           if sel.any() and np.isfinite(cell_values(fields, name + "_se")[sel]).any() else math.nan)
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


def band_friction(fields: xr.Dataset, gamma_dot_min: float | None = None, interior: bool = True) -> BandFriction:
    """|tau|/p, psi = arcsin(|tau|/p) and the fitted mu_eff over the band cells (``in_band``, ``interior`` passed
    on: False gives the selection without the interior mask) with p > 0 (paper: |tau|/p ~ 0.14 and 0.33, psi ~ 8
    and 19 degrees, for mu = 0 and 0.4)."""
    gamma_dot_min = band_threshold(fields) if gamma_dot_min is None else float(gamma_dot_min)
    p, tau = cell_values(fields, "p"), cell_values(fields, "tau")
    sel = in_band(fields, gamma_dot_min, interior) & np.isfinite(p) & (p > 0) & np.isfinite(tau)
    ratio = tau[sel] / p[sel]
    m, se, n = _mean_se(ratio)
    psi = math.degrees(math.asin(m)) if np.isfinite(m) and abs(m) <= 1 else math.nan
    psi_se = math.degrees(se / math.sqrt(1 - m * m)) if np.isfinite(psi) and np.isfinite(se) and abs(m) < 1 \
        else math.nan
    k, k_se, _ = fit_through_origin(p[sel], tau[sel])
    return BandFriction(m, se, psi, psi_se, k, k_se, n, float(gamma_dot_min))


def _band_loglog_slope(fields: xr.Dataset, gamma_dot_min: float | None, x_name: str) -> tuple[float, float, int]:
    """Least-squares slope of log(|tau|/gamma_dot) against log(``x_name``) over the band cells
    (``in_band``, |tau| > 0, x > 0): (slope, SE from the residuals, n); NaN if n < 3."""
    gd, tau, x = cell_values(fields, "gamma_dot"), cell_values(fields, "tau"), cell_values(fields, x_name)
    sel = in_band(fields, gamma_dot_min) & np.isfinite(tau) & (tau > 0) & np.isfinite(x) & (x > 0)
    n = int(sel.sum())
    if n < 3:
        return math.nan, math.nan, n
    lx, ly = np.log(x[sel]), np.log(tau[sel] / gd[sel])
    if np.ptp(lx) <= 0:
        return math.nan, math.nan, n
    (slope, icpt), cov = np.polyfit(lx, ly, 1, cov="unscaled")
    resid = ly - (slope * lx + icpt)
    return float(slope), float(math.sqrt(cov[0, 0] * np.sum(resid ** 2) / (n - 2))), n


def viscosity_exponent(fields: xr.Dataset, gamma_dot_min: float | None = None) -> tuple[float, float, int]:
    """Slope of log(|tau|/gamma_dot) vs log I over band cells (paper: ~ -1, Fig. 6): (slope, SE, n)."""
    return _band_loglog_slope(fields, gamma_dot_min, "I")


def viscosity_pressure_exponent(fields: xr.Dataset, gamma_dot_min: float | None = None) -> tuple[float, float, int]:
    """Slope of log(|tau|/gamma_dot) vs log p over band cells (paper: "|tau|/gamma_dot ∝ p", i.e. 1; text after
    Fig. 6): (slope, SE, n). One variable, like the I^-1 row: the band's cells vary in p and gamma_dot together."""
    return _band_loglog_slope(fields, gamma_dot_min, "p")


@dataclass(frozen=True)
class ViscosityFit:
    """Joint least squares ln(|tau|/gamma_dot) = c + a ln I + b ln p over the band cells."""

    I_exponent: float       # a: the exponent of I at fixed p
    I_exponent_se: float
    p_exponent: float       # b: the exponent of p at fixed I
    p_exponent_se: float
    corr_logI_logp: float   # correlation of ln I and ln p over the cells (what confounds the one-variable slope)
    n_cells: int


VISCOSITY_JOINT_DEFINITION = (
    "joint least squares ln(|τ|/γ̇) = c + a ln I + b ln p over the band cells (γ̇ > 0.02 s-1 × f_o/0.01 s-1, "
    "|τ|, I, p > 0); a is the exponent of I at fixed p, SE from the residual variance (n − 3 dof); the one-variable "
    "slope against ln I alone (Fig. 6) absorbs b × the regression of ln p on ln I")


def viscosity_joint(fields: xr.Dataset, gamma_dot_min: float | None = None) -> ViscosityFit:
    """The exponents of I and of p in |tau|/gamma_dot ∝ I^a p^b, fitted jointly over the band cells
    (VISCOSITY_JOINT_DEFINITION; paper: a ≈ −1); NaN with fewer than 4 cells or collinear ln I, ln p."""
    gd, tau, I, p = (cell_values(fields, n) for n in ("gamma_dot", "tau", "I", "p"))
    sel = (in_band(fields, gamma_dot_min) & np.isfinite(tau) & (tau > 0) & np.isfinite(I) & (I > 0)
           & np.isfinite(p) & (p > 0))
    n = int(sel.sum())
    nan = ViscosityFit(math.nan, math.nan, math.nan, math.nan, math.nan, n)
    if n < 4:
        return nan
    li, lp, ly = np.log(I[sel]), np.log(p[sel]), np.log(tau[sel] / gd[sel])
    if np.ptp(li) <= 0 or np.ptp(lp) <= 0:
        return nan
    X = np.column_stack([np.ones(n), li, lp])
    xtx = X.T @ X
    if np.linalg.cond(xtx) > 1e12:
        return nan
    coef = np.linalg.solve(xtx, X.T @ ly)
    s2 = float(np.sum((ly - X @ coef) ** 2)) / (n - 3)
    se = np.sqrt(np.diag(np.linalg.inv(xtx)) * s2)
    corr = float(np.corrcoef(li, lp)[0, 1])
    return ViscosityFit(float(coef[1]), float(se[1]), float(coef[2]), float(se[2]), corr, n)


@dataclass(frozen=True)
class PlateauOnset:
    """Where |tau|/p reaches its plateau: the threshold gamma_dot_c of the text before Fig. 4."""

    gamma_dot_c: float        # s-1, in the run's units (NaN: no plateau found)
    gamma_dot_c_paper: float  # s-1, divided by rate_scale: comparable with the paper's 0.02 s-1
    se_log: float             # standard error of ln(gamma_dot_c), bootstrap over cells
    plateau: float            # median |tau|/p of the cells with gamma_dot >= 0.08 s-1 (x rate_scale)
    n_plateau: int            # cells that define the plateau
    n_cells: int              # interior cells with finite gamma_dot > 0, p > 0 and |tau|/p
    bound: bool               # every class down to the slowest passed: gamma_dot_c is an upper bound


#: a strain-rate class is on the plateau when its median |tau|/p is within this fraction of the plateau's
PLATEAU_DEVIATION = 0.2
#: lower edges of the classes [g, 2 g): 0.02 s-1 x rate_scale x 2^(k/4), k integer (quarter-octave steps)
CLASS_STEPS_PER_OCTAVE = 4
#: classes with fewer cells are not judged
MIN_CLASS_CELLS = 3
PLATEAU_BOOTSTRAP = 200
PLATEAU_ONSET_DEFINITION = (
    "γ̇_c: interior cells (at least 7 mm below the free surface, 10 mm from both cylinders, 5 mm above the "
    "bottom, × R_o/0.110 m) grouped in strain-rate classes [g, 2g) (a factor 2 wide, like those of Fig. 3), "
    "lower edges g = 0.02 s-1 × 2^(k/4) (× f_o/0.01 s-1); plateau P = median |τ|/p of the cells with γ̇ ≥ "
    "0.08 s-1 (× f_o/0.01 s-1, Fig. 2's high rates); γ̇_c = the lowest g from which every class upward with ≥ 3 "
    f"cells has its median |τ|/p within {PLATEAU_DEVIATION:.0%} of P; SE of ln γ̇_c by bootstrap over cells")


def _small_median(v: np.ndarray) -> float:
    """np.median of a short 1-D array of finite values, without its overhead (the same number)."""
    v = np.sort(v)
    m = v.size // 2
    return float(v[m]) if v.size % 2 else float((v[m - 1] + v[m]) / 2)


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
    g = g0 * 2.0 ** (np.arange(k_hi, k_lo - 1, -1) / steps)   # class edges, from the fastest class down
    order = np.argsort(gd, kind="stable")
    gd_sorted, ratio_sorted = gd[order], ratio[order]
    lo, hi = np.searchsorted(gd_sorted, g), np.searchsorted(gd_sorted, 2.0 * g)   # class [g, 2g) = [lo, hi)
    best, bound = math.nan, True
    for g_k, lo_k, hi_k in zip(g, lo, hi, strict=True):
        if hi_k - lo_k < MIN_CLASS_CELLS:
            continue
        if abs(_small_median(ratio_sorted[lo_k:hi_k]) / plateau - 1.0) > deviation:
            bound = False
            break
        best = float(g_k)
    return best, plateau, n_top, bound and np.isfinite(best)


def plateau_onset(fields: xr.Dataset, *, deviation: float = PLATEAU_DEVIATION, n_boot: int = PLATEAU_BOOTSTRAP,
                  seed: int = 0, interior: bool = True) -> PlateauOnset:
    """gamma_dot_c, the strain rate above which |tau|/p is on its plateau (paper: ≈ 0.02 s-1), over the interior
    cells of the fields (``interior_mask``, the cells the band selection ``in_band`` draws from; ``interior=False``:
    every cell); see PLATEAU_ONSET_DEFINITION. ``deviation``: the criterion, the largest relative deviation of a
    class median from the plateau. Deterministic (``seed``)."""
    s = rate_scale(fields)
    gd, p, tau = cell_values(fields, "gamma_dot"), cell_values(fields, "p"), cell_values(fields, "tau")
    ok = np.isfinite(gd) & (gd > 0) & np.isfinite(p) & (p > 0) & np.isfinite(tau)
    if interior:
        ok &= interior_mask(fields)
    gd, ratio = gd[ok], tau[ok] / p[ok]
    n = int(gd.size)
    if n < MIN_CLASS_CELLS:
        return PlateauOnset(math.nan, math.nan, math.nan, math.nan, 0, n, False)
    g0, g_top = band_threshold(fields), fig2_threshold(fields)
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
    """(median, SE 1.2533 sd/sqrt(n), the SE of a median of normal data) of the finite values; NaN for none (SE
    NaN for one)."""
    v = np.asarray(values, float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan
    se = 1.2533 * v.std(ddof=1) / math.sqrt(v.size) if v.size >= 2 else math.nan
    return float(np.median(v)), float(se)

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


# ----------------------------------------------------------------------------- the paper's claims, one measure each
# Each group below returns name -> (value, within-run SE; NaN where none can be had), the names of the rows of
# ENSEMBLE_SCALARS (analysis.schema); MEASURE_DEFINITIONS says in one sentence what each computes. "Cells taken as
# independent": the SEs over cells ignore the correlation of neighbouring cells (the coarse-graining), so they
# are lower bounds; the across-seed SE of the ensemble is the honest one.

#: the plateau criteria whose gamma_dot_c is kept per seed (the relative deviation of a class from the plateau)
PLATEAU_CRITERIA = (0.1, 0.2, 0.3)
#: log-spaced p bins over the band's p range for the peak of |tau|/p (a bin counts with MIN_CLASS_CELLS cells)
TAU_P_BINS = 6
#: the height, as a fraction of the measured fill height, at which the band's shift in depth is read
HALF_HEIGHT = 0.5

_SE_CELLS = "cells taken as independent"
_SE_SPEARMAN = "SE (1 − ρ²) √(1.06/(n − 3)) (Fieller, Hartley and Pearson 1957), " + _SE_CELLS
_BAND = "band cells (in_band: interior cells with γ̇ > 0.02 s-1 × f_o/0.01 s-1)"
_WINDOW = "window cells (window_mask: the interior cells with 0.03 ≤ r ≤ 0.10 m, z ≤ 0.030 m, × R_o/0.110 m)"

SELECTION_DEFINITIONS = {
    "interior": "interior cells (interior_mask): at least 7 mm below the local free surface (surface_height), at "
                "least 10 mm from the inner and from the outer cylinder and at least 5 mm above the bottom, all × "
                "R_o/0.110 m, the paper's window being 'data at the walls and the free surface are not included'",
    "band": "the band (in_band): the interior cells with a finite γ̇ > 0.02 s-1 × f_o/0.01 s-1; every band "
            "measure (|τ|/p, ψ, μ_eff, the viscosity fits, the angles below) uses these cells, and the plateau "
            "onset γ̇_c searches the interior cells",
    "tau_over_p_unmasked": "mean |τ|/p over every cell with γ̇ > 0.02 s-1 × f_o/0.01 s-1 and p > 0, the surface "
                           "layer and the cells at the walls included (the band without the interior mask), to "
                           "show what the mask changes; SE of the mean, " + _SE_CELLS,
    "band_cells_unmasked": "number of the cells of tau_over_p_unmasked",
}
ONSET_DEFINITIONS = {
    f"gamma_dot_c_paper_dev{round(100 * dev)}":
        f"γ̇_c of the plateau onset (PLATEAU_ONSET_DEFINITION) with the criterion {dev:g}: the lowest class edge "
        f"from which every class upward has its median |τ|/p within {dev:.0%} of the plateau, divided by f_o/0.01 "
        "s-1, s-1; NaN where the run has no onset; SE γ̇_c × the bootstrap SE of ln γ̇_c"
    for dev in PLATEAU_CRITERIA}
VISCOSITY_COLUMN_DEFINITIONS = {
    "viscosity_column_slope": "per r column, the least-squares slope of ln(|τ|/γ̇) against ln I over that column's "
                              + _BAND + " with |τ|, I > 0 (at least 3 cells, more than one I), then the median over "
                              "the columns (Fig. 6: 'the solid lines connect data points that are located "
                              "vertically above each other'); SE 1.2533 sd/√n over the columns",
    "viscosity_columns": "number of r columns with a slope in viscosity_column_slope",
    "viscosity_identity": "eq. (6) makes |τ|/γ̇ = (|τ|/p) d0 √ρ p^(1/2) I^(-1) an identity, so the joint fit "
                          "ln(|τ|/γ̇) = c + a ln I + b ln p measures a = −1 + ∂ln(|τ|/p)/∂ln I and b = 1/2 + "
                          "∂ln(|τ|/p)/∂ln p: a = −1 says only that |τ|/p does not change with I at fixed p, and "
                          "the paper's |τ|/γ̇ ∝ p (b = 1) needs |τ|/p ∝ p^(1/2) at fixed I",
}
TILT_DEFINITIONS = {
    "tilt_band_deg": "median over the " + _BAND + " of the shear-plane normal angle θ = arccos(d1/γ̇) of the fields "
                     "(normal γ̂ = (cos θ, 0, sin θ); θ = 0°: a vertical shear plane, 90°: a horizontal one), "
                     "degrees; SE 1.2533 sd/√n, " + _SE_CELLS,
    "tilt_centre_deg": "per usable height z of the bands whose centre r = R_c(z) lies between two interior cells "
                       "of its row, θ interpolated linearly in r at r = R_c(z); the median over those heights, "
                       "degrees; SE 1.2533 sd/√n over the heights",
    "tilt_from_Rc_deg": "at the same heights, the normal angle of the iso-ω line r = R_c(z): for ω = A + B "
                        "erf((r − R_c(z))/W(z)) the gradient at r = R_c is ∝ B (1, −dR_c/dz), so tan θ = −dR_c/dz; "
                        "taken in θ's convention (arccos keeps sin θ ≥ 0) as degrees(arctan2(|dR_c/dz|, sign B)), "
                        "which is degrees(arctan2(−dR_c/dz, 1)) for a band moving inwards with height and B > 0; "
                        "dR_c/dz the central difference of the usable R_c(z) (one-sided next to an unusable "
                        "height); the median over the heights, degrees; SE 1.2533 sd/√n over the heights",
    "tilt_centre_minus_Rc_deg": "the median over the same heights of tilt_centre − tilt_from_Rc at each height, "
                                "degrees (0: the band's centre line is an iso-ω line of the measured strain-rate "
                                "field); SE 1.2533 sd/√n over the heights",
}
SPIN_DEFINITIONS = {
    "spin_gamma_angle_deg": "per " + _BAND[:-1] + " with friction (NaN at μ = 0 or without spin fields), the axis "
                            "angle (0–90°, between two lines) of the mean spin's (r, z) part (spin_r, spin_z) and "
                            "γ̂ = (cos θ, sin θ), the median over the cells, degrees; SE 1.2533 sd/√n, " + _SE_CELLS
                            + ". Grains that spin at half the vorticity of v_φ = r ω(r, z) have (spin_r, spin_z) = "
                            "(−d2, ω + d1), so simple shear predicts arccos(|ω d2|/(γ̇ |spin|)) where d2 ≥ 0 (θ "
                            "then is the direction of ∇ω): 0° only where the rigid rotation ω dominates and θ "
                            "is 90°",
    "spin_gamma_angle_rel_deg": "the same angle with the local rigid rotation removed, (spin_r, spin_z − ω): half "
                                "the vorticity of the shear alone is (−d2, d1), perpendicular to ∇ω ∝ (d1, d2), so "
                                "simple shear predicts 90° (the spin lies in the shear plane, along the vorticity "
                                "axis), while 'parallel to γ̂' (the paper) is 0°",
}
_STRUCTURE_NAMES = {"nu": "ν", "C": "C", "trF": "trF"}
STRUCTURE_DEFINITIONS = {
    **{f"{q}_dz_slope": f"least-squares slope of {s} against z over the {_WINDOW}, m-1 (paper: they 'decrease with "
                        f"height'); SE from the residuals (n − 2 dof), {_SE_CELLS}"
       for q, s in _STRUCTURE_NAMES.items()},
    **{f"{q}_band_contrast": f"mean {s} over the window cells in the band minus the mean over the window cells "
                             f"with a finite γ̇ not in it (paper: 'systematically lower in the shear band'); SE "
                             f"√(s1²/n1 + s2²/n2), {_SE_CELLS}"
       for q, s in _STRUCTURE_NAMES.items()},
    **{f"{q}_window_mean": f"mean {s} over the {_WINDOW}; SE sd/√n, {_SE_CELLS}" for q, s in _STRUCTURE_NAMES.items()},
    "p_trF_spearman": f"Spearman rank correlation of p with trF over the window cells (paper: p increases 'with "
                      f"trF'); {_SE_SPEARMAN}",
    "p_dz_slope": "least-squares slope of p against z over the window cells, Pa m-1 (negative: p increases with "
                  f"depth); SE from the residuals, {_SE_CELLS}",
}
STRESS_DEFINITIONS = {
    "stress_strain_angle_deg": "per " + _BAND[:-1] + ", the axis angle (0–90°) of the shear-stress vector (σ_rφ, "
                               "σ_zφ) and the strain-rate vector (d1, d2) (0°: stress and strain-rate co-linear), "
                               f"the median over the cells, degrees; SE 1.2533 sd/√n, {_SE_CELLS}",
    "stress_strain_angle_rate_spearman": "Spearman rank correlation of that angle with γ̇ over the band cells "
                                         "(negative: more co-linear at larger rates, as the paper says); "
                                         + _SE_SPEARMAN,
    "tau_over_p_p_spearman": f"Spearman rank correlation of |τ|/p with p over the band cells with p > 0; "
                             f"{_SE_SPEARMAN}",
    "tau_over_p_I_spearman": f"Spearman rank correlation of |τ|/p with I over the band cells with p, I > 0; "
                             f"{_SE_SPEARMAN}",
    "tau_over_p_peak_p": f"the band cells' p range cut in {TAU_P_BINS} log-spaced bins; of the bins with at least "
                         f"{MIN_CLASS_CELLS} cells, the centre √(p_lo p_hi) of the one whose median |τ|/p is "
                         "largest, Pa (paper: an increase up to p = 200 Pa, a weak decrease above); NaN with fewer "
                         "than 2 such bins; no SE",
    "tau_over_p_p_variation": "(max − min)/mean of the median |τ|/p of those bins (paper: |τ|/p 'varies slightly "
                              "with the pressure'); no SE",
}
DEPTH_DEFINITIONS = {
    "shift_fraction_half_height": "(R_s − R_c(H/2)) / (R_s − R_c,surface): R_c(H/2) the usable R_c(z) of the bands "
                                  "interpolated linearly at half the measured fill height H (no extrapolation), "
                                  "R_c,surface the usable surface fit; 1: the whole inward shift happens below H/2 "
                                  "(paper: 'takes place deep in the bulk'); NaN where R_s − R_c,surface ≤ 0; SE from "
                                  "the SEs of the two R_c, taken as independent",
    "surface_dip": "mean free-surface height over the r columns with |r − R_c,surface| < W_surface minus the mean over "
                   "the other columns at least 10 mm × R_o/0.110 m from both cylinders, m (negative: the surface is "
                   "lower where the velocity gradient is largest, as the paper says); SE √(Σ se²)/n of "
                   "surface_height_se per group, added in quadrature",
}
#: quantities another stage adds to the bands file; carried per seed, never computed here
BANDS_CARRIED = ("surface_R_c_drift", "surface_W_drift", "stationary")
CARRIED_DEFINITIONS = {
    "surface_R_c_drift": "drift of the surface R_c over the averaging window, m, as the bands file has it (with its "
                         "SE); NaN if the bands file has none",
    "surface_W_drift": "drift of the surface W over the averaging window, m, as the bands file has it (with its "
                       "SE); NaN if the bands file has none",
    "stationary": "the bands file's stationarity flag (1: stationary), value only; NaN if the bands file has none",
}
#: name -> one sentence saying what is computed (for the report to quote)
MEASURE_DEFINITIONS: dict[str, str] = {
    **SELECTION_DEFINITIONS, **ONSET_DEFINITIONS, **VISCOSITY_COLUMN_DEFINITIONS, **TILT_DEFINITIONS,
    **SPIN_DEFINITIONS, **STRUCTURE_DEFINITIONS, **STRESS_DEFINITIONS, **DEPTH_DEFINITIONS, **CARRIED_DEFINITIONS,
}

NAN2 = (math.nan, math.nan)


def linear_fit(x, y) -> tuple[float, float, int]:
    """Least-squares slope of y against x over finite pairs: (slope, SE from the residuals with n − 2 dof, n);
    NaN if n < 3 or x is constant."""
    x, y = np.asarray(x, float).ravel(), np.asarray(y, float).ravel()
    ok = np.isfinite(x) & np.isfinite(y)
    x, y, n = x[ok], y[ok], int(ok.sum())
    if n < 3 or np.ptp(x) <= 0:
        return math.nan, math.nan, n
    dx = x - x.mean()
    sxx = float(np.sum(dx * dx))
    slope = float(np.sum(dx * (y - y.mean())) / sxx)
    resid = y - y.mean() - slope * dx
    return slope, math.sqrt(float(np.sum(resid ** 2)) / (n - 2) / sxx), n


def spearman(x, y) -> tuple[float, float, int]:
    """Spearman rank correlation of finite pairs: (rho, SE (1 - rho^2) sqrt(1.06/(n - 3)), n); NaN if n < 4 or
    either variable is constant."""
    from scipy.stats import spearmanr  # here: scipy.stats costs the jobs that never call this ~0.5 s of imports

    x, y = np.asarray(x, float).ravel(), np.asarray(y, float).ravel()
    ok = np.isfinite(x) & np.isfinite(y)
    n = int(ok.sum())
    if n < 4 or np.ptp(x[ok]) <= 0 or np.ptp(y[ok]) <= 0:
        return math.nan, math.nan, n
    rho = float(spearmanr(x[ok], y[ok])[0])
    return rho, (1.0 - rho * rho) * math.sqrt(1.06 / (n - 3)), n


def axis_angle_deg(a_r, a_z, b_r, b_z) -> np.ndarray:
    """Angle between the lines of the vectors (a_r, a_z) and (b_r, b_z), degrees in [0, 90] (the sign of either
    vector does not matter); NaN where either is zero or not finite."""
    a_r, a_z, b_r, b_z = (np.asarray(v, float) for v in (a_r, a_z, b_r, b_z))
    na, nb = np.hypot(a_r, a_z), np.hypot(b_r, b_z)
    ok = np.isfinite(na) & np.isfinite(nb) & (na > 0) & (nb > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = np.abs(a_r * b_r + a_z * b_z) / np.where(ok, na * nb, 1.0)
    return np.where(ok, np.degrees(np.arccos(np.clip(c, 0.0, 1.0))), np.nan)


def _contrast(inside, outside) -> tuple[float, float]:
    """mean(inside) - mean(outside) over finite values, SE sqrt(s1^2/n1 + s2^2/n2) (NaN unless both n >= 2)."""
    m1, s1, _ = _mean_se(inside)
    m2, s2, _ = _mean_se(outside)
    return m1 - m2, math.hypot(s1, s2)


# --- the band without the mask; the onset per criterion; the viscosity per column

def unmasked_measures(fields: xr.Dataset) -> dict[str, tuple[float, float]]:
    """tau_over_p_unmasked, band_cells_unmasked: ``band_friction`` without the interior mask (SELECTION_DEFINITIONS)."""
    bf = band_friction(fields, interior=False)
    return {"tau_over_p_unmasked": (bf.tau_over_p, bf.tau_over_p_se), "band_cells_unmasked": (bf.n_cells, math.nan)}


def plateau_onsets(fields: xr.Dataset) -> dict[float, PlateauOnset]:
    """The plateau onset of the fields per criterion of PLATEAU_CRITERIA and PLATEAU_DEVIATION (deviation ->
    ``plateau_onset``)."""
    return {dev: plateau_onset(fields, deviation=dev) for dev in sorted({*PLATEAU_CRITERIA, PLATEAU_DEVIATION})}


def onset_measures(onsets: dict[float, PlateauOnset]) -> dict[str, tuple[float, float]]:
    """gamma_dot_c_paper_dev<100 x deviation> (s-1, paper units) and its SE of each onset of ``plateau_onsets``."""
    return {f"gamma_dot_c_paper_dev{round(100 * dev)}": (po.gamma_dot_c_paper, po.gamma_dot_c_paper * po.se_log)
            for dev, po in onsets.items() if dev in PLATEAU_CRITERIA}


def viscosity_column_slope(fields: xr.Dataset, gamma_dot_min: float | None = None) -> tuple[float, float, int]:
    """Median over the r columns of the slope of ln(|tau|/gamma_dot) against ln I over each column's band cells
    (>= 3 cells, more than one I): (median, SE 1.2533 sd/sqrt(n_columns), n_columns); VISCOSITY_COLUMN_DEFINITIONS."""
    gd, tau, I = cell_values(fields, "gamma_dot"), cell_values(fields, "tau"), cell_values(fields, "I")
    with np.errstate(invalid="ignore"):
        sel = in_band(fields, gamma_dot_min) & (tau > 0) & (I > 0) & (gd > 0)
    slopes = []
    for i in range(sel.shape[0]):
        col = sel[i]
        if col.sum() < 3:
            continue
        lx, ly = np.log(I[i, col]), np.log(tau[i, col] / gd[i, col])
        if np.ptp(lx) > 0:
            slopes.append(float(np.polyfit(lx, ly, 1)[0]))
    m, se = _median_se(slopes)
    return m, se, len(slopes)


def viscosity_column_measures(fields: xr.Dataset) -> dict[str, tuple[float, float]]:
    """viscosity_column_slope (± SE) and viscosity_columns (``viscosity_column_slope``)."""
    m, se, n = viscosity_column_slope(fields)
    return {"viscosity_column_slope": (m, se), "viscosity_columns": (float(n), math.nan)}


# --- the tilt of the shear planes

def usable_profile(bands: xr.Dataset, name: str) -> np.ndarray:
    """Profile ``name`` (dim z) of the bands where the fit at that height is usable, NaN elsewhere (all NaN if
    absent)."""
    if name not in bands:
        return np.full(bands.sizes.get("z", 0), np.nan)
    v = np.asarray(bands[name].values, float)
    usable = np.asarray(bands["usable"].values).astype(bool) if "usable" in bands else np.ones(v.shape, bool)
    return np.where(usable & np.isfinite(v), v, np.nan)


def band_centre_tilt(fields: xr.Dataset, bands: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per usable height of the bands whose centre r = R_c(z) lies between two interior cells of the fields' row z
    with a finite theta: (z in m, theta at r = R_c(z) by linear interpolation in r, the iso-omega normal angle
    degrees(arctan2(|dR_c/dz|, sign B))), both angles in degrees; TILT_DEFINITIONS."""
    from .continuum import nan_gradient  # here: its scipy.ndimage costs the importers that never call this 0.25 s

    empty = (np.zeros(0), np.zeros(0), np.zeros(0))
    if bands is None or "R_c" not in bands or "z" not in bands.coords:
        return empty
    zb = np.asarray(bands["z"].values, float)
    R_c, B = usable_profile(bands, "R_c"), usable_profile(bands, "B")
    dRdz = nan_gradient(R_c, zb, axis=0) if zb.size >= 2 else np.full(zb.shape, np.nan)
    r, zf = fields["r"].values.astype(float), fields["z"].values.astype(float)
    theta, interior = np.degrees(cell_values(fields, "theta")), interior_mask(fields)
    out = []
    for j in range(zb.size):
        if not (np.isfinite(R_c[j]) and np.isfinite(dRdz[j])):
            continue
        k = int(np.argmin(np.abs(zf - zb[j]))) if zf.size else -1
        i = int(np.searchsorted(r, R_c[j])) - 1
        if k < 0 or not np.isclose(zf[k], zb[j], rtol=1e-9, atol=1e-12) or not 0 <= i < r.size - 1:
            continue
        pair = theta[i:i + 2, k]
        if not (interior[i, k] and interior[i + 1, k] and np.isfinite(pair).all()):
            continue
        t = (R_c[j] - r[i]) / (r[i + 1] - r[i])
        sign = np.sign(B[j]) if np.isfinite(B[j]) and B[j] != 0 else 1.0
        out.append((zb[j], (1 - t) * pair[0] + t * pair[1], math.degrees(math.atan2(abs(dRdz[j]), sign))))
    if not out:
        return empty
    z, centre, from_rc = (np.array(c) for c in zip(*out, strict=True))
    return z, centre, from_rc


def tilt_measures(fields: xr.Dataset, bands: xr.Dataset | None) -> dict[str, tuple[float, float]]:
    """tilt_band_deg, tilt_centre_deg, tilt_from_Rc_deg, tilt_centre_minus_Rc_deg (degrees; TILT_DEFINITIONS)."""
    theta = cell_values(fields, "theta")
    out = {"tilt_band_deg": _median_se(np.degrees(theta[in_band(fields)]))}
    _, centre, from_rc = band_centre_tilt(fields, bands)
    out.update(tilt_centre_deg=_median_se(centre), tilt_from_Rc_deg=_median_se(from_rc),
               tilt_centre_minus_Rc_deg=_median_se(centre - from_rc))
    return out


# --- the particle spin

def spin_measures(fields: xr.Dataset) -> dict[str, tuple[float, float]]:
    """spin_gamma_angle_deg and spin_gamma_angle_rel_deg (degrees; SPIN_DEFINITIONS); NaN at mu = 0 or without
    spin_r and spin_z."""
    mu = mu_of(fields)
    if "spin_r" not in fields or "spin_z" not in fields or (np.isfinite(mu) and not mu > 0):
        return {"spin_gamma_angle_deg": NAN2, "spin_gamma_angle_rel_deg": NAN2}
    theta, band = cell_values(fields, "theta"), in_band(fields)
    s_r, s_z, omega = cell_values(fields, "spin_r"), cell_values(fields, "spin_z"), cell_values(fields, "omega")
    n_r, n_z = np.cos(theta), np.sin(theta)
    return {"spin_gamma_angle_deg": _median_se(axis_angle_deg(s_r, s_z, n_r, n_z)[band]),
            "spin_gamma_angle_rel_deg": _median_se(axis_angle_deg(s_r, s_z - omega, n_r, n_z)[band])}


# --- density, coordination, fabric and pressure in the window

def structure_measures(fields: xr.Dataset) -> dict[str, tuple[float, float]]:
    """<q>_dz_slope, <q>_band_contrast, <q>_window_mean for q = nu, C, trF; p_trF_spearman, p_dz_slope
    (STRUCTURE_DEFINITIONS)."""
    window, band = window_mask(fields), in_band(fields)
    gd = cell_values(fields, "gamma_dot")
    z = np.broadcast_to(fields["z"].values.astype(float)[None, :], window.shape)
    out = {}
    for q in _STRUCTURE_NAMES:
        v = cell_values(fields, q)
        sel = window & np.isfinite(v)
        slope, se, _ = linear_fit(z[sel], v[sel])
        m, m_se, _ = _mean_se(v[sel])
        out[f"{q}_dz_slope"] = (slope, se)
        out[f"{q}_band_contrast"] = _contrast(v[sel & band], v[sel & ~band & np.isfinite(gd)])
        out[f"{q}_window_mean"] = (m, m_se)
    p, trF = cell_values(fields, "p"), cell_values(fields, "trF")
    rho, rho_se, _ = spearman(p[window], trF[window])
    slope, se, _ = linear_fit(z[window], p[window])
    out.update(p_trF_spearman=(rho, rho_se), p_dz_slope=(slope, se))
    return out


# --- stress against strain rate, |tau|/p against p and I in the band

def peak_over_p(p, ratio, bins: int = TAU_P_BINS, min_cells: int = MIN_CLASS_CELLS) -> tuple[float, float, int]:
    """(p at the largest bin median of ``ratio``, (max - min)/mean of the bin medians, number of bins used) over
    ``bins`` log-spaced bins of p spanning the finite cells with p > 0, bins with >= ``min_cells`` cells;
    the bin's p is its geometric centre; NaN with fewer than 2 bins used."""
    p, ratio = np.asarray(p, float).ravel(), np.asarray(ratio, float).ravel()
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(p) & (p > 0) & np.isfinite(ratio)
    p, ratio = p[ok], ratio[ok]
    if p.size < 2 * min_cells or not p.max() > p.min():
        return math.nan, math.nan, 0
    edges = np.geomspace(p.min(), p.max(), bins + 1)
    idx = np.clip(np.searchsorted(edges, p, side="right") - 1, 0, bins - 1)
    med, centre = [], []
    for b in range(bins):
        sel = idx == b
        if sel.sum() >= min_cells:
            med.append(float(np.median(ratio[sel])))
            centre.append(math.sqrt(edges[b] * edges[b + 1]))
    if len(med) < 2:
        return math.nan, math.nan, len(med)
    med = np.array(med)
    mean = float(med.mean())
    return centre[int(np.argmax(med))], (float(med.max() - med.min()) / mean if mean != 0 else math.nan), len(med)


def stress_measures(fields: xr.Dataset) -> dict[str, tuple[float, float]]:
    """stress_strain_angle_deg, stress_strain_angle_rate_spearman, tau_over_p_p_spearman, tau_over_p_I_spearman,
    tau_over_p_peak_p (Pa), tau_over_p_p_variation (STRESS_DEFINITIONS), over the band cells."""
    band = in_band(fields)
    gd = cell_values(fields, "gamma_dot")
    angle = axis_angle_deg(cell_values(fields, "sigma_rphi"), cell_values(fields, "sigma_zphi"),
                           cell_values(fields, "d1"), cell_values(fields, "d2"))
    rho_a, rho_a_se, _ = spearman(angle[band], gd[band])
    p, tau, I = cell_values(fields, "p"), cell_values(fields, "tau"), cell_values(fields, "I")
    with np.errstate(invalid="ignore"):
        sel = band & (p > 0) & np.isfinite(tau)
        ratio = np.where(sel, tau / np.where(sel, p, 1.0), np.nan)
        rho_p, rho_p_se, _ = spearman(p[sel], ratio[sel])
        sel_I = sel & (I > 0)
        rho_I, rho_I_se, _ = spearman(I[sel_I], ratio[sel_I])
    peak, variation, _ = peak_over_p(p[sel], ratio[sel])
    return {"stress_strain_angle_deg": _median_se(angle[band]),
            "stress_strain_angle_rate_spearman": (rho_a, rho_a_se),
            "tau_over_p_p_spearman": (rho_p, rho_p_se), "tau_over_p_I_spearman": (rho_I, rho_I_se),
            "tau_over_p_peak_p": (peak, math.nan), "tau_over_p_p_variation": (variation, math.nan)}


# --- the band's shift in depth and the surface dip

def _attr(name: str, *datasets) -> float:
    for ds in datasets:
        if ds is not None and name in ds.attrs:
            return float(ds.attrs[name])
    return math.nan


def _surface_fit(bands: xr.Dataset | None, name: str) -> tuple[float, float]:
    """(value, SE) of the bands' surface_<name> if the surface fit is usable, else NaN."""
    if bands is None or not int(bands.get("surface_usable", 0)) or f"surface_{name}" not in bands:
        return NAN2
    se = float(bands[f"surface_{name}_se"]) if f"surface_{name}_se" in bands else math.nan
    return float(bands[f"surface_{name}"]), se


def shift_fraction_half_height(bands: xr.Dataset, fields: xr.Dataset | None = None) -> tuple[float, float]:
    """(R_s - R_c(H/2)) / (R_s - R_c,surface) and its SE (DEPTH_DEFINITIONS), H from ``measured_height``."""
    H, _ = measured_height(fields, bands)
    R_s = _attr("R_s", bands, fields)
    R_cs, R_cs_se = _surface_fit(bands, "R_c")
    shift = R_s - R_cs
    if not (np.isfinite(H) and shift > 0) or "z" not in bands.coords:
        return NAN2
    z = np.asarray(bands["z"].values, float)
    R_c, R_c_se = usable_profile(bands, "R_c"), usable_profile(bands, "R_c_se")
    ok = np.isfinite(R_c)
    z_half = HALF_HEIGHT * H
    if not ok.any() or not z[ok].min() <= z_half <= z[ok].max():
        return NAN2
    frac = (R_s - float(np.interp(z_half, z[ok], R_c[ok]))) / shift
    se_half = float(np.interp(z_half, z[ok], R_c_se[ok])) if np.isfinite(R_c_se[ok]).all() else math.nan
    return frac, math.sqrt(se_half ** 2 + (frac * R_cs_se) ** 2) / shift


def surface_dip(fields: xr.Dataset, bands: xr.Dataset | None) -> tuple[float, float]:
    """Mean surface height within W_surface of R_c,surface minus the mean over the other r at least 10 mm x
    R_o/0.110 m from both cylinders, m, and its SE (DEPTH_DEFINITIONS); NaN without a usable surface fit."""
    R_c, _ = _surface_fit(bands, "R_c")
    W, _ = _surface_fit(bands, "W")
    if "surface_height" not in fields or not (np.isfinite(R_c) and np.isfinite(W)):
        return NAN2
    s = paper_scale(fields)
    r = fields["r"].values.astype(float)
    h = np.asarray(fields["surface_height"].values, float)
    h_se = (np.asarray(fields["surface_height_se"].values, float) if "surface_height_se" in fields
            else np.full(h.shape, np.nan))
    R_i, R_o = float(fields.attrs.get("R_i", 0.0)), float(fields.attrs.get("R_o", PAPER_R_O * s))
    near = (np.abs(r - R_c) < abs(W)) & np.isfinite(h)
    away = ~near & np.isfinite(h) & (r >= R_i + PAPER_WALL_GAP * s) & (r <= R_o - PAPER_WALL_GAP * s)
    if not (near.any() and away.any()):
        return NAN2
    group_se = [math.sqrt(float(np.sum(h_se[g] ** 2))) / int(g.sum()) for g in (near, away)]
    return float(h[near].mean() - h[away].mean()), math.hypot(*group_se)


def depth_measures(fields: xr.Dataset | None, bands: xr.Dataset) -> dict[str, tuple[float, float]]:
    """shift_fraction_half_height and surface_dip (m; NaN without fields) (DEPTH_DEFINITIONS)."""
    return {"shift_fraction_half_height": shift_fraction_half_height(bands, fields),
            "surface_dip": surface_dip(fields, bands) if fields is not None else NAN2}


def carried_from_bands(bands: xr.Dataset) -> dict[str, tuple[float, float]]:
    """The BANDS_CARRIED quantities as the bands file has them (value, ``<name>_se`` where present; the flag
    ``stationary`` without SE); NaN where the file has none."""
    out = {}
    for name in BANDS_CARRIED:
        v = float(bands[name]) if name in bands else math.nan
        se = float(bands[name + "_se"]) if name != "stationary" and name + "_se" in bands else math.nan
        out[name] = (v, se)
    return out
