"""Command line: python -m sph run SCENE --method M --out DIR [--set key=value ...]."""
import argparse
import sys
from pathlib import Path

from . import __version__, turbulence
from .runner import DEFAULT_CHECKPOINT_MINUTES
from .schema import ConfigError, describe, one_line, shown

EPILOG = """\
Scene keys (override any with --set dotted.key=value; values are parsed as YAML):
{keys}

Methods: {methods} (aliases: {aliases}).
Exit status: 0 on a finished run (including one recorded as diverged in run.json),
2 on bad input (nothing is written to DIR), 130 when stopped by SIGTERM/SIGINT after
writing DIR/checkpoint.npz (continue with --resume).
Outputs: DIR/energy.csv (one row per output_interval; bitwise identical across thread
counts), DIR/timing.csv (wall time per row), DIR/run.json (resolved scene, versions,
git commit, status, steps, throughput, per-phase seconds), DIR/frames/ (particle frames
as .vtp files for ParaView or pyvista, every 1/frames.fps s, indexed with their times
by frames.json and, for ParaView, frames.pvd; only when frames.fps > 0).
"""


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line (exit 2), like every other bad input."""

    def error(self, message):
        self.exit(2, f"error: {one_line(message)} (see {self.prog} --help)\n")


def _parser():
    from .scenes.schema import scene_schema
    keys = "\n".join("  " + line for line in describe(scene_schema()))
    p = _Parser(
        prog="python -m sph", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Incompressible SPH (DFSPH) with turbulence models: none (SSPH), "
                    "micropolar (MP) and velocity correction (VC).",
        epilog=EPILOG.format(keys=keys, methods=", ".join(turbulence.REGISTRY),
                             aliases=", ".join(f"{a}={b}" for a, b in turbulence.ALIASES.items())))
    p.add_argument("--version", action="version", version=f"sph {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scene", formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog=p.epilog)
    r.add_argument("scene", help="scene name in config/scenes/ or a path to a YAML file")
    r.add_argument("--method", default=None,
                   help="turbulence method: " + ", ".join(list(turbulence.REGISTRY)
                                                          + list(turbulence.ALIASES))
                        + " (default: the scene's turbulence.method)")
    r.add_argument("--out", required=True, help="output directory")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene key by its dotted path (repeatable)")
    r.add_argument("--threads", type=int, default=None, help="Numba threads (default: all cores)")
    r.add_argument("--quiet", action="store_true", help="no progress bar or progress lines")
    r.add_argument("--progress-every", type=float, default=None, metavar="SECONDS",
                   help="wall-clock seconds between progress updates (default 0.5 on a "
                        "terminal, 10 in a log or pipe; 0 = after every step)")
    r.add_argument("--resume", action="store_true",
                   help="continue from DIR/checkpoint.npz if it exists (the same resolved scene "
                        "is required); the energy curve equals an uninterrupted run's, byte for byte")
    r.add_argument("--checkpoint-every", type=float, default=DEFAULT_CHECKPOINT_MINUTES,
                   metavar="MINUTES",
                   help=f"wall-clock minutes between checkpoints (default "
                        f"{DEFAULT_CHECKPOINT_MINUTES:g}; 0 = after every step). "
                        "SIGTERM/SIGINT also write one, then exit with status 130")
    sub.add_parser("scenes", help="list the scenes in config/scenes/")
    sub.add_parser("config", help="list the workflow config's keys (config/config.yaml) with "
                   "their units, defaults and ranges")
    return p


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    if args.command == "scenes":
        from .scenes import list_scenes
        print("\n".join(list_scenes()))
        return 0
    if args.command == "config":
        from .study.config_schema import CONFIG_SCHEMA
        print("\n".join(describe(CONFIG_SCHEMA)))
        return 0
    try:
        return run_command(args, argv)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


def run_command(args, argv):
    from .scenes import load_scene
    from .scenes.loader import parse_override
    if args.threads is not None and args.threads < 1:
        raise ConfigError(f"--threads: invalid value {args.threads}; allowed: an integer ≥ 1")
    overrides = [parse_override(s) for s in args.overrides]
    scene = load_scene(args.scene, overrides, method=args.method)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out: {shown(str(out))} exists and is not a directory")
    if not args.checkpoint_every >= 0:
        raise ConfigError(f"--checkpoint-every: invalid value {args.checkpoint_every}; "
                          "allowed: minutes ≥ 0")
    if args.progress_every is not None and not args.progress_every >= 0:
        raise ConfigError(f"--progress-every: invalid value {args.progress_every}; "
                          "allowed: seconds ≥ 0")
    from .progress import Progress
    from .runner import run_to_dir
    from .runner import Interrupted
    progress = None if args.quiet else Progress(scene["end_time"], interval=args.progress_every)
    try:
        run_to_dir(scene, out, threads=args.threads, progress=progress,
                   command=["python", "-m", "sph"] + list(argv), resume=args.resume,
                   checkpoint_minutes=args.checkpoint_every)
    except Interrupted as e:
        print(f"interrupted: {e}; continue with --resume", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("interrupted twice: stopped at once (the last timed checkpoint, if any, is "
              "kept; continue with --resume)", file=sys.stderr)
        return 130
    return 0
