"""Stress by the line integral along branch vectors (MercuryCG, Weinhart et al. 2012) against the
point approximation (Lätzel–Luding), on packings measured by the engine itself."""
import math

import numpy as np
import pytest

from analysis.cg import make_grid, make_kernel
from analysis.contacts import WALL_BOTTOM, WALL_INNER, WALL_NONE, WALL_OUTER, ContactGeometry, rebuild_contacts
from analysis.fields import ContinuumFields, FieldSettings

from analysis.synthetic import fcc_positions

from .engine_lattice import R_I, R_O, WEDGE, engine_snapshot

whole_file = FieldSettings.whole_file  # every snapshot of the file: the synthetic runs are short

R = 1.0e-3          # particle radius, m
K_N = 100.0         # the default scene's normal stiffness, N/m
A_TOUCH = 2 * math.sqrt(2) * R  # cubic constant of an FCC lattice of touching spheres


@pytest.fixture(scope="module")
def disordered_packing():
    """A compressed FCC lattice, jittered and slightly polydisperse, filling the whole wedge from the
    inner to the outer cylinder and the bottom up: contacts with all three smooth walls, across the
    periodic seam, and with glued particles (the ones within 4 mm of the inner cylinder at phi < 0.8)."""
    rng = np.random.default_rng(7)
    a = A_TOUCH * (1 - 4e-3)
    pos = fcc_positions(a, R_I + 0.6 * R, R_O - 0.6 * R, 0.0, 0.012, WEDGE, z0=0.95 * R)
    pos = pos + rng.normal(scale=2e-6, size=pos.shape)
    radius = R * (1 + 2e-3 * rng.uniform(-1, 1, len(pos)))
    inner = (np.hypot(pos[:, 0], pos[:, 1]) < R_I + 4e-3) & (np.arctan2(pos[:, 1], pos[:, 0]) < 0.8)
    order = np.concatenate([np.flatnonzero(~inner), np.flatnonzero(inner)])
    pos, radius = pos[order], radius[order]
    glued = np.where(inner[order], 1, 0).astype(np.int8)
    ds, rec = engine_snapshot(pos, radius, glued)
    return ds, rec, pos, radius, glued


def _geometry():
    return ContactGeometry(R_I, R_O, WEDGE)


