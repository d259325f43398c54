"""Whole-body centroidal quantities of a planar joint tree, vectorised over time.

The centroidal engine needs, at every time node of the prescribed motion, the CoM and its
first two derivatives in the root frame, the whole-body inertia about the CoM and its
rate, and the angular momentum of the joint motion about the CoM and its rate (the ten
columns of :func:`avianid.simulate.centroidal._make_dynamics`'s ``p``), plus contact and
body frames.  Pinocchio gives them one configuration at a time (two
``computeCentroidalMomentumTimeVariation`` calls and a few frame queries per node); on a
fixed-step run that is tens of thousands of nodes, and the Python calls around Pinocchio
cost more than the integration itself.

When every joint below the planar root turns about the root's z axis (``JointModelRZ``,
placements rotating about z only: the sagittal legs of the birds), the same quantities
follow from planar kinematics in a few array operations over all nodes at once.  With
body i's CoM at p_i (complex numbers in the root frame, root at rest), angle phi_i, rate
omega_i, acceleration alpha_i, mass m_i and inertia J_i about its CoM (z axis):

    c = sum m_i p_i / m,   I_G = sum J_i + m_i |p_i - c|^2,   I_G' = sum 2 m_i (p_i - c).(p_i' - c')
    h = sum J_i omega_i + m_i (p_i - c) x p_i',   h' = sum J_i alpha_i + m_i (p_i - c) x p_i''

(h' drops the term -c' x sum m_i p_i' = -c' x m c' = 0).  :func:`planar_tree` returns None
for any other model (wings with out-of-plane joints): the engine then asks Pinocchio node
by node.  The two routes agree to rounding: the tests hold them to 1e-10 of each column's
range on the guinea fowl and on test legs (measured: 2e-11 in the inertia's rate, which
Pinocchio's route takes as a difference of two momentum rates; ~1e-15 elsewhere).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

_PLANAR_TOL = 1e-12


@dataclass(frozen=True)
class PlanarTree:
    """A planar joint tree below a planar root (built by :func:`planar_tree`).

    parents: per non-root joint (model order), the index of its parent in this tree (0:
        the root joint); columns: its column of the prescribed joint motion.
    offsets, angles: per tree joint (root first), its placement in its parent's frame as
        a complex translation [m] and an angle [rad].
    masses [kg], levers (complex, in the joint frame) [m], inertias about the CoM (z) [kg
        m^2]: per tree joint's body.
    frames: per requested frame, (tree joint, complex translation [m], angle [rad]).
    """

    parents: tuple[int, ...]
    columns: tuple[int, ...]
    offsets: tuple[complex, ...]
    angles: tuple[float, ...]
    masses: tuple[float, ...]
    levers: tuple[complex, ...]
    inertias: tuple[float, ...]
    frames: tuple[tuple[int, complex, float], ...]


def _planar_placement(placement) -> tuple[complex, float] | None:
    """(translation, angle) of a placement rotating about z only, else None."""
    R = placement.rotation
    if abs(R[2, 2] - 1.0) > _PLANAR_TOL or abs(R[0, 2]) + abs(R[1, 2]) > _PLANAR_TOL:
        return None
    t = placement.translation
    return complex(t[0], t[1]), math.atan2(R[1, 0], R[0, 0])


def planar_tree(model: pin.Model, frame_ids=()) -> PlanarTree | None:
    """The planar tree of ``model`` (joint 1: the planar root, three coordinates, whose
    frame at zero coordinates turns about z only; every later joint a ``JointModelRZ``
    below it with placements turning about z only) and its frames ``frame_ids`` (turning
    about z only on their joints), or None where the model is not such a tree.  Whether
    the root moves as (x, y, theta) is not asked: the quantities are taken with it at
    rest at zero (:func:`avianid.simulate.inputs._check_planar_root` checks the rest)."""
    if model.njoints < 2 or model.joints[1].nq != 3 or model.parents[1] != 0:
        return None
    # the root's frame where the prescribed quantities are taken (root coordinates zero):
    # its placement in the model and, inside a composite joint, the joints' own placements
    data = model.createData()
    pin.forwardKinematics(model, data, np.zeros(model.nq))
    offsets, angles, masses, levers, inertias = [], [], [], [], []
    parents, columns = [], []
    for j in range(1, model.njoints):
        if j > 1:
            if model.joints[j].shortname() != "JointModelRZ" or model.parents[j] < 1:
                return None
            parents.append(model.parents[j] - 1)
            columns.append(model.joints[j].idx_q - 3)
        placement = _planar_placement(data.oMi[1] if j == 1 else model.jointPlacements[j])
        if placement is None:
            return None
        offsets.append(placement[0])
        angles.append(placement[1])
        inertia = model.inertias[j]
        masses.append(float(inertia.mass))
        levers.append(complex(inertia.lever[0], inertia.lever[1]))
        inertias.append(float(inertia.inertia[2, 2]))
    frames = []
    for fid in frame_ids:
        frame = model.frames[fid]
        placement = _planar_placement(frame.placement)
        if placement is None or frame.parentJoint < 1:
            return None
        frames.append((frame.parentJoint - 1, *placement))
    return PlanarTree(tuple(parents), tuple(columns), tuple(offsets), tuple(angles),
                      tuple(masses), tuple(levers), tuple(inertias), tuple(frames))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of a x b for planar vectors as complex numbers."""
    return a.real * b.imag - a.imag * b.real


