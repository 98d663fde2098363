"""The study's error models and cost model, fitted to the measured points (what the planner reads).

Contract: ``study_models(ds)`` takes the ``ringshear.accuracy`` Dataset of compare.compare and returns a
JSON-able dict (written as reports/accuracy/data/models.json):

- ``reference``: the reference's knob settings, values, across-seed sds, particle count and costs;
- ``bias``: per knob and quantity an :class:`~analysis.study.models.ErrorModel` of the paired
  deviation against the knob's variable (:data:`KNOB_MODELS`): a power of dt/t_c, linear in the band's
  median inertial number I for the rate, 1/x in the opening angle (finite size) and in k_n (softness),
  linear in t_start, 1/n in the window's snapshots, quadratic in the cell size. The reference is
  (x_ref, 0) by construction; the rate axis's reference is its slowest rate;
- ``noise``: per knob and quantity the across-seed sd as s sqrt(x_ref / x) (1/sqrt(samples)) for the
  window (x = snapshots) and the opening angle (x = particles);
- ``rate_inertial``: I = I_slow (f_o / f_o,slow)^b fitted over the rate axis (log-log), so a planned f_o
  maps to the I its rate model speaks of, and ``rate_offset``: the measured deviation of the reference
  rate on the rate axis from its slowest rate;
- ``cost``: CPU seconds per job: shear = its measured fixed cost (wall time outside the stepping
  loop) + b particle-steps + c particles x snapshots (the snapshots' measurement and writing),
  packing = a + b particles x settling steps, fields = a + b particles x snapshots in the window,
  bands a constant (median), fitted in relative error over the points that ran their own shear job;
  ``wall_per_cpu``: the lower decile of the points' wall / CPU (other load only raises it);
- ``noise_floor`` and ``quantities`` (units, tolerance keys, the reference values).
"""
from __future__ import annotations

import json
import math

import numpy as np

from .compare import noise_floor, points_of, settings_with_defaults, tolerance
from .measure import QUANTITIES
from .models import fit_model, fit_noise
from .knobs import KNOBS, RATE, REFERENCE_KNOB

#: knob -> (the model's variable: 'value' or a dataset row, bias form)
KNOB_MODELS = {
    "dt_fraction": ("dt_over_tc", "power"),
    "wedge_angle_deg": ("value", "inverse"),
    "k_n": ("value", "inverse"),
    "t_start": ("value", "linear"),
    "window_snapshots": ("value", "inverse"),
    "bin_size": ("value", "quadratic"),
    RATE: ("I_band", "linear"),
}
#: knob -> the variable of its noise model (1/sqrt(samples))
NOISE_MODELS = {"window_snapshots": "value", "wedge_angle_deg": "n_particles"}


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _x(ds, names, variable) -> np.ndarray:
    return np.array([float(ds.sel(point=n)[variable]) for n in names])


def _reference_x(ds, knob: str, variable: str, ref_settings: dict) -> float:
    ref = ds.sel(point=ds.attrs["reference"])
    if variable == "value":
        return float(ref_settings[knob])
    return float(ref[variable])


def window_of(ds, ref_settings: dict) -> np.ndarray:
    """Snapshots in each point's window (the reference's unless the point sets window_snapshots)."""
    combos = json.loads(ds.attrs.get("combinations", "{}"))
    out = []
    for name in ds["point"].values:
        given = dict((k, v) for k, v in combos.get(str(name), []))
        out.append(float(given.get("window_snapshots", ref_settings["window_snapshots"])))
    return np.array(out)


def _fit_relative(columns, y) -> list[float]:
    """Non-negative coefficients of y = sum_k c_k x_k by least squares in relative error (each residual
    divided by y), so that short jobs weigh as much as long ones; NaN rows dropped."""
    from scipy.optimize import nnls

    X, y = np.column_stack([np.asarray(c, float) for c in columns]), np.asarray(y, float)
    ok = np.all(np.isfinite(X), axis=1) & np.isfinite(y) & (y > 0)
    if ok.sum() < X.shape[1]:
        return [math.nan] * X.shape[1]
    coef, _ = nnls(X[ok] / y[ok, None], np.ones(int(ok.sum())))
    return [float(c) for c in coef]