def test_rebuilt_contacts_are_the_engines(disordered_packing):
    ds, rec, pos, radius, glued = disordered_packing
    cs = rebuild_contacts(pos, radius, glued, _geometry(), K_N)
    mobile = glued == 0
    cp, cw = cs.counts(len(pos))
    # every kind of contact is present, so the comparison below covers them all
    pair = cs.wall == WALL_NONE
    assert {WALL_INNER, WALL_OUTER, WALL_BOTTOM} <= set(cs.wall.tolist())
    straight = np.linalg.norm(cs.origin[pair] - pos[cs.j[pair]], axis=1)
    assert np.sum(straight > 10 * R) > 50  # pairs across the seam (partner's image, not the partner)
    assert np.sum(pair & ~(mobile[cs.i] & mobile[np.maximum(cs.j, 0)])) > 50  # mobile-glued pairs
    np.testing.assert_array_equal(cp[mobile], rec["contacts_particle"][mobile])
    np.testing.assert_array_equal(cw[mobile], rec["contacts_wall"][mobile])
    # forces k_n delta and normals: the engine's moments are sum_c a_k f_n n (x) n per mobile particle k;
    # compare the rotation-invariant parts (trace, zz), which do not depend on the seam image's frame
    nz2 = cs.normal[:, 2] ** 2
    trace, mzz = np.zeros(len(pos)), np.zeros(len(pos))
    for k in (cs.i, cs.j):
        ok = k >= 0
        np.add.at(trace, k[ok], radius[k[ok]] * cs.f_n[ok])
        np.add.at(mzz, k[ok], radius[k[ok]] * cs.f_n[ok] * nz2[ok])
    mom = rec["stress_moment_normal"]
    np.testing.assert_allclose(trace[mobile], mom[mobile, :3].sum(axis=1), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(mzz[mobile], mom[mobile, 2], rtol=1e-9, atol=1e-15)
    # branch vectors: centre to centre (|b| = a_i + a_j - delta) and centre to the wall contact point
    length = np.linalg.norm(cs.branch, axis=1)
    np.testing.assert_allclose(length[pair], radius[cs.i[pair]] + radius[cs.j[pair]] - cs.f_n[pair] / K_N,
                               rtol=1e-12)
    np.testing.assert_allclose(length[~pair], radius[cs.i[~pair]] - cs.f_n[~pair] / K_N, rtol=1e-9)


@pytest.mark.parametrize("method", ["bins", "gauss"])
def test_line_integral_conserves_sum_of_f_outer_b(disordered_packing, method):
    ds, _, pos, radius, glued = disordered_packing
    cs = rebuild_contacts(pos, radius, glued, _geometry(), K_N)
    settings = whole_file(method=method, dr=2.5e-3, dz=2.8e-3, kernel_width=1.0e-3, stress_integration="line",
                       line_points=5, min_particles=0.0)  # no cell masked: all of the stress is summed
    out = ContinuumFields(settings).compute(ds).to_dataset()
    assert out.attrs["stress_integration"] == "line" and out.attrs["line_contact_count_mismatch"] == 0.0
    assert out.attrs["line_contacts_per_snapshot"] == cs.n
    vol = out.volume.values
    m = cs.moment_sym6()
    # trace and zz are invariant under the rotations to local cylindrical axes: exact totals
    trace = np.nansum((out.sigma_rr + out.sigma_phiphi + out.sigma_zz).values * vol)
    assert trace == pytest.approx(m[:, :3].sum(), rel=1e-10)
    assert np.nansum(out.sigma_zz.values * vol) == pytest.approx(m[:, 2].sum(), rel=1e-10)
    assert np.nansum(out.p.values * vol) * 3 == pytest.approx(np.sum(cs.f_n * np.linalg.norm(cs.branch, axis=1)),
                                                               rel=1e-10)


def test_line_and_point_agree_on_bins_much_larger_than_particles(disordered_packing):
    ds = disordered_packing[0]
    big = dict(method="bins", dr=10e-3, dz=6e-3, z_max=0.012, weighting="centre")  # the engine's attribution
    point = ContinuumFields(whole_file(**big)).compute(ds).to_dataset()
    line = ContinuumFields(whole_file(stress_integration="line", **big)).compute(ds).to_dataset()
    assert point.attrs["stress_integration"] == "point"
    interior = (point.n_particles.values > 100)
    interior[0] = False  # next to the glued inner particles: their moments are not in the point stress
    interior[-1] = False  # at the outer wall the lattice overlaps the wall by up to 0.4 a, and l = a vs |b| = a - delta
    p = point.p.values[interior]
    assert p.min() > 0
    for c in ("rr", "phiphi", "zz", "rphi", "rz", "zphi"):
        diff = line[f"sigma_{c}"].values[interior] - point[f"sigma_{c}"].values[interior]
        assert np.max(np.abs(diff) / p) < 0.04, c
    assert np.max(np.abs(line.p.values[interior] / p - 1)) < 0.03
    # the branch (a_i + a_j - delta) is shorter than the engine's l = a_i + a_j: line is lower by about delta/d
    ratio = np.sum(line.p.values[interior]) / np.sum(p)
    assert 0.99 < ratio < 1.0


def _two_contacts(f_r, f_z, delta=2e-5):
    """Two isolated pairs of touching particles (overlap delta): one radial pair straddling the radial
    cell edge r_e with the fraction f_r of its branch inside the inner cell, one vertical pair straddling
    z_e with the fraction f_z of its branch in the lower cell."""
    grid = make_grid(R_I, R_O, 5e-3, 0.0, 0.012, 4e-3, WEDGE)
    d = 2 * R - delta
    r_e, z_e = grid.r_edges[8], grid.z_edges[1]
    z_mid, r_mid = grid.z[2], grid.r[12]
    u1, u2 = np.array([math.cos(0.4), math.sin(0.4), 0.0]), np.array([math.cos(1.0), math.sin(1.0), 0.0])
    pos = np.array([(r_e - f_r * d) * u1 + [0, 0, z_mid], (r_e + (1 - f_r) * d) * u1 + [0, 0, z_mid],
                    r_mid * u2 + [0, 0, z_e - f_z * d], r_mid * u2 + [0, 0, z_e + (1 - f_z) * d]])
    ds, rec = engine_snapshot(pos, R)
    assert rec["contacts_particle"].tolist() == [1, 1, 1, 1] and rec["contacts_wall"].tolist() == [0, 0, 0, 0]
    return ds, grid, K_N * delta * d


def _cell_moment(out, name, ir, iz):
    return float(out[name].values[ir, iz] * out.volume.values[ir, iz])


def test_a_contact_straddling_a_cell_edge_splits_by_branch_length():
    ds, grid, fd = _two_contacts(0.3, 0.6)
    common = dict(method="bins", dr=5e-3, dz=4e-3, z_max=0.012, min_particles=0.0)
    line = ContinuumFields(whole_file(stress_integration="line", line_points=10, **common)).compute(ds).to_dataset()
    point = ContinuumFields(whole_file(weighting="centre", **common)).compute(ds).to_dataset()
    assert (line.sizes["r"], line.sizes["z"]) == grid.shape
    # radial pair: 3 of the 10 quadrature points lie inside r_e; f_n |b| n (x) n = f_n d e_r e_r
    assert _cell_moment(line, "sigma_rr", 7, 2) == pytest.approx(0.3 * fd, rel=1e-9)
    assert _cell_moment(line, "sigma_rr", 8, 2) == pytest.approx(0.7 * fd, rel=1e-9)
    # vertical pair: 6 of 10 below z_e
    assert _cell_moment(line, "sigma_zz", 12, 0) == pytest.approx(0.6 * fd, rel=1e-9)
    assert _cell_moment(line, "sigma_zz", 12, 1) == pytest.approx(0.4 * fd, rel=1e-9)
    assert abs(_cell_moment(line, "sigma_zz", 7, 2)) < 1e-12 * fd
    assert abs(_cell_moment(line, "sigma_rr", 12, 0)) < 1e-12 * fd
    # the point approximation puts a f_n at each centre: half and half, whatever the straddle
    half = R * fd / (2 * R - 2e-5)
    for name, cells in (("sigma_rr", [(7, 2), (8, 2)]), ("sigma_zz", [(12, 0), (12, 1)])):
        for ir, iz in cells:
            assert _cell_moment(point, name, ir, iz) == pytest.approx(half, rel=1e-9)
    # with more points the split tends to the exact length fraction for any edge position
    ds, _, fd = _two_contacts(0.37, 0.81)
    fine = ContinuumFields(whole_file(stress_integration="line", line_points=200, **common)).compute(ds).to_dataset()
    assert _cell_moment(fine, "sigma_rr", 7, 2) / fd == pytest.approx(0.37, abs=1 / 200)
    assert _cell_moment(fine, "sigma_zz", 12, 0) / fd == pytest.approx(0.81, abs=1 / 200)


@pytest.mark.parametrize("method", ["bins", "gauss"])
def test_uniform_stress_of_a_compressed_crystal_is_recovered(method):
    """Tetragonally compressed FCC of equal spheres: sigma = n_p/2 sum over the 12 neighbours of
    k_n delta_c d_c n_c (x) n_c = diag(p_h, p_h, p_v), computed from the lattice vectors here."""
    a, c = A_TOUCH * (1 - 2e-3), A_TOUCH * (1 - 5e-3)
    height = 0.024
    pos = fcc_positions(a, 0.03, 0.09, 0.0, height, WEDGE, z0=c / 4, c=c)
    ds, rec = engine_snapshot(pos, R)
    vecs = [(sx * a / 2, sy * a / 2, 0) for sx in (-1, 1) for sy in (-1, 1)]
    vecs += [(sx * a / 2, 0, sz * c / 2) for sx in (-1, 1) for sz in (-1, 1)]
    vecs += [(0, sy * a / 2, sz * c / 2) for sy in (-1, 1) for sz in (-1, 1)]
    sigma = np.zeros((3, 3))
    for v in np.array(vecs):
        d = np.linalg.norm(v)
        sigma += 0.5 * K_N * (2 * R - d) * np.outer(v, v) / d
    sigma *= 4 / (a * a * c)
    assert sigma[2, 2] > 1.2 * sigma[0, 0] > 0 and abs(sigma[0, 1]) < 1e-12 * sigma[0, 0]
    settings = whole_file(method=method, dr=5e-3, dz=c, kernel_width=1.5e-3, z_max=height, stress_integration="line")
    out = ContinuumFields(settings).compute(ds).to_dataset()
    rr, zz = np.meshgrid(out.r.values, out.z.values, indexing="ij")
    # cells whose kernel (bins: the cell; gauss: 3 w about the centre) reaches no boundary particle
    m_r, m_z = ((3 * settings.kernel_width + 2 * R,) * 2 if method == "gauss"
                else (out.attrs["dr"] / 2 + 2 * R, c / 2 + 2 * R))
    bulk = (rr > 0.03 + m_r) & (rr < 0.09 - m_r) & (zz > m_z) & (zz < height - m_z)
    assert bulk.sum() >= 20
    scale = sigma[2, 2]
    expect = {"rr": sigma[0, 0], "phiphi": sigma[1, 1], "zz": sigma[2, 2], "rphi": 0.0, "rz": 0.0, "zphi": 0.0}
    tol = 0.015 if method == "bins" else 0.005  # bins of a lattice hold a fluctuating number of contacts
    for comp, value in expect.items():
        got = out[f"sigma_{comp}"].values[bulk]
        assert np.max(np.abs(got - value)) < tol * scale, comp
    assert np.mean(out.sigma_zz.values[bulk]) == pytest.approx(sigma[2, 2], rel=3e-3)
    assert np.mean(out.sigma_rr.values[bulk]) == pytest.approx(sigma[0, 0], rel=3e-3)


def test_line_settings_are_validated():
    with pytest.raises(ValueError, match="stress_integration"):
        whole_file(stress_integration="lines")
    with pytest.raises(ValueError, match="line_points"):
        whole_file(stress_integration="line", line_points=0)
    grid = make_grid(R_I, R_O, 5e-3, 0.0, 0.01, 5e-3, WEDGE)
    with pytest.raises(ValueError, match="n_points"):
        from analysis.cg import line_sums
        line_sums(make_kernel(grid, "bins"), grid.n_cells, np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 6)), 0)


def test_fields_file_says_which_integration_each_stress_used(tmp_path, disordered_packing):
    from analysis.fields import compute_fields
    from simcore.ncio import open_checked

    snap = tmp_path / "shear.nc"
    disordered_packing[0].to_netcdf(snap, engine="netcdf4")
    path = compute_fields(snap, tmp_path / "fields.nc", whole_file(stress_integration="line", line_points=3))
    out = open_checked(path, "fields")
    assert out.attrs["stress_integration"] == "line" and out.attrs["stress_line_points"] == 3
    assert out.attrs["stress_integration_full"] == "point"
    assert "branch vector" in out.attrs["stress_convention"] and "point approximation" in out.attrs["stress_convention"]
    assert out.attrs["line_contact_count_mismatch"] == 0.0
    assert "stress_integration" in out.sigma_rr.attrs["long_name"] and out.sigma_rr.attrs["units"] == "Pa"
    for name in out.data_vars:
        assert out[name].attrs.get("units") and out[name].attrs.get("long_name"), name
    point = ContinuumFields(whole_file()).compute(snap).to_dataset()
    assert point.attrs["stress_integration"] == "point" and point.attrs["stress_line_points"] == 0
    assert "line_contact_count_mismatch" not in point.attrs
