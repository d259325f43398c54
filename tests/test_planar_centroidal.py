"""The vectorised planar route of the prescribed whole-body quantities against Pinocchio's
node-by-node route (``computeCentroidalMomentumTimeVariation`` and frame kinematics)."""

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import G
from avianid.kinematics.trials import DEFAULT_TRIALS, load_trial
from avianid.model.bird import load_bird
from avianid.simulate import centroidal
from avianid.simulate.centroidal import PLANAR_MIN_NODES, _Engine
from avianid.simulate.planar_centroidal import planar_tree
from tests.test_simulate import LEG, _inertial, _joint, leg_xml, planar_model

TOES = ("rear_toe", "front_toe")


class Waves:
    """Seeded sums of sines on every joint: rates and accelerations exact."""

    def __init__(self, names, seed=3, t_end=0.2):
        rng = np.random.default_rng(seed)
        self.joint_names = tuple(names)
        n = len(names)
        self.q0 = rng.uniform(-1.0, 1.0, n)
        self.amp = rng.uniform(0.2, 0.8, (2, n))
        self.w = rng.uniform(5.0, 40.0, (2, n))
        self.t_start, self.t_end = 0.0, t_end

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)[:, None, None]
        arg = self.w * t
        q = self.q0 + np.sum(self.amp * np.sin(arg), axis=1)
        v = np.sum(self.amp * self.w * np.cos(arg), axis=1)
        a = -np.sum(self.amp * self.w**2 * np.sin(arg), axis=1)
        return q, v, a


def both_routes(model, motion, body_frame, times):
    """(planar route, Pinocchio route) of the engine's prescribed quantities at times."""
    eng = _Engine(model, motion, TOES, body_frame)
    assert eng._tree is not None, "expected a planar tree"
    planar = eng.prescribed(times, body=True)
    eng._tree = None  # the node-by-node Pinocchio route
    return planar, eng.prescribed(times, body=True)


def assert_routes_agree(planar, pin_route, rtol=1e-10):
    # per column against the column's own scale, floored at 1e-3 in the column's SI unit:
    # Pinocchio's I_G' is the difference of two momentum rates of order 10 (rounding 1e-14),
    # 1e-14 where the inertia is constant (one massive body); the other columns agree to ~1e-15
    scale = np.maximum(np.max(np.abs(pin_route.p), axis=0), 1e-3)
    assert np.max(np.abs(planar.p - pin_route.p) / scale) <= rtol
    np.testing.assert_allclose(planar.geo, pin_route.geo, rtol=0, atol=1e-13)
    np.testing.assert_allclose(planar.body, pin_route.body, rtol=0, atol=1e-12)


def rotated_leg_xml() -> str:
    """The test leg with a knee placement turned about z, toes on a moving digit link and
    a body frame turned about z (every placement term of the planar route)."""
    xml = leg_xml(toes_on_digits=True)
    knee = _joint("knee", "shank", "thigh", "0.1 0 0")
    turned = knee.replace('<origin xyz="0.1 0 0"/>', '<origin xyz="0.1 0.02 0" rpy="0 0 0.4"/>')
    assert turned != knee
    frame = ('<link name="head">' + _inertial(0.02, "0 0 0") + "</link>"
             '<joint name="neck" type="fixed"><parent link="body"/><child link="head"/>'
             '<origin xyz="0.03 0.04 0" rpy="0 0 -0.7"/></joint>')
    return xml.replace(knee, turned).replace("</robot>", frame + "</robot>")


@pytest.mark.parametrize("xml, joints, body", [
    (leg_xml(), LEG, "body"),
    (leg_xml(toes_on_digits=True), ("toe_joint",) + LEG, "body"),
    (rotated_leg_xml(), ("toe_joint",) + LEG, "head"),
])
def test_planar_route_matches_pinocchio_on_test_legs(xml, joints, body):
    times = np.linspace(0.0, 0.2, 57)
    planar, pin_route = both_routes(planar_model(xml), Waves(joints), body, times)
    assert_routes_agree(planar, pin_route)


@pytest.mark.parametrize("variant", [{}, {"massive_legs": True}, {"cog_shift_m": 0.01}])
def test_planar_route_matches_pinocchio_on_the_bundled_guinea_fowl(variant):
    bird = load_bird("guinea_fowl", "ground", wings=False, **variant)
    motion = load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits()).motion
    times = np.linspace(motion.t_start, motion.t_end, 301)
    assert_routes_agree(*both_routes(bird.model, motion, "body_cog", times))


def _root_with(placement: pin.SE3) -> pin.Model:
    """The test leg on a composite root whose RZ joint sits at ``placement``."""
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ(), placement)
    model = pin.buildModelFromXML(leg_xml(), root)
    model.gravity = pin.Motion(np.array([0.0, -G, 0.0]), np.zeros(3))
    return model


def test_models_with_out_of_plane_joints_take_pinocchio():
    assert planar_tree(planar_model(leg_xml(wing=True))) is None
    assert planar_tree(load_bird("guinea_fowl", "ground", wings=True).model) is None
    assert planar_tree(load_bird("guinea_fowl", "ground", wings=False).model) is not None
    knee = _joint("knee", "shank", "thigh", "0.1 0 0")
    for changed in (knee.replace('<origin xyz="0.1 0 0"/>', '<origin xyz="0.1 0 0" rpy="3.14159 0 0"/>'),
                    knee.replace('type="revolute"', 'type="prismatic"').replace('axis xyz="0 0 1"',
                                                                               'axis xyz="1 0 0"')):
        assert changed != knee
        assert planar_tree(planar_model(leg_xml().replace(knee, changed))) is None
    # a contact frame turned out of the plane, and a root whose frame is
    model = planar_model(leg_xml())
    toe = model.getFrameId("front_toe")
    model.frames[toe].placement = pin.SE3(pin.utils.rotate("x", 0.3), np.zeros(3))
    assert planar_tree(model) is not None and planar_tree(model, [toe]) is None
    tilted = _root_with(pin.SE3(pin.utils.rotate("x", 0.3), np.zeros(3)))
    assert planar_tree(tilted) is None
    # a root turned in the plane: its frame at zero coordinates is the tree's first placement
    turned = planar_tree(_root_with(pin.SE3(pin.utils.rotate("z", 0.5), np.array([0.2, 0.1, 0.0]))))
    assert turned.offsets[0] == pytest.approx(0.2 + 0.1j) and turned.angles[0] == pytest.approx(0.5)


def test_a_few_nodes_take_pinocchio_and_many_the_planar_route(monkeypatch):
    bird = load_bird("guinea_fowl", "ground", wings=False)
    motion = load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits()).motion
    eng = _Engine(bird.model, motion, TOES, "body_cog")

    def refused(*args):
        raise AssertionError("the planar route was taken")

    monkeypatch.setattr(centroidal, "planar_centroidal", refused)
    few = np.linspace(motion.t_start, motion.t_end, PLANAR_MIN_NODES - 1)
    assert eng.prescribed(few, body=True).p.shape == (PLANAR_MIN_NODES - 1, 10)
    with pytest.raises(AssertionError, match="planar route"):
        eng.prescribed(np.linspace(motion.t_start, motion.t_end, PLANAR_MIN_NODES))
