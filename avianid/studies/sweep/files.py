"""A sweep's output directory: case records written atomically, the lock, the tables.

Each case's record goes to ``OUT/cases/<id>.json`` through a temporary file and
``os.replace``: parameters, status (``"ok"`` or ``"error"``), outputs or the error with its
traceback, and the wall time.  Only the process that drives the sweep writes files.

``OUT/table.csv`` and ``OUT/table.json`` are rebuilt from the case files, one row per case
in spec order: inputs, status and the job's summary outputs (no timings), so they are
byte-identical whatever the execution order or back end.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
from pathlib import Path
from typing import Any

from ..._files import replaced_file
from ...errors import InputError
from .cases import CASE_FORMAT
from .parameters import job_parameters
from .spec import SweepSpec


def _atomic_write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the new, never half."""
    with replaced_file(path) as tmp, open(tmp, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


def read_case(out_dir: str | Path, cid: str) -> dict | None:
    """The record of a case, or None if absent or unreadable.

    out_dir: the sweep's output directory.
    cid: the case id.
    """
    path = Path(out_dir) / "cases" / f"{cid}.json"
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(rec, dict) or rec.get("format") != CASE_FORMAT or rec.get("id") != cid:
        return None
    return rec


@contextlib.contextmanager
def _locked(out: Path):
    """Hold an exclusive advisory lock on ``out``; the OS drops it when the process dies."""
    import fcntl

    fh = open(out / ".lock", "a")  # noqa: SIM115 - held for the whole sweep
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as err:
            raise InputError("another sweep is writing to this directory", source=str(out),
                             field="out") from err
        yield
    finally:
        fh.close()


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def build_table(spec: SweepSpec, out_dir: str | Path) -> tuple[list[str], list[dict]]:
    """(columns, rows) of the tidy table from the case files, one row per case in spec order.

    spec: the sweep.
    out_dir: its output directory.

    Columns: case (1-based), case_id, label (if any case has one), status, the swept
    parameters, the fixed ones, then the outputs (in first-seen order; one named like a
    parameter gets the suffix ``_result``), then error (type: message).
    """
    records = [read_case(out_dir, c.case_id) for c in spec.cases]
    params = [p.name for p in job_parameters(spec.job)]
    ordered = list(spec.swept) + [p for p in params if p not in spec.swept]
    outputs: list[str] = []
    for rec in records:
        if rec and rec["status"] == "ok":
            outputs += [k for k in rec["outputs"] if k not in outputs]
    # an output named like an input (the perch's effective toe_off_time_s) gets a suffix
    out_col = {k: f"{k}_result" if k in params else k for k in outputs}
    has_label = any(c.label for c in spec.cases)
    columns = (["case", "case_id"] + (["label"] if has_label else []) + ["status"]
               + ordered + [out_col[k] for k in outputs] + ["error"])
    rows = []
    for case, rec in zip(spec.cases, records, strict=True):
        row: dict[str, Any] = {"case": case.index + 1, "case_id": case.case_id}
        if has_label:
            row["label"] = case.label
        row["status"] = rec["status"] if rec else "pending"
        row.update({k: case.params[k] for k in ordered})
        ok = rec is not None and rec["status"] == "ok"
        row.update({out_col[k]: (rec["outputs"].get(k) if ok else None) for k in outputs})
        err = rec.get("error") if rec else None
        row["error"] = f"{err['type']}: {err['message']}" if err else None
        rows.append(row)
    return columns, rows


def write_table(spec: SweepSpec, out_dir: str | Path) -> Path:
    """Write ``table.csv`` and ``table.json`` (atomically); returns the CSV path.

    spec: the sweep.
    out_dir: its output directory.
    """
    out = Path(out_dir)
    columns, rows = build_table(spec, out)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row[c]) for c in columns])
    _atomic_write(out / "table.csv", buf.getvalue())
    doc = {"job": spec.job, "description": spec.description, "columns": columns,
           "rows": [{c: (None if isinstance(row[c], float) and not math.isfinite(row[c])
                         else row[c]) for c in columns} for row in rows]}
    _atomic_write(out / "table.json", json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return out / "table.csv"
