"""Tests of the three toe friction laws ("paper", "loaded", "coulomb") of
avianid.dynamics.contact: the kernels against their definitions, a block sliding to rest
against the closed forms, and the laws on a jumping leg and on the guinea fowl's CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from avianid.conventions import G
from avianid.dynamics import FRICTION_LAWS, SpringDamperContact, ground_contact
from avianid.errors import InputError, UnknownNameError
from avianid.simulate import SimulationSettings, simulate
from tests.test_simulate import BLOCK_XML, Locked, jump_motion, leg_xml, planar_model


def _law(friction, mu=1.0, k=4e4):
    return SpringDamperContact(stiffness_n_per_m=k, damping_n_s_per_m=50.0, friction=friction,
                               friction_coefficient=mu)


def test_kernels_follow_their_definitions_on_floats_and_arrays():
    rng = np.random.default_rng(7)
    pen = rng.uniform(-1e-3, 2e-3, 500)
    rate = rng.uniform(-2.0, 2.0, 500)
    vt = rng.uniform(-1.0, 1.0, 500)
    k, c, ct, mu = 4e4, 50.0, 1e3, 0.7
    fn_ref = np.where(pen > 0, np.maximum(0.0, k * pen + c * rate), 0.0)
    inside = pen > 0
    expected = {
        "paper": np.where(inside, -ct * vt, 0.0),
        "loaded": np.where(fn_ref > 0, -ct * vt, 0.0),
        "coulomb": np.clip(-ct * vt, -mu * fn_ref, mu * fn_ref),
    }
    assert set(expected) == set(FRICTION_LAWS)
    for name, ft_ref in expected.items():
        law = _law(name, mu)
        ft, fn = law.forces(pen, rate, vt)
        np.testing.assert_allclose(fn, fn_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ft, ft_ref, rtol=1e-12, atol=1e-12)
        for i in range(0, 500, 37):  # floats give the same numbers
            f1 = law.forces(float(pen[i]), float(rate[i]), float(vt[i]))
            assert f1[0] == pytest.approx(ft_ref[i], rel=1e-12, abs=1e-12)
            assert f1[1] == pytest.approx(fn_ref[i], rel=1e-12, abs=1e-12)
    # the paper's damper pushes a toe that is below the surface but unloaded
    ft, fn = _law("paper").forces(1e-4, -1.0, 0.5)
    assert fn == 0.0 and ft == pytest.approx(-500.0)
    assert _law("loaded").forces(1e-4, -1.0, 0.5) == (0.0, 0.0)


def test_bad_friction_choices_name_the_valid_ones():
    with pytest.raises(UnknownNameError) as err:
        SpringDamperContact(friction="sticky")
    for name in FRICTION_LAWS:
        assert name in str(err.value)
    for bad in (0.0, -1.0, float("nan"), True):
        with pytest.raises(InputError, match="friction_coefficient"):
            SpringDamperContact(friction="coulomb", friction_coefficient=bad)
    assert ground_contact("soft", "coulomb", 0.4).stiffness_n_per_m == 2e3


def _slide(law, v0, t_end):
    """The 1 kg block resting on its toes, given a horizontal velocity v0 [m/s]."""
    model = planar_model(BLOCK_XML)
    init = np.array([0.0, -G / (2 * law.stiffness_n_per_m), 0.0, v0, 0.0, 0.0])
    st = SimulationSettings(integrator="rk4", dt_s=1e-5, output_step_s=1e-3)
    return simulate(model, Locked((), (), t_end=t_end), law, settings=st, initial_state=init,
                    body_frame=None)


def test_coulomb_block_slides_v0_squared_over_2_mu_g():
    v0, mu = 0.5, 0.5
    r = _slide(SpringDamperContact(friction="coulomb", friction_coefficient=mu), v0, 0.2)
    distance = r.q[-1, 0] - r.q[0, 0]
    assert distance == pytest.approx(v0**2 / (2 * mu * G), rel=0.01)
    assert abs(r.v[-1, 0]) < 1e-3
    # the friction never exceeds mu times the load
    ft, fn = r.contact_force[:, :, 0], r.contact_force[:, :, 1]
    assert np.all(np.abs(ft) <= mu * fn + 1e-9)


def test_paper_and_loaded_block_slides_v0_m_over_2_ct():
    """Viscous friction c_t on each of two loaded toes: x(inf) = v0 m / (2 c_t); while both
    toes stay loaded the "loaded" law is the paper's."""
    v0 = 0.005
    runs = {name: _slide(SpringDamperContact(friction=name), v0, 0.02) for name in ("paper", "loaded")}
    expected = v0 * 1.0 / (2 * 1e3)
    for r in runs.values():
        assert r.q[-1, 0] - r.q[0, 0] == pytest.approx(expected, rel=0.02)
        assert np.all(r.contact_force[:, :, 1] > 0)
    np.testing.assert_allclose(runs["loaded"].q, runs["paper"].q, rtol=0, atol=1e-15)


@pytest.fixture(scope="module")
def leg_runs():
    model = planar_model(leg_xml())
    st = SimulationSettings(integrator="rk4", dt_s=1e-5, output_step_s=2e-4)
    return {name: simulate(model, jump_motion(), ground_contact("soft", name, 0.3), settings=st)
            for name in FRICTION_LAWS}


def test_the_laws_on_a_jumping_leg(leg_runs):
    for name, r in leg_runs.items():
        s = r.summary
        assert s.took_off, name
        assert r.contact.friction == name
        ft, fn = r.contact_force[:, :, 0], r.contact_force[:, :, 1]
        if name == "coulomb":
            assert np.all(np.abs(ft) <= 0.3 * fn + 1e-9)
        if name != "paper":  # no friction without load
            assert np.all(ft[fn == 0.0] == 0.0)
        # slip per toe: the worst toe is the summary's figure
        per_toe = s.max_slip_per_toe_over_toe_length
        assert set(per_toe) == set(r.contact_names)
        assert max(per_toe.values()) == pytest.approx(s.max_slip_over_toe_length, rel=1e-12)
        json.dumps(s.to_dict())
    # the paper's damper pushes unloaded toes below the surface, the others do not
    paper = leg_runs["paper"]
    unloaded_below = (paper.contact_force[:, :, 1] == 0.0) & (paper.contact_position[:, :, 1] < 0.0)
    assert np.any(paper.contact_force[:, :, 0][unloaded_below] != 0.0)


def test_cli_friction_options_reach_the_run_and_the_json():
    from .conftest import run_cli

    r = run_cli("ground", "--friction", "coulomb", "--mu", "0.5", "--stiffness", "soft", "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    info = json.loads(r.stdout)
    assert (info["friction"], info["mu"]) == ("coulomb", 0.5)
    for key in ("flight_start_time_s", "flight_speed_m_s", "flight_angle_deg", "flight_pitch_rate_deg_s"):
        assert info[key] is not None, key
    # coulomb: nothing acts after the last toe unloads
    assert info["flight_speed_m_s"] == pytest.approx(info["take_off_speed_m_s"], rel=1e-6)
    bad = run_cli("ground", "--friction", "coulomb", "--mu", "0")
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [bad.stderr.strip()] and "--mu" in bad.stderr


def test_loaded_law_refuses_the_adaptive_integrator():
    """The load-switched damper chatters on f_n = 0: an error naming the fix, not a stall."""
    model = planar_model(leg_xml())
    st = SimulationSettings(integrator="adaptive")
    with pytest.raises(InputError, match="rk4") as err:
        simulate(model, jump_motion(), ground_contact("firm", "loaded"), settings=st)
    assert err.value.field == "friction"
