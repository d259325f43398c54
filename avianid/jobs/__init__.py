"""One run of one job (perch, ground) for every caller alike, and its result directory.

The names are re-exported lazily (as :mod:`avianid`'s): a name's module is imported on
first use, so a sweep worker loads only the modules its cases run.
"""

from __future__ import annotations

from .._lazy import lazy_exports

# public name -> the module (relative to this package) that defines it
_MODULES: dict[str, tuple[str, ...]] = {
    ".ground": ("GroundJob", "GroundOptions", "GroundResult", "ground_job", "run_ground",
        "simulation_options", "simulation_windows"),
    ".inputs": ("ModelOptions",),
    ".perch": ("VALID_T_OVER_T", "PerchJob", "PerchOptions", "perch_job", "run_perch"),
    ".result_dir": ("LoadedResult", "load_result", "write_result"),
    ".run": ("run_job",),
}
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

_EXPORTS, __getattr__, __dir__ = lazy_exports(__name__, _MODULES, globals(), __all__)
