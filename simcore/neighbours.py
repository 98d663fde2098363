"""Neighbour search: a cell grid and a half Verlet list with periodic-seam images.

Contract: ``build_verlet(pos, radius, n_mobile, skin, theta, periodic)`` returns
CSR rows ``(start, nbr, shift)``: for every particle i the partners j > i with
|x_i - R(shift_j theta) x_j| < a_i + a_j + skin, where ``shift`` in {-1, 0, +1}
says by how many wedge angles j's image is rotated to sit next to i. Pairs of
two glued particles (indices >= n_mobile) are left out. Rows are sorted by j.
Cost O(N): cells are as wide as the largest possible cut-off 2 a_max + skin (divided by REACH), so any
size ratio is handled, and each pair is found once, from the earlier of its two cells, which searches
the cells ahead of it: half of the (2 REACH + 1)^3 around it (measured: 2.3-2.5x faster than every
particle searching all 27 for partners j > i, 36 881 and 5 563 particles).

``transfer_history`` carries the tangential springs of pairs (i, j, shift) that
persist from the old list to the new one (rotating the owner's frame if it was wrapped);
``remap_half_list`` renames the particles of a list (the memory reordering of simcore.simulator).
"""
import math

import numpy as np
from numba import njit, prange

from simcore.geometry import rotate_z

#: cells are 1/REACH of the largest cut-off wide and a search visits REACH cells each way; measured
#: (5 563 particles, one rebuild): 1 -> 4.6 ms, 2 (5^3 half-size cells, 42 % fewer candidates) -> 6.2 ms
REACH = 1
#: partners a row of the search buffer holds before a rebuild searches again with wider rows (the half list
#: has 6-15 per particle in a settled packing of radii 0.5-1.5 mm, skin 0.3 a_max)
ROW_CAPACITY = 48


@njit(cache=True)
def _cell_of(x, y, z, lo, inv_cell, dims):
    cx = int((x - lo[0]) * inv_cell)
    cy = int((y - lo[1]) * inv_cell)
    cz = int((z - lo[2]) * inv_cell)
    cx = min(max(cx, 0), dims[0] - 1)
    cy = min(max(cy, 0), dims[1] - 1)
    cz = min(max(cz, 0), dims[2] - 1)
    return cx, cy, cz


