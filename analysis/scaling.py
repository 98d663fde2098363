"""Scaling of the surface shear band with fill height H, for one friction coefficient mu, from seed ensembles.

Contract: ``fit_scaling(ensembles)`` takes the ``ringshear.ensemble`` datasets (or
paths) of several fill heights with the same mu and returns a dataset with
coordinate H, the MEASURED fill height (mean over the seeds of the median
free-surface height; the configured one is ``H_nominal``); ``compute_scaling``
writes it as ``ringshear.scaling``. It never raises on bad data: with fewer than
2 usable heights the fitted numbers are NaN, ``fit_ok = 0`` and ``fit_reason``
says why.

Errors (``ERROR_MODEL_DEFINITION``): each height's surface R_c and W are the
ensemble means; the error every fit and agreement uses is ``R_c_err`` / ``W_err``
= max(across-seed SE, mean within-run SE) (``error_floor_used`` = 1 where the
within-run SE is the larger). ``R_c_se`` stays the across-seed SE alone. Where a
height has one seed only, the within-run SE is all there is, which understates
the scatter (``errors_across_seeds`` = 0 there; the attribute ``error_source``
says which). The scatter of the measured H enters as an effective variance,
sigma^2 = sigma_y^2 + (df/dH sigma_H)^2 (iterated with the fitted parameters).
Fits are weighted least squares with these errors taken as known (absolute);
where the reduced chi-square exceeds 1 the SEs are multiplied by its square root
(Birge ratio), so a scatter larger than the errors widens the intervals. 95 % CI
= ± 1.96 SE.

Laws (Fenistein & van Hecke; paper section 3), x = H/R_s:
  (R_s − R_c)/R_s = x^β, prefactor fixed at 1 (``beta``; experiment β = 5/2); a x^β with a free prefactor a
  for n ≥ 3 (``beta_free``, ``prefactor_free``);
  (R_s − R_c)/R_s = a x^(5/2): the prefactor a with the exponent fixed (a = 1 is the law; ``PREFACTOR_DEFINITION``);
  (R_s − R_c)/R_s = δ + a x^(5/2) for n ≥ 3: the same with a free offset δ (``prefactor_offset_fit``,
  ``offset``; ``PREFACTOR_OFFSET_DEFINITION``), since the band at the bottom does not start at R_s;
  W = c H^α (CI for n ≥ 3; with n = 2 α is exact and its CI NaN).
Leverage: per height the share of the prefactor fit's information, w_i u_i^2 / Σ w u^2 over the used heights
(u = x^(5/2), w the inverse effective variance; ``prefactor_weight``), and of the β fit's (u = d x^β/dβ =
x^β ln x; ``beta_weight``), 0 where unused, with their maxima: a height near 1 carries the fit alone.
Agreement with the experimental law (``AGREEMENT_DEFINITION``): the paper's one minus
the mean relative deviation of the shift (per height ``agreement_term``), over the
heights whose expected shift R_s x^(5/2) exceeds 2 errors of R_c
(``agreement_resolved``); the same over every used height is
``agreement_all_heights``; over the used heights whose expected shift exceeds one
radial bin of the fields (``above_bin``; bin width ``dr`` from the ensembles' r
coordinate, else the keyword ``bin_width``; attribute ``bin_width``) it is
``agreement_above_bin`` with its delta-method SE (``AGREEMENT_ABOVE_BIN_DEFINITION``).
Excluded heights (``used = 0`` with ``reason``): no seed with a usable surface
fit; measured H not finite; H/R_s > ``max_H_over_R_s`` (0.6: the band feels the
inner cylinder); R_c − 2W < R_i; R_c ≥ R_s (no inward shift).
"""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import xarray as xr
from scipy.optimize import OptimizeWarning, curve_fit

from simcore.ncio import provenance_attrs, write_dataset_atomic

from . import ensemble as E
from .files import open_output
from .paper import BETA_EXPERIMENT
from .schema import annotate
from .settings import defaults

#: the fits' settings by default: their schema's (analysis/settings.schema.yaml, section scaling)
MAX_H_OVER_R_S = defaults("scaling")["max_H_over_R_s"]

