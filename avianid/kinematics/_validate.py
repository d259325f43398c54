"""Checks shared by the kinematics containers: frozen finite arrays, names, time, units.

Each raises :class:`avianid.errors.InputError` naming the field and, where it applies, the
1-based row, so every container rejects bad input the same way where it enters.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InputError

_UNITS = ("rad", "m")


def _frozen_array(x, name: str, ndim: int) -> np.ndarray:
    arr = np.array(x, dtype=float)  # a copy: the caller's array stays theirs
    if arr.ndim != ndim:
        raise InputError(f"must be {ndim}-D, got shape {arr.shape}", field=name)
    if not np.all(np.isfinite(arr)):
        idx = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"contains a non-finite value at index {tuple(int(i) for i in idx)}",
                         field=name, row=int(idx[0]) + 1)
    arr.setflags(write=False)
    return arr


def _check_names(names: Sequence[str], what: str = "joint_names") -> tuple[str, ...]:
    names = tuple(names)
    if not all(isinstance(n, str) and n for n in names):
        raise InputError("names must be non-empty strings", field=what, value=names)
    seen = set()
    for n in names:
        if n in seen:
            raise InputError(f"duplicate name '{n}'", field=what, value=names)
        seen.add(n)
    return names


def _check_time(t: np.ndarray, source: str | None = None, field_name: str = "t", *,
                what: str = "time", unit: str = " s") -> None:
    """Strictly increasing time; the error names the first offending (1-based) row (``what``
    and ``unit``: how the values are named, e.g. frames without a unit)."""
    if t.size >= 2:
        dt = np.diff(t)
        bad = np.flatnonzero(dt <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            kind = "duplicate" if dt[bad[0]] == 0 else "decreasing"
            a, b = (float(t[i]), float(t[i - 1]))
            if unit == "":  # counts: 1003, not 1003.0
                a, b = (int(x) if x.is_integer() else x for x in (a, b))
            raise InputError(
                f"{what} must increase strictly; {kind} {what} {a!r}{unit} after {b!r}{unit}",
                source=source, field=field_name, row=i + 1, value=float(t[i]))


MAX_SAMPLE_STEP_S = 0.25
"""The longest typical time step [s] of a take-off record (kinematics knots or frames, force
plates): a take-off lasts well under a second, so a median step this long means a time
column in milliseconds or frames."""


def check_time_unit(t: np.ndarray, source: str | None, field_name: str = "time_s") -> None:
    """InputError where the median step of the times t [s] exceeds :data:`MAX_SAMPLE_STEP_S`
    (a long record in seconds passes; one in milliseconds or frame numbers does not)."""
    if t.size < 2:
        return
    step = float(np.median(np.diff(t)))
    if step > MAX_SAMPLE_STEP_S:
        raise InputError(f"the time column's median step is {step:g} s, but a take-off record "
                         f"is sampled far more finely (limit {MAX_SAMPLE_STEP_S:g} s): is the time "
                         "in milliseconds (divide by 1000) or in frames (divide by the frame "
                         "rate)? give it in seconds", source=source, field=field_name, value=step)


def _check_units(units, n):
    units = ("rad",) * n if units is None else tuple(units)
    if len(units) != n or any(u not in _UNITS for u in units):
        raise InputError(f"units must be one of {_UNITS} per joint", field="units",
                         value=units)
    return units


def _check_finite(columns, message: str, source: str | None) -> None:
    """Raise :class:`InputError` with ``message`` at the first NaN or inf of ``columns``, a
    sequence of (array (n, k), labels (k,)); the error names the label and 1-based row."""
    for arr, labels in columns:
        bad = np.argwhere(~np.isfinite(arr))
        if bad.size:
            i, j = (int(b) for b in bad[0])
            raise InputError(message, source=source, field=labels[j], row=i + 1,
                             value=float(arr[i, j]))
