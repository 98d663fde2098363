"""Coarse-graining in a periodic ring wedge: a grid of toroidal cells and a kernel.

Contract: a *grid* is a set of toroidal cells in (r, z), each the part of a
torus inside the wedge, of volume V_k = Θ (r_hi² − r_lo²)/2 Δz = Θ r_k Δr Δz
(Θ the wedge angle in rad, r_k the mid radius). A *kernel* is a function
``weights_fn(r, z, radius=None) -> W`` (``radius`` the particles' radii, used only by
volume-weighted bins; points, e.g. branch quadrature points, pass none) returning a
sparse matrix (particle × cell) whose rows sum to 1 (to rounding, 1e-16) for every
particle inside the grid and to 0 outside it.
A field is Q_k = (1/V_k) Σ_p W_pk q_p, so every extensive quantity is
conserved on the grid: Σ_k V_k Q_k = Σ_p q_p (e.g. Σ ρ V = total mass).

Kernels (MercuryCG's "coordinates × kernel × fields", Weinhart et al. 2012):

* ``bins``  toroidal cells (Lätzel–Luding binning; the paper uses Δr ≈ 2.5 mm,
  Δz ≈ 2.8 mm), with one of two ``weighting`` (:data:`WEIGHTINGS`):
  'centre': Heaviside, W_pk = 1 for the cell holding the particle centre;
  'volume': W_pk = the fraction of particle p's sphere volume inside cell k
  (the paper's "weighted according to their vicinity", eq. (1) ν = Σ_p w_V^p V^p/V:
  the Lätzel–Luding volume weight), by the fixed quadrature of the ball
  :func:`ball_points` (K = 48 points of volume share 1/K, scaled by the radius and
  placed at the centre; each point's cylinder radius and height give its cell),
  renormalised over the points that fall in the grid. A particle whose centre lies
  outside the grid gets nothing; line quadrature points (no radius) are centre-binned.
  The ``gauss`` kernel has no weighting: it already spreads each centre over ~3 w.
* ``gauss`` Gaussian of width w in the (r, z) plane, exp(−d²/2w²), cut at
  d = 3w, evaluated at the cell centres and normalised per particle over the
  cells of the grid (discrete normalisation: exact conservation also at the
  walls and the free surface, where a continuous kernel would leak). Where
  the kernel fits inside the grid this equals the continuous density
  Σ m φ(r − r_p, z − z_p)/(Θ r), with ∫φ dr dz = 1, sampled at the cell centres.

Rotations to cylindrical components (r, φ, z) use each particle's azimuth.

Contact quantities can also be spread along their branch vectors (MercuryCG's
line integral, Weinhart et al. 2012):
σ_k V_k = Σ_c f_c ⊗ b_c ∫_0^1 W(x_i − s b_c)_k ds, evaluated by ``line_sums``
with the midpoint rule: n_q points s_q = (q + ½)/n_q along each branch, each
taking the share 1/n_q of the contact, weighted by the same normalised kernel
as the particles (so Σ_k V_k σ_k = Σ_c f_c ⊗ b_c for branches inside the grid).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit, prange

KERNELS = ("bins", "gauss")
WEIGHTINGS = ("centre", "volume")  # bins: whole particle at its centre's cell, or its volume fraction per cell
BALL_SHELLS, BALL_SHELL_POINTS = 4, 12  # quadrature of the unit ball: K = 48 points



@dataclass(frozen=True)
class Grid:
    """Toroidal cells: ``r_edges`` (nr+1), ``z_edges`` (nz+1) in m, ``wedge`` in rad."""

    r_edges: np.ndarray
    z_edges: np.ndarray
    wedge: float

    @property
    def r(self) -> np.ndarray:
        return 0.5 * (self.r_edges[1:] + self.r_edges[:-1])

    @property
    def z(self) -> np.ndarray:
        return 0.5 * (self.z_edges[1:] + self.z_edges[:-1])

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.r_edges) - 1, len(self.z_edges) - 1)

    @property
    def n_cells(self) -> int:
        return self.shape[0] * self.shape[1]

    @property
    def dr(self) -> float:
        return float(self.r_edges[1] - self.r_edges[0])

    @property
    def dz(self) -> float:
        return float(self.z_edges[1] - self.z_edges[0])

    @property
    def volume(self) -> np.ndarray:
        """V_k = Θ (r_hi² − r_lo²)/2 Δz, shape (nr, nz), m3."""
        ring = 0.5 * self.wedge * (self.r_edges[1:] ** 2 - self.r_edges[:-1] ** 2)
        return ring[:, None] * np.diff(self.z_edges)[None, :]


def make_grid(r_min: float, r_max: float, dr: float, z_min: float, z_max: float, dz: float,
              wedge: float) -> Grid:
    """Grid over [r_min, r_max] × [z_min, z_min + n_z dz].

    The radial spacing is adjusted to fit the walls exactly (n_r = round((r_max − r_min)/dr));
    the vertical spacing is kept and the top edge is the first multiple of dz at or above z_max.
    """
    for name, value in (("dr", dr), ("dz", dz), ("wedge", wedge)):
        if not (value > 0 and math.isfinite(value)):
            raise ValueError(f"grid: {name} = {value!r}, must be finite and > 0")
    if not r_max > r_min >= 0:
        raise ValueError(f"grid: need 0 <= r_min < r_max, got r_min={r_min!r}, r_max={r_max!r}")
    if not z_max > z_min:
        raise ValueError(f"grid: need z_min < z_max, got z_min={z_min!r}, z_max={z_max!r}")
    n_r = max(1, int(round((r_max - r_min) / dr)))
    n_z = max(1, int(math.ceil((z_max - z_min) / dz - 1e-9)))
    return Grid(np.linspace(r_min, r_max, n_r + 1), z_min + dz * np.arange(n_z + 1), float(wedge))


def _cell_index(edges: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Index of the cell holding x (the last edge belongs to the last cell); -1 / n outside."""
    i = np.searchsorted(edges, x, side="right") - 1
    n = len(edges) - 1
    i[x == edges[-1]] = n - 1
    return i


