"""Tests of avianid.kinematics: trajectories, angle conventions, landmarks, splines, smoothing.

Every physics quantity is checked against something computed independently here: closed-form
derivatives of a sum of sines, geometry of digitised points built in the test, convergence
orders, the documented filter response.
"""

import math
import warnings

import numpy as np
import pytest

from avianid.conventions import LEG_JOINTS
from avianid.errors import InputError, UnknownNameError
from avianid.kinematics import (
    ABSOLUTE_SEGMENTS,
    DEFAULT_LIMITS,
    LANDMARK_NAMES,
    DigitisingWarning,
    JointMotion,
    Landmarks,
    Trajectory,
    absolute_to_relative,
    anatomical_to_relative,
    check_limits,
    landmarks_to_angles,
    relative_to_absolute,
    relative_to_anatomical,
    segment_lengths,
)

# A test signal with jump-like content: 2.5 Hz and 6 Hz components [rad].
AMP = np.array([0.6, 0.2])
FREQ = np.array([2.5, 6.0])
PHASE = np.array([0.3, 1.1])


def sines(t):
    """q, v, a of the sum of sines (closed form)."""
    w = 2 * np.pi * FREQ
    ph = np.outer(t, w) + PHASE
    return np.sin(ph) @ AMP, (np.cos(ph) * w) @ AMP, (-np.sin(ph) * w**2) @ AMP


def random_leg_pose(rng, n):
    """Relative leg coordinates well inside the default limits, (n, 4)."""
    q = np.empty((n, 4))
    for j, name in enumerate(LEG_JOINTS):
        lo, hi = DEFAULT_LIMITS[name]
        q[:, j] = rng.uniform(lo + 0.05, hi - 0.05, n)
    return q


# --- Trajectory ------------------------------------------------------------------------


def test_trajectory_checks_shapes_and_order():
    t = np.linspace(0, 1, 5)
    q = np.zeros((5, 2))
    Trajectory(t, q, q, q, ("knee", "hip"))
    with pytest.raises(InputError, match="shape"):
        Trajectory(t, q[:4], q, q, ("knee", "hip"))
    with pytest.raises(InputError):
        Trajectory(t, q, q, q, ("knee",))
    with pytest.raises(InputError, match="duplicate"):
        Trajectory(t, q, q, q, ("knee", "knee"))
    bad = q.copy()
    bad[3, 1] = np.nan
    with pytest.raises(InputError) as err:
        Trajectory(t, q, bad, q, ("knee", "hip"))
    assert err.value.row == 4
    with pytest.raises(InputError) as err:
        Trajectory(np.array([0, 0.1, 0.1, 0.2, 0.3]), q, q, q, ("knee", "hip"))
    assert err.value.row == 3
    with pytest.raises(InputError, match="units"):
        Trajectory(t, q, q, q, ("knee", "hip"), ("rad", "deg"))


def test_trajectory_select_merge_joint_and_immutability():
    t = np.linspace(0, 1, 4)
    q = np.arange(12.0).reshape(4, 3)
    tr = Trajectory(t, q, 2 * q, 3 * q, ("tmt", "ankle", "knee"))
    qk, vk, ak = tr.joint("knee")
    np.testing.assert_array_equal(qk, q[:, 2])
    np.testing.assert_array_equal(ak, 3 * q[:, 2])
    sel = tr.select(["knee", "tmt"])
    np.testing.assert_array_equal(sel.q, q[:, [2, 0]])
    assert sel.joint_names == ("knee", "tmt")
    other = Trajectory(t, q[:, :1], q[:, :1], q[:, :1], ("root_x",), ("m",))
    merged = tr.merge(other)
    assert merged.joint_names[-1] == "root_x" and merged.units[-1] == "m"
    with pytest.raises(InputError, match="different times"):
        tr.merge(Trajectory(t + 1, q[:, :1], q[:, :1], q[:, :1], ("hip",)))
    with pytest.raises(InputError, match="both"):
        tr.merge(tr.select(["knee"]))
    with pytest.raises(UnknownNameError, match="valid"):
        tr.joint("elbow")
    with pytest.raises(ValueError):
        tr.q[0, 0] = 1.0  # results are read-only
    q[0, 0] = 99.0  # and independent of the caller's array
    assert tr.q[0, 0] == 0.0


