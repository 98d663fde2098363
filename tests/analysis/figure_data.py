"""Small hand-made fields / bands / ensemble / scaling datasets with known values, for the figure and report tests."""
import json
import math

import numpy as np
import xarray as xr

from analysis.ensemble import ensemble_dataset
from analysis.scaling import fit_scaling
from analysis.synthetic import make_scene_dict
from analysis.bands import erf_profile

FIELD_NAMES = ("nu", "C", "trF", "gamma_dot", "p", "tau", "tau_over_p", "I", "viscosity", "v_phi", "omega")


def _scene_json(mu, fill_height, packing_seed):
    scene = make_scene_dict(mu=mu, fill_height=fill_height)
    scene["filling"]["seed"] = int(packing_seed)
    return json.dumps(scene)


def shear_tilt(z, fill_height):
    """The fixture's shear-plane normal angle theta (rad) at height z (m): 0.2 rad at the bottom, 1.0 at H."""
    return 0.2 + 0.8 * np.asarray(z) / fill_height


def make_fields(mu=0.4, *, tau_over_p=0.3, g2=1.1, fill_height=0.037, nr=30, nz=14, all_nan=False, seed=0,
                packing_seed=1, surface_height=None, spin_offset=math.pi / 2):
    """Fields on the paper's cell (R_o = 0.110 m, f_o = 0.01 s-1): nu, C varying, trF = g2 nu C exactly,
    p = 100 + 5000 (H - z) Pa, |tau| = tau_over_p p, gamma_dot peaked at r = 0.07 m, v_phi an erf band;
    (d1, d2) = gamma_dot (cos theta, sin theta) with theta = ``shear_tilt(z)``, (sigma_rphi, sigma_zphi) = |tau|
    (cos theta, sin theta); for mu > 0 the spin (spin_r, spin_z) = 0.5 gamma_dot (cos, sin)(theta + spin_offset),
    for mu = 0 no spin (rotation off), as the runs write it."""
    rng = np.random.default_rng(seed)
    scene = make_scene_dict(mu=mu, fill_height=fill_height)
    r = np.linspace(0.0147 + 1.6e-3, 0.110 - 1.6e-3, nr)
    z = np.linspace(1.4e-3, fill_height - 1.4e-3, nz)
    R, Z = np.meshgrid(r, z, indexing="ij")
    omega_o = 2 * math.pi * 0.01
    nu = 0.6 + 0.05 * rng.uniform(size=R.shape)
    C = 5.5 + 1.0 * rng.uniform(size=R.shape)
    trF = g2 * nu * C
    p = 100.0 + 5000.0 * (fill_height - Z)
    tau = tau_over_p * p
    gd = 0.001 + 0.1 * np.exp(-((R - 0.07) / 0.01) ** 2)
    I = gd * 2e-3 * np.sqrt(2000.0 / p)
    v_phi = R * omega_o * erf_profile(R, 0.5, 0.5, 0.07, 0.012)
    theta = shear_tilt(Z, fill_height)
    values = dict(nu=nu, C=C, trF=trF, gamma_dot=gd, p=p, tau=tau, tau_over_p=tau / p, I=I, viscosity=tau / gd,
                  v_phi=v_phi, omega=v_phi / R, d1=gd * np.cos(theta), d2=gd * np.sin(theta), theta=theta,
                  sigma_rphi=tau * np.cos(theta), sigma_zphi=tau * np.sin(theta))
    if mu > 0:
        values.update(spin_r=0.5 * gd * np.cos(theta + spin_offset), spin_z=0.5 * gd * np.sin(theta + spin_offset))
    data = {}
    for name, arr in values.items():
        arr = np.full(R.shape, np.nan) if all_nan else arr
        data[name] = (("r", "z"), arr)
        data[name + "_se"] = (("r", "z"), np.full(R.shape, np.nan) if all_nan else 0.01 * np.abs(arr) + 1e-4)
    h = np.full(nr, np.nan if all_nan else (fill_height if surface_height is None else surface_height))
    data["surface_height"] = (("r",), h)
    data["v_phi_surface"] = (("r",), np.full(nr, np.nan) if all_nan else v_phi[:, -1])
    data["v_phi_surface_se"] = (("r",), np.full(nr, np.nan) if all_nan else 1e-4 + 0 * r)
    ds = xr.Dataset(data, coords={"r": r, "z": z})
    g = scene["geometry"]
    ds.attrs.update(Omega_o=omega_o, R_i=g["R_i"], R_s=g["R_s"], R_o=g["R_o"], wedge_angle_deg=90.0,
                    d0=2e-3, material_density=2000.0, scene=_scene_json(mu, fill_height, packing_seed))
    return ds


