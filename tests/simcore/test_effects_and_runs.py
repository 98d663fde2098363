"""Effects switched off cost nothing and change nothing; packing and shear runs; checkpoints."""
import json

import netCDF4
import numpy as np
import pytest

from simcore.prepare import prepare_packing
from simcore.shear import run_shear
from simcore.scene import Effects
from simcore.simulator import KernelSpec, make_kernels
from tests.simcore.conftest import make_sim, scene

TINY = {"name": "tiny", "geometry": {"R_i": 0.01, "R_s": 0.022, "R_o": 0.03, "wedge_angle_deg": 90.0},
        "filling": {"n_mobile": 250, "seed": 7}, "preparation": {"max_time": 0.15, "ke_ratio": 1.0e-2},
        "shear": {"duration": 0.02, "snapshot_interval": 0.005, "energy_interval": 0.001,
                  "checkpoint_interval": 0.01, "f_o": 0.5},
        "numerics": {"threads": 1}}


def tiny(**sections):
    d = json.loads(json.dumps(TINY))
    for k, v in sections.items():
        d.setdefault(k, {}).update(v)
    return scene(**d)


def _pile(sc, rng):
    """60 particles on a loose lattice (no overlaps) above the bottom, with random radii."""
    phi, r0 = 0.7, 0.02
    er, et = np.array([np.cos(phi), np.sin(phi), 0.0]), np.array([-np.sin(phi), np.cos(phi), 0.0])
    pos = np.array([r0 * er + (i - 2) * 2.5e-3 * er + (j - 1.5) * 2.5e-3 * et + [0, 0, 1.3e-3 + k * 2.5e-3]
                    for i in range(5) for j in range(4) for k in range(3)])
    return pos, rng.uniform(0.9e-3, 1.2e-3, len(pos))


@pytest.mark.parametrize("effect,zeroed", [("friction", {"mu": 0.0}), ("normal_damping", {"gamma_n": 0.0}),
                                           ("tangential_damping", {"gamma_t": 0.0})])
def test_an_effect_off_equals_the_general_kernel_with_its_parameter_zero(effect, zeroed):
    rng = np.random.default_rng(3)
    pos, radius = _pile(tiny(), rng)
    off = tiny(effects={effect: False}).replace(numerics={"allow_unstable_dt": True})
    general = tiny(material=zeroed).replace(numerics={"allow_unstable_dt": True})
    vel = rng.normal(0, 0.02, pos.shape) + [0.0, 0.0, -0.1]
    spin = rng.normal(0, 5.0, pos.shape)
    a = make_sim(off, pos, radius, vel=vel, spin=spin, spec=KernelSpec(off.effects))
    everything = KernelSpec(Effects())  # all effects compiled in, the parameter set to zero
    b = make_sim(general, pos, radius, vel=vel, spin=spin, spec=everything)
    most = 0
    for _ in range(10):  # 30 ms: long enough for many contacts, short enough that chaos has not
        a.run(600)       # amplified the rounding differences of two different machine codes
        b.run(600)
        most = max(most, a.n_contacts())
    assert a.spec != b.spec
    assert most >= 5  # the pile lands and bounces: contacts with each other and with the bottom
    # equal to rounding: with spins compiled in, (w x n) . n is ~1e-19 rather than exactly 0
    np.testing.assert_allclose(a.state.pos, b.state.pos, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.state.vel, b.state.vel, rtol=0, atol=1e-8)


