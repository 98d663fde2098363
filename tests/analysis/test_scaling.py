"""Scaling of the surface band with fill height from seed ensembles: (R_s - R_c)/R_s = a (H/R_s)^(5/2)
(Fenistein & van Hecke), fitted against the measured H with the errors max(across-seed SE, within-run SE)."""
import math

import numpy as np
import pytest

from analysis.files import open_output
from analysis.scaling import (
    ERROR_MODEL_DEFINITION, compute_scaling, fit_prefactor, fit_scaling, prefactor_weights,
)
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


# ----------------------------------------------------------------------------- the error model, leverage, offset

LUCKY_HEIGHTS = (0.016, 0.022, 0.028, 0.034, 0.040, 0.046)


def _lucky_family():
    """Six heights on the exact law a = 0.9. Seed k of height H has R_c = law + m(H) + sigma(H) (k - 2): seed
    scatter sd sigma(H) = 0.3 mm (H/16 mm)^2 (growing with H), means m(H) off the law by +-1 or +-0.5 of their
    true SE sigma/sqrt(3), within-run SE s = 0.18 mm at every height. At H = 16 mm the three seeds agree to 1e-5 m
    (across-seed SE 2.9e-6 m), the mean still off the law by one true SE: the lucky triple."""
    z = (1.0, -1.0, 0.5, -0.5, 1.0, -1.0)
    sets = []
    for i, H in enumerate(LUCKY_HEIGHTS):
        sigma = 0.3e-3 * (H / 0.016) ** 2
        R_c = R_S * (1 - 0.9 * (H / R_S) ** 2.5) + z[i] * sigma / math.sqrt(3)
        sets.append(make_ensemble(0.0, seeds=(1, 2, 3), R_c=R_c, R_c_spread=5e-6 if i == 0 else sigma, W=0.3 * H,
                                  fill_height=H, height_measured=H, fields=False, se_fraction=0.18e-3 / R_c))
    return sets


def test_a_lucky_triple_of_seeds_cannot_carry_the_prefactor_fit():
    out = fit_scaling(_lucky_family())
    assert float(out.R_c_se[0]) < 1e-5 and float(out.R_c_err[0]) == pytest.approx(0.18e-3, rel=1e-9)
    np.testing.assert_allclose(out.R_c_err.values, np.fmax(out.R_c_se.values, out.R_c_run_se.values))
    np.testing.assert_allclose(out.R_c_err.values[1:], out.R_c_se.values[1:])   # scatter above the floor there
    assert out.error_floor_used.values.tolist() == [1, 0, 0, 0, 0, 0]
    np.testing.assert_allclose(out["shift_se"].values, out.R_c_err.values / R_S)
    w = out.prefactor_weight.values
    assert w.max() <= 1 / 3 and float(out.prefactor_weight_max) == pytest.approx(w.max())
    a, se = float(out.prefactor), float(out.prefactor_se)
    assert abs(a - 0.9) < 3 * se
    # the old model, the across-seed SE alone: the lucky height takes the fit and drags a off the law
    x, y, sy = out.H_over_R_s.values, out["shift"].values, out.R_c_se.values / R_S
    a_old, se_old, _ = fit_prefactor(x, y, sy)
    w_old = prefactor_weights(x, sy, a=float(a_old))
    assert w_old[0] > 0.5 and abs(float(a_old) - 0.9) > 3 * float(se_old)
    assert "2 degrees of freedom" in out.attrs["error_model"] == ERROR_MODEL_DEFINITION
    assert "max(across-seed SE, mean within-run SE)" in out.attrs["error_source"]


def test_leverage_sums_to_one_over_the_used_heights():
    sets = _family([0.02, 0.03, 0.04, 0.045], a=0.9, spread=2e-4)
    sets.append(make_ensemble(R_c=0.02, W=0.01, fill_height=0.06, fields=False))   # excluded: H/R_s > 0.6
    out = fit_scaling(sets)
    used = out.used.values.astype(bool)
    assert used.tolist() == [True, True, True, True, False]
    for name in ("prefactor_weight", "beta_weight"):
        w = out[name].values
        assert w[used].sum() == pytest.approx(1.0, abs=1e-12) and np.all(w[~used] == 0) and np.all(w >= 0)
        assert float(out[f"{name}_max"]) == pytest.approx(w.max())
    # equal relative errors (se_fraction 1 % of R_c, above the 2e-4 m seed scatter): information ~ x^5
    x, e = out.H_over_R_s.values[used], out.R_c_err.values[used]
    expected = x ** 5 / e ** 2
    np.testing.assert_allclose(out.prefactor_weight.values[used], expected / expected.sum(), rtol=1e-9)


