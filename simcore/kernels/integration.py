"""Integration: kicks, drift, the prescribed motion of glued particles, and ``advance``.

Contract: a step is velocity Verlet for translation and rotation:
  v += F/m dt/2, w += T/I dt/2  ->  x += v dt  ->  prescribed glued motion
  ->  forces and torques at the new positions  ->  v += F/m dt/2, w += T/I dt/2.
``advance(particles, glued, contacts, buffers, energy, P, t_origin, step0, n_steps, check_every)``
runs up to n_steps such steps and stops early when the neighbour list must be rebuilt or the run
became unphysical; it returns a status code of :mod:`.layout` that the driver turns into an error.
Inside ``advance`` the last kick of a step and the first kick and drift of the next are one pass
(``reduce_kick_drift``), with the same numbers as two: the kicks are plain IEEE arithmetic
(ORDERED_FASTMATH), so a run does not depend on where it was split into calls. The passes that sum the
force buffers take their particles in N_BLOCKS fixed chunks, handed out to the threads one at a time by a
shared counter, each chunk's partial sums kept apart and added in chunk order: the numbers do not depend
on the thread count, and a thread on a shared core does fewer chunks.
"""
import math

from numba import njit, prange

from simcore.contact import FASTMATH
from simcore.geometry import rotate_z

from .atomics import fetch_add
from .effects import ENERGY, GRAVITY, ROTATING_WALLS, ROTATION, ROUGH_WALLS
from .forces import compute_forces
from .layout import A_DISSIPATION, A_WALL_POWER, C_KICKS, DT, ESCAPED, N_BLOCKS, NEED_REBUILD, NONFINITE, OK, \
    ORDERED_FASTMATH, P_BAD, P_FAR, P_POWER, ROW_GROUP_SHIFT, cell_of


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy", inline="always")
def _moved_far(pos, pos_built, i, lim2):
    """(1 if particle i moved more than sqrt(lim2) since the neighbour list was built, else 0;
    1 if its position is NaN or inf, else 0)."""
    ex = pos[i, 0] - pos_built[i, 0]
    ey = pos[i, 1] - pos_built[i, 1]
    ez = pos[i, 2] - pos_built[i, 2]
    d2 = ex * ex + ey * ey + ez * ez
    return (1 if d2 > lim2 else 0), (0 if d2 < 1e300 else 1)


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy", inline="always")
def _take_sums(fbuf, tbuf, group_blocks, group_count, i):
    """Force and torque on particle i summed over the block buffers that add into its group of rows
    (group_blocks[g, :group_count[g]], g = i >> ROW_GROUP_SHIFT), in block order, their rows zeroed for the
    next compute_forces (a buffer that adds nothing there holds zero)."""
    fx = fy = fz = 0.0
    tx = ty = tz = 0.0
    g = i >> ROW_GROUP_SHIFT
    for q in range(group_count[g]):
        b = group_blocks[g, q]
        fx += fbuf[b, i, 0]
        fy += fbuf[b, i, 1]
        fz += fbuf[b, i, 2]
        fbuf[b, i, 0] = fbuf[b, i, 1] = fbuf[b, i, 2] = 0.0
        if ROTATION:
            tx += tbuf[b, i, 0]
            ty += tbuf[b, i, 1]
            tz += tbuf[b, i, 2]
            tbuf[b, i, 0] = tbuf[b, i, 1] = tbuf[b, i, 2] = 0.0
    return fx, fy, fz, tx, ty, tz


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy", inline="always")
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


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy", inline="always")
def _glued_power(vel, spin, i, fx, fy, fz, tx, ty, tz):
    """F . v + T . w of glued particle i: minus the power it puts into the mobile particles, W."""
    p_g = fx * vel[i, 0] + fy * vel[i, 1] + fz * vel[i, 2]
    if ROTATION:
        p_g += tx * spin[i, 0] + ty * spin[i, 1] + tz * spin[i, 2]
    return p_g


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy", inline="always")
def _chunk(c, n):
    """The particles of kick chunk c of N_BLOCKS over n particles: c n / N_BLOCKS to (c + 1) n / N_BLOCKS - 1."""
    return c * n // N_BLOCKS, (c + 1) * n // N_BLOCKS


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy")
def _sum_parts(part):
    """The kick chunks' partial sums in chunk order: (glued power W, particles moved far, non-finite)."""
    power = 0.0
    n_far = 0
    n_bad = 0
    for c in range(N_BLOCKS):
        power += part[c, P_POWER]
        n_far += int(part[c, P_FAR])
        n_bad += int(part[c, P_BAD])
    return power, n_far, n_bad


