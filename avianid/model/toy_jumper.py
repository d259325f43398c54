"""The planar tipping jumper of paper section 2.3 (figs. 4 and 6): body, extensible leg, foot.

A massless foot (the planar root; two contact points, the rear toe A and the front toe
C) carries a revolute ``ankle`` on the ground line, a massless prismatic ``leg`` along
the leg direction, and a revolute ``hip`` to the ``body`` of mass m and pitch inertia I
whose centre of mass is at the hip.  The joint motion is prescribed so that, relative to
the foot, the body follows a constant linear acceleration at a chosen angle, optionally
with a constant angular acceleration (fig. 6 a-c); the inverse kinematics is closed-form
(body position relative to the ankle = leg length along the leg direction).

Foot frame (the root link, as in :mod:`avianid.conventions`): origin at the ankle, x
along the foot from the rear toe (x < 0) to the front toe (x > 0), toes at y = 0.

The analytic CoP of eq. 4 assumes the foot fixed on rigid ground; in the simulation the
foot rests on springs, so the body's world motion is the prescribed one only up to the
small spring deflections (:func:`analytic_cop_x` vs the simulated CoP).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, G
from ..errors import InputError, UnknownNameError

if TYPE_CHECKING:  # yourdfpy (and trimesh under it) load only when a URDF is built
    import yourdfpy

TOY_JOINTS: tuple[str, ...] = ("ankle", "leg", "hip")
"""Joint names of the toy jumper, in chain order from the foot."""


def _check_positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InputError(f"must be finite and > 0, got {value!r}", field=name, value=value)


@dataclass(frozen=True)
class ToyJumper:
    """Dimensions and inertia of the toy tipping jumper.

    body_mass_kg: m [kg]; body_inertia_kg_m2: I about the body CoM, z axis [kg m^2];
    foot_length_m: rear toe to front toe, x_C [m]; ankle_from_rear_toe_m: where the
    ankle (foot frame origin) sits along the foot [m], strictly between the toes;
    max_leg_length_m: upper limit of the prismatic leg [m].
    """

    body_mass_kg: float = 1.0
    body_inertia_kg_m2: float = 5e-3
    foot_length_m: float = 0.1
    ankle_from_rear_toe_m: float = 0.05
    max_leg_length_m: float = 1.0

    def __post_init__(self) -> None:
        for name in (
            "body_mass_kg",
            "body_inertia_kg_m2",
            "foot_length_m",
            "ankle_from_rear_toe_m",
            "max_leg_length_m",
        ):
            _check_positive(name, getattr(self, name))
        if not self.ankle_from_rear_toe_m < self.foot_length_m:
            raise InputError(
                "the ankle must lie between the toes",
                field="ankle_from_rear_toe_m",
                value=self.ankle_from_rear_toe_m,
            )

    @property
    def rear_toe_x_m(self) -> float:
        """Rear toe A in the foot frame [m] (negative)."""
        return -self.ankle_from_rear_toe_m

    @property
    def front_toe_x_m(self) -> float:
        """Front toe C in the foot frame [m] (positive)."""
        return self.foot_length_m - self.ankle_from_rear_toe_m


def _origin(x: float = 0.0, y: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    T[0, 3], T[1, 3] = x, y
    return T


def _box_visual(name: str, size, x: float, y: float = 0.0, rgba=(0.5, 0.5, 0.5, 1.0)):
    import yourdfpy

    return yourdfpy.Visual(
        name=name,
        origin=_origin(x, y),
        geometry=yourdfpy.Geometry(box=yourdfpy.Box(size=np.array(size, dtype=float))),
        material=yourdfpy.Material(
            name=f"{name}_colour", color=yourdfpy.Color(rgba=np.array(rgba, dtype=float))
        ),
    )


def toy_jumper_urdf(jumper: ToyJumper = ToyJumper()) -> yourdfpy.URDF:
    """The toy jumper as a yourdfpy URDF object (foot root link, contact-point links
    ``rear_toe`` / ``front_toe``, joints ``ankle``, ``leg``, ``hip``, link ``body``).

    The planar root joint is not part of the URDF; the model layer adds it when it
    builds the Pinocchio model (root = JointModelComposite(PX, PY, RZ)).
    """
    import yourdfpy

    L = jumper.foot_length_m
    xa, xc = jumper.rear_toe_x_m, jumper.front_toe_x_m
    m, inertia = jumper.body_mass_kg, jumper.body_inertia_kg_m2
    radius = math.sqrt(2.5 * inertia / m)  # solid sphere of the same inertia, for display
    axis_z = np.array([0.0, 0.0, 1.0])
    links = [
        yourdfpy.Link(
            name="foot",
            visuals=[_box_visual("foot_visual", (L, 0.1 * L, 0.2 * L), 0.5 * (xa + xc), 0.05 * L)],
            collisions=[],
        ),
        yourdfpy.Link(name=FRAME_REAR_TOE, visuals=[], collisions=[]),
        yourdfpy.Link(name=FRAME_FRONT_TOE, visuals=[], collisions=[]),
        yourdfpy.Link(
            name="leg_base",
            visuals=[_box_visual("leg_base_visual", (0.5 * L, 0.05 * L, 0.05 * L), 0.25 * L)],
            collisions=[],
        ),
        yourdfpy.Link(
            name="leg_tip",
            visuals=[
                _box_visual(
                    "leg_tip_visual",
                    (jumper.max_leg_length_m, 0.03 * L, 0.03 * L),
                    -0.5 * jumper.max_leg_length_m,
                    rgba=(0.3, 0.3, 0.8, 1.0),
                )
            ],
            collisions=[],
        ),
        yourdfpy.Link(
            name="body",
            inertial=yourdfpy.Inertial(origin=np.eye(4), mass=m, inertia=np.diag([inertia, inertia, inertia])),
            visuals=[
                yourdfpy.Visual(
                    name="body_visual",
                    origin=np.eye(4),
                    geometry=yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=radius)),
                    material=yourdfpy.Material(
                        name="body_colour", color=yourdfpy.Color(rgba=np.array([0.8, 0.4, 0.2, 1.0]))
                    ),
                )
            ],
            collisions=[],
        ),
    ]
    big = yourdfpy.Limit(effort=1e6, velocity=1e6, lower=-2.0 * math.pi, upper=2.0 * math.pi)
    joints = [
        yourdfpy.Joint(
            name=f"{FRAME_REAR_TOE}_joint",
            type="fixed",
            parent="foot",
            child=FRAME_REAR_TOE,
            origin=_origin(xa),
        ),
        yourdfpy.Joint(
            name=f"{FRAME_FRONT_TOE}_joint",
            type="fixed",
            parent="foot",
            child=FRAME_FRONT_TOE,
            origin=_origin(xc),
        ),
        yourdfpy.Joint(
            name="ankle",
            type="revolute",
            parent="foot",
            child="leg_base",
            origin=np.eye(4),
            axis=axis_z,
            limit=big,
        ),
        yourdfpy.Joint(
            name="leg",
            type="prismatic",
            parent="leg_base",
            child="leg_tip",
            origin=np.eye(4),
            axis=np.array([1.0, 0.0, 0.0]),
            limit=yourdfpy.Limit(effort=1e6, velocity=1e6, lower=0.0, upper=jumper.max_leg_length_m),
        ),
        yourdfpy.Joint(
            name="hip",
            type="revolute",
            parent="leg_tip",
            child="body",
            origin=np.eye(4),
            axis=axis_z,
            limit=big,
        ),
    ]
    robot = yourdfpy.Robot(
        name="toy_jumper", links=links, joints=joints, materials=[], transmission=[], gazebo=[]
    )
    return yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)


def toy_jumper_urdf_string(jumper: ToyJumper = ToyJumper()) -> str:
    """URDF XML text of :func:`toy_jumper_urdf`, from the URDF cache
    (:mod:`avianid.model.urdf_cache`) when it holds it: building it imports yourdfpy, which
    costs far more than the toy jumper's simulation.  The key is the SHA-256 of the
    jumper's parameters, this module's source and the URDF writers' identity."""
    import dataclasses
    import hashlib
    from pathlib import Path

    from . import urdf_cache

    def build() -> str:
        xml = toy_jumper_urdf(jumper).write_xml_string()
        return xml.decode() if isinstance(xml, bytes) else xml

    source = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()
    key = urdf_cache.content_key({"toy_jumper": dataclasses.asdict(jumper), "source": source})
    return urdf_cache.cached_text(key, build)


