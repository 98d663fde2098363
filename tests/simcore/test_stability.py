"""Hard cases stay stable, or stop with a clear error (never a silent NaN)."""
import math

import numpy as np
import pytest

from simcore.geometry import GRAVITY_ACCELERATION
from simcore.simulator import SimulationError
from tests.simcore.conftest import at_azimuth, free_space_scene, make_sim, radial, scene


def test_exploding_run_stops_naming_particle_step_and_quantity():
    sc = free_space_scene(friction=False).replace(numerics={"dt": 2.0e-3, "allow_unstable_dt": True})
    ex = radial(0.5)
    c = at_azimuth(0.06, 0.5, 0.02)
    sim = make_sim(sc, [c - 0.5e-3 * ex, c + 0.5e-3 * ex], 1e-3)
    with pytest.raises(SimulationError) as err:
        sim.run(2000)
    msg = str(err.value)
    assert "step" in msg and "particle" in msg
    assert "outside the cell" in msg or "non-finite" in msg
    assert err.value.step is not None and err.value.step <= 2000


def test_a_failure_names_the_particle_by_its_id_not_its_memory_slot():
    """After a reordering the memory slot of a particle is not its id: the error gives the id."""
    from simcore.simulator import Status

    sc = free_space_scene(friction=False)
    c = at_azimuth(0.06, 0.5, 0.02)
    sim = make_sim(sc, [c, c + [0.0, 0.0, 0.01]], 1e-3)
    sim.ids = np.array([1, 0])               # as if reordered: slot 0 holds particle 1
    sim.state.pos[0] = np.nan
    with pytest.raises(SimulationError) as err:
        sim._fail(Status.NONFINITE, -1)
    assert err.value.particle == 1 and "particle id 1 (memory slot 0" in str(err.value)


def test_strong_initial_overlaps_relax_without_explosion():
    """A lattice pressed to overlaps of 30 % of a radius relaxes under the settling damping: no energy is
    created, speeds stay bounded, and no particle leaves the cell."""
    sc = scene(effects={"rough_walls": False})
    a = 1e-3
    s = 2 * a * (1 - 0.15)  # overlap 0.3 a with each lattice neighbour
    er, et = radial(0.7), np.array([-math.sin(0.7), math.cos(0.7), 0.0])
    c = at_azimuth(0.06, 0.7, 0.0)
    pos = [c + i * s * er + j * s * et + [0, 0, a + k * s] for i in range(-4, 5) for j in range(-4, 5)
           for k in range(5)]
    sim = make_sim(sc, pos, a, damp_scale=10.0)
    ke, pe = sim.kinetic_potential()
    e0 = ke + pe + sim.elastic_energy()
    assert sim.overlap_max() == pytest.approx(0.3 * a, rel=1e-6)
    vmax = 0.0
    for _ in range(40):
        sim.run(500)
        ke, pe = sim.kinetic_potential()
        assert ke + pe + sim.elastic_energy() <= e0 * (1 + 1e-9)
        vmax = max(vmax, float(np.linalg.norm(sim.state.vel, axis=1).max()))
    r = np.hypot(sim.state.pos[:, 0], sim.state.pos[:, 1])
    assert np.all(np.isfinite(sim.state.pos))
    assert np.all((r > sc.geometry.R_i) & (r < sc.geometry.R_o) & (sim.state.pos[:, 2] > 0))
    # all the elastic energy of one particle's contacts in its own motion would give ~2 m/s
    assert vmax < 2.0
    assert sim.overlap_max() < 0.5 * 0.3 * a  # relaxing: at most half the initial overlap is left


def test_stiffer_particles_with_scaled_step_keep_energy_bounded(rng):
    k = 1.0e5  # 1000 x stiffer, dt scaled by 1/sqrt(1000)
    sc = free_space_scene(friction=False, normal_damping=False).replace(
        material={"k_n": k, "radius_min": 1e-3, "radius_max": 1e-3},
        numerics={"dt": 5.0e-6 / math.sqrt(1000.0)})
    ex = radial(0.5)
    c = at_azimuth(0.06, 0.5, 0.02)
    pos = [c + i * 2.001e-3 * ex for i in range(-3, 4)]
    vel = rng.normal(0, 0.05, (7, 3))
    sim = make_sim(sc, pos, 1e-3, vel=vel)
    ke0, _ = sim.kinetic_potential()
    e0 = ke0 + sim.elastic_energy()
    for _ in range(20):
        sim.run(2000)
        ke, _ = sim.kinetic_potential()
        assert abs(ke + sim.elastic_energy() - e0) < 1e-4 * e0


