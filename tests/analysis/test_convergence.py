"""Is the band still moving? Sub-windows, the time-resolved surface and the stationarity test.

The paper averages "only larger times ... so that the systems quasi-steady state flow is examined"; these tests
check that a surface band moving at a known speed is seen to drift by the imposed amount, that one at rest is
seen at rest, and that the window's own fields do not change with the sub-windows.
"""
import math

import numpy as np
import pytest
import xarray as xr
from scipy.special import erf

from analysis.bands import compute_bands, fit_bands
from analysis.convergence import (MIN_WINDOWS, STATIONARITY_DEFINITION, convergence_arrays, drift_fit,
                                  stationarity_verdict, tile_sub_windows)
from analysis.fields import ContinuumFields, FieldSettings, in_window
from analysis.settings import field_setting_values
from analysis.synthetic import make_synthetic_snapshots, uniform_positions
from simcore.ncio import open_checked, provenance_attrs, write_dataset_atomic

from .conftest import OMEGA_O

R_I, R_O, WEDGE, HEIGHT = 0.0147, 0.110, math.pi / 2, 0.037
R_C0, W0, SPEED = 0.060, 0.010, 2.5e-3        # band centre at t = 0 (m), width (m), imposed speed (m s-1)
T_START, T_END = 2.0, 4.0


def _run_times(n: int = 41, dt: float = 0.1) -> np.ndarray:
    """Snapshot times as a run stores them: sums of time steps, with their rounding (0.30000000000000004 ...)."""
    return np.concatenate([[0.0], np.cumsum(np.full(n - 1, dt))])


def _band_run(speed: float, n_mobile: int = 16384, seed: int = 1) -> xr.Dataset:
    """41 snapshots (every 0.1 s from t = 0) of one fixed placement of the particles, with
    v_phi = r Omega_o (1/2 + 1/2 erf((r - R_c(t))/W)), R_c(t) = R_C0 + speed t: the only thing that changes
    between snapshots is the band, so the sub-windows see its motion and nothing else."""
    rng = np.random.default_rng(seed)
    placed = uniform_positions(rng, n_mobile, R_I, R_O, WEDGE, HEIGHT, 1e-3)
    ds = make_synthetic_snapshots(n_mobile, 41, seed=seed, dt=0.1, positions=np.broadcast_to(placed, (41,) +
                                                                                                placed.shape))
    ds["time"] = ("time", _run_times(), ds["time"].attrs)
    pos, vel = ds["position"].values, ds["velocity"].values.copy()
    r = np.hypot(pos[:, :n_mobile, 0], pos[:, :n_mobile, 1])
    phi = np.arctan2(pos[:, :n_mobile, 1], pos[:, :n_mobile, 0])
    v_phi = r * OMEGA_O * (0.5 + 0.5 * erf((r - (R_C0 + speed * ds["time"].values[:, None])) / W0))
    vel[:, :n_mobile] = np.stack([-np.sin(phi) * v_phi, np.cos(phi) * v_phi, np.zeros_like(r)], axis=-1)
    ds["velocity"] = (ds["velocity"].dims, vel, ds["velocity"].attrs)
    return ds


SETTINGS = FieldSettings(t_start=T_START, t_end=T_END, weighting="centre", z_max=0.045)


@pytest.fixture(scope="module")
def moving_files(tmp_path_factory):
    """Fields and bands files (written as compute_fields writes them, and read back) of a band moving at SPEED."""
    tmp = tmp_path_factory.mktemp("moving")
    fields = ContinuumFields(SETTINGS).compute(_band_run(SPEED)).to_dataset()
    scene = fields.attrs.pop("scene")
    fields = write_dataset_atomic(fields, tmp / "fields.nc", provenance_attrs("fields", scene))
    bands = compute_bands(fields, tmp / "bands.nc")
    return open_checked(fields, "fields"), open_checked(bands, "bands")


@pytest.fixture(scope="module")
def resting():
    """Fields and bands (in memory) of the same band at rest."""
    fields = ContinuumFields(SETTINGS).compute(_band_run(0.0)).to_dataset()
    return fields, fit_bands(fields)


# ----------------------------------------------------------------------------- the tiling

