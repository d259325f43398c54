"""Joint-angle kinematics files: reading, writing and the format they follow.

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
# toe_off_time_s: 0.09
time_s,toe,ankle,knee,hip
0.00,141.6,38.9,40.3,139.7
0.02,132.9,50.4,35.0,146.6
0.04,121.2,71.8,38.7,157.9
0.06,120.5,79.3,50.2,149.2
0.08,146.5,73.6,75.5,126.4
0.10,165.8,74.5,102.6,89.3
0.12,161.3,80.8,116.4,47.6
0.14,127.5,113.6,98.6,31.8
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
| `interpolation` | no | knots only: `cubic` (default, the paper's) or `quintic` (dense exact data; 6+ rows) |
| `toe_off_time_s` | no | time [s] the toes lose contact, within the time span |
| `cutoff_hz` | no | smoothing cut-off [Hz] for `sampling: dense` (used when none is passed) |
| `perch_diameter_m` | no | diameter [m] of the perch (perch trials; positive; the replay's default 0.012) |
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

Two measured-angle columns may be added in any convention: `foot_absolute_angle` and
`body_absolute_angle`, the directions of the foot (rear toe -> front toe) and of the back
line anticlockwise from the horizontal as measured on the video, in `angle_unit` (`avianid
landmarks` writes them).  They are read, unit-checked and kept (`KinematicsFile.column`) but
never drive the model: the model's foot stays on the perch or ground.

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
from avianid.kinematics import read_kinematics
kf = read_kinematics("data/kinematics/guinea_fowl.csv")
motion = kf.motion()                 # cubic spline through the knots (sampling: knots)
```

The OpenSim ``.mot`` format is :mod:`avianid.kinematics.mot`'s, digitised landmark files are
:mod:`avianid.kinematics.landmark_files`'.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import MISSING, dataclass, fields
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..conventions import ALL_WING_JOINTS, LEG_JOINTS
from ..errors import InputError
from ._tables import (
    TIME_ALIASES,
    _alias_map,
    _fmt,
    _norm,
    _parse_float,
    _parse_table,
    _read_lines,
    _read_metadata,
)
from ._validate import _check_finite, _check_time, check_time_unit
from .angles import ABSOLUTE_SEGMENTS, absolute_to_relative, anatomical_to_relative, find_limit_violation
from .splines import INTERPOLATIONS, MIN_QUINTIC_KNOTS, MIN_SPLINE_KNOTS
from .trajectory import JointMotion

__all__ = [
    "ANGLE_UNITS",
    "CONVENTIONS",
    "PROVENANCES",
    "SAMPLINGS",
    "KinematicsFile",
    "KinematicsMetadata",
    "read_kinematics",
    "write_kinematics",
]


CONVENTIONS = ("relative", "anatomical", "absolute")
ANGLE_UNITS = ("deg", "rad")
PROVENANCES = ("measured", "reconstructed")
SAMPLINGS = ("knots", "dense")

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


_META_REQUIRED = ("species", "convention", "provenance", "source")
_META_OPTIONAL = ("angle_unit", "sampling", "toe_off_time_s", "notes", "interpolation", "cutoff_hz",
                  "perch_diameter_m")
MEASURED_ANGLE_COLUMNS = ("foot_absolute_angle", "body_absolute_angle")
"""Video-measured absolute angles a file may carry; kept, never used by the model."""


def _columns_for(convention: str):
    """(alias -> canonical, required canonical names) for a convention."""
    if convention == "absolute":
        return _alias_map(SEGMENT_ALIASES, ALL_WING_JOINTS + MEASURED_ANGLE_COLUMNS), ABSOLUTE_SEGMENTS
    return _alias_map(JOINT_ALIASES, ALL_WING_JOINTS + MEASURED_ANGLE_COLUMNS), LEG_JOINTS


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
    cutoff_hz: float | None = None
    extra: tuple[tuple[str, str], ...] = ()
    """``target_*`` and ``x_*`` keys, in file order, values as text."""
    interpolation: str | None = None
    """``sampling: knots`` only: "cubic" or "quintic"; None (absent): cubic."""
    perch_diameter_m: float | None = None
    """The perch's diameter [m] (perch trials); None: not given."""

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
    interp = getattr(md, "interpolation", None)
    if interp is not None:
        if interp not in INTERPOLATIONS:
            raise InputError(f"must be one of {', '.join(INTERPOLATIONS)}; got '{interp}'",
                             source=source, field="interpolation", value=interp)
        if md.sampling != "knots":
            raise InputError("applies to 'sampling: knots' files only ('sampling: dense' data "
                             "are smoothed by a quintic smoothing spline); remove the line",
                             source=source, field="interpolation", value=interp)
    if md.toe_off_time_s is not None and not math.isfinite(md.toe_off_time_s):
        raise InputError("must be a finite time [s]", source=source, field="toe_off_time_s",
                         value=md.toe_off_time_s)
    if md.cutoff_hz is not None and not (math.isfinite(md.cutoff_hz) and md.cutoff_hz > 0):
        raise InputError("must be a positive frequency [Hz]", source=source, field="cutoff_hz",
                         value=md.cutoff_hz)
    if md.cutoff_hz is not None and md.sampling != "dense":
        raise InputError("applies to 'sampling: dense' files only (knots are interpolated "
                         "exactly)", source=source, field="cutoff_hz", value=md.cutoff_hz)
    d = getattr(md, "perch_diameter_m", None)
    if d is not None and not (math.isfinite(d) and d > 0):
        raise InputError("must be a positive, finite diameter [m], e.g. 0.012 for a 12 mm "
                         "perch", source=source, field="perch_diameter_m", value=d)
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
        _check_finite(((t[:, None], ("time_s",)), (values, labels)), "value is NaN or inf; "
                      "nothing is dropped or filled, so fix or remove the row", src)
        _check_time(t, src, "time_s")
        check_time_unit(t, src)
        if self.metadata.sampling == "knots" and t.size < MIN_SPLINE_KNOTS:
            raise InputError(f"has {t.size} knot(s); a cubic spline needs at least "
                             f"{MIN_SPLINE_KNOTS}", source=src, field="time_s")
        if self.metadata.interpolation == "quintic" and t.size < MIN_QUINTIC_KNOTS:
            raise InputError(f"has {t.size} knot(s); 'interpolation: quintic' needs at least "
                             f"{MIN_QUINTIC_KNOTS} (or use 'interpolation: cubic')", source=src,
                             field="time_s")
        toff = self.metadata.toe_off_time_s
        if toff is not None and not (t[0] <= toff <= t[-1]):
            raise InputError(f"toe_off_time_s = {toff} s is outside the data "
                             f"[{t[0]}, {t[-1]}] s", source=src, field="toe_off_time_s",
                             value=toff)
        _check_angle_unit(values, labels, self.metadata.angle_unit, src)
        if self.metadata.convention == "anatomical" and self.metadata.angle_unit == "deg":
            leg = [j for j, name in enumerate(columns) if name in LEG_JOINTS]
            _check_included_angles(values[:, leg], [labels[j] for j in leg], src)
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

    def interpolation_used(self, interpolation: str | None = None) -> str:
        """How :meth:`motion` makes the motion: "cubic" or "quintic" (``sampling: knots``;
        ``interpolation`` overrides the metadata, default cubic) or "smoothing"
        (``sampling: dense``, where ``interpolation`` must be None)."""
        if interpolation is not None and interpolation not in INTERPOLATIONS:
            raise InputError(f"must be one of {', '.join(INTERPOLATIONS)}", field="--interpolation",
                             value=interpolation)
        if self.metadata.sampling == "dense":
            if interpolation is not None:
                raise InputError("--interpolation applies to 'sampling: knots' files; this file's "
                                 "dense samples are smoothed (--cutoff-hz)", source=self.source,
                                 field="--interpolation", value=interpolation)
            return "smoothing"
        return interpolation or self.metadata.interpolation or "cubic"

    def motion(self, *, cutoff_hz: float | None = None, bc_type="not-a-knot",
               hold_ends: bool = False, interpolation: str | None = None) -> JointMotion:
        """Time-continuous motion of :attr:`joint_names`: an interpolating spline for
        ``sampling: knots`` (:meth:`interpolation_used`: the cubic, ``bc_type`` as in
        ``JointMotion.cubic_spline``, or the quintic), a smoothing spline with
        ``cutoff_hz`` (default: the file's ``cutoff_hz``; one is required) for
        ``sampling: dense``."""
        q = self.relative()
        how = self.interpolation_used(interpolation)
        if self.metadata.sampling == "knots":
            if cutoff_hz is not None:
                raise InputError("cutoff_hz applies to 'sampling: dense' files; this file has "
                                 "knots, which are interpolated exactly", source=self.source,
                                 field="cutoff_hz", value=cutoff_hz)
            if how == "quintic":
                return JointMotion.quintic_spline(self.t, q, self.joint_names, source=self.source,
                                                  hold_ends=hold_ends)
            return JointMotion.cubic_spline(self.t, q, self.joint_names, bc_type=bc_type,
                                            source=self.source, hold_ends=hold_ends)
        if cutoff_hz is None:
            cutoff_hz = self.metadata.cutoff_hz
        if cutoff_hz is None:
            raise InputError("'sampling: dense' data must be smoothed: pass cutoff_hz (the "
                             "smoother's -6 dB frequency) or add '# cutoff_hz: ...' to the file "
                             "(avianid landmarks --cutoff-hz auto picks one)", source=self.source,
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


def _check_included_angles(values_rad: np.ndarray, labels: Sequence[str],
                           source: str | None) -> None:
    """One column in radians among degrees: an included (anatomical) leg angle that never
    leaves +-2 pi degrees is a joint folded flat for the whole take-off, which no bird
    does; the value, as a number of radians, is an ordinary angle."""
    written = np.degrees(values_rad)
    for j, label in enumerate(labels):
        column = written[:, j]
        if column.size and np.max(np.abs(column)) <= 2 * math.pi:
            i = int(np.argmax(np.abs(column)))
            raise InputError(
                f"every value lies within +-2 pi ({np.max(np.abs(column)):.4g} at most): an "
                f"included joint angle of at most {np.max(np.abs(column)):.3g} deg is a joint "
                f"folded flat all the take-off; this column looks like radians in a degrees "
                f"file: convert it to degrees (x 180 / pi)", source=source, field=label,
                row=i + 1, value=float(column[i]))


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
    known = set(_META_REQUIRED + _META_OPTIONAL)
    raw, start = _read_metadata(lines, source, known)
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
    for key in ("toe_off_time_s", "cutoff_hz", "perch_diameter_m"):
        if key in meta:
            meta[key] = _parse_float(str(meta[key]), source, key, None, raw[key][1])
    for key in ("convention", "angle_unit", "provenance", "sampling", "interpolation"):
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


def write_kinematics(path: str | Path, data: KinematicsFile) -> None:
    """Write ``data`` in the kinematics file format (angles in ``metadata.angle_unit``);
    :func:`read_kinematics` reads it back to the same values."""
    md = data.metadata
    lines = [f"# species: {md.species}", f"# convention: {md.convention}",
             f"# angle_unit: {md.angle_unit}", f"# provenance: {md.provenance}",
             f"# source: {md.source}", f"# sampling: {md.sampling}"]
    if md.interpolation is not None:
        lines.append(f"# interpolation: {md.interpolation}")
    if md.toe_off_time_s is not None:
        lines.append(f"# toe_off_time_s: {_fmt(md.toe_off_time_s)}")
    if md.cutoff_hz is not None:
        lines.append(f"# cutoff_hz: {_fmt(md.cutoff_hz)}")
    if md.perch_diameter_m is not None:
        lines.append(f"# perch_diameter_m: {_fmt(md.perch_diameter_m)}")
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
