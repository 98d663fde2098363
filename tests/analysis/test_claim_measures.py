"""The paper's claims measured per run (analysis.claim_measures) on the selections of analysis.paper_measures, on
small synthetic fields with known answers: the interior mask and the one band selection, the slopes, contrasts and
correlations of the window, the viscosity per column, the tilt of the shear planes against the band's R_c(z), the
spin against half the vorticity, the stress against the strain rate, the band's shift in depth and the surface
dip."""
import json
import math

import numpy as np
import pytest
import xarray as xr
from scipy.special import erf

from analysis import continuum as law
from analysis import claim_measures as CM
from analysis import paper_measures as M
from analysis.schema import ENSEMBLE_SCALARS
from analysis.synthetic import make_scene_dict

R_I, R_S, R_O = 0.0147, 0.085, 0.110
OMEGA_O = 2 * math.pi * 0.01
DR = DZ = 2.5e-3
H = 0.0375


def grid(H=H):
    r = R_I + DR * (np.arange(int(round((R_O - R_I) / DR))) + 0.5)
    z = DZ * (np.arange(int(round(H / DZ))) + 0.5)
    return r, z


def fields_of(values: dict, r, z, *, mu=0.4, surface=H) -> xr.Dataset:
    """A fields-like dataset on the paper's cell (R_o = 0.110 m, f_o = 0.01 s-1) with the given (r, z) arrays,
    a flat free surface at ``surface`` and SEs of 1 % (surface_height_se 1e-4 m)."""
    data = {}
    for name, arr in values.items():
        arr = np.broadcast_to(np.asarray(arr, float), (r.size, z.size)).copy()
        data[name] = (("r", "z"), arr)
        data[name + "_se"] = (("r", "z"), 0.01 * np.abs(arr))
    h = np.broadcast_to(np.asarray(surface, float), r.shape).copy()
    data["surface_height"] = (("r",), h)
    data["surface_height_se"] = (("r",), np.full(r.shape, 1e-4))
    ds = xr.Dataset(data, coords={"r": r, "z": z})
    ds.attrs.update(R_i=R_I, R_s=R_S, R_o=R_O, Omega_o=OMEGA_O, d0=2e-3, material_density=2000.0,
                    scene=json.dumps(make_scene_dict(mu=mu, fill_height=H)))
    return ds


def bands_of(z, R_c, *, B=0.5, W=0.012, usable=None, surface_R_c=None, surface_W=None, R_c_se=None, **extra):
    """A bands-like dataset with the profile R_c(z) (usable everywhere unless ``usable``) and a usable surface fit."""
    z = np.asarray(z, float)
    R_c = np.broadcast_to(np.asarray(R_c, float), z.shape)
    data = {"R_c": (("z",), R_c), "B": (("z",), np.full(z.shape, B)), "W": (("z",), np.full(z.shape, W)),
            "R_c_se": (("z",), np.full(z.shape, 1e-4) if R_c_se is None else np.asarray(R_c_se, float)),
            "usable": (("z",), np.ones(z.shape, np.int8) if usable is None else np.asarray(usable, np.int8)),
            "surface_R_c": ((), float(R_c[-1] if surface_R_c is None else surface_R_c)), "surface_R_c_se": ((), 2e-4),
            "surface_W": ((), float(W if surface_W is None else surface_W)), "surface_W_se": ((), 1e-4),
            "surface_usable": ((), np.int8(1)), **extra}
    ds = xr.Dataset(data, coords={"z": z})
    ds.attrs.update(R_i=R_I, R_s=R_S, R_o=R_O, Omega_o=OMEGA_O)
    return ds


# ----------------------------------------------------------------------------- the mask and the band

