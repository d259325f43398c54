"""Tests of the hybrid forward dynamics on compliant ground (avianid.simulate).

Models are inline URDFs with a planar root built here (the model layer is not used, so
these tests exercise the engine on models that are not birds).  Gravity is set to -y on
the Pinocchio models only for the independent checks (RNEA, energies); the engine uses
conventions.G itself.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import G
from avianid.dynamics import SpringDamperContact
from avianid.errors import InputError, SimulationError, UnknownNameError
from avianid.model import ToyJumper, toy_jumper_urdf_string
from avianid.simulate import SimulationSettings, simulate
from avianid.simulate.centroidal import (
    _Engine,
    _make_dynamics,
    root_acceleration_partitioned,
    static_equilibrium,
)
from avianid.simulate.tables import _Table


def planar_model(xml: str) -> pin.Model:
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    model = pin.buildModelFromXML(xml, root)
    model.gravity = pin.Motion(np.array([0.0, -G, 0.0]), np.zeros(3))
    return model


def _inertial(mass, xyz="0 0 0", i=(1e-4, 1e-4, 1e-4)):
    return (
        f'<inertial><origin xyz="{xyz}"/><mass value="{mass}"/><inertia ixx="{i[0]}" '
        f'iyy="{i[1]}" izz="{i[2]}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def _joint(name, parent, child, xyz="0 0 0", axis="0 0 1", kind="revolute"):
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>'
        '<limit effort="1" velocity="1" lower="-6" upper="6"/></joint>'
    )


def _toes(parent, xa=-0.03, xc=0.06):
    return (
        '<link name="rear_toe"/><link name="front_toe"/>'
        + _joint("rear_toe_joint", parent, "rear_toe", f"{xa} 0 0", kind="fixed")
        + _joint("front_toe_joint", parent, "front_toe", f"{xc} 0 0", kind="fixed")
    )


BLOCK_XML = (
    '<robot name="block"><link name="foot">'
    + _inertial(1.0, "0 0.03 0", (2e-3,) * 3)
    + "</link>"
    + _toes("foot", -0.05, 0.05)
    + "</robot>"
)


def leg_xml(toes_on_digits: bool = False, wing: bool = False) -> str:
    """Foot + shank + thigh + body (a 3-joint planar leg); optional wing-like link moving
    out of the plane, optional toes on a child link of the foot."""
    parts = ['<robot name="leg"><link name="foot">' + _inertial(0.05, "0.01 0 0") + "</link>"]
    if toes_on_digits:
        parts += [
            '<link name="digits">' + _inertial(0.01, "0.01 0 0") + "</link>",
            _joint("toe_joint", "foot", "digits"),
            _toes("digits"),
        ]
    else:
        parts.append(_toes("foot"))
    parts += [
        '<link name="shank">' + _inertial(0.1, "0.05 0 0") + "</link>",
        _joint("tmt", "foot", "shank"),
        '<link name="thigh">' + _inertial(0.1, "0.05 0 0") + "</link>",
        _joint("knee", "shank", "thigh", "0.1 0 0"),
        '<link name="body">' + _inertial(1.0, "0.02 0.01 0", (1e-3, 2e-3, 3e-3)) + "</link>",
        _joint("hip", "thigh", "body", "0.1 0 0"),
    ]
    if wing:
        parts += [
            '<link name="wing">' + _inertial(0.05, "0.01 0 0.08", (2e-4, 1e-4, 2e-4)) + "</link>",
            _joint("shoulder", "body", "wing", "0.03 0.02 0.02", "1 0 0"),
        ]
    parts.append("</robot>")
    return "".join(parts)


class Locked:
    """Joints held at constant angles."""

    def __init__(self, names, q, t_end=0.2):
        self.joint_names = tuple(names)
        self.q = np.asarray(q, dtype=float)
        self.t_start, self.t_end = 0.0, t_end

    def evaluate(self, t):
        n = len(np.asarray(t))
        z = np.zeros((n, len(self.q)))
        return self.q + z, z, z.copy()


class Smooth:
    """Quintic smooth-step from qa to qb over [0, T] (zero rate and acceleration at both
    ends), then held."""

    def __init__(self, names, qa, qb, T, t_end):
        self.joint_names = tuple(names)
        self.qa, self.qb, self.T = np.asarray(qa, float), np.asarray(qb, float), T
        self.t_start, self.t_end = 0.0, t_end

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        u = np.clip(t / self.T, 0.0, 1.0)[:, None]
        s = 10 * u**3 - 15 * u**4 + 6 * u**5
        sd = (30 * u**2 - 60 * u**3 + 30 * u**4) / self.T
        sdd = (60 * u - 180 * u**2 + 120 * u**3) / self.T**2
        d = self.qb - self.qa
        return self.qa + s * d, sd * d, sdd * d


LEG = ("tmt", "knee", "hip")
CROUCH = (0.785, 1.571, -2.356)
EXTENDED = (1.222, 0.1745, -1.396)


def jump_motion(t_end=0.15):
    """Crouch to extension in 0.15 s: the leg decelerates faster than g near the end,
    so the model leaves the ground before the run ends."""
    return Smooth(LEG, CROUCH, EXTENDED, 0.15, t_end)


@pytest.fixture(scope="module")
def leg_model():
    return planar_model(leg_xml())


@pytest.fixture(scope="module")
def block_model():
    return planar_model(BLOCK_XML)


# ------------------------------------------------------------------ the dynamics kernel


@pytest.mark.parametrize("wing", [False, True])
def test_centroidal_kernel_matches_the_partitioned_mass_matrix(wing):
    """The engine's whole-body form equals M_rr a_r = Q - (b_r + M_rj a_j) from RNEA+CRBA,
    also with a joint moving out of the plane (only z-components may enter)."""
    model = planar_model(leg_xml(wing=wing))
    data = model.createData()
    names = LEG + (("shoulder",) if wing else ())
    rng = np.random.default_rng(3)

    class Frozen:  # one random joint state, returned for every time
        joint_names = names
        t_start, t_end = 0.0, 1.0

        def __init__(self):
            self.q, self.v, self.a = (rng.normal(size=len(names)) for _ in range(3))

        def evaluate(self, t):
            n = len(t)
            return (np.tile(self.q, (n, 1)), np.tile(self.v, (n, 1)), np.tile(self.a, (n, 1)))

    for _ in range(5):
        motion = Frozen()
        engine = _Engine(model, motion, ("rear_toe", "front_toe"), "body")
        pre = engine.prescribed(np.array([0.3]))
        # zero-stiffness "ground": use a law whose force is a fixed, known wrench instead
        F = rng.normal(size=(2, 2)) * 5.0

        class Fixed:  # hands out the two forces of F in turn, whatever the motion
            def __init__(self, F):
                self.F = F
                self.i = 0

            def forces(self, d, dd, vt):
                f = self.F[self.i % 2]
                self.i += 1
                return f[0], f[1]

        law = Fixed(F)
        dyn = _make_dynamics(engine.mass, law.forces)
        s = rng.normal(size=6)
        aux = []
        acc = dyn(*s, tuple(pre.p[0]), engine.geo_const, aux)
        q = np.concatenate([s[:3], motion.q])
        v = np.concatenate([s[3:], motion.v])
        # generalised root force of the two world forces at the contact points
        Q = np.zeros(3)
        for px, py, _, ft, fn in aux:
            Q += (ft, fn, (px - s[0]) * fn - (py - s[1]) * ft)
        ref = root_acceleration_partitioned(model, data, q, v, motion.a, Q)
        np.testing.assert_allclose(acc[3:], ref, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(acc[:3], s[3:])


def test_moving_contact_points_match_finite_differences():
    """Toes on a child link of the foot: their root-frame positions and velocities come
    from Pinocchio frame kinematics; the velocities are the positions' time derivative."""
    model = planar_model(leg_xml(toes_on_digits=True))

    class Swing:
        joint_names = ("toe_joint",) + LEG
        t_start, t_end = 0.0, 0.1

        def evaluate(self, t):
            t = np.asarray(t)[:, None]
            w = 20.0
            q = np.concatenate([0.3 * np.sin(w * t), np.tile(CROUCH, (len(t), 1))], 1)
            v = np.concatenate([0.3 * w * np.cos(w * t), np.zeros((len(t), 3))], 1)
            a = np.concatenate([-0.3 * w * w * np.sin(w * t), np.zeros((len(t), 3))], 1)
            return q, v, a

    eng = _Engine(model, Swing(), ("rear_toe", "front_toe"), "body")
    assert eng.geo_const is None  # the generic path
    h = 1e-6
    pre = eng.prescribed(np.array([0.02, 0.02 + h, 0.02 - h, 0.0]))
    fd = (pre.geo[1, :, :2] - pre.geo[2, :, :2]) / (2 * h)
    np.testing.assert_allclose(pre.geo[0, :, 2:], fd, rtol=1e-6, atol=1e-9)
    # at t = 0 the joint is at 0: the toes sit where the URDF puts them on the digits
    np.testing.assert_allclose(pre.geo[3, :, :2], [[-0.03, 0.0], [0.06, 0.0]], atol=1e-15)
    # and the table interpolates them
    table = _Table(eng, 0.0, 0.1, 2e-4)
    t = np.linspace(0.001, 0.099, 37)
    _, geo = table(t)
    np.testing.assert_allclose(geo, eng.prescribed(t).geo, rtol=1e-6, atol=1e-9)