Z95 = 1.959963984540054
RESOLVE_SE = 2.0
ERROR_MODEL_DEFINITION = (
    "error of R_c (and of W) per height = max(across-seed SE sd/sqrt(n), mean within-run SE of the seeds' fits); "
    "one seed: its within-run SE. A 3-seed SE has 2 degrees of freedom: its 95 % range runs from about 0.16 to "
    "1.9 times the true SE (sqrt(chi2_2/2)), so its weight 1/SE^2 from about 0.27 to 40 times the right one, and a "
    "lucky triple of agreeing seeds can weight one height many times over the others. "
    "The within-run SE is the noise each seed's own fit carries, a floor that no mean of seeds can be trusted to "
    "beat at n = 3. Pooling the variance across heights is wrong here because the seed scatter grows with H")
AGREEMENT_DEFINITION = (
    "agreement = 1 - mean of |(R_s - R_c) - R_s (H/R_s)^(5/2)| / (R_s (H/R_s)^(5/2)) over the used heights whose "
    f"expected shift R_s (H/R_s)^(5/2) exceeds {RESOLVE_SE:g} errors of R_c (R_c_err: max of the across-seed and "
    "the mean within-run SE; within-run where one seed), H the measured fill height: the paper's mean relative "
    "deviation of the band shift from the experimental law, without the heights whose shift the seeds cannot "
    "resolve")
AGREEMENT_ABOVE_BIN_DEFINITION = (
    "agreement_above_bin = 1 - mean of the paper's term |(R_s - R_c) - R_s (H/R_s)^(5/2)| / (R_s (H/R_s)^(5/2)) "
    "over the used heights whose expected shift R_s (H/R_s)^(5/2) exceeds one radial bin of the fields (bin_width "
    "dr); its SE by the delta method, sqrt(sum of (R_c_err/R_s / (H/R_s)^(5/2))^2) / n")
PREFACTOR_DEFINITION = (
    "a of (R_s - R_c)/R_s = a (H/R_s)^(5/2), weighted least squares with the errors R_c_err of R_c and of the "
    "measured H (effective variance), SE inflated by sqrt(chi2_red) where > 1, 95 % CI = a ± 1.96 SE; a = 1 is "
    "the experimental law")
PREFACTOR_OFFSET_DEFINITION = (
    "a and delta of (R_s - R_c)/R_s = delta + a (H/R_s)^(5/2) (n >= 3 heights), weighted least squares with the "
    "errors R_c_err of R_c and of the measured H (effective variance), SEs inflated by sqrt(chi2_red) where > 1, "
    "95 % CI = a ± 1.96 SE: the law's prefactor when the band at the bottom does not start at R_s")


# ----------------------------------------------------------------------------- fits

def fit_prefactor(x, y, sigma_y, sigma_x=None, *, beta: float = BETA_EXPERIMENT, iterations: int = 4):
    """Weighted least squares y = a x^beta (through the origin) along the last axis: (a, SE, chi2_red).

    Vectorised over leading axes (one fit per row); non-finite points are left out. The error of x enters as
    an effective variance sigma^2 = sigma_y^2 + (a beta x^(beta-1) sigma_x)^2, iterated; the SE is inflated by
    sqrt(chi2_red) where chi2_red > 1 (NaN chi2 with one point)."""
    x, y, sy = (np.asarray(v, dtype=float) for v in (x, y, sigma_y))
    sx = np.zeros_like(x) if sigma_x is None else np.nan_to_num(np.asarray(sigma_x, dtype=float))
    x, y, sy, sx = np.broadcast_arrays(x, y, sy, sx)
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(sy) & (sy > 0)
    u = np.where(ok, np.abs(x) ** beta, 0.0)
    yv = np.where(ok, y, 0.0)
    a = np.zeros(x.shape[:-1])
    with np.errstate(invalid="ignore", divide="ignore"):
        for _ in range(max(1, iterations)):
            var = sy ** 2 + (a[..., None] * beta * np.abs(x) ** (beta - 1) * sx) ** 2
            w = np.where(ok, 1.0 / np.where(ok, var, 1.0), 0.0)
            suu = (w * u * u).sum(axis=-1)
            a = (w * u * yv).sum(axis=-1) / suu
        n = ok.sum(axis=-1)
        chi2 = np.where(n >= 2, (w * (yv - a[..., None] * u) ** 2).sum(axis=-1) / np.maximum(n - 1, 1), np.nan)
        se = np.sqrt(1.0 / suu) * np.sqrt(np.maximum(1.0, np.nan_to_num(chi2, nan=1.0)))
    a = np.where(n >= 1, a, np.nan)
    return a, np.where(n >= 1, se, np.nan), chi2


