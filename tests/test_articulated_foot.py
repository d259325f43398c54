"""The articulated foot: the URDF variant, its passive joints in the
simulator, its statics, the stiff limit and energy conservation.

References: the rigid-foot model (the committed variant, run by the kinematic engine,
which shares no code with the dynamic path), moments of the computed contact forces about
the foot joints, and energies from Pinocchio (CRBA, potential energy).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, LEG_JOINTS, G
from avianid.dynamics import Actuation, PassiveJoint
from avianid.errors import InputError
from avianid.model import (
    ARTICULATED_FOOT_CONTACTS,
    FOOT_JOINTS,
    FRAME_MID_TOE,
    IP_JOINT_FRACTION,
    ModelVariant,
    load_bird,
    load_species,
    urdf_string,
)
from avianid.simulate import SimulationSettings, articulated_foot_joints, simulate
from avianid.studies.sweep import synthetic_motion

from .conftest import assert_output_series_close

THREE = ARTICULATED_FOOT_CONTACTS
TWO = (FRAME_REAR_TOE, FRAME_FRONT_TOE)
SETTINGS = SimulationSettings(integrator="adaptive", t_end_s=0.1)


@pytest.fixture(scope="module")
def rigid():
    return load_bird("guinea_fowl", "ground", wings=False)


@pytest.fixture(scope="module")
def articulated():
    return load_bird("guinea_fowl", "ground", wings=False, foot="articulated")


@pytest.fixture(scope="module")
def motion():
    return synthetic_motion("ground")


def _frame_positions(bird, names, q=None):
    m = bird.model
    d = m.createData()
    pin.framesForwardKinematics(m, d, pin.neutral(m) if q is None else q)
    return {n: d.oMf[m.getFrameId(n)].translation.copy() for n in names}


# ------------------------------------------------------------------ the model


@pytest.mark.parametrize("massive", [False, True])
def test_articulated_variant_is_the_rigid_foot_cut_into_three(massive):
    morph = load_species("guinea_fowl")
    rigid = load_bird(morph, "ground", massive_legs=massive)
    art = load_bird(morph, "ground", massive_legs=massive, foot="articulated")
    # same leg (q[3:7]), wings, then the foot joints; same total mass as the species
    assert art.joint_names[: len(rigid.joint_names)] == rigid.joint_names
    assert art.joint_names[len(rigid.joint_names) :] == FOOT_JOINTS
    assert art.total_mass_kg == pytest.approx(morph.mass_kg, rel=1e-12)

    # the three foot segments share the rigid foot's mass
    def mass_of(bird, joints):
        return sum(bird.model.inertias[bird.model.getJointId(j)].mass for j in joints)

    foot_rigid = rigid.model.inertias[1].mass
    foot_art = art.model.inertias[1].mass + mass_of(art, FOOT_JOINTS)
    assert foot_art == pytest.approx(foot_rigid, rel=1e-12, abs=1e-15)
    assert (foot_rigid > 0) == massive
    # flat (all joints zero): every rigid frame where it was, plus mid_toe under the joint
    names = (FRAME_REAR_TOE, FRAME_FRONT_TOE, "perch_contact", "body_cog")
    pr = _frame_positions(rigid, names)
    pa = _frame_positions(art, names + (FRAME_MID_TOE,))
    for n in names:
        np.testing.assert_allclose(pa[n], pr[n], atol=1e-15)
    np.testing.assert_allclose(pa[FRAME_MID_TOE], [IP_JOINT_FRACTION * morph.front_toe_x_m, 0, 0], atol=1e-15)
    # the passive joints carry the toes: bending toe_ip lifts the front toe about mid_toe
    q = pin.neutral(art.model)
    q[art.joint_q_index("toe_ip")] = 0.1
    q[art.joint_q_index("toe_hallux")] = 0.2
    p = _frame_positions(art, (FRAME_FRONT_TOE, FRAME_REAR_TOE, FRAME_MID_TOE), q)
    lever = morph.front_toe_x_m * (1 - IP_JOINT_FRACTION)
    np.testing.assert_allclose(
        p[FRAME_FRONT_TOE][:2], pa[FRAME_MID_TOE][:2] + lever * np.array([np.cos(0.1), np.sin(0.1)])
    )
    np.testing.assert_allclose(p[FRAME_REAR_TOE][:2], morph.rear_toe_x_m * np.array([np.cos(0.2), np.sin(0.2)]))


def test_foot_variant_is_named_and_checked():
    assert ModelVariant(foot="articulated").suffix == "_articulated_foot"
    assert ModelVariant().suffix == ""
    with pytest.raises(InputError) as err:
        ModelVariant(foot="webbed")
    assert err.value.field == "foot"
    xml = urdf_string(load_species("guinea_fowl"), ModelVariant(wings=False, foot="articulated"))
    assert 'name="toe_ip"' in xml and 'name="mid_toe"' in xml


def test_foot_joints_need_springs_or_motion(articulated, motion):
    with pytest.raises(InputError, match="toe_hallux"):
        simulate(articulated.model, motion, "firm", settings=SETTINGS, contact_frames=THREE)
    with pytest.raises(InputError, match="both in the motion and passive"):
        simulate(
            articulated.model,
            motion,
            "firm",
            settings=SETTINGS,
            contact_frames=THREE,
            passive_joints=articulated_foot_joints() + (PassiveJoint("hip", 1.0),),
        )


# ------------------------------------------------------------------ simulation


def test_foot_statics_balance_the_toe_moments(articulated, motion):
    """At the equilibrium start each massless toe segment is balanced: its spring torque
    -k q equals minus the moment of its contact forces about its joint (mid_toe sits on
    the interphalangeal joint, so only the front toe loads toe_ip)."""
    k = 4.0
    r = simulate(
        articulated.model,
        motion,
        "firm",
        settings=SimulationSettings(integrator="adaptive", t_end_s=0.002),
        contact_frames=THREE,
        passive_joints=articulated_foot_joints(k, 0.02),
    )
    q = r.q[0]
    m = articulated.model
    d = m.createData()
    pin.forwardKinematics(m, d, q)
    pos, f = r.contact_position[0], r.contact_force[0]

    def moment(name, joint):
        i = r.contact_names.index(name)
        arm = pos[i] - d.oMi[m.getJointId(joint)].translation[:2]
        return arm[0] * f[i, 1] - arm[1] * f[i, 0]

    q_ip, q_h = q[r.coordinate_names.index("toe_ip")], q[r.coordinate_names.index("toe_hallux")]
    assert abs(q_ip) > 1e-3 and abs(q_h) > 1e-4  # the foot really bends under the load
    weight = r.total_mass_kg * G
    L = r.toe_length_m
    assert k * q_ip == pytest.approx(moment(FRAME_FRONT_TOE, "toe_ip"), abs=1e-8 * weight * L)
    assert k * q_h == pytest.approx(moment(FRAME_REAR_TOE, "toe_hallux"), abs=1e-8 * weight * L)
    assert r.grf[0, 1] == pytest.approx(weight, rel=1e-9)
    assert r.summary.actuation == "kinematic" and r.passive_joints == FOOT_JOINTS
    assert r.summary.tracking_rms_deg == 0.0


def test_very_stiff_foot_reproduces_the_rigid_foot(rigid, articulated, motion):
    """Same two contacts, foot joints of 4e4 N m/rad: the take-off of the rigid model (run
    by the kinematic engine) within 0.005 % / 0.005 deg, the same events, the same GRF."""
    ref = simulate(rigid.model, motion, "firm", settings=SETTINGS)
    r = simulate(
        articulated.model,
        motion,
        "firm",
        settings=SETTINGS,
        contact_frames=TWO,
        passive_joints=articulated_foot_joints(4e4, 4.0),
    )
    a, b = r.summary, ref.summary
    assert abs(a.take_off_speed_m_s / b.take_off_speed_m_s - 1) < 5e-5
    assert abs(a.take_off_angle_deg - b.take_off_angle_deg) < 5e-3
    assert abs(a.take_off_time_s - b.take_off_time_s) < 2e-5
    assert [e.kind for e in r.events] == [e.kind for e in ref.events]
    assert np.max(np.abs(r.grf - ref.grf)) < 0.01 * np.max(np.abs(ref.grf))
    soft = simulate(
        articulated.model,
        motion,
        "firm",
        settings=SETTINGS,
        contact_frames=TWO,
        passive_joints=articulated_foot_joints(4.0, 0.02),
    )
    assert abs(soft.summary.take_off_speed_m_s / b.take_off_speed_m_s - 1) > 1e-3  # the foot matters


def test_very_stiff_foot_with_three_contacts_is_a_rigid_foot_with_three(rigid, articulated, motion):
    """The mid contact is not an articulation effect: a rigid foot given a mid_toe frame
    (added here to the rigid model, so the kinematic engine runs it) matches the stiff
    articulated foot from the same initial root state."""
    model = rigid.model.copy()
    x_mid = IP_JOINT_FRACTION * load_species("guinea_fowl").front_toe_x_m
    foot = model.frames[model.getFrameId("foot")]
    model.addFrame(
        pin.Frame(
            FRAME_MID_TOE,
            1,
            foot.parentFrame,
            pin.SE3(np.eye(3), np.array([x_mid, 0.0, 0.0])),
            pin.FrameType.OP_FRAME,
        )
    )
    start = simulate(
        articulated.model,
        motion,
        "firm",
        settings=SimulationSettings(integrator="adaptive", t_end_s=1e-3),
        contact_frames=THREE,
        passive_joints=articulated_foot_joints(4e4, 4.0),
    )
    init = np.r_[start.q[0, :3], 0.0, 0.0, 0.0]
    ref = simulate(model, motion, "firm", settings=SETTINGS, contact_frames=THREE, initial_state=init)
    force_error = []
    for k in (4e4, 4e5):
        r = simulate(
            articulated.model,
            motion,
            "firm",
            settings=SETTINGS,
            contact_frames=THREE,
            initial_state=init,
            passive_joints=articulated_foot_joints(k, 1e-4 * k),
        )
        a, b = r.summary, ref.summary
        assert abs(a.take_off_speed_m_s / b.take_off_speed_m_s - 1) < 1e-4
        assert abs(a.take_off_angle_deg - b.take_off_angle_deg) < 1e-2
        assert [(e.kind, e.contact) for e in r.events] == [(e.kind, e.contact) for e in ref.events]
        force_error.append(np.max(np.abs(r.contact_force - ref.contact_force)))
    # the per-contact forces converge at first order in 1 / k (a friction transient at the
    # mid-toe unloading dominates at 4e4 N m/rad)
    assert force_error[1] < 1e-3 * np.max(np.abs(ref.grf))
    assert force_error[0] / force_error[1] > 5.0


class _NoMotion:
    joint_names: tuple[str, ...] = ()
    t_start, t_end = 0.0, 0.1

    def evaluate(self, t):
        z = np.zeros((len(np.asarray(t)), 0))
        return z, z, z


def test_passive_springs_conserve_energy_without_actuation_or_contact(articulated):
    """Every joint passive, undamped, the bird in the air (no contact): kinetic (armature
    included) + gravitational + spring energy is constant to the integrator's accuracy;
    RK4's drift falls 16-fold per halving of the step (fourth order)."""
    names = articulated.joint_names
    rest = {"tmt": 1.8, "ankle": -1.5, "knee": 2.0, "hip": -1.9, "toe_hallux": 0.0, "toe_ip": 0.0}
    ks = {"tmt": 3.0, "ankle": 2.0, "knee": 2.0, "hip": 1.0, "toe_hallux": 0.5, "toe_ip": 0.5}
    springs = [PassiveJoint(n, ks[n], 0.0, rest[n]) for n in names]
    m = articulated.model
    s0 = np.zeros(2 * m.nv)
    s0[: m.nv] = articulated.configuration({n: rest[n] + 0.2 for n in names}, root=(0.0, 1.0, 0.2))
    s0[m.nv :] = [0.3, 0.5, 2.0, 3.0, -2.0, 4.0, 1.0, -5.0, 5.0]
    arm = 1e-4
    ref = m.copy()
    ref.gravity = pin.Motion(np.array([0.0, -G, 0.0]), np.zeros(3))
    ref.armature[3:] = arm
    data = ref.createData()

    def drift(settings):
        r = simulate(
            m,
            _NoMotion(),
            "firm",
            settings=settings,
            passive_joints=springs,
            initial_state=s0,
            contact_frames=THREE,
            actuation=Actuation.kinematic(armature_kg_m2=arm),
        )
        assert np.all(r.contact_position[:, :, 1] > 0.5) and not np.any(r.contact_force)
        E = []
        for q, v in zip(r.q, r.v, strict=True):
            M = pin.crba(ref, data, q)
            M = np.triu(M) + np.triu(M, 1).T
            spring = sum(0.5 * ks[n] * (q[3 + i] - rest[n]) ** 2 for i, n in enumerate(names))
            E.append(0.5 * v @ M @ v + pin.computePotentialEnergy(ref, data, q) + spring)
        E = np.array(E)
        assert np.ptp(r.q[:, 3:]) > 0.3  # the joints really swing
        return np.max(np.abs(E - E[0]))

    scale = 3.0  # J: the kinetic + spring energy exchanged
    # the implicit integrator at its default tolerances, and converging when they tighten
    assert drift(SimulationSettings(integrator="adaptive", output_step_s=1e-3)) < 1e-5 * scale
    assert drift(SimulationSettings(integrator="adaptive", rtol=1e-8, atol=1e-10,
                                    output_step_s=1e-3)) < 1e-8 * scale
    d1 = drift(SimulationSettings(integrator="rk4", dt_s=2e-4, output_step_s=1e-3))
    d2 = drift(SimulationSettings(integrator="rk4", dt_s=1e-4, output_step_s=1e-3))
    assert d2 < 1e-8 * scale
    assert 12.0 < d1 / d2 < 20.0


