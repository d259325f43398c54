"""Argument checks and shared constants of the analytical jumpers (SI units)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import InputError

TimeFunction = Callable[[np.ndarray], np.ndarray]

_XTOL = 1e-14  # root-finding tolerance on event times [s]


def _positive(value: float, name: str) -> None:
    if not (np.isfinite(value) and value > 0.0):
        raise InputError("must be positive and finite", field=name, value=value)


def _finite(value: float, name: str) -> None:
    if not np.isfinite(value):
        raise InputError("must be finite", field=name, value=value)


def _time_grid(t_start: float, t_end: float, n_samples: int) -> np.ndarray:
    _finite(t_start, "t_start")
    _finite(t_end, "t_end")
    if t_end <= t_start:
        raise InputError("must be later than t_start", field="t_end", value=t_end)
    if n_samples < 2:
        raise InputError("must be at least 2", field="n_samples", value=n_samples)
    return np.linspace(t_start, t_end, n_samples)


def _check_series_shapes(result, series: tuple[str, ...], *, width: int | None = None) -> int:
    """Check that ``result.t`` is (n,) and every attribute in ``series`` is (n,) (or
    (n, width)); returns n.  The error names the attribute with the wrong shape."""
    n = result.t.shape
    if len(n) != 1:
        raise InputError("must have shape (n,)", field="t")
    want = n if width is None else (n[0], width)
    for name in series:
        if getattr(result, name).shape != want:
            raise InputError(f"shape {getattr(result, name).shape} != {want}", field=name)
    return n[0]