@njit(cache=True, parallel=True, fastmath=ORDERED_FASTMATH, error_model="numpy")
def reduce_and_kick(particles, buffers, P, half_dt):
    """force = sum of the block buffers (+ gravity), the buffers zeroed; v += F/m dt/2 and w += T/I dt/2 for
    mobile particles.

    Returns the power the glued particles put into the mobile ones, W: -sum_g (F_g . v_g + T_g . w_g)
    with F_g, T_g the total force and torque of the mobile particles on glued particle g. For a glued
    particle turning rigidly with its wall this equals the sum over its contacts of the force on the
    mobile partner times the wall's velocity at the contact point (v_g + w_g x l), the power the
    contact law's relative velocity sees.
    """
    vel, spin, force, torque = particles.vel, particles.spin, particles.force, particles.torque
    inv_mass, inv_inertia, n_mobile = particles.inv_mass, particles.inv_inertia, particles.n_mobile
    fbuf, tbuf, group_blocks, group_count = buffers.fbuf, buffers.tbuf, buffers.group_blocks, buffers.group_count
    counter, part = buffers.counter, buffers.part
    n = force.shape[0]
    g = cell_of(P).g if GRAVITY else 0.0
    counter[C_KICKS] = 0
    for _ in prange(buffers.threads):
        while True:
            c = fetch_add(counter, C_KICKS, 1)
            if c >= N_BLOCKS:
                break
            i0, i1 = _chunk(c, n)
            power = 0.0
            for i in range(i0, i1):
                fx, fy, fz, tx, ty, tz = _take_sums(fbuf, tbuf, group_blocks, group_count, i)
                if i < n_mobile and GRAVITY:
                    fz -= g / inv_mass[i]
                force[i, 0], force[i, 1], force[i, 2] = fx, fy, fz
                if ROTATION:
                    torque[i, 0], torque[i, 1], torque[i, 2] = tx, ty, tz
                if i < n_mobile:
                    _half_kick(vel, spin, i, fx, fy, fz, tx, ty, tz, inv_mass, inv_inertia, half_dt)
                elif ENERGY and ROTATING_WALLS:
                    power -= _glued_power(vel, spin, i, fx, fy, fz, tx, ty, tz)
            part[c, P_POWER] = power
            part[c, P_FAR] = 0.0
            part[c, P_BAD] = 0.0
    return _sum_parts(part)[0]


@njit(cache=True, parallel=True, fastmath=ORDERED_FASTMATH, error_model="numpy")
def reduce_kick_drift(particles, buffers, pos_built, P, dt):
    """reduce_and_kick of one step and kick_drift of the next in one pass over the particles.

    The same operations in the same order as the two (so the same numbers), but each particle's
    arrays are read once, and the summed force and torque stay in registers: the force and torque
    arrays are not written (advance ends every call with reduce_and_kick, which writes them).
    Returns (glued power as in reduce_and_kick, particles past the rebuild distance, non-finite).
    """
    pos, vel, spin = particles.pos, particles.vel, particles.spin
    inv_mass, inv_inertia, n_mobile = particles.inv_mass, particles.inv_inertia, particles.n_mobile
    fbuf, tbuf, group_blocks, group_count = buffers.fbuf, buffers.tbuf, buffers.group_blocks, buffers.group_count
    counter, part = buffers.counter, buffers.part
    n = pos.shape[0]
    cell = cell_of(P)
    g = cell.g if GRAVITY else 0.0
    half = 0.5 * dt
    lim2 = cell.rebuild_disp ** 2
    counter[C_KICKS] = 0
    for _ in prange(buffers.threads):
        while True:
            c = fetch_add(counter, C_KICKS, 1)
            if c >= N_BLOCKS:
                break
            i0, i1 = _chunk(c, n)
            power = 0.0
            n_far = 0
            n_bad = 0
            for i in range(i0, i1):
                fx, fy, fz, tx, ty, tz = _take_sums(fbuf, tbuf, group_blocks, group_count, i)
                if i < n_mobile:
                    if GRAVITY:
                        fz -= g / inv_mass[i]
                    _half_kick(vel, spin, i, fx, fy, fz, tx, ty, tz, inv_mass, inv_inertia, half)  # this step's end
                    _half_kick(vel, spin, i, fx, fy, fz, tx, ty, tz, inv_mass, inv_inertia, half)  # the next's start
                    pos[i, 0] += vel[i, 0] * dt
                    pos[i, 1] += vel[i, 1] * dt
                    pos[i, 2] += vel[i, 2] * dt
                    far, bad = _moved_far(pos, pos_built, i, lim2)
                    n_far += far
                    n_bad += bad
                elif ENERGY and ROTATING_WALLS:
                    power -= _glued_power(vel, spin, i, fx, fy, fz, tx, ty, tz)
            part[c, P_POWER] = power
            part[c, P_FAR] = n_far
            part[c, P_BAD] = n_bad
    return _sum_parts(part)


