"""avianid: dynamics and stability of avian jumping take-off.

Implements and extends Parslew, Sivalingam & Crowther (2018), "A dynamics and stability
framework for avian jumping take-off", R. Soc. Open Sci. 5:181544.

The public API (what the CLI and the notebooks use) is re-exported here, lazily: a name's
module is imported on first use, so ``import avianid`` costs almost nothing and a command
loads only what it needs.  Figures and the meshcat replay live in the leaf package
:mod:`avianid.viz`.
"""

from __future__ import annotations

import sys
import types

from ._lazy import lazy_exports

__version__ = "0.1.0"

# public name -> the module (relative to this package) that defines it
_MODULES: dict[str, tuple[str, ...]] = {
    ".analytic": ("fig3_cases", "fig6_cases", "massless_leg_jump", "planar_tipping", "spring_leg_jump",
        "spring_stutter_case"),
    ".conventions": ("ALL_WING_JOINTS", "G", "LEG_JOINTS"),
    ".dynamics.actuation": ("Actuation", "PassiveJoint"),
    ".dynamics.aero": ("aero_support_wrench", "aero_wrench_world", "WingAeroParams"),
    ".dynamics.contact": ("contact_stiffness", "SpringDamperContact", "STIFFNESS_PRESETS_N_PER_M"),
    ".dynamics.inverse": ("Reactions", "support_reactions"),
    ".errors": ("AvianidError", "InputError", "MorphologyError", "SimulationError", "UnknownNameError"),
    ".jobs.force_plate": ("compare_force_plate", "ForcePlateComparison", "ground_loads", "perch_loads"),
    ".jobs.ground": ("GroundResult", "run_ground", "simulation_options", "simulation_windows"),
    ".jobs.perch": ("PerchResult", "run_perch"),
    ".jobs.result_dir": ("load_result",),
    ".kinematics": ("absolute_to_relative", "anatomical_to_relative", "DigitisingWarning", "JointMotion",
        "KinematicsFile", "KinematicsMetadata", "landmarks_to_angles", "read_kinematics", "read_landmarks",
        "read_mot", "relative_to_absolute", "relative_to_anatomical", "Trajectory", "write_kinematics",
        "write_mot"),
    ".kinematics.force_plate_file": ("ForcePlateRecord", "read_force_plate"),
    ".kinematics.trials": ("bundled_trials", "load_trial", "Trial"),
    ".kinematics.wing": ("wing_motion", "WingKinematicsParams"),
    ".model.bird": ("BirdModel", "build_model", "load_bird", "load_urdf"),
    ".model.morphology": ("available_species", "load_species", "Morphology"),
    ".model.urdf": ("ModelVariant",),
    ".simulate": ("articulated_foot_joints", "simulate", "SimulationResult", "SimulationSettings"),
    ".stability": ("acceleration_angle", "center_of_pressure", "center_of_pressure_from_wrench",
        "cog_bounds", "cog_bounds_dimensionless", "stability_map", "stability_windows", "StabilityMap",
        "StabilityWindows"),
    ".studies.joint_compliance": ("joint_compliance_experiment", "pd_convergence_study"),
    ".studies.modulation": ("deepen_tmt_drop", "modulation_study", "scale_tmt_rate", "tmt_phases"),
}
__all__ = sorted(["__version__", *(n for names in _MODULES.values() for n in names)], key=str.lower)

_EXPORTS, __getattr__, __dir__ = lazy_exports(__name__, _MODULES, globals(), __all__)


class _Package(types.ModuleType):
    """The import system binds a submodule to its package when it is imported; where a
    public name is also a submodule's name (``simulate``), the name keeps the function."""

    def __setattr__(self, name: str, value) -> None:
        if isinstance(value, types.ModuleType) and _EXPORTS.get(name) == f".{name}":
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
