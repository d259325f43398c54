"""Morphology -> OpenSim model (``.osim``), the same tree as the URDF (:mod:`avianid.model.urdf`).

The model is read off the URDF's own object model (:func:`avianid.model.urdf.build_robot`),
so both files describe one tree: every link that a revolute joint moves is an OpenSim
``Body`` with the URDF's mass, centre of mass and inertia; every revolute joint is a
``PinJoint`` at the URDF joint's origin, its frames turned so that their z axis is the URDF
joint axis; every fixed frame (toes, perch contact, body CoG) is a ``PhysicalOffsetFrame``
on its link.  The root link (the foot) hangs from the ground on a ``PlanarJoint``
``root_joint`` with coordinates ``root_pitch`` (rotation about z), ``root_x`` and
``root_y`` (translations along ground x and y), as the Pinocchio ground model's planar
root: held at zero, its generalised forces are the support's reaction (F_x, F_y, and M_z
about the TMT joint), which is how a perch trial's reactions are read out of OpenSim's
inverse dynamics.

Links without mass (the paper's massless legs, the wing's intermediate joint links) get
:data:`NEGLIGIBLE_MASS_KG` at their origin with inertia :data:`NEGLIGIBLE_INERTIA_KG_M2`
about each axis: OpenSim 4.6 rejects a chain of massless bodies.  Their weight and inertial
forces change the perch reactions by less than 1e-11 of the bird's weight and the moments
by less than 1e-9 of m g L_max (``tests/test_opensim_export.py`` measures both),
and the .osim's total mass exceeds the URDF's by the count of such links times that mass
(:func:`negligible_mass_links`).

Written with :mod:`xml.etree.ElementTree`; no OpenSim installation is needed to write one.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from .. import conventions as cv
from ..errors import InputError
from .morphology import Morphology
from .urdf import ModelVariant, build_robot

NEGLIGIBLE_MASS_KG = 1e-14
"""Mass given to every massless link in the .osim and MJCF models [kg]."""
NEGLIGIBLE_INERTIA_KG_M2 = 2e-15
"""Principal moment of inertia of those links about each axis [kg m^2] (MuJoCo refuses
moving bodies with a moment of inertia below its mjMINVAL, 1e-15)."""

ROOT_JOINT = "root_joint"
ROOT_COORDINATES: tuple[str, ...] = ("root_pitch", "root_x", "root_y")
"""The planar root's coordinates in OpenSim's order (rotation about z, then translations
along ground x and y); the avianid ground model's q[:3] is (root_x, root_y, root_pitch)."""
ROOT_TRANSLATION_RANGE_M = 10.0
OPENSIM_DOCUMENT_VERSION = "40000"


def _vec(values) -> str:
    return " ".join(repr(float(x)) for x in values)


def _sub(parent: ET.Element, tag: str, text=None, **attrs) -> ET.Element:
    el = ET.SubElement(parent, tag, attrs)
    if text is not None:
        el.text = text if isinstance(text, str) else _vec(np.atleast_1d(text))
    return el


def axis_frame_orientation(axis) -> tuple[float, float, float]:
    """OpenSim's X-Y-Z body-fixed angles [rad] of a rotation that takes +z to unit ``axis``."""
    a = np.asarray(axis, dtype=float)
    n = float(np.linalg.norm(a))
    if not math.isfinite(n) or n == 0.0:
        raise InputError(f"joint axis {a.tolist()} has no direction", field="axis")
    a = a / n
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ a)
    if c < -1.0 + 1e-12:
        R = np.diag([1.0, -1.0, -1.0])  # half turn about x
    else:
        k = np.cross(z, a)
        K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        R = np.eye(3) + K + K @ K / (1.0 + c)
    # R = Rx(a1) Ry(a2) Rz(a3)
    a2 = math.asin(max(-1.0, min(1.0, R[0, 2])))
    a1 = math.atan2(-R[1, 2], R[2, 2])
    a3 = math.atan2(-R[0, 1], R[0, 0])
    return a1, a2, a3


def _check_tree(robot) -> tuple[str, dict, dict]:
    """Root link, joint of each child link, and the fixed frames of each link."""
    links = {lk.name: lk for lk in robot.links}
    children = {j.child for j in robot.joints}
    roots = [n for n in links if n not in children]
    if len(roots) != 1:
        raise InputError(f"the URDF tree must have one root link, found {roots}", field="urdf")
    moving, frames = {}, {}
    for j in robot.joints:
        if j.type == "revolute":
            moving[j.child] = j
        elif j.type == "fixed":
            if links[j.child].inertial is not None and links[j.child].inertial.mass > 0:
                raise InputError(f"link '{j.child}' is welded (fixed joint) and has mass; "
                                 "only massless fixed frames are supported", field=j.name)
            frames.setdefault(j.parent, []).append(j)
        else:
            raise InputError(f"joint type '{j.type}' is not supported (revolute or fixed)",
                             field=j.name)
        if not np.allclose(j.origin[:3, :3], np.eye(3)):
            raise InputError("rotated joint origins are not supported", field=j.name)
    return roots[0], moving, frames


def negligible_mass_links(morph: Morphology, variant: ModelVariant | None = None) -> tuple[str, ...]:
    """The links that are massless in the URDF and carry :data:`NEGLIGIBLE_MASS_KG` in the
    .osim and MJCF models."""
    robot = build_robot(morph, variant or ModelVariant())
    root, moving, _ = _check_tree(robot)
    bodies = [root] + list(moving)
    links = {lk.name: lk for lk in robot.links}
    return tuple(n for n in bodies if links[n].inertial is None or links[n].inertial.mass <= 0)


