"""The paper's illustrative cases: figure 3's leg profiles, a stuttering spring-leg jump and
figure 6's three acceleration conditions (the paper gives no numbers; these are chosen to
show each effect)."""

from __future__ import annotations

import numpy as np

from ..conventions import G
from ..errors import InputError
from .profiles import LegProfile, braking_profile, lock_profile
from .spring_leg import smoothstep_rest_length
from .tipping import PlanarJumper

__all__ = [
    "fig3_cases",
    "fig6_cases",
    "spring_stutter_case",
]


def fig3_cases(
    length0_m: float = 0.06,
    speed_m_s: float = 1.5,
    length_max_m: float = 0.15,
    braking_deceleration_g: float = 2.0,
) -> dict[str, LegProfile]:
    """Figure 3's two leg profiles with the same initial extension speed.

    "a_lock": constant speed then an instantaneous lock at L_max (toe-off at the lock);
    "b_braking": constant speed then a deceleration of ``braking_deceleration_g`` G (> 1),
    so toe-off comes before full extension.  The numbers are illustrative (the paper gives
    none): a 6 cm crouched leg extending at 1.5 m/s to 15 cm.
    """
    if not braking_deceleration_g > 1.0:
        raise InputError(
            "must exceed 1 for toe-off before full extension",
            field="braking_deceleration_g",
            value=braking_deceleration_g,
        )
    return {
        "a_lock": lock_profile(length0_m, speed_m_s, length_max_m),
        "b_braking": braking_profile(
            length0_m, speed_m_s, length_max_m, braking_deceleration_g * G
        ),
    }


def spring_stutter_case() -> dict[str, object]:
    """Keyword arguments of :func:`spring_leg_jump` for a stuttering jump.

    A 1 kg body on a 2 kN/m leg at rest at its static equilibrium; the rest length first
    extends 2 cm in 20 ms -- a quick push that throws the body off the ground (a stutter)
    -- then, after it has landed back on the spring, extends another 6 cm in 60 ms for
    the final take-off.  Illustrative numbers, chosen to show the effect.
    """
    mass, k, l0 = 1.0, 2000.0, 0.10
    return {
        "mass_kg": mass,
        "stiffness_n_per_m": k,
        "rest_length": smoothstep_rest_length(l0, ((0.0, 0.02, 0.02), (0.12, 0.06, 0.06))),
        "y0_m": l0 - mass * G / k,
        "v0_m_s": 0.0,
        "t_end": 0.25,
    }


def fig6_cases(
    mass_kg: float = 1.42,
    inertia_kg_m2: float = 0.005,
    foot_length_m: float = 0.08,
    com_start_m: tuple[float, float] = (0.04, 0.12),
    acceleration_g: float = 0.2,
    angular_acceleration_rad_s2: float = 20.0,
) -> dict[str, PlanarJumper]:
    """Figure 6's three acceleration conditions, with |a_G| < G as the paper chose.

    "a_horizontal": linear, horizontal; "b_45deg": linear at 45 deg; "c_45deg_nose_up":
    45 deg plus a constant nose-up angular acceleration.  Defaults are illustrative (the
    paper gives none): guinea-fowl mass 1.42 kg, an assumed body inertia 0.005 kg m^2, an
    8 cm foot with the CoG starting 12 cm above its centre, |a_G| = 0.2 G.
    """
    if not 0.0 < acceleration_g < 1.0:
        raise InputError(
            "figure 6 uses |a| < G: give a value in (0, 1)",
            field="acceleration_g",
            value=acceleration_g,
        )
    common = dict(
        mass_kg=mass_kg,
        inertia_kg_m2=inertia_kg_m2,
        foot_length_m=foot_length_m,
        com_start_m=tuple(com_start_m),
        acceleration_m_s2=acceleration_g * G,
    )
    quarter = np.pi / 4.0
    return {
        "a_horizontal": PlanarJumper(trajectory_angle_rad=0.0, **common),
        "b_45deg": PlanarJumper(trajectory_angle_rad=quarter, **common),
        "c_45deg_nose_up": PlanarJumper(
            trajectory_angle_rad=quarter,
            angular_acceleration_rad_s2=angular_acceleration_rad_s2,
            **common,
        ),
    }
