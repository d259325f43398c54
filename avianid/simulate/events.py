"""Contact events of a ground take-off, from the times the contact points load and unload.

A contact point is *loaded* while its normal force is positive.  The simulator records a
:class:`ContactTransition` whenever the set of loaded points changes; this module turns
that log into named events (pure bookkeeping, no physics):

    toe_off       a contact point stops carrying load (``contact`` names it)
    touch_down    a contact point starts carrying load after t_start
    rear_toe_off  the rear toe unloads while the front toe carries load
    tipping       a rear_toe_off with the foot pitching nose-down (pitch rate < 0): the
                  system starts to rotate about the front toe
    lift_off      all contact lost
    stutter       a lift_off after which contact is regained (time of the lift-off)
    take_off      the final lift_off: no contact from then to the end of the run
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError

EVENT_KINDS: tuple[str, ...] = (
    "toe_off",
    "touch_down",
    "rear_toe_off",
    "tipping",
    "lift_off",
    "stutter",
    "take_off",
)


@dataclass(frozen=True)
class ContactTransition:
    """The loaded set changed at ``time_s`` [s] to ``loaded`` (one flag per contact);
    ``foot_pitch_rate_rad_s`` is the root pitch rate there (nose-up positive)."""

    time_s: float
    loaded: tuple[bool, ...]
    foot_pitch_rate_rad_s: float


@dataclass(frozen=True)
class Event:
    """A named instant of the run; ``contact`` is the contact frame for per-toe kinds."""

    time_s: float
    kind: str
    contact: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in EVENT_KINDS:
            raise InputError(
                f"unknown event kind; valid: {', '.join(EVENT_KINDS)}", field="kind", value=self.kind
            )


@dataclass(frozen=True)
class ContactTimeline:
    """Events in time order and the instants the summary reports (None if absent).

    tipping_time_s is the start of the final rear-toe-off phase when that phase began
    with a tip onto the front toe (the rear toe never touches down again afterwards).
    """

    events: tuple[Event, ...]
    take_off_time_s: float | None
    rear_toe_off_time_s: float | None
    tipping_time_s: float | None
    stutter_times_s: tuple[float, ...]


def contact_timeline(
    contact_names: tuple[str, ...],
    initial_loaded: tuple[bool, ...],
    transitions: list[ContactTransition] | tuple[ContactTransition, ...],
    rear: int,
    front: int,
) -> ContactTimeline:
    """Name the events of a run.

    contact_names: one name per contact point; ``rear`` and ``front`` index the rear-
    and front-most ones.  initial_loaded: flags at t_start.  transitions: in time order.
    """
    nc = len(contact_names)
    if len(initial_loaded) != nc or not (0 <= rear < nc and 0 <= front < nc):
        raise InputError(
            "initial_loaded, rear and front must match contact_names",
            field="contact_names",
            value=contact_names,
        )
    events: list[Event] = []
    lift_offs: list[float] = []
    regained: list[bool] = []
    rear_offs: list[tuple[float, bool]] = []  # (time, was a tip onto the front toe)
    rear_touch_downs: list[float] = []
    rear_toe_offs: list[float] = []
    prev = tuple(bool(f) for f in initial_loaded)
    t_prev = -float("inf")
    for tr in transitions:
        new = tuple(bool(f) for f in tr.loaded)
        if len(new) != nc or tr.time_s < t_prev:
            raise InputError(
                "transitions must be in time order with one flag per contact", field="transitions", value=tr
            )
        t_prev = t = tr.time_s
        for i, name in enumerate(contact_names):
            if prev[i] and not new[i]:
                events.append(Event(t, "toe_off", name))
            elif new[i] and not prev[i]:
                events.append(Event(t, "touch_down", name))
                if i == rear:
                    rear_touch_downs.append(t)
        if prev[rear] and not new[rear]:
            if new[front]:
                events.append(Event(t, "rear_toe_off", contact_names[rear]))
                rear_toe_offs.append(t)
                tip = tr.foot_pitch_rate_rad_s < 0.0
                if tip:
                    events.append(Event(t, "tipping", contact_names[front]))
                rear_offs.append((t, tip))
            else:
                rear_offs.append((t, False))
        if any(prev) and not any(new):
            events.append(Event(t, "lift_off"))
            lift_offs.append(t)
            regained.append(False)
        elif any(new) and not any(prev) and lift_offs:
            regained[-1] = True
        prev = new

    take_off = lift_offs[-1] if lift_offs and not any(prev) else None
    stutters = tuple(t for t, back in zip(lift_offs, regained, strict=True) if back)
    events += [Event(t, "stutter") for t in stutters]
    if take_off is not None:
        events.append(Event(take_off, "take_off"))
    order = {k: i for i, k in enumerate(EVENT_KINDS)}
    events.sort(key=lambda e: (e.time_s, order[e.kind]))

    tipping = None
    if rear_offs:
        t_last, tip = rear_offs[-1]
        if tip and not any(td > t_last for td in rear_touch_downs):
            tipping = t_last
    return ContactTimeline(
        events=tuple(events),
        take_off_time_s=take_off,
        rear_toe_off_time_s=rear_toe_offs[0] if rear_toe_offs else None,
        tipping_time_s=tipping,
        stutter_times_s=stutters,
    )