def cost_model(ds, ref_settings: dict) -> dict:
    """The CPU seconds per job (see the module docstring), and the wall per CPU second."""
    own = [str(p) for p, k in zip(ds["point"].values, ds["knob"].values, strict=True)
           if k in (REFERENCE_KNOB, RATE, "noise", "combination") or (k in KNOBS and not KNOBS[k].analysis_only)]
    sel = ds.sel(point=own)
    n = sel["n_particles"].values
    window = window_of(ds, ref_settings)[[list(ds["point"].values).index(p) for p in own]]
    overhead = float(np.nanmedian(ds["shear_overhead_seconds"].values))
    columns = [sel["particle_steps"].values, n * sel["n_snapshots"].values]
    b, c = _fit_relative(columns, sel["cpu_shear"].values - overhead)
    if not (math.isfinite(b) and math.isfinite(c)):
        # jobs too short to tell their stepping from their fixed cost (a smoke study): no separate fixed cost
        overhead = 0.0
        b, c = _fit_relative(columns, sel["cpu_shear"].values)
    prep = _fit_relative([np.ones(len(own)), sel["prepare_particle_steps"].values], sel["cpu_prepare"].values)
    fields = _fit_relative([np.ones(len(own)), n * window], sel["cpu_fields"].values)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = ds["wall_time"].values / ds["cpu_time"].values
    ratio = ratio[np.isfinite(ratio)]
    settle = float(np.nanmedian(sel["prepare_particle_steps"].values / n * sel["dt"].values))
    return {"jobs": {"shear": {"a": overhead, "b": b, "c": c,
                               "definition": "a (measured: the job's time outside its stepping loop, median) + "
                                             "b particle-steps + c particles x snapshots"},
                     "prepare": {"a": prep[0], "b": prep[1], "definition": "a + b particles x settle steps"},
                     "fields": {"a": fields[0], "b": fields[1],
                                "definition": "a + b particles x snapshots in the window"},
                     "bands": {"a": float(np.nanmedian(ds["cpu_bands"].values)), "b": 0.0, "definition": "a"}},
            "settle_time": settle,
            "settle_time_definition": "median over the points of the settling time (s) the packings needed",
            "wall_per_cpu": float(np.percentile(ratio, 10)) if ratio.size else 1.0,
            "wall_per_cpu_definition": "10th percentile over the points of wall / CPU time: other load on the "
                                       "machine only raises the ratio, so its lower tail is the quiet machine's",
            "particle_steps_per_cpu_second": _finite(1.0 / b) if b and b > 0 else None,
            "definition": "CPU seconds of one job, least squares in relative error with non-negative "
                          "coefficients over the points that ran their own shear job"}


def _rate_inertial(ds) -> dict:
    names = points_of(ds, RATE)
    if len(names) < 2:
        return {}
    f = _x(ds, names, "value")
    inertial = _x(ds, names, "I_band")
    ok = np.isfinite(inertial) & (inertial > 0)
    slow = int(np.argmin(f))
    if ok.sum() < 2 or not ok[slow]:
        return {}
    b, _ = np.polyfit(np.log(f[ok] / f[slow]), np.log(inertial[ok] / inertial[slow]), 1)
    return {"f_o_slow": float(f[slow]), "I_slow": float(inertial[slow]), "b": float(b), "points": names,
            "f_o_values": [float(v) for v in f],
            "definition": "I = I_slow (f_o / f_o_slow)^b, least squares in log-log over the rate axis"}