def test_locked_joint_on_the_contact_link_gives_the_same_run():
    """End-to-end: the generic (moving-frame) path with the joint locked at 0 reproduces
    the fast path on a model whose foot carries the digits' mass rigidly."""
    fast = planar_model(
        leg_xml(toes_on_digits=True).replace(
            _joint("toe_joint", "foot", "digits"), _joint("toe_joint", "foot", "digits", kind="fixed")
        )
    )
    generic = planar_model(leg_xml(toes_on_digits=True))
    st = SimulationSettings(integrator="adaptive", output_step_s=1e-3, t_end_s=0.05)
    law = SpringDamperContact(4e4)
    init = np.array([0.0, 0.004, 0.02, 0.05, -0.1, 0.3])
    r_fast = simulate(fast, Locked(LEG, CROUCH), law, settings=st, initial_state=init)
    r_gen = simulate(
        generic, Locked(("toe_joint",) + LEG, (0.0,) + CROUCH), law, settings=st, initial_state=init
    )
    np.testing.assert_allclose(r_gen.q[:, :3], r_fast.q[:, :3], atol=1e-9)
    np.testing.assert_allclose(r_gen.grf, r_fast.grf, atol=1e-6)


def test_hermite_table_reproduces_the_exact_prescribed_quantities(leg_model):
    """The adaptive integrator's interpolated whole-body quantities agree with direct
    Pinocchio evaluation far below the integration tolerances."""
    motion = jump_motion()
    eng = _Engine(leg_model, motion, ("rear_toe", "front_toe"), "body")
    table = _Table(eng, 0.0, 0.15, 2e-4)
    t = np.random.default_rng(5).uniform(0.0, 0.15, 200)
    exact = eng.prescribed(t, body=True)
    p, geo = table(t)
    assert geo is None
    scale = np.max(np.abs(exact.p), axis=0)
    np.testing.assert_allclose(p, exact.p, atol=1e-7 * scale.max(), rtol=1e-6)
    for j in range(10):
        assert np.max(np.abs(p[:, j] - exact.p[:, j])) <= 1e-6 * scale[j] + 1e-12
    np.testing.assert_allclose(table.body_pitch(t), exact.body, rtol=1e-6, atol=1e-8)


