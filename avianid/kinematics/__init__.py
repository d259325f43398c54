"""Joint kinematics: trajectories, angle conventions, splines, landmarks, wing motion, files and trials.

The names are re-exported lazily (as :mod:`avianid`'s): a name's module is imported on
first use, so a sweep worker loads only the modules its cases run.
"""

from __future__ import annotations

from .._lazy import lazy_exports

# public name -> the module (relative to this package) that defines it
_MODULES: dict[str, tuple[str, ...]] = {
    ".angles": ("ABSOLUTE_SEGMENTS", "DEFAULT_LIMITS", "absolute_to_relative",
        "anatomical_to_relative", "check_limits", "relative_to_absolute",
        "relative_to_anatomical"),
    ".csv_file": ("KinematicsFile", "KinematicsMetadata", "read_kinematics", "write_kinematics"),
    ".landmark_files": ("read_landmarks",),
    ".landmarks": ("LANDMARK_NAMES", "DigitisingWarning", "Landmarks", "landmarks_to_angles",
        "segment_lengths"),
    ".mot": ("read_mot", "write_mot"),
    ".trajectory": ("JointMotion", "Trajectory"),
    ".trials": ("Trial", "bundled_trials", "load_trial"),
    ".wing": ("WingKinematicsParams", "wing_motion", "wing_pose"),
}
__all__ = [
    "ABSOLUTE_SEGMENTS",
    "absolute_to_relative",
    "anatomical_to_relative",
    "bundled_trials",
    "check_limits",
    "DEFAULT_LIMITS",
    "DigitisingWarning",
    "JointMotion",
    "KinematicsFile",
    "KinematicsMetadata",
    "LANDMARK_NAMES",
    "Landmarks",
    "landmarks_to_angles",
    "load_trial",
    "read_kinematics",
    "read_landmarks",
    "read_mot",
    "relative_to_absolute",
    "relative_to_anatomical",
    "segment_lengths",
    "Trajectory",
    "Trial",
    "wing_motion",
    "wing_pose",
    "WingKinematicsParams",
    "write_kinematics",
    "write_mot",
]

_EXPORTS, __getattr__, __dir__ = lazy_exports(__name__, _MODULES, globals(), __all__)