@pytest.mark.parametrize("mu", [0.0, 10.0])
def test_extreme_friction_is_stable(mu, rng):
    """mu = 0 exactly and mu = 10 (sticking almost everywhere): a falling block settles without blowing up."""
    sc = scene(effects={"rough_walls": False}, material={"mu": mu})
    assert sc.effects.friction == (mu > 0)
    a = 1e-3
    er, et = radial(0.7), np.array([-math.sin(0.7), math.cos(0.7), 0.0])
    c = at_azimuth(0.06, 0.7, 0.0)
    pos = [c + (i * er + j * et) * 2.05 * a + [0, 0, a * 1.01 + k * 2.05 * a]
           for i in range(4) for j in range(4) for k in range(4)]
    sim = make_sim(sc, pos, a, vel=rng.normal(0, 0.05, (64, 3)), spin=rng.normal(0, 20.0, (64, 3)))
    sim.run(20000)
    assert np.all(np.isfinite(sim.state.vel))
    # nothing can fall faster than from the top of the block: sqrt(2 g h) + the initial speeds
    assert float(np.linalg.norm(sim.state.vel, axis=1).max()) < math.sqrt(2 * GRAVITY_ACCELERATION * 8 * a) + 0.3
    assert sim.overlap_max() < 0.1 * a


def test_high_rotation_rate_keeps_every_particle_inside():
    sc = scene(shear={"f_o": 5.0})  # outer wall speed 3.5 m/s: I far above 0.1
    rng = np.random.default_rng(5)
    n = 200
    phi = rng.uniform(0.1, 1.4, n)
    r = rng.uniform(0.09, 0.105, n)
    pos = np.stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(1.6e-3, 0.006, n)], axis=1)
    glued_r = np.linspace(0.087, 0.108, 12)
    glued = np.stack([glued_r * np.cos(0.7), glued_r * np.sin(0.7), np.zeros(12)], axis=1)
    sim = make_sim(sc, np.concatenate([pos, glued]), 0.7e-3, glued=[0] * n + [4] * 12)
    for _ in range(20):
        sim.run(1000)  # the run stops with SimulationError if a particle crosses a wall
    rr = np.hypot(sim.state.pos[:n, 0], sim.state.pos[:n, 1])
    assert np.all(rr > sc.geometry.R_i) and np.all(rr < sc.geometry.R_o)
    assert np.all(sim.state.pos[:n, 2] > 0)


def test_particles_on_the_seam_and_at_the_walls_start_cleanly():
    sc = scene(effects={"gravity": False, "rough_walls": False})
    theta = sc.geometry.wedge_angle
    a = 1e-3
    pos = [at_azimuth(0.05, 0.0, 0.01), at_azimuth(0.05, theta - 1e-12, 0.01 + 2.5 * a),
           at_azimuth(0.05, 0.0, 0.01 + 2 * a * 0.999) + [0, 1e-4, 0],
           at_azimuth(sc.geometry.R_i + a, 0.5, 0.01), at_azimuth(sc.geometry.R_o - a, 0.5, 0.01),
           at_azimuth(0.05, theta * 0.5, a)]
    sim = make_sim(sc, pos, a)
    sim.run(5000)
    assert np.all(np.isfinite(sim.state.pos))
    assert sim.n_contacts() >= 1


def test_single_particle_and_only_glued_particles_run():
    sc = scene()
    sim = make_sim(sc, [at_azimuth(0.05, 0.5, 0.01)], 1e-3)
    sim.run(1000)
    assert sim.state.pos[0, 2] < 0.01
    only_glued = make_sim(sc, [at_azimuth(0.1, 0.3, 0.0), at_azimuth(0.05, 0.3, 0.0)], 1e-3, glued=[4, 3])
    only_glued.run(1000)
    assert only_glued.state.n_mobile == 0
    ke, pe = only_glued.kinetic_potential()
    assert ke == 0.0 and pe == 0.0


@pytest.mark.slow
def test_energy_balance_closes_over_a_million_steps():
    """Work of the moving walls = dissipation + change of kinetic, potential and elastic energy, within 1 %,
    over 1e6 steps of a small frictional pile sheared by the rotating bottom and outer wall."""
    sc = scene(shear={"f_o": 0.5}, material={"radius_min": 1.0e-3, "radius_max": 1.2e-3})  # dt = 5e-6 s
    rng = np.random.default_rng(11)
    a = 1.1e-3
    phi = np.linspace(0.2, 1.3, 8)
    r = np.linspace(0.088, 0.104, 4)
    pos = [at_azimuth(rr, pp, a * (1.02 + 2.2 * k)) for rr in r for pp in phi for k in range(2)]
    glued_r = np.linspace(0.087, 0.108, 8)
    glued = [at_azimuth(rr, pp, 0.0) for rr in glued_r for pp in np.linspace(0.1, 1.45, 12)]
    radius = np.concatenate([rng.uniform(1.0e-3, 1.2e-3, len(pos)), np.full(len(glued), 1.0e-3)])
    sim = make_sim(sc, np.concatenate([pos, glued]), radius, glued=[0] * len(pos) + [4] * len(glued))
    ke0, pe0 = sim.kinetic_potential()
    e0 = ke0 + pe0 + sim.elastic_energy()
    sim.run(1_000_000)
    ke, pe = sim.kinetic_potential()
    d_e = ke + pe + sim.elastic_energy() - e0
    dissipated, wall_work = sim.energy
    assert wall_work > 0 and dissipated > 0
    assert abs(wall_work - dissipated - d_e) < 0.01 * wall_work


