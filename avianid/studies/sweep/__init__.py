"""Parameter sweeps: a grid or list of cases over the perch or ground job, run locally or on Dask.

parameters: the table of sweepable keys.  spec: TOML specs, cases and their ids.  cases: one
case through the job layer.  files: case records, the lock and the tables of an output
directory.  memo: the species and trials a process's cases share.  runner: the back ends
and resume.  worker: what a pool worker runs.  throughput: the benchmark sweep.  cli: the
``avianid sweep`` command.

The names are re-exported lazily (as :mod:`avianid`'s), so a pool worker, which imports
this package to reach :mod:`.cases`, does not load the spec reader, the tables or the CLI.
"""

from __future__ import annotations

from ..._lazy import lazy_exports

# public name -> the module (relative to this package) that defines it
_MODULES: dict[str, tuple[str, ...]] = {
    "..._paths": ("KINEMATICS_DIR", "SWEEPS_DIR"),
    "...kinematics.synthetic": ("SYNTHETIC", "SYNTHETIC_TOE_OFF_S", "synthetic_motion"),
    ".cases": ("CASE_FORMAT", "JOBS", "ground_case_result", "ground_options",
               "perch_case_result", "run_case", "run_ground_case", "run_perch_case"),
    ".cli": ("add_arguments", "main", "main_sweep", "parameters_text", "run_from_args"),
    ".files": ("build_table", "read_case", "write_table"),
    # _resolve_hook: the modulation tests check the hooks resolve
    ".parameters": ("JOB_NAMES", "PARAMETERS", "Parameter", "available_kinematics",
                    "job_parameters", "_resolve_hook"),
    ".runner": ("SweepReport", "default_out_dir", "run_sweep"),
    ".spec": ("SweepCase", "SweepSpec", "bundled_specs", "canonical_json", "case_id",
              "load_spec", "spec_from_dict"),
    ".throughput": ("bench_spec", "bench_sweep"),
}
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

_EXPORTS, __getattr__, __dir__ = lazy_exports(__name__, _MODULES, globals(), __all__)
