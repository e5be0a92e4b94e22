"""Uniform-grid neighbour search: counting sort into cells, then gather into CSR.

Lists are full (i→j and j→i), exclude the particle itself, and are ordered by
cell then by particle index, so they do not depend on the thread count.
"""
import math

import numba
import numpy as np
from numba.cpython.unsafe.numbers import trailing_zeros   # LLVM cttz (numba is pinned)

from .jit import inline_njit, njit, pnjit, prange
from .kernels import cubic_w, cubic_w_and_grad_factor


@inline_njit
def cell_coord(p, origin, cell, dim, periodic):
    """Cell index of coordinate p on one axis: floor((p − origin)/cell), wrapped on a periodic
    axis, clamped into [0, dim) otherwise (clamped as a float, so the loop vectorises)."""
    q = math.floor((p - origin) / cell)
    if periodic:
        return int(q) % dim
    q = q if q > 0.0 else 0.0
    q = q if q < dim - 1.0 else dim - 1.0
    return int(q)


@pnjit
def cell_ids(x, n, origin, cell, dims, periodic, cid):
    """Linear cell index of each point x[:n]."""
    o0, o1, o2 = origin[0], origin[1], origin[2]    # scalars: the loop reads no array but x
    c0, c1, c2 = cell[0], cell[1], cell[2]
    d0, d1, d2 = dims[0], dims[1], dims[2]
    p0, p1, p2 = periodic[0], periodic[1], periodic[2]
    for i in prange(n):
        cx = cell_coord(x[i, 0], o0, c0, d0, p0)
        cy = cell_coord(x[i, 1], o1, c1, d1, p1)
        cz = cell_coord(x[i, 2], o2, c2, d2, p2)
        cid[i] = (cx * d1 + cy) * d2 + cz


@njit
def counting_sort(cid, n, ncells, cell_start, fill, cell_particles):
    """Stable counting sort of points by cell id (serial): fills cell_start, cell_particles."""
    for c in range(ncells + 1):
        cell_start[c] = 0
    for i in range(n):
        cell_start[cid[i] + 1] += 1
    for c in range(ncells):
        cell_start[c + 1] += cell_start[c]
        fill[c] = cell_start[c]
    for i in range(n):
        c = cid[i]
        cell_particles[fill[c]] = i
        fill[c] += 1


@inline_njit
def min_image(d, period, periodic):
    """Minimum-image displacement on a periodic axis (unchanged otherwise): d − P·rint(d/P)
    bit for bit wherever |d| ≤ 1.25 P (every position within P/8 of the periodic box:
    build_scene checks it, the integration wraps into the box), by selects instead of a
    division and a rounding call, so a loop over candidates vectorises (subtracting −0.0
    gives every d, signed zeros included, what subtracting P·rint(d/P) = ±0.0 gives)."""
    if periodic:
        half = 0.5 * period
        d -= period if d > half else (-period if d < -half else -0.0)
    return d


@inline_njit
def pair_offset(xa, i, xb, j, wrap, periodic, period):
    """x_a[i] − x_b[j], minimum image on periodic axes (wrap: any axis periodic)."""
    dx = xa[i, 0] - xb[j, 0]
    dy = xa[i, 1] - xb[j, 1]
    dz = xa[i, 2] - xb[j, 2]
    if wrap:
        dx = min_image(dx, period[0], periodic[0])
        dy = min_image(dy, period[1], periodic[1])
        dz = min_image(dz, period[2], periodic[2])
    return dx, dy, dz


@njit
def cell_blocks(cell_start, ncells, target, blocks):
    """Split cells into contiguous ranges holding ≥ target points each (the last may hold
    fewer), skipping empty runs; blocks[k] = (first cell, last cell + 1). Returns the count.
    A block runs from the cell of the next point p to the cell of point p + target − 1
    (binary searches in cell_start: O(blocks · log cells), not a walk over every cell)."""
    starts = cell_start[:ncells + 1]
    n = starts[ncells]
    nb = 0
    p = starts[0]
    while p < n:
        lo = np.searchsorted(starts, p, side="right") - 1      # the cell holding point p
        last = p + target - 1
        hi = np.searchsorted(starts, last, side="right") if last < n else ncells
        blocks[nb, 0] = lo
        blocks[nb, 1] = hi
        nb += 1
        p = starts[hi]
    return nb