@pytest.mark.parametrize("friction", [True, False])
def test_a_run_gives_the_same_numbers_however_it_is_split_into_calls(friction):
    """advance() fuses the end of one step with the start of the next except at the end of a call, and the
    time is origin + steps x dt, not a sum: one call of 2 000 steps and 2 000 calls of one step agree
    bitwise, also with glued particles turning with the rotating bottom."""
    from simcore.kernels import layout
    from simcore.ncio import GLUED_BOTTOM_ROTATING

    rng = np.random.default_rng(5)
    pos, radius = _pile(tiny(), rng)
    phi = np.linspace(0.55, 0.85, 12)  # a patch of the rotating bottom (r > R_s) under the pile
    bottom = np.column_stack([0.025 * np.cos(phi), 0.025 * np.sin(phi), np.full(phi.size, -0.5e-3)])
    pos, radius = np.vstack([pos, bottom]), np.r_[radius, np.full(phi.size, 1.0e-3)]
    glued = np.r_[np.zeros(len(pos) - phi.size, np.int8), np.full(phi.size, GLUED_BOTTOM_ROTATING, np.int8)]
    sc = tiny(shear={"f_o": 5.0}, effects={"friction": friction})
    vel = np.vstack([rng.normal(0, 0.02, (len(pos) - phi.size, 3)) + [0.0, 0.0, -0.1], np.zeros((phi.size, 3))])
    whole, pieces = (make_sim(sc, pos, radius, vel=vel, glued=glued) for _ in range(2))
    whole.run(2000)
    for _ in range(2000):
        pieces.run(1)
    assert whole.n_contacts() >= 5 and whole.rebuilds > 1  # it collided and rebuilt its list on the way
    assert not np.allclose(whole.state.pos[-phi.size:], bottom)  # the glued particles turned
    for name in ("pos", "vel", "spin"):
        assert np.array_equal(getattr(whole.state, name), getattr(pieces.state, name)), name
    assert np.array_equal(whole.energy, pieces.energy)
    assert np.array_equal(whole.force, pieces.force)
    assert whole.state.time == pieces.state.time == 2000 * whole.P[layout.DT]


def test_frictionless_scene_allocates_no_history_and_no_spins():
    sc = tiny(material={"mu": 0.0})
    assert not sc.effects.friction and not sc.effects.rotation
    rng = np.random.default_rng(1)
    pos, radius = _pile(sc, rng)
    sim = make_sim(sc, pos, radius)
    sim.run(100)
    assert sim.spring.size == 0 and sim.wall_spring.size == 0
    assert sim.state.spin.size == 0 and sim.torque.size == 0
    module = make_kernels(sim.spec)
    assert module.FRICTION is False and module.ROTATION is False
    assert "FRICTION = False" in open(module.effects.__file__).read()
    assert module.forces.FRICTION is False and module.measurement.ROTATION is False  # every module of the copy


@pytest.fixture(scope="module")
def tiny_packing(tmp_path_factory):
    out = tmp_path_factory.mktemp("pack") / "packing.nc"
    prepare_packing(tiny(), out, log=lambda *_: None)
    return out


def _arrays(path, names=None):
    """The variables ``names`` of a file (all of them if None), and its global attributes."""
    with netCDF4.Dataset(path) as ds:
        names = list(ds.variables) if names is None else [n for n in names if n in ds.variables]
        return {n: np.array(ds[n][:]) for n in names}, {k: ds.getncattr(k) for k in ds.ncattrs()}


def assert_same_variables(ref_path, path):
    """Every variable of two shear files bitwise equal: particle state, contact sums and energy records."""
    a, _ = _arrays(ref_path)
    b, attrs = _arrays(path)
    assert set(a) == set(b)
    assert {"kinetic_energy", "dissipated_energy", "wall_work", "elastic_energy", "potential_energy"} <= set(a)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    return attrs


def test_packing_has_measured_height_glued_particles_and_is_reproducible(tiny_packing, tmp_path):
    again = tmp_path / "again.nc"
    prepare_packing(tiny(), again, log=lambda *_: None)
    a, attrs = _arrays(tiny_packing, ["position", "radius", "glued"])
    b, _ = _arrays(again, ["position", "radius", "glued"])
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    assert 0 < attrs["fill_height"] < 0.05
    assert "half its bulk value" in attrs["fill_height_method"]
    glued = a["glued"]
    assert set(np.unique(glued)) == {0, 1, 2, 3, 4}
    assert np.sum(glued == 0) == 250
    # all glued centres lie on their wall
    pos = a["position"][0]
    r = np.hypot(pos[:, 0], pos[:, 1])
    np.testing.assert_allclose(r[glued == 1], 0.01, rtol=1e-12)
    np.testing.assert_allclose(r[glued == 2], 0.03, rtol=1e-12)
    np.testing.assert_allclose(pos[glued >= 3, 2], 0.0, atol=0)
    assert not (tiny_packing.parent / "packing.nc.part").exists()


VARS = ["position", "velocity", "spin", "fabric", "stress_moment_normal", "stress_moment", "kinetic_energy",
        "potential_energy", "elastic_energy", "wall_work", "dissipated_energy", "time"]


