"""OpenSim motion files (``.mot``): :func:`read_mot` and :func:`write_mot`.

Header ``name``, ``version=1``, ``nRows``, ``nColumns`` (including time),
``inDegrees=yes|no``, ``endheader``, then a tab-separated table whose first column is
``time``.  Rotational columns are converted with ``inDegrees``; columns named ``root_x``,
``root_y`` or ending in ``_tx``, ``_ty``, ``_tz`` are translations [m] and never converted.
Every reader check raises :class:`avianid.errors.InputError` naming file, column and row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ._tables import (
    _fmt,
    _parse_table,
    _read_lines,
)
from .trajectory import Trajectory

__all__ = [
    "ROOT_TRANSLATIONS",
    "MotTable",
    "read_mot",
    "write_mot",
]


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
