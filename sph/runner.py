"""The run loop: step a validated scene to its end time (rows at output times, frames,
checkpoints, stop signals), and write it into a directory: energy.csv, timing.csv, run.json
(all atomic), with a checkpoint in the directory while the run is under way."""
import signal
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from . import checkpoint as ckpt
from . import outputs
from .jit import set_threads

DEFAULT_CHECKPOINT_MINUTES = 5.0


class Interrupted(Exception):
    """A stop was requested (SIGTERM/SIGINT); the state at the end of a step was checkpointed."""


def run(scene, progress=None, frame_dir=None, checkpoint=None, every=None, resume=False,
        stop_requested=None):
    """Run a validated scene to its end time. Returns (rows, timing_rows, summary, sim).

    frame_dir: with frames.fps > 0, write frame_dir/frames/*.vtp and frames.json.
    progress: a sph.progress.Progress, or None for silence.
    checkpoint: path of the checkpoint file; one is written every `every` wall seconds
    (None: never on a timer) and when stop_requested() turns true, which raises Interrupted.
    resume: continue from the checkpoint when the file exists.
    """
    from .guards import Diverged
    from .simulate import Simulation
    wall0 = time.perf_counter()
    sim = Simulation(scene)
    frames = None
    if frame_dir is not None and scene["frames"]["fps"] > 0:
        from .frames import FrameWriter
        frames = FrameWriter(frame_dir, scene["frames"]["fps"])
    interval = scene["output_interval"]
    end = scene["end_time"]
    if resume and checkpoint is not None and checkpoint.exists():
        rec = ckpt.restore(sim, *ckpt.load(checkpoint, scene))
        if frames is not None:
            frames.restore(rec["frames"])
        rec["resumed"] = rec.get("resumed", 0) + 1
    else:
        if frames is not None:
            frames.write(sim)
        rec = {"rows": [sim.row()], "timing": [{"time": 0.0, "step": 0, "wall_time": 0.0}],
               "next_out": interval, "fluid_steps": 0, "loop_seconds": 0.0, "wall_seconds": 0.0,
               "loop_cpu_seconds": 0.0,
               "setup_seconds": time.perf_counter() - wall0, "resumed": 0}
        rec["timing"][0]["wall_time"] = rec["setup_seconds"]
    status, reason = "completed", ""
    wall_before, loop_before = rec["wall_seconds"], rec["loop_seconds"]
    cpu_before = rec.get("loop_cpu_seconds", 0.0)
    loop0 = last_ckpt = time.perf_counter()
    cpu0 = time.process_time()        # every thread of the process: the work, not the waiting

    def elapsed():
        return wall_before + time.perf_counter() - wall0

    def save():
        rec["loop_seconds"] = loop_before + time.perf_counter() - loop0
        rec["loop_cpu_seconds"] = cpu_before + time.process_time() - cpu0
        rec["wall_seconds"] = elapsed()
        if frames is not None:
            rec["frames"] = frames.state()
        ckpt.save(checkpoint, sim, rec)

    try:
        while sim.st.time < end - 1e-12 * max(end, 1.0):
            rec["fluid_steps"] += sim.st.n
            sim.step()
            if frames is not None:
                frames.accumulate(sim)
            if sim.st.time >= rec["next_out"] - 1e-9 * interval:
                rec["rows"].append(sim.row())
                rec["timing"].append({"time": sim.st.time, "step": sim.step_count,
                                      "wall_time": elapsed()})
                while rec["next_out"] <= sim.st.time + 1e-9 * interval:
                    rec["next_out"] += interval
            if frames is not None and frames.due(sim.st.time):
                frames.write(sim)
            if progress is not None:
                progress.update(sim.st.time, sim.step_count, sim.st.n)
            if checkpoint is not None:
                if stop_requested is not None and stop_requested():
                    save()
                    raise Interrupted(f"stopped at t={sim.st.time:.6g} s, step {sim.step_count}; "
                                      f"checkpoint {checkpoint}")
                if every is not None and time.perf_counter() - last_ckpt >= every:
                    save()
                    last_ckpt = time.perf_counter()
    except Diverged as e:
        status, reason = "diverged", str(e)
        try:             # the state it stopped in, unless the last output already shows it
            if frames is not None and not (frames.index and frames.index[-1]["time"] == sim.st.time):
                frames.write(sim)
            if rec["rows"][-1]["time"] != sim.st.time:
                rec["rows"].append(sim.row())
                rec["timing"].append({"time": sim.st.time, "step": sim.step_count,
                                      "wall_time": elapsed()})
        except Exception:  # state too broken for diagnostics: keep the curve so far
            pass
    if progress is not None:
        progress.update(sim.st.time, sim.step_count, sim.st.n, force=True)
        progress.close()
    loop = loop_before + time.perf_counter() - loop0
    cpu = cpu_before + time.process_time() - cpu0
    summary = {
        "status": status,
        "reason": reason,
        "end_time_reached": sim.st.time,
        "steps": sim.step_count,
        "n_fluid": sim.st.n,
        "n_boundary": len(sim.st.xb),
        "resumed": rec["resumed"],
        "setup_seconds": rec["setup_seconds"],
        "loop_seconds": loop,
        "loop_cpu_seconds": cpu,      # the loop's CPU time over every thread (claim 6)
        "fluid_particle_steps_per_second": rec["fluid_steps"] / loop if loop > 0 else 0.0,
        "simulated_seconds_per_wall_second": sim.st.time / loop if loop > 0 else 0.0,
        "phase_seconds": dict(sim.timers),
        "mean_density_iterations": sim.iteration_sums["density"] / max(sim.step_count, 1),
        "mean_divergence_iterations": sim.iteration_sums["divergence"] / max(sim.step_count, 1),
        "speed_limit": sim.speed_limit,
    }
    return rec["rows"], rec["timing"], summary, sim