def test_surface_layer_and_wall_cells_with_a_high_rate_are_not_in_the_band():
    r, z = grid()
    surface = 0.030
    ds = fields_of({"gamma_dot": 0.1 + 0 * r[:, None] * z[None, :]}, r, z, surface=surface)
    at = lambda rv, zv: (int(np.argmin(np.abs(r - rv))), int(np.argmin(np.abs(z - zv))))  # noqa: E731
    interior, surface_layer = at(0.07, 0.015), at(0.07, surface - 3e-3)
    inner_wall, outer_wall, bottom = at(R_I + 4e-3, 0.015), at(R_O - 4e-3, 0.015), at(0.07, 2e-3)
    band, every = M.in_band(ds), M.in_band(ds, interior=False)
    assert band[interior] and every[interior]
    for cell in (surface_layer, inner_wall, outer_wall, bottom):
        assert not band[cell] and every[cell], cell
    # the mask's edges: 7 mm below the surface, 10 mm from both cylinders, 5 mm above the bottom
    inner = M.interior_mask(ds)
    R, Z = np.meshgrid(r, z, indexing="ij")
    expected = (R >= R_I + 0.010) & (R <= R_O - 0.010) & (Z >= 0.005) & (Z <= surface - 0.007)
    np.testing.assert_array_equal(inner, expected)
    np.testing.assert_array_equal(M.window_mask(ds), expected & (R >= 0.03) & (R <= 0.10) & (Z <= 0.030))


def test_band_friction_and_onset_use_the_interior_cells_only():
    """|tau|/p = 0.3 inside, 0.1 in the surface layer and at the walls: the masked band sees 0.3 only, the
    unmasked one the known mixture; the onset search counts the interior cells."""
    r, z = grid()
    R, Z = np.meshgrid(r, z, indexing="ij")
    ds = fields_of({"gamma_dot": 0.05 + 0 * R, "p": 100 + 5000 * (H - Z)}, r, z)
    inner = M.interior_mask(ds)
    ratio = np.where(inner, 0.3, 0.1)
    ds["tau"] = (("r", "z"), ratio * ds["p"].values)
    bf = M.band_friction(ds)
    assert bf.tau_over_p == pytest.approx(0.3, abs=1e-12) and bf.n_cells == inner.sum()
    un = CM.unmasked_measures(ds)
    assert un["tau_over_p_unmasked"][0] == pytest.approx(ratio.mean(), rel=1e-12)
    assert un["band_cells_unmasked"][0] == r.size * z.size
    assert M.plateau_onset(ds, n_boot=0).n_cells == inner.sum()
    assert M.plateau_onset(ds, n_boot=0, interior=False).n_cells == r.size * z.size


def test_onset_per_criterion_is_nan_where_no_class_is_on_the_plateau():
    """|tau|/p = 0.3 min(1, sqrt(gamma_dot / 0.04 s-1)): a class is within 10 % of the plateau from about 0.023
    s-1 up, within 20 % from 0.018 s-1, within 30 % from 0.014 s-1; the names carry the criterion."""
    r, z = grid()
    R, Z = np.meshgrid(r, z, indexing="ij")
    gd = 0.005 * 2.0 ** ((R - R_I) / (R_O - R_I) * 6)     # 0.005 .. 0.32 s-1 across r
    p = 100 + 5000 * (H - Z)
    ds = fields_of({"gamma_dot": gd, "p": p, "tau": 0.3 * np.minimum(1, np.sqrt(gd / 0.04)) * p}, r, z)
    out = CM.onset_measures(CM.plateau_onsets(ds))
    assert set(out) == {"gamma_dot_c_paper_dev10", "gamma_dot_c_paper_dev20", "gamma_dot_c_paper_dev30"}
    g10, g20, g30 = (out[f"gamma_dot_c_paper_dev{k}"][0] for k in (10, 20, 30))
    assert 0.04 > g10 > g20 > g30 > 0.01


# ----------------------------------------------------------------------------- window: slopes, contrasts, means

