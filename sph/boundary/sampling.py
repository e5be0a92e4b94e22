"""Surface samples of analytic solids at spacing ≤ s (vectorised NumPy, set-up only)."""
import math

import numpy as np


def _grid_face(origin, u, v, lu, lv, s):
    """Points origin + a·u + b·v on a rectangle lu × lv at spacing ≤ s (edges included)."""
    nu = max(1, math.ceil(lu / s))
    nv = max(1, math.ceil(lv / s))
    a = np.linspace(0.0, lu, nu + 1)
    b = np.linspace(0.0, lv, nv + 1)
    A, B = np.meshgrid(a, b, indexing="ij")
    return origin + A.reshape(-1, 1) * u + B.reshape(-1, 1) * v


def _unique(points, s):
    key = np.round(points / (1e-3 * s)).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return points[np.sort(idx)]


def box_surface(lo, hi, s, skip_top=False, skip_end=False):
    """The six faces of the box [lo, hi] (skip_top: none at y = hi; skip_end: none at x = hi)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    L = hi - lo
    e = np.eye(3)
    faces = []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for side in (0, 1):
            if side == 1 and ((skip_top and axis == 1) or (skip_end and axis == 0)):
                continue
            o = lo.copy()
            o[axis] = hi[axis] if side else lo[axis]
            faces.append(_grid_face(o, e[u], e[v], L[u], L[v], s))
    return _unique(np.concatenate(faces), s)


def disk(center, radius, s, axis=1):
    """Concentric rings filling a disk of the given radius, normal along axis."""
    center = np.asarray(center, float)
    pts = [center[None, :]]
    nr = max(1, math.ceil(radius / s))
    u, v = [a for a in range(3) if a != axis]
    for k in range(1, nr + 1):
        rr = radius * k / nr
        nt = max(6, math.ceil(2 * math.pi * rr / s))
        t = 2 * math.pi * np.arange(nt) / nt
        p = np.repeat(center[None, :], nt, axis=0)
        p[:, u] += rr * np.cos(t)
        p[:, v] += rr * np.sin(t)
        pts.append(p)
    return np.concatenate(pts)


def sphere(center, radius, s, upper_only=False):
    """Fibonacci points on a sphere (upper_only: the dome y ≥ centre, with rings to its rim)."""
    center = np.asarray(center, float)
    n = max(12, math.ceil(4 * math.pi * radius * radius / (s * s) * 1.15))
    k = np.arange(n) + 0.5
    y = 1 - 2 * k / n
    rho = np.sqrt(1 - y * y)
    phi = math.pi * (3 - math.sqrt(5)) * k
    p = np.stack([rho * np.cos(phi), y, rho * np.sin(phi)], axis=1)
    if upper_only:
        p = p[p[:, 1] >= 0]
    return center + radius * p


def cylinder_surface(center, radius, height, s, axis=1):
    """Lateral surface and both caps of a cylinder whose base centre is center."""
    center = np.asarray(center, float)
    u, v = [a for a in range(3) if a != axis]
    nt = max(6, math.ceil(2 * math.pi * radius / s))
    nh = max(1, math.ceil(height / s))
    t = 2 * math.pi * np.arange(nt) / nt
    hh = np.linspace(0, height, nh + 1)
    T, H = np.meshgrid(t, hh, indexing="ij")
    p = np.repeat(center[None, :], T.size, axis=0)
    p[:, u] += radius * np.cos(T.ravel())
    p[:, v] += radius * np.sin(T.ravel())
    p[:, axis] += H.ravel()
    top = center.copy()
    top[axis] += height
    return np.concatenate([p, disk(center, radius - s, s, axis), disk(top, radius - s, s, axis)])


# Sheets s apart that sample each solid, on its solid side: one sheet lets a particle that
# overshoots at impact slip through (the thin-tank run-up at the far wall did, by 0.05 d);
# a second sheet behind it stops that. Solid blocks: nested shells down to one support deep.
SHEETS = {"box_walls": 2, "cylinder_walls": 2, "sphere": 2, "hemisphere": 2}


def block_shells(s, support):
    """Nested shells s apart that fill a solid block to one support deep."""
    return int(support / s + 1e-9) + 1


def sample_shape(shape, s, support):
    """(boundary points, number of sheets) for one validated shape table, sampled at spacing
    s; support: the kernel's h, the depth of a solid block's shells."""
    t = shape["type"]
    if t == "box_walls":
        lo, hi = np.asarray(shape["min"], float), np.asarray(shape["max"], float)
        outer_lo, outer_hi = lo - s, hi + s           # the second sheet outside the tank
        if shape["open_top"]:
            outer_hi[1] = hi[1]
        if shape["open_end"]:
            outer_hi[0] = hi[0]
        return np.concatenate([box_surface(lo, hi, s, skip_top=shape["open_top"],
                                           skip_end=shape["open_end"]),
                               box_surface(outer_lo, outer_hi, s, skip_top=shape["open_top"],
                                           skip_end=shape["open_end"])]), SHEETS[t]
    if t == "box":
        # a solid block: nested shells r apart down to one support deep, so a fast particle
        # that crosses the surface still meets boundary density (no tunnelling)
        lo, hi = np.asarray(shape["min"], float), np.asarray(shape["max"], float)
        shells = []
        for k in range(block_shells(s, support)):
            a, b = lo + k * s, hi - k * s
            if np.any(b - a < s):
                break
            shells.append(box_surface(a, b, s))
        return np.concatenate(shells), len(shells)
    if t == "sphere":
        c, R = shape["center"], shape["radius"]
        return np.concatenate([sphere(c, R, s), sphere(c, max(R - s, 0.5 * s), s)]), SHEETS[t]
    if t == "hemisphere":
        # the dome alone: it stands on another solid, whose surface is its base (a base disk
        # there would count the floor's density twice); its second sheet inside
        c, R = shape["center"], shape["radius"]
        return np.concatenate([sphere(c, R, s, upper_only=True),
                               sphere(c, max(R - s, 0.5 * s), s, upper_only=True)]), SHEETS[t]
    if t == "cylinder_walls":
        c, R, H = np.asarray(shape["center"], float), shape["radius"], shape["height"]
        below = c - np.array([0.0, s, 0.0])
        return np.concatenate([cylinder_surface(c, R, H, s),
                               cylinder_surface(below, R + s, H + 2 * s, s)]), SHEETS[t]
    raise ValueError(f"unknown shape {t}")
