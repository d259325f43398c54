"""Kinematic modulation of toe-off and tipping through the TMT joint (paper section 4.2).

The paper modifies the guinea fowl's TMT kinematics in two ways and reports two effects:

* a faster TMT extension in the *final extension phase* delays toe-off, because the time
  at which the vertical body acceleration falls to -g (eq. 2) moves later;
* a deeper *early TMT drop* moves the CoP back and delays tipping onto the front toe.

This module provides the two modifications (:func:`scale_tmt_rate`,
:func:`deepen_tmt_drop`, both ``(motion, factor) -> JointMotion`` with factor 1 meaning
unchanged; :mod:`avianid.studies.sweep` calls them for ``tmt_rate_scale`` / ``tmt_drop_scale``),
the "analytical reasons" computed from the kinematics alone (:func:`flat_foot_prediction`:
CoM acceleration and CoP with the foot held flat, the time a_y first reaches -g), and
:func:`modulation_study`, which runs the ground simulation over a set of factors and
reports the trends as a JSON-ready dict.

Phases (:func:`tmt_phases`), defined from the TMT coordinate q_tmt(t) alone:

* The TMT curve is reduced to its turning points with a hysteresis of
  ``min_excursion_rad`` (default 1 deg): a local extremum counts only once the angle has
  moved back from it by at least that much, so spline wiggles are ignored.  Consecutive
  turning points bound monotone *legs*; the first is the start of the trial (or, if the
  TMT is held still at first, the instant it starts to move), the last its final extreme.
* The *final extension phase* is the TMT's largest leg (its biggest monotone excursion;
  the later one on a tie): from its start t0 (a turning point, or the trial's start) to
  its end t1; its direction is the extension direction s = +1 or -1.
* The *early drop* is the leg just before it: the TMT's countermovement against s that
  precedes the extension, from the turning point t_a (level q_ref = q(t_a)) to the bottom
  t0; it ends at t_b, when the extending TMT first regains q_ref (or at the trial's end).
  In Henry et al.'s data the toe angle falls and then rises; the definition does not
  assume which sign either movement has.  A TMT whose largest excursion is its first leg
  has no drop.

Modifications (both keep q_tmt C2, so accelerations stay finite and continuous; v and a
are their exact derivatives; every other joint is returned unchanged):

* rate: ``q'(t) = q(t) + (f - 1) w(t) (q(t) - q(t0))`` with ``w`` a C2 quintic
  smoothstep rising from 0 at t0 to 1 at t0 + blend (default 20 % of the extension leg):
  from then on the TMT's angular rate is exactly f times the original, and its excursion
  from q(t0) is f times larger, so the FINAL TMT ANGLE CHANGES (to q(t0) + f (q(t_end) -
  q(t0))).  The timeline is unchanged (a time warp would shorten the trial instead).
* drop: ``q'(t) = q(t) + (f - 1) W(t) (q(t) - q_ref)`` with ``W`` a C2 window that rises
  from 0 at t_a to 1 at the bottom t0 and falls back to 0 at t_b (quintic smoothsteps on
  each side).  The depth below q_ref at the bottom becomes exactly f times the original
  (for f >= 1 that is the new maximum depth); q' crosses q_ref exactly where q does, so the
  phases of the modified motion are the same; the pose at t_start and from t_b on, and the
  final angle, are unchanged.

Joint limits (default :data:`avianid.kinematics.angles.DEFAULT_LIMITS`, tmt in [0, pi]) are
checked on the modified angle; a factor that leaves them is an :class:`InputError` that
names the largest factor that stays within them.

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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid
from scipy.optimize import brentq

from ..conventions import G
from ..errors import InputError, SimulationError, UnknownNameError
from ..kinematics.angles import DEFAULT_LIMITS, LIMIT_TOLERANCE_RAD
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

TMT = "tmt"
DEFAULT_MIN_EXCURSION_RAD = math.radians(1.0)
"""Hysteresis of the turning-point search [rad]: smaller reversals are wiggles, not phases."""
DEFAULT_BLEND_FRACTION = 0.2
"""Rate scaling blends in over this fraction of the extension leg (see module docstring)."""
PHASE_STEP_S = 1e-4
"""Grid on which the TMT curve is searched for turning points [s]; times are then refined
by root finding on the motion itself."""


# ---------------------------------------------------------------------------------------
# Smooth steps
# ---------------------------------------------------------------------------------------

def _smoothstep(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic smoothstep S(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1] (0 below, 1 above) and its
    first two derivatives; S' and S'' vanish at both ends, so a blend with S is C2."""
    x = np.clip(x, 0.0, 1.0)
    s = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
    ds = 30.0 * x * x * (1.0 - x) ** 2
    dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)
    return s, ds, dds


