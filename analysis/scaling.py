"""Scaling of the surface shear band with fill height H, for one friction coefficient mu.

Contract: ``fit_scaling(bands)`` takes the ``ringshear.bands`` datasets (or
paths) of several fill heights with the same mu and returns a dataset with
coordinate H; ``compute_scaling`` writes it as ``ringshear.scaling``. It never
raises on bad data: with fewer than 2 usable heights the fitted numbers are NaN,
``fit_ok = 0`` and ``fit_reason`` says why.

Laws (Fenistein & van Hecke; paper section 3):
  (R_s − R_c)/R_s = (H/R_s)^β, experiment β = 5/2: weighted least squares on
  the shift with σ = R_c_se/R_s, covariance scaled by the residual variance,
  95 % CI = β ± t_{0.975, n−1} SE (n ≥ 2). A free-prefactor variant a (H/R_s)^β
  is fitted for n ≥ 3.
  W = c H^α: weighted least squares with σ = W_se; CI with n − 2 dof (n ≥ 3;
  with n = 2 α is exact and its CI NaN).
Agreement with the experimental law:
  agreement = 1 − mean_i |(R_s − R_c,i) − R_s (H_i/R_s)^{5/2}| / (R_s (H_i/R_s)^{5/2})
  over the used heights, i.e. one minus the mean relative deviation of the
  simulated band shift from the experimental one (1 = perfect; the paper's
  "80 %" reads this way).
Excluded heights (``used = 0`` with ``reason``): surface fit not usable;
H/R_s > ``max_H_over_R_s`` (0.6: the band feels the inner cylinder);
R_c − 2W < R_i; R_c ≥ R_s (no inward shift, the power law undefined).
"""
from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import xarray as xr
from scipy.optimize import OptimizeWarning, curve_fit
from scipy.stats import t as student_t

from simcore.ncio import open_checked, provenance_attrs, write_dataset_atomic

from .schema import SCALING_VARS, annotate

BETA_EXPERIMENT = 2.5
AGREEMENT_DEFINITION = ("agreement = 1 - mean over used heights of |(R_s - R_c) - R_s (H/R_s)^(5/2)| / "
                        "(R_s (H/R_s)^(5/2)), the mean relative deviation of the band shift from the experimental law")


def _weighted_fit(fn, x, y, sigma, p0, bounds):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        popt, pcov = curve_fit(fn, x, y, p0=p0, sigma=sigma, absolute_sigma=False, bounds=bounds, maxfev=20000)
    return popt, np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(len(popt), np.nan)


def _ci(value, se, dof):
    if dof < 1 or not np.isfinite(se):
        return math.nan, math.nan
    half = float(student_t.ppf(0.975, dof)) * se
    return value - half, value + half


def _positive_sigma(se, values):
    se = np.asarray(se, dtype=float)
    floor = 1e-6 * np.max(np.abs(values)) + 1e-300
    return np.where(np.isfinite(se) & (se > floor), se, floor) if np.any(np.isfinite(se) & (se > 0)) \
        else np.ones_like(values)


