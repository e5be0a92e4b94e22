"""Run a validated scene into a directory: energy.csv, timing.csv, run.json (all atomic),
with a checkpoint in the directory while the run is under way."""
import signal
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from . import checkpoint as ckpt
from . import io
from .jit import set_threads

DEFAULT_CHECKPOINT_MINUTES = 5.0


@contextmanager
def stop_on_signals():
    """While inside, SIGTERM and SIGINT set a flag (checked after each step) instead of
    killing the process; a second signal stops at once (KeyboardInterrupt). Yields the
    flag's reader."""
    flag = {"signal": None}
    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return

    def handler(signum, frame):
        if flag["signal"] is not None:
            raise KeyboardInterrupt
        flag["signal"] = signum

    old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield lambda: flag["signal"] is not None
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def run_to_dir(scene, out, threads=None, progress=None, command=None, resume=False,
               checkpoint_minutes=DEFAULT_CHECKPOINT_MINUTES):
    """Simulate scene and write its outputs to out; returns the run.json dict.

    A checkpoint (out/checkpoint.npz) is written every checkpoint_minutes of wall time
    (None: only on SIGTERM/SIGINT) and removed once the outputs are written; with resume the
    run continues from it. A stop signal raises sph.simulate.Interrupted after the checkpoint.
    """
    from .simulate import run
    nthreads = set_threads(threads)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    path = out / ckpt.NAME
    every = None if checkpoint_minutes is None else 60.0 * checkpoint_minutes
    with stop_on_signals() as stop:
        rows, timing, summary, sim = run(scene, progress=progress, frame_dir=out,
                                         checkpoint=path, every=every, resume=resume,
                                         stop_requested=stop)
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
        "engine_sources": io.engine_hash(),
        "host": io.host(),
        **summary,
        "config": scene,
    }
    io.atomic_write_json(out / "run.json", meta)
    path.unlink(missing_ok=True)
    return meta