@dataclass(frozen=True)
class ToyJumperMotion:
    """Prescribed joint motion: constant body acceleration relative to the foot.

    Relative to the foot frame the body CoM starts at rest at ``body_start_m`` (x, y)
    [m] (y > 0, above the ground line) with pitch ``body_pitch_start_rad`` and moves as

        b(t)   = b0 + a t^2 / 2 (cos beta, sin beta)
        psi(t) = psi0 + alpha t^2 / 2

    (a = acceleration_m_s2, beta = direction_rad from the foot's x axis, alpha =
    angular_acceleration_rad_s2, nose-up positive).  Joint angles: ankle = direction of
    the leg (ankle to hip) from the foot's x axis, leg = leg length [m], hip = psi -
    ankle.  Implements :class:`avianid.simulate.PrescribedMotion`.
    """

    body_start_m: tuple[float, float] = (0.0, 0.15)
    acceleration_m_s2: float = 3.0
    direction_rad: float = 0.0
    angular_acceleration_rad_s2: float = 0.0
    body_pitch_start_rad: float = 0.0
    t_start: float = 0.0
    t_end: float = 0.35
    joint_names: tuple[str, ...] = TOY_JOINTS

    def __post_init__(self) -> None:
        x0, y0 = self.body_start_m
        if not (math.isfinite(x0) and math.isfinite(y0) and y0 > 0):
            raise InputError(
                "the body must start above the ground line (y > 0)",
                field="body_start_m",
                value=self.body_start_m,
            )
        if not self.t_end > self.t_start:
            raise InputError("t_end must be after t_start", field="t_end", value=self.t_end)
        if tuple(self.joint_names) != TOY_JOINTS:
            raise InputError(f"joint_names must be {TOY_JOINTS}", field="joint_names", value=self.joint_names)

    def body_relative(self, t: np.ndarray):
        """Body CoM position, velocity, acceleration (each (n, 2)) and pitch, rate,
        angular acceleration (each (n,)) relative to the foot frame."""
        tau = np.asarray(t, dtype=float) - self.t_start
        u = np.array([math.cos(self.direction_rad), math.sin(self.direction_rad)])
        a = self.acceleration_m_s2
        b = np.asarray(self.body_start_m)[None, :] + 0.5 * a * tau[:, None] ** 2 * u
        bd = a * tau[:, None] * u
        bdd = np.broadcast_to(a * u, b.shape).copy()
        al = self.angular_acceleration_rad_s2
        psi = self.body_pitch_start_rad + 0.5 * al * tau**2
        return b, bd, bdd, psi, al * tau, np.full_like(tau, al)

    def evaluate(self, t: np.ndarray):
        """(q, v, a) of (ankle, leg, hip), each (n, 3), by closed-form inverse kinematics."""
        b, bd, bdd, psi, psid, psidd = self.body_relative(t)
        x, y = b[:, 0], b[:, 1]
        xd, yd = bd[:, 0], bd[:, 1]
        xdd, ydd = bdd[:, 0], bdd[:, 1]
        r2 = x * x + y * y
        if np.any(r2 <= 0):
            raise InputError("the body reached the ankle (zero leg length)", field="motion")
        L = np.sqrt(r2)
        Ld = (x * xd + y * yd) / L
        Ldd = (xd * xd + yd * yd + x * xdd + y * ydd) / L - Ld * Ld / L
        phi = np.arctan2(y, x)
        phid = (x * yd - y * xd) / r2
        phidd = (x * ydd - y * xdd) / r2 - 2.0 * Ld * phid / L
        q = np.stack([phi, L, psi - phi], axis=1)
        v = np.stack([phid, Ld, psid - phid], axis=1)
        acc = np.stack([phidd, Ldd, psidd - phidd], axis=1)
        return q, v, acc


