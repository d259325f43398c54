"""Digitised landmark files: :func:`read_landmarks` for DeepLabCut, DLTdv and plain CSV.

Per-frame 2D points from a DeepLabCut CSV (rows ``scorer``, ``bodyparts``, ``coords``; image
y axis pointing down), a DLTdv ``xypts`` CSV (columns ``pt1_cam1_X``, ...; y up) or a plain
CSV (``time_s`` or ``frame``, then ``<name>_x``, ``<name>_y`` columns, optional
``# key: value`` metadata ``fps``, ``unit``, ``y_axis``, ``facing``).  See
:func:`read_landmarks` for landmark names and aliases.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..errors import InputError
from ._tables import (
    TIME_ALIASES,
    _alias_map,
    _norm,
    _parse_float,
    _parse_table,
    _read_lines,
    _read_metadata,
)
from ._validate import _check_time, check_time_unit
from .landmarks import LANDMARK_NAMES, Landmarks

__all__ = [
    "LANDMARK_ALIASES",
    "MAX_GAP_FRAMES",
    "checked_name_map",
    "landmark_of",
    "read_landmarks",
]


LANDMARK_ALIASES: dict[str, tuple[str, ...]] = {
    "toe_rear": ("toe_rear", "rear_toe", "hallux", "toe_a"),
    "toe_front": ("toe_front", "front_toe", "toe_c", "digit_iii", "toe_tip"),
    "tmt": ("tmt", "tmtp", "mtp"),
    "ankle": ("ankle", "intertarsal"),
    "knee": ("knee",),
    "hip": ("hip",),
    "back_rear": ("back_rear", "rear_back", "back1", "rump"),
    "back_front": ("back_front", "front_back", "back2", "withers"),
}
_ALIAS = _alias_map(LANDMARK_ALIASES)  # any accepted name -> the landmark


MAX_GAP_FRAMES = 5
"""Longest run of low-likelihood frames [frames] refilled by interpolation by default."""


def checked_name_map(names: Mapping[str, str] | None, labels: Sequence[str], what: str,
                     source: str) -> dict[str, str]:
    """The ``--map`` pairs (the file's label -> a model landmark), checked: every target is a
    landmark, every label is in the file's ``labels`` (``what``: "body part" or "marker",
    for the message); returns {normalised label: target}."""
    present = {_norm(lab) for lab in labels}
    for label, target in (names or {}).items():
        if _norm(target) not in _ALIAS:
            raise InputError(f"--map {target}={label}: '{target}' is not a landmark; valid: "
                             f"{', '.join(LANDMARK_NAMES)}", source=source, field=label)
    for label, target in (names or {}).items():
        if _norm(label) not in present:
            raise InputError(f"--map {target}={label}: the file has no {what} '{label}'; it "
                             f"has {', '.join(labels)}", source=source, field=label)
    return {_norm(k): v for k, v in (names or {}).items()}


def landmark_of(label: str, rename: Mapping[str, str], ignored: set[str]) -> str | None:
    """The model landmark the file's ``label`` gives (``rename``: from
    :func:`checked_name_map`; aliases allowed): "" when ``ignored`` (normalised names) holds
    the label or its target, None when it is no landmark."""
    key = _norm(label)
    target = rename.get(key, label)
    if key in ignored or _norm(target) in ignored:
        return ""
    return _ALIAS.get(_norm(target))


def read_landmarks(path: str | Path, *, fps: float | None = None,
                   names: Mapping[str, str] | None = None, y_axis: str | None = None,
                   facing: str | None = None, unit: str | None = None,
                   ignore: Sequence[str] = (), camera: int = 1,
                   min_likelihood: float | None = None,
                   max_gap_frames: int = MAX_GAP_FRAMES) -> Landmarks:
    """Per-frame 2D landmarks from a DeepLabCut, DLTdv or plain CSV file.

    Landmark names are ``kinematics.LANDMARK_NAMES`` (case-insensitive, with aliases):

    ===============  ==========================================================
    ``toe_rear``     rear toe tip A (hallux): also ``rear_toe``, ``hallux``, ``toe_a``
    ``toe_front``    front toe tip C (digit III): ``front_toe``, ``toe_c``, ``digit_iii``,
                     ``toe_tip``
    ``tmt``          TMT joint: ``tmtp``, ``mtp``
    ``ankle``        intertarsal joint: ``intertarsal``
    ``knee``, ``hip``
    ``back_rear``    rear back-line marker: ``rear_back``, ``back1``, ``rump``
    ``back_front``   front back-line marker: ``front_back``, ``back2``, ``withers``
    ===============  ==========================================================

    Formats (detected from the header):

    * DeepLabCut: rows ``scorer``, ``bodyparts``, ``coords`` (x, y, likelihood), then one
      row per frame starting with the frame index.  ``fps`` is required.  Image y points
      down.  Multi-animal files (an ``individuals`` row) are rejected.
    * DLTdv ``xypts``: columns ``pt<k>_cam<c>_X``, ``pt<k>_cam<c>_Y``, one row per frame;
      ``names`` maps ``"pt1"`` -> landmark name and is required; ``camera`` picks the
      camera; ``fps`` is required.  DLTdv's origin is the lower-left corner (y up).
    * Plain CSV: optional ``# key: value`` lines (``fps``, ``unit``, ``y_axis``, ``facing``,
      ``source``, ``notes``), a header ``time_s`` (or ``frame``, needing fps), then
      ``<landmark>_x``, ``<landmark>_y`` pairs.  y up unless ``y_axis: down``; ``unit``
      one of :data:`LENGTH_UNITS` (px by default: it labels the reported lengths).

    ``y_axis`` ("up"/"down") and ``facing`` ("right"/"left": the way the bird faces in the
    image) override the defaults; the result has x forward and y up.  ``names`` (file name ->
    landmark name, ``--map MODEL=NAME`` on the command line) may also rename DeepLabCut
    body parts or plain columns.  Columns for other body parts are an error unless listed in
    ``ignore`` (``--ignore``).  Any NaN (an undigitised point) is an error naming the frame:
    trim or fill the data first.

    DeepLabCut likelihoods are used only with ``min_likelihood``: a point whose likelihood is
    below it is dropped and refilled by linear interpolation between the same landmark's
    neighbouring accepted frames, when the gap is interior and at most ``max_gap_frames``
    frames long; a longer gap, or one at the first or last frame, is an error naming the
    landmark and frames.  The refilled frames are counted in :attr:`Landmarks.filled`.
    """
    source, lines = _read_lines(path)
    if not any(ln.strip() for ln in lines):
        raise InputError("is empty", source=source)
    allowed = {"fps", "unit", "y_axis", "facing", "source", "notes"}
    raw, start = _read_metadata(lines, source, allowed)
    meta = {k: v for k, (v, _) in raw.items()}
    for key, (_, line) in raw.items():
        if key not in allowed:
            raise InputError(f"unknown metadata key (line {line}); valid: "
                             f"{', '.join(sorted(allowed))}", source=source, field=key)
    if fps is None and "fps" in meta:
        fps = _parse_float(meta["fps"], source, "fps", None, raw["fps"][1])
    if fps is not None and not (math.isfinite(fps) and fps > 0):
        raise InputError("must be a positive frame rate [Hz]", source=source, field="fps",
                         value=fps)
    ignored = {_norm(n) for n in ignore}
    if not isinstance(max_gap_frames, int) or max_gap_frames < 0:
        raise InputError("must be a whole number of frames >= 0", source=source,
                         field="max_gap_frames", value=max_gap_frames)
    layout = _landmark_layout(lines, start, source, bool(names), camera)
    labels, data, point_cols, frame_col, time_kind, fmt_y, likelihood = layout
    y_axis = (y_axis or meta.get("y_axis") or fmt_y).strip().lower()
    facing = (facing or meta.get("facing") or "right").strip().lower()
    if y_axis not in ("up", "down"):
        raise InputError("must be 'up' or 'down'", source=source, field="y_axis", value=y_axis)
    if facing not in ("right", "left"):
        raise InputError("must be 'right' or 'left'", source=source, field="facing",
                         value=facing)

    rename = checked_name_map(names, list(point_cols), "body part", source)
    # map point names -> landmark names
    chosen: dict[str, tuple[int, int, str]] = {}
    for point, (cx, cy) in point_cols.items():
        canon = landmark_of(point, rename, ignored)
        if canon == "":
            continue
        if canon is None:
            raise InputError(f"'{point}' is not a landmark; valid: {', '.join(LANDMARK_NAMES)} "
                             f"(or aliases, see read_landmarks). Ignore it (--ignore {point}; "
                             f"ignore= in the API) or map it (--map MODEL={point}, MODEL one of the "
                             "landmark names above; names= in the API)", source=source, field=labels[cx])
        if canon in chosen:
            raise InputError(f"columns for '{chosen[canon][2]}' and '{point}' both give "
                             f"landmark '{canon}'", source=source, field=labels[cx])
        chosen[canon] = (cx, cy, point)
    if not chosen:
        raise InputError("no landmark columns", source=source)

    if time_kind == "time":
        t = data[:, frame_col]
        steps = np.diff(t)
        if fps is not None and steps.size and np.all(steps > 0):
            rate = steps.size / float(t[-1] - t[0])  # the mean: rounded times alternate steps
            if abs(rate / fps - 1.0) > 0.01:  # a frame rate the times contradict
                raise InputError(f"the file's time column ('{labels[frame_col]}') is sampled at "
                                 f"{rate:.4g} Hz but the frame rate given is {fps:g} Hz; the "
                                 "times are used as they are: drop --fps (and '# fps:') or fix "
                                 "it", source=source, field="fps", value=fps)
    else:
        if fps is None:
            raise InputError("frames need a frame rate: pass --fps N (fps= in the API) or add "
                             "'# fps: ...'",
                             source=source, field="fps")
        frames = data[:, frame_col] if frame_col is not None else np.arange(data.shape[0])
        _check_time(frames, source, labels[frame_col] if frame_col is not None else "frame",
                    what="frame", unit="")  # in the file's own numbers
        t = frames / fps
    tlabel = labels[frame_col] if frame_col is not None else "frame"
    if time_kind == "time":
        _check_time(t, source, tlabel)
        check_time_unit(t, source, tlabel)
    order = [n for n in LANDMARK_NAMES if n in chosen]
    xy = np.empty((data.shape[0], len(order), 2))
    sx = -1.0 if facing == "left" else 1.0
    sy = -1.0 if y_axis == "down" else 1.0
    for k, name in enumerate(order):
        cx, cy, _ = chosen[name]
        xy[:, k, 0] = sx * data[:, cx]
        xy[:, k, 1] = sy * data[:, cy]
    filled = ()
    if min_likelihood is not None:
        if likelihood is None:
            raise InputError("this file has no likelihood columns", source=source,
                             field="min_likelihood")
        filled = _fill_unlikely(xy, data, t, order, chosen, likelihood, labels, min_likelihood,
                                max_gap_frames, source)
    given = (unit or meta.get("unit", "px")).strip()
    unit = _UNIT_ALIASES.get(given.lower().replace(" ", ""), given.lower())
    if unit not in LENGTH_UNITS:
        raise InputError(f"unknown length unit {given!r}; give one of {', '.join(LENGTH_UNITS)} "
                         "(or their names: pixels, millimetres, ...; it labels the lengths "
                         "reported: the angles do not depend on it)", source=source, field="unit",
                         value=given)
    return Landmarks(t, tuple(order), xy, unit=unit, source=source, filled=filled)


LENGTH_UNITS = ("px", "mm", "cm", "m")
"""The length units a landmark file may give (``unit``; pixels by default)."""
_UNIT_ALIASES = {
    **{k: "px" for k in ("pixel", "pixels", "pix")},
    **{k: "mm" for k in ("millimetre", "millimetres", "millimeter", "millimeters")},
    **{k: "cm" for k in ("centimetre", "centimetres", "centimeter", "centimeters")},
    **{k: "m" for k in ("metre", "metres", "meter", "meters")},
}


def _fill_unlikely(xy, data, t, order, chosen, likelihood, labels, min_likelihood: float,
                   max_gap_frames: int, source: str) -> tuple[tuple[str, int], ...]:
    """Replace, in place, points below ``min_likelihood`` by linear interpolation in time over
    interior gaps of at most ``max_gap_frames``; returns (landmark, frames filled) pairs."""
    filled = []
    n = t.size
    for k, name in enumerate(order):
        col = likelihood.get(chosen[name][2])
        if col is None:
            continue
        bad = data[:, col] < min_likelihood
        if not bad.any():
            continue
        edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(int), [0]])))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            length = stop - start
            if start == 0 or stop == n or length > max_gap_frames:
                why = ("touches the first or last frame (nothing to interpolate from)"
                       if start == 0 or stop == n else f"is longer than {max_gap_frames} frames")
                raise InputError(
                    f"likelihood below {min_likelihood} in frames {start + 1}..{stop} "
                    f"({length} frame(s), lowest {data[start:stop, col].min():.3g}); the gap "
                    f"{why}: lower --min-likelihood, raise --max-gap-frames or trim the clip",
                    source=source, field=labels[col], row=int(start) + 1,
                    value=float(data[start, col]))
        good = ~bad
        for axis in (0, 1):
            xy[bad, k, axis] = np.interp(t[bad], t[good], xy[good, k, axis])
        filled.append((name, int(bad.sum())))
    return tuple(filled)


def _landmark_layout(lines, start, source, have_names: bool, camera: int):
    """Detect the landmark file format: (labels, data, {point: (x col, y col)}, time column
    or None, "time"|"frame", default y axis, {point: likelihood col} or None)."""
    first = next(csv.reader([lines[start]])) if start < len(lines) else []
    if first and _norm(first[0]) == "scorer":  # DeepLabCut
        frame_col, point_cols, likelihood, labels = _dlc_columns(lines, start, source)
        _, data = _parse_table(lines, start + 3, source, labels=labels)
        return labels, data, point_cols, frame_col, "frame", "down", likelihood
    labels, data = _parse_table(lines, start, source)
    if re.fullmatch(r"pt\d+_cam\d+_[xy]", _norm(labels[0])):  # DLTdv xypts
        if not have_names:
            raise InputError("a DLTdv file numbers its points; pass names={'pt1': 'hip', "
                             "...}", source=source, field=labels[0])
        return labels, data, _dltdv_columns(labels, camera, source), None, "frame", "up", None
    tname = _norm(labels[0])
    if tname in TIME_ALIASES:
        kind = "time"
    elif tname == "frame":
        kind = "frame"
    else:
        raise InputError("the first column must be time_s (seconds) or frame", source=source,
                         field=labels[0])
    return labels, data, _plain_columns(labels, source), 0, kind, "up", None


def _plain_columns(labels: Sequence[str], source: str) -> dict[str, tuple[int, int]]:
    cols: dict[str, dict[str, int]] = {}
    for i, lab in enumerate(labels[1:], start=1):
        m = re.fullmatch(r"(.+)_([xy])", _norm(lab))
        if not m:
            raise InputError("landmark columns must be named <landmark>_x and <landmark>_y",
                             source=source, field=lab)
        _add_column(cols, m.group(1), m.group(2), i, labels, source)
    return _pair(cols, labels, source)


def _add_column(cols: dict[str, dict[str, int]], point: str, axis: str, i: int, labels,
                source) -> None:
    """cols[point][axis] = i, refusing a second column for the same point and axis (it
    would silently replace the first)."""
    xy = cols.setdefault(point, {})
    if axis in xy:
        raise InputError(f"column '{labels[xy[axis]]}' and column '{labels[i]}' both give "
                         f"{point} {axis}; remove one", source=source, field=labels[i])
    xy[axis] = i


def _pair(cols: dict[str, dict[str, int]], labels, source) -> dict[str, tuple[int, int]]:
    out = {}
    for point, xy in cols.items():
        for axis in ("x", "y"):
            if axis not in xy:
                other = next(iter(xy.values()))
                raise InputError(f"landmark '{point}' has no {axis} column", source=source,
                                 field=labels[other])
        out[point] = (xy["x"], xy["y"])
    return out


def _dltdv_columns(labels: Sequence[str], camera: int, source: str):
    cols: dict[str, dict[str, int]] = {}
    cameras = set()
    for i, lab in enumerate(labels):
        m = re.fullmatch(r"(pt\d+)_cam(\d+)_([xy])", _norm(lab))
        if not m:
            raise InputError("DLTdv columns must be named pt<k>_cam<c>_X / _Y", source=source,
                             field=lab)
        cameras.add(int(m.group(2)))
        if int(m.group(2)) == camera:
            _add_column(cols, m.group(1), m.group(3), i, labels, source)
    if not cols:
        raise InputError(f"no columns for camera {camera}; cameras: {sorted(cameras)}",
                         source=source, field="camera")
    return _pair(cols, labels, source)


def _dlc_columns(lines, start, source):
    rows = list(csv.reader(lines[start:start + 3]))
    if len(rows) < 3 or _norm(rows[1][0]) != "bodyparts" or _norm(rows[2][0]) != "coords":
        if len(rows) >= 2 and _norm(rows[1][0]) == "individuals":
            raise InputError("multi-animal DeepLabCut files are not supported; export one "
                             "individual", source=source, field="individuals")
        raise InputError("a DeepLabCut file needs rows scorer, bodyparts, coords",
                         source=source)
    parts, coords = rows[1], rows[2]
    if len(parts) != len(coords):
        raise InputError("bodyparts and coords rows differ in length", source=source,
                         field="coords")
    cols: dict[str, dict[str, int]] = {}
    likelihood: dict[str, int] = {}
    for i in range(1, len(parts)):
        part, coord = parts[i].strip(), _norm(coords[i])
        if coord in ("x", "y"):
            _add_column(cols, part, coord, i, [f"{a.strip()}_{b.strip()}" for a, b in
                                               zip(parts, coords, strict=True)], source)
        elif coord == "likelihood":
            likelihood[part] = i
        else:
            raise InputError(f"unknown coordinate '{coords[i]}' (expected x, y, likelihood)",
                             source=source, field=f"{part}/{coords[i]}")
    labels = ["frame"] + [f"{p.strip()}_{c.strip()}" for p, c in zip(parts[1:], coords[1:],
                                                                    strict=True)]
    return 0, _pair(cols, labels, source), likelihood, labels
