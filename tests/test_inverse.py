"""Perch inverse dynamics: momentum-rate identities, closed forms, scaling laws."""

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import G
from avianid.dynamics import support_reactions
from avianid.errors import InputError
from avianid.model import build_model, load_bird

from .conftest import SPECIES

CROUCH = {"tmt": 1.3, "ankle": -2.0, "knee": 2.0, "hip": -1.8}


@dataclass
class SineTrajectory:
    """Analytic joint motion q_j = c_j + A_j sin(w_j t + p_j) with exact v, a."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    joint_names: tuple


def sine_trajectory(bird, t, seed=0, amp=0.4):
    rng = np.random.default_rng(seed)
    k = len(bird.joint_names)
    c = np.array([CROUCH.get(n, 0.3) for n in bird.joint_names])
    A = rng.uniform(0.1, amp, k)
    w = rng.uniform(8, 25, k)
    p = rng.uniform(0, 2 * np.pi, k)
    arg = np.outer(t, w) + p
    return SineTrajectory(t, c + A * np.sin(arg), A * w * np.cos(arg), -A * w**2 * np.sin(arg),
                          bird.joint_names)


@pytest.mark.parametrize("species", SPECIES)
@pytest.mark.parametrize("opts", [dict(), dict(wings=False), dict(massive_legs=True)],
                         ids=["wings", "nowings", "massive"])
def test_reaction_equals_centroidal_momentum_rate_minus_weight(species, opts):
    bird = load_bird(species, "ground", **opts)
    traj = sine_trajectory(bird, np.linspace(0, 0.2, 41))
    r = support_reactions(bird, traj)
    m = bird.total_mass_kg
    z = np.zeros(3)
    for i in range(len(traj.t)):
        q, v, a = (np.r_[z, x[i]] for x in (traj.q, traj.v, traj.a))
        pin.computeCentroidalMomentumTimeVariation(bird.model, bird.data, q, v, a)
        dh = bird.data.dhg.vector  # (linear, angular) rate about the CoM, world axes
        scale = m * G
        np.testing.assert_allclose(r.force_world[i], dh[:2] + [0.0, m * G], rtol=1e-9,
                                   atol=1e-9 * scale)
        assert r.angular_momentum_rate[i] == pytest.approx(dh[5], rel=1e-9, abs=1e-9 * scale * 0.1)
        np.testing.assert_allclose(r.com_acceleration_world[i] * m, dh[:2], rtol=1e-9,
                                   atol=1e-9 * scale)


@pytest.mark.parametrize("species", SPECIES)
def test_reaction_matches_finite_difference_of_momentum(species):
    """Independent check: differentiate the momentum h(t) (from positions and velocities
    only) by central differences; error O(h^2) -> stated tolerance 1e-5 of the weight."""
    bird = load_bird(species, "ground")
    m = bird.total_mass_kg
    t = np.linspace(0.0, 0.2, 21)
    dt = 1e-5
    traj = sine_trajectory(bird, t, seed=2)
    r = support_reactions(bird, traj)
    z = np.zeros(3)

    def momentum(tt):
        tr = sine_trajectory(bird, np.array([tt]), seed=2)
        q, v = np.r_[z, tr.q[0]], np.r_[z, tr.v[0]]
        pin.computeCentroidalMomentum(bird.model, bird.data, q, v)
        com = bird.data.com[0]
        h = bird.data.hg.vector.copy()
        # angular momentum about the fixed contact origin: L_O = L_G + r_G x p
        L_O = h[5] + com[0] * h[1] - com[1] * h[0]
        return h[:2], L_O

    for i, ti in enumerate(t):
        (p1, L1), (p0, L0) = momentum(ti + dt), momentum(ti - dt)
        dp = (p1 - p0) / (2 * dt)
        dL = (L1 - L0) / (2 * dt)
        W = m * G
        np.testing.assert_allclose(r.force_world[i], dp + [0, W], atol=1e-5 * W)
        # moment about O of all external forces = reaction moment + gravity moment
        com_x = r.com_position_world[i, 0]
        assert r.moment_contact[i] - com_x * W == pytest.approx(dL, abs=1e-5 * W * 0.1)


@pytest.mark.parametrize("species", SPECIES)
def test_bird_held_still_gives_weight_and_its_moment(species):
    bird = load_bird(species, "ground")
    t = np.linspace(0, 1, 5)
    q = np.tile(bird.configuration(CROUCH)[3:], (5, 1))
    traj = SineTrajectory(t, q, 0 * q, 0 * q, bird.joint_names)
    r = support_reactions(bird, traj)
    W = bird.total_mass_kg * G
    np.testing.assert_allclose(r.force_world, np.tile([0, W], (5, 1)), atol=1e-12 * W)
    np.testing.assert_allclose(r.moment_contact, W * r.com_position_world[:, 0], rtol=1e-12)
    np.testing.assert_allclose(r.angular_momentum_rate, 0, atol=1e-12 * W)


SLIDER = """<?xml version="1.0"?>
<robot name="slider">
  <link name="foot"/>
  <link name="carriage"/>
  <link name="body">
    <inertial><origin xyz="0.02 0.1 0"/><mass value="{m}"/>
      <inertia ixx="1e-3" iyy="1e-3" izz="2e-3" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="slide_x" type="prismatic"><parent link="foot"/><child link="carriage"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="slide_y" type="prismatic"><parent link="carriage"/><child link="body"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
