"""Exceptions raised by avianid.

One root, :class:`AvianidError`; every subclass carries the offending value and a
message that says how to fix it.  The CLI turns any ``AvianidError`` into a one-line
message and a non-zero exit status.
"""

from __future__ import annotations


class AvianidError(Exception):
    """Root of every error avianid raises on purpose."""


class InputError(AvianidError, ValueError):
    """A user file or argument is wrong.

    ``source`` names the file (or argument), ``field`` the column / key / joint, ``row``
    the 1-based data row when there is one.
    """

    def __init__(self, message: str, *, source: str | None = None,
                 field: str | None = None, row: int | None = None, value=None):
        where = []
        if source is not None:
            where.append(str(source))
        if field is not None:
            where.append(f"'{field}'")
        if row is not None:
            where.append(f"row {row}")
        prefix = (": ".join([", ".join(where)]) + ": ") if where else ""
        super().__init__(prefix + message)
        self.message = message
        """The message without the file, field and row it is prefixed with."""
        self.source = source
        self.field = field
        self.row = row
        self.value = value


class MorphologyError(InputError):
    """A species file is missing a field or has an impossible value."""


class UnknownNameError(AvianidError, KeyError):
    """A name (species, joint, frame, preset) that does not exist; lists the valid ones."""

    def __init__(self, kind: str, name: str, valid):
        valid = sorted(valid)
        super().__init__(f"unknown {kind} '{name}'; valid: {', '.join(valid)}")
        self.kind = kind
        self.name = name
        self.valid = valid

    def __str__(self) -> str:  # KeyError would otherwise repr() the message
        return self.args[0]


class SimulationError(AvianidError, RuntimeError):
    """A forward simulation diverged or left its valid range; ``time`` says when."""

    def __init__(self, message: str, *, time: float | None = None):
        prefix = f"t = {time:.6f} s: " if time is not None else ""
        super().__init__(prefix + message)
        self.time = time