def test_window_slopes_contrasts_and_means_are_the_constructed_ones():
    """nu = 0.64 - 2 z - 0.02 [band], C = 6.5 - 20 z - 0.3 [band], trF = 1.1 nu C; the band is a set of r columns,
    so the slope against z and the contrast separate exactly; p = 100 + 5000 (H - z) Pa."""
    r, z = grid()
    R, Z = np.meshgrid(r, z, indexing="ij")
    in_band_r = np.abs(R - 0.07) < 0.01
    gd = np.where(in_band_r, 0.1, 0.005)
    nu = 0.64 - 2.0 * Z - 0.02 * in_band_r
    C = 6.5 - 20.0 * Z - 0.3 * in_band_r
    ds = fields_of({"gamma_dot": gd, "nu": nu, "C": C, "trF": 1.1 * nu * C, "p": 100 + 5000 * (H - Z)}, r, z)
    out = CM.structure_measures(ds)
    win = M.window_mask(ds)
    assert out["nu_dz_slope"][0] == pytest.approx(-2.0, rel=1e-9)
    resid = nu[win] - nu[win].mean() + 2.0 * (Z[win] - Z[win].mean())      # the band offset is the residual
    zz = np.sum((Z[win] - Z[win].mean()) ** 2)
    assert out["nu_dz_slope"][1] == pytest.approx(math.sqrt(np.sum(resid ** 2) / (win.sum() - 2) / zz), rel=1e-9)
    assert out["C_dz_slope"][0] == pytest.approx(-20.0, rel=1e-9)
    assert out["nu_band_contrast"][0] == pytest.approx(-0.02, rel=1e-9)
    assert out["C_band_contrast"][0] == pytest.approx(-0.3, rel=1e-9)
    assert out["trF_dz_slope"][0] < 0 and out["trF_band_contrast"][0] < 0
    assert out["nu_window_mean"][0] == pytest.approx(nu[win].mean(), rel=1e-12)
    assert out["C_window_mean"][1] == pytest.approx(C[win].std(ddof=1) / math.sqrt(win.sum()), rel=1e-9)
    assert out["p_dz_slope"][0] == pytest.approx(-5000.0, rel=1e-9)
    assert out["p_trF_spearman"][0] > 0.5          # p and trF both grow with depth


def test_spearman_and_its_standard_error():
    x = np.arange(20.0)
    rho, se, n = CM.spearman(x, x ** 3)
    assert rho == pytest.approx(1.0) and se == pytest.approx(0.0) and n == 20
    rho, se, _ = CM.spearman(x, np.where(x % 2, x, -x))
    assert se == pytest.approx((1 - rho ** 2) * math.sqrt(1.06 / 17))
    assert math.isnan(CM.spearman(x[:3], x[:3])[0]) and math.isnan(CM.spearman(x, 0 * x)[0])


# ----------------------------------------------------------------------------- viscosity per column

def test_viscosity_column_slope_recovers_the_slope_within_columns():
    """In every column ln(|tau|/gamma_dot) = c(r) - 0.8 ln I exactly, the intercept c(r) growing with the columns'
    I: the median column slope is -0.8, while one fit over all cells is biased."""
    r, z = grid()
    R, Z = np.meshgrid(r, z, indexing="ij")
    I = 1e-3 * np.exp(40 * (R - 0.07)) * np.exp(30 * Z)
    visc = np.exp(60 * (R - 0.07)) * I ** -0.8
    gd = 0.05 + 0 * R
    ds = fields_of({"gamma_dot": gd, "I": I, "tau": visc * gd, "p": 100 + 5000 * (H - Z)}, r, z)
    m, se, n = CM.viscosity_column_slope(ds)
    columns = int((M.in_band(ds).sum(axis=1) >= 3).sum())
    assert m == pytest.approx(-0.8, abs=1e-9) and se == pytest.approx(0.0, abs=1e-9) and n == columns > 10
    assert abs(M.viscosity_exponent(ds)[0] + 0.8) > 0.3
    assert CM.viscosity_column_measures(ds)["viscosity_columns"] == (float(columns), pytest.approx(math.nan,
                                                                                                   nan_ok=True))
    assert "p^(1/2) I^(-1)" in CM.MEASURE_DEFINITIONS["viscosity_identity"]


# ----------------------------------------------------------------------------- tilt of the shear planes

def erf_band_fields(slope, W0=0.012, dWdz=0.1):
    """omega = Omega_o (1/2 + 1/2 erf((r - R_c(z))/W(z))), R_c = 0.075 m - slope z, W = W0 + dWdz z; d1, d2, theta
    and gamma_dot from analysis.continuum.strain_rate (the fields' own scheme), and the matching bands."""
    r, z = grid()
    R, Z = np.meshgrid(r, z, indexing="ij")
    R_c = 0.075 - slope * z
    omega = OMEGA_O * (0.5 + 0.5 * erf((R - R_c[None, :]) / (W0 + dWdz * Z)))
    gd, d1, d2, theta, _ = law.strain_rate(omega, r, z, np.ones_like(omega))
    ds = fields_of({"omega": omega, "gamma_dot": gd, "d1": d1, "d2": d2, "theta": theta}, r, z)
    return ds, bands_of(z, R_c)


