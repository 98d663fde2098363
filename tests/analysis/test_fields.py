"""Continuum fields (Luding, 'The effect of friction on wide shear bands', eqs. 3-6)."""
import math

import numpy as np
import pytest
import xarray as xr

from analysis.cg import cartesian_from_cylindrical
from analysis.fields import ContinuumFields, FieldSettings, compute_fields
from analysis.schema import MASK_FEW_PARTICLES, MASK_ZERO_STRAIN_RATE
from analysis.synthetic import make_scene_dict
from simcore.ncio import open_checked

from .conftest import OMEGA_O

R_I, R_O, WEDGE = 0.0147, 0.110, math.pi / 2


def _gamma_dot_exact(r, R_c=0.07, W=0.015):
    """Eq. (3) for v_phi = r Omega (1/2 + 1/2 erf): gamma_dot = (r/2) d omega/dr."""
    return 0.5 * r * OMEGA_O / (math.sqrt(math.pi) * W) * np.exp(-((r - R_c) / W) ** 2)


@pytest.mark.parametrize("method", ["bins", "gauss"])
def test_strain_rate_of_erf_profile_matches_eq3(erf_snapshots, method):
    f = ContinuumFields(FieldSettings.whole_file(method=method)).compute(erf_snapshots)
    r, z = f.grid.r, f.grid.z
    gd = f.values["gamma_dot"]
    exact = _gamma_dot_exact(r)[:, None] * np.ones_like(z)[None, :]
    interior = (r > R_I + 3 * f.grid.dr) & (r < R_O - 3 * f.grid.dr)
    rows = (z > 2 * f.grid.dz) & (z < 0.037 - 2 * f.grid.dz)
    sub, ex = gd[np.ix_(interior, rows)], exact[np.ix_(interior, rows)]
    assert np.all(np.isfinite(sub))
    peak = ex > 0.5 * ex.max()
    assert np.max(np.abs(sub[peak] / ex[peak] - 1)) < 0.02
    assert np.max(np.abs(sub - ex)) < 0.02 * ex.max()
    # z-independent field: shear-plane normal is radial, theta = 0 where the band is
    assert np.nanmax(np.abs(f.values["theta"][np.ix_(interior, rows)][peak])) < 0.05
    # d1 = (r/2) d omega/dr > 0 carries it all
    assert np.allclose(f.values["d1"][np.ix_(interior, rows)][peak], ex[peak], rtol=0.02)


def test_solid_body_rotation_has_zero_strain_rate_and_nan_not_inf(make_snapshots):
    ds = make_snapshots(20000, 2, v_phi_fn=lambda r, z: OMEGA_O * r)
    out = ContinuumFields(FieldSettings.whole_file()).compute(ds).to_dataset()
    full = (out.n_particles >= 2) & out.gamma_dot.notnull()  # isolated cells have no derivative: NaN
    assert float(full.mean()) > 0.9
    assert float(np.abs(out.gamma_dot.where(full)).max()) == 0.0
    assert bool(((out.mask & MASK_ZERO_STRAIN_RATE) > 0).where(full, True).all())
    assert bool(out.theta.where(full).isnull().all()) and bool(out.viscosity.where(full).isnull().all())
    assert np.allclose(out.omega.where(full).values[np.isfinite(out.omega.where(full).values)], OMEGA_O)
    for name in out.data_vars:
        if out[name].dtype.kind == "f":
            assert not np.isinf(out[name].values).any(), name


def _exact_bins(pos, n_r, dz, n_z):
    r = np.hypot(pos[..., 0], pos[..., 1])
    r_edges = np.linspace(R_I, R_O, n_r + 1)
    z_edges = dz * np.arange(n_z + 1)
    ir = np.clip(np.searchsorted(r_edges, r, side="right") - 1, 0, n_r - 1)
    iz = np.clip(np.searchsorted(z_edges, pos[..., 2], side="right") - 1, 0, n_z - 1)
    vol = 0.5 * WEDGE * (r_edges[1:] ** 2 - r_edges[:-1] ** 2)[:, None] * dz * np.ones(n_z)[None, :]
    return ir, iz, vol