def _ramp_up(t: np.ndarray, t0: float, width: float):
    """S((t - t0) / width) and its time derivatives."""
    s, ds, dds = _smoothstep((t - t0) / width)
    return s, ds / width, dds / width**2


def _drop_window(t: np.ndarray, t_a: float, t_bottom: float, t_b: float):
    """W(t): 0 before t_a, up to 1 at t_bottom, down to 0 at t_b, 0 after; C2 (S'(1) =
    S''(1) = 0 joins the two sides smoothly at the peak).  Returns W, W', W''."""
    up = _ramp_up(t, t_a, t_bottom - t_a)
    s, ds, dds = _smoothstep((t_b - t) / (t_b - t_bottom))
    width = t_b - t_bottom
    down = (s, -ds / width, dds / width**2)
    left = t <= t_bottom
    return tuple(np.where(left, u, d) for u, d in zip(up, down, strict=True))


# ---------------------------------------------------------------------------------------
# Phases of the TMT coordinate
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class TmtPhases:
    """Phases of the TMT coordinate (see the module docstring for the definitions).

    Times [s], angles [rad] (relative coordinate q_tmt).

    turning_points_s: (k,) times of the turning points found, the start of the trial and
        the last extreme included, increasing.
    extension_start_s, extension_end_s: t0 and t1 of the final extension phase (its
        largest monotone leg); the rate modulation acts from t0 to the end of the trial.
    extension_sign: +1 if q_tmt increases during the extension, -1 if it decreases.
    extension_range_rad: |q(t1) - q(t0)|.
    drop_start_s, drop_end_s: t_a (top of the early drop) and t_b (the extending TMT
        regains the top's level, or the trial's end); None without a drop.  The bottom of
        the drop is extension_start_s.
    drop_reference_rad: q_ref = q(t_a); drop_depth_rad: |q_ref - q(t0)| (> 0); None
        without a drop.
    """

    turning_points_s: np.ndarray
    extension_start_s: float
    extension_end_s: float
    extension_sign: int
    extension_range_rad: float
    drop_start_s: float | None = None
    drop_end_s: float | None = None
    drop_reference_rad: float | None = None
    drop_depth_rad: float | None = None

    def __post_init__(self):
        tp = np.array(self.turning_points_s, dtype=float)
        if tp.ndim != 1 or tp.size < 2 or np.any(np.diff(tp) <= 0):
            raise InputError("needs >= 2 increasing times", field="turning_points_s",
                             value=self.turning_points_s)
        tp.setflags(write=False)
        object.__setattr__(self, "turning_points_s", tp)
        if self.extension_sign not in (-1, 1):
            raise InputError("must be +1 or -1", field="extension_sign",
                             value=self.extension_sign)
        if not self.extension_start_s < self.extension_end_s:
            raise InputError("extension must end after it starts", field="extension_end_s",
                             value=self.extension_end_s)
        drop = (self.drop_start_s, self.drop_end_s, self.drop_reference_rad,
                self.drop_depth_rad)
        if any(x is None for x in drop) and not all(x is None for x in drop):
            raise InputError("give all of the drop fields or none", field="drop_start_s")
        if self.has_drop:
            if not self.drop_start_s < self.extension_start_s < self.drop_end_s:
                raise InputError("need drop_start_s < extension_start_s < drop_end_s",
                                 field="drop_end_s", value=self.drop_end_s)
            if not self.drop_depth_rad > 0:
                raise InputError("must be > 0", field="drop_depth_rad",
                                 value=self.drop_depth_rad)

    @property
    def has_drop(self) -> bool:
        return self.drop_start_s is not None

    def to_dict(self) -> dict:
        """JSON-ready (angles also in degrees)."""
        d = {"turning_points_s": [float(x) for x in self.turning_points_s],
             "extension_start_s": float(self.extension_start_s),
             "extension_end_s": float(self.extension_end_s),
             "extension_sign": int(self.extension_sign),
             "extension_range_deg": math.degrees(self.extension_range_rad)}
        if self.has_drop:
            d.update(drop_start_s=float(self.drop_start_s), drop_end_s=float(self.drop_end_s),
                     drop_reference_deg=math.degrees(self.drop_reference_rad),
                     drop_depth_deg=math.degrees(self.drop_depth_rad))
        else:
            d.update(drop_start_s=None, drop_end_s=None, drop_reference_deg=None,
                     drop_depth_deg=None)
        return d


