"""Reconstruct the diamond dove perch take-off trial, ``diamond_dove_perch.csv``.

THIS IS A RECONSTRUCTION, NOT A MEASUREMENT.  Parslew, Sivalingam & Crowther (2018, R. Soc.
Open Sci. 5:181544, section 3) digitised the leg of a diamond dove (*Geopelia cuneata*)
jumping from a perch in the high-speed videos of Provini & Abourachid (2018, Sci. Nat.
105:12): segment angles at 10 equally spaced frames, interpolated with a cubic spline, plus
a sinusoidal wing model whose upstroke period and elevation amplitude they estimated from
the same videos.  Neither the digitised angles nor the wing parameters are published.  This
script makes a joint-angle set and wing parameters *of the same form* whose perch inverse
dynamics (``avianid.jobs.perch.run_perch``) show what the paper reports (section 4.1, figs. 8-9;
see ``TARGETS``).  It documents how; the data file it writes says so in its metadata.

Timing (an assumption, see REFERENCE.md): the paper's fig. 8 shows 8 frames 0.033 s apart
starting at the initiation of the countermovement; the kinematics here span those frames,
t = 0 ... 0.231 s, with 10 equally spaced knots (the paper's count).  The toes disengage
around frames 4-5, so the toe-off time is taken as T = 0.165 s (frame 6): t/T = 0.7, where
the paper stops trusting the perch model, falls between frames 4 and 5 (0.099-0.132 s).

The parametric model (:class:`DoveDesign`), from which the knots are generated:

* **Body (CoG) motion at the knots**, designed in the paper's normalisation: the vertical
  and horizontal reaction F/(m g) = a_G / g + (0, 1) of the body CoG and the body's angular
  acceleration, each given at the knots and linear in between - the form a not-a-knot
  cubic spline's acceleration has (piecewise linear, with no kink at knots 1 and 8).  The
  body starts at rest at (``cog_x0_m``, ``cog_y0_m``) from the perch with pitch
  ``pitch0_rad``; integrating the accelerations gives its position and pitch at the knots.
  The leg being massless (the paper's default), the body *is* the whole bird without
  wings, so these are the reactions the perch must supply, up to the spline's
  interpolation in joint space (which the fit corrects for).  After the toes of the real
  bird disengage (t/T > 0.7) the perch model cannot let go; there the design only has to
  keep the hip within reach, not let the body sink back and bring it to rest by the end of
  the trial.  Results there are meaningless (the paper's greyed region).
* **Tarsometatarsus angle** to the horizontal: PCHIP through ``tmt_rad`` at t/T = 0, 0.3,
  0.7 and 1.0 (then held): the TMT rotates forward about the perch.  With the hip placed by
  the body motion this is the leg's one remaining freedom.
* **Leg inverse kinematics** at each knot: ankle from the TMT angle, hip from the CoG and the
  pitch (the species' CoG-from-hip offset), knee from the tibiotarsus-femur triangle with the
  knee in front of the ankle-hip line (a bird's knee points forward).  The knots are stored
  as absolute segment angles (what the paper measured on video frames); the toolkit's reader
  converts them to joint angles and splines them (not-a-knot).
* **Wings**: ``avianid.kinematics.wing`` (the paper's sinusoidal elevation-and-extension upstroke, the
  wing fully flexed at the start and fully extended at the end of the upstroke) with the
  upstroke start and end (the first downstroke begins at or just after toe-off, paper
  section 3), the lowest and highest shoulder elevation and a constant shoulder sweep (the
  folded wing lies back along the body).  Flexion angles, shoulder pitch and wrist twist keep
  the wing module's defaults.  The file's ``x_wing_*`` metadata give every
  :class:`avianid.kinematics.wing.WingKinematicsParams` field.

Fitting: the design vector is tuned with ``scipy.optimize.least_squares`` (trust-region,
bounded; deterministic from the fixed start :data:`START`) on residuals computed from the
toolkit's own pipeline - knots -> cubic spline -> 1 kHz samples -> ``run_perch`` with the wing
model and without wings (``load_bird(..., wings=False)`` lumps the wing mass into the body).
Each target contributes a gentle pull to the published value and a steep wall at half its
tolerance; penalties keep the motion anatomically plausible and the paper's described
shapes (see :func:`residuals`).  The targets conflict through the leg's geometry (a large
torque wants the CoG far ahead of the perch, a 45 deg window wants it high, the hip cannot
extend without limit), so the fit settles where they balance; the achieved values are
written into the file's metadata next to each target.

What came out (details in the file's metadata): a dove perched upright (back line ~45 deg
nose-up, CoG ~28 mm ahead of and ~55 mm above the perch) that crouches ~18 mm while tipping
forward, pushes off with F_y/mg ~2.1, and reaches disengagement with the back line near
horizontal; the nose-up angular acceleration that stops this forward rotation adds to the
peak grip torque.  Every target is met within its tolerance, the torque at the low end
(~1.42 with wings).  The wing effects depend strongly on the wing geometry: with the
wing module's unswept fold (forearm folded forward) the wings raise peak F_y by ~33 % and
the torque by ~66 %; a sweep of about -42 deg brings them to ~13 % and ~11 %.

Re-run (a few seconds to a minute on one core; the same inputs give the same file)::

    python data/kinematics/reconstruct_diamond_dove.py            # fit and write the CSV
    python data/kinematics/reconstruct_diamond_dove.py --check    # evaluate the bundled CSV
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import least_squares

HERE = Path(__file__).resolve().parent
if str(HERE.parent.parent) not in sys.path:  # run from a source checkout without install
    sys.path.insert(0, str(HERE.parent.parent))

from avianid.conventions import LEG_JOINTS, G  # noqa: E402
from avianid.errors import InputError  # noqa: E402
from avianid.kinematics.angles import ABSOLUTE_SEGMENTS  # noqa: E402
from avianid.kinematics.csv_file import KinematicsFile, KinematicsMetadata, read_kinematics, write_kinematics  # noqa: E402
from avianid.kinematics.trajectory import JointMotion  # noqa: E402
from avianid.model.bird import BirdModel, load_bird  # noqa: E402
from avianid.jobs.perch import VALID_T_OVER_T, PerchResult, run_perch  # noqa: E402
from avianid.kinematics.wing import WingKinematicsParams, wing_motion  # noqa: E402

OUTPUT = HERE / "diamond_dove_perch.csv"
SPECIES = "diamond_dove"

FRAME_INTERVAL_S = 0.033
"""Interval between the frames of the paper's fig. 8 [s]."""
N_FRAMES = 8
T_END_S = (N_FRAMES - 1) * FRAME_INTERVAL_S
"""Span of the kinematics: the 8 frames of fig. 8 (0.231 s)."""
N_KNOTS = 10
"""The paper measured segment angles at 10 equally spaced times."""
TOE_OFF_TIME_S = 0.165
"""T, the observed loss of toe-perch contact (assumed: frame 6 of fig. 8, so that t/T = 0.7
lies between frames 4 and 5, where the paper says the toes disengage)."""
SAMPLE_RATE_HZ = 1000.0

