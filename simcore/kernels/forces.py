"""Forces: the contact of two bodies, the pair batches, the walls, and ``compute_forces`` that applies them.

Contract: ``compute_forces(pos, vel, spin, radius, n_mobile, contacts, buffers, P)`` adds the force and
torque on every particle at the current positions into the per-block buffers (``buffers.fbuf``,
``buffers.tbuf``, zero on entry) and the energy dissipated in the step into ``buffers.acc``; it
updates the tangential springs in ``contacts``. Forces are accumulated without races: the half
neighbour list is split into N_BLOCKS blocks of particles (``contacts.blocks``), each block adds into
its own buffer, and the kick passes sum the buffers in block order, so the numbers are bitwise the same
for any thread count. The threads take the blocks one at a time from a shared counter, so a thread
that shares its core with another process does less of the pass instead of holding the others up.
Contacts are found and computed in batches (see BATCH). The laws themselves are in
:mod:`simcore.contact`; this module applies them to pairs, seam images and walls.
"""
import math

import numpy as np
from numba import njit, prange

from simcore.contact import FASTMATH, normal_force, project_spring, tangential_force
from simcore.geometry import rotate_z

from .atomics import fetch_add
from .effects import ENERGY, FRICTION, NORMAL_DAMPING, PERIODIC, ROTATING_WALLS, ROTATION, TANGENTIAL_DAMPING
from .layout import A_DISSIPATION, A_WALL_POWER, C_FORCES, N_ACC, N_BLOCKS, cell_of, contact_law


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _contact(dx, dy, dz, ai, aj, vrx, vry, vrz, wsx, wsy, wsz, sx, sy, sz, law):
    """One contact between i and a partner at distance vector d = x_i - x_j (partner may be a wall).

    vr: v_i - v_j (centre velocities). ws: a_i w_i + a_j w_j (spin lever sum, rad s-1 m).
    law: the :class:`ContactLaw` (damping already scaled). Inlined into the pair loop: a call with
    this many arguments costs as much as the contact itself.
    Returns the force on i, the normal, overlap, normal force, the new spring and the energy
    dissipated in this step (J).
    """
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    nx, ny, nz = dx / d, dy / d, dz / d
    delta = ai + aj - d
    # relative velocity of the contact points: v_i - v_j - (a_i w_i + a_j w_j) x n
    if ROTATION:
        cx = wsy * nz - wsz * ny
        cy = wsz * nx - wsx * nz
        cz = wsx * ny - wsy * nx
        vrx -= cx
        vry -= cy
        vrz -= cz
    vn = vrx * nx + vry * ny + vrz * nz
    delta_dot = -vn
    if NORMAL_DAMPING:
        fn = normal_force(delta, delta_dot, law.k_n, law.g_n)
    else:
        fn = normal_force(delta, 0.0, law.k_n, 0.0)
    fx, fy, fz = fn * nx, fn * ny, fn * nz
    dissipated = 0.0
    if ENERGY:
        dissipated = (fn - law.k_n * delta) * delta_dot * law.dt
    if FRICTION:
        vtx, vty, vtz = vrx - vn * nx, vry - vn * ny, vrz - vn * nz
        sx, sy, sz = project_spring(sx, sy, sz, nx, ny, nz)
        old_e = 0.5 * law.k_t * (sx * sx + sy * sy + sz * sz) if ENERGY else 0.0
        gt = law.g_t if TANGENTIAL_DAMPING else 0.0
        ftx, fty, ftz, sx, sy, sz, sliding = tangential_force(sx, sy, sz, vtx, vty, vtz, fn, law.k_t, gt, law.mu,
                                                              law.dt)
        fx += ftx
        fy += fty
        fz += ftz
        if ENERGY:
            new_e = 0.5 * law.k_t * (sx * sx + sy * sy + sz * sz)
            dissipated += -(ftx * vtx + fty * vty + ftz * vtz) * law.dt - (new_e - old_e)
    return fx, fy, fz, nx, ny, nz, delta, fn, sx, sy, sz, dissipated


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def wall_gap(w, x, y, z, r, cell):
    """Gap (m) between a centre at (x, y, z), r = sqrt(x^2 + y^2), and wall w, and the wall's unit normal
    pointing into the cell: w = 0 the inner cylinder (particles outside it), 1 the outer cylinder, 2 the
    bottom plane z = 0."""
    if w == 0:
        return r - cell.R_i, x / r, y / r, 0.0
    if w == 1:
        return cell.R_o - r, -x / r, -y / r, 0.0
    return z, 0.0, 0.0, 1.0


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def pair_distance(pos, i, j, sh, cos_t, sin_t):
    """d = x_i - x_j' (x_j' the partner, rotated by sh wedge angles across the seam) and |d|, m."""
    xj, yj = pos[j, 0], pos[j, 1]
    if PERIODIC and sh != 0:
        xj, yj = rotate_z(xj, yj, cos_t, sin_t * sh)
    dx, dy, dz = pos[i, 0] - xj, pos[i, 1] - yj, pos[i, 2] - pos[j, 2]
    return dx, dy, dz, math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _glued_velocity(x, y, omega):
    """Velocity of a point rigidly rotating about z at omega, m s-1."""
    return -omega * y, omega * x