# --- conventions -----------------------------------------------------------------------


def _unit(phi):
    return np.stack([np.cos(phi), np.sin(phi)], axis=-1)


def _angle_between(u, w):
    return np.arccos(np.clip(np.sum(u * w, axis=-1), -1, 1))


def test_anatomical_angles_are_the_geometric_included_angles():
    """Henry et al.'s included angles measured from segment direction vectors."""
    rng = np.random.default_rng(1)
    q = random_leg_pose(rng, 200)
    phi_foot = rng.uniform(-0.4, 0.4, 200)
    qd = dict(zip(LEG_JOINTS, q.T, strict=True))
    anat = relative_to_anatomical(qd)
    # independent forward geometry: cumulative directions
    p_tmt = phi_foot + q[:, 0]
    p_tib = p_tmt + q[:, 1]
    p_fem = p_tib + q[:, 2]
    p_body = p_fem + q[:, 3]
    toe = _angle_between(_unit(p_tmt), _unit(phi_foot))  # TMT vs digit III (forward)
    ankle = _angle_between(_unit(p_tib), _unit(p_tmt + np.pi))  # ankle->knee vs ankle->TMT
    knee = _angle_between(_unit(p_fem), _unit(p_tib + np.pi))  # knee->hip vs knee->ankle
    hip = _angle_between(_unit(p_body + np.pi), _unit(p_fem + np.pi))  # back line aft, femur
    for name, geo in (("tmt", toe), ("ankle", ankle), ("knee", knee), ("hip", hip)):
        np.testing.assert_allclose(anat[name], geo, atol=1e-9, err_msg=name)
    # a straight leg: ankle and knee included angles are 180 deg
    straight = relative_to_anatomical({"ankle": 0.0, "knee": 0.0})
    assert straight["ankle"] == pytest.approx(np.pi) and straight["knee"] == pytest.approx(np.pi)


def test_convention_converters_round_trip():
    rng = np.random.default_rng(2)
    q = random_leg_pose(rng, 500)
    qd = dict(zip(LEG_JOINTS, q.T, strict=True))
    back = anatomical_to_relative(relative_to_anatomical(qd))
    for name in LEG_JOINTS:
        np.testing.assert_allclose(back[name], qd[name], atol=1e-12)
    phi_foot = rng.uniform(-np.pi, np.pi, 500)
    phi = relative_to_absolute(qd, phi_foot)
    assert tuple(phi) == ABSOLUTE_SEGMENTS
    # any 2 pi branch of the measured angles (atan2 or 0..360) gives the same joints
    shifted = {k: v + 2 * np.pi * rng.integers(-2, 3, v.shape) for k, v in phi.items()}
    back = absolute_to_relative(shifted)
    for name in LEG_JOINTS:
        np.testing.assert_allclose(back[name], qd[name], atol=1e-9)
    with pytest.raises(UnknownNameError):
        anatomical_to_relative({"elbow": 1.0})
    with pytest.raises(InputError, match="missing"):
        relative_to_absolute({"tmt": 1.0}, 0.0)
    with pytest.raises(InputError, match="missing"):
        absolute_to_relative({"foot": 0.0})


def test_check_limits_names_joint_row_and_value():
    q = np.tile([1.0, -1.0, 1.0, -1.0], (6, 1))
    check_limits(q, LEG_JOINTS)  # inside
    q[4, 2] = -0.2  # knee bent the wrong way
    with pytest.raises(InputError) as err:
        check_limits(q, LEG_JOINTS, source="trial.csv")
    e = err.value
    assert (e.source, e.field, e.row, e.value) == ("trial.csv", "knee", 5, -0.2)
    assert "trial.csv" in str(e) and "row 5" in str(e)
    check_limits(q, LEG_JOINTS, {"knee": (-0.5, 3.0)})  # caller's limits win
    with pytest.raises(UnknownNameError):
        check_limits(q[:, :1], ("root_x",))
    with pytest.raises(InputError):
        check_limits(q, LEG_JOINTS, {"knee": (1.0, 0.0)})