@njit
def block_regions(blocks, nblocks, q_start, counts, q_particles, slack, per_query, region):
    """region[b] = (first, end) entries of block b's run of the scan's hits, laid one after
    another: slack × the counts its queries had (the last scan's, an estimate) + per_query
    per query. Returns the entries used."""
    top = np.uint64(0)
    for b in range(nblocks):
        est = 0
        for s in range(q_start[blocks[b, 0]], q_start[blocks[b, 1]]):
            est += counts[q_particles[s]]
        nq = q_start[blocks[b, 1]] - q_start[blocks[b, 0]]
        region[b, 0] = top
        top += np.uint64(int(slack * est) + per_query * nq)
        region[b, 1] = top
    return top


@njit
def regrow_regions(region, block_pairs, nblocks, top, slack, redo):
    """Give each block that found more pairs than its region holds a new region at top, with
    slack × its true count, and mark it for a rescan (redo); returns the new top."""
    for b in range(nblocks):
        redo[b] = block_pairs[b] > region[b, 1] - region[b, 0]
        if redo[b]:
            region[b, 0] = top
            top += np.uint64(int(slack * block_pairs[b]) + 1)
            region[b, 1] = top
    return top


@inline_njit
def query_box(xq, q_particles, first, last):
    """The bounding box (lo x, y, z, hi x, y, z) of the query points q_particles[first:last]."""
    i = q_particles[first]
    lx, ly, lz = xq[i, 0], xq[i, 1], xq[i, 2]
    hx, hy, hz = lx, ly, lz
    for s in range(first + 1, last):
        i = q_particles[s]
        lx = min(lx, xq[i, 0])
        ly = min(ly, xq[i, 1])
        lz = min(lz, xq[i, 2])
        hx = max(hx, xq[i, 0])
        hy = max(hy, xq[i, 1])
        hz = max(hz, xq[i, 2])
    return lx, ly, lz, hx, hy, hz


@inline_njit
def box_gap(below, above):
    """max(below, above, 0): a point's distance to an interval on one axis."""
    g = below if below > above else above
    return g if g > 0.0 else 0.0


@inline_njit
def copy_candidates(first, last, m, s_particles, xs, bx, by, bz, bj, size, prune, box, h2):
    """Append sources s_particles[first:last] to the candidate rows from position m (no
    store past size; the count goes on) and return the new count. prune: skip a source whose
    distance to box (query_box of the cell's queries) is ≥ the support: no query can reach
    it, exactly (x ↦ fl(q − x) is monotone, so each computed |q − x| is ≥ the computed
    distance to the box on that axis, and their squares summed in the same order are too)."""
    lx, ly, lz, hx, hy, hz = box
    mu = np.uint64(m)                      # unsigned: no negative-index wraparound code
    su = np.uint64(size)
    for s in range(np.uint64(first), np.uint64(last)):
        j = s_particles[s]
        ju = np.uint64(j)
        x = xs[ju, 0]
        y = xs[ju, 1]
        z = xs[ju, 2]
        if mu < su:
            bx[mu] = x
            by[mu] = y
            bz[mu] = z
            bj[mu] = j
        if prune:                          # selects, not branches: keep is unpredictable
            ex = box_gap(lx - x, x - hx)
            ey = box_gap(ly - y, y - hy)
            ez = box_gap(lz - z, z - hz)
            mu += np.uint64(ex * ex + ey * ey + ez * ez < h2)
        else:
            mu += np.uint64(1)
    return np.int64(mu)