# contacts are handled in batches of at most BATCH: a branch-free pass over the neighbour list
# compacts the touching pairs (their geometry) into a per-thread buffer; the buffer then gets the
# partners' velocities and springs, the contact laws in one branch-free loop the compiler
# vectorises, and the forces are added back to both particles. Row r of contact c is at
# r * BATCH + c. (Measured: the per-entry branch "touching or not" of a one-pass loop is
# mispredicted about every other entry and cost ~40 % of the step.)
BATCH = 128
(B_DX, B_DY, B_DZ, B_AI, B_AJ, B_VX, B_VY, B_VZ, B_WX, B_WY, B_WZ, B_SX, B_SY, B_SZ,
 B_FX, B_FY, B_FZ, B_TX, B_TY, B_TZ) = range(20)
N_BATCH_ROWS = 20


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _batch_laws(b, m, law):
    """Contact laws of the m contacts in batch buffer b, in place: the force on i (B_F*), the torque
    direction -n x f (B_T*) and the new spring (B_S*). Returns the energy dissipated, J."""
    e_dis = 0.0
    for c in range(m):
        wsx = wsy = wsz = 0.0
        if ROTATION:
            wsx, wsy, wsz = b[B_WX * BATCH + c], b[B_WY * BATCH + c], b[B_WZ * BATCH + c]
        sx = sy = sz = 0.0
        if FRICTION:
            sx, sy, sz = b[B_SX * BATCH + c], b[B_SY * BATCH + c], b[B_SZ * BATCH + c]
        fx, fy, fz, nx, ny, nz, delta, fn, sx, sy, sz, dis = _contact(
            b[B_DX * BATCH + c], b[B_DY * BATCH + c], b[B_DZ * BATCH + c], b[B_AI * BATCH + c],
            b[B_AJ * BATCH + c], b[B_VX * BATCH + c], b[B_VY * BATCH + c], b[B_VZ * BATCH + c],
            wsx, wsy, wsz, sx, sy, sz, law)
        b[B_FX * BATCH + c] = fx
        b[B_FY * BATCH + c] = fy
        b[B_FZ * BATCH + c] = fz
        if ROTATION:
            b[B_TX * BATCH + c] = -(ny * fz - nz * fy)
            b[B_TY * BATCH + c] = -(nz * fx - nx * fz)
            b[B_TZ * BATCH + c] = -(nx * fy - ny * fx)
        if FRICTION:
            b[B_SX * BATCH + c] = sx
            b[B_SY * BATCH + c] = sy
            b[B_SZ * BATCH + c] = sz
        if ENERGY:
            e_dis += dis
    return e_dis


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _batch_contacts(b, b_entry, b_owner, m, vel, spin, nbr, shift, spring, fb, tb, cos_t, sin_t, law):
    """The m contacts compacted into b (geometry filled in): gather velocities and springs, apply the
    contact laws, add forces and torques to owner and partner. Returns the energy dissipated, J."""
    for c in range(m):
        e = np.uint64(b_entry[c])
        i = np.uint64(b_owner[c])
        j = np.uint64(nbr[e])
        vjx, vjy = vel[j, 0], vel[j, 1]
        if ROTATION:
            wjx, wjy = spin[j, 0], spin[j, 1]
        if PERIODIC:
            sh = shift[e]
            if sh != 0:
                s_ = sin_t * sh
                vjx, vjy = rotate_z(vjx, vjy, cos_t, s_)
                if ROTATION:
                    wjx, wjy = rotate_z(wjx, wjy, cos_t, s_)
        b[B_VX * BATCH + c] = vel[i, 0] - vjx
        b[B_VY * BATCH + c] = vel[i, 1] - vjy
        b[B_VZ * BATCH + c] = vel[i, 2] - vel[j, 2]
        if ROTATION:
            ai, aj = b[B_AI * BATCH + c], b[B_AJ * BATCH + c]
            b[B_WX * BATCH + c] = ai * spin[i, 0] + aj * wjx
            b[B_WY * BATCH + c] = ai * spin[i, 1] + aj * wjy
            b[B_WZ * BATCH + c] = ai * spin[i, 2] + aj * spin[j, 2]
        if FRICTION:
            b[B_SX * BATCH + c] = spring[e, 0]
            b[B_SY * BATCH + c] = spring[e, 1]
            b[B_SZ * BATCH + c] = spring[e, 2]
    e_dis = _batch_laws(b, m, law)
    for c in range(m):
        e = np.uint64(b_entry[c])
        i = np.uint64(b_owner[c])
        j = np.uint64(nbr[e])
        fx, fy, fz = b[B_FX * BATCH + c], b[B_FY * BATCH + c], b[B_FZ * BATCH + c]
        if FRICTION:
            spring[e, 0] = b[B_SX * BATCH + c]
            spring[e, 1] = b[B_SY * BATCH + c]
            spring[e, 2] = b[B_SZ * BATCH + c]
        fb[i, 0] += fx
        fb[i, 1] += fy
        fb[i, 2] += fz
        gx, gy = -fx, -fy  # force on j, rotated back into j's frame across the seam
        if ROTATION:
            # torque on i: (-a_i n) x f; on j: (-a_j n) x f (tangential part only contributes)
            tx, ty, tz = b[B_TX * BATCH + c], b[B_TY * BATCH + c], b[B_TZ * BATCH + c]
            ai, aj = b[B_AI * BATCH + c], b[B_AJ * BATCH + c]
            tb[i, 0] += ai * tx
            tb[i, 1] += ai * ty
            tb[i, 2] += ai * tz
            ux, uy = aj * tx, aj * ty
        if PERIODIC:
            sh = shift[e]
            if sh != 0:
                s_ = -sin_t * sh
                gx, gy = rotate_z(gx, gy, cos_t, s_)
                if ROTATION:
                    ux, uy = rotate_z(ux, uy, cos_t, s_)
        fb[j, 0] += gx
        fb[j, 1] += gy
        fb[j, 2] -= fz
        if ROTATION:
            tb[j, 0] += ux
            tb[j, 1] += uy
            tb[j, 2] += aj * tz
    return e_dis


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def compute_forces(pos, vel, spin, radius, n_mobile, contacts, buffers, P):
    """Forces and torques on every particle added into the block buffers; the energy dissipated into acc.

    fbuf and tbuf must be zero on entry: the passes that read them (reduce_and_kick,
    reduce_kick_drift) zero them as they go, which saves a pass over the buffers per step.
    The power of the glued particles is not summed here, pair by pair: reduce_and_kick gets it from
    their total force and torque.
    """
    start, nbr, shift, spring, wall_spring = contacts.start, contacts.nbr, contacts.shift, contacts.spring, \
        contacts.wall_spring
    blocks = contacts.blocks
    fbuf, tbuf, acc, counter = buffers.fbuf, buffers.tbuf, buffers.acc, buffers.counter
    law = contact_law(P)
    cell = cell_of(P)
    cos_t, sin_t = cell.cos_theta, cell.sin_theta
    k_t = law.k_t
    omega = cell.omega if ROTATING_WALLS else 0.0
    # a particle farther than this from every wall has no wall contact (see _walls)
    margin = cell.rebuild_disp
    r_in, r_out = cell.R_i + margin, cell.R_o - margin
    counter[C_FORCES] = 0
    for _ in prange(buffers.threads):
        b = np.empty(N_BATCH_ROWS * BATCH)
        b_entry = np.empty(BATCH, np.int64)
        b_owner = np.empty(BATCH, np.int64)
        while True:
            k = fetch_add(counter, C_FORCES, 1)     # the next block no thread has taken
            if k >= N_BLOCKS:
                break
            fb = fbuf[k]
            tb = tbuf[k]
            for q in range(N_ACC):
                acc[k, q] = 0.0
            e_dis = 0.0
            m = 0
            for i_ in range(blocks[k], blocks[k + 1]):
                i = np.uint64(i_)
                ai = radius[i]
                xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
                for e_ in range(start[i_], start[i_ + 1]):
                    e = np.uint64(e_)
                    j = np.uint64(nbr[e])
                    aj = radius[j]
                    xj, yj = pos[j, 0], pos[j, 1]
                    if PERIODIC:
                        sh = shift[e]
                        if sh != 0:
                            xj, yj = rotate_z(xj, yj, cos_t, sin_t * sh)
                    dx, dy, dz = xi - xj, yi - yj, zi - pos[j, 2]
                    rc = ai + aj
                    touching = dx * dx + dy * dy + dz * dz < rc * rc
                    # written for every entry, kept (m advanced) only when touching: no branch
                    b[B_DX * BATCH + m] = dx
                    b[B_DY * BATCH + m] = dy
                    b[B_DZ * BATCH + m] = dz
                    b[B_AI * BATCH + m] = ai
                    b[B_AJ * BATCH + m] = aj
                    b_entry[m] = e_
                    b_owner[m] = i_
                    m += np.int64(touching)
                    if m == BATCH:  # full (rows may be longer than a batch)
                        e_dis += _batch_contacts(b, b_entry, b_owner, m, vel, spin, nbr, shift, spring, fb, tb,
                                                 cos_t, sin_t, law)
                        m = 0
                    if FRICTION:
                        # an opened contact loses its spring (and the energy in it), also without a branch
                        keep = np.float64(touching)
                        s0, s1, s2 = spring[e, 0], spring[e, 1], spring[e, 2]
                        if ENERGY:
                            e_dis += (1.0 - keep) * 0.5 * k_t * (s0 * s0 + s1 * s1 + s2 * s2)
                        spring[e, 0] = s0 * keep
                        spring[e, 1] = s1 * keep
                        spring[e, 2] = s2 * keep
                if i < n_mobile:
                    lo, hi = r_in + ai, r_out - ai
                    r2i = xi * xi + yi * yi
                    if zi <= ai + margin or r2i <= lo * lo or r2i >= hi * hi:
                        _walls(i, pos, vel, spin, radius, wall_spring, fb, tb, acc, k, law, cell, omega)
            # the block's last batch: the next block adds into another buffer
            e_dis += _batch_contacts(b, b_entry, b_owner, m, vel, spin, nbr, shift, spring, fb, tb, cos_t, sin_t,
                                     law)
            if ENERGY:
                acc[k, A_DISSIPATION] += e_dis


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _walls(i, pos, vel, spin, radius, wall_spring, fb, tb, acc, k, law, cell, omega):
    """Contacts of mobile particle i with the inner and outer cylinders and the split bottom.

    Called only for particles within the rebuild distance of a wall (the caller tests that): a
    particle farther away has nothing to do, not even a spring reset, because a particle moves far
    less than that per step, so it left any wall contact (and had its spring reset here) while it was
    still within that distance of the wall. fb, tb, acc[k]: the block's buffers and accumulators. omega:
    the rotating parts' angular velocity (0 when off).
    """
    ai = radius[i]
    x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
    r = math.sqrt(x * x + y * y)
    for w in range(3):
        gap, ux, uy, uz = wall_gap(w, x, y, z, r, cell)
        if gap >= ai:
            if FRICTION:
                if wall_spring[i, w, 0] != 0.0 or wall_spring[i, w, 1] != 0.0 or wall_spring[i, w, 2] != 0.0:
                    if ENERGY:  # the energy left in the spring of an opening contact is lost
                        acc[k, A_DISSIPATION] += 0.5 * law.k_t * (wall_spring[i, w, 0] ** 2
                                                                  + wall_spring[i, w, 1] ** 2
                                                                  + wall_spring[i, w, 2] ** 2)
                    wall_spring[i, w, 0] = 0.0
                    wall_spring[i, w, 1] = 0.0
                    wall_spring[i, w, 2] = 0.0
            continue
        # a centre beyond the wall keeps the wall's normal; the escape guard stops such a run
        gap = max(gap, 1e-12 * ai)
        dx, dy, dz = ux * gap, uy * gap, uz * gap
        # contact point on the wall and its velocity
        px, py = x - dx, y - dy
        wvx = wvy = 0.0
        if ROTATING_WALLS:
            if w == 1 or (w == 2 and px * px + py * py > cell.R_s * cell.R_s):
                wvx, wvy = _glued_velocity(px, py, omega)
        wsx = wsy = wsz = 0.0
        if ROTATION:
            wsx, wsy, wsz = ai * spin[i, 0], ai * spin[i, 1], ai * spin[i, 2]
        sx = sy = sz = 0.0
        if FRICTION:
            sx, sy, sz = wall_spring[i, w, 0], wall_spring[i, w, 1], wall_spring[i, w, 2]
        fx, fy, fz, nx, ny, nz, delta, fn, sx, sy, sz, dis = _contact(
            dx, dy, dz, ai, 0.0, vel[i, 0] - wvx, vel[i, 1] - wvy, vel[i, 2], wsx, wsy, wsz, sx, sy, sz, law)
        if FRICTION:
            wall_spring[i, w, 0], wall_spring[i, w, 1], wall_spring[i, w, 2] = sx, sy, sz
        fb[i, 0] += fx
        fb[i, 1] += fy
        fb[i, 2] += fz
        if ROTATION:
            tb[i, 0] += -ai * (ny * fz - nz * fy)
            tb[i, 1] += -ai * (nz * fx - nx * fz)
            tb[i, 2] += -ai * (nx * fy - ny * fx)
        if ENERGY:
            acc[k, A_DISSIPATION] += dis
            acc[k, A_WALL_POWER] += fx * wvx + fy * wvy
