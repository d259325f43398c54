"""Acceptance checks of the bundled guinea fowl ground trial, a RECONSTRUCTION.

``data/kinematics/guinea_fowl_ground.csv`` is not measured data: it is a 15-knot joint-angle
set made (by ``data/kinematics/reconstruct_guinea_fowl.py``) so that the toolkit's ground
model shows what Parslew, Sivalingam & Crowther (2018, section 4.1, figs. 10-11) report for
their guinea fowl trial.  These tests read the file with the toolkit's reader, simulate it
on soft, firm and hard ground (adaptive integrator) and check each published statement
with the tolerance the file states.  The checks are computed here from the simulation
results and Pinocchio directly, not with the script's own metric code.
"""

from __future__ import annotations

import importlib.util
import math
import re
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, LEG_JOINTS, G
from avianid.kinematics import read_kinematics, relative_to_anatomical
from avianid.model import load_bird
from avianid.simulate import SimulationSettings, simulate

ROOT = Path(__file__).resolve().parent.parent
TRIAL = ROOT / "data" / "kinematics" / "guinea_fowl_ground.csv"
SCRIPT = ROOT / "data" / "kinematics" / "reconstruct_guinea_fowl.py"
FRAME_S = 0.02  # interval of the paper's fig. 10 frames

TARGET_KEYS = {
    "soft_cop_offset_frames_1_3_over_foot", "soft_rear_toe_off_time_s", "soft_tipping_time_s",
    "soft_cop_ahead_of_front_toe_at_rear_toe_off_over_foot", "soft_stutters",
    "soft_min_fy_over_mg_mid_push", "soft_peak_fy_over_mg", "firm_rocking_phases",
    "firm_first_stutter_over_toe_off", "firm_stutters", "firm_touchdown_peak_fy_over_mg",
    "firm_touchdown_peak_time_over_toe_off", "firm_take_off_before_soft_s",
    "hard_first_stutter_over_toe_off", "hard_stutters", "take_off_time_min_s", "take_off_time_max_s",
    "take_off_speed_spread", "take_off_angle_spread_deg",
    "foot_pitch_difference_soft_firm_deg", "tipping_before_take_off",
    "leg_extension_rate_at_take_off_m_s",
}


@pytest.fixture(scope="module")
def trial():
    return read_kinematics(TRIAL)


@pytest.fixture(scope="module")
def bird():
    return load_bird("guinea_fowl", "ground", wings=False)


@pytest.fixture(scope="module")
def runs(trial, bird):
    settings = SimulationSettings(integrator="adaptive", output_step_s=2e-4)
    motion = trial.motion()
    return {k: simulate(bird.model, motion, k, settings=settings) for k in ("soft", "firm", "hard")}


@pytest.fixture(scope="module")
def T(trial):
    return trial.metadata.toe_off_time_s


def _loads(r):
    """Rear and front toe normal forces (n,) [N] and the rear share (NaN at < 5 % weight)."""
    fa = r.contact_force[:, r.toe_index(FRAME_REAR_TOE), 1]
    fc = r.contact_force[:, r.toe_index(FRAME_FRONT_TOE), 1]
    tot = fa + fc
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(tot > 0.05 * r.total_mass_kg * G, fa / tot, np.nan)
    return fa, fc, share


def _cop_along_foot(r, t):
    """CoP as a fraction of the foot at time t (0 rear toe, 1 front toe, world positions)."""
    i = int(np.searchsorted(r.t, t - 1e-12))
    xa = r.contact_position[i, r.toe_index(FRAME_REAR_TOE), 0]
    xc = r.contact_position[i, r.toe_index(FRAME_FRONT_TOE), 0]
    return (r.cop_x[i] - xa) / (xc - xa)


def _fy_over_mg(r):
    return r.grf[:, 1] / (r.total_mass_kg * G)


# ------------------------------------------------------------------ the file itself


def test_the_file_says_it_is_a_reconstruction_and_names_its_targets(trial):
    md = trial.metadata
    assert md.provenance == "reconstructed"
    assert md.notes.startswith("RECONSTRUCTION, NOT MEASURED DATA")
    assert "not measured" in md.source
    for cited in ("Parslew", "Henry, Ellerby & Marsh 2005", "reconstruct_guinea_fowl.py"):
        assert cited in md.source
    assert (md.convention, md.angle_unit, md.sampling) == ("anatomical", "deg", "knots")
    assert md.species.startswith("Numida meleagris")
    targets = {k[len("target_"):]: v for k, v in md.extra if k.startswith("target_")}
    assert set(targets) == TARGET_KEYS
    for text in targets.values():  # each states its accepted range and the value achieved
        assert re.search(r"achieved [-+0-9.e]+ \((met|NOT MET)\)", text)
    # the experimental toe-off, an input: between the 5th and 6th frames of fig. 10
    assert 4 * FRAME_S <= md.toe_off_time_s <= 5 * FRAME_S


