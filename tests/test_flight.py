"""Tests of the free-flight start (flight_* in the simulation summary): located as the
event from which no toe is below the surface, checked against the ballistic motion of the
output samples, and on the guinea fowl against an independent reference loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from avianid.conventions import G
from avianid.dynamics import ground_contact
from avianid.simulate import SimulationSettings, simulate
from tests.test_simulate import jump_motion, leg_xml, planar_model


@pytest.fixture(scope="module")
def runs():
    model = planar_model(leg_xml())
    out = {}
    for integrator in ("rk4", "adaptive"):
        # tight adaptive tolerances: the checks below compare samples at 1e-6, finer than
        # the take-off accuracy the defaults are chosen for
        st = SimulationSettings(integrator=integrator, dt_s=1e-5, output_step_s=2e-4, rtol=1e-7, atol=1e-9)
        for friction in ("paper", "coulomb"):
            out[integrator, friction] = simulate(model, jump_motion(0.2), ground_contact("soft", friction),
                                                 settings=st)
    return out


def test_flight_starts_when_the_last_toe_leaves_the_surface(runs):
    for key, r in runs.items():
        s = r.summary
        assert s.took_off, key
        tf = s.flight_start_time_s
        assert tf >= s.take_off_time_s
        below = np.any(r.contact_position[:, :, 1] < 0.0, axis=1)
        # soft ground: the toes are still below the surface after the last one unloads
        assert np.any(below[r.t > s.take_off_time_s + 1e-9]), key
        assert not np.any(below[r.t > tf + 1e-9]), key
        # the event lies between the last sample below and the first one clear of it
        last_below = r.t[below].max()
        assert last_below <= tf < r.t[r.t > last_below].min(), key
        assert np.all(r.contact_force[r.t > tf + 1e-9] == 0.0)


def test_flight_velocity_is_that_of_the_ballistic_samples(runs):
    """After the flight start the CoM is ballistic: every later sample's velocity, carried
    back along v(t) = v_f - g (t - t_f) to the take-off instant, is flight_speed / angle."""
    for r in runs.values():
        s = r.summary
        after = r.t > s.flight_start_time_s + 1e-9
        v = r.com_velocity[after].copy()
        v[:, 1] += G * (r.t[after] - s.take_off_time_s)
        np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 1]), s.flight_speed_m_s, rtol=1e-6)
        np.testing.assert_allclose(np.degrees(np.arctan2(v[:, 1], v[:, 0])), s.flight_angle_deg,
                                   atol=2e-4)  # the adaptive dense output: ~5e-5
        # the velocity at the flight start itself: gravity only to the next sample
        v0 = r.com_velocity[after][0].copy()
        v0[1] += G * (r.t[after][0] - s.flight_start_time_s)
        assert math.hypot(*v0) == pytest.approx(s.flight_start_speed_m_s, rel=1e-6)
        assert s.flight_pitch_rate_deg_s is not None


def test_without_friction_after_unloading_flight_is_take_off(runs):
    """Coulomb friction vanishes with the load: nothing acts between take-off and flight,
    so the ballistic velocity at take-off is the take-off velocity; the paper's damper
    still pushes the unloaded toes and changes it."""
    for integrator in ("rk4", "adaptive"):
        c = runs[integrator, "coulomb"].summary
        assert c.flight_speed_m_s == pytest.approx(c.take_off_speed_m_s, rel=1e-6)
        assert c.flight_angle_deg == pytest.approx(c.take_off_angle_deg, abs=1e-5)
        p = runs[integrator, "paper"].summary
        assert abs(p.flight_angle_deg - p.take_off_angle_deg) > 1e-3
    # both integrators locate the same flight
    a, b = runs["rk4", "paper"].summary, runs["adaptive", "paper"].summary
    assert a.flight_start_time_s == pytest.approx(b.flight_start_time_s, abs=2e-5)
    assert a.flight_speed_m_s == pytest.approx(b.flight_speed_m_s, rel=1e-3)


def test_guinea_fowl_flight_matches_the_independent_reference():
    """An independent MuJoCo-based loop with the paper's friction law gives 2.5442 m/s at
    81.69 deg for the free flight of the guinea fowl on firm ground (the contact-fidelity
    issue's numbers); the paper's take-off is 4.3 ms earlier."""
    from avianid.jobs.ground import GroundOptions, ground_job

    info = ground_job(GroundOptions()).info
    assert info["friction"] == "paper"
    assert info["flight_speed_m_s"] == pytest.approx(2.5442, rel=5e-4)
    assert info["flight_angle_deg"] == pytest.approx(81.69, abs=0.02)
    assert info["flight_start_time_s"] - info["take_off_time_s"] == pytest.approx(4.3e-3, abs=1e-4)
    assert info["peak_vertical_force_located"] == "contact event"