def _tmt_column(motion: JointMotion) -> int:
    if TMT not in motion.joint_names:
        raise UnknownNameError("joint", TMT, motion.joint_names)
    j = motion.joint_names.index(TMT)
    if motion.units[j] != "rad":
        raise InputError(f"the TMT coordinate must be an angle [rad], not {motion.units[j]}",
                         field=TMT, value=motion.units[j])
    return j


def _tmt(motion: JointMotion, j: int, t):
    q, v, a = motion.evaluate(np.atleast_1d(np.asarray(t, dtype=float)))
    return q[:, j], v[:, j], a[:, j]


def _turning_indices(q: np.ndarray, threshold: float) -> list[int]:
    """Indices of the turning points of samples ``q`` with hysteresis ``threshold``
    (zig-zag reduction): the first sample, each confirmed extremum, the last extreme."""
    pivots = [0]
    direction = 0
    ext = 0
    for i in range(1, q.size):
        x = q[i]
        if direction == 0:
            if x - q[0] >= threshold:
                direction, ext = 1, i
            elif q[0] - x >= threshold:
                direction, ext = -1, i
        elif direction > 0:
            if x > q[ext]:
                ext = i
            elif q[ext] - x >= threshold:
                pivots.append(ext)
                direction, ext = -1, i
        else:
            if x < q[ext]:
                ext = i
            elif x - q[ext] >= threshold:
                pivots.append(ext)
                direction, ext = 1, i
    if ext != pivots[-1]:
        pivots.append(ext)
    return pivots


def tmt_phases(motion: JointMotion, *, min_excursion_rad: float = DEFAULT_MIN_EXCURSION_RAD,
               step_s: float = PHASE_STEP_S) -> TmtPhases:
    """The final extension phase and the early drop of the TMT coordinate of ``motion``.

    ``min_excursion_rad``: hysteresis of the turning-point search [rad];
    ``step_s``: search grid [s].  Interior turning points are refined to the zero of the
    TMT velocity, the drop's end to the crossing of the reference level (root finding on
    the motion).  InputError if the TMT moves less than ``min_excursion_rad``.
    """
    if not (math.isfinite(min_excursion_rad) and min_excursion_rad > 0):
        raise InputError("must be a positive angle [rad]", field="min_excursion_rad",
                         value=min_excursion_rad)
    if not (math.isfinite(step_s) and step_s > 0):
        raise InputError("must be a positive time step [s]", field="step_s", value=step_s)
    j = _tmt_column(motion)
    t0_, t1_ = motion.t_start, motion.t_end
    n = max(int(math.ceil((t1_ - t0_) / step_s)) + 1, 3)
    t = np.linspace(t0_, t1_, n)
    q, v, _ = _tmt(motion, j, t)
    piv = _turning_indices(q, min_excursion_rad)
    if len(piv) < 2:
        raise InputError(f"the TMT angle moves less than {math.degrees(min_excursion_rad):.3g}"
                         " deg over the trial: no extension phase to modulate", field=TMT)

    def v_at(x):
        return float(_tmt(motion, j, x)[1][0])

    # A TMT held still at the start begins its first movement where it leaves that level.
    still = np.flatnonzero(np.abs(q[: piv[1] + 1] - q[0]) > 1e-12 * (1.0 + abs(q[0])))
    piv[0] = max(int(still[0]) - 1, 0) if still.size else 0
    times = []
    for k, i in enumerate(piv):
        ti = float(t[i])
        if 0 < k and 0 < i < n - 1:
            lo, hi = float(t[i - 1]), float(t[i + 1])
            vlo, vhi = v_at(lo), v_at(hi)
            if vlo * vhi < 0:  # a true extremum: put it where the velocity vanishes
                ti = brentq(v_at, lo, hi, xtol=1e-12)
        times.append(ti)
    qp = [float(_tmt(motion, j, x)[0][0]) for x in times]
    legs = [abs(qp[k + 1] - qp[k]) for k in range(len(times) - 1)]
    big = max(range(len(legs)), key=lambda k: (legs[k], k))
    sign = 1 if qp[big + 1] > qp[big] else -1
    common = dict(turning_points_s=np.array(times), extension_start_s=times[big],
                  extension_end_s=times[big + 1], extension_sign=sign,
                  extension_range_rad=legs[big])
    if big == 0:
        return TmtPhases(**common)
    t_a = times[big - 1]
    q_ref = qp[big - 1]
    depth = sign * (q_ref - qp[big])
    # End of the drop: the first time after the bottom that the TMT is back at q_ref.
    after = np.flatnonzero((t > times[big]) & (sign * (q - q_ref) >= 0.0))
    if after.size:
        i = int(after[0])

        def gap(x):
            return sign * (float(_tmt(motion, j, x)[0][0]) - q_ref)

        lo = max(float(t[i - 1]), times[big])
        t_b = brentq(gap, lo, float(t[i]), xtol=1e-12) if gap(lo) < 0 else float(t[i])
    else:
        t_b = float(t1_)
    return TmtPhases(**common, drop_start_s=t_a, drop_end_s=t_b, drop_reference_rad=q_ref,
                     drop_depth_rad=depth)