def ball_points(n_shells: int = BALL_SHELLS, per_shell: int = BALL_SHELL_POINTS) -> np.ndarray:
    """(K, 3) points of the unit ball, each standing for the volume share 1/K, K = n_shells · per_shell.

    Shell-by-shell design: ``n_shells`` shells of equal volume, ``per_shell`` points on the sphere of
    each shell's volume-median radius ((i + ½)/n_shells)^(1/3), spread by the golden-angle spiral
    (heights 1 − (2j + 1)/m: equal-area bands), shell i turned by i rad. Then each coordinate is
    replaced by the ball's marginal quantile of its rank: sorted by x, the k-th point gets
    x = F⁻¹((k + ½)/K), F(x) = (2 + 3x − x³)/4 the fraction of the ball below x, i.e.
    x = 2 sin(arcsin(2u − 1)/3) (likewise y and z).
    Why: the cell edges are planes z = const and (r ≫ a) nearly planes x = const, so a cell receives
    the fraction of points beyond a plane; with quantile marginals that fraction is within 1/(2K)
    (1.04 % for K = 48) of the exact cap fraction for every cut in r or z, the best K equal shares
    can do. A cubic lattice clipped to the ball projects onto the axes in a few layers and jumps by
    a whole layer (15–19 % error for K = 32–88); the spiral shells alone are within 3–5 %.
    Corners (two cuts) are within ~4 % of the exact quadrant fraction.
    """
    k_tot = n_shells * per_shell
    golden = math.pi * (3.0 - math.sqrt(5.0))
    pts = []
    for i in range(n_shells):
        rho = ((i + 0.5) / n_shells) ** (1.0 / 3.0)
        j = np.arange(per_shell)
        h = 1.0 - (2.0 * j + 1.0) / per_shell
        s, ang = np.sqrt(1.0 - h * h), golden * j + float(i)
        pts.append(rho * np.stack([s * np.cos(ang), s * np.sin(ang), h], axis=1))
    raw = np.concatenate(pts)
    u = (np.arange(k_tot) + 0.5) / k_tot
    quantile = 2.0 * np.sin(np.arcsin(2.0 * u - 1.0) / 3.0)
    out = np.empty_like(raw)
    for ax in range(3):
        out[np.argsort(raw[:, ax], kind="stable"), ax] = quantile
    return out


