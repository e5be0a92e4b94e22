import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_cli(args, **kw):
    """Run `python -m sph ARGS` in a subprocess; returns CompletedProcess."""
    import subprocess
    env = dict(os.environ)
    env.setdefault("PYTHONPATH", str(ROOT))
    return subprocess.run([sys.executable, "-m", "sph", *args], capture_output=True, text=True,
                          cwd=ROOT, env=env, **kw)


@pytest.fixture
def cli():
    return run_cli