SOURCES = ("reconstructed (not measured) to match Parslew, Sivalingam & Crowther 2018 "
           "R. Soc. Open Sci. 5:181544 sec. 4.1 figs 8-9 (perch model of a diamond dove "
           "filmed by Provini & Abourachid 2018 Sci. Nat. 105:12); take-off acceleration "
           "2-3 g from Provini et al. 2012 J. Exp. Biol. 215:4115; made by "
           "data/kinematics/reconstruct_diamond_dove.py")


def knot_times() -> np.ndarray:
    """The 10 equally spaced knot times [s] over [0, T_END_S]."""
    return np.linspace(0.0, T_END_S, N_KNOTS)


def sample_times() -> np.ndarray:
    """Analysis grid: SAMPLE_RATE_HZ over the knot span [s]."""
    return np.linspace(0.0, T_END_S, int(round(T_END_S * SAMPLE_RATE_HZ)) + 1)


# ---------------------------------------------------------------------------------------
# Targets
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Target:
    """A published statement the reconstruction must show: value +- tolerance [unit]."""

    key: str
    value: float
    tolerance: float
    unit: str
    statement: str


TARGETS: tuple[Target, ...] = (
    Target("fy_zero_crossing", 0.07, 0.03, "t/T",
           "F_y/mg starts negative and reaches 0 at t/T ~ 0.07 (sec. 4.1, fig. 9b)"),
    Target("peak_fy_over_mg", 2.0, 0.2, "1",
           "F_y/mg peaks at ~2 (sec. 4.1, fig. 9b; with wings, t/T <= 0.7)"),
    Target("fx_sign_change", 0.7, 0.05, "t/T",
           "F_x positive at first, diminishing, negative at t/T ~ 0.7 (sec. 4.1, fig. 9a)"),
    Target("peak_torque_normalised", 1.5, 0.15, "1",
           "T/(m g L_max) negative early, then positive, ~1.5 before the toes disengage "
           "(sec. 4.1, fig. 9c; t/T <= 0.7)"),
    Target("wing_effect_peak_fy", 0.15, 0.04, "1",
           "wings raise peak F_y by ~15 % (peak with wings / peak without - 1)"),
    Target("wing_effect_peak_torque", 0.09, 0.04, "1",
           "wings raise the torque by ~9 % (peak with / peak without - 1)"),
    Target("window_extension_deg", 45.0, 7.0, "deg",
           "gripping extends the stable take-off angle by ~45 deg at disengagement "
           "(t/T = 0.7; fig. 8b frames 4-5)"),
)
TARGET_BY_KEY = {t.key: t for t in TARGETS}

INCLUDED_ANGLE_RANGE_DEG = {
    "tmt": (30.0, 170.0),
    "ankle": (30.0, 170.0),
    "knee": (30.0, 165.0),
    "hip": (55.0, 165.0),
}
"""Anatomical included angles (Henry et al. 2005 definitions; toe = tmt) the reconstruction
aims to keep at every sample (soft penalties), narrower than the model's (0, 180) deg
limits.  Assumed: no joint near full flexion; the knee short of locking straight; the hip
no more extended than with the femur pointing straight down from the hip while the back line
is pitched 35 deg nose-up (a bird's knee sits ahead of the hip)."""

