"""A run killed midway and resumed from its checkpoint writes the uninterrupted run's bytes."""
import io
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from sph.progress import Progress

ENV = dict(os.environ, PYTHONUNBUFFERED="1")


def sph(*args, **kw):
    return subprocess.run([sys.executable, "-m", "sph", *args], capture_output=True, text=True,
                          env=ENV, timeout=600, **kw)


def start(*args):
    return subprocess.Popen([sys.executable, "-m", "sph", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=ENV)


def checkpoint_time(path):
    with np.load(path) as z:
        return json.loads(z["meta"].tobytes().decode())["time"]


def kill_after_checkpoints(proc, ckpt, sig, min_time):
    """Send sig once the checkpoint has passed min_time simulated seconds."""
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            if ckpt.exists() and checkpoint_time(ckpt) >= min_time:
                break
        except (OSError, ValueError, KeyError):
            pass                      # replaced while being read: try again
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(sig)
    return proc.wait(timeout=120)


CASES = [  # scene, method, end time (s), kill after (s): emitter + removal, falling solids
    ("hemisphere_tunnel", "mp", "0.8", 0.3),
    ("falling_blocks", "vc", "0.5", 0.2),
]


@pytest.mark.parametrize("scene,method,end,kill_at", CASES)
def test_sigkill_then_resume_is_byte_identical(tmp_path, scene, method, end, kill_at):
    common = [scene, "--method", method, "--set", "scale=ci", "--set", f"end_time={end}",
              "--quiet"]
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    r = sph("run", *common, "--out", str(ref), "--threads", "1")
    assert r.returncode == 0, r.stderr
    proc = start("run", *common, "--out", str(cut), "--threads", "1", "--checkpoint-every", "0")
    rc = kill_after_checkpoints(proc, cut / "checkpoint.npz", signal.SIGKILL, kill_at)
    assert rc == -signal.SIGKILL
    assert not (cut / "run.json").exists() and not (cut / "energy.csv").exists()
    t_cut = checkpoint_time(cut / "checkpoint.npz")
    assert 0 < t_cut < float(end)
    # resumed on another thread count: still the same bytes
    r = sph("run", *common, "--out", str(cut), "--threads", "2", "--resume")
    assert r.returncode == 0, r.stderr
    assert (cut / "energy.csv").read_bytes() == (ref / "energy.csv").read_bytes()
    assert (cut / "frames" / "frames.json").read_bytes() == (ref / "frames" / "frames.json").read_bytes()
    meta = json.loads((cut / "run.json").read_text())
    assert meta["status"] == "completed" and meta["resumed"] == 1
    assert meta["steps"] == json.loads((ref / "run.json").read_text())["steps"]
    assert not (cut / "checkpoint.npz").exists()


def test_sigterm_checkpoints_and_exits_130(tmp_path):
    common = ["dam_break", "--method", "vc", "--set", "scale=ci", "--set", "end_time=1.0",
              "--quiet", "--threads", "1"]
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    assert sph("run", *common, "--out", str(ref)).returncode == 0
    # timer checkpoints off (an hour): the one on disk is the one SIGTERM wrote
    proc = start("run", *common, "--out", str(cut), "--checkpoint-every", "60")
    time.sleep(3.0)                   # past the imports (the handler is set before set-up)
    assert proc.poll() is None
    proc.send_signal(signal.SIGTERM)
    rc = proc.wait(timeout=120)
    err = proc.stderr.read()
    assert rc == 130, err
    assert "interrupted" in err and "--resume" in err
    assert 0 < checkpoint_time(cut / "checkpoint.npz") < 1.0
    r = sph("run", *common, "--out", str(cut), "--resume", "--set", "turbulence.relax_factor=0.3")
    assert r.returncode == 2 and "another scene config" in r.stderr      # not its checkpoint
    r = sph("run", *common, "--out", str(cut), "--resume")
    assert r.returncode == 0, r.stderr
    assert (cut / "energy.csv").read_bytes() == (ref / "energy.csv").read_bytes()


def test_progress_bar_on_tty_and_lines_otherwise():
    tty = io.StringIO()
    p = Progress(2.0, tty, interval=0.0, tty=True)
    for k in range(1, 5):
        p.update(0.5 * k, 10 * k, 1000 + k)
    p.close()
    out = tty.getvalue()
    assert out.count("\r") == 3 and out.endswith("\n")        # redrawn in place
    last = out.split("\r")[-1]
    assert "100.0%" in last and "t=2.0000/2 s" in last and "n=1004" in last and "ETA" in last
    log = io.StringIO()
    p = Progress(2.0, log, interval=0.0, tty=False)
    for k in range(1, 4):
        p.update(0.5 * k, 10 * k, 1000)
    lines = log.getvalue().splitlines()
    assert len(lines) == 2 and "\r" not in log.getvalue() and "steps/s" in lines[-1]


def test_pipeline_job_resumes_from_its_checkpoint(tmp_path):
    """A simulation job killed midway (here: stopped after 40 steps, its checkpoint in
    .partial/) continues from the checkpoint on the rerun, and writes the same curve."""
    from sph.jit import set_threads
    from sph.simulate import Interrupted, run
    from sph.study.plan import Run, load_run_scene
    from sph.study.simulate import run_job
    job = Run("study", "dam_break", "velocity_correction", {"relax_factor": 0.5},
              [("scale", "ci"), ("end_time", 0.4)], "relax_factor=0.5")
    set_threads(1)
    ref = run_job(job, tmp_path / "ref", threads=1, log=io.StringIO())
    part = tmp_path / "cut" / ".partial"
    calls = iter(range(10 ** 6))
    with pytest.raises(Interrupted):
        run(load_run_scene(job), frame_dir=part, checkpoint=part / "checkpoint.npz",
            stop_requested=lambda: next(calls) >= 40)
    log = io.StringIO()
    meta = run_job(job, tmp_path / "cut", threads=2, log=log)
    assert "resuming from its checkpoint" in log.getvalue()
    assert meta["resumed"] == 1 and meta["steps"] == ref["steps"]
    assert ((tmp_path / "cut" / "energy.csv").read_bytes()
            == (tmp_path / "ref" / "energy.csv").read_bytes())
    assert not part.exists()


def test_checkpoint_of_other_engine_sources_is_refused(tmp_path, monkeypatch):
    """A checkpoint binds the engine's sources too: after an engine change it is not resumed."""
    from sph import checkpoint
    from sph.scenes import load_scene
    from sph.schema import ConfigError
    from sph.simulate import Interrupted, run
    scene = load_scene("dam_break", [("scale", "ci"), ("end_time", 0.1)])
    path = tmp_path / "checkpoint.npz"
    calls = iter(range(10 ** 6))
    with pytest.raises(Interrupted):
        run(scene, checkpoint=path, stop_requested=lambda: next(calls) >= 3)
    assert checkpoint.matches(path, scene)
    monkeypatch.setattr(checkpoint, "engine_hash", lambda: "0123456789abcdef")
    assert not checkpoint.matches(path, scene)
    with pytest.raises(ConfigError, match="other engine sources"):
        checkpoint.load(path, scene)
