"""Stability quantities of section 2.3 (eqs. 3-8) against closed forms and identities."""

from __future__ import annotations

import numpy as np
import pytest

from avianid.conventions import G
from avianid.errors import InputError
from avianid.stability import (
    acceleration_angle,
    center_of_pressure,
    center_of_pressure_from_wrench,
    cog_bounds,
    cog_bounds_dimensionless,
    net_ground_reaction,
    normal_force_threshold,
    stability_map,
    stability_windows,
    torque_for_cop,
)

RNG = np.random.default_rng(20180418)


# ----------------------------------------------------------------- eq. 3


def test_acceleration_angle_closed_forms():
    acc = np.array([[0.0, 5.0], [G, 0.0], [-G, 0.0], [1.0, -G], [0.0, -2.0 * G]])
    theta = acceleration_angle(acc)
    np.testing.assert_allclose(
        theta, [np.pi / 2, np.pi / 4, 3 * np.pi / 4, 0.0, -np.pi / 2], atol=1e-15
    )


def test_net_reaction_is_m_times_a_minus_g():
    acc = RNG.normal(size=(7, 2))
    reaction = net_ground_reaction(2.5, acc)
    np.testing.assert_allclose(reaction[:, 0], 2.5 * acc[:, 0], rtol=1e-15)
    np.testing.assert_allclose(reaction[:, 1], 2.5 * (acc[:, 1] + G), rtol=1e-15)
    # theta from R and from the acceleration are one and the same direction
    np.testing.assert_allclose(
        np.arctan2(reaction[:, 1], reaction[:, 0]), acceleration_angle(acc), atol=1e-15
    )


# ----------------------------------------------------------------- eq. 4 and the wrench


def _two_toe_case(n: int, y_ground: float):
    """Random toe forces at A and C, and the kinematics they produce on a body at G."""
    x_a, x_c = -0.02, 0.05
    f_a = np.column_stack([RNG.normal(0, 3, n), RNG.uniform(0.5, 10, n)])
    f_c = np.column_stack([RNG.normal(0, 3, n), RNG.uniform(0.5, 10, n)])
    com = np.column_stack([RNG.uniform(-0.05, 0.1, n), y_ground + RNG.uniform(0.05, 0.3, n)])
    force = f_a + f_c
    moment_origin = (x_a * f_a[:, 1] - y_ground * f_a[:, 0]) + (
        x_c * f_c[:, 1] - y_ground * f_c[:, 0]
    )

    def moment_about_g(x, f):  # (P - G) x F, z
        return (x - com[:, 0]) * f[:, 1] - (y_ground - com[:, 1]) * f[:, 0]

    t_b = moment_about_g(x_a, f_a) + moment_about_g(x_c, f_c)
    weighted = (x_a * f_a[:, 1] + x_c * f_c[:, 1]) / force[:, 1]
    return com, force, moment_origin, t_b, weighted


@pytest.mark.parametrize("y_ground", [0.0, 0.37])
def test_cop_eq4_agrees_with_wrench_and_with_toe_forces(y_ground):
    com, force, moment, t_b, weighted = _two_toe_case(50, y_ground)
    kin = center_of_pressure(com, force, t_b, y_ground=y_ground, min_normal_force_n=1e-6)
    wrench = center_of_pressure_from_wrench(
        force, moment, y_ground=y_ground, min_normal_force_n=1e-6
    )
    np.testing.assert_allclose(kin, wrench, rtol=0, atol=1e-12)
    # and both equal the normal-force-weighted toe position (a third, independent route)
    np.testing.assert_allclose(kin, weighted, rtol=0, atol=1e-12)


def test_cop_generalised_form_equals_paper_eq4():
    n = 40
    com = np.column_stack([RNG.uniform(0, 0.1, n), RNG.uniform(0.05, 0.2, n)])
    acc = np.column_stack([RNG.normal(0, 5, n), RNG.uniform(-5, 20, n)])
    mass, torque = 1.3, RNG.normal(0, 0.2, n)
    reaction = net_ground_reaction(mass, acc)
    theta = acceleration_angle(acc)
    magnitude = np.linalg.norm(reaction, axis=1)
    paper = com[:, 0] - com[:, 1] / np.tan(theta) + torque / (magnitude * np.sin(theta))
    ours = center_of_pressure(com, reaction, torque, body_weight_n=mass * G)
    np.testing.assert_allclose(ours, paper, rtol=0, atol=1e-12)