BALL = ball_points()


def make_bin_kernel(grid: Grid, weighting: str = "volume", ball: np.ndarray | None = None):
    """Toroidal bins: ``weights_fn(r, z, radius=None) -> csr (particle × cell)``.

    ``weighting`` 'centre': the whole particle in the cell of its centre; 'volume': its volume
    fraction per cell by the quadrature ``ball`` (default :data:`BALL`), renormalised over the
    points inside the grid (rows sum to exactly 1). Without ``radius`` (points) both are 'centre'.
    """
    if weighting not in WEIGHTINGS:
        raise ValueError(f"bins kernel: weighting = {weighting!r}, allowed: {WEIGHTINGS}")
    nr, nz = grid.shape
    ball = np.ascontiguousarray(BALL if ball is None else ball, dtype=np.float64)
    k_pts = ball.shape[0]

    def weights_fn(r: np.ndarray, z: np.ndarray, radius: np.ndarray | None = None) -> sp.csr_matrix:
        ir, iz = _cell_index(grid.r_edges, r), _cell_index(grid.z_edges, z)
        inside = (ir >= 0) & (ir < nr) & (iz >= 0) & (iz < nz)
        cell = np.where(inside, ir * nz + iz, 0)
        n = len(r)
        if weighting == "centre" or radius is None:
            return sp.csr_matrix((inside.astype(np.float64), cell, np.arange(n + 1)), shape=(n, grid.n_cells))
        rad = np.ascontiguousarray(np.broadcast_to(radius, (n,)), dtype=np.float64)
        w, c, count = _volume_weights(np.ascontiguousarray(r, dtype=np.float64),
                                      np.ascontiguousarray(z, dtype=np.float64), rad, inside,
                                      cell.astype(np.int64), grid.r_edges, grid.z_edges, ball)
        keep = np.arange(k_pts)[None, :] < count[:, None]
        indptr = np.zeros(n + 1, np.int64)
        np.cumsum(count, out=indptr[1:])
        return sp.csr_matrix((w[keep], c[keep], indptr), shape=(n, grid.n_cells))

    return weights_fn


@njit(cache=True)
def _edge_index(edges, x):
    """Cell of x on sorted ``edges`` (uniform or not; the last edge belongs to the last cell), -1 outside."""
    n = edges.shape[0] - 1
    if x < edges[0] or x > edges[n]:
        return -1
    i = int((x - edges[0]) / (edges[n] - edges[0]) * n)
    i = min(max(i, 0), n - 1)
    while i > 0 and x < edges[i]:
        i -= 1
    while i < n - 1 and x >= edges[i + 1]:
        i += 1
    return i


@njit(cache=True, parallel=True)
def _volume_weights(r, z, radius, inside, own, r_edges, z_edges, ball):
    """Per particle p, up to K (cell, weight) slots: the share of its quadrature points in each cell.

    Point k of particle p sits at (r_p + a u_k,x, a u_k,y, z_p + a u_k,z) in the particle's (e_r, e_φ,
    e_z) frame; its cell is that of its cylinder radius sqrt((r_p + a u_x)² + (a u_y)²) and height.
    Shares are divided by the number of points inside the grid; a particle whose centre is outside
    gets count 0, one with no point inside (never for a ≥ 0 and centre inside) its own cell.
    """
    n, k_pts = r.shape[0], ball.shape[0]
    nz = z_edges.shape[0] - 1
    w = np.zeros((n, k_pts))
    c = np.zeros((n, k_pts), np.int64)
    count = np.zeros(n, np.int64)
    for p in prange(n):
        if not inside[p]:
            continue
        a, m, n_in = radius[p], 0, 0
        for k in range(k_pts):
            xr = r[p] + a * ball[k, 0]
            yt = a * ball[k, 1]
            ir = _edge_index(r_edges, math.sqrt(xr * xr + yt * yt))
            iz = _edge_index(z_edges, z[p] + a * ball[k, 2])
            if ir < 0 or iz < 0:
                continue
            cell = ir * nz + iz
            n_in += 1
            j = 0
            while j < m and c[p, j] != cell:
                j += 1
            if j == m:
                c[p, m] = cell
                m += 1
            w[p, j] += 1.0
        if n_in == 0:
            c[p, 0], w[p, 0], m, n_in = own[p], 1.0, 1, 1
        inv = 1.0 / n_in
        for j in range(m):
            w[p, j] *= inv
        count[p] = m
    return w, c, count


