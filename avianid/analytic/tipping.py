"""The 2D tipping jumper (figure 6): the CoP by eq. 4 up to the onset of tipping.

A body (mass m, inertia I) starts at rest above a two-toe foot with constant linear and
angular acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..conventions import G
from ..errors import InputError
from ..stability import (
    StabilityWindows,
    center_of_pressure,
    net_ground_reaction,
    stability_windows,
)
from ._checks import _XTOL, _check_series_shapes, _finite, _positive

__all__ = [
    "PlanarJumper",
    "PlanarJumpResult",
    "planar_tipping",
]


@dataclass(frozen=True)
class PlanarJumper:
    """The 2D planar jumper of figures 4 and 6 (massless leg and foot).

    mass_kg, inertia_kg_m2 (body about its CoG); foot from the rear toe A at x = 0 to the
    front toe C at x = foot_length_m on the ground y = 0; the CoG starts at rest at
    com_start_m (x, y) [m]; it accelerates at constant ``acceleration_m_s2`` (|a_G|) along
    ``trajectory_angle_rad`` (of a_G, not of R), with a constant body angular acceleration
    ``angular_acceleration_rad_s2`` (positive nose-up; T_B = I alpha).
    """

    mass_kg: float
    inertia_kg_m2: float
    foot_length_m: float
    com_start_m: tuple[float, float]
    acceleration_m_s2: float
    trajectory_angle_rad: float
    angular_acceleration_rad_s2: float = 0.0

    def __post_init__(self) -> None:
        _positive(self.mass_kg, "mass_kg")
        _positive(self.inertia_kg_m2, "inertia_kg_m2")
        _positive(self.foot_length_m, "foot_length_m")
        if len(self.com_start_m) != 2 or not np.all(np.isfinite(self.com_start_m)):
            raise InputError("must be a finite (x, y) pair", field="com_start_m")
        if not self.com_start_m[1] > 0.0:
            raise InputError(
                "the CoG must start above the ground", field="com_start_m", value=self.com_start_m
            )
        if not (np.isfinite(self.acceleration_m_s2) and self.acceleration_m_s2 >= 0.0):
            raise InputError(
                "must be >= 0", field="acceleration_m_s2", value=self.acceleration_m_s2
            )
        _finite(self.trajectory_angle_rad, "trajectory_angle_rad")
        _finite(self.angular_acceleration_rad_s2, "angular_acceleration_rad_s2")
        ay = self.acceleration_m_s2 * np.sin(self.trajectory_angle_rad)
        if not ay + G > 0.0:
            raise InputError(
                "the body would need the ground to pull it down (a_y <= -G)",
                field="trajectory_angle_rad",
                value=self.trajectory_angle_rad,
            )

    @property
    def com_acceleration_world(self) -> np.ndarray:
        """(2,) constant a_G [m/s^2]."""
        a, phi = self.acceleration_m_s2, self.trajectory_angle_rad
        return np.array([a * np.cos(phi), a * np.sin(phi)])

    def com_position(self, t: ArrayLike) -> np.ndarray:
        """(n, 2) CoG position [m] at times t (n,) [s] from rest."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.asarray(self.com_start_m) + 0.5 * t[:, None] ** 2 * self.com_acceleration_world

    def cop_x(self, t: ArrayLike) -> np.ndarray:
        """(n,) CoP [m] from the rear toe by eq. 4."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        reaction = np.repeat(
            net_ground_reaction(self.mass_kg, self.com_acceleration_world), t.size, axis=0
        )
        torque = self.inertia_kg_m2 * self.angular_acceleration_rad_s2
        return center_of_pressure(
            self.com_position(t), reaction, torque, body_weight_n=self.mass_kg * G
        )


@dataclass(frozen=True)
class PlanarJumpResult:
    """A planar jump up to the onset of tipping.

    t (n,) [s]; com_position, com_velocity, com_acceleration (n, 2) [m, m/s, m/s^2];
    pitch_rad (n,) body rotation from the start; torque_nm (n,) T_B; reaction_n (n, 2)
    ground reaction R; cop_x (n,) [m] from the rear toe; windows: StabilityWindows over the
    same samples; tipping_time [s] (None if no tipping before t_max) and tipping_direction
    ("forward" past the front toe, "backward" behind the rear toe, or None).
    """

    t: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    pitch_rad: np.ndarray
    torque_nm: np.ndarray
    reaction_n: np.ndarray
    cop_x: np.ndarray
    windows: StabilityWindows
    tipping_time: float | None
    tipping_direction: str | None

    def __post_init__(self) -> None:
        _check_series_shapes(self, ("com_position", "com_velocity", "com_acceleration",
                                    "reaction_n"), width=2)
        n = (_check_series_shapes(self, ("pitch_rad", "torque_nm", "cop_x")),)
        if self.windows.margin_rad.shape != n:
            raise InputError("windows must cover the same samples", field="windows")


def planar_tipping(
    jumper: PlanarJumper,
    t_max: float = 1.0,
    n_samples: int = 401,
    *,
    search_samples: int = 4001,
) -> PlanarJumpResult:
    """Figure 6: the CoP of a constant-acceleration planar jump up to the onset of tipping.

    The onset is the first time the eq.-4 CoP leaves the foot, past the front toe
    (tipping forwards, clockwise) or behind the rear toe (backwards); it is bracketed on
    ``search_samples`` times in [0, t_max] and located with Brent's method.  The result
    is sampled on ``n_samples`` times from 0 to the onset (or t_max).
    """
    _positive(t_max, "t_max")
    x_c = jumper.foot_length_m

    from scipy.optimize import brentq

    def outside(x):  # > 0 off the foot
        return np.maximum(-x, x - x_c)

    grid = np.linspace(0.0, t_max, search_samples)
    off = np.flatnonzero(outside(jumper.cop_x(grid)) > 0.0)
    t_tip: float | None = None
    direction: str | None = None
    if off.size:
        i = off[0]
        t_tip = (
            0.0
            if i == 0
            else brentq(
                lambda s: float(outside(jumper.cop_x(s))[0]), grid[i - 1], grid[i], xtol=_XTOL
            )
        )
        direction = "forward" if jumper.cop_x(grid[i])[0] > x_c else "backward"
    t_end = t_max if t_tip is None else t_tip
    t = np.linspace(0.0, t_end, n_samples) if t_end > 0.0 else np.zeros(1)

    acc = np.repeat(jumper.com_acceleration_world[None, :], t.size, axis=0)
    reaction = net_ground_reaction(jumper.mass_kg, acc)
    torque = np.full(t.size, jumper.inertia_kg_m2 * jumper.angular_acceleration_rad_s2)
    position = jumper.com_position(t)
    windows = stability_windows(
        position, reaction, torque, 0.0, x_c, body_weight_n=jumper.mass_kg * G
    )
    return PlanarJumpResult(
        t=t,
        com_position=position,
        com_velocity=t[:, None] * acc,
        com_acceleration=acc,
        pitch_rad=0.5 * jumper.angular_acceleration_rad_s2 * t**2,
        torque_nm=torque,
        reaction_n=reaction,
        cop_x=jumper.cop_x(t),
        windows=windows,
        tipping_time=t_tip,
        tipping_direction=direction,
    )