def test_uniform_cylindrical_stress_is_recovered(make_snapshots):
    S = np.array([[100.0, 7.0, -3.0], [4.0, 90.0, 5.0], [2.0, -6.0, 120.0]])  # sigma_ab, a = force, b = branch
    ds = make_snapshots(30000, 3, seed=5)
    n_mob = int((ds.glued.values == 0).sum())
    pos = ds.position.values[:, :n_mob]
    n_r, dz, n_z = 38, 2.8e-3, 14
    ir, iz, vol = _exact_bins(pos, n_r, dz, n_z)
    m9 = ds.stress_moment.values.copy()
    for t in range(pos.shape[0]):
        counts = np.zeros((n_r, n_z))
        np.add.at(counts, (ir[t], iz[t]), 1)
        share = vol[ir[t], iz[t]] / counts[ir[t], iz[t]]  # each particle carries V_k/N_k of sigma
        phi = np.arctan2(pos[t, :, 1], pos[t, :, 0])
        cart = cartesian_from_cylindrical(np.broadcast_to(S, (n_mob, 3, 3)).copy(), phi) * share[:, None, None]
        m9[t, :n_mob] = cart.reshape(n_mob, 9)
    sym = 0.5 * (m9 + m9.reshape(m9.shape[:2] + (3, 3)).transpose(0, 1, 3, 2).reshape(m9.shape))
    ds["stress_moment"] = (ds.stress_moment.dims, m9)
    ds["stress_moment_normal"] = (ds.stress_moment_normal.dims, sym[..., [0, 4, 8, 1, 2, 5]])
    # the moments are built for Heaviside bins (share V_k/N_k of the centre's cell): 'centre' weighting
    out = ContinuumFields(FieldSettings.whole_file(z_max=n_z * dz, weighting="centre")).compute(ds).to_dataset()
    assert out.sizes == {"r": n_r, "z": n_z}
    ok = out.n_particles >= 2
    names = ["rr", "rphi", "rz", "phir", "phiphi", "phiz", "zr", "zphi", "zz"]
    for k, c in enumerate(names):
        got = out[f"sigma_full_{c}"].where(ok).values
        assert np.allclose(got[np.isfinite(got)], S.flat[k], rtol=1e-10, atol=1e-9), c
    Ssym = 0.5 * (S + S.T)
    for c, (a, b) in {"rr": (0, 0), "phiphi": (1, 1), "zz": (2, 2), "rphi": (0, 1), "rz": (0, 2),
                      "zphi": (2, 1)}.items():
        got = out[f"sigma_{c}"].where(ok).values
        assert np.allclose(got[np.isfinite(got)], Ssym[a, b], rtol=1e-10), c
    p, tau = np.trace(S) / 3, math.hypot(Ssym[0, 1], Ssym[2, 1])
    assert np.allclose(out.p.where(ok).values[np.isfinite(out.p.where(ok).values)], p)
    assert np.allclose(out.tau.where(ok).values[np.isfinite(out.tau.where(ok).values)], tau)
    assert np.allclose(out.tau_over_p.values[np.isfinite(out.tau_over_p.values)], tau / p)


@pytest.mark.parametrize("method", ["bins", "gauss"])
def test_mass_is_conserved_on_the_grid(make_snapshots, method):
    ds = make_snapshots(8000, 3, seed=7, v_phi_fn=lambda r, z: OMEGA_O * r)
    f = ContinuumFields(FieldSettings.whole_file(method=method, kernel_width=1.5e-3)).compute(ds)
    out = f.to_dataset()
    mobile = ds.glued.values == 0
    total = ds.mass.values[mobile].sum()
    assert float((out.rho * out.volume).sum()) == pytest.approx(total, rel=1e-12)
    assert f.mass_on_grid == pytest.approx(f.mass_total_mobile, rel=1e-12)
    # glued particles (100 m/s, huge moments) must not leak into the fields
    assert float(np.abs(out.v_phi).max()) < OMEGA_O * R_O * 1.01
    assert float(out.p.max()) < 1e4


def _simple_cubic(a, height):
    g = np.arange(-R_O, R_O, a) + a / 2
    x, y, z = np.meshgrid(g, g, np.arange(a / 2, height, a), indexing="ij")
    x, y, z = x.ravel(), y.ravel(), z.ravel()
    r, phi = np.hypot(x, y), np.arctan2(y, x)
    keep = (r > R_I + a / 2) & (r < R_O - a / 2) & (phi >= 0) & (phi < WEDGE)
    return np.stack([x[keep], y[keep], z[keep]], axis=1)


