"""Shear-band fits of eq. (2): v_phi(r)/(r Omega_o) = A + B erf((r − R_c)/W).

Contract: ``fit_erf_profile(r, y, sigma, R_i=...)`` fits one radial profile and
returns an :class:`ErfFit` — never raises on bad data: a fit that fails has
``converged = False``, one that converged but is rejected has ``usable = False``,
and both say why in ``reason``. ``fit_bands(fields)`` fits every height z of a
``ringshear.fields`` dataset and the free-surface profile; ``compute_bands``
writes the result as ``ringshear.bands`` (dim z, surface scalars ``surface_*``).

Fit: scipy ``curve_fit`` (trust-region reflective, bounded), weighted by the
field standard errors with ``absolute_sigma=True`` (errors floored at
``sigma_floor`` so that a rigidly rotating part does not dominate); without
errors, unweighted with the covariance scaled by the residual variance.
Initial guesses from the data: A, B from the plateau levels, R_c from the
level crossing, W from the extent of the 25–75 % transition.
Rejections, in order: fewer than 5 finite points (4 parameters + 1 dof);
flat profile (max − min < ``flat_threshold``: no band); no convergence;
non-finite covariance; a parameter at its bound; R_c outside the data;
band touching the inner wall, R_c − 2W < R_i.

Sub-windows (:mod:`analysis.convergence`): the surface profile of each sub-window of the fields
(``v_phi_surface_t``) is fitted the same way (``surface_<p>_t``, ``surface_usable_t``, dim window, with the
fields' ``window_*``), and the drift of R_c and W over the usable sub-windows inside the averaging window
gives ``surface_R_c_drift``, ``surface_W_drift`` (m, with ``_se``) and the verdict ``stationary``
(``STATIONARITY_DEFINITION``). Fields without sub-windows (older files) give no dim window and
``stationary = -1`` with ``stationarity_reason`` saying so.
"""
from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr
from scipy.optimize import OptimizeWarning, curve_fit
from scipy.special import erf

from simcore.ncio import provenance_attrs, write_dataset_atomic

from .convergence import STATIONARITY_DEFINITION, drift_fit, stationarity_verdict
from .files import open_output
from .settings import defaults
from .schema import BAND_PARAMS, annotate

#: the fits' settings by default: their schema's (analysis/settings.schema.yaml, section bands)
FLAT_THRESHOLD, SIGMA_FLOOR = (defaults("bands")[k] for k in ("flat_threshold", "sigma_floor"))

MIN_POINTS = 5


def erf_profile(r, A, B, R_c, W):
    """Eq. (2): A + B erf((r − R_c)/W) (dimensionless v_phi/(r Omega_o))."""
    return A + B * erf((r - R_c) / W)


@dataclass(frozen=True)
class ErfFit:
    """Result of one fit of eq. (2); parameters NaN when the fit failed."""

    A: float = math.nan
    B: float = math.nan
    R_c: float = math.nan
    W: float = math.nan
    A_se: float = math.nan
    B_se: float = math.nan
    R_c_se: float = math.nan
    W_se: float = math.nan
    chi2_red: float = math.nan
    n_points: int = 0
    converged: bool = False
    usable: bool = False
    reason: str = ""


def _initial_guess(r, y):
    lo, hi = np.percentile(y, 5), np.percentile(y, 95)
    A0, B0 = 0.5 * (lo + hi), 0.5 * (hi - lo)
    rising = np.corrcoef(r, y)[0, 1] >= 0 if np.std(y) > 0 else True
    B0 = B0 if rising else -B0
    above = (y > A0) if rising else (y < A0)
    # R_c: the radius that best splits the points into "below" and "above" the mid level
    cands = r
    score = [np.sum(above[r < c]) + np.sum(~above[r >= c]) for c in cands]
    R_c0 = float(cands[int(np.argmin(score))])
    spacing = float(np.median(np.diff(np.sort(r)))) if r.size > 1 else 1.0
    inside = np.abs(y - A0) < 0.5 * abs(B0)
    W0 = max(np.sum(inside) * spacing / 0.954, spacing)
    return [A0, B0, R_c0, W0]


