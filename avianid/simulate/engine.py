"""Hybrid forward dynamics of a planar-rooted model on compliant ground (paper section 3).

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
they are computed with Pinocchio (``computeCentroidalMomentumTimeVariation``) once per
time node before the loop, and each dynamics evaluation is a few dozen flops.  For
out-of-plane joints (wings) only the z-components enter; the planar root takes up the
rest.  :func:`root_acceleration_partitioned` is the textbook RNEA + CRBA partition; the
tests check that the two agree.

Integrators.  ``"rk4"``: classical fixed-step Runge-Kutta (the paper: 1e-5 s).
``"adaptive"``: Dormand-Prince 5(4) with error control and dense output; the switches of
the contact law (a contact point entering or leaving the ground, loading or unloading:
where the force is not smooth) are located as events by bisection on the dense output
and crossed within ``event_tolerance_s``, so no step straddles a force kink.

Dynamic runs (GitHub issue 8: ``actuation`` "pd" / "elastic", or ``passive_joints`` such
as the articulated foot's).  Every coordinate not prescribed is a state, driven by a
torque law (:mod:`avianid.dynamics.actuation`): full forward dynamics with Pinocchio's ABA and the
contact forces as external forces on their links, or, when some joints stay prescribed,
the partition ``M_UU a_U = tau_U - rnea(q, v, [0_U, a_P], f_ext)_U`` (CRBA).  Free joints
of massless segments get a small rotor inertia (``model.armature``, on a copy of the
model).  The light foot on ground dampers sized for the whole bird makes these runs
stiff (eigenvalues to ~3e6 /s for the guinea fowl with massless legs): "adaptive" is
then Radau IIA (implicit, order 5) with the same contact-switch location and restarts;
"rk4" works only below its stability limit (~1e-6 s there; measured, see the tests).
The start is static equilibrium with every free joint deflected under its load.

Sign conventions and frames: :mod:`avianid.conventions` (x forward, y up, nose-up
positive); gravity is ``conventions.G`` along -y whatever ``model.gravity`` says.
"""

from __future__ import annotations

import math
import numbers
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Protocol

import numpy as np
import pinocchio as pin

from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, ROOT_COORDINATES, G
from ..dynamics.actuation import (
    DEFAULT_ARMATURE_OVER_MR2,
    Actuation,
    PassiveJoint,
    critical_damping,
    drive_torque,
    passive_torque,
    per_joint_values,
    tracking_error_summary,
)
from ..dynamics.contact import ContactLaw, SpringDamperContact, contact_stiffness
from ..errors import InputError, SimulationError, UnknownNameError
from .events import ContactTransition, Event, contact_timeline

INTEGRATORS: tuple[str, ...] = ("rk4", "adaptive")


class PrescribedMotion(Protocol):
    """Joint motion that drives the model (e.g. ``avianid.kinematics.trajectory.JointMotion``).

    ``evaluate(t)`` returns (q, v, a), each (len(t), len(joint_names)) [rad, rad/s,
    rad/s^2; m, m/s, m/s^2 for prismatic joints] for times t (n,) [s] in
    [t_start, t_end].
    """

    joint_names: tuple[str, ...]
    t_start: float
    t_end: float

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


def _positive(name: str, value, *, allow_zero: bool = False) -> None:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < 0 or (value == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError(f"must be finite and {bound}, got {value!r}", field=name, value=value)


@dataclass(frozen=True)
class SimulationSettings:
    """How to integrate and when to give up.

    integrator:   "rk4" (fixed step, the paper's reference) or "adaptive" (Dormand-Prince
                  for kinematic runs; Radau IIA for dynamic runs, which are stiff: see
                  :mod:`avianid.dynamics.actuation` and ``simulate``).
    dt_s:         RK4 step [s] (paper: 1e-5).  Shortened slightly so it divides the span.
    rtol, atol:   adaptive error tolerances (relative; absolute in SI units of the state).
    max_step_s:   adaptive step ceiling [s].
    event_tolerance_s: adaptive: width [s] to which contact switches are located.
    output_step_s: spacing of the returned time series [s] (RK4: rounded to whole steps).
    t_start_s, t_end_s: run span [s]; None = the motion's own t_start / t_end.
    root_x_m:     root x [m] at t_start when the initial state is the static equilibrium.
    max_penetration_over_toe_length: failure if any contact sinks deeper than this
                  multiple of the toe length.
    max_kinetic_energy_over_mgl: failure if the kinetic energy exceeds this multiple of
                  m g L (L = toe length): runaway energy.
    min_force_over_weight: below this net vertical force / weight the CoP and the
                  acceleration angle are undefined (NaN).
    max_steps:    adaptive: give up after this many step attempts.
    table_step_s: adaptive: node spacing [s] of the Hermite table of the prescribed
                  whole-body quantities (interpolation error ~ step^4, negligible at 2e-4).
    """

    integrator: str = "rk4"
    dt_s: float = 1e-5
    rtol: float = 1e-7
    atol: float = 1e-9
    max_step_s: float = 1e-3
    event_tolerance_s: float = 1e-10
    output_step_s: float = 1e-4
    t_start_s: float | None = None
    t_end_s: float | None = None
    root_x_m: float = 0.0
    max_penetration_over_toe_length: float = 1.0
    max_kinetic_energy_over_mgl: float = 1e3
    min_force_over_weight: float = 1e-3
    max_steps: int = 2_000_000
    table_step_s: float = 2e-4

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise UnknownNameError("integrator", str(self.integrator), INTEGRATORS)
        for name in (
            "dt_s",
            "rtol",
            "atol",
            "max_step_s",
            "event_tolerance_s",
            "output_step_s",
            "table_step_s",
            "max_penetration_over_toe_length",
            "max_kinetic_energy_over_mgl",
            "min_force_over_weight",
        ):
            _positive(name, getattr(self, name))
        for name in ("t_start_s", "t_end_s"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, numbers.Real) and math.isfinite(v)):
                raise InputError(f"must be None or a finite time [s], got {v!r}", field=name, value=v)
        if not (isinstance(self.root_x_m, numbers.Real) and math.isfinite(self.root_x_m)):
            raise InputError("must be finite", field="root_x_m", value=self.root_x_m)
        if self.t_start_s is not None and self.t_end_s is not None and not self.t_end_s > self.t_start_s:
            raise InputError(
                f"t_end_s ({self.t_end_s}) must be after t_start_s ({self.t_start_s})",
                field="t_end_s",
                value=self.t_end_s,
            )
        if not (isinstance(self.max_steps, int) and self.max_steps > 0):
            raise InputError("must be a positive integer", field="max_steps", value=self.max_steps)


