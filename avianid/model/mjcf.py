"""Morphology -> MuJoCo model (MJCF XML), the same tree as the URDF (:mod:`avianid.model.urdf`).

Read off the URDF's object model (:func:`avianid.model.urdf.build_robot`), as the .osim
writer (:mod:`avianid.model.osim`) is: every link a revolute joint moves is a ``body`` at
the joint's origin with one ``hinge`` about the URDF axis (its limits as ``range``); the
URDF's mass, CoM and inertia as the body's ``inertial``; fixed frames (toes, perch
contact, body CoG) as ``site``; the visual cylinders as ``geom`` that take part in no
contact and carry no mass (``inertiafromgeom="false"``).  The root link (the foot) moves on
three joints ``root_x``, ``root_y`` (slides along world x and y) and ``root_pitch`` (hinge
about z), the avianid ground model's planar root: held at zero, ``mj_inverse``'s
``qfrc_inverse`` of these three is the support's reaction (F_x, F_y, M_z about the TMT
joint).  Massless links get :data:`avianid.model.osim.NEGLIGIBLE_MASS_KG` (MuJoCo, like
OpenSim, refuses moving bodies without mass).  Gravity is the world's -y.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from .. import conventions as cv
from .morphology import Morphology
from .osim import _check_tree, _vec, body_inertials
from .urdf import ModelVariant, build_robot

ROOT_JOINTS: tuple[str, ...] = ("root_x", "root_y", "root_pitch")
"""The planar root's MuJoCo joints, in qpos order (as the avianid ground model's q[:3])."""


def _geoms(body: ET.Element, link) -> None:
    for vis in link.visuals or ():
        cyl = vis.geometry.cylinder if vis.geometry is not None else None
        if cyl is None:
            continue
        T = np.asarray(vis.origin, dtype=float)
        half = 0.5 * float(cyl.length) * T[:3, 2]
        ET.SubElement(body, "geom", name=vis.name or f"{link.name}_visual", type="cylinder",
                      size=repr(float(cyl.radius)),
                      fromto=_vec(np.r_[T[:3, 3] - half, T[:3, 3] + half]),
                      contype="0", conaffinity="0", group="1")


def mjcf_tree(robot, *, gravity=cv.GRAVITY_WORLD) -> ET.ElementTree:
    """The MJCF document of a yourdfpy Robot (see the module docstring)."""
    root, moving, frames = _check_tree(robot)
    inertials = body_inertials(robot)
    links = {lk.name: lk for lk in robot.links}
    doc = ET.Element("mujoco", model=robot.name)
    ET.SubElement(doc, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    ET.SubElement(doc, "option", gravity=_vec(gravity))
    world = ET.SubElement(doc, "worldbody")
    children: dict[str, list] = {}
    for child, j in moving.items():
        children.setdefault(j.parent, []).append((child, j))

    def add(parent_el: ET.Element, name: str, joint) -> None:
        pos = (0.0, 0.0, 0.0) if joint is None else joint.origin[:3, 3]
        body = ET.SubElement(parent_el, "body", name=name, pos=_vec(pos))
        if joint is None:
            ET.SubElement(body, "joint", name="root_x", type="slide", axis="1 0 0")
            ET.SubElement(body, "joint", name="root_y", type="slide", axis="0 1 0")
            ET.SubElement(body, "joint", name="root_pitch", type="hinge", axis="0 0 1")
        else:
            ET.SubElement(body, "joint", name=joint.name, type="hinge", axis=_vec(joint.axis),
                          range=_vec((joint.limit.lower, joint.limit.upper)))
        mass, com, inertia = inertials[name]
        if np.count_nonzero(inertia - np.diag(np.diag(inertia))) == 0:
            # MuJoCo checks a full inertia's eigenvalues against a larger bound than mjMINVAL
            ET.SubElement(body, "inertial", pos=_vec(com), mass=repr(mass),
                          diaginertia=_vec(np.diag(inertia)))
        else:
            ET.SubElement(body, "inertial", pos=_vec(com), mass=repr(mass),
                          fullinertia=_vec((inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                            inertia[0, 1], inertia[0, 2], inertia[1, 2])))
        _geoms(body, links[name])
        for fj in frames.get(name, ()):
            ET.SubElement(body, "site", name=fj.child, pos=_vec(fj.origin[:3, 3]))
        for child, j in children.get(name, ()):
            add(body, child, j)

    add(world, root, None)
    ET.indent(doc, space="  ")
    return ET.ElementTree(doc)


def mjcf_string(morph: Morphology, variant: ModelVariant | None = None) -> str:
    """The MJCF XML of one species variant (deterministic)."""
    tree = mjcf_tree(build_robot(morph, variant or ModelVariant()))
    return ET.tostring(tree.getroot(), encoding="unicode") + "\n"


__all__ = ["ROOT_JOINTS", "mjcf_string", "mjcf_tree"]