def test_shear_run_writes_all_snapshots_with_units(tiny_packing, tmp_path):
    out = tmp_path / "shear.nc"
    run_shear(tiny(), tiny_packing, out, log=lambda *_: None)
    a, attrs = _arrays(out, VARS)
    np.testing.assert_allclose(a["time"], [0, 0.005, 0.01, 0.015, 0.02], atol=1e-12)
    assert attrs["schema_name"] == "ringshear.shear" and attrs["complete"] == 1
    assert json.loads(attrs["scene"])["shear"]["f_o"] == 0.5
    with netCDF4.Dataset(out) as ds:
        for name in ds.variables:
            assert ds[name].units and ds[name].long_name
    assert np.all(np.isfinite(a["position"]))
    assert a["wall_work"][-1] > 0.0  # the rotating parts do work
    # energy balance: work of the moving walls = dissipation + change of kinetic, potential, elastic energy
    e = a["kinetic_energy"] + a["potential_energy"] + a["elastic_energy"]
    residual = a["wall_work"][-1] - a["dissipated_energy"][-1] - (e[-1] - e[0])
    assert abs(residual) < 0.01 * a["wall_work"][-1]
    assert not (tmp_path / "shear.nc.part").exists()


def test_frictionless_run_does_not_store_spins_or_tangential_stress(tiny_packing, tmp_path):
    out = tmp_path / "shear0.nc"
    run_shear(tiny(material={"mu": 0.0}), tiny_packing, out, log=lambda *_: None)
    with netCDF4.Dataset(out) as ds:
        assert "spin" not in ds.variables and "stress_moment" not in ds.variables
        assert "stress_moment_normal" in ds.variables


def test_killed_run_resumes_from_checkpoint_bitwise(tiny_packing, tmp_path):
    sc = tiny()
    ref = tmp_path / "ref.nc"
    run_shear(sc, tiny_packing, ref, log=lambda *_: None)
    out = tmp_path / "resumed.nc"
    with pytest.raises(KeyboardInterrupt):
        run_shear(sc, tiny_packing, out, log=lambda *_: None, stop_after_steps=3000)  # past the 0.01 s checkpoint
    assert (tmp_path / "resumed.nc.part").exists() and not out.exists()
    assert (tmp_path / "resumed.nc.checkpoint" / "checkpoint.npz").exists()
    run_shear(sc, tiny_packing, out, log=lambda *_: None)
    assert assert_same_variables(ref, out)["resumed"] == 1
    assert not (tmp_path / "resumed.nc.checkpoint").exists()


def test_sigterm_checkpoints_and_the_rerun_resumes_bitwise(tiny_packing, tmp_path):
    """A scheduler's SIGTERM (time limit) stops the run cleanly with a checkpoint; the rerun finishes it."""
    import os
    import signal
    import threading

    sc = tiny()
    ref = tmp_path / "ref.nc"
    run_shear(sc, tiny_packing, ref, log=lambda *_: None)
    out = tmp_path / "term.nc"
    timer = threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGTERM))
    timer.start()
    try:
        with pytest.raises(SystemExit) as stop:
            # long enough that the signal arrives mid-run
            run_shear(sc.replace(shear={"duration": 0.4}), tiny_packing, out, log=lambda *_: None)
    finally:
        timer.cancel()
    assert stop.value.code == 143
    assert (tmp_path / "term.nc.part").exists() and not out.exists()
    ckpt = tmp_path / "term.nc.checkpoint" / "checkpoint.npz"
    assert ckpt.exists()
    long_ref = tmp_path / "long_ref.nc"
    run_shear(sc.replace(shear={"duration": 0.4}), tiny_packing, long_ref, log=lambda *_: None)
    run_shear(sc.replace(shear={"duration": 0.4}), tiny_packing, out, log=lambda *_: None)
    assert assert_same_variables(long_ref, out)["resumed"] == 1


def test_damaged_partial_file_is_not_resumed_but_rerun(tiny_packing, tmp_path):
    sc = tiny()
    out = tmp_path / "bad.nc"
    with pytest.raises(KeyboardInterrupt):
        run_shear(sc, tiny_packing, out, log=lambda *_: None, stop_after_steps=3000)
    part = tmp_path / "bad.nc.part"
    part.write_bytes(part.read_bytes()[:2000])  # a hard kill in the middle of a write
    messages = []
    run_shear(sc, tiny_packing, out, log=messages.append)
    assert any("starting afresh" in m for m in messages)
    ref = tmp_path / "ref2.nc"
    run_shear(sc, tiny_packing, ref, log=lambda *_: None)
    assert_same_variables(ref, out)


