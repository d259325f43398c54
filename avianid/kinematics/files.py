"""Reading and writing user files: joint-angle kinematics, OpenSim motions, digitised landmarks.

This is the only module that opens user files.  Every reader checks its input once, here,
and raises :class:`avianid.errors.InputError` naming the file, the column and the 1-based
data row (row 1 is the first row after the header); nothing is silently dropped, filled,
clipped or reordered.  Angles become radians on the way in.

## Kinematics file format

A joint-angle kinematics file is a UTF-8 CSV file: metadata lines `# key: value`, then a
header row, then one row per sample.

```text
# species: Numida meleagris
# convention: anatomical
# angle_unit: deg
# provenance: reconstructed
# source: knots shaped after Henry, Ellerby & Marsh 2005 (J Exp Biol 208:3293), fig. 3
# sampling: knots
# toe_off_time_s: 0.1
time_s,toe,ankle,knee,hip
0.000,60.0,60.0,80.0,60.0
0.025,62.0,70.0,85.0,64.0
0.050,70.0,95.0,95.0,72.0
0.075,85.0,125.0,108.0,85.0
0.100,100.0,150.0,120.0,100.0
```

### Metadata

| key | required | value |
|---|---|---|
| `species` | yes | free text, e.g. `Numida meleagris` |
| `convention` | yes | `relative`, `anatomical` or `absolute` (below) |
| `provenance` | yes | `measured` (from a recording) or `reconstructed` (made to fit descriptions) |
| `source` | yes | where the numbers come from: citation, figure, video file, digitiser |
| `angle_unit` | no | `deg` (default) or `rad` |
| `sampling` | no | `knots` (default; sparse, interpolated exactly) or `dense` (noisy, smoothed) |
| `toe_off_time_s` | no | time [s] the toes lose contact, within the time span |
| `notes` | no | free text |
| `target_<name>` | no | a validation target, kept as text (e.g. `target_peak_fy_over_mg: 2`) |
| `x_<name>` | no | any other user key, kept verbatim |

Any other key is an error (so a typo such as `provenence` cannot slip through).  Lines of
the form `# text` without a `key:` are comments.

### Columns

The first column is time in seconds (`time_s`; also `time`, `t`), strictly increasing.  The
other columns are matched to the model **by name**, never by position; names are
case-insensitive and spaces or hyphens count as underscores.  Unknown, duplicate or missing
columns are errors that list the valid names.

* `convention: relative`: the model's joint coordinates (`avianid.conventions`): at 0 every
  segment lies along the foot, positive anticlockwise (nose-up).  Columns `tmt`, `ankle`,
  `knee`, `hip`.
* `convention: anatomical`: included angles as Henry, Ellerby & Marsh (2005) define them,
  each between 0 and 180 deg: `toe` (tarsometatarsus to digit III), `ankle` (tibiotarsus to
  tarsometatarsus), `knee` (femur to tibiotarsus), `hip` (back line to femur).
* `convention: absolute`: direction of each segment anticlockwise from the horizontal, the
  bird facing +x, as measured on video frames: `foot` (rear toe -> front toe),
  `tarsometatarsus` (TMT joint -> ankle), `tibiotarsus` (ankle -> knee), `femur`
  (knee -> hip), `body` (back line, pointing forward).  Any 2 pi branch is accepted (e.g.
  0..360 deg).  The `foot` column is required; give a constant column for a fixed foot.

All four leg joints (or all five segments) are required.  Wing columns may be added in any
convention, by their model names (`left_shoulder_elevation`, ..., `right_wrist_twist`); they
are always model coordinates.

| model name | accepted column names |
|---|---|
| `tmt` | `tmt`, `toe`, `tmtp`, `mtp`, `tarsometatarsophalangeal`, `tarsometatarsal` |
| `ankle` | `ankle`, `intertarsal`, `itj` |
| `knee` | `knee` |
| `hip` | `hip` |
| segment `foot` | `foot`, `digits`, `digit_iii`, `toes` |
| segment `tarsometatarsus` | `tarsometatarsus`, `tmt`, `tarsus`, `metatarsus` |
| segment `tibiotarsus` | `tibiotarsus`, `tibio`, `tibia` |
| segment `femur` | `femur`, `thigh` |
| segment `body` | `body`, `back`, `back_line`, `backline`, `trunk` |

### Checks (each an `InputError` naming file, column and row)

Empty file or no data rows; a row with too few or too many fields; a blank or non-numeric
cell; NaN or inf; time not strictly increasing (duplicates included); fewer than 4 rows for
`sampling: knots` (a cubic needs four); a degrees file whose angles all lie within +-2 pi
(it looks like radians: set `angle_unit: rad`) or a radians file with a value beyond 2 pi
(it looks like degrees); a joint outside its range (relative coordinates, radians:
`tmt` [0, pi], `ankle` [-pi, 0], `knee` [0, pi], `hip` [-pi, 0], wing joints [-pi, pi];
the model layer may pass its own limits).

### Use

```python
from avianid.kinematics.files import read_kinematics
kf = read_kinematics("data/kinematics/guinea_fowl.csv")
motion = kf.motion()                 # cubic spline through the knots (sampling: knots)
traj = motion.sample(numpy.linspace(motion.t_start, motion.t_end, 501))
```

## Other formats

* **OpenSim motion (`.mot`)**: `read_mot` / `write_mot`.  Header `name`, `version=1`,
  `nRows`, `nColumns` (including time), `inDegrees=yes|no`, `endheader`, then a
  tab-separated table whose first column is `time`.  Rotational columns are converted with
  `inDegrees`; columns named `root_x`, `root_y` or ending in `_tx`, `_ty`, `_tz` are
  translations [m] and never converted.
* **Digitised landmarks**: `read_landmarks` reads per-frame 2D points from a DeepLabCut CSV
  (rows `scorer`, `bodyparts`, `coords`; image y axis pointing down), a DLTdv `xypts` CSV
  (columns `pt1_cam1_X`, ...; y up) or a plain CSV (`time_s` or `frame`, then `<name>_x`,
  `<name>_y` columns, optional `# key: value` metadata `fps`, `unit`, `y_axis`, `facing`).
  See `read_landmarks` for landmark names and aliases.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import MISSING, dataclass, fields
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..conventions import ALL_WING_JOINTS, LEG_JOINTS
from ..errors import InputError
from .trajectory import (
    ABSOLUTE_SEGMENTS,
    LANDMARK_NAMES,
    MIN_SPLINE_KNOTS,
    JointMotion,
    Landmarks,
    Trajectory,
    absolute_to_relative,
    anatomical_to_relative,
    find_limit_violation,
)

__all__ = [
    "CONVENTIONS",
    "KinematicsFile",
    "KinematicsMetadata",
    "MotTable",
    "read_kinematics",
    "read_landmarks",
    "read_mot",
    "write_kinematics",
    "write_mot",
]

CONVENTIONS = ("relative", "anatomical", "absolute")
ANGLE_UNITS = ("deg", "rad")
PROVENANCES = ("measured", "reconstructed")
SAMPLINGS = ("knots", "dense")

TIME_ALIASES = ("time_s", "time", "t")
JOINT_ALIASES: dict[str, tuple[str, ...]] = {
    "tmt": ("tmt", "toe", "tmtp", "mtp", "tarsometatarsophalangeal", "tarsometatarsal"),
    "ankle": ("ankle", "intertarsal", "itj"),
    "knee": ("knee",),
    "hip": ("hip",),
}
SEGMENT_ALIASES: dict[str, tuple[str, ...]] = {
    "foot": ("foot", "digits", "digit_iii", "toes"),
    "tarsometatarsus": ("tarsometatarsus", "tmt", "tarsus", "metatarsus"),
    "tibiotarsus": ("tibiotarsus", "tibio", "tibia"),
    "femur": ("femur", "thigh"),
    "body": ("body", "back", "back_line", "backline", "trunk"),
}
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

_META_REQUIRED = ("species", "convention", "provenance", "source")
_META_OPTIONAL = ("angle_unit", "sampling", "toe_off_time_s", "notes")
_META_LINE = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*?)\s*$")


def _norm(name: str) -> str:
    return re.sub(r"[\s\-]+", "_", name.strip().lower())


def _alias_map(aliases: Mapping[str, Sequence[str]], extra: Sequence[str] = ()):
    out = {_norm(a): canon for canon, names in aliases.items() for a in names}
    out.update({_norm(n): n for n in extra})
    return out


def _columns_for(convention: str):
    """(alias -> canonical, required canonical names) for a convention."""
    if convention == "absolute":
        return _alias_map(SEGMENT_ALIASES, ALL_WING_JOINTS), ABSOLUTE_SEGMENTS
    return _alias_map(JOINT_ALIASES, ALL_WING_JOINTS), LEG_JOINTS


# ---------------------------------------------------------------------------------------
# Kinematics files
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class KinematicsMetadata:
    """The metadata block of a kinematics file (see the module docstring for the keys)."""

    species: str
    convention: str
    provenance: str
    source: str
    angle_unit: str = "deg"
    sampling: str = "knots"
    toe_off_time_s: float | None = None
    notes: str = ""
    extra: tuple[tuple[str, str], ...] = ()
    """``target_*`` and ``x_*`` keys, in file order, values as text."""

    def __post_init__(self):
        _check_metadata(self, "metadata")

    @property
    def extras(self) -> dict[str, str]:
        return dict(self.extra)


def _check_metadata(md, source: str) -> None:
    for key in _META_REQUIRED:
        value = getattr(md, key)
        if not isinstance(value, str) or not value.strip():
            raise InputError("is required (non-empty text)", source=source, field=key,
                             value=value)
    for key, valid in (("convention", CONVENTIONS), ("angle_unit", ANGLE_UNITS),
                       ("provenance", PROVENANCES), ("sampling", SAMPLINGS)):
        if getattr(md, key) not in valid:
            raise InputError(f"must be one of {', '.join(valid)}; got '{getattr(md, key)}'",
                             source=source, field=key, value=getattr(md, key))
    if md.toe_off_time_s is not None and not math.isfinite(md.toe_off_time_s):
        raise InputError("must be a finite time [s]", source=source, field="toe_off_time_s",
                         value=md.toe_off_time_s)
    for key, _ in md.extra:
        if not (key.startswith("target_") or key.startswith("x_")):
            raise InputError("extra keys must start with 'target_' or 'x_'", source=source,
                             field=key)


@dataclass(frozen=True)
class KinematicsFile:
    """A kinematics table as read from (or to be written to) a file.

    Attributes:
        metadata: the metadata block.
        t: (n,) sample times [s].
        columns: (n_columns,) canonical names: leg joints (relative/anatomical) or segments
            (absolute), then any wing joints.
        values: (n, n_columns) angles [rad] in the file's convention.
        labels: (n_columns,) column headers as written (default: ``columns``).
        source: file name for messages.
        limits: joint ranges [rad] (name -> (lo, hi)) overriding
            ``kinematics.DEFAULT_LIMITS``, e.g. the model's URDF limits.

    Construction checks everything the reader checks except parsing: names, shapes,
    finiteness, time order, knot count, unit plausibility and joint ranges.
    """

    metadata: KinematicsMetadata
    t: np.ndarray
    columns: tuple[str, ...]
    values: np.ndarray
    labels: tuple[str, ...] = ()
    source: str | None = None
    limits: Mapping[str, tuple[float, float]] | None = None

    def __post_init__(self):
        src = self.source
        t = np.array(self.t, dtype=float)
        values = np.array(self.values, dtype=float)
        columns = tuple(self.columns)
        labels = tuple(self.labels) if self.labels else columns
        if t.ndim != 1 or values.shape != (t.size, len(columns)) or len(labels) != len(columns):
            raise InputError(f"shapes disagree: t {t.shape}, values {values.shape}, "
                             f"{len(columns)} columns, {len(labels)} labels", source=src,
                             field="values")
        if t.size == 0:
            raise InputError("has no data rows", source=src)
        alias, required = _columns_for(self.metadata.convention)
        valid = set(alias.values())
        for name, label in zip(columns, labels, strict=True):
            if name not in valid:
                raise InputError(f"unknown column for the {self.metadata.convention} "
                                 f"convention; valid: {', '.join(sorted(valid))}", source=src,
                                 field=label)
        seen = {}
        for name, label in zip(columns, labels, strict=True):
            if name in seen:
                raise InputError(f"column '{label}' and column '{seen[name]}' both give "
                                 f"'{name}'", source=src, field=label)
            seen[name] = label
        missing = [n for n in required if n not in seen]
        if missing:
            raise InputError(f"missing column(s) {missing} (the {self.metadata.convention} "
                             f"convention needs {list(required)}); columns present: "
                             f"{list(labels)}", source=src, field=missing[0])
        for arr, names in ((t[:, None], ("time_s",)), (values, labels)):
            bad = np.argwhere(~np.isfinite(arr))
            if bad.size:
                i, j = (int(b) for b in bad[0])
                raise InputError("value is NaN or inf; nothing is dropped or filled, so fix "
                                 "or remove the row", source=src, field=names[j], row=i + 1,
                                 value=float(arr[i, j]))
        dt = np.diff(t)
        if np.any(dt <= 0):
            i = int(np.flatnonzero(dt <= 0)[0]) + 1
            kind = "duplicate" if dt[i - 1] == 0 else "decreasing"
            raise InputError(f"time must increase strictly; {kind} time {float(t[i])!r} s "
                             f"after {float(t[i - 1])!r} s", source=src, field="time_s", row=i + 1,
                             value=float(t[i]))
        if self.metadata.sampling == "knots" and t.size < MIN_SPLINE_KNOTS:
            raise InputError(f"has {t.size} knot(s); a cubic spline needs at least "
                             f"{MIN_SPLINE_KNOTS}", source=src, field="time_s")
        toff = self.metadata.toe_off_time_s
        if toff is not None and not (t[0] <= toff <= t[-1]):
            raise InputError(f"toe_off_time_s = {toff} s is outside the data "
                             f"[{t[0]}, {t[-1]}] s", source=src, field="toe_off_time_s",
                             value=toff)
        _check_angle_unit(values, labels, self.metadata.angle_unit, src)
        t.setflags(write=False)
        values.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "columns", columns)
        object.__setattr__(self, "labels", labels)
        self.relative()  # range check

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Model joints this file provides: the leg joints, then wing joints in file order."""
        return LEG_JOINTS + tuple(c for c in self.columns if c in ALL_WING_JOINTS)

    def column(self, name: str) -> np.ndarray:
        """(n,) values [rad] of canonical column ``name``."""
        if name not in self.columns:
            raise InputError(f"no such column; columns: {list(self.columns)}",
                             source=self.source, field=name)
        return self.values[:, self.columns.index(name)]

    @property
    def root_pitch(self) -> np.ndarray | None:
        """(n,) foot pitch phi_foot [rad] for absolute files, else None (not in the file)."""
        return self.column("foot") if self.metadata.convention == "absolute" else None

    def relative(self) -> np.ndarray:
        """(n, len(joint_names)) relative joint coordinates [rad], columns ``joint_names``.

        Raises :class:`InputError` naming the file column and row of the first value outside
        its joint's range (:attr:`limits`, default ``kinematics.DEFAULT_LIMITS``)."""
        limits = self.limits
        conv = self.metadata.convention
        leg_source = ABSOLUTE_SEGMENTS if conv == "absolute" else LEG_JOINTS
        given = {n: self.column(n) for n in leg_source}
        if conv == "relative":
            leg = given
        elif conv == "anatomical":
            leg = anatomical_to_relative(given)
        else:
            leg = absolute_to_relative(given, limits)
        wings = [c for c in self.columns if c in ALL_WING_JOINTS]
        q = np.column_stack([leg[j] for j in LEG_JOINTS] + [self.column(w) for w in wings])
        names = LEG_JOINTS + tuple(wings)
        hit = find_limit_violation(q, names, limits)
        if hit is not None:
            j, i, count, lo, hi = hit
            joint = names[j]
            # name the file's own column: for absolute files the joint's child segment
            canon = (ABSOLUTE_SEGMENTS[j + 1] if conv == "absolute" and j < len(LEG_JOINTS)
                     else joint)
            label = self.labels[self.columns.index(canon)]
            written = _to_unit(self.column(canon)[i], self.metadata.angle_unit)
            raise InputError(
                f"joint '{joint}' = {q[i, j]:.6g} rad ({math.degrees(q[i, j]):.4g} deg) "
                f"in relative coordinates is outside its range [{lo:.4g}, {hi:.4g}] rad "
                f"([{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg); the file gives "
                f"{label} = {written:.6g} {self.metadata.angle_unit} ({conv} convention); "
                f"{count} row(s) out of range. Check the convention, the unit and the sign",
                source=self.source, field=label, row=i + 1, value=float(written))
        return q

    def motion(self, *, cutoff_hz: float | None = None, bc_type="not-a-knot",
               hold_ends: bool = False) -> JointMotion:
        """Time-continuous motion of :attr:`joint_names`: an interpolating cubic spline for
        ``sampling: knots`` (``bc_type`` as in ``JointMotion.cubic_spline``), a smoothing
        spline with ``cutoff_hz`` (required) for ``sampling: dense``."""
        q = self.relative()
        if self.metadata.sampling == "knots":
            if cutoff_hz is not None:
                raise InputError("cutoff_hz applies to 'sampling: dense' files; this file has "
                                 "knots, which are interpolated exactly", source=self.source,
                                 field="cutoff_hz", value=cutoff_hz)
            return JointMotion.cubic_spline(self.t, q, self.joint_names, bc_type=bc_type,
                                            source=self.source, hold_ends=hold_ends)
        if cutoff_hz is None:
            raise InputError("'sampling: dense' data must be smoothed: pass cutoff_hz (the "
                             "smoother's -6 dB frequency)", source=self.source,
                             field="cutoff_hz")
        return JointMotion.smoothing(self.t, q, self.joint_names, cutoff_hz=cutoff_hz,
                                     source=self.source, hold_ends=hold_ends)


