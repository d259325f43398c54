"""Running a sweep: in this process, on a pool of local processes, or on a Dask cluster.

``workers=0`` runs the cases in this process; ``workers=N`` uses a pool of N local
processes, forked where that is safe and spawned otherwise (Pinocchio objects are not
picklable, so every worker builds its models from the plain parameter dict);
``scheduler=ADDRESS`` submits the same function to an existing Dask distributed cluster
(the workers need avianid installed; they do not need to share the file system, since the
client writes the files).  One sweep at a time may write to an output directory (an
advisory lock, released by the OS even if the process is killed).

A sweep that is killed loses at most the cases in flight, and re-running it skips every
case that already has a file.  Cases that failed are skipped too (an error is a
deterministic function of the parameters and the code) unless ``retry_failed`` is set.
Changing the code does not change the ids: use a fresh output directory after changing the
toolkit.  ``OUT/spec.json`` is the resolved spec (case order, ids, parameters).
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ...errors import InputError
from ..pool_start import pool_start_method
from .cases import preload, run_case
from .files import _atomic_write, _locked, read_case, write_table
from .spec import SweepCase, SweepSpec, case_identity
from .worker import exit_with_parent


@dataclass(frozen=True)
class SweepReport:
    """What a sweep run did: counts of cases (``ran`` = run now, ``skipped`` = already done,
    ``failed`` = status error among all cases, ``not_run`` = lost to a broken worker or an
    interruption), the output directory, wall time [s] and the number of workers that ran
    the cases (1 in this process; None when unknown, e.g. a cluster that did not say)."""

    out_dir: str
    n_cases: int
    ran: int
    skipped: int
    failed: int
    not_run: int
    elapsed_s: float
    backend: str
    problems: tuple[str, ...] = field(default=())
    workers: int | None = None

    @property
    def ok(self) -> bool:
        return self.failed == 0 and self.not_run == 0

    @property
    def cases_per_s_per_worker(self) -> float | None:
        """Cases run now per second of wall time per worker (starting the pool included);
        None if no case ran or the worker count is unknown."""
        if not self.ran or not self.workers or self.elapsed_s <= 0:
            return None
        return self.ran / self.elapsed_s / self.workers

    def to_dict(self) -> dict:
        return {"out_dir": self.out_dir, "n_cases": self.n_cases, "ran": self.ran,
                "skipped": self.skipped, "failed": self.failed, "not_run": self.not_run,
                "elapsed_s": self.elapsed_s, "backend": self.backend, "workers": self.workers,
                "cases_per_s_per_worker": self.cases_per_s_per_worker,
                "problems": list(self.problems), "table": str(Path(self.out_dir) / "table.csv")}


class _Progress:
    """A one-line progress bar on a stream (redrawn in place on a terminal, a line per
    tenth otherwise)."""

    def __init__(self, total: int, stream, enabled: bool):
        self.total, self.stream, self.enabled = total, stream, enabled and total > 0
        self.done = self.failed = 0
        self.t0 = time.perf_counter()
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self._last_tenth = -1

    def update(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += bool(failed)
        if not self.enabled:
            return
        tenth = 10 * self.done // self.total
        if not self.tty and tenth == self._last_tenth and self.done < self.total:
            return
        self._last_tenth = tenth
        el = time.perf_counter() - self.t0
        eta = el / self.done * (self.total - self.done)
        width = 24
        fill = width * self.done // self.total
        line = (f"sweep [{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total}"
                f"{f' ({self.failed} failed)' if self.failed else ''}  {el:.1f} s, "
                f"eta {eta:.1f} s")
        self.stream.write(("\r" + line + ("\n" if self.done == self.total else ""))
                          if self.tty else line + "\n")
        self.stream.flush()


def _run_serial(job, todo, sink):
    for case in todo:
        sink(case, run_case(job, case.params, case.case_id))


def _run_pool(job, todo, sink, workers: int, problems: list, start: str,
              while_starting=None):
    """Run ``todo`` on a pool of ``workers`` processes started by ``start`` (``"fork"`` or
    ``"spawn"``, see :func:`pool_start_method`); ``while_starting()`` runs once the cases
    are submitted, while the workers start (a spawned one imports for a while)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    if start == "fork":
        preload(job)
    ctx = multiprocessing.get_context(start)
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                               initializer=exit_with_parent, initargs=(os.getpid(),))
    broken = 0
    finished = False
    try:
        futures = {pool.submit(run_case, job, c.params, c.case_id): c for c in todo}
        if while_starting is not None:
            while_starting()
        for fut in as_completed(futures):
            try:
                rec = fut.result()
            except BrokenProcessPool:
                broken += 1
                continue
            except Exception as err:  # noqa: BLE001 - not the case's fault (run_case catches)
                problems.append(f"case {futures[fut].index + 1}: {type(err).__name__}: {err}")
                continue
            sink(futures[fut], rec)
        finished = True
    finally:
        # every result is in: the workers' exit (an interpreter's teardown, about a tenth
        # of a second) goes on while the tables are written (the pool's thread joins them)
        pool.shutdown(wait=not finished, cancel_futures=True)
    if broken:
        problems.append(
            f"{broken} case(s) not run: a worker process died (killed, out of memory, or it "
            "could not start: a script that runs a sweep needs the "
            "`if __name__ == \"__main__\":` guard of multiprocessing, or use workers=0)")