PLAUSIBILITY = {
    "resultant_force_min_over_mg": 2.0,
    "resultant_force_max_over_mg": 3.0,
    "cog_min_height_m": 0.025,
    "countermovement_min_drop_m": 0.003,
    "pitch_range_max_deg": 50.0,
}
"""Further plausibility bounds the fit enforces (penalties) and the file reports: the peak
resultant reaction |F|/mg before disengagement within Provini et al.'s (2012) take-off
accelerations of 2-3 g (the paper compares F_y/mg ~ 2 with them); the CoG above the perch;
a countermovement (the CoG drops first); moderate body pitch changes over the trial."""


def included_angles_deg(q: np.ndarray) -> np.ndarray:
    """(n, 4) anatomical included angles [deg] of (n, 4) relative leg coordinates [rad]
    (conventions.py: toe = q_tmt, ankle = pi + q_ankle, knee = pi - q_knee, hip = -q_hip)."""
    return np.degrees(np.column_stack([q[:, 0], math.pi + q[:, 1], math.pi - q[:, 2],
                                       -q[:, 3]]))


# ---------------------------------------------------------------------------------------
# The parametric model
# ---------------------------------------------------------------------------------------


FREE_KNOTS = (0, 2, 3, 4, 5, 6, 7, 9)
"""Knots whose acceleration the design sets.  A not-a-knot cubic spline is one cubic over
the first two and over the last two intervals, so its acceleration is linear there: the
values at knots 1 and 8 are the means of their neighbours'."""


def knot_profile(free: tuple[float, ...] | np.ndarray) -> np.ndarray:
    """(10,) values at the knots from the (8,) values at ``FREE_KNOTS``."""
    v = np.empty(N_KNOTS)
    v[list(FREE_KNOTS)] = free
    v[1] = 0.5 * (v[0] + v[2])
    v[8] = 0.5 * (v[7] + v[9])
    return v