def _to_unit(value_rad, unit: str):
    return np.degrees(value_rad) if unit == "deg" else value_rad


def _check_angle_unit(values_rad: np.ndarray, labels: Sequence[str], unit: str,
                      source: str | None) -> None:
    """Catch the commonest unit slip in both directions (values in the file's unit)."""
    written = _to_unit(values_rad, unit)
    if written.size == 0:
        return
    absw = np.abs(written)
    if unit == "deg" and absw.max() <= 2 * math.pi:
        j = int(np.argmax(np.ptp(written, axis=0)))
        i = int(np.argmax(absw[:, j]))
        raise InputError(
            f"every angle lies within +-2 pi ({absw.max():.4g} at most), which looks like "
            "radians in a degrees file; add '# angle_unit: rad' to the metadata",
            source=source, field=labels[j], row=i + 1, value=float(written[i, j]))
    if unit == "rad" and absw.max() > 2 * math.pi:
        i, j = (int(k) for k in np.unravel_index(np.argmax(absw), absw.shape))
        raise InputError(
            f"{written[i, j]:.6g} rad is beyond 2 pi, which looks like degrees in a radians "
            "file; set '# angle_unit: deg'", source=source, field=labels[j], row=i + 1,
            value=float(written[i, j]))


def _parse_float(cell: str, source, label, row, line):
    text = cell.strip()
    if not text:
        raise InputError(f"empty cell (line {line}); nothing is filled in, give a value",
                         source=source, field=label, row=row)
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"'{text}' is not a number (line {line})", source=source,
                         field=label, row=row, value=text) from None
    if not math.isfinite(value):
        raise InputError(f"value '{text}' is NaN or inf (line {line}); nothing is dropped, "
                         "fix or remove the row", source=source, field=label, row=row,
                         value=value)
    return value