# ------------------------------------------------------------------ statics and energy


def test_rigid_block_settles_at_mg_over_2k_per_toe(block_model):
    k = 4e4
    motion = Locked((), (), t_end=0.25)
    init = np.array([0.0, 0.002, 0.03, 0.02, 0.0, 0.5])  # above the ground, tilted, moving
    for integrator in ("adaptive", "rk4"):
        st = SimulationSettings(integrator=integrator, dt_s=2e-5, output_step_s=1e-3)
        r = simulate(block_model, motion, k, settings=st, initial_state=init, body_frame=None)
        delta = -r.contact_position[-1, :, 1]
        np.testing.assert_allclose(delta, 1.0 * G / (2 * k), rtol=1e-6)
        np.testing.assert_allclose(r.contact_force[-1, :, 1], 0.5 * G, rtol=1e-6)
        assert np.max(np.abs(r.v[-1])) < 1e-6
        assert any(e.kind == "touch_down" for e in r.events)


class HertzContact:
    """A different law dropped in through the ContactLaw interface: Hertzian normal force
    f_n = k delta^1.5 (1 + d delta_dot) (Hunt-Crossley), viscous friction."""

    def __init__(self, k=2e6, d=50.0, ct=1e3):
        self.k, self.d, self.ct = k, d, ct

    def resolved(self, total_mass_kg, n_contacts):
        return self

    def forces(self, penetration, penetration_rate, tangential_velocity):
        inside = penetration > 0.0
        delta = penetration * inside
        f_n = self.k * delta**1.5 * (1.0 + self.d * penetration_rate)
        f_n = f_n * (f_n > 0.0)
        return -self.ct * tangential_velocity * inside, f_n

    def static_penetration(self, normal_force_n):
        return (normal_force_n / self.k) ** (2.0 / 3.0)

    def elastic_energy(self, penetration):
        delta = penetration * (penetration > 0.0)
        return 0.4 * self.k * delta**2.5


def test_another_contact_law_drops_in(block_model):
    """The engine only uses the ContactLaw methods: a Hertzian law settles the block at
    delta = (m g / (2 k))^(2/3), from a drop and from its own static equilibrium."""
    law = HertzContact()
    expected = (1.0 * G / (2 * law.k)) ** (2.0 / 3.0)
    st = SimulationSettings(integrator="adaptive", output_step_s=1e-3)
    r = simulate(
        block_model,
        Locked((), (), t_end=0.3),
        law,
        settings=st,
        body_frame=None,
        initial_state=np.array([0.0, 0.003, 0.0, 0.0, 0.0, 0.0]),
    )
    np.testing.assert_allclose(-r.contact_position[-1, :, 1], expected, rtol=1e-5)
    r = simulate(block_model, Locked((), (), t_end=0.02), law, settings=st, body_frame=None)
    np.testing.assert_allclose(-r.contact_position[:, :, 1], expected, rtol=1e-9)


