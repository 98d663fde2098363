"""Measurement: per-particle contact sums of a snapshot, the contact state, the kinetic and potential energy.

Contract: nothing here changes the state. ``measure`` fills a snapshot's per-particle contact counts,
fabric and stress moments; ``contact_state`` returns (elastic energy J, largest overlap m, contacts);
``kinetic_potential`` returns (kinetic, potential energy of the mobile particles, J). The energies are
sums in a fixed order in plain IEEE arithmetic (ORDERED_FASTMATH, one thread): a record depends only
on the state it measures, not on the thread count, the vector width or where its arrays lie in memory.
"""
import math

import numpy as np
from numba import njit, prange

from simcore.contact import FASTMATH, coulomb_limit, project_spring
from simcore.geometry import rotate_z

from .effects import FRICTION, GRAVITY, PERIODIC, ROTATION
from .forces import pair_distance, wall_gap
from .layout import ORDERED_FASTMATH, cell_of, contact_law


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def measure(pos, radius, n_mobile, contacts, P, contacts_particle, contacts_wall, fabric, moment_normal,
            moment_full):
    """Per-particle contact reductions for a snapshot (no state is changed).

    fabric_i = sum_c n (x) n; moment_normal_i = sum_c f_n (x) l; moment_full_i = sum_c f (x) l,
    with l = -a_i n the branch vector from i's centre to its surface point at the contact and the
    compressive-positive sign convention (sigma = -(1/V) sum f (x) l with f the force on i).
    Each pair is visited once from its owner; j's share is added by a serial pass (no races).
    """
    start, nbr, shift, spring, wall_spring = contacts.start, contacts.nbr, contacts.shift, contacts.spring, \
        contacts.wall_spring
    n = pos.shape[0]
    law = contact_law(P)
    cell = cell_of(P)
    k_n, k_t, mu = law.k_n, law.k_t, law.mu
    cos_t, sin_t = cell.cos_theta, cell.sin_theta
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
            dx, dy, dz, d = pair_distance(pos, i, j, shift[e] if PERIODIC else 0, cos_t, sin_t)
            delta = radius[i] + radius[j] - d
            if delta <= 0.0:
                continue
            nx, ny, nz = dx / d, dy / d, dz / d
            fn = k_n * delta
            ent[e, 0], ent[e, 1], ent[e, 2], ent[e, 3] = nx, ny, nz, fn
            if FRICTION:
                ent[e, 4], ent[e, 5], ent[e, 6] = _spring_force(spring[e, 0], spring[e, 1], spring[e, 2],
                                                                nx, ny, nz, fn, k_t, mu)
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
                    s_ = -sin_t * shift[e]
                    ux, uy = rotate_z(ux, uy, cos_t, s_)
                    fx, fy = rotate_z(fx, fy, cos_t, s_)
                _add_moments(k, ux, uy, uz, fn, fx, fy, fz, radius[k], contacts_particle, fabric, moment_normal,
                             moment_full)
    # walls (mobile particles only)
    for i in range(n_mobile):
        ai = radius[i]
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        r = math.sqrt(x * x + y * y)
        for w in range(3):
            gap, ux, uy, uz = wall_gap(w, x, y, z, r, cell)
            if gap >= ai:
                continue
            fn = k_n * (ai - gap)
            fx = fy = fz = 0.0
            if FRICTION:
                fx, fy, fz = _spring_force(wall_spring[i, w, 0], wall_spring[i, w, 1], wall_spring[i, w, 2],
                                           ux, uy, uz, fn, k_t, mu)
            contacts_wall[i] += 1
            _add_moments(i, ux, uy, uz, fn, fx, fy, fz, ai, contacts_particle, fabric, moment_normal, moment_full)
            contacts_particle[i] -= 1  # _add_moments counted it as a particle contact


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy")
def contact_state(pos, radius, n_mobile, contacts, P):
    """(elastic energy J, largest overlap m, number of contacts) of the current configuration.

    State functions of positions and springs, so they are computed when asked for, not summed every
    step: E_el = sum_c k_n delta^2/2 + k_t |s|^2/2 over particle pairs and wall contacts, in list order.
    """
    start, nbr, shift, spring, wall_spring = contacts.start, contacts.nbr, contacts.shift, contacts.spring, \
        contacts.wall_spring
    law = contact_law(P)
    cell = cell_of(P)
    k_n, k_t = law.k_n, law.k_t
    e_el = 0.0
    ov_max = 0.0
    n_c = 0
    for i in range(pos.shape[0]):
        for e in range(start[i], start[i + 1]):
            j = nbr[e]
            d = pair_distance(pos, i, j, shift[e] if PERIODIC else 0, cell.cos_theta, cell.sin_theta)[3]
            delta = radius[i] + radius[j] - d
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
            gap = wall_gap(w, x, y, z, r, cell)[0]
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
def _spring_force(sx, sy, sz, nx, ny, nz, fn, k_t, mu):
    """Elastic tangential force of a stored spring at a snapshot: -k_t s in the tangent plane, at most mu f_n."""
    sx, sy, sz = project_spring(sx, sy, sz, nx, ny, nz)
    return coulomb_limit(-k_t * sx, -k_t * sy, -k_t * sz, mu * fn)[:3]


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
        moment_full[k, 0] += a * f0 * ux
        moment_full[k, 1] += a * f0 * uy
        moment_full[k, 2] += a * f0 * uz
        moment_full[k, 3] += a * f1 * ux
        moment_full[k, 4] += a * f1 * uy
        moment_full[k, 5] += a * f1 * uz
        moment_full[k, 6] += a * f2 * ux
        moment_full[k, 7] += a * f2 * uy
        moment_full[k, 8] += a * f2 * uz


@njit(cache=True, fastmath=ORDERED_FASTMATH, error_model="numpy")
def kinetic_potential(vel, spin, pos, mass, radius, n_mobile, P):
    """(translational + rotational kinetic energy, potential energy m g z) of mobile particles, J.

    One loop in particle order (not a parallel reduction, whose partial sums depend on the thread
    count and the vector width): the same state gives the same bits.
    """
    ke = 0.0
    pe = 0.0
    g = cell_of(P).g if GRAVITY else 0.0
    for i in range(n_mobile):
        e = 0.5 * mass[i] * (vel[i, 0] ** 2 + vel[i, 1] ** 2 + vel[i, 2] ** 2)
        if ROTATION:
            e += 0.2 * mass[i] * radius[i] ** 2 * (spin[i, 0] ** 2 + spin[i, 1] ** 2 + spin[i, 2] ** 2)
        ke += e
        pe += mass[i] * g * pos[i, 2]
    return ke, pe