# --- landmarks -------------------------------------------------------------------------

SEG_LENGTHS = {"foot_rear": 0.02, "foot_front": 0.05, "tarsometatarsus": 0.08,
               "tibiotarsus": 0.13, "femur": 0.09, "body": 0.12}


def pose_landmarks(q, phi_foot, origin, lengths=SEG_LENGTHS, hip_to_back=(-0.03, 0.02)):
    """(n, 8, 2) landmark positions of poses, built here from the definitions."""
    n = q.shape[0]
    p_tmt = phi_foot + q[:, 0]
    p_tib = p_tmt + q[:, 1]
    p_fem = p_tib + q[:, 2]
    p_body = p_fem + q[:, 3]
    tmt = np.broadcast_to(origin, (n, 2)).astype(float)
    pts = {
        "tmt": tmt,
        "toe_rear": tmt - lengths["foot_rear"] * _unit(phi_foot),
        "toe_front": tmt + lengths["foot_front"] * _unit(phi_foot),
    }
    pts["ankle"] = tmt + lengths["tarsometatarsus"] * _unit(p_tmt)
    pts["knee"] = pts["ankle"] + lengths["tibiotarsus"] * _unit(p_tib)
    pts["hip"] = pts["knee"] + lengths["femur"] * _unit(p_fem)
    # back markers: fixed in the body frame, offset from the hip
    c, s = np.cos(p_body), np.sin(p_body)
    off = np.stack([c * hip_to_back[0] - s * hip_to_back[1],
                    s * hip_to_back[0] + c * hip_to_back[1]], axis=-1)
    pts["back_rear"] = pts["hip"] + off
    pts["back_front"] = pts["back_rear"] + lengths["body"] * _unit(p_body)
    return np.stack([pts[n] for n in LANDMARK_NAMES], axis=1)


def test_landmarks_to_angles_round_trips_known_poses():
    rng = np.random.default_rng(3)
    n = 300
    q = random_leg_pose(rng, n)
    phi_foot = rng.uniform(-0.5, 0.5, n)
    xy = pose_landmarks(q, phi_foot, rng.uniform(-1, 1, (n, 2)))
    lm = Landmarks(np.arange(n) / 500.0, LANDMARK_NAMES, xy, unit="m")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # exact lengths: no digitising warning
        res = landmarks_to_angles(lm)
    np.testing.assert_allclose(res.q, q, atol=1e-9, rtol=0)
    np.testing.assert_allclose(np.mod(res.root_pitch - phi_foot + np.pi, 2 * np.pi) - np.pi,
                               0.0, atol=1e-9)
    total_foot = SEG_LENGTHS["foot_rear"] + SEG_LENGTHS["foot_front"]
    rep = res.lengths
    np.testing.assert_allclose(rep.mean, [total_foot, 0.08, 0.13, 0.09, 0.12], rtol=1e-12)
    assert rep.max_relative_deviation.max() < 1e-12 and rep.exceeded == ()


def test_segment_length_variation_is_reported_and_warned():
    rng = np.random.default_rng(4)
    n = 40
    q = random_leg_pose(rng, n)
    xy = pose_landmarks(q, np.zeros(n), np.zeros(2))
    k_hip = LANDMARK_NAMES.index("hip")
    k_knee = LANDMARK_NAMES.index("knee")
    # lengthen the femur by 8 % in frame 17 only (as a mis-clicked hip would)
    xy[16, k_hip] = xy[16, k_knee] + 1.08 * (xy[16, k_hip] - xy[16, k_knee])
    lm = Landmarks(np.arange(n) / 100, LANDMARK_NAMES, xy, source="clip.csv")
    lengths = np.full(n, 0.09)
    lengths[16] *= 1.08
    expected = np.max(np.abs(lengths - lengths.mean())) / lengths.mean()
    with pytest.warns(DigitisingWarning, match=r"femur .*row 17"):
        rep = segment_lengths(lm)
    i = rep.segments.index("femur")
    assert rep.max_relative_deviation[i] == pytest.approx(expected, rel=1e-9)
    assert rep.std[i] == pytest.approx(lengths.std(), rel=1e-9)
    assert rep.worst_row[i] == 17 and rep.exceeded == ("femur",)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert segment_lengths(lm, threshold=0.10).exceeded == ()  # 7.8 % < 10 %
    assert "femur" in rep.summary()


