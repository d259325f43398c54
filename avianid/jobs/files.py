"""Result files: atomic output directories, CSV columns and JSON, written and read.

An output directory (``--out``) is replaced whole and atomically:

* the run takes an advisory lock (``fcntl.flock``) on ``.NAME.avianid-lock`` beside the
  target ``NAME``; a second run into the same directory fails at once with one line (it
  does not wait).  The OS drops the lock when the process dies, however it dies;
* under the lock it first clears what a dead run left: staging folders are deleted, and a
  backup (the old directory, set aside during a swap) is renamed back when the target is
  missing, or deleted when the target is the complete new result;
* the result is built in ``.NAME.staging-PID-XXXX`` in the same parent folder, the
  completion marker ``.avianid-complete`` (the job, the format version, the file list) is
  written last, then the staging folder and ``NAME`` are exchanged in one atomic step
  (Linux ``renameat2(RENAME_EXCHANGE)``) and the old directory, now at the staging path, is
  deleted.  Nothing is merged: the old directory's files do not survive beside the new ones;
* an existing directory that is neither empty nor a complete avianid result (no marker) is
  refused unless ``force``.

Killed at any moment, the target is the old directory or the complete new one; the next run
into it removes the staging folders (a dead run's old directory among them).  Where the
file system cannot exchange two directories, two renames do it (``NAME`` to
``.NAME.backup-PID``, then the staging folder to ``NAME``): killed between them the target is
missing with the old one intact under the backup name, which the next run renames back.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .._files import umask
from ..errors import InputError

COMPLETE_MARKER = ".avianid-complete"
"""The file written last into a result directory; without it the directory is not a result."""
RESULT_FORMAT = "avianid-result"
RESULT_FORMAT_VERSION = 1
_PAUSE_ENV = "AVIANID_TEST_PAUSE_AT"


def _test_pause(point: str) -> None:
    """Test hook: with ``AVIANID_TEST_PAUSE_AT=point[,point...]`` say so on stderr and sleep,
    so that a test can kill the process at exactly this point of writing an output."""
    if point in os.environ.get(_PAUSE_ENV, "").split(","):
        print(f"AVIANID_TEST_PAUSED {point}", file=sys.stderr, flush=True)
        time.sleep(600)


def read_marker(result_dir: str | Path) -> dict | None:
    """The completion marker of ``result_dir`` (a dict with ``format``, ``version``, ``job``,
    ``files``), or None when the directory is not a complete avianid result."""
    try:
        doc = json.loads((Path(result_dir) / COMPLETE_MARKER).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not isinstance(doc, dict) or doc.get("format") != RESULT_FORMAT:
        return None
    return doc


def _target(out_dir: str | Path) -> Path:
    out = Path(os.path.abspath(out_dir))
    if out.name in ("", ".", ".."):
        raise InputError("not a directory name to write into; give a new or result directory",
                         source=str(out_dir))
    return out


def _side(out: Path, kind: str) -> re.Pattern:
    return re.compile(rf"\.{re.escape(out.name)}\.{kind}-(\d+)(-[A-Za-z0-9_]+)?")


def check_output(out_dir: str | Path, *, force: bool = False) -> Path:
    """Refuse, before any work, an ``--out`` that cannot be written or must not be replaced,
    or that another run is writing now (:func:`staged_output` checks again, under the lock).

    out_dir: the output directory.
    force: replace an existing directory that is not an avianid result.
    Returns the absolute target.  Raises :class:`avianid.errors.InputError` with one line.
    """
    out = _check_target(out_dir, force)
    if _lock_held(out):
        raise InputError(_BUSY, source=str(out_dir))
    return out


def interrupted_backup(out_dir: str | Path) -> Path | None:
    """The old directory a dead run set aside while swapping ``out_dir`` (then missing), or
    None.  The next run that writes ``out_dir`` renames it back."""
    out = _target(out_dir)
    if out.exists() or not out.parent.is_dir():
        return None
    backup = _side(out, "backup")
    return next((p for p in sorted(out.parent.iterdir()) if backup.fullmatch(p.name)), None)


def _check_target(out_dir: str | Path, force: bool) -> Path:
    out = _target(out_dir)
    src = str(out_dir)
    if out.is_symlink():
        raise InputError(f"is a symbolic link (to {os.readlink(out)}); give the directory "
                         "itself or a new one as --out", source=src)
    for parent in reversed(out.parents):
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{parent} is a file, not a folder; choose another --out",
                             source=src)
    if not out.exists():
        return out
    if not out.is_dir():
        raise InputError("exists and is not a directory; remove it or choose another --out",
                         source=src)
    if read_marker(out) is None and not force:
        try:
            empty = not any(out.iterdir())
        except OSError as err:
            raise InputError(f"cannot read it ({err.strerror}); choose another --out",
                             source=src) from err
        if not empty:
            raise InputError(f"exists and is not an avianid result (no {COMPLETE_MARKER}); "
                             "the new result would replace it whole: remove it, choose another "
                             "--out, or pass --force", source=src)
    return out


def _lock_path(out: Path) -> Path:
    return out.parent / f".{out.name}.avianid-lock"


_BUSY = "another avianid run is writing this directory; wait for it to finish or choose another --out"


_LOCK_TRIES = 20


def _lock_held(out: Path) -> bool:
    """Whether a live run holds the lock of ``out`` now (a probe; creates no file)."""
    import fcntl

    try:
        fh = open(_lock_path(out))  # noqa: SIM115 - closed below
    except OSError:
        return False  # no lock file: no run is writing
    with fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
    return False


@contextlib.contextmanager
def _locked(out: Path):
    """Hold the exclusive lock of target ``out``; fail at once when another run holds it."""
    import fcntl

    lock = _lock_path(out)
    while True:
        try:
            fh = open(lock, "a")  # noqa: SIM115 - held until the swap is done
        except OSError as err:
            raise InputError(f"cannot write in {out.parent} ({err.strerror}); choose another "
                             "--out", source=str(out)) from err
        for attempt in range(_LOCK_TRIES):
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError as err:
                if attempt == _LOCK_TRIES - 1:
                    fh.close()
                    raise InputError(_BUSY, source=str(out)) from err
                time.sleep(0.05)  # a probe (:func:`check_output`) holds it for microseconds
        # the holder before us may have deleted the lock file after we opened it
        with contextlib.suppress(OSError):
            if os.stat(lock).st_ino == os.fstat(fh.fileno()).st_ino:
                break
        fh.close()
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)
        fh.close()


def _recover(out: Path) -> None:
    """Clear what dead runs left beside ``out`` (call with the lock held: no live run
    writes it, so every staging or backup folder of ``out`` is a dead run's)."""
    staging, backup = _side(out, "staging"), _side(out, "backup")
    for item in sorted(out.parent.iterdir()):
        if staging.fullmatch(item.name):
            shutil.rmtree(item, ignore_errors=True)
        elif backup.fullmatch(item.name):
            if not out.exists() and not out.is_symlink():
                os.rename(item, out)  # killed between the two renames: the old one back
            elif read_marker(out) is not None:
                shutil.rmtree(item, ignore_errors=True)  # killed after the swap


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directories in one atomic step (Linux renameat2 RENAME_EXCHANGE); False
    where the platform or file system cannot, and nothing was changed."""
    global _RENAMEAT2
    if _RENAMEAT2 is None:
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            fn = libc.renameat2
            fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
            fn.restype = ctypes.c_int
            _RENAMEAT2 = fn
        except (OSError, AttributeError):
            _RENAMEAT2 = False
    if _RENAMEAT2 is False:
        return False
    at_fdcwd, rename_exchange = -100, 2
    if _RENAMEAT2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


_RENAMEAT2 = None  # the C function once looked up; False where it does not exist


def _swap_in(stage: Path, out: Path) -> None:
    if not out.exists():
        os.rename(stage, out)
        return
    _test_pause("swap")
    if _exchange(stage, out):
        # one step: ``out`` is the new directory at every instant after it, the old one
        # now sits at the staging path (removed next, or as a dead run's staging)
        _test_pause("swapped")
        shutil.rmtree(stage, ignore_errors=True)
        return
    # no atomic exchange here: two renames, the old directory kept under a backup name
    backup = out.parent / f".{out.name}.backup-{os.getpid()}"
    os.rename(out, backup)
    try:
        os.rename(stage, out)
    except BaseException:
        os.rename(backup, out)
        raise
    _test_pause("swapped")
    shutil.rmtree(backup, ignore_errors=True)


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def staged_output(out_dir: str | Path, *, job: str = "output", force: bool = False):
    """Yield an empty staging directory; on success it replaces ``out_dir`` whole.

    out_dir: the output directory (see the module docstring for the guarantees).
    job: the job's name, recorded in the completion marker (``perch``, ``reproduce``, ...).
    force: replace an existing directory that is not an avianid result.
    On any exception the staging directory is deleted and ``out_dir`` is untouched.
    """
    out = _check_target(out_dir, force)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot create {out.parent} ({err.strerror}); choose another --out",
                         source=str(out_dir)) from err
    with _locked(out):
        _recover(out)
        _check_target(out_dir, force)  # again: it may have changed while we computed
        stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-{os.getpid()}-",
                                      dir=out.parent))
        try:
            os.chmod(stage, 0o777 & ~umask())  # mkdtemp's 0700 would become the result's
            yield stage
            _test_pause("staged")
            files = sorted(str(p.relative_to(stage)) for p in stage.rglob("*") if p.is_file())
            marker = {"format": RESULT_FORMAT, "version": RESULT_FORMAT_VERSION, "job": job,
                      "files": files}
            with open(stage / COMPLETE_MARKER, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(json.dumps(marker, indent=1) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            _test_pause("marked")
            try:
                _swap_in(stage, out)
            except OSError as err:
                if err.errno in (errno.ENOTEMPTY, errno.EEXIST):
                    raise InputError("appeared while the result was being written; run "
                                     "again", source=str(out_dir)) from err
                raise InputError(f"cannot replace it ({err.strerror})",
                                 source=str(out_dir)) from err
            _fsync_dir(out.parent)
        finally:
            shutil.rmtree(stage, ignore_errors=True)


CSV_SIGNIFICANT_DIGITS = 12
"""Significant digits of the CSV tables (timeseries.csv, reproduce's csv/): enough that
positions differentiated twice at the 0.1 ms output step stay clean (9 left ~1 % of m g of
noise in m y'' from com_y_m in free flight)."""


def write_csv(path: str | Path, columns: dict[str, np.ndarray], *, header_lines=(),
              precision: int = CSV_SIGNIFICANT_DIGITS) -> Path:
    """Write equal-length columns as CSV with optional '# ' comment lines first
    (``precision`` significant digits)."""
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
