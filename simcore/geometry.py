"""Geometry of the cell: the periodic wedge and the walls, as pure jitted functions.

The cell axis is z; the wedge spans azimuth phi in [0, Theta). A point leaving
through phi = Theta re-enters at phi = 0 rotated by -Theta (and vice versa);
vectors attached to it (velocity, spin, tangential springs) rotate with it.
Walls: inner cylinder r = R_i (particles outside), outer cylinder r = R_o
(particles inside), bottom plane z = 0 split at R_s. Gravity points along -z.
"""
import math

import numpy as np
from numba import njit

#: gravitational acceleration, m s-2, along -z (the paper's value; the one definition in ringshear)
GRAVITY_ACCELERATION = 9.81


@njit(cache=True, inline="always")
def rotate_z(x, y, c, s):
    """Rotate the vector (x, y) about z by the angle whose cosine is c and sine is s."""
    return c * x - s * y, s * x + c * y


def rotated_about_z(vectors: np.ndarray, angle) -> np.ndarray:
    """A copy of vectors (n, 3) rotated about the z axis by angle (rad): one angle for all, or one per
    vector (an array of n angles); NumPy, for whole arrays."""
    if np.ndim(angle) == 0:
        c, s = math.cos(angle), math.sin(angle)
    else:
        c, s = np.cos(angle), np.sin(angle)
    out = np.array(vectors, dtype=float, copy=True)
    out[:, 0] = c * vectors[:, 0] - s * vectors[:, 1]
    out[:, 1] = s * vectors[:, 0] + c * vectors[:, 1]
    return out


def wedge_volume(R_i: float, R_o: float, H: float, theta: float) -> float:
    """Volume of the annular wedge R_i < r < R_o, 0 < z < H, opening theta, m3."""
    return 0.5 * theta * (R_o**2 - R_i**2) * H
