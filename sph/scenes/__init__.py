"""Scene files (YAML, SI units) -> validated tables -> particle sets."""
from .loader import SCENES_DIR, load_scene, list_scenes
from .build import build_scene

__all__ = ["SCENES_DIR", "load_scene", "list_scenes", "build_scene"]