@dataclass(frozen=True)
class SimulationSummary:
    """Take-off and contact figures of one run (None where the run has no such instant).

    Take-off is the instant the last loaded contact unloads (normal force -> 0) with no
    load again to the end of the run; took_off is False when contact persists to the end,
    and the take-off fields are then None.  Take-off speed / angle are those of the
    whole-body CoM velocity there (angle = atan2(vy, vx), degrees above the horizontal);
    body pitch and its rate are those of ``body_frame``.  peak_vertical_force_over_weight:
    largest net vertical ground force over the integration steps and output samples /
    weight.  max_slip_over_toe_length: largest tangential displacement of a toe during one
    loaded episode (sampled at the output step) / toe length.  dynamics_evaluations counts
    every evaluation of the dynamics kernel by the integrator (event location included,
    the output pass not).  actuation: "kinematic", "pd" or "elastic"
    (:mod:`avianid.dynamics.actuation`); tracking_rms_deg / tracking_max_deg: RMS and largest
    |q_ref - q| over the driven joints and the output samples up to take-off (to the end
    without one) [deg]; 0 when every joint is prescribed.
    """

    took_off: bool
    take_off_time_s: float | None
    take_off_speed_m_s: float | None
    take_off_angle_deg: float | None
    body_pitch_at_take_off_deg: float | None
    pitch_rate_at_take_off_deg_s: float | None
    rear_toe_off_time_s: float | None
    stutter: bool
    stutter_times_s: tuple[float, ...]
    tipping_time_s: float | None
    peak_vertical_force_over_weight: float
    max_slip_over_toe_length: float
    dynamics_evaluations: int
    wall_time_s: float
    integrator: str
    actuation: str = "kinematic"
    tracking_rms_deg: float = 0.0
    tracking_max_deg: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready dict (None for absent values, lists for tuples)."""
        d = {}
        for key in (
            "took_off",
            "take_off_time_s",
            "take_off_speed_m_s",
            "take_off_angle_deg",
            "body_pitch_at_take_off_deg",
            "pitch_rate_at_take_off_deg_s",
            "rear_toe_off_time_s",
            "stutter",
            "stutter_times_s",
            "tipping_time_s",
            "peak_vertical_force_over_weight",
            "max_slip_over_toe_length",
            "dynamics_evaluations",
            "wall_time_s",
            "integrator",
            "actuation",
            "tracking_rms_deg",
            "tracking_max_deg",
        ):
            v = getattr(self, key)
            if isinstance(v, tuple):
                v = [float(x) for x in v]
            elif isinstance(v, (bool, np.bool_)):
                v = bool(v)
            elif isinstance(v, (int, np.integer)):
                v = int(v)
            elif isinstance(v, (float, np.floating)):
                v = float(v) if math.isfinite(v) else None
            d[key] = v
        return d


def _check_shape(name: str, arr: np.ndarray, shape: tuple) -> None:
    if arr.shape != shape:
        raise InputError(f"shape {arr.shape}, expected {shape}", field=name)


@dataclass(frozen=True)
class SimulationResult:
    """Time series of a ground simulation, sampled at the output step (n samples).

    t (n,) [s]; q (n, nq), v (n, nv): full model configuration / velocity, columns named by
    coordinate_names (root_x, root_y [m], root_pitch [rad], then the prescribed joints in
    model order); root_acceleration (n, 3) [m/s^2,
    m/s^2, rad/s^2]; com_position / com_velocity / com_acceleration (n, 2) world [m, m/s,
    m/s^2]; contact_position (n, nc, 2) world [m]; contact_force (n, nc, 2) world ground
    force on each contact point [N]; grf (n, 2) net ground force [N]; grf_moment_origin
    (n,) its moment about the world origin [N m] (nose-up positive); cop_x (n,) centre of
    pressure on y = 0, x_P = M_z / F_y [m] (NaN below ``min_force_over_weight``);
    acceleration_angle (n,) direction of the net ground force, atan2(F_y, F_x) [rad] (NaN
    likewise), which is that of m (a_G - g) unless ``external_forces`` act (then a_G also
    carries them and only the ground force decides tipping); foot_pitch (n,) root pitch
    [rad]; body_pitch (n,) pitch of the body frame [rad] (NaN without one).  events in time order; summary.

    Dynamic runs (:mod:`avianid.dynamics.actuation`) add: driven_joints (joints following the
    motion through a torque law) and tracking_error (n, n_driven) q_ref - q [rad];
    passive_joints (names); joint_torque (n, nq - 3) generalised force at every non-root
    joint [N m] (actuator, spring, or for prescribed joints the torque that makes them
    follow the motion), all in coordinate order.  Kinematic rigid-joint runs leave them
    empty / None.
    """

    t: np.ndarray
    coordinate_names: tuple[str, ...]
    q: np.ndarray
    v: np.ndarray
    root_acceleration: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    contact_names: tuple[str, ...]
    contact_position: np.ndarray
    contact_force: np.ndarray
    grf: np.ndarray
    grf_moment_origin: np.ndarray
    cop_x: np.ndarray
    acceleration_angle: np.ndarray
    foot_pitch: np.ndarray
    body_pitch: np.ndarray
    events: tuple[Event, ...]
    summary: SimulationSummary
    total_mass_kg: float
    toe_length_m: float
    contact: ContactLaw
    driven_joints: tuple[str, ...] = ()
    tracking_error: np.ndarray | None = None
    passive_joints: tuple[str, ...] = ()
    joint_torque: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        nc = len(self.contact_names)
        _check_shape("t", self.t, (n,))
        if n < 2 or not np.all(np.diff(self.t) > 0):
            raise InputError("t must have >= 2 increasing samples", field="t")
        nq = len(self.coordinate_names)
        _check_shape("q", self.q, (n, nq))
        _check_shape("v", self.v, (n, nq))
        for name, shape in (
            ("root_acceleration", (n, 3)),
            ("com_position", (n, 2)),
            ("com_velocity", (n, 2)),
            ("com_acceleration", (n, 2)),
            ("contact_position", (n, nc, 2)),
            ("contact_force", (n, nc, 2)),
            ("grf", (n, 2)),
            ("grf_moment_origin", (n,)),
            ("cop_x", (n,)),
            ("acceleration_angle", (n,)),
            ("foot_pitch", (n,)),
            ("body_pitch", (n,)),
        ):
            _check_shape(name, getattr(self, name), shape)
        if self.tracking_error is not None:
            _check_shape("tracking_error", self.tracking_error, (n, len(self.driven_joints)))
        if self.joint_torque is not None:
            _check_shape("joint_torque", self.joint_torque, (n, nq - 3))

    def toe_index(self, name: str) -> int:
        """Index of a contact frame in the per-contact arrays."""
        if name not in self.contact_names:
            raise UnknownNameError("contact frame", name, self.contact_names)
        return self.contact_names.index(name)


# --------------------------------------------------------------------------- dynamics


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

    # -- prescribed motion ----------------------------------------------------------

    def joint_motion(self, times: np.ndarray):
        out = _motion_columns(self.motion, times, self.motion_columns, not self._checked_motion)
        self._checked_motion = True
        return out

    def prescribed(self, times: np.ndarray, body: bool = False) -> _Prescribed:
        """Evaluate the motion and its whole-body quantities at ``times`` (n,)."""
        times = np.asarray(times, dtype=float)
        qj, vj, aj = self.joint_motion(times)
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
        if np.any(p[:, 6] <= 1e-12 * m):
            t_bad = times[np.argmax(p[:, 6] <= 1e-12 * m)]
            raise InputError(
                f"the whole-body inertia about the CoM is zero at t = {t_bad:.6g}"
                " s, so the root pitch is undetermined; give a body inertia",
                field="inertia",
            )
        return _Prescribed(p=p, geo=np.array(geo), qj=qj, vj=vj, body=body_out)


def _hermite_coefficients(f: np.ndarray, d: np.ndarray, dd: np.ndarray | None) -> np.ndarray:
    """Per-interval polynomial coefficients in u = (t - t_k) / step.

    f, d, dd: (n + 1, k) node values, first and second derivatives already scaled by the
    step (step * f', step^2 * f'').  Returns (n, k, 4) cubic (dd None) or (n, k, 6)
    quintic Hermite coefficients, lowest power first.
    """
    f0, f1, d0, d1 = f[:-1], f[1:], d[:-1], d[1:]
    df = f1 - f0
    if dd is None:
        return np.stack([f0, d0, 3 * df - 2 * d0 - d1, -2 * df + d0 + d1], axis=-1)
    s0, s1 = dd[:-1], dd[1:]
    return np.stack(
        [
            f0,
            d0,
            0.5 * s0,
            10 * df - 6 * d0 - 4 * d1 - 1.5 * s0 + 0.5 * s1,
            -15 * df + 8 * d0 + 7 * d1 + 1.5 * s0 - s1,
            6 * df - 3 * d0 - 3 * d1 - 0.5 * s0 + 0.5 * s1,
        ],
        axis=-1,
    )


def _derivative_coefficients(A: np.ndarray) -> np.ndarray:
    """Coefficients of d/du of the polynomials A (..., deg + 1)."""
    return A[..., 1:] * np.arange(1, A.shape[-1])


class _Table:
    """The prescribed whole-body quantities on uniform nodes, Hermite-interpolated.

    The adaptive integrator needs them at arbitrary stage times; evaluating the motion
    and Pinocchio there would cost more than the step itself.  The CoM position uses
    quintic Hermite interpolation of (c, c', c'') and is differentiated for c' and c'';
    inertia, angular momentum, moving contact points and the body angle use cubic Hermite
    interpolation of (value, rate), differentiated for the rate.  The error is O(step^4)
    between the kinematics' knots (tests compare it against direct evaluation).

    All columns live in one coefficient array (n, q, 6) (powers of u = (t - t_k) / step,
    derivative columns pre-scaled to per-second units), so a lookup is one gather and
    one contraction.  Columns: the 10 of ``_make_dynamics``'s p, then 4 per contact
    (moving contacts only), then body pitch and rate (if a body frame is set).
    """

    def __init__(self, engine: _Engine, t0: float, t1: float, step: float):
        n = max(2, math.ceil((t1 - t0) / step - 1e-9))
        nodes = np.linspace(t0, t1, n + 1)
        pre = engine.prescribed(nodes, body=True)
        self.t0, self.n = t0, n
        self.dt = D = (t1 - t0) / n
        P = pre.p

        def pad(A):
            return np.concatenate([A, np.zeros(A.shape[:-1] + (6 - A.shape[-1],))], -1)

        cq = _hermite_coefficients(P[:, 0:2], P[:, 2:4] * D, P[:, 4:6] * D * D)
        cq1 = _derivative_coefficients(cq)
        cq2 = _derivative_coefficients(cq1)
        cc = _hermite_coefficients(P[:, [6, 8]], P[:, [7, 9]] * D, None)
        cc1 = _derivative_coefficients(cc)
        cols = [
            cq,
            pad(cq1) / D,
            pad(cq2) / (D * D),
            pad(cc[:, 0:1]),
            pad(cc1[:, 0:1]) / D,
            pad(cc[:, 1:2]),
            pad(cc1[:, 1:2]) / D,
        ]
        self.nc = nc = pre.geo.shape[1]
        self.moving = engine.geo_const is None
        if self.moving:
            g = pre.geo
            cg = _hermite_coefficients(
                g[:, :, 0:2].reshape(n + 1, -1), g[:, :, 2:4].reshape(n + 1, -1) * D, None
            )
            cg1 = _derivative_coefficients(cg)
            for i in range(nc):
                cols += [pad(cg[:, 2 * i : 2 * i + 2]), pad(cg1[:, 2 * i : 2 * i + 2]) / D]
        self.has_body = pre.body is not None
        if self.has_body:
            cb = _hermite_coefficients(pre.body[:, 0:1], pre.body[:, 1:2] * D, None)
            cols += [pad(cb), pad(_derivative_coefficients(cb)) / D]
        self.coefficients = np.ascontiguousarray(np.concatenate(cols, axis=1))
        self._powers = np.arange(6)

    def lookup(self, times: np.ndarray) -> np.ndarray:
        """All columns at ``times`` (m,), shape (m, q)."""
        x = (np.asarray(times, dtype=float) - self.t0) * (1.0 / self.dt)
        k = np.minimum(x.astype(np.intp), self.n - 1)  # times lie in [t0, t1]
        U = (x - k)[:, None] ** self._powers
        return np.einsum("mqd,md->mq", self.coefficients[k], U)

    def __call__(self, times: np.ndarray):
        """p (m, 10) and geo (m, nc, 4) or None (contacts fixed on the root)."""
        V = self.lookup(times)
        if not self.moving:
            return V[:, :10], None
        return V[:, :10], V[:, 10 : 10 + 4 * self.nc].reshape(-1, self.nc, 4)

    def body_pitch(self, times: np.ndarray) -> np.ndarray | None:
        """Body-frame pitch and pitch rate relative to the root, (m, 2), or None."""
        if not self.has_body:
            return None
        return self.lookup(times)[:, -2:]


def _check_planar_root(model: pin.Model, data: pin.Data) -> None:
    """The first joint must be a planar (x, y, theta) root with world-frame velocities."""
    if model.njoints < 2 or model.joints[1].nq != 3 or model.joints[1].nv != 3:
        raise InputError(
            "the model's first joint must be a planar root (JointModelComposite of PX, PY, RZ)",
            field="root_joint",
        )
    for i in range(2, model.njoints):
        if model.joints[i].nq != 1 or model.joints[i].nv != 1:
            raise InputError("only 1-DOF (revolute / prismatic) joints can be prescribed", field=model.names[i])
        j = i
        while model.parents[j] not in (0, 1):
            j = model.parents[j]
        if model.parents[j] == 0:
            raise InputError("every joint must hang below the root joint", field=model.names[i])
    q = pin.neutral(model)
    v = np.zeros(model.nv)
    q[:3] = (0.3, -0.2, 0.4)
    v[:3] = (1.0, 2.0, 3.0)
    pin.forwardKinematics(model, data, q, v)
    M = data.oMi[1]
    vel = pin.getVelocity(model, data, 1, pin.LOCAL_WORLD_ALIGNED)
    R = np.array([[math.cos(0.4), -math.sin(0.4), 0], [math.sin(0.4), math.cos(0.4), 0], [0, 0, 1]])
    ok = (
        np.allclose(M.translation, (0.3, -0.2, 0.0), atol=1e-12)
        and np.allclose(M.rotation, R, atol=1e-12)
        and np.allclose(vel.linear, (1.0, 2.0, 0.0), atol=1e-12)
        and np.allclose(vel.angular, (0.0, 0.0, 3.0), atol=1e-12)
    )
    if not ok:
        raise InputError(
            "the root joint does not behave as planar (x, y, theta) with "
            "world-frame translation at the root link origin; build it as "
            "JointModelComposite(PX, PY, RZ) with an identity placement",
            field="root_joint",
        )


# --------------------------------------------------------------------------- the run


def resolve_contact(contact: ContactLaw | str | float, total_mass_kg: float, n_contacts: int) -> ContactLaw:
    """A contact law from a law, a stiffness preset name or a stiffness [N/m]."""
    if isinstance(contact, (str, numbers.Real)) and not isinstance(contact, bool):
        contact = SpringDamperContact(stiffness_n_per_m=contact_stiffness(contact))
    if not isinstance(contact, ContactLaw):
        raise InputError(
            "contact must be a contact law, a stiffness preset or a number", field="contact", value=contact
        )
    return contact.resolved(total_mass_kg, n_contacts)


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


def simulate(
    model: pin.Model,
    motion: PrescribedMotion,
    contact: ContactLaw | str | float = "firm",
    *,
    settings: SimulationSettings | None = None,
    contact_frames: tuple[str, ...] = (FRAME_REAR_TOE, FRAME_FRONT_TOE),
    body_frame: str | None = "body",
    initial_state: np.ndarray | None = None,
    actuation: Actuation | None = None,
    passive_joints: Sequence[PassiveJoint] = (),
    external_forces=None,
) -> SimulationResult:
    """Forward-simulate a prescribed-joint motion of a planar-rooted model on the ground.

    model: Pinocchio model whose first joint is the planar root (x, y, theta) of the
    foot; every other joint must be named in ``motion``.  contact: a contact law, a
    stiffness preset ("soft", "firm", "hard") or a stiffness [N/m]; critical damping is
    resolved with the model's mass.  contact_frames: names of the contact points (the
    rear- and front-most, by root-frame x at t_start, are the rear and front toe).
    body_frame: frame whose pitch is reported (None: no body pitch).  initial_state:
    (x, y, theta, xdot, ydot, thetadot) at t_start; default: at rest in static
    equilibrium on the springs with x = settings.root_x_m.

    Runs to the end of the span (through any flight phase).  Raises SimulationError,
    naming the time, if the state becomes non-finite, a contact sinks deeper than the
    allowed multiple of the toe length, or the kinetic energy runs away.

    actuation (:class:`avianid.dynamics.actuation.Actuation`, default kinematic): "pd" or
    "elastic" make the joints of the motion follow it through a torque law, with full
    forward dynamics (ABA) of every free coordinate.  passive_joints: model joints not in
    the motion, held by spring-dampers (e.g. :func:`articulated_foot_joints`); with them
    the run is dynamic too (prescribed joints then move exactly, the rest freely).  In a
    dynamic run initial_state may be the 6 root numbers (free joints then start on their
    reference, passive ones at rest) or the full (q, v) of the model (2 nv); the default
    is static equilibrium with the free joints deflected under load.  The kinematic mode
    with no passive joints is the centroidal engine described above, unchanged.

    external_forces: a callable ``f(q, v) -> sequence of model.njoints pin.Force``, entry i
    the force on joint i's link in joint i's LOCAL frame about its origin (as
    ``pin.rnea``'s ``fext``; e.g. wing aerodynamics, :func:`avianid.dynamics.aero.aero_external_forces`,
    or ``avianid.jobs.ground.run_ground(..., aero=...)``).  The run is then dynamic (the
    partitioned equations with external forces; prescribed joints still follow the
    motion exactly), and com_acceleration includes these forces (grf stays the ground's).
    The static start ignores them (still air at rest gives no aerodynamic force).
    """
    wall0 = _time.perf_counter()
    settings = SimulationSettings() if settings is None else settings
    if actuation is not None and not isinstance(actuation, Actuation):
        raise InputError("must be an avianid.dynamics.actuation.Actuation", field="actuation", value=actuation)
    passive_joints = tuple(passive_joints)
    for pj in passive_joints:
        if not isinstance(pj, PassiveJoint):
            raise InputError("must be avianid.dynamics.actuation.PassiveJoint objects", field="passive_joints",
                             value=pj)
    if external_forces is not None and not callable(external_forces):
        raise InputError("must be a callable f(q, v) -> list of pin.Force", field="external_forces",
                         value=external_forces)
    if (actuation is not None and actuation.dynamic) or passive_joints or external_forces is not None:
        return _simulate_dynamic(
            model,
            motion,
            contact,
            settings,
            tuple(contact_frames),
            body_frame,
            initial_state,
            actuation or Actuation(),
            passive_joints,
            wall0,
            external_forces,
        )
    engine = _Engine(model, motion, tuple(contact_frames), body_frame)
    law = resolve_contact(contact, engine.mass, len(engine.contact_ids))
    t0, t1 = _run_span(motion, settings)
    pre0 = engine.prescribed(np.array([t0]))
    if initial_state is None:
        root = _equilibrium(engine, law, pre0, settings.root_x_m)
        s0 = (float(root[0]), float(root[1]), float(root[2]), 0.0, 0.0, 0.0)
    else:
        s0 = tuple(float(x) for x in np.asarray(initial_state, dtype=float).reshape(-1))
        if len(s0) != 6 or not all(math.isfinite(x) for x in s0):
            raise InputError(
                "initial_state must be 6 finite numbers (x, y, theta, xdot, ydot, thetadot)",
                field="initial_state",
            )
    return _integrate(_Run, engine, law, settings, pre0.geo[0, :, :2], t0, t1, s0, wall0)


def _model_mass(model) -> float:
    """Total mass [kg] of a model that must have some."""
    mass = float(pin.computeTotalMass(model))
    if not mass > 0:
        raise InputError("the model has no mass", field="mass", value=mass)
    return mass


def _frame_ids(model, contact_frames) -> list[int]:
    """Frame ids of the contact frames (at least two: rear and front toe), by name."""
    if len(contact_frames) < 2:
        raise InputError("need at least two contact frames (rear and front toe)", field="contact_frames",
                         value=contact_frames)
    ids = []
    for name in contact_frames:
        if not model.existFrame(name):
            raise UnknownNameError("contact frame", name, {f.name for f in model.frames})
        ids.append(int(model.getFrameId(name)))
    return ids


def _body_frame_id(model, body_frame: str | None) -> int | None:
    """Frame id of the body frame whose pitch is reported (None: none)."""
    if body_frame is None:
        return None
    if not model.existFrame(body_frame):
        raise UnknownNameError("body frame", body_frame, {f.name for f in model.frames})
    return int(model.getFrameId(body_frame))


def _motion_columns(motion, times, columns, check_shape: bool):
    """(q, v, a) of ``motion`` at ``times``, columns ``columns`` (in that order), each
    (n, len(columns)); check_shape: also check evaluate()'s shapes (once per run suffices).
    InputError at the first non-finite time."""
    times = np.asarray(times, dtype=float)
    q, v, a = (np.asarray(x, dtype=float) for x in motion.evaluate(times))
    if check_shape:
        shape = (len(times), len(motion.joint_names))
        for name, arr in (("q", q), ("v", v), ("a", a)):
            if arr.shape != shape:
                raise InputError(f"motion.evaluate returned {name} of shape {arr.shape}, expected {shape}",
                                 field=name)
    q, v, a = q[:, columns], v[:, columns], a[:, columns]
    ok = np.isfinite(q).all(1) & np.isfinite(v).all(1) & np.isfinite(a).all(1)
    if not np.all(ok):
        raise InputError(f"the motion is not finite at t = {times[~ok][0]:.6g} s", field="motion")
    return q, v, a


def _run_span(motion, settings: SimulationSettings) -> tuple[float, float]:
    """(t0, t1) [s] of a run: the settings' span or the motion's, checked to lie in it."""
    t0 = float(motion.t_start if settings.t_start_s is None else settings.t_start_s)
    t1 = float(motion.t_end if settings.t_end_s is None else settings.t_end_s)
    if not (motion.t_start - 1e-12 <= t0 < t1 <= motion.t_end + 1e-12):
        raise InputError(
            f"the run span [{t0}, {t1}] s must lie inside the motion's [{motion.t_start}, {motion.t_end}] s",
            field="t_end_s",
        )
    return t0, t1


def _integrate(run_class, engine, law, settings, local, t0, t1, s0, wall0) -> SimulationResult:
    """Integrate from s0 with the settings' integrator and assemble the result; ``local``
    (n_contacts, 2): the contact points in the root frame at t0, whose rear- and front-most
    are the rear and front toe (their distance the toe length)."""
    rear = int(np.argmin(local[:, 0]))
    front = int(np.argmax(local[:, 0]))
    toe_length = float(np.linalg.norm(local[front] - local[rear]))
    if not toe_length > 0:
        raise InputError("the rear and front contact points coincide", field="contact_frames")
    run = run_class(engine, law, settings, toe_length)
    if settings.integrator == "rk4":
        run.rk4(t0, t1, s0)
    else:
        run.adaptive(t0, t1, s0)
    return run.result(t0, s0, rear, front, wall0)


class _Run:
    """One integration: the loops, the failure checks and the result assembly."""

    def __init__(self, engine: _Engine, law: ContactLaw, settings: SimulationSettings, toe_length: float):
        self._init_common(engine, law, settings, toe_length, len(engine.contact_ids))
        self.dynamics = _make_dynamics(engine.mass, law.forces)
        self.table = None

    def _ground_wrench(self, pos, force, mass: float):
        """(grf (n, 2), its moment about the world origin (n,), CoP x (n,), acceleration
        angle (n,)) from the contact positions and forces (n, n_contacts, 2); CoP and angle
        NaN below ``min_force_over_weight``."""
        grf = force.sum(axis=1)
        moment = np.sum(pos[:, :, 0] * force[:, :, 1] - pos[:, :, 1] * force[:, :, 0], axis=1)
        threshold = self.settings.min_force_over_weight * mass * G
        with np.errstate(invalid="ignore", divide="ignore"):
            cop = np.where(grf[:, 1] > threshold, moment / grf[:, 1], np.nan)
        ang = np.where(np.hypot(grf[:, 0], grf[:, 1]) > threshold, np.arctan2(grf[:, 1], grf[:, 0]), np.nan)
        return grf, moment, cop, ang

    def _init_common(self, engine, law: ContactLaw, settings: SimulationSettings, toe_length: float,
                     n_contacts: int) -> None:
        """State both engines' runs share: limits, counters, outputs, transitions."""
        self.engine = engine
        self.law = law
        self.settings = settings
        self.toe_length = toe_length
        self.nc = n_contacts
        self.pen_limit = settings.max_penetration_over_toe_length * toe_length
        self.ke_limit = settings.max_kinetic_energy_over_mgl * engine.mass * G * toe_length
        self.evaluations = 0
        self.out_t: list[float] = []
        self.out_s: list = []  # states: tuples (kinematic engine) or arrays (dynamic)
        # transitions of the loaded set: (ContactTransition, toe x positions then, state)
        self.transitions: list[ContactTransition] = []
        self.transition_toe_x: list[tuple[float, ...]] = []
        self.transition_state: list = []
        self.peak_fy = 0.0  # largest net vertical ground force seen at a step [N]

    # -- checks ---------------------------------------------------------------------

    def _fail_nonfinite(self, t: float):
        raise SimulationError(
            "the state became non-finite (NaN/inf): the integration diverged; use a "
            "smaller step (dt_s, or rtol/atol for 'adaptive') or a softer contact",
            time=t,
        )

    def _check_contacts(self, t: float, aux) -> None:
        for i, entry in enumerate(aux):
            if -entry[1] > self.pen_limit:
                raise SimulationError(
                    f"contact '{self.engine.contact_names[i]}' sank {-entry[1] * 1e3:.2f} mm, "
                    f"deeper than {self.settings.max_penetration_over_toe_length:g} x the toe "
                    f"length ({self.toe_length * 1e3:.2f} mm): the ground is too soft for "
                    "this motion or the run diverged; use a stiffer contact or a smaller step",
                    time=t,
                )

    def _check_energy(self, t: float, s, p) -> None:
        x, y, th, vx, vy, w = s
        cx, cy, cdx, cdy = p[0], p[1], p[2], p[3]
        C, S = math.cos(th), math.sin(th)
        cwx, cwy = C * cx - S * cy, S * cx + C * cy
        gx = vx - w * cwy + C * cdx - S * cdy
        gy = vy + w * cwx + S * cdx + C * cdy
        ke = 0.5 * self.engine.mass * (gx * gx + gy * gy) + 0.5 * p[6] * w * w
        if not ke <= self.ke_limit:
            if not math.isfinite(ke):
                self._fail_nonfinite(t)
            raise SimulationError(
                f"kinetic energy {ke:.3g} J exceeds {self.settings.max_kinetic_energy_over_mgl:g}"
                f" m g L = {self.ke_limit:.3g} J (runaway energy); use a smaller step "
                "(dt_s, or rtol/atol for 'adaptive') or a softer contact",
                time=t,
            )

    @staticmethod
    def _loaded(aux) -> int:
        mask = 0
        for i, entry in enumerate(aux):
            if entry[4] > 0.0:
                mask |= 1 << i
        return mask

    @staticmethod
    def _mode(aux) -> int:
        """Contact mode bits, per contact: penetrating, loaded (where the force kinks)."""
        mask = 0
        for i, entry in enumerate(aux):
            if entry[4] > 0.0:
                mask |= 1 << (2 * i)
            if entry[1] < 0.0:
                mask |= 2 << (2 * i)
        return mask

    def _record_transitions(self, aux_at, ta: float, h: float, mask_a: int, mask_b: int) -> None:
        """Record every change of the loaded set within the step [ta, ta + h], from mask_a
        to mask_b: bisection (to 1e-6 of the step) on u in [0, 1], ``aux_at(u)`` giving
        (state, aux) there."""
        lo, cur = 0.0, mask_a
        for _ in range(self.nc + 1):
            hi = 1.0
            while hi - lo > 1e-6:
                mid = 0.5 * (lo + hi)
                if self._loaded(aux_at(mid)[1]) != cur:
                    hi = mid
                else:
                    lo = mid
            s, aux = aux_at(hi)
            self._record(ta + hi * h, s, aux)
            cur = self._loaded(aux)
            lo = hi
            if cur == mask_b or hi >= 1.0:
                break

    def _record(self, t: float, s, aux) -> None:
        loaded = tuple(entry[4] > 0.0 for entry in aux)
        self.transitions.append(ContactTransition(float(t), loaded, float(s[5])))
        self.transition_toe_x.append(tuple(float(entry[0]) for entry in aux))
        self.transition_state.append(tuple(float(v) for v in s))

    # -- RK4 ------------------------------------------------------------------------

    def rk4(self, t0: float, t1: float, s0: tuple) -> None:
        st = self.settings
        n_steps = max(1, math.ceil((t1 - t0) / st.dt_s - 1e-9))
        h = (t1 - t0) / n_steps
        grid = t0 + 0.5 * h * np.arange(2 * n_steps + 1)
        grid[-1] = t1
        pre = self.engine.prescribed(grid)
        P = pre.p.tolist()
        geo_const = self.engine.geo_const
        GEO = None if geo_const is not None else pre.geo.tolist()
        dec = max(1, int(round(st.output_step_s / h)))
        f = self.dynamics
        hh = 0.5 * h
        h6 = h / 6.0
        x, y, th, vx, vy, w = s0
        prev_mask = None
        prev_s = None
        check = self._check_contacts
        for n in range(n_steps + 1):
            j = 2 * n
            pa = P[j]
            ga = geo_const if GEO is None else GEO[j]
            t = t0 + n * h if n < n_steps else t1
            if not math.isfinite(x + y + th + vx + vy + w):
                self._fail_nonfinite(t)
            aux = []
            k1 = f(x, y, th, vx, vy, w, pa, ga, aux)
            check(t, aux)
            self._track_peak(aux)
            mask = self._loaded(aux)
            if prev_mask is None:
                prev_mask = mask
            elif mask != prev_mask:
                self._locate_linear(
                    t - h,
                    prev_s,
                    (x, y, th, vx, vy, w),
                    h,
                    prev_mask,
                    mask,
                    pa,
                    GEO[j - 2] if GEO is not None else geo_const,
                    ga,
                )
                prev_mask = mask
            if n % dec == 0 or n == n_steps:
                self.out_t.append(t)
                self.out_s.append((x, y, th, vx, vy, w))
                self._check_energy(t, (x, y, th, vx, vy, w), pa)
            if n == n_steps:
                break
            prev_s = (x, y, th, vx, vy, w)
            pb = P[j + 1]
            pc = P[j + 2]
            gb = geo_const if GEO is None else GEO[j + 1]
            gc = geo_const if GEO is None else GEO[j + 2]
            a1, b1, c1, d1, e1, f1 = k1
            a2, b2, c2, d2, e2, f2 = f(
                x + hh * a1, y + hh * b1, th + hh * c1, vx + hh * d1, vy + hh * e1, w + hh * f1, pb, gb
            )
            a3, b3, c3, d3, e3, f3 = f(
                x + hh * a2, y + hh * b2, th + hh * c2, vx + hh * d2, vy + hh * e2, w + hh * f2, pb, gb
            )
            a4, b4, c4, d4, e4, f4 = f(
                x + h * a3, y + h * b3, th + h * c3, vx + h * d3, vy + h * e3, w + h * f3, pc, gc
            )
            x += h6 * (a1 + 2.0 * (a2 + a3) + a4)
            y += h6 * (b1 + 2.0 * (b2 + b3) + b4)
            th += h6 * (c1 + 2.0 * (c2 + c3) + c4)
            vx += h6 * (d1 + 2.0 * (d2 + d3) + d4)
            vy += h6 * (e1 + 2.0 * (e2 + e3) + e4)
            w += h6 * (f1 + 2.0 * (f2 + f3) + f4)
        self.evaluations += 4 * n_steps + 1

    def _locate_linear(self, ta, sa, sb, h, mask_a, mask_b, p, geo_a, geo_b) -> None:
        """RK4: time(s) in (ta, ta + h] where the loaded set changed, by bisection on the
        linear interpolant of the state (accurate to O(h^2), like the step itself)."""
        f = self.dynamics
        moving = geo_a is not geo_b

        def aux_at(u: float):
            s = [a + u * (b - a) for a, b in zip(sa, sb, strict=True)]
            if moving:
                geo = [
                    [ga + u * (gb - ga) for ga, gb in zip(ca, cb, strict=True)]
                    for ca, cb in zip(geo_a, geo_b, strict=True)
                ]
            else:
                geo = geo_a
            aux = []
            f(*s, p, geo, aux)
            self.evaluations += 1
            return s, aux

        self._record_transitions(aux_at, ta, h, mask_a, mask_b)

    # -- adaptive Dormand-Prince 5(4) -----------------------------------------------

    def adaptive(self, t0: float, t1: float, s0: tuple) -> None:
        st = self.settings
        f = self.dynamics
        geo_const = self.engine.geo_const
        table = _Table(self.engine, t0, t1, st.table_step_s)
        self.table = table
        c2, c3, c4, c5 = 0.2, 0.3, 0.8, 8.0 / 9.0
        a21 = 0.2
        a31, a32 = 3.0 / 40.0, 9.0 / 40.0
        a41, a42, a43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
        a51, a52, a53, a54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
        a61, a62, a63, a64, a65 = (
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        )
        b1, b3, b4, b5, b6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
        e1, e3, e4, e5, e6, e7 = (
            -71.0 / 57600.0,
            71.0 / 16695.0,
            -71.0 / 1920.0,
            17253.0 / 339200.0,
            -22.0 / 525.0,
            1.0 / 40.0,
        )
        rtol, atol = st.rtol, st.atol
        eps = st.event_tolerance_s
        out_grid = _output_grid(t0, t1, st.output_step_s)
        n_out = len(out_grid)
        i_out = 0

        n_p = 10 + (4 * self.nc if geo_const is None else 0)
        nc = self.nc

        def rows(times):
            V = table.lookup(times)
            if geo_const is None:
                rows_ = V[:, :n_p].tolist()
                return (
                    [r[:10] for r in rows_],
                    [[r[10 + 4 * i : 14 + 4 * i] for i in range(nc)] for r in rows_],
                )
            return V[:, :10].tolist(), [geo_const] * len(times)

        def evaluate_at(t: float, s):
            P, GEO = rows([t])
            aux = []
            k = f(*s, P[0], GEO[0], aux)
            self.evaluations += 1
            return k, GEO[0], aux

        t = t0
        s = tuple(s0)
        k1, g1, aux1 = evaluate_at(t, s)
        self._check_contacts(t, aux1)
        self._track_peak(aux1)
        mode = self._mode(aux1)
        loaded = self._loaded(aux1)
        h = min(st.max_step_s, 1e-4, t1 - t0)
        attempts = 0
        while t < t1:
            attempts += 1
            if attempts > st.max_steps:
                raise SimulationError(
                    f"more than {st.max_steps} step attempts; loosen rtol/atol or raise max_steps", time=t
                )
            h = min(h, st.max_step_s, t1 - t)
            if h < 1e-14 * max(1.0, abs(t)):
                raise SimulationError(
                    "step size underflow: the dynamics are too stiff or "
                    "singular here; use a softer contact or 'rk4' with a "
                    "small dt_s",
                    time=t,
                )
            t_end = t + h if t + h < t1 else t1
            P, GEO = rows((t + c2 * h, t + c3 * h, t + c4 * h, t + c5 * h, t_end))
            # stages written out on the six state components: list comprehensions over
            # zip() cost more than the dynamics evaluations themselves
            x, y, th, vx, vy, w = s
            K1 = k1
            p1, q1, r1, u1, v1, w1 = K1
            hc = h * a21
            K2 = f(
                x + hc * p1, y + hc * q1, th + hc * r1, vx + hc * u1, vy + hc * v1, w + hc * w1, P[0], GEO[0]
            )
            p2, q2, r2, u2, v2, w2 = K2
            c_1, c_2 = h * a31, h * a32
            K3 = f(
                x + c_1 * p1 + c_2 * p2,
                y + c_1 * q1 + c_2 * q2,
                th + c_1 * r1 + c_2 * r2,
                vx + c_1 * u1 + c_2 * u2,
                vy + c_1 * v1 + c_2 * v2,
                w + c_1 * w1 + c_2 * w2,
                P[1],
                GEO[1],
            )
            p3, q3, r3, u3, v3, w3 = K3
            c_1, c_2, c_3 = h * a41, h * a42, h * a43
            K4 = f(
                x + c_1 * p1 + c_2 * p2 + c_3 * p3,
                y + c_1 * q1 + c_2 * q2 + c_3 * q3,
                th + c_1 * r1 + c_2 * r2 + c_3 * r3,
                vx + c_1 * u1 + c_2 * u2 + c_3 * u3,
                vy + c_1 * v1 + c_2 * v2 + c_3 * v3,
                w + c_1 * w1 + c_2 * w2 + c_3 * w3,
                P[2],
                GEO[2],
            )
            p4, q4, r4, u4, v4, w4 = K4
            c_1, c_2, c_3, c_4 = h * a51, h * a52, h * a53, h * a54
            K5 = f(
                x + c_1 * p1 + c_2 * p2 + c_3 * p3 + c_4 * p4,
                y + c_1 * q1 + c_2 * q2 + c_3 * q3 + c_4 * q4,
                th + c_1 * r1 + c_2 * r2 + c_3 * r3 + c_4 * r4,
                vx + c_1 * u1 + c_2 * u2 + c_3 * u3 + c_4 * u4,
                vy + c_1 * v1 + c_2 * v2 + c_3 * v3 + c_4 * v4,
                w + c_1 * w1 + c_2 * w2 + c_3 * w3 + c_4 * w4,
                P[3],
                GEO[3],
            )
            p5, q5, r5, u5, v5, w5 = K5
            c_1, c_2, c_3, c_4, c_5 = h * a61, h * a62, h * a63, h * a64, h * a65
            K6 = f(
                x + c_1 * p1 + c_2 * p2 + c_3 * p3 + c_4 * p4 + c_5 * p5,
                y + c_1 * q1 + c_2 * q2 + c_3 * q3 + c_4 * q4 + c_5 * q5,
                th + c_1 * r1 + c_2 * r2 + c_3 * r3 + c_4 * r4 + c_5 * r5,
                vx + c_1 * u1 + c_2 * u2 + c_3 * u3 + c_4 * u4 + c_5 * u5,
                vy + c_1 * v1 + c_2 * v2 + c_3 * v3 + c_4 * v4 + c_5 * v5,
                w + c_1 * w1 + c_2 * w2 + c_3 * w3 + c_4 * w4 + c_5 * w5,
                P[4],
                GEO[4],
            )
            p6, q6, r6, u6, v6, w6 = K6
            c_1, c_3, c_4, c_5, c_6 = h * b1, h * b3, h * b4, h * b5, h * b6
            s_new = (
                x + c_1 * p1 + c_3 * p3 + c_4 * p4 + c_5 * p5 + c_6 * p6,
                y + c_1 * q1 + c_3 * q3 + c_4 * q4 + c_5 * q5 + c_6 * q6,
                th + c_1 * r1 + c_3 * r3 + c_4 * r4 + c_5 * r5 + c_6 * r6,
                vx + c_1 * u1 + c_3 * u3 + c_4 * u4 + c_5 * u5 + c_6 * u6,
                vy + c_1 * v1 + c_3 * v3 + c_4 * v4 + c_5 * v5 + c_6 * v6,
                w + c_1 * w1 + c_3 * w3 + c_4 * w4 + c_5 * w5 + c_6 * w6,
            )
            aux7 = []
            K7 = f(*s_new, P[4], GEO[4], aux7)
            self.evaluations += 6
            err2 = 0.0
            for si, sn, k_1, k_3, k_4, k_5, k_6, k_7 in zip(s, s_new, K1, K3, K4, K5, K6, K7, strict=True):
                e = h * (e1 * k_1 + e3 * k_3 + e4 * k_4 + e5 * k_5 + e6 * k_6 + e7 * k_7)
                sc = atol + rtol * max(abs(si), abs(sn))
                err2 += (e / sc) ** 2
            err = math.sqrt(err2 / 6.0)
            if not math.isfinite(err):
                if not all(math.isfinite(v) for v in s):
                    self._fail_nonfinite(t)
                h *= 0.1
                continue
            if err > 1.0:
                h *= max(0.2, 0.9 * err**-0.2)
                continue
            mode7 = self._mode(aux7)
            Q = None
            if mode7 != mode:
                # a contact switch inside the step: find it on the dense output
                Q = _dense_coefficients((K1, K2, K3, K4, K5, K6, K7))
                tau_l, tau_r = self._locate_dense(s, Q, h, mode, P[4], g1, GEO[4], eps)
                if tau_r > eps:
                    h = tau_l  # redo the step to end just before the switch
                    continue
                # the switch lies within eps of t: step across it along the dense output
                # (over <= eps the straddling step's interpolant is as good as any step)
                Ql = Q.tolist()
                dt_cross = tau_r
                while True:
                    s_x = _dense_state(s, Ql, h, dt_cross / h)
                    kx, gx, auxx = evaluate_at(t + dt_cross, s_x)
                    if self._mode(auxx) != mode:
                        break
                    if dt_cross >= h:
                        raise SimulationError("could not cross a contact switch; use 'rk4'", time=t)
                    dt_cross = min(h, 2.0 * dt_cross)
                t_x = t + dt_cross
                i_out = self._emit_outputs_linear(t, s, t_x, s_x, out_grid, i_out)
                new_loaded = self._loaded(auxx)
                if new_loaded != loaded:
                    self._record(t + tau_r, s_x, auxx)
                    loaded = new_loaded
                self._check_contacts(t_x, auxx)
                self._track_peak(auxx)
                t, s, k1, g1, aux1, mode = t_x, s_x, kx, gx, auxx, self._mode(auxx)
                continue
            # accepted, smooth step: outputs from the dense output
            j = i_out
            while j < n_out and out_grid[j] <= t_end:
                j += 1
            if j > i_out:
                if Q is None:
                    Q = _dense_coefficients((K1, K2, K3, K4, K5, K6, K7))
                u = (out_grid[i_out:j] - t) / h
                so = _dense_states(s, Q, h, u)
                if out_grid[j - 1] >= t_end:
                    so[-1] = s_new
                self.out_t.extend(out_grid[i_out:j].tolist())
                self.out_s.extend(so.tolist() if isinstance(so, np.ndarray) else so)
                i_out = j
            self._check_contacts(t_end, aux7)
            self._track_peak(aux7)
            self._check_energy(t_end, s_new, P[4])
            t, s, k1, g1, aux1 = t_end, s_new, K7, GEO[4], aux7
            h *= 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err**-0.2))
        if not self.out_t or self.out_t[-1] < t1 - 1e-12:
            self.out_t.append(t1)
            self.out_s.append(s)

    def _locate_dense(self, s, Q, h, mode, p, geo_a, geo_b, eps):
        """Bisect the dense output of the step [t, t + h] for the first mode change;
        returns the bracket (tau_l, tau_r) [s after t], width <= eps / 4."""
        f = self.dynamics
        moving = geo_a is not geo_b
        Q = Q.tolist()

        def mode_at(tau: float) -> int:
            u = tau / h
            st = _dense_state(s, Q, h, u)
            if moving:
                geo = [
                    [ga + u * (gb - ga) for ga, gb in zip(ca, cb, strict=True)]
                    for ca, cb in zip(geo_a, geo_b, strict=True)
                ]
            else:
                geo = geo_a
            aux = []
            f(*st, p, geo, aux)
            self.evaluations += 1
            return self._mode(aux)

        lo, hi = 0.0, h
        while hi - lo > 0.25 * eps:
            mid = 0.5 * (lo + hi)
            if mode_at(mid) != mode:
                hi = mid
            else:
                lo = mid
        return lo, hi

    def _emit_outputs_linear(self, ta, sa, tb, sb, grid, i) -> int:
        while i < len(grid) and grid[i] <= tb:
            u = (grid[i] - ta) / (tb - ta)
            self.out_t.append(float(grid[i]))
            self.out_s.append(tuple(a + u * (b - a) for a, b in zip(sa, sb, strict=True)))
            i += 1
        return i

    def _track_peak(self, aux) -> None:
        fy = 0.0
        for entry in aux:
            fy += entry[4]
        if fy > self.peak_fy:
            self.peak_fy = fy

    # -- results --------------------------------------------------------------------

    def result(self, t0: float, s0: tuple, rear: int, front: int, wall0: float):
        eng = self.engine
        t_out = np.array(self.out_t)
        S = np.array(self.out_s, dtype=float).reshape(-1, 6)
        keep = np.concatenate([[True], np.diff(t_out) > 0])
        t_out, S = t_out[keep], S[keep]
        if self.table is None:
            pre = eng.prescribed(t_out, body=True)
        else:
            p, geo = self.table(t_out)
            if geo is None:
                geo = np.broadcast_to(np.array(eng.geo_const), (len(t_out), self.nc, 4))
            qj, vj, _ = eng.joint_motion(t_out)
            pre = _Prescribed(p=p, geo=geo, qj=qj, vj=vj, body=self.table.body_pitch(t_out))
        series = self.series(t_out, S, pre)
        # contact flags at t_start, from the initial state
        pre0 = eng.prescribed(np.array([t0]))
        aux0 = []
        geo0 = eng.geo_const if eng.geo_const is not None else [tuple(r) for r in pre0.geo[0]]
        self.dynamics(*s0, tuple(pre0.p[0]), geo0, aux0)
        def take_off_figures(s_to, t_to):
            pre = eng.prescribed(np.array([t_to]), body=True)
            cx, cy, cdx, cdy = pre.p[0, :4]
            x, y, th, vx, vy, w = s_to
            C, Sn = math.cos(th), math.sin(th)
            gx = vx - w * (Sn * cx + C * cy) + C * cdx - Sn * cdy
            gy = vy + w * (C * cx - Sn * cy) + Sn * cdx + C * cdy
            to = dict(speed=math.hypot(gx, gy), angle=math.degrees(math.atan2(gy, gx)), pitch=None,
                      rate=None)
            if pre.body is not None:
                to["pitch"] = math.degrees(th + pre.body[0, 0])
                to["rate"] = math.degrees(w + pre.body[0, 1])
            return to

        return self._finish(t_out, series, aux0, rear, front, wall0, take_off_figures,
                            ROOT_COORDINATES + eng.joint_names, eng.mass)

    def _finish(self, t_out, series, aux0, rear, front, wall0, take_off_figures, coordinate_names,
                mass, summary_extra=None, result_extra=None):
        """Summary and SimulationResult from the output series and the recorded contact
        transitions (both engines).  aux0: the contact entries at t_start;
        take_off_figures(state at take-off, t_to) -> dict(speed, angle, pitch, rate);
        summary_extra(t_to) -> more summary fields; result_extra: more result fields."""
        names = self.engine.contact_names
        loaded0 = tuple(e[4] > 0.0 for e in aux0)
        timeline = contact_timeline(names, loaded0, self.transitions, rear, front)
        peak = max(float(np.max(series["grf"][:, 1])), self.peak_fy) / (mass * G)
        slip = self._max_slip(t_out, series, loaded0, tuple(e[0] for e in aux0))
        t_to = timeline.take_off_time_s
        to = dict(speed=None, angle=None, pitch=None, rate=None)
        if t_to is not None:
            k = len(self.transitions) - 1
            while k >= 0 and self.transitions[k].time_s != t_to:
                k -= 1
            to = take_off_figures(self.transition_state[k], t_to)
        summary = SimulationSummary(
            took_off=t_to is not None,
            take_off_time_s=t_to,
            take_off_speed_m_s=to["speed"],
            take_off_angle_deg=to["angle"],
            body_pitch_at_take_off_deg=to["pitch"],
            pitch_rate_at_take_off_deg_s=to["rate"],
            rear_toe_off_time_s=timeline.rear_toe_off_time_s,
            stutter=bool(timeline.stutter_times_s),
            stutter_times_s=timeline.stutter_times_s,
            tipping_time_s=timeline.tipping_time_s,
            peak_vertical_force_over_weight=peak,
            max_slip_over_toe_length=slip / self.toe_length,
            dynamics_evaluations=int(self.evaluations),
            wall_time_s=_time.perf_counter() - wall0,
            integrator=self.settings.integrator,
            **({} if summary_extra is None else summary_extra(t_to)),
        )
        return SimulationResult(
            events=timeline.events,
            summary=summary,
            total_mass_kg=mass,
            toe_length_m=self.toe_length,
            contact_names=names,
            coordinate_names=coordinate_names,
            contact=self.law,
            **(result_extra or {}),
            **series,
        )

    def _max_slip(self, t_out, series, loaded0, x0) -> float:
        """Largest |x_toe - x_toe at load-up| over loaded output samples [m]."""
        pos = series["contact_position"][:, :, 0]
        fn = series["contact_force"][:, :, 1]
        worst = 0.0
        for i in range(self.nc):
            starts_t = [-math.inf] if loaded0[i] else []
            starts_x = [x0[i]] if loaded0[i] else []
            prev = loaded0[i]
            for tr, xs in zip(self.transitions, self.transition_toe_x, strict=True):
                if tr.loaded[i] and not prev:
                    starts_t.append(tr.time_s)
                    starts_x.append(xs[i])
                prev = tr.loaded[i]
            if not starts_t:
                continue
            on = fn[:, i] > 0.0
            idx = np.searchsorted(np.array(starts_t), t_out, side="right") - 1
            ok = on & (idx >= 0)
            if np.any(ok):
                d = np.abs(pos[ok, i] - np.array(starts_x)[idx[ok]])
                worst = max(worst, float(np.max(d)))
        return worst

    def series(self, t_out: np.ndarray, S: np.ndarray, pre: _Prescribed) -> dict:
        """All time series at the output samples (vectorised over samples)."""
        eng = self.engine
        p = tuple(pre.p[:, j] for j in range(10))
        geo = [tuple(pre.geo[:, i, j] for j in range(4)) for i in range(self.nc)]
        aux = []
        x, y, th, vx, vy, w = (S[:, j] for j in range(6))
        acc = self.dynamics(x, y, th, vx, vy, w, p, geo, aux, cos=np.cos, sin=np.sin)
        n = len(t_out)
        bcast = np.broadcast_to
        pos = np.stack([np.stack([bcast(a[0], (n,)), bcast(a[1], (n,))], -1) for a in aux], 1)
        force = np.stack([np.stack([bcast(a[3], (n,)), bcast(a[4], (n,))], -1) for a in aux], 1)
        grf, moment, cop, ang = self._ground_wrench(pos, force, eng.mass)
        C, Sn = np.cos(th), np.sin(th)
        cx, cy, cdx, cdy = p[0], p[1], p[2], p[3]
        cwx, cwy = C * cx - Sn * cy, Sn * cx + C * cy
        com = np.stack([x + cwx, y + cwy], -1)
        com_v = np.stack([vx - w * cwy + C * cdx - Sn * cdy, vy + w * cwx + Sn * cdx + C * cdy], -1)
        com_a = grf / eng.mass + np.array([0.0, -G])
        q = np.concatenate([S[:, :3], pre.qj], axis=1)
        v = np.concatenate([S[:, 3:], pre.vj], axis=1)
        body = th + pre.body[:, 0] if pre.body is not None else np.full(n, np.nan)
        return dict(
            t=t_out,
            q=q,
            v=v,
            root_acceleration=np.stack([np.asarray(acc[3]), np.asarray(acc[4]), np.asarray(acc[5])], -1),
            com_position=com,
            com_velocity=com_v,
            com_acceleration=com_a,
            contact_position=pos,
            contact_force=force,
            grf=grf,
            grf_moment_origin=moment,
            cop_x=cop,
            acceleration_angle=ang,
            foot_pitch=np.array(th),
            body_pitch=body,
        )


