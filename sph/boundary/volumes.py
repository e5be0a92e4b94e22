"""Akinci boundary volumes V_b = γ / (W(0) + Σ_k W_bk), the sum over the particles of the
same volume group (all static solids together; each moving solid on its own), with γ the
wall density factor of the solid's sampling (wall_density_factor)."""
import functools

import numpy as np

from ..kernels import cubic_w
from ..neighbors import CellList, Grid, NeighborList
from ..jit import pnjit, prange


@pnjit
def _volumes(n, w_sum, out):
    """1 / (W(0) + Σ_k W_bk): w_sum of a self-excluding list."""
    for i in prange(n):
        out[i] = 1.0 / w_sum[i]


CHUNK = 32768   # query points per neighbour list: bounds the set-up's memory


@functools.lru_cache(maxsize=None)
def wall_density_factor(sheets, spacing=1.0):
    """γ: the factor on Akinci's V_b that makes a cubic fluid lattice (spacing d, mass ρ0 d³)
    whose first layer lies one spacing d from a flat wall of `sheets` sheets, sampled and
    stacked `spacing`·r apart (r = d/2), start at ρ0 there. A constant of the kernel and the
    sampling (cubic spline, h = 2d, spacing r: 0.699 for one sheet, 1.095 for two), computed
    here on a flat patch (r = 1). With one sheet and γ = 1 that layer starts 6.4 % over ρ0
    (edges 11 %, corners 15 %), and the first density solve expels the excess in one step:
    the start-up eruption."""
    r, d, h = 1.0, 2.0, 4.0
    s = spacing * r
    g = np.arange(-24, 25) * s                               # the wall: y = 0, −s, ...
    wall = np.concatenate([np.stack(np.meshgrid(g, [-k * s], g, indexing="ij"), axis=-1)
                           .reshape(-1, 3) for k in range(sheets)])
    f = np.arange(-12, 13) * d                               # the fluid: y = d, 2d, ...
    fluid = np.stack(np.meshgrid(f, d * np.arange(1, 5), f, indexing="ij"), axis=-1).reshape(-1, 3)
    w = np.vectorize(lambda q: cubic_w(q, h))
    near = wall[np.linalg.norm(wall[:, [0, 2]], axis=1) < 2 * h]   # their sums see a full sheet
    vol = 1.0 / np.array([w(np.linalg.norm(wall - p, axis=1)).sum() for p in near])
    x = np.array([0.0, d, 0.0])
    fluid_part = d ** 3 * w(np.linalg.norm(fluid - x, axis=1)).sum()     # ÷ ρ0, self included
    wall_part = (vol * w(np.linalg.norm(near - x, axis=1))).sum()
    return float((1.0 - fluid_part) / wall_part)


def boundary_volumes(xb, group, gamma, support):
    """Per-particle V_b = γ_b / (W(0) + Σ_k W_bk), the sum over each volume group on its own
    (queries in chunks, so memory stays small); gamma: γ per particle (its body's sheets)."""
    vol = np.zeros(len(xb))
    for b in np.unique(group):
        sel = np.flatnonzero(group == b)
        pts = np.ascontiguousarray(xb[sel])
        grid = Grid(pts.min(axis=0) - support, pts.max(axis=0) + support, support)
        cells = CellList(len(pts))
        cells.build(grid, pts, len(pts))
        nl = NeighborList(min(len(pts), CHUNK), support, pairs_per_point=64)
        out = np.zeros(len(pts))
        for lo in range(0, len(pts), CHUNK):
            q = pts[lo:lo + CHUNK]
            nl.build(q, len(q), pts, cells, True, self_offset=lo)
            _volumes(len(q), nl.w_sum, out[lo:lo + CHUNK])
        vol[sel] = gamma[sel] * out
    return vol