@pytest.mark.parametrize("slope", [0.5, -0.5])
def test_tilt_at_the_centre_agrees_with_the_tilt_of_R_c(slope):
    """R_c(z) = 0.075 m - 0.5 z (inwards with height) and + 0.5 z: tan theta = |dR_c/dz| at r = R_c (theta =
    arccos(d1/gamma_dot) keeps sin theta >= 0), 26.57 degrees, from the fields' theta and from dR_c/dz alike."""
    ds, bands = erf_band_fields(slope)
    out = CM.tilt_measures(ds, bands)
    expected = math.degrees(math.atan(0.5))
    assert out["tilt_from_Rc_deg"][0] == pytest.approx(expected, abs=1e-9)
    assert out["tilt_centre_deg"][0] == pytest.approx(expected, abs=0.4)
    assert abs(out["tilt_centre_minus_Rc_deg"][0]) < 0.4
    z, centre, from_rc = CM.band_centre_tilt(ds, bands)
    assert z.min() >= 0.005 and z.max() <= H - 0.007 and z.size >= 8   # interior heights only
    assert 0 < out["tilt_band_deg"][0] < 90


def test_tilt_band_is_the_uniform_angle_of_a_straight_band():
    """With a constant width, d2/d1 = -dR_c/dz in every cell: the band median is atan(0.3)."""
    ds, bands = erf_band_fields(0.3, dWdz=0.0)
    assert CM.tilt_measures(ds, bands)["tilt_band_deg"][0] == pytest.approx(math.degrees(math.atan(0.3)), abs=0.3)


# ----------------------------------------------------------------------------- spin against half the vorticity

def test_spin_at_half_the_vorticity_gives_the_simple_shear_angles():
    """spin = (1/2) curl v for v_phi = r omega(r, z): (spin_r, spin_z) = (-d2, omega + d1) (analytic derivatives).
    With the rigid rotation removed the spin is perpendicular to the normal (d1, d2): 90 degrees; the whole spin's
    angle is arccos(|omega d2| / (gamma_dot |spin|)) cell by cell."""
    r, z = grid()
    R, Z = np.meshgrid(r, z, indexing="ij")
    slope, W = 0.5, 0.012
    x = (R - (0.075 - slope * Z)) / W
    omega = OMEGA_O * (0.5 + 0.5 * erf(x))
    g = OMEGA_O / math.sqrt(math.pi) * np.exp(-x * x) / W      # d omega / d(r - R_c)
    d1, d2 = 0.5 * R * g, 0.5 * R * g * slope
    gd = np.hypot(d1, d2)
    theta = np.arccos(d1 / gd)
    s_r, s_z = -d2, omega + d1
    ds = fields_of({"omega": omega, "gamma_dot": gd, "d1": d1, "d2": d2, "theta": theta, "spin_r": s_r,
                    "spin_z": s_z}, r, z)
    out = CM.spin_measures(ds)
    assert out["spin_gamma_angle_rel_deg"][0] == pytest.approx(90.0, abs=1e-9)
    band = M.in_band(ds)
    analytic = np.degrees(np.arccos(np.abs(omega * d2) / (gd * np.hypot(s_r, s_z))))
    assert out["spin_gamma_angle_deg"][0] == pytest.approx(float(np.median(analytic[band])), abs=1e-9)
    assert 60 < out["spin_gamma_angle_deg"][0] < 89                 # distinct from the relative one
    frictionless = ds.copy()
    frictionless.attrs["scene"] = json.dumps(make_scene_dict(mu=0.0))
    assert all(math.isnan(v[0]) for v in CM.spin_measures(frictionless).values())
    assert all(math.isnan(v[0]) for v in CM.spin_measures(ds.drop_vars(["spin_r", "spin_r_se"])).values())


