"""The centroidal integrators' fast path agrees with the generic code it replaces.

* The written-out dynamics for two contacts fixed on the root, with the contact law's
  float kernel, equal the generic dynamics with its masked kernel exactly (same
  arithmetic), in and out of contact, for every friction law; RK4 on them gives the
  run the generic dynamics give.
* The per-column Horner row of the Hermite table equals the table's vectorised lookup.
* The output samples evaluated after the loop, all steps at once, equal the per-sample
  dense output of each step.
* Dormand-Prince's coarser default table (5e-4 s) leaves the take-off of the bundled
  trial unchanged against a 2e-4 s table, far below the integrator's own error.
No timing assertions: speed is measured by ``avianid bench``.
"""

from __future__ import annotations

import numpy as np
import pytest

from avianid.dynamics.contact import SpringDamperContact
from avianid.jobs.ground import run_ground
from avianid.kinematics.trials import DEFAULT_TRIALS, load_trial
from avianid.model.bird import load_bird
from avianid.simulate import SimulationSettings, centroidal_run
from avianid.simulate.centroidal import _Engine, _make_dynamics, _make_dynamics_two_fixed
from avianid.simulate.dormand_prince import _dense_coefficients, _dense_state, _fill_dense_outputs
from avianid.simulate.tables import _Table, fixed_contact_row
from avianid.simulate.tolerances import DEFAULT_TABLE_STEPS, table_step


@pytest.fixture(scope="module")
def trial():
    bird = load_bird("guinea_fowl", "ground", wings=False)
    motion = load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits()).motion
    return bird, motion


@pytest.mark.parametrize("friction", ["paper", "coulomb", "loaded"])
def test_two_fixed_contact_dynamics_equal_the_generic_ones(friction):
    mass = 1.3
    law = SpringDamperContact(4e4, friction=friction).resolved(mass, 2)
    geo = ((-0.031, 0.002, 0.0, 0.0), (0.058, -0.001, 0.0, 0.0))
    generic = _make_dynamics(mass, law.forces)
    fast = _make_dynamics_two_fixed(mass, law.float_forces, geo)
    rng = np.random.default_rng(3)
    modes = set()
    for _ in range(400):
        s = (rng.normal(0, 0.1), rng.uniform(-2e-3, 2e-3), rng.normal(0, 0.3), rng.normal(0, 1),
             rng.normal(0, 1), rng.normal(0, 5))
        p = tuple(rng.normal(0, 1, 10) * [0.02, 0.2, 0.5, 0.5, 5, 5, 0, 0.01, 0.02, 0.2]
                  + [0, 0, 0, 0, 0, 0, 0.01, 0, 0, 0])
        a_gen, a_fast = [], []
        assert fast(*s, p, geo, a_fast) == generic(*s, p, geo, a_gen)
        assert a_fast == a_gen
        modes.add(tuple(e[4] > 0 for e in a_gen))
    assert len(modes) == 4  # every loaded set was exercised
    with pytest.raises(ValueError):
        _make_dynamics_two_fixed(mass, law.forces, ((0.0, 0.0, 0.1, 0.0), (0.05, 0.0, 0.0, 0.0)))


def test_rk4_on_the_written_out_dynamics_gives_the_generic_run(trial, monkeypatch):
    bird, motion = trial
    st = SimulationSettings(integrator="rk4", dt_s=1e-5, t_end_s=motion.t_start + 0.06)

    def run():
        return run_ground(bird, motion, "firm", st).simulation

    fast = run()
    monkeypatch.setattr(centroidal_run, "_make_dynamics_two_fixed", lambda *args: None)
    generic = run()
    assert fast.summary.dynamics_evaluations == generic.summary.dynamics_evaluations
    for name in ("q", "v", "grf", "contact_force", "cop_x"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(generic, name), err_msg=name)
    assert [(e.kind, e.time_s) for e in fast.events] == [(e.kind, e.time_s) for e in generic.events]
    assert len(fast.events) >= 2  # the window has contact changes


def test_horner_row_equals_the_table_lookup(trial):
    bird, motion = trial
    eng = _Engine(bird.model, motion, ("rear_toe", "front_toe"), "body")
    assert eng.geo_const is not None
    table = _Table(eng, motion.t_start, motion.t_end, 5e-4)
    row = fixed_contact_row(table)
    t = np.random.default_rng(1).uniform(motion.t_start, motion.t_end, 300)
    t = np.concatenate([t, [motion.t_start, motion.t_end]])
    p, _ = table(t)
    rows = np.array([row(x) for x in t])
    scale = np.max(np.abs(p), axis=0) + 1e-300
    assert np.max(np.abs(rows - p) / scale) < 1e-12
    p1, geo1, body1 = table.all_at(t)  # one lookup for the result's series
    assert geo1 is None
    np.testing.assert_array_equal(p1, p)
    np.testing.assert_array_equal(body1, table.body_pitch(t))


def test_outputs_after_the_loop_equal_the_per_step_dense_output():
    rng = np.random.default_rng(7)
    pending, expected, out_s = [], [], []
    for _ in range(5):
        t, h = rng.uniform(0, 1), rng.uniform(1e-5, 1e-3)
        s = tuple(rng.normal(0, 1, 6))
        K = [tuple(rng.normal(0, 10, 6)) for _ in range(7)]
        Q = _dense_coefficients(K)
        times = sorted(t + h * rng.uniform(0, 1, rng.integers(1, 5)))
        end = tuple(rng.normal(0, 1, 6))
        at_end = rng.uniform() < 0.5
        if at_end:
            times[-1] = t + h
        flat = s + K[0] + K[2] + K[3] + K[4] + K[5] + K[6]
        pending.append((len(out_s), times, t, h, flat, end if at_end else None))
        expected += [_dense_state(s, Q, h, (x - t) / h) for x in times]
        if at_end:
            expected[-1] = end
        out_s += [None] * len(times)
    _fill_dense_outputs(out_s, pending)
    np.testing.assert_allclose(np.array(out_s), np.array(expected), rtol=1e-13, atol=1e-13)


def test_the_coarser_default_table_leaves_the_take_off_unchanged(trial):
    bird, motion = trial
    assert table_step(SimulationSettings(), "dp5") == DEFAULT_TABLE_STEPS["dp5"]
    assert table_step(SimulationSettings(table_step_s=3e-4), "dp5") == 3e-4

    def run(**kw):
        return run_ground(bird, motion, "firm", SimulationSettings(integrator="adaptive", **kw)).simulation

    default, fine = run(), run(table_step_s=2e-4)
    assert DEFAULT_TABLE_STEPS["dp5"] > 2e-4
    a, b = default.summary, fine.summary
    assert abs(a.take_off_speed_m_s / b.take_off_speed_m_s - 1) < 1e-6
    assert abs(a.take_off_angle_deg - b.take_off_angle_deg) < 1e-4
    assert [e.kind for e in default.events] == [e.kind for e in fine.events]
