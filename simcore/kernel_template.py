"""The time-step kernels, written once and specialised per set of effects.

Contract: this module is a template. ``simcore.step.make_kernels(spec)`` writes
a copy of it with the effect constants below replaced by the spec's values and
imports that copy; numba treats module globals as compile-time constants, so
an effect that is off is removed from the machine code (not branched over),
and ``cache=True`` works because each copy is a real file with fixed contents.
Imported directly, this module is the "everything on" kernel.

A step is velocity Verlet for translation and rotation:
  v += F/m dt/2, w += T/I dt/2  ->  x += v dt  ->  prescribed glued motion
  ->  forces and torques at the new positions  ->  v += F/m dt/2, w += T/I dt/2.
Inside ``advance`` the last kick of a step and the first kick and drift of the
next are one pass (``_reduce_kick_drift``), with the same numbers as two.
Forces are accumulated without races: the half neighbour list is split into
one block per thread, each thread adds into its own force buffer, and the
buffers are summed in a fixed order (bitwise reproducible for a given thread
count). Contacts are found and computed in batches (see BATCH below).

Status codes returned by ``advance`` are :class:`simcore.step.Status` values.
"""
import math

import numpy as np
from numba import njit, prange

from simcore.contact import FASTMATH, normal_force, project_spring, tangential_force
from simcore.geometry import rotate_z

# --- effect constants (replaced per spec) -----------------------------------
FRICTION = True
ROTATION = True
NORMAL_DAMPING = True
TANGENTIAL_DAMPING = True
GRAVITY = True
GLUED = True
ROTATING_WALLS = True
PERIODIC = True
ENERGY = True
# ------------------------------------------------------------------------------

