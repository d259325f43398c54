"""Kinematic modulation of toe-off and tipping through the TMT joint (paper section 4.2).

The paper modifies the guinea fowl's TMT kinematics in two ways and reports two effects:

* a faster TMT extension in the *final extension phase* delays toe-off, because the time
  at which the vertical body acceleration falls to -g (eq. 2) moves later;
* a deeper *early TMT drop* moves the CoP back and delays tipping onto the front toe.

The two modifications and the phases they act on (:func:`scale_tmt_rate`,
:func:`deepen_tmt_drop`, :func:`tmt_phases`) are kinematics transforms, defined in
:mod:`avianid.kinematics.modulation` and re-exported here (:mod:`avianid.studies.sweep` calls
them for ``tmt_rate_scale`` / ``tmt_drop_scale``).  This module gives the "analytical
reasons" computed from the kinematics alone (:func:`flat_foot_prediction`: CoM acceleration
and CoP with the foot held flat, the time a_y first reaches -g), and
:func:`modulation_study`, which runs the ground simulation over a set of factors and
reports the trends as a JSON-ready dict.

What the modifications do to the dynamics (foot held flat, any leg masses).  Changing
q_tmt by Delta(t) rotates everything above the TMT joint rigidly about it, so the
whole-body CoM becomes G' = R(Delta) G (TMT joint at the origin).  Hence:

* rate: y_G' = x_G sin(Delta) + y_G cos(Delta).  Where the original TMT turns at omega
  and the scaled one at f omega (Delta' = (f - 1) omega), a_y changes by about
  (f - 1) x_G omega' - (f^2 - 1) y_G omega^2 (G relative to the TMT joint): the TMT lifts
  the CoM only through the CoM's small horizontal offset x_G, against a centripetal term
  that always lowers it and grows with the rate.  A faster TMT therefore delays the
  instant a_y reaches -g (eq. 2) only where the TMT accelerates in the sense that lifts G
  (anticlockwise for G ahead of the joint) while its rate is still small, e.g. a distal
  joint that starts to extend last, just before toe-off; a fast TMT, or one rotating
  clockwise with G ahead, brings that instant forward.  The sign is a property of the
  kinematics, which :func:`modulation_study` measures rather than assumes.
* drop: over the early phase [t_a, t0] (the drop's descent, the phase "prior to the leg
  extending") the modification starts from zero and ends with zero rate.  A rigid
  rotation at rest leaves the angular momentum about the joint unchanged, so the moment
  impulse of the ground reaction about the TMT joint changes by exactly
  m g int (x_G' - x_G) dt and the vertical impulse by m (y_G'(t0) - y_G(t0))' (the
  CoM's vertical velocity at t0, a small term): the CoP of the ground impulse over the
  early phase (:func:`impulse_cop`) moves with the CoM's static shift.  A countermovement
  that rotates the leg anticlockwise (q_tmt increasing: the CoM, above the joint, moves
  back) moves it back; a clockwise one (q_tmt falling, the literal "drop" of the toe
  angle) moves it forward.  The instantaneous CoP is dominated by the dynamic term
  I_O Delta'' / F_y and swings both ways.  The kinematics after t_b are unchanged, so a
  tip onto the front toe after t_b can move only through the contact dynamics' memory
  (foot pitch, stutters) of the earlier motion.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..conventions import G
from ..errors import InputError, SimulationError, UnknownNameError
from ..kinematics.modulation import (
    DEFAULT_BLEND_FRACTION,
    DEFAULT_MIN_EXCURSION_RAD,
    TMT,
    TmtPhases,
    deepen_tmt_drop,
    scale_tmt_rate,
    tmt_phases,
)
from ..kinematics.trajectory import JointMotion

__all__ = [
    "DEFAULT_BLEND_FRACTION",
    "DEFAULT_MIN_EXCURSION_RAD",
    "FlatFootPrediction",
    "TmtPhases",
    "case_row",
    "deepen_tmt_drop",
    "flat_foot_prediction",
    "impulse_cop",
    "minus_g_time",
    "modulation_study",
    "scale_tmt_rate",
    "tmt_phases",
]


def minus_g_time(t: np.ndarray, accel_y: np.ndarray, *, t_from: float | None = None
                 ) -> float | None:
    """First time [s] after ``t_from`` at which the vertical CoM acceleration ``accel_y``
    (n,) [m/s^2] falls to -g from above (eq. 2: the toe-off condition of a massless-leg
    jumper), linearly interpolated between samples ``t`` (n,) [s]; None if it never does.
    A stretch already at or below -g at ``t_from`` (or at the first sample) is skipped:
    only a fall to -g counts."""
    t = np.asarray(t, dtype=float)
    ay = np.asarray(accel_y, dtype=float)
    if t.ndim != 1 or ay.shape != t.shape:
        raise InputError(f"t and accel_y must be 1-D of equal length, got {t.shape} and "
                         f"{ay.shape}", field="accel_y")
    # A relative slack of 1e-9 g: in flight the simulator's a_y is -g to rounding.
    below = ay + G <= 1e-9 * G
    start = 0 if t_from is None else int(np.searchsorted(t, t_from, side="left"))
    above = np.flatnonzero(~below[start:])
    if not above.size:
        return None
    first_above = start + int(above[0])
    hits = np.flatnonzero(below[first_above:])
    if not hits.size:
        return None
    i = first_above + int(hits[0])
    a0, a1 = ay[i - 1] + G, ay[i] + G
    return float(t[i - 1] + (t[i] - t[i - 1]) * a0 / (a0 - a1))


@dataclass(frozen=True)
class FlatFootPrediction:
    """What the joint kinematics alone predict with the foot held flat on rigid ground.

    The foot frame is the world frame (TMT joint at the origin, toes on y = 0); the
    support is the inverse-dynamics reaction (:func:`avianid.dynamics.inverse.support_reactions`).

    t: (n,) [s].  com_position_world, com_acceleration_world: (n, 2) whole-body CoM [m,
    m/s^2].  force_world: (n, 2) ground force on the bird [N]; moment_origin: (n,) its
    moment about the origin [N m] (nose-up positive).  cop_x: (n,) CoP x = M / F_y [m], NaN
    where F_y is below 1e-3 of the weight (a flat foot would have to pull).  rear_toe_x_m,
    front_toe_x_m: the toes [m].  minus_g_time_s: first time a_y <= -g (eq. 2: predicted
    toe-off), None if never.  front_tip_time_s: first time, up to minus_g_time_s (or the
    end), at which cop_x reaches the front toe (the foot would start to tip onto it), None
    if never.
    """

    t: np.ndarray
    com_position_world: np.ndarray
    com_acceleration_world: np.ndarray
    force_world: np.ndarray
    moment_origin: np.ndarray
    cop_x: np.ndarray
    rear_toe_x_m: float
    front_toe_x_m: float
    minus_g_time_s: float | None
    front_tip_time_s: float | None

    def __post_init__(self):
        n = np.shape(self.t)[0]
        for name, shape in (("t", (n,)), ("com_position_world", (n, 2)),
                            ("com_acceleration_world", (n, 2)), ("force_world", (n, 2)),
                            ("moment_origin", (n,)), ("cop_x", (n,))):
            if np.shape(getattr(self, name)) != shape:
                raise InputError(f"shape {np.shape(getattr(self, name))}, expected {shape}",
                                 field=name)
        if not self.rear_toe_x_m < self.front_toe_x_m:
            raise InputError("the rear toe must lie behind the front toe",
                             field="front_toe_x_m", value=self.front_toe_x_m)

    def impulse_cop(self, t_from: float, t_to: float) -> float | None:
        """CoP of the ground impulse over [t_from, t_to] [m] (see :func:`impulse_cop`)."""
        return impulse_cop(self.t, self.force_world[:, 1], self.moment_origin, t_from, t_to)


def impulse_cop(t: np.ndarray, force_y: np.ndarray, moment_z: np.ndarray, t_from: float,
                t_to: float) -> float | None:
    """CoP x [m] of the ground impulse over [t_from, t_to]: integral M_z dt / integral F_y dt
    (trapezoidal on the samples in the window), i.e. the F_y-weighted mean of the CoP.

    ``t`` (n,) [s]; ``force_y`` (n,) vertical ground force [N]; ``moment_z`` (n,) its
    moment about the world origin [N m].  Unlike a plain mean of the CoP it stays finite
    where F_y passes through zero.  None if the window holds < 2 samples or no impulse.
    """
    t = np.asarray(t, dtype=float)
    sel = (t >= t_from) & (t <= t_to)
    if sel.sum() < 2:
        return None
    from scipy.integrate import trapezoid

    fy = trapezoid(np.asarray(force_y, dtype=float)[sel], t[sel])
    mz = trapezoid(np.asarray(moment_z, dtype=float)[sel], t[sel])
    return float(mz / fy) if fy > 0 else None


def _toe_positions(bird) -> tuple[float, float]:
    """x [m] of the rear and front toe frames in the foot (root) frame."""
    from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE

    model = bird.model
    out = []
    for name in (FRAME_REAR_TOE, FRAME_FRONT_TOE):
        if not model.existFrame(name):
            raise UnknownNameError("frame", name, [f.name for f in model.frames])
        frame = model.frames[model.getFrameId(name)]
        if frame.parentJoint != 1:
            raise InputError(f"frame '{name}' must be attached to the foot (the root)",
                             field=name)
        out.append(float(frame.placement.translation[0]))
    return out[0], out[1]


def flat_foot_prediction(bird, motion: JointMotion, *, step_s: float = 1e-4,
                         t_end_s: float | None = None) -> FlatFootPrediction:
    """Eqs. 1-4 on the kinematics: CoM acceleration and CoP with the foot held flat.

    ``bird``: a ground model (:func:`avianid.model.bird.load_bird`, kind "ground");
    ``motion``: its joint motion; sampled every ``step_s`` [s] from its start to
    ``t_end_s`` (default its end).  This is the paper's "prediction from the system
    acceleration profile" (section 2.3): no contact dynamics, no foot rotation.
    """
    from ..dynamics.inverse import support_reactions
    from ..stability import center_of_pressure_from_wrench

    if not (math.isfinite(step_s) and step_s > 0):
        raise InputError("must be a positive time step [s]", field="step_s", value=step_s)
    t1 = motion.t_end if t_end_s is None else float(t_end_s)
    if not motion.t_start < t1 <= motion.t_end:
        raise InputError(f"must lie in ({motion.t_start}, {motion.t_end}] s", field="t_end_s",
                         value=t_end_s)
    n = max(int(math.ceil((t1 - motion.t_start) / step_s)) + 1, 3)
    traj = motion.sample(np.linspace(motion.t_start, t1, n))
    r = support_reactions(bird, traj)
    weight = r.mass_kg * G
    cop = center_of_pressure_from_wrench(r.force_world, r.moment_contact, body_weight_n=weight)
    acc = r.com_acceleration_world
    rear, front = _toe_positions(bird)
    t_g = minus_g_time(traj.t, acc[:, 1])
    reach = np.flatnonzero((cop >= front) & (traj.t <= (t_g if t_g is not None else t1)))
    tip = float(traj.t[reach[0]]) if reach.size else None
    return FlatFootPrediction(t=traj.t, com_position_world=r.com_position_world,
                              com_acceleration_world=acc, force_world=r.force_world,
                              moment_origin=r.moment_contact, cop_x=cop, rear_toe_x_m=rear,
                              front_toe_x_m=front, minus_g_time_s=t_g, front_tip_time_s=tip)


# ---------------------------------------------------------------------------------------
# The study
# ---------------------------------------------------------------------------------------

def _rows_or_none(out: dict, key: str) -> list:
    """The study's rows of ``key``, or [None] if any failed."""
    rows = [r for r in out[key] if "error" not in r]
    return rows if len(rows) == len(out[key]) else [None]