def _read_lines(path: str | Path) -> tuple[str, list[str]]:
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("file not found", source=source) from None
    except UnicodeDecodeError as err:
        raise InputError(f"not UTF-8 text ({err.reason})", source=source) from err
    return source, text.splitlines()


def _parse_table(lines: list[str], start: int, source: str, *, delimiter: str = ",",
                 labels: Sequence[str] | None = None):
    """Numeric table from ``lines[start:]``: (labels, data (n, ncol)).  The header is
    ``lines[start]`` unless ``labels`` are given (then data start at ``start``).  Blank lines
    are allowed only at the end; errors name label, 1-based data row and file line."""
    body = lines[start:]
    while body and not body[-1].strip():
        body.pop()
    if not body and labels is None:
        raise InputError("has no header row and no data", source=source)
    split = (lambda rows: csv.reader(rows, delimiter=delimiter)) if delimiter != "ws" else \
        (lambda rows: (ln.split() for ln in rows))
    rows = list(split(body))
    if labels is None:
        labels = [c.strip() for c in rows[0]]
        rows = rows[1:]
        first_line = start + 2  # 1-based line of the first data row
        if any(not lab for lab in labels):
            raise InputError(f"empty column name in the header (line {start + 1})",
                             source=source, field=f"column {labels.index('') + 1}")
        if all(_is_number(lab) for lab in labels):
            raise InputError(f"the first row after the metadata (line {start + 1}) is "
                             "numbers; a header row with column names is required",
                             source=source)
    else:
        labels = list(labels)
        first_line = start + 1
    if not rows:
        raise InputError("has a header but no data rows", source=source)
    data = np.empty((len(rows), len(labels)))
    for r, cells in enumerate(rows, start=1):
        line = first_line + r - 1
        if len(cells) != len(labels):
            # name the first missing column, or the last one if there are extra fields
            col = labels[len(cells)] if len(cells) < len(labels) else labels[-1]
            raise InputError(f"has {len(cells)} field(s) but the header has {len(labels)} "
                             f"(line {line})", source=source, field=col, row=r)
        for c, cell in enumerate(cells):
            data[r - 1, c] = _parse_float(cell, source, labels[c], r, line)
    return labels, data


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_metadata(lines: list[str], source: str) -> tuple[dict[str, tuple[str, int]], int]:
    """``# key: value`` lines at the top: ({key: (value, line)}, index of first other line)."""
    meta: dict[str, tuple[str, int]] = {}
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        m = _META_LINE.match(lines[i])
        if m:
            key = m.group(1).lower()
            if key in meta:
                raise InputError(f"metadata key given twice (lines {meta[key][1]} and "
                                 f"{i + 1})", source=source, field=key)
            meta[key] = (m.group(2), i + 1)
        i += 1
    return meta, i


