"""The ``avianid`` command: parse, call the library, print.  Thin on purpose.

Every subcommand prints a human summary, or one JSON object with ``--json``.  Any
:class:`avianid.errors.AvianidError` becomes a one-line ``avianid: error: ...`` message on
stderr and exit status 2; nothing is written half-way (outputs go to a temporary
directory that is moved into place only when complete).

One module per group of subcommands; each has ``PARSERS`` (subcommand -> the function
adding its parser) and its ``_cmd_*`` functions.  This module only builds the parser
from them and maps errors to exit codes.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import AvianidError
from ._common import Parser, number, print_json  # noqa: F401  (re-exported for scripts)

_COMMAND_MODULES = ("model_cmds", "kinematics_cmds", "runs", "replay_cmd", "studies_cmds", "export_cmds")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``avianid`` parser: every subcommand, or with ``command`` (a subcommand's name)
    that one alone, so that a command imports only the option choices it offers
    (``perch`` none of the simulation's).  The command modules themselves are light: each
    imports what its parsers offer inside the function adding them (its ``PARSERS``)."""
    import importlib

    p = Parser(prog="avianid", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    adders = {name: add for module in _COMMAND_MODULES
              for name, add in importlib.import_module(f"{__name__}.{module}").PARSERS.items()}
    for name, add in adders.items():
        if command not in adders or name == command:
            add(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv else None)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except AvianidError as err:
        print(f"avianid: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # the file system refused a write (full, read-only, vanished)
        where = f"{err.filename}: " if err.filename else ""
        print(f"avianid: error: {where}{err.strerror or err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C: outputs are staged, so nothing half-written is left
        resume = ""
        if args.command == "sweep":
            from ..studies.sweep.cli import INTERRUPTED_NOTE as resume
        print(f"avianid: interrupted{resume}", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
