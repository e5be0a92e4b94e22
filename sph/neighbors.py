"""Uniform-grid neighbour search: counting sort into cells, then gather into CSR.

Lists are full (i→j and j→i), exclude the particle itself, and are ordered by
cell then by particle index, so they do not depend on the thread count.
"""
import math

import numpy as np

from .jit import njit, pnjit, prange
from .kernels import cubic_grad_factor, cubic_w


@njit
def _cell_coord(p, origin, cell, dims, periodic, axis):
    c = int(math.floor((p - origin[axis]) / cell[axis]))
    if periodic[axis]:
        c = c % dims[axis]
    elif c < 0:
        c = 0
    elif c >= dims[axis]:
        c = dims[axis] - 1
    return c


@njit
def build_cells(x, n, origin, cell, dims, periodic, cell_start, cell_particles):
    """Counting sort of points x[:n] into cells; serial, stable (fills cell_start, cell_particles)."""
    ncells = dims[0] * dims[1] * dims[2]
    for c in range(ncells + 1):
        cell_start[c] = 0
    cid = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = _cell_coord(x[i, 0], origin, cell, dims, periodic, 0)
        cy = _cell_coord(x[i, 1], origin, cell, dims, periodic, 1)
        cz = _cell_coord(x[i, 2], origin, cell, dims, periodic, 2)
        c = (cx * dims[1] + cy) * dims[2] + cz
        cid[i] = c
        cell_start[c + 1] += 1
    for c in range(ncells):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:ncells].copy()
    for i in range(n):
        c = cid[i]
        cell_particles[fill[c]] = i
        fill[c] += 1


@njit
def min_image(d, period, periodic):
    """Minimum-image displacement on a periodic axis (unchanged otherwise)."""
    if periodic:
        d -= period * np.rint(d / period)
    return d


@pnjit
def count_neighbors(xq, nq, xs, cell_start, cell_particles, origin, cell, dims,
                    periodic, period, support, exclude_self, counts):
    """counts[i] = number of source points within support of query i."""
    h2 = support * support
    for i in prange(nq):
        cx = _cell_coord(xq[i, 0], origin, cell, dims, periodic, 0)
        cy = _cell_coord(xq[i, 1], origin, cell, dims, periodic, 1)
        cz = _cell_coord(xq[i, 2], origin, cell, dims, periodic, 2)
        cnt = 0
        for ox in range(-1, 2):
            gx = cx + ox
            if periodic[0]:
                gx %= dims[0]
            elif gx < 0 or gx >= dims[0]:
                continue
            for oy in range(-1, 2):
                gy = cy + oy
                if periodic[1]:
                    gy %= dims[1]
                elif gy < 0 or gy >= dims[1]:
                    continue
                base = (gx * dims[1] + gy) * dims[2]
                for seg in range(3 if periodic[2] else 1):
                    if periodic[2]:
                        c0 = base + (cz + seg - 1) % dims[2]
                        c1 = c0
                    else:                  # cells cz-1..cz+1 are contiguous in the sort
                        c0 = base + max(cz - 1, 0)
                        c1 = base + min(cz + 1, dims[2] - 1)
                    for s in range(cell_start[c0], cell_start[c1 + 1]):
                        j = cell_particles[s]
                        if exclude_self and j == i:
                            continue
                        dx = min_image(xq[i, 0] - xs[j, 0], period[0], periodic[0])
                        dy = min_image(xq[i, 1] - xs[j, 1], period[1], periodic[1])
                        dz = min_image(xq[i, 2] - xs[j, 2], period[2], periodic[2])
                        if dx * dx + dy * dy + dz * dz < h2:
                            cnt += 1
        counts[i] = cnt


@pnjit
def fill_neighbors(xq, nq, xs, cell_start, cell_particles, origin, cell, dims,
                   periodic, period, support, exclude_self, start, index, w, grad):
    """Write CSR neighbours of each query with W_ij and ∇W_ij (gradient w.r.t. x_i)."""
    h2 = support * support
    for i in prange(nq):
        cx = _cell_coord(xq[i, 0], origin, cell, dims, periodic, 0)
        cy = _cell_coord(xq[i, 1], origin, cell, dims, periodic, 1)
        cz = _cell_coord(xq[i, 2], origin, cell, dims, periodic, 2)
        k = start[i]
        for ox in range(-1, 2):
            gx = cx + ox
            if periodic[0]:
                gx %= dims[0]
            elif gx < 0 or gx >= dims[0]:
                continue
            for oy in range(-1, 2):
                gy = cy + oy
                if periodic[1]:
                    gy %= dims[1]
                elif gy < 0 or gy >= dims[1]:
                    continue
                base = (gx * dims[1] + gy) * dims[2]
                for seg in range(3 if periodic[2] else 1):
                    if periodic[2]:
                        c0 = base + (cz + seg - 1) % dims[2]
                        c1 = c0
                    else:                  # cells cz-1..cz+1 are contiguous in the sort
                        c0 = base + max(cz - 1, 0)
                        c1 = base + min(cz + 1, dims[2] - 1)
                    for s in range(cell_start[c0], cell_start[c1 + 1]):
                        j = cell_particles[s]
                        if exclude_self and j == i:
                            continue
                        dx = min_image(xq[i, 0] - xs[j, 0], period[0], periodic[0])
                        dy = min_image(xq[i, 1] - xs[j, 1], period[1], periodic[1])
                        dz = min_image(xq[i, 2] - xs[j, 2], period[2], periodic[2])
                        r2 = dx * dx + dy * dy + dz * dz
                        if r2 < h2:
                            r = math.sqrt(r2)
                            f = cubic_grad_factor(r, support)
                            index[k] = j
                            w[k] = cubic_w(r, support)
                            grad[k, 0] = f * dx
                            grad[k, 1] = f * dy
                            grad[k, 2] = f * dz
                            k += 1