def read_kinematics(path: str | Path, *, convention: str | None = None,
                    limits: Mapping[str, tuple[float, float]] | None = None
                    ) -> KinematicsFile:
    """Read a kinematics file (format in the module docstring).

    ``convention`` overrides (or supplies) the file's ``convention`` metadata; ``limits``
    (joint -> (lo, hi) [rad], e.g. from the URDF) override the default joint ranges.  The result
    holds the angles as given, in radians; ``.relative()`` gives model joint coordinates and
    ``.motion()`` a :class:`~avianid.kinematics.trajectory.JointMotion`.
    """
    source, lines = _read_lines(path)
    if not any(ln.strip() for ln in lines):
        raise InputError("is empty", source=source)
    raw, start = _read_metadata(lines, source)
    known = set(_META_REQUIRED + _META_OPTIONAL)
    meta: dict[str, object] = {}
    extra = []
    for key, (value, line) in raw.items():
        if key in known:
            meta[key] = value
        elif key.startswith("target_") or key.startswith("x_"):
            extra.append((key, value))
        else:
            raise InputError(f"unknown metadata key (line {line}); valid: "
                             f"{', '.join(sorted(known))}, target_*, x_*", source=source,
                             field=key)
    if convention is not None:
        meta["convention"] = convention
    missing = [k for k in _META_REQUIRED if k not in meta]
    if missing:
        raise InputError(f"missing metadata {missing}: add lines like '# {missing[0]}: ...' "
                         "before the header", source=source, field=missing[0])
    if "toe_off_time_s" in meta:
        line = raw["toe_off_time_s"][1]
        meta["toe_off_time_s"] = _parse_float(str(meta["toe_off_time_s"]), source,
                                              "toe_off_time_s", None, line)
    for key in ("convention", "angle_unit", "provenance", "sampling"):
        if key in meta:
            meta[key] = str(meta[key]).strip().lower()
    # check first so that the messages carry the file's name (the constructor checks again)
    defaults = {f.name: f.default for f in fields(KinematicsMetadata)
                if f.default is not MISSING}
    _check_metadata(SimpleNamespace(**{**defaults, **meta, "extra": tuple(extra)}), source)
    metadata = KinematicsMetadata(**meta, extra=tuple(extra))

    labels, data = _parse_table(lines, start, source)
    if _norm(labels[0]) not in TIME_ALIASES:
        raise InputError(f"the first column must be time in seconds, named "
                         f"{' or '.join(TIME_ALIASES)}", source=source, field=labels[0])
    alias, _ = _columns_for(metadata.convention)
    columns = []
    for label in labels[1:]:
        canon = alias.get(_norm(label))
        if canon is None:
            valid = sorted(set(alias))
            raise InputError(f"unknown column for the {metadata.convention} convention; valid "
                             f"names (case-insensitive): {', '.join(valid)}", source=source,
                             field=label)
        columns.append(canon)
    values = data[:, 1:]
    scale = math.pi / 180.0 if metadata.angle_unit == "deg" else 1.0
    return KinematicsFile(metadata, data[:, 0], tuple(columns), values * scale,
                          labels=tuple(labels[1:]), source=source, limits=limits)