def test_landmark_errors():
    rng = np.random.default_rng(5)
    q = random_leg_pose(rng, 10)
    xy = pose_landmarks(q, np.zeros(10), np.zeros(2))
    t = np.arange(10) / 100
    with pytest.raises(UnknownNameError):
        Landmarks(t, LANDMARK_NAMES[:-1] + ("beak",), xy)
    with pytest.raises(InputError, match="shape"):
        Landmarks(t[:9], LANDMARK_NAMES, xy)  # mismatched rows
    with pytest.raises(InputError, match=r"missing landmark\(s\) back_front.*--map back_front="):
        landmarks_to_angles(Landmarks(t, LANDMARK_NAMES[:-1], xy[:, :-1]))
    q_bad = q.copy()
    q_bad[6, 2] = -0.3  # knee hyper-extended in frame 7
    lm = Landmarks(t, LANDMARK_NAMES, pose_landmarks(q_bad, np.zeros(10), np.zeros(2)),
                   source="clip.csv")
    with pytest.raises(InputError) as err:
        landmarks_to_angles(lm)
    assert (err.value.field, err.value.row, err.value.source) == ("knee", 7, "clip.csv")


# --- cubic spline (sparse knots, the paper's method) -------------------------------------


def test_cubic_spline_passes_through_every_knot_and_has_piecewise_linear_acceleration():
    rng = np.random.default_rng(6)
    tk = np.sort(rng.uniform(0, 0.3, 15))
    qk = rng.uniform(-1, 1, (15, 3))
    m = JointMotion.cubic_spline(tk, qk, ("knee", "hip", "ankle"))
    q, _, _ = m.evaluate(tk)
    assert np.max(np.abs(q - qk)) <= 1e-12
    # within each interval a is linear: a at the midpoint = mean of a at the ends
    eps = 1e-9
    left = tk[:-1] + eps
    right = tk[1:] - eps
    _, _, a_l = m.evaluate(left)
    _, _, a_r = m.evaluate(right)
    _, _, a_mid = m.evaluate(0.5 * (tk[:-1] + tk[1:]))
    np.testing.assert_allclose(a_mid, 0.5 * (a_l + a_r), atol=1e-6 * np.abs(a_l).max())
    # and continuous across interior knots (finite, no impulses)
    _, _, a_before = m.evaluate(tk[1:-1] - eps)
    _, _, a_after = m.evaluate(tk[1:-1] + eps)
    np.testing.assert_allclose(a_before, a_after, atol=1e-4 * np.abs(a_l).max())


def test_cubic_spline_derivatives_on_sum_of_sines():
    """15 knots over 0.3 s (as for the guinea fowl).  Stated tolerances, relative to the
    signal's peak |v| and |a|: v within 6 % everywhere; a within 8 % beyond the first and
    last knot intervals and 40 % at the ends (measured 4.5 %, 5.6 %, 30 %); not-a-knot end
    conditions are the weak point."""
    tt = np.linspace(0, 0.3, 3001)
    q0, v0, a0 = sines(tt)
    tk = np.linspace(0, 0.3, 15)
    m = JointMotion.cubic_spline(tk, sines(tk)[0], ("knee",))
    _, v, a = m.evaluate(tt)
    ev = np.abs(v[:, 0] - v0) / np.abs(v0).max()
    ea = np.abs(a[:, 0] - a0) / np.abs(a0).max()
    interior = (tt >= tk[1]) & (tt <= tk[-2])
    assert ev.max() < 0.06
    assert ea[interior].max() < 0.08
    assert ea.max() < 0.40


