"""One run of one job (perch, ground) for every caller alike, and its result directory."""

from .ground import (
    GroundJob,
    GroundOptions,
    GroundResult,
    ground_job,
    run_ground,
    simulation_options,
    simulation_windows,
)
from .inputs import ModelOptions
from .perch import (
    VALID_T_OVER_T,
    PerchJob,
    PerchOptions,
    perch_job,
    run_perch,
)
from .result_dir import LoadedResult, load_result, write_result
from .run import run_job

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
