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

The paper's further claims, measured per run on these selections, are in :mod:`analysis.claim_measures` (which
imports from here, never the other way). Units SI, angles in degrees.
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
    "joint least squares ln(|τ|/γ̇) = c + a ln I + b ln p over the band cells (in_band: γ̇ > 0.02 s-1 × f_o/0.01 "
    "s-1 in the interior; |τ|, I, p > 0); a is the exponent of I at fixed p, SE from the residual variance "
    "(n − 3 dof); the one-variable "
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
