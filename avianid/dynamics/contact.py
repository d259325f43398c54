"""Ground contact laws for the toe contact points of the ground model (paper section 3).

The ground is the plane y = 0 of the world frame.  A contact point at world height
``y_toe`` moving with world velocity ``(xdot_toe, ydot_toe)`` has

    penetration       delta     = -y_toe        [m]   (> 0 when below the ground)
    penetration rate  delta_dot = -ydot_toe     [m/s]
    tangential speed  v_t       =  xdot_toe     [m/s]

and receives the world force ``(f_t, f_n)`` [N] from the ground (f_t along +x, f_n along
+y, upward).  A contact law is any object with the methods of :class:`ContactLaw`; the
simulator (:mod:`avianid.simulate`) knows nothing else about it, so another law can be
dropped in.  The law may be non-smooth only where the penetration changes sign or the
normal force switches between zero and positive: those are the switches the adaptive
integrator locates as events.

The paper's law, :class:`SpringDamperContact`: a unilateral, critically damped spring
acting upward only, and an overdamped tangential actuator (viscous friction), both acting
only while the point penetrates the ground::

    f_n = max(0, k delta + c delta_dot)    if delta > 0, else 0
    f_t = -c_t v_t                         if delta > 0, else 0

The normal force never pulls: once the spring-damper would pull (fast separation) it is
zero even while delta > 0.  The friction acts on every penetrating point, loaded or not.
(Switching it off with the normal force instead makes the unloading surface f_n = 0
attractive from both sides -- friction on pushes f_n down, friction off lets it rise --
a chattering sliding mode that stalls any integrator that resolves it.)  One consequence:
for about c / k seconds after a toe unloads it still penetrates and its friction still
acts, so the CoM is not exactly ballistic right after take-off (f_n -> 0).  On a test
jumper this changed the CoM velocity by 0.04 % / 0.05 deg on firm ground (40 kN/m) and by
0.2 % / 0.4 deg on soft ground (2 kN/m, where c / k is ~20 ms).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace
from typing import Protocol, runtime_checkable

from ..errors import InputError, UnknownNameError

STIFFNESS_PRESETS_N_PER_M: dict[str, float] = {
    "soft": 2.0e3,  # compliant humanoid robot model (Dallali 2012), paper fig. 10a
    "firm": 4.0e4,  # human gait models (Gilchrist & Winter 1996), the paper's default
    "hard": 8.0e4,  # compliant humanoid robot model (Dallali 2012)
}
"""Ground stiffness presets [N/m] used in the paper (section 4.1, figs. 10-11)."""

DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M = 1.0e3
"""The paper's friction actuator damping [N s/m] (section 3)."""


def contact_stiffness(value: str | float) -> float:
    """Ground stiffness [N/m] from a preset name ("soft", "firm", "hard") or a number.

    Raises UnknownNameError for an unknown preset name and InputError for a number that
    is not finite and positive.
    """
    if isinstance(value, str):
        key = value.strip().lower()
        if key in STIFFNESS_PRESETS_N_PER_M:
            return STIFFNESS_PRESETS_N_PER_M[key]
        try:
            value = float(key)  # "40000" from a command line is a number, not a preset
        except ValueError:
            raise UnknownNameError("stiffness preset", value, STIFFNESS_PRESETS_N_PER_M) from None
    try:
        k = float(value)
    except (TypeError, ValueError) as err:
        raise InputError(
            "stiffness must be a preset name or a number [N/m]", field="stiffness", value=value
        ) from err
    if not (math.isfinite(k) and k > 0.0):
        raise InputError(f"stiffness must be finite and > 0 N/m, got {value!r}", field="stiffness", value=value)
    return k


