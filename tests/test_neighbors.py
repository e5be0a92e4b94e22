"""Cell-by-cell neighbour scan + CSR lists against an O(N²) brute force."""
import numpy as np
import pytest

from sph.neighbors import (CellList, Grid, NeighborList, bounding_box, cell_blocks, cell_ids,
                           min_image, permute_rows)
from sph.scenes import build_scene, load_scene
from sph.schema import ConfigError


def naive_neighbors(xq, xs, h, periodic, period, exclude_self):
    out = []
    for i, p in enumerate(xq):
        d = p - xs
        for a in range(3):
            if periodic[a]:
                d[:, a] -= period[a] * np.rint(d[:, a] / period[a])
        r2 = (d * d).sum(axis=1)
        js = np.flatnonzero(r2 < h * h)
        if exclude_self:
            js = js[js != i]
        out.append(sorted(js.tolist()))
    return out


def csr_sets(nl, nq):
    return [sorted(nl.index[nl.start[i]:nl.start[i + 1]].tolist()) for i in range(nq)]


def search(xq, xs, h, periodic=(False,) * 3, lo=None, hi=None, exclude_self=True):
    allp = np.concatenate([xq, xs])
    lo = allp.min(axis=0) - h if lo is None else np.asarray(lo, float)
    hi = allp.max(axis=0) + h if hi is None else np.asarray(hi, float)
    period = np.where(periodic, hi - lo, 0.0)
    grid = Grid(lo, hi, h, periodic, period)
    cells = CellList(len(xs))
    cells.build(grid, xs, len(xs))
    nl = NeighborList(len(xq), h)
    nl.build(xq, len(xq), xs, cells, exclude_self)
    return nl, period


@pytest.mark.parametrize("seed", [0, 1])
def test_random_points_match_brute_force(seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1, (600, 3))
    h = 0.12
    nl, _ = search(x, x, h)
    assert csr_sets(nl, len(x)) == naive_neighbors(x, x, h, (False,) * 3, None, True)


def test_lattice_points_and_cross_set_match_brute_force():
    d = 0.05
    g = np.arange(10) * d
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    x = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    nl, _ = search(x, x, 2 * d)
    assert csr_sets(nl, len(x)) == naive_neighbors(x, x, 2 * d, (False,) * 3, None, True)
    rng = np.random.default_rng(3)
    xs = rng.uniform(-0.1, 0.6, (300, 3))
    nl2, _ = search(x, xs, 2 * d, exclude_self=False)
    assert csr_sets(nl2, len(x)) == naive_neighbors(x, xs, 2 * d, (False,) * 3, None, False)


