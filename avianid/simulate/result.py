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
    weight, and at the contact events (just after each change of the loaded set, where
    a touching-down toe's damper makes the force jump); peak_vertical_force_located says
    which gave the peak ("contact event", "integration step" or "output sample") and
    peak_vertical_force_time_s when.
    peak_horizontal_force_over_weight: largest |net horizontal ground force| / weight over
    the output samples and the contact events (located and timed likewise).
    max_slip_over_toe_length: largest tangential displacement of a toe during one
    loaded episode (sampled at the output step) / toe length, where the "toe length" (the
    paper's) is toe_span_m, the distance from the rear to the front toe at the start (the
    foot's span, not one toe's); max_slip_per_toe_over_toe_length the same per contact
    frame (each over that one span: times toe_span_m for metres).

    Free flight (flight_*): the first instant from which no toe is below the surface to
    the end of the run, so that no contact law acts any more (located as an event, like the
    contact switches).  flight_speed_m_s / flight_angle_deg: the free-flight (ballistic)
    CoM velocity carried back to the take-off instant, v(t_flight) - g (t_flight - t_take_off),
    so that the difference from take_off_* is what the toes did after unloading, not
    gravity; flight_start_speed_m_s / flight_start_angle_deg: the CoM velocity at the flight
    start itself; flight_pitch_rate_deg_s: the body pitch rate there [deg/s].  Under the
    paper's friction law a toe still below the surface after
    take-off keeps being pushed by its damper, so flight_* differ from take_off_*; None
    without take-off or when a toe stays below the surface.  dynamics_evaluations counts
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
    flight_start_time_s: float | None = None
    flight_speed_m_s: float | None = None
    flight_angle_deg: float | None = None
    flight_pitch_rate_deg_s: float | None = None
    flight_start_speed_m_s: float | None = None
    flight_start_angle_deg: float | None = None
    peak_vertical_force_located: str = "integration step"
    peak_vertical_force_time_s: float | None = None
    peak_horizontal_force_over_weight: float | None = None
    peak_horizontal_force_located: str | None = None
    peak_horizontal_force_time_s: float | None = None
    max_slip_per_toe_over_toe_length: dict | None = None
    toe_span_m: float | None = None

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
            "flight_start_time_s",
            "flight_speed_m_s",
            "flight_angle_deg",
            "flight_pitch_rate_deg_s",
            "flight_start_speed_m_s",
            "flight_start_angle_deg",
            "rear_toe_off_time_s",
            "stutter",
            "stutter_times_s",
            "tipping_time_s",
            "peak_vertical_force_over_weight",
            "peak_vertical_force_located",
            "peak_vertical_force_time_s",
            "peak_horizontal_force_over_weight",
            "peak_horizontal_force_located",
            "peak_horizontal_force_time_s",
            "max_slip_over_toe_length",
            "max_slip_per_toe_over_toe_length",
            "toe_span_m",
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
            elif isinstance(v, dict):
                v = {k: float(x) for k, x in v.items()}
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
    empty / None.  evaluation_breakdown: where the adaptive integrator counts them, the
    dynamics evaluations by purpose (accepted and rejected steps, steps straddling a
    contact switch, event location, crossing the switch, the initial one), else None.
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
    evaluation_breakdown: dict | None = None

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
    weight = mass_kg * G
    peaks = _peaks(series, log, run.peak_fy, run.peak_fy_time)
    slips = _max_slip(run, t_out, series, loaded0, tuple(e[0] for e in aux0))
    t_to = timeline.take_off_time_s
    to = dict(speed=None, angle=None, pitch=None, rate=None)
    flight = dict(speed=None, angle=None, pitch=None, rate=None, start_speed=None, start_angle=None)
    t_flight = None
    if t_to is not None:
        k = len(log.transitions) - 1
        while k >= 0 and log.transitions[k].time_s != t_to:
            k -= 1
        to = take_off_figures(log.states[k], t_to)
        below_at_end = bool(np.any(series["contact_position"][-1, :, 1] < 0.0))
        t_flight, s_flight = _flight_start(log, below_at_end, t_to, log.states[k])
        if t_flight is not None:
            flight = _ballistic_at_take_off(take_off_figures(s_flight, t_flight), t_flight - t_to)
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
        peak_vertical_force_over_weight=peaks["fy"][0] / weight,
        peak_vertical_force_located=peaks["fy"][1],
        peak_vertical_force_time_s=peaks["fy"][2],
        peak_horizontal_force_over_weight=peaks["fx"][0] / weight,
        peak_horizontal_force_located=peaks["fx"][1],
        peak_horizontal_force_time_s=peaks["fx"][2],
        max_slip_over_toe_length=max(slips) / run.toe_length,
        max_slip_per_toe_over_toe_length={n: x / run.toe_length for n, x in zip(names, slips, strict=True)},
        toe_span_m=float(run.toe_length),
        dynamics_evaluations=int(run.evaluations),
        wall_time_s=_time.perf_counter() - wall0,
        integrator=run.settings.integrator,
        flight_start_time_s=t_flight,
        flight_speed_m_s=flight["speed"],
        flight_angle_deg=flight["angle"],
        flight_pitch_rate_deg_s=flight["rate"],
        flight_start_speed_m_s=flight["start_speed"],
        flight_start_angle_deg=flight["start_angle"],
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
        **({"evaluation_breakdown": dict(run.breakdown)} if run.breakdown else {}),
        **(result_extra or {}),
        **series,
    )


