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
Two alternative friction laws keep the same normal force (``friction``, see
:data:`FRICTION_LAWS`): "loaded" acts only while f_n > 0, and "coulomb" saturates the
damper at mu f_n (so it too vanishes with the load, continuously).
(Switching it off with the normal force -- the "loaded" law -- makes the unloading surface f_n = 0
attractive from both sides -- friction on pushes f_n down, friction off lets it rise --
a chattering sliding mode that stalls any integrator that resolves it.)  One consequence
of the paper's law:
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

PAPER_BIRD_MASS_KG = 1.42
"""Mass [kg] of the bird the paper used its contact constants on (the stiffness presets and
:data:`DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M`): its guinea fowl (section 3, after Henry,
Ellerby & Marsh 2005)."""

FRICTION_LAWS: dict[str, str] = {
    "paper": "the paper's damper, f_t = -c_t v_t while the toe is below the surface (no limit)",
    "loaded": "the damper only while the normal force is positive",
    "coulomb": "the damper saturated at mu f_n (regularised Coulomb; mu: friction_coefficient)",
}
"""Tangential (friction) laws of :class:`SpringDamperContact`, name -> what it does."""

DEFAULT_FRICTION_COEFFICIENT = 1.0
"""Coulomb friction coefficient mu [-] of the "coulomb" law unless given."""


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


def ground_contact(stiffness: str | float = "firm", friction: str = "paper",
                   mu: float = DEFAULT_FRICTION_COEFFICIENT,
                   tangential_damping: float = DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M,
                   ) -> SpringDamperContact:
    """The ground's contact law from a stiffness (preset or N/m), a friction law name
    (:data:`FRICTION_LAWS`), the Coulomb coefficient mu [-] (used by "coulomb") and the
    friction damper's c_t [N s/m]."""
    return SpringDamperContact(stiffness_n_per_m=contact_stiffness(stiffness), friction=friction,
                               friction_coefficient=mu,
                               tangential_damping_n_s_per_m=tangential_damping)


def mass_scaled_contact(mass_kg: float, stiffness_n_per_m: float,
                        tangential_damping_n_s_per_m: float,
                        reference_mass_kg: float = PAPER_BIRD_MASS_KG) -> tuple[float, float]:
    """(k, c_t) [N/m, N s/m] for a bird of ``mass_kg`` that give it the contact dynamics
    (k, c_t) give a bird of ``reference_mass_kg`` with the same geometry and motion: both
    scaled by the mass ratio.  With n contact points the toe springs' period
    2 pi sqrt(m / (n k)), their damping ratio (critical damping c = 2 sqrt(k m / n) scales
    with them), the friction damper's time m / (n c_t) and the static sinkage m g / (n k)
    are then unchanged; with every mass and inertia scaled too, every acceleration is, so
    a prescribed motion gives the same trajectory and the same forces per body weight."""
    if not (mass_kg > 0 and reference_mass_kg > 0):
        raise InputError("masses must be > 0 kg", field="mass_kg", value=mass_kg)
    ratio = mass_kg / reference_mass_kg
    return stiffness_n_per_m * ratio, tangential_damping_n_s_per_m * ratio


def _unresolved_forces(penetration, penetration_rate, tangential_velocity):
    raise InputError("damping is unresolved; call resolved(total_mass_kg, n_contacts) first",
                     field="damping_n_s_per_m")


