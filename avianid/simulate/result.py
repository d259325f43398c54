"""What a run returns: the summary figures and the time series with their axes.

:func:`assemble_result` turns the output samples and the recorded contact transitions of
either engine into a :class:`SimulationResult`; :func:`ground_wrench` is the one net
ground-force step (force, moment, centre of pressure, acceleration angle) both use.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..conventions import G
from ..dynamics.contact import ContactLaw
from ..errors import InputError, UnknownNameError
from .events import Event, contact_timeline

if TYPE_CHECKING:
    from .monitor import RunMonitor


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


def ground_wrench(pos: np.ndarray, force: np.ndarray, mass_kg: float, min_force_over_weight: float):
    """Net ground force and its derived figures at n samples.

    pos: contact positions (n, n_contacts, 2), world [m]
    force: ground forces on the contacts (n, n_contacts, 2), world [N]
    mass_kg: total mass [kg]
    min_force_over_weight: below this net force / weight CoP and angle are NaN

    Returns (grf (n, 2) [N], its moment about the world origin (n,) [N m], CoP x (n,) [m],
    acceleration angle (n,) [rad]).
    """
    grf = force.sum(axis=1)
    moment = np.sum(pos[:, :, 0] * force[:, :, 1] - pos[:, :, 1] * force[:, :, 0], axis=1)
    threshold = min_force_over_weight * mass_kg * G
    with np.errstate(invalid="ignore", divide="ignore"):
        cop = np.where(grf[:, 1] > threshold, moment / grf[:, 1], np.nan)
    ang = np.where(np.hypot(grf[:, 0], grf[:, 1]) > threshold, np.arctan2(grf[:, 1], grf[:, 0]), np.nan)
    return grf, moment, cop, ang


def assemble_result(
    run: RunMonitor,
    t_out: np.ndarray,
    series: dict,
    aux0,
    rear: int,
    front: int,
    wall0: float,
    take_off_figures,
    coordinate_names: tuple[str, ...],
    mass_kg: float,
    summary_extra=None,
    result_extra: dict | None = None,
) -> SimulationResult:
    """Summary and SimulationResult from the output series and the recorded transitions.

    run: the run's monitor (transitions, peak force, evaluation count, limits)
    t_out: output times (n,) [s]
    series: the SimulationResult time-series fields
    aux0: the contact entries (px, py, vt, f_t, f_n) at t_start
    rear, front: indices of the rear and front toe among the contacts
    wall0: perf_counter() [s] at the start of simulate()
    take_off_figures: f(state at take-off, t_to) -> dict(speed, angle, pitch, rate)
    coordinate_names: names of the columns of q and v
    mass_kg: total mass [kg]
    summary_extra: f(t_to) -> more summary fields, or None
    result_extra: more result fields, or None
    """
    names = run.contact_names
    log = run.log
    loaded0 = tuple(e[4] > 0.0 for e in aux0)
    timeline = contact_timeline(names, loaded0, log.transitions, rear, front)
    peak = max(float(np.max(series["grf"][:, 1])), run.peak_fy) / (mass_kg * G)
    slip = _max_slip(run, t_out, series, loaded0, tuple(e[0] for e in aux0))
    t_to = timeline.take_off_time_s
    to = dict(speed=None, angle=None, pitch=None, rate=None)
    if t_to is not None:
        k = len(log.transitions) - 1
        while k >= 0 and log.transitions[k].time_s != t_to:
            k -= 1
        to = take_off_figures(log.states[k], t_to)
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
        max_slip_over_toe_length=slip / run.toe_length,
        dynamics_evaluations=int(run.evaluations),
        wall_time_s=_time.perf_counter() - wall0,
        integrator=run.settings.integrator,
        **({} if summary_extra is None else summary_extra(t_to)),
    )
    return SimulationResult(
        events=timeline.events,
        summary=summary,
        total_mass_kg=mass_kg,
        toe_length_m=run.toe_length,
        contact_names=names,
        coordinate_names=coordinate_names,
        contact=run.law,
        **(result_extra or {}),
        **series,
    )


def _max_slip(run: RunMonitor, t_out, series, loaded0, x0) -> float:
    """Largest |x_toe - x_toe at load-up| over loaded output samples [m]."""
    pos = series["contact_position"][:, :, 0]
    fn = series["contact_force"][:, :, 1]
    log = run.log
    worst = 0.0
    for i in range(run.nc):
        starts_t = [-math.inf] if loaded0[i] else []
        starts_x = [x0[i]] if loaded0[i] else []
        prev = loaded0[i]
        for tr, xs in zip(log.transitions, log.toe_x, strict=True):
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
