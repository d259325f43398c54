"""``reproduce``, ``bench`` and ``sweep``: the studies built on many jobs."""

from __future__ import annotations

import argparse
import re

from ._common import FORCE_HELP, number, output, print_json


def _cmd_bench(args) -> int:
    if args.precision_dynamic:
        from ..studies.precision_dynamic import dynamic_work_precision, format_dynamic_precision

        doc = dynamic_work_precision()
        if args.json:
            print_json(doc)
        else:
            print(format_dynamic_precision(doc))
        return 0
    if args.precision is not None:
        from ..studies.precision import format_precision, run_precision

        doc = run_precision(args.precision or None)
        if args.json:
            print_json(doc)
        else:
            print(format_precision(doc))
        return 0
    from ..studies.bench import format_bench, run_bench

    r = run_bench(sweep=not args.no_sweep, repeats=args.repeats, dynamic=not args.no_dynamic,
                  reproduce=args.reproduce)
    if args.json:
        print_json(r)
    else:
        print(format_bench(r))
    return 0


def _cmd_reproduce(args) -> int:
    import time

    from ..studies.report_rows import FITTED_NOTE, verdict_counts
    from ..studies.reproduce_files import write_reproduction

    output(args, "--out", directory=True)
    t0 = time.perf_counter()
    rep = write_reproduction(args.out, max_frames=args.max_frames, progress=not args.quiet,
                             force=args.force)
    n = verdict_counts(rep.rows)
    print(f"avianid reproduce: {n['agree']} of {n['rows']} paper statements agree ({n['fitted']} "
          f"{FITTED_NOTE}), {n['disagree']} do not; {time.perf_counter() - t0:.1f} s")
    print(f"  wrote {args.out}/REPORT.md, REPORT.html, figures/, csv/, replays/")
    return 0


_DASK_SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


def _cmd_sweep(args) -> int:
    from ..errors import InputError
    from ..studies.sweep import run_from_args
    from ..studies.sweep.spec import MAX_CASES, case_limit

    if args.workers is not None and args.workers < 0:
        raise InputError(f"must be >= 0 (0: in-process), got {args.workers}", field="--workers")
    if args.scheduler is not None:
        scheme, sep, rest = args.scheduler.partition("://")
        if not (sep and scheme in _DASK_SCHEMES and rest) and not re.fullmatch(
                r"[\w.-]+:\d+", args.scheduler):
            raise InputError(f"{args.scheduler!r} is not a Dask scheduler address; give "
                             "tcp://HOST:PORT (or tls://, ws://, wss://, ucx://, inproc://)",
                             field="--scheduler", value=args.scheduler)
    output(args, "--out", directory=True, replaced_whole=False)  # a sweep adds its cases' files
    with case_limit(args.max_cases or MAX_CASES):
        return run_from_args(args)


def _add_reproduce(sub) -> None:
    s = sub.add_parser("reproduce", help="the whole paper on the bundled data: figures, CSV, "
                       "HTML replays and REPORT.md (the main job)")
    s.add_argument("--out", default="avianid-results", help="output directory")
    s.add_argument("--force", action="store_true", help=FORCE_HELP)
    s.add_argument("--max-frames", type=number(2, 100_000, integer=True), default=120,
                   help="frames per HTML replay")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_reproduce)


def _add_bench(sub) -> None:
    s = sub.add_parser("bench", help="measure the speed of the ground and perch jobs")
    s.add_argument("--json", action="store_true")
    s.add_argument("--repeats", type=number(1, 1000, integer=True), default=3)
    s.add_argument("--no-sweep", action="store_true", help="skip the sweep throughput figure")
    s.add_argument("--no-dynamic", action="store_true",
                   help="skip the PD / series-elastic / articulated-foot runs")
    s.add_argument("--reproduce", action="store_true",
                   help="also time one `avianid reproduce` in a fresh interpreter, in seconds "
                   "and in RK4 jumps of the same run (half a minute or more)")
    s.add_argument("--precision", nargs="?", const="", default=None, metavar="FIGURE",
                   help="instead: the work-precision diagram of the ground job's integrators "
                   "(take-off errors vs evaluations and wall time over rtol/atol and RK4 steps) "
                   "as a table, and as a figure written to FIGURE (e.g. precision.png) if given")
    s.add_argument("--precision-dynamic", action="store_true",
                   help="instead: the work-precision table of the implicit integrator on the PD, "
                   "series-elastic and articulated-foot runs (take-off errors vs evaluations over "
                   "rtol/atol, against the same runs at 1e-9 / 1e-11; a few minutes)")
    s.set_defaults(func=_cmd_bench)


def _add_sweep(sub) -> None:
    from ..studies import sweep
    from ..studies.sweep import spec as sweep_spec

    s = sub.add_parser("sweep", help="run a parameter sweep locally or on a Dask cluster",
                       epilog=sweep.parameters_text(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    sweep.add_arguments(s)
    s.add_argument("--max-cases", type=number(1, integer=True), default=None,
                   help="allow a spec with more cases than the default limit "
                   f"({sweep_spec.MAX_CASES})")
    s.set_defaults(func=_cmd_sweep)


PARSERS = {"reproduce": _add_reproduce, "bench": _add_bench, "sweep": _add_sweep}
"""Each subcommand of this module -> the function adding its parser to the subparsers."""