# ---------------------------------------------------------------------------------------
# The modifications
# ---------------------------------------------------------------------------------------

def _check_factor(factor: float, name: str) -> float:
    if isinstance(factor, bool) or not isinstance(factor, (int, float, np.floating)) \
            or not math.isfinite(factor) or not factor > 0:
        raise InputError(f"must be a positive number (1 = unchanged), got {factor!r}",
                         field=name, value=factor)
    return float(factor)


def _tmt_limits(limits: Mapping[str, tuple[float, float]] | None) -> tuple[float, float]:
    lo, hi = (limits or {}).get(TMT, DEFAULT_LIMITS[TMT])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"joint limits must be finite with lo < hi, got ({lo}, {hi})",
                         source="limits", field=TMT, value=(lo, hi))
    return float(lo), float(hi)


def _round_sig(x: float, *, up: bool, digits: int = 4) -> float:
    """``x`` to ``digits`` significant digits, rounded up or down (never across a bound)."""
    x = float(x)
    if x == 0 or not math.isfinite(x):
        return x
    scale = 10.0 ** (digits - 1 - math.floor(math.log10(abs(x))))
    return (math.ceil(x * scale) if up else math.floor(x * scale)) / scale


def _modulated(motion: JointMotion, j: int, factor: float, window, reference: float,
               what: str, limits, step_s: float) -> JointMotion:
    """``motion`` with q_tmt -> q + (factor - 1) window(t) (q - reference); the window
    function returns (W, W', W'') at times t.  Checks the TMT limits first."""
    k = factor - 1.0

    def func(t):
        q, v, a = motion.evaluate(t)
        q, v, a = q.copy(), v.copy(), a.copy()  # the parent's arrays are its own
        w, dw, ddw = window(np.asarray(t, dtype=float))
        d = q[:, j] - reference
        vj, aj = v[:, j].copy(), a[:, j].copy()
        q[:, j] += k * w * d
        v[:, j] += k * (dw * d + w * vj)
        a[:, j] += k * (ddw * d + 2.0 * dw * vj + w * aj)
        return q, v, a

    # Limits are checked on a fine grid (PHASE_STEP_S), where the data enter.
    lo, hi = _tmt_limits(limits)
    n = max(int(math.ceil((motion.t_end - motion.t_start) / step_s)) + 1, 3)
    t = np.linspace(motion.t_start, motion.t_end, n)
    q = _tmt(motion, j, t)[0]
    delta = window(t)[0] * (q - reference)
    q_new = q + k * delta
    bad = np.flatnonzero((q_new < lo - LIMIT_TOLERANCE_RAD) | (q_new > hi + LIMIT_TOLERANCE_RAD))
    if bad.size:
        i = int(bad[np.argmax(np.maximum(lo - q_new[bad], q_new[bad] - hi))])
        outside = (q < lo - LIMIT_TOLERANCE_RAD) | (q > hi + LIMIT_TOLERANCE_RAD)
        if outside.any():
            i0 = int(np.flatnonzero(outside)[0])
            raise InputError(
                f"the unmodified TMT angle is already outside its range [{lo:.4g}, {hi:.4g}] "
                f"rad ({q[i0]:.4g} rad at t = {t[i0]:.4g} s); check the motion or the limits",
                field=TMT, value=float(q[i0]))
        # Within the range, a factor in (0, 1] interpolates between the motion and its
        # reference level, so only f > 1 can leave it.  Per sample lo <= q + k delta <= hi
        # bounds k linearly; the bound is rounded down so the quoted factor is accepted.
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(delta > 0, (hi - q) / delta,
                            np.where(delta < 0, (lo - q) / delta, np.inf))
        raise InputError(
            f"{what} {factor:g} takes the TMT angle to {q_new[i]:.4g} rad "
            f"({math.degrees(q_new[i]):.4g} deg) at t = {t[i]:.4g} s, outside its range "
            f"[{lo:.4g}, {hi:.4g}] rad; the largest factor within them is "
            f"{_round_sig(1 + float(np.min(room)), up=False)}", field=TMT,
            value=float(q_new[i]))
    return JointMotion.analytic(func, motion.joint_names, motion.t_start, motion.t_end,
                                units=motion.units, hold_ends=motion.hold_ends)


