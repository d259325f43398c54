"""What a local pool worker runs besides the cases: its initializer.

A spawned worker imports only this module and :mod:`.cases` (and what the cases need),
never the spec reader, the tables or the command line: starting a worker is mostly
importing, and the worker's start is on the sweep's clock.
"""

from __future__ import annotations

import os
import threading
import time


def exit_with_parent(parent_pid: int) -> None:
    """Pool worker initializer: leave when the driving process dies (a SIGKILL gives it no
    chance to shut the pool down, and an idle worker would wait on its queue forever)."""

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(0)

    threading.Thread(target=watch, name="avianid-parent-watch", daemon=True).start()


__all__ = ["exit_with_parent"]
