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


@pytest.fixture
def cli():
    return run_cli
