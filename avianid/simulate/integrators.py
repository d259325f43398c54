"""The integrator registry: one map from integrator names to integrator functions.

An integrator function ``f(run, t0, t1, s0)`` integrates one run from state s0 at t0 [s]
to t1 [s], writing output samples, transitions and counters into ``run.mon``:

- ``"rk4"``: classical fixed-step Runge-Kutta (the paper: 1e-5 s), :func:`rk4`, written
  against the engine protocol below; the centroidal engine runs it through its
  hand-unrolled fast path (``run.fast_paths``), same steps and checks;
- ``"dp5"``: Dormand-Prince 5(4) with dense output and contact-switch location
  (:mod:`avianid.simulate.dormand_prince`, the centroidal engine's adaptive method);
- ``"radau"``: Radau IIA order 5, implicit (:mod:`avianid.simulate.radau`, the multibody
  engine's adaptive method: its runs are stiff).

Their tolerances, where the settings leave rtol / atol None, are each method's own
(:data:`avianid.simulate.tolerances.DEFAULT_TOLERANCES`).

The user-facing setting is one of :data:`INTEGRATOR_CHOICES`: ``"rk4"`` or ``"adaptive"``,
the latter meaning the engine's own adaptive method (``run.ADAPTIVE_METHOD``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import numpy as np

from ..errors import UnknownNameError
from .dormand_prince import dp5
from .radau import radau
from .switching import (
    SwitchingRun,
    watch_fixed_step,
)

ADAPTIVE = "adaptive"
INTEGRATOR_CHOICES: tuple[str, ...] = ("rk4", ADAPTIVE)



class FixedStepRun(SwitchingRun, Protocol):
    """What :func:`rk4` needs of a run (besides contact switching): array states."""

    settings: object
    mon: object

    def nodes(self, grid: np.ndarray) -> list:
        """Per-node inputs of the dynamics (e.g. the motion) at the grid times [s]."""
        ...

    def deriv(self, s: np.ndarray, node, aux=None) -> np.ndarray:
        """ds/dt at state s with a node's inputs; aux, if a list, gets the contact entries."""
        ...

    def check_state(self, t: float, s: np.ndarray) -> None:
        """Raise SimulationError if the state at t [s] is non-finite or runs away."""
        ...


def rk4(run: FixedStepRun, t0: float, t1: float, s0: np.ndarray) -> None:
    """Classical fixed-step RK4, step ``settings.dt_s`` shortened to divide the span.

    run: the run (array state)
    t0, t1: span [s]
    s0: initial state
    """
    st = run.settings
    mon = run.mon
    n_steps = max(1, math.ceil((t1 - t0) / st.dt_s - 1e-9))
    h = (t1 - t0) / n_steps
    grid = t0 + 0.5 * h * np.arange(2 * n_steps + 1)
    grid[-1] = t1
    nodes = run.nodes(grid)
    dec = max(1, int(round(st.output_step_s / h)))
    f = run.deriv
    hh = 0.5 * h
    h6 = h / 6.0
    s = np.array(s0, dtype=float)
    prev_mask = None
    prev_s = None
    pen_prev = aux_prev = None
    for n in range(n_steps + 1):
        j = 2 * n
        t = t0 + n * h if n < n_steps else t1
        if not np.all(np.isfinite(s)):
            mon.fail_nonfinite(t)
        aux = []
        k1 = f(s, nodes[j], aux)
        mon.check_contacts(t, aux)
        mon.track_peak(aux, t)
        prev_mask, pen_prev = watch_fixed_step(run, t, h, prev_s, s, aux, aux_prev, prev_mask, pen_prev, j)
        aux_prev = aux
        if n % dec == 0 or n == n_steps:
            mon.out_t.append(t)
            mon.out_s.append(s.copy())
            run.check_state(t, s)
        if n == n_steps:
            break
        prev_s = s
        rb = nodes[j + 1]
        k2 = f(s + hh * k1, rb)
        k3 = f(s + hh * k2, rb)
        k4 = f(s + h * k3, nodes[j + 2])
        s = s + h6 * (k1 + 2.0 * (k2 + k3) + k4)


Integrator = Callable[..., None]

INTEGRATOR_FUNCTIONS: dict[str, Integrator] = {"rk4": rk4, "dp5": dp5, "radau": radau}


def integrator_function(choice: str, adaptive_method: str, fast_paths: dict | None = None) -> Integrator:
    """The integrator function of a user-facing choice for one engine.

    choice: one of INTEGRATOR_CHOICES
    adaptive_method: the registry name that "adaptive" means for the engine
    fast_paths: the engine's own implementations of registry names, if any
    """
    if choice not in INTEGRATOR_CHOICES:
        raise UnknownNameError("integrator", str(choice), INTEGRATOR_CHOICES)
    name = adaptive_method if choice == ADAPTIVE else choice
    if name not in INTEGRATOR_FUNCTIONS:
        raise UnknownNameError("integrator", name, tuple(INTEGRATOR_FUNCTIONS))
    return (fast_paths or {}).get(name, INTEGRATOR_FUNCTIONS[name])