def test_experiment_foot_runs_use_three_contacts(articulated, motion):
    """The articulated foot in the dynamic modes too: elastic leg + springy foot runs, and
    the leg joints are the driven ones."""
    r = simulate(
        articulated.model,
        motion,
        "firm",
        settings=SimulationSettings(integrator="adaptive", t_end_s=0.02),
        contact_frames=THREE,
        passive_joints=articulated_foot_joints(),
        actuation=Actuation.elastic(1e3),
    )
    assert r.driven_joints == LEG_JOINTS and r.passive_joints == FOOT_JOINTS
    assert r.contact_names == THREE and r.tracking_error.shape == (len(r.t), 4)


def test_newton_on_the_free_states_equals_newton_on_the_whole_state(articulated, motion, monkeypatch):
    """The implicit run's Newton systems on the free coordinates' states alone (the
    prescribed leg's states left out: their rows and columns of the Jacobian are zero)
    against the same run on the whole state: the same evaluations and events, take-off
    within 1e-9, trajectories within 1e-8 of their range."""
    import importlib

    run_module = importlib.import_module("avianid.simulate.multibody_run")

    def go():
        return simulate(articulated.model, motion, "firm", settings=SETTINGS, contact_frames=THREE,
                        passive_joints=articulated_foot_joints())

    reduced = go()
    monkeypatch.setattr(run_module._MultibodyRun, "free_states", property(lambda self: None))
    whole = go()
    a, b = reduced.summary, whole.summary
    assert a.dynamics_evaluations == b.dynamics_evaluations
    assert [(e.kind, e.contact) for e in reduced.events] == [(e.kind, e.contact) for e in whole.events]
    assert abs(a.take_off_speed_m_s / b.take_off_speed_m_s - 1) < 1e-9
    assert abs(a.take_off_angle_deg - b.take_off_angle_deg) < 1e-9
    assert reduced.q.shape == whole.q.shape
    span = np.ptp(whole.q, axis=0) + 1e-12
    assert np.max(np.abs(reduced.q - whole.q) / span) < 1e-8