def body_inertials(robot) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """Mass [kg], CoM (3,) [m] and inertia about the CoM (3, 3) [kg m^2] of each body (the
    root link and every link moved by a revolute joint), massless ones made negligible."""
    root, moving, _ = _check_tree(robot)
    links = {lk.name: lk for lk in robot.links}
    out = {}
    for name in [root] + list(moving):
        inertial = links[name].inertial
        if inertial is None or inertial.mass <= 0:
            out[name] = (NEGLIGIBLE_MASS_KG, np.zeros(3), NEGLIGIBLE_INERTIA_KG_M2 * np.eye(3))
            continue
        if not np.allclose(inertial.origin[:3, :3], np.eye(3)):
            raise InputError("rotated inertial frames are not supported", field=name)
        out[name] = (float(inertial.mass), np.array(inertial.origin[:3, 3], dtype=float),
                     np.array(inertial.inertia, dtype=float))
    return out


def _coordinate(parent: ET.Element, name: str, lo: float, hi: float) -> None:
    c = _sub(parent, "Coordinate", name=name)
    _sub(c, "default_value", "0")
    _sub(c, "default_speed_value", "0")
    _sub(c, "range", (lo, hi))
    _sub(c, "clamped", "false")
    _sub(c, "locked", "false")


def _offset_frame(parent: ET.Element, name: str, socket: str, xyz, orientation=(0, 0, 0)) -> None:
    f = _sub(parent, "PhysicalOffsetFrame", name=name)
    _sub(f, "socket_parent", socket)
    _sub(f, "translation", xyz)
    _sub(f, "orientation", orientation)


def osim_tree(robot, *, gravity=cv.GRAVITY_WORLD) -> ET.ElementTree:
    """The OpenSim document (an ElementTree) of a yourdfpy Robot (see the module docstring)."""
    root, moving, frames = _check_tree(robot)
    inertials = body_inertials(robot)
    doc = ET.Element("OpenSimDocument", Version=OPENSIM_DOCUMENT_VERSION)
    model = _sub(doc, "Model", name=robot.name)
    _sub(model, "credits", "generated by avianid from the species morphology (same tree as "
         "its URDF); massless links carry a negligible mass")
    _sub(model, "length_units", "meters")
    _sub(model, "force_units", "N")
    _sub(model, "gravity", gravity)
    _sub(model, "Ground", name="ground")

    bodyset = _sub(_sub(model, "BodySet", name="bodyset"), "objects")
    for name, (mass, com, inertia) in inertials.items():
        b = _sub(bodyset, "Body", name=name)
        _sub(b, "mass", repr(mass))
        _sub(b, "mass_center", com)
        _sub(b, "inertia", (inertia[0, 0], inertia[1, 1], inertia[2, 2],
                            inertia[0, 1], inertia[0, 2], inertia[1, 2]))
        if frames.get(name):
            comps = _sub(b, "components")
            for j in frames[name]:
                _offset_frame(comps, j.child, "..", j.origin[:3, 3])

    joints = _sub(_sub(model, "JointSet", name="jointset"), "objects")
    pj = _sub(joints, "PlanarJoint", name=ROOT_JOINT)
    _sub(pj, "socket_parent_frame", "ground_offset")
    _sub(pj, "socket_child_frame", f"{root}_offset")
    coords = _sub(pj, "coordinates")
    big = ROOT_TRANSLATION_RANGE_M
    for name, lo, hi in ((ROOT_COORDINATES[0], -math.pi, math.pi),
                         (ROOT_COORDINATES[1], -big, big), (ROOT_COORDINATES[2], -big, big)):
        _coordinate(coords, name, lo, hi)
    fr = _sub(pj, "frames")
    _offset_frame(fr, "ground_offset", "/ground", (0, 0, 0))
    _offset_frame(fr, f"{root}_offset", f"/bodyset/{root}", (0, 0, 0))

    for child, j in moving.items():
        orient = axis_frame_orientation(j.axis)
        pin = _sub(joints, "PinJoint", name=j.name)
        _sub(pin, "socket_parent_frame", f"{j.parent}_offset")
        _sub(pin, "socket_child_frame", f"{child}_offset")
        coords = _sub(pin, "coordinates")
        lim = j.limit
        _coordinate(coords, j.name, float(lim.lower), float(lim.upper))
        fr = _sub(pin, "frames")
        _offset_frame(fr, f"{j.parent}_offset", f"/bodyset/{j.parent}", j.origin[:3, 3], orient)
        _offset_frame(fr, f"{child}_offset", f"/bodyset/{child}", (0, 0, 0), orient)
    ET.indent(doc, space="  ")
    return ET.ElementTree(doc)


def osim_string(morph: Morphology, variant: ModelVariant | None = None) -> str:
    """The .osim XML of one species variant (deterministic)."""
    tree = osim_tree(build_robot(morph, variant or ModelVariant()))
    return ET.tostring(tree.getroot(), encoding="unicode", xml_declaration=True) + "\n"


def coordinate_names(morph: Morphology, variant: ModelVariant | None = None) -> tuple[str, ...]:
    """Every coordinate of the .osim model: the root's, then the joints' in URDF order."""
    _, moving, _ = _check_tree(build_robot(morph, variant or ModelVariant()))
    return ROOT_COORDINATES + tuple(j.name for j in moving.values())


__all__ = ["NEGLIGIBLE_INERTIA_KG_M2", "NEGLIGIBLE_MASS_KG", "ROOT_COORDINATES", "ROOT_JOINT",
           "axis_frame_orientation", "body_inertials", "coordinate_names",
           "negligible_mass_links", "osim_string", "osim_tree"]
