"""Tests of the dynamic actuation modes (avianid.dynamics.actuation, simulate(actuation=...)) and of
the joint-compliance experiment (avianid.studies.joint_compliance, avianid.viz.compliance).

Independent references: the kinematic (prescribed-joint) engine, which shares no code with
the full-forward-dynamics path; Pinocchio's own CRBA / RNEA / energies and frame Jacobians
for balances computed here; closed forms for the torque laws.  The bird is the guinea fowl
(massless legs, the paper's default) on the made-up synthetic extension, cut short after
take-off to keep the runs quick.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import LEG_JOINTS, G
from avianid.dynamics import (
    Actuation,
    PassiveJoint,
    drive_torque,
    fastest_time_scale_s,
    passive_torque,
    tracking_error_summary,
)
from avianid.dynamics.actuation import critical_damping
from avianid.errors import InputError, SimulationError, UnknownNameError
from avianid.kinematics import JointMotion
from avianid.kinematics.synthetic import _SYNTHETIC, synthetic_motion
from avianid.model import load_bird
from avianid.simulate import SimulationSettings, simulate

ADAPTIVE = SimulationSettings(integrator="adaptive", t_end_s=0.1)


@pytest.fixture(scope="module")
def bird():
    return load_bird("guinea_fowl", "ground", wings=False)


@pytest.fixture(scope="module")
def motion():
    return synthetic_motion("ground")


@pytest.fixture(scope="module")
def rigid(bird, motion):
    return simulate(bird.model, motion, "firm", settings=ADAPTIVE)


def held(pose=None, t_end=0.05):
    """The synthetic crouch held still (zero velocity and acceleration)."""
    q0 = np.array([(pose or _SYNTHETIC["ground"][0])[j] for j in LEG_JOINTS])

    def f(t):
        n = len(t)
        z = np.zeros((n, 4))
        return np.tile(q0, (n, 1)), z, z.copy()

    return JointMotion.analytic(f, LEG_JOINTS, 0.0, t_end)


def dipped(eps=0.01, tc=0.03, sigma=0.006, duration=0.15, span=0.25):
    """Made up (not a bird's motion): the synthetic half-cosine extension plus
    eps * exp(-((t - tc) / sigma)^2) of the same pose change, a brief dip of the leg's
    acceleration that makes the rigid model stutter on firm ground (not on soft)."""
    start, end = _SYNTHETIC["ground"][:2]
    q0 = np.array([start[j] for j in LEG_JOINTS])
    dq = np.array([end[j] for j in LEG_JOINTS]) - q0
    w = math.pi / duration

    def legs(t):
        moving = t < duration
        ph = w * np.minimum(t, duration)
        s = 0.5 * (1 - np.cos(ph))
        v = np.where(moving, 0.5 * w * np.sin(ph), 0.0)
        a = np.where(moving, 0.5 * w * w * np.cos(ph), 0.0)
        u = (t - tc) / sigma
        f = np.exp(-u * u)
        s, v, a = s + eps * f, v - eps * 2 * u / sigma * f, a + eps * (4 * u * u - 2) / sigma**2 * f
        return q0 + dq * s[:, None], dq * v[:, None], dq * a[:, None]

    return JointMotion.analytic(legs, LEG_JOINTS, 0.0, span)


def take_off_change(run, ref):
    a, b = run.summary, ref.summary
    return 100 * abs(a.take_off_speed_m_s / b.take_off_speed_m_s - 1), abs(
        a.take_off_angle_deg - b.take_off_angle_deg
    )


# ------------------------------------------------------------------ parameters and laws


def test_actuation_parameters_are_checked_where_they_enter():
    with pytest.raises(UnknownNameError, match="pd"):
        Actuation("stiff")
    with pytest.raises(InputError) as err:
        Actuation("pd")
    assert err.value.field == "stiffness"
    with pytest.raises(InputError) as err:
        Actuation.elastic(-5.0)
    assert err.value.field == "stiffness"
    with pytest.raises(InputError) as err:
        Actuation.pd(100.0, -1.0)
    assert err.value.field == "damping"
    with pytest.raises(InputError, match="kinematic mode takes no stiffness"):
        Actuation("kinematic", stiffness=10.0)
    with pytest.raises(InputError) as err:
        Actuation.pd({"hip": 10.0, "knee": float("nan")})
    assert err.value.field == "stiffness"
    with pytest.raises(InputError) as err:
        Actuation.pd(10.0, damping_ratio=-0.1)
    assert err.value.field == "damping_ratio"
    with pytest.raises(InputError) as err:
        PassiveJoint("toe_ip", 0.0)
    assert err.value.field == "stiffness_n_m_per_rad"
    # per-joint mappings are frozen by value: equal inputs, equal (hashable) objects
    a = Actuation.pd({"knee": 2.0, "hip": 1.0})
    assert a == Actuation.pd({"hip": 1.0, "knee": 2.0}) and hash(a) == hash(
        Actuation.pd({"hip": 1.0, "knee": 2.0})
    )
    assert a.stiffness == (("hip", 1.0), ("knee", 2.0))


def test_per_joint_values_must_name_every_driven_joint(bird):
    motion = held()
    with pytest.raises(InputError, match="hip") as err:
        simulate(bird.model, motion, "firm", actuation=Actuation.pd({"tmt": 1e3, "ankle": 1e3, "knee": 1e3}))
    assert err.value.field == "stiffness"
    with pytest.raises(UnknownNameError, match="elbow"):
        simulate(
            bird.model, motion, "firm", actuation=Actuation.pd({**{j: 1e3 for j in LEG_JOINTS}, "elbow": 1.0})
        )
    with pytest.raises(UnknownNameError, match="toe_ip"):
        simulate(bird.model, motion, "firm", passive_joints=[PassiveJoint("toe_ip", 1.0)])


def test_torque_laws_and_time_scale_closed_forms():
    assert drive_torque(1.0, 2.0, 0.5, 1.0, 10.0, 3.0, 0.25) == pytest.approx(0.25 + 5.0 + 3.0)
    assert passive_torque(0.3, -2.0, 4.0, 0.5, 0.1) == pytest.approx(-0.8 + 1.0)
    np.testing.assert_allclose(critical_damping([4.0, 9.0], [1.0, 4.0]), [4.0, 12.0])
    # undamped: 1 / omega; overdamped: 1 / fast root of I s^2 + c s + k
    assert fastest_time_scale_s(100.0, 0.0, 1.0) == pytest.approx(0.1)
    c, k, inertia = 50.0, 100.0, 1.0
    fast = (c + math.sqrt(c * c - 4 * inertia * k)) / (2 * inertia)
    assert fastest_time_scale_s([k, 1.0], [c, 0.0], [inertia, 1.0]) == pytest.approx(1 / fast)
    rms, worst = tracking_error_summary(np.arange(4.0), np.radians([[1.0], [-3.0], [9.0], [100.0]]), 2.0)
    assert rms == pytest.approx(math.sqrt((1 + 9 + 81) / 3)) and worst == pytest.approx(9.0)


def test_massless_free_joints_need_a_rotor_inertia(bird, motion):
    with pytest.raises(InputError, match="singular") as err:
        simulate(bird.model, motion, "firm", settings=ADAPTIVE, actuation=Actuation.pd(1e3, armature_kg_m2=0.0))
    assert err.value.field == "armature_kg_m2"


# ------------------------------------------------------------------ convergence to the rigid model


@pytest.fixture(scope="module")
def pd_runs(bird, motion):
    return {1e3: simulate(bird.model, motion, "firm", settings=ADAPTIVE, actuation=Actuation.pd(1e3))}


def test_pd_tracking_converges_to_the_kinematic_result():
    """Rising gains (with and without the fixed-foot feed-forward): the take-off speed and
    angle differences from the kinematic run (a separate engine) fall monotonically, and
    from K_p = 1e4 N m/rad (2000 m g L_max per rad) on they are inside the paper's tuned-PD
    figures (< 0.2 %, < 0.1 deg); so does the tracking error."""
    from avianid.studies.joint_compliance import pd_convergence_study

    doc = pd_convergence_study("synthetic", gains_n_m_per_rad=(1e2, 1e3, 1e4), t_end_s=0.1)
    json.dumps(doc)
    for ff in (False, True):
        rows = [e for e in doc["runs"] if e["feedforward"] == ff]
        assert [e["gain_n_m_per_rad"] for e in rows] == [1e2, 1e3, 1e4]
        dv = [abs(e["take_off_speed_change_percent"]) for e in rows]
        da = [abs(e["take_off_angle_change_deg"]) for e in rows]
        assert dv[0] > dv[1] > dv[2] and da[0] > da[1] > da[2]
        assert dv[2] < 0.2 and da[2] < 0.1
        assert dv[0] > 1.0 or da[0] > 1.0  # soft gains do change the jump: the test can fail
        rms = [e["tracking_rms_deg"] for e in rows]
        assert rms[0] > rms[1] > rms[2] > 0 and rms[2] < 0.05
    assert doc["monotonic"] == {"pd": True, "pd+ff": True}
    assert doc["within_paper_figures_from_n_m_per_rad"] == {"pd": 1e4, "pd+ff": 1e4}
    # the feed-forward tracks closer at the same gain
    ff, plain = (
        next(e for e in doc["runs"] if e["feedforward"] == f and e["gain_n_m_per_rad"] == 1e4)
        for f in (True, False)
    )
    assert ff["tracking_rms_deg"] < plain["tracking_rms_deg"]


def test_outputs_follow_the_torque_law(pd_runs, motion):
    """joint_torque and tracking_error recomputed from q, v and the motion (closed form of
    the PD law with the damping from each joint's locked inertia at the start)."""
    r = pd_runs[1e3]
    assert r.driven_joints == LEG_JOINTS and r.passive_joints == ()
    qr, vr, _ = (x[:, :4] for x in motion.evaluate(r.t))
    assert motion.joint_names[:4] == LEG_JOINTS
    cols = [r.coordinate_names.index(j) for j in LEG_JOINTS]
    np.testing.assert_allclose(r.tracking_error, qr - r.q[:, cols], atol=1e-12)
    # damping: K_d = 2 sqrt(K_p M_jj(q0)), armature included, at the start configuration
    model = load_bird("guinea_fowl", "ground", wings=False).model.copy()
    com = pin.centerOfMass(model, model.createData(), np.r_[0, 0, 0, qr[0]])
    model.armature[3:] = 1e-3 * r.total_mass_kg * (com[0] ** 2 + com[1] ** 2)
    M = pin.crba(model, model.createData(), np.r_[0, 0, 0, qr[0]])
    kd = 2 * np.sqrt(1e3 * np.diag(M)[3:])
    expected = 1e3 * (qr - r.q[:, cols]) + kd * (vr - r.v[:, cols])
    np.testing.assert_allclose(r.joint_torque, expected, rtol=1e-9, atol=1e-9)
    rms, worst = tracking_error_summary(r.t, r.tracking_error, r.summary.take_off_time_s)
    assert r.summary.tracking_rms_deg == pytest.approx(rms) and r.summary.tracking_max_deg == pytest.approx(
        worst
    )
    d = r.summary.to_dict()
    json.dumps(d)
    assert d["actuation"] == "pd" and d["tracking_rms_deg"] > 0


def test_very_stiff_series_elastic_joints_reproduce_the_rigid_stutter(bird):
    """On a motion that makes the rigid model stutter, springs of 1e5 N m/rad stutter at
    the same instant and take off with the same speed and angle."""
    motion = dipped()
    st = SimulationSettings(integrator="adaptive", t_end_s=0.1)
    ref = simulate(bird.model, motion, "firm", settings=st)
    assert ref.summary.stutter
    r = simulate(bird.model, motion, "firm", settings=st, actuation=Actuation.elastic(1e5))
    assert r.summary.stutter and len(r.summary.stutter_times_s) == len(ref.summary.stutter_times_s)
    assert abs(r.summary.stutter_times_s[0] - ref.summary.stutter_times_s[0]) < 2e-5
    dv, da = take_off_change(r, ref)
    assert dv < 0.05 and da < 0.02
    assert r.summary.tracking_max_deg < 0.01
    assert (
        abs(r.summary.peak_vertical_force_over_weight / ref.summary.peak_vertical_force_over_weight - 1) < 0.02
    )


def test_results_hardly_depend_on_the_rotor_inertia(bird, motion, pd_runs):
    """The regularising armature (default 1e-3 m r^2 ~ 4e-5 kg m^2 here): ten times
    smaller changes take-off speed by < 0.005 % and angle by < 0.001 deg at K_p = 1e3."""
    ref = pd_runs[1e3]
    q0 = np.r_[0.0, 0.0, 0.0, motion.evaluate(np.array([0.0]))[0][0, :4]]
    com = pin.centerOfMass(bird.model, bird.model.createData(), q0)
    arm = 1e-3 * ref.total_mass_kg * (com[0] ** 2 + com[1] ** 2)  # the default
    small = simulate(
        bird.model, motion, "firm", settings=ADAPTIVE, actuation=Actuation.pd(1e3, armature_kg_m2=0.1 * arm)
    )
    dv, da = take_off_change(small, ref)
    assert dv < 0.005 and da < 0.001


# ------------------------------------------------------------------ statics


def _contact_generalised_force(model, q, result, k):
    """sum_c J_c^T f_c from Pinocchio frame Jacobians (independent of the engine)."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    out = np.zeros(model.nv)
    for i, name in enumerate(result.contact_names):
        J = pin.getFrameJacobian(model, data, model.getFrameId(name), pin.LOCAL_WORLD_ALIGNED)
        out += J[0] * result.contact_force[k, i, 0] + J[1] * result.contact_force[k, i, 1]
    return out


def test_series_elastic_start_is_a_static_equilibrium_with_sag(bird):
    """Held crouch, soft springs: the start sags (q != q_ref), every generalised force
    balances (Pinocchio RNEA of gravity = spring torques + J^T f), the ground carries the
    weight, and the bird stays at rest."""
    k = 50.0
    r = simulate(
        bird.model,
        held(),
        "firm",
        settings=SimulationSettings(integrator="adaptive", t_end_s=0.03),
        actuation=Actuation.elastic(k),
    )
    model = bird.model.copy()
    model.gravity = pin.Motion(np.array([0.0, -G, 0.0]), np.zeros(3))
    q = r.q[0]
    q_ref = np.array([_SYNTHETIC["ground"][0][j] for j in LEG_JOINTS])
    sag = q_ref - q[3:]
    assert np.max(np.abs(sag)) > 5e-3
    gravity = pin.rnea(model, model.createData(), q, np.zeros(model.nv), np.zeros(model.nv))
    jtf = _contact_generalised_force(model, q, r, 0)
    tau = np.r_[0.0, 0.0, 0.0, k * sag]
    weight = r.total_mass_kg * G
    np.testing.assert_allclose(gravity[1:], (tau + jtf)[1:], atol=1e-8 * weight)
    assert r.grf[0, 1] == pytest.approx(weight, rel=1e-9)
    assert np.max(np.abs(r.v)) < 1e-6 and np.max(np.abs(r.q - q)) < 1e-8


def test_feedforward_springs_do_not_sag(bird):
    """Pre-tensioned by the fixed-foot inverse dynamics, the same soft springs hold the
    crouch exactly: the equilibrium is the reference posture."""
    r = simulate(
        bird.model,
        held(),
        "firm",
        settings=SimulationSettings(integrator="adaptive", t_end_s=0.01),
        actuation=Actuation.elastic(50.0, feedforward=True),
    )
    q_ref = np.array([_SYNTHETIC["ground"][0][j] for j in LEG_JOINTS])
    np.testing.assert_allclose(r.q[0, 3:], q_ref, atol=1e-9)
    assert r.summary.tracking_max_deg < 1e-6


# ------------------------------------------------------------------ integrators


def test_rk4_agrees_with_the_stiff_integrator_below_its_stability_limit(bird, motion):
    """RK4 is explicit: with 10x the default rotor inertia (fastest mode ~3e5 /s) it is
    stable at 4e-6 s and agrees with Radau; at 2e-5 s it blows up, loudly."""
    act = Actuation.pd(1e3, armature_kg_m2=4e-4)
    span = dict(t_end_s=0.01, output_step_s=1e-3)
    # a tight Radau for the 1e-9 comparison (its default tolerances are looser)
    tight = dict(rtol=1e-7, atol=1e-9)
    ref = simulate(
        bird.model, motion, "firm", settings=SimulationSettings(integrator="adaptive", **span, **tight),
        actuation=act,
    )
    r = simulate(
        bird.model,
        motion,
        "firm",
        settings=SimulationSettings(integrator="rk4", dt_s=4e-6, **span),
        actuation=act,
    )
    np.testing.assert_allclose(r.q, ref.q, atol=1e-9)
    np.testing.assert_allclose(r.grf, ref.grf, atol=1e-5 * r.total_mass_kg * G)
    with pytest.raises(SimulationError) as err:
        simulate(
            bird.model,
            motion,
            "firm",
            settings=SimulationSettings(integrator="rk4", dt_s=2e-5, **span),
            actuation=act,
        )
    assert err.value.time is not None and err.value.time < 0.01


# ------------------------------------------------------------------ sweep and experiment


def test_sweep_ground_case_with_actuation_and_foot(bird, motion):
    """The sweep's new parameters reach simulate(): a case equals the direct run."""
    from avianid.studies import sweep

    spec = sweep.spec_from_dict(
        {
            "job": "ground",
            "base": {
                "kinematics": "synthetic",
                "integrator": "adaptive",
                "t_end_s": 0.1,
                "actuation": "elastic",
                "joint_stiffness": 1e3,
            },
            "case": [{"label": "stiff springs"}],
        }
    )
    out = sweep.run_ground_case(spec.cases[0].params)
    direct = simulate(bird.model, motion, "firm", settings=ADAPTIVE, actuation=Actuation.elastic(1e3))
    assert out["take_off_speed_m_s"] == pytest.approx(direct.summary.take_off_speed_m_s, rel=1e-12)
    assert out["actuation"] == "elastic" and out["tracking_rms_deg"] > 0
    # without an integrator the case is the ground job's dynamic run: the adaptive one
    auto = sweep.spec_from_dict(
        {
            "job": "ground",
            "base": {"kinematics": "synthetic", "t_end_s": 0.1, "actuation": "elastic", "joint_stiffness": 1e3},
            "case": [{"label": "stiff springs, integrator left to the job"}],
        }
    )
    assert auto.cases[0].params == spec.cases[0].params  # the case run above, same id
    assert auto.cases[0].case_id == spec.cases[0].case_id
    bad = sweep.spec_from_dict(
        {
            "job": "ground",
            "base": {"kinematics": "synthetic", "actuation": "pd"},
            "case": [{"label": "no gains"}],
        }
    )
    with pytest.raises(InputError, match="joint_stiffness"):
        sweep.run_ground_case(bad.cases[0].params)
    with pytest.raises(InputError) as err:
        sweep.spec_from_dict(
            {"job": "ground", "base": {"kinematics": "synthetic", "foot": "webbed"}, "case": [{"label": "x"}]}
        )
    assert err.value.field == "foot"


def test_joint_compliance_experiment_and_figure():
    """Bookkeeping of the experiment on the made-up stuttering motion (two spring
    stiffnesses, both spring variants, one foot): JSON-ready, the rigid model stutters,
    the findings are read off the runs, and the figure plots those numbers."""
    from avianid.studies.joint_compliance import joint_compliance_experiment
    from avianid.viz.compliance import plot_joint_compliance

    doc = joint_compliance_experiment(
        dipped(), joint_stiffness_over_mgl=(2.0, 1000.0), foot_stiffness_n_m_per_rad=(4.0,), t_end_s=0.1
    )
    json.dumps(doc)
    assert doc["rigid"]["stutter"] and doc["rigid"]["post_touch_down_peak_over_weight"] > 1.0
    entries = doc["joint_compliance"]
    assert [(e["springs"], e["stiffness_over_mgl"]) for e in entries] == [
        ("sagging", 1000.0),
        ("sagging", 2.0),
        ("preloaded", 1000.0),
        ("preloaded", 2.0),
    ]
    mgl = doc["inputs"]["mass_kg"] * G * doc["inputs"]["leg_length_max_m"]
    assert entries[0]["stiffness_n_m_per_rad"] == pytest.approx(1000.0 * mgl)
    assert mgl == pytest.approx(1.42 * G * (0.100 + 0.130 + 0.075 + 0.055))
    f = doc["findings"]
    assert f["stutter_rigid"] is True
    for variant in ("sagging", "preloaded"):
        stiff, soft = (e for e in entries if e["springs"] == variant)
        got = f["joint_springs"][variant]
        assert got["stutter"] == {"1000": stiff["stutter"], "2": soft["stutter"]}
        expected = None
        if not soft["stutter"]:
            expected = soft["stiffness_n_m_per_rad"] if stiff["stutter"] else stiff["stiffness_n_m_per_rad"]
        assert got["stutter_free_below_n_m_per_rad"] == expected
    # soft plain springs sag the crouch: the jump really changes
    assert abs(entries[1]["take_off_speed_change_percent"]) > 1.0
    assert doc["articulated_foot"][0]["passive_joint_max_deg"] > 0
    fig = plot_joint_compliance(doc)
    ax = fig.axes[1]
    line = next(a for a in ax.get_lines() if a.get_gid() == "peak:preloaded")
    np.testing.assert_allclose(line.get_ydata(), [e["peak_vertical_force_over_weight"] for e in entries[2:]])
    np.testing.assert_allclose(line.get_xdata(), [1000.0, 2.0])


def test_experiment_applies_its_rotor_inertia_to_every_free_joint():
    """armature_kg_m2 reaches the series-elastic and the foot runs (a 100x larger rotor
    inertia changes both take-offs) and is recorded in the inputs."""
    from avianid.studies.joint_compliance import joint_compliance_experiment

    kw = dict(joint_stiffness_over_mgl=(20.0,), foot_stiffness_n_m_per_rad=(4.0,), spring_variants=("sagging",),
              t_end_s=0.1)
    base = joint_compliance_experiment(dipped(), **kw)
    heavy = joint_compliance_experiment(dipped(), armature_kg_m2=1e-3, **kw)
    assert heavy["inputs"]["armature"] == "0.001 kg m^2 per free joint"
    for key in ("joint_compliance", "articulated_foot"):
        a, b = base[key][0], heavy[key][0]
        assert abs(a["take_off_speed_m_s"] - b["take_off_speed_m_s"]) > 1e-4, key


def test_convergence_and_stutter_bookkeeping_on_made_up_rows():
    """The decision logic of the experiment on hand-made rows (no simulation): a failed or
    grounded run ends 'within the paper's figures' and is no cure of the stutter."""
    from avianid.studies.joint_compliance import summarise_findings, within_paper_figures_from

    def pd_row(k, dv=None, da=None):
        return {"gain_n_m_per_rad": k} if dv is None else {
            "gain_n_m_per_rad": k, "take_off_speed_change_percent": dv, "take_off_angle_change_deg": da}

    rows = [pd_row(1e2, 3.0, 1.0), pd_row(1e3, 0.1, 0.05), pd_row(1e4, 0.01, 0.01)]
    assert within_paper_figures_from(rows) == 1e3
    assert within_paper_figures_from([pd_row(1e3, 0.1, 0.05), pd_row(1e4, 0.01, 0.01), pd_row(1e5)]) is None
    assert within_paper_figures_from([pd_row(1e3, 0.1, 0.05), pd_row(1e4, 0.3, 0.01)]) is None

    def spring(k, stutter, took_off=True):
        return {"springs": "sagging", "stiffness_n_m_per_rad": k, "stiffness_over_mgl": k,
                "stutter": stutter, "took_off": took_off}

    rigid = {"stutter": True, "peak_vertical_force_over_weight": 20.0,
             "post_touch_down_peak_over_weight": 20.0, "rocking_switches": 2, "cop_travel_over_foot": 1.0}
    doc = {"inputs": {"spring_variants": ["sagging"]}, "rigid": rigid, "articulated_foot": [],
           "joint_compliance": [spring(2.0, False, took_off=False), spring(10.0, False), spring(50.0, True)]}
    assert summarise_findings(doc)["joint_springs"]["sagging"]["stutter_free_below_over_mgl"] is None
    doc["joint_compliance"][0] = spring(2.0, False)
    assert summarise_findings(doc)["joint_springs"]["sagging"]["stutter_free_below_over_mgl"] == 10.0


@pytest.mark.parametrize("mode", ["pd", "elastic", "feed-forward"])
def test_driven_runs_output_samples_at_once_equal_the_per_sample_pass(ground_birds, mode, monkeypatch):
    """PD and series-elastic joints (with and without a feed-forward) on the float path:
    the output pass on all samples at once (torque laws and contact loads on arrays, one
    stacked solve) against one engine
    evaluation per sample, every series within 1e-11 of its largest magnitude (the root
    accelerations within 1e-10: a stacked solve with the mass matrix against Pinocchio's
    ABA, on massless leg links carrying only their small rotor inertia; 1.7e-11 measured);
    the run itself (take-off, evaluations) is the same one."""
    import importlib

    from avianid.dynamics.actuation import Actuation
    from avianid.jobs.ground import run_ground

    from .conftest import assert_output_series_close

    run_module = importlib.import_module("avianid.simulate.multibody_run")
    bird, _, motion = ground_birds
    mgl = bird.total_mass_kg * G * bird.morphology.leg_length_max_m
    act = {"pd": Actuation.pd(1e4), "elastic": Actuation.elastic(10.0 * mgl),
           "feed-forward": Actuation.elastic(10.0 * mgl, feedforward=True)}[mode]

    def go():
        return run_ground(bird, motion, "firm", SimulationSettings(integrator="adaptive"),
                          actuation=act).simulation

    fast = go()
    monkeypatch.setattr(run_module._MultibodyRun, "_samples_at_once", run_module._MultibodyRun._samples)
    slow = go()
    assert_output_series_close(fast, slow, rtols={"root_acceleration": 1e-10})
    assert fast.summary.dynamics_evaluations == slow.summary.dynamics_evaluations
    assert fast.summary.take_off_speed_m_s == slow.summary.take_off_speed_m_s
