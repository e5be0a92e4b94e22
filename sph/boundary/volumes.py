"""Akinci boundary volumes V_b = 1 / (W(0) + Σ_k W_bk) over the same body's particles."""
import numpy as np

from ..kernels import cubic_w
from ..neighbors import CellList, Grid, NeighborList
from ..jit import pnjit, prange


@pnjit
def _volumes(n, w0, start, w, out):
    for i in prange(n):
        s = w0
        for k in range(start[i], start[i + 1]):
            s += w[k]
        out[i] = 1.0 / s


CHUNK = 32768   # query points per neighbour list: bounds the set-up's memory


def boundary_volumes(xb, body, support):
    """Per-particle V_b, each body on its own (queries in chunks, so memory stays small)."""
    vol = np.zeros(len(xb))
    w0 = cubic_w(0.0, support)
    for b in np.unique(body):
        sel = np.flatnonzero(body == b)
        pts = np.ascontiguousarray(xb[sel])
        grid = Grid(pts.min(axis=0) - support, pts.max(axis=0) + support, support)
        cells = CellList(len(pts))
        cells.build(grid, pts, len(pts))
        nl = NeighborList(min(len(pts), CHUNK), support, pairs_per_point=64)
        out = np.zeros(len(pts))
        for lo in range(0, len(pts), CHUNK):
            q = pts[lo:lo + CHUNK]
            nl.build(q, len(q), pts, cells, True, self_offset=lo)
            _volumes(len(q), w0, nl.start, nl.w, out[lo:lo + CHUNK])
        vol[sel] = out
    return vol
