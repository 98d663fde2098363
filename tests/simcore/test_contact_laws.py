"""Two-particle and particle-wall cases with analytic answers (linear spring-dashpot)."""
import math

import numpy as np
import pytest

from simcore.geometry import GRAVITY_ACCELERATION as G
from simcore.scene import contact_time, restitution
from simcore.spheres import sphere_mass
from tests.simcore.conftest import at_azimuth, free_space_scene, make_sim, radial, scene, tangential

A = 1.0e-3
K, GAMMA = 100.0, 2.0e-3


def clamped_oscillator(k, gamma, m_r):
    """Exact duration and restitution of the contact when the force is clamped at >= 0.

    delta(t) = (v/w) e^{-b t} sin(w t); the force k delta + gamma delta' reaches zero at
    w t* = pi - atan(gamma w / (k - gamma b)), after which the particles fly apart freely.
    """
    b = gamma / (2 * m_r)
    w = math.sqrt(k / m_r - b * b)
    phase = math.pi - math.atan2(gamma * w, k - gamma * b)
    t_star = phase / w
    e = math.exp(-b * t_star) * abs(math.cos(phase) - b / w * math.sin(phase))
    return t_star, e


def head_on(dt, gamma=GAMMA):
    sc = free_space_scene(friction=False, normal_damping=gamma > 0)
    sc = sc.replace(numerics={"dt": dt}, material={"gamma_n": gamma, "radius_min": A, "radius_max": A},
                    preparation={"dt_factor": 1.0})
    phi, v0 = math.pi / 4, 0.01
    ex = radial(phi)
    pos = [at_azimuth(0.06, phi, 0.02) - 1.01 * A * ex, at_azimuth(0.06, phi, 0.02) + 1.01 * A * ex]
    sim = make_sim(sc, pos, A, vel=[v0 * ex, -v0 * ex])
    st = sim.state
    m = sphere_mass(A, sc.material.density)
    t_in = t_out = None
    f_on = f_off = None
    prev_gap = np.linalg.norm(st.pos[0] - st.pos[1]) - 2 * A
    prev_f = 0.0
    for _ in range(int(0.01 / dt)):
        sim.run(1)
        gap = np.linalg.norm(st.pos[0] - st.pos[1]) - 2 * A
        delta_dot = -float(np.dot(st.vel[1] - st.vel[0], ex))  # overlap rate
        f = K * (-gap) + gamma * delta_dot  # the unclamped law, to find where the clamp starts
        if t_in is None and gap < 0:
            t_in = st.time - dt * gap / (gap - prev_gap)  # linear interpolation of the crossing
        if t_in is not None and f_on is None and f > 0:
            f_on = st.time
        if f_on is not None and f_off is None and f <= 0 < prev_f:
            f_off = st.time - dt * f / (f - prev_f)
        if t_in is not None and gap >= 0 > prev_gap:
            t_out = st.time - dt * gap / (gap - prev_gap)
            break
        prev_gap, prev_f = gap, f
    v_out = float(np.dot(st.vel[1] - st.vel[0], ex))
    return {"t_geometric": t_out - t_in, "t_force": (f_off or t_out) - t_in, "e": v_out / (2 * v0), "m": m}


@pytest.mark.parametrize("fraction", [50, 200])
def test_head_on_collision_matches_analytic_contact_time_and_restitution(fraction):
    m_r = sphere_mass(A, 2000.0) / 2
    tc = contact_time(K, GAMMA, m_r)
    res = head_on(tc / fraction)
    t_star, e_clamped = clamped_oscillator(K, GAMMA, m_r)
    # the force is clamped at >= 0, so the force acts for t* (< t_c) ...
    assert res["t_force"] == pytest.approx(t_star, rel=5e-3)
    # ... and the particles separate geometrically at about t_c
    assert res["t_geometric"] == pytest.approx(tc, rel=5e-3)
    assert res["e"] == pytest.approx(e_clamped, rel=5e-3)
    # the textbook (unclamped) restitution differs from the clamped one by < 0.5 % here
    assert res["e"] == pytest.approx(restitution(K, GAMMA, m_r), rel=5e-3)


def test_collision_converges_with_time_step():
    m_r = sphere_mass(A, 2000.0) / 2
    tc = contact_time(K, GAMMA, m_r)
    _, e_exact = clamped_oscillator(K, GAMMA, m_r)
    errors = [abs(head_on(tc / f)["e"] - e_exact) for f in (20, 40, 80)]
    assert errors[2] < errors[1] < errors[0]
    assert errors[0] / errors[2] > 3.0  # at least first order


def test_undamped_collision_is_elastic():
    res = head_on(contact_time(K, 0.0, sphere_mass(A, 2000.0) / 2) / 100, gamma=0.0)
    assert res["e"] == pytest.approx(1.0, abs=1e-4)