def forces_on_floats(law: ContactLaw):
    """The law's force kernel for Python floats: its ``float_forces`` where it has one (the
    same values as ``forces``, faster on floats), else ``forces``."""
    return getattr(law, "float_forces", None) or law.forces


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
    friction:  the tangential law, one of :data:`FRICTION_LAWS`: "paper" (default),
        "loaded" (f_t = -c_t v_t only while f_n > 0) or "coulomb"
        (f_t = clip(-c_t v_t, -mu f_n, mu f_n)).
    friction_coefficient:  mu [-] of the "coulomb" law (> 0; ignored by the others).
    """

    stiffness_n_per_m: float = STIFFNESS_PRESETS_N_PER_M["firm"]
    damping_n_s_per_m: float | None = None
    tangential_damping_n_s_per_m: float = DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M
    friction: str = "paper"
    friction_coefficient: float = DEFAULT_FRICTION_COEFFICIENT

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
        if self.friction not in FRICTION_LAWS:
            raise UnknownNameError("friction law", str(self.friction), FRICTION_LAWS)
        mu = self.friction_coefficient
        if not (_is_real(mu) and math.isfinite(mu) and mu > 0):
            raise InputError(f"must be finite and > 0, got {mu!r}", field="friction_coefficient", value=mu)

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

    @property
    def forces(self):
        """f(penetration [m], its rate [m/s], tangential velocity [m/s]) -> (f_t, f_n) [N].

        The kernel of the friction law (chosen once here, not per call).  Pure arithmetic
        with boolean masks, so it works on floats and on arrays.
        """
        if self.damping_n_s_per_m is None:
            return _unresolved_forces
        return getattr(self, f"_forces_{self.friction}")

    @property
    def float_forces(self):
        """:attr:`forces` for Python floats only: the same values bit for bit (signed zeros
        and NaN included), with branches instead of masks and the constants bound once
        (the integrators call it at every dynamics evaluation; :attr:`forces` stays the
        kernel that also takes arrays)."""
        if self.damping_n_s_per_m is None:
            return _unresolved_forces
        k, c = self.stiffness_n_per_m, self.damping_n_s_per_m
        ct, mu = self.tangential_damping_n_s_per_m, self.friction_coefficient
        # x * True == x and x * False == x * 0.0 exactly: each branch below multiplies as
        # the masked kernel does

        def paper(penetration, penetration_rate, tangential_velocity):
            f_n = k * penetration + c * penetration_rate
            if penetration > 0.0:
                return -ct * tangential_velocity, (f_n if f_n > 0.0 else f_n * 0.0)
            return -ct * tangential_velocity * 0.0, f_n * 0.0

        def loaded(penetration, penetration_rate, tangential_velocity):
            f_n = k * penetration + c * penetration_rate
            if f_n > 0.0 and penetration > 0.0:
                return -ct * tangential_velocity, f_n
            return -ct * tangential_velocity * 0.0, f_n * 0.0

        def coulomb(penetration, penetration_rate, tangential_velocity):
            f_n = k * penetration + c * penetration_rate
            if not (f_n > 0.0 and penetration > 0.0):
                f_n = f_n * 0.0
            cap = mu * f_n
            f = -ct * tangential_velocity
            return f + (cap - f) * (f > cap) + (-cap - f) * (f < -cap), f_n

        return {"paper": paper, "loaded": loaded, "coulomb": coulomb}[self.friction]

    def _forces_paper(self, penetration, penetration_rate, tangential_velocity):
        inside = penetration > 0.0
        f_n = self.stiffness_n_per_m * penetration + self.damping_n_s_per_m * penetration_rate
        f_n = f_n * ((f_n > 0.0) & inside)
        f_t = -self.tangential_damping_n_s_per_m * tangential_velocity * inside
        return f_t, f_n

    def _forces_loaded(self, penetration, penetration_rate, tangential_velocity):
        f_n = self.stiffness_n_per_m * penetration + self.damping_n_s_per_m * penetration_rate
        loaded = (f_n > 0.0) & (penetration > 0.0)
        f_n = f_n * loaded
        f_t = -self.tangential_damping_n_s_per_m * tangential_velocity * loaded
        return f_t, f_n

    def _forces_coulomb(self, penetration, penetration_rate, tangential_velocity):
        f_n = self.stiffness_n_per_m * penetration + self.damping_n_s_per_m * penetration_rate
        f_n = f_n * ((f_n > 0.0) & (penetration > 0.0))
        cap = self.friction_coefficient * f_n
        f = -self.tangential_damping_n_s_per_m * tangential_velocity
        # clip(f, -cap, cap) with masks (floats and arrays alike); cap = 0 without load
        f_t = f + (cap - f) * (f > cap) + (-cap - f) * (f < -cap)
        return f_t, f_n

    @property
    def force_derivatives(self):
        """f(penetration [m], its rate [m/s], tangential velocity [m/s]) -> the partial
        derivatives (df_t/d pen, df_t/d rate, df_t/d v_t, df_n/d pen, df_n/d rate,
        df_n/d v_t) of :attr:`forces` [N/m, N s/m] within the contact mode at that point
        (the law is piecewise linear; at a kink, the side the masks pick).  Floats."""
        if self.damping_n_s_per_m is None:
            return _unresolved_forces
        return getattr(self, f"_derivatives_{self.friction}")

    def _normal_slopes(self, penetration, penetration_rate):
        k, c = self.stiffness_n_per_m, self.damping_n_s_per_m
        f_n = k * penetration + c * penetration_rate
        on = 1.0 if (f_n > 0.0 and penetration > 0.0) else 0.0
        return f_n * on, k * on, c * on

    def _derivatives_paper(self, penetration, penetration_rate, tangential_velocity):
        _, kn, cn = self._normal_slopes(penetration, penetration_rate)
        ct = -self.tangential_damping_n_s_per_m if penetration > 0.0 else 0.0
        return 0.0, 0.0, ct, kn, cn, 0.0

    def _derivatives_loaded(self, penetration, penetration_rate, tangential_velocity):
        _, kn, cn = self._normal_slopes(penetration, penetration_rate)
        ct = -self.tangential_damping_n_s_per_m if kn > 0.0 else 0.0
        return 0.0, 0.0, ct, kn, cn, 0.0

    def _derivatives_coulomb(self, penetration, penetration_rate, tangential_velocity):
        f_n, kn, cn = self._normal_slopes(penetration, penetration_rate)
        cap = self.friction_coefficient * f_n
        f = -self.tangential_damping_n_s_per_m * tangential_velocity
        mu = self.friction_coefficient
        if f > cap:  # saturated: f_t = mu f_n
            return mu * kn, mu * cn, 0.0, kn, cn, 0.0
        if f < -cap:
            return -mu * kn, -mu * cn, 0.0, kn, cn, 0.0
        return 0.0, 0.0, -self.tangential_damping_n_s_per_m, kn, cn, 0.0

    def static_penetration(self, normal_force_n: float) -> float:
        """delta = F / k [m]."""
        return normal_force_n / self.stiffness_n_per_m

    def elastic_energy(self, penetration):
        """k delta^2 / 2 [J] while penetrating, else 0."""
        return 0.5 * self.stiffness_n_per_m * penetration * penetration * (penetration > 0.0)