def make_gauss_kernel(grid: Grid, width: float, cutoff: float = 3.0):
    """Gaussian kernel of width ``width`` (m) in (r, z), cut at ``cutoff``·width, normalised per particle."""
    if not (width > 0 and math.isfinite(width)):
        raise ValueError(f"gauss kernel: width = {width!r} m, must be finite and > 0")
    nr, nz = grid.shape
    mr, mz = int(math.ceil(cutoff * width / grid.dr)), int(math.ceil(cutoff * width / grid.dz))
    off_r, off_z = np.meshgrid(np.arange(-mr, mr + 1), np.arange(-mz, mz + 1), indexing="ij")
    off_r, off_z = off_r.ravel().astype(np.int64), off_z.ravel().astype(np.int64)
    centre = int(np.flatnonzero((off_r == 0) & (off_z == 0))[0])
    n_st = off_r.size
    rc, zc, cut2 = grid.r, grid.z, (cutoff * width) ** 2

    def weights_fn(r: np.ndarray, z: np.ndarray, radius: np.ndarray | None = None) -> sp.csr_matrix:
        """Kernel of the centres; ``radius`` is accepted and not used (the Gaussian already spreads)."""
        r, z = np.ascontiguousarray(r, dtype=np.float64), np.ascontiguousarray(z, dtype=np.float64)
        ir0, iz0 = _cell_index(grid.r_edges, r), _cell_index(grid.z_edges, z)
        w, cell = _gauss_stencil(r, z, ir0.astype(np.int64), iz0.astype(np.int64), rc, zc, nr, nz, off_r, off_z,
                                 centre, 0.5 / width ** 2, cut2)
        n = len(r)
        return sp.csr_matrix((w.ravel(), cell.ravel(), np.arange(0, n * n_st + 1, n_st)),
                             shape=(n, grid.n_cells))

    return weights_fn


@njit(cache=True)
def _gauss_stencil(r, z, ir0, iz0, rc, zc, nr, nz, off_r, off_z, centre, half_inv_w2, cut2):
    """Per particle p and stencil entry k: the normalised weight w[p, k] of cell cell[p, k].

    exp(−d²/2w²) to the cell centres within the cut (0 outside the grid or beyond the cut), divided by
    the particle's sum; a particle whose kernel reaches no cell centre (width << cell) gets its own
    cell; a particle outside the grid gets nothing.
    """
    n, n_st = r.shape[0], off_r.shape[0]
    w = np.zeros((n, n_st))
    cell = np.zeros((n, n_st), np.int64)
    for p in range(n):
        if ir0[p] < 0 or ir0[p] >= nr or iz0[p] < 0 or iz0[p] >= nz:
            continue
        total = 0.0
        for k in range(n_st):
            ir, iz = ir0[p] + off_r[k], iz0[p] + off_z[k]
            if ir < 0 or ir >= nr or iz < 0 or iz >= nz:
                continue
            cell[p, k] = ir * nz + iz
            d2 = (rc[ir] - r[p]) ** 2 + (zc[iz] - z[p]) ** 2
            if d2 <= cut2:
                w[p, k] = math.exp(-half_inv_w2 * d2)
                total += w[p, k]
        if total <= 0.0:  # kernel narrower than the cell: fall back to the own cell
            w[p, centre] = 1.0
            total = 1.0
        for k in range(n_st):
            w[p, k] /= total
    return w, cell


