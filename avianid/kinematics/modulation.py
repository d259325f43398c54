"""TMT modulation of joint kinematics (paper section 4.2): phases and two modifications.

The paper modifies the guinea fowl's TMT kinematics in two ways: a faster TMT extension in
the *final extension phase* and a deeper *early TMT drop*.  This module gives the phases
(:func:`tmt_phases`) and the two modifications (:func:`scale_tmt_rate`,
:func:`deepen_tmt_drop`, both ``(motion, factor) -> JointMotion`` with factor 1 meaning
unchanged); :mod:`avianid.studies.modulation` runs them through the ground simulation and
explains their effects.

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
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, UnknownNameError
from .angles import DEFAULT_LIMITS, LIMIT_TOLERANCE_RAD
from .trajectory import JointMotion

__all__ = [
    "DEFAULT_BLEND_FRACTION",
    "DEFAULT_MIN_EXCURSION_RAD",
    "PHASE_STEP_S",
    "TMT",
    "TmtPhases",
    "deepen_tmt_drop",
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

    from scipy.optimize import brentq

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