def integrate_knots(acc: np.ndarray, p0: float, v0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity at the knots of a motion whose acceleration is piecewise linear
    through ``acc`` (10,) at the knots (exact: each interval is a cubic)."""
    h = T_END_S / (N_KNOTS - 1)
    p, v = np.empty(N_KNOTS), np.empty(N_KNOTS)
    p[0], v[0] = p0, v0
    for i in range(N_KNOTS - 1):
        p[i + 1] = p[i] + h * v[i] + h * h * (2.0 * acc[i] + acc[i + 1]) / 6.0
        v[i + 1] = v[i] + 0.5 * h * (acc[i] + acc[i + 1])
    return p, v


_N_FREE = len(FREE_KNOTS)
_TMT_T_OVER_T = (0.0, 0.3, 0.7, 1.0)
_GROUPS = (("cog_x0_m", 1), ("cog_y0_m", 1), ("pitch0_rad", 1), ("fx_over_mg", _N_FREE),
           ("fy_over_mg", _N_FREE), ("pitch_acc_rad_s2", _N_FREE), ("tmt_rad", 4),
           ("wing", 5))


@dataclass(frozen=True)
class DoveDesign:
    """Parameters of the reconstruction (module docstring).  World frame with the origin at
    the perch (the TMT joint); angles [rad] anticlockwise from the horizontal.

    cog_x0_m, cog_y0_m: body CoG at t = 0 [m] (the bird starts at rest).
    pitch0_rad: body back-line angle at t = 0 [rad].
    fx_over_mg, fy_over_mg: (8,) designed F/(m g) = a / g + (0, 1) of the body CoG at the
        knots ``FREE_KNOTS``; linear in between.
    pitch_acc_rad_s2: (8,) body angular acceleration at those knots [rad/s^2].
    tmt_rad: (4,) tarsometatarsus angle to the horizontal at t/T = 0, 0.3, 0.7, 1.0 (PCHIP,
        held after 1.0) [rad]: the leg's remaining freedom once the hip is placed.
    wing: (upstroke start [s], upstroke end [s], lowest and highest shoulder elevation
        [rad], constant shoulder sweep [rad], negative = swept back) of the
        ``avianid.kinematics.wing`` model.
    """

    cog_x0_m: float
    cog_y0_m: float
    pitch0_rad: float
    fx_over_mg: tuple[float, ...]
    fy_over_mg: tuple[float, ...]
    pitch_acc_rad_s2: tuple[float, ...]
    tmt_rad: tuple[float, ...]
    wing: tuple[float, float, float, float, float]

    def __post_init__(self):
        for name, n in _GROUPS:
            value = getattr(self, name)
            arr = np.atleast_1d(np.asarray(value, dtype=float))
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                _bad(name, value, f"needs {n} finite number(s)")
            if n > 1:
                object.__setattr__(self, name, tuple(float(v) for v in arr))
        t0, t1, lo, hi, _ = self.wing
        if not (0.0 <= t0 < t1 and lo <= hi):
            _bad("wing", self.wing, "need 0 <= upstroke start < end and low <= high")

    def vector(self) -> np.ndarray:
        return np.concatenate([np.atleast_1d(np.asarray(getattr(self, n), dtype=float))
                               for n, _ in _GROUPS])

    @classmethod
    def from_vector(cls, x) -> DoveDesign:
        x = np.asarray(x, dtype=float)
        kw, i = {}, 0
        for name, n in _GROUPS:
            kw[name] = float(x[i]) if n == 1 else tuple(x[i:i + n])
            i += n
        return cls(**kw)

    def wing_params(self) -> WingKinematicsParams:
        t0, t1, lo, hi, sweep = self.wing
        return WingKinematicsParams(upstroke_period_s=t1 - t0,
                                    elevation_amplitude_rad=0.5 * (hi - lo), t_start=t0,
                                    elevation_mean_rad=0.5 * (hi + lo),
                                    shoulder_sweep_rad=sweep)


def _bad(name, value, why):
    raise InputError(why, source="DoveDesign", field=name, value=value)


_D = math.radians
START = DoveDesign(
    # Start of the fit: rounded values of exploratory fits made while writing this script,
    # which began from a hand-made guess (crouched stance on the perch; F_y/mg dipping below
    # zero, then rising to ~2; F_x/mg small and fading; the body tipping forward in the
    # countermovement and the rotation being stopped during the push; the TMT rotating
    # forward about the perch; a swept-back folded wing raised and extended through the
    # push).  Kept here so that the fit is quick and the result reproducible.
    cog_x0_m=0.0354, cog_y0_m=0.0504, pitch0_rad=_D(35.1),
    fx_over_mg=(0.22, 0.15, 0.19, 0.12, 0.09, -0.46, -0.47, 0.33),
    fy_over_mg=(-0.23, 1.25, 1.62, 1.95, 0.81, 0.23, 0.52, 1.97),
    pitch_acc_rad_s2=(0.0, -240.0, -260.0, 560.0, 370.0, 40.0, -130.0, -160.0),
    tmt_rad=(_D(100.1), _D(76.6), _D(70.7), _D(37.9)),
    wing=(0.040, 0.181, _D(-23.3), _D(56.7), _D(-39.6)),
)


def _bounds() -> tuple[np.ndarray, np.ndarray]:
    """Search box of the fit (not anatomy: anatomy is enforced by penalties)."""
    lo = DoveDesign(cog_x0_m=-0.01, cog_y0_m=0.035, pitch0_rad=_D(-30),
                    fx_over_mg=(-4.0,) * _N_FREE, fy_over_mg=(-4.0,) * _N_FREE,
                    pitch_acc_rad_s2=(-3000.0,) * _N_FREE, tmt_rad=(_D(30),) * 4,
                    wing=(0.0, TOE_OFF_TIME_S, _D(-30), _D(30), _D(-70)))
    hi = DoveDesign(cog_x0_m=0.045, cog_y0_m=0.068, pitch0_rad=_D(60),
                    fx_over_mg=(5.0,) * _N_FREE, fy_over_mg=(5.0,) * _N_FREE,
                    pitch_acc_rad_s2=(3000.0,) * _N_FREE, tmt_rad=(_D(150),) * 4,
                    wing=(0.15, TOE_OFF_TIME_S + 0.02, _D(10), _D(88), _D(10)))
    return lo.vector(), hi.vector()


def body_knots(d: DoveDesign) -> dict[str, np.ndarray]:
    """The designed body motion at the knots (each (10,)): x, y CoG position [m]; pitch
    [rad]; tmt angle [rad]; fx, fy designed F/(m g); pitch_acc [rad/s^2].  Pure."""
    fx, fy = knot_profile(d.fx_over_mg), knot_profile(d.fy_over_mg)
    acc = knot_profile(d.pitch_acc_rad_s2)
    x, _ = integrate_knots(G * fx, d.cog_x0_m)
    y, _ = integrate_knots(G * (fy - 1.0), d.cog_y0_m)
    pitch, _ = integrate_knots(acc, d.pitch0_rad)
    tau = knot_times() / TOE_OFF_TIME_S
    tmt = PchipInterpolator(_TMT_T_OVER_T, d.tmt_rad)(np.minimum(tau, _TMT_T_OVER_T[-1]))
    return {"x": x, "y": y, "pitch": pitch, "tmt": tmt, "fx": fx, "fy": fy,
            "pitch_acc": acc}


def leg_ik(bird: BirdModel, x, y, pitch, tmt) -> tuple[np.ndarray, np.ndarray]:
    """Absolute segment angles (n, 5) [rad], columns ``ABSOLUTE_SEGMENTS`` (foot fixed
    horizontal on the perch), placing the body CoG at (x, y) with the given pitch and TMT
    angle; and the cosine (n,) of the tibiotarsus-to-(ankle->hip) angle, outside [-1, 1]
    where the hip is out of reach (the angle is then clipped)."""
    m = bird.morphology
    cx, cy = m.cog_from_hip_m
    hip_x = x - (cx * np.cos(pitch) - cy * np.sin(pitch))
    hip_y = y - (cx * np.sin(pitch) + cy * np.cos(pitch))
    ank_x = m.tarsometatarsus_m * np.cos(tmt)
    ank_y = m.tarsometatarsus_m * np.sin(tmt)
    dx, dy = hip_x - ank_x, hip_y - ank_y
    dist = np.hypot(dx, dy)
    lt, lf = m.tibiotarsus_m, m.femur_m
    cos_a = (lt * lt + dist * dist - lf * lf) / (2 * lt * dist)
    # knee forward of the ankle->hip line: the tibiotarsus turns clockwise from that line
    phi_tib = np.arctan2(dy, dx) - np.arccos(np.clip(cos_a, -1.0, 1.0))
    knee_x = ank_x + lt * np.cos(phi_tib)
    knee_y = ank_y + lt * np.sin(phi_tib)
    phi_fem = np.arctan2(hip_y - knee_y, hip_x - knee_x)
    phi = np.column_stack([np.zeros_like(x), tmt, phi_tib, phi_fem, pitch])
    return np.unwrap(phi, axis=0), cos_a


def design_knots(d: DoveDesign, bird: BirdModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t_knots (10,) [s], absolute segment angles (10, 5) [rad], IK cosines (10,))."""
    p = body_knots(d)
    phi, cos_a = leg_ik(bird, p["x"], p["y"], p["pitch"], p["tmt"])
    return knot_times(), phi, cos_a


# ---------------------------------------------------------------------------------------
# Evaluation through the toolkit
# ---------------------------------------------------------------------------------------


def relative_from_absolute(phi: np.ndarray) -> np.ndarray:
    """(n, 4) relative leg joint coordinates [rad] from (n, 5) absolute segment angles
    (plain differences: conventions.py)."""
    return np.diff(phi, axis=1)


@dataclass(frozen=True)
class Evaluation:
    """The perch trial with wings (``wings``) and without (``no_wings``), and the
    achieved value of every target and plausibility check (``metrics``)."""

    wings: PerchResult
    no_wings: PerchResult
    metrics: dict


def evaluate_motion(leg: JointMotion, wing: WingKinematicsParams,
                    birds: tuple[BirdModel, BirdModel]) -> Evaluation:
    """Run the perch job on ``leg`` (+ the wing model) for (with-wings, without-wings)."""
    t = sample_times()
    leg_traj = leg.sample(t)
    with_wings = leg_traj.merge(wing_motion(wing, T_END_S).sample(t))
    res_w = run_perch(birds[0], with_wings, TOE_OFF_TIME_S)
    res_n = run_perch(birds[1], leg_traj, TOE_OFF_TIME_S)
    return Evaluation(res_w, res_n, trial_metrics(res_w, res_n))


def trial_metrics(res_w: PerchResult, res_n: PerchResult) -> dict:
    """Achieved values (targets: TARGETS keys, with wings unless marked ``_no_wings``)."""
    sw, sn = res_w.summary, res_n.summary
    r = res_w.reactions
    tt = r.t_over_T
    valid = tt <= VALID_T_OVER_T + 1e-12
    f = r.force_over_weight
    q = res_w.trajectory.select(LEG_JOINTS).q
    incl = included_angles_deg(q)
    pitch = np.degrees(q.sum(axis=1))
    y = r.com_position_world[:, 1]
    out = {
        "fy_zero_crossing": sw["vertical_force_zero_crossing_over_T"],
        "peak_fy_over_mg": sw["peak_vertical_force_over_weight"],
        "fx_sign_change": sw["horizontal_force_turns_negative_over_T"],
        "peak_torque_normalised": sw["peak_grip_torque_normalised"],
        "wing_effect_peak_fy": sw["peak_vertical_force_over_weight"]
        / sn["peak_vertical_force_over_weight"] - 1.0,
        "wing_effect_peak_torque": sw["peak_grip_torque_normalised"]
        / sn["peak_grip_torque_normalised"] - 1.0,
        "window_extension_deg": sw["window_extension_deg_at_disengagement"],
        "fy_zero_crossing_no_wings": sn["vertical_force_zero_crossing_over_T"],
        "peak_fy_over_mg_no_wings": sn["peak_vertical_force_over_weight"],
        "fx_sign_change_no_wings": sn["horizontal_force_turns_negative_over_T"],
        "peak_torque_normalised_no_wings": sn["peak_grip_torque_normalised"],
        "window_extension_deg_no_wings": sn["window_extension_deg_at_disengagement"],
        "fy_start_over_mg": float(f[0, 1]),
        "fx_start_over_mg": float(f[0, 0]),
        "torque_start_normalised": float(r.torque_normalised[0]),
        "peak_fy_t_over_T": sw["peak_vertical_force_t_over_T"],
        "peak_resultant_force_over_mg": float(np.max(np.hypot(f[valid, 0], f[valid, 1]))),
        "tmt_included_min_deg": float(incl[:, 0].min()),
        "tmt_included_max_deg": float(incl[:, 0].max()),
        "ankle_included_min_deg": float(incl[:, 1].min()),
        "ankle_included_max_deg": float(incl[:, 1].max()),
        "knee_included_min_deg": float(incl[:, 2].min()),
        "knee_included_max_deg": float(incl[:, 2].max()),
        "hip_included_min_deg": float(incl[:, 3].min()),
        "hip_included_max_deg": float(incl[:, 3].max()),
        "cog_min_height_m": float(y.min()),
        "countermovement_drop_m": float(y[0] - y[valid].min()),
        "pitch_range_deg": float(pitch.max() - pitch.min()),
    }
    return {k: float(v) for k, v in out.items()}


def design_motion(d: DoveDesign, bird: BirdModel) -> JointMotion:
    tk, phi, _ = design_knots(d, bird)
    return JointMotion.cubic_spline(tk, relative_from_absolute(phi), LEG_JOINTS)


# ---------------------------------------------------------------------------------------
# Fitting
# ---------------------------------------------------------------------------------------


def _hinge(v):
    return np.maximum(0.0, v)


_WALL = 0.5
"""Each target's steep penalty starts at this fraction of its tolerance."""
_SMOOTH = 0.3
"""Weight of the smoothness term on the designed accelerations."""


def residuals(x: np.ndarray, birds: tuple[BirdModel, BirdModel]) -> np.ndarray | None:
    """Weighted residuals of a design vector ``x`` (None where the design or the perch run
    is invalid).  For each target z = (achieved - value) / tolerance gives 0.3 z (a pull to
    the published value) and max(0, |z| - _WALL) / 0.1 (a steep wall inside the tolerance);
    F_x turning negative without wings gets the same with the wall at the full tolerance
    (the wings change the mean reactions little, sec. 4.1).  Then plausibility penalties,
    zero when satisfied:

    * at t = 0: F_y/mg < -0.1, F_x/mg > 0.1, torque < -0.1 (paper: all three);
    * shape as the paper describes it, with wings: F_y and the torque rising over
      t/T in [0, 0.6] (to peaks just before disengagement), F_x diminishing over [0, 0.75]
      and positive before 0.62, below -0.05 over [0.74, 0.8] (a clear sign change near 0.7);
    * peak |F|/mg before disengagement in [2, 3] (Provini et al. 2012); |F|/mg <= 4 after;
    * included angles within INCLUDED_ANGLE_RANGE_DEG at every sample; the hip within reach
      at every knot (IK cosine within +-0.97: the knee never locked straight); leg joint
      rates below 1 rad/s at t = 0 (the countermovement is just beginning);
    * CoG height >= 25 mm, and after t/T = 0.7 no more than 2 mm below its height then; a
      countermovement drop >= 3 mm; pitch range <= 50 deg; the body at rest at the end of
      the trial (designed velocity);
    * a light smoothness term on the designed accelerations (no zig-zag between knots).
    """
    try:
        d = DoveDesign.from_vector(x)
        bk = body_knots(d)
        phi, cos_a = leg_ik(birds[1], bk["x"], bk["y"], bk["pitch"], bk["tmt"])
        leg = JointMotion.cubic_spline(knot_times(), relative_from_absolute(phi), LEG_JOINTS)
        ev = evaluate_motion(leg, d.wing_params(), birds)
    except InputError:  # e.g. the CoM below the perch line: not a design to consider
        return None
    m = ev.metrics
    res = []
    for tg in TARGETS:
        v = m[tg.key]
        if not math.isfinite(v):  # feature missing: a large but finite residual
            v = tg.value + 5 * tg.tolerance
        z = (v - tg.value) / tg.tolerance
        res += [0.3 * z, _hinge(abs(z) - _WALL) / 0.1]
    tg = TARGET_BY_KEY["fx_sign_change"]
    v = m["fx_sign_change_no_wings"]
    z = ((v if math.isfinite(v) else tg.value + 5 * tg.tolerance) - tg.value) / tg.tolerance
    res += [0.3 * z, _hinge(abs(z) - 1.0) / 0.1]
    r = ev.wings.reactions
    tt = r.t_over_T
    f = r.force_over_weight
    tq = r.torque_normalised
    valid = tt <= VALID_T_OVER_T + 1e-12
    pen = [_hinge(f[0, 1] + 0.1) / 0.05, _hinge(0.1 - f[0, 0]) / 0.05,
           _hinge(tq[0] + 0.1) / 0.05]
    rise = tt <= 0.6
    pen += list(_hinge(-np.diff(f[rise, 1])) / 0.005)
    pen += list(_hinge(-np.diff(tq[rise])) / 0.005)
    pen += list(_hinge(np.diff(f[tt <= 0.75, 0])) / 0.005)
    pen += list(_hinge(0.03 - f[tt <= 0.62, 0]) / 0.02)
    pen += list(_hinge(f[(tt >= 0.74) & (tt <= 0.8), 0] + 0.05) / 0.02)
    fmag = np.hypot(f[:, 0], f[:, 1])
    pk = m["peak_resultant_force_over_mg"]
    pen += [_hinge(pk - 3.0) / 0.05, _hinge(2.0 - pk) / 0.05]
    pen += list(_hinge(fmag[~valid] - 4.0) / 0.2)
    # after disengagement the (real) bird leaves: the held body should not sink back down
    y = r.com_position_world[:, 1]
    pen += list(_hinge(np.interp(VALID_T_OVER_T, tt, y) - 0.002 - y[~valid]) / 0.001)
    incl = included_angles_deg(ev.wings.trajectory.select(LEG_JOINTS).q)
    lo, hi = np.array(list(INCLUDED_ANGLE_RANGE_DEG.values())).T
    pen += list((_hinge(lo - incl) / 1.0).ravel()) + list((_hinge(incl - hi) / 1.0).ravel())
    pen += list(_hinge(np.abs(cos_a) - 0.97) / 0.005)
    # the trial starts at the initiation of the countermovement: the leg not yet moving fast
    pen += list(_hinge(np.abs(ev.wings.trajectory.select(LEG_JOINTS).v[0]) - 1.0) / 0.5)
    pen += [_hinge(PLAUSIBILITY["cog_min_height_m"] - m["cog_min_height_m"]) / 0.001,
            _hinge(PLAUSIBILITY["countermovement_min_drop_m"] - m["countermovement_drop_m"])
            / 0.0005,
            _hinge(m["pitch_range_deg"] - PLAUSIBILITY["pitch_range_max_deg"]) / 1.0]
    for acc, p0, scale in ((G * bk["fx"], d.cog_x0_m, 0.05), (G * (bk["fy"] - 1), d.cog_y0_m, 0.05),
                           (bk["pitch_acc"], d.pitch0_rad, 1.0)):
        pen.append(integrate_knots(acc, p0)[1][-1] / scale)
    smooth = [np.diff(bk["fx"], 2) / 2.0, np.diff(bk["fy"], 2) / 2.0,
              np.diff(bk["pitch_acc"], 2) / 1500.0]
    out = np.concatenate([res, pen, _SMOOTH * np.concatenate(smooth)])
    return np.where(np.isfinite(out), out, 1e3)


def load_birds() -> tuple[BirdModel, BirdModel]:
    """(with wings, without wings) ground-kind dove models, root held at the perch."""
    return load_bird(SPECIES, "ground", wings=True), load_bird(SPECIES, "ground", wings=False)


def fit(birds: tuple[BirdModel, BirdModel], start: DoveDesign = START, *,
        max_nfev: int = 600, verbose: int = 0) -> DoveDesign:
    """Tune the design against the targets (trust-region least squares; deterministic)."""
    lo, hi = _bounds()
    x0 = np.clip(start.vector(), lo, hi)
    r0 = residuals(x0, birds)
    if r0 is None:
        raise InputError("the start design does not give a valid perch trial",
                         source="DoveDesign")

    def fun(x):
        r = residuals(x, birds)
        return np.full(r0.size, 1e3) if r is None else r  # invalid: push back hard

    sol = least_squares(fun, x0, bounds=(lo, hi), x_scale=np.maximum(0.05 * (hi - lo), 1e-4),
                        max_nfev=max_nfev, xtol=1e-10, ftol=1e-10, gtol=1e-10,
                        diff_step=1e-4, verbose=verbose)
    return DoveDesign.from_vector(sol.x)


# ---------------------------------------------------------------------------------------
# The data file
# ---------------------------------------------------------------------------------------

WING_KEY_PREFIX = "x_wing_"
"""Metadata keys ``x_wing_<field>`` hold every :class:`WingKinematicsParams` field."""


def wing_params_from_metadata(extras: dict[str, str]) -> WingKinematicsParams:
    """The wing model parameters recorded in a kinematics file's ``x_wing_*`` keys."""
    kw = {k[len(WING_KEY_PREFIX):]: float(v) for k, v in extras.items()
          if k.startswith(WING_KEY_PREFIX)}
    return WingKinematicsParams(**kw)


def evaluate_file(kf: KinematicsFile, birds: tuple[BirdModel, BirdModel]) -> Evaluation:
    """The perch trial of a kinematics file (leg knots + ``x_wing_*`` wing model)."""
    return evaluate_motion(kf.motion(), wing_params_from_metadata(kf.metadata.extras), birds)


def _g(v: float, digits: int = 4) -> str:
    return f"{v:.{digits}g}"


_PAIRED = {"fy_zero_crossing", "peak_fy_over_mg", "fx_sign_change",
           "peak_torque_normalised", "window_extension_deg"}


def _target_text(tg: Target, m: dict | None) -> str:
    text = f"{_g(tg.value)} +- {_g(tg.tolerance)} [{tg.unit}]"
    if m is not None:
        text += f"; achieved {_g(m[tg.key])} with wings"
        if tg.key in _PAIRED:
            text += f", {_g(m[tg.key + '_no_wings'])} without"
    return f"{text}; {tg.statement}"


def _check_texts(m: dict) -> list[tuple[str, str]]:
    out = []
    for joint, (lo, hi) in INCLUDED_ANGLE_RANGE_DEG.items():
        out.append((f"x_check_{joint}_included_angle_deg",
                    f"{_g(m[joint + '_included_min_deg'])} to "
                    f"{_g(m[joint + '_included_max_deg'])} (fit bounds {lo:g} to {hi:g})"))
    p = PLAUSIBILITY
    out += [
        ("x_check_peak_resultant_force_over_mg",
         f"{_g(m['peak_resultant_force_over_mg'])} for t/T <= 0.7 (fit bounds "
         f"{p['resultant_force_min_over_mg']:g} to {p['resultant_force_max_over_mg']:g}: "
         "take-off accelerations of 2-3 g, Provini et al. 2012)"),
        ("x_check_start_fy_fx_torque",
         f"F_y/mg {_g(m['fy_start_over_mg'], 3)}, F_x/mg {_g(m['fx_start_over_mg'], 3)}, "
         f"T/(m g L_max) {_g(m['torque_start_normalised'], 3)} at t = 0"),
        ("x_check_countermovement_drop_m",
         f"{_g(m['countermovement_drop_m'], 3)} (CoG drop before rising; fit bound >= "
         f"{p['countermovement_min_drop_m']:g})"),
        ("x_check_cog_min_height_m",
         f"{_g(m['cog_min_height_m'], 3)} above the perch (fit bound >= {p['cog_min_height_m']:g})"),
        ("x_check_body_pitch_range_deg",
         f"{_g(m['pitch_range_deg'], 3)} over the trial (fit bound <= "
         f"{p['pitch_range_max_deg']:g})"),
    ]
    return out


NOTES = ("RECONSTRUCTION, NOT MEASURED DATA. Leg segment angles at 10 equally spaced knots "
         "over the 8 frames of fig. 8 of Parslew et al. 2018 (0.033 s apart, t = 0 at the "
         "initiation of the countermovement); toe_off_time_s = 0.165 is assumed (the toes "
         "disengage around frames 4-5, so t/T = 0.7 falls between them); the foot is held "
         "horizontal on the perch; wing motion from the avianid.kinematics.wing model with the "
         "x_wing_* parameters. The target_* keys give each published statement with the "
         "value avianid's perch model (run_perch, 1 kHz) achieves with and without wings; "
         "x_check_* give the plausibility checks. Made and documented by "
         "data/kinematics/reconstruct_diamond_dove.py (design parameters: x_design_*)")


def kinematics_file(d: DoveDesign, bird: BirdModel, metrics: dict | None = None
                    ) -> KinematicsFile:
    """The data file of design ``d`` (metadata with the achieved ``metrics`` if given)."""
    tk, phi, _ = design_knots(d, bird)
    extra = [(f"target_{tg.key}", _target_text(tg, metrics)) for tg in TARGETS]
    wp = d.wing_params()
    extra += [(WING_KEY_PREFIX + f.name, repr(float(getattr(wp, f.name))))
              for f in fields(wp)]
    if metrics is not None:
        extra += _check_texts(metrics)
    extra += [(f"x_design_{name}", ", ".join(repr(float(v)) for v in
                                             np.atleast_1d(getattr(d, name))))
              for name, _ in _GROUPS]
    meta = KinematicsMetadata(species="Geopelia cuneata (diamond dove)",
                              convention="absolute", provenance="reconstructed",
                              source=SOURCES, angle_unit="deg", sampling="knots",
                              toe_off_time_s=TOE_OFF_TIME_S, notes=NOTES, extra=tuple(extra))
    return KinematicsFile(meta, tk, ABSOLUTE_SEGMENTS, phi, source=str(OUTPUT.name))


def report(m: dict) -> str:
    """A table of targets (value, tolerance, achieved with / without wings)."""
    lines = [f"{'target':32s} {'paper':>14s} {'wings':>9s} {'no wings':>9s}  ok"]
    for tg in TARGETS:
        w = m[tg.key]
        n = m.get(tg.key + "_no_wings", float("nan"))
        ok = abs(w - tg.value) <= tg.tolerance
        lines.append(f"{tg.key:32s} {_g(tg.value):>6s} +- {_g(tg.tolerance):<5s} "
                     f"{_g(w):>9s} {_g(n):>9s}  {'yes' if ok else 'NO'}")
    lines += [f"  {k}: {v}" for k, v in _check_texts(m)]
    return "\n".join(lines)


def _all_met(m: dict) -> bool:
    return all(abs(m[t.key] - t.value) <= t.tolerance for t in TARGETS)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="evaluate the existing file instead of fitting and writing it")
    ap.add_argument("--output", default=str(OUTPUT), help="CSV to write (or check)")
    ap.add_argument("--max-nfev", type=int, default=600, help="fit evaluation budget")
    args = ap.parse_args(argv)
    birds = load_birds()
    out = Path(args.output)
    if args.check:
        m = evaluate_file(read_kinematics(out), birds).metrics
        print(report(m))
        return 0 if _all_met(m) else 1
    design = fit(birds, START, max_nfev=args.max_nfev)
    # evaluate exactly what the reader will see (angles pass through degrees on the way)
    first = kinematics_file(design, birds[1])
    write_kinematics(out, first)
    m = evaluate_file(read_kinematics(out), birds).metrics
    write_kinematics(out, kinematics_file(design, birds[1], m))
    check = evaluate_file(read_kinematics(out), birds).metrics
    drift = max(abs(check[k] - m[k]) for k in m if math.isfinite(m[k]))
    if drift > 1e-9:
        raise RuntimeError(f"re-reading {out} changed the results by {drift:g}")
    print(f"wrote {out}")
    print(report(m))
    return 0 if _all_met(m) else 1


if __name__ == "__main__":
    sys.exit(main())