def _ballistic_at_take_off(figures: dict, dt_s: float) -> dict:
    """Flight figures at the flight start, dt_s [s] after take-off, with the CoM velocity
    also carried back along the ballistic path to the take-off instant (speed, angle)."""
    a = math.radians(figures["angle"])
    vx = figures["speed"] * math.cos(a)
    vy = figures["speed"] * math.sin(a) + G * dt_s
    return dict(figures, start_speed=figures["speed"], start_angle=figures["angle"],
                speed=math.hypot(vx, vy), angle=math.degrees(math.atan2(vy, vx)))


def _flight_start(log, below_at_end: bool, t_to: float, s_to):
    """(time [s], state) from which no contact is below the surface to the end of the
    run, at or after take-off t_to; (None, None) if a contact is below it at the end.

    The last located change of the surface set after take-off that leaves no contact
    below; the take-off itself if none (the toes left the surface as they unloaded)."""
    if below_at_end:
        return None, None
    for t_k, below_k, s_k in reversed(log.surface):
        if t_k < t_to:
            break
        if not any(below_k):
            return t_k, s_k
    return t_to, s_to


def _peaks(series, log, peak_fy_steps: float, peak_fy_step_time: float | None) -> dict:
    """Largest net vertical and |horizontal| ground force [N] with where each was found
    and when [s]: {"fy": (value, located, time), "fx": (...)} (peak_fy_steps at
    peak_fy_step_time: the integration steps' largest)."""
    t = series["t"]
    grf = series["grf"]
    out = {}
    for key, col, step_value in (("fy", 1, peak_fy_steps), ("fx", 0, -math.inf)):
        values = np.abs(grf[:, col]) if key == "fx" else grf[:, col]
        i = int(np.argmax(values))
        best = (float(values[i]), "output sample", float(t[i]))
        for tr, forces in zip(log.transitions, log.forces, strict=True):
            f = sum(fc[col] for fc in forces)
            f = abs(f) if key == "fx" else f
            if f > best[0]:
                best = (float(f), "contact event", float(tr.time_s))
        if step_value > best[0]:
            best = (float(step_value), "integration step", peak_fy_step_time)
        out[key] = best
    return out


def _max_slip(run: RunMonitor, t_out, series, loaded0, x0) -> list[float]:
    """Per contact, largest |x_toe - x_toe at load-up| over loaded output samples [m]."""
    pos = series["contact_position"][:, :, 0]
    fn = series["contact_force"][:, :, 1]
    log = run.log
    worsts = []
    for i in range(run.nc):
        worst = 0.0
        starts_t = [-math.inf] if loaded0[i] else []
        starts_x = [x0[i]] if loaded0[i] else []
        prev = loaded0[i]
        for tr, xs in zip(log.transitions, log.toe_x, strict=True):
            if tr.loaded[i] and not prev:
                starts_t.append(tr.time_s)
                starts_x.append(xs[i])
            prev = tr.loaded[i]
        if not starts_t:
            worsts.append(worst)
            continue
        on = fn[:, i] > 0.0
        idx = np.searchsorted(np.array(starts_t), t_out, side="right") - 1
        ok = on & (idx >= 0)
        if np.any(ok):
            d = np.abs(pos[ok, i] - np.array(starts_x)[idx[ok]])
            worst = max(worst, float(np.max(d)))
        worsts.append(worst)
    return worsts
