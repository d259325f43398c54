import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("MPLBACKEND", "Agg")

SPECIES = ("guinea_fowl", "diamond_dove")


def pytest_configure(config):
    config.addinivalue_line("markers", "mutation: planted physics bugs that independent tests must catch")


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return ROOT


def run_cli(*argv):
    """Run ``avianid`` in a subprocess; returns CompletedProcess (text)."""
    import subprocess

    return subprocess.run([sys.executable, "-m", "avianid", *argv], capture_output=True,
                          text=True, cwd=ROOT, timeout=600)
