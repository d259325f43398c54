"""Pinocchio perch and ground models: statics against closed forms, a hand-derived
two-link case, and perch/ground consistency."""

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import G
from avianid.errors import UnknownNameError
from avianid.model import build_model, load_bird, load_urdf, urdf_path

from .conftest import SPECIES

VARIANTS = [
    dict(),
    dict(wings=False),
    dict(massive_legs=True),
    dict(slenderness=3.0),
    dict(cog_shift_m=0.007),
]
CROUCH = {"tmt": 1.2, "ankle": -1.9, "knee": 2.0, "hip": -1.9}


def _random_pose(bird, rng):
    q = bird.configuration(CROUCH)
    for name in bird.joint_names:
        if name not in CROUCH:
            lo, hi = bird.model.lowerPositionLimit[bird.joint_q_index(name)], \
                bird.model.upperPositionLimit[bird.joint_q_index(name)]
            q[bird.joint_q_index(name)] = rng.uniform(lo, hi)
        else:
            q[bird.joint_q_index(name)] += rng.uniform(-0.3, 0.3)
    return q


@pytest.mark.parametrize("species", SPECIES)
@pytest.mark.parametrize("opts", VARIANTS,
                         ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "default")
def test_static_root_reaction_is_weight_and_its_moment(species, opts):
    bird = load_bird(species, "ground", **opts)
    rng = np.random.default_rng(7)
    m = bird.total_mass_kg
    assert m == pytest.approx(bird.morphology.mass_kg, rel=1e-12)
    for _ in range(5):
        q = _random_pose(bird, rng)
        q[:3] = rng.uniform(-0.1, 0.1, 3)
        zero = np.zeros(bird.model.nv)
        tau = pin.rnea(bird.model, bird.data, q, zero, zero)
        com = pin.centerOfMass(bird.model, bird.data, q)
        W = m * G
        assert tau[0] == pytest.approx(0.0, abs=1e-9 * W)
        assert tau[1] == pytest.approx(W, rel=1e-9)
        # moment about the contact (the root origin) = weight x CoG horizontal offset
        assert tau[2] == pytest.approx(W * (com[0] - q[0]), rel=1e-9, abs=1e-12 * W)


@pytest.mark.parametrize("species", SPECIES)
def test_perch_and_ground_models_agree_on_joint_torques(species):
    perch = load_bird(species, "perch")
    ground = load_bird(species, "ground")
    assert perch.joint_names == ground.joint_names
    rng = np.random.default_rng(3)
    q = _random_pose(perch, rng)
    v = rng.normal(size=perch.model.nv)
    a = rng.normal(size=perch.model.nv)
    tp = pin.rnea(perch.model, perch.data, q, v, a)
    z3 = np.zeros(3)
    tg = pin.rnea(ground.model, ground.data, np.r_[z3, q], np.r_[z3, v], np.r_[z3, a])
    np.testing.assert_allclose(tg[3:], tp, rtol=1e-10, atol=1e-12)


def test_bird_frames_and_configuration():
    bird = load_bird("guinea_fowl", "ground")
    for f in ("rear_toe", "front_toe", "perch_contact", "body_cog", "body"):
        assert f in bird.frames
    q = bird.configuration({"tmt": 1.0}, root=(0.1, 0.2, 0.3))
    assert q[:3].tolist() == [0.1, 0.2, 0.3] and q[bird.joint_q_index("tmt")] == 1.0
    with pytest.raises(UnknownNameError, match="valid: ankle, hip, knee"):
        bird.joint_q_index("knee2")
    pin.framesForwardKinematics(bird.model, bird.data, bird.configuration())
    # With all joints at zero every leg segment lies along the foot's +x axis.
    hip = bird.data.oMi[bird.model.getJointId("hip")].translation
    morph = bird.morphology
    assert hip[0] == pytest.approx(morph.tarsometatarsus_m + morph.tibiotarsus_m + morph.femur_m)
    rear = bird.data.oMf[bird.frames["rear_toe"]].translation
    front = bird.data.oMf[bird.frames["front_toe"]].translation
    assert rear[0] == pytest.approx(morph.rear_toe_x_m) and front[0] == pytest.approx(morph.front_toe_x_m)


def test_committed_urdf_file_loads_through_load_urdf():
    bird = load_urdf(urdf_path("diamond_dove"), "perch")
    assert bird.model.nq == 16


TWO_LINK = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="tip">
    <inertial><origin xyz="0 0 0"/><mass value="{m}"/>
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="{l1} 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tipj" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="{l2} 0 0"/></joint>
</robot>
"""


def test_point_mass_on_massless_two_link_leg_matches_hand_derivation():
    m, l1, l2 = 0.7, 0.3, 0.2
    bird = build_model(TWO_LINK.format(m=m, l1=l1, l2=l2), "perch")
    rng = np.random.default_rng(0)
    for _ in range(10):
        q1, q2, v1, v2, a1, a2 = rng.uniform(-1.5, 1.5, 6)
        tau = pin.rnea(bird.model, bird.data, np.array([q1, q2]), np.array([v1, v2]),
                       np.array([a1, a2]))
        c2, s2 = np.cos(q2), np.sin(q2)
        c1, c12 = np.cos(q1), np.cos(q1 + q2)
        M11 = m * (l1**2 + l2**2 + 2 * l1 * l2 * c2)
        M12 = m * (l2**2 + l1 * l2 * c2)
        M22 = m * l2**2
        h = m * l1 * l2 * s2
        g1 = m * G * (l1 * c1 + l2 * c12)
        g2 = m * G * l2 * c12
        t1 = M11 * a1 + M12 * a2 - h * (2 * v1 * v2 + v2**2) + g1
        t2 = M12 * a1 + M22 * a2 + h * v1**2 + g2
        np.testing.assert_allclose(tau, [t1, t2], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("kw, field", [
    (dict(wings="no"), "wings"), (dict(wings=1), "wings"), (dict(massive_legs="false"), "massive_legs"),
    (dict(slenderness="slim"), "slenderness"), (dict(cog_shift_m=float("nan")), "cog_shift_m"),
])
def test_model_options_of_the_wrong_type_are_refused(kw, field):
    """A string flag would count as true ("no" built the winged model): flags must be bools,
    numbers numbers; numpy bools are bools."""
    from avianid.errors import InputError
    from avianid.model.urdf import ModelVariant

    with pytest.raises(InputError) as err:
        ModelVariant(**kw)
    assert err.value.field == field
    assert ModelVariant(wings=np.bool_(False), massive_legs=np.bool_(True)) == ModelVariant(
        wings=False, massive_legs=True)


@pytest.mark.parametrize("species", ["guinea_fowl", "diamond_dove"])
def test_info_gives_the_body_of_the_wingless_model_too(species):
    """The wingless model (ground runs' default) lumps the wings into the body: its body
    mass is the winged body's plus both wings (legs massless: the whole bird), and its
    inertia about the body CoG exceeds the winged body's (parallel-axis terms added)."""
    from avianid.jobs.model_info import model_info

    info = model_info(species)
    nw = load_bird(species, "ground", wings=False)
    assert info["body_mass_kg_no_wings"] == pytest.approx(
        info["body_mass_kg"] + 2 * info["wing_mass_kg_each"], rel=1e-12)
    assert info["body_mass_kg_no_wings"] == pytest.approx(pin.computeTotalMass(nw.model), rel=1e-12)
    assert all(a > b for a, b in zip(info["body_inertia_about_cog_kg_m2_no_wings"],
                                      info["body_inertia_about_cog_kg_m2"], strict=True))
