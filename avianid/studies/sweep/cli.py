"""The ``avianid sweep`` command (and ``python -m avianid.studies.sweep``): arguments, the
parameter table for ``--help``, and the printed summary."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ...errors import AvianidError
from .files import read_case
from .parameters import _PARAMETER_LIST
from .runner import default_out_dir, run_sweep
from .spec import bundled_specs, load_spec


def parameters_text() -> str:
    """The parameter table as text (for ``--help``): name, jobs, default, unit, doc."""
    lines = ["sweep parameters (keys of [base], [grid] and [[case]]):"]
    for p in _PARAMETER_LIST:
        default = (", ".join(f"{j}: {v!r}" for j, v in p.default.items())
                   if isinstance(p.default, dict) else repr(p.default))
        unit = f" [{p.unit}]" if p.unit else ""
        lines.append(f"  {p.name}{unit} ({'/'.join(p.jobs)}; default {default}): {p.doc}")
    return "\n".join(lines)


def main_sweep(spec_path: str | Path, workers: int | None = None,
               scheduler: str | None = None, out: str | Path | None = None, *,
               retry_failed: bool = False, quiet: bool = False,
               json_output: bool = False) -> int:
    """The ``avianid sweep`` command: run a spec (path or bundled name), print a summary.

    Returns 0 when every case is ok, 1 when some failed or could not run (the sweep itself
    completed; re-run to fill in).  A bad spec raises :class:`InputError` before any case
    runs (the CLI turns it into exit status 2).
    """
    spec = load_spec(spec_path)
    out_dir = Path(out) if out is not None else default_out_dir(spec.source)
    report = run_sweep(spec, out_dir, workers=workers, scheduler=scheduler,
                       retry_failed=retry_failed, progress=not quiet and not json_output)
    if json_output:
        print(json.dumps(report.to_dict(), indent=2))
    elif not quiet:
        print(f"{spec.job} sweep {spec.source}: {report.n_cases} cases, {report.ran} run "
              f"({report.backend}), {report.skipped} already done, {report.failed} failed, "
              f"{report.not_run} not run; {report.elapsed_s:.1f} s"
              + (f", {rate:.2f} cases/s per worker" if (rate := report.cases_per_s_per_worker)
                 else ""))
        print(f"table: {Path(report.out_dir) / 'table.csv'}")
        for p in report.problems:
            print(f"  problem: {p}")
        if report.failed:
            for c in spec.cases:
                rec = read_case(report.out_dir, c.case_id)
                if rec and rec["status"] == "error":
                    print(f"  case {c.index + 1} failed: {rec['error']['type']}: "
                          f"{rec['error']['message']}".splitlines()[0])
    return 0 if report.ok else 1


def add_arguments(parser) -> None:
    """The ``sweep`` subcommand's arguments (for :mod:`avianid.cli`)."""
    parser.add_argument("spec", help="sweep spec TOML, or a bundled name: "
                        + ", ".join(bundled_specs()))
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: one per CPU; 0: in-process)")
    parser.add_argument("--scheduler", default=None,
                        help="address of a Dask distributed scheduler, e.g. tcp://host:8786")
    parser.add_argument("--out", default=None, help="output directory (default: "
                        "./sweep_<spec name>)")
    parser.add_argument("--retry-failed", action="store_true",
                        help="re-run cases recorded as errors")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    parser.add_argument("--json", action="store_true", help="print the run report as JSON")


def run_from_args(args) -> int:
    return main_sweep(args.spec, args.workers, args.scheduler, args.out,
                      retry_failed=args.retry_failed, quiet=args.quiet, json_output=args.json)


INTERRUPTED_NOTE = " (the cases done are kept: the same command resumes)"
"""What an interrupted sweep says after 'interrupted' (both entry points)."""


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m avianid.studies.sweep",
                                     description="run a parameter sweep",
                                     epilog=parameters_text(),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run_from_args(args)
    except AvianidError as err:
        print(f"avianid: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"avianid: interrupted{INTERRUPTED_NOTE}", file=sys.stderr)
        return 130