def test_tiling_of_a_2_to_4_s_window_in_snapshots_every_0_1_s_gives_8_windows_of_half_a_second():
    times = _run_times()
    tiles = tile_sub_windows(times, T_START, T_END, 4)
    assert tiles.n == 8 and tiles.length == pytest.approx(0.5)
    assert np.allclose(tiles.t0, np.arange(0.0, 4.0, 0.5)) and np.allclose(tiles.t1, np.arange(0.5, 4.01, 0.5))
    assert np.allclose(tiles.t1 - tiles.t0, 0.5)
    assert tiles.in_average.tolist() == [False] * 4 + [True] * 4
    assert tiles.n_snapshots.tolist() == [5] * 7 + [6]  # half-open [t0, t1), the last one also holds t_end
    assert np.allclose(tiles.time, [0.2, 0.7, 1.2, 1.7, 2.2, 2.7, 3.2, 3.75])
    # the sub-windows inside the window hold exactly its snapshots, each snapshot in one sub-window only
    inside = np.concatenate([m for m, a in zip(tiles.members, tiles.in_average, strict=True) if a])
    assert sorted(inside) == np.flatnonzero(in_window(times, T_START, T_END)).tolist()
    every = np.concatenate(tiles.members)
    assert every.size == np.unique(every).size == 41


def test_tiling_keeps_whole_sub_windows_with_two_snapshots_only():
    times = _run_times()
    # L = 0.5 s back from 1.2 s: [0.2, 0.7), [0.7, 1.2); [-0.3, 0.2) is not whole
    tiles = tile_sub_windows(times, 1.2, 3.2, 4)
    assert np.allclose(tiles.t0, [0.2, 0.7, 1.2, 1.7, 2.2, 2.7]) and tiles.in_average.sum() == 4
    # sub-windows of 0.15 s hold 1 or 2 snapshots: the ones with 1 are left out
    short = tile_sub_windows(times, 3.4, 4.0, 4)
    assert (short.n_snapshots >= 2).all() and short.n < 4 + int(3.4 / 0.15)
    # t_end = inf: up to the last snapshot; no length, no sub-window
    assert tile_sub_windows(times, 2.0, math.inf, 4).t1[-1] == pytest.approx(4.0)
    assert tile_sub_windows(times, 2.0, 2.0, 4).n == 0
    with pytest.raises(ValueError, match="n_sub"):
        tile_sub_windows(times, 2.0, 4.0, 0)


# ----------------------------------------------------------------------------- the drift statistics

def test_drift_of_points_on_a_known_line_is_slope_times_span_with_the_fits_error():
    t = np.array([2.2, 2.7, 3.2, 3.75])
    se = np.array([1e-4, 2e-4, 1e-4, 2e-4])
    fit = drift_fit(t, 0.06 + 2.5e-3 * t, se, 2.0)
    assert fit.drift == pytest.approx(5e-3, rel=1e-12) and fit.chi2_red == pytest.approx(0.0, abs=1e-12)
    w = 1 / se ** 2
    sxx = np.sum(w * (t - np.sum(w * t) / np.sum(w)) ** 2)
    assert fit.birge == 1.0 and fit.drift_se == pytest.approx(2.0 / math.sqrt(sxx), rel=1e-12)
    # residuals of +-3 SE alternating: chi2_red > 1 inflates the SE by its square root (the Birge ratio)
    noisy = drift_fit(t, 0.06 + 2.5e-3 * t + 3 * se * np.array([1, -1, 1, -1]), se, 2.0)
    assert noisy.chi2_red > 1 and noisy.birge == pytest.approx(math.sqrt(noisy.chi2_red))
    assert noisy.drift_se == pytest.approx(math.sqrt(noisy.chi2_red) * 2.0 / math.sqrt(sxx), rel=1e-12)
    # non-finite points are left out; fewer than 3 left: no drift
    assert drift_fit(t, [0.06, np.nan, 0.061, 0.062], se, 2.0).n == 3
    assert math.isnan(drift_fit(t[:2], t[:2], se[:2], 2.0).drift) and drift_fit(t[:2], t[:2], se[:2], 2.0).n == 2


def test_drift_error_covers_the_true_drift_at_its_nominal_rate():
    """4000 made-up runs of 8 sub-windows, true slope 1e-3 m/s, Gaussian errors of the stated size: the drift
    lies within 2 SE of the truth in about 95 % (a little more: the Birge ratio only ever widens)."""
    rng = np.random.default_rng(7)
    t = np.linspace(2.25, 3.75, 8)
    se = np.full(8, 2e-4)
    inside = 0
    for _ in range(4000):
        fit = drift_fit(t, 0.06 + 1e-3 * t + se * rng.standard_normal(8), se, 2.0)
        inside += abs(fit.drift - 2e-3) <= 2 * fit.drift_se
    assert 0.95 <= inside / 4000 <= 0.985


def test_verdict_is_1_at_rest_0_when_drifting_and_minus_1_without_enough_sub_windows():
    at_rest = drift_fit([1, 2, 3, 4], [0.06, 0.06, 0.06, 0.06], [1e-4] * 4, 4.0)
    moving = drift_fit([1, 2, 3, 4], [0.060, 0.061, 0.062, 0.063], [1e-4] * 4, 4.0)
    assert stationarity_verdict({"R_c": at_rest, "W": at_rest}) == (1, "")
    code, why = stationarity_verdict({"R_c": at_rest, "W": moving})
    assert code == 0 and "W drifts 4 mm" in why and "R_c" not in why
    code, why = stationarity_verdict({"R_c": drift_fit([1, 2], [0.06, 0.06], [1e-4] * 2, 4.0), "W": at_rest})
    assert code == -1 and f">= {MIN_WINDOWS}" in why and "R_c" in why
    assert "Birge" in STATIONARITY_DEFINITION and "2 SE" in STATIONARITY_DEFINITION