def test_time_step_at_the_stability_limit_runs_stably():
    """dt = dt_max_fraction * t_c,min (the largest step the scene accepts): two of the smallest particles
    collide and separate with a restitution close to the analytic one, no blow-up."""
    from simcore.scene import restitution, shortest_contact_time

    base = free_space_scene(friction=False)
    dt = base.numerics.dt_max_fraction * shortest_contact_time(base)
    sc = base.replace(numerics={"dt": dt}, preparation={"dt_factor": 1.0})
    a = sc.material.radius_min
    ex = radial(0.5)
    c = at_azimuth(0.06, 0.5, 0.02)
    sim = make_sim(sc, [c - 1.02 * a * ex, c + 1.02 * a * ex], a, vel=[0.01 * ex, -0.01 * ex])
    sim.run(int(0.02 / dt))
    v_out = float(np.dot(sim.state.vel[1] - sim.state.vel[0], ex))
    m = 4.0 / 3.0 * math.pi * a**3 * sc.material.density
    assert np.all(np.isfinite(sim.state.vel))
    assert v_out / 0.02 == pytest.approx(restitution(sc.material.k_n, sc.material.gamma_n, m / 2), rel=0.05)


def test_empty_scene_runs():
    sim = make_sim(scene(), np.zeros((0, 3)), np.zeros(0))
    sim.run(100)
    assert sim.state.n == 0 and sim.kinetic_potential() == (0.0, 0.0)


def test_stable_step_of_the_undamped_spring_is_two_over_omega_and_damping_lowers_it():
    from simcore.stability import stable_step, verlet_growth

    assert stable_step(1.0e4, 0.0) == pytest.approx(2.0e-4, rel=1e-6)
    assert verlet_growth(1.0e4, 0.0, 1.9e-4) == pytest.approx(1.0, abs=1e-9)  # undamped: on the unit circle
    steps = [stable_step(1.0e4, c) for c in (1.0e3, 1.0e4, 3.0e4, 1.0e5)]
    assert steps[0] > 1.7e-4 and all(b < a for a, b in zip(steps, steps[1:], strict=False))


@pytest.mark.parametrize("factor, stable", [(0.8, True), (1.25, False)])
def test_the_stable_step_is_where_the_engines_damped_contact_starts_to_grow(factor, stable):
    """A radius_min particle resting on the bottom under gravity, its contact damped 10x as while settling
    (overdamped), released 50 % past its resting overlap mg/k: below the stable step of its contact
    (simcore.stability.stable_step, m_r = m) it comes to rest; above it the engine's own step makes the
    contact ring up until the particle jumps off the floor."""
    from simcore.spheres import sphere_mass
    from simcore.stability import settling_step_limit, stable_step

    sc = scene(effects={"rough_walls": False, "friction": False}, numerics={"allow_unstable_dt": True})
    mat, damping = sc.material, sc.preparation.damping_factor
    a = mat.radius_min
    m = sphere_mass(a, mat.density)
    limit = stable_step(math.sqrt(mat.k_n / m), damping * mat.gamma_n / m)
    assert settling_step_limit(sc) < limit  # the pair contact (m_r = m/2) is the stiffer one
    rest = m * GRAVITY_ACCELERATION / mat.k_n
    sim = make_sim(sc, [at_azimuth(0.06, 0.5, a - 1.5 * rest)], a, damp_scale=damping, dt=factor * limit)
    try:
        sim.run(2000)
        gap = float(sim.state.pos[0, 2]) - a   # > 0: off the floor
        finite = bool(np.all(np.isfinite(sim.state.vel)))
    except SimulationError:
        gap, finite = math.inf, False
    if stable:
        assert finite and gap == pytest.approx(-rest, rel=1e-3)  # at rest at the overlap mg/k
    else:
        assert not (finite and abs(gap + rest) < 1e-3 * rest), gap