def make_kernel(grid: Grid, method: str, width: float | None = None, weighting: str = "volume"):
    """The kernel ``method`` ('bins' or 'gauss') on ``grid``; ``weighting`` (bins only) 'centre' or 'volume'."""
    if method == "bins":
        return make_bin_kernel(grid, weighting)
    if method == "gauss":
        if width is None:
            raise ValueError("gauss kernel: width (m) is required")
        return make_gauss_kernel(grid, width)
    raise ValueError(f"kernel method = {method!r}, allowed: {KERNELS}")


def line_sums(weights_fn, n_cells: int, origin: np.ndarray, branch: np.ndarray, moment_sym6: np.ndarray,
              n_points: int) -> np.ndarray:
    """Σ_c M_c ∫_0^1 W(x_c − s b_c) ds per cell, (n_cells, 6), midpoint rule with ``n_points`` points.

    ``origin`` x_c (n_c, 3) and ``branch`` b_c (n_c, 3) in m: the segment runs from x_c (s = 0) to
    x_c − b_c (s = 1). ``moment_sym6`` (n_c, 6) Cartesian (xx yy zz xy xz yz) tensors M_c = f_c ⊗ b_c;
    each quadrature point's share M_c/n_q is rotated to cylindrical components with the azimuth of
    that point (the local e_r, e_φ) before it is summed into the cells of ``weights_fn``.
    """
    if n_points < 1:
        raise ValueError(f"line_sums: n_points = {n_points!r}, must be >= 1")
    out = np.zeros((n_cells, 6))
    if origin.shape[0] == 0:
        return out
    share = moment_sym6 / n_points
    for q in range(n_points):
        s = (q + 0.5) / n_points
        pt = origin - s * branch
        phi = np.arctan2(pt[:, 1], pt[:, 0])
        weights = weights_fn(np.hypot(pt[:, 0], pt[:, 1]), pt[:, 2])
        out += weights.T @ cylindrical_sym6(share, phi)
    return out


# --- rotations to cylindrical components ---------------------------------------------------

def cylindrical_vectors(vec: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """(…, 3) Cartesian vectors -> (v_r, v_phi, v_z) at azimuth phi."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([c * vec[:, 0] + s * vec[:, 1], -s * vec[:, 0] + c * vec[:, 1], vec[:, 2]], axis=1)


def cylindrical_sym6(t: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Symmetric tensors (xx yy zz xy xz yz) -> (rr phiphi zz rphi rz zphi): R T Rᵀ, R rows e_r, e_phi, e_z."""
    c, s = np.cos(phi), np.sin(phi)
    xx, yy, zz, xy, xz, yz = (t[:, i] for i in range(6))
    return np.stack([c * c * xx + 2 * c * s * xy + s * s * yy,
                     s * s * xx - 2 * c * s * xy + c * c * yy,
                     zz,
                     c * s * (yy - xx) + (c * c - s * s) * xy,
                     c * xz + s * yz,
                     -s * xz + c * yz], axis=1)


def cylindrical_tens9(t: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """General tensors (row-major xx xy xz yx yy yz zx zy zz) -> cylindrical, in the order of
    analysis.schema.TENS9_NAMES."""
    c, s = np.cos(phi), np.sin(phi)
    rot = np.zeros((len(phi), 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, s, -s, c, 1.0
    full = t.reshape(-1, 3, 3)
    return (rot @ full @ rot.transpose(0, 2, 1)).reshape(-1, 9)


def cartesian_from_cylindrical(t_cyl: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Inverse rotation of (N, 3, 3) cylindrical tensors to Cartesian (used by the synthetic data)."""
    c, s = np.cos(phi), np.sin(phi)
    rot = np.zeros((len(phi), 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = c, s, -s, c, 1.0
    return rot.transpose(0, 2, 1) @ t_cyl @ rot
