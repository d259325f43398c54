"""Dynamics laws: inverse dynamics (support reactions), contact, actuation and wing aerodynamics."""

from .actuation import (
    Actuation,
    PassiveJoint,
    drive_torque,
    fastest_time_scale_s,
    passive_torque,
    tracking_error_summary,
)
from .aero import (
    WingAeroParams,
    aero_external_forces,
    aero_generalised_forces,
    aero_support_wrench,
    aero_wrench_world,
    aerofoil_coefficients,
    strip_forces,
    wing_strip_kinematics,
)
from .contact import (
    FRICTION_LAWS,
    STIFFNESS_PRESETS_N_PER_M,
    ContactLaw,
    SpringDamperContact,
    contact_stiffness,
    ground_contact,
)
from .inverse import (
    support_reactions,
)

__all__ = [
    "Actuation",
    "aero_external_forces",
    "aero_generalised_forces",
    "aero_support_wrench",
    "aero_wrench_world",
    "aerofoil_coefficients",
    "contact_stiffness",
    "ContactLaw",
    "drive_torque",
    "FRICTION_LAWS",
    "ground_contact",
    "fastest_time_scale_s",
    "passive_torque",
    "PassiveJoint",
    "SpringDamperContact",
    "STIFFNESS_PRESETS_N_PER_M",
    "strip_forces",
    "support_reactions",
    "tracking_error_summary",
    "wing_strip_kinematics",
    "WingAeroParams",
]
