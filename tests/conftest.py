import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args, input=None, cwd=None):
    """Run ``python -m subdiv.cli`` in a subprocess; returns CompletedProcess."""
    env = dict(os.environ)
    env.pop("SUBDIV_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "subdiv.cli", *map(str, args)], input=input,
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


@pytest.fixture
def cli():
    return run_cli