def _later_or_never(rows: Sequence[dict | None]) -> bool | None:
    """The first tip onto the front toe (``first_tipping_time_s``; None: no tip, later than
    any tip) never earlier from one factor's row to the next and later at least once; None
    if a case failed (rows == [None]) or there are fewer than two."""
    if len(rows) < 2 or any(r is None for r in rows):
        return None
    t = np.array([math.inf if r["first_tipping_time_s"] is None else r["first_tipping_time_s"]
                  for r in rows])
    later = t[1:] > t[:-1]
    same = t[1:] == t[:-1]  # inf == inf: neither tips
    return bool(np.all(later | same) and np.any(later))


def _monotone(values: Sequence[float | None], increasing: bool) -> bool | None:
    """Strictly monotone in the given sense (None if any value is missing)."""
    if len(values) < 2 or any(v is None for v in values):
        return None
    d = np.diff(np.asarray(values, dtype=float))
    return bool(np.all(d > 0) if increasing else np.all(d < 0))


def _as_motion(motion_or_trial, bird):
    if isinstance(motion_or_trial, JointMotion):
        return motion_or_trial, None
    if isinstance(motion_or_trial, str):
        from ..kinematics.trials import load_trial

        wings = bool(bird.variant.wings) if bird.variant is not None else False
        trial = load_trial(motion_or_trial, wings=wings)
        return trial.motion, trial.name
    motion = getattr(motion_or_trial, "motion", None)
    if isinstance(motion, JointMotion):
        return motion, getattr(motion_or_trial, "name", None)
    raise InputError("expected a JointMotion, a Trial or a bundled trial name, got "
                     f"{type(motion_or_trial).__name__}", field="motion_or_trial")


