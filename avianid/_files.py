"""The one place where a user's file is opened.

Every reader (kinematics, landmarks, .mot, species and sweep TOML, a result's ``run.json``)
goes through :func:`read_text`, so a directory, a FIFO, a symlink loop, an unreadable,
oversized, binary, UTF-16 or Latin-1 file gives one :class:`avianid.errors.InputError` naming
the file and saying what to do, instead of a traceback or a hang.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import InputError

#: Largest text file read [bytes]: far above any kinematics, landmark or species file.
MAX_TEXT_BYTES = 64 * 1024 * 1024

_UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")
_UTF8_BOM = b"\xef\xbb\xbf"


def _os_error(err: OSError, source: str, what: str) -> InputError:
    if err.errno == errno.ENOENT:
        return InputError(f"{what} not found", source=source)
    if err.errno == errno.ELOOP:
        return InputError("is a symlink loop; point it at a real file", source=source)
    if err.errno in (errno.EACCES, errno.EPERM):
        return InputError("cannot be read (permission denied); check its permissions",
                          source=source)
    if err.errno == errno.EISDIR:
        return InputError(f"is a directory; give the path of a {what}", source=source)
    if err.errno == errno.ENAMETOOLONG:
        return InputError("the path is too long", source=source)
    return InputError(f"cannot be read ({err.strerror or err})", source=source)


def umask() -> int:
    """The process's file-creation mask (read without changing it for good)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def replaced_file(path: str | Path) -> Iterator[Path]:
    """Write a file all or nothing: yields a temporary path beside ``path``, with the
    permissions an ordinary new file gets (0666 minus the umask, where mkstemp's would be
    0600: outputs are for sharing); when the block ends it replaces ``path`` in one step,
    or on any error (KeyboardInterrupt included) it is removed and ``path`` left as it was."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.absolute().parent)
    try:
        os.fchmod(fd, 0o666 & ~umask())
        os.close(fd)
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def path_exists(path: str | Path) -> bool:
    """Whether anything is at ``path`` (False for a path the OS cannot even look up)."""
    try:
        return os.path.lexists(path)
    except (OSError, ValueError):
        return False


def check_output(path: str | Path, option: str, *, directory: bool, inputs=(),
                 protected=()) -> Path:
    """Refuse, before any work, an output path that cannot be written: under a regular
    file, a directory given for a file (or a file for a directory), or in a missing or
    read-only folder (a file's folder must exist; a directory's parents are created); or
    one that would destroy an input (``inputs``: the paths the command reads): the same
    file, or for a directory (replaced whole) one holding an input; or one of the files
    ``protected`` (a result directory's own files, which the command reads), or a directory
    holding one."""
    p = Path(path)
    source = str(path)
    out = os.path.realpath(p)
    for given in inputs:
        if given is None or not path_exists(Path(given)):
            continue
        inp = os.path.realpath(given)
        if inp == out or (directory and Path(inp).is_relative_to(out)):
            what = "is the input" if inp == out else f"holds the input {given}"
            raise InputError(f"{what}: writing there would destroy it; choose another path",
                             source=source, field=option)
    for given in protected:
        inp = os.path.realpath(given)
        if inp == out or (directory and Path(inp).is_relative_to(out)):
            # e.g. a result's own table, which the command reads
            raise InputError(f"{'is' if inp == out else 'holds'} {given}, a file of the result "
                             "read: writing there would destroy it; choose another path",
                             source=source, field=option)
    if path_exists(p):
        if directory and not p.is_dir():
            raise InputError("exists and is not a directory; give a directory path",
                             source=source, field=option)
        if not directory and p.is_dir():
            raise InputError("is a directory; give a file path", source=source, field=option)
    parent = p.absolute().parent
    if not directory and not parent.is_dir():
        raise InputError(f"its folder {parent} does not exist; create it first",
                         source=source, field=option)
    up = parent
    while not path_exists(up):
        up = up.parent
    if not up.is_dir():
        raise InputError(f"{up} is a file, not a folder; choose another path",
                         source=source, field=option)
    if not os.access(up, os.W_OK | os.X_OK):
        raise InputError(f"{up} is not writable; choose another path", source=source,
                         field=option)
    return p


def read_bytes(path: str | Path, *, what: str = "file",
               max_bytes: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of a regular, readable file of at most ``max_bytes``.

    path: the user's path (named in every error).
    what: what the file should be ("kinematics file", "species TOML"), for the messages.
    """
    source = str(path)
    try:
        st = os.stat(path)
    except (OSError, ValueError) as err:
        if isinstance(err, ValueError):  # an embedded NUL in the path
            raise InputError("is not a valid path", source=source) from None
        raise _os_error(err, source, what) from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"is a directory; give the path of a {what}", source=source)
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"is not a regular file (a device, FIFO or socket); give a {what}",
                         source=source)
    if st.st_size > max_bytes:
        raise InputError(f"is {st.st_size / 2**20:.0f} MiB, more than the "
                         f"{max_bytes / 2**20:.0f} MiB a {what} may have", source=source)
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as err:
        raise _os_error(err, source, what) from None
    if len(data) > max_bytes:
        raise InputError(f"is larger than the {max_bytes / 2**20:.0f} MiB a {what} may have",
                         source=source)
    return data


def decode_text(data: bytes, source: str) -> str:
    """UTF-8 text (with or without a BOM), CRLF and CR line ends turned into LF."""
    if data.startswith(_UTF16_BOMS):
        raise InputError("is UTF-16 text; save it as UTF-8", source=source)
    if b"\x00" in data:
        raise InputError("is binary (it contains NUL bytes), not a text file; "
                         "save it as UTF-8 text", source=source)
    if data.startswith(_UTF8_BOM):
        data = data[len(_UTF8_BOM):]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"is not UTF-8 text (byte {err.start + 1} is invalid; Latin-1 or "
                         "another encoding?); save it as UTF-8", source=source) from None
    return text.replace("\r\n", "\n").replace("\r", "\n")


def read_text(path: str | Path, *, what: str = "file", max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The text of a user file: regular, readable, at most ``max_bytes``, UTF-8 with or
    without BOM, any line ends (returned with LF).  Anything else: one InputError naming
    the file."""
    return decode_text(read_bytes(path, what=what, max_bytes=max_bytes), str(path))
