"""One run of one job (perch, ground) for every caller alike, and its result directory.

The names are re-exported lazily (as :mod:`avianid`'s): a name's module is imported on
first use, so a sweep worker loads only the modules its cases run.
"""

from __future__ import annotations

import importlib

# public name -> the module (relative to this package) that defines it
_MODULES: dict[str, tuple[str, ...]] = {
    ".ground": ("GroundJob", "GroundOptions", "GroundResult", "ground_job", "run_ground",
        "simulation_options", "simulation_windows"),
    ".inputs": ("ModelOptions",),
    ".perch": ("VALID_T_OVER_T", "PerchJob", "PerchOptions", "perch_job", "run_perch"),
    ".result_dir": ("LoadedResult", "load_result", "write_result"),
    ".run": ("run_job",),
}
_EXPORTS = {name: module for module, names in _MODULES.items() for name in names}

__all__ = [
    "GroundJob",
    "GroundOptions",
    "GroundResult",
    "ground_job",
    "LoadedResult",
    "load_result",
    "ModelOptions",
    "PerchJob",
    "PerchOptions",
    "perch_job",
    "run_ground",
    "run_job",
    "run_perch",
    "simulation_options",
    "simulation_windows",
    "VALID_T_OVER_T",
    "write_result",
]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