def _fmt(x: float) -> str:
    return repr(float(x))  # shortest text that reads back to the same double


def write_kinematics(path: str | Path, data: KinematicsFile) -> None:
    """Write ``data`` in the kinematics file format (angles in ``metadata.angle_unit``);
    :func:`read_kinematics` reads it back to the same values."""
    md = data.metadata
    lines = [f"# species: {md.species}", f"# convention: {md.convention}",
             f"# angle_unit: {md.angle_unit}", f"# provenance: {md.provenance}",
             f"# source: {md.source}", f"# sampling: {md.sampling}"]
    if md.toe_off_time_s is not None:
        lines.append(f"# toe_off_time_s: {_fmt(md.toe_off_time_s)}")
    if md.notes:
        lines.append(f"# notes: {md.notes}")
    lines += [f"# {k}: {v}" for k, v in md.extra]
    for text in [md.species, md.source, md.notes] + [v for _, v in md.extra]:
        if "\n" in text or "\r" in text:
            raise InputError("metadata values must be single lines", source=str(path))
    lines.append(",".join(("time_s",) + data.labels))
    written = _to_unit(data.values, md.angle_unit)
    for i in range(data.t.size):
        lines.append(",".join([_fmt(data.t[i])] + [_fmt(x) for x in written[i]]))
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


