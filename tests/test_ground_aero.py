"""Wing aerodynamics in the ground simulation.

The blade-element forces enter the forward dynamics as Pinocchio external forces
(``simulate(..., external_forces=...)``, ``run_ground(..., aero=...)``).  Checked here:
the external-force path with zero forces is the kinematic engine (a second,
independent engine); the reported CoM acceleration carries exactly the aerodynamic force
that :func:`avianid.dynamics.aero.aero_wrench_world` (world-frame strip sums, another code path)
gives for the simulated states; and the CoM velocity integrated from the reported
forces matches the CoM velocity of the states (impulse-momentum).

The motion: the bundled (reconstructed) guinea fowl leg trial with a made-up flapping
upstroke of both wings; a what-if, not a measured jump.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from avianid import InputError, JointMotion, SimulationSettings, WingAeroParams, load_bird, load_trial
from avianid.conventions import G
from avianid.dynamics import aero_wrench_world
from avianid.jobs import run_ground
from avianid.kinematics import WingKinematicsParams, wing_motion

from .conftest import run_cli

SETTINGS = SimulationSettings(integrator="adaptive")


@pytest.fixture(scope="module")
def bird():
    return load_bird("guinea_fowl", "ground", wings=True)


@pytest.fixture(scope="module")
def motion():
    leg = load_trial("guinea_fowl_ground", wings=False).motion
    flap = WingKinematicsParams(upstroke_period_s=0.05, elevation_amplitude_rad=math.radians(60.0))
    return JointMotion.stack([leg, wing_motion(flap, leg.t_end, t_begin=leg.t_start)])


@pytest.fixture(scope="module")
def aero_run(bird, motion):
    return run_ground(bird, motion, "soft", SETTINGS, aero=WingAeroParams()).simulation


def test_zero_external_forces_reproduce_the_kinematic_engine(bird, motion):
    kin = run_ground(bird, motion, "soft", SETTINGS).simulation
    zero = [pin.Force.Zero() for _ in range(bird.model.njoints)]
    dyn = run_ground(bird, motion, "soft", SETTINGS, external_forces=lambda q, v: zero).simulation
    a, b = dyn.summary, kin.summary
    assert a.take_off_speed_m_s == pytest.approx(b.take_off_speed_m_s, rel=1e-5)
    assert a.take_off_angle_deg == pytest.approx(b.take_off_angle_deg, abs=1e-3)
    assert a.take_off_time_s == pytest.approx(b.take_off_time_s, abs=1e-5)
    assert [e.kind for e in dyn.events] == [e.kind for e in kin.events]
    n = min(len(dyn.t), len(kin.t))
    np.testing.assert_allclose(dyn.t[:n], kin.t[:n], atol=1e-12)
    # the ground force: its impulse, and pointwise up to take-off away from contact events
    # (where a shift of the event by the event tolerance moves a steep force a lot; after
    # take-off the friction of a still-penetrating toe ends where the toe leaves the
    # ground, a force step that is not an event)
    peak = np.max(np.abs(kin.grf))

    def impulse(r):
        return np.cumsum(0.5 * (r.grf[1:n] + r.grf[: n - 1]) * np.diff(r.t[:n])[:, None], axis=0)

    assert np.max(np.abs(impulse(dyn) - impulse(kin))) < 1e-4 * peak * kin.t[n - 1]
    times = np.array([e.time_s for e in kin.events])
    away = (np.min(np.abs(kin.t[:n, None] - times[None, :]), axis=1) > 5e-4) & (kin.t[:n] < b.take_off_time_s)
    assert np.max(np.abs(dyn.grf[:n][away] - kin.grf[:n][away])) < 1e-3 * peak


def test_reported_acceleration_carries_the_aerodynamic_force(bird, aero_run):
    r = aero_run
    params = WingAeroParams()
    m = r.total_mass_kg
    aero = np.array([aero_wrench_world(bird, q, v, params)[0][:2] for q, v in zip(r.q, r.v, strict=True)])
    implied = m * r.com_acceleration - r.grf + np.array([0.0, m * G])
    np.testing.assert_allclose(implied, aero, rtol=0, atol=1e-9 * m * G)
    # the flapping wings do load the bird (the test could fail): > 10 % of the weight
    assert np.max(np.abs(aero[:, 1])) > 0.1 * m * G


def test_com_velocity_follows_the_impulse_of_ground_and_air(aero_run):
    """v_G(t) - v_G(0) = integral of the reported a_G (trapezoid on the 0.1 ms samples),
    to 1 % of the largest CoM speed; v_G comes from the states, a_G from the forces."""
    r = aero_run
    dv = r.com_velocity - r.com_velocity[0]
    a = r.com_acceleration
    integral = np.concatenate([np.zeros((1, 2)),
                               np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(r.t)[:, None], axis=0)])
    scale = np.max(np.linalg.norm(r.com_velocity, axis=1))
    assert np.max(np.abs(integral - dv)) < 0.01 * scale


def test_aerodynamics_changes_the_jump_and_is_reported(aero_run, bird, motion):
    kin = run_ground(bird, motion, "soft", SETTINGS).simulation
    assert abs(aero_run.summary.take_off_speed_m_s / kin.summary.take_off_speed_m_s - 1) > 0.01


def test_aerodynamics_needs_wings(motion):
    wingless = load_bird("guinea_fowl", "ground", wings=False)
    with pytest.raises(InputError) as err:
        run_ground(wingless, motion, "soft", SETTINGS, aero=WingAeroParams())
    assert err.value.field == "aero"


def test_cli_aero_without_wings_is_a_clear_error(tmp_path):
    r = run_cli("ground", "--aero", "--out", str(tmp_path / "never"))
    assert r.returncode == 2
    assert "--wings" in r.stderr
    assert not (tmp_path / "never").exists()


def test_sweep_ground_case_applies_the_aerodynamics():
    """A ground sweep case with aerodynamics = true is run_ground(..., aero=defaults)."""
    from avianid.studies import sweep

    spec = sweep.spec_from_dict({"job": "ground", "base": {"kinematics": "synthetic", "wings": True,
                                                           "integrator": "adaptive"},
                                 "grid": {"aerodynamics": [False, True]}})
    plain, with_air = (sweep.ground_case_result(c.params) for c in spec.cases)
    bird = load_bird("guinea_fowl", "ground", wings=True)
    direct = run_ground(bird, sweep.synthetic_motion("ground"), "firm", SETTINGS,
                        aero=WingAeroParams()).simulation
    assert with_air.summary.take_off_speed_m_s == pytest.approx(direct.summary.take_off_speed_m_s, rel=1e-12)
    assert abs(with_air.summary.take_off_speed_m_s / plain.summary.take_off_speed_m_s - 1) > 1e-3
