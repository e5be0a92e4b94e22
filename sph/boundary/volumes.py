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


def boundary_volumes(xb, body, support):
    """Per-particle V_b, each body on its own."""
    vol = np.zeros(len(xb))
    w0 = cubic_w(0.0, support)
    for b in np.unique(body):
        sel = np.flatnonzero(body == b)
        pts = np.ascontiguousarray(xb[sel])
        grid = Grid(pts.min(axis=0) - support, pts.max(axis=0) + support, support)
        cells = CellList(len(pts))
        cells.build(grid, pts, len(pts))
        nl = NeighborList(len(pts), support)
        nl.build(pts, len(pts), pts, cells, True)
        out = np.zeros(len(pts))
        _volumes(len(pts), w0, nl.start, nl.w, out)
        vol[sel] = out
    return vol
