"""Run settings (how to integrate, when to give up) and the prescribed-motion protocol."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..errors import InputError, UnknownNameError
from .integrators import INTEGRATOR_CHOICES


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

    integrator:   one of :data:`avianid.simulate.integrators.INTEGRATOR_CHOICES`: "rk4"
                  (fixed step, the paper's reference) or "adaptive", resolved through the
                  integrator registry to the engine's adaptive method: "dp5"
                  (Dormand-Prince) for kinematic runs, "radau" (Radau IIA) for dynamic
                  runs, which are stiff (:mod:`avianid.simulate.multibody`).
    dt_s:         RK4 step [s] (paper: 1e-5).  Shortened slightly so it divides the span.
    rtol, atol:   adaptive error tolerances (relative; absolute in SI units of the state);
                  None: the method's own (:data:`avianid.simulate.integrators.DEFAULT_TOLERANCES`,
                  Dormand-Prince 1e-7 / 1e-5, Radau 1e-5 / 1e-7), picked from measured
                  work-precision diagrams (``avianid bench --precision``): on the bundled
                  firm-ground trial they keep the take-off speed within 0.01 % and the
                  angle within 0.01 deg of the fine reference.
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
                  quantities (interpolation error ~ step^4); None = the method's own
                  (:data:`avianid.simulate.tolerances.DEFAULT_TABLE_STEPS`).
    """

    integrator: str = "rk4"
    dt_s: float = 1e-5
    rtol: float | None = None
    atol: float | None = None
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
    table_step_s: float | None = None

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATOR_CHOICES:
            raise UnknownNameError("integrator", str(self.integrator), INTEGRATOR_CHOICES)
        for name in ("rtol", "atol", "table_step_s"):
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name))
        for name in (
            "dt_s",
            "max_step_s",
            "event_tolerance_s",
            "output_step_s",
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

