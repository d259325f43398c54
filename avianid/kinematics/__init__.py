"""Joint kinematics: trajectories, angle conventions, splines, landmarks, wing motion, files and trials."""

from .angles import (
    ABSOLUTE_SEGMENTS,
    DEFAULT_LIMITS,
    absolute_to_relative,
    anatomical_to_relative,
    check_limits,
    relative_to_absolute,
    relative_to_anatomical,
)
from .csv_file import (
    KinematicsFile,
    KinematicsMetadata,
    read_kinematics,
    write_kinematics,
)
from .landmark_files import read_landmarks
from .landmarks import (
    LANDMARK_NAMES,
    DigitisingWarning,
    Landmarks,
    landmarks_to_angles,
    segment_lengths,
)
from .mot import read_mot, write_mot
from .trajectory import JointMotion, Trajectory
from .trials import (
    Trial,
    bundled_trials,
    load_trial,
)
from .wing import (
    WingKinematicsParams,
    wing_motion,
    wing_pose,
)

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