@pytest.mark.parametrize("method", ["bins", "gauss"])
def test_simple_cubic_lattice_nu_and_C(method):
    from analysis.synthetic import make_synthetic_snapshots
    a, height = 2.0e-3, 0.03
    pos = _simple_cubic(a, height)
    scene = make_scene_dict(radius_min=a / 2, radius_max=a / 2)
    ds = make_synthetic_snapshots(len(pos), 1, scene=scene, positions=pos[None], n_glued=10)
    n = len(pos)
    r = np.hypot(pos[:, 0], pos[:, 1])
    at_wall = (r < R_I + 1.5 * a) | (r > R_O - 1.5 * a)
    cp = np.where(at_wall, 5, 6).astype(np.int16)
    cw = np.where(at_wall, 1, 0).astype(np.int16)
    contacts = ds.contacts_particle.values.copy()
    walls = ds.contacts_wall.values.copy()
    contacts[0, :n], walls[0, :n] = cp, cw
    fabric = ds.fabric.values.copy()
    fabric[0, :n, :3] = 2.0  # three axes, two contacts each: trace 6
    ds["contacts_particle"] = (ds.contacts_particle.dims, contacts)
    ds["contacts_wall"] = (ds.contacts_wall.dims, walls)
    ds["fabric"] = (ds.fabric.dims, fabric)
    out = ContinuumFields(FieldSettings.whole_file(method=method, dz=2 * a, z_max=height)).compute(ds).to_dataset()
    rr, zz = np.meshgrid(out.r.values, out.z.values, indexing="ij")
    bulk = (rr > R_I + 6e-3) & (rr < R_O - 6e-3) & (zz > 4e-3) & (zz < height - 4e-3)
    nu_bulk = float(np.sum(out.nu.values[bulk] * out.volume.values[bulk]) / np.sum(out.volume.values[bulk]))
    assert nu_bulk == pytest.approx(math.pi / 6, rel=0.01)
    assert np.all(np.abs(out.nu.values[bulk] / (math.pi / 6) - 1) < 0.15)
    assert np.allclose(out.C.values[bulk], 6.0)
    assert np.allclose(out.C_walls.values[np.isfinite(out.C_walls.values)], 6.0)
    near_wall = out.r.values < R_I + out.attrs["dr"]
    assert np.nanmax(out.C.values[near_wall]) < 6.0
    assert np.allclose(out.g2_walls.values[np.isfinite(out.g2_walls.values)], 1.0)


@pytest.mark.parametrize("method, weighting", [("bins", "centre"), ("bins", "volume"), ("gauss", "volume")])
def test_fcc_crystal_in_a_torus_section_has_nu_0_7405_and_C_12(method, weighting):
    """A crystal: touching equal spheres (overlap 1e-4 d, so that the engine sees the contacts) on
    an FCC lattice filling 0.03 < r < 0.09 m, 0 < z < 0.02 m of the periodic wedge (the lattice maps onto
    itself across the seam). C comes from the engine's own contact counts (measure() on the static lattice)."""
    from analysis.synthetic import fcc_positions

    from .engine_lattice import WEDGE as wedge
    from .engine_lattice import engine_snapshot

    radius, height = 1.0e-3, 0.02
    a = 2 * math.sqrt(2) * radius * (1 - 1e-4)
    pos = fcc_positions(a, 0.03, 0.09, 0.0, height, wedge, z0=a / 4)
    ds, rec = engine_snapshot(pos, radius)
    settings = FieldSettings.whole_file(method=method, dr=5e-3, dz=a, kernel_width=1.5e-3, z_max=height + radius,
                       stress_integration="line", weighting=weighting)
    out = ContinuumFields(settings).compute(ds).to_dataset()
    rr, zz = np.meshgrid(out.r.values, out.z.values, indexing="ij")
    # cells whose kernel reaches no particle of the crystal's surface (bins: the cell; gauss: 3 w about the centre)
    m_r, m_z = ((3 * settings.kernel_width + 2 * radius,) * 2 if method == "gauss"
                else (out.attrs["dr"] / 2 + 2 * radius, a / 2 + 2 * radius))
    bulk = (rr > 0.03 + m_r) & (rr < 0.09 - m_r) & (zz > m_z) & (zz < height - m_z)
    assert bulk.sum() >= 20
    nu_fcc = math.pi / (3 * math.sqrt(2)) * (1 - 1e-4) ** -3
    assert nu_fcc == pytest.approx(0.7405, abs=3e-4)  # pi/(3 sqrt 2) = 0.74048, + 0.03 % from the overlap
    nu = out.nu.values[bulk]
    # bins of a lattice hold a fluctuating number of sites; the Gaussian kernel smooths that out
    assert np.max(np.abs(nu / nu_fcc - 1)) < (0.04 if method == "bins" else 0.005)
    assert np.sum(nu * out.volume.values[bulk]) / np.sum(out.volume.values[bulk]) == pytest.approx(nu_fcc, rel=2e-3)
    assert np.allclose(out.C.values[bulk], 12.0, rtol=1e-12)
    assert np.allclose(out.C_walls.values[bulk], 12.0, rtol=1e-12)
    assert np.nanmin(out.C.values) < 9.0  # the crystal's surfaces have fewer contacts: C is not 12 by construction
    # the engine's counts equal the contacts rebuilt from positions (the line stress uses those)
    assert out.attrs["line_contact_count_mismatch"] == 0.0
    # fabric: sum n (x) n over the 12 neighbours is 4 I, so trF = nu C and g2 = 1
    assert np.allclose(out.g2.values[bulk], 1.0, rtol=1e-6)
    # and the isotropic stress of the crystal: p = 2 n_p k_n delta d, n_p = 4/a^3
    d = a / math.sqrt(2)
    p = 2 * 4 / a ** 3 * 100.0 * (2 * radius - d) * d
    assert np.max(np.abs(out.p.values[bulk] / p - 1)) < (0.02 if method == "bins" else 0.005)


