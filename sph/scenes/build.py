"""Particle sets of a validated scene: fluid lattice, initial velocity, boundary samples."""
import math

import numpy as np

from ..boundary import boundary_volumes, sample_shape
from ..boundary.volumes import wall_density_factor
from ..schema import ConfigError


# Gap (in spacings d) at which a lattice layer beside a wall starts at ρ0: one spacing, as a
# fluid layer (the boundary volumes carry the wall density factor γ that makes it so).
WALL_GAP = 1.0


def _axis_points(lo, hi, d, placement):
    L = hi - lo
    if placement == "centered":
        n = max(1, int(round(L / d)))
        return lo + d * (np.arange(n) + 0.5)
    if placement == "wall_fitted":
        # as many layers as fit WALL_GAP·d from both faces, the leftover split evenly
        n = max(1, int(math.floor((L - 2 * WALL_GAP * d) / d + 1e-6)) + 1)
        return lo + 0.5 * (L - (n - 1) * d) + d * np.arange(n)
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


def perturbation(seed, stream, n, amplitude, spacing):
    """Seeded offsets (n×3, m) of ensemble member `seed`: each component uniform in
    [−amplitude·d, amplitude·d). Stream 0 is the initial fluid, stream k + 1 the emitter's
    layer k, so a member is the same whatever the run's checkpoints. Seed 0: none (zeros)."""
    if seed == 0 or amplitude == 0.0 or n == 0:
        return np.zeros((n, 3))
    rng = np.random.default_rng([seed, stream])
    return rng.uniform(-amplitude * spacing, amplitude * spacing, size=(n, 3))


def taylor_green_velocity(x, amplitude, period, viscosity=0.0, time=0.0):
    """The Taylor–Green vortex at x (n×3, m/s): U e^(−2νk²t) (sin kx cos ky, −cos kx sin ky, 0),
    k = 2π/L; an exact Navier–Stokes solution (the scene's start at t = 0, its answer later)."""
    k = 2 * math.pi / period
    a = amplitude * math.exp(-2 * viscosity * k * k * time)
    u = np.zeros((len(x), 3))
    u[:, 0] = a * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])
    u[:, 1] = -a * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])
    return u


def taylor_green_3d_velocity(x, amplitude, period):
    """The 3-D Taylor–Green vortex of Brachet et al. (1983) at x (n×3, m/s), k = 2π/L:
    U (sin kx cos ky cos kz, −cos kx sin ky cos kz, 0). Divergence-free; its mean energy
    per unit mass is U²/8. Not a steady solution: at Re = U/(kν) = 1600 it becomes
    turbulent, its dissipation rate peaking near t ≈ 9/(kU)."""
    k = 2 * math.pi / period
    c = np.cos(k * x[:, 2])
    u = np.zeros((len(x), 3))
    u[:, 0] = amplitude * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1]) * c
    u[:, 1] = -amplitude * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1]) * c
    return u


def initial_velocity(scene, x, v):
    iv = scene["initial_velocity"]
    if iv["type"] == "rigid_rotation":
        om = np.array(iv["angular_velocity"])
        v += np.cross(om, x - np.array(iv["center"]))
    elif iv["type"] == "taylor_green":
        v[:, :2] += taylor_green_velocity(x, iv["amplitude"], iv["period"])[:, :2]
    elif iv["type"] == "taylor_green_3d":
        v += taylor_green_3d_velocity(x, iv["amplitude"], iv["period"])


def periodic_reach(per, a):
    """(lo, hi): where particles may lie on periodic axis a, the box grown by an eighth of its
    period on each side (sph.neighbors.min_image is exact for displacements ≤ 1.25 periods)."""
    lo, hi = per["min"][a], per["max"][a]
    slack = (hi - lo) / 8
    return lo - slack, hi + slack


def check_periodic_box(per, x, xb, moving):
    """Every fluid and solid particle lies within an eighth of a period of the periodic box on
    its periodic axes: the neighbour search's minimum image (sph.neighbors.min_image) holds
    for displacements up to 1.25 periods. The fluid is wrapped into the box as it moves;
    solids are not, so a periodic scene's solids must be static."""
    for a in range(3):
        if not per["axes"][a]:
            continue
        if moving:
            raise ConfigError(f"boundaries: a moving solid in a scene periodic on axis {a}; "
                              "solids are not wrapped into the periodic box, so they must be "
                              "static there")
        lo, hi = periodic_reach(per, a)
        for what, p in (("fluid_blocks", x), ("boundaries", xb)):
            if len(p) and (p[:, a].min() < lo or p[:, a].max() > hi):
                raise ConfigError(f"{what}: its particles span {p[:, a].min():g}–"
                                  f"{p[:, a].max():g} m on periodic axis {a}, beyond the periodic "
                                  f"box {per['min'][a]:g}–{per['max'][a]:g} m by more than an "
                                  f"eighth of its period; allowed: within {lo:g}–{hi:g} m")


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
    x += perturbation(scene["seed"], 0, len(x), scene["perturbation"], d)
    initial_velocity(scene, x, v)
    pts, body, gamma = [], [], []
    for n, shape in enumerate(scene["boundaries"]):
        p, sheets = sample_shape(shape, scene["boundary_spacing"] * r, 4 * r)
        pts.append(p)
        body.append(np.full(len(p), n, dtype=np.int32))
        gamma.append(np.full(len(p), wall_density_factor(sheets, scene["boundary_spacing"])))
    xb = np.concatenate(pts) if pts else np.zeros((0, 3))
    body = np.concatenate(body) if body else np.zeros(0, dtype=np.int32)
    gamma = np.concatenate(gamma) if gamma else np.zeros(0)
    # volume groups: the static solids together (where two touch, each sees the other's
    # particles), every moving solid on its own (its neighbours change as it moves)
    moving = np.array([shape.get("motion", "static") != "static" for shape in scene["boundaries"]],
                      dtype=bool)
    group = np.where(moving[body], body, -1) if len(body) else body
    vol_b = boundary_volumes(xb, group, gamma, 4 * r) if len(xb) else np.zeros(0)
    check_periodic_box(scene["periodic"], x, xb, moving.any())
    return {"x": np.ascontiguousarray(x), "v": np.ascontiguousarray(v),
            "xb": np.ascontiguousarray(xb), "body": body, "vol_b": vol_b,
            "moving": bool(moving.any())}
