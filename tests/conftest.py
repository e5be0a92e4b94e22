import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]

# Property-based tests run the same fixed examples on every machine, with or without CI=true
# (derandomized, no example database): a newcomer's `pytest` and CI's are one run.
# Exploring is opt-in: `HYPOTHESIS_PROFILE=explore python -m pytest tests/test_schema.py
# tests/test_study_config.py` draws 5,000 new examples per property test and saves what fails
# in .hypothesis/ (read by explore runs only); every failure found is then kept in its test
# as an @example, so the fixed run covers it too.
settings.register_profile("fixed", max_examples=250, derandomize=True, database=None,
                          print_blob=True)
settings.register_profile("explore", max_examples=5000, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))


# A guard against a hung subprocess, never a bound on speed: far above what any test's
# subprocess takes on the slowest machine it ran on (the tiny study from a cold Numba cache,
# ~3 min on 2 cores), so a machine 5x slower still passes. Tests wait for conditions (a
# progress line, a checkpoint on disk), never for a fixed time.
HANG_TIMEOUT = 3600


def run_cli(args, **kw):
    """Run `python -m sph ARGS` in a subprocess; returns CompletedProcess."""
    import subprocess
    env = dict(os.environ)
    env.setdefault("PYTHONPATH", str(ROOT))
    kw.setdefault("timeout", HANG_TIMEOUT)
    return subprocess.run([sys.executable, "-m", "sph", *args], capture_output=True, text=True,
                          cwd=ROOT, env=env, **kw)


CI_CONFIG = ROOT / "tests" / "config" / "ci.yaml"
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile")]


def snakemake(workdir, *args, timeout=HANG_TIMEOUT, env=None):
    """Run the workflow in workdir (`snakemake --directory workdir ARGS`)."""
    import subprocess
    env = dict(os.environ if env is None else env)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(SNAKEMAKE + ["--directory", str(workdir), *args], capture_output=True,
                          text=True, env=env, timeout=timeout)


# A simulation job long enough to be stopped midway (tests of a stopped job's resume): 1 s of
# the ci dam break is ~260 steps, each written to a checkpoint, so the job runs for seconds
# after its first checkpoint while wait_for_checkpoint looks every 10 ms.
RESUME_CONFIG = """\
checkpoint_minutes: 0          # a checkpoint after every step (merged over ci.yaml)
scenes:
  - name: dam_break
    overrides: {end_time: 1.0}
"""
RESUME_RUN = "runs/dam_break/none/baseline"


def wait_for_checkpoint(proc, ckpt):
    """Wait until the checkpoint ckpt holds a step past t = 0 or proc ends; True if proc runs."""
    import json
    import time

    import numpy as np
    deadline = time.monotonic() + HANG_TIMEOUT
    while proc.poll() is None and time.monotonic() < deadline:
        try:
            with np.load(ckpt) as z:
                if json.loads(z["meta"].tobytes().decode())["time"] > 0:
                    break
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.01)
    return proc.poll() is None


def uninterrupted_resume_curve(out):
    """energy.csv bytes of RESUME_CONFIG's run, run by hand without a stop, into out."""
    r = run_cli(["run", "dam_break", "--set", "scale=ci", "--set", "end_time=1.0", "--out",
                 str(out), "--quiet", "--threads", "1"])
    assert r.returncode == 0, r.stderr
    return (out / "energy.csv").read_bytes()


@pytest.fixture(scope="session")
def study(tmp_path_factory):
    """The tiny study run once on 2 local cores in a temp dir (tests/test_workflow.py reads it,
    tests/test_slurm.py compares the cluster's run with it); (workdir, first run, second)."""
    work = tmp_path_factory.mktemp("study")
    first = snakemake(work, "--cores", "2", "--configfile", str(CI_CONFIG))
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-5000:]
    second = snakemake(work, "--cores", "2", "--configfile", str(CI_CONFIG))
    return work, first, second


@pytest.fixture
def cli():
    return run_cli