@njit
def identity(a, n):
    for i in range(n):
        a[i] = i


@njit
def permute_rows(a, order, n, scratch):
    """a[:n] = a[order[:n]] (rows), through scratch."""
    for i in range(n):
        for c in range(a.shape[1]):
            scratch[i, c] = a[order[i], c]
    for i in range(n):
        for c in range(a.shape[1]):
            a[i, c] = scratch[i, c]


@njit
def prefix_sum(counts, n, start):
    """start[0] = 0, start[i+1] = start[i] + counts[i]; returns the total."""
    start[0] = 0
    for i in range(n):
        start[i + 1] = start[i] + counts[i]
    return start[n]


@njit
def bounding_box(x, n, lo, hi):
    """Serial min/max over x[:n] folded into lo, hi."""
    for i in range(n):
        for a in range(3):
            v = x[i, a]
            if v < lo[a]:
                lo[a] = v
            if v > hi[a]:
                hi[a] = v


class Grid:
    """Cell layout over a box: cell size ≥ support; periodic axes tile their period exactly."""

    def __init__(self, lo, hi, support, periodic=(False, False, False), period=None):
        self.periodic = np.array(periodic, dtype=np.bool_)
        self.period = np.zeros(3) if period is None else np.asarray(period, dtype=np.float64)
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        self.origin = lo.copy()
        self.cell = np.full(3, support)
        self.dims = np.ones(3, dtype=np.int64)
        for a in range(3):
            if self.periodic[a]:
                nc = int(math.floor(self.period[a] / support))
                if nc < 3:
                    raise ValueError(
                        f"periodic axis {a}: period {self.period[a]} m must be ≥ 3 kernel supports "
                        f"({3 * support} m)")
                self.dims[a] = nc
                self.cell[a] = self.period[a] / nc
            else:
                self.dims[a] = max(1, int(math.floor((hi[a] - lo[a]) / support)) + 1)
        self.ncells = int(self.dims.prod())
        self.cell_start = np.zeros(self.ncells + 1, dtype=np.int64)

    def same_layout(self, other):
        return (other is not None and np.array_equal(self.origin, other.origin)
                and np.array_equal(self.dims, other.dims))


class CellList:
    """Points sorted into a Grid's cells (cell_particles: indices in cell order)."""

    def __init__(self, capacity):
        self.cell_particles = np.zeros(max(capacity, 1), dtype=np.int64)
        self.grid = None
        self.cell_start = np.zeros(1, dtype=np.int64)

    def build(self, grid, x, n):
        self.grid = grid
        if self.cell_start.shape[0] != grid.ncells + 1:
            self.cell_start = np.zeros(grid.ncells + 1, dtype=np.int64)
        build_cells(x, n, grid.origin, grid.cell, grid.dims, grid.periodic,
                    self.cell_start, self.cell_particles)

    def mark_sorted(self, n):
        """The points were permuted into cell order: cell_particles becomes the identity."""
        identity(self.cell_particles, n)


class NeighborList:
    """CSR neighbour list with per-pair W and ∇W; buffers grow, never shrink."""

    def __init__(self, capacity, support):
        self.support = support
        self.start = np.zeros(capacity + 1, dtype=np.int64)
        self.counts = np.zeros(capacity, dtype=np.int64)
        self._alloc(max(capacity * 40, 1))
        self.nnz = 0

    def _alloc(self, nnz_cap):
        self.index = np.zeros(nnz_cap, dtype=np.int32)
        self.w = np.zeros(nnz_cap)
        self.grad = np.zeros((nnz_cap, 3))

    def build(self, xq, nq, xs, cells, exclude_self):
        g = cells.grid
        count_neighbors(xq, nq, xs, cells.cell_start, cells.cell_particles, g.origin, g.cell,
                        g.dims, g.periodic, g.period, self.support, exclude_self, self.counts)
        self.nnz = prefix_sum(self.counts, nq, self.start)
        if self.nnz > self.index.shape[0]:
            self._alloc(int(self.nnz * 1.25) + 1)
        fill_neighbors(xq, nq, xs, cells.cell_start, cells.cell_particles, g.origin, g.cell,
                       g.dims, g.periodic, g.period, self.support, exclude_self,
                       self.start, self.index, self.w, self.grad)