def test_normal_force_never_pulls():
    """The dashpot is clamped: the force on separating particles is never attractive."""
    # strong damping (25x the default; never settled here: no extra settling damping, or its step would be refused)
    sc = free_space_scene(friction=False).replace(material={"gamma_n": 0.05}, preparation={"damping_factor": 1.0})
    phi = 0.6
    ex = radial(phi)
    pos = [at_azimuth(0.06, phi, 0.02) - 0.99 * A * ex, at_azimuth(0.06, phi, 0.02) + 0.99 * A * ex]
    sim = make_sim(sc, pos, A, vel=[-0.02 * ex, 0.02 * ex])  # separating while overlapping
    for _ in range(200):
        sim.run(1)
        assert np.dot(sim.force[1], ex) >= 0.0
        assert np.dot(sim.force[0], ex) <= 0.0


def test_particle_at_rest_on_bottom_has_overlap_mg_over_k():
    sc = scene(effects={"rough_walls": False, "friction": False})
    pos = [at_azimuth(0.05, 0.5, A * 0.999)]
    sim = make_sim(sc, pos, A)
    sim.run(40000)  # 0.2 s, many damping times
    m = sphere_mass(A, 2000.0)
    overlap = A - sim.state.pos[0, 2]
    assert overlap == pytest.approx(m * G / K, rel=1e-2)
    assert abs(sim.state.vel[0, 2]) < 1e-6


def test_sliding_sphere_ends_rolling_at_five_sevenths():
    sc = scene(effects={"rough_walls": False}, material={"mu": 0.4})
    phi = 0.7
    v0 = 0.02
    m = sphere_mass(A, 2000.0)
    z0 = A - m * G / K
    sim = make_sim(sc, [at_azimuth(0.05, phi, z0)], A, vel=[v0 * tangential(phi)])
    sim.run(20000)  # 0.1 s; sliding lasts 2 v0 / (7 mu g) = 1.5 ms
    v = np.linalg.norm(sim.state.vel[0, :2])
    assert v == pytest.approx(5.0 / 7.0 * v0, rel=1e-2)
    # rolling without slipping: v = a |w|
    assert np.linalg.norm(sim.state.spin[0]) * A == pytest.approx(v, rel=1e-2)


@pytest.mark.parametrize("mu", [0.4, 10.0])
def test_coulomb_limit_holds_at_every_step_of_an_oblique_wall_impact(mu):
    sc = scene(effects={"rough_walls": False}, material={"mu": mu})
    phi = 0.7
    m = sphere_mass(A, 2000.0)
    vel = 0.05 * tangential(phi) + np.array([0, 0, -0.05])
    sim = make_sim(sc, [at_azimuth(0.05, phi, 1.02 * A)], A, vel=[vel], spin=[[30.0, -20.0, 5.0]])
    touched = 0
    for _ in range(3000):
        sim.run(1)
        f_wall = sim.force[0] + np.array([0, 0, m * G])  # force minus gravity = wall force
        fn, ft = f_wall[2], np.linalg.norm(f_wall[:2])
        if fn > 0:
            touched += 1
            assert ft <= mu * fn * (1 + 1e-9) + 1e-15
    assert touched > 50


def test_coulomb_limit_pair_oblique_impact():
    sc = free_space_scene().replace(material={"mu": 0.3})
    phi = 0.5
    ex, et = radial(phi), tangential(phi)
    c = at_azimuth(0.06, phi, 0.02)
    sim = make_sim(sc, [c - 1.01 * A * ex, c + 1.01 * A * ex], A, vel=[0.02 * ex + 0.02 * et, -0.02 * ex],
                   spin=[[0, 0, 50.0], [0, 0, -10.0]])
    touched = 0
    for _ in range(3000):
        sim.run(1)
        n = sim.state.pos[0] - sim.state.pos[1]
        n /= np.linalg.norm(n)
        f = sim.force[0]
        fn = np.dot(f, n)
        ft = np.linalg.norm(f - fn * n)
        if fn > 0:
            touched += 1
            assert ft <= 0.3 * fn * (1 + 1e-9) + 1e-15
    assert touched > 20


def test_particle_with_more_contacts_than_a_batch_gets_every_force():
    """A big sphere touched by 2.5 batches of small ones (its neighbour-list row outgrows the kernel's
    contact batch): every contact's force k delta n reaches both partners."""
    from simcore.kernels.forces import BATCH

    sc = free_space_scene(friction=True)
    big, small, delta = 8.0e-3, 0.5e-3, 1.0e-5
    centre = at_azimuth(0.06, math.pi / 4, 0.03)
    n = int(2.5 * BATCH)
    k = np.arange(n) + 0.5  # Fibonacci points on the upper hemisphere
    cos_t = 1.0 - k / n
    sin_t = np.sqrt(1.0 - cos_t**2)
    ang = math.pi * (3.0 - math.sqrt(5.0)) * k
    u = np.column_stack([sin_t * np.cos(ang), sin_t * np.sin(ang), cos_t])
    pos = np.vstack([centre, centre + (big + small - delta) * u])
    gaps = np.linalg.norm(pos[1:, None] - pos[None, 1:], axis=-1) + 3 * small * np.eye(n)
    assert gaps.min() > 2 * small  # the small ones touch only the big one
    sim = make_sim(sc, pos, np.r_[big, np.full(n, small)])
    assert sim.n_contacts() == n
    np.testing.assert_allclose(sim.force[1:], K * delta * u, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(sim.force[0], -K * delta * u.sum(axis=0), rtol=1e-9)
