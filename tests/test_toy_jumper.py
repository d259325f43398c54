"""Tests of the toy tipping jumper (avianid.model.toy_jumper) and its simulation (fig. 6).

The analytic CoP (eq. 4) assumes the foot fixed on rigid ground; the simulation rests
the foot on springs, so the body's world motion differs from the prescribed one by the
spring deflections (the foot pitches by ~(delta_C - delta_A) / x_C as the load moves
forward).  The tipping time therefore agrees with eq. 4 only up to an error that shrinks
as the ground stiffens; the tests check it on very stiff ground (1e6 N/m: deflections of
~10 um, error well under 1 ms) and that the error on firm ground is larger.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from avianid.conventions import G
from avianid.dynamics import SpringDamperContact
from avianid.errors import InputError, UnknownNameError
from avianid.model import (
    TOY_JOINTS,
    ToyJumper,
    ToyJumperMotion,
    analytic_cop_x,
    analytic_tipping_time,
    figure_6_motion,
    toy_jumper_urdf,
    toy_jumper_urdf_string,
)
from avianid.simulate import SimulationSettings, simulate

JUMPER = ToyJumper()


def planar_model(xml: str) -> pin.Model:
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    model = pin.buildModelFromXML(xml, root)
    model.gravity = pin.Motion(np.array([0.0, -G, 0.0]), np.zeros(3))
    return model


@pytest.fixture(scope="module")
def model():
    return planar_model(toy_jumper_urdf_string(JUMPER))


def test_urdf_is_built_from_yourdfpy_objects_and_round_trips():
    urdf = toy_jumper_urdf(JUMPER)
    assert isinstance(urdf, yourdfpy.URDF)
    joints = {j.name: j.type for j in urdf.robot.joints}
    assert joints == {
        "rear_toe_joint": "fixed",
        "front_toe_joint": "fixed",
        "ankle": "revolute",
        "leg": "prismatic",
        "hip": "revolute",
    }
    again = yourdfpy.URDF.load(
        io.BytesIO(toy_jumper_urdf_string(JUMPER).encode()), build_scene_graph=False, load_meshes=False
    )
    assert {j.name: j.type for j in again.robot.joints} == joints
    assert {link.name for link in again.robot.links} == {link.name for link in urdf.robot.links}


def test_pinocchio_model_has_the_mass_and_frames(model):
    assert list(model.names)[2:] == list(TOY_JOINTS)
    assert pin.computeTotalMass(model) == pytest.approx(JUMPER.body_mass_kg)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    rear = data.oMf[model.getFrameId("rear_toe")].translation
    front = data.oMf[model.getFrameId("front_toe")].translation
    np.testing.assert_allclose(rear, (-0.05, 0, 0), atol=1e-15)
    np.testing.assert_allclose(front, (0.05, 0, 0), atol=1e-15)
    body = model.inertias[model.getJointId("hip")]
    assert body.inertia[2, 2] == pytest.approx(JUMPER.body_inertia_kg_m2)
    np.testing.assert_allclose(body.lever, 0.0)


def test_bad_parameters_are_rejected():
    with pytest.raises(InputError, match="body_mass_kg"):
        ToyJumper(body_mass_kg=0.0)
    with pytest.raises(InputError, match="ankle"):
        ToyJumper(foot_length_m=0.1, ankle_from_rear_toe_m=0.2)
    with pytest.raises(InputError, match="body_start_m"):
        ToyJumperMotion(body_start_m=(0.0, -0.1))
    with pytest.raises(UnknownNameError):
        figure_6_motion("d")


@pytest.mark.parametrize("case", ["a", "b", "c"])
def test_inverse_kinematics_puts_the_body_on_its_trajectory(model, case):
    """Pinocchio forward kinematics of the prescribed (q, v, a), root fixed, gives the
    body position, velocity, acceleration and pitch of the closed-form trajectory."""
    motion = figure_6_motion(case)
    t = np.array([0.0, 0.07, 0.21, 0.33])
    q, v, a = motion.evaluate(t)
    b, bd, bdd, psi, psid, _ = motion.body_relative(t)
    data = model.createData()
    fid = model.getFrameId("body")
    lwa = pin.LOCAL_WORLD_ALIGNED
    for k in range(len(t)):
        qf, vf, af = (np.concatenate([np.zeros(3), x[k]]) for x in (q, v, a))
        pin.forwardKinematics(model, data, qf, vf, af)
        pin.updateFramePlacements(model, data)
        M = data.oMf[fid]
        np.testing.assert_allclose(M.translation[:2], b[k], atol=1e-12)
        assert math.atan2(M.rotation[1, 0], M.rotation[0, 0]) == pytest.approx(psi[k], abs=1e-12)
        vel = pin.getFrameVelocity(model, data, fid, lwa)
        np.testing.assert_allclose(vel.linear[:2], bd[k], atol=1e-12)
        assert vel.angular[2] == pytest.approx(psid[k], abs=1e-12)
        acc = pin.getFrameClassicalAcceleration(model, data, fid, lwa)
        np.testing.assert_allclose(acc.linear[:2], bdd[k], atol=1e-9)


def test_analytic_cop_is_the_rnea_wrench_of_the_fixed_foot(model):
    """Eq. 4 equals x_P = M_z / F_y of the ground wrench that RNEA needs to hold the foot
    still (root fixed at the origin, zero root acceleration)."""
    data = model.createData()
    for case in "abc":
        motion = figure_6_motion(case)
        t = np.linspace(0.0, 0.3, 7)
        q, v, a = motion.evaluate(t)
        for k in range(len(t)):
            qf, vf, af = (np.concatenate([np.zeros(3), x[k]]) for x in (q, v, a))
            tau = pin.rnea(model, data, qf, vf, af)
            assert tau[2] / tau[1] == pytest.approx(analytic_cop_x(JUMPER, motion, t[k : k + 1])[0], abs=1e-12)
    # and the horizontal case in closed form: x_P = x_B - y_B a / g
    motion = figure_6_motion("a")
    b = motion.body_relative(np.array([0.1]))[0][0]
    assert analytic_cop_x(JUMPER, motion, np.array([0.1]))[0] == pytest.approx(b[0] - b[1] * 3.0 / G)


@pytest.fixture(scope="module")
def tipping_runs(model):
    runs = {}
    st = SimulationSettings(integrator="adaptive", output_step_s=5e-4)
    for case in "abc":
        motion = figure_6_motion(case, t_end=0.42)
        runs[case] = (motion, simulate(model, motion, SpringDamperContact(1e6), settings=st))
    motion = figure_6_motion("a", t_end=0.3)
    runs["a_firm"] = (motion, simulate(model, motion, "firm", settings=st))
    return runs


@pytest.mark.parametrize("case", ["a", "b", "c"])
def test_it_tips_when_the_cop_passes_the_front_toe(tipping_runs, case):
    motion, r = tipping_runs[case]
    t_tip = analytic_tipping_time(JUMPER, motion)
    s = r.summary
    assert t_tip is not None and s.tipping_time_s is not None
    # no rear-toe lift before: the first one is the tip
    assert s.rear_toe_off_time_s == s.tipping_time_s
    assert abs(s.tipping_time_s - t_tip) < 5e-4
    # the simulated CoP (from the contact forces) reaches the front toe just then
    before = r.t < s.tipping_time_s
    x_front = r.contact_position[before, 1, 0][-1]
    assert r.cop_x[before][-1] == pytest.approx(x_front, abs=1e-3)
    assert np.all(r.cop_x[before] < x_front + 1e-9)
    # and then the foot rotates nose-down about the front toe, rear toe in the air
    after = r.t > s.tipping_time_s + 0.05
    assert np.all(r.contact_force[after, 0, 1] == 0.0)
    assert np.all(r.contact_force[after, 1, 1] > 0.0)
    assert np.degrees(r.foot_pitch[-1]) < -0.5
    assert np.all(np.diff(r.foot_pitch[after]) < 0)


def test_stiffer_ground_brings_the_tip_closer_to_eq_4(tipping_runs):
    motion, stiff = tipping_runs["a"]
    _, firm = tipping_runs["a_firm"]
    t_tip = analytic_tipping_time(JUMPER, motion)
    err_stiff = abs(stiff.summary.tipping_time_s - t_tip)
    err_firm = abs(firm.summary.tipping_time_s - t_tip)
    assert err_stiff < err_firm < 5e-3


def test_nose_up_torque_tips_earlier(tipping_runs):
    """Section 2.3: the third term of eq. 4 moves the CoP forward (fig. 6c vs 6b)."""
    assert tipping_runs["c"][1].summary.tipping_time_s < tipping_runs["b"][1].summary.tipping_time_s


def test_no_tip_while_the_cop_stays_on_the_foot(model):
    """At 60 deg the CoP stays behind the front toe for 0.3 s although the CoM passes
    ahead of it: no tipping, both toes loaded throughout, the foot stays level."""
    motion = ToyJumperMotion(direction_rad=math.radians(60.0), t_end=0.3)
    t = np.linspace(0.0, 0.3, 301)
    x_p = analytic_cop_x(JUMPER, motion, t)
    assert np.max(x_p) < JUMPER.front_toe_x_m - 0.01
    assert analytic_tipping_time(JUMPER, motion) is None
    r = simulate(model, motion, "firm", settings=SimulationSettings(integrator="adaptive"))
    assert r.summary.tipping_time_s is None and r.summary.rear_toe_off_time_s is None
    assert not any(e.kind in ("toe_off", "tipping", "rear_toe_off") for e in r.events)
    assert np.all(r.contact_force[:, :, 1] > 0)
    assert np.max(np.abs(np.degrees(r.foot_pitch))) < 0.5
    assert r.com_position[-1, 0] > r.contact_position[-1, 1, 0]  # CoM ahead of the front toe
    # the simulated CoP follows eq. 4 once the start-up rocking on the springs (the step in
    # acceleration at t = 0) has died out; the remaining ~1 mm is the foot's pitch on firm
    # springs (~0.1 deg) tilting the prescribed motion
    late = r.t > 0.1
    np.testing.assert_allclose(r.cop_x[late], analytic_cop_x(JUMPER, motion, r.t[late]), atol=2e-3)
