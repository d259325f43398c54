"""Parameter sweeps: a grid or list of cases over the perch or ground job, run locally or on Dask.

parameters: the table of sweepable keys.  spec: TOML specs, cases and their ids.  cases: one
case through the job layer.  files: case records, the lock and the tables of an output
directory.  runner: the back ends and resume.  throughput: the benchmark sweep.  cli: the
``avianid sweep`` command.
"""

from ..._paths import KINEMATICS_DIR, SWEEPS_DIR
from ...kinematics.synthetic import SYNTHETIC, SYNTHETIC_TOE_OFF_S, synthetic_motion
from .cases import (
    CASE_FORMAT,
    JOBS,
    ground_case_result,
    ground_options,
    perch_case_result,
    run_case,
    run_ground_case,
    run_perch_case,
)
from .cli import add_arguments, main, main_sweep, parameters_text, run_from_args
from .files import build_table, read_case, write_table
from .parameters import (
    JOB_NAMES,
    PARAMETERS,
    Parameter,
    available_kinematics,
    job_parameters,
)
from .parameters import _resolve_hook as _resolve_hook  # the modulation tests check the hooks resolve
from .runner import SweepReport, default_out_dir, run_sweep
from .spec import (
    SweepCase,
    SweepSpec,
    bundled_specs,
    canonical_json,
    case_id,
    load_spec,
    spec_from_dict,
)
from .throughput import bench_spec, bench_sweep

__all__ = [
    "add_arguments",
    "available_kinematics",
    "bench_spec",
    "bench_sweep",
    "build_table",
    "bundled_specs",
    "canonical_json",
    "CASE_FORMAT",
    "case_id",
    "default_out_dir",
    "ground_case_result",
    "ground_options",
    "JOB_NAMES",
    "job_parameters",
    "JOBS",
    "KINEMATICS_DIR",
    "load_spec",
    "main",
    "main_sweep",
    "Parameter",
    "PARAMETERS",
    "parameters_text",
    "perch_case_result",
    "read_case",
    "run_case",
    "run_from_args",
    "run_ground_case",
    "run_perch_case",
    "run_sweep",
    "spec_from_dict",
    "SweepCase",
    "SweepReport",
    "SweepSpec",
    "SWEEPS_DIR",
    "SYNTHETIC",
    "SYNTHETIC_TOE_OFF_S",
    "synthetic_motion",
    "write_table",
]
