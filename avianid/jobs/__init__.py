"""One run of one job (perch, ground) for every caller alike, and its result directory."""

from .ground import (
    GroundResult,
    run_ground,
    simulation_options,
    simulation_windows,
)
from .perch import (
    VALID_T_OVER_T,
    run_perch,
)

__all__ = [
    "GroundResult",
    "run_ground",
    "run_perch",
    "simulation_options",
    "simulation_windows",
    "VALID_T_OVER_T",
]
