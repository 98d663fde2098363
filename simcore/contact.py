"""Contact laws: small pure jitted functions, geometry in, forces out (SI units).

Force order of one contact (as in LAMMPS GRANULAR): normal (spring + dashpot,
clamped at >= 0) -> tangential (spring on the accumulated tangential
displacement, rotated into the current tangent plane, + dashpot, Coulomb
limit with the spring rescaled to the limit while sliding). Each law takes
its inputs as arguments and returns its results; nothing is shared or mutated.

Sign conventions: ``n`` is the unit normal pointing from the partner (particle
j or wall) to particle i; ``delta > 0`` is the overlap; ``delta_dot`` the rate
of change of the overlap (> 0 while approaching); the relative velocity
``v_rel`` is that of i's surface point relative to the partner's at the contact.
"""
import math

from numba import njit

#: LLVM fast-math flags of every kernel: reassociation, reciprocals, contraction (FMA), no signed
#: zeros. 'nnan' and 'ninf' stay off, so the NaN/inf guard of the step still sees a NaN.
FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def normal_force(delta, delta_dot, k_n, gamma_n):
    """Linear spring-dashpot normal force magnitude, N (Luding 2008; paper section 2).

    f_n = k_n delta + gamma_n delta_dot, clamped at f_n >= 0: the dashpot may not
    pull two separating particles together (no artificial cohesion). With the
    clamp the restitution coefficient is the analytic exp(-gamma t_c / 2 m_r) of
    the unclamped oscillator as long as the force stays positive until
    separation (weak damping, as here).

    delta: overlap, m (> 0). delta_dot: overlap rate, m s-1. k_n: N m-1. gamma_n: kg s-1.
    """
    f = k_n * delta + gamma_n * delta_dot
    return f if f > 0.0 else 0.0


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def project_spring(sx, sy, sz, nx, ny, nz):
    """Rotate the tangential spring into the current tangent plane, keeping its length.

    The contact turns between steps; removing the normal component and restoring
    the length rotates the spring rigidly with the contact (LAMMPS hooke/history).
    """
    sn = sx * nx + sy * ny + sz * nz
    old2 = sx * sx + sy * sy + sz * sz
    tx, ty, tz = sx - sn * nx, sy - sn * ny, sz - sn * nz
    new2 = tx * tx + ty * ty + tz * tz
    if new2 > 0.0 and old2 > 0.0:
        scale = math.sqrt(old2 / new2)
        return tx * scale, ty * scale, tz * scale
    return tx, ty, tz


@njit(cache=True, fastmath=FASTMATH, error_model="numpy", inline="always")
def tangential_force(sx, sy, sz, vtx, vty, vtz, f_n, k_t, gamma_t, mu, dt):
    """Tangential spring-dashpot with Coulomb limit |f_t| <= mu f_n (paper section 2).

    Inputs: the spring (accumulated tangential displacement, m) already in the
    tangent plane, the tangential relative velocity v_t (m s-1), the normal force
    f_n (N), k_t (N m-1), gamma_t (kg s-1), mu (1), dt (s).
    The spring grows by v_t dt; the trial force is f_t = -k_t s - gamma_t v_t.
    If |f_t| > mu f_n the contact slides: f_t is scaled to mu f_n and the spring
    is reset to the value that gives exactly that force, s = -(f_t + gamma_t v_t)/k_t.
    Returns (f_tx, f_ty, f_tz, s_x, s_y, s_z, sliding).
    """
    sx += vtx * dt
    sy += vty * dt
    sz += vtz * dt
    fx = -k_t * sx - gamma_t * vtx
    fy = -k_t * sy - gamma_t * vty
    fz = -k_t * sz - gamma_t * vtz
    f2 = fx * fx + fy * fy + fz * fz
    limit = mu * f_n
    if f2 > limit * limit:
        if f2 > 0.0:
            scale = limit / math.sqrt(f2)
        else:
            scale = 0.0
        fx *= scale
        fy *= scale
        fz *= scale
        if k_t > 0.0:
            sx = -(fx + gamma_t * vtx) / k_t
            sy = -(fy + gamma_t * vty) / k_t
            sz = -(fz + gamma_t * vtz) / k_t
        return fx, fy, fz, sx, sy, sz, True
    return fx, fy, fz, sx, sy, sz, False
