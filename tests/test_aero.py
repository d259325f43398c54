"""Blade-element wing aerodynamics: hand strip sums, closed forms, frames, symmetry, scaling."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import ALL_WING_JOINTS, WING_JOINTS, WING_SEGMENTS
from avianid.dynamics import (
    WingAeroParams,
    aero_external_forces,
    aero_support_wrench,
    aero_wrench_world,
    aerofoil_coefficients,
    strip_forces,
    wing_strip_kinematics,
)
from avianid.errors import InputError
from avianid.kinematics import Trajectory
from avianid.model import load_bird

RHO = 1.225


@pytest.fixture(scope="module")
def dove():
    return load_bird("diamond_dove", "ground")


def _random_state(bird, rng, *, symmetric_wings=False, root_velocity=True):
    """q within the joint limits (shrunk 10 %), v and a random; root pose random."""
    q = np.zeros(bird.model.nq)
    q[:3] = rng.uniform(-0.3, 0.3, 3)
    for name, (lo, hi) in bird.joint_limits().items():
        mid, half = 0.5 * (lo + hi), 0.45 * (hi - lo)
        q[bird.joint_q_index(name)] = rng.uniform(mid - half, mid + half)
    v = rng.normal(0.0, 3.0, bird.model.nv)
    if not root_velocity:
        v[:3] = 0.0
    if symmetric_wings:
        for j in WING_JOINTS:
            left, right = bird.joint_q_index(f"left_{j}"), bird.joint_q_index(f"right_{j}")
            q[right], v[right] = q[left], v[left]
    a = rng.normal(0.0, 50.0, bird.model.nv)
    return q, v, a


# ---------------------------------------------------------------------------------------
# (1) a still wing in a uniform flow: hand strip sum and closed form
# ---------------------------------------------------------------------------------------

def test_still_wing_in_uniform_flow_matches_hand_strip_sum(dove):
    """Stated case: the dove at q = 0 (wings extended, horizontal) pitched nose-up by the
    root to alpha = 5 deg, held still in a wind of 5 m/s along -x, 2 strips per segment,
    default WingAeroParams (AR 6, taper 0.5, C_D0 0.03, e 0.9, stall 15 deg, M 50)."""
    alpha, U = math.radians(5.0), 5.0
    p = WingAeroParams(strips_per_segment=2, wind_velocity_world=(-U, 0.0, 0.0))
    q = np.zeros(dove.model.nq)
    q[2] = alpha
    F, _ = aero_wrench_world(dove, q, np.zeros(dove.model.nv), p)

    # By hand.  Planform: mean chord 2R/AR, root 2 cbar/(1 + taper), linear to the tip.
    L = dove.morphology.wing_segment_lengths_m
    R = sum(L)
    cbar = 2 * R / 6.0
    c_root = 2 * cbar / 1.5
    c_tip = 0.5 * c_root
    # Coefficients: a = 2 pi AR/(AR+2), k = 1/(pi e AR), blend weight w.
    a = 2 * math.pi * 6.0 / 8.0
    k = 1 / (math.pi * 0.9 * 6.0)
    a_s, M = math.radians(15.0), 50.0
    w = 1 / (1 + math.exp(-M * (a_s - alpha))) / (1 + math.exp(-M * (a_s + alpha)))
    CL = w * a * alpha + (1 - w) * 2 * math.sin(alpha) * math.cos(alpha)
    CD = 0.03 + w * k * (a * alpha) ** 2 + (1 - w) * 2 * math.sin(alpha) ** 2
    qdyn = 0.5 * RHO * U * U
    lift = drag = 0.0
    r0 = 0.0
    for seg_len in L:                      # humerus, forearm, hand
        for j in (0, 1):                   # 2 strips per segment, centres at 1/4 and 3/4
            r = r0 + (j + 0.5) * seg_len / 2
            chord = c_root + (c_tip - c_root) * r / R
            lift += qdyn * chord * (seg_len / 2) * CL
            drag += qdyn * chord * (seg_len / 2) * CD
        r0 += seg_len
    lift, drag = 2 * lift, 2 * drag        # two wings
    # The wind is along -x, so lift is +y and drag -x whatever the wing's pitch.
    assert F[0] == pytest.approx(-drag, rel=1e-12)
    assert F[1] == pytest.approx(lift, rel=1e-12)
    assert abs(F[2]) < 1e-15
    # Midpoint strips are exact for a linear chord: total = q S C_L with S = 2 R cbar.
    assert F[1] == pytest.approx(qdyn * 2 * R * cbar * CL, rel=1e-12)


def test_still_wing_moment_about_shoulder_is_spanwise_only(dove):
    """Every strip lies on the span line through the shoulder: no pitching moment there."""
    p = WingAeroParams(wind_velocity_world=(-5.0, 0.0, 0.0))
    q = np.zeros(dove.model.nq)
    q[2] = math.radians(8.0)
    pin.forwardKinematics(dove.model, dove.data, q)
    pin.updateFramePlacements(dove.model, dove.data)
    shoulder = dove.data.oMf[dove.model.getFrameId("left_humerus")].translation.copy()
    strips = wing_strip_kinematics(dove, q, np.zeros(dove.model.nv), p)
    forces = strip_forces(strips.velocities_world, strips.chord_dirs_world,
                          strips.span_dirs_world, strips.chords_m, strips.widths_m, p)
    left = slice(0, len(forces) // 2)
    m = np.cross(strips.points_world[left] - shoulder, forces[left]).sum(axis=0)
    assert abs(m[2]) < 1e-15 * np.abs(forces).sum() + 1e-18
    assert abs(m[0]) > 1e-4  # the lift does have a rolling moment about the shoulder


# ---------------------------------------------------------------------------------------
# (2) zero flow
# ---------------------------------------------------------------------------------------

def test_zero_flow_gives_exactly_zero_force(dove):
    rng = np.random.default_rng(1)
    q, _, _ = _random_state(dove, rng)
    v = np.zeros(dove.model.nv)
    p = WingAeroParams()
    F, M = aero_wrench_world(dove, q, v, p)
    assert np.all(F == 0.0) and np.all(M == 0.0)
    for f in aero_external_forces(dove, q, v, p):
        assert np.all(f.vector == 0.0)


def test_bird_drifting_with_the_wind_feels_no_force(dove):
    """Pure root translation at the wind velocity: zero relative flow at every strip."""
    rng = np.random.default_rng(2)
    q, _, _ = _random_state(dove, rng)
    v = np.zeros(dove.model.nv)
    v[:2] = (3.0, -1.5)
    p = WingAeroParams(wind_velocity_world=(3.0, -1.5, 0.0))
    F, M = aero_wrench_world(dove, q, v, p)
    assert np.max(np.abs(F)) < 1e-25 and np.max(np.abs(M)) < 1e-25


# ---------------------------------------------------------------------------------------
# Kinematics and the external-force frame convention, checked against Pinocchio frames
# ---------------------------------------------------------------------------------------

def _with_strip_frames(bird, strips):
    """A copy of the model with an operational frame at every strip point."""
    model = pin.Model(bird.model)
    ids = []
    for i, (j, p) in enumerate(zip(strips.joint_ids, strips.points_local, strict=True)):
        ids.append(model.addFrame(pin.Frame(f"strip{i}", int(j), pin.SE3(np.eye(3), p),
                                            pin.FrameType.OP_FRAME), False))
    return model, model.createData(), ids


def test_strip_points_lie_on_the_segments(dove):
    """Humerus and forearm strips at the midpoints of equal sub-intervals between the joint
    origins (shoulder -> elbow -> wrist), found from Pinocchio's frames."""
    rng = np.random.default_rng(3)
    q, v, _ = _random_state(dove, rng)
    n = 4
    strips = wing_strip_kinematics(dove, q, v, WingAeroParams(strips_per_segment=n))
    pin.forwardKinematics(dove.model, dove.data, q)
    pin.updateFramePlacements(dove.model, dove.data)
    frac = (np.arange(n) + 0.5) / n
    for s, side in enumerate(("left", "right")):
        o = {seg: dove.data.oMf[dove.model.getFrameId(f"{side}_{seg}")].translation
             for seg in WING_SEGMENTS}
        base = s * 3 * n
        for i, (a, b) in enumerate((("humerus", "forearm"), ("forearm", "hand"))):
            expected = o[a] + frac[:, None] * (o[b] - o[a])
            np.testing.assert_allclose(strips.points_world[base + i * n: base + (i + 1) * n],
                                       expected, rtol=0, atol=1e-14)


