"""The data a kernel reads: the parameter vector's slots, the records ``advance`` takes, status codes.

Contract: ``simcore.simulator.param_vector`` fills a float64 vector ``P`` (slots below, SI units); every
kernel entry unpacks it once (``contact_law(P)``, ``cell_of(P)``) and hands the unpacked records to
the functions it calls. ``advance`` takes the simulator's arrays grouped in four records
(:class:`Particles`, :class:`Glued`, :class:`Contacts`, :class:`Buffers`), plain named tuples of
arrays that numba passes by value. Nothing here depends on the effects.
"""
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from simcore.contact import FASTMATH

# slots of the parameter vector P (float64), filled by simcore.simulator.param_vector:
# k_n N m-1, gamma_n kg s-1, k_t N m-1, gamma_t kg s-1, mu 1, g m s-2, R_i R_s R_o m, omega rad s-1,
# theta rad, dt s, rebuild distance m, damping scale 1
K_N, GAMMA_N, K_T, GAMMA_T, MU, G, R_I, R_S, R_O, OMEGA, THETA, DT, REBUILD_DISP, DAMP_SCALE = range(14)
N_PARAMS = 14
# per-block accumulators of one step (acc[b, :]): energy dissipated in the step (J) and the power of
# the moving walls (W). State functions (elastic energy, overlaps, contact count) are not summed per
# step: contact_state() computes them when they are asked for.
A_DISSIPATION, A_WALL_POWER = range(2)
N_ACC = 2
#: the force pass is split into N_BLOCKS blocks of particles of equal list work, and the kick passes into
#: N_BLOCKS equal ranges of particles, whatever the thread count: each block adds into its own force buffer
#: and accumulators, which are summed in block order, so the numbers do not depend on how many threads ran
#: or on which thread took which block. The threads take the blocks one at a time from a shared counter
#: (simcore.kernels.atomics.fetch_add): a thread whose core another process shares takes fewer of them.
N_BLOCKS = 8
#: the force buffers' rows in groups of 2**ROW_GROUP_SHIFT particles: Buffers.group_blocks[g, :group_count[g]]
#: are the blocks that add into any row of group g (its owners and their partners, glued ones among them), in
#: ascending order
ROW_GROUP_SHIFT = 6
#: slots of Buffers.counter, one cache line (8 int64) apart: the force pass's and the kick pass's counters
C_FORCES, C_KICKS = 0, 8
N_COUNTER = 16
#: slots of Buffers.part[c, :], each kick chunk's partial sums: glued power (W), particles moved far, non-finite
P_POWER, P_FAR, P_BAD = range(3)
N_PART = 3
# status codes returned by advance (mirrored by simcore.simulator.Status)
OK, NEED_REBUILD, NONFINITE, ESCAPED = 0, 1, 2, 3
#: the kicks, drifts and energy sums are plain IEEE arithmetic (no reassociation, FMA contraction or
#: reciprocals, which LLVM applies differently in differently shaped loops): the fused kick pass gives
#: exactly the numbers of the two passes it replaces, and a sum is taken in the order it is written
ORDERED_FASTMATH = FASTMATH - {"reassoc", "contract", "arcp"}


class ContactLaw(NamedTuple):
    """The contact law's values: k_n, k_t (N m-1), damping g_n, g_t (kg s-1, already scaled), mu, dt (s)."""
    k_n: float
    k_t: float
    g_n: float
    g_t: float
    mu: float
    dt: float


class Cell(NamedTuple):
    """The cell: radii R_i, R_s, R_o (m), wedge angle theta (rad) with its cosine and sine, the outer
    wall's angular velocity omega (rad s-1), the rebuild distance (m) and gravity g (m s-2)."""
    R_i: float
    R_s: float
    R_o: float
    theta: float
    cos_theta: float
    sin_theta: float
    omega: float
    rebuild_disp: float
    g: float


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def contact_law(P):
    """The contact-law slots of P, the damping scaled by P[DAMP_SCALE]."""
    damp = P[DAMP_SCALE]
    return ContactLaw(P[K_N], P[K_T], P[GAMMA_N] * damp, P[GAMMA_T] * damp, P[MU], P[DT])


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def cell_of(P):
    """The cell slots of P."""
    theta = P[THETA]
    return Cell(P[R_I], P[R_S], P[R_O], theta, math.cos(theta), math.sin(theta), P[OMEGA], P[REBUILD_DISP], P[G])


class Particles(NamedTuple):
    """Per-particle arrays (mobile particles first): positions, velocities, spins (or (0, 3)), the total
    force and torque of the last step, radii, 1/m and 1/I (zero for glued particles), the mobile count."""
    pos: np.ndarray
    vel: np.ndarray
    spin: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    radius: np.ndarray
    inv_mass: np.ndarray
    inv_inertia: np.ndarray
    n_mobile: int


class Glued(NamedTuple):
    """Glued particles: reference positions at t = 0, whether each turns with a rotating wall, and the
    wedge turns already applied to it."""
    ref: np.ndarray
    rotating: np.ndarray
    turns: np.ndarray


class Contacts(NamedTuple):
    """The half neighbour list (CSR rows start/nbr, seam shifts), the tangential springs per list entry
    and per wall contact, the positions at the list's build, and the N_BLOCKS work blocks of particles
    (block b owns particles blocks[b] to blocks[b + 1] - 1)."""
    start: np.ndarray
    nbr: np.ndarray
    shift: np.ndarray
    spring: np.ndarray
    wall_spring: np.ndarray
    pos_built: np.ndarray
    blocks: np.ndarray


class Buffers(NamedTuple):
    """Per-block force and torque buffers (N_BLOCKS, n, 3), the blocks that add into each group of their rows
    (group_blocks int8 (n groups, N_BLOCKS), the first group_count[g] of them; see ROW_GROUP_SHIFT), per-block
    energy accumulators, the threads' block counters (N_COUNTER int64) and the kick chunks' partial sums (see
    compute_forces and the kick passes)."""
    fbuf: np.ndarray
    tbuf: np.ndarray
    group_blocks: np.ndarray
    group_count: np.ndarray
    acc: np.ndarray
    counter: np.ndarray
    part: np.ndarray
    threads: int        # the threads that take the blocks (numba's thread count for the step)