def information_share(sigma, gradient) -> np.ndarray:
    """Share of a one-parameter weighted fit's information per point along the last axis: w_i g_i^2 / sum w g^2,
    w = 1/sigma^2 (sigma the point's total error), g the model's derivative by the parameter; 0 where a point is
    not finite (those left out of the sum), NaN where the total is 0. Sums to 1 over the finite points."""
    sigma, g = np.broadcast_arrays(np.asarray(sigma, dtype=float), np.asarray(gradient, dtype=float))
    ok = np.isfinite(sigma) & (sigma > 0) & np.isfinite(g)
    info = np.where(ok, np.where(ok, g, 0.0) ** 2 / np.where(ok, sigma, 1.0) ** 2, 0.0)
    total = info.sum(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, info / np.where(total > 0, total, 1.0), np.nan)


def prefactor_weights(x, sigma_y, sigma_x=None, *, a: float = 1.0, beta: float = BETA_EXPERIMENT) -> np.ndarray:
    """Per point its share of the information of the prefactor fit y = a x^beta (``fit_prefactor``, fitted a):
    w_i u_i^2 / sum w u^2, u = x^beta, 1/w = sigma_y^2 + (a beta x^(beta-1) sigma_x)^2 (the fit's effective
    variance); 0 where left out. Near 1 for one point: that point alone fixes a."""
    x, sy = np.asarray(x, dtype=float), np.asarray(sigma_y, dtype=float)
    sx = np.zeros_like(x) if sigma_x is None else np.nan_to_num(np.asarray(sigma_x, dtype=float))
    ax = np.abs(x)
    return information_share(np.sqrt(sy ** 2 + (a * beta * ax ** (beta - 1) * sx) ** 2), ax ** beta)


def beta_weights(x, sigma_y, sigma_x=None, *, beta: float = BETA_EXPERIMENT) -> np.ndarray:
    """Per point its share of the information of the exponent fit y = x^beta (prefactor 1, fitted beta):
    w_i g_i^2 / sum w g^2 with g = d x^beta / d beta = x^beta ln x, 1/w = sigma_y^2 + (beta x^(beta-1)
    sigma_x)^2; 0 where left out."""
    x, sy = np.asarray(x, dtype=float), np.asarray(sigma_y, dtype=float)
    sx = np.zeros_like(x) if sigma_x is None else np.nan_to_num(np.asarray(sigma_x, dtype=float))
    ax = np.abs(x)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = ax ** beta * np.log(ax)
    return information_share(np.sqrt(sy ** 2 + (beta * ax ** (beta - 1) * sx) ** 2), g)


def _effective_fit(fn, dfdx, x, y, sy, sx, p0, bounds, iterations: int = 3):
    """curve_fit with absolute errors sigma = sqrt(sy^2 + (dfdx sx)^2) (iterated): (popt, SE, chi2_red); SE
    inflated by sqrt(chi2_red) where > 1; SE NaN without degrees of freedom."""
    popt = np.asarray(p0, dtype=float)
    for _ in range(iterations):
        sigma = np.sqrt(sy ** 2 + (dfdx(x, *popt) * sx) ** 2)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            popt, pcov = curve_fit(fn, x, y, p0=popt, sigma=sigma, absolute_sigma=True, bounds=bounds,
                                   maxfev=20000)
    dof = x.size - popt.size
    chi2 = float(np.sum(((y - fn(x, *popt)) / sigma) ** 2) / dof) if dof >= 1 else math.nan
    se = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(popt.size, math.nan)
    se = se * math.sqrt(max(1.0, chi2)) if np.isfinite(chi2) else np.full(popt.size, math.nan)
    return popt, se, chi2


def _ci(value, se):
    if not (np.isfinite(value) and np.isfinite(se)):
        return math.nan, math.nan
    return value - Z95 * se, value + Z95 * se


def _positive(se, values):
    """Errors usable as weights: non-finite or zero ones get a small floor (1e-6 of the largest value)."""
    se = np.asarray(se, dtype=float)
    floor = 1e-6 * np.nanmax(np.abs(values)) + 1e-300
    return np.where(np.isfinite(se) & (se > floor), se, floor)


