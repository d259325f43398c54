"""The 1D massless-leg jumper (figures 2 and 3): toe-off by eq. 2.

A point-mass body on a massless, vertically extensible leg with prescribed length L(t).  In
contact the body follows the leg, y = L(t), and the ground reaction is R = m (G + L''),
eq. 1; the foot leaves the ground when L'' < -G (eq. 2), after which the body is ballistic
while the leg keeps following its profile.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..conventions import G
from ..errors import InputError, SimulationError
from ._checks import _XTOL, _check_series_shapes, _positive, _time_grid
from .profiles import LegProfile

__all__ = [
    "Jump1DResult",
    "massless_leg_jump",
]


@dataclass(frozen=True)
class Jump1DResult:
    """A 1D jump sampled on a time grid.

    t (n,) [s]; y body CoG height (n,) [m]; ydot (n,) [m/s]; ydd (n,) [m/s^2] (finite part;
    impacts and locks are impulses, listed separately); leg_length (n,) [m]; foot_height
    (n,) [m], y - L, zero in contact; reaction_n (n,) ground reaction [N]; in_contact (n,)
    bool.  Event lists (exact times, not grid samples): toe_off_times [s] with the body
    velocity at each (toe_off_velocities [m/s]); touchdown_times [s] with the impulse the
    ground gives (touchdown_impulses_ns [N s]).  More than one toe-off before the final
    flight is a stutter.
    """

    t: np.ndarray
    y: np.ndarray
    ydot: np.ndarray
    ydd: np.ndarray
    leg_length: np.ndarray
    foot_height: np.ndarray
    reaction_n: np.ndarray
    in_contact: np.ndarray
    toe_off_times: tuple[float, ...]
    toe_off_velocities: tuple[float, ...]
    touchdown_times: tuple[float, ...] = ()
    touchdown_impulses_ns: tuple[float, ...] = ()
    mass_kg: float = field(default=1.0)

    def __post_init__(self) -> None:
        _check_series_shapes(self, ("y", "ydot", "ydd", "leg_length", "foot_height",
                                    "reaction_n", "in_contact"))
        if len(self.toe_off_times) != len(self.toe_off_velocities):
            raise InputError("one velocity per toe-off", field="toe_off_velocities")
        if len(self.touchdown_times) != len(self.touchdown_impulses_ns):
            raise InputError("one impulse per touchdown", field="touchdown_impulses_ns")


def _first_toe_off(
    profile: LegProfile, t0: float, t_end: float, step: float, strict_lock: bool
) -> tuple[float, float] | None:
    """First toe-off in [t0, t_end] while in contact: (time, body velocity) or None."""
    locks = [
        tl
        for tl in profile.lock_times
        if (tl > t0 if strict_lock else tl >= t0)
        and tl <= t_end
        and profile.speed(np.array([tl]))[0] < profile.speed_before(tl)
    ]
    t_lock = locks[0] if locks else None
    t_stop = t_lock if t_lock is not None else t_end
    grid = _search_grid(profile, t0, t_stop, step)
    f = profile.acceleration(grid) + G
    below = np.flatnonzero(f < 0.0)
    if below.size:
        i = below[0]
        if i == 0:
            t_off = t0
        else:
            from scipy.optimize import brentq

            def fun(s):
                return float(profile.acceleration(np.array([s]))[0]) + G

            t_off = brentq(fun, grid[i - 1], grid[i], xtol=_XTOL)
        return t_off, float(profile.speed(np.array([t_off]))[0])
    if t_lock is not None:
        return t_lock, profile.speed_before(t_lock)
    return None


def _search_grid(profile: LegProfile, t0: float, t1: float, step: float) -> np.ndarray:
    n = max(2, int(np.ceil((t1 - t0) / step)) + 1)
    extra = [b for b in profile.breakpoints if t0 < b < t1]
    return np.unique(np.concatenate([np.linspace(t0, t1, n), extra]))


def _first_touchdown(
    profile: LegProfile, t0: float, y0: float, v0: float, t_end: float, step: float
) -> float | None:
    """First time after a toe-off at t0 when the foot height y - L returns to zero."""

    def height(s):
        tau = np.asarray(s) - t0
        return y0 + v0 * tau - 0.5 * G * tau**2 - profile.length(s)

    grid = _search_grid(profile, t0, t_end, step)
    h = height(grid)
    # The foot leaves tangentially (h ~ tau^2 or tau^3), so wait until it is clearly up
    # before looking for its return; otherwise rounding would look like a touchdown.
    tol = 1e-12 * max(1.0, float(np.max(np.abs(profile.length(grid)))))
    up = np.flatnonzero(h > tol)
    if not up.size:
        return None
    down = np.flatnonzero(h[up[0] :] <= 0.0)
    if not down.size:
        return None
    k = up[0] + down[0]
    from scipy.optimize import brentq

    return brentq(lambda s: float(height(np.array([s]))[0]), grid[k - 1], grid[k], xtol=_XTOL)


def massless_leg_jump(
    profile: LegProfile,
    mass_kg: float,
    t_end: float,
    *,
    t_start: float = 0.0,
    n_samples: int = 2001,
    search_step: float | None = None,
    max_events: int = 200,
) -> Jump1DResult:
    """1D jump on a massless leg with prescribed length (figures 2, 3; eqs. 1, 2).

    The foot is on the ground at ``t_start`` and the body at y = L(t_start).  In contact
    y = L, R = m (G + L''); toe-off at the first time L'' < -G (bracketed on a grid of
    ``search_step`` [s], default span/20000, plus the profile's breakpoints, then located
    with Brent's method to 1e-14 s), or at a lock (infinite deceleration) where the body
    keeps the pre-lock speed.  In flight the body is ballistic and the leg follows its
    profile; touchdown when the foot height y - L returns to zero.  The impact is
    perfectly inelastic: the massless foot stops and the body velocity is reset to L'
    (impulse m (L' - y') >= 0).  A crossing narrower than ``search_step`` can be missed.
    """
    _positive(mass_kg, "mass_kg")
    t = _time_grid(t_start, t_end, n_samples)
    step = (t_end - t_start) / 20000.0 if search_step is None else search_step
    _positive(step, "search_step")

    # phases: (t_begin, kind, y0, v0); contact phases ignore y0, v0
    phases: list[tuple[float, str, float, float]] = [(t_start, "contact", 0.0, 0.0)]
    toe_offs: list[float] = []
    toe_off_v: list[float] = []
    touchdowns: list[float] = []
    impulses: list[float] = []
    t_now, strict = t_start, False
    while True:
        if len(toe_offs) + len(touchdowns) > max_events:
            raise SimulationError(
                f"more than {max_events} contact events; the profile "
                "chatters (raise max_events if this is real)",
                time=t_now,
            )
        found = _first_toe_off(profile, t_now, t_end, step, strict)
        if found is None:
            break
        t_off, v_off = found
        y_off = float(profile.length(np.array([t_off]))[0])
        toe_offs.append(t_off)
        toe_off_v.append(v_off)
        phases.append((t_off, "flight", y_off, v_off))
        t_td = _first_touchdown(profile, t_off, y_off, v_off, t_end, step)
        if t_td is None:
            break
        v_body = v_off - G * (t_td - t_off)
        v_leg = float(profile.speed(np.array([t_td]))[0])
        touchdowns.append(t_td)
        impulses.append(mass_kg * (v_leg - v_body))
        phases.append((t_td, "contact", 0.0, 0.0))
        t_now, strict = t_td, True

    starts = np.array([p[0] for p in phases])
    idx = np.searchsorted(starts, t, side="right") - 1
    y = np.empty_like(t)
    ydot = np.empty_like(t)
    ydd = np.empty_like(t)
    contact = np.zeros(t.shape, dtype=bool)
    leg = profile.length(t)
    for k, (t0, kind, y0, v0) in enumerate(phases):
        sel = idx == k
        if kind == "contact":
            contact[sel] = True
            y[sel] = leg[sel]
            ydot[sel] = profile.speed(t[sel])
            ydd[sel] = profile.acceleration(t[sel])
        else:
            tau = t[sel] - t0
            y[sel] = y0 + v0 * tau - 0.5 * G * tau**2
            ydot[sel] = v0 - G * tau
            ydd[sel] = -G
    reaction = np.where(contact, mass_kg * (G + ydd), 0.0)
    return Jump1DResult(
        t=t,
        y=y,
        ydot=ydot,
        ydd=ydd,
        leg_length=leg,
        foot_height=np.where(contact, 0.0, y - leg),
        reaction_n=reaction,
        in_contact=contact,
        toe_off_times=tuple(toe_offs),
        toe_off_velocities=tuple(toe_off_v),
        touchdown_times=tuple(touchdowns),
        touchdown_impulses_ns=tuple(impulses),
        mass_kg=float(mass_kg),
    )