@pnjit
def scan_neighbors(xq, q_start, q_particles, xs, s_start, s_particles, dims, periodic, period,
                   support, exclude_self, self_offset, self_in_cells, blocks, nblocks, nt, cand,
                   cand_j, need,
                   redo, region, block_pairs, hits, hit_start, counts):
    """Neighbours of every query point, cell by cell: the sources of a cell's 27-cell
    neighbourhood are copied once into a contiguous buffer and tested against each query of
    the cell; without periodic axes a source at ≥ support from the bounding box of the cell's
    queries is left out of the buffer (copy_candidates: exact, the same hits; at 97k it
    leaves ~40 % of the fluid list's tests and ~30 % of the wall list's). Block b (only where
    redo[b]) writes its queries' source indices one after another into its own region
    hits[region[b, 0]:region[b, 1]]: query i's run starts at hit_start[i], its true length is
    counts[i], and block_pairs[b] is the block's total (a total over its region means: rescan
    it with a larger one); exclude_self skips source i + self_offset, by index among the
    hits. self_in_cells (queries and sources are one cell list, offset 0): the query's own
    candidate is known by position, so its bit is cleared instead. A query's candidates are
    tested 64 at a time into a bit mask (a compare that vectorises), whose set bits are then
    written in order: the same hits in the same order as a test-and-append per candidate,
    without a store for every miss.
    Block b's candidates go to its rows cand[b] (x, y, z) and
    cand_j[b]; a cell with more candidates than a row holds is skipped and need[b] says how
    many it has (rescan with longer rows). Sources are visited in cell order, then index
    order, whatever the thread count; nt (the thread count) only interleaves the blocks."""
    h2 = support * support
    wrap = periodic[0] or periodic[1] or periodic[2]
    w0, w1, w2 = periodic[0], periodic[1], periodic[2]     # scalars: the test loop reads
    p0, p1, p2 = period[0], period[1], period[2]           # no array but the candidates
    one = np.uint64(1)
    size = cand_j.shape[1]
    per = (nblocks + nt - 1) // nt
    for p in prange(per * nt):     # thread t gets blocks t, t + nt, ...: dense and sparse
        b = (p % per) * nt + p // per          # regions spread over all threads
        if b >= nblocks or not redo[b]:
            continue
        bx = cand[b, 0]
        by = cand[b, 1]
        bz = cand[b, 2]
        bj = cand_j[b]
        need[b] = 0
        pos = region[b, 0]                 # next free entry of the block's region
        end = region[b, 1]
        for c in range(blocks[b, 0], blocks[b, 1]):
            if q_start[c + 1] == q_start[c]:
                continue
            cz = c % dims[2]
            cy = (c // dims[2]) % dims[1]
            cx = c // (dims[2] * dims[1])
            m = 0
            self_base = 0                  # candidate of the cell's first point (self_in_cells)
            box = query_box(xq, q_particles, q_start[c], q_start[c + 1])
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
                        else:              # cells cz-1..cz+1 are contiguous in the sort
                            c0 = base + max(cz - 1, 0)
                            c1 = base + min(cz + 1, dims[2] - 1)
                        split = s_start[c1 + 1]    # the query's own cell starts here
                        if self_in_cells and ox == 0 and oy == 0 and c0 <= c <= c1:
                            split = s_start[c]
                        m = copy_candidates(s_start[c0], split, m, s_particles, xs, bx, by, bz,
                                            bj, size, not wrap, box, h2)
                        if split < s_start[c1 + 1]:
                            self_base = m
                            m = copy_candidates(split, s_start[c1 + 1], m, s_particles, xs, bx,
                                                by, bz, bj, size, not wrap, box, h2)
            if m > size:
                need[b] = max(need[b], m)
                continue
            for s in range(q_start[c], q_start[c + 1]):
                i = q_particles[s]
                qx, qy, qz = xq[i, 0], xq[i, 1], xq[i, 2]
                mu = np.uint64(m)
                room = end - pos if end > pos else np.uint64(0)
                cnt = np.uint64(0)
                me = i + self_offset if exclude_self and not self_in_cells else -1
                me_at = np.uint64(self_base + (s - q_start[c])) if self_in_cells else mu
                for lo in range(np.uint64(0), mu, np.uint64(64)):
                    hi = min(lo + np.uint64(64), mu)
                    mask = np.uint64(0)    # bit t - lo: candidate t is a neighbour
                    if wrap:               # minimum image by selects: vectorises too
                        for t in range(lo, hi):
                            dx = min_image(qx - bx[t], p0, w0)
                            dy = min_image(qy - by[t], p1, w1)
                            dz = min_image(qz - bz[t], p2, w2)
                            hit = dx * dx + dy * dy + dz * dz < h2
                            mask |= np.uint64(hit) << (t - lo)
                    else:                  # branch-free, so the compiler vectorises it
                        for t in range(lo, hi):
                            dx = qx - bx[t]
                            dy = qy - by[t]
                            dz = qz - bz[t]
                            hit = dx * dx + dy * dy + dz * dz < h2
                            mask |= np.uint64(hit) << (t - lo)
                    if lo <= me_at < hi:   # the query itself (self_in_cells)
                        mask &= ~(one << (me_at - lo))
                    while mask != np.uint64(0):
                        j = bj[lo + np.uint64(trailing_zeros(mask))]
                        if j != me:        # the query itself (exclude_self, by index)
                            if cnt < room:
                                hits[pos + cnt] = j
                            cnt += one
                        mask &= mask - one
                hit_start[i] = pos
                counts[i] = cnt
                pos += cnt
        block_pairs[b] = pos - region[b, 0]


@inline_njit
def pair_gradient(f, xq, xs, i, j, k, wrap, periodic, period):
    """∇W_ij (w.r.t. x_i) of pair k, query i and source j: f_k·(x_i − x_j), the bits
    write_pairs would store. Kernels unpack a list's grad = (f, xq, xs, periodic, period,
    wrap) once, before their prange loop (a tuple used inside it runs ~5× slower)."""
    dx, dy, dz = pair_offset(xq, i, xs, j, wrap, periodic, period)
    fk = f[k]
    return fk * dx, fk * dy, fk * dz


@pnjit
def write_pairs(xq, nq, xs, periodic, period, support, hits, hit_start, start, index, f,
                weighted, source_weight, pair_weight, w_base, w_sum, w_scratch):
    """CSR entries of each query from its run of hits: the source index and the factor f of
    ∇W_ij = f·(x_i − x_j), the gradient w.r.t. x_i (pair_gradient rebuilds it); and
    w_sum_i = w_base + Σ_j c_j W_ij in list order, c_j = source_weight[j] where weighted
    (also kept per pair in pair_weight) and 1 otherwise (the density's sums, without
    storing W per pair). Three passes a query: gather r² into f, then W and f from r² (no
    gather, no sum: the sqrt and divisions vectorise), W into the thread's w_scratch row,
    then the sum in list order (the bits of one pass)."""
    wrap = periodic[0] or periodic[1] or periodic[2]
    for i in prange(nq):
        w = w_scratch[numba.get_thread_id()]
        s = start[i]
        e = start[i + 1]
        h0 = hit_start[i]
        for k in range(s, e):
            j = hits[h0 + (k - s)]
            dx, dy, dz = pair_offset(xq, i, xs, j, wrap, periodic, period)
            index[k] = j
            f[k] = dx * dx + dy * dy + dz * dz
        for k in range(s, e):
            wk, fk = cubic_w_and_grad_factor(math.sqrt(f[k]), support)
            f[k] = fk
            w[k - s] = wk
        acc = w_base
        if weighted:
            for k in range(s, e):
                c = source_weight[index[k]]
                pair_weight[k] = c
                acc += c * w[k - s]
        else:
            for k in range(s, e):
                acc += w[k - s]
        w_sum[i] = acc


@inline_njit
def pair_w(xq, xs, i, j, support, wrap, periodic, period):
    """W_ij with the bits write_pairs summed (for the few kernels that need it per pair)."""
    dx, dy, dz = pair_offset(xq, i, xs, j, wrap, periodic, period)
    return cubic_w_and_grad_factor(math.sqrt(dx * dx + dy * dy + dz * dz), support)[0]


@pnjit
def pair_gradients(nq, start, index, grad, out):
    """out[:, k] = ∇W of pair k (the materialised form of a list's grad)."""
    f, xq, xs, periodic, period, wrap = grad
    for i in prange(nq):
        for k in range(start[i], start[i + 1]):
            gx, gy, gz = pair_gradient(f, xq, xs, i, index[k], k, wrap, periodic, period)
            out[0, k] = gx
            out[1, k] = gy
            out[2, k] = gz


@njit
def serial_max_int(a, n):
    m = 0
    for i in range(n):
        if a[i] > m:
            m = a[i]
    return m


@njit
def identity(a, n):
    for i in range(n):
        a[i] = i


@pnjit
def permute_rows(a, order, n, scratch):
    """a[:n] = a[order[:n]] (rows), through scratch. One and three columns (every engine
    field) have their own loops: a loop over a.shape[1] per row is ~3× slower."""
    cols = a.shape[1]
    if cols == 1:
        for i in prange(n):
            scratch[i, 0] = a[order[i], 0]
        for i in prange(n):
            a[i, 0] = scratch[i, 0]
    elif cols == 3:
        for i in prange(n):
            o = order[i]
            scratch[i, 0] = a[o, 0]
            scratch[i, 1] = a[o, 1]
            scratch[i, 2] = a[o, 2]
        for i in prange(n):
            a[i, 0] = scratch[i, 0]
            a[i, 1] = scratch[i, 1]
            a[i, 2] = scratch[i, 2]
    else:
        for i in prange(n):
            for c in range(cols):
                scratch[i, c] = a[order[i], c]
        for i in prange(n):
            for c in range(cols):
                a[i, c] = scratch[i, c]


@njit
def inside_box(x, n, lo, hi, keep):
    """Indices of the points x[:n] with lo ≤ x ≤ hi on every axis, in order, into keep;
    returns their count (serial)."""
    m = 0
    for i in range(n):
        if (lo[0] <= x[i, 0] <= hi[0] and lo[1] <= x[i, 1] <= hi[1]
                and lo[2] <= x[i, 2] <= hi[2]):
            keep[m] = i
            m += 1
    return m


@njit
def prefix_sum(counts, n, start):
    """start[0] = 0, start[i+1] = start[i] + counts[i]; returns the total."""
    start[0] = 0
    for i in range(n):
        start[i + 1] = start[i] + np.uint64(counts[i])
    return start[n]


@njit
def bounding_box(x, n, lo, hi):
    """Serial min/max over x[:n] folded into lo, hi (NaN ignored). Scalars and selects: the
    loop vectorises."""
    lx, ly, lz = lo[0], lo[1], lo[2]
    hx, hy, hz = hi[0], hi[1], hi[2]
    for i in range(n):
        vx, vy, vz = x[i, 0], x[i, 1], x[i, 2]
        lx = vx if vx < lx else lx
        ly = vy if vy < ly else ly
        lz = vz if vz < lz else lz
        hx = vx if vx > hx else hx
        hy = vy if vy > hy else hy
        hz = vz if vz > hz else hz
    lo[0], lo[1], lo[2] = lx, ly, lz
    hi[0], hi[1], hi[2] = hx, hy, hz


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


class CellList:
    """Points sorted into a Grid's cells (cell_particles: indices in cell order)."""

    def __init__(self, capacity):
        self.cell_particles = np.zeros(max(capacity, 1), dtype=np.int32)   # < 2³¹ points
        self.cell_id = np.zeros(max(capacity, 1), dtype=np.int32)          # < 64 M cells
        self.grid = None
        self.cell_start = np.zeros(1, dtype=np.int64)
        self.fill = np.zeros(1, dtype=np.int64)
        self.blocks = np.zeros((1, 2), dtype=np.int64)
        self.nblocks = -1                   # -1: not split since the last build

    def build(self, grid, x, n):
        self.grid = grid
        self.nblocks = -1
        if self.cell_start.shape[0] != grid.ncells + 1:
            self.cell_start = np.zeros(grid.ncells + 1, dtype=np.int64)
            self.fill = np.zeros(grid.ncells, dtype=np.int64)
        cell_ids(x, n, grid.origin, grid.cell, grid.dims, grid.periodic, self.cell_id)
        counting_sort(self.cell_id, n, grid.ncells, self.cell_start, self.fill,
                      self.cell_particles)

    def query_blocks(self, n):
        """(blocks, count): the cells split into runs of ≥ BLOCK_POINTS points (cell_blocks),
        once per build: the fluid and the wall list of a step share the fluid's split."""
        if self.nblocks < 0:
            most = n // BLOCK_POINTS + 2      # every block but the last holds ≥ BLOCK_POINTS
            if self.blocks.shape[0] < most:
                self.blocks = np.zeros((most, 2), dtype=np.int64)
            self.nblocks = cell_blocks(self.cell_start, self.grid.ncells, BLOCK_POINTS,
                                       self.blocks)
        return self.blocks, self.nblocks

    def mark_sorted(self, n):
        """The points were permuted into cell order: cell_particles becomes the identity."""
        identity(self.cell_particles, n)


BLOCK_POINTS = 512   # query points per parallel work item of the scan
CANDIDATES = 512     # initial candidate row per work item (27 cells × ~8 points; grows)
REGION_SLACK = 1.2   # a block's region of hits: 1.2 × its queries' last counts ...
REGION_PER_QUERY = 4   # ... + 4 per query (a rescan when a block still overflows)


class NeighborList:
    """CSR neighbour list: per pair the source index and the factor f of ∇W, per query the
    sum w_sum of W; buffers grow, never shrink.

    start (uint64) and index (uint32) are unsigned so that Numba emits no negative-index
    wraparound in the pair loops. ∇W_ij = f_k·(x_i − x_j) keeps only the scalar f_k per pair:
    kernels take grad = (f, x_query, x_source, periodic, period, wrap) and pair_gradient
    rebuilds the vector with the bits a stored one had (positions do not move between a
    build and the step's last use). The solver and force passes instead multiply their pair
    scalars into f_k first and scale x_i − x_j once, (c f_k)(x_i − x_j): two multiplications
    fewer a pair. 8 bytes a pair instead of 24 for ∇W and none for W: at 97k particles
    360 MB peak instead of 600, for ~10 % more time in the solver loops."""

    def __init__(self, capacity, support, pairs_per_point=40, with_weight=False):
        self.support = support
        self.with_weight = with_weight      # keep source_weight[k] = weight[index[k]] per pair
        self.w_sum = np.zeros(capacity)     # per query: W(0)·[self excluded] + Σ_j c_j W_ij
        self.start = np.zeros(capacity + 1, dtype=np.uint64)
        self.counts = np.zeros(capacity, dtype=np.int64)
        self.hit_start = np.zeros(capacity, dtype=np.uint64)      # scan output, per query ...
        self.hits = np.zeros(max(capacity * pairs_per_point, 1), dtype=np.uint32)  # ... its run
        self.region = np.zeros((1, 2), dtype=np.uint64)
        self.block_pairs = np.zeros(1, dtype=np.uint64)
        self.redo = np.zeros(1, dtype=np.bool_)
        self._alloc_candidates(max(capacity // BLOCK_POINTS + 1, 1), CANDIDATES)
        self._alloc(max(capacity * pairs_per_point, 1))
        self.w_scratch = np.zeros((numba.config.NUMBA_NUM_THREADS, 0))   # W of a query's pairs
        self.nnz = 0
        self.nq = 0
        empty = np.zeros((0, 3))
        self.grad = (self.f, empty, empty, np.zeros(3, dtype=np.bool_), np.zeros(3), False)

    def _alloc_candidates(self, nblocks, length):
        """Per-block scratch rows of the scan (no allocation inside the kernel)."""
        self.cand = np.zeros((nblocks, 3, length))
        self.cand_j = np.zeros((nblocks, length), dtype=np.int32)
        self.need = np.zeros(nblocks, dtype=np.int64)

    def _alloc(self, nnz_cap):
        self.index = np.zeros(nnz_cap, dtype=np.uint32)
        self.f = np.zeros(nnz_cap)
        self.source_weight = np.zeros(nnz_cap if self.with_weight else 1)

    def build(self, xq, nq, xs, cells, exclude_self, qcells=None, self_offset=0,
              source_weight=None):
        """Neighbours in xs (sorted into cells) of xq[:nq]; qcells: xq sorted into the same
        grid (built here when not given); exclude_self: query i is source i + self_offset;
        source_weight (lists made with_weight): a per-source value c_j copied to every pair
        and weighting w_sum; exclude_self also adds W(0) to w_sum (the particle itself)."""
        g = cells.grid
        self_in_cells = exclude_self and qcells is cells and self_offset == 0
        if qcells is None:
            qcells = CellList(nq)
            qcells.build(g, xq, nq)
        blocks, nblocks = qcells.query_blocks(nq)
        if self.hit_start.shape[0] < nq:
            self.hit_start = np.zeros(nq, dtype=np.uint64)
            self.counts = np.zeros(nq, dtype=np.int64)
            self.w_sum = np.zeros(nq)
        if self.cand_j.shape[0] < nblocks:
            self._alloc_candidates(nblocks, self.cand_j.shape[1])
        if self.block_pairs.shape[0] < nblocks:
            self.region = np.zeros((nblocks, 2), dtype=np.uint64)
            self.block_pairs = np.zeros(nblocks, dtype=np.uint64)
            self.redo = np.zeros(nblocks, dtype=np.bool_)
        top = block_regions(blocks, nblocks, qcells.cell_start, self.counts,
                            qcells.cell_particles, REGION_SLACK, REGION_PER_QUERY, self.region)
        self.redo[:nblocks] = True
        while True:
            if top > self.hits.shape[0]:              # grow, keeping the runs written so far
                hits = np.zeros(int(top * 1.1) + 1, dtype=np.uint32)
                hits[:self.hits.shape[0]] = self.hits
                self.hits = hits
            scan_neighbors(xq, qcells.cell_start, qcells.cell_particles, xs, cells.cell_start,
                           cells.cell_particles, g.dims, g.periodic, g.period, self.support,
                           exclude_self, self_offset, self_in_cells, blocks, nblocks,
                           numba.get_num_threads(), self.cand, self.cand_j, self.need,
                           self.redo, self.region, self.block_pairs, self.hits,
                           self.hit_start, self.counts)
            longest = serial_max_int(self.need, nblocks)
            if longest > 0:                    # a cell had more candidates than a row: all again
                self._alloc_candidates(self.cand_j.shape[0], int(longest * 1.25) + 1)
                self.redo[:nblocks] = True
                continue
            top = regrow_regions(self.region, self.block_pairs, nblocks, top, REGION_SLACK,
                                 self.redo)
            if not self.redo[:nblocks].any():
                break
        self.nq = nq
        self.nnz = int(prefix_sum(self.counts, nq, self.start))
        if self.nnz > self.index.shape[0]:
            self._alloc(int(self.nnz * 1.25) + 1)
        weighted = source_weight is not None
        if weighted and not self.with_weight:
            raise ValueError("source_weight needs a list made with_weight=True")
        w_base = cubic_w(0.0, self.support) if exclude_self else 0.0
        longest = serial_max_int(self.counts, nq)
        if self.w_scratch.shape[1] < longest:
            self.w_scratch = np.zeros((numba.config.NUMBA_NUM_THREADS, int(longest * 1.25) + 1))
        write_pairs(xq, nq, xs, g.periodic, g.period, self.support, self.hits, self.hit_start,
                    self.start, self.index, self.f, weighted,
                    source_weight if weighted else self.f, self.source_weight, w_base,
                    self.w_sum, self.w_scratch)
        self.grad = (self.f, xq, xs, g.periodic, g.period, bool(g.periodic.any()))

    def gradients(self):
        """∇W of every pair as a (3, nnz) array (for tests and inspection; kernels use grad)."""
        out = np.zeros((3, self.nnz))
        pair_gradients(self.nq, self.start, self.index, self.grad, out)
        return out
