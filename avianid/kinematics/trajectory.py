"""Joint kinematics: angle conventions, time-continuous joint motion and sampled trajectories.

Everything here works in SI units (s, rad, m) on numpy arrays; reading and writing files is
:mod:`avianid.kinematics.files`'s job.  Four concepts live here because each is a few lines on top of the
previous one:

* :class:`Trajectory` - samples ``t, q, v, a`` of named joints (the result every dynamics
  layer consumes).
* Angle conventions (see :mod:`avianid.conventions`): converters between the model's relative
  joint coordinates, Henry et al. (2005) anatomical included angles and absolute segment
  angles to the horizontal; :func:`check_limits` for joint ranges.
* Digitised 2D landmarks (:class:`Landmarks`) -> absolute segment angles and relative joint
  coordinates, with a digitising-error check on segment lengths.
* :class:`JointMotion` - time-continuous joint kinematics: an interpolating cubic spline
  through sparse knots (the paper's method), a smoothing spline for dense noisy samples, or
  analytic functions (the wing model), stacked into one motion.
"""

from __future__ import annotations

import bisect
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.interpolate as si
import scipy.linalg as sl
import scipy.sparse as sp

from ..conventions import ALL_WING_JOINTS, LEG_JOINTS, LEG_SEGMENTS
from ..errors import InputError, UnknownNameError

__all__ = [
    "ABSOLUTE_SEGMENTS",
    "DEFAULT_LIMITS",
    "LANDMARK_NAMES",
    "MIN_SMOOTHING_SAMPLES",
    "MIN_SPLINE_KNOTS",
    "SEGMENT_ENDPOINTS",
    "DigitisingWarning",
    "JointMotion",
    "LandmarkAngles",
    "Landmarks",
    "SegmentLengthReport",
    "Trajectory",
    "absolute_to_relative",
    "anatomical_to_relative",
    "check_limits",
    "find_limit_violation",
    "landmarks_to_angles",
    "relative_to_absolute",
    "relative_to_anatomical",
    "segment_lengths",
]

_PI = math.pi

# ---------------------------------------------------------------------------------------
# Joint limits
# ---------------------------------------------------------------------------------------

DEFAULT_LIMITS: dict[str, tuple[float, float]] = {
    "tmt": (0.0, _PI),
    "ankle": (-_PI, 0.0),
    "knee": (0.0, _PI),
    "hip": (-_PI, 0.0),
    **{name: (-_PI, _PI) for name in ALL_WING_JOINTS},
}
"""Default joint ranges [rad] in relative coordinates.  The leg ranges are the anatomical
included angles' (0, pi) mapped through :mod:`avianid.conventions`; the wing ranges are a
placeholder until the model layer supplies limits from the URDF."""

LIMIT_TOLERANCE_RAD = 1e-9
"""Slack on joint limits so that a value written as exactly 180 deg, which becomes pi only to
rounding, is not rejected.  Values are never clipped."""


def _merged_limits(limits: Mapping[str, tuple[float, float]] | None):
    merged = dict(DEFAULT_LIMITS)
    if limits:
        for name, (lo, hi) in limits.items():
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InputError(f"joint limits must be finite with lo < hi, got ({lo}, {hi})",
                                 source="limits", field=name, value=(lo, hi))
            merged[name] = (float(lo), float(hi))
    return merged


def find_limit_violation(q: np.ndarray, joint_names: Sequence[str],
                         limits: Mapping[str, tuple[float, float]] | None = None
                         ) -> tuple[int, int, int, float, float] | None:
    """First out-of-range value as (column, row index, count in that column, lo, hi), or None.

    ``q``: (n, n_joints) relative joint coordinates [rad]; ``limits`` overrides or extends
    :data:`DEFAULT_LIMITS`.  A joint with no known limits is an :class:`UnknownNameError`: an
    unchecked joint would be a silent hole.
    """
    q = np.asarray(q, dtype=float)
    merged = _merged_limits(limits)
    for j, name in enumerate(joint_names):
        if name not in merged:
            raise UnknownNameError("joint (no limits known)", name, merged)
        lo, hi = merged[name]
        col = q[:, j]
        bad = np.flatnonzero((col < lo - LIMIT_TOLERANCE_RAD) | (col > hi + LIMIT_TOLERANCE_RAD))
        if bad.size:
            return j, int(bad[0]), int(bad.size), lo, hi
    return None


def check_limits(q: np.ndarray, joint_names: Sequence[str],
                 limits: Mapping[str, tuple[float, float]] | None = None, *,
                 source: str | None = None) -> None:
    """Raise :class:`InputError` naming joint, 1-based row and value at the first value of
    ``q`` (n, n_joints) [rad] outside its joint's range (see :func:`find_limit_violation`)."""
    hit = find_limit_violation(q, joint_names, limits)
    if hit is None:
        return
    j, i, count, lo, hi = hit
    name = joint_names[j]
    val = float(np.asarray(q, dtype=float)[i, j])
    raise InputError(
        f"joint '{name}' = {val:.6g} rad ({math.degrees(val):.4g} deg) is outside its range "
        f"[{lo:.4g}, {hi:.4g}] rad ([{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg); "
        f"{count} sample(s) out of range. Check the angle convention and unit, or pass wider "
        "limits", source=source, field=name, row=i + 1, value=val)