def test_motion_joints_are_matched_by_name(leg_model):
    """Column order and extra joints of the motion do not matter; the model's joints are
    looked up by name."""
    st = SimulationSettings(integrator="adaptive", output_step_s=1e-3)
    ref = simulate(leg_model, jump_motion(0.1), "firm", settings=st)

    class Shuffled:
        joint_names = ("left_wrist_twist", "hip", "tmt", "knee")
        t_start, t_end = 0.0, 0.1

        def evaluate(self, t):
            q, v, a = jump_motion(0.1).evaluate(t)
            order = [2, 0, 1]
            pad = np.full((len(t), 1), 7.0)
            return tuple(np.concatenate([pad, x[:, order]], 1) for x in (q, v, a))

    r = simulate(leg_model, Shuffled(), "firm", settings=st)
    np.testing.assert_array_equal(r.q, ref.q)
    assert r.coordinate_names == ("root_x", "root_y", "root_pitch", "tmt", "knee", "hip")


def test_equilibrium_start_is_at_rest_with_lever_rule_forces(leg_model):
    """No start-up bounce: from the computed equilibrium the locked model stays put, and
    the toe forces split the weight by the lever rule about the CoM."""
    motion = Locked(LEG, (1.05, 1.05, -2.1), t_end=0.05)
    r = simulate(leg_model, motion, "firm", settings=SimulationSettings(integrator="rk4", dt_s=2e-5))
    assert np.max(np.abs(r.root_acceleration)) < 1e-8
    assert np.max(np.abs(r.v[:, :3])) < 1e-10
    m = r.total_mass_kg
    xa, xc = r.contact_position[0, :, 0]
    xg = r.com_position[0, 0]
    np.testing.assert_allclose(r.contact_force[0, 1, 1], m * G * (xg - xa) / (xc - xa), rtol=1e-9)
    np.testing.assert_allclose(r.grf[0], (0.0, m * G), atol=1e-9)
    np.testing.assert_allclose(r.cop_x[0], xg, atol=1e-9)
    root = static_equilibrium(leg_model, motion, "firm")
    np.testing.assert_allclose(r.q[0, :3], root, atol=1e-15)


def test_centre_of_mass_outside_the_foot_has_no_equilibrium(leg_model):
    with pytest.raises(InputError, match="not above the foot"):
        simulate(leg_model, Locked(LEG, (1.2, -1.9, 0.3)), "firm")


@pytest.mark.parametrize("integrator", ["adaptive", "rk4"])
def test_locked_body_dropped_on_the_springs_never_gains_energy(leg_model, integrator):
    """Kinetic + potential + spring energy (Pinocchio's energies, independent of the
    engine's equations) is non-increasing to integration accuracy."""
    motion = Locked(LEG, (1.05, 1.05, -2.1), t_end=0.25)
    # lightly damped, so that it bounces and an integration error would show
    law = SpringDamperContact(4e4, damping_n_s_per_m=5.0)
    init = np.array([0.0, 0.01, 0.03, 0.3, 0.0, -0.5])
    st = SimulationSettings(integrator=integrator, dt_s=1e-5, output_step_s=2e-4)
    r = simulate(leg_model, motion, law, settings=st, initial_state=init)
    data = leg_model.createData()
    E = []
    for q, v, y in zip(r.q, r.v, r.contact_position[:, :, 1], strict=True):
        ke = pin.computeKineticEnergy(leg_model, data, q, v)
        pe = pin.computePotentialEnergy(leg_model, data, q)
        E.append(ke + pe + float(np.sum(law.elastic_energy(-y))))
    E = np.array(E)
    scale = r.total_mass_kg * G * r.toe_length_m
    assert np.max(np.diff(E)) < 1e-6 * scale
    assert E[-1] < E[0] - 0.01 * scale  # friction and damping really dissipated something
    assert sum(e.kind == "touch_down" for e in r.events) >= 3
    assert r.summary.stutter


# ------------------------------------------------------------------ inverse dynamics


