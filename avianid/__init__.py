"""avianid: dynamics and stability of avian jumping take-off.

Implements and extends Parslew, Sivalingam & Crowther (2018), "A dynamics and stability
framework for avian jumping take-off", R. Soc. Open Sci. 5:181544.

The public API (what the CLI and the notebooks use) is re-exported here; figures and the
meshcat replay live in the leaf package :mod:`avianid.viz`.
"""

from .analytic import (
                       fig3_cases,
                       fig6_cases,
                       massless_leg_jump,
                       planar_tipping,
                       spring_leg_jump,
                       spring_stutter_case,
)
from .conventions import ALL_WING_JOINTS, LEG_JOINTS, G
from .dynamics.actuation import Actuation, PassiveJoint
from .dynamics.aero import WingAeroParams, aero_support_wrench, aero_wrench_world
from .dynamics.contact import STIFFNESS_PRESETS_N_PER_M, SpringDamperContact, contact_stiffness
from .dynamics.inverse import Reactions, support_reactions
from .errors import AvianidError, InputError, MorphologyError, SimulationError, UnknownNameError
from .jobs.force_plate import ForcePlateComparison, compare_force_plate, ground_loads, perch_loads
from .jobs.ground import GroundResult, run_ground, simulation_options, simulation_windows
from .jobs.perch import PerchResult, run_perch
from .jobs.result_dir import load_result
from .kinematics import (
                       DigitisingWarning,
                       JointMotion,
                       KinematicsFile,
                       KinematicsMetadata,
                       Trajectory,
                       absolute_to_relative,
                       anatomical_to_relative,
                       landmarks_to_angles,
                       read_kinematics,
                       read_landmarks,
                       read_mot,
                       relative_to_absolute,
                       relative_to_anatomical,
                       write_kinematics,
                       write_mot,
)
from .kinematics.force_plate_file import ForcePlateRecord, read_force_plate
from .kinematics.trials import Trial, bundled_trials, load_trial
from .kinematics.wing import WingKinematicsParams, wing_motion
from .model.bird import BirdModel, build_model, load_bird, load_urdf
from .model.morphology import Morphology, available_species, load_species
from .model.urdf import ModelVariant
from .simulate import SimulationResult, SimulationSettings, articulated_foot_joints, simulate
from .stability import (
                       StabilityMap,
                       StabilityWindows,
                       acceleration_angle,
                       center_of_pressure,
                       center_of_pressure_from_wrench,
                       cog_bounds,
                       cog_bounds_dimensionless,
                       stability_map,
                       stability_windows,
)
from .studies.joint_compliance import joint_compliance_experiment, pd_convergence_study
from .studies.modulation import deepen_tmt_drop, modulation_study, scale_tmt_rate, tmt_phases

__version__ = "0.1.0"

__all__ = [
    "__version__", "absolute_to_relative", "acceleration_angle", "Actuation", "aero_support_wrench",
    "aero_wrench_world", "ALL_WING_JOINTS", "anatomical_to_relative", "articulated_foot_joints",
    "available_species", "AvianidError", "BirdModel", "build_model", "bundled_trials", "center_of_pressure",
    "center_of_pressure_from_wrench", "cog_bounds", "cog_bounds_dimensionless", "contact_stiffness",
    "deepen_tmt_drop", "DigitisingWarning", "fig3_cases", "fig6_cases", "G", "GroundResult", "InputError",
    "joint_compliance_experiment", "JointMotion", "KinematicsFile", "KinematicsMetadata",
    "landmarks_to_angles", "LEG_JOINTS", "load_bird", "load_result", "load_species", "load_trial", "load_urdf",
    "massless_leg_jump", "ModelVariant", "modulation_study", "Morphology", "MorphologyError",
    "PassiveJoint", "pd_convergence_study", "PerchResult", "planar_tipping", "Reactions", "read_kinematics",
    "read_landmarks", "read_mot", "relative_to_absolute", "relative_to_anatomical", "run_ground",
    "run_perch", "scale_tmt_rate", "simulate", "simulation_options", "simulation_windows",
    "SimulationError", "SimulationResult", "SimulationSettings", "spring_leg_jump", "spring_stutter_case",
    "SpringDamperContact", "stability_map", "stability_windows", "StabilityMap", "StabilityWindows",
    "STIFFNESS_PRESETS_N_PER_M", "support_reactions", "tmt_phases", "Trajectory", "Trial",
    "UnknownNameError", "wing_motion", "WingAeroParams", "WingKinematicsParams", "write_kinematics",
    "write_mot"
]
# force plates (avianid.jobs.force_plate, avianid.kinematics.force_plate_file)
__all__ += ["compare_force_plate", "ForcePlateComparison", "ForcePlateRecord", "ground_loads",
            "perch_loads", "read_force_plate"]