def _wrap_near(angle: np.ndarray, centre: float) -> np.ndarray:
    """Angle equivalent to ``angle`` (mod 2 pi) in [centre - pi, centre + pi)."""
    return centre + np.mod(angle - centre + _PI, 2.0 * _PI) - _PI


# ---------------------------------------------------------------------------------------
# Trajectory
# ---------------------------------------------------------------------------------------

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


def _check_time(t: np.ndarray, source: str | None = None, field_name: str = "t") -> None:
    """Strictly increasing time; the error names the first offending (1-based) row."""
    if t.size >= 2:
        dt = np.diff(t)
        bad = np.flatnonzero(dt <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            kind = "duplicate" if dt[bad[0]] == 0 else "decreasing"
            raise InputError(
                f"time must increase strictly; {kind} time {t[i]!r} s after {t[i - 1]!r} s",
                source=source, field=field_name, row=i + 1, value=float(t[i]))


@dataclass(frozen=True)
class Trajectory:
    """Sampled joint kinematics.

    Attributes:
        t: (n,) sample times [s], strictly increasing.
        q: (n, n_joints) joint coordinates [``units``; rad for every joint angle].
        v: (n, n_joints) their time derivatives [unit/s].
        a: (n, n_joints) second derivatives [unit/s^2].
        joint_names: (n_joints,) names, in column order.
        units: (n_joints,) unit of each q column, "rad" or "m"; empty means all "rad".
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    joint_names: tuple[str, ...]
    units: tuple[str, ...] = ()

    def __post_init__(self):
        t = _frozen_array(self.t, "t", 1)
        if t.size == 0:
            raise InputError("needs at least one sample", field="t")
        _check_time(t)
        names = _check_names(self.joint_names)
        arrays = {}
        for key in ("q", "v", "a"):
            arr = _frozen_array(getattr(self, key), key, 2)
            if arr.shape != (t.size, len(names)):
                raise InputError(f"shape {arr.shape} != (len(t), len(joint_names)) = "
                                 f"{(t.size, len(names))}", field=key)
            arrays[key] = arr
        units = tuple(self.units) if self.units else ("rad",) * len(names)
        if len(units) != len(names) or any(u not in _UNITS for u in units):
            raise InputError(f"units must be one of {_UNITS} per joint", field="units",
                             value=units)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "units", units)
        for key, arr in arrays.items():
            object.__setattr__(self, key, arr)

    @property
    def n_samples(self) -> int:
        return self.t.size

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    def index(self, name: str) -> int:
        """Column of joint ``name``."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise UnknownNameError("joint", name, self.joint_names) from None

    def joint(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, v, a) columns of one joint, each (n,)."""
        j = self.index(name)
        return self.q[:, j], self.v[:, j], self.a[:, j]

    def select(self, names: Sequence[str]) -> Trajectory:
        """A trajectory with only ``names``, in that order."""
        cols = [self.index(n) for n in names]
        return Trajectory(self.t, self.q[:, cols], self.v[:, cols], self.a[:, cols],
                          tuple(names), tuple(self.units[c] for c in cols))

    def merge(self, other: Trajectory) -> Trajectory:
        """Columns of ``self`` then ``other``; both must have identical sample times."""
        if self.t.shape != other.t.shape or not np.array_equal(self.t, other.t):
            raise InputError("cannot merge trajectories sampled at different times; sample "
                             "both motions on the same grid", field="t")
        clash = set(self.joint_names) & set(other.joint_names)
        if clash:
            raise InputError(f"both trajectories contain {sorted(clash)}", field="joint_names")
        return Trajectory(self.t, np.hstack([self.q, other.q]), np.hstack([self.v, other.v]),
                          np.hstack([self.a, other.a]), self.joint_names + other.joint_names,
                          self.units + other.units)


# ---------------------------------------------------------------------------------------
# Angle conventions (see avianid.conventions for the definitions)
# ---------------------------------------------------------------------------------------

ABSOLUTE_SEGMENTS: tuple[str, ...] = ("foot",) + LEG_SEGMENTS + ("body",)
"""Segments whose absolute angle phi (anticlockwise from the world horizontal) a file in the
absolute convention gives, from the ground up; phi_body is the back line pointing forward."""

# included angle = offset + sign * q_relative   (conventions.py)
_ANATOMICAL = {"tmt": (0.0, 1.0), "ankle": (_PI, 1.0), "knee": (_PI, -1.0), "hip": (0.0, -1.0)}


def _leg_only(angles: Mapping[str, object], valid: Sequence[str]) -> None:
    for name in angles:
        if name not in valid:
            raise UnknownNameError("leg joint", name, valid)


def anatomical_to_relative(angles: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Henry et al. (2005) included angles [rad] -> relative joint coordinates [rad].

    Keys are the model's leg joint names (the anatomical *toe* angle is keyed ``"tmt"``); any
    subset of them, each value an array of any shape.
    """
    _leg_only(angles, LEG_JOINTS)
    out = {}
    for name, value in angles.items():
        offset, sign = _ANATOMICAL[name]
        out[name] = sign * (np.asarray(value, dtype=float) - offset)
    return out


def relative_to_anatomical(q: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Relative joint coordinates [rad] -> Henry et al. included angles [rad] (same keys)."""
    _leg_only(q, LEG_JOINTS)
    out = {}
    for name, value in q.items():
        offset, sign = _ANATOMICAL[name]
        out[name] = offset + sign * np.asarray(value, dtype=float)
    return out


def _require(mapping: Mapping[str, object], names: Sequence[str], what: str) -> None:
    missing = [n for n in names if n not in mapping]
    if missing:
        raise InputError(f"missing {what} {missing}; all of {list(names)} are needed",
                         field=missing[0])
    _leg_only(mapping, names)


def relative_to_absolute(q: Mapping[str, np.ndarray],
                         phi_foot: np.ndarray | float) -> dict[str, np.ndarray]:
    """Relative leg joint coordinates + foot pitch -> absolute segment angles [rad].

    ``q`` must hold all four leg joints; ``phi_foot`` is the root pitch (direction rear toe
    -> front toe).  Returns phi for every name in :data:`ABSOLUTE_SEGMENTS`, unwrapped (plain
    sums, so a continuous input gives a continuous output).
    """
    _require(q, LEG_JOINTS, "leg joints")
    phi = {"foot": np.asarray(phi_foot, dtype=float)}
    running = phi["foot"]
    for joint, segment in zip(LEG_JOINTS, LEG_SEGMENTS + ("body",), strict=True):
        running = running + np.asarray(q[joint], dtype=float)
        phi[segment] = running
    return phi


def absolute_to_relative(phi: Mapping[str, np.ndarray],
                         limits: Mapping[str, tuple[float, float]] | None = None
                         ) -> dict[str, np.ndarray]:
    """Absolute segment angles [rad] (all of :data:`ABSOLUTE_SEGMENTS`) -> relative leg joints.

    Each joint angle is the difference of its two segments' angles taken modulo 2 pi into the
    2 pi-wide interval centred on the middle of the joint's range (``limits``, default
    :data:`DEFAULT_LIMITS`), so angles measured with atan2 (jumping at +-pi) or in 0..360 give
    the same coordinates.  The root pitch is ``phi["foot"]`` itself.
    """
    _require(phi, ABSOLUTE_SEGMENTS, "segments")
    merged = _merged_limits(limits)
    out = {}
    chain = ABSOLUTE_SEGMENTS
    for joint, parent, child in zip(LEG_JOINTS, chain[:-1], chain[1:], strict=True):
        lo, hi = merged[joint]
        diff = np.asarray(phi[child], dtype=float) - np.asarray(phi[parent], dtype=float)
        out[joint] = _wrap_near(diff, 0.5 * (lo + hi))
    return out


# ---------------------------------------------------------------------------------------
# Digitised landmarks
# ---------------------------------------------------------------------------------------

LANDMARK_NAMES: tuple[str, ...] = ("toe_rear", "toe_front", "tmt", "ankle", "knee", "hip",
                                   "back_rear", "back_front")
"""Digitised points: rear toe tip A (hallux), front toe tip C (digit III), TMT, ankle
(intertarsal), knee and hip joint centres, and two markers on the back line (rear, front)."""

SEGMENT_ENDPOINTS: dict[str, tuple[str, str]] = {
    "foot": ("toe_rear", "toe_front"),
    "tarsometatarsus": ("tmt", "ankle"),
    "tibiotarsus": ("ankle", "knee"),
    "femur": ("knee", "hip"),
    "body": ("back_rear", "back_front"),
}
"""Segment -> (from, to) landmarks; phi is the direction from -> to (conventions.py)."""


class DigitisingWarning(UserWarning):
    """Digitised segment lengths vary more from frame to frame than the threshold allows."""


@dataclass(frozen=True)
class Landmarks:
    """Per-frame 2D landmark positions.

    Attributes:
        t: (n,) frame times [s], strictly increasing.
        names: (n_landmarks,) names from :data:`LANDMARK_NAMES`.
        xy: (n, n_landmarks, 2) positions [``unit``] in the sagittal plane with x in the
            direction the bird faces (forward) and y up.
        unit: length unit of ``xy`` (e.g. "px" or "m"); lengths are reported in it.
        source: where the points came from (a file name), used in error messages.
    """

    t: np.ndarray
    names: tuple[str, ...]
    xy: np.ndarray
    unit: str = "px"
    source: str | None = None

    def __post_init__(self):
        t = _frozen_array(self.t, "t", 1)
        _check_time(t, self.source)
        names = _check_names(self.names, "names")
        for n in names:
            if n not in LANDMARK_NAMES:
                raise UnknownNameError("landmark", n, LANDMARK_NAMES)
        xy = _frozen_array(self.xy, "xy", 3)
        if xy.shape != (t.size, len(names), 2):
            raise InputError(f"xy has shape {xy.shape}, expected (len(t), len(names), 2) = "
                             f"{(t.size, len(names), 2)}", source=self.source, field="xy")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "xy", xy)

    def point(self, name: str) -> np.ndarray:
        """(n, 2) positions of one landmark."""
        try:
            return self.xy[:, self.names.index(name)]
        except ValueError:
            raise UnknownNameError("landmark", name, self.names) from None


@dataclass(frozen=True)
class SegmentLengthReport:
    """Frame-to-frame variation of digitised segment lengths (a digitising-error check).

    Attributes:
        segments: (n_segments,) names from :data:`SEGMENT_ENDPOINTS`.
        mean, std: (n_segments,) mean and standard deviation of each length [``unit``].
        max_relative_deviation: (n_segments,) max over frames of |L - mean| / mean [-].
        worst_row: (n_segments,) 1-based frame row where that maximum occurs.
        threshold: max_relative_deviation above which a :class:`DigitisingWarning` is issued.
        unit: length unit.
    """

    segments: tuple[str, ...]
    mean: np.ndarray
    std: np.ndarray
    max_relative_deviation: np.ndarray
    worst_row: np.ndarray
    threshold: float
    unit: str

    @property
    def exceeded(self) -> tuple[str, ...]:
        """Segments whose variation exceeds the threshold."""
        return tuple(s for s, d in zip(self.segments, self.max_relative_deviation, strict=True)
                     if d > self.threshold)

    def summary(self) -> str:
        lines = [f"{'segment':<16}{'mean':>10}{'std':>10}{'max dev':>9}  row"]
        for i, s in enumerate(self.segments):
            lines.append(f"{s:<16}{self.mean[i]:>10.4g}{self.std[i]:>10.3g}"
                         f"{100 * self.max_relative_deviation[i]:>8.2f}%  {self.worst_row[i]}")
        return "\n".join(lines)


def segment_lengths(landmarks: Landmarks, *, threshold: float = 0.05) -> SegmentLengthReport:
    """Length statistics of every segment whose two landmarks are present.

    Warns with :class:`DigitisingWarning` when a segment's maximum relative deviation from its
    mean length exceeds ``threshold`` (default 5 %): rigid segments should not change length,
    so a large variation means mis-placed points or out-of-plane motion.
    """
    if not (threshold > 0 and math.isfinite(threshold)):
        raise InputError("must be a positive fraction", field="threshold", value=threshold)
    segs, mean, std, dev, worst = [], [], [], [], []
    for seg, (a, b) in SEGMENT_ENDPOINTS.items():
        if a not in landmarks.names or b not in landmarks.names:
            continue
        length = np.linalg.norm(landmarks.point(b) - landmarks.point(a), axis=1)
        m = float(length.mean())
        if m <= 0:
            raise InputError(f"segment '{seg}' has zero length in every frame ({a} and {b} "
                             "coincide)", source=landmarks.source, field=b)
        rel = np.abs(length - m) / m
        segs.append(seg)
        mean.append(m)
        std.append(float(length.std()))
        dev.append(float(rel.max()))
        worst.append(int(np.argmax(rel)) + 1)
    report = SegmentLengthReport(tuple(segs), np.array(mean), np.array(std), np.array(dev),
                                 np.array(worst, dtype=int), float(threshold), landmarks.unit)
    if report.exceeded:
        where = f"{landmarks.source}: " if landmarks.source else ""
        details = ", ".join(
            f"{s} {100 * report.max_relative_deviation[i]:.1f}% (row {report.worst_row[i]})"
            for i, s in enumerate(report.segments) if s in report.exceeded)
        warnings.warn(f"{where}digitised segment lengths vary by more than "
                      f"{100 * threshold:.1f}%: {details}", DigitisingWarning, stacklevel=2)
    return report


@dataclass(frozen=True)
class LandmarkAngles:
    """Angles from digitised landmarks.

    Attributes:
        t: (n,) frame times [s].
        phi: (n, 5) absolute segment angles [rad], columns :data:`ABSOLUTE_SEGMENTS`,
            unwrapped along time.
        q: (n, 4) relative leg joint coordinates [rad], columns ``LEG_JOINTS``.
        lengths: the segment-length report.
    """

    t: np.ndarray
    phi: np.ndarray
    q: np.ndarray
    lengths: SegmentLengthReport
    segments: tuple[str, ...] = ABSOLUTE_SEGMENTS
    joint_names: tuple[str, ...] = LEG_JOINTS

    def __post_init__(self):
        t = _frozen_array(self.t, "t", 1)
        for key, names in (("phi", self.segments), ("q", self.joint_names)):
            arr = _frozen_array(getattr(self, key), key, 2)
            if arr.shape != (t.size, len(names)):
                raise InputError(f"shape {arr.shape} != {(t.size, len(names))}", field=key)
            object.__setattr__(self, key, arr)
        object.__setattr__(self, "t", t)

    @property
    def root_pitch(self) -> np.ndarray:
        """(n,) foot pitch phi_foot [rad] (the planar root's rotation)."""
        return self.phi[:, 0]


def landmarks_to_angles(landmarks: Landmarks, *, max_length_variation: float = 0.05,
                        limits: Mapping[str, tuple[float, float]] | None = None
                        ) -> LandmarkAngles:
    """Absolute segment angles and relative joint coordinates from all eight landmarks.

    Raises :class:`InputError` if a landmark is missing or a joint leaves its range (the row
    is named); warns (:class:`DigitisingWarning`) when segment lengths vary by more than
    ``max_length_variation``.
    """
    missing = [n for n in LANDMARK_NAMES if n not in landmarks.names]
    if missing:
        raise InputError(f"missing landmarks {missing}; angles need all of "
                         f"{list(LANDMARK_NAMES)}", source=landmarks.source, field=missing[0])
    report = segment_lengths(landmarks, threshold=max_length_variation)
    phi = {}
    for seg, (a, b) in SEGMENT_ENDPOINTS.items():
        d = landmarks.point(b) - landmarks.point(a)
        phi[seg] = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    rel = absolute_to_relative(phi, limits)
    q = np.column_stack([rel[j] for j in LEG_JOINTS])
    check_limits(q, LEG_JOINTS, limits, source=landmarks.source)
    return LandmarkAngles(landmarks.t, np.column_stack([phi[s] for s in ABSOLUTE_SEGMENTS]), q,
                          report)


# ---------------------------------------------------------------------------------------
# Time-continuous joint motion
# ---------------------------------------------------------------------------------------

MIN_SPLINE_KNOTS = 4
"""A cubic needs four points to be determined; fewer knots give no acceleration information."""

MIN_SMOOTHING_SAMPLES = 8

TIME_TOLERANCE_S = 1e-9
"""Times this close outside [t_start, t_end] count as inside (grid rounding)."""


class _PolyBlock:
    """Piecewise polynomial of degree k for several joints, evaluated with q, v, a at once.

    ``x``: (m + 1,) breakpoints; ``c``: (m, k + 1, n_joints) coefficients of
    (t - x[i])**(k - j) on interval i (highest power first, as scipy's PPoly).
    """

    def __init__(self, x: np.ndarray, c: np.ndarray):
        m, kp1, nj = c.shape
        k = kp1 - 1
        # q, v and a coefficients in one array so a single gather and one Horner loop give
        # all three (Python-call overhead dominates on these small arrays).
        g = np.zeros((m, 3, kp1, nj))
        g[:, 0] = c
        powers = np.arange(k, 0, -1, dtype=float)  # k, k-1, ..., 1
        g[:, 1, 1:] = c[:, :-1] * powers[:, None]
        if k >= 2:
            g[:, 2, 2:] = c[:, :-2] * (powers[:-1] * (powers[:-1] - 1))[:, None]
        self.x = np.ascontiguousarray(x, dtype=float)
        self._x_list = self.x.tolist()  # bisect on a list beats numpy for one time
        self.g = g
        self.k = k
        self.n_joints = nj
        self.t_start = float(x[0])
        self.t_end = float(x[-1])

    def _evaluate_one(self, t: float):
        tc = min(max(t, self.t_start), self.t_end)
        i = min(max(bisect.bisect_right(self._x_list, tc) - 1, 0), len(self._x_list) - 2)
        dt = tc - self._x_list[i]
        gi = self.g[i]
        r = gi[:, 0].copy()  # r is written to below; never alias the coefficients
        for j in range(1, self.k + 1):
            r = r * dt + gi[:, j]
        if t < self.t_start - TIME_TOLERANCE_S or t > self.t_end + TIME_TOLERANCE_S:
            r[1:] = 0.0
        return r[0:1], r[1:2], r[2:3]

    def evaluate(self, t: np.ndarray):
        if t.size == 1:
            return self._evaluate_one(float(t[0]))
        tc = np.clip(t, self.t_start, self.t_end)
        idx = np.searchsorted(self.x, tc, side="right") - 1
        np.clip(idx, 0, self.x.size - 2, out=idx)
        dt = (tc - self.x[idx])[:, None, None]
        gi = self.g[idx]
        r = gi[:, :, 0]
        for j in range(1, self.k + 1):
            r = r * dt + gi[:, :, j]
        q, v, a = r[:, 0], r[:, 1], r[:, 2]
        outside = (t < self.t_start - TIME_TOLERANCE_S) | (t > self.t_end + TIME_TOLERANCE_S)
        if outside.any():  # holding an end pose: the pose stays, the motion stops
            v[outside] = 0.0
            a[outside] = 0.0
        return q, v, a


class _FunctionBlock:
    """Analytic q(t), v(t), a(t) for several joints on [t_start, t_end]."""

    def __init__(self, func, n_joints: int, t_start: float, t_end: float):
        self.func = func
        self.n_joints = n_joints
        self.t_start = t_start
        self.t_end = t_end

    def evaluate(self, t: np.ndarray):
        lo, hi = self.t_start - TIME_TOLERANCE_S, self.t_end + TIME_TOLERANCE_S
        outside = (t < lo) | (t > hi)
        held = outside.any()
        tc = np.clip(t, self.t_start, self.t_end) if held or t.min() < self.t_start \
            or t.max() > self.t_end else t
        shape = (t.size, self.n_joints)
        q, v, a = (np.asarray(x, dtype=float).reshape(shape) for x in self.func(tc))
        if held:
            v, a = v.copy(), a.copy()  # func's arrays are its own
            v[outside] = 0.0
            a[outside] = 0.0
        return q, v, a


def _check_knots(t, q, joint_names, source, min_n, what):
    """Validate (t, q, names) where the data enter; errors name column and row."""
    names = _check_names(joint_names)
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if t.ndim != 1:
        raise InputError(f"time must be 1-D, got shape {t.shape}", source=source, field="t")
    if q.ndim == 1 and len(names) == 1:
        q = q[:, None]
    if q.ndim != 2 or q.shape != (t.size, len(names)):
        raise InputError(f"q has shape {q.shape}, expected (len(t), len(joint_names)) = "
                         f"{(t.size, len(names))}", source=source, field="q")
    if t.size < min_n:
        raise InputError(f"{what} needs at least {min_n} samples, got {t.size}",
                         source=source, field="t")
    for arr, label in ((t[:, None], ("t",)), (q, names)):
        bad = np.argwhere(~np.isfinite(arr))
        if bad.size:
            i, j = (int(b) for b in bad[0])
            raise InputError("value is not finite (NaN/inf); nothing is dropped, so fix or "
                             "remove the row", source=source, field=label[j], row=i + 1,
                             value=float(arr[i, j]))
    _check_time(t, source)
    return t, q, names


def _check_units(units, n):
    units = ("rad",) * n if units is None else tuple(units)
    if len(units) != n or any(u not in _UNITS for u in units):
        raise InputError(f"units must be one of {_UNITS} per joint", field="units",
                         value=units)
    return units


def _bspline_derivative_matrix(knots: np.ndarray, k: int) -> sp.csr_matrix:
    """Maps coefficients of a degree-k spline on ``knots`` to those of its derivative (degree
    k - 1 on ``knots[1:-1]``): c'_i = k (c_{i+1} - c_i) / (t_{i+k+1} - t_{i+1})."""
    nb = knots.size - k - 1
    i = np.arange(nb - 1)
    scale = k / (knots[i + k + 1] - knots[i + 1])
    return sp.diags([-scale, scale], [0, 1], shape=(nb - 1, nb), format="csr")


def _smoothing_quintic(tau: np.ndarray, y: np.ndarray, lam: float) -> si.BSpline:
    """Quintic spline minimising sum (y - f)^2 + lam * integral (f''')^2 dtau.

    ``tau``: (n,) strictly increasing abscissae, ``y``: (n, nj).  Knots at every sample
    (the minimiser over all functions is such a spline); banded Cholesky solve.
    """
    k = 5
    knots = np.concatenate([np.full(k + 1, tau[0]), tau[1:-1], np.full(k + 1, tau[-1])])
    b = si.BSpline.design_matrix(tau, knots, k).tocsr()
    d3 = (_bspline_derivative_matrix(knots[2:-2], k - 2)
          @ _bspline_derivative_matrix(knots[1:-1], k - 1)
          @ _bspline_derivative_matrix(knots, k))
    # Gram matrix of the quadratic B-splines that carry f''': 3-point Gauss-Legendre is exact
    # for their degree-4 products.
    nodes, weights = np.polynomial.legendre.leggauss(3)
    h = np.diff(tau)
    xq = (0.5 * (tau[:-1] + tau[1:])[:, None] + 0.5 * h[:, None] * nodes).ravel()
    wq = (0.5 * h[:, None] * weights).ravel()
    bq = si.BSpline.design_matrix(xq, knots[3:-3], k - 3).tocsr()
    gram = (bq.T @ sp.diags(wq) @ bq)
    a = (b.T @ b + lam * (d3.T @ gram @ d3)).tocsr()
    bandwidth = k
    ab = np.zeros((bandwidth + 1, a.shape[0]))
    for d in range(bandwidth + 1):
        ab[bandwidth - d, d:] = a.diagonal(d)
    coef = sl.solveh_banded(ab, b.T @ y)
    return si.BSpline(knots, coef, k)


def _bspline_to_block(spline: si.BSpline, x: np.ndarray, t0: float, scale: float) -> _PolyBlock:
    """Exact piecewise-polynomial form of ``spline`` (defined on tau = (t - t0) / scale) in
    powers of t - x_i; x: (m + 1,) breakpoints in t."""
    k = spline.k
    tau_left = (x[:-1] - t0) / scale
    c = np.empty((x.size - 1, k + 1, spline.c.shape[1]))
    for p in range(k + 1):
        # BSpline evaluates right-continuously at knots, i.e. on the interval to the right.
        c[:, k - p] = spline(tau_left, nu=p) / (math.factorial(p) * scale**p)
    return _PolyBlock(x, c)


class JointMotion:
    """Time-continuous kinematics of named joints on [t_start, t_end].

    Build one with :meth:`cubic_spline` (sparse digitised knots, the paper's method),
    :meth:`smoothing` (dense, noisy samples), :meth:`analytic` (closed-form functions, e.g.
    the wing model) and combine motions with :meth:`stack`; the constructor itself is
    internal.

    ``evaluate(t)`` raises :class:`InputError` for times outside [t_start, t_end] (more than
    :data:`TIME_TOLERANCE_S`): extrapolating a spline would invent data.  A motion made with
    ``hold_ends=True`` (or :meth:`with_hold_ends`) instead holds the first/last pose with
    zero velocity and acceleration outside its range; note that this makes v and a jump
    there unless the motion ends at rest.
    """

    def __init__(self, blocks: Sequence[_PolyBlock | _FunctionBlock],
                 joint_names: Sequence[str], units: Sequence[str] | None = None, *,
                 hold_ends: bool = False):
        names = _check_names(joint_names)
        if sum(b.n_joints for b in blocks) != len(names):
            raise InputError("blocks and joint_names disagree in number", field="joint_names")
        self._blocks = tuple(blocks)
        self.joint_names: tuple[str, ...] = names
        self.units: tuple[str, ...] = _check_units(units, len(names))
        self.t_start = max(b.t_start for b in self._blocks)
        self.t_end = min(b.t_end for b in self._blocks)
        if not self.t_start < self.t_end:
            raise InputError(f"the motions' time ranges do not overlap (latest start "
                             f"{self.t_start} s, earliest end {self.t_end} s)", field="t")
        self.hold_ends = bool(hold_ends)
        splits = np.cumsum([b.n_joints for b in self._blocks])[:-1]
        self._slices = [slice(a, b) for a, b in
                        zip(np.r_[0, splits], np.r_[splits, len(names)], strict=True)]

    def __repr__(self) -> str:
        return (f"JointMotion({len(self.joint_names)} joints, t = [{self.t_start:g}, "
                f"{self.t_end:g}] s, hold_ends={self.hold_ends})")

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    # -- constructors --------------------------------------------------------------------

    @classmethod
    def cubic_spline(cls, t_knots: np.ndarray, q_knots: np.ndarray,
                     joint_names: Sequence[str], *, bc_type="not-a-knot",
                     units: Sequence[str] | None = None, source: str | None = None,
                     hold_ends: bool = False) -> JointMotion:
        """Interpolating cubic spline through knots (the paper's method, section 3).

        ``t_knots``: (n,) [s], strictly increasing, n >= :data:`MIN_SPLINE_KNOTS`;
        ``q_knots``: (n, n_joints).  The spline passes through every knot; q is C2, the
        acceleration is continuous and piecewise linear.

        ``bc_type`` (scipy ``CubicSpline``): the default ``"not-a-knot"`` (also MATLAB's
        ``spline``, the paper's likely tool) makes the third derivative continuous across
        the second and second-to-last knots and imposes nothing on the end velocity or
        acceleration.  ``"natural"`` would force zero acceleration at both ends, which is
        wrong at the crouch, where the leg accelerates hardest; ``"clamped"`` forces zero
        velocity, right only for a bird starting and ending at rest.
        """
        t, q, names = _check_knots(t_knots, q_knots, joint_names, source, MIN_SPLINE_KNOTS,
                                   "a cubic spline")
        try:
            spline = si.CubicSpline(t, q, axis=0, bc_type=bc_type)
        except ValueError as err:
            raise InputError(f"bad spline boundary condition: {err}", source=source,
                             field="bc_type", value=bc_type) from err
        block = _PolyBlock(spline.x, np.transpose(spline.c, (1, 0, 2)))
        return cls([block], names, units, hold_ends=hold_ends)

    @classmethod
    def smoothing(cls, t: np.ndarray, q: np.ndarray, joint_names: Sequence[str], *,
                  cutoff_hz: float | None = None, smoothing: float | None = None,
                  units: Sequence[str] | None = None, source: str | None = None,
                  hold_ends: bool = False) -> JointMotion:
        """Smoothing spline for dense, noisy samples (e.g. 500 Hz video).

        Fits, per joint, the quintic spline f minimising
        ``sum_i (q_i - f(t_i))^2 + lam * integral f'''(t)^2 dt`` (Woltring's GCVSPL with
        m = 3, the usual choice in biomechanics when accelerations are needed).  Penalising
        the third rather than the second derivative leaves the acceleration free at the ends,
        where a cubic smoothing spline would pull it to zero.

        Near the ends a smoother has only one-sided data: errors in v and a concentrate
        within about half a cut-off period (0.5 / f_c) of each end (on a sum of sines the end
        acceleration error was 2-4 times smaller than a cubic smoothing spline's, but tens of
        percent), so record a margin before and after the event of interest.

        Give exactly one of:

        * ``cutoff_hz`` f_c: sets ``lam = 1 / (dt (2 pi f_c)^6)`` with dt the mean sample
          interval.  Away from the ends and for uniform sampling the smoother then acts as
          the zero-phase low-pass filter ``H(f) = 1 / (1 + (f / f_c)^6)``: gain 1/2 (-6 dB)
          at f_c, a 6th-order roll-off above.  Must be below the Nyquist frequency.
        * ``smoothing``: lam itself [s^5].
        """
        t, q, names = _check_knots(t, q, joint_names, source, MIN_SMOOTHING_SAMPLES,
                                   "a smoothing spline")
        if (cutoff_hz is None) == (smoothing is None):
            raise InputError("give exactly one of cutoff_hz or smoothing", source=source,
                             field="cutoff_hz")
        dt = (t[-1] - t[0]) / (t.size - 1)
        if cutoff_hz is not None:
            nyquist = 0.5 / dt
            if not (math.isfinite(cutoff_hz) and 0 < cutoff_hz < nyquist):
                raise InputError(f"must be in (0, {nyquist:.4g}) Hz (the Nyquist frequency of "
                                 f"samples {dt:.4g} s apart)", source=source,
                                 field="cutoff_hz", value=cutoff_hz)
            lam_tau = (2 * _PI * cutoff_hz * dt) ** -6
        else:
            if not (math.isfinite(smoothing) and smoothing > 0):
                raise InputError("must be a positive number [s^5]", source=source,
                                 field="smoothing", value=smoothing)
            lam_tau = smoothing / dt**5
        # Work in tau = (t - t0) / dt so the system is well scaled whatever the sample rate;
        # integral f'''(t)^2 dt = dt^-5 integral f_tau'''^2 dtau.
        tau = (t - t[0]) / dt
        spline = _smoothing_quintic(tau, q, lam_tau)
        block = _bspline_to_block(spline, t, t[0], dt)
        return cls([block], names, units, hold_ends=hold_ends)

    @classmethod
    def analytic(cls, func: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]],
                 joint_names: Sequence[str], t_start: float, t_end: float, *,
                 units: Sequence[str] | None = None, hold_ends: bool = False) -> JointMotion:
        """Motion from closed-form functions: ``func(t)`` with t (n,) returns (q, v, a), each
        (n, n_joints), v and a being the exact derivatives of q."""
        names = _check_names(joint_names)
        if not (math.isfinite(t_start) and math.isfinite(t_end) and t_start < t_end):
            raise InputError(f"need finite t_start < t_end, got [{t_start}, {t_end}]",
                             field="t_end", value=t_end)
        block = _FunctionBlock(func, len(names), float(t_start), float(t_end))
        return cls([block], names, units, hold_ends=hold_ends)

    @classmethod
    def stack(cls, motions: Sequence[JointMotion]) -> JointMotion:
        """One motion with the joints of all ``motions`` (in order) on the intersection of
        their time ranges.  It holds its ends only if every part does; each part then holds
        its own end pose outside its own range."""
        motions = list(motions)
        if not motions:
            raise InputError("stack needs at least one motion", field="motions")
        blocks, names, units = [], [], []
        for m in motions:
            blocks.extend(m._blocks)
            names.extend(m.joint_names)
            units.extend(m.units)
        return cls(blocks, names, units, hold_ends=all(m.hold_ends for m in motions))

    def with_hold_ends(self, hold_ends: bool = True) -> JointMotion:
        """The same motion, holding (or not) its end poses outside [t_start, t_end]."""
        return JointMotion(self._blocks, self.joint_names, self.units, hold_ends=hold_ends)

    # -- evaluation ----------------------------------------------------------------------

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a at times ``t`` [s]: each (len(t), n_joints) (a scalar t counts as
        length 1) in [unit, unit/s, unit/s^2]."""
        if isinstance(t, (float, int)):  # the per-step call of an integrator: keep it lean
            lo = hi = float(t)
            t = np.array([lo])
        else:
            t = np.asarray(t, dtype=float)
            if t.ndim == 0:
                t = t.reshape(1)
            elif t.ndim != 1:
                raise InputError(f"t must be a scalar or 1-D, got shape {t.shape}", field="t")
            if t.size == 0:
                z = np.empty((0, self.n_joints))
                return z, z.copy(), z.copy()
            lo, hi = float(t.min()), float(t.max())
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InputError("t contains NaN or inf", field="t")
        if not self.hold_ends and (lo < self.t_start - TIME_TOLERANCE_S
                                   or hi > self.t_end + TIME_TOLERANCE_S):
            raise InputError(
                f"t spans [{lo:.6g}, {hi:.6g}] s but the motion is defined on "
                f"[{self.t_start:.6g}, {self.t_end:.6g}] s; extrapolation would invent data. "
                "Use motion.with_hold_ends() to hold the end poses", field="t",
                value=float(lo if lo < self.t_start else hi))
        if len(self._blocks) == 1:
            return self._blocks[0].evaluate(t)
        out = [np.empty((t.size, self.n_joints)) for _ in range(3)]
        for block, cols in zip(self._blocks, self._slices, strict=True):
            for dst, src in zip(out, block.evaluate(t), strict=True):
                dst[:, cols] = src
        return out[0], out[1], out[2]

    def sample(self, t: np.ndarray) -> Trajectory:
        """A :class:`Trajectory` on the time grid ``t`` (1-D, strictly increasing)."""
        t = np.asarray(t, dtype=float)
        q, v, a = self.evaluate(t)
        return Trajectory(t, q, v, a, self.joint_names, self.units)