# ----------------------------------------------------------------------------- fields and bands

def test_a_moving_band_drifts_by_the_imposed_amount_and_is_not_stationary(moving_files):
    fields, bands = moving_files
    assert fields.v_phi_surface_t.dims == ("window", "r") and fields.sizes["window"] == 8
    assert fields.window_snapshots.values.tolist() == [5] * 7 + [6]
    assert fields.window_in_average.values.tolist() == [0] * 4 + [1] * 4
    for name in ("window_t0", "window_t1", "window_time", "window_in_average"):
        assert np.array_equal(bands[name].values, fields[name].values), name
    assert (bands.surface_usable_t.values == 1).all()
    # each sub-window sees the centre of its mean time (within the cell-averaging bias of a fixed placement)
    assert np.allclose(bands.surface_R_c_t.values, R_C0 + SPEED * bands.window_time.values, atol=2e-4)
    imposed = SPEED * (T_END - T_START)
    drift, se = float(bands.surface_R_c_drift), float(bands.surface_R_c_drift_se)
    assert abs(drift - imposed) <= se < 0.05 * imposed
    assert abs(float(bands.surface_W_drift)) <= 2 * float(bands.surface_W_drift_se)
    assert int(bands.stationary) == 0 and "R_c drifts" in str(bands.stationarity_reason.values)
    assert bands.attrs["stationarity_definition"] == STATIONARITY_DEFINITION
    for name in list(fields.data_vars) + list(bands.data_vars):
        ds = fields if name in fields else bands
        assert ds[name].attrs.get("units") and ds[name].attrs.get("long_name"), name
    assert "jackknife" in fields.v_phi_surface_t_se.attrs["long_name"]


def test_a_band_at_rest_is_stationary(resting):
    fields, bands = resting
    assert (bands.surface_usable_t.values == 1).all()
    assert np.allclose(bands.surface_R_c_t.values, R_C0, atol=2e-4)
    assert abs(float(bands.surface_R_c_drift)) < 1e-9 and abs(float(bands.surface_W_drift)) < 1e-9
    assert float(bands.surface_R_c_drift_se) > 0 and float(bands.surface_W_drift_se) > 0
    assert int(bands.stationary) == 1 and str(bands.stationarity_reason.values) == ""


def test_sub_window_profile_is_the_surface_of_a_fields_average_over_that_sub_window():
    """Before and inside the window, a sub-window's profile and its SE are what the fields of that sub-window
    alone give (same grid; n_blocks = its snapshots: the block jackknife becomes the delete-one one)."""
    run = _band_run(SPEED, n_mobile=4096, seed=2)
    full = ContinuumFields(SETTINGS).compute(run).to_dataset()
    for w in (1, 5, 7):   # [0.5, 1) before the window, [2.5, 3) and [3.5, 4] inside it
        t0, t1, n = (float(full.window_t0[w]), float(full.window_t1[w]), int(full.window_snapshots[w]))
        last = w == full.sizes["window"] - 1
        alone = ContinuumFields(FieldSettings(t_start=t0, t_end=t1 if last else t1 - 0.05, weighting="centre",
                                              z_max=SETTINGS.z_max, n_blocks=n)).compute(run).to_dataset()
        assert alone.attrs["n_snapshots"] == n
        for name in ("v_phi_surface", "omega_surface"):
            assert np.allclose(full[name + "_t"].values[w], alone[name].values, rtol=1e-12, atol=0, equal_nan=True)
            assert np.allclose(full[name + "_t_se"].values[w], alone[name + "_se"].values, rtol=1e-9, atol=1e-18,
                               equal_nan=True)
        assert np.isfinite(full.v_phi_surface_t.values[w]).sum() >= 30


def test_the_windows_own_fields_do_not_change_with_the_sub_windows():
    """The snapshots before t_start only enter the sub-windows: the fields of the whole run equal those of the
    run cut to [t_start, t_end], whose sub-windows are the 4 inside the window."""
    run = _band_run(SPEED, n_mobile=4096, seed=3)
    full = ContinuumFields(SETTINGS).compute(run).to_dataset()
    cut = ContinuumFields(SETTINGS).compute(run.isel(time=np.flatnonzero(
        in_window(run["time"].values, T_START, T_END)))).to_dataset()
    today = [name for name in full.variables if "window" not in full[name].dims]
    assert len(today) > 100
    xr.testing.assert_identical(full[today], cut[today])
    assert cut.sizes["window"] == 4
    inside = full.window_in_average.values == 1
    for name in ("v_phi_surface_t", "v_phi_surface_t_se", "window_t0", "window_snapshots"):
        assert np.array_equal(full[name].values[inside], cut[name].values, equal_nan=True), name


