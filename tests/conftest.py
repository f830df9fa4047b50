"""Shared test fixtures."""

import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_qcar(*args, env=None, cwd=None):
    """Run the qcar CLI in a subprocess; returns CompletedProcess with text output."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", "qcar", *args], capture_output=True, text=True,
                          env=full_env, cwd=cwd or REPO, timeout=600)


@pytest.fixture
def qcar_cli():
    return run_qcar