@contextmanager
def stop_on_signals():
    """While inside, SIGTERM and SIGINT set a flag (checked after each step) instead of
    killing the process; a second Ctrl-C (SIGINT) stops at once (KeyboardInterrupt). A
    repeated SIGTERM does not: a cluster ending a job (scancel, a time limit) signals every
    process of the job, so the run also hears its parents pass the signal on, and must still
    write its checkpoint (SLURM sends SIGKILL after KillWait). Yields the flag's reader."""
    flag = {"signal": None}
    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return

    def handler(signum, frame):
        if flag["signal"] is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        flag["signal"] = flag["signal"] or signum

    old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield lambda: flag["signal"] is not None
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def peak_rss_mb():
    """This process's peak resident memory so far, MB (interpreter included)."""
    import resource
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10   # bytes there, KB here


def run_to_dir(scene, out, threads=None, progress=None, command=None, resume=False,
               checkpoint_minutes=DEFAULT_CHECKPOINT_MINUTES):
    """Simulate scene and write its outputs to out; returns the run.json dict.

    A checkpoint (out/checkpoint.npz) is written every checkpoint_minutes of wall time
    (None: only on SIGTERM/SIGINT) and removed once the outputs are written; with resume the
    run continues from it. A stop signal raises Interrupted after the checkpoint.
    """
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
    outputs.atomic_write_text(out / "energy.csv", outputs.csv_text(outputs.ENERGY_COLUMNS, rows))
    outputs.atomic_write_text(out / "timing.csv", outputs.csv_text(outputs.TIMING_COLUMNS, timing))
    meta = {
        "scene": scene["name"],
        "method": scene["turbulence"]["method"],
        "command": command or sys.argv,
        "started": started,
        "threads": nthreads,
        "versions": outputs.versions(),
        "git_commit": outputs.git_commit(),
        "engine_sources": outputs.engine_hash(),
        "host": outputs.host(),
        **summary,
        "peak_rss_mb": peak_rss_mb(),
        "config": scene,
    }
    outputs.atomic_write_json(out / "run.json", meta)
    path.unlink(missing_ok=True)
    return meta