def _first_event(sim, kind: str) -> float | None:
    return next((float(e.time_s) for e in sim.events if e.kind == kind), None)


def case_row(bird, motion: JointMotion, stiffness: str | float = "firm", settings=None, *,
             early_phase_s: tuple[float, float] | None = None,
             extension_start_s: float | None = None) -> dict:
    """Simulate one (modified) motion on the ground and predict it with the foot flat: a
    row of :func:`modulation_study` (JSON-ready; see there for the keys).

    ``early_phase_s``: the window of the early CoP (None: no early CoP);
    ``extension_start_s``: t0, from which the -g instants are searched (default: the
    motion's start).  ``settings`` default: the adaptive integrator.
    """
    from ..jobs.ground import run_ground
    from ..simulate import SimulationSettings

    settings = settings or SimulationSettings(integrator="adaptive")
    early = early_phase_s
    t_ext = motion.t_start if extension_start_s is None else float(extension_start_s)

    pred = flat_foot_prediction(bird, motion)
    sim = run_ground(bird, motion, stiffness, settings).simulation
    s = sim.summary
    j = motion.joint_names.index(TMT)
    q_end = float(motion.evaluate(np.array([motion.t_end]))[0][0, j])
    # The simulated a_y is -g exactly while no contact carries load, so the instants it
    # falls to -g are the lift-offs (stutters and the take-off), located exactly.
    lift_offs = [float(e.time_s) for e in sim.events if e.kind == "lift_off"]
    row = {
        "take_off_time_s": s.take_off_time_s,
        "first_lift_off_time_s": lift_offs[0] if lift_offs else None,
        "minus_g_time_s": next((x for x in lift_offs if x >= t_ext), None),
        "predicted_minus_g_time_s": minus_g_time(pred.t, pred.com_acceleration_world[:, 1],
                                                 t_from=t_ext),
        "tipping_time_s": s.tipping_time_s,
        "first_tipping_time_s": _first_event(sim, "tipping"),
        "rear_toe_off_time_s": s.rear_toe_off_time_s,
        "predicted_front_tip_time_s": pred.front_tip_time_s,
        "stutter_count": len(s.stutter_times_s),
        "take_off_speed_m_s": s.take_off_speed_m_s,
        "take_off_angle_deg": s.take_off_angle_deg,
        "final_tmt_deg": math.degrees(q_end),
        "early_cop_m": None,
        "predicted_early_cop_m": None,
    }
    if early is not None:
        row["early_cop_m"] = impulse_cop(sim.t, sim.grf[:, 1], sim.grf_moment_origin, *early)
        row["predicted_early_cop_m"] = pred.impulse_cop(*early)
    return row