def test_output_samples_at_once_equal_the_per_sample_pass(articulated, motion, monkeypatch):
    """The output pass of the float path (torque laws and contact loads on all samples at
    once, one stacked solve, torques from the mass matrix) against one engine evaluation
    per sample: every series within 1e-11 of its largest magnitude, the summary within
    1e-12."""
    import importlib

    run_module = importlib.import_module("avianid.simulate.multibody_run")
    calls = []
    at_once = run_module._MultibodyRun._samples_at_once

    def counted(self, *args):
        calls.append(1)
        return at_once(self, *args)

    def go():
        return simulate(articulated.model, motion, "firm", settings=SETTINGS, contact_frames=THREE,
                        passive_joints=articulated_foot_joints())

    monkeypatch.setattr(run_module._MultibodyRun, "_samples_at_once", counted)
    fast = go()
    assert calls == [1]
    monkeypatch.setattr(run_module._MultibodyRun, "_samples_at_once", run_module._MultibodyRun._samples)
    slow = go()
    assert_output_series_close(fast, slow)
    assert fast.summary.take_off_speed_m_s == pytest.approx(slow.summary.take_off_speed_m_s, rel=1e-12)
    assert fast.summary.take_off_angle_deg == pytest.approx(slow.summary.take_off_angle_deg, abs=1e-10)
    assert [e.kind for e in fast.events] == [e.kind for e in slow.events]
