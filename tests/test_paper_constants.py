"""The paper's constants, pinned to their sources, and checked where the physics uses them.

Parslew, Sivalingam & Crowther (2018), R. Soc. Open Sci. 5:181544, section 3:
- friction: "an overdamped bilateral actuator at each contact point with a damping
  coefficient of 10^3 N s m^-1";
- normal contact: "unilateral critically damped springs" of 40 kN/m (firm, after human gait
  models), with 2 kN/m (soft) and 80 kN/m (hard) from robotic models (fig. 10 caption,
  section 4.1; REFERENCE.md);
- "a 4th order Runge Kutta numerical integration scheme with a fixed timestep size of
  10^-5 s";
- gravity 9.81 m/s^2 (DESIGN.md: gravity (0, -9.81, 0)).

The literals below are the paper's numbers, written here rather than imported, so that a
changed constant in the package fails these tests.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import avianid
from avianid.conventions import G
from avianid.dynamics import STIFFNESS_PRESETS_N_PER_M, SpringDamperContact, contact_stiffness
from avianid.simulate import SimulationSettings

PAPER_FRICTION_DAMPING_N_S_PER_M = 1.0e3
PAPER_STIFFNESS_N_PER_M = {"soft": 2.0e3, "firm": 40.0e3, "hard": 80.0e3}
PAPER_RK4_STEP_S = 1.0e-5
GRAVITY_M_PER_S2 = 9.81


def test_friction_damping_is_the_papers():
    assert SpringDamperContact().tangential_damping_n_s_per_m == PAPER_FRICTION_DAMPING_N_S_PER_M
    law = SpringDamperContact().resolved(1.42, 2)
    # the law applies it: f_t = -c_t v_t on a penetrating point, whatever the normal load
    f_t, _ = law.forces(1e-4, 0.0, 0.01)
    assert f_t == pytest.approx(-PAPER_FRICTION_DAMPING_N_S_PER_M * 0.01, rel=1e-15)


def test_stiffness_presets_are_the_papers():
    assert dict(STIFFNESS_PRESETS_N_PER_M) == PAPER_STIFFNESS_N_PER_M
    for name, k in PAPER_STIFFNESS_N_PER_M.items():
        assert contact_stiffness(name) == k
    assert SpringDamperContact().stiffness_n_per_m == PAPER_STIFFNESS_N_PER_M["firm"]


@pytest.mark.parametrize("k", sorted(PAPER_STIFFNESS_N_PER_M.values()))
@pytest.mark.parametrize("mass_kg", [0.052, 1.42])
def test_the_damping_rule_makes_the_body_on_its_springs_critically_damped(k, mass_kg):
    """c = 2 sqrt(k m / 2) per toe: the whole mass on both springs in parallel (2k, 2c) has
    damping ratio zeta = 2c / (2 sqrt(2k m)) = 1."""
    c = SpringDamperContact(k).resolved(mass_kg, 2).damping_n_s_per_m
    assert c == pytest.approx(2.0 * math.sqrt(k * mass_kg / 2.0), rel=1e-15)
    zeta = (2.0 * c) / (2.0 * math.sqrt(2.0 * k * mass_kg))
    assert zeta == pytest.approx(1.0, rel=1e-14)
    # and the normal force is k delta + c delta_dot while it pushes
    _, f_n = SpringDamperContact(k).resolved(mass_kg, 2).forces(2e-4, 0.01, 0.0)
    assert f_n == pytest.approx(k * 2e-4 + c * 0.01, rel=1e-15)


def test_the_default_step_is_the_papers_rk4_step():
    s = SimulationSettings()
    assert s.integrator == "rk4"
    assert s.dt_s == PAPER_RK4_STEP_S


def test_gravity_is_9_81_in_the_inverse_dynamics():
    """A bird held still on the perch: the support carries exactly its weight m * 9.81."""
    assert G == GRAVITY_M_PER_S2
    bird = avianid.load_bird("diamond_dove", "ground", wings=False)
    q0 = {"tmt": 1.3, "ankle": -2.0, "knee": 2.0, "hip": -1.8}
    names = tuple(q0)

    def still(t):
        n = len(t)
        return (np.tile([q0[j] for j in names], (n, 1)), np.zeros((n, 4)), np.zeros((n, 4)))

    motion = avianid.JointMotion.analytic(still, names, 0.0, 0.1)
    traj = motion.sample(np.linspace(0.0, 0.1, 5))
    r = avianid.support_reactions(bird, traj, toe_off_time_s=0.1)
    np.testing.assert_allclose(r.force_world[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(r.force_world[:, 1], bird.total_mass_kg * GRAVITY_M_PER_S2, rtol=1e-12)


def test_gravity_is_9_81_in_the_ground_engine_in_free_flight():
    """After the last toe has left the surface nothing but gravity acts: the simulated CoM
    velocity falls at exactly 9.81 m/s^2 and its horizontal part stays constant."""
    bird = avianid.load_bird("guinea_fowl", "ground", wings=False)
    trial = avianid.load_trial("guinea_fowl_ground", wings=False)
    sim = avianid.run_ground(bird, trial.motion, "firm").simulation
    above = (sim.contact_position[:, :, 1] > 0.0).all(axis=1)
    start = len(above) - int(np.argmax(~above[::-1]))  # first sample of the final flight
    assert sim.t[-1] - sim.t[start] > 0.02, "needs 20 ms of flight in the run"
    t, v = sim.t[start:], sim.com_velocity[start:]
    np.testing.assert_allclose(np.diff(v[:, 1]) / np.diff(t), -GRAVITY_M_PER_S2, atol=1e-8)
    np.testing.assert_allclose(v[:, 0], v[0, 0], atol=1e-10)
