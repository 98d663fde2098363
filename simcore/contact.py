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
    pull two separating particles together (no artificial cohesion). With any
    damping the unclamped force k_n delta + gamma_n delta_dot reaches zero while
    the particles still overlap (separating, delta_dot < 0), so the clamp always
    acts: the force ends at w t* = pi - atan(gamma_n w / (k_n - gamma_n b)) < pi
    (b = gamma_n / 2 m_r, w = sqrt(k_n / m_r - b^2)), the particles then fly
    apart freely, and the restitution is e = exp(-b t*) |cos(w t*) - (b/w) sin(w t*)|,
    not the textbook exp(-b t_c) of the unclamped oscillator. For the weak
    damping here the two differ by < 0.5 % (tests/simcore/test_contact_laws.py).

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
def coulomb_limit(fx, fy, fz, limit):
    """Coulomb's limit on a tangential force: |f_t| <= limit = mu f_n (N; paper section 2).

    A force above the limit is scaled down to it, keeping its direction. Returns (f_x, f_y, f_z,
    sliding), sliding True where the force was capped. The one spelling of the law: the step applies
    it in ``tangential_force``, the snapshot's stress to the force of a stored spring.
    """
    f2 = fx * fx + fy * fy + fz * fz
    if f2 > limit * limit:
        scale = limit / math.sqrt(f2) if f2 > 0.0 else 0.0
        return fx * scale, fy * scale, fz * scale, True
    return fx, fy, fz, False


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
    fx, fy, fz, sliding = coulomb_limit(fx, fy, fz, mu * f_n)
    if sliding and k_t > 0.0:
        sx = -(fx + gamma_t * vtx) / k_t
        sy = -(fy + gamma_t * vty) / k_t
        sz = -(fz + gamma_t * vtz) / k_t
    return fx, fy, fz, sx, sy, sz, sliding
