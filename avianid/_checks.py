"""Number validators shared by the option and data classes: each raises
:class:`avianid.errors.InputError` naming the field (and keeping the bad value)."""

from __future__ import annotations

import math

from .errors import InputError


def finite(value, field: str) -> float:
    """``value`` as a float, rejected when it is NaN or infinite.

    value: the number to check.
    field: the name the error message gives (an option or attribute name).
    """
    x = float(value)
    if not math.isfinite(x):
        raise InputError("must be a finite number", field=field, value=value)
    return x


def positive(value, field: str) -> float:
    """``value`` as a float, rejected unless it is finite and > 0.

    value: the number to check.
    field: the name the error message gives (an option or attribute name).
    """
    x = finite(value, field)
    if x <= 0.0:
        raise InputError("must be > 0", field=field, value=value)
    return x

