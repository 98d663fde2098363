"""Geometry of the cell: the periodic wedge and the walls, as pure jitted functions.

The cell axis is z; the wedge spans azimuth phi in [0, Theta). A point leaving
through phi = Theta re-enters at phi = 0 rotated by -Theta (and vice versa);
vectors attached to it (velocity, spin, tangential springs) rotate with it.
Walls: inner cylinder r = R_i (particles outside), outer cylinder r = R_o
(particles inside), bottom plane z = 0 split at R_s.
"""
import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def rotate_z(x, y, c, s):
    """Rotate the vector (x, y) about z by the angle whose cosine is c and sine is s."""
    return c * x - s * y, s * x + c * y


@njit(cache=True)
def wrap_turns(x, y, theta):
    """Number of wedge angles k such that rotating (x, y) by -k theta brings phi into [0, theta)."""
    phi = math.atan2(y, x)
    if phi < 0.0:
        phi += 2.0 * math.pi
    k = int(math.floor(phi / theta))
    # points at phi slightly below 2 pi belong to the last wedge copy: k = -1 is nearer
    n_wedges = int(round(2.0 * math.pi / theta))
    if k >= n_wedges:
        k = n_wedges - 1
    if k > n_wedges // 2:
        k -= n_wedges
    return k


def rotated_about_z(vectors: np.ndarray, angle: float) -> np.ndarray:
    """A copy of vectors (n, 3) rotated about the z axis by angle (rad); NumPy, for whole arrays."""
    c, s = math.cos(angle), math.sin(angle)
    out = np.array(vectors, dtype=float, copy=True)
    out[:, 0] = c * vectors[:, 0] - s * vectors[:, 1]
    out[:, 1] = s * vectors[:, 0] + c * vectors[:, 1]
    return out


def wedge_volume(R_i: float, R_o: float, H: float, theta: float) -> float:
    """Volume of the annular wedge R_i < r < R_o, 0 < z < H, opening theta, m3."""
    return 0.5 * theta * (R_o**2 - R_i**2) * H