# ----------------------------------------------------------------------------- per height

def error_with_floor(se, run_se, across_seeds) -> tuple[np.ndarray, np.ndarray]:
    """(error, floor_used) per height (ERROR_MODEL_DEFINITION): error = max(se, run_se), NaNs ignored (``se``
    the across-seed SE where ``across_seeds``, else already the within-run SE); floor_used (bool) where the
    heights' errors are across seeds and the mean within-run SE is the larger."""
    se, run_se = np.asarray(se, dtype=float), np.asarray(run_se, dtype=float)
    err = np.fmax(se, run_se)
    floor = np.asarray(across_seeds, bool) & np.isfinite(run_se) & ~(se >= run_se)
    return err, floor


def _heights(sets) -> dict[str, np.ndarray]:
    """Per ensemble: measured H and its error, the surface R_c and W with their SEs, and the counts."""
    cols = {k: [] for k in ("H", "H_se", "H_nominal", "R_c", "R_c_se", "R_c_sd", "R_c_run_se", "W", "W_se", "W_sd",
                            "W_run_se", "n_seeds", "errors_across_seeds")}
    for ens in sets:
        H, R_c, W = E.stat(ens, "H_measured"), E.stat(ens, "surface_R_c"), E.stat(ens, "surface_W")
        for key, value in (("H", H.mean), ("H_se", H.se), ("H_nominal", float(ens.attrs.get("fill_height", math.nan))),
                           ("R_c", R_c.mean), ("R_c_se", R_c.se), ("R_c_sd", R_c.sd), ("R_c_run_se", R_c.run_se),
                           ("W", W.mean), ("W_se", W.se), ("W_sd", W.sd), ("W_run_se", W.run_se),
                           ("n_seeds", R_c.n), ("errors_across_seeds", int(R_c.across_seeds))):
            cols[key].append(value)
    return {k: np.array(v) for k, v in cols.items()}


def _exclusions(h: dict, x, R_s: float, R_i: float, max_H_over_R_s: float) -> list[str]:
    """Per height why it is left out of the fits ("" where used)."""
    reasons = []
    for i, (Hi, R_c, W) in enumerate(zip(h["H"], h["R_c"], h["W"], strict=True)):
        why = []
        if h["n_seeds"][i] < 1:
            why.append("no seed with a usable surface fit")
        if not np.isfinite(Hi):
            why.append("measured H not finite")
        elif x[i] > max_H_over_R_s:
            why.append(f"H/R_s = {x[i]:.3g} > {max_H_over_R_s}")
        if np.isfinite(R_c) and R_c - 2 * W < R_i:
            why.append(f"R_c - 2W = {R_c - 2 * W:.4g} m < R_i = {R_i:.4g} m")
        if np.isfinite(R_c) and R_c >= R_s:
            why.append("R_c >= R_s: no inward shift")
        if not np.isfinite(R_c) and h["n_seeds"][i] >= 1:
            why.append("R_c not finite")
        reasons.append("; ".join(why))
    return reasons


def radial_bin_width(sets, bin_width: float | None = None) -> tuple[float, str]:
    """(dr in m, where it came from): the median spacing of the ensembles' r coordinate where they have one,
    else ``bin_width``, else NaN."""
    steps = [np.diff(np.sort(s["r"].values)) for s in sets if "r" in s.coords and s.sizes.get("r", 0) >= 2]
    steps = np.concatenate(steps) if steps else np.zeros(0)
    steps = steps[np.isfinite(steps) & (steps > 0)]
    if steps.size:
        return float(np.median(steps)), "median spacing of the ensembles' r coordinate"
    if bin_width is not None and np.isfinite(bin_width) and bin_width > 0:
        return float(bin_width), "keyword bin_width (the ensembles have no r coordinate)"
    return math.nan, "unknown: the ensembles have no r coordinate and no bin_width was given"


# ----------------------------------------------------------------------------- the fits of the law