# ---------------------------------------------------------------------------------------
# OpenSim .mot
# ---------------------------------------------------------------------------------------

ROOT_TRANSLATIONS = ("root_x", "root_y")


def _is_translation(label: str) -> bool:
    return label in ROOT_TRANSLATIONS or label.endswith(("_tx", "_ty", "_tz"))


@dataclass(frozen=True)
class MotTable:
    """An OpenSim motion table as stored in a ``.mot`` file.

    Attributes:
        name: first header line (the motion's name).
        t: (n,) time [s].
        labels: (n_columns,) column labels after ``time``.
        values: (n, n_columns) values as in the file: degrees if ``in_degrees`` for
            rotational columns, metres for translations.
        in_degrees: the header's ``inDegrees``.
        header: other ``key=value`` header lines, in order.
        source: file name for messages.
    """

    name: str
    t: np.ndarray
    labels: tuple[str, ...]
    values: np.ndarray
    in_degrees: bool
    header: tuple[tuple[str, str], ...] = ()
    source: str | None = None

    def __post_init__(self):
        t = np.array(self.t, dtype=float)
        values = np.array(self.values, dtype=float)
        labels = tuple(self.labels)
        if t.ndim != 1 or values.shape != (t.size, len(labels)):
            raise InputError(f"shapes disagree: t {t.shape}, values {values.shape}, "
                             f"{len(labels)} labels", source=self.source, field="values")
        if len(set(labels)) != len(labels):
            raise InputError("duplicate column labels", source=self.source, field="labels")
        if self.name.strip() == "" or "\n" in self.name:
            raise InputError("name must be one non-empty line", source=self.source,
                             field="name")
        t.setflags(write=False)
        values.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "labels", labels)

    @property
    def units(self) -> tuple[str, ...]:
        """Per column: "m" for translations, "rad" for everything else."""
        return tuple("m" if _is_translation(lab) else "rad" for lab in self.labels)

    def si_values(self) -> np.ndarray:
        """(n, n_columns) values in rad (rotations) and m (translations)."""
        if not self.in_degrees:
            return self.values.copy()
        scale = np.array([1.0 if u == "m" else math.pi / 180.0 for u in self.units])
        return self.values * scale

    def column(self, label: str) -> np.ndarray:
        """(n,) SI values of one column."""
        if label not in self.labels:
            raise InputError(f"no such column; columns: {list(self.labels)}",
                             source=self.source, field=label)
        return self.si_values()[:, self.labels.index(label)]