def test_strip_velocities_match_pinocchio_frame_velocities(dove):
    rng = np.random.default_rng(4)
    q, v, _ = _random_state(dove, rng)
    p = WingAeroParams(strips_per_segment=3)
    strips = wing_strip_kinematics(dove, q, v, p)
    model, data, ids = _with_strip_frames(dove, strips)
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    for k, fid in enumerate(ids):
        np.testing.assert_allclose(strips.points_world[k], data.oMf[fid].translation,
                                   rtol=0, atol=1e-14)
        vel = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
        np.testing.assert_allclose(strips.velocities_world[k], vel, rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------------------
# (3) fext frame convention: rnea(q, v, a, fext) = rnea(q, v, a) - sum J^T F
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("seed", [5, 6])
def test_external_forces_equal_jacobian_transpose_of_strip_forces(dove, seed):
    rng = np.random.default_rng(seed)
    q, v, a = _random_state(dove, rng)
    p = WingAeroParams(strips_per_segment=3, wind_velocity_world=(-4.0, 1.0, 0.5))
    strips = wing_strip_kinematics(dove, q, v, p)
    forces = strip_forces(strips.velocities_world, strips.chord_dirs_world,
                          strips.span_dirs_world, strips.chords_m, strips.widths_m, p)
    model, data, ids = _with_strip_frames(dove, strips)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jtf = np.zeros(model.nv)
    for k, fid in enumerate(ids):
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        jtf += J.T @ forces[k]
    fext = aero_external_forces(dove, q, v, p)
    assert len(fext) == dove.model.njoints
    with_aero = pin.rnea(dove.model, dove.data, q, v, a, fext)
    without = pin.rnea(dove.model, dove.data, q, v, a)
    assert np.max(np.abs(jtf)) > 1e-3  # the forces matter at this state
    np.testing.assert_allclose(with_aero, without - jtf, rtol=0,
                               atol=1e-12 * np.max(np.abs(without)))


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (0.05, 0.02, 0.3)])
def test_support_wrench_is_the_change_of_the_root_reaction(dove, pose):
    """aero_support_wrench = rnea root entries with fext minus without (perch set-up), and
    minus the strips' summed force and moment about the contact (the closed form)."""
    rng = np.random.default_rng(7)
    n = 4
    names = dove.joint_names
    Q, V, A = (np.empty((n, len(names))) for _ in range(3))
    states = []
    for i in range(n):
        q, v, a = _random_state(dove, rng, root_velocity=False)
        q[:3] = pose
        a[:3] = 0.0
        states.append((q, v, a))
        Q[i], V[i], A[i] = q[3:], v[3:], a[3:]
    traj = Trajectory(np.arange(n) * 0.01, Q, V, A, names)
    p = WingAeroParams(wind_velocity_world=(-2.0, 0.0, 0.0))
    delta = aero_support_wrench(dove, traj, p, contact_pose=pose)
    assert delta.shape == (n, 3)
    for i, (q, v, a) in enumerate(states):
        fext = aero_external_forces(dove, q, v, p)
        change = (pin.rnea(dove.model, dove.data, q, v, a, fext)
                  - pin.rnea(dove.model, dove.data, q, v, a))[:3]
        np.testing.assert_allclose(delta[i], change, rtol=0, atol=1e-14)
        F, M = aero_wrench_world(dove, q, v, p, point_world=(pose[0], pose[1], 0.0))
        np.testing.assert_allclose(delta[i], [-F[0], -F[1], -M[2]], rtol=0, atol=1e-14)
    assert np.max(np.abs(delta)) > 1e-3


