"""Perch job: windows and summary against closed forms."""

import numpy as np
import pytest

from avianid.dynamics import support_reactions
from avianid.jobs.perch import run_perch
from avianid.jobs.sign_changes import sign_changes
from avianid.model import load_bird

from .test_inverse import CROUCH, SineTrajectory


def test_first_crossing_interpolates():
    x = np.linspace(0, 1, 11)
    assert sign_changes(x, x - 0.33, 0.0).first(+1) == pytest.approx(0.33)
    assert sign_changes(x, 0.71 - x, 0.0).first(-1) == pytest.approx(0.71)
    assert np.isnan(sign_changes(x, x + 1, 0.0).first(+1))


def test_static_bird_window_extension_is_vertical_minus_line_to_com():
    """Held still: R = (0, mg) is vertical, the torque-shifted window is that line, the
    zero-torque window the line from the perch to the CoM: extension = 90 deg - atan2(y, x)."""
    bird = load_bird("diamond_dove", "ground")
    t = np.linspace(0, 0.2, 11)
    q = np.tile(bird.configuration(CROUCH)[3:], (11, 1))
    res = run_perch(bird, SineTrajectory(t, q, 0 * q, 0 * q, bird.joint_names), 0.1)
    x, y = res.reactions.com_position_world[0]
    expected = 90.0 - np.degrees(np.arctan2(y, x))
    np.testing.assert_allclose(res.windows.extension_deg, expected, rtol=1e-12)
    np.testing.assert_allclose(np.degrees(res.windows.acceleration_angle_rad), 90.0)
    s = res.summary
    assert s["window_extension_deg_at_disengagement"] == pytest.approx(expected)
    assert s["peak_vertical_force_over_weight"] == pytest.approx(1.0)
    assert s["peak_grip_torque_normalised"] == pytest.approx(x / bird.morphology.leg_length_max_m)


def test_summary_needs_toe_off_time():
    bird = load_bird("diamond_dove", "ground")
    t = np.linspace(0, 0.2, 5)
    q = np.tile(bird.configuration(CROUCH)[3:], (5, 1))
    r = support_reactions(bird, SineTrajectory(t, q, 0 * q, 0 * q, bird.joint_names))
    with pytest.raises(Exception, match="toe_off_time"):
        r.t_over_T  # noqa: B018


def test_aero_in_still_air_on_a_still_bird_changes_nothing_and_wind_is_balanced():
    from avianid.dynamics import WingAeroParams, aero_wrench_world

    bird = load_bird("diamond_dove", "ground")
    t = np.linspace(0, 0.2, 5)
    q = np.tile(bird.configuration(CROUCH)[3:], (5, 1))
    traj = SineTrajectory(t, q, 0 * q, 0 * q, bird.joint_names)
    base = run_perch(bird, traj, 0.1)
    still = run_perch(bird, traj, 0.1, aero=WingAeroParams())
    np.testing.assert_array_equal(still.reactions.force_world, base.reactions.force_world)
    wind = WingAeroParams(wind_velocity_world=(-4.0, 0.5, 0.0))
    windy = run_perch(bird, traj, 0.1, aero=wind)
    f_aero, m_aero = aero_wrench_world(bird, np.r_[0, 0, 0, q[0]], np.zeros(bird.model.nv), wind)
    assert np.linalg.norm(f_aero[:2]) > 1e-4 * base.reactions.weight_n  # the case is not trivial
    np.testing.assert_allclose(windy.reactions.force_world - base.reactions.force_world,
                               np.tile(-f_aero[:2], (5, 1)), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(windy.reactions.moment_contact - base.reactions.moment_contact,
                               -m_aero[2], rtol=1e-9, atol=1e-15)


def test_run_perch_refuses_a_toe_off_outside_the_trajectory_and_unsampled_kinematics():
    """The library call checks what the CLI checks (sweeps and notebooks call it directly):
    a toe-off time outside the samples' span, a time that is not a number, a Trial or
    JointMotion where sampled kinematics are needed."""
    from avianid.errors import InputError
    from avianid.jobs.perch import run_perch
    from avianid.kinematics.trials import load_trial
    from avianid.model.bird import load_bird

    bird = load_bird("diamond_dove", "ground", wings=False)
    trial = load_trial("diamond_dove_perch", wings=False, limits=bird.joint_limits())
    traj = trial.sample(n=200)
    for T, words in ((165.0, "outside the sampled kinematics' span"), (0.0, "outside"),
                     ("0.165", None), (float("nan"), "finite")):
        if words is None:  # a numeric string is a number: the same result as the float
            assert run_perch(bird, traj, T).summary == run_perch(bird, traj, 0.165).summary
            continue
        with pytest.raises(InputError, match=words) as err:
            run_perch(bird, traj, T)
        assert err.value.field == "toe_off_time_s"
    # a toe-off at the file's end, which a sampling grid may stop short of, is taken
    grid = trial.sample(dt=1e-3)
    assert run_perch(bird, grid, float(grid.t[-1]) + 0.5e-3).summary is not None
    for wrong in (trial, trial.motion):
        with pytest.raises(InputError, match="sampled kinematics") as err:
            run_perch(bird, wrong, 0.165)
        assert err.value.field == "trajectory"