def test_rnea_of_the_simulated_motion_reproduces_the_contact_wrench(leg_model):
    """Round trip: feed the simulated (q, v, a) to pin.rnea; its root rows are the
    generalised ground force of the simulated contact forces (double support)."""
    motion = Smooth(LEG, CROUCH, (0.9, 1.3, -2.2), 0.1, 0.1)
    r = simulate(
        leg_model, motion, "firm", settings=SimulationSettings(integrator="rk4", dt_s=1e-5, output_step_s=1e-3)
    )
    data = leg_model.createData()
    _, _, aj = motion.evaluate(r.t)
    both = np.all(r.contact_force[:, :, 1] > 0, axis=1)
    assert both.sum() > 50
    for k in np.nonzero(both)[0]:
        a = np.concatenate([r.root_acceleration[k], aj[k]])
        tau = pin.rnea(leg_model, data, r.q[k], r.v[k], a)
        arm = r.contact_position[k] - r.q[k, :2]
        f = r.contact_force[k]
        wrench = (f[:, 0].sum(), f[:, 1].sum(), np.sum(arm[:, 0] * f[:, 1] - arm[:, 1] * f[:, 0]))
        np.testing.assert_allclose(tau[:3], wrench, rtol=1e-7, atol=1e-7)
        # and the net GRF is the centroidal momentum rate minus gravity: m (a_G - g)
        np.testing.assert_allclose(r.grf[k], r.total_mass_kg * (r.com_acceleration[k] + (0.0, G)), rtol=1e-9)


# ------------------------------------------------------------------ jumps and accuracy


@pytest.fixture(scope="module")
def jump_runs(leg_model):
    motion = jump_motion()
    out = 5e-4
    runs = {
        "rk4_2e-5": simulate(
            leg_model,
            motion,
            "firm",
            settings=SimulationSettings(integrator="rk4", dt_s=2e-5, output_step_s=out),
        ),
        "rk4_1e-5": simulate(
            leg_model,
            motion,
            "firm",
            settings=SimulationSettings(integrator="rk4", dt_s=1e-5, output_step_s=out),
        ),
        "adaptive": simulate(
            leg_model, motion, "firm", settings=SimulationSettings(integrator="adaptive", output_step_s=out)
        ),
    }
    return runs


def test_jump_takes_off_and_reports_a_complete_summary(jump_runs):
    r = jump_runs["rk4_1e-5"]
    s = r.summary
    assert s.took_off and 0.05 < s.take_off_time_s < 0.15
    assert r.events[-1].kind == "take_off"
    # once the toes are out of the ground the CoM is ballistic: acceleration exactly -g
    after = r.t > s.take_off_time_s
    assert np.all(r.contact_force[after, :, 1] == 0.0)
    assert np.all(np.isnan(r.cop_x[after]))
    out = after & np.all(r.contact_position[:, :, 1] > 0.0, axis=1)
    assert out.sum() > 0.5 * after.sum()
    np.testing.assert_allclose(r.com_acceleration[out], np.tile((0.0, -G), (out.sum(), 1)), atol=1e-9)
    # take-off speed / angle are those of the CoM velocity at that instant
    v = [np.interp(s.take_off_time_s, r.t, r.com_velocity[:, j]) for j in (0, 1)]
    assert s.take_off_speed_m_s == pytest.approx(np.hypot(*v), rel=1e-3)
    assert s.take_off_angle_deg == pytest.approx(math.degrees(math.atan2(v[1], v[0])), abs=0.1)
    d = s.to_dict()
    json.dumps(d)
    for key in (
        "take_off_time_s",
        "take_off_speed_m_s",
        "take_off_angle_deg",
        "body_pitch_at_take_off_deg",
        "pitch_rate_at_take_off_deg_s",
        "rear_toe_off_time_s",
        "stutter",
        "stutter_times_s",
        "tipping_time_s",
        "peak_vertical_force_over_weight",
        "max_slip_over_toe_length",
        "dynamics_evaluations",
        "wall_time_s",
    ):
        assert key in d
    assert s.peak_vertical_force_over_weight >= np.max(r.grf[:, 1]) / (r.total_mass_kg * G)
    # slip, recomputed from the contact positions: under 1 % of the toe length (paper)
    assert 0 < s.max_slip_over_toe_length < 0.01
    # the "toe length" it is over: the rear-to-front toe distance at the start
    p0 = r.contact_position[0]
    assert s.toe_span_m == pytest.approx(float(np.linalg.norm(p0[1] - p0[0])), rel=1e-9)
    assert d["toe_span_m"] == s.toe_span_m


def test_halving_the_step_changes_take_off_and_grf_little(jump_runs):
    a, b = jump_runs["rk4_2e-5"].summary, jump_runs["rk4_1e-5"].summary
    assert abs(a.take_off_speed_m_s / b.take_off_speed_m_s - 1) < 0.01
    assert abs(a.take_off_angle_deg - b.take_off_angle_deg) < 0.01 * abs(b.take_off_angle_deg)
    ga, gb = jump_runs["rk4_2e-5"].grf, jump_runs["rk4_1e-5"].grf
    assert ga.shape == gb.shape
    assert np.max(np.abs(ga - gb)) < 0.005 * np.max(np.abs(gb))