def scale_tmt_rate(motion: JointMotion, factor: float, *,
                   blend_fraction: float = DEFAULT_BLEND_FRACTION,
                   limits: Mapping[str, tuple[float, float]] | None = None,
                   min_excursion_rad: float = DEFAULT_MIN_EXCURSION_RAD) -> JointMotion:
    """``motion`` with the TMT angular rate of the final extension phase scaled by ``factor``.

    From t0 (start of the final extension, :func:`tmt_phases`) the TMT excursion from
    q(t0) is multiplied by ``factor``, blended in C2-smoothly over ``blend_fraction`` of
    the extension leg; after the blend the TMT rate is exactly ``factor`` times the
    original.  The final TMT angle changes (see the module docstring); the time line and
    every other joint do not.  ``factor`` 1 returns ``motion`` itself.  InputError if the
    modified angle leaves the TMT ``limits`` (default [0, pi]).
    """
    factor = _check_factor(factor, "tmt_rate_scale")
    if not (math.isfinite(blend_fraction) and 0 < blend_fraction <= 1):
        raise InputError("must be in (0, 1]", field="blend_fraction", value=blend_fraction)
    j = _tmt_column(motion)
    if factor == 1.0:
        return motion
    ph = tmt_phases(motion, min_excursion_rad=min_excursion_rad)
    t0 = ph.extension_start_s
    width = blend_fraction * (ph.extension_end_s - t0)
    q0 = float(_tmt(motion, j, t0)[0][0])
    return _modulated(motion, j, factor, lambda t: _ramp_up(t, t0, width), q0,
                      "tmt_rate_scale", limits, PHASE_STEP_S)


def deepen_tmt_drop(motion: JointMotion, factor: float, *,
                    limits: Mapping[str, tuple[float, float]] | None = None,
                    min_excursion_rad: float = DEFAULT_MIN_EXCURSION_RAD) -> JointMotion:
    """``motion`` with the early TMT drop ``factor`` times as deep.

    The TMT's departure from the drop's reference level q_ref is multiplied by
    1 + (factor - 1) W(t), W a C2 window that is 1 at the bottom of the drop and 0 outside
    (t_a, t_b) (see the module docstring): the depth at the bottom becomes ``factor``
    times the original, the crossings of q_ref, the start pose, the pose from t_b on and
    every other joint are unchanged.  ``factor`` 1 returns ``motion`` itself; factors
    below 1 make the drop shallower.  InputError if the TMT has no early drop (its largest
    excursion is its first movement) or the modified angle leaves the ``limits``.
    """
    factor = _check_factor(factor, "tmt_drop_scale")
    j = _tmt_column(motion)
    if factor == 1.0:
        return motion
    ph = tmt_phases(motion, min_excursion_rad=min_excursion_rad)
    if not ph.has_drop:
        raise InputError(
            "the TMT angle has no early drop to deepen: its largest excursion (the final "
            f"extension, {math.degrees(ph.extension_range_rad):.3g} deg from "
            f"t = {ph.extension_start_s:.4g} s) is its first movement; a drop is a "
            f"countermovement of at least {math.degrees(min_excursion_rad):.3g} deg before it",
            field=TMT)
    t_a, t_m, t_b = ph.drop_start_s, ph.extension_start_s, ph.drop_end_s
    return _modulated(motion, j, factor, lambda t: _drop_window(t, t_a, t_m, t_b),
                      ph.drop_reference_rad, "tmt_drop_scale", limits, PHASE_STEP_S)


# ---------------------------------------------------------------------------------------
# The analytical reasons: what the kinematics predict with the foot held flat
# ---------------------------------------------------------------------------------------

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
    from ..simulate.engine import SimulationSettings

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
    :class:`avianid.simulate.engine.SimulationSettings` (default: the adaptive integrator).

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
    from ..simulate.engine import SimulationSettings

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
        rows = [r for r in out[key] if "error" not in r]
        return [r[name] for r in rows] if len(rows) == len(out[key]) else [None]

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