def read_mot(path: str | Path, *, in_degrees: bool | None = None) -> MotTable:
    """Read an OpenSim ``.mot`` (or ``.sto``) motion file.

    ``in_degrees`` supplies the unit when the header has no ``inDegrees`` line (an error
    otherwise, rather than a guess); it must agree with the header if both are given.
    """
    source, lines = _read_lines(path)
    if not any(ln.strip() for ln in lines):
        raise InputError("is empty", source=source)
    try:
        end = next(i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader")
    except StopIteration:
        raise InputError("no 'endheader' line: not an OpenSim motion file", source=source) \
            from None
    name = lines[0].strip() if "=" not in lines[0] else "motion"
    header: list[tuple[str, str]] = []
    found: dict[str, str] = {}
    for ln in lines[:end]:
        if "=" in ln:
            key, _, value = ln.partition("=")
            key, value = key.strip(), value.strip()
            found[key.lower()] = value
            if key.lower() not in ("nrows", "ncolumns", "indegrees"):
                header.append((key, value))
    if "indegrees" in found:
        flag = found["indegrees"].lower()
        if flag not in ("yes", "no"):
            raise InputError(f"inDegrees must be yes or no, got '{found['indegrees']}'",
                             source=source, field="inDegrees")
        file_deg = flag == "yes"
        if in_degrees is not None and in_degrees != file_deg:
            raise InputError(f"the header says inDegrees={flag} but in_degrees={in_degrees} "
                             "was passed", source=source, field="inDegrees")
    elif in_degrees is None:
        raise InputError("the header has no inDegrees line; pass in_degrees=True or False",
                         source=source, field="inDegrees")
    else:
        file_deg = in_degrees
    delimiter = "\t" if end + 1 < len(lines) and "\t" in lines[end + 1] else "ws"
    labels, data = _parse_table(lines, end + 1, source, delimiter=delimiter)
    if labels[0].lower() != "time":
        raise InputError("the first column must be 'time'", source=source, field=labels[0])
    for key, actual in (("nrows", data.shape[0]), ("ncolumns", data.shape[1])):
        if key in found:
            try:
                declared = int(found[key])
            except ValueError:
                raise InputError(f"'{found[key]}' is not an integer", source=source,
                                 field=key) from None
            if declared != actual:
                raise InputError(f"header declares {declared} but the table has {actual} "
                                 "(nColumns counts the time column)", source=source,
                                 field=key, value=declared)
    t = data[:, 0]
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0]) + 1
        raise InputError(f"time must increase strictly; {t[i]!r} s after {t[i - 1]!r} s",
                         source=source, field="time", row=i + 1, value=float(t[i]))
    return MotTable(name, t, tuple(labels[1:]), data[:, 1:], file_deg, tuple(header), source)


def write_mot(path: str | Path, data: Trajectory | MotTable, *, in_degrees: bool = True,
              name: str = "avianid motion") -> None:
    """Write an OpenSim ``.mot`` file.

    A :class:`Trajectory` is written as its coordinates q (OpenSim coordinate files carry no
    speeds), rotations in degrees if ``in_degrees``, translations (unit "m") in metres.  A
    :class:`MotTable` is written as it stands (its own ``in_degrees`` and name).
    """
    if isinstance(data, Trajectory):
        scale = np.array([180.0 / math.pi if (u == "rad" and in_degrees) else 1.0
                          for u in data.units])
        for label, unit in zip(data.joint_names, data.units, strict=True):
            if (unit == "m") != _is_translation(label):
                raise InputError(f"column unit '{unit}' would be read back as "
                                 f"{'a translation' if _is_translation(label) else 'a rotation'}"
                                 " (translations must be named root_x, root_y or *_tx/_ty/_tz)",
                                 source=str(path), field=label)
        table = MotTable(name, data.t, data.joint_names, data.q * scale, in_degrees)
    elif isinstance(data, MotTable):
        table = data
    else:
        raise InputError(f"cannot write a {type(data).__name__}; give a Trajectory or MotTable",
                         source=str(path))
    for label in table.labels:
        if any(ch.isspace() for ch in label):
            raise InputError("column labels may not contain whitespace", source=str(path),
                             field=label)
    lines = [table.name, "version=1"]
    lines += [f"{k}={v}" for k, v in table.header if k.lower() != "version"]
    lines += [f"nRows={table.t.size}", f"nColumns={len(table.labels) + 1}",
              f"inDegrees={'yes' if table.in_degrees else 'no'}", "endheader",
              "\t".join(("time",) + table.labels)]
    for i in range(table.t.size):
        lines.append("\t".join([_fmt(table.t[i])] + [_fmt(x) for x in table.values[i]]))
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


# ---------------------------------------------------------------------------------------
# Digitised landmarks
# ---------------------------------------------------------------------------------------


