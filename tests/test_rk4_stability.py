"""The largest stable RK4 step of the paper's ground model, from its linearised contact
dynamics, checked against runs just below and just above it.

With the joints prescribed, the root moves as one rigid body (mass m, centroidal inertia
I_G of the current posture) on its toe contacts.  Linearised about the static crouch, with
both toes penetrating and loaded, generalised velocities u = (v_Gx, v_Gy, omega) and toe i at
r_i = (r_x, r_y) from the CoM, each toe's velocity is J_i u with
J_i = [[1, 0, -r_y], [0, 1, r_x]]; the friction damper c_t acts on its x part, the normal
spring-damper (k, c) on its y part.  So M du/dt = -C u - K x with
C = sum J_i^T diag(c_t, c) J_i, K = sum J_i^T diag(0, k) J_i, M = diag(m, m, I_G), and the
step h is stable when |R(h lambda)| <= 1 for every eigenvalue lambda of the 6x6 system,
R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (RK4's amplification factor).

This ties the paper's friction constant (10^3 N s/m) and the damping rule to the engine's
behaviour through a closed form instead of a remembered "it blows up at 2e-5 s".  Measured
(firm, the bundled trial's crouch): h_max = 0.537 ms; the pitch-rate error over the first
20 ms is 0.07 rad/s at 0.95 h_max and 9.3 rad/s at 1.05 h_max (the reference peaks at 1.65).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import avianid
from avianid.dynamics import SpringDamperContact
from avianid.simulate import SimulationSettings

FRICTION_DAMPING_N_S_PER_M = 1.0e3  # the paper's, section 3


def _rk4_amplification(z: np.ndarray) -> np.ndarray:
    return 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24


def largest_stable_step(m: float, inertia: float, levers, k: float, c: float, c_t: float) -> float:
    """Largest RK4 step [s] for which the linearised rigid body on its toes does not grow."""
    C = np.zeros((3, 3))
    K = np.zeros((3, 3))
    for rx, ry in levers:
        J = np.array([[1.0, 0.0, -ry], [0.0, 1.0, rx]])
        C += J.T @ np.diag([c_t, c]) @ J
        K += J.T @ np.diag([0.0, k]) @ J
    Minv = np.diag([1 / m, 1 / m, 1 / inertia])
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ C]])
    lam = np.linalg.eigvals(A)
    lo, hi = 0.0, 10.0 / np.max(np.abs(lam))
    for _ in range(80):
        h = 0.5 * (lo + hi)
        if np.max(np.abs(_rk4_amplification(h * lam))) <= 1.0 + 1e-12:
            lo = h
        else:
            hi = h
    return lo


@pytest.fixture(scope="module")
def crouch():
    bird = avianid.load_bird("guinea_fowl", "ground", wings=False)
    trial = avianid.load_trial("guinea_fowl_ground", wings=False)
    model, data = bird.model, bird.model.createData()
    q0 = trial.motion.evaluate(np.array([trial.motion.t_start]))[0][0]
    q = np.r_[0.0, 0.0, 0.0, q0]
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    com = pin.centerOfMass(model, data, q)
    pin.ccrba(model, data, q, np.zeros(model.nv))
    levers = [data.oMf[model.getFrameId(n)].translation[:2] - com[:2] for n in ("rear_toe", "front_toe")]
    return bird, trial, float(data.Ig.inertia[2, 2]), levers


def _bound(bird, inertia, levers, stiffness: float) -> float:
    c = SpringDamperContact(stiffness).resolved(bird.total_mass_kg, 2).damping_n_s_per_m
    return largest_stable_step(bird.total_mass_kg, inertia, levers, stiffness, c,
                               FRICTION_DAMPING_N_S_PER_M)


def _pitch_rate_error(bird, trial, stiffness, dt_s: float, reference) -> float:
    """Largest pitch-rate error [rad/s] over the first 20 ms against the fine reference."""
    span_s = 0.02
    dt_s = span_s / round(span_s / dt_s)
    r = avianid.simulate(bird.model, trial.motion, stiffness, settings=SimulationSettings(
        integrator="rk4", dt_s=dt_s, t_end_s=trial.motion.t_start + span_s, output_step_s=dt_s))
    return float(np.max(np.abs(np.interp(reference.t, r.t, r.v[:, 2]) - reference.v[:, 2])))


@pytest.mark.parametrize("stiffness", ["soft", "firm"])
def test_rk4_is_accurate_just_below_the_linearised_bound_and_wrong_above(crouch, stiffness):
    """Below the bound the coarse run follows the 1e-5 s reference; just above it the
    friction mode grows each step until the toes bounce off (the unilateral contact caps
    it, so the run need not diverge): the pitch rate is then wrong by more than its size."""
    bird, trial, inertia, levers = crouch
    h_max = _bound(bird, inertia, levers, avianid.contact_stiffness(stiffness))
    # the friction damper's rotation mode sets it: far above the paper's 1e-5 s step
    assert 5e-5 < h_max < 1e-3
    ref = avianid.simulate(bird.model, trial.motion, stiffness, settings=SimulationSettings(
        integrator="rk4", dt_s=1e-5, t_end_s=trial.motion.t_start + 0.02, output_step_s=1e-3))
    scale = float(np.max(np.abs(ref.v[:, 2])))
    assert _pitch_rate_error(bird, trial, stiffness, 0.9 * h_max, ref) < 0.1 * scale
    assert _pitch_rate_error(bird, trial, stiffness, 1.1 * h_max, ref) > 1.0 * scale


def test_the_bound_scales_with_the_friction_constant(crouch):
    """The friction mode dominates: halving c_t doubles the stable step (to 5 %)."""
    bird, _, inertia, levers = crouch
    k = avianid.contact_stiffness("firm")
    c = SpringDamperContact(k).resolved(bird.total_mass_kg, 2).damping_n_s_per_m
    full = largest_stable_step(bird.total_mass_kg, inertia, levers, k, c, FRICTION_DAMPING_N_S_PER_M)
    half = largest_stable_step(bird.total_mass_kg, inertia, levers, k, c, FRICTION_DAMPING_N_S_PER_M / 2)
    assert half / full == pytest.approx(2.0, rel=0.05)