REORDER = {"reorder_every": 1, "reorder_min_mobile": 0}   # re-sort at every rebuild, whatever the size


def test_reordering_keeps_the_physics_and_writes_in_id_order(tiny_packing):
    """Re-sorting the memory by cell at rebuilds changes only the order of floating-point sums: the
    snapshots (in particle-id order) agree with an unsorted run to rounding, springs carried across."""
    from simcore.prepare import load_packing
    from simcore.simulator import Simulator

    runs = {}
    for label, num in (("plain", {"reorder_every": 0}), ("sorted", REORDER)):
        sc = tiny(numerics=num)
        state, _ = load_packing(tiny_packing)
        sim = Simulator(sc, state)
        sim.run(1500)           # about 0.004 s of shearing at f_o = 0.5 s-1: several rebuilds
        runs[label] = (sim, sim.snapshot_record())
    sim, rec = runs["sorted"]
    assert sim.rebuilds > 2 and not np.array_equal(sim.ids, np.arange(sim.state.n))   # it did re-sort
    assert np.array_equal(np.sort(sim.ids), np.arange(sim.state.n))
    plain = runs["plain"][1]
    np.testing.assert_allclose(rec["position"], plain["position"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rec["velocity"], plain["velocity"], rtol=0, atol=1e-6)
    assert np.array_equal(rec["contacts_particle"], plain["contacts_particle"])
    np.testing.assert_allclose(rec["stress_moment"], plain["stress_moment"], rtol=1e-6, atol=1e-12)
    # without the springs carried through the renaming the tangential forces would restart from zero
    assert runs["plain"][0].n_contacts() == sim.n_contacts() > 100


def test_a_reordering_run_resumes_from_checkpoint_bitwise(tiny_packing, tmp_path):
    sc = tiny(numerics=REORDER)
    ref = tmp_path / "ref.nc"
    run_shear(sc, tiny_packing, ref, log=lambda *_: None)
    out = tmp_path / "resumed.nc"
    with pytest.raises(KeyboardInterrupt):
        run_shear(sc, tiny_packing, out, log=lambda *_: None, stop_after_steps=3000)
    run_shear(sc, tiny_packing, out, log=lambda *_: None)
    assert assert_same_variables(ref, out)["resumed"] == 1


def test_remap_half_list_renames_and_flips_the_spring_to_the_other_partner():
    from simcore.neighbours import remap_half_list

    theta = np.pi / 6
    # particles 0, 1, 2; entries (0 -> 1, shift 0) and (1 -> 2, shift +1), each with a spring
    start, nbr, shift = np.array([0, 1, 2, 2]), np.array([1, 2]), np.array([0, 1], np.int8)
    spring = np.array([[1.0, 2.0, 3.0], [1.0, 0.0, 0.5]])
    inv = np.array([2, 0, 1])          # particle 0 becomes 2, 1 becomes 0, 2 becomes 1
    s2, n2, sh2, sp2 = remap_half_list(start, nbr, shift, spring, inv, theta)
    # (0 -> 1) became (2, 0): owner 0 now, the spring negated; (1 -> 2, +1) became (0 -> 1, +1), unchanged
    assert list(s2) == [0, 2, 2, 2] and list(n2) == [1, 2] and list(sh2) == [1, 0]
    np.testing.assert_allclose(sp2[0], [1.0, 0.0, 0.5])
    np.testing.assert_allclose(sp2[1], [-1.0, -2.0, -3.0])
    # a flipped entry across the seam: its spring is rotated by -shift theta and negated
    s3, n3, sh3, sp3 = remap_half_list(np.array([0, 1, 1]), np.array([1]), np.array([1], np.int8),
                                       np.array([[1.0, 0.0, 0.0]]), np.array([1, 0]), theta)
    assert list(n3) == [1] and list(sh3) == [-1]
    np.testing.assert_allclose(sp3[0], [-np.cos(theta), np.sin(theta), -0.0], atol=1e-15)
    # renaming back gives the list again
    back = remap_half_list(s3, n3, sh3, sp3, np.array([1, 0]), theta)
    np.testing.assert_allclose(back[3], [[1.0, 0.0, 0.0]], atol=1e-15)