def world_com(x, y, th, vx, vy, w, c: np.ndarray, cd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The whole-body CoM and its velocity in the world, (n, 2) each, from the root's state
    (x, y, theta) and rates (n,) and the CoM in the root frame ``c`` and its rate there
    ``cd`` (n, 2; :func:`planar_centroidal`'s first four columns):
    G = r + R(theta) c, G' = r' + omega z x R c + R c'."""
    C, S = np.cos(th), np.sin(th)
    cx, cy, cdx, cdy = c[:, 0], c[:, 1], cd[:, 0], cd[:, 1]
    cwx, cwy = C * cx - S * cy, S * cx + C * cy
    com = np.stack([x + cwx, y + cwy], -1)
    com_v = np.stack([vx - w * cwy + C * cdx - S * cdy, vy + w * cwx + S * cdx + C * cdy], -1)
    return com, com_v


def planar_centroidal(tree: PlanarTree, qj: np.ndarray, vj: np.ndarray, aj: np.ndarray):
    """(p (n, 10), frames (n, n_frames, 6)) at n nodes of the joint motion qj, vj, aj
    (n, n_joints) [rad, rad/s, rad/s^2], the root at rest at the origin.

    p: the columns of :func:`avianid.simulate.centroidal._make_dynamics`'s p; frames: per
    frame its position (x, y) [m], velocity (x, y) [m/s], angle [rad] and rate [rad/s] in
    the root frame."""
    n = qj.shape[0]
    zero = np.zeros(n)
    # per tree joint: origin o and its rates, angle phi and its rates (root: at rest)
    o, od, odd = [np.full(n, tree.offsets[0])], [zero.astype(complex)], [zero.astype(complex)]
    phi, om, al = [np.full(n, tree.angles[0])], [zero], [zero]
    for k, (parent, col) in enumerate(zip(tree.parents, tree.columns, strict=True), start=1):
        arm = tree.offsets[k] * np.exp(1j * phi[parent])
        o.append(o[parent] + arm)
        od.append(od[parent] + 1j * om[parent] * arm)
        odd.append(odd[parent] + (1j * al[parent] - om[parent] ** 2) * arm)
        phi.append(phi[parent] + tree.angles[k] + qj[:, col])
        om.append(om[parent] + vj[:, col])
        al.append(al[parent] + aj[:, col])
    m = sum(tree.masses)
    bodies = [k for k, mk in enumerate(tree.masses) if mk > 0.0 or tree.inertias[k] > 0.0]
    pos, vel, acc = [], [], []
    for k in bodies:
        arm = tree.levers[k] * np.exp(1j * phi[k])
        pos.append(o[k] + arm)
        vel.append(od[k] + 1j * om[k] * arm)
        acc.append(odd[k] + (1j * al[k] - om[k] ** 2) * arm)
    c = sum(tree.masses[k] * p for k, p in zip(bodies, pos, strict=True)) / m
    cd = sum(tree.masses[k] * v for k, v in zip(bodies, vel, strict=True)) / m
    cdd = sum(tree.masses[k] * a for k, a in zip(bodies, acc, strict=True)) / m
    inertia = np.zeros(n)
    inertia_rate = np.zeros(n)
    h = np.zeros(n)
    h_rate = np.zeros(n)
    for k, p, v, a in zip(bodies, pos, vel, acc, strict=True):
        mk, jk = tree.masses[k], tree.inertias[k]
        r = p - c
        inertia += jk + mk * (r.real ** 2 + r.imag ** 2)
        dv = v - cd
        inertia_rate += 2.0 * mk * (r.real * dv.real + r.imag * dv.imag)
        h += jk * om[k] + mk * _cross(r, v)
        h_rate += jk * al[k] + mk * _cross(r, a)
    P = np.stack([c.real, c.imag, cd.real, cd.imag, cdd.real, cdd.imag,
                  inertia, inertia_rate, h, h_rate], axis=1)
    frames = np.empty((n, len(tree.frames), 6))
    for i, (k, offset, angle) in enumerate(tree.frames):
        arm = offset * np.exp(1j * phi[k])
        fp, fv = o[k] + arm, od[k] + 1j * om[k] * arm
        a = phi[k] + angle
        frames[:, i] = np.stack([fp.real, fp.imag, fv.real, fv.imag,
                                 np.arctan2(np.sin(a), np.cos(a)), om[k]], axis=1)
    return P, frames
