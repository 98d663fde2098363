"""Energy conservation, the periodic seam, glued particles, neighbour search."""
import math

import numpy as np
import pytest

from simcore.neighbours import ROW_CAPACITY, brute_force_pairs, build_verlet
from tests.simcore.conftest import at_azimuth, free_space_scene, make_sim, radial, scene, tangential

A = 1.0e-3


def total_energy(sim):
    ke, pe = sim.kinetic_potential()
    return ke + pe + sim.elastic_energy()


@pytest.mark.slow
def test_energy_is_conserved_without_damping_and_friction(rng):
    """A compressed 4x4x3 block of touching spheres, no damping: |dE|/E < 1e-5 over 1e5 steps."""
    sc = free_space_scene(friction=False, normal_damping=False).replace(
        material={"radius_min": 0.9e-3, "radius_max": 1.1e-3}, numerics={"dt": 2.0e-6})
    phi = 0.6
    er, et = radial(phi), tangential(phi)
    c = at_azimuth(0.06, phi, 0.02)
    pos = [c + (i * er + j * et) * 1.9e-3 + np.array([0, 0, k * 1.9e-3])
           for i in range(4) for j in range(4) for k in range(3)]
    radius = rng.uniform(0.9e-3, 1.1e-3, len(pos))
    sim = make_sim(sc, pos, radius, vel=rng.normal(0, 0.01, (len(pos), 3)))
    e0 = total_energy(sim)
    energies = []
    for _ in range(100):
        sim.run(1000)
        energies.append(total_energy(sim))
    drift = max(abs(e - e0) for e in energies) / e0
    assert sim.n_contacts() > 0 or sim.rebuilds > 1
    assert drift < 1e-5


def test_single_particle_crossing_the_seam_keeps_speed_and_spin():
    sc = free_space_scene()
    theta = sc.geometry.wedge_angle
    v = np.array([0.0, -0.05, 0.0])  # towards phi < 0
    sim = make_sim(sc, [[0.06, 0.2e-3, 0.02]], A, vel=[v], spin=[[1.0, 2.0, 3.0]])
    sim.run(2000)
    sim.rebuild()  # wraps now
    x, y = sim.state.pos[0, :2]
    phi = math.atan2(y, x) % (2 * math.pi)
    assert theta - 0.01 < phi < theta  # re-entered at phi = Theta
    assert np.linalg.norm(sim.state.vel[0]) == pytest.approx(0.05, rel=1e-12)
    assert np.linalg.norm(sim.state.spin[0]) == pytest.approx(math.sqrt(14.0), rel=1e-12)
    # it left through phi = 0, so it and its velocity were rotated by +Theta
    c, s = math.cos(theta), math.sin(theta)
    np.testing.assert_allclose(sim.state.vel[0], [c * v[0] - s * v[1], s * v[0] + c * v[1], 0.0], atol=1e-15)


def oblique_collision(phi_c, straddle_rebuild_at=None):
    """A frictional oblique collision with spins, centred at azimuth phi_c; result in local coordinates."""
    sc = free_space_scene().replace(material={"mu": 0.5})
    et, er = tangential(phi_c), radial(phi_c)
    c = at_azimuth(0.06, phi_c, 0.02)
    pos = [c - 1.005 * A * et, c + 1.005 * A * et + 0.3 * A * er]
    vel = [0.02 * et + 0.01 * er, -0.02 * et]
    spin = [40.0 * er + [0, 0, 20.0], -30.0 * et]
    sim = make_sim(sc, pos, A, vel=vel, spin=spin)
    forces = []
    for s in range(400):
        sim.run(1)
        if straddle_rebuild_at is not None and s in straddle_rebuild_at:
            sim.rebuild()
        forces.append(np.linalg.norm(sim.force[0]))
    # express the final state in the local (er, et, z) frame of each particle's own azimuth
    out = []
    for i in range(2):
        p = sim.state.pos[i]
        ph = math.atan2(p[1], p[0])
        # relative to the collision's frame: rotate back by the particle's own wedge turns
        basis = np.array([radial(ph), tangential(ph), [0, 0, 1.0]])
        out.append(np.concatenate([basis @ sim.state.vel[i], basis @ sim.state.spin[i], [np.hypot(*p[:2]), p[2]]]))
    return np.array(out), np.array(forces)