def test_adaptive_integrator_matches_rk4(jump_runs):
    ref, fast = jump_runs["rk4_1e-5"], jump_runs["adaptive"]
    a, b = fast.summary, ref.summary
    assert abs(a.take_off_speed_m_s / b.take_off_speed_m_s - 1) < 1e-3
    assert abs(a.take_off_angle_deg - b.take_off_angle_deg) < 0.1
    assert abs(a.take_off_time_s - b.take_off_time_s) < 2e-5
    assert np.max(np.abs(fast.grf - ref.grf)) < 0.005 * np.max(np.abs(ref.grf))
    assert a.dynamics_evaluations < b.dynamics_evaluations / 10


def test_toe_off_of_a_vertical_jumper_happens_when_the_leg_decelerates_at_g():
    """Eq. 2 (massless leg and foot): contact is lost when the body's acceleration
    relative to the foot falls to -g; regaining contact afterwards is a stutter."""
    jumper = ToyJumper(body_mass_kg=1.0, body_inertia_kg_m2=5e-3)
    model = planar_model(toy_jumper_urdf_string(jumper))
    w, A, L0, v0 = 2 * math.pi / 0.1, 14.0, 0.15, 0.1

    class Pump:  # vertical leg, length L0 + v0 t + A/w^2 (1 - cos w t)
        joint_names = ("ankle", "leg", "hip")
        t_start, t_end = 0.0, 0.14

        def evaluate(self, t):
            t = np.asarray(t, dtype=float)
            n = len(t)
            L = L0 + v0 * t + A / w**2 * (1 - np.cos(w * t))
            Ld = v0 + A / w * np.sin(w * t)
            Ldd = A * np.cos(w * t)
            q = np.stack([np.full(n, math.pi / 2), L, np.full(n, -math.pi / 2)], 1)
            z = np.zeros(n)
            return q, np.stack([z, Ld, z], 1), np.stack([z, Ldd, z], 1)

    t_g = math.acos(-G / A) / w  # first time L'' = -g
    law = SpringDamperContact(1e6)  # stiff ground, so the foot barely moves
    r = simulate(model, Pump(), law, settings=SimulationSettings(integrator="adaptive"), body_frame="body")
    lift = [e.time_s for e in r.events if e.kind == "lift_off"]
    assert lift, "the jumper never left the ground"
    assert lift[0] == pytest.approx(t_g, abs=5e-4)
    assert r.summary.stutter and r.summary.stutter_times_s[0] == lift[0]
    touch = [e.time_s for e in r.events if e.kind == "touch_down"]
    assert touch and touch[0] > lift[0]


# ------------------------------------------------------------------ failure is loud


def test_divergence_names_the_time_and_a_fix(block_model):
    st = SimulationSettings(integrator="rk4", dt_s=2e-3)
    with pytest.raises(SimulationError) as err:
        simulate(
            block_model,
            Locked((), (), t_end=0.2),
            1e8,
            settings=st,
            body_frame=None,
            initial_state=np.array([0.0, -0.001, 0.0, 0.0, 0.0, 0.0]),
        )
    assert err.value.time is not None and 0.0 <= err.value.time <= 0.2
    assert "smaller step" in str(err.value)


def test_ground_too_soft_for_the_body_is_an_error(block_model):
    with pytest.raises(SimulationError, match="stiffer contact") as err:
        simulate(
            block_model,
            Locked((), (), t_end=1.0),
            20.0,
            settings=SimulationSettings(integrator="adaptive"),
            initial_state=np.zeros(6),
            body_frame=None,
        )
    assert err.value.time > 0


def test_inputs_are_checked_where_they_enter(leg_model, block_model):
    with pytest.raises(InputError, match="hip"):
        simulate(leg_model, Locked(("tmt", "knee"), (1.0, 1.0)), "firm")
    with pytest.raises(UnknownNameError, match="heel"):
        simulate(leg_model, Locked(LEG, CROUCH), "firm", contact_frames=("heel", "front_toe"))
    with pytest.raises(UnknownNameError, match="wing_root"):
        simulate(leg_model, Locked(LEG, CROUCH), "firm", body_frame="wing_root")
    with pytest.raises(UnknownNameError):
        simulate(leg_model, Locked(LEG, CROUCH), "squishy")
    with pytest.raises(UnknownNameError):
        SimulationSettings(integrator="euler")
    with pytest.raises(InputError, match="dt_s"):
        SimulationSettings(dt_s=0.0)
    with pytest.raises(InputError, match="t_end_s"):
        simulate(
            block_model,
            Locked((), (), t_end=0.1),
            "firm",
            body_frame=None,
            settings=SimulationSettings(t_end_s=0.5),
        )
    free = pin.buildModelFromXML(BLOCK_XML, pin.JointModelFreeFlyer())
    with pytest.raises(InputError, match="planar root"):
        simulate(free, Locked((), ()), "firm")


