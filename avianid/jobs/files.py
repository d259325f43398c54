"""Result files: atomic (staged) output directories, CSV columns and JSON, written and read.

A job writes into a fresh staging directory beside the target; only when every file is
written are they moved into the target directory.  A failure part-way leaves the target
as it was (no half-written results).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InputError


@contextlib.contextmanager
def staged_output(out_dir: str | Path):
    """Yield a staging directory; on success move its files into ``out_dir``."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a directory", source=str(out))
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-", dir=out.parent))
    try:
        yield stage
        out.mkdir(parents=True, exist_ok=True)
        for item in sorted(stage.rglob("*")):
            if item.is_file():
                dest = out / item.relative_to(stage)
                dest.parent.mkdir(parents=True, exist_ok=True)
                os.replace(item, dest)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def write_csv(path: str | Path, columns: dict[str, np.ndarray], *, header_lines=(),
              precision: int = 9) -> Path:
    """Write equal-length columns as CSV with optional '# ' comment lines first."""
    path = Path(path)
    names = list(columns)
    arrays = [np.asarray(columns[n], dtype=float).ravel() for n in names]
    n = {a.shape[0] for a in arrays}
    if len(n) != 1:
        raise InputError(f"columns have different lengths {sorted(n)}", source=str(path))
    data = np.column_stack(arrays) if arrays else np.empty((0, 0))
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        for line in header_lines:
            fh.write(f"# {line}\n")
        fh.write(",".join(names) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt=f"%.{precision}g")
    return path


def jsonable(obj):
    """Numpy arrays/scalars to lists/floats; NaN and inf to None (JSON has neither)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if hasattr(obj, "tolist"):
        return jsonable(obj.tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps(obj) -> str:
    """``obj`` as indented JSON (through :func:`jsonable`)."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)


def write_json(path: str | Path, obj) -> Path:
    """Write ``obj`` as JSON (:func:`dumps`) to ``path``."""
    path = Path(path)
    path.write_text(dumps(obj) + "\n", encoding="utf-8")
    return path


def read_csv_columns(path: str | Path) -> dict[str, np.ndarray]:
    """Read a CSV written by :func:`write_csv` back into columns ('# ' lines skipped)."""
    path = Path(path)
    with open(path, encoding="utf-8") as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    if not lines:
        raise InputError("empty file", source=str(path))
    names = lines[0].strip().split(",")
    try:
        data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    except ValueError as err:
        raise InputError(f"not a numeric table: {err}", source=str(path)) from err
    if data.shape[1] != len(names):
        raise InputError(f"{data.shape[1]} values per row, {len(names)} names", source=str(path))
    return {n: data[:, i] for i, n in enumerate(names)}
