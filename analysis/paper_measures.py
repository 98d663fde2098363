"""The paper's quantities, measured from ringshear's fields, bands and scaling files.

Contract: small pure functions turn ringshear outputs (``ringshear.fields``,
``ringshear.bands``, ``ringshear.scaling`` datasets) into the quantities the
paper quotes (``paper_window_stats``, ``plateau_onset``, ``band_friction``,
``band_shape``, ``viscosity_exponent``, ``viscosity_pressure_exponent``,
``viscosity_joint``, ``measured_height``), each with a standard error. The paper's values and
the scaling of its window and thresholds to a run are in :mod:`analysis.paper`. "The band" is one
selection everywhere: ``in_band(fields)``, the cells whose strain rate exceeds
``analysis.paper.band_threshold`` (the paper's 0.02 s-1 scaled to the run's driving).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .files import cell_values, fill_height_of, mu_of
from .paper import (PAPER_WALL_GAP, PAPER_WINDOW_DEPTH, PAPER_WINDOW_R,
                    PAPER_WINDOW_Z, band_threshold, fig2_threshold, paper_scale, rate_scale)


def window_mask(fields: xr.Dataset, scale: float | None = None) -> np.ndarray:
    """(r, z) mask of the paper's window 0.03 <= r <= 0.10 m, 0.005 <= z <= 0.030 m, times ``scale``.

    The paper's window ends 7 mm below its free surface ("data at the walls and the free surface are
    not included"). A run with a lower fill height would reach into its dilute surface layer at
    z = 0.030 m, so the top is also kept 7 mm (times ``scale``) below the local free surface
    (``surface_height`` of the fields, where present), and a cell with a larger inner cylinder keeps
    at least 10 mm (times ``scale``) from it, the window's distance from the outer wall.
    """
    s = paper_scale(fields) if scale is None else float(scale)
    r, z = fields["r"].values[:, None], fields["z"].values[None, :]
    # a cell with a larger inner cylinder keeps the paper's distance from it (its window starts 10 mm
    # past its own outer limit's wall gap: r >= 0.03 m is 15 mm from R_i = 0.0147 m, r <= 0.10 m 10 mm from R_o)
    r_lo = max(PAPER_WINDOW_R[0] * s, float(fields.attrs.get("R_i", 0.0)) + PAPER_WALL_GAP * s)
    top = np.full(r.shape, PAPER_WINDOW_Z[1] * s)
    if "surface_height" in fields:
        surface = np.asarray(fields["surface_height"].values, dtype=float)[:, None]
        top = np.where(np.isfinite(surface), np.minimum(top, surface - PAPER_WINDOW_DEPTH * s), top)
    return ((r >= r_lo) & (r <= PAPER_WINDOW_R[1] * s)
            & (z >= PAPER_WINDOW_Z[0] * s) & (z <= top))



def in_band(fields: xr.Dataset, gamma_dot_min: float | None = None) -> np.ndarray:
    """(r, z) mask of the band: cells with a finite gamma_dot above ``gamma_dot_min`` (s-1; default the run's
    ``band_threshold``, the paper's 0.02 s-1 scaled to its driving). The one band selection of every measure."""
    gd = cell_values(fields, "gamma_dot")
    threshold = band_threshold(fields) if gamma_dot_min is None else float(gamma_dot_min)
    with np.errstate(invalid="ignore"):
        return np.isfinite(gd) & (gd > threshold)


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


def band_friction(fields: xr.Dataset, gamma_dot_min: float | None = None) -> BandFriction:
    """|tau|/p, psi = arcsin(|tau|/p) and the fitted mu_eff over the band cells (``in_band``) with p > 0
    (paper: |tau|/p ~ 0.14 and 0.33, psi ~ 8 and 19 degrees, for mu = 0 and 0.4)."""
    gamma_dot_min = band_threshold(fields) if gamma_dot_min is None else float(gamma_dot_min)
    p, tau = cell_values(fields, "p"), cell_values(fields, "tau")
    sel = in_band(fields, gamma_dot_min) & np.isfinite(p) & (p > 0) & np.isfinite(tau)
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
    gd, p, tau = cell_values(fields, "gamma_dot"), cell_values(fields, "p"), cell_values(fields, "tau")
    ok = np.isfinite(gd) & (gd > 0) & np.isfinite(p) & (p > 0) & np.isfinite(tau)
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