def test_fields_without_sub_windows_still_go_through_bands(resting):
    fields, _ = resting
    old = fields.drop_dims("window")
    old.attrs = {k: v for k, v in old.attrs.items() if not k.startswith("sub_window")}
    bands = fit_bands(old)
    assert "window" not in bands.dims and "surface_R_c_t" not in bands
    assert int(bands.stationary) == -1 and "no sub-windows" in str(bands.stationarity_reason.values)
    assert math.isnan(float(bands.surface_R_c_drift)) and math.isnan(float(bands.surface_W_drift_se))
    # a file that has them but none holds 2 snapshots says that instead
    few = fields.drop_dims("window")
    assert "2 snapshots" in str(fit_bands(few).stationarity_reason.values)
    # and the rest of the fit is the same as with sub-windows
    with_windows = fit_bands(fields)
    for name in ("surface_R_c", "surface_W", "R_c", "usable"):
        assert np.array_equal(bands[name].values, with_windows[name].values, equal_nan=True), name


# ----------------------------------------------------------------------------- settings and ensembles

def test_sub_windows_setting_is_checked_and_reaches_the_field_settings():
    assert FieldSettings().sub_windows == 4
    for bad in (1, 51, 2.5):
        with pytest.raises(ValueError, match="sub_windows"):
            FieldSettings(sub_windows=bad)
    analysis = {"t_start": 2.0, "t_end": 4.0, "dr": 0.0025, "dz": 0.0028, "method": "bins", "kernel_width": 1e-3,
                "stress_integration": "point", "line_points": 4, "weighting": "volume",
                "convergence": {"sub_windows": 8}}
    values = field_setting_values(analysis)
    assert values["sub_windows"] == 8 and list(values) == sorted(values)
    assert FieldSettings(**values).sub_windows == 8
    del analysis["convergence"]
    assert field_setting_values(analysis)["sub_windows"] == 4


def _seed_bands(seed: int, shift: float = 0.0, n: int = 5) -> xr.Dataset:
    t0 = np.arange(n) * 0.5 + shift
    return xr.Dataset({
        "surface_R_c_t": ("window", 0.06 + 1e-3 * seed + np.zeros(n)), "surface_R_c_t_se": ("window", np.full(n, 1e-4)),
        "surface_W_t": ("window", np.full(n, 0.01)), "surface_W_t_se": ("window", np.full(n, 2e-4)),
        "surface_usable_t": ("window", np.ones(n, np.int8)), "window_t0": ("window", t0),
        "window_t1": ("window", t0 + 0.5), "window_time": ("window", t0 + 0.2),
        "window_snapshots": ("window", np.full(n, 5, np.int32)),
        "window_in_average": ("window", (np.arange(n) >= 2).astype(np.int8))},
        attrs={"scene": '{"filling": {"seed": %d}}' % seed})


def test_convergence_arrays_stack_the_seeds_and_refuse_seeds_of_other_times():
    out = convergence_arrays([_seed_bands(1), _seed_bands(2), _seed_bands(3)])
    assert out["surface_R_c_t_per_seed"][0] == ("seed", "window")
    assert np.allclose(out["surface_R_c_t_per_seed"][1][:, 0], [0.061, 0.062, 0.063])
    assert out["surface_W_t_per_seed_se"][1].shape == (3, 5) and out["surface_usable_t_per_seed"][1].dtype == np.int8
    assert out["window_in_average"][0] == ("window",)
    assert np.array_equal(out["window_in_average"][1], [0, 0, 1, 1, 1])
    assert set(out) == {"surface_R_c_t_per_seed", "surface_R_c_t_per_seed_se", "surface_W_t_per_seed",
                        "surface_W_t_per_seed_se", "surface_usable_t_per_seed", "window_t0", "window_t1",
                        "window_time", "window_snapshots", "window_in_average"}
    xr.Dataset(out)  # the entries make a Dataset
    with pytest.raises(ValueError, match=r"seeds \[3\] differ from those of seed 1"):
        convergence_arrays([_seed_bands(1), _seed_bands(2), _seed_bands(3, shift=0.1)])
    with pytest.raises(ValueError, match=r"seeds \[2\] have no sub-windows"):
        convergence_arrays([_seed_bands(1), _seed_bands(2).drop_dims("window"), _seed_bands(3)])
    assert convergence_arrays([_seed_bands(1).drop_dims("window")]) == {}
