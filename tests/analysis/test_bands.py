"""Shear-band fits of eq. (2) (Fenistein & van Hecke shape, Luding's fits)."""
import math

import numpy as np
import pytest

from analysis.bands import compute_bands, erf_profile, fit_bands, fit_erf_profile
from analysis.fields import ContinuumFields, FieldSettings, compute_fields

from analysis.synthetic import erf_velocity
from simcore.ncio import open_checked

from .conftest import OMEGA_O

whole_file = FieldSettings.whole_file  # every snapshot of the file: the synthetic runs are short

R_I = 0.0147
TRUE = dict(A=0.51, B=0.49, R_c=0.072, W=0.012)


def _profile(rng, sigma=0.02, n=38):
    r = np.linspace(R_I + 1.25e-3, 0.110 - 1.25e-3, n)
    y = erf_profile(r, **TRUE) + sigma * rng.standard_normal(n)
    return r, y, np.full(n, sigma)


def test_noiseless_profile_is_recovered_exactly():
    r, y, s = _profile(np.random.default_rng(0), sigma=0.0)
    fit = fit_erf_profile(r, y, s + 1e-3, R_i=R_I)
    assert fit.converged and fit.usable and fit.reason == ""
    for k, v in TRUE.items():
        assert getattr(fit, k) == pytest.approx(v, rel=1e-6, abs=1e-9)


def test_noisy_fits_cover_truth_at_nominal_rate():
    hits3, hits1, n_seeds = {k: 0 for k in TRUE}, {k: 0 for k in TRUE}, 300
    for seed in range(n_seeds):
        r, y, s = _profile(np.random.default_rng(seed))
        fit = fit_erf_profile(r, y, s, R_i=R_I)
        assert fit.converged and fit.usable, fit.reason
        for k, v in TRUE.items():
            z = abs(getattr(fit, k) - v) / getattr(fit, k + "_se")
            hits3[k] += z < 3
            hits1[k] += z < 1
    for k in TRUE:
        assert hits3[k] / n_seeds > 0.97, (k, hits3[k])   # nominal 0.997
        assert 0.60 < hits1[k] / n_seeds < 0.76, (k, hits1[k])  # nominal 0.683
    # chi2_red of correctly weighted fits is ~1
    r, y, s = _profile(np.random.default_rng(1))
    assert 0.4 < fit_erf_profile(r, y, s).chi2_red < 2.0


def test_flat_profile_is_rejected_with_reason():
    r = np.linspace(0.02, 0.1, 30)
    fit = fit_erf_profile(r, np.full(30, 0.5) + 1e-3 * np.sin(r * 1e3), np.full(30, 0.01), R_i=R_I)
    assert not fit.converged and not fit.usable and "flat" in fit.reason
    assert math.isnan(fit.R_c)


def test_nan_and_too_few_points_are_flagged():
    r, y, s = _profile(np.random.default_rng(2))
    fit = fit_erf_profile(r, np.full_like(y, np.nan), s)
    assert not fit.converged and "no finite points" in fit.reason and fit.n_points == 0
    y_few = y.copy()
    y_few[4:] = np.nan
    fit = fit_erf_profile(r, y_few, s)
    assert not fit.converged and "too few" in fit.reason and fit.n_points == 4
    y_some = y.copy()
    y_some[::5] = np.nan  # some NaN bins: fitted on the rest
    fit = fit_erf_profile(r, y_some, s, R_i=R_I)
    assert fit.usable and fit.n_points == int(np.isfinite(y_some).sum())
    assert abs(fit.R_c - TRUE["R_c"]) < 4 * fit.R_c_se


def test_band_touching_inner_wall_is_rejected():
    r = np.linspace(R_I + 1.25e-3, 0.109, 38)
    y = erf_profile(r, 0.5, 0.5, 0.03, 0.012)  # R_c - 2W = 0.006 < R_i
    fit = fit_erf_profile(r, y, np.full_like(r, 0.01), R_i=R_I)
    assert fit.converged and not fit.usable and "inner wall" in fit.reason
    assert fit.R_c == pytest.approx(0.03, rel=1e-3)


def test_fit_bands_on_fields_of_an_erf_flow(tmp_path, make_snapshots):
    R_c, W = 0.07, 0.015
    ds = make_snapshots(30000, 6, seed=4, velocity_noise=2e-4, v_phi_fn=erf_velocity(OMEGA_O, R_c, W))
    snap = tmp_path / "shear.nc"
    ds.to_netcdf(snap, engine="netcdf4")
    fields_path = compute_fields(snap, tmp_path / "fields.nc", whole_file(n_blocks=6))
    bands_path = compute_bands(fields_path, tmp_path / "bands.nc")
    out = open_checked(bands_path, "bands")
    assert out.R_c.dims == ("z",) and out.reason.dims == ("z",)
    good = out.usable.values == 1
    assert good.sum() >= 8
    # bin averaging widens the band slightly: W^2 + dr^2/6 (uniform cell of width dr, then erf)
    assert np.allclose(out.R_c.values[good], R_c, atol=1e-3)
    assert np.allclose(out.W.values[good], W, rtol=0.05)
    assert int(out.surface_usable) == 1 and float(out.surface_R_c) == pytest.approx(R_c, abs=2e-3)
    for name in out.data_vars:
        assert out[name].attrs.get("units") is not None and out[name].attrs.get("long_name"), name
    # rigid rotation: every height flat -> rejected with a reason, no exception
    rigid_run = make_snapshots(5000, 2, v_phi_fn=lambda r, z: OMEGA_O * r)
    rigid = ContinuumFields(whole_file()).compute(rigid_run).to_dataset()
    flat = fit_bands(rigid)
    assert (flat.usable.values == 0).all() and all(("flat" in s) or ("few" in s) or ("no finite" in s)
                                                     for s in flat.reason.values)