def test_collision_across_the_seam_equals_the_same_collision_inside_the_wedge():
    inside, f_inside = oblique_collision(math.pi / 4)
    across, f_across = oblique_collision(0.0, straddle_rebuild_at={100, 200, 300})
    assert f_inside.max() > 0
    np.testing.assert_allclose(f_across, f_inside, rtol=1e-7, atol=1e-12)
    # sort by radius so that particles are compared with their counterparts
    np.testing.assert_allclose(across[np.argsort(across[:, 6])], inside[np.argsort(inside[:, 6])],
                               rtol=1e-6, atol=1e-9)


@pytest.mark.slow
def test_glued_particle_on_rotating_bottom_moves_at_r_omega():
    sc = scene(effects={"gravity": False}, shear={"f_o": 0.5})
    omega = sc.shear.omega_o
    r = 0.1
    pos = [at_azimuth(0.05, 0.3, 0.03), at_azimuth(r, 0.2, 0.0), at_azimuth(0.05, 0.2, 0.0)]
    sim = make_sim(sc, pos, A, glued=[0, 4, 3])
    steps = 100000  # 0.5 s: the glued particle turns by 1.57 rad, crossing the seam
    sim.run(steps)
    sim.rebuild()
    p = sim.state.pos[1]
    expected_phi = (0.2 + omega * steps * sc.numerics.dt) % sc.geometry.wedge_angle
    assert math.atan2(p[1], p[0]) % (2 * math.pi) == pytest.approx(expected_phi, abs=1e-9)
    assert np.hypot(*p[:2]) == pytest.approx(r, rel=1e-12)
    assert np.linalg.norm(sim.state.vel[1]) == pytest.approx(r * omega, rel=1e-12)
    np.testing.assert_array_equal(sim.state.pos[2], pos[2])  # the static group stays


def _pairs(start, nbr, shift):
    return {(i, int(nbr[e]), int(shift[e])) for i in range(len(start) - 1) for e in range(start[i], start[i + 1])}


@pytest.mark.parametrize("ratio", [3.0, 10.0])
def test_neighbour_list_equals_brute_force_including_the_seam(rng, ratio):
    theta = math.pi / 2
    n = 1500
    a_min = 0.4e-3
    radius = rng.uniform(a_min, a_min * ratio, n)
    radius[:5] = a_min * ratio
    radius[5:50] = a_min
    phi = rng.uniform(0, theta, n)
    phi[:60] = rng.uniform(0, 0.05, 60)        # crowd both seams
    phi[60:120] = rng.uniform(theta - 0.05, theta, 60)
    r = rng.uniform(0.02, 0.03, n)
    pos = np.stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(0, 0.008, n)], axis=1)
    n_mobile = 1400
    skin = 0.2e-3
    start, nbr, shift = build_verlet(pos, radius, n_mobile, skin, theta, True)
    expected = set(brute_force_pairs(pos, radius, n_mobile, skin, theta, True))
    got = _pairs(start, nbr, shift)
    assert len(expected) > 500
    assert got == expected
    assert any(s != 0 for (_, _, s) in got)


def test_neighbour_list_rows_wider_than_the_search_buffer(rng):
    """A crowd in which every particle has more partners than a row of the search buffer holds: the list
    is still complete (the search is repeated with wider rows) and each row is sorted by partner."""
    n, n_mobile = 300, 260
    radius = rng.uniform(0.5e-3, 1.5e-3, n)
    pos = np.array([0.05, 0.01, 0.0]) + rng.uniform(0.0, 4e-3, (n, 3))
    start, nbr, shift = build_verlet(pos, radius, n_mobile, 0.45e-3, math.pi / 2, False)
    assert _pairs(start, nbr, shift) == set(brute_force_pairs(pos, radius, n_mobile, 0.45e-3, math.pi / 2, False))
    assert np.diff(start).max() > ROW_CAPACITY
    assert all(np.all(np.diff(nbr[start[i]:start[i + 1]]) > 0) for i in range(n))