def test_fifteen_knots_from_the_crouch(trial):
    t = trial.t
    assert t.size == 15  # the paper digitised 15 points
    assert t[0] == 0.0  # t = 0 is the crouch
    np.testing.assert_allclose(np.diff(t), 0.01, rtol=0, atol=1e-12)
    assert trial.labels == ("toe", "ankle", "knee", "hip")


def test_the_design_parameters_regenerate_the_knots(trial):
    """The x_design_* metadata and the script give back the file's knots (1e-9 deg)."""
    spec = importlib.util.spec_from_file_location("reconstruct_guinea_fowl", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    try:
        spec.loader.exec_module(mod)
    finally:
        del sys.modules[spec.name]
    kw = {k[len("x_design_"):]: v for k, v in trial.metadata.extra if k.startswith("x_design_")}
    vals = {k: tuple(float(x) for x in v.split(",")) for k, v in kw.items()}
    design = mod.FowlDesign(**{k: (v[0] if len(v) == 1 else v) for k, v in vals.items()})
    geo = mod.LegGeometry.of(load_bird("guinea_fowl", "ground", wings=False))
    q, _, residual = mod.design_knots(design, geo)
    assert residual < 1e-8
    np.testing.assert_allclose(np.degrees(trial.relative()), np.degrees(q), rtol=0, atol=1e-9)


def test_included_angles_stay_anatomical(trial):
    """Henry et al. included angles within 30-170 deg (the model's range is 0-180)."""
    motion = trial.motion()
    t = np.linspace(motion.t_start, motion.t_end, 1401)
    q = motion.evaluate(t)[0]
    incl = relative_to_anatomical({j: q[:, i] for i, j in enumerate(LEG_JOINTS)})
    for j in LEG_JOINTS:
        a = np.degrees(incl[j])
        assert a.min() >= 30.0 - 1e-9 and a.max() <= 170.0 + 1e-9, j


# Statements the bundled reconstruction does not meet (its metadata says "NOT MET" for each):
# strict xfails, so a better reconstruction that meets them makes these tests fail until the
# marks are removed.
NOT_MET_TOE_MINIMUM = pytest.mark.xfail(
    strict=True, reason="reconstruction: the toe angle's minimum is at 0.0525 s, just after the "
    "0.01-0.05 s window (x_check_toe_angle_drop_deg)")
NOT_MET_HARD_ONE_STUTTER = pytest.mark.xfail(
    strict=True, reason="reconstruction: hard ground stutters twice (0.048, 0.074 s), the paper's "
    "once like firm (target_hard_stutters)")
NOT_MET_SOFT_TAKE_OFF_BY_0_10 = pytest.mark.xfail(
    strict=True, reason="reconstruction: soft ground takes off at 0.101 s, 1 ms after the 6th "
    "frame (target_take_off_time_max_s)")


def _toe_angle_minimum(trial):
    """(time [s], TMT angle there [deg], angle at t = 0 [deg]) of the early toe drop."""
    motion = trial.motion()
    t = np.linspace(0.0, 0.08, 801)
    toe = np.degrees(motion.evaluate(t)[0][:, 0])
    i = int(np.argmin(toe))
    return float(t[i]), float(toe[i]), float(toe[0])


def test_toe_angle_drops_early_then_opens_before_take_off(trial, runs):
    """The characteristic early drop of the TMT (toe) angle, then its final extension."""
    _, toe_min, toe_0 = _toe_angle_minimum(trial)
    assert toe_0 - toe_min >= 5.0
    t_to = runs["soft"].summary.take_off_time_s
    toe_to = math.degrees(float(trial.motion().evaluate(np.array([t_to]))[0][0, 0]))
    assert toe_to - toe_min >= 8.0


@NOT_MET_TOE_MINIMUM
def test_toe_angle_minimum_within_the_first_50_ms(trial):
    t_min, _, _ = _toe_angle_minimum(trial)
    assert 0.01 <= t_min <= 0.05


def test_crouch_cog_over_the_foot_and_lowest(trial, bird):
    """Pinocchio's CoM of the flat-footed bird: over the middle half of the foot at t = 0
    (the static start needs the CoG over the foot) and never 0.5 mm below it while the
    design keeps the foot flat (t <= 0.05 s): t = 0 is the lowest CoG."""
    motion = trial.motion()
    t = np.linspace(0.0, 0.05, 201)
    q = motion.evaluate(t)[0]
    model, data = bird.model, bird.model.createData()
    com = np.array([pin.centerOfMass(model, data, np.r_[0.0, 0.0, 0.0, qi])[:2] for qi in q])
    morph = bird.morphology
    u = (com[0, 0] - morph.rear_toe_x_m) / morph.foot_length_m
    assert 0.25 <= u <= 0.75
    assert com[:, 1].min() >= com[0, 1] - 5e-4


# ------------------------------------------------------------------ soft ground (fig. 10a)


def test_soft_cop_near_foot_centre_in_the_first_three_frames(runs):
    r = runs["soft"]
    for k in range(3):
        assert abs(_cop_along_foot(r, k * FRAME_S) - 0.5) <= 0.25, k


def test_soft_rear_toe_leaves_at_the_fourth_frame_and_stays_off(runs):
    r = runs["soft"]
    s = r.summary
    assert 0.05 <= s.rear_toe_off_time_s <= 0.07  # the 4th frame is t = 0.06 s
    assert s.tipping_time_s == s.rear_toe_off_time_s  # it never comes down again
    fa, fc, _ = _loads(r)
    after = (r.t > s.rear_toe_off_time_s + 1e-4) & (r.t < s.take_off_time_s)
    assert np.all(fa[after] == 0.0) and np.all(fc[after] > 0.0)
    # the CoP just ahead of the front toe (its sunken contact force leans forward)
    i = int(np.searchsorted(r.t, s.rear_toe_off_time_s + 1e-3))
    xc = r.contact_position[i, r.toe_index(FRAME_FRONT_TOE), 0]
    ahead = (r.cop_x[i] - xc) / r.toe_length_m
    assert 0.0 <= ahead <= 0.15


def test_soft_narrowly_avoids_the_stutter(runs, T):
    r = runs["soft"]
    assert not r.summary.stutter
    w = (r.t >= 0.3 * T) & (r.t <= 0.7 * T)
    least = _fy_over_mg(r)[w].min()
    assert 0.0 < least <= 0.5


def test_soft_peak_force_of_the_order_henry_measured(runs):
    """Henry et al. 2005: 5.3 body weights; accepted 5.3 +- 1 (soft has no impact spikes)."""
    r = runs["soft"]
    peak = r.summary.peak_vertical_force_over_weight
    assert 4.3 <= peak <= 6.3
    # the summary's peak against the output series (sampled every 0.2 ms): within 1 %
    assert _fy_over_mg(r).max() == pytest.approx(peak, rel=0.01)


def test_soft_take_off_velocity_equals_the_ground_impulse(runs):
    """Impulse-momentum (a second method for the reported take-off velocity): the CoM
    starts at rest, so v(t_to) = integral of (F / m - g) dt (trapezoid on the 0.2 ms
    output samples; smooth soft-ground force, 1 % tolerance)."""
    r = runs["soft"]
    s = r.summary
    w = r.t <= s.take_off_time_s
    acc = r.grf[w] / r.total_mass_kg - np.array([0.0, G])
    v = np.trapezoid(acc, r.t[w], axis=0)
    v += acc[-1] * (s.take_off_time_s - r.t[w][-1])
    assert np.hypot(*v) == pytest.approx(s.take_off_speed_m_s, rel=0.01)
    assert math.degrees(math.atan2(v[1], v[0])) == pytest.approx(s.take_off_angle_deg, abs=1.0)


# ------------------------------------------------------------------ firm and hard (fig. 10b, 11)


def test_firm_cop_rocks_front_rear_front_in_the_first_three_frames(runs):
    """The CoP within 5 % of the foot length of the front, rear, front toe (that toe
    carrying >= 95 % of the load), in that order, by the end of the 3rd frame period."""
    r = runs["firm"]
    _, _, share = _loads(r)
    want, seen = ((lambda s: s <= 0.05), (lambda s: s >= 0.95), (lambda s: s <= 0.05)), []
    for t, s in zip(r.t, share, strict=True):
        if t > 0.05 or len(seen) == 3:
            break
        if np.isfinite(s) and want[len(seen)](s):
            seen.append(t)
    assert len(seen) == 3, seen


@pytest.mark.parametrize("kind", ["firm", "hard"])
def test_firm_and_hard_stutter_near_half_the_toe_off_time(runs, T, kind):
    r = runs[kind]
    stutters = r.summary.stutter_times_s
    assert len(stutters) >= 1
    assert 0.4 <= stutters[0] / T <= 0.6
    # all contact lost: the vertical acceleration is -g (no ground force) just after
    i = int(np.searchsorted(r.t, stutters[0] + 5e-4))
    assert r.grf[i, 1] == 0.0
    assert r.com_acceleration[i, 1] == pytest.approx(-G, abs=1e-9)


@pytest.mark.parametrize("kind", ["firm", pytest.param("hard", marks=NOT_MET_HARD_ONE_STUTTER)])
def test_firm_and_hard_stutter_once(runs, kind):
    assert len(runs[kind].summary.stutter_times_s) == 1


def test_firm_touchdown_after_the_stutter_exceeds_twenty_body_weights(runs, T):
    r = runs["firm"]
    t_s = r.summary.stutter_times_s[0]
    w = (r.t >= t_s) & (r.t <= t_s + 0.02)
    i = int(np.argmax(r.grf[w, 1]))
    assert _fy_over_mg(r)[w][i] >= 20.0
    assert 0.5 <= r.t[w][i] / T <= 0.7


def test_firm_takes_off_before_soft(runs):
    assert runs["firm"].summary.take_off_time_s < runs["soft"].summary.take_off_time_s


# ------------------------------------------------------------------ take-off (all three)


@pytest.mark.parametrize("kind", ["firm", "hard", "soft"])
def test_take_off_after_the_fifth_frame(runs, kind):
    assert 4 * FRAME_S <= runs[kind].summary.take_off_time_s


@pytest.mark.parametrize("kind", ["firm", "hard", pytest.param("soft", marks=NOT_MET_SOFT_TAKE_OFF_BY_0_10)])
def test_take_off_by_the_sixth_frame(runs, kind):
    assert runs[kind].summary.take_off_time_s <= 5 * FRAME_S


def test_take_off_is_insensitive_to_stiffness(runs):
    s = {k: r.summary for k, r in runs.items()}
    speed = np.array([x.take_off_speed_m_s for x in s.values()])
    angle = np.array([x.take_off_angle_deg for x in s.values()])
    assert (speed.max() - speed.min()) / speed.mean() <= 0.05
    assert angle.max() - angle.min() <= 3.0
    assert 2.0 <= speed.min() and speed.max() <= 4.5  # a few m/s: a guinea fowl jump
    assert 60.0 <= angle.min() and angle.max() <= 85.0  # forward and up (fig. 10)


def test_foot_orientation_before_take_off_agrees_within_two_degrees(runs):
    pitch = {}
    for k in ("soft", "firm"):
        r = runs[k]
        i = int(np.searchsorted(r.t, r.summary.take_off_time_s, side="right")) - 1
        pitch[k] = math.degrees(float(r.foot_pitch[i]))
    assert abs(pitch["soft"] - pitch["firm"]) <= 2.0


@pytest.mark.parametrize("kind", ["soft", "firm", "hard"])
def test_each_tips_onto_the_front_toe_then_takes_off(runs, kind):
    r = runs[kind]
    s = r.summary
    assert s.tipping_time_s is not None and s.tipping_time_s < s.take_off_time_s
    fa, fc, _ = _loads(r)
    last = (r.t > s.tipping_time_s + 1e-4) & (r.t < s.take_off_time_s)
    assert np.all(fa[last] == 0.0) and np.any(fc[last] > 0.0)
    # the body pitches nose-up moderately from the crouch to take-off
    rise = s.body_pitch_at_take_off_deg - math.degrees(float(r.body_pitch[0]))
    assert 5.0 <= rise <= 30.0


def test_the_leg_keeps_extending_after_take_off(trial, bird, runs):
    """TMT joint to hip distance (Pinocchio frame placements) still growing at each
    take-off, and longest after it: take-off is not full extension (paper fig. 3b)."""
    motion = trial.motion()
    model, data = bird.model, bird.model.createData()
    hip = model.getJointId("hip")

    def length(t):
        q = motion.evaluate(np.atleast_1d(t))[0]
        out = []
        for qi in q:
            pin.forwardKinematics(model, data, np.r_[0.0, 0.0, 0.0, qi])
            out.append(np.linalg.norm(data.oMi[hip].translation[:2]))  # TMT joint at origin
        return np.array(out)

    t = np.linspace(motion.t_start, motion.t_end, 561)
    L = length(t)
    for k, r in runs.items():
        t_to = r.summary.take_off_time_s
        rate = (length(t_to + 1e-4) - length(t_to - 1e-4))[0] / 2e-4
        assert rate > 0.05, k
        assert t[int(np.argmax(L))] > t_to, k


def test_the_metadata_reports_what_the_simulation_gives(trial, runs):
    """The achieved values written into the file are those of the bundled knots."""
    extras = trial.metadata.extras
    for k, r in runs.items():
        text = extras[f"x_{k}_take_off"]
        t_to, speed, angle = (float(x) for x in re.findall(r"[-+]?\d*\.\d+(?:e[-+]?\d+)?|\d+", text)[:3])
        s = r.summary
        assert s.take_off_time_s == pytest.approx(t_to, rel=1e-3)
        assert s.take_off_speed_m_s == pytest.approx(speed, rel=1e-3)
        assert s.take_off_angle_deg == pytest.approx(angle, abs=0.01)
