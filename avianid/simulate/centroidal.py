"""The centroidal engine: prescribed joint motion, free planar root (paper section 3).

The prescribed joint motion drives every non-root joint exactly; the planar root
(x, y, theta) of the root link (the foot) is free and moves under gravity and the ground
forces of the named contact frames (:mod:`avianid.dynamics.contact`).  Any Pinocchio model whose
first joint is a planar composite (PX, PY, RZ) works, not only the birds.

Equations.  With joint accelerations prescribed, the root accelerations solve the root
rows of the equations of motion, ``M_rr a_r = sum_c J_rc^T f_c - (b_r + M_rj a_j)``.  The
engine evaluates these rows in their centroidal form, which is the same three equations
written with whole-body quantities (Newton-Euler for the whole system):

    m G''        = m g + sum f_c                                   (2 rows)
    d/dt H_G,z   = sum (p_c - G) x f_c,   H_G,z = I_G(t) omega + h(t)   (1 row)

G = r + R(theta) c(t) is the centre of mass, c(t) its position in the root frame; I_G(t)
the whole-body inertia about G (z axis) and h(t) the angular momentum of the joint motion
about G with the root at rest -- all functions of the prescribed joint motion only, so
they are computed once per time node before the loop, and each dynamics evaluation is a
few dozen flops.  For a planar joint tree (the birds' legs) all nodes are computed at
once from planar kinematics (:mod:`avianid.simulate.planar_centroidal`); otherwise node
by node with Pinocchio (``computeCentroidalMomentumTimeVariation``), where for
out-of-plane joints (wings) only the z-components enter; the planar root takes up the
rest.  The two routes agree to rounding (tests).  :func:`root_acceleration_partitioned` is
the textbook RNEA + CRBA partition; the tests check that the two agree.

The run of this engine (integration loops, outputs) is :mod:`avianid.simulate.centroidal_run`.
Sign conventions and frames: :mod:`avianid.conventions` (x forward, y up, nose-up
positive); gravity is ``conventions.G`` along -y whatever ``model.gravity`` says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, G
from ..dynamics.contact import ContactLaw
from ..errors import InputError
from .inputs import (
    _body_frame_id,
    _check_planar_root,
    _frame_ids,
    _model_mass,
    _motion_columns,
    resolve_contact,
)
from .planar_centroidal import planar_centroidal, planar_tree
from .settings import PrescribedMotion


def _make_dynamics(mass: float, forces):
    """The hybrid root dynamics as a closure (pure; floats or numpy arrays alike).

    dynamics(x, y, th, vx, vy, w, p, geo, aux=None) -> (xdot, ydot, thdot, ax, ay, alpha)
    p = (cx, cy, cdx, cdy, cddx, cddy, I, Idot, h, hdot): root-frame CoM position and its
    first two derivatives [m, m/s, m/s^2], whole-body inertia about the CoM [kg m^2], its
    rate, angular momentum of the joint motion about the CoM [kg m^2/s] and its rate.
    geo: per contact (lx, ly, ulx, uly), point position and velocity in the root frame
    due to the joints.  aux, if a list, receives per contact (px, py, vt, f_t, f_n).
    """
    inv_m = 1.0 / mass

    def dynamics(x, y, th, vx, vy, w, p, geo, aux=None, cos=math.cos, sin=math.sin):
        cx, cy, cdx, cdy, cddx, cddy, inertia, inertia_dot, h, h_dot = p
        C = cos(th)
        S = sin(th)
        Fx = 0.0
        Fy = 0.0
        Mr = 0.0  # moment of the ground forces about the root origin
        for lx, ly, ulx, uly in geo:
            rx = C * lx - S * ly
            ry = S * lx + C * ly
            vtx = vx - w * ry + C * ulx - S * uly
            vty = vy + w * rx + S * ulx + C * uly
            ft, fn = forces(-(y + ry), -vty, vtx)
            Fx = Fx + ft
            Fy = Fy + fn
            Mr = Mr + rx * fn - ry * ft
            if aux is not None:
                aux.append((x + rx, y + ry, vtx, ft, fn))
        cwx = C * cx - S * cy
        cwy = S * cx + C * cy
        cdwx = C * cdx - S * cdy
        cdwy = S * cdx + C * cdy
        # d/dt (I w + h) = moment about G of the ground forces (gravity has none)
        al = (Mr - (cwx * Fy - cwy * Fx) - inertia_dot * w - h_dot) / inertia
        w2 = w * w
        ax = Fx * inv_m + al * cwy + w2 * cwx + 2.0 * w * cdwy - (C * cddx - S * cddy)
        ay = Fy * inv_m - G - al * cwx + w2 * cwy - 2.0 * w * cdwx - (S * cddx + C * cddy)
        return vx, vy, w, ax, ay, al

    return dynamics


def _make_dynamics_two_fixed(mass: float, forces, geo):
    """:func:`_make_dynamics` for two contact points fixed on the root (``geo``: their
    rows (lx, ly, 0, 0)), the contact loop written out (the RK4 and Dormand-Prince loops'
    fast path; the same arithmetic without the zero joint-velocity terms, so the same
    values up to the sign of a zero).  The ``geo`` argument of the returned function is
    ignored."""
    inv_m = 1.0 / mass
    (ax_, ay_, ua, va), (bx_, by_, ub, vb) = geo
    if ua or va or ub or vb:
        raise ValueError("contacts fixed on the root have zero velocity in the root frame")

    def dynamics(x, y, th, vx, vy, w, p, geo=None, aux=None):
        cx, cy, cdx, cdy, cddx, cddy, inertia, inertia_dot, h, h_dot = p
        C = math.cos(th)
        S = math.sin(th)
        rx1 = C * ax_ - S * ay_
        ry1 = S * ax_ + C * ay_
        vtx1 = vx - w * ry1
        ft1, fn1 = forces(-(y + ry1), -(vy + w * rx1), vtx1)
        rx2 = C * bx_ - S * by_
        ry2 = S * bx_ + C * by_
        vtx2 = vx - w * ry2
        ft2, fn2 = forces(-(y + ry2), -(vy + w * rx2), vtx2)
        if aux is not None:
            aux.append((x + rx1, y + ry1, vtx1, ft1, fn1))
            aux.append((x + rx2, y + ry2, vtx2, ft2, fn2))
        Fx = ft1 + ft2
        Fy = fn1 + fn2
        Mr = rx1 * fn1 - ry1 * ft1 + rx2 * fn2 - ry2 * ft2  # the generic loop's order
        cwx = C * cx - S * cy
        cwy = S * cx + C * cy
        cdwx = C * cdx - S * cdy
        cdwy = S * cdx + C * cdy
        al = (Mr - (cwx * Fy - cwy * Fx) - inertia_dot * w - h_dot) / inertia
        w2 = w * w
        ax = Fx * inv_m + al * cwy + w2 * cwx + 2.0 * w * cdwy - (C * cddx - S * cddy)
        ay = Fy * inv_m - G - al * cwx + w2 * cwy - 2.0 * w * cdwx - (S * cddx + C * cddy)
        return vx, vy, w, ax, ay, al

    return dynamics


def root_acceleration_partitioned(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, a_joints: np.ndarray, root_force: np.ndarray
) -> np.ndarray:
    """Root accelerations from the partitioned equations of motion (reference method).

    M_rr a_r = Q_r - (b_r + M_rj a_j): RNEA with zero root acceleration gives the bracket,
    CRBA the 3x3 block.  q (nq,), v (nv,) full; a_joints (nv - 3,); root_force (3,) the
    generalised ground force on (x, y, theta) = (F_x, F_y, moment about the root origin).
    ``model.gravity`` must be (0, -G, 0) for this to match :func:`simulate`.
    """
    a = np.concatenate([np.zeros(3), np.asarray(a_joints, dtype=float)])
    tau = pin.rnea(model, data, q, v, a)
    M = pin.crba(model, data, q)
    Mrr = np.triu(M[:3, :3]) + np.triu(M[:3, :3], 1).T  # crba fills the upper triangle
    return np.linalg.solve(Mrr, np.asarray(root_force, dtype=float) - tau[:3])


@dataclass(frozen=True)
class _Prescribed:
    """Prescribed quantities at n times: p (n, 10) as in ``_make_dynamics``; geo
    (n, nc, 4); qj, vj (n, nj) in model joint order; body (n, 2) body-frame pitch and
    pitch rate relative to the root [rad, rad/s] or None."""

    p: np.ndarray
    geo: np.ndarray
    qj: np.ndarray
    vj: np.ndarray
    body: np.ndarray | None


PLANAR_MIN_NODES = 8
"""Fewest time nodes evaluated by the vectorised planar route: its hundred-odd array
operations cost about as much as Pinocchio's route at 4-8 nodes (measured), so a run's
single nodes (its start, its take-off) go node by node."""


class _Engine:
    """Model + motion + contacts: validation and the Pinocchio side (private)."""

    def __init__(
        self,
        model: pin.Model,
        motion: PrescribedMotion,
        contact_frames: tuple[str, ...],
        body_frame: str | None,
    ):
        self.model = model
        self.data = model.createData()
        _check_planar_root(model, self.data)
        self.motion = motion
        names = list(model.names)
        joint_names = names[2:]
        motion_names = tuple(motion.joint_names)
        missing = [j for j in joint_names if j not in motion_names]
        if missing:
            raise InputError(
                f"the motion lacks model joint(s) {', '.join(missing)}; it has: "
                f"{', '.join(motion_names) or '(none)'}",
                field=missing[0],
                value=missing,
            )
        self.joint_names = tuple(joint_names)
        self.motion_columns = np.array([motion_names.index(j) for j in joint_names], dtype=int)
        self.mass = _model_mass(model)
        self.contact_names = tuple(contact_frames)
        self.contact_ids = _frame_ids(model, contact_frames)
        self.contact_on_root = all(model.frames[i].parentJoint == 1 for i in self.contact_ids)
        if self.contact_on_root:
            # fixed on the foot: position in the root frame is constant, velocity zero
            self.geo_const = tuple(
                (
                    float(model.frames[i].placement.translation[0]),
                    float(model.frames[i].placement.translation[1]),
                    0.0,
                    0.0,
                )
                for i in self.contact_ids
            )
        else:
            self.geo_const = None
        self.body_id = _body_frame_id(model, body_frame)
        self._checked_motion = False
        # all nodes at once where the joints below the root are planar (else Pinocchio)
        frames = self.contact_ids + ([self.body_id] if self.body_id is not None else [])
        self._tree = planar_tree(model, frames)

    # -- prescribed motion ----------------------------------------------------------

    def joint_motion(self, times: np.ndarray):
        out = _motion_columns(self.motion, times, self.motion_columns, not self._checked_motion)
        self._checked_motion = True
        return out

    def prescribed(self, times: np.ndarray, body: bool = False) -> _Prescribed:
        """Evaluate the motion and its whole-body quantities at ``times`` (n,)."""
        times = np.asarray(times, dtype=float)
        qj, vj, aj = self.joint_motion(times)
        if self._tree is not None and len(times) >= PLANAR_MIN_NODES:
            return self._prescribed_planar(times, qj, vj, aj, body)
        model, data = self.model, self.data
        n = len(times)
        nc = len(self.contact_ids)
        cmtv = pin.computeCentroidalMomentumTimeVariation
        m = self.mass
        q = np.zeros(model.nq)
        v = np.zeros(model.nv)
        a = np.zeros(model.nv)
        rows = [None] * n
        moving = self.geo_const is None
        geo = np.empty((n, nc, 4)) if moving else np.broadcast_to(np.array(self.geo_const), (n, nc, 4))
        body_out = np.empty((n, 2)) if (body and self.body_id is not None) else None
        lwa = pin.LOCAL_WORLD_ALIGNED
        for k in range(n):
            q[3:] = qj[k]
            v[3:] = vj[k]
            a[3:] = aj[k]
            v[2] = 0.0
            cmtv(model, data, q, v, a)
            c = data.com[0].tolist()
            hg = data.hg.vector.tolist()
            dhg = data.dhg.vector.tolist()
            if moving:
                for i, fid in enumerate(self.contact_ids):
                    pin.updateFramePlacement(model, data, fid)
                    pos = data.oMf[fid].translation
                    vel = pin.getFrameVelocity(model, data, fid, lwa).linear
                    geo[k, i] = (pos[0], pos[1], vel[0], vel[1])
            if body_out is not None:
                pin.updateFramePlacement(model, data, self.body_id)
                R = data.oMf[self.body_id].rotation
                body_out[k, 0] = math.atan2(R[1, 0], R[0, 0])
                body_out[k, 1] = pin.getFrameVelocity(model, data, self.body_id, lwa).angular[2]
            # a unit root pitch rate separates I_G (and its rate) from h (and its rate):
            # H_z = I_G w + h exactly, and d/dt H_z = I_G' w + h' at zero pitch acceleration
            v[2] = 1.0
            cmtv(model, data, q, v, a)
            hg1 = data.hg.vector[5]
            dhg1 = data.dhg.vector[5]
            rows[k] = (
                c[0],
                c[1],
                hg[0] / m,
                hg[1] / m,
                dhg[0] / m,
                dhg[1] / m,
                hg1 - hg[5],
                dhg1 - dhg[5],
                hg[5],
                dhg[5],
            )
        p = np.array(rows, dtype=float).reshape(n, 10)
        self._check_inertia(times, p)
        return _Prescribed(p=p, geo=np.array(geo), qj=qj, vj=vj, body=body_out)

    def _prescribed_planar(self, times, qj, vj, aj, body: bool) -> _Prescribed:
        """:meth:`prescribed` for a planar tree, all nodes at once
        (:mod:`avianid.simulate.planar_centroidal`)."""
        p, frames = planar_centroidal(self._tree, qj, vj, aj)
        self._check_inertia(times, p)
        nc = len(self.contact_ids)
        if self.geo_const is None:
            geo = np.ascontiguousarray(frames[:, :nc, :4])
        else:
            geo = np.array(np.broadcast_to(np.array(self.geo_const), (len(times), nc, 4)))
        body_out = frames[:, nc, 4:6].copy() if (body and self.body_id is not None) else None
        return _Prescribed(p=p, geo=geo, qj=qj, vj=vj, body=body_out)

    def _check_inertia(self, times, p) -> None:
        """InputError where the whole-body inertia about the CoM (p's column 6) is zero."""
        if np.any(p[:, 6] <= 1e-12 * self.mass):
            t_bad = times[np.argmax(p[:, 6] <= 1e-12 * self.mass)]
            raise InputError(
                f"the whole-body inertia about the CoM is zero at t = {t_bad:.6g}"
                " s, so the root pitch is undetermined; give a body inertia",
                field="inertia",
            )


def static_equilibrium(
    model: pin.Model,
    motion: PrescribedMotion,
    contact: ContactLaw | str | float = "firm",
    *,
    contact_frames: tuple[str, ...] = (FRAME_REAR_TOE, FRAME_FRONT_TOE),
    t_s: float | None = None,
    root_x_m: float = 0.0,
) -> np.ndarray:
    """Root (x, y, theta) [m, m, rad] at which the two contact springs alone hold the
    body at rest in its posture at ``t_s`` (default motion.t_start).

    Solves vertical force balance and moment balance about the CoM for the two normal
    forces, then the root height and pitch giving those penetrations.  Raises InputError
    when the CoM is not above the foot (no non-negative spring forces exist).
    """
    engine = _Engine(model, motion, tuple(contact_frames), None)
    law = resolve_contact(contact, engine.mass, len(engine.contact_ids))
    t0 = motion.t_start if t_s is None else t_s
    pre = engine.prescribed(np.array([float(t0)]))
    return _equilibrium(engine, law, pre, float(root_x_m))


def _equilibrium(engine: _Engine, law: ContactLaw, pre: _Prescribed, root_x: float):
    if len(engine.contact_ids) != 2:
        raise InputError(
            "the static equilibrium start is defined for two contact points; pass initial_state",
            field="contact_frames",
        )
    cx, cy = pre.p[0, 0], pre.p[0, 1]
    pa, pc = pre.geo[0, 0, :2], pre.geo[0, 1, :2]
    if pa[0] > pc[0]:
        pa, pc = pc, pa
    d = pc - pa
    L = math.hypot(d[0], d[1])
    phi0 = math.atan2(d[1], d[0])
    weight = engine.mass * G
    th = 0.0
    for _ in range(100):
        C, S = math.cos(th), math.sin(th)
        xg = C * cx - S * cy
        xa = C * pa[0] - S * pa[1]
        xc = C * pc[0] - S * pc[1]
        if not xa < xg < xc:
            raise InputError(
                f"the centre of mass (x = {xg:+.4f} m from the root) is not above the foot "
                f"(toes at {xa:+.4f} and {xc:+.4f} m): no static equilibrium on the springs",
                field="initial posture",
                value=xg,
            )
        f_front = weight * (xg - xa) / (xc - xa)
        f_rear = weight - f_front
        da = law.static_penetration(f_rear)
        dc = law.static_penetration(f_front)
        s = (da - dc) / L
        if abs(s) >= 1.0:
            raise InputError("the contact is too soft to hold the body on the foot", field="contact")
        th_new = math.asin(s) - phi0
        if abs(th_new - th) < 1e-15:
            th = th_new
            break
        th = th_new
    C, S = math.cos(th), math.sin(th)
    y = -da - (S * pa[0] + C * pa[1])
    return np.array([root_x, y, th])