# --------------------------------------------------------------------------- dynamic modes
#
# Full forward dynamics of every free coordinate: the root, joints driven by a torque law
# (avianid.dynamics.actuation) and passive joints; prescribed joints, if any, keep their motion
# exactly.  Pinocchio does the multibody side: ABA when nothing is prescribed, else the
# partition M_UU a_U = tau_U - rnea(q, v, [0_U, a_P], f_ext)_U with CRBA.  Contact forces
# enter as generalised forces for points on the root link and as external forces on
# their parent joint otherwise.  The state is the full (q, v); prescribed entries are
# overwritten from the motion at every evaluation and left out of the error control.


def articulated_foot_joints(
    stiffness_n_m_per_rad: float = 4.0, damping_n_m_s_per_rad: float = 0.02
) -> tuple[PassiveJoint, ...]:
    """Passive spring-dampers for the articulated foot's joints (rest angle 0: flat).

    Defaults assumed (no measured digit stiffness was available): 4 N m/rad lets the
    guinea fowl's body weight on the distal digit (27.5 mm lever) bend it by ~0.1 rad;
    0.02 N m s/rad gives a 5 ms spring time constant.
    """
    from ..model.urdf import FOOT_JOINTS

    return tuple(PassiveJoint(n, stiffness_n_m_per_rad, damping_n_m_s_per_rad) for n in FOOT_JOINTS)