def test_no_take_off_is_a_flag_not_an_error(leg_model):
    r = simulate(
        leg_model, Locked(LEG, CROUCH, t_end=0.02), "firm", settings=SimulationSettings(integrator="adaptive")
    )
    s = r.summary
    assert not s.took_off
    assert s.take_off_time_s is None and s.take_off_speed_m_s is None
    d = s.to_dict()
    assert d["take_off_time_s"] is None and d["stutter"] is False
    json.dumps(d)


# ------------------------------------------------- dynamic modes (joint actuation, articulated foot)


def test_explicit_kinematic_actuation_is_the_default_engine(leg_model):
    """Actuation() with no passive joints runs the centroidal engine unchanged; the new
    summary fields say so."""
    from avianid.dynamics import Actuation

    st = SimulationSettings(integrator="adaptive", output_step_s=1e-3)
    ref = simulate(leg_model, jump_motion(0.1), "firm", settings=st)
    r = simulate(leg_model, jump_motion(0.1), "firm", settings=st, actuation=Actuation())
    np.testing.assert_array_equal(r.q, ref.q)
    np.testing.assert_array_equal(r.grf, ref.grf)
    d = r.summary.to_dict()
    assert d["actuation"] == "kinematic" and d["tracking_rms_deg"] == 0.0 and d["tracking_max_deg"] == 0.0
    assert r.driven_joints == () and r.tracking_error is None and r.joint_torque is None


@pytest.mark.parametrize("mode", ["hybrid", "aba"])
def test_dynamic_accelerations_satisfy_the_equations_of_motion(mode):
    """At random states the dynamic path's accelerations satisfy M a + b = tau + J^T f on
    every free row (Pinocchio RNEA and frame Jacobians, computed here), with the prescribed
    joints at the motion's acceleration: the CRBA partition (kinematic leg, passive toe)
    and ABA (PD leg, passive toe)."""
    from avianid.dynamics import Actuation, PassiveJoint
    from avianid.simulate.inputs import resolve_contact
    from avianid.simulate.multibody import _Dynamic

    model = planar_model(leg_xml(toes_on_digits=True))
    act = Actuation() if mode == "hybrid" else Actuation.pd(300.0, 2.0)
    toe = PassiveJoint("toe_joint", 50.0, 0.3, 0.05)
    dyn = _Dynamic(model, jump_motion(), ("rear_toe", "front_toe"), "body", act, (toe,))
    law = resolve_contact(SpringDamperContact(4e4), dyn.mass, 2)
    dyn.setup(0.0)
    data = model.createData()
    it = int(model.joints[model.getJointId("toe_joint")].idx_v)
    legs = [int(model.joints[model.getJointId(j)].idx_v) for j in LEG]
    rng = np.random.default_rng(11)
    for _ in range(4):
        t = rng.uniform(0.0, 0.15)
        qr, vr, ar = (x[0] for x in dyn.reference(np.array([t])))
        q = np.zeros(model.nq)
        # toes in the ground (loaded), joints off their reference, everything moving
        q[:3] = rng.uniform(-0.05, 0.05), rng.uniform(-0.004, -0.002), rng.uniform(-0.02, 0.02)
        q[it] = rng.uniform(-0.03, 0.03)
        q[legs] = qr + rng.normal(0, 0.05, 3)
        v = 0.1 * rng.normal(size=model.nv)
        aux = []
        a = dyn.evaluate(q, v, qr, vr, ar, law.forces, aux)
        assert any(e[4] > 0 for e in aux)  # a contact is loaded: J^T f matters
        if mode == "hybrid":
            np.testing.assert_array_equal(q[legs], qr)  # prescribed entries set in place
            np.testing.assert_allclose(a[legs], ar, rtol=1e-14)
        m2 = model.copy()
        m2.armature[:] = dyn.armature
        tau_id = pin.rnea(m2, m2.createData(), q, v, a)
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        jtf = np.zeros(model.nv)
        for (_, _, _, ft, fn), name in zip(aux, ("rear_toe", "front_toe"), strict=True):
            J = pin.getFrameJacobian(model, data, model.getFrameId(name), pin.LOCAL_WORLD_ALIGNED)
            jtf += J[0] * ft + J[1] * fn
        tau = np.zeros(model.nv)
        tau[it] = -50.0 * (q[it] - 0.05) - 0.3 * v[it]
        if mode == "aba":
            tau[legs] = 300.0 * (qr - q[legs]) + 2.0 * (vr - v[legs])
        free = [0, 1, 2, it] if mode == "hybrid" else list(range(model.nv))
        np.testing.assert_allclose(tau_id[free], (tau + jtf)[free], rtol=1e-9, atol=1e-9)