def _run_dask(job, todo, sink, address: str, problems: list):
    try:
        from distributed import Client, as_completed
    except ImportError as err:
        raise InputError("a Dask scheduler needs the 'distributed' package "
                         "(pip install 'dask[distributed]')", field="scheduler") from err
    try:
        client = Client(address, timeout="20s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as err:
        raise InputError(f"cannot connect to the Dask scheduler: {err}", field="scheduler",
                         value=address) from err
    with client:
        try:
            n_workers = len(client.scheduler_info().get("workers", {})) or None
        except Exception:  # noqa: BLE001 - the count only labels the rate
            n_workers = None
        # keys from case ids: resubmitting a case the cluster already holds reuses it
        futures = {client.submit(run_case, job, c.params, c.case_id,
                                 key=f"avianid-case-{c.case_id}", pure=False): c
                   for c in todo}
        for fut in as_completed(list(futures), loop=client.loop):
            try:
                rec = fut.result()
            except Exception as err:  # noqa: BLE001 - worker lost, not the case's fault
                problems.append(f"case {futures[fut].index + 1}: {type(err).__name__}: {err}")
                continue
            sink(futures[fut], rec)
    return n_workers


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, retry_failed: bool = False,
              progress: bool = True, stream=None) -> SweepReport:
    """Run every case of ``spec`` not yet done in ``out_dir``, then rebuild the table.

    ``workers``: 0 = in this process, N >= 1 = a pool of N local processes, forked where
    :func:`pool_start_method` finds that safe, else spawned (so a script calling this needs
    the usual ``if __name__ == "__main__":`` guard), None = one per CPU
    (at most one per case).  ``scheduler``: address of a Dask distributed scheduler (then
    ``workers`` is ignored).  ``retry_failed``: re-run cases recorded as errors.
    """
    stream = sys.stderr if stream is None else stream
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a directory", source=str(out), field="out")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 0):
        raise InputError("must be an integer >= 0", field="workers", value=workers)
    _check_out_dir(spec, out)
    start = None if scheduler else pool_start_method()  # a bad override fails before any file
    cases_dir = out / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with _locked(out):
        for stale in cases_dir.glob(".*.tmp"):  # left by a killed run; we hold the lock
            stale.unlink(missing_ok=True)
        spec_written = False

        def write_spec() -> None:  # before any case record; a pool writes it as it starts
            nonlocal spec_written
            if spec_written:
                return
            spec_written = True
            _atomic_write(out / "spec.json", json.dumps(
                {"job": spec.job, "description": spec.description, "source": spec.source,
                 "swept": list(spec.swept),
                 "cases": [{"case": c.index + 1, "case_id": c.case_id, "label": c.label,
                            "params": c.params, "input_files": c.input_files}
                           for c in spec.cases]},
                indent=1, allow_nan=False) + "\n")

        todo, skipped = [], 0
        for c in spec.cases:
            rec = read_case(out, c.case_id)
            done = rec is not None and case_identity(rec.get("params")) == case_identity(c.params) and (
                rec["status"] == "ok" or (rec["status"] == "error" and not retry_failed))
            if done:
                skipped += 1
            else:
                todo.append(c)
        bar = _Progress(len(todo), stream, progress)
        ran = 0

        def sink(case: SweepCase, rec: dict) -> None:
            nonlocal ran
            rec = {**rec, "input_files": case.input_files}
            _atomic_write(cases_dir / f"{case.case_id}.json",
                          json.dumps(rec, indent=1, allow_nan=False) + "\n")
            ran += 1
            bar.update(failed=rec["status"] != "ok")

        problems: list[str] = []
        n_workers: int | None = None
        if not todo:
            backend = "none"
            write_spec()
        elif scheduler:
            backend = f"dask {scheduler}"
            write_spec()
            n_workers = _run_dask(spec.job, todo, sink, scheduler, problems)
        else:
            n = (os.cpu_count() or 1) if workers is None else workers
            n = min(n, len(todo))
            if n == 0:
                backend, n_workers = "serial", 1
                write_spec()
                _run_serial(spec.job, todo, sink)
            else:
                backend, n_workers = f"{n} local process{'es' if n > 1 else ''}", n
                try:
                    _run_pool(spec.job, todo, sink, n, problems, start, while_starting=write_spec)
                finally:
                    write_spec()
        write_table(spec, out)
        records = [read_case(out, c.case_id) for c in spec.cases]
    failed = sum(1 for r in records if r is not None and r["status"] == "error")
    not_run = sum(1 for r in records if r is None)
    return SweepReport(out_dir=str(out), n_cases=len(spec.cases), ran=ran, skipped=skipped,
                       failed=failed, not_run=not_run, elapsed_s=time.perf_counter() - t0,
                       backend=backend, problems=tuple(problems), workers=n_workers)