def test_axis_angle_ignores_the_sign_and_is_nan_for_a_zero_vector():
    a = CM.axis_angle_deg(np.array([1.0, 1.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0, 0.0]),
                         np.array([-1.0, 1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0, 1.0]))
    np.testing.assert_allclose(a[[0, 1, 3]], [0.0, 45.0, 90.0], atol=1e-12)
    assert math.isnan(a[2])


def test_axis_angle_is_that_of_undirected_lines():
    a = np.radians(20.0)
    ar, az = math.cos(a), math.sin(a)
    np.testing.assert_allclose(CM.axis_angle_deg(ar, az, -ar, -az), 0.0, atol=1e-6)   # a normal has no sign
    np.testing.assert_allclose(CM.axis_angle_deg(ar, az, -az, ar), 90.0)
    b = np.radians(50.0)
    np.testing.assert_allclose(CM.axis_angle_deg(ar, az, -math.cos(b), -math.sin(b)), 30.0)
    assert np.isnan(CM.axis_angle_deg(1.0, 0.0, 0.0, 0.0)) and np.isnan(CM.axis_angle_deg(np.nan, 0.0, 1.0, 0.0))


# ----------------------------------------------------------------------------- stress against strain rate

def test_stress_strain_angle_and_its_correlation_with_the_rate():
    """The shear stress is the strain-rate vector turned by alpha = 20 degrees - 100 degrees s gamma_dot: the
    median angle is the band median of alpha and its rank correlation with gamma_dot is -1; |tau|/p peaks at p = 200
    Pa, in the 6 log-spaced bins of the band's p."""
    r, z = grid()
    R, Z = np.meshgrid(r, z, indexing="ij")
    gd = 0.02 + 0.1 * np.exp(-((R - 0.07) / 0.015) ** 2) + 1e-4 * Z
    d1, d2 = gd * 0.9, gd * math.sqrt(1 - 0.81)
    alpha = np.radians(20.0 - 100.0 * gd)
    s_r = -(np.cos(alpha) * d1 - np.sin(alpha) * d2)           # the sign does not matter
    s_z = -(np.sin(alpha) * d1 + np.cos(alpha) * d2)
    p = 50.0 * np.exp(3.0 * (H - Z) / H)                        # 50 .. 1000 Pa
    I = gd * 2e-3 * np.sqrt(2000.0 / p)
    ratio = 0.3 - 0.02 * np.log(p / 200.0) ** 2 + 0.001 * np.log(I / I.min())
    ds = fields_of({"gamma_dot": gd, "d1": d1, "d2": d2, "sigma_rphi": s_r, "sigma_zphi": s_z, "p": p,
                    "tau": ratio * p, "I": I}, r, z)
    out = CM.stress_measures(ds)
    band = M.in_band(ds)
    assert out["stress_strain_angle_deg"][0] == pytest.approx(float(np.median(np.degrees(alpha[band]))), abs=1e-9)
    assert out["stress_strain_angle_rate_spearman"][0] == pytest.approx(-1.0)
    peak, variation = out["tau_over_p_peak_p"][0], out["tau_over_p_p_variation"][0]
    edges = np.geomspace(p[band].min(), p[band].max(), CM.TAU_P_BINS + 1)
    k = int(np.searchsorted(edges, 200.0)) - 1
    assert peak == pytest.approx(math.sqrt(edges[k] * edges[k + 1]), rel=1e-9)
    assert 0.05 < variation < 0.5


def test_peak_over_p_needs_two_bins_with_enough_cells():
    p = np.geomspace(50, 1000, 60)
    ratio = 0.3 - 0.02 * np.log(p / 200.0) ** 2
    peak, var, n = CM.peak_over_p(p, ratio)
    assert n == 6 and 140 < peak < 230 and var > 0
    assert math.isnan(CM.peak_over_p(p[:5], ratio[:5])[0])
    assert math.isnan(CM.peak_over_p(np.full(20, 100.0), ratio[:20])[0])


# ----------------------------------------------------------------------------- depth: shift and surface dip

