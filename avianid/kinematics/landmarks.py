"""Digitised 2D landmarks -> absolute segment angles and relative joint coordinates.

:class:`Landmarks` holds per-frame points; :func:`segment_lengths` is the digitising-error
check (segment lengths should not vary from frame to frame); :func:`landmarks_to_angles`
gives the angles, in the conventions of :mod:`avianid.kinematics.angles`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..conventions import LEG_JOINTS
from ..errors import InputError, UnknownNameError
from ._validate import _check_names, _check_time, _frozen_array
from .angles import ABSOLUTE_SEGMENTS, absolute_to_relative, check_limits

__all__ = [
    "LANDMARK_NAMES",
    "SEGMENT_ENDPOINTS",
    "DigitisingWarning",
    "LandmarkAngles",
    "Landmarks",
    "SegmentLengthReport",
    "TOE_OFF_RULE",
    "ToeOff",
    "detect_toe_off",
    "landmarks_to_angles",
    "segment_lengths",
]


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
        filled: (landmark, number of frames) pairs: points the reader refilled by
            interpolation (low DeepLabCut likelihood); empty when none were.
    """

    t: np.ndarray
    names: tuple[str, ...]
    xy: np.ndarray
    unit: str = "px"
    source: str | None = None
    filled: tuple[tuple[str, int], ...] = ()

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
        raise InputError(f"missing landmark(s) {', '.join(missing)}; angles need all of "
                         f"{', '.join(LANDMARK_NAMES)} and the file gives "
                         f"{', '.join(landmarks.names) or 'none'}. If the file calls "
                         f"'{missing[0]}' something else, map it (--map {missing[0]}=NAME; "
                         "names= in the API); ignore body parts the model does not use "
                         "(--ignore NAME)", source=landmarks.source, field=missing[0])
    report = segment_lengths(landmarks, threshold=max_length_variation)
    phi = {}
    for seg, (a, b) in SEGMENT_ENDPOINTS.items():
        d = landmarks.point(b) - landmarks.point(a)
        phi[seg] = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    rel = absolute_to_relative(phi, limits)
    q = np.column_stack([rel[j] for j in LEG_JOINTS])
    try:
        check_limits(q, LEG_JOINTS, limits, source=landmarks.source)
    except InputError as err:
        hint = _orientation_hint(landmarks)
        if hint is None:
            raise
        raise InputError(f"{err.message}. {hint}", source=err.source, field=err.field,
                         row=err.row, value=err.value) from err
    return LandmarkAngles(landmarks.t, np.column_stack([phi[s] for s in ABSOLUTE_SEGMENTS]), q,
                          report)


def _orientation_hint(landmarks: Landmarks) -> str | None:
    """What a joint-range error most likely comes from when the digitising set-up is the
    commonest slip: image coordinates (y pointing down: the hip below the toes) or a bird
    facing left (the front toe behind the rear toe), judged at the first frame, where the
    bird stands; None if neither."""
    hip, rear, front = (landmarks.point(n)[0] for n in ("hip", "toe_rear", "toe_front"))
    if hip[1] < min(rear[1], front[1]):
        return ("At the first frame the hip is below the toes: does the y axis point down "
                "(image coordinates)? Pass --y-axis down (y_axis='down' in the API, '# y_axis: "
                "down' in a plain file)")
    if front[0] < rear[0]:
        return ("At the first frame the front toe (toe_front) is behind the rear toe "
                "(toe_rear): does the bird face left in the image? Pass --facing left "
                "(facing='left' in the API, '# facing: left' in a plain file), or check that "
                "the two toe landmarks are not swapped")
    return None


TOE_OFF_RULE = (
    "toe-off = the last frame before the toes leave their stance position for good: d(t) is "
    "the larger of the two toe tips' (toe_rear, toe_front) distances from their stance "
    "positions (medians over the first 10 % of frames, at least 5); s = the largest d in "
    "those frames (the digitising scatter); the toes have left once d > max(3 s, 5 % of the "
    "foot length) in every later frame; toe-off is the last frame before that with d <= s")
"""The toe-off detection rule of :func:`detect_toe_off`, as written into output files."""


@dataclass(frozen=True)
class ToeOff:
    """A toe-off time detected from the foot landmarks (:data:`TOE_OFF_RULE`).

    Attributes:
        time_s: toe-off time [s] (a frame time).
        row: its 1-based frame row.
        scatter: s, the largest toe displacement while standing [``unit``].
        threshold: the lift threshold max(3 s, 5 % of the foot length) [``unit``].
        lift_row: first row of the final stretch above the threshold.
        unit: length unit.
        rule: the rule, in words.
    """

    time_s: float
    row: int
    scatter: float
    threshold: float
    lift_row: int
    unit: str
    rule: str = TOE_OFF_RULE


def detect_toe_off(landmarks: Landmarks) -> ToeOff:
    """Toe-off time from the toe-tip landmarks by :data:`TOE_OFF_RULE`.

    Raises :class:`InputError` (suggesting ``--toe-off-time``) when the toes do not leave
    their stance position for good within the record, or leave within the stance window.
    """
    for name in ("toe_rear", "toe_front"):
        if name not in landmarks.names:
            raise InputError("toe-off detection needs the toe_rear and toe_front landmarks; "
                             "give the time instead (--toe-off-time S)",
                             source=landmarks.source, field=name)
    n = landmarks.t.size
    window = max(5, int(math.ceil(0.1 * n)))
    if n < 2 * window:
        raise InputError(f"{n} frames are too few to detect toe-off; give --toe-off-time S",
                         source=landmarks.source, field="toe_off_time_s")
    rear, front = landmarks.point("toe_rear"), landmarks.point("toe_front")
    d = np.maximum(*(np.linalg.norm(p - np.median(p[:window], axis=0), axis=1)
                     for p in (rear, front)))
    scatter = float(d[:window].max())
    foot = float(np.median(np.linalg.norm(front - rear, axis=1)[:window]))
    threshold = max(3 * scatter, 0.05 * foot)
    below = np.flatnonzero(d <= threshold)
    lift = int(below[-1]) + 1 if below.size else 0
    if lift >= n:
        raise InputError(f"the toes never leave their stance position for good (the larger toe "
                         f"displacement ends at {d[-1]:.3g} {landmarks.unit}, threshold "
                         f"{threshold:.3g}); give the toe-off time (--toe-off-time S)",
                         source=landmarks.source, field="toe_off_time_s")
    still = np.flatnonzero(d[:lift] <= scatter)
    k = int(still[-1]) if still.size else -1
    if k < window:
        raise InputError(f"the toes leave their stance position within the first {window} "
                         "frames, the window that defines it; give the toe-off time "
                         "(--toe-off-time S)", source=landmarks.source, field="toe_off_time_s")
    return ToeOff(float(landmarks.t[k]), k + 1, scatter, threshold, lift + 1, landmarks.unit)