def _check_out_dir(spec: SweepSpec, out: Path) -> None:
    """Refuse an output directory that holds another job's sweep, or files that are not a
    sweep's (besides the spec's own input files): a sweep adds to its directory, so they
    would be mixed with its cases.  The same job's sweep is resumed (its case records reused
    where their parameters match) or extended."""
    if not out.is_dir():
        return
    previous = out / "spec.json"
    if previous.is_file():
        try:
            job = json.loads(previous.read_text(encoding="utf-8")).get("job")
        except (OSError, ValueError, AttributeError):
            job = None
        if job != spec.job:
            raise InputError(f"holds {'a ' + repr(job) if job else 'an unreadable'} sweep "
                             f"(spec.json), and this spec is a {spec.job!r} sweep: give another "
                             "--out (a sweep adds its cases to the directory)", source=str(out),
                             field="out")
        return
    inputs = [Path(os.path.realpath(str(c.params[k]))) for c in spec.cases for k in c.input_files
              if isinstance(c.params.get(k), str)]
    inputs.append(Path(os.path.realpath(spec.source)))

    def ours(p: Path) -> bool:  # the sweep's own files, an input or a folder holding one
        if p.name in ("cases", ".lock") or (p.name.startswith(".") and p.name.endswith(".tmp")):
            return True  # (a killed run's temporary file)
        real = Path(os.path.realpath(p))
        return any(i == real or i.is_relative_to(real) for i in inputs)

    others = sorted(p.name for p in out.iterdir() if not ours(p))
    if others:
        raise InputError(f"is not empty and holds no sweep (no spec.json; it has "
                         f"{', '.join(others[:3])}{', ...' if len(others) > 3 else ''}): give an "
                         "empty or new --out (a sweep adds its files to the directory)",
                         source=str(out), field="out")


def default_out_dir(spec_path: str | Path) -> Path:
    """``./sweep_<spec name>`` in the current directory."""
    return Path(f"sweep_{Path(spec_path).stem}")