def test_the_perch_job_with_aerodynamics_changes_the_joint_torques_by_the_air_loads(dove, pose=(0.0, 0.0, 0.0)):
    """With --aero every reaction moves by RNEA's change under the aerodynamic forces: the
    support (root rows) and the joint torques (the wings' above all); the massless foot
    then still passes the grip torque to the TMT joint unchanged."""
    from avianid.jobs.perch import PerchOptions, perch_job

    job = perch_job(PerchOptions(aero=True))
    plain = perch_job(PerchOptions())
    r, r0 = job.result.reactions, plain.result.reactions
    traj = job.result.trajectory
    bird = job.result.bird
    cols = bird.columns_of(traj.joint_names, "trajectory")
    p = WingAeroParams()
    worst = 0.0
    for i in range(0, len(traj.t), 25):
        q = np.concatenate([pose, np.asarray(traj.q)[i, cols]])
        v = np.concatenate([np.zeros(3), np.asarray(traj.v)[i, cols]])
        a = np.concatenate([np.zeros(3), np.asarray(traj.a)[i, cols]])
        fext = aero_external_forces(bird, q, v, p)
        change = (pin.rnea(bird.model, bird.data, q, v, a, fext)
                  - pin.rnea(bird.model, bird.data, q, v, a))
        scale = np.max(np.abs(r0.joint_torques[i])) + 1e-300
        np.testing.assert_allclose(r.joint_torques[i] - r0.joint_torques[i], change[3:], rtol=0,
                                   atol=1e-9 * scale)
        worst = max(worst, float(np.max(np.abs(change[3:]))))
    assert worst > 1e-4  # the air loads matter to the joints
    tmt = bird.joint_names.index("tmt")
    np.testing.assert_allclose(r.joint_torques[:, tmt], r.moment_contact, rtol=0,
                               atol=1e-9 * np.max(np.abs(r.moment_contact)))