def test_free_offset_fit_recovers_offset_and_prefactor():
    """(R_s - R_c)/R_s = delta + a (H/R_s)^(5/2) with delta = 0.014 (band 1.2 mm inside R_s at the bottom)."""
    delta, a = 0.014, 0.98
    Hs = [0.015, 0.022, 0.03, 0.038, 0.045]
    sets = [make_ensemble(0.0, R_c=R_S * (1 - delta - a * (H / R_S) ** 2.5), R_c_spread=1e-5, W=0.3 * H,
                          fill_height=H, fields=False) for H in Hs]
    out = fit_scaling(sets)
    assert float(out.offset) == pytest.approx(delta, rel=1e-6) and float(out.offset_se) > 0
    assert float(out.prefactor_offset_fit) == pytest.approx(a, rel=1e-6)
    assert float(out.prefactor_offset_fit_ci_low) < a < float(out.prefactor_offset_fit_ci_high)
    assert float(out.offset_chi2_red) == pytest.approx(0.0, abs=1e-9)
    assert float(out.prefactor) > a + 0.05          # the pure law takes the offset into a
    for k in ("beta_free_ci_low", "beta_free_ci_high", "prefactor_free_se"):
        assert np.isfinite(float(out[k])), k
    assert float(out.beta_free_ci_low) < float(out.beta_free) < float(out.beta_free_ci_high)
    two = fit_scaling(sets[:2])
    assert math.isnan(float(two.offset)) and "free-offset" in str(two.fit_reason.values)


def _bin_family(se_fraction=1e-4):
    """a = 0.9 at H = 20, 30, 40 mm, a = 0.5 at H = 10 mm, whose expected shift (0.40 mm) is below a 1 mm bin
    but far above 2 errors of R_c (8 um)."""
    return [make_ensemble(R_c=R_S * (1 - (0.5 if H == 0.01 else 0.9) * (H / R_S) ** 2.5), R_c_spread=1e-6,
                          W=0.3 * H, fill_height=H, fields=False, se_fraction=se_fraction)
            for H in (0.01, 0.02, 0.03, 0.04)]


def test_agreement_above_bin_leaves_out_heights_whose_law_shift_is_below_a_bin():
    out = fit_scaling(_bin_family(), bin_width=1e-3)
    assert out.attrs["bin_width"] == pytest.approx(1e-3) and "keyword" in out.attrs["bin_width_source"]
    assert out.above_bin.values.tolist() == [0, 1, 1, 1] and int(out.n_agreement_above_bin) == 3
    assert out.agreement_resolved.values.tolist() == [1, 1, 1, 1]
    np.testing.assert_allclose(out.agreement_term.values, [0.5, 0.1, 0.1, 0.1], rtol=1e-6)
    assert float(out.agreement_above_bin) == pytest.approx(0.9, rel=1e-6)
    assert float(out.agreement) == pytest.approx(0.8, rel=1e-6)                   # 2-error criterion keeps 10 mm
    assert float(out.agreement_all_heights) == pytest.approx(0.8, rel=1e-6)
    rel = (out.R_c_err.values / R_S / out.shift_law.values)[1:]
    assert float(out.agreement_above_bin_se) == pytest.approx(np.sqrt(np.sum(rel ** 2)) / 3, rel=1e-12)
    # the ensembles' r coordinate (spacing 0.25 mm here) decides over the keyword: every height above a bin
    r = np.arange(0.015, 0.110, 0.25e-3)
    gridded = fit_scaling([e.assign_coords(r=r) for e in _bin_family()], bin_width=1e-3)
    assert gridded.attrs["bin_width"] == pytest.approx(0.25e-3) and "r coordinate" in gridded.attrs["bin_width_source"]
    assert gridded.above_bin.values.tolist() == [1, 1, 1, 1]
    assert float(gridded.agreement_above_bin) == pytest.approx(0.8, rel=1e-6)
    unknown = fit_scaling(_bin_family())
    assert math.isnan(float(unknown.agreement_above_bin)) and "bin width unknown" in str(unknown.fit_reason.values)
