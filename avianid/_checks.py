"""Number validators shared by the option and data classes: each raises
:class:`avianid.errors.InputError` naming the field (and keeping the bad value)."""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError


def finite(value, field: str) -> float:
    """``value`` as a float, rejected when it is not a number, NaN or infinite.

    value: the number to check.
    field: the name the error message gives (an option or attribute name).
    """
    if isinstance(value, bool):
        raise InputError(f"must be a number, got {value!r}", field=field, value=value)
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"must be a number, got {value!r}", field=field, value=value) from None
    if not math.isfinite(x):
        raise InputError(f"must be a finite number, got {value!r}", field=field, value=value)
    return x


def flag(value, field: str) -> bool:
    """``value`` as a bool, rejected unless it is one (True/False or a numpy bool): a string
    such as "no" or "false" would otherwise count as true.

    value: the flag to check.
    field: the name the error message gives (an option or attribute name).
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise InputError(f"must be True or False, got {value!r}", field=field, value=value)


def positive(value, field: str) -> float:
    """``value`` as a float, rejected unless it is finite and > 0.

    value: the number to check.
    field: the name the error message gives (an option or attribute name).
    """
    x = finite(value, field)
    if x <= 0.0:
        raise InputError(f"must be > 0, got {value!r}", field=field, value=value)
    return x


def non_negative(value, field: str) -> float:
    """``value`` as a float, rejected unless it is finite and >= 0."""
    x = finite(value, field)
    if x < 0.0:
        raise InputError(f"must be >= 0, got {value!r}", field=field, value=value)
    return x


def in_range(value, field: str, lo: float, hi: float, *, unit: str = "",
             advice: str = "") -> float:
    """``value`` as a float, rejected unless it is finite and in [lo, hi]; ``advice`` is
    appended to the message (what to do instead)."""
    x = finite(value, field)
    if not lo <= x <= hi:
        u = f" {unit}" if unit else ""
        raise InputError(f"must be in [{lo:g}, {hi:g}]{u}, got {value!r}"
                         + (f"; {advice}" if advice else ""), field=field, value=value)
    return x


def work_bound(n: float, limit: int, what: str, field: str, advice: str) -> int:
    """Refuse a run of ``n`` samples or steps past ``limit`` before any of it is done."""
    if not math.isfinite(n) or n > limit:
        raise InputError(f"would take {n:.3g} {what}, more than the limit of {limit:g}; "
                         f"{advice}", field=field, value=n)
    return int(n)
