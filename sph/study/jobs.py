"""One simulation job of the workflow, written so that no half-written output survives."""
import json
import os
import shutil
import sys
from pathlib import Path

from ..checkpoint import NAME as CHECKPOINT
from ..checkpoint import matches as checkpoint_matches
from ..outputs import atomic_write_text
from ..progress import Progress
from ..runner import DEFAULT_CHECKPOINT_MINUTES
from .plan import Run, load_run_scene


def run_document(run, scene):
    """What a simulation job needs, as one JSON table: the run (its plan entry), the command
    that repeats it by hand (less its --out), and its resolved scene."""
    cmd = ["python", "-m", "sph", "run", run.scene, "--method", run.method]
    for k, v in run.scene_overrides():
        cmd += ["--set", f"{k}={json.dumps(v) if not isinstance(v, str) else v}"]
    return {"run": run.as_dict(), "command": cmd, "scene": scene}


def run_job(job, out_dir, threads=None, log=None, checkpoint_minutes=DEFAULT_CHECKPOINT_MINUTES):
    """Simulate a job (its run_document, the path of one as JSON, or a plan.Run, resolved
    here) into out_dir: energy.csv, timing.csv, run.json
    and frames/ (the scene's frames and their index frames.json, an empty index where the
    scene writes none: the workflow declares frames/ an output of every run).

    The engine writes into out_dir/.partial/; the finished files are then renamed into
    out_dir, run.json last, so a job killed at any point leaves either the previous complete
    outputs or none that Snakemake would accept (it reruns a job whose run.json is missing).
    The engine checkpoints into .partial/ every checkpoint_minutes (and on SIGTERM/SIGINT); a
    rerun of a killed job continues from that checkpoint (same resolved scene only).
    """
    from ..runner import run_to_dir
    log = log or sys.stderr
    if isinstance(job, (str, Path)):
        job = json.loads(Path(job).read_text())
    elif isinstance(job, Run):
        job = run_document(job, load_run_scene(job))
    run, scene = Run.from_dict(job["run"]), job["scene"]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stale = out / "run.json"
    if stale.exists():
        stale.unlink()
    part = out / ".partial"
    resume = (part / CHECKPOINT).exists()
    if resume and not checkpoint_matches(part / CHECKPOINT, scene):
        print(f"run {run.path}: checkpoint made with another scene config; starting over",
              file=log, flush=True)
        resume = False
    if not resume:
        shutil.rmtree(part, ignore_errors=True)
    print(f"run {run.path}: scene {run.scene}, method {run.method}, params {run.params}, "
          f"overrides {run.overrides}" + (", resuming from its checkpoint" if resume else ""),
          file=log, flush=True)
    cmd = job["command"] + ["--out", str(out)]
    if threads:
        cmd += ["--threads", str(threads)]
    cmd += ["--resume"]
    meta = run_to_dir(scene, part, threads=threads, progress=Progress(scene["end_time"], log),
                      command=cmd, resume=resume, checkpoint_minutes=checkpoint_minutes)
    index = part / "frames" / "frames.json"
    if not index.exists():
        index.parent.mkdir(exist_ok=True)
        atomic_write_text(index, "[]\n")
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