def read_landmarks(path: str | Path, *, fps: float | None = None,
                   names: Mapping[str, str] | None = None, y_axis: str | None = None,
                   facing: str | None = None, unit: str | None = None,
                   ignore: Sequence[str] = (), camera: int = 1,
                   min_likelihood: float | None = None) -> Landmarks:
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
      ``<landmark>_x``, ``<landmark>_y`` pairs.  y up unless ``y_axis: down``.

    ``y_axis`` ("up"/"down") and ``facing`` ("right"/"left": the way the bird faces in the
    image) override the defaults; the result has x forward and y up.  ``names`` may also
    rename DeepLabCut body parts or plain columns.  Columns for other body parts are an error
    unless listed in ``ignore``.  Any NaN (an undigitised point) is an error naming the frame:
    trim or fill the data first.  DeepLabCut likelihoods are checked against
    ``min_likelihood`` if given, otherwise not used.
    """
    source, lines = _read_lines(path)
    if not any(ln.strip() for ln in lines):
        raise InputError("is empty", source=source)
    raw, start = _read_metadata(lines, source)
    meta = {k: v for k, (v, _) in raw.items()}
    allowed = {"fps", "unit", "y_axis", "facing", "source", "notes"}
    for key, (_, line) in raw.items():
        if key not in allowed:
            raise InputError(f"unknown metadata key (line {line}); valid: "
                             f"{', '.join(sorted(allowed))}", source=source, field=key)
    if fps is None and "fps" in meta:
        fps = _parse_float(meta["fps"], source, "fps", None, raw["fps"][1])
    if fps is not None and not (math.isfinite(fps) and fps > 0):
        raise InputError("must be a positive frame rate [Hz]", source=source, field="fps",
                         value=fps)
    rename = {_norm(k): v for k, v in (names or {}).items()}
    ignored = {_norm(n) for n in ignore}
    layout = _landmark_layout(lines, start, source, bool(names), camera)
    labels, data, point_cols, frame_col, time_kind, fmt_y, likelihood = layout
    y_axis = (y_axis or meta.get("y_axis") or fmt_y).strip().lower()
    facing = (facing or meta.get("facing") or "right").strip().lower()
    if y_axis not in ("up", "down"):
        raise InputError("must be 'up' or 'down'", source=source, field="y_axis", value=y_axis)
    if facing not in ("right", "left"):
        raise InputError("must be 'right' or 'left'", source=source, field="facing",
                         value=facing)

    # map point names -> landmark names
    alias = _alias_map(LANDMARK_ALIASES)
    chosen: dict[str, tuple[int, int, str]] = {}
    for point, (cx, cy) in point_cols.items():
        key = _norm(point)
        target = rename.get(key, point)
        if key in ignored or _norm(target) in ignored:
            continue
        canon = alias.get(_norm(target))
        if canon is None:
            raise InputError(f"unknown landmark; valid: {', '.join(LANDMARK_NAMES)} (or "
                             "aliases, see read_landmarks), or list it in ignore=",
                             source=source, field=labels[cx])
        if canon in chosen:
            raise InputError(f"columns for '{chosen[canon][2]}' and '{point}' both give "
                             f"landmark '{canon}'", source=source, field=labels[cx])
        chosen[canon] = (cx, cy, point)
    if not chosen:
        raise InputError("no landmark columns", source=source)

    if time_kind == "time":
        t = data[:, frame_col]
    else:
        if fps is None:
            raise InputError("frames need a frame rate: pass fps= or add '# fps: ...'",
                             source=source, field="fps")
        frames = data[:, frame_col] if frame_col is not None else np.arange(data.shape[0])
        t = frames / fps
    tlabel = labels[frame_col] if frame_col is not None else "frame"
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0]) + 1
        raise InputError("frames/time must increase strictly (duplicate or out of order)",
                         source=source, field=tlabel, row=i + 1, value=float(t[i]))
    order = [n for n in LANDMARK_NAMES if n in chosen]
    xy = np.empty((data.shape[0], len(order), 2))
    sx = -1.0 if facing == "left" else 1.0
    sy = -1.0 if y_axis == "down" else 1.0
    for k, name in enumerate(order):
        cx, cy, _ = chosen[name]
        xy[:, k, 0] = sx * data[:, cx]
        xy[:, k, 1] = sy * data[:, cy]
    if min_likelihood is not None:
        if likelihood is None:
            raise InputError("this file has no likelihood columns", source=source,
                             field="min_likelihood")
        for name in order:
            col = likelihood.get(chosen[name][2])
            if col is not None:
                low = np.flatnonzero(data[:, col] < min_likelihood)
                if low.size:
                    raise InputError(f"likelihood {data[low[0], col]:.3g} < {min_likelihood} "
                                     f"in {low.size} frame(s)", source=source,
                                     field=labels[col], row=int(low[0]) + 1,
                                     value=float(data[low[0], col]))
    return Landmarks(t, tuple(order), xy, unit=unit or meta.get("unit", "px"), source=source)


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
        cols.setdefault(m.group(1), {})[m.group(2)] = i
    return _pair(cols, labels, source)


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
            cols.setdefault(m.group(1), {})[m.group(3)] = i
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
            cols.setdefault(part, {})[coord] = i
        elif coord == "likelihood":
            likelihood[part] = i
        else:
            raise InputError(f"unknown coordinate '{coords[i]}' (expected x, y, likelihood)",
                             source=source, field=f"{part}/{coords[i]}")
    labels = ["frame"] + [f"{p.strip()}_{c.strip()}" for p, c in zip(parts[1:], coords[1:],
                                                                    strict=True)]
    return 0, _pair(cols, labels, source), likelihood, labels
