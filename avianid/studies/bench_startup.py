"""Start-up cost, measured end to end in fresh interpreters (what a user waits for).

Three commands, run in turn ``runs`` times each (interleaved, so the machine's load
falls on all of them alike) and reported as medians of the wall time [s]:

* ``python_pinocchio_import_s``: ``python -c "import pinocchio, numpy"``, the floor any
  Pinocchio-based Python tool pays;
* ``import_s``: ``python -c "import avianid"``;
* ``perch_cli_wall_s``: ``python -m avianid perch --json`` on the bundled dove trial
  (the whole job: parse, build the model, read and spline the trial, inverse dynamics,
  stability windows, print).

Each is a new process with this interpreter (``sys.executable``) and environment.  The
perch command runs once first, untimed, so the URDF cache
(:mod:`avianid.model.urdf_cache`) holds the dove's model as it does after any first run.
``bytecode_cache``: False where the environment forbids writing ``__pycache__``
(``PYTHONDONTWRITEBYTECODE``), so that every process compiles the toolkit's modules
from source (measured here: ~0.2 s of a sweep worker's start).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

COMMANDS: dict[str, tuple[str, ...]] = {
    "python_pinocchio_import_s": ("-c", "import pinocchio, numpy"),
    "import_s": ("-c", "import avianid"),
    "perch_cli_wall_s": ("-m", "avianid", "perch", "--json"),
}


def _wall(args: tuple[str, ...]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def bench_startup(runs: int = 7) -> dict:
    """Medians of ``runs`` interleaved runs of each command (see the module docstring),
    with every run's times and the ratio perch / (import pinocchio, numpy)."""
    _wall(COMMANDS["perch_cli_wall_s"])  # warm the URDF cache and the OS file cache
    times: dict[str, list[float]] = {k: [] for k in COMMANDS}
    for _ in range(runs):
        for key, args in COMMANDS.items():
            times[key].append(_wall(args))
    med = {k: statistics.median(v) for k, v in times.items()}
    return {**med,
            "perch_over_pinocchio_import": med["perch_cli_wall_s"] / med["python_pinocchio_import_s"],
            "runs": runs, "times_s": times, "bytecode_cache": not sys.flags.dont_write_bytecode}
