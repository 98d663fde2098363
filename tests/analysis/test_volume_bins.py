"""Volume-weighted toroidal bins (analysis.cg, weighting 'volume'): the Lätzel–Luding weight w_V^p = the
fraction of particle p's volume in the cell (Luding, 'The effect of friction on wide shear bands', eq. 1)."""
import math

import numpy as np
import pytest

from analysis.cg import BALL, ball_points, make_bin_kernel, make_grid
from analysis.fields import ContinuumFields, FieldSettings
from analysis.synthetic import fcc_positions, make_scene_dict, make_synthetic_snapshots

from .conftest import OMEGA_O

WEDGE = math.pi / 2


def _cap_fraction(a, s):
    """Fraction of a sphere of radius a beyond a plane at distance s from its centre (s in [-a, a]):
    the cap of height h = a - s has volume pi h^2 (3a - h)/3, the sphere 4 pi a^3/3."""
    h = a - s
    return math.pi * h * h * (3 * a - h) / 3 / (4 * math.pi * a ** 3 / 3)


def test_ball_quadrature_has_equal_shares_inside_the_ball_and_quantile_marginals():
    assert BALL.shape == (48, 3)
    assert np.all(np.linalg.norm(BALL, axis=1) <= 1.0)
    assert np.allclose(BALL.mean(axis=0), 0.0, atol=1e-12)
    assert np.mean(np.sum(BALL ** 2, axis=1)) == pytest.approx(3 / 5, rel=0.01)  # <|u|^2> of the unit ball
    # every plane cut along x, y or z: the share of points beyond it is within 1/(2K) of the cap fraction
    for ax in range(3):
        for s in np.linspace(-0.99, 0.99, 397):
            assert abs(np.mean(BALL[:, ax] > s) - _cap_fraction(1.0, s)) <= 0.5 / 48 + 1e-12
    assert np.array_equal(ball_points(), BALL)  # fixed, deterministic design


@pytest.mark.parametrize("s_over_a", [-0.8, -0.45, -0.1, 0.0, 0.3, 0.6, 0.9])
def test_sphere_straddling_a_cell_edge_gets_the_cap_volume_fraction(s_over_a):
    grid = make_grid(0.02, 0.08, 2.5e-3, 0.0, 0.028, 2.8e-3, WEDGE)
    kernel = make_bin_kernel(grid, "volume")
    nz = grid.shape[1]
    a = 1.2e-3
    # z: the edge z_e between cells iz = 4 and 5 is a plane; centre at s below it, the cap above goes to iz = 5
    z_e, r0 = grid.z_edges[5], grid.r[10]
    w = kernel(np.array([r0]), np.array([z_e - s_over_a * a]), np.array([a])).toarray()[0]
    assert w.sum() == pytest.approx(1.0, abs=1e-15)
    assert w[10 * nz + 5] == pytest.approx(_cap_fraction(a, s_over_a * a), abs=0.02)
    assert w[10 * nz + 4] == pytest.approx(1 - _cap_fraction(a, s_over_a * a), abs=0.02)
    # r: the edge r_e is a cylinder of radius ~0.07 m >> a, nearly a plane; the cap outside goes to ir = 20
    r_e, z0 = grid.r_edges[20], grid.z[5]
    w = kernel(np.array([r_e - s_over_a * a]), np.array([z0]), np.array([a])).toarray()[0]
    assert w[20 * nz + 5] == pytest.approx(_cap_fraction(a, s_over_a * a), abs=0.02)
    assert w[19 * nz + 5] == pytest.approx(1 - _cap_fraction(a, s_over_a * a), abs=0.02)


def test_rows_sum_to_one_inside_and_zero_outside_and_points_are_centre_binned():
    grid = make_grid(0.02, 0.08, 2.5e-3, 0.0, 0.028, 2.8e-3, WEDGE)
    kernel = make_bin_kernel(grid, "volume")
    # a sphere cut by the bottom of the grid (its lower half outside): renormalised onto the cells inside
    r = np.array([0.05, 0.05, 0.05, 0.10])
    z = np.array([0.0, 0.014, -1e-3, 0.01])
    w = kernel(r, z, np.full(4, 1e-3)).toarray()
    assert np.allclose(w.sum(axis=1), [1.0, 1.0, 0.0, 0.0], rtol=0, atol=1e-15)
    centre = make_bin_kernel(grid, "centre")(r, z).toarray()
    assert np.array_equal(kernel(r, z).toarray(), centre)  # no radius: points, the centre's cell
    with pytest.raises(ValueError, match="weighting"):
        make_bin_kernel(grid, "mass")
    with pytest.raises(ValueError, match="weighting"):
        FieldSettings.whole_file(weighting="vicinity")


@pytest.mark.parametrize("weighting", ["centre", "volume"])
def test_mass_is_conserved_exactly_with_both_weightings(make_snapshots, weighting):
    ds = make_snapshots(8000, 3, seed=13, v_phi_fn=lambda r, z: OMEGA_O * r)
    f = ContinuumFields(FieldSettings.whole_file(weighting=weighting)).compute(ds)
    out = f.to_dataset()
    total = ds.mass.values[ds.glued.values == 0].sum()
    assert float((out.rho * out.volume).sum()) == pytest.approx(total, rel=1e-12)
    assert float((out.n_particles).sum()) == pytest.approx(float((ds.glued.values == 0).sum()), rel=1e-12)
    assert out.attrs["weighting"] == weighting and weighting in out.attrs["weighting_definition"]


def test_volume_weighting_smooths_nu_of_an_fcc_crystal_in_the_papers_cells():
    """Touching spheres (d = 2 mm) on an FCC lattice in cells of dr = 2.5 mm, dz = 2.8 mm (the paper's):
    a cell holds a fluctuating number of centres, so centre binning scatters nu about pi/(3 sqrt 2);
    volume weighting gives every cell its share of each sphere and keeps the same mean."""
    radius, height = 1.0e-3, 0.024
    a = 2 * math.sqrt(2) * radius
    pos = fcc_positions(a, 0.025, 0.095, 0.0, height, WEDGE, z0=radius)
    scene = make_scene_dict(radius_min=radius, radius_max=radius)
    ds = make_synthetic_snapshots(len(pos), 1, scene=scene, positions=pos[None], n_glued=10)
    nu = {}
    for weighting in ("centre", "volume"):
        out = ContinuumFields(FieldSettings.whole_file(weighting=weighting, z_max=0.028)).compute(ds).to_dataset()
        rr, zz = np.meshgrid(out.r.values, out.z.values, indexing="ij")
        bulk = (rr > 0.03) & (rr < 0.09) & (zz > 4e-3) & (zz < height - 4e-3)
        nu[weighting] = out.nu.values[bulk]
    assert nu["centre"].size >= 100
    nu_fcc = math.pi / (3 * math.sqrt(2))
    std_c, std_v = np.std(nu["centre"]), np.std(nu["volume"])
    assert std_v < 0.6 * std_c
    assert np.mean(nu["volume"]) == pytest.approx(np.mean(nu["centre"]), rel=0.01)
    assert np.mean(nu["volume"]) == pytest.approx(nu_fcc, rel=0.01)
    assert np.max(np.abs(nu["volume"] / nu_fcc - 1)) < np.max(np.abs(nu["centre"] / nu_fcc - 1))
