"""Tests of the contact-event bookkeeping (avianid.simulate.events) on hand-made transition logs."""

from __future__ import annotations

import pytest

from avianid.errors import InputError
from avianid.simulate import ContactTransition, Event, contact_timeline

NAMES = ("rear_toe", "front_toe")


def _tr(t, rear, front, w=0.0):
    return ContactTransition(t, (rear, front), w)


def kinds(timeline):
    return [(e.kind, e.time_s, e.contact) for e in timeline.events]


def test_tip_onto_front_toe_then_take_off():
    tl = contact_timeline(NAMES, (True, True), [_tr(0.10, False, True, w=-0.5), _tr(0.20, False, False)], 0, 1)
    assert tl.rear_toe_off_time_s == 0.10
    assert tl.tipping_time_s == 0.10
    assert tl.take_off_time_s == 0.20
    assert tl.stutter_times_s == ()
    assert ("tipping", 0.10, "front_toe") in kinds(tl)
    assert ("take_off", 0.20, None) in kinds(tl)
    assert ("toe_off", 0.20, "front_toe") in kinds(tl)


def test_rear_toe_off_without_nose_down_rotation_is_not_tipping():
    tl = contact_timeline(NAMES, (True, True), [_tr(0.10, False, True, w=+0.5), _tr(0.20, False, False)], 0, 1)
    assert tl.rear_toe_off_time_s == 0.10
    assert tl.tipping_time_s is None


def test_rocking_stutter_and_final_take_off():
    # rock onto the front toe, back onto both, lose all contact, touch down, tip, take off
    log = [
        _tr(0.01, False, True, w=-0.1),  # rock forward
        _tr(0.02, True, True),  # rear toe back down
        _tr(0.05, False, False),  # stutter: all contact lost
        _tr(0.06, False, True),  # touch-down on the front toe
        _tr(0.07, True, True),  # and the rear
        _tr(0.09, False, True, w=-1.0),  # final tip onto the front toe
        _tr(0.12, False, False),  # take-off
    ]
    tl = contact_timeline(NAMES, (True, True), log, 0, 1)
    assert tl.rear_toe_off_time_s == 0.01  # the first one, as specified
    assert tl.tipping_time_s == 0.09  # the final tip, not the early rock
    assert tl.stutter_times_s == (0.05,)
    assert tl.take_off_time_s == 0.12
    touch = [e for e in tl.events if e.kind == "touch_down"]
    assert [(e.time_s, e.contact) for e in touch] == [
        (0.02, "rear_toe"),
        (0.06, "front_toe"),
        (0.07, "rear_toe"),
    ]
    times = [e.time_s for e in tl.events]
    assert times == sorted(times)


def test_no_take_off_when_the_run_ends_in_contact():
    log = [_tr(0.05, False, False), _tr(0.06, True, True)]
    tl = contact_timeline(NAMES, (True, True), log, 0, 1)
    assert tl.take_off_time_s is None
    assert tl.stutter_times_s == (0.05,)  # lost and regained: a stutter all the same
    assert not any(e.kind == "take_off" for e in tl.events)


def test_both_toes_leaving_together_is_not_a_rear_toe_off():
    tl = contact_timeline(NAMES, (True, True), [_tr(0.05, False, False)], 0, 1)
    assert tl.rear_toe_off_time_s is None and tl.tipping_time_s is None
    assert tl.take_off_time_s == 0.05


def test_starting_in_the_air_the_first_landing_is_no_stutter():
    tl = contact_timeline(NAMES, (False, False), [_tr(0.03, True, True)], 0, 1)
    assert tl.stutter_times_s == () and tl.take_off_time_s is None


def test_bad_logs_are_rejected():
    with pytest.raises(InputError):
        contact_timeline(NAMES, (True,), [], 0, 1)
    with pytest.raises(InputError):
        contact_timeline(NAMES, (True, True), [_tr(0.2, False, True), _tr(0.1, True, True)], 0, 1)
    with pytest.raises(InputError):
        Event(0.0, "hop")
