"""A run killed midway and resumed from its checkpoint writes the uninterrupted run's bytes."""
import fcntl
import io
import json
import os
import re
import select
import signal
import subprocess
import sys

import numpy as np
import pytest

from conftest import HANG_TIMEOUT
from sph.progress import Progress

ENV = dict(os.environ, PYTHONUNBUFFERED="1")
PAGE = 4096                     # bytes of the progress pipe (Linux's smallest: one page)
LINE = re.compile(r"t=([0-9.eE+-]+)/\S+ s .* steps=(\d+) ")


def sph(*args, **kw):
    return subprocess.run([sys.executable, "-m", "sph", *args], capture_output=True, text=True,
                          env=ENV, timeout=HANG_TIMEOUT, **kw)


class Stepping:
    """A `python -m sph run` that writes a progress line after every step into a one-page pipe
    that the test reads a byte at a time. The run can get at most one page of lines ahead of
    what the test has read, then it blocks: when the test acts on a line, the run is provably
    still going (if more than a page of steps remain), on a machine of any speed."""

    def __init__(self, *args):
        r, w = os.pipe()
        fcntl.fcntl(w, fcntl.F_SETPIPE_SZ, PAGE)
        self.page = fcntl.fcntl(w, fcntl.F_GETPIPE_SZ)
        self.proc = subprocess.Popen([sys.executable, "-m", "sph", *args, "--progress-every", "0"],
                                     stdout=subprocess.DEVNULL, stderr=w, env=ENV)
        os.close(w)
        self.fd, self.text = r, ""

    def line(self):
        """The next line the run writes ("" once it has exited and the pipe is drained)."""
        out = b""
        while not out.endswith(b"\n"):
            ready, _, _ = select.select([self.fd], [], [], HANG_TIMEOUT)
            assert ready, "the run wrote nothing for an hour"
            byte = os.read(self.fd, 1)
            if not byte:
                break
            out += byte
        text = out.decode()
        self.text += text
        return text

    def until(self, condition):
        """Read lines until one is a progress line (t, step) with condition(t, step)."""
        while True:
            text = self.line()
            assert text, "the run ended before it could be interrupted:\n" + self.text[-2000:]
            m = LINE.search(text)
            if m and condition(float(m.group(1)), int(m.group(2))):
                return float(m.group(1)), int(m.group(2))

    def steps_ahead(self):
        """Most steps the run can have taken beyond the last line read (shortest line 40 B)."""
        return self.page // 40 + 1

    def finish(self, sig):
        """Send sig, drain the pipe; returns (exit status, everything written after it)."""
        self.proc.send_signal(sig)
        rest = len(self.text)
        while self.line():
            pass
        os.close(self.fd)
        return self.proc.wait(timeout=HANG_TIMEOUT), self.text[rest:]


def checkpoint_time(path):
    with np.load(path) as z:
        return json.loads(z["meta"].tobytes().decode())["time"]


CASES = [  # scene, method, end time (s), kill after (s), seed: emitter + removal, falling
    ("hemisphere_tunnel", "mp", "1.0", 0.3, 0),      # solids, an ensemble member (its emitted
    ("falling_blocks", "vc", "1.0", 0.2, 0),         # layers' offsets drawn by layer index)
    ("hemisphere_tunnel", "vc", "1.0", 0.3, 3),
]


@pytest.mark.parametrize("scene,method,end,kill_at,seed", CASES)
def test_sigkill_then_resume_is_byte_identical(tmp_path, scene, method, end, kill_at, seed):
    common = [scene, "--method", method, "--set", "scale=ci", "--set", f"seed={seed}",
              "--set", f"end_time={end}", "--quiet", "--threads", "1"]
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    r = sph("run", *common, "--out", str(ref))
    assert r.returncode == 0, r.stderr
    total = json.loads((ref / "run.json").read_text())["steps"]
    # a checkpoint after every step; the one of step k is on disk before line k + 1 is written
    run = Stepping("run", *common[:-3], "--out", str(cut), "--threads", "1",
                   "--checkpoint-every", "0")
    _, step = run.until(lambda t, k: t >= kill_at)
    run.until(lambda t, k: k > step)
    assert total - step > run.steps_ahead(), "too few steps left to interrupt provably"
    assert checkpoint_time(cut / "checkpoint.npz") >= kill_at
    rc, _ = run.finish(signal.SIGKILL)
    assert rc == -signal.SIGKILL
    assert not (cut / "run.json").exists() and not (cut / "energy.csv").exists()
    t_cut = checkpoint_time(cut / "checkpoint.npz")
    assert kill_at <= t_cut < float(end)
    # resumed on another thread count: still the same bytes
    r = sph("run", *common[:-2], "--out", str(cut), "--threads", "2", "--resume")
    assert r.returncode == 0, r.stderr
    assert (cut / "energy.csv").read_bytes() == (ref / "energy.csv").read_bytes()
    assert (cut / "frames" / "frames.json").read_bytes() == (ref / "frames" / "frames.json").read_bytes()
    meta = json.loads((cut / "run.json").read_text())
    assert meta["status"] == "completed" and meta["resumed"] == 1
    assert meta["steps"] == total
    assert not (cut / "checkpoint.npz").exists()