_NAN_RESULTS = ("beta", "beta_se", "beta_ci_low", "beta_ci_high", "beta_chi2_red", "beta_free", "beta_free_se",
                "beta_free_ci_low", "beta_free_ci_high", "prefactor_free", "prefactor_free_se", "prefactor",
                "prefactor_se", "prefactor_ci_low", "prefactor_ci_high", "prefactor_chi2_red",
                "prefactor_offset_fit", "prefactor_offset_fit_se", "prefactor_offset_fit_ci_low",
                "prefactor_offset_fit_ci_high", "offset", "offset_se", "offset_chi2_red", "prefactor_weight_max",
                "beta_weight_max", "alpha", "alpha_se", "alpha_ci_low", "alpha_ci_high", "alpha_chi2_red",
                "W_prefactor", "agreement", "agreement_all_heights", "agreement_above_bin", "agreement_above_bin_se")


def _shift_fits(xs, ys, sy, sx) -> tuple[dict, np.ndarray, np.ndarray]:
    """The fits of the shift y = (R_s - R_c)/R_s against x = H/R_s over the used heights (errors sy, sx):
    (results, prefactor_weight, beta_weight) (see the module contract)."""
    res = {}
    (beta,), (beta_se,), chi2 = _effective_fit(lambda q, b: q ** b, lambda q, b: b * q ** (b - 1), xs, ys, sy,
                                               sx, [BETA_EXPERIMENT], ([0.0], [20.0]))
    res.update(beta=beta, beta_se=beta_se, beta_chi2_red=chi2)
    res["beta_ci_low"], res["beta_ci_high"] = _ci(beta, beta_se)
    a, a_se, a_chi2 = (float(v) for v in fit_prefactor(xs, ys, sy, sx))
    res.update(prefactor=a, prefactor_se=a_se, prefactor_chi2_red=a_chi2)
    res["prefactor_ci_low"], res["prefactor_ci_high"] = _ci(a, a_se)
    w_a, w_b = prefactor_weights(xs, sy, sx, a=a), beta_weights(xs, sy, sx, beta=beta)
    res.update(prefactor_weight_max=float(np.nanmax(w_a)) if np.isfinite(w_a).any() else math.nan,
               beta_weight_max=float(np.nanmax(w_b)) if np.isfinite(w_b).any() else math.nan)
    if xs.size >= 3:
        (af, bf), (af_se, bf_se), _ = _effective_fit(lambda q, a, b: a * q ** b,
                                                     lambda q, a, b: a * b * q ** (b - 1), xs, ys, sy, sx,
                                                     [1.0, beta], ([0.0, 0.0], [np.inf, 20.0]))
        res.update(beta_free=bf, beta_free_se=bf_se, prefactor_free=af, prefactor_free_se=af_se)
        res["beta_free_ci_low"], res["beta_free_ci_high"] = _ci(bf, bf_se)
        k = BETA_EXPERIMENT
        (d, ao), (d_se, ao_se), o_chi2 = _effective_fit(lambda q, d, a: d + a * q ** k,
                                                        lambda q, d, a: a * k * q ** (k - 1), xs, ys, sy, sx,
                                                        [0.0, a], (-np.inf, np.inf))
        res.update(prefactor_offset_fit=ao, prefactor_offset_fit_se=ao_se, offset=d, offset_se=d_se,
                   offset_chi2_red=o_chi2)
        res["prefactor_offset_fit_ci_low"], res["prefactor_offset_fit_ci_high"] = _ci(ao, ao_se)
    return res, w_a, w_b


def _width_fit(Hu, Wu, sW, sH) -> dict:
    """W = c H^alpha over the used heights (errors sW of W, sH of H)."""
    slope, icpt = np.polyfit(np.log(Hu), np.log(Wu), 1)
    (c, alpha), (_, alpha_se), chi2 = _effective_fit(
        lambda q, c, a: c * q ** a, lambda q, c, a: c * a * q ** (a - 1), Hu, Wu, _positive(sW, Wu), sH,
        [math.exp(icpt), slope], ([0.0, -10.0], [np.inf, 10.0]))
    alpha_se = alpha_se if Hu.size >= 3 else math.nan
    lo, hi = _ci(alpha, alpha_se)
    return dict(alpha=alpha, W_prefactor=c, alpha_se=alpha_se, alpha_chi2_red=chi2, alpha_ci_low=lo, alpha_ci_high=hi)


