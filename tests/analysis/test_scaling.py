"""Scaling of the surface band with fill height: (R_s - R_c)/R_s = (H/R_s)^(5/2) (Fenistein & van Hecke)."""
import math

import numpy as np
import pytest
import xarray as xr

from analysis.scaling import compute_scaling, fit_scaling
from simcore.ncio import open_checked, provenance_attrs, write_dataset_atomic

R_S, R_I = 0.085, 0.0147


def _bands(H, R_c, W, R_c_se=2e-4, W_se=2e-4, usable=1, mu=0.4, reason=""):
    ds = xr.Dataset({"surface_R_c": ((), R_c), "surface_R_c_se": ((), R_c_se), "surface_W": ((), W),
                     "surface_W_se": ((), W_se), "surface_usable": ((), np.int8(usable)),
                     "surface_reason": ((), reason)})
    ds.attrs.update(R_s=R_S, R_i=R_I, fill_height=H, mu=mu)
    return ds


def _family(Hs, beta, rng=None, se=2e-4, alpha=1.0, c=0.4):
    out = []
    for H in Hs:
        R_c = R_S * (1 - (H / R_S) ** beta) + (0 if rng is None else se * rng.standard_normal())
        W = c * H ** alpha * (1 if rng is None else 1 + 0.01 * rng.standard_normal())
        out.append(_bands(H, R_c, W, R_c_se=se, W_se=0.01 * W))
    return out


def test_beta_and_alpha_recovered_from_exact_family():
    Hs = [0.01, 0.02, 0.03, 0.04, 0.045]
    out = fit_scaling(_family(Hs, 2.1))
    assert int(out.fit_ok) == 1 and int(out.n_used) == 5
    assert float(out.beta) == pytest.approx(2.1, rel=1e-6)
    assert float(out.beta_free) == pytest.approx(2.1, rel=1e-5)
    assert float(out.prefactor_free) == pytest.approx(1.0, rel=1e-5)
    assert float(out.alpha) == pytest.approx(1.0, rel=1e-6)
    # agreement: 1 - mean |x^2.1 - x^2.5| / x^2.5, computed independently
    x = np.array(Hs) / R_S
    assert float(out.agreement) == pytest.approx(1 - np.mean(np.abs(x ** 2.1 - x ** 2.5) / x ** 2.5), rel=1e-9)
    assert float(fit_scaling(_family(Hs, 2.5)).agreement) == pytest.approx(1.0, abs=1e-9)


def test_beta_ci_covers_truth_over_noisy_families():
    Hs = np.linspace(0.015, 0.048, 6)
    inside = 0
    for seed in range(200):
        out = fit_scaling(_family(Hs, 2.5, rng=np.random.default_rng(seed)))
        inside += float(out.beta_ci_low) <= 2.5 <= float(out.beta_ci_high)
        assert float(out.beta_ci_low) < float(out.beta) < float(out.beta_ci_high)
    assert 0.90 <= inside / 200 <= 0.99  # nominal 0.95


def test_excluded_heights_and_reasons():
    sets = _family([0.02, 0.03, 0.04], 2.5)
    sets.append(_bands(0.06, 0.02, 0.01))           # H/R_s = 0.71 > 0.6 and R_c - 2W < R_i
    sets.append(_bands(0.035, math.nan, math.nan, usable=0, reason="flat profile"))
    out = fit_scaling(sets)
    assert out.H.values.tolist() == sorted(out.H.values.tolist())
    used = dict(zip(out.H.values.round(4), out.used.values, strict=True))
    reason = dict(zip(out.H.values.round(4), out.reason.values, strict=True))
    assert used[0.06] == 0 and "H/R_s" in reason[0.06] and "R_i" in reason[0.06]
    assert used[0.035] == 0 and "flat profile" in reason[0.035]
    assert int(out.n_used) == 3 and float(out.beta) == pytest.approx(2.5, rel=1e-6)


def test_fewer_than_two_heights_is_flagged_not_raised(tmp_path):
    out = fit_scaling([_bands(0.03, R_S * (1 - (0.03 / R_S) ** 2.5), 0.01)])
    assert int(out.fit_ok) == 0 and "fewer than 2" in str(out.fit_reason.values)
    assert math.isnan(float(out.beta)) and math.isnan(float(out.agreement))
    out = fit_scaling([_bands(0.07, 0.05, 0.01), _bands(0.03, math.nan, math.nan, usable=0)])
    assert int(out.fit_ok) == 0 and int(out.n_used) == 0
    # two heights: beta with CI (1 dof), alpha exact without CI
    out = fit_scaling(_family([0.02, 0.04], 2.3, rng=np.random.default_rng(0)))
    assert int(out.fit_ok) == 1 and np.isfinite(float(out.beta_ci_high)) and math.isnan(float(out.alpha_ci_low))
    with pytest.raises(ValueError, match="mu"):
        fit_scaling([_bands(0.02, 0.08, 0.01, mu=0.0), _bands(0.03, 0.07, 0.01, mu=0.4)])


def test_compute_scaling_writes_schema_file(tmp_path):
    paths = []
    for i, ds in enumerate(_family([0.02, 0.03, 0.04], 2.4)):
        paths.append(write_dataset_atomic(ds, tmp_path / f"bands{i}.nc", provenance_attrs("bands")))
    out = open_checked(compute_scaling(paths, tmp_path / "scaling.nc"), "scaling")
    assert out.R_c.dims == ("H",) and float(out.beta) == pytest.approx(2.4, rel=1e-6)
    for name in out.data_vars:
        assert out[name].attrs.get("units") is not None and out[name].attrs.get("long_name"), name
