"""Force-plate records: :func:`read_force_plate` for a CSV table or an OpenSim external-loads
``.mot``.

## Sign convention and frame

Every record holds the force **on the bird** (the ground or perch reaction), in the run's
world frame: +x forward (the direction of the jump), +y up, moments about +z positive
nose-up (anticlockwise, the bird facing +x), as in ``DESIGN.md``.  A plate that reports the
force the bird exerts on it must be negated before use.  The centre of pressure ``cop_x_m``
is the x [m] of the point on the line y = 0 of the run's world frame (the perch contact's
height for a perch, the ground surface for the ground) where the force acts with no couple;
the moment ``mz_n_m`` is about the world origin.  Aligning the plate's origin with the run's
is the user's part (the time offset is estimated, positions are not).

## CSV

Optional ``#`` comment lines, a header, one row per sample:

| column | required | value |
|---|---|---|
| `time_s` (or `time`, `t`) | yes | time [s], strictly increasing |
| `fx_n` | yes | F_x on the bird [N] |
| `fy_n` | yes | F_y on the bird [N] |
| `cop_x_m` | no | centre of pressure x on y = 0 [m] |
| `mz_n_m` | no | moment on the bird about the world origin [N m], nose-up positive |

Any other column is an error (nothing is dropped silently).

## OpenSim external loads (``.mot`` / ``.sto``)

OpenSim's ``ExternalLoads`` convention: for each applied force a column group
``<id>force_vx|vy|vz`` (the force on the body [N], ground frame: x forward, y up, z
lateral), optionally ``<id>force_px|py|pz`` (its point of application [m]) and
``<id>torque_x|y|z`` [N m] (e.g. ``ground_force_vx``, ``ground_force_px``,
``ground_torque_z``; a second plate as ``1_ground_force_vx``...).  The sagittal components
are read (vx, vy, px, py, torque_z); the out-of-plane ones (vz, pz, torque_x, torque_y) are
accepted and not used.  Several groups are summed (both feet, or each toe): F = sum F_i and,
when every group gives its point, M_z about the origin = sum (px_i F_y,i - py_i F_x,i +
torque_z,i).  Any other column is an error.

Every check raises :class:`avianid.errors.InputError` naming the file, the column and the
1-based data row: missing columns, unknown columns, blank or non-numeric cells, NaN or inf,
time not strictly increasing, fewer than two rows.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ._tables import TIME_ALIASES, _norm, _parse_table, _read_lines, _read_metadata
from ._validate import _check_time, check_time_unit
from .mot import read_mot

CSV_COLUMNS = ("time_s", "fx_n", "fy_n", "cop_x_m", "mz_n_m")
"""The force-plate CSV's columns (the first three required)."""

_MOT_COLUMN = re.compile(r"^(?P<id>.*)(?:force_(?P<kind>[vp])(?P<axis>[xyz])|torque_(?P<taxis>[xyz]))$")


@dataclass(frozen=True)
class ForcePlateRecord:
    """A force-plate record (conventions in the module docstring).

    t: (n,) time [s], strictly increasing, n >= 2.  force_n: (n, 2) F_x, F_y on the bird
    [N].  cop_x_m: (n,) centre of pressure on y = 0 [m] or None.  moment_z_n_m: (n,) moment
    on the bird about the world origin [N m] or None.  source: file name for messages.
    format: "csv" or "mot".
    """

    t: np.ndarray
    force_n: np.ndarray
    cop_x_m: np.ndarray | None = None
    moment_z_n_m: np.ndarray | None = None
    source: str | None = None
    format: str = "csv"

    def __post_init__(self):
        t = np.array(self.t, dtype=float)
        f = np.array(self.force_n, dtype=float)
        if t.ndim != 1 or t.size < 2 or f.shape != (t.size, 2):
            raise InputError(f"needs two or more rows of time_s, fx_n, fy_n; got t {t.shape}, "
                             f"force {f.shape}", source=self.source, field="time_s")
        columns = [("time_s", t), ("fx_n", f[:, 0]), ("fy_n", f[:, 1])]
        for name in ("cop_x_m", "moment_z_n_m"):
            v = getattr(self, name)
            if v is not None:
                v = np.array(v, dtype=float)
                if v.shape != t.shape:
                    raise InputError(f"shape {v.shape}, expected {t.shape}", source=self.source,
                                     field=name)
                v.setflags(write=False)
                object.__setattr__(self, name, v)
                columns.append((name, v))
        for name, v in columns:
            bad = np.flatnonzero(~np.isfinite(v))
            if bad.size:
                raise InputError("value is NaN or inf; nothing is dropped or filled, so fix or "
                                 "remove the row", source=self.source, field=name,
                                 row=int(bad[0]) + 1, value=float(v[bad[0]]))
        _check_time(t, self.source, "time_s")
        check_time_unit(t, self.source)
        t.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "force_n", f)