def study_models(ds) -> dict:
    """Bias and noise models per knob and quantity, the cost model and the references (module docstring)."""
    options = settings_with_defaults(json.loads(ds.attrs["settings"]))
    ref_settings = json.loads(ds.attrs.get("reference_settings", "{}"))
    ref = ds.sel(point=ds.attrs["reference"])
    bias: dict = {}
    noise: dict = {}
    for knob, (variable, form) in KNOB_MODELS.items():
        names = points_of(ds, knob)
        if knob == RATE:
            if len(names) < 2:
                continue
            slow = names[int(np.argmin(_x(ds, names, "value")))]
            x_ref = float(ds.sel(point=slow)[variable])
            names = [n for n in names if n != slow]
        else:
            if not names:
                continue
            x_ref = _reference_x(ds, knob, variable, ref_settings)
        x = _x(ds, names, variable)
        bias[knob] = {q: fit_model(form, x, _x(ds, names, q + "_dev"), _x(ds, names, q + "_dev_se"), x_ref,
                                   knob=knob, quantity=q).to_dict() for q in QUANTITIES}
    for knob, variable in NOISE_MODELS.items():
        names = points_of(ds, knob)
        if not names:
            continue
        x = np.append(_x(ds, names, variable), _reference_x(ds, knob, variable, ref_settings))
        noise[knob] = {}
        for q in QUANTITIES:
            sd = np.append(_x(ds, names, q + "_sd"), float(ref[q + "_sd"]))
            noise[knob][q] = fit_noise(x, sd, float(x[-1]), knob=knob, quantity=q).to_dict()
    rate_names = points_of(ds, RATE)
    rate_offset = {}
    f_ref = ref_settings.get("f_o")
    for n in rate_names:
        if f_ref is not None and abs(float(ds.sel(point=n)["value"]) - float(f_ref)) < 1e-12:
            rate_offset = {q: [_finite(ds.sel(point=n)[q + "_dev"]), _finite(ds.sel(point=n)[q + "_dev_se"])]
                           for q in QUANTITIES}
    quantities = {q: {"units": QUANTITIES[q].units, "symbol": QUANTITIES[q].symbol,
                      "tolerance_key": QUANTITIES[q].tolerance, "relative": QUANTITIES[q].relative,
                      "reference_value": _finite(ref[q]), "reference_sd": _finite(ref[q + "_sd"]),
                      "study_tolerance": _finite(tolerance(q, float(ref[q]), options))
                      if QUANTITIES[q].tolerance else None} for q in QUANTITIES}
    wedge_particles = {str(ref_settings.get("wedge_angle_deg")): _finite(ref["n_particles"])}
    for n in points_of(ds, "wedge_angle_deg"):
        wedge_particles[str(float(ds.sel(point=n)["value"]))] = _finite(ds.sel(point=n)["n_particles"])
    return {
        "reference": {"name": ds.attrs["reference"], "settings": ref_settings, "n_seeds": int(ref["n_seeds"]),
                      "dt": _finite(ref["dt"]), "t_max": _finite(ref["t_max"]), "wedge_particles": wedge_particles,
                      "n_particles": _finite(ref["n_particles"]), "cpu_time": _finite(ref["cpu_time"]),
                      "wall_time": _finite(ref["wall_time"]), "dt_over_tc": _finite(ref["dt_over_tc"]),
                      "particle_steps": _finite(ref["particle_steps"])},
        "quantities": quantities,
        "bias": bias,
        "noise": noise,
        "values": {k: [float(ds.sel(point=n)["value"]) for n in points_of(ds, k)] for k in KNOB_MODELS if k != RATE},
        "rate_inertial": _rate_inertial(ds),
        "rate_offset": rate_offset,
        "noise_floor": {q: [_finite(m), _finite(s)] for q, (m, s) in noise_floor(ds).items()},
        "cost": cost_model(ds, ref_settings),
        "noise_sigmas": float(options["noise_sigmas"]),
        "compare": options,
    }