def analytic_cop_x(jumper: ToyJumper, motion: ToyJumperMotion, t: np.ndarray) -> np.ndarray:
    """Eq. 4 CoP [m, foot frame] for the foot fixed level on rigid ground.

    x_P = x_B - y_B / tan(theta) + T_B / (|R_P| sin(theta)) with tan(theta) =
    (ydd_B + g) / xdd_B, |R_P| sin(theta) = m (ydd_B + g) and T_B = I alpha; the leg and
    foot are massless, so B is the whole-body CoM.
    """
    b, _, bdd, _, _, psidd = motion.body_relative(t)
    fy = jumper.body_mass_kg * (bdd[:, 1] + G)
    if np.any(fy <= 0):
        raise InputError("the body accelerates downward at >= g: no ground contact", field="motion")
    fx = jumper.body_mass_kg * bdd[:, 0]
    return b[:, 0] - b[:, 1] * fx / fy + jumper.body_inertia_kg_m2 * psidd / fy


def analytic_tipping_time(
    jumper: ToyJumper, motion: ToyJumperMotion, resolution_s: float = 1e-5
) -> float | None:
    """First time [s] at which the eq. 4 CoP reaches the front toe, or None within the
    motion (found on a grid of ``resolution_s`` and refined by linear interpolation)."""
    t = np.arange(motion.t_start, motion.t_end + 0.5 * resolution_s, resolution_s)
    gap = analytic_cop_x(jumper, motion, t) - jumper.front_toe_x_m
    ahead = np.nonzero(gap >= 0)[0]
    if ahead.size == 0:
        return None
    k = int(ahead[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + resolution_s * gap[k - 1] / (gap[k - 1] - gap[k]))


FIGURE_6_CASES: dict[str, dict] = {
    "a": dict(direction_rad=0.0, angular_acceleration_rad_s2=0.0),
    "b": dict(direction_rad=math.radians(45.0), angular_acceleration_rad_s2=0.0),
    "c": dict(direction_rad=math.radians(45.0), angular_acceleration_rad_s2=20.0),
}
"""Fig. 6: (a) horizontal acceleration, (b) at 45 deg, (c) at 45 deg with a nose-up
angular acceleration of 20 rad/s^2.  All at 3 m/s^2 (< g, as in the paper, so the CoP
moves slowly) from rest with the body CoM 0.15 m above the ankle at mid-foot.  The
paper's values are not given; these are assumed.  At a given CoM position the 45 deg
acceleration puts the CoP further forward than the horizontal one (the smaller second
term of eq. 4, as the paper says), but with equal magnitudes from rest case (b) tips
later than (a) here, because its CoM also rises and moves forward more slowly; (c) tips
before (b) (the third term)."""


def figure_6_motion(case: str, **overrides) -> ToyJumperMotion:
    """The fig. 6 motion ``case`` ("a", "b" or "c"); keyword overrides go to
    :class:`ToyJumperMotion`."""
    if case not in FIGURE_6_CASES:
        raise UnknownNameError("figure 6 case", case, FIGURE_6_CASES)
    return ToyJumperMotion(**{**FIGURE_6_CASES[case], **overrides})