def test_sigterm_checkpoints_and_exits_130(tmp_path):
    common = ["dam_break", "--method", "vc", "--set", "scale=ci", "--set", "end_time=1.0",
              "--threads", "1"]
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    assert sph("run", *common, "--quiet", "--out", str(ref)).returncode == 0
    total = json.loads((ref / "run.json").read_text())["steps"]
    # timer checkpoints off (an hour): the one on disk is the one SIGTERM wrote. The first
    # progress line proves it is stepping (the handler is set before set-up).
    run = Stepping("run", *common, "--out", str(cut), "--checkpoint-every", "60")
    _, step = run.until(lambda t, k: k >= 1)
    assert total - step > run.steps_ahead(), "too few steps left to interrupt provably"
    rc, err = run.finish(signal.SIGTERM)
    assert rc == 130, err
    assert "interrupted" in err and "--resume" in err
    assert 0 < checkpoint_time(cut / "checkpoint.npz") < 1.0
    common.append("--quiet")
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
    from sph.runner import Interrupted, run
    from sph.study.plan import Run, load_run_scene
    from sph.study.jobs import run_job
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
    from sph.runner import Interrupted, run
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


def test_a_field_added_to_the_registry_alone_is_sorted_emitted_and_checkpointed(tmp_path,
                                                                               monkeypatch):
    """One line in sph/fields.py (here patched in) and nothing else: a persistent field
    follows its particles through sorting, outflow and emission, and a checkpoint/resume
    continues the run bit for bit (fields and energies)."""
    from sph import checkpoint as ckpt
    from sph import fields
    from sph.scenes import load_scene
    from sph.simulate import Simulation
    monkeypatch.setattr(fields, "FLUID_FIELDS", fields.FLUID_FIELDS + [
        fields.Field("tag", persistent=True, emitted=-1.0),
        fields.Field("x_start", 3, persistent=True, emitted=np.nan),
        fields.Field("x_before", 3, persistent=True, emitted=np.nan)])
    scene = load_scene("hemisphere_tunnel", [("scale", "ci"), ("end_time", 2.0)], method="vc")
    sim = Simulation(scene)
    st, n0 = sim.st, sim.st.n
    st.tag[:n0] = np.arange(n0)
    st.x_start[:n0] = st.x[:n0]
    x0 = st.x[:n0].copy()
    st.x_before[:n0] = st.x[:n0]
    while sim.n_removed == 0:             # past the first outflow removal (ci: t ≈ 1.3 s)
        sim.step()
        assert sim.st.time < 1.8
        moved = np.linalg.norm(st.x[:st.n] - st.x_before[:st.n], axis=1)   # this step's path
        known = np.isfinite(moved)
        assert moved[known].max() <= 1.0001 * st.dt * sim.max_speed() + 1e-12
        st.x_before[:st.n] = st.x[:st.n]
    path = tmp_path / ckpt.NAME
    ckpt.save(path, sim, {})
    again = Simulation(scene)
    ckpt.restore(again, *ckpt.load(path, scene))
    for _ in range(15):
        sim.step()
        again.step()
    for name in ("x", "v", "tag", "x_start"):
        a, b = getattr(sim.st, name)[:sim.st.n], getattr(again.st, name)[:again.st.n]
        assert a.tobytes() == b.tobytes(), name
    assert sim.row() == again.row()
    tag = st.tag[:st.n]
    old = tag >= 0
    assert sim.n_emitted > 0 and (~old).sum() > 0 and sim.n_removed > 0
    assert len(np.unique(tag[old])) == old.sum()                     # no row duplicated
    assert np.array_equal(st.x_start[:st.n][old], x0[tag[old].astype(int)])   # moved together
    assert np.all(np.isnan(st.x_start[:st.n][~old]))                  # emitted: its own value
    travelled = np.linalg.norm(st.x[:st.n][old] - st.x_start[:st.n][old], axis=1)
    assert travelled.max() <= sim.max_speed() * 10 + 1.0 * st.time * scene["emitter"]["speed"]
