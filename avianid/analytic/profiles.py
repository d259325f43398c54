"""Prescribed leg-length profiles L(t) for the massless-leg jumper (figures 2 and 3).

A :class:`LegProfile` gives L, L' and L'' [m, m/s, m/s^2] on a time array; the constructors
are a cosine, a constant speed with an instantaneous lock, a constant speed then braking,
and a cubic spline through sampled lengths.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from ._checks import TimeFunction, _finite, _positive

__all__ = [
    "LegProfile",
    "braking_profile",
    "cosine_profile",
    "lock_profile",
    "sampled_profile",
]


@dataclass(frozen=True)
class LegProfile:
    """Prescribed leg length of the 1D massless-leg model.

    length, speed, acceleration: vectorised callables t [s] -> L [m], L' [m/s], L'' [m/s^2].
    ``acceleration`` is the finite part of L''; instantaneous stops of the leg (L' jumping
    down, an infinite deceleration) are listed in ``lock_times`` [s] and handled exactly.
    ``breakpoints`` [s] are times where L'' is discontinuous or the profile is sampled; the
    event search always evaluates there.
    """

    length: TimeFunction
    speed: TimeFunction
    acceleration: TimeFunction
    lock_times: tuple[float, ...] = ()
    breakpoints: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        for name in ("length", "speed", "acceleration"):
            if not callable(getattr(self, name)):
                raise InputError("must be a callable of time", field=name)
        for name in ("lock_times", "breakpoints"):
            times = np.asarray(getattr(self, name), dtype=float)
            if times.ndim != 1 or not np.all(np.isfinite(times)):
                raise InputError("must be a sequence of finite times", field=name)
            if np.any(np.diff(times) < 0.0):
                raise InputError("must be sorted", field=name)

    def speed_before(self, t: float) -> float:
        """L' just before ``t`` [m/s] (the pre-lock speed at a lock)."""
        return float(self.speed(np.array([np.nextafter(t, -np.inf)]))[0])


def cosine_profile(length0_m: float, amplitude_m_s2: float, omega_rad_s: float) -> LegProfile:
    """L'' = A cos(w t), from rest at L(0) = L0: L = L0 + A (1 - cos w t) / w^2.

    Toe-off is at t = arccos(-G / A) / w when A > G (closed form for tests).
    """
    _finite(length0_m, "length0_m")
    _positive(amplitude_m_s2, "amplitude_m_s2")
    _positive(omega_rad_s, "omega_rad_s")
    a, w = amplitude_m_s2, omega_rad_s
    return LegProfile(
        length=lambda t: length0_m + a * (1.0 - np.cos(w * np.asarray(t))) / w**2,
        speed=lambda t: a * np.sin(w * np.asarray(t)) / w,
        acceleration=lambda t: a * np.cos(w * np.asarray(t)),
    )


def lock_profile(length0_m: float, speed_m_s: float, length_max_m: float) -> LegProfile:
    """Figure 3a: constant extension speed from t = 0, then an instantaneous lock at L_max.

    The lock, at t = (L_max - L0) / v, is an infinite deceleration: toe-off exactly there.
    """
    _positive(length0_m, "length0_m")
    _positive(speed_m_s, "speed_m_s")
    if not length_max_m > length0_m:
        raise InputError("must exceed length0_m", field="length_max_m", value=length_max_m)
    t_lock = (length_max_m - length0_m) / speed_m_s
    v = speed_m_s

    def length(t):
        t = np.asarray(t, dtype=float)
        return np.where(t < t_lock, length0_m + v * t, length_max_m)

    def speed(t):
        return np.where(np.asarray(t, dtype=float) < t_lock, v, 0.0)

    return LegProfile(
        length=length,
        speed=speed,
        acceleration=lambda t: np.zeros_like(np.asarray(t, dtype=float)),
        lock_times=(t_lock,),
        breakpoints=(t_lock,),
    )


def braking_profile(
    length0_m: float, speed_m_s: float, length_max_m: float, deceleration_m_s2: float
) -> LegProfile:
    """Figure 3b: the same constant speed, then a constant deceleration c that brings the leg
    to rest exactly at L_max.  Braking starts at t_b = (L_max - L0 - v^2 / 2c) / v; if
    c > G the foot leaves the ground at t_b, with the leg still short of L_max.
    """
    _positive(length0_m, "length0_m")
    _positive(speed_m_s, "speed_m_s")
    _positive(deceleration_m_s2, "deceleration_m_s2")
    v, c = speed_m_s, deceleration_m_s2
    brake_length = v**2 / (2.0 * c)
    if not length_max_m - length0_m > brake_length:
        raise InputError(
            f"the leg needs more than v^2/2c = {brake_length:.4g} m of stroke to brake",
            field="length_max_m",
            value=length_max_m,
        )
    t_b = (length_max_m - length0_m - brake_length) / v
    t_stop = t_b + v / c

    def length(t):
        t = np.asarray(t, dtype=float)
        tau = np.clip(t - t_b, 0.0, v / c)
        return np.where(
            t < t_b, length0_m + v * t, length0_m + v * t_b + v * tau - 0.5 * c * tau**2
        )

    def speed(t):
        t = np.asarray(t, dtype=float)
        return np.where(t < t_b, v, np.maximum(v - c * (t - t_b), 0.0))

    def acceleration(t):
        t = np.asarray(t, dtype=float)
        return np.where((t >= t_b) & (t < t_stop), -c, 0.0)

    return LegProfile(
        length=length, speed=speed, acceleration=acceleration, breakpoints=(t_b, t_stop)
    )


def sampled_profile(
    t: ArrayLike,
    length_m: ArrayLike,
    speed_m_s: ArrayLike | None = None,
    acceleration_m_s2: ArrayLike | None = None,
) -> LegProfile:
    """A leg profile from samples.

    With only ``length_m`` the profile is a cubic spline through it (its derivatives give
    L' and L'').  With all three arrays each is interpolated linearly, so the toe-off
    found is the exact crossing of the piecewise-linear L''.  Shapes (n,), t increasing.
    """
    t = np.asarray(t, dtype=float)
    length = np.asarray(length_m, dtype=float)
    if t.ndim != 1 or t.size < 4 or length.shape != t.shape:
        raise InputError("t and length_m must be equal (n,) arrays with n >= 4", field="t")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(length))):
        raise InputError("contains NaN or infinite values", field="length_m")
    if np.any(np.diff(t) <= 0.0):
        raise InputError("must be strictly increasing", field="t")
    breakpoints = tuple(float(x) for x in t)
    from scipy.interpolate import CubicSpline

    if speed_m_s is None and acceleration_m_s2 is None:
        spline = CubicSpline(t, length)
        d1, d2 = spline.derivative(1), spline.derivative(2)
        return LegProfile(length=spline, speed=d1, acceleration=d2, breakpoints=breakpoints)
    if speed_m_s is None or acceleration_m_s2 is None:
        raise InputError("give both speed and acceleration, or neither", field="speed_m_s")
    speed = np.asarray(speed_m_s, dtype=float)
    acc = np.asarray(acceleration_m_s2, dtype=float)
    for name, arr in (("speed_m_s", speed), ("acceleration_m_s2", acc)):
        if arr.shape != t.shape or not np.all(np.isfinite(arr)):
            raise InputError(f"must be a finite array of shape {t.shape}", field=name)
    return LegProfile(
        length=lambda s: np.interp(s, t, length),
        speed=lambda s: np.interp(s, t, speed),
        acceleration=lambda s: np.interp(s, t, acc),
        breakpoints=breakpoints,
    )
