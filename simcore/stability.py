"""The largest time step at which the integrator stays stable on one damped linear contact.

Contract: ``verlet_growth(omega, c, dt)`` is the spectral radius of one step of the engine's velocity
Verlet (half kick, drift, the force at the new position and the half-step velocity, half kick:
``simcore.kernels.integration``) on the contact's equation x'' = -omega^2 x - c x' (omega^2 = k/m_r,
c = gamma/m_r); ``stable_step(omega, c)`` is the largest dt whose growth is at most 1. Undamped it is
the textbook 2/omega; a dashpot lowers it, because the kick takes the half-step velocity, so the damping is
integrated explicitly (c dt < 2 alone). ``settling_step_limit(scene)`` is the stable step of the stiffest,
lightest contacts while the packing settles (the damping times ``preparation.damping_factor``): two
particles of ``radius_min`` (m_r = m/2) and one on a wall (m_r = m), the normal spring and dashpot and the
rolling mode of the tangential ones (3.5 k_t, 3.5 gamma_t: ``simcore.scene.shortest_contact_time``).

Why the settling step has a limit of its own: settling has no shear, and nothing of it is kept but the
settled state, so its step needs stability, not the accuracy of a collision (``numerics.dt_max_fraction``
of t_c,min). With the default material and 10x damping the smallest pair's contact is overdamped
(damping ratio 1.4) and its integration grows above dt = 4.7e-5 s (omega dt = 0.65), well below the
undamped bound 2/omega = 1.4e-4 s: the damping, not the collision time, sets the settling step.
"""
from __future__ import annotations

import math

import numpy as np

#: the stable step is found to this relative precision
STEP_TOLERANCE = 1e-9


def verlet_growth(omega: float, c: float, dt: float) -> float:
    """Spectral radius of one velocity-Verlet step on x'' = -omega^2 x - c x' (state: x, v, the last force)."""
    h = 0.5 * dt
    step = np.empty((3, 3))
    for j, (x, v, a) in enumerate(np.eye(3)):
        v_half = v + h * a
        x_new = x + dt * v_half
        a_new = -omega * omega * x_new - c * v_half
        step[:, j] = (x_new, v_half + h * a_new, a_new)
    return float(np.max(np.abs(np.linalg.eigvals(step))))


def stable_step(omega: float, c: float) -> float:
    """The largest dt with verlet_growth(omega, c, dt) <= 1, s (inf for a contact with no spring and no dashpot)."""
    rate = max(omega, c)
    if rate <= 0:
        return math.inf
    lo, hi = 0.0, 4.0 / rate
    while hi - lo > STEP_TOLERANCE * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if verlet_growth(omega, c, mid) <= 1.0 + 1e-12 else (lo, mid)
    return lo


def settling_step_limit(scene) -> float:
    """The stable step of the settling's stiffest, lightest contacts (module docstring), s."""
    from simcore.spheres import sphere_mass

    mat, damping = scene.material, scene.preparation.damping_factor
    m = sphere_mass(mat.radius_min, mat.density)
    laws = [(mat.k_n, mat.gamma_n if scene.effects.normal_damping else 0.0)]
    if scene.effects.friction:
        laws.append((3.5 * mat.k_t, 3.5 * mat.gamma_t if scene.effects.tangential_damping else 0.0))
    return min(stable_step(math.sqrt(k / m_r), damping * gamma / m_r) for k, gamma in laws for m_r in (0.5 * m, m))
