"""The bookkeeping of one integration, shared by both engines' runs: failure limits,
evaluation counter, output samples, peak force and the contact-transition log."""

from __future__ import annotations

import math

import numpy as np

from ..conventions import G
from ..dynamics.contact import ContactLaw
from ..errors import SimulationError
from .switching import TransitionLog


class RunMonitor:
    """Limits, counters and outputs of one run.

    contact_names: the contact frames, in the order of the contact entries
    mass_kg: total mass [kg]
    law: the resolved contact law
    settings: the run's SimulationSettings
    toe_length_m: distance between the rear and front toe at t_start [m]
    """

    def __init__(self, contact_names: tuple[str, ...], mass_kg: float, law: ContactLaw, settings,
                 toe_length_m: float):
        self.contact_names = contact_names
        self.law = law
        self.settings = settings
        self.toe_length = toe_length_m
        self.nc = len(contact_names)
        self.pen_limit = settings.max_penetration_over_toe_length * toe_length_m
        self.ke_limit = settings.max_kinetic_energy_over_mgl * mass_kg * G * toe_length_m
        self.evaluations = 0
        # evaluations by purpose, where an integrator counts them (the adaptive one does)
        self.breakdown: dict[str, int] = {}
        self.out_t: list[float] = []
        self.out_s: list = []  # states: tuples (centroidal engine) or arrays (multibody)
        self.log = TransitionLog()
        self.peak_fy = 0.0  # largest net vertical ground force seen at a step [N]
        self.peak_fy_time = None  # when [s]

    def fail_nonfinite(self, t: float):
        raise SimulationError(
            "the state became non-finite (NaN/inf): the integration diverged; use a "
            "smaller step (dt_s, or rtol/atol for 'adaptive') or a softer contact",
            time=t,
        )

    def check_contacts(self, t: float, aux) -> None:
        """SimulationError if a contact sinks deeper than the allowed multiple of the toe length."""
        for i, entry in enumerate(aux):
            if -entry[1] > self.pen_limit:
                raise SimulationError(
                    f"contact '{self.contact_names[i]}' sank {-entry[1] * 1e3:.2f} mm, "
                    f"deeper than {self.settings.max_penetration_over_toe_length:g} x the toe "
                    f"length ({self.toe_length * 1e3:.2f} mm): the ground is too soft for "
                    "this motion or the run diverged; use a stiffer contact or a smaller step",
                    time=t,
                )

    def check_kinetic_energy(self, t: float, ke: float, advice: str) -> None:
        """SimulationError if the kinetic energy ke [J] is not finite or runs away."""
        if not ke <= self.ke_limit:
            if not math.isfinite(ke):
                self.fail_nonfinite(t)
            raise SimulationError(
                f"kinetic energy {ke:.3g} J exceeds {self.settings.max_kinetic_energy_over_mgl:g}"
                f" m g L = {self.ke_limit:.3g} J (runaway energy); use a smaller step "
                f"(dt_s, or rtol/atol for 'adaptive'){advice}",
                time=t,
            )

    def track_peak(self, aux, t: float) -> None:
        """Keep the largest net vertical ground force of the contact entries ``aux`` at time
        t [s] (peak_fy, peak_fy_time)."""
        fy = 0.0
        for entry in aux:
            fy += entry[4]
        if fy > self.peak_fy:
            self.peak_fy = fy
            self.peak_fy_time = t

    def emit_outputs_linear(self, ta, sa, tb, sb, grid, i) -> int:
        """Output samples grid[i:] up to tb on the linear interpolant from (ta, sa) to
        (tb, sb); returns the index of the next sample."""
        while i < len(grid) and grid[i] <= tb:
            u = (grid[i] - ta) / (tb - ta)
            self.out_t.append(float(grid[i]))
            self.out_s.append(tuple(a + u * (b - a) for a, b in zip(sa, sb, strict=True)))
            i += 1
        return i


def output_grid(t0: float, t1: float, step: float) -> np.ndarray:
    """Output times [s] from t0 every ``step`` [s], ending exactly at t1."""
    n = int(math.floor((t1 - t0) / step + 1e-9))
    grid = t0 + step * np.arange(n + 1)
    if grid[-1] < t1 - 1e-12:
        grid = np.append(grid, t1)
    else:
        grid[-1] = min(grid[-1], t1)
    return grid


def start_run(run, engine, law, settings, toe_length: float) -> None:
    """Set what every run (centroidal or multibody) holds: its engine, contact law, settings,
    toe length [m] and a fresh :class:`RunMonitor` (``run.mon``, its log ``run.log``)."""
    run.engine = engine
    run.law = law
    run.settings = settings
    run.toe_length = toe_length
    run.mon = RunMonitor(engine.contact_names, engine.mass, law, settings, toe_length)
    run.log = run.mon.log