def test_cubic_spline_converges_at_the_expected_orders():
    """Halving the knot spacing: a error falls ~4x (O(h^2)), v error ~8x (O(h^3))."""
    tt = np.linspace(0, 0.3, 2001)
    _, v0, a0 = sines(tt)
    errs = []
    for n in (15, 29, 57, 113):
        tk = np.linspace(0, 0.3, n)
        _, v, a = JointMotion.cubic_spline(tk, sines(tk)[0], ("knee",)).evaluate(tt)
        errs.append((np.abs(v[:, 0] - v0).max(), np.abs(a[:, 0] - a0).max()))
    errs = np.array(errs)
    order = np.log2(errs[:-1] / errs[1:])
    assert np.all(order[1:, 1] > 1.8) and np.all(order[1:, 1] < 2.3), order
    assert np.all(order[1:, 0] > 2.7), order


def test_spline_boundary_condition_options():
    tk = np.linspace(0, 1, 6)
    qk = np.sin(tk)
    _, v, _ = JointMotion.cubic_spline(tk, qk, ("knee",), bc_type="clamped").evaluate([0, 1])
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    _, _, a = JointMotion.cubic_spline(tk, qk, ("knee",), bc_type="natural").evaluate([0, 1])
    np.testing.assert_allclose(a, 0.0, atol=1e-12)
    with pytest.raises(InputError, match="boundary"):
        JointMotion.cubic_spline(tk, qk, ("knee",), bc_type="wobbly")


def test_spline_input_errors_name_column_and_row():
    t = np.linspace(0, 1, 6)
    q = np.zeros((6, 2))
    with pytest.raises(InputError, match="at least 4"):
        JointMotion.cubic_spline(t[:3], q[:3], ("knee", "hip"))
    t_bad = t.copy()
    t_bad[3] = t_bad[2]
    with pytest.raises(InputError, match="duplicate") as err:
        JointMotion.cubic_spline(t_bad, q, ("knee", "hip"), source="x.csv")
    assert err.value.row == 4 and err.value.source == "x.csv"
    t_bad[3] = 0.1
    with pytest.raises(InputError, match="decreasing") as err:
        JointMotion.cubic_spline(t_bad, q, ("knee", "hip"))
    assert err.value.row == 4
    q_bad = q.copy()
    q_bad[2, 1] = np.inf
    with pytest.raises(InputError) as err:
        JointMotion.cubic_spline(t, q_bad, ("knee", "hip"))
    assert (err.value.field, err.value.row) == ("hip", 3)
    with pytest.raises(InputError, match="shape"):
        JointMotion.cubic_spline(t, q, ("knee",))


def test_evaluate_outside_range_raises_unless_holding_ends():
    tk = np.linspace(0.1, 0.4, 8)
    m = JointMotion.cubic_spline(tk, np.column_stack([np.sin(10 * tk), tk**2]),
                                 ("knee", "hip"))
    assert (m.t_start, m.t_end) == (0.1, 0.4)
    with pytest.raises(InputError, match="extrapolation"):
        m.evaluate([0.05, 0.2])
    with pytest.raises(InputError, match="extrapolation"):
        m.evaluate(0.41)
    with pytest.raises(InputError, match="NaN"):
        m.evaluate([0.2, np.nan])
    m.evaluate(0.4 + 1e-12)  # grid rounding is tolerated
    held = m.with_hold_ends()
    q_end, _, _ = m.evaluate(0.4)
    q, v, a = held.evaluate([0.5, 1.0])
    np.testing.assert_allclose(q, np.vstack([q_end, q_end]), atol=1e-15)
    assert np.all(v == 0) and np.all(a == 0)
    q0, v0, _ = held.evaluate(0.0)
    np.testing.assert_allclose(q0, m.evaluate(0.1)[0])
    assert np.all(v0 == 0)
    q, v, a = m.evaluate(0.2)  # scalar -> (1, n_joints)
    assert q.shape == v.shape == a.shape == (1, 2)


# --- smoothing (dense noisy samples) -----------------------------------------------------

