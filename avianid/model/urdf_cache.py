"""Generated URDFs, cached: the XML of one (morphology, variant) is built once.

Building it needs yourdfpy, and importing yourdfpy (trimesh, networkx, scipy under it)
costs about half a second, more than a perch job's whole computation; so
:func:`avianid.model.bird.load_bird` takes the XML from here and yourdfpy is imported
only when a model is really generated.

What is cached: the URDF XML text (never the Pinocchio model: its ``Data`` is mutable
and a caller's own).  Where: in memory (the last :data:`MEMORY_ENTRIES` of this
process) and on disk, one file ``<cache dir>/urdf/<key>.urdf`` per model, written
atomically (a temporary file renamed into place); at most :data:`DISK_ENTRIES` files are
kept, the least recently used removed first.  The cache directory is
``$AVIANID_CACHE_DIR``, else ``$XDG_CACHE_HOME/avianid``, else ``~/.cache/avianid``;
``AVIANID_CACHE_DIR=off`` keeps the cache in memory only.

The key is the SHA-256 of everything the XML depends on: the morphology's compared
fields (not its ``sources`` or ``path``), the variant, the source text of the modules
that write the XML (:mod:`.urdf`, :mod:`.morphology`, :mod:`avianid.conventions`) and the
installed yourdfpy and lxml (their location, size and modification time), so editing a
species, the generator or upgrading a dependency misses the old entries instead of
reading them.  The toy jumper of fig. 6 (:func:`avianid.model.toy_jumper.toy_jumper_urdf_string`)
is kept the same way, under a key of its parameters and its generator's source.  A file
that is unreadable or not a complete URDF is rebuilt; a cache that
cannot be written is skipped (the model is still built, only not kept).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.util
import json
import os
import tempfile
from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path

from .morphology import Morphology
from .urdf import ModelVariant

MEMORY_ENTRIES = 64
DISK_ENTRIES = 512
CACHE_ENV = "AVIANID_CACHE_DIR"

_memory: OrderedDict[str, str] = OrderedDict()
_generator_stamp: str | None = None


def cache_dir() -> Path | None:
    """The on-disk cache directory (None: disabled with ``AVIANID_CACHE_DIR=off``)."""
    env = os.environ.get(CACHE_ENV)
    if env is not None:
        return None if env.strip().lower() in ("off", "") else Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "avianid"


def generator_stamp() -> str:
    """The SHA-256 (hex) of the URDF writers' identity that every key includes: the source
    of the modules that write the XML and the installed yourdfpy and lxml."""
    global _generator_stamp
    if _generator_stamp is None:
        from .. import conventions
        from . import morphology, urdf

        h = hashlib.sha256()
        for mod in (urdf, morphology, conventions):
            h.update(Path(mod.__file__).read_bytes())
        for dep in ("yourdfpy", "lxml"):
            spec = importlib.util.find_spec(dep)
            origin = getattr(spec, "origin", None)
            st = os.stat(origin) if origin else None
            h.update(repr((dep, origin, st and st.st_size, st and st.st_mtime_ns)).encode())
        _generator_stamp = h.hexdigest()
    return _generator_stamp


def cache_key(morph: Morphology, variant: ModelVariant) -> str:
    """SHA-256 (hex) of the morphology, the variant and the generator's identity."""
    fields = {f.name: getattr(morph, f.name) for f in dataclasses.fields(morph) if f.compare}
    return content_key({"morphology": fields, "variant": dataclasses.asdict(variant)})


def content_key(inputs: dict) -> str:
    """SHA-256 (hex) of ``inputs`` (JSON, keys sorted, other values by repr) and the URDF
    writers' identity (:func:`generator_stamp`): the key of a URDF built from them."""
    text = json.dumps({**inputs, "generator": generator_stamp()}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def _complete(text: str) -> bool:
    return text.startswith("<?xml") and text.rstrip().endswith("</robot>")


def _read(path: Path) -> str | None:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    if not _complete(text):
        return None
    try:
        os.utime(path)  # most recently used
    except OSError:
        pass
    return text


def _write(directory: Path, path: Path, text: str) -> None:
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-", suffix=".urdf")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        _prune(directory)
    except OSError:
        pass  # a cache that cannot be written only costs the next run the build


def _prune(directory: Path) -> None:
    entries = []
    for e in os.scandir(directory):
        if e.name.endswith(".urdf") and not e.name.startswith("."):
            try:
                entries.append((e.stat().st_mtime_ns, e.path))
            except OSError:
                pass
    entries.sort()
    for _, p in entries[:max(0, len(entries) - DISK_ENTRIES)]:
        Path(p).unlink(missing_ok=True)


def cached_urdf_string(morph: Morphology, variant: ModelVariant | None = None) -> str:
    """:func:`avianid.model.urdf.urdf_string` of (morph, variant), from the cache when it
    holds it (byte-identical: the cache stores that function's output)."""
    variant = ModelVariant() if variant is None else variant

    def build() -> str:
        from .urdf import urdf_string

        return urdf_string(morph, variant)

    return cached_text(cache_key(morph, variant), build)


def cached_text(key: str, build: Callable[[], str]) -> str:
    """The URDF text stored under ``key`` (a SHA-256 hex of everything the text depends
    on), from memory, else from the disk cache, else ``build()`` (then stored in both)."""
    text = _memory.get(key)
    if text is not None:
        _memory.move_to_end(key)
        return text
    directory = cache_dir()
    path = directory / "urdf" / f"{key}.urdf" if directory is not None else None
    text = _read(path) if path is not None else None
    if text is None:
        text = build()
        if path is not None:
            _write(path.parent, path, text)
    _memory[key] = text
    while len(_memory) > MEMORY_ENTRIES:
        _memory.popitem(last=False)
    return text


def clear_memory() -> None:
    """Forget the in-memory entries (the disk cache stays)."""
    _memory.clear()
