"""Scaling of the surface band with fill height from seed ensembles: (R_s - R_c)/R_s = a (H/R_s)^(5/2)
(Fenistein & van Hecke), fitted against the measured H with across-seed errors."""
import math

import numpy as np
import pytest

from analysis.files import open_output
from analysis.scaling import compute_scaling, fit_prefactor, fit_scaling
from simcore.ncio import provenance_attrs, write_dataset_atomic

from .figure_data import make_ensemble

R_S, R_I = 0.085, 0.0147


def _family(Hs, beta=2.5, *, a=1.0, spread=0.0, seeds=(1, 2, 3), measured=1.0, alpha=1.0, c=0.3, mu=0.4):
    """Ensembles whose mean surface R_c follows a (H_measured/R_s)^beta, H_measured = measured x H_nominal."""
    out = []
    for H in Hs:
        Hm = measured * H
        R_c = R_S * (1 - a * (Hm / R_S) ** beta)
        s = spread[H] if isinstance(spread, dict) else spread
        out.append(make_ensemble(mu, seeds=seeds, R_c=R_c, R_c_spread=s, W=c * Hm ** alpha, fill_height=H,
                                 height_measured=Hm, fields=False))
    return out


def test_exact_family_is_recovered():
    Hs = [0.01, 0.02, 0.03, 0.04, 0.045]
    out = fit_scaling(_family(Hs, 2.1))
    assert int(out.fit_ok) == 1 and int(out.n_used) == 5
    assert float(out.beta) == pytest.approx(2.1, rel=1e-6)
    assert float(out.beta_free) == pytest.approx(2.1, rel=1e-5) and float(out.prefactor_free) == pytest.approx(1.0)
    assert float(out.alpha) == pytest.approx(1.0, rel=1e-6)
    x = np.array(Hs) / R_S
    assert float(out.agreement_all_heights) == pytest.approx(1 - np.mean(np.abs(x ** 2.1 - x ** 2.5) / x ** 2.5))
    exact = fit_scaling(_family(Hs, 2.5, a=0.8))
    assert float(exact.prefactor) == pytest.approx(0.8, rel=1e-9) and float(exact.agreement) == pytest.approx(0.8)
    assert "mean relative deviation" in out.attrs["agreement_definition"] and "a = 1" in out.attrs[
        "prefactor_definition"]


def test_prefactor_ci_covers_the_truth_in_95_percent_of_draws():
    """4000 synthetic R_c(H) families drawn at once (fit_prefactor is vectorised over rows): a = 0.9, six
    heights, noise of the shift and of the measured H with the errors the fit is given."""
    rng = np.random.default_rng(7)
    n, a_true = 4000, 0.9
    x = np.linspace(0.15, 0.55, 6)
    sy, sx = 0.002 + 0.01 * x ** 2.5, 0.01 * x
    x_obs = x + sx * rng.standard_normal((n, x.size))
    y = a_true * x ** 2.5 + sy * rng.standard_normal((n, x.size))
    a, se, _ = fit_prefactor(x_obs, y, np.broadcast_to(sy, y.shape), np.broadcast_to(sx, y.shape))
    inside = np.abs(a - a_true) <= 1.959964 * se
    assert a.shape == (n,) and abs(np.mean(a) - a_true) < 3 * np.std(a) / math.sqrt(n) + 2e-3
    assert 0.93 <= inside.mean() <= 0.985, inside.mean()
    # without the error of H in the weights the intervals are too narrow
    a0, se0, _ = fit_prefactor(x_obs, y, np.broadcast_to(sy, y.shape))
    assert (np.abs(a0 - a_true) <= 1.959964 * se0).mean() < inside.mean()


