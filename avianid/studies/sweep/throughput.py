"""Sweep throughput: cases per second of a benchmark sweep on local process pools."""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ...errors import AvianidError, InputError
from ...kinematics.synthetic import SYNTHETIC
from .files import read_case
from .parameters import PARAMETERS, available_kinematics
from .runner import run_sweep
from .spec import SweepSpec, spec_from_dict


def bench_spec(n_cases: int = 16, job: str = "ground") -> SweepSpec:
    """An ``n_cases`` sweep over the CoG shift (distinct cases of equal cost, within
    +-7 mm) for benchmarks, on the job's bundled trial if shipped, else the synthetic one."""
    if isinstance(n_cases, bool) or not isinstance(n_cases, int) or n_cases < 1:
        raise InputError("must be an integer >= 1", field="n_cases", value=n_cases)
    shifts = [round(-0.007 + 0.014 * i / max(n_cases - 1, 1), 12) for i in range(n_cases)]
    trial = PARAMETERS["kinematics"].default_for(job)
    base: dict[str, Any] = {"kinematics": trial if trial in available_kinematics()
                            else SYNTHETIC}
    if job == "perch":
        base["n_samples"] = 2001
    return spec_from_dict({"job": job, "base": base, "grid": {"cog_shift_m": shifts}},
                          source=f"<bench {job} {n_cases}>")


def bench_sweep(n_cases: int = 16, workers: Iterable[int] = (1, 2), *,
                job: str = "ground") -> dict:
    """Cases per second of an ``n_cases`` sweep on local process pools of each size in
    ``workers`` (fresh output directory each time; wall time includes starting the pool).
    Returns {"job", "n_cases", "cpu_count", "kinematics", "runs": [{"workers", "wall_s",
    "cases_per_s", "cases_per_s_per_worker", "mean_case_s"}], "speedup": {N: rate_N /
    rate_first}} (workers=0: in this process, one worker); ``mean_case_s``
    is the mean time inside the case function (so wall_s - n_cases * mean_case_s / N is
    the overhead: starting the pool, imports, model building is inside); ``start_method``
    is how the pool's workers started (:func:`avianid.studies.pool_start.pool_start_method`).  Every run
    starts with this process's remembered species, trials and motion checks forgotten, so
    that a forked worker starts as cold as the workers of ``avianid sweep`` do."""
    from ...jobs import checked_motions
    from ..pool_start import pool_start_method
    from . import memo

    spec = bench_spec(n_cases, job)
    runs = []
    with tempfile.TemporaryDirectory(prefix="avianid-bench-sweep-") as tmp:
        for n in workers:
            out = Path(tmp) / f"w{n}"
            checked_motions.clear_memory()
            memo.clear_memory()
            t0 = time.perf_counter()
            rep = run_sweep(spec, out, workers=n, progress=False)
            wall = time.perf_counter() - t0
            recs = [read_case(out, c.case_id) for c in spec.cases]
            if not rep.ok:
                bad = next((r for r in recs if r and r["status"] != "ok"), None)
                why = bad["error"]["message"] if bad else "; ".join(rep.problems)
                raise AvianidError(f"benchmark sweep failed: {why}")
            runs.append({"workers": n, "wall_s": wall, "cases_per_s": n_cases / wall,
                         "cases_per_s_per_worker": n_cases / wall / max(n, 1),
                         "mean_case_s": sum(r["elapsed_s"] for r in recs) / n_cases})
    first = runs[0]["cases_per_s"] if runs else float("nan")
    return {"job": job, "n_cases": n_cases, "cpu_count": os.cpu_count(),
            "kinematics": spec.cases[0].params["kinematics"], "runs": runs,
            "start_method": pool_start_method(),
            "speedup": {r["workers"]: r["cases_per_s"] / first for r in runs}}