class _Dynamic:
    """Model, motion and torque laws of a dynamic run: validation and the Pinocchio side."""

    def __init__(self, model, motion, contact_frames, body_frame, actuation: Actuation, passive):
        m = model.copy()  # the caller's model stays read-only (armature, gravity set here)
        m.gravity = pin.Motion(np.array([0.0, -G, 0.0]), np.zeros(3))
        self.model = m
        self.data = m.createData()
        _check_planar_root(m, self.data)
        self.motion = motion
        self.actuation = actuation
        self.nv = m.nv
        names = tuple(m.names[2:])
        self.joint_names = names
        vidx = {n: int(m.joints[m.getJointId(n)].idx_v) for n in names}
        motion_names = tuple(motion.joint_names)
        by_name: dict[str, PassiveJoint] = {}
        for pj in passive:
            if pj.name not in vidx:
                raise UnknownNameError("passive joint", pj.name, names)
            if pj.name in by_name:
                raise InputError("passive joint given twice", field="passive_joints", value=pj.name)
            if pj.name in motion_names:
                raise InputError(
                    f"joint '{pj.name}' is both in the motion and passive; drop it from one",
                    field=pj.name,
                    value=pj.name,
                )
            by_name[pj.name] = pj
        missing = [n for n in names if n not in motion_names and n not in by_name]
        if missing:
            raise InputError(
                f"the motion lacks model joint(s) {', '.join(missing)}; it has: "
                f"{', '.join(motion_names) or '(none)'} (or declare them passive_joints)",
                field=missing[0],
                value=missing,
            )
        ref = [n for n in names if n not in by_name]
        self.ref_names = tuple(ref)
        self.ref_columns = np.array([motion_names.index(n) for n in ref], dtype=int)
        self.ref_v = np.array([vidx[n] for n in ref], dtype=int)
        ref_pos = {n: i for i, n in enumerate(ref)}
        driven = ref if actuation.dynamic else []
        prescribed = [] if actuation.dynamic else ref
        self.driven_names = tuple(driven)
        self.prescribed_names = tuple(prescribed)
        self.passive_names = tuple(n for n in names if n in by_name)
        self.D_v = np.array([vidx[n] for n in driven], dtype=int)
        self.D_r = np.array([ref_pos[n] for n in driven], dtype=int)
        self.P_v = np.array([vidx[n] for n in prescribed], dtype=int)
        self.P_r = np.array([ref_pos[n] for n in prescribed], dtype=int)
        self.F_v = np.array([vidx[n] for n in self.passive_names], dtype=int)
        self.F_k = np.array([by_name[n].stiffness_n_m_per_rad for n in self.passive_names])
        self.F_c = np.array([by_name[n].damping_n_m_s_per_rad for n in self.passive_names])
        self.F_rest = np.array([by_name[n].rest_angle_rad for n in self.passive_names])
        self.U = np.sort(np.concatenate([np.arange(3), self.D_v, self.F_v])).astype(int)
        self.free_names = tuple(n for n in names if n not in prescribed)
        self.free_v = np.array([vidx[n] for n in self.free_names], dtype=int)
        self.has_prescribed = bool(prescribed)
        self.mass = _model_mass(m)
        self.contact_names = tuple(contact_frames)
        self.contacts = []  # (frame id, parent joint id, on the root)
        for fid in _frame_ids(m, contact_frames):
            jid = int(m.frames[fid].parentJoint)
            self.contacts.append((fid, jid, jid == 1))
        self.contact_joints = sorted({j for _, j, root in self.contacts if not root})
        self.contact_joint_set = frozenset(self.contact_joints)
        self.fext = pin.StdVec_Force()
        for _ in range(m.njoints):
            self.fext.append(pin.Force.Zero())
        self.body_id = _body_frame_id(m, body_frame)
        self._checked_motion = False
        self.external_forces = None
        self.last_external = []
        self.K = self.C = np.zeros(0)
        self.feedforward = False

    # -- the motion ---------------------------------------------------------------------

    def reference(self, times: np.ndarray):
        """(q_ref, v_ref, a_ref), each (n, n_ref), of the joints that follow the motion."""
        out = _motion_columns(self.motion, times, self.ref_columns, not self._checked_motion)
        self._checked_motion = True
        return out

    def posture(self, qr: np.ndarray, root=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Full q with the root at ``root``, motion joints at qr and passive at rest."""
        q = np.zeros(self.model.nq)
        q[:3] = root
        q[self.ref_v] = qr
        q[self.F_v] = self.F_rest
        return q

    def contact_points(self, q: np.ndarray) -> np.ndarray:
        """World (x, y) of every contact point at configuration q, (nc, 2)."""
        m, d = self.model, self.data
        pin.framesForwardKinematics(m, d, q)
        return np.array([d.oMf[fid].translation[:2] for fid, _, _ in self.contacts])

    # -- set-up at t_start ----------------------------------------------------------------

    def setup(self, t0: float) -> None:
        """Armature and damping, from the posture at t0."""
        m = self.model
        qr0, _, _ = self.reference(np.array([t0]))
        q0 = self.posture(qr0[0])
        com = pin.centerOfMass(m, self.data, q0)
        r2 = float(com[0] ** 2 + com[1] ** 2)
        act = self.actuation
        if self.free_names:
            arm = act.armature_kg_m2
            if arm is None:
                arm = DEFAULT_ARMATURE_OVER_MR2 * self.mass * r2
            values = per_joint_values(arm, self.free_names, "armature_kg_m2")
            m.armature[self.free_v] = m.armature[self.free_v] + values
            self.data = m.createData()
        M = pin.crba(m, self.data, q0)
        M = np.triu(M) + np.triu(M, 1).T
        if np.min(np.linalg.eigvalsh(M[np.ix_(self.U, self.U)])) <= 1e-12 * self.mass * max(r2, 1e-12):
            raise InputError(
                "the mass matrix of the free coordinates is singular (massless segments "
                "without rotor inertia); give armature_kg_m2 > 0",
                field="armature_kg_m2",
                value=act.armature_kg_m2,
            )
        self.armature = m.armature.copy()
        if self.driven_names:
            self.K = per_joint_values(act.stiffness, self.driven_names, "stiffness")
            if act.damping is None:
                self.C = act.damping_ratio * critical_damping(self.K, np.diag(M)[self.D_v])
            else:
                self.C = per_joint_values(act.damping, self.driven_names, "damping")
        self.feedforward = bool(act.feedforward and self.driven_names)
        self.qr0 = qr0[0]
        self.data_ff = m.createData()
        self.set_foot_pose(np.zeros(3))

    def set_foot_pose(self, root) -> None:
        """Root pose at which the feed-forward holds the foot (and the equilibrium search
        starts)."""
        self.root_guess = np.asarray(root, dtype=float).copy()
        self.q_ff = self.posture(self.qr0, self.root_guess)

    def rigid_guess(self, law: ContactLaw, root_x: float) -> np.ndarray:
        """Root pose of the two-contact rigid equilibrium in the posture at t0 (joints on
        the reference, passive ones at rest)."""
        q0 = self.posture(self.qr0)
        pts = self.contact_points(q0)
        com = pin.centerOfMass(self.model, self.data, q0)
        rear, front = int(np.argmin(pts[:, 0])), int(np.argmax(pts[:, 0]))
        geo = np.zeros((1, 2, 4))
        geo[0, 0, :2], geo[0, 1, :2] = pts[rear], pts[front]
        p = np.zeros((1, 10))
        p[0, :2] = com[:2]
        engine = SimpleNamespace(contact_ids=(0, 1), mass=self.mass)
        return _equilibrium(engine, law, SimpleNamespace(p=p, geo=geo), root_x)

    # -- the dynamics -------------------------------------------------------------------

    def _contact_loads(self, q, v, forces, aux, tau):
        """Contact forces at (q, v) after forward kinematics: into tau (root points) and
        self.fext (the others); aux receives (px, py, vt, f_t, f_n) per point."""
        m, d = self.model, self.data
        lwa = pin.LOCAL_WORLD_ALIGNED
        acc = {}
        for fid, jid, on_root in self.contacts:
            pin.updateFramePlacement(m, d, fid)
            p = d.oMf[fid].translation
            vel = pin.getFrameVelocity(m, d, fid, lwa).linear
            px, py, vx, vy = float(p[0]), float(p[1]), float(vel[0]), float(vel[1])
            ft, fn = forces(-py, -vy, vx)
            aux.append((px, py, vx, ft, fn))
            if on_root:
                tau[0] += ft
                tau[1] += fn
                tau[2] += (px - q[0]) * fn - (py - q[1]) * ft
            else:
                fx, fy, mz = acc.get(jid, (0.0, 0.0, 0.0))
                acc[jid] = (fx + ft, fy + fn, mz + px * fn - py * ft)
        fext = self.fext
        for jid in self.contact_joints:
            fx, fy, mz = acc[jid]
            world = pin.Force(np.array([fx, fy, 0.0]), np.array([0.0, 0.0, mz]))
            fext[jid] = d.oMi[jid].actInv(world)

    def _feedforward(self, qr, vr, ar) -> np.ndarray:
        """Inverse-dynamics torques of the reference with the foot held at its start pose."""
        q = self.q_ff.copy()
        v = np.zeros(self.nv)
        a = np.zeros(self.nv)
        ref_v = self.ref_v
        q[ref_v], v[ref_v], a[ref_v] = qr, vr, ar
        return pin.rnea(self.model, self.data_ff, q, v, a)[self.D_v]

    def torques(self, q, v, qr, vr, ar) -> np.ndarray:
        """Joint torques of the torque laws (nv,), root entries zero."""
        tau = np.zeros(self.nv)
        if self.driven_names:
            D, Dr = self.D_v, self.D_r
            ff = self._feedforward(qr, vr, ar) if self.feedforward else 0.0
            tau[D] = drive_torque(qr[Dr], vr[Dr], q[D], v[D], self.K, self.C, ff)
        if self.passive_names:
            F = self.F_v
            tau[F] = passive_torque(q[F], v[F], self.F_k, self.F_c, self.F_rest)
        return tau

    def evaluate(self, q, v, qr, vr, ar, forces, aux):
        """Accelerations (nv,) at (q, v); q and v get the prescribed entries set in place."""
        m, d = self.model, self.data
        if self.has_prescribed:
            q[self.P_v] = qr[self.P_r]
            v[self.P_v] = vr[self.P_r]
        tau = self.torques(q, v, qr, vr, ar)
        pin.forwardKinematics(m, d, q, v)
        self._contact_loads(q, v, forces, aux, tau)
        if self.external_forces is not None:
            self._add_external(q, v)
        if not self.has_prescribed:
            return pin.aba(m, d, q, v, tau, self.fext).copy()
        a = np.zeros(self.nv)
        a[self.P_v] = ar[self.P_r]
        r = pin.rnea(m, d, q, v, a, self.fext)
        M = pin.crba(m, d, q)
        U = self.U
        Muu = M[np.ix_(U, U)]
        Muu = np.triu(Muu) + np.triu(Muu, 1).T  # crba fills the upper triangle
        a[U] = np.linalg.solve(Muu, tau[U] - r[U])
        return a

    def _add_external(self, q, v) -> None:
        """Add the external_forces callable's loads at (q, v) to self.fext (after the
        contact loads; its joints' previous external entries are replaced)."""
        ext = self.external_forces(q, v)
        if len(ext) != self.model.njoints:
            raise InputError(f"external_forces returned {len(ext)} forces, the model has "
                             f"{self.model.njoints} joints", field="external_forces")
        fext = self.fext
        contact = self.contact_joint_set
        items = []
        for j in range(1, self.model.njoints):
            f = ext[j]
            if not np.any(f.vector):
                if j not in contact:
                    fext[j] = pin.Force.Zero()
                continue
            fext[j] = fext[j] + f if j in contact else pin.Force(f.vector)
            items.append((j, f))
        self.last_external = items

    def external_force_world(self) -> np.ndarray:
        """Resultant (2,) [N] in the world frame of the last external loads (after
        evaluate(), whose forward kinematics place them)."""
        total = np.zeros(2)
        for j, f in self.last_external:
            total += self.data.oMi[j].act(f).linear[:2]
        return total

    def generalised_forces(self, q, v, a) -> np.ndarray:
        """rnea with the external forces of the last evaluate(): the generalised force each
        coordinate needs for accelerations a (the torque law's, for free joints)."""
        return pin.rnea(self.model, self.data, q, v, a, self.fext)

    def static_residual(self, q, qr, forces) -> np.ndarray:
        """Generalised force balance at rest in posture q (rows y, pitch and free joints):
        gravity, contact springs and the torque laws with every velocity zero (qr: the
        reference angles)."""
        zero = np.zeros(self.nv)
        tau = np.zeros(self.nv)
        if self.driven_names:
            D, Dr = self.D_v, self.D_r
            tau[D] = self.K * (qr[Dr] - q[D])
            if self.feedforward:
                tau[D] += self._feedforward(qr, np.zeros_like(qr), np.zeros_like(qr))
        if self.passive_names:
            F = self.F_v
            tau[F] = passive_torque(q[F], 0.0, self.F_k, self.F_c, self.F_rest)
        pin.forwardKinematics(self.model, self.data, q, zero)
        for j, _ in self.last_external:  # statics: no external loads (still air at rest)
            self.fext[j] = pin.Force.Zero()
        self.last_external = []
        self._contact_loads(q, zero, forces, [], tau)
        r = pin.rnea(self.model, self.data, q, zero, zero, self.fext)
        rows = self.U[1:]
        return r[rows] - tau[rows]

    def equilibrium(self, t0: float, law: ContactLaw, root_x: float) -> np.ndarray:
        """Full q at rest on the springs in the posture at t0: root height and pitch and
        every free joint balanced (statics: the motion's velocities and accelerations are
        ignored, as in the kinematic mode's start)."""
        from scipy.optimize import root as find_root

        qr0, _, _ = self.reference(np.array([t0]))
        qr0 = qr0[0]
        q = self.posture(qr0, self.root_guess)
        unknown = self.U[1:]

        def residual(z):
            qq = q.copy()
            qq[unknown] = z
            return self.static_residual(qq, qr0, law.forces)

        sol = find_root(residual, q[unknown].copy(), method="hybr", options={"xtol": 1e-14})
        res = float(np.max(np.abs(residual(sol.x))))
        if not (math.isfinite(res) and res <= 1e-9 * self.mass * G):
            raise InputError(
                f"no static equilibrium on the springs in the posture at t = {t0:g} s "
                f"(largest residual {res:.3g} N or N m): the joints may be too soft to hold "
                "the posture, or the centre of mass is not above the foot; stiffen them or "
                "pass initial_state",
                field="initial posture",
                value=res,
            )
        q[unknown] = sol.x
        return q


class _ReferenceTable:
    """q_ref, v_ref, a_ref on uniform nodes: quintic Hermite in (q, v, a), differentiated
    for v and a (the adaptive integrator needs them at arbitrary stage times)."""

    def __init__(self, dyn: _Dynamic, t0: float, t1: float, step: float):
        n = max(2, math.ceil((t1 - t0) / step - 1e-9))
        nodes = np.linspace(t0, t1, n + 1)
        q, v, a = dyn.reference(nodes)
        self.t0, self.n = t0, n
        self.dt = D = (t1 - t0) / n
        c = _hermite_coefficients(q, v * D, a * D * D)  # (n, k, 6)
        c1 = _derivative_coefficients(c)
        c2 = _derivative_coefficients(c1)
        k = q.shape[1]
        self.k = k

        def pad(A):
            return np.concatenate([A, np.zeros(A.shape[:-1] + (6 - A.shape[-1],))], -1)

        self.coefficients = np.ascontiguousarray(np.concatenate([c, pad(c1) / D, pad(c2) / (D * D)], axis=1))
        self._powers = np.arange(6)

    def __call__(self, times):
        """List of (q_ref, v_ref, a_ref) rows, one per time."""
        x = (np.asarray(times, dtype=float) - self.t0) * (1.0 / self.dt)
        k = np.minimum(np.maximum(x, 0.0).astype(np.intp), self.n - 1)
        U = (x - k)[:, None] ** self._powers
        V = np.einsum("mqd,md->mq", self.coefficients[k], U)
        n = self.k
        return [(r[:n], r[n : 2 * n], r[2 * n :]) for r in V]


def _simulate_dynamic(
    model, motion, contact, settings, contact_frames, body_frame, initial_state, actuation, passive, wall0,
    external_forces=None,
) -> SimulationResult:
    dyn = _Dynamic(model, motion, contact_frames, body_frame, actuation, passive)
    dyn.external_forces = external_forces
    law = resolve_contact(contact, dyn.mass, len(dyn.contacts))
    t0, t1 = _run_span(motion, settings)
    dyn.setup(t0)
    nv = dyn.nv
    qr0, vr0, _ = dyn.reference(np.array([t0]))
    ref_v = dyn.ref_v
    if initial_state is None:
        dyn.set_foot_pose(dyn.rigid_guess(law, settings.root_x_m))
        q0 = dyn.equilibrium(t0, law, settings.root_x_m)
        s0 = np.concatenate([q0, np.zeros(nv)])
        s0[nv + dyn.P_v] = vr0[0, dyn.P_r]
    else:
        x = np.asarray(initial_state, dtype=float).reshape(-1)
        if x.size == 6:
            s0 = np.zeros(2 * nv)
            s0[:nv] = dyn.posture(qr0[0], x[:3])
            s0[nv : nv + 3] = x[3:]
            s0[nv + ref_v] = vr0[0]
        elif x.size == 2 * nv:
            s0 = x.copy()
        else:
            raise InputError(
                f"initial_state must be 6 root numbers or the full (q, v) ({2 * nv} numbers), got {x.size}",
                field="initial_state",
            )
        if not np.all(np.isfinite(s0)):
            raise InputError("initial_state must be finite", field="initial_state")
        dyn.set_foot_pose(s0[:3])
    return _integrate(_DynamicRun, dyn, law, settings, dyn.contact_points(dyn.posture(qr0[0])), t0, t1, s0,
                      wall0)


class _DynamicRun(_Run):
    """One integration of a dynamic run (state: full q, v as numpy arrays)."""

    def __init__(self, dyn: _Dynamic, law: ContactLaw, settings: SimulationSettings, toe_length: float):
        self._init_common(dyn, law, settings, toe_length, len(dyn.contacts))
        self.forces = law.forces
        nv = dyn.nv
        self.nv = nv
        # error control on free coordinates only
        free = np.ones(2 * nv, dtype=bool)
        free[dyn.P_v] = False
        free[nv + dyn.P_v] = False
        self.err_mask = free
        self.ke_data = dyn.model.createData()

    def deriv(self, s: np.ndarray, ref, aux=None) -> np.ndarray:
        nv = self.nv
        q = s[:nv].copy()
        v = s[nv:].copy()
        a = self.engine.evaluate(q, v, ref[0], ref[1], ref[2], self.forces, [] if aux is None else aux)
        self.evaluations += 1
        out = np.empty(2 * nv)
        out[:nv] = v
        out[nv:] = a
        return out

    def _record(self, t: float, s, aux) -> None:
        loaded = tuple(entry[4] > 0.0 for entry in aux)
        self.transitions.append(ContactTransition(float(t), loaded, float(s[self.nv + 2])))
        self.transition_toe_x.append(tuple(float(entry[0]) for entry in aux))
        self.transition_state.append(np.array(s, dtype=float))

    def _check_state(self, t: float, s: np.ndarray) -> None:
        if not np.all(np.isfinite(s)):
            self._fail_nonfinite(t)
        nv = self.nv
        ke = pin.computeKineticEnergy(self.engine.model, self.ke_data, s[:nv], s[nv:])
        if not ke <= self.ke_limit:
            if not math.isfinite(ke):
                self._fail_nonfinite(t)
            raise SimulationError(
                f"kinetic energy {ke:.3g} J exceeds {self.settings.max_kinetic_energy_over_mgl:g}"
                f" m g L = {self.ke_limit:.3g} J (runaway energy); use a smaller step "
                "(dt_s, or rtol/atol for 'adaptive'), a larger armature or softer gains",
                time=t,
            )

    # -- RK4 ------------------------------------------------------------------------

    def rk4(self, t0: float, t1: float, s0: np.ndarray) -> None:
        st = self.settings
        n_steps = max(1, math.ceil((t1 - t0) / st.dt_s - 1e-9))
        h = (t1 - t0) / n_steps
        grid = t0 + 0.5 * h * np.arange(2 * n_steps + 1)
        grid[-1] = t1
        QR, VR, AR = self.engine.reference(grid)
        self._grid_ref = (QR, VR, AR)
        dec = max(1, int(round(st.output_step_s / h)))
        f = self.deriv
        hh = 0.5 * h
        h6 = h / 6.0
        s = np.array(s0, dtype=float)
        prev_mask = None
        prev_s = None
        for n in range(n_steps + 1):
            j = 2 * n
            t = t0 + n * h if n < n_steps else t1
            if not np.all(np.isfinite(s)):
                self._fail_nonfinite(t)
            aux = []
            k1 = f(s, (QR[j], VR[j], AR[j]), aux)
            self._check_contacts(t, aux)
            self._track_peak(aux)
            mask = self._loaded(aux)
            if prev_mask is None:
                prev_mask = mask
            elif mask != prev_mask:
                self._locate_linear_dyn(t - h, prev_s, s, h, prev_mask, mask, j)
                prev_mask = mask
            if n % dec == 0 or n == n_steps:
                self.out_t.append(t)
                self.out_s.append(s.copy())
                self._check_state(t, s)
            if n == n_steps:
                break
            prev_s = s
            rb = (QR[j + 1], VR[j + 1], AR[j + 1])
            k2 = f(s + hh * k1, rb)
            k3 = f(s + hh * k2, rb)
            k4 = f(s + h * k3, (QR[j + 2], VR[j + 2], AR[j + 2]))
            s = s + h6 * (k1 + 2.0 * (k2 + k3) + k4)

    def _locate_linear_dyn(self, ta, sa, sb, h, mask_a, mask_b, j) -> None:
        """RK4: instant(s) in (ta, ta + h] where the loaded set changed (bisection on the
        linear interpolant of the state and of the motion)."""
        QR, VR, AR = self._grid_ref
        ra = (QR[j - 2], VR[j - 2], AR[j - 2])
        rb = (QR[j], VR[j], AR[j])

        def aux_at(u: float):
            s = sa + u * (sb - sa)
            ref = tuple(x + u * (y - x) for x, y in zip(ra, rb, strict=True))
            aux = []
            self.deriv(s, ref, aux)
            return s, aux

        self._record_transitions(aux_at, ta, h, mask_a, mask_b)

    # -- adaptive: Radau IIA -----------------------------------------------------------

    def adaptive(self, t0: float, t1: float, s0: np.ndarray) -> None:
        """Radau IIA of order 5 (scipy; implicit, L-stable) with error control.

        The free foot is light and sits on ground springs and dampers sized for the whole
        bird, and the friction damper is stiff: eigenvalues reach 1e5-1e6 /s, which no
        explicit method crosses in reasonable time.  Contact switches are located on the
        dense output of the step in which the contact mode changes (bisection to
        ``event_tolerance_s``) and the integration restarts just after each one, so every
        step lies within one smooth piece of the contact law.
        """
        from scipy.integrate import Radau

        st = self.settings
        table = _ReferenceTable(self.engine, t0, t1, st.table_step_s)

        def fun(t, s):
            return self.deriv(s, table([t])[0])

        def aux_at(t, s):
            aux = []
            self.deriv(s, table([t])[0], aux)
            return aux

        def jac(t, s):
            # forward differences with bounded steps: scipy's own num_jac grows the step
            # without limit for a coordinate that has no effect (the root height in
            # flight) until it perturbs it by 1e300
            ref = table([t])[0]
            f0 = self.deriv(s, ref)
            J = np.empty((s.size, s.size))
            step = 1e-8 * np.maximum(np.abs(s), 1e-2)
            for i in range(s.size):
                si = s.copy()
                si[i] += step[i]
                J[:, i] = (self.deriv(si, ref) - f0) / step[i]
            return J

        out_grid = _output_grid(t0, t1, st.output_step_s)
        n_out = len(out_grid)
        t, s = t0, np.array(s0, dtype=float)
        self.out_t.append(t0)
        self.out_s.append(s.copy())
        i_out = 1
        aux = aux_at(t, s)
        self._check_contacts(t, aux)
        self._track_peak(aux)
        mode, loaded = self._mode(aux), self._loaded(aux)
        h0 = min(st.max_step_s, 1e-4, t1 - t0)
        steps = 0
        stalled = 0
        eps = st.event_tolerance_s
        while t < t1:
            solver = Radau(
                fun,
                t,
                s,
                t1,
                rtol=st.rtol,
                atol=st.atol,
                max_step=st.max_step_s,
                first_step=max(min(h0, t1 - t), 1e-12),
                jac=jac,
            )
            restart = False
            while solver.status == "running":
                steps += 1
                if steps > st.max_steps:
                    raise SimulationError(
                        f"more than {st.max_steps} steps; loosen rtol/atol or raise max_steps", time=solver.t
                    )
                message = solver.step()
                if solver.status == "failed":
                    raise SimulationError(
                        f"the implicit integrator failed ({message}); use softer gains,"
                        " a larger armature or looser tolerances",
                        time=solver.t,
                    )
                ta, tb, sb = solver.t_old, solver.t, solver.y
                if not np.all(np.isfinite(sb)):
                    self._fail_nonfinite(tb)
                auxb = aux_at(tb, sb)
                dense = None
                if self._mode(auxb) != mode:
                    dense = solver.dense_output()
                    lo, hi = ta, tb
                    while hi - lo > 0.25 * eps:
                        mid = 0.5 * (lo + hi)
                        if self._mode(aux_at(mid, dense(mid))) != mode:
                            hi = mid
                        else:
                            lo = mid
                    tb, sb = hi, dense(hi)
                    auxb = aux_at(tb, sb)
                    restart = True
                if i_out < n_out and out_grid[i_out] <= tb:
                    dense = dense or solver.dense_output()
                    while i_out < n_out and out_grid[i_out] <= tb:
                        self.out_t.append(float(out_grid[i_out]))
                        self.out_s.append(sb.copy() if out_grid[i_out] >= tb else dense(out_grid[i_out]))
                        i_out += 1
                new_loaded = self._loaded(auxb)
                if new_loaded != loaded:
                    self._record(tb, sb, auxb)
                    loaded = new_loaded
                self._check_contacts(tb, auxb)
                self._track_peak(auxb)
                self._check_state(tb, sb)
                if restart:
                    # contact chatter would restart forever without advancing
                    stalled = stalled + 1 if tb - t < 1e3 * eps else 0
                    if stalled > 1000:
                        raise SimulationError(
                            "the contact mode chatters (1000 switches without "
                            "progress: a light free foot grazing the ground); use a larger "
                            "rotor inertia (Actuation(..., armature_kg_m2=...), e.g. 10x the "
                            "default), a softer contact or more damping",
                            time=tb,
                        )
                    h0 = solver.step_size if solver.step_size else h0
                    t, s, mode = tb, sb, self._mode(auxb)
                    break
                t, s = tb, sb
            if not restart:
                break
        if self.out_t[-1] < t1 - 1e-12:
            self.out_t.append(t1)
            self.out_s.append(s.copy())

    # -- results --------------------------------------------------------------------

    def _kinematics_at(self, q, v):
        """(CoM position (2,), CoM velocity (2,), body pitch, body pitch rate) at (q, v)."""
        dyn = self.engine
        m, d = dyn.model, dyn.data
        pin.centerOfMass(m, d, q, v)
        com = d.com[0][:2].copy()
        vcom = d.vcom[0][:2].copy()
        if dyn.body_id is None:
            return com, vcom, math.nan, math.nan
        pin.updateFramePlacement(m, d, dyn.body_id)
        R = d.oMf[dyn.body_id].rotation
        rate = pin.getFrameVelocity(m, d, dyn.body_id, pin.LOCAL_WORLD_ALIGNED).angular[2]
        return com, vcom, math.atan2(R[1, 0], R[0, 0]), float(rate)

    def result(self, t0: float, s0, rear: int, front: int, wall0: float):
        dyn = self.engine
        nv = self.nv
        t_out = np.array(self.out_t)
        S = np.array(self.out_s, dtype=float).reshape(-1, 2 * nv)
        keep = np.concatenate([[True], np.diff(t_out) > 0])
        t_out, S = t_out[keep], S[keep]
        n = len(t_out)
        QR, VR, AR = dyn.reference(t_out)
        nc = self.nc
        q_all = np.empty((n, nv))
        v_all = np.empty((n, nv))
        root_acc = np.empty((n, 3))
        pos = np.empty((n, nc, 2))
        force = np.empty((n, nc, 2))
        com = np.empty((n, 2))
        com_v = np.empty((n, 2))
        body = np.empty(n)
        torque = np.empty((n, nv - 3))
        external = np.zeros((n, 2))
        for k in range(n):
            q = S[k, :nv].copy()
            v = S[k, nv:].copy()
            aux = []
            a = dyn.evaluate(q, v, QR[k], VR[k], AR[k], self.forces, aux)
            if dyn.external_forces is not None:
                external[k] = dyn.external_force_world()
            torque[k] = dyn.generalised_forces(q, v, a)[3:]
            q_all[k], v_all[k], root_acc[k] = q, v, a[:3]
            for i, (px, py, _, ft, fn) in enumerate(aux):
                pos[k, i] = (px, py)
                force[k, i] = (ft, fn)
            com[k], com_v[k], body[k], _ = self._kinematics_at(q, v)
        grf, moment, cop, ang = self._ground_wrench(pos, force, dyn.mass)
        com_a = (grf + external) / dyn.mass + np.array([0.0, -G])
        series = dict(
            t=t_out,
            q=q_all,
            v=v_all,
            root_acceleration=root_acc,
            com_position=com,
            com_velocity=com_v,
            com_acceleration=com_a,
            contact_position=pos,
            contact_force=force,
            grf=grf,
            grf_moment_origin=moment,
            cop_x=cop,
            acceleration_angle=ang,
            foot_pitch=q_all[:, 2].copy(),
            body_pitch=body,
        )
        qr0, vr0, ar0 = dyn.reference(np.array([t0]))
        aux0 = []
        self.deriv(np.asarray(s0, dtype=float), (qr0[0], vr0[0], ar0[0]), aux0)
        self.evaluations -= 1  # not an integration step
        def take_off_figures(s_to, t_to):
            q, v = s_to[:nv].copy(), s_to[nv:].copy()
            qr, vr, _ = dyn.reference(np.array([t_to]))
            q[dyn.P_v], v[dyn.P_v] = qr[0, dyn.P_r], vr[0, dyn.P_r]
            _, vg, pitch, rate = self._kinematics_at(q, v)
            to = dict(speed=math.hypot(vg[0], vg[1]), angle=math.degrees(math.atan2(vg[1], vg[0])),
                      pitch=None, rate=None)
            if dyn.body_id is not None:
                to["pitch"] = math.degrees(pitch)
                to["rate"] = math.degrees(rate)
            return to

        err = QR[:, dyn.D_r] - q_all[:, dyn.D_v]

        def tracking(t_to):
            rms, emax = tracking_error_summary(t_out, err, t_to)
            return dict(actuation=dyn.actuation.mode, tracking_rms_deg=rms, tracking_max_deg=emax)

        return self._finish(t_out, series, aux0, rear, front, wall0, take_off_figures,
                            ROOT_COORDINATES + dyn.joint_names, dyn.mass, summary_extra=tracking,
                            result_extra=dict(driven_joints=dyn.driven_names, tracking_error=err,
                                              passive_joints=dyn.passive_names, joint_torque=torque))


# Dormand-Prince dense output (Shampine 1986), as in scipy's RK45: the state at t + u h is
# s + h * sum_i K_i (P_i1 u + P_i2 u^2 + P_i3 u^3 + P_i4 u^4).
_DP_DENSE = (
    (1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432),
    (0.0, 0.0, 0.0, 0.0),
    (0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799),
    (0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072),
    (0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632),
    (0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844),
    (0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423),
)
_DP_DENSE_ARRAY = np.array(_DP_DENSE)


def _dense_coefficients(K):
    """Q (6, 4) with Q[j, r] = sum_i K_i[j] P[i, r]."""
    return np.array(K).T @ _DP_DENSE_ARRAY


def _dense_state(s, Q, h, u: float):
    """State at fraction u of the step; Q as a nested list."""
    u2 = u * u
    return tuple(
        si + h * (q[0] * u + q[1] * u2 + q[2] * u2 * u + q[3] * u2 * u2) for si, q in zip(s, Q, strict=True)
    )


def _dense_states(s, Q, h, u: np.ndarray) -> np.ndarray:
    """States (m, 6) at fractions u (m,) of the step."""
    U = np.stack([u, u * u, u**3, u**4], axis=0)  # (4, m)
    return np.asarray(s)[None, :] + h * (Q @ U).T


def _output_grid(t0: float, t1: float, step: float) -> np.ndarray:
    n = int(math.floor((t1 - t0) / step + 1e-9))
    grid = t0 + step * np.arange(n + 1)
    if grid[-1] < t1 - 1e-12:
        grid = np.append(grid, t1)
    else:
        grid[-1] = min(grid[-1], t1)
    return grid