@njit(cache=True)
def build_cells(pos, lo, cell, dims):
    """Counting sort of particles into cells: (cell_start[ncell+1], cell_particles[N])."""
    n = pos.shape[0]
    ncell = dims[0] * dims[1] * dims[2]
    inv = 1.0 / cell
    counts = np.zeros(ncell + 1, np.int64)
    cid = np.empty(n, np.int64)
    for i in range(n):
        cx, cy, cz = _cell_of(pos[i, 0], pos[i, 1], pos[i, 2], lo, inv, dims)
        c = (cz * dims[1] + cy) * dims[0] + cx
        cid[i] = c
        counts[c + 1] += 1
    for c in range(ncell):
        counts[c + 1] += counts[c]
    fill = counts[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cid[i]
        order[fill[c]] = i
        fill[c] += 1
    return counts, order


@njit(cache=True, inline="always")
def _scan(x, y, z, ai, i, glued_i, cell_pos, corder, n_mobile, skin, q_lo, q_hi, out, k):
    """The partners of the point (x, y, z) of radius ai among cell-order slots q_lo..q_hi - 1 (one run of
    contiguous cells), skipping particle i itself (i >= 0) and, for a glued i (glued_i), the glued particles; written to
    out[k:] as far as it reaches. Returns k + how many were found."""
    screen = i >= 0 or glued_i   # (i < 0: no self to skip) the partner's index is read only when needed
    for q in range(q_lo, q_hi):
        if screen:
            j = corder[q]
            if j == i or (glued_i and j >= n_mobile):
                continue
        ddx = x - cell_pos[q, 0]
        ddy = y - cell_pos[q, 1]
        ddz = z - cell_pos[q, 2]
        rc = ai + cell_pos[q, 3] + skin
        if ddx * ddx + ddy * ddy + ddz * ddz < rc * rc:
            if k < out.shape[0]:
                out[k] = corder[q]
            k += 1
    return k


@njit(cache=True)
def _visit(x, y, z, ai, i, cell_pos, n_mobile, skin, lo, cell, dims, cstart, corder, out, k0):
    """Find the partners of the point (x, y, z) of radius ai (an image of particle i) in the (2 REACH + 1)^3
    cells around it; write the first of them to out[k0:] (as many as fit)
    and return k0 + how many there are.

    cell_pos[q] = (x, y, z, radius) of particle corder[q]: the particles in cell order, so each row of
    three neighbouring cells along x is one contiguous run of memory.
    """
    inv = 1.0 / cell
    cx, cy, cz = _cell_of(x, y, z, lo, inv, dims)
    x_lo, x_hi = max(cx - REACH, 0), min(cx + REACH, dims[0] - 1)
    k = k0
    for dz in range(-REACH, REACH + 1):
        zz = cz + dz
        if zz < 0 or zz >= dims[2]:
            continue
        for dy in range(-REACH, REACH + 1):
            yy = cy + dy
            if yy < 0 or yy >= dims[1]:
                continue
            row = (zz * dims[1] + yy) * dims[0]
            k = _scan(x, y, z, ai, i, i >= n_mobile, cell_pos, corder, n_mobile, skin,
                      cstart[row + x_lo], cstart[row + x_hi + 1], out, k)
    return k


@njit(cache=True)
def _visit_forward(p, cell_pos, n_mobile, skin, lo, cell, dims, cstart, corder, out):
    """Partners of the particle in cell-order slot p among the particles after it in the search order: the
    rest of its own cell and the cells ahead of it (x fastest, then y, then z), so that every pair in
    neighbouring cells is found once, from the earlier of its two cells. Writes the partners' indices to out
    (as many as fit) and returns how many there are."""
    x, y, z, ai = cell_pos[p, 0], cell_pos[p, 1], cell_pos[p, 2], cell_pos[p, 3]
    glued_i = corder[p] >= n_mobile
    cx, cy, cz = _cell_of(x, y, z, lo, 1.0 / cell, dims)
    x_lo, x_hi = max(cx - REACH, 0), min(cx + REACH, dims[0] - 1)
    k = 0
    for zz in range(cz, min(cz + REACH, dims[2] - 1) + 1):
        for yy in range(max(cy - REACH, 0), min(cy + REACH, dims[1] - 1) + 1):
            row = (zz * dims[1] + yy) * dims[0]
            if zz == cz and yy < cy:
                continue
            if zz == cz and yy == cy:   # this row: after p, up to REACH cells ahead along x
                q_lo, q_hi = p + 1, cstart[row + x_hi + 1]
            else:
                q_lo, q_hi = cstart[row + x_lo], cstart[row + x_hi + 1]
            k = _scan(x, y, z, ai, -1, glued_i, cell_pos, corder, n_mobile, skin, q_lo, q_hi, out, k)
    return k


@njit(cache=True)
def _seam_pairs(pos, radius, cell_pos, n_mobile, skin, lo, cell, dims, cstart, corder, theta, a_max):
    """Pairs across the seam: images of particles near phi = 0, rotated by +theta."""
    n = pos.shape[0]
    c, s = math.cos(theta), math.sin(theta)
    reach = 2.0 * a_max + skin
    cap = 16
    pi_ = np.empty(cap, np.int64)
    pj = np.empty(cap, np.int64)
    m = 0
    buf = np.empty(ROW_CAPACITY, np.int32)
    for i in range(n):
        # distance from the half-plane phi = 0 (x > 0) is y for phi in [0, pi)
        if pos[i, 1] >= reach or pos[i, 0] <= 0.0:
            continue
        x, y = rotate_z(pos[i, 0], pos[i, 1], c, s)
        z = pos[i, 2]
        cnt = _visit(x, y, z, radius[i], i, cell_pos, n_mobile, skin, lo, cell, dims, cstart, corder,
                     buf, 0)
        if cnt > buf.shape[0]:   # more partners than the buffer holds: search again with a wider one
            buf = np.empty(2 * cnt, np.int32)
            _visit(x, y, z, radius[i], i, cell_pos, n_mobile, skin, lo, cell, dims, cstart, corder,
                   buf, 0)
        for q in range(cnt):
            if m >= cap:
                cap *= 2
                pi_ = np.concatenate((pi_, np.empty(cap - pi_.shape[0], np.int64)))
                pj = np.concatenate((pj, np.empty(cap - pj.shape[0], np.int64)))
            pi_[m] = i  # image of i (rotated by +theta) is near j
            pj[m] = buf[q]
            m += 1
    return pi_[:m], pj[:m]


@njit(cache=True, parallel=True)
def build_verlet(pos, radius, n_mobile, skin, theta, periodic):
    """Half Verlet list (see module docstring). Returns (start, nbr, shift)."""
    n = pos.shape[0]
    if n == 0:
        return np.zeros(1, np.int64), np.empty(0, np.int64), np.empty(0, np.int8)
    a_max = radius.max()
    cutoff = 2.0 * a_max + skin  # the largest pair distance in the list
    cell = cutoff / REACH
    lo = np.empty(3)
    hi = np.empty(3)
    for d in range(3):
        lo[d] = pos[:, d].min() - cutoff
        hi[d] = pos[:, d].max() + cutoff
    if periodic:
        # images across the seam land beyond phi = theta: widen the box to hold them
        c, s = math.cos(theta), math.sin(theta)
        for i in range(n):
            if pos[i, 1] < cutoff and pos[i, 0] > 0.0:
                x, y = rotate_z(pos[i, 0], pos[i, 1], c, s)
                lo[0] = min(lo[0], x - cutoff)
                lo[1] = min(lo[1], y - cutoff)
                hi[0] = max(hi[0], x + cutoff)
                hi[1] = max(hi[1], y + cutoff)
    dims = np.empty(3, np.int64)
    for d in range(3):
        dims[d] = max(1, int((hi[d] - lo[d]) / cell))
    # keep the grid bounded: very sparse scenes get coarser cells (still correct, each >= cell)
    while dims[0] * dims[1] * dims[2] > 8 * n + 1000:
        cell *= 1.26
        for d in range(3):
            dims[d] = max(1, int((hi[d] - lo[d]) / cell))
    cell_eff = cell
    cstart, corder = build_cells(pos, lo, cell_eff, dims)
    cell_pos = np.empty((n, 4))  # positions and radii in cell order: the searches read contiguous memory
    for q in prange(n):
        j = corder[q]
        cell_pos[q, 0], cell_pos[q, 1], cell_pos[q, 2], cell_pos[q, 3] = pos[j, 0], pos[j, 1], pos[j, 2], radius[j]
    # each pair is found once, searching forward from the earlier of its cells (half the cells of a full
    # search, and no test "j > i"), into a row of `found` per cell-order slot (ROW_CAPACITY wide; a denser
    # scene is searched again with rows as wide as its longest), then filed under its lower index
    n_found = np.zeros(n, np.int64)
    capacity = ROW_CAPACITY
    while True:
        found = np.empty((n, capacity), np.int32)
        for p in prange(n):
            n_found[p] = _visit_forward(p, cell_pos, n_mobile, skin, lo, cell_eff, dims, cstart, corder, found[p])
        longest = n_found.max()
        if longest <= capacity:
            break
        capacity = longest
    if periodic:
        si, sj = _seam_pairs(pos, radius, cell_pos, n_mobile, skin, lo, cell_eff, dims, cstart, corder, theta,
                             a_max)
    else:
        si, sj = np.empty(0, np.int64), np.empty(0, np.int64)
    counts = np.zeros(n + 1, np.int64)
    for p in range(n):
        i = corder[p]
        for k in range(n_found[p]):
            counts[min(i, np.int64(found[p, k])) + 1] += 1
    for q in range(si.shape[0]):
        counts[min(si[q], sj[q]) + 1] += 1
    for i in range(n):
        counts[i + 1] += counts[i]
    nbr = np.empty(counts[n], np.int64)
    shift = np.zeros(counts[n], np.int8)
    fill = counts[:-1].copy()
    for p in range(n):
        i = corder[p]
        for k in range(n_found[p]):
            j = np.int64(found[p, k])
            a, b = min(i, j), max(i, j)
            nbr[fill[a]] = b
            fill[a] += 1
    for q in range(si.shape[0]):
        a, b = si[q], sj[q]  # image of a rotated by +theta is near b
        if b < a:
            nbr[fill[b]] = a
            shift[fill[b]] = 1
            fill[b] += 1
        else:
            nbr[fill[a]] = b
            shift[fill[a]] = -1
            fill[a] += 1
    # sort each row by (j, shift) for the history merge
    for i in prange(n):
        lo_e, hi_e = counts[i], counts[i + 1]
        for e in range(lo_e + 1, hi_e):
            jv, sv = nbr[e], shift[e]
            f = e - 1
            while f >= lo_e and (nbr[f] > jv or (nbr[f] == jv and shift[f] > sv)):
                nbr[f + 1] = nbr[f]
                shift[f + 1] = shift[f]
                f -= 1
            nbr[f + 1] = jv
            shift[f + 1] = sv
    return counts, nbr, shift


@njit(cache=True, parallel=True)
def transfer_history(old_start, old_nbr, old_shift, old_spring, new_start, new_nbr, new_shift, owner_turns, theta):
    """Springs of pairs (i, j, seam shift) present in both lists move to the new list.

    A pair is the same pair only with the same image of j: in a narrow wedge i can touch j directly
    and through the seam, two entries with their own springs, so entries are matched by (j, shift),
    never by j alone. Wrapping i by turns_i and j by turns_j wedge angles (rotations by -turns theta)
    changes the shift of their pair from s to s + turns_j - turns_i; the match allows for that.
    A spring lives in the Cartesian frame of its owner i, so it is rotated by -turns_i theta too.
    Both lists' rows are sorted by (j, shift), so one merge per row finds every match.
    """
    n = new_start.shape[0] - 1
    new_spring = np.zeros((new_nbr.shape[0], 3))
    for i in prange(n):
        if i >= old_start.shape[0] - 1:
            continue
        e_old = old_start[i]
        end_old = old_start[i + 1]
        ang = -owner_turns[i] * theta
        c, s = math.cos(ang), math.sin(ang)
        for e in range(new_start[i], new_start[i + 1]):
            j = new_nbr[e]
            sh = new_shift[e] - owner_turns[j] + owner_turns[i]  # the shift this pair had in the old list
            while e_old < end_old and (old_nbr[e_old] < j or (old_nbr[e_old] == j and old_shift[e_old] < sh)):
                e_old += 1
            if e_old < end_old and old_nbr[e_old] == j and old_shift[e_old] == sh:
                x, y = rotate_z(old_spring[e_old, 0], old_spring[e_old, 1], c, s)
                new_spring[e, 0] = x
                new_spring[e, 1] = y
                new_spring[e, 2] = old_spring[e_old, 2]
    return new_spring


def spatial_order(pos: np.ndarray, cell: float) -> np.ndarray:
    """Permutation that sorts points by cell (z slowest): neighbours sit close in memory (the prepared
    packing's order, and the reordering of simcore.simulator at rebuilds)."""
    if len(pos) == 0:
        return np.zeros(0, np.int64)
    c = np.floor((pos - pos.min(axis=0)) / cell).astype(np.int64)
    return np.lexsort((c[:, 0], c[:, 1], c[:, 2]))


@njit(cache=True)
def remap_half_list(start, nbr, shift, spring, inv, theta):
    """The half list (start, nbr, shift, spring) with particle k renamed inv[k] (a permutation), as a half list
    again: an entry (i, j, s, xi) becomes (inv i, inv j, s, xi) when inv i < inv j, else (inv j, inv i, -s,
    -R(-s theta) xi), the same contact seen from its other partner (d = x_i - R(s theta) x_j turns into
    -R(-s theta) d, and the spring with it); rows sorted by (j, shift) as transfer_history needs.
    ``spring`` may have no rows (no friction): the result then has none either."""
    n = start.shape[0] - 1
    m = nbr.shape[0]
    with_spring = spring.shape[0] == m and m > 0
    owner = np.empty(m, np.int64)
    partner = np.empty(m, np.int64)
    sh = np.empty(m, np.int8)
    sp = np.zeros((m if with_spring else 0, 3))
    for i in range(n):
        for e in range(start[i], start[i + 1]):
            a, b = inv[i], inv[nbr[e]]
            if a < b:
                owner[e], partner[e], sh[e] = a, b, shift[e]
                if with_spring:
                    sp[e, 0], sp[e, 1], sp[e, 2] = spring[e, 0], spring[e, 1], spring[e, 2]
            else:
                owner[e], partner[e], sh[e] = b, a, -shift[e]
                if with_spring:
                    x, y = spring[e, 0], spring[e, 1]
                    if shift[e] != 0:
                        x, y = rotate_z(x, y, math.cos(theta), -math.sin(theta) * shift[e])
                    sp[e, 0], sp[e, 1], sp[e, 2] = -x, -y, -spring[e, 2]
    counts = np.zeros(n + 1, np.int64)
    for e in range(m):
        counts[owner[e] + 1] += 1
    for i in range(n):
        counts[i + 1] += counts[i]
    fill = counts[:-1].copy()
    new_nbr = np.empty(m, np.int64)
    new_shift = np.empty(m, np.int8)
    new_spring = np.zeros((m if with_spring else 0, 3))
    for e in range(m):
        f = fill[owner[e]]
        fill[owner[e]] += 1
        new_nbr[f], new_shift[f] = partner[e], sh[e]
        if with_spring:
            new_spring[f, 0], new_spring[f, 1], new_spring[f, 2] = sp[e, 0], sp[e, 1], sp[e, 2]
    for i in range(n):   # insertion sort of each (short) row by (j, shift)
        lo_e, hi_e = counts[i], counts[i + 1]
        for e in range(lo_e + 1, hi_e):
            jv, sv = new_nbr[e], new_shift[e]
            s0 = s1 = s2 = 0.0
            if with_spring:
                s0, s1, s2 = new_spring[e, 0], new_spring[e, 1], new_spring[e, 2]
            f = e - 1
            while f >= lo_e and (new_nbr[f] > jv or (new_nbr[f] == jv and new_shift[f] > sv)):
                new_nbr[f + 1], new_shift[f + 1] = new_nbr[f], new_shift[f]
                if with_spring:
                    new_spring[f + 1, 0], new_spring[f + 1, 1], new_spring[f + 1, 2] = \
                        new_spring[f, 0], new_spring[f, 1], new_spring[f, 2]
                f -= 1
            new_nbr[f + 1], new_shift[f + 1] = jv, sv
            if with_spring:
                new_spring[f + 1, 0], new_spring[f + 1, 1], new_spring[f + 1, 2] = s0, s1, s2
    return counts, new_nbr, new_shift, new_spring


@njit(cache=True)
def brute_force_pairs(pos, radius, n_mobile, skin, theta, periodic):
    """Every pair within a_i + a_j + skin by checking all pairs and images (for tests)."""
    n = pos.shape[0]
    out = []
    lo_s, hi_s = (-1, 2) if periodic else (0, 1)
    for i in range(n):
        for j in range(i + 1, n):
            if i >= n_mobile and j >= n_mobile:
                continue
            for sh in range(lo_s, hi_s):
                ang = sh * theta
                x, y = rotate_z(pos[j, 0], pos[j, 1], math.cos(ang), math.sin(ang))
                dx, dy, dz = pos[i, 0] - x, pos[i, 1] - y, pos[i, 2] - pos[j, 2]
                rc = radius[i] + radius[j] + skin
                if dx * dx + dy * dy + dz * dz < rc * rc:
                    out.append((i, j, sh))
    return out