def test_stiff_passive_toe_joint_converges_to_the_locked_joint(leg_model):
    """Toes on a child link: a passive toe joint of rising stiffness (dynamic path, CRBA
    partition) converges to the same joint locked at 0 by the motion (centroidal engine,
    moving contact frames), about tenfold per decade of stiffness."""
    from avianid.dynamics import PassiveJoint

    model = planar_model(leg_xml(toes_on_digits=True))
    motion = jump_motion()

    class Locked0:
        joint_names = ("toe_joint",) + LEG
        t_start, t_end = 0.0, 0.15

        def evaluate(self, t):
            q, v, a = motion.evaluate(t)
            z = np.zeros((len(t), 1))
            return np.hstack([z, q]), np.hstack([z, v]), np.hstack([z, a])

    st = SimulationSettings(integrator="adaptive", output_step_s=1e-3)
    ref = simulate(model, Locked0(), "firm", settings=st)
    assert ref.summary.took_off
    err = []
    for k in (1e3, 1e4):
        r = simulate(
            model, motion, "firm", settings=st, passive_joints=[PassiveJoint("toe_joint", k, 0.01 * k**0.5)]
        )
        assert r.passive_joints == ("toe_joint",) and r.summary.took_off
        err.append(
            (
                abs(r.summary.take_off_speed_m_s / ref.summary.take_off_speed_m_s - 1),
                abs(r.summary.take_off_angle_deg - ref.summary.take_off_angle_deg),
                np.max(np.abs(r.q[:, :3] - ref.q[:, :3])),
            )
        )
    for coarse, fine in zip(*err, strict=True):
        assert fine < coarse / 5
    assert err[1][0] < 2e-4 and err[1][1] < 0.2


def test_integrator_registry_names_are_what_the_settings_accept():
    """The user-facing choices come from the registry: each is accepted by
    SimulationSettings and resolves, for both engines, to a registered integrator; an
    unknown name is refused with the choices listed."""
    from avianid.simulate import INTEGRATOR_CHOICES, INTEGRATOR_FUNCTIONS, INTEGRATORS
    from avianid.simulate.integrators import integrator_function

    assert INTEGRATORS == INTEGRATOR_CHOICES == ("rk4", "adaptive")
    assert set(INTEGRATOR_FUNCTIONS) == {"rk4", "dp5", "radau"}
    for choice in INTEGRATOR_CHOICES:
        assert SimulationSettings(integrator=choice).integrator == choice
    assert integrator_function("adaptive", "dp5") is INTEGRATOR_FUNCTIONS["dp5"]
    assert integrator_function("adaptive", "radau") is INTEGRATOR_FUNCTIONS["radau"]
    assert integrator_function("rk4", "radau") is INTEGRATOR_FUNCTIONS["rk4"]
    with pytest.raises(UnknownNameError) as err:
        SimulationSettings(integrator="euler")
    assert err.value.name == "euler"
    assert sorted(err.value.valid) == sorted(INTEGRATOR_CHOICES)
    for choice in INTEGRATOR_CHOICES:
        assert choice in str(err.value)


@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_impact_peak_is_located_at_the_touch_down(block_model, integrator):
    """A level block dropped from h onto critically damped toe springs: the force jumps to
    2 c sqrt(2 g h) at touch-down and falls at once after it (k < 2 c^2 / m per toe), so
    the exact peak is the touch-down's, between integration steps.  The adaptive run
    locates it on its dense output; RK4's linear interpolant across the impact step reads
    the touch-down velocity O(a h / v) low, so there the step value (within 1e-3) wins."""
    k, h = 4e4, 0.002
    c = 2.0 * math.sqrt(k * 0.5)  # critical damping on the half mass each toe carries
    st = SimulationSettings(integrator=integrator, dt_s=2e-5, output_step_s=1e-3)
    r = simulate(block_model, Locked((), (), t_end=0.05), k, settings=st,
                 initial_state=np.array([0.0, h, 0.0, 0.0, 0.0, 0.0]), body_frame=None)
    s = r.summary
    expected = 2.0 * c * math.sqrt(2.0 * G * h) / G
    assert s.peak_vertical_force_over_weight > np.max(r.grf[:, 1]) / G
    touch_down = r.events[0]
    assert touch_down.kind == "touch_down"
    assert touch_down.time_s == pytest.approx(math.sqrt(2.0 * h / G), abs=1e-6)
    if integrator == "adaptive":
        assert s.peak_vertical_force_located == "contact event"
        assert s.peak_vertical_force_time_s == touch_down.time_s
        assert s.peak_vertical_force_over_weight == pytest.approx(expected, rel=1e-6)
    else:
        assert s.peak_vertical_force_over_weight == pytest.approx(expected, rel=1e-3)
        # the step that gave it: the first RK4 node after the touch-down (dt 2e-5 s)
        assert s.peak_vertical_force_located == "integration step"
        assert touch_down.time_s < s.peak_vertical_force_time_s <= touch_down.time_s + 2e-5
