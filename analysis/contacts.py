"""Normal contacts of a snapshot, rebuilt from positions and radii alone.

Contract: ``rebuild_contacts(pos, radius, glued, geometry, k_n)`` returns a
:class:`ContactSet` with every contact of the linear normal spring that the
engine's ``measure()`` sees (``simcore/kernels/measurement.py``), found again from
the centres and radii: a contact exists where the overlap δ = a_i + a_j − d > 0,
and its normal elastic force is f_n = k_n δ (the engine's snapshot force; the
damping part is not in a snapshot's moments either). Tangential springs are
history, not geometry: they cannot be rebuilt, so a ContactSet is normal-only.

What counts as a contact (as in the engine):
* particle pairs with at least one mobile partner (glued == 0); pairs of two
  glued particles are rigid parts of the walls and are left out;
* pairs across the periodic seam of the wedge: the partner's image rotated by
  +Θ about z (the wedge spans φ in [0, Θ); see ``simcore/geometry.py``). Only
  particles within 2 a_max of the φ = 0 plane are imaged, so every seam pair
  appears once. A full ring (Θ = 2π) has no seam;
* mobile particles against the smooth walls: inner cylinder r = R_i, outer
  cylinder r = R_o, bottom z = 0 (gap g = r − R_i, R_o − r, z; contact if g < a).

Each contact c carries its ``origin`` x_i (a particle centre), its branch
vector b_c (m) and f_n (N). For a pair b = x_i − x_j' (centre to centre, x_j'
the partner or its image, so |b| = d = a_i + a_j − δ); for a wall b = g u from
the wall contact point to the centre (u the wall normal pointing into the
cell). The contact's stress moment (compressive positive) is
f_n |b| n ⊗ n with n = b/|b|: MercuryCG's f_c ⊗ b_c. The engine's per-particle
moments use l = a n instead (a_i + a_j per pair, a per wall), larger by δ/d.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from simcore.geometry import rotated_about_z

WALL_NONE, WALL_INNER, WALL_OUTER, WALL_BOTTOM = -1, 0, 1, 2


@dataclass(frozen=True)
class ContactGeometry:
    """The walls and the seam: radii in m, wedge angle in rad (2π: a full ring without seam)."""

    R_i: float
    R_o: float
    wedge: float

    @property
    def periodic(self) -> bool:
        return round(2.0 * math.pi / self.wedge) > 1

    @classmethod
    def from_scene(cls, scene: dict) -> "ContactGeometry":
        g = scene["geometry"]
        return cls(float(g["R_i"]), float(g["R_o"]), math.radians(float(g["wedge_angle_deg"])))


@dataclass(frozen=True)
class ContactSet:
    """Contacts of one snapshot: arrays of length n_c (see the module docstring)."""

    i: np.ndarray        # particle index of the origin (int)
    j: np.ndarray        # partner index, -1 for a wall contact (int)
    wall: np.ndarray     # WALL_* code, WALL_NONE for pairs (int)
    origin: np.ndarray   # (n_c, 3) x_i, m
    branch: np.ndarray   # (n_c, 3) b: from the partner (or wall contact point) to x_i, m
    f_n: np.ndarray      # (n_c,) normal elastic force k_n δ, N

    @property
    def n(self) -> int:
        return int(self.i.size)

    @property
    def normal(self) -> np.ndarray:
        """n = b/|b| (unit, from the partner to i)."""
        return self.branch / np.linalg.norm(self.branch, axis=1)[:, None]

    def moment_sym6(self) -> np.ndarray:
        """f_n |b| n ⊗ n = f_n b ⊗ b/|b| per contact, Cartesian (xx yy zz xy xz yz), N m."""
        b = self.branch
        length = np.linalg.norm(b, axis=1)
        scale = np.where(length > 0, self.f_n / np.where(length > 0, length, 1.0), 0.0)
        return scale[:, None] * np.stack([b[:, 0] * b[:, 0], b[:, 1] * b[:, 1], b[:, 2] * b[:, 2],
                                          b[:, 0] * b[:, 1], b[:, 0] * b[:, 2], b[:, 1] * b[:, 2]], axis=1)

    def counts(self, n_particles: int) -> tuple[np.ndarray, np.ndarray]:
        """(contacts with particles, contacts with walls) per particle: the snapshot's contact counts."""
        pair = self.wall == WALL_NONE
        cp = np.bincount(self.i[pair], minlength=n_particles) + np.bincount(self.j[pair], minlength=n_particles)
        cw = np.bincount(self.i[~pair], minlength=n_particles)
        return cp, cw


