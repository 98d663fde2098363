"""Azimuthal displacement of particles in the periodic wedge, from a series of snapshots.

Contract: ``azimuth_change(positions, wedge)`` is the change of the azimuth phi (rad) of every
particle from the first to the last of consecutive snapshots (``positions``: (k >= 2, n, 3), Cartesian,
axis z), the sum of the increments between neighbouring snapshots, each wrapped across the wedge's
periodic seam into [-wedge/2, wedge/2). ``displacement_rate(positions, times, wedge, at)`` is
r dphi/dt (m s-1) over those snapshots, r taken at snapshot index ``at``.

Why a sum: positions are stored inside the wedge, so a particle that crosses the seam re-enters
on the other side and one difference can only be unwrapped modulo the wedge angle. A single
difference over several snapshots aliases as soon as a particle turns by more than half the
wedge between its ends (at the outer wall: Omega_o dt > wedge/2); the sum is exact as long as no
particle turns by half the wedge between two NEIGHBOURING snapshots.
"""
from __future__ import annotations

import numpy as np


def azimuth_change(positions, wedge: float) -> np.ndarray:
    """phi(last) - phi(first) (rad) per particle, summed over the unwrapped increments (module docstring)."""
    pos = np.asarray(positions, dtype=float)
    if pos.ndim != 3 or pos.shape[0] < 2 or pos.shape[2] != 3:
        raise ValueError(f"positions: shape {pos.shape}; allowed: (k >= 2 snapshots, particles, 3)")
    phi = np.arctan2(pos[..., 1], pos[..., 0])
    steps = np.mod(np.diff(phi, axis=0) + wedge / 2, wedge) - wedge / 2
    return steps.sum(axis=0)


def displacement_rate(positions, times, wedge: float, at: int = -1) -> np.ndarray:
    """r dphi/dt (m s-1) from the first to the last of consecutive snapshots; r of snapshot ``at``."""
    pos = np.asarray(positions, dtype=float)
    t = np.asarray(times, dtype=float)
    if t.shape != (pos.shape[0],):
        raise ValueError(f"times: shape {t.shape}; allowed: ({pos.shape[0]},), one per snapshot of positions")
    r = np.hypot(pos[at, :, 0], pos[at, :, 1])
    return r * azimuth_change(pos, wedge) / float(t[-1] - t[0])
