"""Morphology -> URDF, built with yourdfpy's object model (the only writer of URDF XML).

The generated tree (frames and signs: ``avianid.conventions``)::

    foot ─tmt→ tarsometatarsus ─ankle→ tibiotarsus ─knee→ femur ─hip→ body
      ├ rear_toe, front_toe, perch_contact (fixed frames)        ├ body_cog (fixed frame)
                                                                 ├ left wing:  shoulder (3) → humerus
                                                                 │             ─elbow→ forearm ─wrist (2)→ hand
                                                                 └ right wing (mirrored axes)

Articulated foot (``ModelVariant(foot="articulated")``): the functional
foot as three segments joined by passive joints (their springs are simulation parameters,
:class:`avianid.dynamics.actuation.PassiveJoint`)::

    foot (proximal digit III, TMT joint -> interphalangeal joint; the root link)
      ├ ─toe_hallux→ hallux        (at the TMT joint)       ├ rear_toe (its tip)
      └ ─toe_ip→     distal_digit  (interphalangeal joint)  ├ mid_toe (pad under the joint), front_toe

At zero joint angles the foot is flat and its contact frames lie where the rigid foot's
do (plus ``mid_toe``), so the two variants share the leg and every other frame.  Both
joints turn about +z (anticlockwise positive): a positive ``toe_ip`` angle lifts the front
toe, a positive ``toe_hallux`` angle pushes the rear toe down.  (The names sort after
``tmt``: Pinocchio orders sibling joints by name, and so the leg keeps q[3:7].)

Masses: wings m_w / 3 per segment with the CoM at each segment's centre (paper section 3);
massless legs by default (all remaining mass in the body), or leg segment masses from the
species' fractions (``massive_legs``).  The body is a solid prolate spheroid about its CoG.
Without wings the wing mass is lumped into the body, so the total is always the species mass.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import conventions as cv
from .._checks import finite, flag
from .._paths import URDF_DIR
from ..errors import InputError, MorphologyError
from .morphology import Morphology

if TYPE_CHECKING:  # yourdfpy (trimesh under it) loads only when a URDF is generated
    import yourdfpy as yd

FOOT_MODELS: tuple[str, ...] = ("rigid", "articulated")
FRAME_MID_TOE = "mid_toe"
"""Contact frame under the interphalangeal joint of the articulated foot."""
FOOT_JOINTS: tuple[str, ...] = ("toe_hallux", "toe_ip")
"""Passive joints of the articulated foot: hallux (at the TMT joint) and digit III's
interphalangeal joint."""
ARTICULATED_FOOT_CONTACTS: tuple[str, ...] = (cv.FRAME_REAR_TOE, FRAME_MID_TOE, cv.FRAME_FRONT_TOE)
IP_JOINT_FRACTION = 0.5
"""Position of the interphalangeal joint along digit III, as a fraction of the TMT-to-front-
toe length.  Assumed: digit III has several phalanges; one joint at mid-length stands for
them (the paper's preliminary trials added "an additional joint and segment in the toe")."""
FOOT_JOINT_LIMIT_RAD = math.pi / 2

_LEG_RADIUS_RATIO = 0.08  # assumed: leg segment as a solid cylinder of radius 0.08 L
_WING_RADIUS_RATIO = 0.05  # assumed: wing segment as a solid cylinder of radius 0.05 L


@dataclass(frozen=True)
class ModelVariant:
    """Which version of a species' model to build.

    wings: include both three-segment wings (else their mass is lumped into the body).
    massive_legs: leg segments carry the species' leg mass fractions (else massless).
    slenderness: body spheroid length/width; None keeps the species value.
    cog_shift_m: body CoG moved along the body x axis (forward positive) [m].
    foot: "rigid" (one segment, the paper's) or "articulated" (hallux, proximal and distal
    digit III on passive joints; see the module docstring).
    """

    wings: bool = True
    massive_legs: bool = False
    slenderness: float | None = None
    cog_shift_m: float = 0.0
    foot: str = "rigid"

    _UNDECIDED_WINGS = False  # a subclass may leave wings None (decided by the data later)

    def __post_init__(self):
        if not (self.wings is None and self._UNDECIDED_WINGS):
            object.__setattr__(self, "wings", flag(self.wings, "wings"))
        object.__setattr__(self, "massive_legs", flag(self.massive_legs, "massive_legs"))
        if self.slenderness is not None:
            object.__setattr__(self, "slenderness", finite(self.slenderness, "slenderness"))
        object.__setattr__(self, "cog_shift_m", finite(self.cog_shift_m, "cog_shift_m"))
        if self.foot not in FOOT_MODELS:
            raise InputError(f"must be one of {', '.join(FOOT_MODELS)}, got {self.foot!r}",
                             field="foot", value=self.foot)
        if self.slenderness is not None and not (math.isfinite(self.slenderness)
                                                 and self.slenderness >= 1.0):
            raise InputError(f"must be a finite number >= 1, got {self.slenderness}",
                             field="slenderness", value=self.slenderness)
        if not math.isfinite(self.cog_shift_m):
            raise InputError("must be finite", field="cog_shift_m", value=self.cog_shift_m)

    @property
    def suffix(self) -> str:
        """File-name suffix ('' for the default variant)."""
        parts = []
        if not self.wings:
            parts.append("nowings")
        if self.massive_legs:
            parts.append("massive_legs")
        if self.slenderness is not None:
            parts.append(f"slender{self.slenderness:g}")
        if self.cog_shift_m:
            parts.append(f"cog{self.cog_shift_m * 1000:+g}mm")
        if self.foot != "rigid":
            parts.append(f"{self.foot}_foot")
        return "".join("_" + p for p in parts)


# Variants written to urdf/ (the others are generated in memory on demand).
COMMITTED_VARIANTS: tuple[ModelVariant, ...] = (
    ModelVariant(),
    ModelVariant(wings=False),
    ModelVariant(massive_legs=True),
)


def _tf(xyz=(0.0, 0.0, 0.0), rot: np.ndarray | None = None) -> np.ndarray:
    T = np.eye(4)
    if rot is not None:
        T[:3, :3] = rot
    T[:3, 3] = xyz
    return T


_ROT_Z_TO_X = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # R_y(+pi/2)


def _cylinder_inertia(mass: float, length: float, radius: float, axis: int) -> np.ndarray:
    """Solid cylinder about its centre, long axis along ``axis`` (0 = x, 2 = z) [kg m^2]."""
    along = 0.5 * mass * radius**2
    across = mass * (3 * radius**2 + length**2) / 12.0
    d = [across, across, across]
    d[axis] = along
    return np.diag(d)


def _material(name: str, rgba) -> yd.Material:
    import yourdfpy as yd

    return yd.Material(name=name, color=yd.Color(rgba=np.array(rgba, dtype=float)))


_MATERIALS = {
    "bone": (0.85, 0.75, 0.55, 1.0),
    "body": (0.45, 0.55, 0.75, 1.0),
    "wing": (0.75, 0.75, 0.78, 1.0),
    "foot": (0.9, 0.55, 0.2, 1.0),
}


def _rod_visual(name: str, length: float, radius: float, axis: np.ndarray, material: str):
    """A cylinder from the link origin along unit ``axis`` (x or ±z) of ``length``."""
    import yourdfpy as yd

    if abs(axis[0]) > 0.5:
        rot = _ROT_Z_TO_X
    else:
        rot = np.eye(3)
    return yd.Visual(
        name=name,
        origin=_tf(0.5 * length * axis, rot),
        geometry=yd.Geometry(cylinder=yd.Cylinder(radius=float(radius), length=float(length))),
        material=yd.Material(name=material),
    )


def _frame(name: str, parent: str, xyz) -> tuple[yd.Link, yd.Joint]:
    import yourdfpy as yd

    return (yd.Link(name=name),
            yd.Joint(name=f"{name}_fixed", type="fixed", parent=parent, child=name,
                     origin=_tf(xyz)))


def _revolute(name, parent, child, xyz, axis, lower, upper) -> yd.Joint:
    import yourdfpy as yd

    return yd.Joint(name=name, type="revolute", parent=parent, child=child, origin=_tf(xyz),
                    axis=np.array(axis, dtype=float),
                    limit=yd.Limit(effort=1000.0, velocity=1000.0, lower=float(lower),
                                   upper=float(upper)))


LEG_LIMITS: dict[str, tuple[float, float]] = {
    "tmt": (0.0, math.pi),
    "ankle": (-math.pi, 0.0),
    "knee": (0.0, math.pi),
    "hip": (-math.pi, 0.0),
}
"""Relative-coordinate limits of the leg joints [rad] (the Henry included angles in (0, pi))."""

WING_LIMITS: dict[str, tuple[float, float]] = {
    "shoulder_elevation": (-math.pi / 2, math.pi / 2),
    "shoulder_sweep": (-math.pi / 2, math.pi / 2),
    "shoulder_pitch": (-math.pi / 2, math.pi / 2),
    "elbow": (0.0, 2.8),
    "wrist_flexion": (0.0, 2.8),
    "wrist_twist": (-math.pi / 2, math.pi / 2),
}

# Axis of each wing joint for the LEFT wing (span +z); the right wing flips the ones the
# mirror z -> -z reverses (rotations about x and y), so equal angles are mirror images.
_LEFT_WING_AXES = {
    "shoulder_elevation": (-1.0, 0.0, 0.0),
    "shoulder_sweep": (0.0, 1.0, 0.0),
    "shoulder_pitch": (0.0, 0.0, 1.0),
    "elbow": (0.0, 1.0, 0.0),
    "wrist_flexion": (0.0, -1.0, 0.0),
    "wrist_twist": (0.0, 0.0, 1.0),
}


def _mass_split(morph: Morphology, variant: ModelVariant) -> dict[str, float]:
    m = morph.mass_kg
    legs = {k: (f * m if variant.massive_legs else 0.0)
            for k, f in morph.leg_mass_fractions.items()}
    wing_seg = morph.wing_mass_kg / 3.0 if variant.wings else 0.0
    body = m - sum(legs.values()) - 6 * wing_seg
    return {**legs, "wing_segment": wing_seg, "body": body}


def build_robot(morph: Morphology, variant: ModelVariant = ModelVariant()) -> yd.Robot:
    """The yourdfpy Robot (object model) of one species variant; MorphologyError where a
    link's mass or inertia is not finite (a morphology far outside the plausible ranges)."""
    try:
        robot = _build_robot(morph, variant)
    except OverflowError:
        robot = None
    bad = None if robot is not None else "a segment's inertia overflows"
    for link in robot.links if robot is not None else ():
        i = link.inertial
        if i is not None and not (np.isfinite(i.mass) and np.all(np.isfinite(i.inertia))
                                  and np.all(np.isfinite(i.origin))):
            bad = f"link '{link.name}' has a non-finite mass, inertia or centre of mass"
            break
    if bad is not None:
        raise MorphologyError(f"{bad}: the morphology is far outside a bird's (check the "
                              "segment lengths, mass.total and the body and wing laws)",
                              source=morph.path or morph.name)
    return robot


def _build_robot(morph: Morphology, variant: ModelVariant) -> yd.Robot:
    import yourdfpy as yd

    if variant.slenderness is not None:
        morph = morph.with_slenderness(variant.slenderness)
    masses = _mass_split(morph, variant)
    links: list[yd.Link] = []
    joints: list[yd.Joint] = []
    ex = np.array([1.0, 0.0, 0.0])

    # Foot (root link): origin at the TMT joint, toes on its x axis.
    foot_mass = masses["foot"]
    foot_len = morph.foot_length_m
    foot_extra: tuple[list, list] = ([], [])  # articulated segments, appended last
    if variant.foot == "articulated":
        _articulated_foot(morph, foot_mass, links, joints, foot_extra)
    else:
        foot_inertial = None
        if foot_mass > 0:
            foot_inertial = yd.Inertial(
                origin=_tf((0.5 * (morph.rear_toe_x_m + morph.front_toe_x_m), 0.0, 0.0)),
                mass=foot_mass,
                inertia=_cylinder_inertia(foot_mass, foot_len, _LEG_RADIUS_RATIO * foot_len, 0))
        foot_vis = _rod_visual("foot_visual", foot_len, 0.04 * foot_len, ex, "foot")
        foot_vis.origin[0, 3] += morph.rear_toe_x_m
        links.append(yd.Link(name="foot", inertial=foot_inertial, visuals=[foot_vis]))
        for name, x in ((cv.FRAME_REAR_TOE, morph.rear_toe_x_m), (cv.FRAME_FRONT_TOE, morph.front_toe_x_m),
                        (cv.FRAME_PERCH, 0.0)):
            lk, jt = _frame(name, "foot", (x, 0.0, 0.0))
            links.append(lk)
            joints.append(jt)

    # Leg chain: each segment's frame at its proximal (ground-side) joint, x along it.
    parent, joint_xyz = "foot", (0.0, 0.0, 0.0)
    chain = (("tmt", "tarsometatarsus", morph.tarsometatarsus_m),
             ("ankle", "tibiotarsus", morph.tibiotarsus_m),
             ("knee", "femur", morph.femur_m))
    for joint, seg, length in chain:
        m_seg = masses[seg]
        inertial = None
        if m_seg > 0:
            inertial = yd.Inertial(origin=_tf((0.5 * length, 0.0, 0.0)), mass=m_seg,
                                   inertia=_cylinder_inertia(m_seg, length,
                                                             _LEG_RADIUS_RATIO * length, 0))
        links.append(yd.Link(name=seg, inertial=inertial,
                             visuals=[_rod_visual(f"{seg}_visual", length, 0.06 * length, ex,
                                                  "bone")]))
        lo, hi = LEG_LIMITS[joint]
        joints.append(_revolute(joint, parent, seg, joint_xyz, (0, 0, 1), lo, hi))
        parent, joint_xyz = seg, (length, 0.0, 0.0)

    # Body: frame at the hip, x along the back line; spheroid inertia about the CoG.
    a, b = morph.body_semi_axes_m
    cog = (morph.cog_from_hip_m[0] + variant.cog_shift_m, morph.cog_from_hip_m[1], 0.0)
    mb = masses["body"]
    body_inertia = np.diag([0.4 * mb * b * b, 0.2 * mb * (a * a + b * b), 0.2 * mb * (a * a + b * b)])
    body_visual = yd.Visual(
        name="body_visual",
        origin=_tf((morph.cog_from_hip_m[0], morph.cog_from_hip_m[1], 0.0), _ROT_Z_TO_X),
        geometry=yd.Geometry(cylinder=yd.Cylinder(radius=float(b), length=float(2 * a))),
        material=yd.Material(name="body"))
    links.append(yd.Link(name="body", inertial=yd.Inertial(origin=_tf(cog), mass=mb,
                                                          inertia=body_inertia),
                         visuals=[body_visual]))
    joints.append(_revolute("hip", parent, "body", joint_xyz, (0, 0, 1), *LEG_LIMITS["hip"]))
    lk, jt = _frame(cv.FRAME_BODY_COG, "body", cog)
    links.append(lk)
    joints.append(jt)

    if variant.wings:
        seg_lengths = morph.wing_segment_lengths_m
        m_seg = masses["wing_segment"]
        for side, zsign in (("left", 1.0), ("right", -1.0)):
            sx, sy, sz = morph.shoulder_from_cog_m
            shoulder = (morph.cog_from_hip_m[0] + sx, morph.cog_from_hip_m[1] + sy, zsign * sz)
            span = np.array([0.0, 0.0, zsign])
            axes = {}
            for j, ax in _LEFT_WING_AXES.items():
                ax = np.array(ax)
                if zsign < 0 and (abs(ax[0]) > 0 or abs(ax[1]) > 0):
                    ax = -ax
                axes[j] = ax
            # Joint chain: three shoulder rotations on one point, then elbow, then wrist (2).
            plan = (
                ("shoulder_elevation", f"{side}_shoulder_link1", shoulder, None),
                ("shoulder_sweep", f"{side}_shoulder_link2", (0, 0, 0), None),
                ("shoulder_pitch", f"{side}_humerus", (0, 0, 0), seg_lengths[0]),
                ("elbow", f"{side}_forearm", tuple(seg_lengths[0] * span), seg_lengths[1]),
                ("wrist_flexion", f"{side}_wrist_link", tuple(seg_lengths[1] * span), None),
                ("wrist_twist", f"{side}_hand", (0, 0, 0), seg_lengths[2]),
            )
            parent = "body"
            for j, child, xyz, seg_len in plan:
                inertial, visuals = None, []
                if seg_len is not None:
                    inertial = yd.Inertial(
                        origin=_tf(0.5 * seg_len * span), mass=m_seg,
                        inertia=_cylinder_inertia(m_seg, seg_len, _WING_RADIUS_RATIO * seg_len, 2))
                    visuals = [_rod_visual(f"{child}_visual", seg_len, 0.04 * seg_len, span,
                                           "wing")]
                links.append(yd.Link(name=child, inertial=inertial, visuals=visuals))
                lo, hi = WING_LIMITS[j]
                joints.append(_revolute(f"{side}_{j}", parent, child, xyz, axes[j], lo, hi))
                parent = child

    # the foot's own joints come after the leg and wings, so the model's joint order
    # starts tmt, ankle, knee, hip as for the rigid foot
    links.extend(foot_extra[0])
    joints.extend(foot_extra[1])
    materials = [_material(n, c) for n, c in _MATERIALS.items()]
    return yd.Robot(name=f"{morph.name}{variant.suffix}", links=links, joints=joints,
                    materials=materials)


def _segment_link(name: str, x0: float, x1: float, mass: float) -> yd.Link:
    """A foot segment from x0 to x1 along its frame's x axis (x0 < x1), CoM at mid-length."""
    import yourdfpy as yd

    length = x1 - x0
    inertial = None
    if mass > 0:
        inertial = yd.Inertial(origin=_tf((0.5 * (x0 + x1), 0.0, 0.0)), mass=mass,
                               inertia=_cylinder_inertia(mass, length, _LEG_RADIUS_RATIO * length, 0))
    vis = _rod_visual(f"{name}_visual", length, 0.04 * length, np.array([1.0, 0.0, 0.0]), "foot")
    vis.origin[0, 3] += x0
    return yd.Link(name=name, inertial=inertial, visuals=[vis])


def _articulated_foot(morph: Morphology, foot_mass: float, links: list, joints: list,
                      extra: tuple[list, list]) -> None:
    """Root link (proximal digit III) into links/joints; hallux and distal digit, with
    their joints and contact frames, into ``extra`` (appended after the leg).  The foot
    mass is shared by length."""
    xa, xc = morph.rear_toe_x_m, morph.front_toe_x_m
    x_ip = IP_JOINT_FRACTION * xc
    total = xc - xa
    links.append(_segment_link("foot", 0.0, x_ip, foot_mass * x_ip / total))
    lk, jt = _frame(cv.FRAME_PERCH, "foot", (0.0, 0.0, 0.0))
    links.append(lk)
    joints.append(jt)
    xlinks, xjoints = extra
    lim = FOOT_JOINT_LIMIT_RAD
    xlinks.append(_segment_link("hallux", xa, 0.0, foot_mass * -xa / total))
    xjoints.append(_revolute("toe_hallux", "foot", "hallux", (0.0, 0.0, 0.0), (0, 0, 1), -lim, lim))
    lk, jt = _frame(cv.FRAME_REAR_TOE, "hallux", (xa, 0.0, 0.0))
    xlinks.append(lk)
    xjoints.append(jt)
    xlinks.append(_segment_link("distal_digit", 0.0, xc - x_ip, foot_mass * (xc - x_ip) / total))
    xjoints.append(_revolute("toe_ip", "foot", "distal_digit", (x_ip, 0.0, 0.0), (0, 0, 1), -lim, lim))
    for name, x in ((FRAME_MID_TOE, 0.0), (cv.FRAME_FRONT_TOE, xc - x_ip)):
        lk, jt = _frame(name, "distal_digit", (x, 0.0, 0.0))
        xlinks.append(lk)
        xjoints.append(jt)


def urdf_string(morph: Morphology, variant: ModelVariant = ModelVariant()) -> str:
    """The URDF XML of one species variant (deterministic: same input, same bytes)."""
    import yourdfpy as yd
    from lxml import etree  # yourdfpy's own XML backend

    urdf = yd.URDF(robot=build_robot(morph, variant), build_scene_graph=False,
                   load_meshes=False)
    text = etree.tostring(urdf.write_xml(), pretty_print=True, xml_declaration=True,
                          encoding="utf-8").decode()
    return text.replace('"-0.0 ', '"0.0 ').replace(' -0.0 ', ' 0.0 ').replace(' -0.0"', ' 0.0"')


def urdf_path(species: str, variant: ModelVariant = ModelVariant(), urdf_dir: Path = URDF_DIR) -> Path:
    """Where a species' variant is written: always a plain file name inside ``urdf_dir``."""
    from .morphology import check_species_name

    return Path(urdf_dir) / f"{check_species_name(species)}{variant.suffix}.urdf"


def write_urdfs(species_names, urdf_dir: str | Path) -> list[Path]:
    """Write the committed variants of each species into ``urdf_dir`` (and nowhere else;
    the package's own ``urdf/`` is :data:`URDF_DIR`, given explicitly); returns the paths."""
    from .morphology import load_species

    urdf_dir = Path(urdf_dir)
    morphs = [load_species(name) for name in species_names]  # every input checked first
    seen: dict[str, str] = {}
    for name, morph in zip(species_names, morphs, strict=True):
        if morph.name in seen:
            raise InputError(f"names the same species '{morph.name}' as {seen[morph.name]}: their "
                             "URDF files would overwrite each other; give each its own "
                             "[species] name", source=str(name), field="species.name")
        seen[morph.name] = str(name)
    # every file built before any is written: a morphology that fails writes nothing
    texts = [(urdf_path(morph.name, variant, urdf_dir), urdf_string(morph, variant))
             for morph in morphs for variant in COMMITTED_VARIANTS]
    if urdf_dir.exists() and not urdf_dir.is_dir():
        raise InputError("is not a directory; give a directory for the URDF files",
                         source=str(urdf_dir), field="--out")
    try:
        urdf_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"cannot be created ({err.strerror})", source=str(urdf_dir),
                         field="--out") from None
    out = []
    for p, text in texts:
        tmp = p.with_name(f".{p.name}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, p)  # each file whole or not at all
        out.append(p)
    return out
