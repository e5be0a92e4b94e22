"""One simulation job of the workflow, written so that no half-written output survives."""
import json
import os
import shutil
import sys
from pathlib import Path

from .plan import Run, load_run_scene


def run_job(run, out_dir, threads=None, log=None):
    """Simulate run (a plan.Run or its dict) into out_dir: energy.csv, timing.csv, run.json
    and, where the scene writes them, frames/.

    The engine writes into out_dir/.partial/; the finished files are then renamed into
    out_dir, run.json last, so a job killed at any point leaves either the previous complete
    outputs or none that Snakemake would accept (it reruns a job whose run.json is missing).
    """
    from ..runner import run_to_dir
    log = log or sys.stderr
    if isinstance(run, dict):
        run = Run.from_dict(run)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stale = out / "run.json"
    if stale.exists():
        stale.unlink()
    part = out / ".partial"
    shutil.rmtree(part, ignore_errors=True)
    scene = load_run_scene(run)
    print(f"run {run.path}: scene {run.scene}, method {run.method}, params {run.params}, "
          f"overrides {run.overrides}", file=log, flush=True)
    cmd = ["python", "-m", "sph", "run", run.scene, "--method", run.method, "--out", str(out)]
    for k, v in run.scene_overrides():
        cmd += ["--set", f"{k}={json.dumps(v) if not isinstance(v, str) else v}"]
    if threads:
        cmd += ["--threads", str(threads)]
    meta = run_to_dir(scene, part, threads=threads, progress=10.0, command=cmd)
    for item in sorted(part.iterdir()):
        if item.name == "run.json":
            continue
        dest = out / item.name
        if dest.is_dir() and not dest.is_symlink():
            shutil.rmtree(dest)
        os.replace(item, dest)
    os.replace(part / "run.json", out / "run.json")
    part.rmdir()
    print(f"run {run.path}: {meta.get('status')} after {meta.get('steps')} steps, "
          f"{meta.get('loop_seconds', 0):.1f} s", file=log, flush=True)
    return meta
