"""Run a validated scene into a directory: energy.csv, timing.csv, run.json (all atomic)."""
import sys
import time
from pathlib import Path

from . import io
from .jit import set_threads


def run_to_dir(scene, out, threads=None, progress=None, command=None):
    """Simulate scene and write its outputs to out; returns the run.json dict."""
    from .simulate import run
    nthreads = set_threads(threads)
    out = Path(out)
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    rows, timing, summary, sim = run(scene, progress=progress, frame_dir=out)
    out.mkdir(parents=True, exist_ok=True)
    io.atomic_write_text(out / "energy.csv", io.csv_text(io.ENERGY_COLUMNS, rows))
    io.atomic_write_text(out / "timing.csv", io.csv_text(io.TIMING_COLUMNS, timing))
    meta = {
        "scene": scene["name"],
        "method": scene["turbulence"]["method"],
        "command": command or sys.argv,
        "started": started,
        "threads": nthreads,
        "versions": io.versions(),
        "git_commit": io.git_commit(),
        "host": io.host(),
        **summary,
        "config": scene,
    }
    io.atomic_write_json(out / "run.json", meta)
    return meta
