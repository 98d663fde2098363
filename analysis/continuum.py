"""Continuum laws of the paper, evaluated on coarse-grained (r, z) grids.

Contract: small pure functions of grid arrays (shape (nr, nz), axis 0 = r,
axis 1 = z) that return arrays of the same shape; undefined values are NaN,
never inf. Equation numbers refer to S. Luding, "The effect of friction on
wide shear bands".
"""
from __future__ import annotations

import numpy as np
from scipy.ndimage import convolve1d

BINOMIAL = np.array([0.25, 0.5, 0.25])


def smooth_weighted(field: np.ndarray, weight: np.ndarray, passes: int = 1, axes=(0, 1)) -> np.ndarray:
    """NaN-aware weighted binomial (1-2-1)/4 smoothing along ``axes``, ``passes`` times.

    Each pass replaces q by conv(w q)/conv(w) along each axis, with zero padding,
    so empty/NaN cells and the grid edges renormalise instead of biasing. A
    uniform field stays exactly uniform. Cells that were NaN stay NaN.
    """
    good = np.isfinite(field) & np.isfinite(weight) & (weight > 0)
    w = np.where(good, weight, 0.0)
    q = np.where(good, field, 0.0)
    for _ in range(passes):
        for axis in axes:
            num = convolve1d(w * q, BINOMIAL, axis=axis, mode="constant")
            den = convolve1d(w, BINOMIAL, axis=axis, mode="constant")
            q = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
            w = den
    return np.where(good, q, np.nan)


def nan_gradient(q: np.ndarray, x: np.ndarray, axis: int) -> np.ndarray:
    """dq/dx along ``axis``: central difference where both neighbours are finite, one-sided
    where only one is (grid edges, next to empty cells), NaN where neither is."""
    q = np.moveaxis(q, axis, 0)
    out = np.full(q.shape, np.nan)
    if q.shape[0] < 2:
        return np.moveaxis(np.where(np.isfinite(q), 0.0, np.nan), 0, axis)
    xs = np.asarray(x, dtype=float).reshape((-1,) + (1,) * (q.ndim - 1))
    fwd = np.full(q.shape, np.nan)
    bwd = np.full(q.shape, np.nan)
    fwd[:-1] = (q[1:] - q[:-1]) / (xs[1:] - xs[:-1])
    bwd[1:] = fwd[:-1]
    cen = np.full(q.shape, np.nan)
    cen[1:-1] = (q[2:] - q[:-2]) / (xs[2:] - xs[:-2])
    out = np.where(np.isfinite(cen), cen, np.where(np.isfinite(fwd), fwd, bwd))
    out = np.where(np.isfinite(q), out, np.nan)
    return np.moveaxis(out, 0, axis)


def strain_rate(omega: np.ndarray, r: np.ndarray, z: np.ndarray, weight: np.ndarray,
                passes: int = 1, zero_tol: float = 1e-10):
    """Strain rate of eq. (3), the tensor norm (half the engineering rate).

    γ̇ = ½ sqrt((∂_r v_φ − v_φ/r)² + (∂_z v_φ)²) with v_φ = ω r, i.e.
    d1 = ½ r ∂_r ω, d2 = ½ r ∂_z ω, γ̇ = sqrt(d1² + d2²) = (r/2)|∇ω|.
    Derivatives are Sobel-type: ∂_r ω is the second-order central difference in
    r of ω smoothed *across* r (``passes`` mass-weighted 1-2-1 passes in z), and
    ∂_z ω the central difference in z of ω smoothed in r. Noise is averaged
    without the smoothing flattening the profile along the derivative (bias
    only h²/6 ∂³ω). One-sided differences at the grid edges and next to empty (NaN) cells.
    θ = arccos(d1/γ̇) is the angle of the shear-plane normal (cos θ, 0, sin θ).
    Cells with γ̇ ≤ zero_tol·max|ω| are set to γ̇ = 0 exactly (solid-body
    rotation, up to rounding); θ is NaN there.

    Returns (gamma_dot, d1, d2, theta, is_zero), all in s-1 except theta (rad).
    """
    om = np.where(np.isfinite(weight), omega, np.nan)
    dom_r = nan_gradient(smooth_weighted(om, weight, passes, axes=(1,)), r, axis=0)
    dom_z = nan_gradient(smooth_weighted(om, weight, passes, axes=(0,)), z, axis=1)
    d1 = 0.5 * r[:, None] * dom_r
    d2 = 0.5 * r[:, None] * dom_z
    gd = np.hypot(d1, d2)
    scale = np.nanmax(np.abs(om)) if np.any(np.isfinite(om)) else 0.0
    tol = zero_tol * max(scale, 1e-300)
    is_zero = np.isfinite(gd) & (gd <= tol)
    gd = np.where(is_zero, 0.0, gd)
    with np.errstate(invalid="ignore", divide="ignore"):
        theta = np.where(gd > 0, np.arccos(np.clip(d1 / np.where(gd > 0, gd, 1.0), -1.0, 1.0)), np.nan)
    return gd, d1, d2, theta, is_zero


def pressure(s_rr: np.ndarray, s_pp: np.ndarray, s_zz: np.ndarray) -> np.ndarray:
    """p = tr σ / 3 (compressive positive)."""
    return (s_rr + s_pp + s_zz) / 3.0


def shear_stress(s_rphi: np.ndarray, s_zphi: np.ndarray) -> np.ndarray:
    """|τ| = sqrt(σ_rφ² + σ_zφ²), eq. (5)."""
    return np.hypot(s_rphi, s_zphi)


def inertial_number(gamma_dot: np.ndarray, p: np.ndarray, d0: float, density: float) -> np.ndarray:
    """I = γ̇ d0 sqrt(ρ/p), eq. (6); NaN where p ≤ 0 or γ̇ is undefined."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(p > 0, gamma_dot * d0 * np.sqrt(density / np.where(p > 0, p, 1.0)), np.nan)


def safe_ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """num/den where den > 0, NaN elsewhere (never inf)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)


def free_surface(nu: np.ndarray, z: np.ndarray, fraction: float = 0.5):
    """Free-surface height per r column, where ν falls to ``fraction`` of the bulk value.

    Bulk value ν_b(r) = median of ν(r, z) over the cells of the column with
    ν ≥ ½ max_z ν (the plateau). The surface is the top-most crossing: k = the
    highest cell with ν ≥ fraction·ν_b, and h = z_k + (ν_k − fν_b)/(ν_k − ν_{k+1}) Δz,
    linear interpolation to the cell above. Returns (height, k) with height NaN
    and k = −1 where the column is empty or the crossing lies above the grid.
    """
    nr, nz = nu.shape
    height = np.full(nr, np.nan)
    top = np.full(nr, -1, dtype=int)
    for i in range(nr):
        col = np.where(np.isfinite(nu[i]), nu[i], 0.0)
        if col.max() <= 0:
            continue
        bulk = np.median(col[col >= 0.5 * col.max()])
        level = fraction * bulk
        k = int(np.flatnonzero(col >= level)[-1])
        if k >= nz - 1:
            continue
        top[i] = k
        height[i] = z[k] + (col[k] - level) / (col[k] - col[k + 1]) * (z[k + 1] - z[k])
    return height, top