FS = 500.0


def dense_times(duration=0.4):
    return np.arange(int(round(duration * FS)) + 1) / FS


def test_smoothing_cutoff_means_half_gain():
    """The documented response H = 1 / (1 + (f / f_c)^6), checked with pure sines."""
    t = np.arange(1001) / FS
    mid = slice(250, 750)
    for f_over_fc, expected in ((0.5, 1 / (1 + 0.5**6)), (1.0, 0.5), (2.0, 1 / 65)):
        y = np.sin(2 * np.pi * 20.0 * f_over_fc * t)
        q, _, _ = JointMotion.smoothing(t, y, ("knee",), cutoff_hz=20.0).evaluate(t)
        gain = np.sqrt(2 * np.mean(q[mid, 0] ** 2))
        assert gain == pytest.approx(expected, abs=0.005), f_over_fc


def test_smoothing_derivatives_on_sum_of_sines():
    """Noise-free, f_c = 20 Hz (signal <= 6 Hz).  Stated tolerances relative to peak |v|,
    |a|: beyond one cut-off period (1/f_c) of the ends v within 0.5 %, a within 1 %
    (measured 0.17 %, 0.39 %); over the whole record v within 8 %, a within 40 % (measured
    6 %, 29 %: end effects, see JointMotion.smoothing)."""
    t = dense_times()
    q0, v0, a0 = sines(t)
    _, v, a = JointMotion.smoothing(t, q0, ("knee",), cutoff_hz=20.0).evaluate(t)
    ev = np.abs(v[:, 0] - v0) / np.abs(v0).max()
    ea = np.abs(a[:, 0] - a0) / np.abs(a0).max()
    inner = (t >= t[0] + 1 / 20) & (t <= t[-1] - 1 / 20)
    assert ev[inner].max() < 0.005 and ea[inner].max() < 0.01
    assert ev.max() < 0.08 and ea.max() < 0.40


def test_smoothing_beats_finite_differences_on_noisy_samples():
    """0.2 deg Gaussian noise at 500 Hz.  RMS acceleration error of the smoothing spline
    (f_c = 20 Hz) vs the naive central second difference: the ratio must be >= 5 (measured
    ~100)."""
    rng = np.random.default_rng(7)
    t = dense_times()
    q0, _, a0 = sines(t)
    y = q0 + math.radians(0.2) * rng.standard_normal(t.size)
    _, _, a = JointMotion.smoothing(t, y, ("knee",), cutoff_hz=20.0).evaluate(t)
    dt = 1 / FS
    a_fd = (y[2:] - 2 * y[1:-1] + y[:-2]) / dt**2
    rms_fd = np.sqrt(np.mean((a_fd - a0[1:-1]) ** 2))
    rms_s = np.sqrt(np.mean((a[1:-1, 0] - a0[1:-1]) ** 2))
    ratio = rms_fd / rms_s
    assert ratio >= 5, f"smoothing {rms_s:.3g} vs finite differences {rms_fd:.3g} rad/s^2"


def test_smoothing_argument_errors():
    t = dense_times(0.1)
    y = np.sin(t)
    with pytest.raises(InputError, match="exactly one"):
        JointMotion.smoothing(t, y, ("knee",))
    with pytest.raises(InputError, match="exactly one"):
        JointMotion.smoothing(t, y, ("knee",), cutoff_hz=10, smoothing=1e-9)
    with pytest.raises(InputError, match="Nyquist"):
        JointMotion.smoothing(t, y, ("knee",), cutoff_hz=300)
    with pytest.raises(InputError, match="at least"):
        JointMotion.smoothing(t[:5], y[:5], ("knee",), cutoff_hz=10)
    # lam given directly equals the cut-off form
    dt = 1 / FS
    lam = 1 / (dt * (2 * np.pi * 20) ** 6)
    a = JointMotion.smoothing(t, y, ("knee",), cutoff_hz=20).evaluate(t)[0]
    b = JointMotion.smoothing(t, y, ("knee",), smoothing=lam).evaluate(t)[0]
    np.testing.assert_allclose(a, b, atol=1e-12)


