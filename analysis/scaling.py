"""Scaling of the surface shear band with fill height H, for one friction coefficient mu, from seed ensembles.

Contract: ``fit_scaling(ensembles)`` takes the ``ringshear.ensemble`` datasets (or
paths) of several fill heights with the same mu and returns a dataset with
coordinate H, the MEASURED fill height (mean over the seeds of the median
free-surface height; the configured one is ``H_nominal``); ``compute_scaling``
writes it as ``ringshear.scaling``. It never raises on bad data: with fewer than
2 usable heights the fitted numbers are NaN, ``fit_ok = 0`` and ``fit_reason``
says why.

Errors: each height's surface R_c and W are the ensemble means, their errors the
across-seed SEs (sd/sqrt(n)); where a height has one seed only, the within-run
SE is used instead, which understates the scatter (``errors_across_seeds`` = 0
there; the attribute ``error_source`` says which). The scatter of the measured
H enters as an effective variance, sigma^2 = sigma_y^2 + (df/dH sigma_H)^2
(iterated with the fitted parameters). Fits are weighted least squares with
these errors taken as known (absolute); where the reduced chi-square exceeds 1
the SEs are multiplied by its square root (Birge ratio), so a scatter larger
than the errors widens the intervals. 95 % CI = ± 1.96 SE.

Laws (Fenistein & van Hecke; paper section 3), x = H/R_s:
  (R_s − R_c)/R_s = x^β (experiment β = 5/2); a free-prefactor variant a x^β for n ≥ 3;
  (R_s − R_c)/R_s = a x^(5/2): the prefactor a with the exponent fixed (a = 1 is the law; ``PREFACTOR_DEFINITION``);
  W = c H^α (CI for n ≥ 3; with n = 2 α is exact and its CI NaN).
Agreement with the experimental law (``AGREEMENT_DEFINITION``): the paper's one minus
the mean relative deviation of the shift, over the heights whose expected shift
R_s x^(5/2) exceeds 2 errors of R_c (``agreement_resolved``); the same over every
used height is ``agreement_all_heights``.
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
AGREEMENT_DEFINITION = (
    "agreement = 1 - mean of |(R_s - R_c) - R_s (H/R_s)^(5/2)| / (R_s (H/R_s)^(5/2)) over the used heights whose "
    f"expected shift R_s (H/R_s)^(5/2) exceeds {RESOLVE_SE:g} errors of R_c (across-seed SE; within-run where one "
    "seed), H the measured fill height: the paper's mean relative deviation of the band shift from the "
    "experimental law, without the heights whose shift the seeds cannot resolve")
PREFACTOR_DEFINITION = (
    "a of (R_s - R_c)/R_s = a (H/R_s)^(5/2), weighted least squares with the errors of R_c and of the measured H "
    "(effective variance), SE inflated by sqrt(chi2_red) where > 1, 95 % CI = a ± 1.96 SE; a = 1 is the "
    "experimental law")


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

def _heights(sets) -> dict[str, np.ndarray]:
    """Per ensemble: measured H and its error, the surface R_c and W with the errors used, and the counts."""
    cols = {k: [] for k in ("H", "H_se", "H_nominal", "R_c", "R_c_se", "R_c_sd", "R_c_run_se", "W", "W_se", "W_sd",
                            "n_seeds", "errors_across_seeds")}
    for ens in sets:
        H, R_c, W = E.stat(ens, "H_measured"), E.stat(ens, "surface_R_c"), E.stat(ens, "surface_W")
        for key, value in (("H", H.mean), ("H_se", H.se), ("H_nominal", float(ens.attrs.get("fill_height", math.nan))),
                           ("R_c", R_c.mean), ("R_c_se", R_c.se), ("R_c_sd", R_c.sd), ("R_c_run_se", R_c.run_se),
                           ("W", W.mean), ("W_se", W.se), ("W_sd", W.sd), ("n_seeds", R_c.n),
                           ("errors_across_seeds", int(R_c.across_seeds))):
            cols[key].append(value)
    return {k: np.array(v) for k, v in cols.items()}


def fit_scaling(ensembles, *, max_H_over_R_s: float = MAX_H_OVER_R_S) -> xr.Dataset:
    """Scaling of R_c(H) and W(H) over the seed ``ensembles`` of several fill heights (one mu), against the
    measured H (see the module contract)."""
    sets = [open_output(e, "ensemble") for e in ensembles]
    if not sets:
        raise ValueError("fit_scaling: no ensemble datasets given")
    mus = {float(s.attrs.get("mu", math.nan)) for s in sets}
    if len({m for m in mus if np.isfinite(m)}) > 1:
        raise ValueError(f"fit_scaling: ensembles of several friction coefficients mu = {sorted(mus)}; one mu per "
                         "call")
    R_s, R_i = float(sets[0].attrs["R_s"]), float(sets[0].attrs["R_i"])
    h = _heights(sets)
    order = np.argsort(np.where(np.isfinite(h["H"]), h["H"], h["H_nominal"]))
    h = {k: v[order] for k, v in h.items()}
    Hs, R_c, W = h["H"], h["R_c"], h["W"]
    x = Hs / R_s
    shift = (R_s - R_c) / R_s
    law = x ** BETA_EXPERIMENT
    reasons = []
    for i in range(len(Hs)):
        why = []
        if h["n_seeds"][i] < 1:
            why.append("no seed with a usable surface fit")
        if not np.isfinite(Hs[i]):
            why.append("measured H not finite")
        elif x[i] > max_H_over_R_s:
            why.append(f"H/R_s = {x[i]:.3g} > {max_H_over_R_s}")
        if np.isfinite(R_c[i]) and R_c[i] - 2 * W[i] < R_i:
            why.append(f"R_c - 2W = {R_c[i] - 2 * W[i]:.4g} m < R_i = {R_i:.4g} m")
        if np.isfinite(R_c[i]) and R_c[i] >= R_s:
            why.append("R_c >= R_s: no inward shift")
        if not np.isfinite(R_c[i]) and h["n_seeds"][i] >= 1:
            why.append("R_c not finite")
        reasons.append("; ".join(why))
    used = np.array([r == "" for r in reasons])
    n = int(used.sum())
    H_err = np.nan_to_num(h["H_se"], nan=0.0)
    s_shift = h["R_c_se"] / R_s
    resolved = used & (R_s * law > RESOLVE_SE * np.nan_to_num(h["R_c_se"], nan=np.inf))
    res = {k: math.nan for k in ("beta", "beta_se", "beta_ci_low", "beta_ci_high", "beta_chi2_red", "beta_free",
                                 "beta_free_se", "prefactor_free", "prefactor", "prefactor_se", "prefactor_ci_low",
                                 "prefactor_ci_high", "prefactor_chi2_red", "alpha", "alpha_se", "alpha_ci_low",
                                 "alpha_ci_high", "alpha_chi2_red", "W_prefactor", "agreement",
                                 "agreement_all_heights")}
    fit_reason = []
    if n < 2:
        fit_reason.append(f"fewer than 2 usable heights (n = {n}): no fits")
    else:
        xs, ys, sy, sx = x[used], shift[used], _positive(s_shift[used], shift[used]), H_err[used] / R_s
        (beta,), (beta_se,), chi2 = _effective_fit(lambda q, b: q ** b, lambda q, b: b * q ** (b - 1), xs, ys, sy,
                                                   sx, [BETA_EXPERIMENT], ([0.0], [20.0]))
        res.update(beta=beta, beta_se=beta_se, beta_chi2_red=chi2)
        res["beta_ci_low"], res["beta_ci_high"] = _ci(beta, beta_se)
        a, a_se, a_chi2 = fit_prefactor(xs, ys, sy, sx)
        res.update(prefactor=float(a), prefactor_se=float(a_se), prefactor_chi2_red=float(a_chi2))
        res["prefactor_ci_low"], res["prefactor_ci_high"] = _ci(float(a), float(a_se))
        if n >= 3:
            (af, bf), (_, bf_se), _ = _effective_fit(lambda q, a, b: a * q ** b,
                                                     lambda q, a, b: a * b * q ** (b - 1), xs, ys, sy, sx,
                                                     [1.0, beta], ([0.0, 0.0], [np.inf, 20.0]))
            res.update(beta_free=bf, beta_free_se=bf_se, prefactor_free=af)
        else:
            fit_reason.append("free-prefactor fit and CI of alpha need >= 3 heights")
        Wu, Hu = W[used], Hs[used]
        slope, icpt = np.polyfit(np.log(Hu), np.log(Wu), 1)
        (c, alpha), (_, alpha_se), a_chi = _effective_fit(
            lambda q, c, a: c * q ** a, lambda q, c, a: c * a * q ** (a - 1), Hu, Wu, _positive(h["W_se"][used], Wu),
            H_err[used], [math.exp(icpt), slope], ([0.0, -10.0], [np.inf, 10.0]))
        res.update(alpha=alpha, W_prefactor=c, alpha_se=alpha_se if n >= 3 else math.nan, alpha_chi2_red=a_chi)
        res["alpha_ci_low"], res["alpha_ci_high"] = _ci(alpha, res["alpha_se"])
        dev = np.abs((shift - law) / law)
        res["agreement_all_heights"] = float(1.0 - np.mean(dev[used]))
        if resolved.any():
            res["agreement"] = float(1.0 - np.mean(dev[resolved]))
        else:
            fit_reason.append(f"no height's expected shift exceeds {RESOLVE_SE:g} errors of R_c: agreement not "
                              "defined")
    data = {
        "H_se": h["H_se"], "H_nominal": h["H_nominal"], "R_c": R_c, "R_c_se": h["R_c_se"], "R_c_sd": h["R_c_sd"],
        "R_c_run_se": h["R_c_run_se"], "W": W, "W_se": h["W_se"], "W_sd": h["W_sd"],
        "n_seeds": h["n_seeds"].astype(np.int32), "errors_across_seeds": h["errors_across_seeds"].astype(np.int8),
        "shift": shift, "shift_se": s_shift, "shift_law": law, "relative_deviation": (shift - law) / law,
        "H_over_R_s": x, "surface_usable": (h["n_seeds"] >= 1).astype(np.int8), "used": used.astype(np.int8),
        "agreement_resolved": resolved.astype(np.int8), "reason": np.array(reasons, dtype=str),
    }
    data = {k: (("H",), v) for k, v in data.items()}
    data.update({k: ((), float(v)) for k, v in res.items()})
    data.update(n_used=((), np.int32(n)), n_agreement=((), np.int32(resolved.sum())),
                fit_ok=((), np.int8(n >= 2)), fit_reason=((), "; ".join(fit_reason)))
    out = xr.Dataset(data, coords={"H": Hs})
    annotate(out, "scaling")   # units and long_name of every variable, H too, from the schema table
    single = [f"{hn:.4g}" for hn, a in zip(h["H_nominal"], h["errors_across_seeds"], strict=True) if not a]
    mu = next(iter(mus)) if len(mus) == 1 else math.nan
    out.attrs.update(mu=mu, R_s=R_s, R_i=R_i, beta_experiment=BETA_EXPERIMENT,
                     agreement_definition=AGREEMENT_DEFINITION, prefactor_definition=PREFACTOR_DEFINITION,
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
    if not single:
        return "across-seed SE at every height"
    where = "every height" if len(single) == n_heights else "H_nominal = " + ", ".join(single) + " m"
    rest = "" if len(single) == n_heights else "; across-seed SE elsewhere"
    return f"within-run SE (one seed; understates the scatter between seeds) at {where}{rest}"


def compute_scaling(ensemble_paths, out_path, *, max_H_over_R_s: float = MAX_H_OVER_R_S, config_hash: str = "") -> Path:
    """Fit the scaling over ``ensemble_paths`` (ringshear.ensemble, one mu) and write ``out_path``
    (ringshear.scaling)."""
    paths = [Path(p) for p in ensemble_paths]
    out = fit_scaling(paths, max_H_over_R_s=max_H_over_R_s)
    return write_dataset_atomic(out, out_path, provenance_attrs("scaling", None, inputs=paths,
                                                                config_hash=config_hash))