def rebuild_contacts(pos: np.ndarray, radius: np.ndarray, glued: np.ndarray, geometry: ContactGeometry,
                     k_n: float) -> ContactSet:
    """All normal contacts of one snapshot (positions (N, 3) m, radii (N,) m, glued groups (N,))."""
    pos = np.asarray(pos, dtype=float)
    radius = np.asarray(radius, dtype=float)
    mobile = np.asarray(glued) == 0
    n = pos.shape[0]
    if radius.shape != (n,) or mobile.shape != (n,):
        raise ValueError(f"rebuild_contacts: pos {pos.shape}, radius {radius.shape} and glued "
                         f"{mobile.shape} disagree")
    if not (k_n > 0 and math.isfinite(k_n)):
        raise ValueError(f"rebuild_contacts: k_n = {k_n!r} N/m, must be finite and > 0")
    cut = 2.0 * float(radius.max()) if n else 0.0
    # images of the particles next to the phi = 0 plane, rotated by +Theta to sit beside phi = Theta
    if geometry.periodic and n:
        near = np.flatnonzero((pos[:, 0] > 0.0) & (pos[:, 1] < cut))
        points = np.concatenate([pos, rotated_about_z(pos[near], geometry.wedge)])
        owner = np.concatenate([np.arange(n), near])
    else:
        points, owner = pos, np.arange(n)
    if n:
        pairs = cKDTree(points).query_pairs(cut, output_type="ndarray")
    else:
        pairs = np.zeros((0, 2), dtype=np.int64)
    a, b = pairs[:, 0], pairs[:, 1]  # a < b, so a is always an original particle
    keep = (a < n)
    a, b = a[keep], b[keep]
    ja = owner[b]
    keep = (mobile[a] | mobile[ja]) & (a != ja)
    a, b, ja = a[keep], b[keep], ja[keep]
    branch = pos[a] - points[b]
    d = np.linalg.norm(branch, axis=1)
    delta = radius[a] + radius[ja] - d
    touch = (delta > 0.0) & (d > 0.0)
    a, ja, branch, delta = a[touch], ja[touch], branch[touch], delta[touch]

    # smooth walls, mobile particles only
    idx = np.flatnonzero(mobile)
    x, y, z = pos[idx, 0], pos[idx, 1], pos[idx, 2]
    r = np.hypot(x, y)
    r_safe = np.where(r > 0, r, 1.0)
    ai = radius[idx]
    w_i, w_j, w_code, w_branch, w_delta = [], [], [], [], []
    for code, gap, ux, uy, uz in ((WALL_INNER, r - geometry.R_i, x / r_safe, y / r_safe, 0.0 * z),
                                  (WALL_OUTER, geometry.R_o - r, -x / r_safe, -y / r_safe, 0.0 * z),
                                  (WALL_BOTTOM, z, 0.0 * z, 0.0 * z, 1.0 + 0.0 * z)):
        hit = gap < ai
        w_i.append(idx[hit])
        w_code.append(np.full(int(hit.sum()), code))
        # a centre already past the wall (g <= 0) has a zero branch: no moment, as |b| -> 0
        w_branch.append(np.maximum(gap[hit], 0.0)[:, None] * np.stack([ux[hit], uy[hit], uz[hit]], axis=1))
        w_delta.append(ai[hit] - gap[hit])
    wi = np.concatenate(w_i)
    w_j = np.full(wi.size, -1)
    return ContactSet(
        i=np.concatenate([a, wi]).astype(np.int64),
        j=np.concatenate([ja, w_j]).astype(np.int64),
        wall=np.concatenate([np.full(a.size, WALL_NONE), np.concatenate(w_code)]).astype(np.int64),
        origin=pos[np.concatenate([a, wi]).astype(np.int64)],
        branch=np.concatenate([branch, np.concatenate(w_branch)]).reshape(-1, 3),
        f_n=k_n * np.concatenate([delta, np.concatenate(w_delta)]),
    )
