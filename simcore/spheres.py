"""A particle is a sphere: its volume and mass, the one place they are computed (SI units).

Contract: ``sphere_volume(a)`` = 4/3 pi a^3 (m3), ``sphere_mass(a, rho)`` = rho 4/3 pi a^3 (kg), both
elementwise on arrays; ``mean_sphere_volume(a0, a1)`` = <4/3 pi a^3> for radii uniform in [a0, a1] (m3).
The products are written in one order, so that every caller gets the same bits for the same radius.
"""
from __future__ import annotations

import math


def sphere_volume(radius):
    """Volume of a sphere of radius ``radius`` (m, scalar or array), m3."""
    return 4.0 / 3.0 * math.pi * radius**3


def sphere_mass(radius, density: float):
    """Mass of a sphere of radius ``radius`` (m, scalar or array) and material density ``density`` (kg m-3), kg."""
    return density * 4.0 / 3.0 * math.pi * radius**3


def mean_sphere_volume(a0: float, a1: float) -> float:
    """<4/3 pi a^3> for radii uniform in [a0, a1] (m), m3: 4/3 pi (a1^4 - a0^4) / (4 (a1 - a0))."""
    if a1 == a0:
        return sphere_volume(a0)
    return 4.0 / 3.0 * math.pi * (a1**4 - a0**4) / (4.0 * (a1 - a0))