def modulation_study(motion_or_trial, bird, stiffness: str | float = "firm",
                     rate_factors: Sequence[float] = (0.8, 1.0, 1.2),
                     drop_factors: Sequence[float] = (1.0, 1.5, 2.0), *,
                     settings=None) -> dict:
    """The section-4.2 experiment: ground simulations over TMT rate and drop factors.

    ``motion_or_trial``: a JointMotion, a :class:`avianid.kinematics.trials.Trial` or a bundled trial
    name; ``bird``: its ground model; ``stiffness``: preset or N/m; ``settings``: a
    :class:`avianid.simulate.SimulationSettings` (default: the adaptive integrator).

    Returns a JSON-ready dict: ``phases`` (:meth:`TmtPhases.to_dict`), ``early_phase_s``
    (the drop's descent [t_a, t0] of the original motion, the window of the early CoP;
    None without a drop) and, per factor, rows in ``tmt_rate_scale`` and
    ``tmt_drop_scale``: the simulated take-off time; ``first_lift_off_time_s`` (the first
    time the simulated a_y reaches -g, stutter or take-off); ``minus_g_time_s``, the first
    such instant in the final extension phase (t >= t0); ``predicted_minus_g_time_s``, the
    flat-foot prediction of that instant (:func:`flat_foot_prediction`, first fall of a_y
    to -g after t0); ``tipping_time_s`` (the summary's final tip onto the front toe) and
    the first tipping event; rear-toe-off; the stutter count; ``early_cop_m`` and
    ``predicted_early_cop_m``, the simulated and flat-foot CoP of the ground impulse over
    the early phase (:func:`impulse_cop`); the final TMT angle; take-off speed and angle.
    A case that fails (joint limits, a diverging run) carries ``error`` instead.
    ``trends`` says whether each of the paper's predictions holds across the factors
    (strictly monotone; None if a value is missing): take-off and the -g instant later
    with a faster TMT; the early CoP further back and the first tip onto the front toe
    later with a deeper drop (a run that never tips counts as later than any that does;
    never earlier from one factor to the next, later at least once).  Default
    rate factors 0.8-1.2: larger ones take the bundled guinea fowl's TMT past 180 deg.
    """
    from ..simulate import SimulationSettings

    settings = settings or SimulationSettings(integrator="adaptive")
    motion, name = _as_motion(motion_or_trial, bird)
    phases = tmt_phases(motion)
    early = (phases.drop_start_s, phases.extension_start_s) if phases.has_drop else None
    out = {"trial": name, "stiffness": stiffness, "phases": phases.to_dict(),
           "early_phase_s": list(early) if early else None}
    for key, func, factors in (("tmt_rate_scale", scale_tmt_rate, rate_factors),
                               ("tmt_drop_scale", deepen_tmt_drop, drop_factors)):
        rows = []
        for f in sorted(float(x) for x in factors):
            try:
                row = case_row(bird, func(motion, f), stiffness, settings, early_phase_s=early,
                               extension_start_s=phases.extension_start_s)
                rows.append({"factor": f, **row})
            except (InputError, SimulationError) as err:
                rows.append({"factor": f, "error": str(err)})
        out[key] = rows

    def col(key, name):
        return [None if r is None else r[name] for r in _rows_or_none(out, key)]

    out["trends"] = {
        "toe_off_later_with_rate": _monotone(col("tmt_rate_scale", "take_off_time_s"), True),
        "minus_g_later_with_rate": _monotone(col("tmt_rate_scale", "minus_g_time_s"), True),
        "predicted_minus_g_later_with_rate": _monotone(
            col("tmt_rate_scale", "predicted_minus_g_time_s"), True),
        "cop_back_with_drop": _monotone(col("tmt_drop_scale", "early_cop_m"), False),
        "predicted_cop_back_with_drop": _monotone(
            col("tmt_drop_scale", "predicted_early_cop_m"), False),
        "tipping_later_with_drop": _later_or_never(_rows_or_none(out, "tmt_drop_scale")),
    }
    return out