</robot>
"""


def test_uniformly_accelerating_body_gives_m_times_a_minus_g():
    m = 1.3
    bird = build_model(SLIDER.format(m=m), "ground")
    acc = np.array([4.0, 7.0])
    t = np.linspace(0, 0.3, 7)
    q = 0.5 * np.outer(t**2, acc)
    v = np.outer(t, acc)
    a = np.tile(acc, (7, 1))
    r = support_reactions(bird, SineTrajectory(t, q, v, a, ("slide_x", "slide_y")))
    np.testing.assert_allclose(r.force_world, np.tile(m * (acc - [0, -G]), (7, 1)), rtol=1e-12)
    np.testing.assert_allclose(r.com_acceleration_world, np.tile(acc, (7, 1)), rtol=1e-12)
    # no rotation: moment about the contact is that of m(a - g) acting at the CoM
    rx, ry = r.com_position_world.T
    F = m * (acc - [0, -G])
    np.testing.assert_allclose(r.moment_contact, rx * F[1] - ry * F[0], rtol=1e-12)


def test_mass_only_scaling_leaves_normalised_reactions_unchanged():
    base = load_bird("diamond_dove", "ground")
    heavy = load_bird(base.morphology.scaled(mass=7.3), "ground")
    traj = sine_trajectory(base, np.linspace(0, 0.2, 21))
    r0, r1 = support_reactions(base, traj), support_reactions(heavy, traj)
    np.testing.assert_allclose(r1.force_over_weight, r0.force_over_weight, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(r1.torque_normalised, r0.torque_normalised, rtol=1e-12, atol=1e-13)


def test_geometric_scaling_follows_dimensional_analysis():
    """Isometric scale s (lengths x s, masses x s^3, inertias x s^5), same joint angles
    in time: accelerations scale by s, so F/mg - (0, 1) scales by s, and the normalised
    torque T' = T'_static + s (T' - T'_static) with T'_static = x_G / L_max."""
    s = 2.5
    base = load_bird("diamond_dove", "ground")
    big = load_bird(base.morphology.scaled(length=s, mass=s**3), "ground")
    traj = sine_trajectory(base, np.linspace(0, 0.2, 21))
    r0, r1 = support_reactions(base, traj), support_reactions(big, traj)
    f0 = r0.force_over_weight - [0, 1]
    f1 = r1.force_over_weight - [0, 1]
    np.testing.assert_allclose(f1, s * f0, rtol=1e-9, atol=1e-12)
    static0 = r0.com_position_world[:, 0] / r0.leg_length_max_m
    static1 = r1.com_position_world[:, 0] / r1.leg_length_max_m
    np.testing.assert_allclose(static1, static0, rtol=1e-12)
    np.testing.assert_allclose(r1.torque_normalised, static0 + s * (r0.torque_normalised - static0),
                               rtol=1e-9, atol=1e-12)
    # and so the paper's statement: a bigger bird needs larger normalised reactions
    assert np.max(np.abs(r1.torque_normalised)) > np.max(np.abs(r0.torque_normalised))


def test_missing_joint_column_is_an_error():
    bird = load_bird("diamond_dove", "ground", wings=False)
    t = np.linspace(0, 0.1, 3)
    q = np.zeros((3, 3))
    with pytest.raises(InputError, match="hip"):
        support_reactions(bird, SineTrajectory(t, q, q, q, ("tmt", "ankle", "knee")))