def test_the_fit_uses_the_measured_height_not_the_nominal_one():
    """Measured H 10 % above the configured one, R_c on the 5/2 law at the measured H: a = 1 and beta = 5/2
    only if the fit reads the measured H (against the nominal one a would be 1.1^2.5 = 1.27)."""
    Hs = [0.015, 0.025, 0.035, 0.045]
    out = fit_scaling(_family(Hs, measured=1.1))
    np.testing.assert_allclose(out.H.values, 1.1 * np.array(Hs))
    np.testing.assert_allclose(out.H_nominal.values, Hs)
    assert float(out.prefactor) == pytest.approx(1.0, rel=1e-6) and float(out.beta) == pytest.approx(2.5, rel=1e-6)
    assert float(out.agreement) == pytest.approx(1.0, abs=1e-9)
    x_nominal = np.array(Hs) / R_S
    a_nominal, _, _ = fit_prefactor(x_nominal, out["shift"].values, out["shift_se"].values + 1e-3)
    assert float(a_nominal) == pytest.approx(1.1 ** 2.5, rel=1e-3)


def test_errors_are_across_seeds_and_the_agreement_skips_unresolved_heights():
    Hs = [0.01, 0.02, 0.03, 0.04]
    # at H = 0.01 m the expected shift is 0.085 (0.01/0.085)^2.5 = 0.40 mm; a 1 mm spread makes its SE 0.58 mm
    spread = {0.01: 1e-3, 0.02: 1e-5, 0.03: 1e-5, 0.04: 1e-5}
    out = fit_scaling(_family(Hs, a=0.9, spread=spread))
    assert out.errors_across_seeds.values.tolist() == [1, 1, 1, 1] and out.n_seeds.values.tolist() == [3] * 4
    assert float(out.R_c_se[0]) == pytest.approx(1e-3 / math.sqrt(3), rel=1e-9)   # sd = spread for 3 seeds
    assert out.agreement_resolved.values.tolist() == [0, 1, 1, 1] and int(out.n_agreement) == 3
    assert float(out.agreement) == pytest.approx(0.9, rel=1e-6)                    # the three resolved heights
    assert float(out.prefactor_ci_low) < 0.9 < float(out.prefactor_ci_high)
    single = fit_scaling(_family(Hs, seeds=(4,)))
    assert single.errors_across_seeds.values.tolist() == [0] * 4 and "within-run" in single.attrs["error_source"]


def test_excluded_heights_and_reasons():
    sets = _family([0.02, 0.03, 0.04])
    sets.append(make_ensemble(R_c=0.02, W=0.01, fill_height=0.06, fields=False))   # H/R_s 0.71, R_c - 2W < R_i
    sets.append(make_ensemble(fill_height=0.035, fields=False, all_nan=True))
    out = fit_scaling(sets)
    reason = dict(zip(out.H_nominal.values.round(4), out.reason.values, strict=True))
    used = dict(zip(out.H_nominal.values.round(4), out.used.values, strict=True))
    assert used[0.06] == 0 and "H/R_s" in reason[0.06] and "R_i" in reason[0.06]
    assert used[0.035] == 0 and "no seed with a usable surface fit" in reason[0.035]
    assert int(out.n_used) == 3 and float(out.beta) == pytest.approx(2.5, rel=1e-6)


def test_fewer_than_two_heights_is_flagged_not_raised():
    out = fit_scaling(_family([0.03]))
    assert int(out.fit_ok) == 0 and "fewer than 2" in str(out.fit_reason.values)
    assert math.isnan(float(out.beta)) and math.isnan(float(out.agreement)) and math.isnan(float(out.prefactor))
    with pytest.raises(ValueError, match="mu"):
        fit_scaling(_family([0.02], mu=0.0) + _family([0.03], mu=0.4))


def test_compute_scaling_writes_schema_file(tmp_path):
    paths = [write_dataset_atomic(e, tmp_path / f"e{i}.nc", provenance_attrs("ensemble"))
             for i, e in enumerate(_family([0.02, 0.03, 0.04], 2.4))]
    out = open_output(compute_scaling(paths, tmp_path / "scaling.nc"), "scaling")
    assert out.R_c.dims == ("H",) and float(out.beta) == pytest.approx(2.4, rel=1e-6)
    for name in out.data_vars:
        assert out[name].attrs.get("units") is not None and out[name].attrs.get("long_name"), name
