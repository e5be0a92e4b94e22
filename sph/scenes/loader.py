"""Read a scene file, apply its scale preset and --set overrides, validate."""
import copy
import functools
import math
import os
import re
from pathlib import Path

import yaml

from ..schema import ConfigError, join_key, key_name, set_dotted, shown, validate
from .. import turbulence
from ..boundary.sampling import block_shells
from .build import periodic_reach
from .schema import scene_schema

# Most fluid (or boundary) particles a scene may ask for: far above every shipped scale (the
# paper's hemisphere tunnel emits ~0.4 M), far below a typo such as end_time = 100000.0 on an
# emitter scene or particle_radius = 0.0001, which would otherwise die in an allocation.
MAX_PARTICLES = 20_000_000
# 1e5, -1e-3, 1.0e5: numbers to a reader, but strings to YAML 1.1 (it wants a dot and a signed
# exponent)
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")

SCENES_DIR = Path(os.environ.get("SPH_SCENES_DIR",
                                 Path(__file__).resolve().parents[2] / "config" / "scenes"))


def list_scenes():
    return sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))


def _is_file(path):
    """Path.is_file, False for a name the system cannot hold (too long, a NUL in it)."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False


def _read(name):
    path = Path(name)
    if not (path.suffix in (".yaml", ".yml") and _is_file(path)):
        path = SCENES_DIR / f"{name}.yaml"
    if not _is_file(path):
        raise ConfigError(f"scene: unknown scene {shown(str(name))}; available: {', '.join(list_scenes())}")
    stat = path.stat()
    return copy.deepcopy(_parse(str(path.resolve()), stat.st_mtime_ns, stat.st_size))


@functools.lru_cache(maxsize=64)
def _parse(path, mtime_ns, size):
    """A scene file's table, parsed once per version of the file (a study loads each scene
    file for hundreds of runs when it plans them)."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as e:
        raise ConfigError(f"scene {shown(path)}: not valid YAML ({e.__class__.__name__})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"scene {shown(path)}: expected a table of keys")
    return data


def parse_override(text):
    """'a.b=value' -> ('a.b', YAML-parsed value)."""
    if "=" not in text:
        raise ConfigError(f"--set {shown(text)}: expected key=value")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise ConfigError(f"--set {shown(text)}: empty key")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        value = raw
    if isinstance(value, str) and _NUMBER.fullmatch(value.strip()):
        value = float(value)
    return key, value


def load_scene(name, overrides=(), method=None):
    """Validated scene table. overrides: iterable of (dotted key, value); method wins over file."""
    raw = _read(name) if isinstance(name, (str, Path)) else copy.deepcopy(name)
    overrides = list(overrides)
    scale = raw.get("scale", "default")
    for key, value in overrides:
        if key == "scale":
            scale = value
    scales = raw.get("scales") or {}
    if not isinstance(scales, dict):
        raise ConfigError("scales: expected a table of presets")
    if not isinstance(scale, str):
        raise ConfigError(f"scale: invalid value {shown(scale)}; allowed: a preset name (str)")
    if scales:
        if scale not in scales:
            raise ConfigError(f"scale: invalid value {shown(scale)}; allowed: one of {', '.join(map(key_name, scales))}")
        _check_presets(raw, scales, scale)
        for key, value in (scales[scale] or {}).items():
            set_dotted(raw, key, copy.deepcopy(value))
    elif scale != "default":
        raise ConfigError(f"scale: invalid value {shown(scale)}; this scene has no presets (allowed: default)")
    raw["scale"] = scale
    for key, value in overrides:
        set_dotted(raw, key, value)
    if method is not None:
        raw.setdefault("turbulence", {})
        if not isinstance(raw["turbulence"], dict):
            raise ConfigError("turbulence: expected a table")
        raw["turbulence"]["method"] = method
    table = raw.get("turbulence")
    chosen = turbulence.check_keys(table) if isinstance(table, dict) else None
    scene = validate(scene_schema(chosen), raw)
    scene["turbulence"] = turbulence.own_params(scene["turbulence"])
    check_scene(scene)
    return scene


def _check_presets(raw, scales, chosen):
    """Every preset, not only the chosen one, gives valid keys and values (a typo in the
    paper preset is found on the first ci run)."""
    for name, preset in scales.items():
        if preset is None:
            continue
        if not isinstance(preset, dict):
            raise ConfigError(f"{join_key('scales', name)}: expected a table of dotted keys")
        if name == chosen:
            continue
        trial = copy.deepcopy(raw)
        for key, value in preset.items():
            set_dotted(trial, key, copy.deepcopy(value))
        trial["scale"] = name
        try:
            validate(scene_schema(), trial)
        except ConfigError as e:
            raise ConfigError(f"{join_key('scales', name)}: {e}") from None


def check_scene(scene):
    """Cross-key checks that a per-key range cannot express."""
    s = scene["solver"]
    for what in ("density", "divergence"):
        lo, hi = s[f"{what}_min_iterations"], s[f"{what}_max_iterations"]
        if lo > hi:
            raise ConfigError(f"solver.{what}_min_iterations: {lo} exceeds "
                              f"solver.{what}_max_iterations = {hi}")
    so = scene["solver"]
    if so["shifting"] and not so["allow_tension"]:
        raise ConfigError("solver.shifting: needs solver.allow_tension (a fluid without a free "
                          "surface): shifting would move particles out through a free surface")
    if not so["density_solve"] and not (so["shifting"] and so["divergence_solve"]):
        raise ConfigError("solver.density_solve: false needs solver.shifting and "
                          "solver.divergence_solve: without the constant-density solve, the "
                          "divergence-free solve keeps v incompressible and shifting keeps the "
                          "particles spread")
    if scene["min_time_step"] > scene["max_time_step"]:
        raise ConfigError(f"min_time_step: {scene['min_time_step']} exceeds max_time_step "
                          f"{scene['max_time_step']}")
    boxes = [("boundaries", n, b) for n, b in enumerate(scene["boundaries"])] + \
            [("fluid_blocks", n, b) for n, b in enumerate(scene["fluid_blocks"])]
    for group, n, b in boxes:
        if "min" in b and any(lo >= hi for lo, hi in zip(b["min"], b["max"])):
            raise ConfigError(f"{group}.{n}.max: {b['max']} must exceed {group}.{n}.min = {b['min']} "
                              f"on every axis")
    if not scene["fluid_blocks"] and not scene["emitter"]["enabled"]:
        raise ConfigError("fluid_blocks: the scene has no fluid (give a block or an emitter)")
    _check_particle_count(scene)
    rb = scene["removal_box"]
    if rb["enabled"]:
        # fluid that starts (or is emitted) wholly outside the removal box is removed at once
        regions = [(f"fluid_blocks.{n}", _block_bounds(b)) for n, b in
                   enumerate(scene["fluid_blocks"])]
        em = scene["emitter"]
        if em["enabled"]:
            o = em["origin"]
            regions.append(("emitter", (o, [o[0], o[1] + em["height"], o[2] + em["width"]])))
        for what, (lo, hi) in regions:
            if any(hi[a] < rb["min"][a] or lo[a] > rb["max"][a] for a in range(3)):
                raise ConfigError(f"removal_box: {what} ({_fmt3(lo)}–{_fmt3(hi)}) lies wholly "
                                  f"outside the removal box {_fmt3(rb['min'])}–{_fmt3(rb['max'])}, "
                                  f"so its fluid would be removed at the first step")
    per = scene["periodic"]
    for a in range(3):
        if per["axes"][a] and per["max"][a] <= per["min"][a]:
            raise ConfigError(f"periodic.max: axis {a} is periodic, so periodic.max must exceed "
                              f"periodic.min there")
        support = 4 * scene["particle_radius"]          # h = 4r (the neighbour grid's cell)
        if per["axes"][a] and per["max"][a] - per["min"][a] < 3 * support:
            raise ConfigError(f"periodic: axis {a}'s period {per['max'][a] - per['min'][a]:g} m is "
                              f"under 3 kernel supports (3·4r = {3 * support:g} m at "
                              f"particle_radius {scene['particle_radius']:g} m); allowed: a "
                              f"longer period or a smaller particle_radius")
        em = scene["emitter"]                           # build_scene checks the rest
        if per["axes"][a] and em["enabled"]:
            span = (em["origin"][a], em["origin"][a] + (0.0, em["height"], em["width"])[a])
            lo, hi = periodic_reach(per, a)
            if span[0] < lo or span[1] > hi:
                raise ConfigError(f"emitter: it spans {span[0]:g}–{span[1]:g} m on periodic "
                                  f"axis {a}, beyond the periodic box {per['min'][a]:g}–"
                                  f"{per['max'][a]:g} m by more than an eighth of its period")
    walls = [b for b in scene["boundaries"] if b["type"] == "box_walls"]
    for n, blk in enumerate(scene["fluid_blocks"]):
        if blk["type"] != "box":
            continue
        for w in walls:
            inside = all(w["min"][a] <= blk["min"][a] and blk["max"][a] <= w["max"][a]
                         for a in range(3))
            if not inside:
                raise ConfigError(f"fluid_blocks.{n}: block {blk['min']}–{blk['max']} lies outside "
                                  f"its tank {w['min']}–{w['max']}")


def _block_bounds(blk):
    if blk["type"] == "box":
        return blk["min"], blk["max"]
    c, R = blk["center"], blk["radius"]
    return [c[0] - R, c[1], c[2] - R], [c[0] + R, c[1] + blk["height"], c[2] + R]


def _fmt3(v):
    return "[" + ", ".join(f"{x:g}" for x in v) + "]"


def _check_particle_count(scene):
    """Upper estimates of the fluid (lattice + everything the emitter emits by end_time, as
    the engine allocates it up front) and boundary particle counts, against MAX_PARTICLES."""
    r = scene["particle_radius"]
    d = 2 * r
    blocks = 0.0
    for blk in scene["fluid_blocks"]:
        if blk["type"] == "box":
            blocks += math.prod(abs(hi - lo) / d + 1 for lo, hi in zip(blk["min"], blk["max"]))
        else:
            blocks += (2 * blk["radius"] / d + 1) ** 2 * (blk["height"] / d + 1)
    emitted = 0.0
    em = scene["emitter"]
    if em["enabled"]:   # as Emitter.capacity: (floor(end_time / (d/U)) + 2) layers of ny × nz
        layer = max(1.0, round(em["height"] / d)) * max(1.0, round(em["width"] / d))
        emitted = (scene["end_time"] / (d / em["speed"]) + 2) * layer
    if blocks + emitted > MAX_PARTICLES:
        if emitted > blocks:
            raise ConfigError(
                f"emitter: would emit up to {emitted:.3g} fluid particles by end_time = "
                f"{scene['end_time']:g} s (speed {em['speed']:g} m/s, particle_radius {r:g} m); "
                f"allowed: at most {MAX_PARTICLES:.3g} fluid particles (shorten end_time, "
                f"shrink the window or raise particle_radius)")
        raise ConfigError(
            f"particle_radius: {r:g} m fills fluid_blocks with about {blocks:.3g} particles; "
            f"allowed: at most {MAX_PARTICLES:.3g} fluid particles (raise particle_radius or "
            f"shrink the blocks)")
    area = 0.0
    s = scene["boundary_spacing"] * r                  # the solids' sampling (sample_shape)
    shells = block_shells(s, 4 * r)                    # a block's shells, one support deep
    for b in scene["boundaries"]:
        t = b["type"]
        if t in ("box_walls", "box"):
            e = [abs(hi - lo) + r for lo, hi in zip(b["min"], b["max"])]
            area += 2 * (e[0] * e[1] + e[1] * e[2] + e[0] * e[2]) * (shells if t == "box" else 1)
        elif t == "sphere":
            area += 4 * math.pi * (b["radius"] + r) ** 2
        elif t == "hemisphere":
            area += 3 * math.pi * (b["radius"] + r) ** 2
        elif t == "cylinder_walls":
            area += 2 * math.pi * (b["radius"] + r) * (b["height"] + b["radius"] + 2 * r)
    boundary = area / s ** 2
    if boundary > MAX_PARTICLES:
        raise ConfigError(
            f"particle_radius: {r:g} m samples the boundaries with about {boundary:.3g} "
            f"particles; allowed: at most {MAX_PARTICLES:.3g} (raise particle_radius or "
            f"boundary_spacing, or shrink the boundaries)")