# ---------------------------------------------------------------------------------------
# (4) symmetric wings: lateral forces cancel
# ---------------------------------------------------------------------------------------

def test_symmetric_wings_cancel_laterally(dove):
    rng = np.random.default_rng(8)
    q, v, _ = _random_state(dove, rng, symmetric_wings=True)
    p = WingAeroParams(wind_velocity_world=(-3.0, 0.5, 0.0))
    strips = wing_strip_kinematics(dove, q, v, p)
    forces = strip_forces(strips.velocities_world, strips.chord_dirs_world,
                          strips.span_dirs_world, strips.chords_m, strips.widths_m, p)
    half = len(forces) // 2
    left, right = forces[:half], forces[half:]
    mirror = np.array([1.0, 1.0, -1.0])
    scale = np.max(np.abs(forces))
    np.testing.assert_allclose(right, left * mirror, rtol=0, atol=1e-12 * scale)
    assert abs(left[:, 2].sum()) > 0.05 * np.abs(left).sum(axis=0).max()  # not vacuous
    F, M = aero_wrench_world(dove, q, v, p, point_world=(0.01, 0.02, 0.0))
    assert abs(F[2]) < 1e-12 * scale
    assert abs(M[0]) < 1e-12 * scale and abs(M[1]) < 1e-12 * scale


# ---------------------------------------------------------------------------------------
# (5) scaling with |u|^2 and sign reversal
# ---------------------------------------------------------------------------------------

def test_force_scales_with_flow_speed_squared(dove):
    rng = np.random.default_rng(9)
    q, v, _ = _random_state(dove, rng)
    wind = np.array([-2.0, 0.7, 0.0])
    F1, M1 = aero_wrench_world(dove, q, v, WingAeroParams(wind_velocity_world=tuple(wind)))
    F3, M3 = aero_wrench_world(dove, q, 3.0 * v,
                               WingAeroParams(wind_velocity_world=tuple(3.0 * wind)))
    np.testing.assert_allclose(F3, 9.0 * F1, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(M3, 9.0 * M1, rtol=1e-12, atol=1e-14)


def test_negative_incidence_reverses_lift_not_drag(dove):
    def force(alpha_deg):
        q = np.zeros(dove.model.nq)
        q[2] = math.radians(alpha_deg)
        return aero_wrench_world(dove, q, np.zeros(dove.model.nv),
                                 WingAeroParams(wind_velocity_world=(-6.0, 0.0, 0.0)))[0]

    for alpha in (4.0, 30.0):
        up, down = force(alpha), force(-alpha)
        assert up[1] > 0 > down[1]
        assert down[1] == pytest.approx(-up[1], rel=1e-12)
        assert down[0] == pytest.approx(up[0], rel=1e-12) and up[0] < 0


# ---------------------------------------------------------------------------------------
# Section coefficients
# ---------------------------------------------------------------------------------------

def test_aerofoil_coefficients_limits():
    p = WingAeroParams(aspect_ratio=7.0)
    h = 1e-5
    cl_p, _ = aerofoil_coefficients(h, p)
    cl_m, _ = aerofoil_coefficients(-h, p)
    # slope a = 2 pi AR/(AR+2); the stall blend leaks 1 - w(0) ~ 4e-6 of plate slope in
    assert (cl_p - cl_m) / (2 * h) == pytest.approx(2 * math.pi * 7 / 9, rel=1e-5)
    _, cd0 = aerofoil_coefficients(0.0, p)
    assert float(cd0) == pytest.approx(0.03, abs=1e-15)
    # deep stall: flat plate, C_N = 2 sin(alpha)
    cl45, cd45 = aerofoil_coefficients(math.radians(45.0), p)
    assert float(cl45) == pytest.approx(1.0, abs=1e-9)
    assert float(cd45) == pytest.approx(0.03 + 1.0, abs=1e-9)
    _, cd90 = aerofoil_coefficients(math.pi / 2, p)
    assert float(cd90) == pytest.approx(2.03, abs=1e-12)
    # at the stall angle the blend is half-way
    a_s = p.stall_angle_rad
    cls, _ = aerofoil_coefficients(a_s, p)
    assert float(cls) == pytest.approx(0.5 * (p.lift_slope_per_rad * a_s + math.sin(2 * a_s)),
                                       rel=1e-6)
    # odd lift, even drag, continuous (a hard switch would jump by ~0.7 at 15 deg)
    alpha = np.linspace(-math.pi, math.pi, 200001)
    cl, cd = aerofoil_coefficients(alpha, p)
    cl_r, cd_r = aerofoil_coefficients(-alpha, p)
    np.testing.assert_allclose(cl, -cl_r, rtol=0, atol=1e-14)
    np.testing.assert_allclose(cd, cd_r, rtol=0, atol=1e-14)
    assert np.max(np.abs(np.diff(cl))) < 0.01
    assert np.all(cd >= 0.03 - 1e-15)


# ---------------------------------------------------------------------------------------
# Convergence with the number of strips: a flapping wing in still air
# ---------------------------------------------------------------------------------------

def test_flapping_wing_converges_to_closed_form(dove):
    """Both extended wings rotating up about the shoulder-elevation axis at omega, body
    still: each strip moves at omega r normal to the wing (alpha = -90 deg), so
    F_y = -2 * 1/2 rho omega^2 (2 + C_D0) * int_0^R r^2 c(r) dr.  Midpoint strips: error
    O(1/n^2)."""
    omega = 20.0
    L = dove.morphology.wing_segment_lengths_m
    R = sum(L)
    v = np.zeros(dove.model.nv)
    for side in ("left", "right"):
        v[dove.joint_q_index(f"{side}_shoulder_elevation")] = omega
    q = np.zeros(dove.model.nq)
    errors = []
    for n in (2, 4, 8, 16):
        p = WingAeroParams(strips_per_segment=n)
        c_root, c_tip = p.chords_m(R)
        integral = c_root * R**3 / 3 + (c_tip - c_root) * R**3 / 4
        exact = -RHO * omega**2 * (2.0 + p.profile_drag_coefficient) * integral
        F, _ = aero_wrench_world(dove, q, v, p)
        assert abs(F[0]) < 1e-12 * abs(exact) and abs(F[2]) < 1e-12 * abs(exact)
        errors.append(abs(F[1] - exact) / abs(exact))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 4.0, rtol=0.05)
    assert errors[-1] < 5e-5