def agreement_above_bin(term, shift_err, law, use) -> tuple[float, float, int]:
    """(1 - mean term, its delta-method SE sqrt(sum (shift_err/law)^2)/n, n) over the heights ``use``; NaNs
    for none. ``term`` the paper's |relative deviation|, ``shift_err`` the error of the shift, ``law`` the
    expected shift (all dimensionless)."""
    use = np.asarray(use, bool)
    n = int(use.sum())
    if n == 0:
        return math.nan, math.nan, 0
    rel = np.asarray(shift_err, float)[use] / np.asarray(law, float)[use]
    return float(1.0 - np.mean(np.asarray(term, float)[use])), float(np.sqrt(np.sum(rel ** 2)) / n), n


# ----------------------------------------------------------------------------- the scaling

def fit_scaling(ensembles, *, max_H_over_R_s: float = MAX_H_OVER_R_S, bin_width: float | None = None) -> xr.Dataset:
    """Scaling of R_c(H) and W(H) over the seed ``ensembles`` of several fill heights (one mu), against the
    measured H (see the module contract). ``bin_width`` (m): the fields' radial bin, used for ``above_bin`` only
    where the ensembles carry no r coordinate."""
    sets = [open_output(e, "ensemble") for e in ensembles]
    if not sets:
        raise ValueError("fit_scaling: no ensemble datasets given")
    mus = {float(s.attrs.get("mu", math.nan)) for s in sets}
    if len({m for m in mus if np.isfinite(m)}) > 1:
        raise ValueError(f"fit_scaling: ensembles of several friction coefficients mu = {sorted(mus)}; one mu per "
                         "call")
    R_s, R_i = float(sets[0].attrs["R_s"]), float(sets[0].attrs["R_i"])
    dr, dr_source = radial_bin_width(sets, bin_width)
    h = _heights(sets)
    order = np.argsort(np.where(np.isfinite(h["H"]), h["H"], h["H_nominal"]))
    h = {k: v[order] for k, v in h.items()}
    Hs, R_c, W = h["H"], h["R_c"], h["W"]
    x = Hs / R_s
    shift = (R_s - R_c) / R_s
    law = x ** BETA_EXPERIMENT
    R_c_err, floor_used = error_with_floor(h["R_c_se"], h["R_c_run_se"], h["errors_across_seeds"])
    W_err, _ = error_with_floor(h["W_se"], h["W_run_se"], h["errors_across_seeds"])
    reasons = _exclusions(h, x, R_s, R_i, max_H_over_R_s)
    used = np.array([r == "" for r in reasons])
    n = int(used.sum())
    H_err = np.nan_to_num(h["H_se"], nan=0.0)
    s_shift = R_c_err / R_s
    with np.errstate(invalid="ignore", divide="ignore"):
        term = np.abs((shift - law) / law)
    resolved = used & (R_s * law > RESOLVE_SE * np.nan_to_num(R_c_err, nan=np.inf))
    above_bin = np.isfinite(Hs) & (R_s * np.nan_to_num(law, nan=0.0) > dr)   # False for dr NaN
    res = dict.fromkeys(_NAN_RESULTS, math.nan)
    w_a, w_b = np.zeros(Hs.size), np.zeros(Hs.size)
    n_above = 0
    fit_reason = []
    if n < 2:
        fit_reason.append(f"fewer than 2 usable heights (n = {n}): no fits")
    else:
        sy = _positive(s_shift[used], shift[used])
        fits, w_a[used], w_b[used] = _shift_fits(x[used], shift[used], sy, H_err[used] / R_s)
        res.update(fits)
        if n < 3:
            fit_reason.append("free-prefactor and free-offset fits and the CI of alpha need >= 3 heights")
        res.update(_width_fit(Hs[used], W[used], W_err[used], H_err[used]))
        res["agreement_all_heights"] = float(1.0 - np.mean(term[used]))
        if resolved.any():
            res["agreement"] = float(1.0 - np.mean(term[resolved]))
        else:
            fit_reason.append(f"no height's expected shift exceeds {RESOLVE_SE:g} errors of R_c: agreement not "
                              "defined")
        res["agreement_above_bin"], res["agreement_above_bin_se"], n_above = agreement_above_bin(
            term, s_shift, law, used & above_bin)
        if not np.isfinite(dr):
            fit_reason.append("radial bin width unknown (no r coordinate, no bin_width): agreement_above_bin not "
                              "defined")
        elif n_above == 0:
            fit_reason.append(f"no used height's expected shift exceeds one radial bin dr = {dr:.4g} m: "
                              "agreement_above_bin not defined")
    data = {
        "H_se": h["H_se"], "H_nominal": h["H_nominal"], "R_c": R_c, "R_c_se": h["R_c_se"], "R_c_sd": h["R_c_sd"],
        "R_c_run_se": h["R_c_run_se"], "R_c_err": R_c_err, "W": W, "W_se": h["W_se"], "W_sd": h["W_sd"],
        "W_err": W_err, "error_floor_used": floor_used.astype(np.int8),
        "n_seeds": h["n_seeds"].astype(np.int32), "errors_across_seeds": h["errors_across_seeds"].astype(np.int8),
        "shift": shift, "shift_se": s_shift, "shift_law": law, "relative_deviation": (shift - law) / law,
        "agreement_term": term, "H_over_R_s": x, "surface_usable": (h["n_seeds"] >= 1).astype(np.int8),
        "used": used.astype(np.int8), "prefactor_weight": w_a, "beta_weight": w_b,
        "agreement_resolved": resolved.astype(np.int8), "above_bin": above_bin.astype(np.int8),
        "reason": np.array(reasons, dtype=str),
    }
    data = {k: (("H",), v) for k, v in data.items()}
    data.update({k: ((), float(v)) for k, v in res.items()})
    data.update(n_used=((), np.int32(n)), n_agreement=((), np.int32(resolved.sum())),
                n_agreement_above_bin=((), np.int32(n_above)),
                fit_ok=((), np.int8(n >= 2)), fit_reason=((), "; ".join(fit_reason)))
    out = xr.Dataset(data, coords={"H": Hs})
    annotate(out, "scaling")   # units and long_name of every variable, H too, from the schema table
    single = [f"{hn:.4g}" for hn, a in zip(h["H_nominal"], h["errors_across_seeds"], strict=True) if not a]
    mu = next(iter(mus)) if len(mus) == 1 else math.nan
    out.attrs.update(mu=mu, R_s=R_s, R_i=R_i, beta_experiment=BETA_EXPERIMENT,
                     agreement_definition=AGREEMENT_DEFINITION, prefactor_definition=PREFACTOR_DEFINITION,
                     prefactor_offset_definition=PREFACTOR_OFFSET_DEFINITION,
                     agreement_above_bin_definition=AGREEMENT_ABOVE_BIN_DEFINITION,
                     error_model=ERROR_MODEL_DEFINITION, bin_width=dr, bin_width_source=dr_source,
                     max_H_over_R_s=max_H_over_R_s,
                     H_source="measured: mean over the seeds of the median free-surface height (ensemble "
                              "H_measured); H_nominal is filling.fill_height",
                     error_source=_error_source(single, len(Hs)),
                     ci_method="errors taken as known (effective variance with the error of H), SE x sqrt(chi2_red) "
                               "where chi2_red > 1, 95 % CI = ± 1.96 SE",
                     seeds=json.dumps([json.loads(sets[i].attrs.get("seeds", "[]")) for i in order]),
                     scenes=json.dumps([json.loads(sets[i].attrs.get("scenes", "[]")) for i in order]))
    return out


def _error_source(single: list[str], n_heights: int) -> str:
    both = "max(across-seed SE, mean within-run SE)"
    if not single:
        return f"{both} at every height (error_model)"
    where = "every height" if len(single) == n_heights else "H_nominal = " + ", ".join(single) + " m"
    rest = "" if len(single) == n_heights else f"; {both} elsewhere (error_model)"
    return f"within-run SE (one seed; understates the scatter between seeds) at {where}{rest}"


def compute_scaling(ensemble_paths, out_path, *, max_H_over_R_s: float = MAX_H_OVER_R_S,
                    bin_width: float | None = None, config_hash: str = "") -> Path:
    """Fit the scaling over ``ensemble_paths`` (ringshear.ensemble, one mu) and write ``out_path``
    (ringshear.scaling); ``bin_width`` as in ``fit_scaling``."""
    paths = [Path(p) for p in ensemble_paths]
    out = fit_scaling(paths, max_H_over_R_s=max_H_over_R_s, bin_width=bin_width)
    return write_dataset_atomic(out, out_path, provenance_attrs("scaling", None, inputs=paths,
                                                                config_hash=config_hash))