def _read_csv(path) -> ForcePlateRecord:
    source, lines = _read_lines(path)
    if not any(ln.strip() for ln in lines):
        raise InputError("is empty", source=source)
    _, start = _read_metadata(lines, source)  # leading '#' lines are comments
    labels, data = _parse_table(lines, start, source)
    index: dict[str, int] = {}
    for j, label in enumerate(labels):
        name = _norm(label)
        name = "time_s" if name in TIME_ALIASES else name
        if name not in CSV_COLUMNS:
            raise InputError(f"unknown force-plate column; valid: {', '.join(CSV_COLUMNS)} "
                             "(time also as time or t); remove or rename it", source=source,
                             field=label)
        if name in index:
            raise InputError(f"column '{label}' and column '{labels[index[name]]}' both give "
                             f"{name}", source=source, field=label)
        index[name] = j
    missing = [c for c in CSV_COLUMNS[:3] if c not in index]
    if missing:
        raise InputError(f"missing column(s) {missing}; a force-plate CSV needs time_s, fx_n, "
                         f"fy_n (optional cop_x_m, mz_n_m); columns present: {list(labels)}",
                         source=source, field=missing[0])

    def col(name):
        return data[:, index[name]] if name in index else None

    return ForcePlateRecord(col("time_s"), np.c_[col("fx_n"), col("fy_n")], col("cop_x_m"),
                            col("mz_n_m"), source=source, format="csv")


def _read_external_loads(path) -> ForcePlateRecord:
    source, lines = _read_lines(path)
    has_unit = any(ln.strip().lower().startswith("indegrees") for ln in lines[:50])
    table = read_mot(path, in_degrees=None if has_unit else False)  # forces: unit-free flag
    groups: dict[str, dict[str, np.ndarray]] = {}
    for j, label in enumerate(table.labels):
        m = _MOT_COLUMN.match(label)
        if m is None:
            raise InputError("not an external-loads column: expected <id>force_vx|vy|vz, "
                             "<id>force_px|py|pz or <id>torque_x|y|z (e.g. ground_force_vx, "
                             "ground_force_px, ground_torque_z)", source=source, field=label)
        key = m["kind"] + m["axis"] if m["kind"] else "t" + m["taxis"]
        groups.setdefault(m["id"], {})[key] = table.values[:, j]
    forces = {g: c for g, c in groups.items() if "vx" in c or "vy" in c}
    if not forces:
        raise InputError("no force columns: an external-loads file needs <id>force_vx and "
                         "<id>force_vy (e.g. ground_force_vx, ground_force_vy)", source=source,
                         field="ground_force_vx")
    for g, c in groups.items():
        for need in ("vx", "vy"):
            if need not in c:
                raise InputError(f"force group '{g}' has no {g}force_{need} column (every "
                                 "group needs vx and vy)", source=source, field=f"{g}force_{need}")
    n = table.t.size
    force = np.zeros((n, 2))
    moment = np.zeros(n)
    with_points = all("px" in c for c in groups.values())
    for g, c in groups.items():
        if not with_points and ("px" in c or "py" in c or "tz" in c):
            given = [f"{g}force_{k}" if k != "tz" else f"{g}torque_z" for k in ("px", "py", "tz") if k in c]
            lacking = [f"{h}force_px" for h, d in groups.items() if "px" not in d]
            raise InputError(f"{', '.join(given)} given but {', '.join(lacking)} missing: the moment "
                             "about the origin needs every group's point of application; add "
                             "force_px and force_py to each group (0 where its torque is about "
                             "the origin), or drop the points and torques", source=source,
                             field=lacking[0])
    for c in groups.values():
        force += np.c_[c["vx"], c["vy"]]
        if with_points:
            moment += c["px"] * c["vy"] - c.get("py", np.zeros(n)) * c["vx"] + c.get("tz", 0.0)
    return ForcePlateRecord(table.t, force, None, moment if with_points else None,
                            source=source, format="mot")


def read_force_plate(path: str | Path) -> ForcePlateRecord:
    """Read a force-plate record: an OpenSim external-loads file (``.mot``, ``.sto``) or a
    CSV table (any other suffix); formats and conventions in the module docstring."""
    if Path(path).suffix.lower() in (".mot", ".sto"):
        return _read_external_loads(path)
    return _read_csv(path)


__all__ = ["CSV_COLUMNS", "ForcePlateRecord", "read_force_plate"]
