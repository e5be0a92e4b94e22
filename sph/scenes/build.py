"""Particle sets of a validated scene: fluid lattice, initial velocity, boundary samples."""
import math

import numpy as np

from ..boundary import boundary_volumes, sample_shape
from ..schema import ConfigError


# Gap (in spacings d) at which a lattice layer beside an Akinci wall sampled at spacing r
# starts at ρ0 (measured: 1.064 ρ0 at 1.0 d, 0.986 ρ0 at 1.125 d).
WALL_GAP = 1.1


def _axis_points(lo, hi, d, placement):
    L = hi - lo
    if placement == "centered":
        n = max(1, int(round(L / d)))
        return lo + d * (np.arange(n) + 0.5)
    if placement == "wall_fitted":
        n = max(1, int(math.floor((L - 2 * WALL_GAP * d) / d + 1e-6)) + 1)
        return lo + WALL_GAP * d + d * np.arange(n)
    n = max(1, int(round(L / d)) - 1)
    return lo + d * (np.arange(n) + 1.0)


def fluid_lattice(block, d):
    """Cubic lattice points of one fluid block (spacing d)."""
    if block["type"] == "box":
        axes = [_axis_points(block["min"][a], block["max"][a], d, block["placement"])
                for a in range(3)]
        X, Y, Z = np.meshgrid(*axes, indexing="ij")
        return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    c, R, H = np.array(block["center"]), block["radius"], block["height"]
    n = int(math.floor(R / d))
    g = d * (np.arange(-n, n + 1))
    ys = _axis_points(c[1], c[1] + H, d, "wall_fitted")
    X, Y, Z = np.meshgrid(g, ys, g, indexing="ij")
    p = np.stack([X.ravel() + c[0], Y.ravel(), Z.ravel() + c[2]], axis=1)
    # keep the lattice WALL_GAP·d inside the lateral surface (where a wall leaves it at ρ0)
    keep = (p[:, 0] - c[0]) ** 2 + (p[:, 2] - c[2]) ** 2 <= (R - WALL_GAP * d) ** 2
    return p[keep]


def initial_velocity(scene, x, v):
    iv = scene["initial_velocity"]
    if iv["type"] == "rigid_rotation":
        om = np.array(iv["angular_velocity"])
        v += np.cross(om, x - np.array(iv["center"]))
    elif iv["type"] == "taylor_green":
        k = 2 * math.pi / iv["period"]
        U = iv["amplitude"]
        v[:, 0] += U * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])
        v[:, 1] += -U * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])


def build_scene(scene):
    """Dict: x, v (fluid), xb, body (boundary), bodies (validated tables), vol_b."""
    r = scene["particle_radius"]
    d = 2 * r
    xs, vs = [], []
    for blk in scene["fluid_blocks"]:
        p = fluid_lattice(blk, d)
        xs.append(p)
        vs.append(np.repeat(np.array(blk["velocity"])[None, :], len(p), axis=0))
    x = np.concatenate(xs) if xs else np.zeros((0, 3))
    v = np.concatenate(vs) if vs else np.zeros((0, 3))
    if len(x) == 0 and not scene["emitter"]["enabled"]:
        raise ConfigError("fluid_blocks: the blocks hold no fluid particle at this particle_radius")
    initial_velocity(scene, x, v)
    pts, body = [], []
    for n, shape in enumerate(scene["boundaries"]):
        p = sample_shape(shape, r)
        pts.append(p)
        body.append(np.full(len(p), n, dtype=np.int64))
    xb = np.concatenate(pts) if pts else np.zeros((0, 3))
    body = np.concatenate(body) if body else np.zeros(0, dtype=np.int64)
    vol_b = boundary_volumes(xb, body, 4 * r) if len(xb) else np.zeros(0)
    return {"x": np.ascontiguousarray(x), "v": np.ascontiguousarray(v),
            "xb": np.ascontiguousarray(xb), "body": body, "vol_b": vol_b}
