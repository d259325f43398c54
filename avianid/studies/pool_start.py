"""How a local process pool starts its workers: forked where that is safe, else spawned.

Used by the sweeps' local pool and by ``avianid reproduce``'s pool.
"""

from __future__ import annotations

import os
import sys

from ..errors import InputError


def pool_start_method() -> str:
    """How the local pool's workers start: ``"fork"`` where that is safe, else ``"spawn"``.

    A forked worker starts in milliseconds with this process's imports (and its remembered
    species, trials and motion checks); a spawned one starts a fresh interpreter and imports
    the toolkit and Pinocchio again, about 0.7 s on a 2-core machine, which is on the
    sweep's clock.  Fork is taken only on Linux and only while this process runs no other
    Python thread: a notebook kernel, a Dask client or a viewer runs threads that a fork
    would copy in whatever lock they hold, and macOS's system libraries are not fork-safe.
    The pool forks all its workers before it starts its own manager thread.
    ``AVIANID_POOL_START=spawn`` (or ``fork``) overrides the choice; fork is refused where
    the platform does not have it.
    """
    import multiprocessing
    import threading

    methods = multiprocessing.get_all_start_methods()
    asked = os.environ.get("AVIANID_POOL_START", "").strip().lower()
    if asked:
        if asked not in ("fork", "spawn") or asked not in methods:
            raise InputError(f"AVIANID_POOL_START={asked!r}: use 'spawn'"
                             + (" or 'fork'" if "fork" in methods else "")
                             + " (or unset it to let the toolkit choose)",
                             field="AVIANID_POOL_START", value=asked)
        return asked
    if sys.platform.startswith("linux") and "fork" in methods and threading.active_count() == 1:
        return "fork"
    return "spawn"


__all__ = ["pool_start_method"]