def make_bands(mu=0.4, *, R_c=0.07, W=0.012, A=0.51, B=0.49, fill_height=0.037, nz=5, all_nan=False,
               packing_seed=1, se_fraction=0.01, height_measured=None, z=None):
    """A ringshear.bands-like dataset with known surface and per-height parameters."""
    nan = math.nan
    v = (lambda x: nan) if all_nan else (lambda x: x)
    ok = 0 if all_nan else 1
    z = np.linspace(2e-3, fill_height - 2e-3, nz) if z is None else np.asarray(z)
    nz = z.size
    data = {}
    for name, val in (("A", A), ("B", B), ("R_c", R_c), ("W", W)):
        data[name] = (("z",), np.full(nz, v(val)))
        data[name + "_se"] = (("z",), np.full(nz, v(se_fraction * val)))
        data["surface_" + name] = ((), v(val))
        data["surface_" + name + "_se"] = ((), v(se_fraction * val))
    data.update(usable=(("z",), np.full(nz, ok, np.int8)), converged=(("z",), np.full(nz, ok, np.int8)),
                reason=(("z",), np.array([""] * nz)), surface_usable=((), np.int8(ok)),
                surface_converged=((), np.int8(ok)), surface_reason=((), "" if ok else "no finite points"),
                surface_height_median=((), v(fill_height if height_measured is None else height_measured)))
    ds = xr.Dataset(data, coords={"z": z})
    ds.attrs.update(R_i=0.0147, R_s=0.085, R_o=0.110, Omega_o=2 * math.pi * 0.01, fill_height=fill_height, mu=mu,
                    scene=_scene_json(mu, fill_height, packing_seed))
    return ds


def make_ensemble(mu=0.4, *, seeds=(1, 2, 3), R_c=0.07, R_c_spread=0.0, fields=True, fill_height=0.037,
                  height_measured=None, all_nan=False, fields_kw=None, **bands_kw):
    """An ensemble of ``len(seeds)`` synthetic runs: seed k has surface R_c = R_c + R_c_spread (k - mean)
    (known mean R_c and sample sd R_c_spread sqrt(sum (k - mean)^2/(n-1))), the same fields otherwise."""
    offsets = np.arange(len(seeds)) - (len(seeds) - 1) / 2
    flds = [make_fields(mu, fill_height=fill_height, packing_seed=s, all_nan=all_nan, seed=s,
                        surface_height=height_measured, **(fields_kw or {})) if fields else None for s in seeds]
    bands = [make_bands(mu, R_c=R_c + R_c_spread * o, fill_height=fill_height, packing_seed=s, all_nan=all_nan,
                        height_measured=height_measured, z=None if f is None else f["z"].values, **bands_kw)
             for s, o, f in zip(seeds, offsets, flds, strict=True)]
    return ensemble_dataset(bands, flds)


def make_scaling(mu=0.4, beta=2.5, heights=(0.02, 0.03, 0.04, 0.06), all_nan=False, seeds=(1,), se_fraction=0.01):
    """Scaling from ensembles whose surface R_c follow (R_s - R_c)/R_s = (H/R_s)^beta exactly; W = 0.3 H; within-run
    SEs ``se_fraction`` of each parameter."""
    R_s = 0.085
    ens = [make_ensemble(mu, seeds=seeds, R_c=R_s * (1 - (h / R_s) ** beta), W=0.3 * h, fill_height=h,
                         fields=False, all_nan=all_nan, se_fraction=se_fraction) for h in heights]
    return fit_scaling(ens, bin_width=0.0025)   # the ensembles have no fields: the campaign's radial bin


def with_windows(ens, *, n_window=6, t_end=3.0, n_average=3, settle=2e-3, tau_t=0.5, drift=True):
    """``ens`` with per-seed surface fits over ``n_window`` consecutive sub-windows of [0, t_end] s, the last
    ``n_average`` inside the averaging window: R_c(t) = R_c of the seed + ``settle`` exp(-t/tau_t) (m), W(t) =
    W of the seed (1 + exp(-t/tau_t)), within-run SEs 1e-4 m, the first window of seed 0 unusable; with
    ``drift`` also surface_R_c_drift_per_seed = (seed index + 1) 1e-4 m, SE 5e-5 m (and W's: half of those)."""
    edges = np.linspace(0.0, t_end, n_window + 1)
    t = 0.5 * (edges[:-1] + edges[1:])
    Rc = ens["surface_R_c_per_seed"].values[:, None] + settle * np.exp(-t / tau_t)[None, :]
    W = ens["surface_W_per_seed"].values[:, None] * (1 + np.exp(-t / tau_t))[None, :]
    usable = np.ones(Rc.shape, np.int8)
    usable[0, 0] = 0
    sw = ("seed", "window")
    out = ens.assign(window_t0=("window", edges[:-1]), window_t1=("window", edges[1:]),
                     window_in_average=("window", (np.arange(n_window) >= n_window - n_average).astype(np.int8)),
                     surface_R_c_t_per_seed=(sw, Rc), surface_W_t_per_seed=(sw, W),
                     surface_R_c_t_per_seed_se=(sw, np.full(Rc.shape, 1e-4)),
                     surface_W_t_per_seed_se=(sw, np.full(Rc.shape, 1e-4)), surface_usable_t_per_seed=(sw, usable))
    if drift:
        k = np.arange(ens.sizes["seed"]) + 1.0
        for p, f in (("R_c", 1.0), ("W", 0.5)):
            out[f"surface_{p}_drift_per_seed"] = ("seed", f * 1e-4 * k, {"units": "m"})
            out[f"surface_{p}_drift_per_seed_se"] = ("seed", f * 5e-5 + 0 * k, {"units": "m"})
    return out
