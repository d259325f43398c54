"""The adaptive integrator's accuracy and its contact-switch root finder.

* On the bundled guinea fowl trial (a reconstruction) on firm ground, the adaptive
  integrator at its default tolerances gives the take-off speed within 0.01 % and the
  angle within 0.01 deg of RK4 at 2.5e-6 s (an independent, fixed-step integration), and
  the same contact events; its evaluation breakdown adds up to its evaluation count.
* :func:`illinois` and :func:`first_switch` locate known crossings: a closed-form root,
  and the touch-down of a ballistic point, whose DP5 dense output is exact (quadratic).
* The work-precision study (``avianid bench --precision``) on a one-point grid: its
  errors are those of independent runs, and the figure draws every series.
No timing assertions: speed is measured by ``avianid bench``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from avianid.conventions import G
from avianid.jobs.ground import run_ground
from avianid.kinematics.trials import DEFAULT_TRIALS, load_trial
from avianid.model.bird import load_bird
from avianid.simulate import SimulationSettings
from avianid.simulate.dormand_prince import _dense_coefficients, _dense_state
from avianid.simulate.events_root import first_switch, illinois, switch_values

C = (0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0)  # DP5 stage nodes (the 7th: FSAL, at t + h)


@pytest.fixture(scope="module")
def ground():
    bird = load_bird("guinea_fowl", "ground", wings=False)
    motion = load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits()).motion

    def run(**kw):
        return run_ground(bird, motion, "firm", SimulationSettings(**kw)).simulation

    return run(integrator="rk4", dt_s=2.5e-6), run(integrator="adaptive")


def test_adaptive_take_off_matches_the_fine_rk4_reference(ground):
    ref, fast = ground
    r, f = ref.summary, fast.summary
    assert f.took_off and r.took_off
    assert abs(f.take_off_speed_m_s / r.take_off_speed_m_s - 1.0) <= 1e-4
    assert abs(f.take_off_angle_deg - r.take_off_angle_deg) <= 0.01
    assert abs(f.take_off_time_s - r.take_off_time_s) <= 1e-5
    assert [e.kind for e in fast.events] == [e.kind for e in ref.events]
    np.testing.assert_allclose([e.time_s for e in fast.events], [e.time_s for e in ref.events], atol=2e-5)
    assert f.dynamics_evaluations < r.dynamics_evaluations / 20  # work, not time


def test_evaluation_breakdown_adds_up(ground):
    ref, fast = ground
    bd = fast.evaluation_breakdown
    assert set(bd) >= {"accepted", "rejected", "straddling", "crossing"}
    assert sum(bd.values()) == fast.summary.dynamics_evaluations
    # one crossing evaluation at least per located switch (each recorded surface change)
    assert bd["crossing"] >= 1
    assert ref.evaluation_breakdown is None  # RK4 does not count by purpose


@pytest.mark.slow
def test_a_light_bird_beyond_the_stability_bound_crosses_no_switch_on_a_diverged_trial():
    """The guinea fowl at 50 g (its damper then decays at ~1e5 /s): trial steps far beyond
    Dormand-Prince's stability bound leave the contact mode by their own error, and a
    crossing of such a 'switch' along their polynomial once carried a state of 1e11 m
    across (the run failed: a toe 'sank 2.8e13 mm').  The run now completes and agrees
    with RK4 at 1e-6 s (which is stable there)."""
    from avianid.model.morphology import load_species

    morph = load_species("guinea_fowl")
    light = load_bird(morph.scaled(mass=0.05 / morph.mass_kg), "ground", wings=False)
    motion = load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=light.joint_limits()).motion

    def run(**kw):
        st = SimulationSettings(t_end_s=0.1, **kw)
        return run_ground(light, motion, "firm", st).simulation.summary

    fast, ref = run(integrator="adaptive"), run(integrator="rk4", dt_s=1e-6)
    assert ref.take_off_time_s is not None and fast.take_off_time_s is not None
    assert abs(fast.take_off_speed_m_s / ref.take_off_speed_m_s - 1) < 1e-4
    assert abs(fast.take_off_angle_deg - ref.take_off_angle_deg) < 0.02


def test_illinois_brackets_a_closed_form_root():
    calls = []

    def g(x):
        calls.append(x)
        return math.cos(x) - 0.5

    lo, hi = illinois(g, 0.0, 2.0, g(0.0), g(2.0), 1e-12)
    assert lo <= math.pi / 3 <= hi and hi - lo <= 1e-12
    assert len(calls) < 30  # superlinear: bisection would need ~41
    # a root at the bracket's very end is bracketed tightly too
    lo, hi = illinois(lambda x: x - 1.0, 0.0, 1.0, -1.0, 0.0, 1e-9)
    assert hi - lo <= 1e-9 and lo <= 1.0 <= hi


def _ballistic_step(s0, h):
    """DP5 stage derivatives of a free point under gravity (constant acceleration: the
    stage states' velocities are v0 - g c_i h exactly) and the dense coefficients."""
    x, y, th, vx, vy, w = s0
    K = [(vx, vy - G * c * h, 0.0, 0.0, -G, 0.0) for c in C]
    return _dense_coefficients(K)


def test_first_switch_locates_a_ballistic_touch_down():
    y0, vy0, h = 0.01, -0.5, 0.05
    s0 = (0.0, y0, 0.0, 0.3, vy0, 0.0)
    Q = _ballistic_step(s0, h)
    # the dense output is exact for the quadratic
    for u in (0.1, 0.5, 0.9):
        t = u * h
        assert _dense_state(s0, Q, h, u)[1] == pytest.approx(y0 + vy0 * t - 0.5 * G * t * t, abs=1e-15)
    geo = [(0.0, 0.0, 0.0, 0.0)]  # one contact point at the root
    law = (1e4, 50.0)
    t_exact = (vy0 + math.sqrt(vy0 * vy0 + 2 * G * y0)) / G  # y0 + vy0 t - g t^2 / 2 = 0
    assert t_exact < h
    lo, hi = first_switch(s0, Q, h, geo, geo, law, 1e-12)
    assert lo <= t_exact <= hi and hi - lo <= 1e-12
    # the switch functions' signs are the contact mode: above ground, not loaded ...
    pen, load = switch_values(_dense_state(s0, Q, h, lo / h), geo, law)
    assert pen <= 0.0 and load <= 0.0
    # ... just below it, penetrating and loaded (moving down: the damper pushes at once)
    pen, load = switch_values(_dense_state(s0, Q, h, hi / h), geo, law)
    assert pen > 0.0 and load > 0.0
    # no switch when the point stays clear of the ground
    assert first_switch((0.0, 1.0, 0.0, 0.0, 0.0, 0.0), _ballistic_step((0.0, 1.0, 0.0, 0.0, 0.0, 0.0), h),
                        h, geo, geo, law, 1e-12) is None


def test_precision_study_on_one_point(ground, tmp_path):
    from avianid.studies.precision import format_precision, work_precision
    from avianid.viz.precision_figure import plot_work_precision

    ref, fast = ground
    doc = work_precision(rtols=(1e-5,), atols=(1e-5,), rk4_steps_s=(2e-5,))
    assert doc["reference"]["take_off_speed_m_s"] == ref.summary.take_off_speed_m_s
    d = doc["default"]
    assert d["dynamics_evaluations"] == fast.summary.dynamics_evaluations
    assert d["take_off_speed_rel_error"] == pytest.approx(
        abs(fast.summary.take_off_speed_m_s / ref.summary.take_off_speed_m_s - 1.0), rel=1e-12)
    assert doc["defaults_within_target"]
    assert [p["integrator"] for p in doc["points"]] == ["rk4", "adaptive"]
    assert "default" in format_precision(doc)
    fig = plot_work_precision(doc)
    gids = {ln.get_gid() for ax in fig.axes for ln in ax.get_lines()}
    assert {"rk4-None-dynamics_evaluations-take_off_speed_rel_error",
            "default-wall_s-take_off_angle_error_deg"} <= gids
    out = plot_work_precision(doc, tmp_path / "wp.png")
    assert out.exists() and out.stat().st_size > 0