def test_sources_a_rounding_error_from_the_support_match_brute_force():
    """Sources within a few ulps of distance h from a query: the scan's per-cell pruning
    (a source ≥ h from the box of a cell's queries is skipped) keeps exactly the brute
    force's hits, nothing lost or added at the edge of the support."""
    rng = np.random.default_rng(7)
    h = 0.1
    xq = rng.uniform(0.3, 0.4, (40, 3))
    dirs = rng.normal(size=(3000, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    dirs[:600] = np.eye(3)[rng.integers(0, 3, 600)] * rng.choice([-1.0, 1.0], (600, 1))
    scale = h * (1.0 + rng.integers(-6, 7, 3000) * np.finfo(float).eps)
    xs = xq[rng.integers(0, len(xq), 3000)] + dirs * scale[:, None]
    nl, _ = search(xq, xs, h, exclude_self=False)
    hits = naive_neighbors(xq, xs, h, (False,) * 3, None, False)
    assert sum(map(len, hits)) > 100           # the shell straddles h: some in, some out
    assert csr_sets(nl, len(xq)) == hits


@pytest.mark.parametrize("periodic", [(True, True, True), (True, False, True)])
def test_periodic_matches_brute_force_minimum_image(periodic):
    rng = np.random.default_rng(5)
    lo, hi = np.zeros(3), np.array([1.0, 0.8, 0.45])
    x = rng.uniform(lo, hi, (500, 3))
    h = 0.14
    nl, period = search(x, x, h, periodic, lo, hi)
    assert csr_sets(nl, len(x)) == naive_neighbors(x, x, h, periodic, period, True)
    # the kernel gradient per pair is antisymmetric: ∇W_ij = −∇W_ji
    grad = nl.gradients()
    for i in range(0, 500, 37):
        for k in range(nl.start[i], nl.start[i + 1]):
            j = nl.index[k]
            kk = nl.start[j] + list(nl.index[nl.start[j]:nl.start[j + 1]]).index(i)
            assert np.allclose(grad[:, k], -grad[:, kk], rtol=1e-12, atol=0)


def test_dense_cluster_grows_buffers_and_keeps_order():
    """~190 points per cell: candidate rows (512) and the blocks' regions of hits (first
    sized at 4 per query) both overflow and are regrown; the lists still equal brute force, and queries given in chunks get the
    same lists in the same order."""
    rng = np.random.default_rng(11)
    x = rng.uniform(0, 0.3, (3000, 3))
    h = 0.12
    nl, _ = search(x, x, h)
    assert nl.cand_j.shape[1] > 512 and nl.hits.shape[0] > 3000 * 40
    assert csr_sets(nl, len(x)) == naive_neighbors(x, x, h, (False,) * 3, None, True)
    chunked = NeighborList(1000, h)        # queries given in chunks, with their offset
    lo = x.min(axis=0) - h
    grid = Grid(lo, x.max(axis=0) + h, h)
    cells = CellList(len(x))
    cells.build(grid, x, len(x))
    chunked.build(x[1000:2000], 1000, x, cells, True, self_offset=1000)
    def raw(lst, i):
        return lst.index[lst.start[i]:lst.start[i + 1]].tolist()
    assert [raw(chunked, i) for i in range(1000)] == [raw(nl, 1000 + i) for i in range(1000)]


@pytest.mark.parametrize("periodic", [(False, False, False), (True, False, True),
                                      (False, False, True)])
def test_one_cell_list_for_queries_and_sources_gives_the_same_lists(periodic):
    """Queries that are the sources' own cell list (the fluid list: each query's own
    candidate is dropped by position) get the lists, in the same order, of queries sorted
    into a separate cell list (dropped by index), and both equal brute force; coincident
    points stay neighbours."""
    rng = np.random.default_rng(3)
    lo, hi = np.zeros(3), np.array([0.9, 0.7, 0.5])
    x = rng.uniform(lo, hi, (1500, 3))
    x[7] = x[3]
    h = 0.11
    period = np.where(periodic, hi - lo, 0.0)
    grid = Grid(lo, hi, h, periodic, period)
    cells = CellList(len(x))
    cells.build(grid, x, len(x))
    own = NeighborList(len(x), h)
    own.build(x, len(x), x, cells, True, cells)
    other, _ = search(x, x, h, periodic, lo, hi)
    def raw(nl, i):
        return nl.index[nl.start[i]:nl.start[i + 1]].tolist()
    assert [raw(own, i) for i in range(len(x))] == [raw(other, i) for i in range(len(x))]
    assert csr_sets(own, len(x)) == naive_neighbors(x, x, h, periodic, period, True)
    assert 7 in raw(own, 3) and 3 not in raw(own, 3)
    assert np.array_equal(own.w_sum[:len(x)], other.w_sum[:len(x)])


@pytest.mark.parametrize("periodic", [(False, False, False), (True, False, True)])
def test_cell_ids_are_floor_of_the_offset_clamped_or_wrapped(periodic):
    """Points inside, outside and exactly on cell faces get floor((x − origin)/cell) per
    axis, clamped into the grid, or wrapped on a periodic axis; the linear index is
    (cx·ny + cy)·nz + cz."""
    rng = np.random.default_rng(5)
    lo, hi = np.array([-0.3, 0.0, 0.1]), np.array([0.9, 0.7, 0.8])
    grid = Grid(lo, hi, 0.1, periodic, np.where(periodic, hi - lo, 0.0))
    top = grid.origin + grid.cell * grid.dims
    x = rng.uniform(grid.origin - 0.35, top + 0.35, (4000, 3))
    x[:500] = grid.origin + grid.cell * rng.integers(-3, grid.dims + 3, (500, 3))   # on faces
    x[500] = np.nextafter(grid.origin, -np.inf)
    cid = np.zeros(len(x), dtype=np.int32)
    cell_ids(x, len(x), grid.origin, grid.cell, grid.dims, grid.periodic, cid)
    c = np.floor((x - grid.origin) / grid.cell).astype(np.int64)
    c = np.where(grid.periodic, np.mod(c, grid.dims), np.clip(c, 0, grid.dims - 1))
    assert np.array_equal(cid, (c[:, 0] * grid.dims[1] + c[:, 1]) * grid.dims[2] + c[:, 2])
    assert cid.min() >= 0 and cid.max() < grid.ncells


def test_bounding_box_folds_into_the_given_bounds_and_skips_nan():
    rng = np.random.default_rng(6)
    x = rng.normal(size=(1001, 3))
    x[17, 1] = np.nan
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    bounding_box(x, len(x), lo, hi)
    assert np.array_equal(lo, np.nanmin(x, axis=0)) and np.array_equal(hi, np.nanmax(x, axis=0))
    lo2, hi2 = np.full(3, -50.0), np.full(3, 50.0)      # already wider: unchanged
    bounding_box(x, len(x), lo2, hi2)
    assert (lo2 == -50.0).all() and (hi2 == 50.0).all()


@pytest.mark.parametrize("cols", [1, 2, 3, 5])
def test_permute_rows_gathers_the_first_n_rows_and_leaves_the_rest(cols):
    rng = np.random.default_rng(cols)
    a = rng.normal(size=(300, cols))
    order = rng.permutation(250).astype(np.int32)
    want = a.copy()
    want[:250] = a[order]
    permute_rows(a, order, 250, np.empty_like(a))
    assert np.array_equal(a, want)


def walked_blocks(cell_start, ncells, target):
    """cell_blocks' split by a walk over every cell."""
    out, c = [], 0
    while c < ncells:
        while c < ncells and cell_start[c + 1] == cell_start[c]:
            c += 1
        if c == ncells:
            break
        lo = c
        while c < ncells and cell_start[c + 1] - cell_start[lo] < target:
            c += 1
        c = min(c + 1, ncells)
        out.append((lo, c))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_cell_blocks_hold_target_points_from_the_first_non_empty_cell(seed):
    """Each block starts at a non-empty cell and ends at the first cell that brings it to
    ≥ target points (the last block takes the rest): the split of a walk over every cell."""
    rng = np.random.default_rng(seed)
    ncells = int(rng.integers(1, 400))
    counts = rng.integers(0, 9, ncells) * (rng.random(ncells) < rng.random())   # empty runs
    if seed == 0:
        counts[:] = 0                                                           # no points
    cell_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    target = int(rng.integers(1, 40))
    blocks = np.zeros((ncells + 2, 2), dtype=np.int64)
    nb = cell_blocks(cell_start, ncells, target, blocks)
    assert [tuple(b) for b in blocks[:nb].tolist()] == walked_blocks(cell_start, ncells, target)
    for lo, hi in blocks[:max(nb - 1, 0)]:
        assert cell_start[hi] - cell_start[lo] >= target > cell_start[hi - 1] - cell_start[lo]


@pytest.mark.parametrize("period", [2 * np.pi, 1.0, 0.45, 0.25])
def test_min_image_by_selects_is_the_rounded_image_bit_for_bit(period):
    """min_image's selects give d − P·rint(d/P), signed zeros included, for every |d| ≤ 1.25 P
    (the reach build_scene guarantees), around ±P/2 and ±P to the last bit too."""
    rng = np.random.default_rng(3)
    half = 0.5 * period
    edges = [0.0, -0.0, half, -half, period, -period, 1.25 * period, -1.25 * period, 5e-324]
    near = [np.nextafter(e, s * np.inf) for e in edges for s in (1, -1)]
    d = np.concatenate([rng.uniform(-1.25 * period, 1.25 * period, 4000), edges, near])
    d = d[np.abs(d) <= 1.25 * period]
    got = np.array([min_image(float(v), period, True) for v in d])
    want = d - period * np.rint(d / period)
    assert np.array_equal(got.view(np.int64), want.view(np.int64))
    assert np.array_equal(np.array([min_image(float(v), period, False) for v in d]), d)


@pytest.mark.parametrize("shrink, ok", [(0.9, True), (0.8, False)])
def test_particles_beyond_an_eighth_of_a_period_are_refused(shrink, ok):
    """The 16³ Taylor–Green lattice fills [0, 2π)³; a periodic box of 0.9 or 0.8 of that
    leaves it 11 % or 25 % of the period outside: within the minimum image's reach, or not."""
    scene = load_scene("taylor_green_3d", [("scale", "ci")])
    scene["periodic"]["max"] = [shrink * 2 * np.pi] * 3
    if ok:
        assert len(build_scene(scene)["x"]) == 16 ** 3
    else:
        with pytest.raises(ConfigError, match="fluid_blocks: .* periodic axis 0"):
            build_scene(scene)


def test_a_moving_solid_in_a_periodic_scene_is_refused():
    scene = load_scene("falling_blocks", [("scale", "ci")])
    scene["periodic"].update(axes=[True, False, False], min=[-50.0, 0.0, 0.0],
                             max=[50.0, 0.0, 0.0])
    with pytest.raises(ConfigError, match="boundaries: a moving solid .* periodic on axis 0"):
        build_scene(scene)


def test_an_emitter_beyond_the_periodic_box_is_refused():
    """The ci tunnel's emitter spans z = −4…4 m: a periodic z box of −3…3 m leaves it 1 m out,
    beyond the 0.75 m an eighth of the period allows."""
    with pytest.raises(ConfigError, match="emitter: .* periodic axis 2"):
        load_scene("hemisphere_tunnel", [("scale", "ci"), ("periodic.axes", [False, False, True]),
                                         ("periodic.min", [0.0, 0.0, -3.0]),
                                         ("periodic.max", [0.0, 0.0, 3.0])])


def test_short_periodic_axis_is_rejected():
    with pytest.raises(ValueError, match="periodic axis"):
        Grid([0, 0, 0], [1, 1, 0.2], 0.1, (False, False, True), [0, 0, 0.2])


@pytest.mark.parametrize("periodic", [(False, False, False), (True, False, True)])
def test_stored_w_and_grad_are_the_kernel_at_each_pair(periodic):
    """Per pair, ∇W = f·x_ij equals cubic_grad_factor evaluated directly, bit for bit, and
    the kept sum w_sum_i = W(0) + Σ_j W_ij (list order) equals cubic_w summed the same way,
    on the vectorised (no periodic axis) and on the periodic path; coincident points (r = 0)
    get W(0) and ∇W = 0."""
    from sph.kernels import cubic_grad_factor, cubic_w
    rng = np.random.default_rng(11)
    lo, hi = np.zeros(3), np.array([1.0, 0.8, 0.6])
    x = rng.uniform(lo, hi, (700, 3))
    x[1] = x[0]                                    # a coincident pair
    h = 0.13
    nl, period = search(x, x, h, periodic, lo, hi)
    grad = nl.gradients()              # f per pair, times x_ij rebuilt by pair_gradient
    for i in range(len(x)):
        s = cubic_w(0.0, h)
        for k in range(nl.start[i], nl.start[i + 1]):
            d = x[i] - x[nl.index[k]]
            for a in range(3):
                if periodic[a]:
                    d[a] -= period[a] * np.rint(d[a] / period[a])
            r = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
            s += cubic_w(r, h)
            assert np.array_equal(grad[:, k], cubic_grad_factor(r, h) * d)
        assert nl.w_sum[i] == s
    k0 = int(nl.start[0]) + nl.index[nl.start[0]:nl.start[1]].tolist().index(1)
    assert not grad[:, k0].any()