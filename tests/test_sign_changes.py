"""Robust sign changes: short dips ignored, real changes at the crossing, exact run lengths."""

from types import SimpleNamespace

import numpy as np
import pytest

from avianid.dynamics.inverse import Reactions
from avianid.errors import InputError
from avianid.jobs.perch import summarise
from avianid.jobs.sign_changes import sign_changes, sign_runs

T_GRID = np.arange(1001) / 1000.0  # 0 .. 1 s every 1 ms


def _dip(t, y, start, width, depth):
    y = y.copy()
    y[(t >= start) & (t < start + width)] = -depth
    return y


def test_dip_shorter_than_the_hold_is_ignored():
    y = _dip(T_GRID, 1.0 + 1.7 * np.sin(np.pi * T_GRID) ** 2, 0.21, 0.010, 0.04)
    sc = sign_changes(T_GRID, y, min_hold_s=0.05)
    assert sc.crossings_s == ()
    assert np.isnan(sc.first(-1))
    # the same dip counts once the hold is shorter than the dip (about 10 ms wide)
    short = sign_changes(T_GRID, y, min_hold_s=0.005)
    assert short.new_signs == (-1, +1)
    assert 0.209 < short.crossings_s[0] < 0.210  # interpolated between 0.209 and 0.210 s


def test_real_change_reported_at_the_crossing_not_at_the_confirmation():
    """y = 0.7 - t crosses at exactly 0.7 s (linear interpolation is exact on a line); a dip
    before it and a blip after it, both shorter than the hold, change nothing."""
    y = 0.7 - T_GRID
    y = _dip(T_GRID, y, 0.30, 0.02, 0.01)
    y[(T_GRID >= 0.85) & (T_GRID < 0.87)] = 0.01  # a 20 ms positive blip after the change
    sc = sign_changes(T_GRID, y, min_hold_s=0.05)
    assert sc.new_signs == (-1,)
    assert sc.crossings_s[0] == pytest.approx(0.7, abs=1e-12)
    assert sc.first(-1) == pytest.approx(0.7, abs=1e-12)
    assert np.isnan(sc.first(+1))


def test_change_too_close_to_the_end_of_the_record_is_not_confirmed():
    y = 0.98 - T_GRID  # negative for the last 20 ms only
    assert sign_changes(T_GRID, y, min_hold_s=0.05).crossings_s == ()
    assert sign_changes(T_GRID, y, min_hold_s=0.02).crossings_s == pytest.approx((0.98,))


def test_longest_intervals_of_a_step_series_are_exact():
    """+1 up to 0.3 s, exactly 0 at 0.3 s (a touch keeps the sign before it), -1 to 0.8 s,
    0 at 0.8 s, +1 to the end: runs [0, 0.3] +, [0.3, 0.8] -, [0.8, 1] +."""
    y = np.where(T_GRID < 0.3, 1.0, np.where(T_GRID < 0.8, -1.0, 1.0))
    y[300] = 0.0
    y[800] = 0.0
    runs = sign_runs(T_GRID, y)
    assert [r[0] for r in runs] == [1, -1, 1]
    np.testing.assert_allclose([r[1:] for r in runs], [[0, 0.3], [0.3, 0.8], [0.8, 1.0]],
                               atol=1e-15)
    sc = sign_changes(T_GRID, y, min_hold_s=0.05)
    assert sc.longest_positive_interval_s == pytest.approx(0.3, abs=1e-15)
    assert sc.longest_negative_interval_s == pytest.approx(0.5, abs=1e-15)
    assert sc.crossings_s == pytest.approx((0.3, 0.8), abs=1e-15)
    assert sc.new_signs == (-1, 1)


def test_all_zero_and_bad_series():
    sc = sign_changes(T_GRID, 0 * T_GRID, 0.05)
    assert (sc.crossings_s, sc.longest_positive_interval_s, sc.initial_sign) == ((), 0.0, 0)
    y = T_GRID - 0.5
    y[10] = np.nan
    with pytest.raises(InputError, match="non-finite"):
        sign_changes(T_GRID, y, 0.05)
    with pytest.raises(InputError, match="hold"):
        sign_changes(T_GRID, T_GRID, -1.0)


def _reactions(t, fx_over_w, fy_over_w, T):
    n = t.size
    w = 0.5 * 9.81
    return Reactions(t=t, force_world=np.c_[fx_over_w, fy_over_w] * w, moment_contact=np.zeros(n),
                     joint_torques=np.zeros((n, 0)), joint_names=(),
                     com_position_world=np.zeros((n, 2)) + [0.0, 0.1],
                     com_acceleration_world=np.zeros((n, 2)), angular_momentum_rate=np.zeros(n),
                     contact_point_world=np.zeros(2), mass_kg=0.5, leg_length_max_m=0.1,
                     toe_off_time_s=T)


def test_perch_summary_ignores_a_10_ms_dip_of_F_x():
    """The pigeon case: F_x is +1 to +2.7 m g over the push with a 10 ms dip to -0.04 m g at
    t/T 0.21 (T = 0.3 s: the dip is 3.3 % of T), then turns negative for good at t/T 0.9."""
    T = 0.3
    t = np.arange(0, 0.331, 1e-3)
    fx = 1.0 + 1.7 * np.sin(np.pi * t / (0.9 * T))
    fx = np.where(t < 0.9 * T, np.maximum(fx, 1.0), 0.9 * T - t)
    fx = _dip(t, fx, 0.21 * T, 0.010, 0.04)
    fy = 1.0 + 0 * t
    s = summarise(_reactions(t, fx, fy, T), SimpleNamespace(extension_deg=np.zeros(t.size)))
    assert s["horizontal_force_turns_negative_over_T"] == pytest.approx(0.9, abs=1e-9)
    fxs = s["sign_changes"]["horizontal_force"]
    assert [c["to"] for c in fxs["crossings"]] == ["negative"]
    # the longest positive interval is the push after the dip: 0.9 T - (0.21 T + 10 ms)
    i = np.flatnonzero(fx < 0)[np.flatnonzero(fx < 0) < 200][-1]  # last dip sample
    dip_end = t[i] + 0.04 * (t[i + 1] - t[i]) / (fx[i + 1] + 0.04)  # the line's zero
    assert fxs["longest_positive_interval_s"] == pytest.approx(0.9 * T - dip_end, abs=1e-9)
    assert fxs["longest_positive_interval_over_T"] == pytest.approx((0.9 * T - dip_end) / T,
                                                                    abs=1e-9)
    assert s["sign_changes"]["min_hold_s"] == pytest.approx(0.05 * T)
    assert np.isnan(s["vertical_force_zero_crossing_over_T"])  # F_y never changes sign
    # a hold shorter than the dip reports it, as the old detector did
    s2 = summarise(_reactions(t, fx, fy, T), SimpleNamespace(extension_deg=np.zeros(t.size)),
                   min_sign_hold_over_T=0.01)
    assert s2["horizontal_force_turns_negative_over_T"] == pytest.approx(0.21, abs=4e-3)