@njit(cache=True, parallel=True, fastmath=ORDERED_FASTMATH, error_model="numpy")
def kick_drift(particles, pos_built, P, dt):
    """First half kick and drift of mobile particles; counts particles past the rebuild distance."""
    pos, vel, spin, force, torque = particles.pos, particles.vel, particles.spin, particles.force, particles.torque
    inv_mass, inv_inertia, n_mobile = particles.inv_mass, particles.inv_inertia, particles.n_mobile
    half = 0.5 * dt
    lim2 = cell_of(P).rebuild_disp ** 2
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
def place_glued(particles, glued, pos_built, P, t_now):
    """Prescribed rigid rotation of glued particles on the rotating parts at time t_now (s); returns how many
    moved past the rebuild distance."""
    pos, vel, spin, n_mobile = particles.pos, particles.vel, particles.spin, particles.n_mobile
    glued_ref, glued_rot, glued_turns = glued.ref, glued.rotating, glued.turns
    cell = cell_of(P)
    theta = cell.theta
    omega = cell.omega if ROTATING_WALLS else 0.0
    lim2 = cell.rebuild_disp ** 2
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
def _escaped(pos, radius, n_mobile, cell):
    """Index of the first mobile particle outside the cell (or with a non-finite position), else -1."""
    for i in range(n_mobile):
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        r = math.sqrt(x * x + y * y)
        if not (r > cell.R_i - radius[i]) or not (r < cell.R_o + radius[i]) or not (z > -radius[i]):
            return i
    return -1


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def advance(particles, glued, contacts, buffers, energy, P, t_origin, step0, n_steps, check_every):
    """Run up to n_steps steps from step step0 (time t_origin + step0 dt); stop early when the neighbour list
    must be rebuilt.

    particles, glued, contacts, buffers: the records of :mod:`.layout`. energy[0] accumulates dissipated
    energy, energy[1] the work of the moving walls (J). The escape guard runs every check_every steps
    and whenever a particle moved far. Returns (status, steps_done, particle_index or -1).
    """
    if n_steps <= 0:
        return OK, 0, -1
    pos, radius, n_mobile = particles.pos, particles.radius, particles.n_mobile
    pos_built = contacts.pos_built
    acc = buffers.acc
    cell = cell_of(P)
    dt = P[DT]
    half = 0.5 * dt
    n_far, n_bad = kick_drift(particles, pos_built, P, dt)
    for s in range(n_steps):
        t_new = t_origin + (step0 + s + 1) * dt  # the time after this step, as Simulator.run keeps it
        if ROUGH_WALLS:
            n_far += place_glued(particles, glued, pos_built, P, t_new)
        compute_forces(pos, particles.vel, particles.spin, radius, n_mobile, contacts, buffers, P)
        # checks of this step's positions (the kicks below do not move anything)
        status, k = OK, -1
        if n_bad > 0:
            status = NONFINITE
        elif (s + 1) % check_every == 0 or n_far > 0:
            k = _escaped(pos, radius, n_mobile, cell)
            if k >= 0:
                status = ESCAPED if math.isfinite(pos[k, 0] + pos[k, 1] + pos[k, 2]) else NONFINITE
        if status == OK and n_far > 0:
            status = NEED_REBUILD
        if status != OK or s == n_steps - 1:
            glued_power = reduce_and_kick(particles, buffers, P, half)
        else:  # the second half kick of this step and the first half kick and drift of the next, fused
            glued_power, n_far, n_bad = reduce_kick_drift(particles, buffers, pos_built, P, dt)
        if ENERGY:
            # in a fixed order: the glued particles' power, then the block accumulators in block order
            energy[1] += glued_power * dt
            for b in range(acc.shape[0]):
                energy[0] += acc[b, A_DISSIPATION]
                energy[1] += acc[b, A_WALL_POWER] * dt
        if status != OK:
            return status, s + 1, k
    return OK, n_steps, -1
