"""The 1D spring-leg jumper (supplementary material 1).

The leg is a linear spring with an actuated rest length L0(t):
m y'' = max(0, k (L0 - y)) - m G; the foot leaves the ground when the spring goes slack.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..conventions import G
from ..errors import InputError, SimulationError
from ._checks import TimeFunction, _check_series_shapes, _finite, _positive, _time_grid

__all__ = [
    "SpringJumpResult",
    "smoothstep_rest_length",
    "spring_leg_jump",
]


@dataclass(frozen=True)
class SpringJumpResult:
    """A 1D spring-leg jump sampled on a time grid.

    t (n,) [s]; y, ydot, ydd body CoG height [m], velocity [m/s], acceleration [m/s^2];
    rest_length (n,) L0(t) [m]; compression (n,) L0 - y [m] (negative in flight: foot
    height); reaction_n (n,) spring force on the ground [N]; in_contact (n,) bool;
    toe_off_times / touchdown_times [s] exact event times; toe_off_velocities [m/s].
    """

    t: np.ndarray
    y: np.ndarray
    ydot: np.ndarray
    ydd: np.ndarray
    rest_length: np.ndarray
    compression: np.ndarray
    reaction_n: np.ndarray
    in_contact: np.ndarray
    toe_off_times: tuple[float, ...]
    toe_off_velocities: tuple[float, ...]
    touchdown_times: tuple[float, ...]

    def __post_init__(self) -> None:
        _check_series_shapes(self, ("y", "ydot", "ydd", "rest_length", "compression",
                                    "reaction_n", "in_contact"))
        if len(self.toe_off_times) != len(self.toe_off_velocities):
            raise InputError("one velocity per toe-off", field="toe_off_velocities")


def spring_leg_jump(
    mass_kg: float,
    stiffness_n_per_m: float,
    rest_length: float | TimeFunction,
    y0_m: float,
    v0_m_s: float,
    t_end: float,
    *,
    t_start: float = 0.0,
    n_samples: int = 2001,
    rtol: float = 1e-11,
    atol: float = 1e-13,
    max_events: int = 200,
) -> SpringJumpResult:
    """1D jump on a massless spring leg: m y'' = max(0, k (L0(t) - y)) - m G.

    ``rest_length`` is a fixed L0 [m] or a vectorised callable L0(t).  The foot is
    massless, so it leaves the ground the moment the spring reaches its rest length and
    touches down when L0(t) - y returns to zero -- no impact, the force is continuous.
    Integrated phase by phase with scipy's DOP853, contact changes located as terminal
    events.
    """
    _positive(mass_kg, "mass_kg")
    _positive(stiffness_n_per_m, "stiffness_n_per_m")
    _finite(y0_m, "y0_m")
    _finite(v0_m_s, "v0_m_s")
    t = _time_grid(t_start, t_end, n_samples)
    if callable(rest_length):
        rest = rest_length
    else:
        _positive(float(rest_length), "rest_length")
        fixed = float(rest_length)

        def rest(s):
            return np.full(np.shape(s), fixed)

    k_over_m = stiffness_n_per_m / mass_kg

    def l0(s: float) -> float:
        return float(np.asarray(rest(np.asarray(s, dtype=float))).reshape(-1)[0])

    from scipy.integrate import solve_ivp

    def contact_rhs(s, state):
        return [state[1], k_over_m * (l0(s) - state[0]) - G]

    def flight_rhs(s, state):
        return [state[1], -G]

    def gap(s, state):  # compression L0 - y: > 0 in contact
        return l0(s) - state[0]

    lift = lambda s, state: gap(s, state)  # noqa: E731 -- solve_ivp wants attributes
    lift.terminal, lift.direction = True, -1.0
    land = lambda s, state: gap(s, state)  # noqa: E731
    land.terminal, land.direction = True, 1.0

    in_contact = gap(t_start, [y0_m, v0_m_s]) > 0.0
    state = np.array([y0_m, v0_m_s], dtype=float)
    t_now = t_start
    segments: list[tuple[float, float, bool, object]] = []
    toe_offs: list[float] = []
    toe_off_v: list[float] = []
    touchdowns: list[float] = []
    while t_now < t_end:
        if len(toe_offs) + len(touchdowns) > max_events:
            raise SimulationError(f"more than {max_events} contact events", time=t_now)
        sol = solve_ivp(
            contact_rhs if in_contact else flight_rhs,
            (t_now, t_end),
            state,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            dense_output=True,
            events=lift if in_contact else land,
        )
        if sol.status < 0:
            raise SimulationError(f"integration failed: {sol.message}", time=t_now)
        t_stop = float(sol.t[-1])
        segments.append((t_now, t_stop, in_contact, sol.sol))
        if sol.status == 1:  # an event ended the phase
            state = sol.y_events[0][0].copy()
            if in_contact:
                toe_offs.append(t_stop)
                toe_off_v.append(float(state[1]))
            else:
                touchdowns.append(t_stop)
            in_contact = not in_contact
        t_now = t_stop

    y = np.empty_like(t)
    ydot = np.empty_like(t)
    contact = np.zeros(t.shape, dtype=bool)
    ends = np.array([s[1] for s in segments])
    idx = np.minimum(np.searchsorted(ends, t, side="left"), len(segments) - 1)
    for k, (_, _, seg_contact, dense) in enumerate(segments):
        sel = idx == k
        if np.any(sel):
            values = dense(t[sel])
            y[sel], ydot[sel] = values[0], values[1]
            contact[sel] = seg_contact
    rest_t = np.asarray(rest(t), dtype=float)
    compression = rest_t - y
    force = np.where(contact, np.maximum(0.0, stiffness_n_per_m * compression), 0.0)
    return SpringJumpResult(
        t=t,
        y=y,
        ydot=ydot,
        ydd=force / mass_kg - G,
        rest_length=rest_t,
        compression=compression,
        reaction_n=force,
        in_contact=contact,
        toe_off_times=tuple(toe_offs),
        toe_off_velocities=tuple(toe_off_v),
        touchdown_times=tuple(touchdowns),
    )


def smoothstep_rest_length(
    length0_m: float, steps: tuple[tuple[float, float, float], ...]
) -> TimeFunction:
    """L0(t) = L0 + sum of smooth extensions; each step (t_begin [s], duration [s],
    extension [m]) follows 3 s^2 - 2 s^3 (zero speed at both ends)."""
    for i, (t_b, dur, ext) in enumerate(steps):
        _finite(t_b, f"steps[{i}].t_begin")
        _positive(dur, f"steps[{i}].duration")
        _finite(ext, f"steps[{i}].extension")

    def rest(t):
        t = np.asarray(t, dtype=float)
        out = np.full(t.shape, float(length0_m))
        for t_b, dur, ext in steps:
            s = np.clip((t - t_b) / dur, 0.0, 1.0)
            out = out + ext * s * s * (3.0 - 2.0 * s)
        return out

    return rest
