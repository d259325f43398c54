"""Tests of the wing kinematics model (avianid.kinematics.wing): closed-form poses at the key instants
and v, a against finite differences of q."""

import math

import numpy as np
import pytest

from avianid.conventions import ALL_WING_JOINTS, WING_JOINTS
from avianid.errors import InputError
from avianid.kinematics import JointMotion, WingKinematicsParams, wing_motion, wing_pose

P = WingKinematicsParams(upstroke_period_s=0.12, elevation_amplitude_rad=math.radians(50),
                         t_start=0.03, elevation_mean_rad=math.radians(10),
                         shoulder_sweep_rad=0.1, shoulder_pitch_rad=-0.05,
                         wrist_twist_rad=0.02)
COL = {name: i for i, name in enumerate(WING_JOINTS)}


def test_key_poses():
    t = np.array([0.0, P.t_start, P.t_start + P.upstroke_period_s, 0.3])
    q, v, _ = wing_pose(P, t)
    e, elbow, wrist = COL["shoulder_elevation"], COL["elbow"], COL["wrist_flexion"]
    low = P.elevation_mean_rad - P.elevation_amplitude_rad
    high = P.elevation_mean_rad + P.elevation_amplitude_rad
    # at rest before the upstroke, and at its start: low and fully flexed
    np.testing.assert_allclose(q[:2, e], low, atol=1e-15)
    np.testing.assert_allclose(q[:2, elbow], P.elbow_flexed_rad, atol=1e-15)
    np.testing.assert_allclose(q[:2, wrist], P.wrist_flexed_rad, atol=1e-15)
    assert np.all(v[0] == 0)
    # end of the upstroke: top of the stroke, fully extended (0), extension at rest
    assert q[2, e] == pytest.approx(high, abs=1e-12)
    assert q[2, elbow] == pytest.approx(0.0, abs=1e-12)
    assert q[2, wrist] == pytest.approx(0.0, abs=1e-12)
    assert v[2, elbow] == pytest.approx(0.0, abs=1e-9) and v[2, e] == pytest.approx(0, abs=1e-9)
    # afterwards: stays extended, elevation continues sinusoidally (downstroke)
    assert q[3, elbow] == 0.0 and q[3, wrist] == 0.0
    s = (0.3 - P.t_start) / P.upstroke_period_s
    assert q[3, e] == pytest.approx(P.elevation_mean_rad
                                    - P.elevation_amplitude_rad * math.cos(math.pi * s))
    # the held joints
    np.testing.assert_allclose(q[:, COL["shoulder_sweep"]], 0.1)
    np.testing.assert_allclose(q[:, COL["shoulder_pitch"]], -0.05)
    np.testing.assert_allclose(q[:, COL["wrist_twist"]], 0.02)


def test_velocity_and_acceleration_are_the_derivatives_of_q():
    """Central differences (h = 1e-6 s) of q and v, away from the instants where the
    acceleration steps (t_start and the end of the upstroke)."""
    h = 1e-6
    t = np.linspace(0.0, 0.3, 601)
    kinks = np.array([P.t_start, P.t_start + P.upstroke_period_s])
    t = t[np.min(np.abs(t[:, None] - kinks), axis=1) > 10 * h]
    q, v, a = wing_pose(P, t)
    qp, vp, _ = wing_pose(P, t + h)
    qm, vm, _ = wing_pose(P, t - h)
    v_fd = (qp - qm) / (2 * h)
    a_fd = (vp - vm) / (2 * h)
    # truncation ~ h^2 q''' / 6 ~ 1e-12 * (pi / 0.12)^3 -> far below these bounds
    np.testing.assert_allclose(v, v_fd, atol=1e-6 * np.abs(v).max())
    np.testing.assert_allclose(a, a_fd, atol=1e-6 * np.abs(a).max())
    # and the closed form of the elevation acceleration
    w = math.pi / P.upstroke_period_s
    started = t >= P.t_start
    expected = np.where(started, P.elevation_amplitude_rad * w**2
                        * np.cos(w * (t - P.t_start)), 0.0)
    np.testing.assert_allclose(a[:, COL["shoulder_elevation"]], expected, atol=1e-9)


def test_velocity_is_continuous_at_the_profile_joins():
    eps = 1e-10
    for tj in (P.t_start, P.t_start + P.upstroke_period_s):
        _, v, _ = wing_pose(P, np.array([tj - eps, tj + eps]))
        np.testing.assert_allclose(v[0], v[1], atol=1e-6)


def test_wing_motion_covers_both_wings_symmetrically_and_stacks():
    m = wing_motion(P, 0.3)
    assert m.joint_names == ALL_WING_JOINTS
    assert (m.t_start, m.t_end) == (0.0, 0.3)
    t = np.linspace(0, 0.3, 31)
    q, v, a = m.evaluate(t)
    np.testing.assert_array_equal(q[:, :6], q[:, 6:])
    np.testing.assert_array_equal(a[:, :6], a[:, 6:])
    q1, _, _ = wing_pose(P, t)
    np.testing.assert_array_equal(q[:, :6], q1)
    tk = np.linspace(0, 0.3, 6)
    leg = JointMotion.cubic_spline(tk, np.column_stack([tk] * 4) + [0, -1, 1, -1],
                                   ("tmt", "ankle", "knee", "hip"))
    both = JointMotion.stack([leg, m])
    assert both.n_joints == 16
    np.testing.assert_array_equal(both.evaluate(t)[0][:, 4:], q)
    with pytest.raises(InputError):
        m.evaluate(0.31)


@pytest.mark.parametrize("field,value", [
    ("upstroke_period_s", 0.0),
    ("upstroke_period_s", float("nan")),
    ("elevation_amplitude_rad", -0.1),
    ("elbow_flexed_rad", 140.0),  # degrees by mistake
    ("elevation_amplitude_rad", 3.0),  # elevation beyond pi with the mean
])
def test_params_are_validated(field, value):
    kwargs = {"upstroke_period_s": 0.1, "elevation_amplitude_rad": 0.5,
              "elevation_mean_rad": 0.5}
    kwargs[field] = value
    with pytest.raises(InputError) as err:
        WingKinematicsParams(**kwargs)
    assert err.value.field == field


def test_held_wing_motion_keeps_the_last_pose_at_rest():
    m = wing_motion(P, 0.2).with_hold_ends()
    q_end, _, _ = m.evaluate(0.2)
    q, v, a = m.evaluate(np.array([0.25, 1.0]))
    np.testing.assert_array_equal(q, np.vstack([q_end, q_end]))
    assert np.all(v == 0) and np.all(a == 0)
    q_in, v_in, _ = m.evaluate(np.array([0.1, 0.25]))  # mixed: inside values untouched
    np.testing.assert_array_equal(q_in[0], wing_motion(P, 0.2).evaluate(0.1)[0][0])
    assert np.any(v_in[0] != 0)