def _is_real(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def critical_damping(stiffness_n_per_m: float, mass_kg: float) -> float:
    """Critical damping c = 2 sqrt(k m) [N s/m] of a mass m [kg] on a spring k [N/m]."""
    return 2.0 * math.sqrt(stiffness_n_per_m * mass_kg)


@runtime_checkable
class ContactLaw(Protocol):
    """What the simulator needs from a contact law (all methods pure).

    ``forces`` and ``elastic_energy`` must work elementwise on Python floats and on
    numpy arrays of any shape (the integrator calls them with floats, the output pass
    with arrays).
    """

    def resolved(self, total_mass_kg: float, n_contacts: int) -> ContactLaw:
        """A copy with every model-dependent default filled in (e.g. the damping)."""
        ...

    def forces(self, penetration, penetration_rate, tangential_velocity):
        """(f_t, f_n) [N]: ground force on the point, world x and y components."""
        ...

    def static_penetration(self, normal_force_n: float) -> float:
        """Penetration [m] at which the point at rest carries ``normal_force_n`` [N]."""
        ...

    def elastic_energy(self, penetration):
        """Energy [J] stored in the ground at this penetration (0 when not penetrating)."""
        ...


@dataclass(frozen=True)
class SpringDamperContact:
    """Unilateral spring-damper normal force and viscous friction (the paper's law).

    stiffness_n_per_m:  k, normal stiffness [N/m] (see :func:`contact_stiffness`).
    damping_n_s_per_m:  c, normal damping [N s/m].  ``None`` (default) means critical
        damping c = 2 sqrt(k m_toe) with m_toe = total model mass / number of contact
        points, i.e. the whole body bouncing vertically on all its springs in parallel
        is critically damped.  :meth:`resolved` fills it in once the mass is known.
    tangential_damping_n_s_per_m:  c_t, friction actuator damping [N s/m] (paper: 1e3).
    """

    stiffness_n_per_m: float = STIFFNESS_PRESETS_N_PER_M["firm"]
    damping_n_s_per_m: float | None = None
    tangential_damping_n_s_per_m: float = DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M

    def __post_init__(self) -> None:
        k = self.stiffness_n_per_m
        if not (_is_real(k) and math.isfinite(k) and k > 0):
            raise InputError(f"must be finite and > 0 N/m, got {k!r}", field="stiffness_n_per_m", value=k)
        c = self.damping_n_s_per_m
        if c is not None and not (_is_real(c) and math.isfinite(c) and c >= 0):
            raise InputError(
                f"must be None (critical) or finite and >= 0 N s/m, got {c!r}",
                field="damping_n_s_per_m",
                value=c,
            )
        ct = self.tangential_damping_n_s_per_m
        if not (_is_real(ct) and math.isfinite(ct) and ct >= 0):
            raise InputError(
                f"must be finite and >= 0 N s/m, got {ct!r}", field="tangential_damping_n_s_per_m", value=ct
            )

    def resolved(self, total_mass_kg: float, n_contacts: int) -> SpringDamperContact:
        """Fill in critical damping for m_toe = total_mass_kg / n_contacts."""
        if self.damping_n_s_per_m is not None:
            return self
        if not (total_mass_kg > 0 and n_contacts > 0):
            raise InputError(
                "need a positive mass and at least one contact point to resolve the critical damping",
                field="total_mass_kg",
                value=total_mass_kg,
            )
        c = critical_damping(self.stiffness_n_per_m, total_mass_kg / n_contacts)
        return replace(self, damping_n_s_per_m=c)

    def forces(self, penetration, penetration_rate, tangential_velocity):
        """(f_t, f_n) [N] for penetration [m], its rate [m/s], tangential velocity [m/s].

        Pure arithmetic with boolean masks, so it works on floats and on arrays.
        """
        c = self.damping_n_s_per_m
        if c is None:
            raise InputError(
                "damping is unresolved; call resolved(total_mass_kg, n_contacts) first",
                field="damping_n_s_per_m",
            )
        inside = penetration > 0.0
        f_n = self.stiffness_n_per_m * penetration + c * penetration_rate
        f_n = f_n * ((f_n > 0.0) & inside)
        f_t = -self.tangential_damping_n_s_per_m * tangential_velocity * inside
        return f_t, f_n

    def static_penetration(self, normal_force_n: float) -> float:
        """delta = F / k [m]."""
        return normal_force_n / self.stiffness_n_per_m

    def elastic_energy(self, penetration):
        """k delta^2 / 2 [J] while penetrating, else 0."""
        return 0.5 * self.stiffness_n_per_m * penetration * penetration * (penetration > 0.0)