def test_shift_fraction_at_half_height_and_its_error():
    """R_c(z) = R_s - 0.01 m (z/H)^2: at H/2 a quarter of the surface shift is reached."""
    z = np.linspace(0.0, H, 11)
    shift = 0.01
    bands = bands_of(z, R_S - shift * (z / H) ** 2, surface_R_c=R_S - shift, surface_height_median=((), H))
    frac, se = CM.shift_fraction_half_height(bands)
    assert frac == pytest.approx(0.25, rel=1e-9)
    assert se == pytest.approx(math.sqrt(1e-4 ** 2 + (0.25 * 2e-4) ** 2) / shift, rel=1e-9)
    assert math.isnan(CM.shift_fraction_half_height(bands_of(z, R_S, surface_R_c=R_S + 1e-3,
                                                            surface_height_median=((), H)))[0])
    # H/2 outside the usable heights: no extrapolation
    usable = (z > 0.6 * H).astype(np.int8)
    assert math.isnan(CM.shift_fraction_half_height(bands_of(z, R_S - 0.01, usable=usable, surface_R_c=R_S - 0.01,
                                                            surface_height_median=((), H)))[0])


def test_surface_dip_is_the_constructed_dip():
    """The surface is 1.5 mm lower within W of R_c: dip = -1.5 mm, SE from the 1e-4 m column errors."""
    r, z = grid()
    R_c, W = 0.075, 0.012
    near = np.abs(r - R_c) < W
    h = H - 1.5e-3 * near
    ds = fields_of({"gamma_dot": 0.01 + 0 * r[:, None] * z[None, :]}, r, z, surface=h)
    bands = bands_of(z, R_c, surface_R_c=R_c, surface_W=W)
    dip, se = CM.surface_dip(ds, bands)
    away = ~near & (r >= R_I + 0.01) & (r <= R_O - 0.01)
    assert dip == pytest.approx(-1.5e-3, rel=1e-9)
    assert se == pytest.approx(math.hypot(1e-4 / math.sqrt(near.sum()), 1e-4 / math.sqrt(away.sum())), rel=1e-9)
    unusable = bands.copy()
    unusable["surface_usable"] = unusable["surface_usable"] * 0
    assert math.isnan(CM.surface_dip(ds, unusable)[0])


def test_bands_quantities_are_carried_or_nan():
    z = np.linspace(0.002, 0.03, 5)
    carried = CM.carried_from_bands(bands_of(z, 0.075, surface_R_c_drift=((), 3e-4), surface_R_c_drift_se=((), 1e-4),
                                            stationary=((), np.int8(1))))
    assert carried["surface_R_c_drift"] == (3e-4, 1e-4) and carried["stationary"][0] == 1.0
    assert math.isnan(carried["stationary"][1]) and math.isnan(carried["surface_W_drift"][0])


# ----------------------------------------------------------------------------- the definitions

NEW_ROWS = ("tau_over_p_unmasked", "band_cells_unmasked", "gamma_dot_c_paper_dev10", "gamma_dot_c_paper_dev20",
            "gamma_dot_c_paper_dev30", "viscosity_column_slope", "viscosity_columns", "tilt_band_deg",
            "tilt_centre_deg", "tilt_from_Rc_deg", "tilt_centre_minus_Rc_deg", "spin_gamma_angle_deg",
            "spin_gamma_angle_rel_deg", "nu_dz_slope", "C_dz_slope", "trF_dz_slope", "nu_band_contrast",
            "C_band_contrast", "trF_band_contrast", "nu_window_mean", "C_window_mean", "trF_window_mean",
            "stress_strain_angle_deg", "stress_strain_angle_rate_spearman", "p_trF_spearman", "p_dz_slope",
            "tau_over_p_p_spearman", "tau_over_p_I_spearman", "tau_over_p_peak_p", "tau_over_p_p_variation",
            "shift_fraction_half_height", "surface_dip", "surface_R_c_drift", "surface_W_drift", "stationary")


def test_every_new_quantity_has_a_row_and_a_definition():
    for name in NEW_ROWS:
        assert name in ENSEMBLE_SCALARS and len(CM.MEASURE_DEFINITIONS.get(name, "")) > 20, name
        assert ENSEMBLE_SCALARS[name][0] == "degree" or not name.endswith("_deg"), name
