"""Spring history across neighbour-list rebuilds, and energy sums that do not depend on how they are run."""
import math

import numba
import numpy as np

from simcore.neighbours import transfer_history
from tests.simcore.conftest import make_sim
from tests.simcore.test_effects_and_runs import _pile, tiny


def test_a_pair_seen_directly_and_across_the_seam_keeps_both_springs():
    """In a narrow wedge i touches j directly (shift 0) and j's image across the seam (shift +1): two entries,
    two springs. A rebuild must carry each to its own entry, not the first one to both."""
    theta = math.radians(10.0)
    start = np.array([0, 2, 2, 2])  # particle 0 owns both entries of its pair with particle 2
    nbr = np.array([2, 2])
    shift = np.array([0, 1], np.int8)
    spring = np.array([[1.0, 2.0, 3.0], [-4.0, -5.0, -6.0]])
    no_turns = np.zeros(3, np.int64)
    np.testing.assert_array_equal(transfer_history(start, nbr, shift, spring, start, nbr, shift, no_turns, theta),
                                  spring)
    # the new list lost the direct contact: the seam entry keeps the seam spring
    new = transfer_history(start, nbr, shift, spring, np.array([0, 1, 1, 1]), nbr[1:], shift[1:], no_turns, theta)
    np.testing.assert_array_equal(new, spring[1:])


def test_a_wrapped_partner_keeps_its_spring_under_its_new_shift():
    """j wrapped by one wedge (rotated by -theta): the pair's image shift goes from 0 to +1 (x_i = R(theta) x_j'),
    the spring stays in i's unrotated frame."""
    theta = math.radians(30.0)
    start, nbr = np.array([0, 1, 1]), np.array([1])
    spring = np.array([[1.0, 2.0, 3.0]])
    turns = np.array([0, 1])
    new = transfer_history(start, nbr, np.array([0], np.int8), spring, start, nbr, np.array([1], np.int8), turns,
                           theta)
    np.testing.assert_array_equal(new, spring)
    # the owner wrapped: the shift goes from 0 to -1 and the spring turns with i's frame
    new = transfer_history(start, nbr, np.array([0], np.int8), spring, start, nbr, np.array([-1], np.int8),
                           np.array([1, 0]), theta)
    c, s = math.cos(-theta), math.sin(-theta)
    np.testing.assert_allclose(new, [[c * 1.0 - s * 2.0, s * 1.0 + c * 2.0, 3.0]], rtol=0, atol=1e-15)


def _shifted_copy(a, offset_bytes):
    """A copy of a whose data start offset_bytes past a 64-byte boundary."""
    raw = np.zeros(a.nbytes + 128, np.uint8)
    base = (-raw.ctypes.data) % 64 + offset_bytes
    out = raw[base: base + a.nbytes].view(a.dtype).reshape(a.shape)
    out[...] = a
    return out


def test_energy_records_do_not_depend_on_alignment_or_thread_count():
    """The sums of an energy record are taken in a fixed order: the same state gives the same bits, wherever
    its arrays lie in memory (a resumed run reads them from a checkpoint) and with any number of threads."""
    rng = np.random.default_rng(2)
    pos, radius = _pile(tiny(), rng)
    sim = make_sim(tiny(), pos, radius, vel=rng.normal(0, 0.02, pos.shape) + [0.0, 0.0, -0.1])
    sim.run(1500)
    assert sim.n_contacts() > 5
    reference = sim.kinetic_potential() + sim.contact_state()
    state = sim.state
    threads = numba.get_num_threads()
    try:
        for n_threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
            numba.set_num_threads(n_threads)
            for offset in (8, 16, 24, 40):
                for name in ("pos", "vel", "spin", "mass", "radius"):
                    setattr(state, name, _shifted_copy(getattr(state, name), offset))
                sim.spring = _shifted_copy(sim.spring, offset)
                assert sim.kinetic_potential() + sim.contact_state() == reference, (n_threads, offset)
    finally:
        numba.set_num_threads(threads)


def test_a_run_is_bitwise_the_same_on_one_thread_and_on_several():
    """The force pass's blocks own the buffers, not the threads, and the kick passes sum their chunks in chunk
    order: positions, velocities, spins, springs and the energy record of a frictional run with walls do not
    depend on how many threads ran it (nor on which thread took which block)."""
    rng = np.random.default_rng(7)
    pos, radius = _pile(tiny(), rng)
    vel = rng.normal(0, 0.02, pos.shape) + [0.0, 0.0, -0.1]
    runs = []
    for threads in sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)}):
        sim = make_sim(tiny(), pos.copy(), radius.copy(), vel=vel.copy(), threads=threads)
        sim.run(1500)
        runs.append((sim.state.pos.copy(), sim.state.vel.copy(), sim.state.spin.copy(), sim.spring.copy(),
                     sim.energy.copy(), sim.rebuilds))
    assert runs[0][5] > 1 and np.abs(runs[0][3]).max() > 0     # rebuilds happened and springs were loaded
    for a, b in zip(runs[0], runs[-1], strict=True):
        np.testing.assert_array_equal(a, b)
