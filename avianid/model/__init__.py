"""Bird models: morphology (species TOML), URDF generation and the Pinocchio models built from them.

The names are re-exported lazily (as :mod:`avianid`'s): a name's module is imported on
first use, so a sweep worker loads only the modules its cases run.
"""

from __future__ import annotations

from .._lazy import lazy_exports

# public name -> the module (relative to this package) that defines it
_MODULES: dict[str, tuple[str, ...]] = {
    ".bird": ("BirdModel", "build_model", "load_bird", "load_urdf"),
    ".morphology": ("available_species", "load_species", "morphology_from_toml"),
    ".toy_jumper": ("TOY_JOINTS", "ToyJumper", "ToyJumperMotion", "analytic_cop_x",
        "analytic_tipping_time", "figure_6_motion", "toy_jumper_urdf", "toy_jumper_urdf_string"),
    ".urdf": ("ARTICULATED_FOOT_CONTACTS", "COMMITTED_VARIANTS", "FOOT_JOINTS", "FRAME_MID_TOE",
        "IP_JOINT_FRACTION", "URDF_DIR", "ModelVariant", "urdf_path", "urdf_string"),
}
__all__ = [
    "analytic_cop_x",
    "analytic_tipping_time",
    "ARTICULATED_FOOT_CONTACTS",
    "available_species",
    "BirdModel",
    "build_model",
    "COMMITTED_VARIANTS",
    "figure_6_motion",
    "FOOT_JOINTS",
    "FRAME_MID_TOE",
    "IP_JOINT_FRACTION",
    "load_bird",
    "load_species",
    "load_urdf",
    "ModelVariant",
    "morphology_from_toml",
    "TOY_JOINTS",
    "toy_jumper_urdf",
    "toy_jumper_urdf_string",
    "ToyJumper",
    "ToyJumperMotion",
    "URDF_DIR",
    "urdf_path",
    "urdf_string",
]

_EXPORTS, __getattr__, __dir__ = lazy_exports(__name__, _MODULES, globals(), __all__)