# indices into the parameter vector P (float64), filled by simcore.step.make_params
K_N, GAMMA_N, K_T, GAMMA_T, MU, G, R_I, R_S, R_O, OMEGA, THETA, DT, REBUILD_DISP, T_NOW, DAMP_SCALE = range(15)
N_PARAMS = 15
# per-thread accumulators of one step (acc[t, :]): energy dissipated in the step (J) and the power of
# the moving walls (W). State functions (elastic energy, overlaps, contact count) are not summed per
# step: contact_state() computes them when they are asked for.
A_DISSIPATION, A_WALL_POWER = range(2)
N_ACC = 2
# the kicks and drifts are plain IEEE arithmetic (no reassociation, FMA contraction or reciprocals, which
# LLVM applies differently in differently shaped loops), so that the fused pass
# (_reduce_kick_drift) gives exactly the numbers of _reduce_and_kick followed by _kick_drift: a run
# does not depend on where it was split into calls (checkpoints, snapshots, rebuilds)
KICK_FASTMATH = FASTMATH - {"reassoc", "contract", "arcp"}
# status codes (mirrored by simcore.step.Status)
OK, NEED_REBUILD, NONFINITE, ESCAPED, TOO_FAST = 0, 1, 2, 3, 4


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _contact(dx, dy, dz, ai, aj, vrx, vry, vrz, wsx, wsy, wsz, sx, sy, sz, dt, k_n, k_t, g_n, g_t, mu):
    """One contact between i and a partner at distance vector d = x_i - x_j (partner may be a wall).

    vr: v_i - v_j (centre velocities). ws: a_i w_i + a_j w_j (spin lever sum, rad s-1 m).
    g_n, g_t: the damping coefficients (kg s-1) already scaled. Inlined into the pair loop: a call
    with this many arguments costs as much as the contact itself.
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
        fn = normal_force(delta, delta_dot, k_n, g_n)
    else:
        fn = normal_force(delta, 0.0, k_n, 0.0)
    fx, fy, fz = fn * nx, fn * ny, fn * nz
    dissipated = 0.0
    if ENERGY:
        dissipated = (fn - k_n * delta) * delta_dot * dt
    if FRICTION:
        vtx, vty, vtz = vrx - vn * nx, vry - vn * ny, vrz - vn * nz
        sx, sy, sz = project_spring(sx, sy, sz, nx, ny, nz)
        old_e = 0.5 * k_t * (sx * sx + sy * sy + sz * sz) if ENERGY else 0.0
        gt = g_t if TANGENTIAL_DAMPING else 0.0
        ftx, fty, ftz, sx, sy, sz, sliding = tangential_force(sx, sy, sz, vtx, vty, vtz, fn, k_t, gt, mu, dt)
        fx += ftx
        fy += fty
        fz += ftz
        if ENERGY:
            new_e = 0.5 * k_t * (sx * sx + sy * sy + sz * sz)
            dissipated += -(ftx * vtx + fty * vty + ftz * vtz) * dt - (new_e - old_e)
    return fx, fy, fz, nx, ny, nz, delta, fn, sx, sy, sz, dissipated


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _wall_gap(w, x, y, z, r, P):
    """Gap (m) between a centre at (x, y, z), r = sqrt(x^2 + y^2), and wall w, and the wall's unit normal
    pointing into the cell: w = 0 the inner cylinder (particles outside it), 1 the outer cylinder, 2 the
    bottom plane z = 0."""
    if w == 0:
        return r - P[R_I], x / r, y / r, 0.0
    if w == 1:
        return P[R_O] - r, -x / r, -y / r, 0.0
    return z, 0.0, 0.0, 1.0


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def _pair_distance(pos, i, j, sh, ct, st):
    """d = x_i - x_j' (x_j' the partner, rotated by sh wedge angles across the seam) and |d|, m."""
    xj, yj = pos[j, 0], pos[j, 1]
    if PERIODIC and sh != 0:
        xj, yj = rotate_z(xj, yj, ct, st * sh)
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
def _batch_laws(b, m, dt, k_n, k_t, g_n, g_t, mu):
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
            wsx, wsy, wsz, sx, sy, sz, dt, k_n, k_t, g_n, g_t, mu)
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
def _batch_contacts(b, b_entry, b_owner, m, vel, spin, nbr, shift, spring, fb, tb, ct, st, dt, k_n, k_t, g_n,
                    g_t, mu):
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
                s_ = st * sh
                vjx, vjy = rotate_z(vjx, vjy, ct, s_)
                if ROTATION:
                    wjx, wjy = rotate_z(wjx, wjy, ct, s_)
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
    e_dis = _batch_laws(b, m, dt, k_n, k_t, g_n, g_t, mu)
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
                s_ = -st * sh
                gx, gy = rotate_z(gx, gy, ct, s_)
                if ROTATION:
                    ux, uy = rotate_z(ux, uy, ct, s_)
        fb[j, 0] += gx
        fb[j, 1] += gy
        fb[j, 2] -= fz
        if ROTATION:
            tb[j, 0] += ux
            tb[j, 1] += uy
            tb[j, 2] += aj * tz
    return e_dis


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def compute_forces(pos, vel, spin, radius, n_mobile, start, nbr, shift, spring, wall_spring, blocks, fbuf, tbuf,
                   acc, P):
    """Forces and torques on every particle added into fbuf/tbuf (per thread); the energy dissipated into acc.

    fbuf and tbuf must be zero on entry: the passes that read them (_reduce_and_kick,
    _reduce_kick_drift) zero them as they go, which saves a pass over the buffers per step.
    The power of the glued particles is not summed here, pair by pair: _reduce_and_kick gets it from
    their total force and torque.
    """
    n_threads = blocks.shape[0] - 1
    theta = P[THETA]
    ct, st = math.cos(theta), math.sin(theta)
    dt = P[DT]
    k_n, k_t = P[K_N], P[K_T]
    damp = P[DAMP_SCALE]
    g_n, g_t, mu = P[GAMMA_N] * damp, P[GAMMA_T] * damp, P[MU]
    omega = P[OMEGA] if ROTATING_WALLS else 0.0
    # a particle farther than this from every wall has no wall contact (see _walls)
    margin = P[REBUILD_DISP]
    r_in, r_out = P[R_I] + margin, P[R_O] - margin
    for t in prange(n_threads):
        fb = fbuf[t]
        tb = tbuf[t]
        b = np.empty(N_BATCH_ROWS * BATCH)
        b_entry = np.empty(BATCH, np.int64)
        b_owner = np.empty(BATCH, np.int64)
        for q in range(N_ACC):
            acc[t, q] = 0.0
        e_dis = 0.0
        m = 0
        for i_ in range(blocks[t], blocks[t + 1]):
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
                        xj, yj = rotate_z(xj, yj, ct, st * sh)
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
                    e_dis += _batch_contacts(b, b_entry, b_owner, m, vel, spin, nbr, shift, spring, fb, tb, ct,
                                             st, dt, k_n, k_t, g_n, g_t, mu)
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
                    _walls(i, pos, vel, spin, radius, wall_spring, fb, tb, acc, t, P, omega, g_n, g_t, mu)
        e_dis += _batch_contacts(b, b_entry, b_owner, m, vel, spin, nbr, shift, spring, fb, tb, ct, st, dt, k_n,
                                 k_t, g_n, g_t, mu)
        if ENERGY:
            acc[t, A_DISSIPATION] += e_dis


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _walls(i, pos, vel, spin, radius, wall_spring, fb, tb, acc, t, P, omega, g_n, g_t, mu):
    """Contacts of mobile particle i with the inner and outer cylinders and the split bottom.

    Called only for particles within REBUILD_DISP of a wall (the caller tests that): a particle
    farther away has nothing to do, not even a spring reset, because a particle moves far less than
    REBUILD_DISP per step, so it left any wall contact (and had its spring reset here) while it was
    still within that distance of the wall.
    """
    ai = radius[i]
    x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
    r = math.sqrt(x * x + y * y)
    dt = P[DT]
    k_n, k_t = P[K_N], P[K_T]
    for w in range(3):
        gap, ux, uy, uz = _wall_gap(w, x, y, z, r, P)
        if gap >= ai:
            if FRICTION:
                if wall_spring[i, w, 0] != 0.0 or wall_spring[i, w, 1] != 0.0 or wall_spring[i, w, 2] != 0.0:
                    if ENERGY:  # the energy left in the spring of an opening contact is lost
                        acc[t, A_DISSIPATION] += 0.5 * k_t * (wall_spring[i, w, 0] ** 2 + wall_spring[i, w, 1] ** 2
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
            if w == 1 or (w == 2 and px * px + py * py > P[R_S] * P[R_S]):
                wvx, wvy = _glued_velocity(px, py, omega)
        wsx = wsy = wsz = 0.0
        if ROTATION:
            wsx, wsy, wsz = ai * spin[i, 0], ai * spin[i, 1], ai * spin[i, 2]
        sx = sy = sz = 0.0
        if FRICTION:
            sx, sy, sz = wall_spring[i, w, 0], wall_spring[i, w, 1], wall_spring[i, w, 2]
        fx, fy, fz, nx, ny, nz, delta, fn, sx, sy, sz, dis = _contact(
            dx, dy, dz, ai, 0.0, vel[i, 0] - wvx, vel[i, 1] - wvy, vel[i, 2], wsx, wsy, wsz,
            sx, sy, sz, dt, k_n, k_t, g_n, g_t, mu)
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
            acc[t, A_DISSIPATION] += dis
            acc[t, A_WALL_POWER] += fx * wvx + fy * wvy


@njit(cache=True, parallel=True, fastmath=KICK_FASTMATH, error_model="numpy")
def _reduce_and_kick(vel, spin, inv_mass, inv_inertia, n_mobile, fbuf, tbuf, force, torque, P, half_dt):
    """force = sum of thread buffers (+ gravity), the buffers zeroed; v += F/m dt/2 and w += T/I dt/2 for
    mobile particles.

    Returns the power the glued particles put into the mobile ones, W: -sum_g (F_g . v_g + T_g . w_g)
    with F_g, T_g the total force and torque of the mobile particles on glued particle g. For a glued
    particle turning rigidly with its wall this equals the sum over its contacts of the force on the
    mobile partner times the wall's velocity at the contact point (v_g + w_g x l), the power the
    contact law's relative velocity sees.
    """
    n = force.shape[0]
    g = P[G] if GRAVITY else 0.0
    power = 0.0
    for i in prange(n):
        fx, fy, fz, tx, ty, tz = _take_sums(fbuf, tbuf, i)
        if i < n_mobile and GRAVITY:
            fz -= g / inv_mass[i]
        force[i, 0], force[i, 1], force[i, 2] = fx, fy, fz
        if ROTATION:
            torque[i, 0], torque[i, 1], torque[i, 2] = tx, ty, tz
        if i < n_mobile:
            _half_kick(vel, spin, i, fx, fy, fz, tx, ty, tz, inv_mass, inv_inertia, half_dt)
        elif ENERGY and ROTATING_WALLS:
            power -= _glued_power(vel, spin, i, fx, fy, fz, tx, ty, tz)
    return power


@njit(cache=True, fastmath=KICK_FASTMATH, error_model="numpy", inline="always")
def _moved_far(pos, pos_built, i, lim2):
    """(1 if particle i moved more than sqrt(lim2) since the neighbour list was built, else 0;
    1 if its position is NaN or inf, else 0)."""
    ex = pos[i, 0] - pos_built[i, 0]
    ey = pos[i, 1] - pos_built[i, 1]
    ez = pos[i, 2] - pos_built[i, 2]
    d2 = ex * ex + ey * ey + ez * ez
    return (1 if d2 > lim2 else 0), (0 if d2 < 1e300 else 1)


@njit(cache=True, fastmath=KICK_FASTMATH, error_model="numpy", inline="always")
def _take_sums(fbuf, tbuf, i):
    """Force and torque on particle i summed over the thread buffers (in thread order), the buffers' rows
    zeroed for the next compute_forces."""
    fx = fy = fz = 0.0
    tx = ty = tz = 0.0
    for t in range(fbuf.shape[0]):
        fx += fbuf[t, i, 0]
        fy += fbuf[t, i, 1]
        fz += fbuf[t, i, 2]
        fbuf[t, i, 0] = fbuf[t, i, 1] = fbuf[t, i, 2] = 0.0
        if ROTATION:
            tx += tbuf[t, i, 0]
            ty += tbuf[t, i, 1]
            tz += tbuf[t, i, 2]
            tbuf[t, i, 0] = tbuf[t, i, 1] = tbuf[t, i, 2] = 0.0
    return fx, fy, fz, tx, ty, tz


@njit(cache=True, fastmath=KICK_FASTMATH, error_model="numpy", inline="always")
def _half_kick(vel, spin, i, fx, fy, fz, tx, ty, tz, inv_mass, inv_inertia, half):
    """v += F/m half, w += T/I half for particle i."""
    im = inv_mass[i]
    vel[i, 0] += fx * im * half
    vel[i, 1] += fy * im * half
    vel[i, 2] += fz * im * half
    if ROTATION:
        ii = inv_inertia[i]
        spin[i, 0] += tx * ii * half
        spin[i, 1] += ty * ii * half
        spin[i, 2] += tz * ii * half


@njit(cache=True, fastmath=KICK_FASTMATH, error_model="numpy", inline="always")
def _glued_power(vel, spin, i, fx, fy, fz, tx, ty, tz):
    """F . v + T . w of glued particle i: minus the power it puts into the mobile particles, W."""
    p_g = fx * vel[i, 0] + fy * vel[i, 1] + fz * vel[i, 2]
    if ROTATION:
        p_g += tx * spin[i, 0] + ty * spin[i, 1] + tz * spin[i, 2]
    return p_g


@njit(cache=True, parallel=True, fastmath=KICK_FASTMATH, error_model="numpy")
def _reduce_kick_drift(pos, vel, spin, inv_mass, inv_inertia, n_mobile, fbuf, tbuf, pos_built, P, dt):
    """_reduce_and_kick of one step and _kick_drift of the next in one pass over the particles.

    The same operations in the same order as the two (so the same numbers), but each particle's
    arrays are read once, and the summed force and torque stay in registers: the force and torque
    arrays are not written (advance ends every call with _reduce_and_kick, which writes them).
    Returns (glued power as in _reduce_and_kick, particles past the rebuild distance, non-finite).
    """
    n = pos.shape[0]
    g = P[G] if GRAVITY else 0.0
    half = 0.5 * dt
    lim2 = P[REBUILD_DISP] ** 2
    power = 0.0
    n_far = 0
    n_bad = 0
    for i in prange(n):
        fx, fy, fz, tx, ty, tz = _take_sums(fbuf, tbuf, i)
        if i < n_mobile:
            if GRAVITY:
                fz -= g / inv_mass[i]
            _half_kick(vel, spin, i, fx, fy, fz, tx, ty, tz, inv_mass, inv_inertia, half)  # end of this step
            _half_kick(vel, spin, i, fx, fy, fz, tx, ty, tz, inv_mass, inv_inertia, half)  # start of the next
            pos[i, 0] += vel[i, 0] * dt
            pos[i, 1] += vel[i, 1] * dt
            pos[i, 2] += vel[i, 2] * dt
            far, bad = _moved_far(pos, pos_built, i, lim2)
            n_far += far
            n_bad += bad
        elif ENERGY and ROTATING_WALLS:
            power -= _glued_power(vel, spin, i, fx, fy, fz, tx, ty, tz)
    return power, n_far, n_bad


@njit(cache=True, parallel=True, fastmath=KICK_FASTMATH, error_model="numpy")
def _kick_drift(pos, vel, spin, force, torque, inv_mass, inv_inertia, n_mobile, pos_built, P, dt):
    """First half kick and drift of mobile particles; counts particles past the rebuild distance."""
    half = 0.5 * dt
    lim2 = P[REBUILD_DISP] ** 2
    n_far = 0
    n_bad = 0
    for i in prange(n_mobile):
        tx = ty = tz = 0.0
        if ROTATION:
            tx, ty, tz = torque[i, 0], torque[i, 1], torque[i, 2]
        _half_kick(vel, spin, i, force[i, 0], force[i, 1], force[i, 2], tx, ty, tz, inv_mass, inv_inertia, half)
        pos[i, 0] += vel[i, 0] * dt
        pos[i, 1] += vel[i, 1] * dt
        pos[i, 2] += vel[i, 2] * dt
        far, bad = _moved_far(pos, pos_built, i, lim2)
        n_far += far
        n_bad += bad
    return n_far, n_bad


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def place_glued(pos, vel, spin, n_mobile, glued_ref, glued_rot, glued_turns, P, t_now, pos_built):
    """Prescribed rigid rotation of glued particles on the rotating parts; returns how many moved far."""
    theta = P[THETA]
    omega = P[OMEGA] if ROTATING_WALLS else 0.0
    lim2 = P[REBUILD_DISP] ** 2
    n_far = 0
    for q in prange(glued_ref.shape[0]):
        i = n_mobile + q
        if glued_rot[q] and omega != 0.0:
            ang = omega * t_now - glued_turns[q] * theta
            c, s = math.cos(ang), math.sin(ang)
            x, y = rotate_z(glued_ref[q, 0], glued_ref[q, 1], c, s)
            pos[i, 0], pos[i, 1], pos[i, 2] = x, y, glued_ref[q, 2]
            vel[i, 0], vel[i, 1], vel[i, 2] = -omega * y, omega * x, 0.0
            if ROTATION:
                spin[i, 0], spin[i, 1], spin[i, 2] = 0.0, 0.0, omega
            ex, ey = x - pos_built[i, 0], y - pos_built[i, 1]
            if ex * ex + ey * ey > lim2:
                n_far += 1
    return n_far


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _escaped(pos, radius, n_mobile, P):
    """Index of the first mobile particle outside the cell (or with a non-finite position), else -1."""
    for i in range(n_mobile):
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        r = math.sqrt(x * x + y * y)
        if not (r > P[R_I] - radius[i]) or not (r < P[R_O] + radius[i]) or not (z > -radius[i]):
            return i
    return -1


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def advance(pos, vel, spin, force, torque, radius, mass, inv_mass, inv_inertia, n_mobile,
            glued_ref, glued_rot, glued_turns, start, nbr, shift, spring, wall_spring, blocks,
            fbuf, tbuf, acc, energy, pos_built, P, t_origin, step0, n_steps, check_every):
    """Run up to n_steps steps from step step0 (time t_origin + step0 dt); stop early when the neighbour list
    must be rebuilt.

    energy[0] accumulates dissipated energy, energy[1] the work of the moving walls (J).
    Returns (status, steps_done, particle_index or -1).
    """
    if n_steps <= 0:
        return OK, 0, -1
    dt = P[DT]
    half = 0.5 * dt
    n_far, n_bad = _kick_drift(pos, vel, spin, force, torque, inv_mass, inv_inertia, n_mobile, pos_built, P, dt)
    for s in range(n_steps):
        t_new = t_origin + (step0 + s + 1) * dt  # the time after this step, as Simulator.run keeps it
        if GLUED:
            n_far += place_glued(pos, vel, spin, n_mobile, glued_ref, glued_rot, glued_turns, P, t_new, pos_built)
        compute_forces(pos, vel, spin, radius, n_mobile, start, nbr, shift, spring, wall_spring, blocks, fbuf, tbuf,
                       acc, P)
        # checks of this step's positions (the kicks below do not move anything)
        status, k = OK, -1
        if n_bad > 0:
            status = NONFINITE
        elif (s + 1) % check_every == 0 or n_far > 0:
            k = _escaped(pos, radius, n_mobile, P)
            if k >= 0:
                status = ESCAPED if math.isfinite(pos[k, 0] + pos[k, 1] + pos[k, 2]) else NONFINITE
        if status == OK and n_far > 0:
            status = NEED_REBUILD
        if status != OK or s == n_steps - 1:
            glued_power = _reduce_and_kick(vel, spin, inv_mass, inv_inertia, n_mobile, fbuf, tbuf, force, torque, P,
                                           half)
        else:  # the second half kick of this step and the first half kick and drift of the next, fused
            glued_power, n_far, n_bad = _reduce_kick_drift(pos, vel, spin, inv_mass, inv_inertia, n_mobile, fbuf,
                                                           tbuf, pos_built, P, dt)
        if ENERGY:
            energy[1] += glued_power * dt
            for t in range(acc.shape[0]):
                energy[0] += acc[t, A_DISSIPATION]
                energy[1] += acc[t, A_WALL_POWER] * dt
        if status != OK:
            return status, s + 1, k
    return OK, n_steps, -1


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def measure(pos, vel, spin, radius, n_mobile, start, nbr, shift, spring, wall_spring, P,
            contacts_particle, contacts_wall, fabric, moment_normal, moment_full):
    """Per-particle contact reductions for a snapshot (no state is changed).

    fabric_i = sum_c n (x) n; moment_normal_i = sum_c f_n (x) l; moment_full_i = sum_c f (x) l,
    with l = -a_i n the branch vector from i's centre to its surface point at the contact and the
    compressive-positive sign convention (sigma = -(1/V) sum f (x) l with f the force on i).
    Each pair is visited once from its owner; j's share is added by a serial pass (no races).
    """
    n = pos.shape[0]
    theta = P[THETA]
    ct, st = math.cos(theta), math.sin(theta)
    contacts_particle[:] = 0
    contacts_wall[:] = 0
    fabric[:, :] = 0.0
    moment_normal[:, :] = 0.0
    if FRICTION:
        moment_full[:, :] = 0.0
    # per-entry results so that the partner's share can be added serially
    m = nbr.shape[0]
    ent = np.zeros((m, 8))  # nx ny nz fn ftx fty ftz valid (in i's frame)
    for i in prange(n):
        for e in range(start[i], start[i + 1]):
            j = nbr[e]
            dx, dy, dz, d = _pair_distance(pos, i, j, shift[e] if PERIODIC else 0, ct, st)
            delta = radius[i] + radius[j] - d
            if delta <= 0.0:
                continue
            nx, ny, nz = dx / d, dy / d, dz / d
            fn = P[K_N] * delta
            ent[e, 0], ent[e, 1], ent[e, 2], ent[e, 3] = nx, ny, nz, fn
            if FRICTION:
                ent[e, 4], ent[e, 5], ent[e, 6] = _spring_force(spring[e, 0], spring[e, 1], spring[e, 2],
                                                                nx, ny, nz, fn, P)
            ent[e, 7] = 1.0
    for i in range(n):
        for e in range(start[i], start[i + 1]):
            if ent[e, 7] == 0.0:
                continue
            j = nbr[e]
            nx, ny, nz, fn = ent[e, 0], ent[e, 1], ent[e, 2], ent[e, 3]
            ft = (ent[e, 4], ent[e, 5], ent[e, 6])
            for side in range(2):
                k = i if side == 0 else j
                sgn = 1.0 if side == 0 else -1.0
                ux, uy, uz = sgn * nx, sgn * ny, sgn * nz
                fx, fy, fz = sgn * ft[0], sgn * ft[1], sgn * ft[2]
                if side == 1 and PERIODIC and shift[e] != 0:
                    s_ = -st * shift[e]
                    ux, uy = rotate_z(ux, uy, ct, s_)
                    fx, fy = rotate_z(fx, fy, ct, s_)
                _add_moments(k, ux, uy, uz, fn, fx, fy, fz, radius[k], contacts_particle, fabric, moment_normal,
                             moment_full)
    # walls (mobile particles only)
    for i in range(n_mobile):
        ai = radius[i]
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        r = math.sqrt(x * x + y * y)
        for w in range(3):
            gap, ux, uy, uz = _wall_gap(w, x, y, z, r, P)
            if gap >= ai:
                continue
            fn = P[K_N] * (ai - gap)
            fx = fy = fz = 0.0
            if FRICTION:
                fx, fy, fz = _spring_force(wall_spring[i, w, 0], wall_spring[i, w, 1], wall_spring[i, w, 2],
                                           ux, uy, uz, fn, P)
            contacts_wall[i] += 1
            _add_moments(i, ux, uy, uz, fn, fx, fy, fz, ai, contacts_particle, fabric, moment_normal, moment_full)
            contacts_particle[i] -= 1  # _add_moments counted it as a particle contact


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def contact_state(pos, radius, n_mobile, start, nbr, shift, spring, wall_spring, P):
    """(elastic energy J, largest overlap m, number of contacts) of the current configuration.

    State functions of positions and springs, so they are computed when asked for, not summed every
    step: E_el = sum_c k_n delta^2/2 + k_t |s|^2/2 over particle pairs and wall contacts.
    """
    theta = P[THETA]
    ct, st = math.cos(theta), math.sin(theta)
    k_n, k_t = P[K_N], P[K_T]
    e_el = 0.0
    ov_max = 0.0
    n_c = 0
    for i in range(pos.shape[0]):
        for e in range(start[i], start[i + 1]):
            j = nbr[e]
            delta = radius[i] + radius[j] - _pair_distance(pos, i, j, shift[e] if PERIODIC else 0, ct, st)[3]
            if delta <= 0.0:
                continue
            n_c += 1
            ov_max = max(ov_max, delta)
            e_el += 0.5 * k_n * delta * delta
            if FRICTION:
                e_el += 0.5 * k_t * (spring[e, 0] ** 2 + spring[e, 1] ** 2 + spring[e, 2] ** 2)
    for i in range(n_mobile):
        ai = radius[i]
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        r = math.sqrt(x * x + y * y)
        for w in range(3):
            gap = _wall_gap(w, x, y, z, r, P)[0]
            if gap >= ai:
                continue
            delta = ai - max(gap, 1e-12 * ai)
            n_c += 1
            ov_max = max(ov_max, delta)
            e_el += 0.5 * k_n * delta * delta
            if FRICTION:
                e_el += 0.5 * k_t * (wall_spring[i, w, 0] ** 2 + wall_spring[i, w, 1] ** 2 + wall_spring[i, w, 2] ** 2)
    return e_el, ov_max, n_c


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _spring_force(sx, sy, sz, nx, ny, nz, fn, P):
    """Elastic tangential force of a stored spring at a snapshot: -k_t s in the tangent plane, capped at mu f_n."""
    sx, sy, sz = project_spring(sx, sy, sz, nx, ny, nz)
    fx, fy, fz = -P[K_T] * sx, -P[K_T] * sy, -P[K_T] * sz
    f2 = fx * fx + fy * fy + fz * fz
    lim = P[MU] * fn
    if f2 > lim * lim:
        sc = lim / math.sqrt(f2)
        fx, fy, fz = fx * sc, fy * sc, fz * sc
    return fx, fy, fz


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _add_moments(k, ux, uy, uz, fn, ftx, fty, ftz, a, contacts, fabric, moment_normal, moment_full):
    """Add one contact (normal u pointing towards particle k) to k's fabric and stress moments."""
    contacts[k] += 1
    fabric[k, 0] += ux * ux
    fabric[k, 1] += uy * uy
    fabric[k, 2] += uz * uz
    fabric[k, 3] += ux * uy
    fabric[k, 4] += ux * uz
    fabric[k, 5] += uy * uz
    # branch vector l = -a u (centre to contact point); f = fn u + ft (force on k);
    # compressive-positive moment: -f (x) l = a (fn u + ft) (x) u
    moment_normal[k, 0] += a * fn * ux * ux
    moment_normal[k, 1] += a * fn * uy * uy
    moment_normal[k, 2] += a * fn * uz * uz
    moment_normal[k, 3] += a * fn * ux * uy
    moment_normal[k, 4] += a * fn * ux * uz
    moment_normal[k, 5] += a * fn * uy * uz
    if FRICTION:
        f0, f1, f2 = fn * ux + ftx, fn * uy + fty, fn * uz + ftz
        u0, u1, u2 = ux, uy, uz
        moment_full[k, 0] += a * f0 * u0
        moment_full[k, 1] += a * f0 * u1
        moment_full[k, 2] += a * f0 * u2
        moment_full[k, 3] += a * f1 * u0
        moment_full[k, 4] += a * f1 * u1
        moment_full[k, 5] += a * f1 * u2
        moment_full[k, 6] += a * f2 * u0
        moment_full[k, 7] += a * f2 * u1
        moment_full[k, 8] += a * f2 * u2


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def kinetic_potential(vel, spin, pos, mass, radius, n_mobile, P):
    """(translational + rotational kinetic energy, potential energy m g z) of mobile particles, J."""
    ke = 0.0
    pe = 0.0
    g = P[G] if GRAVITY else 0.0
    for i in prange(n_mobile):
        e = 0.5 * mass[i] * (vel[i, 0] ** 2 + vel[i, 1] ** 2 + vel[i, 2] ** 2)
        if ROTATION:
            e += 0.2 * mass[i] * radius[i] ** 2 * (spin[i, 0] ** 2 + spin[i, 1] ** 2 + spin[i, 2] ** 2)
        ke += e
        pe += mass[i] * g * pos[i, 2]
    return ke, pe