# ---------------------------------------------------------------------------------------
# Wingless models and parameter checks
# ---------------------------------------------------------------------------------------

def test_wingless_model_has_no_aerodynamic_force():
    bird = load_bird("diamond_dove", "ground", wings=False)
    q = np.zeros(bird.model.nq)
    v = np.ones(bird.model.nv)
    p = WingAeroParams(wind_velocity_world=(-5.0, 0.0, 0.0))
    F, M = aero_wrench_world(bird, q, v, p)
    assert np.all(F == 0) and np.all(M == 0)
    assert all(np.all(f.vector == 0) for f in aero_external_forces(bird, q, v, p))
    traj = Trajectory(np.array([0.0, 0.1]), np.zeros((2, 4)), np.zeros((2, 4)),
                      np.zeros((2, 4)), bird.joint_names)
    assert np.all(aero_support_wrench(bird, traj, p) == 0)
    assert set(bird.joint_names).isdisjoint(ALL_WING_JOINTS)


@pytest.mark.parametrize("field, value", [
    ("aspect_ratio", 0.0), ("taper_ratio", 1.5), ("air_density_kg_m3", -1.0),
    ("strips_per_segment", 0), ("stall_angle_rad", 15.0), ("profile_drag_coefficient", -0.1),
    ("span_efficiency", 1.2), ("wind_velocity_world", (1.0, 2.0)),
    ("wind_velocity_world", 3.0),
    ("stall_transition_rate_per_rad", float("nan")),
])
def test_invalid_parameters_name_the_field(field, value):
    with pytest.raises(InputError) as err:
        WingAeroParams(**{field: value})
    assert err.value.field == field


def test_model_without_morphology_is_rejected():
    from avianid.model import build_model, load_species, urdf_string

    bird = build_model(urdf_string(load_species("diamond_dove")), "ground")  # no morphology
    with pytest.raises(InputError, match="morphology"):
        aero_wrench_world(bird, np.zeros(bird.model.nq), np.zeros(bird.model.nv),
                          WingAeroParams())


def test_wrong_state_shape_is_rejected(dove):
    with pytest.raises(InputError):
        aero_wrench_world(dove, np.zeros(3), np.zeros(3), WingAeroParams())
