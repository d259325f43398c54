"""How the joints of the ground model move: prescribed, PD-tracked, series-elastic or passive.

The paper drives every leg joint kinematically ("motion actuators", section 3) and blames
the simulated stutter and force spikes on those rigid joints (sections 3, 4.1, 5).  This
module holds the alternatives as parameters and pure torque laws; the integration is in
:mod:`avianid.simulate` (``simulate(..., actuation=..., passive_joints=...)``).

Modes (:class:`Actuation`), per run:

``"kinematic"``  every joint of the motion follows it exactly (the paper; the default).
``"pd"``         full forward dynamics; each joint of the motion is driven by
                 ``tau = tau_ff + K_p (q_ref - q) + K_d (v_ref - v)``.  With ``feedforward``
                 ``tau_ff`` is the inverse-dynamics torque of the reference motion with the
                 foot held still at its initial pose (what an off-line planner would
                 compute; see :func:`feedforward_configuration`), else 0.
``"elastic"``    series-elastic: a torsional spring (and damper) between the reference
                 angle and the joint, ``tau = k (q_ref - q) + c (v_ref - v)``, so the leg
                 gives under load (the joint angle is a state).  With ``feedforward`` the
                 springs are pre-tensioned by the same inverse-dynamics torque (zero
                 deflection while the foot stays put).

PD and elastic are the same law; they differ in what the numbers mean (controller gains vs
a physical spring) and in the quantity a study varies.

Passive joints (:class:`PassiveJoint`, e.g. the articulated foot's interphalangeal and
hallux joints) are not in the motion: ``tau = -k (q - q_rest) - c v``.

Massless segments.  The paper's legs are massless; with free (non-prescribed) joints the
joint-space mass matrix is then singular (a joint whose distal mass is zero has no inertia
of its own, and four leg joints position a body with three planar degrees of freedom).  The
dynamic modes therefore add a small rotor inertia (Pinocchio ``model.armature``) to every
free joint: :data:`DEFAULT_ARMATURE_OVER_MR2` times m r^2 (m the model mass, r the distance
from the root origin to the centre of mass at the start), unless ``armature_kg_m2`` is
given.  It regularises: for the guinea fowl (default 4.0e-5 kg m^2) a ten times smaller
value changes the take-off speed by 0.002 % and the angle by 0.0002 deg (PD, K_p = 1e3
N m/rad; tests/test_actuation.py).

Stiffness.  The free foot is light and rests on ground dampers sized for the whole bird
(critical damping for m / n_contacts) and on the 1e3 N s/m friction damper, so dynamic
runs are stiff whatever the gains: eigenvalues reach ~3e6 /s for the massless-leg guinea
fowl with the default rotor inertia (~3e5 /s with ten times more).  The adaptive
integrator of dynamic runs is therefore implicit (Radau IIA); fixed-step RK4 is stable
only below ~1e-6 s there (~1e-5 s with ten times the rotor inertia).  The articulated
foot with kinematic leg joints is not stiff in this sense (RK4 at 1e-5 s is fine).
:func:`fastest_time_scale_s` estimates a joint's own time scale.

Units: stiffness [N m/rad], damping [N m s/rad], armature [kg m^2], angles [rad].
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, UnknownNameError

ACTUATION_MODES: tuple[str, ...] = ("kinematic", "pd", "elastic")

DEFAULT_ARMATURE_OVER_MR2 = 1e-3
"""Default rotor inertia of every free joint, as a fraction of m r^2 (module docstring).
Assumed: small against the body's inertia about any leg joint (~m r^2), large enough that
the fastest mode stays within reach of RK4 at 1e-5 s for the gains used here."""

DEFAULT_DAMPING_RATIO = 1.0
"""Damping ratio used when no damping is given: c = 2 zeta sqrt(k I_j), I_j the joint's
locked inertia (the mass-matrix diagonal, armature included) at the start.  Assumed."""

PerJoint = float | Mapping[str, float]
"""A value for every joint (a number) or one per joint name."""


def _real(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)


def _per_joint(name: str, value, *, allow_zero: bool, allow_none: bool):
    """Validate a number or a name -> number mapping; return it frozen (a float or a
    tuple of (name, float) pairs)."""
    if value is None:
        if allow_none:
            return None
        raise InputError("is required for this mode", field=name)
    bound = ">= 0" if allow_zero else "> 0"

    def ok(v) -> bool:
        return _real(v) and (v >= 0 if allow_zero else v > 0)

    if isinstance(value, Mapping) or (
        isinstance(value, tuple) and value and all(isinstance(p, tuple) for p in value)
    ):
        items = tuple(sorted(dict(value).items()))
        if not items:
            raise InputError(
                "an empty per-joint mapping; give a number or one per joint", field=name, value=value
            )
        for joint, v in items:
            if not isinstance(joint, str):
                raise InputError(f"joint names must be strings, got {joint!r}", field=name, value=value)
            if not ok(v):
                raise InputError(
                    f"must be finite and {bound} for joint '{joint}', got {v!r}", field=name, value=v
                )
        return tuple((j, float(v)) for j, v in items)
    if not ok(value):
        raise InputError(
            f"must be finite and {bound} (or a mapping joint -> value), got {value!r}", field=name, value=value
        )
    return float(value)


def per_joint_values(value, joints: Sequence[str], field: str) -> np.ndarray:
    """The values of a frozen per-joint field for ``joints`` (in that order); a mapping
    must name exactly these joints (UnknownNameError for others, InputError if one is
    missing)."""
    joints = tuple(joints)
    if not isinstance(value, tuple):
        return np.full(len(joints), float(value))
    table = dict(value)
    for name in table:
        if name not in joints:
            raise UnknownNameError(f"joint in '{field}'", name, joints)
    missing = [j for j in joints if j not in table]
    if missing:
        raise InputError(
            f"no value for joint(s) {', '.join(missing)}; give one per driven "
            f"joint ({', '.join(joints)}) or a single number",
            field=field,
            value=missing,
        )
    return np.array([table[j] for j in joints])


@dataclass(frozen=True)
class Actuation:
    """How the joints of the motion are driven (module docstring).

    mode:          "kinematic", "pd" or "elastic".
    stiffness:     K_p (pd) or spring stiffness k (elastic) [N m/rad]: a number for every
                   driven joint or a mapping joint -> value.  Required unless kinematic.
    damping:       K_d or c [N m s/rad], likewise; None: critical-type damping with
                   ``damping_ratio`` (see :data:`DEFAULT_DAMPING_RATIO`).
    damping_ratio: zeta used when ``damping`` is None.
    feedforward:   add the fixed-foot inverse-dynamics torque of the reference motion.
    armature_kg_m2: rotor inertia added to every free joint [kg m^2] (a number or a
                   mapping); None: :data:`DEFAULT_ARMATURE_OVER_MR2` m r^2.  Used by every
                   dynamic run (also kinematic with passive joints, for those joints).

    Per-joint mappings are stored as sorted (name, value) tuples, so instances hash and
    compare by value.
    """

    mode: str = "kinematic"
    stiffness: PerJoint | None = None
    damping: PerJoint | None = None
    damping_ratio: float = DEFAULT_DAMPING_RATIO
    feedforward: bool = False
    armature_kg_m2: PerJoint | None = None

    def __post_init__(self) -> None:
        if self.mode not in ACTUATION_MODES:
            raise UnknownNameError("actuation mode", str(self.mode), ACTUATION_MODES)
        dynamic = self.mode != "kinematic"
        if not dynamic and (self.stiffness is not None or self.damping is not None or self.feedforward):
            raise InputError(
                "the kinematic mode takes no stiffness, damping or feed-forward; choose mode 'pd' or 'elastic'",
                field="mode",
                value=self.mode,
            )
        set_ = object.__setattr__
        set_(
            self, "stiffness", _per_joint("stiffness", self.stiffness, allow_zero=False, allow_none=not dynamic)
        )
        set_(self, "damping", _per_joint("damping", self.damping, allow_zero=True, allow_none=True))
        set_(
            self,
            "armature_kg_m2",
            _per_joint("armature_kg_m2", self.armature_kg_m2, allow_zero=True, allow_none=True),
        )
        if not (_real(self.damping_ratio) and self.damping_ratio >= 0):
            raise InputError(
                f"must be finite and >= 0, got {self.damping_ratio!r}",
                field="damping_ratio",
                value=self.damping_ratio,
            )
        if not isinstance(self.feedforward, bool):
            raise InputError("must be true or false", field="feedforward", value=self.feedforward)

    @property
    def dynamic(self) -> bool:
        """True unless every joint of the motion is prescribed."""
        return self.mode != "kinematic"

    @classmethod
    def kinematic(cls, *, armature_kg_m2: PerJoint | None = None) -> Actuation:
        return cls("kinematic", armature_kg_m2=armature_kg_m2)

    @classmethod
    def pd(
        cls,
        kp: PerJoint,
        kd: PerJoint | None = None,
        *,
        feedforward: bool = False,
        damping_ratio: float = DEFAULT_DAMPING_RATIO,
        armature_kg_m2: PerJoint | None = None,
    ) -> Actuation:
        """PD tracking with gains K_p [N m/rad] and K_d [N m s/rad]."""
        return cls("pd", kp, kd, damping_ratio, feedforward, armature_kg_m2)

    @classmethod
    def elastic(
        cls,
        stiffness: PerJoint,
        damping: PerJoint | None = None,
        *,
        feedforward: bool = False,
        damping_ratio: float = DEFAULT_DAMPING_RATIO,
        armature_kg_m2: PerJoint | None = None,
    ) -> Actuation:
        """Series-elastic joints: spring k [N m/rad] and damper c [N m s/rad]."""
        return cls("elastic", stiffness, damping, damping_ratio, feedforward, armature_kg_m2)

    def describe(self) -> str:
        """A short label, e.g. "elastic k=50 N m/rad" (for tables and plots)."""
        if not self.dynamic:
            return "kinematic"

        def fmt(v):
            return f"{v:g}" if not isinstance(v, tuple) else "per-joint"

        word = "kp" if self.mode == "pd" else "k"
        ff = " +ff" if self.feedforward else ""
        return f"{self.mode} {word}={fmt(self.stiffness)} N m/rad{ff}"


@dataclass(frozen=True)
class PassiveJoint:
    """A joint not in the motion, held by a torsional spring-damper.

    name: the model's joint; stiffness_n_m_per_rad k > 0; damping_n_m_s_per_rad c >= 0;
    rest_angle_rad q_rest (0 = the URDF's zero pose: the foot flat).
    """

    name: str
    stiffness_n_m_per_rad: float
    damping_n_m_s_per_rad: float = 0.0
    rest_angle_rad: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError("must be a joint name", field="name", value=self.name)
        k, c = self.stiffness_n_m_per_rad, self.damping_n_m_s_per_rad
        if not (_real(k) and k > 0):
            raise InputError(
                f"must be finite and > 0 N m/rad, got {k!r}", field="stiffness_n_m_per_rad", value=k
            )
        if not (_real(c) and c >= 0):
            raise InputError(
                f"must be finite and >= 0 N m s/rad, got {c!r}", field="damping_n_m_s_per_rad", value=c
            )
        if not _real(self.rest_angle_rad):
            raise InputError("must be finite", field="rest_angle_rad", value=self.rest_angle_rad)


# ------------------------------------------------------------------------- pure laws


def drive_torque(q_ref, v_ref, q, v, stiffness, damping, feedforward=0.0):
    """tau = K (q_ref - q) + C (v_ref - v) + tau_ff [N m] (elementwise; floats or arrays)."""
    return stiffness * (q_ref - q) + damping * (v_ref - v) + feedforward


def passive_torque(q, v, stiffness, damping, rest_angle=0.0):
    """tau = -k (q - q_rest) - c v [N m] (elementwise)."""
    return -stiffness * (q - rest_angle) - damping * v


def critical_damping(stiffness, inertia):
    """c = 2 sqrt(k I) [N m s/rad] for stiffness k [N m/rad] and inertia I [kg m^2]."""
    return 2.0 * np.sqrt(np.asarray(stiffness, dtype=float) * np.asarray(inertia, dtype=float))


def fastest_time_scale_s(stiffness, damping, inertia) -> float:
    """Shortest time scale [s] of decoupled joints k, c, I (arrays): 1/|lambda| of the
    fastest root of I s^2 + c s + k = 0.  An explicit integrator is stable only for steps
    below a few times this (RK4: |h lambda| < 2.78 on the real axis).  A guide: coupling
    through the mass matrix and the contacts shifts the true spectrum."""
    k = np.atleast_1d(np.asarray(stiffness, dtype=float))
    c = np.atleast_1d(np.asarray(damping, dtype=float))
    inertia = np.atleast_1d(np.asarray(inertia, dtype=float))
    disc = c * c - 4.0 * inertia * k
    fast = np.where(disc >= 0, (c + np.sqrt(np.abs(disc))) / (2 * inertia), np.sqrt(k / inertia))
    return float(1.0 / np.max(fast))


def tracking_error_summary(t: np.ndarray, error: np.ndarray, t_end: float | None = None):
    """(RMS, max) of the joint-angle tracking error [deg] over the samples with t <= t_end
    (all if None).  error: (n, n_joints) q_ref - q [rad]."""
    t = np.asarray(t)
    error = np.asarray(error, dtype=float)
    if error.size == 0:
        return 0.0, 0.0
    keep = np.ones(t.shape, dtype=bool) if t_end is None else t <= t_end
    if not np.any(keep):
        keep[0] = True
    e = np.degrees(error[keep])
    return float(np.sqrt(np.mean(e * e))), float(np.max(np.abs(e)))
