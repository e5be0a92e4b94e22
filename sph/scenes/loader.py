"""Read a scene file, apply its scale preset and --set overrides, validate."""
import copy
import os
from pathlib import Path

import yaml

from ..schema import ConfigError, set_dotted, validate
from .. import turbulence
from .schema import scene_schema

SCENES_DIR = Path(os.environ.get("SPH_SCENES_DIR",
                                 Path(__file__).resolve().parents[2] / "config" / "scenes"))


def list_scenes():
    return sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))


def _read(name):
    path = Path(name)
    if not (path.suffix in (".yaml", ".yml") and path.is_file()):
        path = SCENES_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ConfigError(f"scene: unknown scene {name!r}; available: {', '.join(list_scenes())}")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise ConfigError(f"scene {path}: not valid YAML ({e.__class__.__name__})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"scene {path}: expected a table of keys")
    return data


def parse_override(text):
    """'a.b=value' -> ('a.b', YAML-parsed value)."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected key=value")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise ConfigError(f"--set {text!r}: empty key")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        value = raw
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
        raise ConfigError(f"scale: invalid value {scale!r}; allowed: a preset name (str)")
    if scales:
        if scale not in scales:
            raise ConfigError(f"scale: invalid value {scale!r}; allowed: one of {', '.join(scales)}")
        preset = scales[scale] or {}
        if not isinstance(preset, dict):
            raise ConfigError(f"scales.{scale}: expected a table of dotted keys")
        for key, value in preset.items():
            set_dotted(raw, key, copy.deepcopy(value))
    elif scale != "default":
        raise ConfigError(f"scale: invalid value {scale!r}; this scene has no presets (allowed: default)")
    raw["scale"] = scale
    for key, value in overrides:
        set_dotted(raw, key, value)
    if method is not None:
        raw.setdefault("turbulence", {})
        if not isinstance(raw["turbulence"], dict):
            raise ConfigError("turbulence: expected a table")
        raw["turbulence"]["method"] = method
    scene = validate(scene_schema(), raw)
    scene["turbulence"]["method"] = turbulence.canonical(scene["turbulence"]["method"])
    check_scene(scene)
    return scene


def check_scene(scene):
    """Cross-key checks that a per-key range cannot express."""
    s = scene["solver"]
    for what in ("density", "divergence"):
        lo, hi = s[f"{what}_min_iterations"], s[f"{what}_max_iterations"]
        if lo > hi:
            raise ConfigError(f"solver.{what}_min_iterations: {lo} exceeds "
                              f"solver.{what}_max_iterations = {hi}")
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
    per = scene["periodic"]
    for a in range(3):
        if per["axes"][a] and per["max"][a] <= per["min"][a]:
            raise ConfigError(f"periodic.max: axis {a} is periodic, so periodic.max must exceed "
                              f"periodic.min there")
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
