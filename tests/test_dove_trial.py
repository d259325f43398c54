"""Acceptance tests of the bundled diamond dove perch trial, a RECONSTRUCTION.

``data/kinematics/diamond_dove_perch.csv`` is not measured data: it was made by
``data/kinematics/reconstruct_diamond_dove.py`` so that the toolkit's perch model shows what
Parslew, Sivalingam & Crowther (2018, sec. 4.1, figs. 8-9) report.  These tests read it with
the toolkit's own reader, run the perch job with and without wings, and check each published
statement against the tolerance the reconstruction promises, the file's honesty (it says
what it is and what it achieves) and its plausibility; two closed-form identities of the
massless-leg model check the reactions independently of Pinocchio.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from avianid.conventions import LEG_JOINTS, G
from avianid.jobs import VALID_T_OVER_T, run_perch
from avianid.kinematics import (
    WingKinematicsParams,
    check_limits,
    read_kinematics,
    relative_to_absolute,
    wing_motion,
)
from avianid.model import load_bird

from .conftest import ROOT

PATH = ROOT / "data" / "kinematics" / "diamond_dove_perch.csv"

# Paper statements (sec. 4.1, figs. 8-9; REFERENCE.md) and the tolerances promised for
# them.  Values with wings unless stated; wing effects are peak with / peak without - 1.
TARGETS = {
    "fy_zero_crossing": (0.07, 0.03),
    "peak_fy_over_mg": (2.0, 0.2),
    "fx_sign_change": (0.7, 0.05),
    "peak_torque_normalised": (1.5, 0.15),
    "wing_effect_peak_fy": (0.15, 0.04),
    "wing_effect_peak_torque": (0.09, 0.04),
    "window_extension_deg": (45.0, 7.0),
}


class Trial:
    """The bundled trial sampled at 1 kHz and run through the perch job."""

    def __init__(self):
        self.kf = read_kinematics(PATH)
        self.motion = self.kf.motion()
        extras = self.kf.metadata.extras
        self.wing = WingKinematicsParams(**{k.removeprefix("x_wing_"): float(v)
                                            for k, v in extras.items()
                                            if k.startswith("x_wing_")})
        self.T = self.kf.metadata.toe_off_time_s
        t0, t1 = self.motion.t_start, self.motion.t_end
        self.t = np.linspace(t0, t1, int(round((t1 - t0) * 1000)) + 1)
        self.leg = self.motion.sample(self.t)
        self.birds = {True: load_bird("diamond_dove", "ground", wings=True),
                      False: load_bird("diamond_dove", "ground", wings=False)}
        with_wings = self.leg.merge(wing_motion(self.wing, t1, t_begin=t0).sample(self.t))
        self.res = {True: run_perch(self.birds[True], with_wings, self.T),
                    False: run_perch(self.birds[False], self.leg, self.T)}

    def achieved(self, key: str) -> float:
        sw, sn = self.res[True].summary, self.res[False].summary
        if key == "wing_effect_peak_fy":
            k = "peak_vertical_force_over_weight"
            return sw[k] / sn[k] - 1.0
        if key == "wing_effect_peak_torque":
            k = "peak_grip_torque_normalised"
            return sw[k] / sn[k] - 1.0
        return sw[{"fy_zero_crossing": "vertical_force_zero_crossing_over_T",
                   "peak_fy_over_mg": "peak_vertical_force_over_weight",
                   "fx_sign_change": "horizontal_force_turns_negative_over_T",
                   "peak_torque_normalised": "peak_grip_torque_normalised",
                   "window_extension_deg": "window_extension_deg_at_disengagement"}[key]]


@pytest.fixture(scope="module")
def trial() -> Trial:
    return Trial()


# --------------------------------------------------------------------------- honesty


def test_file_says_it_is_a_reconstruction_and_names_its_sources(trial):
    md = trial.kf.metadata
    assert md.provenance == "reconstructed"
    assert md.notes.startswith("RECONSTRUCTION, NOT MEASURED DATA")
    assert "Geopelia cuneata" in md.species
    for cited in ("Parslew", "5:181544", "Provini & Abourachid 2018", "Provini et al. 2012",
                  "reconstruct_diamond_dove.py"):
        assert cited in md.source
    assert (md.convention, md.angle_unit, md.sampling) == ("absolute", "deg", "knots")


def test_metadata_names_every_target_and_reports_the_achieved_value(trial):
    extras = trial.kf.metadata.extras
    for key, (value, tol) in TARGETS.items():
        text = extras[f"target_{key}"]
        assert text.startswith(f"{value:.4g} +- {tol:.4g}")
        stated = float(re.search(r"achieved (\S+) with wings", text).group(1))
        # written with 4 significant digits: the file must state what the toolkit computes
        assert stated == pytest.approx(trial.achieved(key), rel=6e-4, abs=1e-9)


def test_timing_follows_the_paper_frames(trial):
    """10 equally spaced knots over the 8 frames of fig. 8 (0.033 s apart); T = 0.165 s so
    that t/T = 0.7 falls between frames 4 and 5 (0.099 and 0.132 s)."""
    np.testing.assert_allclose(trial.kf.t, np.linspace(0.0, 7 * 0.033, 10), rtol=0,
                               atol=1e-12)
    assert trial.T == pytest.approx(0.165)
    assert 3 * 0.033 < VALID_T_OVER_T * trial.T < 4 * 0.033
    np.testing.assert_array_equal(trial.kf.column("foot"), 0.0)  # foot held on the perch


# --------------------------------------------------------------------------- kinematics


def test_spline_passes_through_the_knots(trial):
    q_knots = trial.kf.relative()
    q, _, _ = trial.motion.evaluate(trial.kf.t)
    np.testing.assert_allclose(q, q_knots, rtol=0, atol=1e-12)
    # and the segment angles rebuilt from the joint angles are the file's own
    phi = relative_to_absolute({j: q[:, i] for i, j in enumerate(LEG_JOINTS)}, 0.0)
    for seg in ("tarsometatarsus", "tibiotarsus", "femur", "body"):
        np.testing.assert_allclose(phi[seg], trial.kf.column(seg), rtol=0, atol=1e-12)


def test_joints_stay_within_their_limits_at_every_sample(trial):
    check_limits(trial.leg.q, LEG_JOINTS)  # raises on the first violation
    q = trial.leg.q
    included = np.degrees(np.column_stack([q[:, 0], math.pi + q[:, 1], math.pi - q[:, 2],
                                           -q[:, 3]]))
    assert included.min() > 30.0 and included.max() < 171.0  # clear of (0, 180) deg
    traj = trial.res[True].trajectory
    for name, (lo, hi) in trial.birds[True].joint_limits().items():
        col = traj.q[:, traj.index(name)]
        assert lo - 1e-12 <= col.min() and col.max() <= hi + 1e-12, name


def test_the_job_loader_builds_the_same_motion(trial):
    """avianid.kinematics.trials (what ``avianid perch`` runs) reads the x_wing_* keys the same way."""
    from avianid.kinematics import load_trial

    job = load_trial("diamond_dove_perch")
    assert job.has_wings and job.reconstructed and job.toe_off_time_s == trial.T
    traj = job.motion.sample(trial.t)
    mine = trial.res[True].trajectory
    np.testing.assert_allclose(traj.select(mine.joint_names).q, mine.q, rtol=0, atol=1e-12)


def test_wing_upstroke_ends_at_or_just_after_toe_off(trial):
    w = trial.wing
    end = w.t_start + w.upstroke_period_s
    assert trial.T <= end <= trial.T + 0.02
    assert w.t_start >= 0.0


# --------------------------------------------------------------------------- the paper


@pytest.mark.parametrize("key", list(TARGETS))
def test_published_statement_within_its_tolerance(trial, key):
    value, tol = TARGETS[key]
    assert abs(trial.achieved(key) - value) <= tol, (key, trial.achieved(key))


def test_reactions_have_the_described_shape(trial):
    r = trial.res[True].reactions
    tt, f, torque = r.t_over_T, r.force_over_weight, r.torque_normalised
    # at the start of the countermovement the grip pulls the body down and stops the foot
    # rotating backwards; the horizontal reaction is positive at first
    assert f[0, 1] < 0.0 and torque[0] < 0.0 and f[0, 0] > 0.0
    assert np.all(f[tt <= 0.6, 0] > 0.0)
    assert np.all(f[(tt > 0.75) & (tt <= 0.8), 0] < 0.0)
    # the torque turns positive and rises to its peak before disengagement
    valid = tt <= VALID_T_OVER_T + 1e-12
    assert torque[valid].argmax() > np.flatnonzero(torque > 0)[0]


def test_motion_is_plausible(trial):
    r = trial.res[True].reactions
    tt = r.t_over_T
    valid = tt <= VALID_T_OVER_T + 1e-12
    y = r.com_position_world[:, 1]
    # a countermovement: the CoM drops first, by at least 3 mm, before rising
    assert y[1] < y[0] and y[0] - y[valid].min() >= 0.003
    assert np.argmin(y[valid]) < valid.sum() - 1
    assert y.min() > 0.02  # the CoM stays above the perch
    # take-off accelerations of 2-3 g (Provini et al. 2012): |R| / mg
    peak = np.max(np.hypot(*r.force_over_weight[valid].T))
    assert 2.0 <= peak <= 3.0
    pitch = np.degrees(trial.leg.q.sum(axis=1))  # back line to the horizontal
    assert np.ptp(pitch) <= 50.5


# --------------------------------------------------------------------------- physics


def test_reaction_is_mass_times_com_acceleration_minus_gravity(trial):
    """Newton: F = m (a_G - g), with a_G from a central difference of the CoM positions the
    model reports (1 kHz).  The leg spline's acceleration is continuous with kinks at the
    knots, where the difference is off by up to ~1-2 % of g; the wing model's acceleration
    steps where the upstroke starts and ends (avianid.kinematics.wing), so the samples beside those
    two instants are skipped."""
    w = trial.wing
    steps = np.array([w.t_start, w.t_start + w.upstroke_period_s])
    for wings in (True, False):
        r = trial.res[wings].reactions
        h = r.t[1] - r.t[0]
        com = r.com_position_world
        a_fd = (com[2:] - 2 * com[1:-1] + com[:-2]) / h**2
        f_fd = r.mass_kg * (a_fd + np.array([0.0, G]))
        keep = np.ones(r.t.size - 2, bool)
        if wings:
            keep = np.abs(r.t[1:-1, None] - steps).min(axis=1) > 1.01 * h
        np.testing.assert_allclose(f_fd[keep] / r.weight_n, r.force_over_weight[1:-1][keep],
                                   rtol=0, atol=0.02)


def test_grip_torque_is_the_moment_of_the_body_reaction_without_wings(trial):
    """Massless legs and no wings: the body is the only mass, so the moment about the perch
    is M = x_G F_y - y_G F_x + I_zz theta'' with theta the back-line angle (the sum of the
    joint angles, the foot being fixed) and I_zz the body spheroid's transverse inertia."""
    r = trial.res[False].reactions
    bird = trial.birds[False]
    morph = bird.morphology
    a, b = morph.body_semi_axes_m
    izz = 0.2 * morph.mass_kg * (a * a + b * b)  # prolate spheroid (REFERENCE.md)
    theta_dd = trial.leg.a.sum(axis=1)
    x, y = r.com_position_world.T
    fx, fy = r.force_world.T
    expected = x * fy - y * fx + izz * theta_dd
    np.testing.assert_allclose(r.moment_contact, expected, rtol=1e-9,
                               atol=1e-9 * r.weight_n * morph.leg_length_max_m)