def fit_erf_profile(r, y, sigma=None, *, R_i: float | None = None, flat_threshold: float = FLAT_THRESHOLD,
                    sigma_floor: float = SIGMA_FLOOR) -> ErfFit:
    """Fit eq. (2) to the profile ``y(r)`` with standard errors ``sigma`` (same units as y, or None)."""
    r, y = np.asarray(r, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(r) & np.isfinite(y)
    n = int(ok.sum())
    if n < MIN_POINTS:
        what = "no finite points" if n == 0 else f"too few finite points (n={n})"
        return ErfFit(n_points=n, reason=f"{what}; need >= {MIN_POINTS} for 4 parameters and 1 dof")
    r, y = r[ok], y[ok]
    weighted = sigma is not None and np.any(np.isfinite(np.asarray(sigma, dtype=float)[ok]))
    if weighted:
        s = np.asarray(sigma, dtype=float)[ok]
        s = np.where(np.isfinite(s), s, np.nanmax(s))  # a point without an error gets the largest one
        s = np.maximum(s, sigma_floor)
    else:
        s = np.ones_like(y)
    span = float(y.max() - y.min())
    if span < flat_threshold:
        return ErfFit(n_points=n, reason=f"flat profile, no band: max - min = {span:.3g} < {flat_threshold:.3g}")
    r_span = float(r.max() - r.min())
    lower = [-1.0, -2.0, r.min() - r_span, 1e-3 * r_span]
    upper = [2.0, 2.0, r.max() + r_span, 2.0 * r_span]
    p0 = np.clip(_initial_guess(r, y), np.array(lower) + 1e-9 * r_span, np.array(upper) - 1e-9 * r_span)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            popt, pcov = curve_fit(erf_profile, r, y, p0=p0, sigma=s, absolute_sigma=weighted,
                                   bounds=(lower, upper), maxfev=20000)
    except (RuntimeError, ValueError) as exc:
        return ErfFit(n_points=n, reason=f"least squares did not converge: {exc}")
    resid = (y - erf_profile(r, *popt)) / s
    chi2_red = float(np.sum(resid ** 2) / (n - 4))
    se = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(4, np.nan)
    values = dict(zip(BAND_PARAMS, map(float, popt), strict=True))
    values.update({f"{k}_se": float(v) for k, v in zip(BAND_PARAMS, se, strict=True)})
    if not np.all(np.isfinite(se)):
        return ErfFit(**values, chi2_red=chi2_red, n_points=n, reason="non-finite covariance")
    reasons = []
    for k, name in enumerate(BAND_PARAMS):
        tol = 1e-6 * max(abs(upper[k] - lower[k]), 1e-300)
        if popt[k] - lower[k] < tol or upper[k] - popt[k] < tol:
            reasons.append(f"{name} at its bound")
    if not r.min() <= popt[2] <= r.max():
        reasons.append(f"R_c = {popt[2]:.4g} m outside the data [{r.min():.4g}, {r.max():.4g}] m")
    if R_i is not None and popt[2] - 2 * popt[3] < R_i:
        reasons.append(f"band touches the inner wall: R_c - 2W = {popt[2] - 2 * popt[3]:.4g} m < R_i = {R_i:.4g} m")
    return ErfFit(**values, chi2_red=chi2_red, n_points=n, converged=True, usable=not reasons,
                  reason="; ".join(reasons))


def _fit_fields_profile(r, v, v_se, omega_o, R_i, flat_threshold, sigma_floor) -> ErfFit:
    y = v / (r * omega_o)
    sigma = None if v_se is None else v_se / (r * omega_o)
    return fit_erf_profile(r, y, sigma, R_i=R_i, flat_threshold=flat_threshold, sigma_floor=sigma_floor)


def fit_bands(fields, *, flat_threshold: float = FLAT_THRESHOLD, sigma_floor: float = SIGMA_FLOOR) -> xr.Dataset:
    """Fit eq. (2) at every height z of ``fields`` (a ringshear.fields Dataset or path) and at the surface."""
    ds = open_output(fields, "fields")
    omega_o, R_i = float(ds.attrs["Omega_o"]), float(ds.attrs["R_i"])
    if not omega_o > 0:
        raise ValueError(f"fields: Omega_o = {omega_o!r} rad s-1, must be > 0 to normalise v_phi")
    r = ds["r"].values
    se_of = (lambda name: ds[name + "_se"].values) if "v_phi_se" in ds else (lambda name: None)
    fits = []
    for k in range(ds.sizes["z"]):
        v_se = se_of("v_phi")
        fits.append(_fit_fields_profile(r, ds["v_phi"].values[:, k], None if v_se is None else v_se[:, k],
                                        omega_o, R_i, flat_threshold, sigma_floor))
    surface = _fit_fields_profile(r, ds["v_phi_surface"].values, se_of("v_phi_surface"), omega_o, R_i,
                                  flat_threshold, sigma_floor)
    names = list(BAND_PARAMS) + [f"{p}_se" for p in BAND_PARAMS] + ["chi2_red", "n_points", "converged",
                                                                      "usable", "reason"]
    data = {}
    for name in names:
        col = [getattr(f, name) for f in fits]
        arr = np.array(col, dtype=object if name == "reason" else None)
        if name in ("converged", "usable"):
            arr = arr.astype(np.int8)
        elif name == "n_points":
            arr = arr.astype(np.int32)
        elif name == "reason":
            arr = arr.astype(str)
        data[name] = (("z",), arr)
        value = getattr(surface, name)
        data["surface_" + name] = ((), np.int8(value) if isinstance(value, bool) else value)
    data.update(_sub_window_fits(ds, omega_o, R_i, flat_threshold, sigma_floor))
    h = ds["surface_height"].values
    data["surface_height_median"] = ((), float(np.nanmedian(h)) if np.any(np.isfinite(h)) else math.nan)
    out = xr.Dataset(data, coords={"z": ds["z"].values})
    annotate(out, "bands")   # units and long_name of every variable, z too, from the schema table
    keep = ("Omega_o", "R_i", "R_s", "R_o", "wedge_angle_deg", "scene", "method", "window_start", "window_end")
    out.attrs.update({k: ds.attrs[k] for k in keep if k in ds.attrs})
    out.attrs.update(fit_function="v_phi/(r Omega_o) = A + B erf((r - R_c)/W), eq. (2)",
                     fit_method="scipy.optimize.curve_fit, trf, bounded, weighted by v_phi_se/(r Omega_o) "
                                f"floored at {sigma_floor}, absolute_sigma",
                     flat_threshold=flat_threshold, sigma_floor=sigma_floor,
                     stationarity_definition=STATIONARITY_DEFINITION)
    if "sub_window_definition" in ds.attrs:
        out.attrs["sub_window_definition"] = ds.attrs["sub_window_definition"]
    if "scene" in ds.attrs:
        scene = json.loads(ds.attrs["scene"])
        out.attrs["fill_height"] = float(scene.get("filling", {}).get("fill_height", math.nan))
        out.attrs["mu"] = float(scene.get("material", {}).get("mu", math.nan))
    return out


#: the fields' variables on dim window that the bands file copies
WINDOW_VARIABLES = ("window_t0", "window_t1", "window_time", "window_snapshots", "window_in_average")


def _sub_window_fits(ds: xr.Dataset, omega_o: float, R_i: float, flat_threshold: float,
                     sigma_floor: float) -> dict:
    """Data entries of the surface fits per sub-window of the fields ``ds`` and of the stationarity test;
    fields without sub-windows: the drift entries only (NaN) and stationary = -1 with the reason."""
    data = {}
    if "v_phi_surface_t" not in ds:
        why = ("no sub-window of the fields holds 2 snapshots" if "sub_window_definition" in ds.attrs else
               "the fields file has no sub-windows (written before the time-resolved surface profile)")
        for q in ("R_c", "W"):
            data[f"surface_{q}_drift"] = ((), math.nan)
            data[f"surface_{q}_drift_se"] = ((), math.nan)
        data["stationary"] = ((), np.int8(-1))
        data["stationarity_reason"] = ((), why + "; no stationarity test")
        return data
    r = ds["r"].values
    v, v_se = ds["v_phi_surface_t"].values, ds["v_phi_surface_t_se"].values
    fits = [_fit_fields_profile(r, v[w], v_se[w], omega_o, R_i, flat_threshold, sigma_floor)
            for w in range(ds.sizes["window"])]
    for p in BAND_PARAMS:
        data[f"surface_{p}_t"] = (("window",), np.array([getattr(f, p) for f in fits], dtype=float))
        data[f"surface_{p}_t_se"] = (("window",), np.array([getattr(f, p + "_se") for f in fits], dtype=float))
    usable = np.array([f.usable for f in fits], dtype=bool)
    data["surface_usable_t"] = (("window",), usable.astype(np.int8))
    data["surface_reason_t"] = (("window",), np.array([f.reason for f in fits], dtype=str))
    for name in WINDOW_VARIABLES:
        data[name] = (("window",), ds[name].values)
    inside = ds["window_in_average"].values.astype(bool)
    use = inside & usable
    span = (float(ds["window_t1"].values[inside].max() - ds["window_t0"].values[inside].min()) if inside.any()
            else math.nan)   # t_end - t_start, as the sub-windows inside the window cover it
    t = ds["window_time"].values[use]
    drifts = {q: drift_fit(t, data[f"surface_{q}_t"][1][use], data[f"surface_{q}_t_se"][1][use], span)
              for q in ("R_c", "W")}
    for q, f in drifts.items():
        data[f"surface_{q}_drift"] = ((), f.drift)
        data[f"surface_{q}_drift_se"] = ((), f.drift_se)
    stationary, reason = stationarity_verdict(drifts)
    data["stationary"] = ((), np.int8(stationary))
    data["stationarity_reason"] = ((), reason)
    return data


def compute_bands(fields_path, out_path, *, flat_threshold: float = FLAT_THRESHOLD, sigma_floor: float = SIGMA_FLOOR,
                  config_hash: str = "") -> Path:
    """Fit the bands of ``fields_path`` (ringshear.fields) and write ``out_path`` (ringshear.bands)."""
    out = fit_bands(fields_path, flat_threshold=flat_threshold, sigma_floor=sigma_floor)
    scene_json = out.attrs.pop("scene", None)
    return write_dataset_atomic(out, out_path, provenance_attrs("bands", scene_json, inputs=[fields_path],
                                                                config_hash=config_hash))
