"""The wall time of ``avianid reproduce`` as a user runs it, for ``avianid bench --reproduce``.

One run of ``python -m avianid reproduce --out TMP --quiet`` in a fresh interpreter (this
interpreter, ``sys.executable``, and this environment; the output written to a temporary
folder, removed after), its wall time [s] and that time in kinematic RK4 jumps: divided
by the same bench run's ``rk4_wall_s`` (the guinea fowl on firm ground, RK4 at 1e-5 s),
so that the figure compares like with like on a machine whose speed varies.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMAND: tuple[str, ...] = ("-m", "avianid", "reproduce", "--quiet", "--out")


def bench_reproduce(rk4_wall_s: float, command: tuple[str, ...] = COMMAND) -> dict:
    """{"reproduce_wall_s", "reproduce_rk4_jumps", "cpu_count"}: one timed run of
    ``command`` with a temporary output folder appended (``rk4_wall_s``: the RK4 1e-5 s
    run's wall time in the same bench run [s]).  A failed run raises
    ``subprocess.CalledProcessError`` with its output."""
    with tempfile.TemporaryDirectory(prefix="avianid-bench-reproduce-") as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *command, str(Path(tmp) / "reproduction")], check=True,
                       capture_output=True)
        wall = time.perf_counter() - t0
    return {"reproduce_wall_s": wall, "reproduce_rk4_jumps": wall / rk4_wall_s,
            "cpu_count": os.cpu_count()}
