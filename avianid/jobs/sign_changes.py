"""Robust sign changes of a signed time series (the crossings the summaries report).

A sampled series is cut into *runs* of one sign, bounded by the linearly interpolated zero
crossings and by the ends of the record (a sample exactly at zero keeps the sign before it,
so touching zero is not a change).  A crossing **counts** only when

* the sign after it holds for at least ``min_hold`` (until the next raw crossing or the end
  of the record: a run cut short by the end of the record that lasts less than ``min_hold``
  is not confirmed), and
* that sign differs from the *established* sign: the sign of the last run that held, or of
  the first run of the record before any run has held.

So a dip shorter than ``min_hold`` (and the crossing back out of it) is ignored, and a real
change is reported at the time the series crosses zero, not when the hold is confirmed.
The longest interval of each sign is the longest raw run (dips included, interpolated ends).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

DEFAULT_MIN_HOLD_OVER_T = 0.05
"""A new sign must hold this fraction of the toe-off time T for a crossing to count."""

_HOLD_ROUNDING_S = 1e-12


@dataclass(frozen=True)
class SignChanges:
    """The counted crossings of one series and its longest interval of each sign.

    crossings_s: times [s] of the counted crossings, increasing.
    new_signs: +1 or -1 per crossing (the sign after it).
    longest_positive_interval_s / longest_negative_interval_s: the longest raw run [s] of
        each sign (0 when the series never takes that sign).
    initial_sign: the sign of the first run (0 for an all-zero series).
    """

    crossings_s: tuple[float, ...]
    new_signs: tuple[int, ...]
    longest_positive_interval_s: float
    longest_negative_interval_s: float
    initial_sign: int

    def first(self, new_sign: int) -> float:
        """Time [s] of the first counted crossing to ``new_sign`` (+1 or -1); NaN if none."""
        for t, s in zip(self.crossings_s, self.new_signs, strict=True):
            if s == new_sign:
                return t
        return float("nan")


def sign_runs(t: np.ndarray, y: np.ndarray) -> list[tuple[int, float, float]]:
    """(sign, t_start [s], t_end [s]) of each run of one sign of ``y`` (n,) sampled at ``t``
    (n,), bounded by linearly interpolated zero crossings; [] for an all-zero series."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or y.shape != t.shape or t.size < 2:
        raise InputError(f"need two or more samples of equal shape, got t {t.shape}, "
                         f"y {y.shape}", field="y")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        i = int(np.flatnonzero(~(np.isfinite(t) & np.isfinite(y)))[0])
        raise InputError(f"non-finite value at sample {i}; sign changes need finite values",
                         field="y", row=i + 1)
    if np.any(np.diff(t) <= 0):
        raise InputError("time must increase strictly", field="t")
    s = np.sign(y)
    nz = np.flatnonzero(s)
    if nz.size == 0:
        return []
    s[: nz[0]] = s[nz[0]]  # leading zeros take the first sign
    for i in range(nz[0] + 1, s.size):  # a zero keeps the sign before it
        if s[i] == 0:
            s[i] = s[i - 1]
    change = np.flatnonzero(s[1:] != s[:-1])
    runs = []
    start = float(t[0])
    for i in change:
        tc = float(t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]))
        runs.append((int(s[i]), start, tc))
        start = tc
    runs.append((int(s[-1]), start, float(t[-1])))
    return runs


def sign_changes(t: np.ndarray, y: np.ndarray, min_hold_s: float) -> SignChanges:
    """The crossings of ``y`` (n,) at times ``t`` (n,) [s] whose new sign holds for at least
    ``min_hold_s`` [s] (rules in the module docstring), and the longest run of each sign."""
    if not min_hold_s >= 0:
        raise InputError("the minimum hold time must be >= 0 s", field="min_hold_s",
                         value=min_hold_s)
    runs = sign_runs(t, y)
    if not runs:
        return SignChanges((), (), 0.0, 0.0, 0)
    state = runs[0][0]
    times, signs = [], []
    for sign, a, b in runs[1:]:
        if sign != state and b - a >= min_hold_s - _HOLD_ROUNDING_S:
            times.append(a)
            signs.append(sign)
            state = sign
    longest = {+1: 0.0, -1: 0.0}
    for sign, a, b in runs:
        longest[sign] = max(longest[sign], b - a)
    return SignChanges(tuple(times), tuple(signs), longest[+1], longest[-1], runs[0][0])


def sign_change_summary(t: np.ndarray, y: np.ndarray, toe_off_time_s: float,
                        min_hold_over_T: float) -> dict:
    """JSON-ready sign changes of ``y`` (n,) at times ``t`` (n,) [s], found on t/T with a hold
    of ``min_hold_over_T``: ``crossings`` (a list of ``{"t_over_T", "t_s", "to"}``, "to"
    "positive" or "negative"), ``longest_positive_interval_s``,
    ``longest_negative_interval_s`` and the same over T."""
    T = float(toe_off_time_s)
    sc = sign_changes(np.asarray(t, dtype=float) / T, y, min_hold_over_T)
    return {
        "crossings": [{"t_over_T": x, "t_s": x * T, "to": "positive" if s > 0 else "negative"}
                      for x, s in zip(sc.crossings_s, sc.new_signs, strict=True)],
        "longest_positive_interval_s": sc.longest_positive_interval_s * T,
        "longest_negative_interval_s": sc.longest_negative_interval_s * T,
        "longest_positive_interval_over_T": sc.longest_positive_interval_s,
        "longest_negative_interval_over_T": sc.longest_negative_interval_s,
    }


__all__ = ["DEFAULT_MIN_HOLD_OVER_T", "SignChanges", "sign_change_summary", "sign_changes",
           "sign_runs"]
