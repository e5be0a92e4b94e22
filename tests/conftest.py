import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]

# Property-based tests: reproducible in CI (the same examples on every run, no example
# database), exploring new random examples locally (`dev`); `HYPOTHESIS_PROFILE=explore`
# runs 20x more for a hunt. Every failure found so far is kept in its test as an @example,
# so CI covers it too.
settings.register_profile("ci", max_examples=250, derandomize=True, database=None,
                          print_blob=True)
settings.register_profile("dev", max_examples=250, print_blob=True)
settings.register_profile("explore", max_examples=5000, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE",
                                     "ci" if os.environ.get("CI", "").lower() in ("1", "true")
                                     else "dev"))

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


@pytest.fixture
def cli():
    return run_cli
