"""What every subcommand shares: the one-line-error parser, checked number types, the
output-path check, JSON printing and the figure writer."""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

# argparse takes "-1e-5" or "-inf" for an option unless it looks like a negative number
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*([eE][-+]?\d+)?|\.\d+([eE][-+]?\d+)?|inf|infinity|nan)$",
                              re.IGNORECASE)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``avianid: error: ...``, exit 2) and negative numbers
    in any notation taken as values."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):
        self.exit(2, f"avianid: error: {message} (see '{self.prog} --help')\n")


def number(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           integer: bool = False, unit: str = ""):
    """An argparse type: a finite number (an integer if ``integer``) in [lo, hi] (or (lo, hi]
    with ``lo_open``); argparse adds the option's name to the message."""

    def parse(text: str):
        kind = "an integer" if integer else "a number"
        try:
            x = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}") from None
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        u = f" {unit}" if unit else ""
        if lo is not None and (x <= lo if lo_open else x < lo):
            raise argparse.ArgumentTypeError(f"must be {'>' if lo_open else '>='} {lo:g}{u}, "
                                             f"got {text}")
        if hi is not None and x > hi:
            raise argparse.ArgumentTypeError(f"must be <= {hi:g}{u}, got {text}")
        return x

    parse.__name__ = "integer" if integer else "number"
    return parse


POSITIVE = number(0.0, lo_open=True)
NON_NEGATIVE = number(0.0)


def output(args, option: str, *, directory: bool, replaced_whole: bool = True) -> None:
    """Refuse an unusable output path before any work (see avianid._files.check_output);
    ``replaced_whole`` False: a directory the command only adds files to (it may hold the
    inputs)."""
    from .._files import check_output

    name = option.lstrip("-").replace("-", "_")
    value = getattr(args, name, None)
    if value:
        inputs = [] if directory and not replaced_whole else input_paths(args)
        check_output(value, option, directory=directory, inputs=inputs,
                     protected=result_files(args))


def result_files(args) -> list[Path]:
    """The files of the result directories among ``args`` (``result_dir``: one, or several
    for replay): those its completion marker lists, and the marker."""
    from ..jobs.files import COMPLETE_MARKER, read_marker

    given = getattr(args, "result_dir", None)
    out = []
    for d in given if isinstance(given, list) else [given]:
        marker = read_marker(d) if isinstance(d, (str, Path)) else None
        if marker is not None:
            out += [Path(d) / f for f in marker.get("files", []) if isinstance(f, str)]
            out.append(Path(d) / COMPLETE_MARKER)
    return out


INPUT_ARGUMENTS = ("file", "kinematics", "spec", "force_plate", "result_dir", "species",
                   "species_dir")
"""The arguments of any command that name files or directories it reads (a species only
as a TOML path; names, choices and the command itself are not paths)."""


def input_paths(args) -> list:
    """The paths among ``args``' :data:`INPUT_ARGUMENTS` (an output must not destroy them)."""
    out = []
    for key in INPUT_ARGUMENTS:
        value = getattr(args, key, None)
        for v in value if isinstance(value, list) else [value]:
            if not isinstance(v, (str, Path)):
                continue
            if key == "species" and not str(v).lower().endswith(".toml"):
                continue
            out.append(v)
    return out


def print_json(obj) -> None:
    from ..jobs.files import dumps

    print(dumps(obj))



# ---- perch / ground --------------------------------------------------------------------
def figures(job: str, stage, **results) -> list:
    """Write a job's figures into ``stage`` (matplotlib, via the leaf viz package)."""
    from ..viz.jobs import figures_for_job

    return figures_for_job(job, stage, **results)


FORCE_HELP = ("replace --out even when it exists and is not an avianid result (it is "
              "always replaced whole, never merged)")

