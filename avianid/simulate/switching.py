"""Contact switching, written once for both engines.

The contact law is smooth within a contact *mode*: per contact point, whether it
penetrates the ground and whether it is loaded (normal force > 0).  Where the mode
changes the force kinks, so the integrators locate those instants and record every change
of the *loaded set* (the contact transitions that :func:`avianid.simulate.events.contact_timeline`
turns into events).  The functions here see a run only through :class:`SwitchingRun`.

Contact entries ``aux`` are, per contact point, (px, py, vt, f_t, f_n): world position
[m], tangential velocity [m/s], tangential and normal ground force [N].
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

from .events import ContactTransition


def loaded_mask(aux: Sequence) -> int:
    """Bit i set when contact i carries load (f_n > 0)."""
    mask = 0
    for i, entry in enumerate(aux):
        if entry[4] > 0.0:
            mask |= 1 << i
    return mask


def contact_mode(aux: Sequence) -> int:
    """Contact mode bits, per contact: loaded, penetrating (where the force kinks)."""
    mask = 0
    for i, entry in enumerate(aux):
        if entry[4] > 0.0:
            mask |= 1 << (2 * i)
        if entry[1] < 0.0:
            mask |= 2 << (2 * i)
    return mask


def penetrating_mask(aux: Sequence) -> int:
    """Bit i set when contact i is below the surface (y < 0)."""
    mask = 0
    for i, entry in enumerate(aux):
        if entry[1] < 0.0:
            mask |= 1 << i
    return mask


def bisect_switch(changed: Callable[[float], bool], lo: float, hi: float, width: float) -> tuple[float, float]:
    """Bracket (lo, hi) of the first switch, bisected until hi - lo <= width.

    changed: f(x) -> True when the mode at x differs from the mode at lo
    lo, hi: the bracket to start from (x units: [s] or step fractions)
    width: bracket width at which to stop (same units)
    """
    while hi - lo > width:
        mid = 0.5 * (lo + hi)
        if changed(mid):
            hi = mid
        else:
            lo = mid
    return lo, hi


class TransitionLog:
    """Changes of the loaded set in time order, with the toe x positions [m], the state
    (in the engine's own layout) and the contact forces just after each; and the changes
    of the set of contacts below the surface (``surface``)."""

    def __init__(self) -> None:
        self.transitions: list[ContactTransition] = []
        self.toe_x: list[tuple[float, ...]] = []
        self.states: list = []
        self.forces: list[tuple[tuple[float, float], ...]] = []  # (f_t, f_n) [N] per contact
        # changes of the set of contacts below the surface: (time [s], flags, state)
        self.surface: list[tuple[float, tuple[bool, ...], object]] = []

    def add(self, t_s: float, aux: Sequence, pitch_rate_rad_s: float, state) -> None:
        """Record the loaded set of ``aux`` at time t_s [s]."""
        loaded = tuple(entry[4] > 0.0 for entry in aux)
        self.transitions.append(ContactTransition(float(t_s), loaded, float(pitch_rate_rad_s)))
        self.toe_x.append(tuple(float(entry[0]) for entry in aux))
        self.states.append(state)
        self.forces.append(tuple((float(entry[3]), float(entry[4])) for entry in aux))


class SwitchingRun(Protocol):
    """The few things contact switching needs of a run, whatever its engine."""

    nc: int  # number of contact points
    log: TransitionLog

    def contacts_between(self, sa, sb, u: float, j: int) -> tuple[object, list]:
        """(state, contact entries) at fraction u of the RK4 step from state sa (node j - 2)
        to sb (node j), on the linear interpolant of the state and of the motion."""
        ...

    def pitch_rate(self, s) -> float:
        """Root pitch rate [rad/s] of state s."""
        ...

    def frozen_state(self, s):
        """A copy of state s that later steps cannot change."""
        ...


def record_transition(run: SwitchingRun, t_s: float, s, aux: Sequence) -> None:
    """Record the loaded set of ``aux`` at t_s [s], state s."""
    run.log.add(t_s, aux, run.pitch_rate(s), run.frozen_state(s))


def record_surface(run: SwitchingRun, t_s: float, s, aux: Sequence) -> None:
    """Record the set of contacts below the surface at t_s [s], state s (just after a
    located change of it)."""
    below = tuple(entry[1] < 0.0 for entry in aux)
    run.log.surface.append((float(t_s), below, run.frozen_state(s)))


def _record_changes(run: SwitchingRun, aux_at, ta: float, h: float, mask_a: int, mask_b: int,
                    mask_of, record) -> None:
    """Record every change of ``mask_of(aux)`` within one step, with ``record(run, t, s, aux)``:
    bisection to 1e-6 of the step, once per change (at most one per contact, plus one)."""
    lo, cur = 0.0, mask_a
    for _ in range(run.nc + 1):
        _, hi = bisect_switch(lambda u, cur=cur: mask_of(aux_at(u)[1]) != cur, lo, 1.0, 1e-6)
        s, aux = aux_at(hi)
        record(run, ta + hi * h, s, aux)
        cur = mask_of(aux)
        lo = hi
        if cur == mask_b or hi >= 1.0:
            break


def record_transitions(run: SwitchingRun, aux_at, ta: float, h: float, mask_a: int, mask_b: int) -> None:
    """Record every change of the loaded set within one step.

    run: the run recording them
    aux_at: f(u) -> (state, contact entries) at fraction u in [0, 1] of the step
    ta: step start [s]
    h: step length [s]
    mask_a, mask_b: loaded masks at the step's start and end
    """
    _record_changes(run, aux_at, ta, h, mask_a, mask_b, loaded_mask, record_transition)


def record_surface_changes(run: SwitchingRun, aux_at, ta: float, h: float, pen_a: int, pen_b: int) -> None:
    """Record every change of the set of contacts below the surface within one step
    (pen_a, pen_b: :func:`penetrating_mask` at the step's ends; as :func:`record_transitions`)."""
    _record_changes(run, aux_at, ta, h, pen_a, pen_b, penetrating_mask, record_surface)


def watch_fixed_step(run: SwitchingRun, t: float, h: float, sa, sb, aux, aux_prev, prev_mask,
                     pen_prev, j: int):
    """Fixed-step runs, after each step: locate the loaded-set changes and, while no toe is
    loaded, the changes of the set below the surface (the flight start).

    t: step end [s]; h: step length [s]; sa, sb: states at its start and end; aux, aux_prev:
    contact entries at its end and start (aux_prev None at the first node); prev_mask,
    pen_prev: the watch's state, None at the start.  Returns the new (prev_mask, pen_prev).
    """
    mask = loaded_mask(aux)
    if prev_mask is None:
        prev_mask = mask
    elif mask != prev_mask:
        locate_linear(run, t - h, sa, sb, h, prev_mask, mask, j)
        prev_mask = mask
    # the flight start: toes leaving the surface while none is loaded (a toe that enters
    # the surface loads at once, so nothing is watched while one is loaded)
    if mask:
        pen_prev = None
    elif pen_prev != 0:
        pen = penetrating_mask(aux)
        if pen_prev is None:
            pen_prev = pen if aux_prev is None else penetrating_mask(aux_prev)
        if pen != pen_prev:
            locate_surface_linear(run, t - h, sa, sb, h, pen_prev, pen, j)
            pen_prev = pen
    return prev_mask, pen_prev


def locate_linear(run: SwitchingRun, ta: float, sa, sb, h: float, mask_a: int, mask_b: int, j: int) -> None:
    """Fixed-step runs: record the instant(s) in (ta, ta + h] where the loaded set changed.

    run: the run (its contacts_between interpolates state and motion linearly, so the
    instants are accurate to O(h^2), like the step itself)
    ta: step start [s]
    sa, sb: states at the step's start and end
    h: step length [s]
    mask_a, mask_b: loaded masks at the step's start and end
    j: grid node index of the step's end (its start is node j - 2)
    """
    record_transitions(run, lambda u: run.contacts_between(sa, sb, u, j), ta, h, mask_a, mask_b)


def locate_surface_linear(run: SwitchingRun, ta: float, sa, sb, h: float, pen_a: int, pen_b: int,
                          j: int) -> None:
    """Fixed-step runs: record the instant(s) in (ta, ta + h] where the set of contacts
    below the surface changed (pen_a, pen_b: :func:`penetrating_mask` at the step's ends;
    the other arguments as :func:`locate_linear`)."""
    record_surface_changes(run, lambda u: run.contacts_between(sa, sb, u, j), ta, h, pen_a, pen_b)
