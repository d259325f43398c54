"""Text tables shared by the file readers: lines, ``# key: value`` metadata, numeric cells.

Every helper raises :class:`avianid.errors.InputError` naming the file, the column and the
1-based data row (row 1 is the first row after the header).
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .._files import read_text
from ..errors import InputError

TIME_ALIASES = ("time_s", "time", "t")
"""Accepted names of the time column [s]."""

_META_LINE = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*?)\s*$")
_SPACED_META_LINE = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_ \-]*?)\s*:\s*(.*?)\s*$")
"""A ``# key: value`` line whose key has spaces or hyphens (``# toe-off time s: 0.09``)."""


def _norm(name: str) -> str:
    return re.sub(r"[\s\-]+", "_", name.strip().lower())


def _alias_map(aliases: Mapping[str, Sequence[str]], extra: Sequence[str] = ()):
    out = {_norm(a): canon for canon, names in aliases.items() for a in names}
    out.update({_norm(n): n for n in extra})
    return out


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
    return source, read_text(path, what="file").splitlines()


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
        if delimiter == "," and len(labels) == 1:
            for other, name in ((";", "semicolons"), ("\t", "tabs")):
                if other in labels[0]:
                    raise InputError(f"the header (line {start + 1}) is separated by {name}; "
                                     "the file must be comma-separated (CSV): replace the "
                                     f"{name} with commas", source=source, field=labels[0][:40])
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
            hint = ("; '#' lines (metadata, comments) belong before the header, not among the "
                    "data" if cells and cells[0].lstrip().startswith("#") else "")
            raise InputError(f"has {len(cells)} field(s) but the header has {len(labels)} "
                             f"(line {line}){hint}", source=source, field=col, row=r)
        for c, cell in enumerate(cells):
            data[r - 1, c] = _parse_float(cell, source, labels[c], r, line)
    return labels, data


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_metadata(lines: list[str], source: str,
                   known=None) -> tuple[dict[str, tuple[str, int]], int]:
    """``# key: value`` lines at the top: ({key: (value, line)}, index of first other line).

    known: the caller's metadata keys, if any: a key written with spaces or hyphens is read
    as the key it normalises to (like column names) when that is one of them, is an error
    naming the nearest when it is close to one (a misspelt key must not pass as a
    comment), and is a comment otherwise (``# recorded on: 2024-05-01``)."""
    import difflib

    meta: dict[str, tuple[str, int]] = {}
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        m = _META_LINE.match(lines[i])
        if m is None and known is not None:
            spaced = _SPACED_META_LINE.match(lines[i])
            if spaced:
                key = _norm(spaced.group(1))
                close = difflib.get_close_matches(key, list(known), n=1, cutoff=0.85)
                if key not in known and close:
                    raise InputError(f"unknown metadata key '{spaced.group(1)}' (line {i + 1}): "
                                     f"did you mean '{close[0]}'?", source=source,
                                     field=spaced.group(1))
                if key in known:
                    m = spaced
        if m:
            key = _norm(m.group(1))
            if key in meta:
                raise InputError(f"metadata key given twice (lines {meta[key][1]} and "
                                 f"{i + 1})", source=source, field=key)
            meta[key] = (m.group(2), i + 1)
        i += 1
    return meta, i


def _fmt(x: float) -> str:
    return repr(float(x))  # shortest text that reads back to the same double
