"""The paper's further claims, measured per run from ringshear's fields and bands: one group of measures each.

Contract: every group returns name -> (value, within-run SE; NaN where none can be had), the names of the rows of
``analysis.schema.ENSEMBLE_SCALARS``: ``unmasked_measures``, ``onset_measures`` (of ``plateau_onsets``, one
criterion each), ``viscosity_column_measures``, ``tilt_measures``, ``spin_measures``, ``structure_measures``,
``stress_measures``, ``depth_measures`` and ``carried_from_bands``. ``MEASURE_DEFINITIONS`` says in one sentence
what each computes (for the report to quote). The cells are those of the selections of
:mod:`analysis.paper_measures` (``interior_mask``, ``window_mask``, the band ``in_band``), and the groups build on
its measures (``band_friction``, ``plateau_onset``, ``measured_height``); it imports nothing from here. Helpers:
``linear_fit``, ``spearman``, ``axis_angle_deg`` (the figures' too), ``peak_over_p``, ``usable_profile``,
``band_centre_tilt``. "Cells taken as independent": the SEs over cells ignore the correlation of neighbouring
cells (the coarse-graining), so they are lower bounds; the across-seed SE of the ensemble is the honest one. Units
SI, angles in degrees.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .files import cell_values, mu_of
from .paper import PAPER_R_O, PAPER_WALL_GAP, paper_scale
from .paper_measures import (MIN_CLASS_CELLS, PLATEAU_DEVIATION, PlateauOnset, _mean_se, _median_se, band_friction,
                             in_band, interior_mask, measured_height, plateau_onset, window_mask)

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
