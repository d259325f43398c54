"""Viewers for avianid results: the meshcat replay (live on 127.0.0.1, or static HTML).

A leaf package: nothing else in avianid imports it.  Importing it has no side effects;
the submodules (and meshcat) load on first use of a name::

    from avianid.viz import replay_from_reactions, write_static_html, LiveViewer
"""

from __future__ import annotations

import importlib

# ".jobs.replay" is relative to this package's parent: avianid.jobs.replay (a job output)
_EXPORTS = {
    "ReplayData": ".jobs.replay",
    "replay_from_reactions": ".jobs.replay",
    "replay_from_simulation": ".jobs.replay",
    "replay_columns": ".jobs.replay",
    "replay_from_columns": ".jobs.replay",
    "ReplayStyle": "scene",
    "draw_replay": "scene",
    "static_html": "scene",
    "write_static_html": "scene",
    "LiveViewer": "server",
    "plot_joint_compliance": "compliance",
    "plot_force_plate": "force_plate_figure",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'avianid.viz' has no attribute '{name}'")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