# --- stacking, sampling ----------------------------------------------------------------


def test_stack_combines_motions_on_the_common_range():
    tk = np.linspace(0, 0.3, 10)
    leg = JointMotion.cubic_spline(tk, np.column_stack([tk, tk**2]), ("knee", "hip"))

    def lin(t):
        return (np.column_stack([2 * t]), np.full((t.size, 1), 2.0), np.zeros((t.size, 1)))

    extra = JointMotion.analytic(lin, ("left_elbow",), 0.1, 0.5)
    both = JointMotion.stack([leg, extra])
    assert both.joint_names == ("knee", "hip", "left_elbow")
    assert (both.t_start, both.t_end) == (0.1, 0.3)
    t = np.linspace(0.1, 0.3, 7)
    q, v, a = both.evaluate(t)
    ql, vl, al = leg.evaluate(t)
    np.testing.assert_array_equal(q[:, :2], ql)
    np.testing.assert_array_equal(a[:, :2], al)
    np.testing.assert_allclose(q[:, 2], 2 * t)
    np.testing.assert_allclose(v[:, 2], 2.0)
    tr = both.sample(t)
    assert tr.joint_names == both.joint_names and tr.q.shape == (7, 3)
    with pytest.raises(InputError, match="duplicate"):
        JointMotion.stack([leg, leg])
    with pytest.raises(InputError, match="overlap"):
        JointMotion.stack([leg, JointMotion.analytic(lin, ("left_elbow",), 0.4, 0.5)])


def test_time_order_errors_read_alike_in_every_reader(tmp_path):
    """Splines, kinematics files and force-plate records check time order with one function:
    the same message, with plain numbers (numpy 2's repr would print np.float64(...))."""
    from avianid.kinematics import read_kinematics
    from avianid.kinematics.force_plate_file import read_force_plate

    expected = "time must increase strictly; duplicate time 0.02 s after 0.02 s"
    t = np.array([0.0, 0.01, 0.02, 0.02, 0.04, 0.05])
    with pytest.raises(InputError) as spline:
        JointMotion.cubic_spline(t, np.zeros((6, 1)), ("knee",), source="x.csv")
    kin = tmp_path / "k.csv"
    kin.write_text("# species: Numida meleagris\n# convention: anatomical\n# angle_unit: deg\n"
                   "# provenance: reconstructed\n# source: test\ntime_s,toe,ankle,knee,hip\n"
                   + "".join(f"{x},70,95,95,72\n" for x in t), encoding="utf-8")
    with pytest.raises(InputError) as kfile:
        read_kinematics(kin)
    plate = tmp_path / "p.csv"
    plate.write_text("time_s,fx_n,fy_n\n" + "".join(f"{x},1,2\n" for x in t), encoding="utf-8")
    with pytest.raises(InputError) as pfile:
        read_force_plate(plate)
    for err in (spline, kfile, pfile):
        assert err.value.message == expected, err.value
        assert err.value.row == 4
    assert (kfile.value.field, pfile.value.field) == ("time_s", "time_s")


def test_the_api_takes_numbers_in_seconds_with_clear_errors():
    """JointMotion's constructors check what the file reader checks: numbers, and a time
    axis in seconds (milliseconds give a take-off a million times too slow); sample() and
    evaluate() name t for times that are not numbers."""
    t = np.linspace(0.0, 0.2, 11)
    q = np.zeros((11, 1))
    with pytest.raises(InputError, match="milliseconds") as err:
        JointMotion.cubic_spline(1000.0 * t, q, ("knee",))
    assert err.value.field == "t"
    with pytest.raises(InputError, match="must be numbers") as err:
        JointMotion.cubic_spline(["a"] * 11, q, ("knee",))
    assert err.value.field == "t"
    motion = JointMotion.cubic_spline(t, q, ("knee",))
    for call in (motion.sample, motion.evaluate):
        with pytest.raises(InputError, match="must be times") as err:
            call(np.array(["a"]))
        assert err.value.field == "t"