def test_empty_cells_are_masked_nan(make_snapshots):
    ds = make_snapshots(5000, 2, v_phi_fn=lambda r, z: 0.3 * OMEGA_O * r)
    out = ContinuumFields(FieldSettings.whole_file(z_max=0.06)).compute(ds).to_dataset()
    empty = out.z > 0.045
    assert bool((out.n_particles.where(empty, 0) < 2).all())
    assert bool(((out.mask & MASK_FEW_PARTICLES) > 0).where(empty, True).all())
    assert bool(out.C.where(empty).isnull().sel(z=slice(0.046, None)).all())
    assert float(out.rho.where(empty).sum()) == 0.0  # densities stay defined (0) so mass is conserved


def test_kinetic_stress_and_standard_errors_from_velocity_noise(make_snapshots):
    s_v = 0.01
    ds = make_snapshots(40000, 20, seed=11, velocity_noise=s_v)
    out = ContinuumFields(FieldSettings.whole_file(n_blocks=10)).compute(ds).to_dataset()
    bulk = (out.z > 0.005) & (out.z < 0.03)
    ratio = (out.sigma_kin_rr / out.rho).where(bulk)
    assert float(ratio.median()) == pytest.approx(s_v ** 2, rel=0.05)
    assert float((out.sigma_kin_zz / out.rho).where(bulk).median()) == pytest.approx(s_v ** 2, rel=0.05)
    assert abs(float((out.sigma_kin_rphi / out.rho).where(bulk).median())) < 0.1 * s_v ** 2
    # SE of the mean v_phi in a cell ~ s_v / sqrt(particles in the window), up to mass weighting
    expected = s_v / np.sqrt(out.n_particles * out.attrs["n_snapshots"])
    q = float((out.v_phi_se / expected).where(bulk).median())
    assert 0.8 < q < 1.5


def test_compute_fields_writes_schema_file_and_accepts_paths(tmp_path, make_snapshots):
    ds = make_snapshots(4000, 3, seed=2, v_phi_fn=lambda r, z: 0.5 * OMEGA_O * r)
    snap = tmp_path / "shear.nc"
    ds.to_netcdf(snap, engine="netcdf4")
    out_path = compute_fields(snap, tmp_path / "fields.nc", FieldSettings.whole_file(method="gauss"))
    out = open_checked(out_path, "fields")
    for name in list(out.data_vars) + ["r", "z"]:
        assert out[name].attrs.get("units") and out[name].attrs.get("long_name"), name
    assert out.v_phi.dims == ("r", "z") and out.surface_height.dims == ("r",)
    assert "tensor norm" in out.attrs["strain_rate_definition"]
    mem = ContinuumFields(FieldSettings.whole_file(method="gauss")).compute(ds).to_dataset()
    xr.testing.assert_allclose(out.rho, mem.rho)
    # surface of a uniform fill of height 0.037 m: where nu halves, within a cell
    assert np.nanmedian(out.surface_height) == pytest.approx(0.037, abs=out.attrs["dz"])


def test_results_refuse_before_compute_and_bad_settings_fail():
    f = ContinuumFields()
    with pytest.raises(RuntimeError, match="compute"):
        _ = f.values
    with pytest.raises(RuntimeError):
        f.to_dataset()
    with pytest.raises(ValueError, match="method"):
        FieldSettings.whole_file(method="lucy")
    with pytest.raises(ValueError, match="dr"):
        FieldSettings.whole_file(dr=-1.0)
    with pytest.raises(TypeError):
        FieldSettings.whole_file(d_r=1.0)


def test_window_without_snapshots_is_an_error(make_snapshots):
    ds = make_snapshots(1000, 2)
    with pytest.raises(ValueError, match="no snapshot"):
        ContinuumFields(FieldSettings(t_start=5.0, t_end=6.0)).compute(ds)


def test_window_keeps_snapshots_whose_times_carry_the_rounding_of_summed_steps():
    """Times of a real run (sums of time steps): the nominal 1.0 s and 2.0 s snapshots of a 1-2 s window
    are in it, the neighbours 0.95 s and 2.05 s are not."""
    from analysis.fields import in_window

    times = np.array([0.95, 0.9999999999999994, 1.0000000000000007, 1.5, 1.9999999999999993, 2.0000000000000027,
                      2.05])
    assert in_window(times, 1.0, 2.0).tolist() == [False, True, True, True, True, True, False]
    assert in_window(times, 0.0, math.inf).all()