def test_cop_is_nan_below_normal_force_threshold_not_huge():
    weight = 2.0 * G
    fy = np.array([-3.0, 0.0, 0.5e-3 * weight, 0.999e-3 * weight, 1.001e-3 * weight, 10.0])
    force = np.column_stack([np.full(fy.size, 1.0), fy])
    com = np.tile([0.0, 0.1], (fy.size, 1))
    kin = center_of_pressure(com, force, 0.0, body_weight_n=weight)
    wrench = center_of_pressure_from_wrench(force, 0.01, body_weight_n=weight)
    for x in (kin, wrench):
        assert np.all(np.isnan(x[:4]))
        assert np.all(np.isfinite(x[4:]))
    # absolute threshold overrides the weight-based one
    x = center_of_pressure_from_wrench(force, 0.01, min_normal_force_n=5.0)
    assert np.isnan(x[4]) and np.isfinite(x[5])
    assert normal_force_threshold(body_weight_n=weight) == pytest.approx(1e-3 * weight)
    with pytest.raises(InputError, match="threshold"):
        center_of_pressure_from_wrench(force, 0.0)


# ----------------------------------------------------------------- eqs. 5-8 and figure 5


def test_stability_map_paper_statements():
    zero = stability_map(y_ratio=1.0, torque_ratio=0.0, angles_deg=[90.0, 45.0])
    np.testing.assert_allclose(zero.x_aft, [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(zero.x_fore, [1.0, 2.0], atol=1e-12)
    angles = np.arange(1.0, 91.0)
    base = stability_map(1.0, 0.0, angles)
    nose_up = stability_map(1.0, 0.3, angles)
    nose_down = stability_map(1.0, -0.3, angles)
    assert np.all(nose_up.x_aft < base.x_aft) and np.all(nose_up.x_fore < base.x_fore)
    assert np.all(nose_down.x_aft > base.x_aft)
    # shallower jumps need the CoG further forward (zero torque)
    assert np.all(np.diff(base.x_aft) < 0.0)
    # the window is always one foot wide
    np.testing.assert_allclose(nose_up.x_fore - nose_up.x_aft, 1.0, rtol=1e-14)


def test_stability_map_json_form_and_validation():
    m = stability_map(angles_deg=[0.0, 30.0, 90.0])
    d = m.to_dict()
    assert set(d) >= {"angles_deg", "x_aft", "x_fore"}
    assert d["angles_deg"] == [0.0, 30.0, 90.0]
    assert d["x_aft"][0] is None  # infinite at 0 deg, not a number JSON can't hold
    assert d["x_aft"][1] == pytest.approx(1.0 / np.tan(np.pi / 6), rel=1e-14)
    assert stability_map().angles_deg.shape == (90,)
    with pytest.raises(InputError) as err:
        stability_map(angles_deg=[45.0, 200.0])
    assert err.value.field == "angles_deg"
    with pytest.raises(InputError) as err:
        stability_map(y_ratio=0.0)
    assert err.value.field == "y_ratio"


def test_cog_bounds_put_the_cop_on_the_toes():
    n = 30
    mass, foot = 0.9, 0.04
    acc = np.column_stack([RNG.uniform(0.5, 15, n), RNG.uniform(-3, 25, n)])
    reaction = net_ground_reaction(mass, acc)
    theta = acceleration_angle(acc)
    torque = RNG.normal(0, 0.05, n)
    height = RNG.uniform(0.03, 0.15, n)
    b = cog_bounds(theta, np.linalg.norm(reaction, axis=1), torque, height, foot)
    assert not b.dimensionless
    # eq. 4 evaluated with the CoG on a bound puts the CoP on the corresponding toe
    for x_g, toe in ((b.x_aft, 0.0), (b.x_fore, foot)):
        cop = center_of_pressure(
            np.column_stack([x_g, height]), reaction, torque, body_weight_n=mass * G
        )
        np.testing.assert_allclose(cop, toe, atol=1e-12)
    # eqs. 7-8 are eqs. 5-6 divided by x_C
    d = cog_bounds_dimensionless(
        theta, height / foot, torque / (np.linalg.norm(reaction, axis=1) * foot)
    )
    np.testing.assert_allclose(d.x_aft, b.x_aft / foot, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(d.x_fore, b.x_fore / foot, rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------- stability windows


def test_window_membership_matches_cop_on_the_foot():
    n = 400
    x_a, x_c, y_ground = 0.01, 0.07, 0.2
    com = np.column_stack([RNG.uniform(-0.05, 0.15, n), y_ground + RNG.uniform(0.03, 0.2, n)])
    acc = np.column_stack([RNG.normal(0, 6, n), RNG.uniform(-5, 30, n)])
    mass = 1.0
    reaction = net_ground_reaction(mass, acc)
    torque = RNG.normal(0, 0.1, n)
    w = stability_windows(
        com, reaction, torque, x_a, x_c, y_ground=y_ground, body_weight_n=mass * G
    )
    cop = center_of_pressure(com, reaction, torque, y_ground=y_ground, body_weight_n=mass * G)
    on_foot = (cop > x_a) & (cop < x_c)
    assert 20 < on_foot.sum() < n - 20  # both cases are exercised
    np.testing.assert_array_equal(w.inside, on_foot)
    # the rear edge is the shallower one whenever the sample is defined
    assert np.all(w.rear_edge_rad <= w.front_edge_rad)
    # the displaced-foot shift is the distance between P(T=0) and P
    cop0 = center_of_pressure(com, reaction, 0.0, y_ground=y_ground, body_weight_n=mass * G)
    np.testing.assert_allclose(w.foot_shift_m, cop - cop0, atol=1e-12)


def test_window_margin_is_zero_when_cop_on_a_toe_and_signed_otherwise():
    com = np.array([[0.03, 0.1]] * 3)
    x_a, x_c = 0.0, 0.06
    # directions through G and the rear toe, the front toe, and straight up
    directions = np.array([[0.03, 0.1], [-0.03, 0.1], [0.0, 1.0]])
    reaction = 10.0 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    w = stability_windows(com, reaction, 0.0, x_a, x_c, min_normal_force_n=1e-3)
    np.testing.assert_allclose(w.margin_rad[:2], 0.0, atol=1e-14)
    expected = np.pi / 2 - np.arctan2(0.1, 0.03)  # to either edge, by symmetry
    assert w.margin_rad[2] == pytest.approx(expected, rel=1e-12)
    # zero torque: the torque-shifted window is the zero-torque one
    np.testing.assert_allclose(w.rear_edge_rad, w.zero_torque_rear_edge_rad, atol=0)
    np.testing.assert_allclose(w.extension_rad, 0.0, atol=0)
    # a reaction tilted well behind the rear edge is outside by exactly that angle
    tilt = np.arctan2(0.1, 0.03) - 0.2
    w2 = stability_windows(
        com[:1], [[np.cos(tilt), np.sin(tilt)]], 0.0, x_a, x_c, min_normal_force_n=1e-3
    )
    assert w2.margin_rad[0] == pytest.approx(-0.2, rel=1e-12)


def test_nose_up_torque_rotates_window_clockwise():
    com = np.array([[0.03, 0.1]])
    reaction = np.array([[1.0, 10.0]])
    base = stability_windows(com, reaction, 0.0, 0.0, 0.06, min_normal_force_n=1e-3)
    up = stability_windows(com, reaction, 0.05, 0.0, 0.06, min_normal_force_n=1e-3)
    assert up.rear_edge_rad[0] < base.rear_edge_rad[0]
    assert up.front_edge_rad[0] < base.front_edge_rad[0]
    assert up.extension_rad[0] < 0.0
    # the zero-torque window does not depend on the torque
    assert up.zero_torque_front_edge_rad[0] == base.zero_torque_front_edge_rad[0]


def test_perch_single_contact_window_extension():
    """A gripping perch: the torque-shifted line is the acceleration direction, and the
    extension is its angle to the line contact -> G (45 deg in this closed-form case)."""
    x_contact = 0.0
    com = np.array([[0.04, 0.04], [0.02, 0.05]])
    mass = 0.052
    acc = np.array([[0.0, 15.0], [3.0, 12.0]])  # vertical, then forward-up
    reaction = net_ground_reaction(mass, acc)
    grip = np.array([0.02, -0.01])  # gripping couple M on the foot [N m]
    # T_B = moment about G of the contact force + the couple
    h = com[:, 1]
    t_b = (x_contact - com[:, 0]) * reaction[:, 1] + h * reaction[:, 0] + grip
    t_eff = torque_for_cop(com, reaction, x_contact)
    np.testing.assert_allclose(t_eff, t_b - grip, atol=1e-15)
    w = stability_windows(com, reaction, t_eff, x_contact, x_contact, body_weight_n=mass * G)
    theta = acceleration_angle(acc)
    np.testing.assert_allclose(w.rear_edge_rad, theta, atol=1e-12)
    np.testing.assert_allclose(w.front_edge_rad, theta, atol=1e-12)
    np.testing.assert_allclose(w.margin_rad, 0.0, atol=1e-12)
    zero_line = np.arctan2(h, com[:, 0] - x_contact)
    np.testing.assert_allclose(w.extension_rad, theta - zero_line, atol=1e-12)
    assert w.extension_deg[0] == pytest.approx(45.0, abs=1e-9)
    # the CoP from eq. 4 with that torque is at the contact
    cop = center_of_pressure(com, reaction, t_eff, body_weight_n=mass * G)
    np.testing.assert_allclose(cop, x_contact, atol=1e-14)


def test_window_torque_shift_is_nan_at_tiny_normal_force():
    com = np.array([[0.03, 0.1], [0.03, 0.1]])
    reaction = np.array([[1.0, 1e-6], [1.0, 5.0]])
    w = stability_windows(com, reaction, 0.01, 0.0, 0.06, min_normal_force_n=1e-3)
    assert np.isnan(w.rear_edge_rad[0]) and np.isnan(w.margin_rad[0])
    assert np.isfinite(w.zero_torque_rear_edge_rad[0])
    assert np.all(np.isfinite([w.rear_edge_rad[1], w.margin_rad[1]]))


def test_input_errors_name_the_field():
    with pytest.raises(InputError) as err:
        center_of_pressure(np.zeros((3, 3)), np.zeros((3, 2)), 0.0, min_normal_force_n=1.0)
    assert err.value.field == "com_position_world"
    with pytest.raises(InputError) as err:
        stability_windows([[0.0, 0.1]], [[0.0, 1.0]], 0.0, 0.05, 0.0, min_normal_force_n=1.0)
    assert err.value.field == "rear_toe_x"
    with pytest.raises(InputError) as err:
        stability_windows([[0.0, -0.1]], [[0.0, 1.0]], 0.0, 0.0, 0.05, min_normal_force_n=1.0)
    assert err.value.field == "com_position_world"
    with pytest.raises(InputError) as err:
        net_ground_reaction(0.0, [0.0, 0.0])
    assert err.value.field == "mass_kg"


def test_ground_acceleration_angle_is_the_ground_force_direction_wherever_it_acts():
    """The ground run's angle column: atan2(F_y, F_x) of the ground's force wherever it
    exceeds the threshold, also where no toe is loaded (a penetrating toe's friction after
    the rear toe unloads); the windows' other fields only where a toe is loaded."""
    from avianid.jobs.ground import GroundOptions, ground_job, simulation_windows

    sim = ground_job(GroundOptions()).result.simulation
    w = simulation_windows(sim)
    f = sim.grf
    acting = np.hypot(f[:, 0], f[:, 1]) > sim.total_mass_kg * G * 1e-3
    unloaded = ~(sim.contact_force[:, :, 1] > 0).any(axis=1)
    assert np.sum(acting & unloaded) >= 5  # such samples exist in the bundled run
    np.testing.assert_allclose(w.acceleration_angle_rad[acting], np.arctan2(f[acting, 1], f[acting, 0]),
                               rtol=0, atol=1e-9)
    assert np.all(np.isnan(w.acceleration_angle_rad[~acting]))
    assert np.all(np.isnan(w.margin_rad[unloaded]))