def fit_scaling(bands, *, H=None, max_H_over_R_s: float = 0.6) -> xr.Dataset:
    """Scaling of R_c(H) and W(H) over the ``bands`` of several fill heights (one mu).

    ``H``: fill heights in m, one per bands dataset; default the scene's ``filling.fill_height``.
    """
    sets = [b if isinstance(b, xr.Dataset) else open_checked(Path(b), "bands") for b in bands]
    if not sets:
        raise ValueError("fit_scaling: no bands datasets given")
    heights = [float(s.attrs["fill_height"]) for s in sets] if H is None else [float(h) for h in H]
    if len(heights) != len(sets):
        raise ValueError(f"fit_scaling: {len(heights)} heights for {len(sets)} bands datasets")
    mus = {float(s.attrs.get("mu", math.nan)) for s in sets}
    if len({m for m in mus if np.isfinite(m)}) > 1:
        raise ValueError(f"fit_scaling: bands of several friction coefficients mu = {sorted(mus)}; one mu per call")
    R_s, R_i = float(sets[0].attrs["R_s"]), float(sets[0].attrs["R_i"])
    order = np.argsort(heights)
    Hs = np.array(heights)[order]
    get = lambda name: np.array([float(sets[i][name]) for i in order])  # noqa: E731
    R_c, R_c_se, W, W_se = get("surface_R_c"), get("surface_R_c_se"), get("surface_W"), get("surface_W_se")
    surf_ok = get("surface_usable").astype(int)
    x = Hs / R_s
    shift = (R_s - R_c) / R_s
    law = x ** BETA_EXPERIMENT
    reasons = []
    for i in range(len(Hs)):
        why = []
        if surf_ok[i] != 1:
            text = str(sets[order[i]]["surface_reason"].values)
            why.append("surface fit not usable" + (f" ({text})" if text else ""))
        if x[i] > max_H_over_R_s:
            why.append(f"H/R_s = {x[i]:.3g} > {max_H_over_R_s}")
        if np.isfinite(R_c[i]) and R_c[i] - 2 * W[i] < R_i:
            why.append(f"R_c - 2W = {R_c[i] - 2 * W[i]:.4g} m < R_i = {R_i:.4g} m")
        if np.isfinite(R_c[i]) and R_c[i] >= R_s:
            why.append("R_c >= R_s: no inward shift")
        if not np.isfinite(R_c[i]):
            why.append("R_c not finite")
        reasons.append("; ".join(why))
    used = np.array([r == "" for r in reasons])
    n = int(used.sum())
    res = {k: math.nan for k in ("beta", "beta_se", "beta_ci_low", "beta_ci_high", "beta_free", "beta_free_se",
                                 "prefactor_free", "alpha", "alpha_se", "alpha_ci_low", "alpha_ci_high",
                                 "W_prefactor", "agreement")}
    fit_reason = []
    if n < 2:
        fit_reason.append(f"fewer than 2 usable heights (n = {n}): no fits")
    else:
        xs, ys = x[used], shift[used]
        s_shift = _positive_sigma(R_c_se[used] / R_s, ys)
        (beta,), (beta_se,) = _weighted_fit(lambda q, b: q ** b, xs, ys, s_shift, [BETA_EXPERIMENT], ([0.0], [20.0]))
        res.update(beta=beta, beta_se=beta_se)
        res["beta_ci_low"], res["beta_ci_high"] = _ci(beta, beta_se, n - 1)
        if n >= 3:
            (a, b), (a_se, b_se) = _weighted_fit(lambda q, a, b: a * q ** b, xs, ys, s_shift, [1.0, beta],
                                                 ([0.0, 0.0], [np.inf, 20.0]))
            res.update(beta_free=b, beta_free_se=b_se, prefactor_free=a)
        else:
            fit_reason.append("free-prefactor fit and CI of alpha need >= 3 heights")
        Wu, Hu = W[used], Hs[used]
        slope, icpt = np.polyfit(np.log(Hu), np.log(Wu), 1)
        (c, alpha), (_, alpha_se) = _weighted_fit(lambda h, c, a: c * h ** a, Hu, Wu,
                                                  _positive_sigma(W_se[used], Wu), [math.exp(icpt), slope],
                                                  ([0.0, -10.0], [np.inf, 10.0]))
        res.update(alpha=alpha, W_prefactor=c, alpha_se=alpha_se if n >= 3 else math.nan)
        res["alpha_ci_low"], res["alpha_ci_high"] = _ci(alpha, res["alpha_se"], n - 2)
        dev = (shift[used] - law[used]) / law[used]
        res["agreement"] = float(1.0 - np.mean(np.abs(dev)))
    data = {
        "R_c": (("H",), R_c), "R_c_se": (("H",), R_c_se), "W": (("H",), W), "W_se": (("H",), W_se),
        "shift": (("H",), shift), "shift_law": (("H",), law), "relative_deviation": (("H",), (shift - law) / law),
        "H_over_R_s": (("H",), x), "surface_usable": (("H",), surf_ok.astype(np.int8)),
        "used": (("H",), used.astype(np.int8)), "reason": (("H",), np.array(reasons, dtype=str)),
    }
    data.update({k: ((), float(v)) for k, v in res.items()})
    data.update(n_used=((), np.int32(n)), fit_ok=((), np.int8(n >= 2)), fit_reason=((), "; ".join(fit_reason)))
    out = xr.Dataset(data, coords={"H": Hs})
    out["H"].attrs.update(units="m", long_name="fill height")
    annotate(out, SCALING_VARS)
    mu = next(iter(mus)) if len(mus) == 1 else math.nan
    out.attrs.update(mu=mu, R_s=R_s, R_i=R_i, beta_experiment=BETA_EXPERIMENT,
                     agreement_definition=AGREEMENT_DEFINITION, max_H_over_R_s=max_H_over_R_s,
                     H_source="given" if H is not None else "scene filling.fill_height",
                     scenes=json.dumps([str(sets[i].attrs.get("scene_hash", "")) for i in order]))
    return out


def compute_scaling(bands_paths, out_path, *, H=None, max_H_over_R_s: float = 0.6, config_hash: str = "") -> Path:
    """Fit the scaling over ``bands_paths`` (ringshear.bands, one mu) and write ``out_path`` (ringshear.scaling)."""
    paths = [Path(p) for p in bands_paths]
    out = fit_scaling(paths, H=H, max_H_over_R_s=max_H_over_R_s)
    return write_dataset_atomic(out, out_path, provenance_attrs("scaling", None, inputs=paths,
                                                                config_hash=config_hash))
