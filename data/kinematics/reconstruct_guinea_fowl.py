"""Reconstruct the guinea fowl ground take-off trial, ``guinea_fowl_ground.csv``.

THIS IS A RECONSTRUCTION, NOT A MEASUREMENT.  Parslew, Sivalingam & Crowther (2018, R. Soc.
Open Sci. 5:181544, section 3) drove their ground model of a guinea fowl (*Numida
meleagris*) with leg joint angles from Henry, Ellerby & Marsh (2005, J. Exp. Biol.
208:3293): 15 points digitised by hand from the published angle-time curves and
interpolated with a cubic spline.  Those 15 points are not published, and no digitised
joint-angle series of the jump is available.  This script makes a joint-angle set *of the
same form* (15 knots, Henry et al.'s included angles, interpolated by the toolkit with a
not-a-knot cubic spline) whose forward contact simulation (``avianid.simulate``: the
paper's ground model with massless legs, the whole 1.42 kg on the body, body inertia of a
slenderness-2 spheroid, no wings) shows what the paper reports for its trial (section 4.1,
figs. 10-11; see ``TARGETS``), and it documents how.  The data file it writes says so in
its metadata, lists every target with the value achieved, and names its sources.  Bring
measured kinematics for anything quantitative about real guinea fowl.

Timing.  t = 0 is the crouch, the lowest point of the centre of gravity (Henry et al.'s
time zero, the paper's first frame); the paper's fig. 10 frames are 0.02 s apart and
take-off follows the 5th frame (t = 0.08 s).  The 15 knots are 0.01 s apart over
0 ... 0.14 s, so the leg keeps extending for ~0.05 s after take-off, as in the paper
("within flight the leg continues to extend"); the simulation runs to the end of the
kinematics.  The experimental toe-off time T (needed for the paper's t/T axis) is not
given in the paper; it is taken as 0.09 s, between the 5th and 6th frames (assumed;
written as ``toe_off_time_s``).

The parametric model (:class:`FowlDesign`), from which the knots are generated:

* **Body (CoG) motion**, designed in the paper's normalisation: the vertical and
  horizontal ground reaction over weight F/(m g) = a_G / g + (0, 1) of a rigid foot (legs
  massless, so the body CoG is the whole-body CoM), given at the knots and linear in
  between -- the form a cubic spline's acceleration has.  The bird starts at rest at
  (``cog_x0_m``, ``cog_y0_m``) from the TMT joint with the back line at ``pitch0_rad``.
  Knots 1 and 13 have no value of their own: a not-a-knot spline is one cubic over the
  first two and the last two intervals, which fixes them.
* **Body pitch**: the body's angular acceleration at knots 0-5 and 10-14 is designed;
  from knot 6 (t = 0.06 s, the paper's 4th frame, when the rear toe leaves the soft
  ground) to knot 9 it is the one that puts the designed centre of pressure
  ``cop_ahead_m`` ahead of the front toe (eq. 4 solved for T_B): the paper describes the
  system after rear-toe-off as close to neutral, "the CoP beyond but close to the
  front-toe".
* **Tarsometatarsus**: its direction to the horizontal, from ``tmt0_rad`` with the designed
  angular acceleration at the knots.  With the foot flat this is Henry et al.'s toe
  angle, whose early drop before the extension the paper notes (section 4.2).
* **Heel rise**: the foot's pitch, zero until knot ``HEEL_START_KNOT`` and then driven by
  the designed angular acceleration (negative: heel up), rotating the foot about the
  front toe.  Foot and legs being massless, this freedom costs nothing dynamically; it
  lifts the rear toe off the (sinking) soft ground and turns the foot into the
  additional link of the leg that the paper describes after rear-toe-off (section 2.2),
  the toe angle then opening (the TMT extension of the final phase, section 4.2).
* **Leg inverse kinematics** at each knot: TMT joint from the foot pose, ankle from the
  TMT direction, hip from the CoG and the pitch (the species' CoG-from-hip offset), knee
  from the tibiotarsus-femur triangle with the knee in front of the ankle-hip line.
* **Correction**: the knots are then adjusted (Newton iteration) so that the not-a-knot
  spline through them reproduces the designed accelerations at the knots exactly and
  starts at rest; without it the spline's accelerations would differ from the design by a
  few g (1 mm between knots 0.01 s apart is ~1 g).

Fitting: the design vector is tuned with a small CMA-ES (deterministic for a seed and a
start) on penalties computed from the toolkit's own pipeline: knots -> anatomical
degrees -> ``read_kinematics``' conversion -> not-a-knot spline -> ``simulate`` with the
adaptive integrator on soft, firm and hard ground.  Each target has a hinge penalty that
is zero inside a margin within its tolerance; plausibility checks (``PLAUSIBILITY``) add
penalties of the same kind.  The achieved values are written into the file's metadata
next to each target.  Several targets are sensitive to small changes of the knots
(rocking, a stutter that soft ground only narrowly avoids): they are properties of this
particular knot set, not robust predictions.

How the bundled file was made: by CMA-ES runs from the neutral start ``ZERO_START`` and
then from intermediate results, made while this script was written (their seeds and
generation counts were not all recorded; ``x_fit`` in the file says what is known).  The
design it ended at is stored in the file (``x_design_*``), so the file is reproducible
from it exactly (``--rewrite``), and a new fit continues from it (``--start bundled``, the
default).  Not every target is met: the file's ``target_*`` metadata says which are not.

Commands (a fit takes about 10-20 minutes on one core; same inputs, same file)::

    python data/kinematics/reconstruct_guinea_fowl.py --rewrite   # regenerate from x_design_*
    python data/kinematics/reconstruct_guinea_fowl.py             # refit from it and write
    python data/kinematics/reconstruct_guinea_fowl.py --start zero --output other.csv
    python data/kinematics/reconstruct_guinea_fowl.py --check     # evaluate the bundled CSV
    python data/kinematics/reconstruct_guinea_fowl.py --check --rk4   # ... with RK4, 1e-5 s
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

HERE = Path(__file__).resolve().parent
if str(HERE.parent.parent) not in sys.path:  # run from a source checkout without install
    sys.path.insert(0, str(HERE.parent.parent))

from avianid.conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, LEG_JOINTS, G  # noqa: E402
from avianid.errors import AvianidError, InputError  # noqa: E402
from avianid.kinematics.angles import relative_to_anatomical  # noqa: E402
from avianid.kinematics.csv_file import KinematicsFile, KinematicsMetadata, read_kinematics, write_kinematics  # noqa: E402
from avianid.kinematics.trajectory import JointMotion  # noqa: E402
from avianid.model.bird import BirdModel, load_bird  # noqa: E402
from avianid.simulate import SimulationResult, SimulationSettings, simulate  # noqa: E402

OUTPUT = HERE / "guinea_fowl_ground.csv"
SPECIES = "guinea_fowl"

N_KNOTS = 15
"""The paper digitised 15 points of each joint angle."""
KNOT_INTERVAL_S = 0.01
T_END_S = (N_KNOTS - 1) * KNOT_INTERVAL_S
"""Span of the kinematics (0.14 s): crouch to ~0.05 s after take-off."""
FRAME_INTERVAL_S = 0.02
"""Interval between the frames of the paper's fig. 10 [s]; frame 1 is t = 0."""
TOE_OFF_TIME_S = 0.09
"""T, the experimental toe-off (assumed: take-off follows the 5th frame, t = 0.08 s)."""
STIFFNESSES = ("soft", "firm", "hard")
HEEL_START_KNOT = 5
"""The design's foot is flat up to this knot (t = 0.05 s); its pitch acceleration is zero
there and ramps to the designed value at the next knot."""
TIP_DESIGN_KNOTS = (6, 7, 8, 9)
"""Knots at which the body's angular acceleration follows from the designed CoP."""

SOURCES = ("reconstructed (not measured) to match Parslew, Sivalingam & Crowther 2018 R. Soc. "
           "Open Sci. 5:181544 sec. 4.1 figs 10-11 (ground model of a guinea fowl whose joint "
           "angles they digitised from Henry, Ellerby & Marsh 2005 J. Exp. Biol. 208:3293); "
           "peak vertical force 5.3 body weights and time zero at the deepest crouch from "
           "Henry et al. 2005; made by data/kinematics/reconstruct_guinea_fowl.py")


def knot_times() -> np.ndarray:
    """The 15 knot times [s], 0.01 s apart from the crouch."""
    return np.linspace(0.0, T_END_S, N_KNOTS)


# ---------------------------------------------------------------------------------------
# Targets
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Target:
    """A published statement the reconstruction must show: lo <= achieved <= hi [unit]
    (None: unbounded on that side); ``margin`` is how far inside the bounds the fit aims."""

    key: str
    lo: float | None
    hi: float | None
    unit: str
    statement: str
    margin: float = 0.0

    def met(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        return (self.lo is None or value >= self.lo) and (self.hi is None or value <= self.hi)

    def bounds_text(self) -> str:
        if self.lo is not None and self.hi is not None:
            return f"{_g(self.lo)} to {_g(self.hi)} [{self.unit}]"
        if self.lo is not None:
            return f">= {_g(self.lo)} [{self.unit}]"
        return f"<= {_g(self.hi)} [{self.unit}]"


def _g(v: float, digits: int = 4) -> str:
    return f"{v:.{digits}g}"


TARGETS: tuple[Target, ...] = (
    Target("soft_cop_offset_frames_1_3_over_foot", None, 0.25, "1",
           "soft ground: CoP near the foot centre in the first 3 frames (t = 0, 0.02, "
           "0.04 s): largest |x_P - foot centre| / foot length", 0.08),
    Target("soft_rear_toe_off_time_s", 0.05, 0.07, "s",
           "soft: the rear toe leaves the ground at the 4th frame (0.06 s)", 0.004),
    Target("soft_tipping_time_s", 0.05, 0.07, "s",
           "soft: ... and stays off (tipping onto the front toe) to take-off", 0.004),
    Target("soft_cop_ahead_of_front_toe_at_rear_toe_off_over_foot", 0.0, 0.15, "1",
           "soft: the CoP just ahead of the front toe as the rear toe leaves ((x_P - x_C) / "
           "foot length, 1 ms after; ahead because the sunken toe's force leans forward)",
           0.01),
    Target("soft_stutters", 0.0, 0.0, "count", "soft: no stutter ..."),
    Target("soft_min_fy_over_mg_mid_push", 0.0, 0.5, "1",
           "soft: ... narrowly: least F_y/mg over t/T = 0.3-0.7 (vertical acceleration "
           "approaching -g without reaching it)", 0.05),
    Target("soft_peak_fy_over_mg", 4.3, 6.3, "1",
           "soft (no impact spikes): peak F_y/mg of the order Henry et al. measured, "
           "5.3 +- 1", 0.4),
    Target("firm_rocking_phases", 3.0, 3.0, "count",
           "firm: the CoP rocks front -> rear -> front toe in the first 3 frames (t <= "
           "0.05 s): phases with the CoP within 5 % of the foot length of a toe (that toe "
           "carrying >= 95 % of the load), in that order (of 3)"),
    Target("firm_first_stutter_over_toe_off", 0.4, 0.6, "t/T",
           "firm: a stutter (all contact lost, vertical acceleration -g) at t/T ~ 0.5", 0.03),
    Target("firm_touchdown_peak_fy_over_mg", 20.0, None, "1",
           "firm: the touch-down after the stutter gives F_y/mg > 20 ...", 1.0),
    Target("firm_touchdown_peak_time_over_toe_off", 0.5, 0.7, "t/T", "... at t/T ~ 0.6", 0.03),
    Target("firm_take_off_before_soft_s", 1e-4, None, "s",
           "firm takes off earlier than soft: t_soft - t_firm", 0.002),
    Target("firm_stutters", 1.0, 1.0, "count", "firm: one stutter (the paper's 4th frame)"),
    Target("hard_first_stutter_over_toe_off", 0.4, 0.6, "t/T", "hard: stutters like firm", 0.03),
    Target("hard_stutters", 1.0, 1.0, "count", "hard: one stutter, like firm"),
    Target("take_off_time_min_s", 0.08, 0.10, "s",
           "take-off follows the 5th frame: earliest of the three take-off times", 0.002),
    Target("take_off_time_max_s", 0.08, 0.10, "s", "... latest of the three", 0.002),
    Target("take_off_speed_spread", None, 0.05, "1",
           "take-off speed insensitive to stiffness: (max - min) / mean", 0.015),
    Target("take_off_angle_spread_deg", None, 3.0, "deg",
           "trajectory insensitive to stiffness: max - min take-off angle", 0.5),
    Target("foot_pitch_difference_soft_firm_deg", None, 2.0, "deg",
           "foot orientation just before take-off differs by < 2 deg (soft vs firm)", 0.5),
    Target("tipping_before_take_off", 3.0, 3.0, "count",
           "all tip onto the front toe before take-off (of soft, firm, hard)"),
    Target("leg_extension_rate_at_take_off_m_s", 0.05, None, "m/s",
           "the leg keeps extending after take-off: least rate of the TMT-joint-to-hip "
           "distance at the three take-off times", 0.05),
)
TARGET_BY_KEY = {t.key: t for t in TARGETS}

PLAUSIBILITY = {
    "included_angle_min_deg": 30.0,
    "included_angle_max_deg": 170.0,
    "toe_drop_min_deg": 5.0,
    "toe_drop_by_s": (0.01, 0.05),
    "toe_rise_min_deg": 8.0,
    "cog_over_foot_middle_fraction": 0.5,
    "cog_below_start_max_m": 0.0005,
    "take_off_speed_m_s": (2.0, 4.5),
    "take_off_angle_deg": (60.0, 85.0),
    "pitch_change_deg": (5.0, 30.0),
    "ik_reach_cos_max": 0.95,
    "heel_rise_max_deg": 60.0,
}
"""Anatomical and physical plausibility (assumed bounds; the fit enforces them by
penalties, the file reports them):

* Henry et al.'s included angles within 30-170 deg at every sample (the model's limits are
  0-180; no joint near full flexion or locked straight);
* the toe angle drops by at least 5 deg to a minimum between 0.01 and 0.05 s (the
  "characteristic drop in TMT angle" before the extension, paper section 4.2) and opens
  again by at least 8 deg before take-off (the final TMT extension);
* the CoG over the middle half of the foot at t = 0 (the simulation starts in static
  equilibrium on the springs); the crouch is the lowest CoG (rigid-foot kinematics never
  more than 0.5 mm below the start);
* take-off speed of a guinea fowl jump, 2-4.5 m/s (Henry et al.'s 45 J/kg of jump muscle,
  18.65 % of body mass, bounds it near 4 m/s);
* a take-off forward and up (fig. 10: "both horizontal and vertical body displacement"),
  60-85 deg above the horizontal;
* the body pitching nose-up moderately, 5-30 deg from the crouch to take-off;
* the hip always within reach (IK cosine <= 0.95, the knee never straight) and the heel
  raised by at most 60 deg.
"""


# ---------------------------------------------------------------------------------------
# Geometry (planar, the foot pivoting about the front toe; conventions.py signs)
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LegGeometry:
    """The species' segment lengths [m], CoG offset from the hip in the body frame [m],
    toe positions along the foot [m] and body inertia about its CoG [kg m^2]."""

    tarsometatarsus: float
    tibiotarsus: float
    femur: float
    cog_from_hip: tuple[float, float]
    rear_toe_x: float
    front_toe_x: float
    mass: float
    body_inertia: float

    @classmethod
    def of(cls, bird: BirdModel) -> LegGeometry:
        m = bird.morphology
        body = bird.model.getJointId("hip")
        inertia = float(bird.model.inertias[body].inertia[2, 2])
        return cls(m.tarsometatarsus_m, m.tibiotarsus_m, m.femur_m, tuple(m.cog_from_hip_m),
                   m.rear_toe_x_m, m.front_toe_x_m, bird.total_mass_kg, inertia)

    @property
    def foot_length(self) -> float:
        return self.front_toe_x - self.rear_toe_x


def leg_ik(geo: LegGeometry, x, y, pitch, tmt_abs, foot_pitch) -> tuple[np.ndarray, np.ndarray]:
    """Relative leg coordinates (n, 4) [rad] placing the body CoG at (x, y) [m] (origin at
    the TMT joint of the flat foot) with body pitch ``pitch`` and tarsometatarsus direction
    ``tmt_abs`` [rad], the foot pitched by ``foot_pitch`` [rad] about the front toe; and the
    cosine (n,) of the tibiotarsus-to-(ankle->hip) angle, beyond +-1 where the hip is out of
    reach (the angle is then clipped)."""
    cx, cy = geo.cog_from_hip
    hx = x - (cx * np.cos(pitch) - cy * np.sin(pitch))
    hy = y - (cx * np.sin(pitch) + cy * np.cos(pitch))
    ox = geo.front_toe_x * (1.0 - np.cos(foot_pitch))
    oy = -geo.front_toe_x * np.sin(foot_pitch)
    ax = ox + geo.tarsometatarsus * np.cos(tmt_abs)
    ay = oy + geo.tarsometatarsus * np.sin(tmt_abs)
    dx, dy = hx - ax, hy - ay
    dist = np.hypot(dx, dy)
    lt, lf = geo.tibiotarsus, geo.femur
    cos_a = (lt * lt + dist * dist - lf * lf) / (2 * lt * dist)
    # knee forward of the ankle->hip line: the tibiotarsus turns clockwise from that line
    phi_tib = np.arctan2(dy, dx) - np.arccos(np.clip(cos_a, -1.0, 1.0))
    kx = ax + lt * np.cos(phi_tib)
    ky = ay + lt * np.sin(phi_tib)
    phi_fem = np.arctan2(hy - ky, hx - kx)
    phi = np.unwrap(np.column_stack([foot_pitch, tmt_abs, phi_tib, phi_fem, pitch]), axis=0)
    return np.diff(phi, axis=1), cos_a


def body_kinematics(geo: LegGeometry, q, v, a, foot=None):
    """CoG position, velocity, acceleration (n, 2) [m, m/s, m/s^2] and body pitch, rate and
    angular acceleration (n,) of relative leg motion q, v, a (n, 4), with the foot pitching
    about the (fixed) front toe by ``foot`` = (pitch, rate, acceleration) (n,) each, or flat.
    Exact derivatives of the planar chain (pure)."""
    n = len(q)
    if foot is None:
        foot = (np.zeros(n), np.zeros(n), np.zeros(n))
    be, bd, bdd = foot
    phi = be[:, None] + np.cumsum(q, axis=1)
    w = bd[:, None] + np.cumsum(v, axis=1)
    al = bdd[:, None] + np.cumsum(a, axis=1)
    xc = geo.front_toe_x
    cb, sb = np.cos(be), np.sin(be)
    P = np.column_stack([xc - xc * cb, -xc * sb])
    V = np.column_stack([xc * bd * sb, -xc * bd * cb])
    A = np.column_stack([xc * (bdd * sb + bd * bd * cb), xc * (-bdd * cb + bd * bd * sb)])
    for i, L in enumerate((geo.tarsometatarsus, geo.tibiotarsus, geo.femur)):
        e = np.column_stack([np.cos(phi[:, i]), np.sin(phi[:, i])])
        en = np.column_stack([-e[:, 1], e[:, 0]])
        P = P + L * e
        V = V + L * w[:, i, None] * en
        A = A + L * (al[:, i, None] * en - (w[:, i] ** 2)[:, None] * e)
    pb, wb, ab = phi[:, 3], w[:, 3], al[:, 3]
    c, s = np.cos(pb), np.sin(pb)
    cx, cy = geo.cog_from_hip
    r = np.column_stack([c * cx - s * cy, s * cx + c * cy])
    rn = np.column_stack([-r[:, 1], r[:, 0]])
    P = P + r
    V = V + wb[:, None] * rn
    A = A + ab[:, None] * rn - (wb ** 2)[:, None] * r
    return P, V, A, pb, wb, ab


def leg_length(geo: LegGeometry, q: np.ndarray) -> np.ndarray:
    """(n,) distance [m] from the TMT joint to the hip of relative leg coordinates (n, 4)."""
    phi = np.cumsum(q, axis=1)
    lengths = (geo.tarsometatarsus, geo.tibiotarsus, geo.femur)
    x = sum(L * np.cos(phi[:, i]) for i, L in enumerate(lengths))
    y = sum(L * np.sin(phi[:, i]) for i, L in enumerate(lengths))
    return np.hypot(x, y)


# ---------------------------------------------------------------------------------------
# The parametric model
# ---------------------------------------------------------------------------------------

OWN_KNOTS = (0, 2, 3, 4, 5, 6, 7, 8, 9, 10)
"""Knots with their own design value; knots 11-14 share one ("tail") value, knots 1 and 13
follow from the not-a-knot condition."""
PITCH_KNOTS = (0, 2, 3, 4, 5, 10)
HEEL_KNOTS = tuple(k for k in OWN_KNOTS if k > HEEL_START_KNOT)

_GROUPS = (("cog_x0_m", 1), ("cog_y0_m", 1), ("pitch0_rad", 1), ("tmt0_rad", 1),
           ("fy_over_mg", len(OWN_KNOTS) + 1), ("fx_over_mg", len(OWN_KNOTS) + 1),
           ("pitch_acc_rad_s2", len(PITCH_KNOTS) + 1), ("cop_ahead_m", len(TIP_DESIGN_KNOTS)),
           ("tmt_acc_rad_s2", len(OWN_KNOTS) + 1), ("heel_acc_rad_s2", len(HEEL_KNOTS) + 1))


@dataclass(frozen=True)
class FowlDesign:
    """Parameters of the reconstruction (module docstring).  World frame with the origin at
    the TMT joint of the flat foot (rear toe at x < 0, front toe at x > 0); angles [rad]
    anticlockwise from the horizontal.  Per-knot groups give values at ``OWN_KNOTS`` then
    one value shared by knots 11-14.

    cog_x0_m, cog_y0_m: body CoG at the crouch, t = 0 [m] (at rest).
    pitch0_rad: body back line at t = 0.  tmt0_rad: tarsometatarsus direction at t = 0.
    fy_over_mg, fx_over_mg: (11,) designed ground reaction / weight, F/(m g) = a_G/g + (0, 1).
    pitch_acc_rad_s2: (7,) body angular acceleration at ``PITCH_KNOTS`` and the tail.
    cop_ahead_m: (4,) CoP ahead of the front toe at ``TIP_DESIGN_KNOTS`` [m].
    tmt_acc_rad_s2: (11,) tarsometatarsus angular acceleration [rad/s^2].
    heel_acc_rad_s2: (6,) foot pitch acceleration at ``HEEL_KNOTS`` and the tail, zero
        up to ``HEEL_START_KNOT`` (negative: heel up) [rad/s^2].
    """

    cog_x0_m: float
    cog_y0_m: float
    pitch0_rad: float
    tmt0_rad: float
    fy_over_mg: tuple[float, ...]
    fx_over_mg: tuple[float, ...]
    pitch_acc_rad_s2: tuple[float, ...]
    cop_ahead_m: tuple[float, ...]
    tmt_acc_rad_s2: tuple[float, ...]
    heel_acc_rad_s2: tuple[float, ...]

    def __post_init__(self):
        for name, n in _GROUPS:
            value = getattr(self, name)
            arr = np.atleast_1d(np.asarray(value, dtype=float))
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise InputError(f"needs {n} finite number(s)", source="FowlDesign",
                                 field=name, value=value)
            object.__setattr__(self, name, float(arr[0]) if n == 1 else
                               tuple(float(v) for v in arr))

    def vector(self) -> np.ndarray:
        return np.concatenate([np.atleast_1d(np.asarray(getattr(self, n), dtype=float))
                               for n, _ in _GROUPS])

    @classmethod
    def from_vector(cls, x) -> FowlDesign:
        x = np.asarray(x, dtype=float)
        kw, i = {}, 0
        for name, n in _GROUPS:
            kw[name] = float(x[i]) if n == 1 else tuple(x[i:i + n])
            i += n
        return cls(**kw)


def knot_profile(values, knots=OWN_KNOTS) -> np.ndarray:
    """(15,) values at the knots: ``values`` at ``knots``, the last one for knots 11-14 (zero
    at knots not given); knots 1 and 13 as the means of their neighbours (their value in a
    linear map; the correction leaves them to the spline)."""
    v = np.zeros(N_KNOTS)
    v[list(knots)] = values[:len(knots)]
    v[11:] = values[len(knots)]
    v[1] = 0.5 * (v[0] + v[2])
    v[13] = 0.5 * (v[12] + v[14])
    return v


def integrate_knots(acc: np.ndarray, p0: float, v0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity at the knots of a motion whose acceleration is piecewise linear
    through ``acc`` (15,) (exact: each interval is a cubic)."""
    h = KNOT_INTERVAL_S
    p, v = np.empty(N_KNOTS), np.empty(N_KNOTS)
    p[0], v[0] = p0, v0
    for i in range(N_KNOTS - 1):
        p[i + 1] = p[i] + h * v[i] + h * h * (2.0 * acc[i] + acc[i + 1]) / 6.0
        v[i + 1] = v[i] + 0.5 * h * (acc[i] + acc[i + 1])
    return p, v


def piecewise_linear_motion(acc: np.ndarray, t: np.ndarray, p0: float = 0.0):
    """(position, velocity, acceleration) at times t of the motion starting at rest at p0
    whose acceleration is piecewise linear through ``acc`` (15,) at the knots."""
    p, v = integrate_knots(acc, p0)
    tk = knot_times()
    k = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, N_KNOTS - 2)
    s = t - tk[k]
    jerk = (acc[k + 1] - acc[k]) / KNOT_INTERVAL_S
    return (p[k] + v[k] * s + acc[k] * s * s / 2 + jerk * s ** 3 / 6,
            v[k] + acc[k] * s + jerk * s * s / 2, acc[k] + jerk * s)


def design_profiles(d: FowlDesign, geo: LegGeometry) -> dict[str, np.ndarray]:
    """The designed motion at the knots (each (15,)): fy, fx (F/mg), pitch_acc [rad/s^2],
    tmt (TMT direction) [rad], heel_acc [rad/s^2], x, y (CoG) [m].  Pure."""
    fy = knot_profile(d.fy_over_mg)
    fx = knot_profile(d.fx_over_mg)
    x, _ = integrate_knots(G * fx, d.cog_x0_m)
    y, _ = integrate_knots(G * (fy - 1.0), d.cog_y0_m)
    acc = np.zeros(N_KNOTS)
    acc[list(PITCH_KNOTS)] = d.pitch_acc_rad_s2[:-1]
    acc[11:] = d.pitch_acc_rad_s2[-1]
    weight = geo.mass * G
    for k, ahead in zip(TIP_DESIGN_KNOTS, d.cop_ahead_m, strict=True):
        # eq. 4 solved for the torque T_B: x_P = x_G - y_G F_x/F_y + T_B/F_y
        acc[k] = ((geo.front_toe_x + ahead - x[k]) * fy[k] + y[k] * fx[k]) * weight / geo.body_inertia
    acc[1] = 0.5 * (acc[0] + acc[2])
    acc[13] = 0.5 * (acc[12] + acc[14])
    tmt, _ = integrate_knots(knot_profile(d.tmt_acc_rad_s2), d.tmt0_rad)
    heel = knot_profile(d.heel_acc_rad_s2, HEEL_KNOTS)
    return {"fy": fy, "fx": fx, "pitch_acc": acc, "tmt": tmt, "heel_acc": heel, "x": x, "y": y}


def _spline(q_knots: np.ndarray) -> CubicSpline:
    return CubicSpline(knot_times(), q_knots, axis=0, bc_type="not-a-knot")


_FREE = np.array([k for k in range(N_KNOTS) if k not in (1, N_KNOTS - 2)])


def design_knots(d: FowlDesign, geo: LegGeometry, *, tol: float = 1e-10
                 ) -> tuple[np.ndarray, np.ndarray, float]:
    """(relative leg knots (15, 4) [rad], IK cosines (15,), residual) of design ``d``.

    The CoG and pitch at knots 1-14 are solved for (Newton iteration, Jacobian by finite
    differences) such that the not-a-knot spline through the IK knots has the designed CoG
    and body accelerations at every knot but 1 and 13, and zero CoG velocity and pitch rate
    at t = 0; the residual is the largest remaining error (g, 500 rad/s^2, 1 cm/s units)."""
    p = design_profiles(d, geo)
    tk = knot_times()
    ax, ay, aal = G * p["fx"], G * (p["fy"] - 1.0), p["pitch_acc"]
    foot = piecewise_linear_motion(p["heel_acc"], tk)
    pitch, _ = integrate_knots(aal, d.pitch0_rad)
    x0 = np.array([d.cog_x0_m, d.cog_y0_m, d.pitch0_rad])
    z = np.column_stack([p["x"], p["y"], pitch])[1:].ravel()
    k = _FREE

    def pose(z):
        X = np.vstack([x0, z.reshape(N_KNOTS - 1, 3)])
        return leg_ik(geo, X[:, 0], X[:, 1], X[:, 2], p["tmt"], foot[0])

    def residual(z):
        sp = _spline(pose(z)[0])
        _, V, A, _, wb, ab = body_kinematics(geo, sp(tk), sp(tk, 1), sp(tk, 2), foot)
        return np.concatenate([(A[k, 0] - ax[k]) / G, (A[k, 1] - ay[k]) / G,
                               (ab[k] - aal[k]) / 500.0, V[0] / 0.01, [wb[0] / 0.5]])

    r = residual(z)
    jac = None
    for it in range(12):
        if jac is None or it == 4:
            jac = np.empty((r.size, z.size))
            for j in range(z.size):
                dz = z.copy()
                dz[j] += 1e-6
                jac[:, j] = (residual(dz) - r) / 1e-6
        z = z - np.linalg.solve(jac, r)
        r = residual(z)
        if np.max(np.abs(r)) < tol:
            break
    q, cos_a = pose(z)
    return q, cos_a, float(np.max(np.abs(r)))


def anatomical_degrees(q: np.ndarray) -> np.ndarray:
    """(n, 4) Henry et al. included angles [deg] (toe, ankle, knee, hip) of relative (n, 4)."""
    out = relative_to_anatomical({j: q[:, i] for i, j in enumerate(LEG_JOINTS)})
    return np.degrees(np.column_stack([out[j] for j in LEG_JOINTS]))


def design_motion(d: FowlDesign, geo: LegGeometry) -> JointMotion:
    """The not-a-knot spline through the design's knots (what the toolkit makes of them)."""
    q, _, _ = design_knots(d, geo)
    return JointMotion.cubic_spline(knot_times(), q, LEG_JOINTS)


# ---------------------------------------------------------------------------------------
# Evaluation through the toolkit
# ---------------------------------------------------------------------------------------


def load_ground_bird() -> BirdModel:
    """The paper's ground model: massless legs, no wings (their mass is in the body)."""
    return load_bird(SPECIES, "ground", wings=False)


@dataclass(frozen=True)
class RunFigures:
    """The numbers of one simulated trial that the targets and the report use (None where
    the run has no such event)."""

    take_off_time_s: float | None
    take_off_speed_m_s: float | None
    take_off_angle_deg: float | None
    foot_pitch_before_take_off_deg: float | None
    body_pitch_change_deg: float | None
    rear_toe_off_time_s: float | None
    tipping_time_s: float | None
    stutter_times_s: tuple[float, ...]
    peak_fy_over_mg: float
    cop_along_foot_at_frames: tuple[float, ...]
    """CoP position along the foot at frames 1-5 (t = 0, 0.02, ..., 0.08 s): 0 at the rear
    toe, 1 at the front toe (world toe positions at that instant); NaN without load."""
    rocking_phase_times_s: tuple[float, ...]
    """Start times of the single-toe phases front, rear, front (in that order) for t <= 0.05."""


def _share_rear(r: SimulationResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rear-toe load share (n,), NaN below 5 % of the weight; rear, front normal forces)."""
    ia, ic = r.toe_index(FRAME_REAR_TOE), r.toe_index(FRAME_FRONT_TOE)
    fa, fc = r.contact_force[:, ia, 1], r.contact_force[:, ic, 1]
    tot = fa + fc
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(tot > 0.05 * r.total_mass_kg * G, fa / tot, np.nan)
    return share, fa, fc


ROCKING_SHARE = 0.95
"""A toe carrying at least this share of the load puts the CoP within 5 % of the foot
length of it: "the CoP at the toe" (exactly at it once the other toe unloads)."""


def rocking_phases(r: SimulationResult, t_max: float = 0.05) -> tuple[float, ...]:
    """Start times of phases with the CoP at the front, rear, front toe (that toe carrying
    >= ROCKING_SHARE of the load), found in that order for t <= t_max."""
    share, _, _ = _share_rear(r)
    want, out = ("front", "rear", "front"), []
    for t, s in zip(r.t, share, strict=True):
        if t > t_max or len(out) == 3:
            break
        if not math.isfinite(s):
            continue
        phase = ("front" if s <= 1 - ROCKING_SHARE else "rear" if s >= ROCKING_SHARE
                 else None)
        if phase == want[len(out)]:
            out.append(float(t))
    return tuple(out)


def rocking_score(r: SimulationResult, t_max: float = 0.05, t1_max: float = 0.02) -> float:
    """Graded rocking (fit only): the largest min(1 - s1, s2, 1 - s3) over samples
    t1 < t2 < t3 <= t_max (t1 <= t1_max) of the rear-toe load share s; >= ROCKING_SHARE
    means the three phases of :func:`rocking_phases` exist."""
    share, _, _ = _share_rear(r)
    b1 = b2 = b3 = -1.0
    for t, s in zip(r.t, share, strict=True):
        if t > t_max:
            break
        if not math.isfinite(s):
            continue
        b3 = max(b3, min(b2, 1.0 - s))
        b2 = max(b2, min(b1, s))
        if t <= t1_max:
            b1 = max(b1, 1.0 - s)
    return b3


def cop_along_foot(r: SimulationResult, i: int) -> float:
    """CoP at sample i as a fraction of the foot (0 rear toe, 1 front toe)."""
    xa = r.contact_position[i, r.toe_index(FRAME_REAR_TOE), 0]
    xc = r.contact_position[i, r.toe_index(FRAME_FRONT_TOE), 0]
    return float((r.cop_x[i] - xa) / (xc - xa))


def run_figures(r: SimulationResult) -> RunFigures:
    s = r.summary
    foot = pitch = None
    if s.take_off_time_s is not None:
        i = max(int(np.searchsorted(r.t, s.take_off_time_s, side="right")) - 1, 0)
        foot = math.degrees(float(r.foot_pitch[i]))
        pitch = s.body_pitch_at_take_off_deg - math.degrees(float(r.body_pitch[0]))
    frames = tuple(cop_along_foot(r, int(np.searchsorted(r.t, k * FRAME_INTERVAL_S - 1e-12)))
                   for k in range(5))
    return RunFigures(s.take_off_time_s, s.take_off_speed_m_s, s.take_off_angle_deg, foot,
                      pitch, s.rear_toe_off_time_s, s.tipping_time_s, s.stutter_times_s,
                      s.peak_vertical_force_over_weight, frames, rocking_phases(r))


@dataclass(frozen=True)
class Evaluation:
    """The motion, its three simulated trials (``runs``, by stiffness preset), their
    figures and the achieved value of every target and plausibility check (``metrics``)."""

    motion: JointMotion
    runs: dict[str, SimulationResult]
    figures: dict[str, RunFigures]
    metrics: dict[str, float]


def simulate_trials(bird: BirdModel, motion: JointMotion, integrator: str = "adaptive"
                    ) -> dict[str, SimulationResult]:
    """The forward simulation on soft, firm and hard ground (static start, run to the end)."""
    st = SimulationSettings(integrator=integrator, dt_s=1e-5, output_step_s=2e-4)
    return {k: simulate(bird.model, motion, k, settings=st) for k in STIFFNESSES}


def evaluate_motion(motion: JointMotion, bird: BirdModel, geo: LegGeometry,
                    integrator: str = "adaptive") -> Evaluation:
    runs = simulate_trials(bird, motion, integrator)
    figs = {k: run_figures(r) for k, r in runs.items()}
    return Evaluation(motion, runs, figs, trial_metrics(runs, figs, motion, geo))


def _window(r: SimulationResult, lo: float, hi: float) -> np.ndarray:
    return (r.t >= lo) & (r.t <= hi)


def _nan(v) -> float:
    return float("nan") if v is None else float(v)


def trial_metrics(runs: dict[str, SimulationResult], figs: dict[str, RunFigures],
                  motion: JointMotion, geo: LegGeometry) -> dict[str, float]:
    """Achieved values: every ``TARGETS`` key, plus the plausibility figures."""
    so, fi = runs["soft"], runs["firm"]
    fs, ff, fh = figs["soft"], figs["firm"], figs["hard"]
    weight = geo.mass * G
    T = TOE_OFF_TIME_S
    m: dict[str, float] = {}
    m["soft_cop_offset_frames_1_3_over_foot"] = float(
        np.max(np.abs(np.array(fs.cop_along_foot_at_frames[:3]) - 0.5)))
    m["soft_rear_toe_off_time_s"] = _nan(fs.rear_toe_off_time_s)
    m["soft_tipping_time_s"] = _nan(fs.tipping_time_s)
    if fs.rear_toe_off_time_s is not None:
        i = int(np.searchsorted(so.t, fs.rear_toe_off_time_s + 1e-3))
        xc = so.contact_position[i, so.toe_index(FRAME_FRONT_TOE), 0]
        m["soft_cop_ahead_of_front_toe_at_rear_toe_off_over_foot"] = float(
            (so.cop_x[i] - xc) / geo.foot_length)
    else:
        m["soft_cop_ahead_of_front_toe_at_rear_toe_off_over_foot"] = float("nan")
    m["soft_stutters"] = float(len(fs.stutter_times_s))
    w = _window(so, 0.3 * T, 0.7 * T)
    m["soft_min_fy_over_mg_mid_push"] = float(np.min(so.grf[w, 1]) / weight)
    m["soft_peak_fy_over_mg"] = fs.peak_fy_over_mg
    m["firm_rocking_phases"] = float(len(ff.rocking_phase_times_s))
    m["firm_first_stutter_over_toe_off"] = (ff.stutter_times_s[0] / T if ff.stutter_times_s
                                      else float("nan"))
    if ff.stutter_times_s:
        w = _window(fi, ff.stutter_times_s[0], ff.stutter_times_s[0] + 0.02)
        i = int(np.argmax(fi.grf[w, 1]))
        m["firm_touchdown_peak_fy_over_mg"] = float(fi.grf[w, 1][i] / weight)
        m["firm_touchdown_peak_time_over_toe_off"] = float(fi.t[w][i] / T)
    else:
        m["firm_touchdown_peak_fy_over_mg"] = m["firm_touchdown_peak_time_over_toe_off"] = float("nan")
    m["firm_take_off_before_soft_s"] = _nan(fs.take_off_time_s) - _nan(ff.take_off_time_s)
    m["hard_first_stutter_over_toe_off"] = (fh.stutter_times_s[0] / T if fh.stutter_times_s
                                      else float("nan"))
    m["firm_stutters"] = float(len(ff.stutter_times_s))
    m["hard_stutters"] = float(len(fh.stutter_times_s))
    t_to = [_nan(f.take_off_time_s) for f in figs.values()]
    m["take_off_time_min_s"], m["take_off_time_max_s"] = min(t_to), max(t_to)
    speed = np.array([_nan(f.take_off_speed_m_s) for f in figs.values()])
    angle = np.array([_nan(f.take_off_angle_deg) for f in figs.values()])
    m["take_off_speed_spread"] = float((speed.max() - speed.min()) / speed.mean())
    m["take_off_angle_spread_deg"] = float(angle.max() - angle.min())
    m["foot_pitch_difference_soft_firm_deg"] = abs(_nan(fs.foot_pitch_before_take_off_deg)
                                                   - _nan(ff.foot_pitch_before_take_off_deg))
    m["tipping_before_take_off"] = float(sum(
        f.tipping_time_s is not None and f.take_off_time_s is not None
        and f.tipping_time_s < f.take_off_time_s for f in figs.values()))
    rates = []
    for tt in t_to:
        if not math.isfinite(tt):
            rates.append(float("nan"))
            continue
        h = 1e-5
        q = motion.evaluate(np.array([max(tt - h, 0.0), min(tt + h, T_END_S)]))[0]
        L = leg_length(geo, q)
        rates.append(float((L[1] - L[0]) / (2 * h)))
    m["leg_extension_rate_at_take_off_m_s"] = min(rates)
    m.update(plausibility_figures(motion, geo, figs))
    return m


def plausibility_figures(motion: JointMotion, geo: LegGeometry,
                         figs: dict[str, RunFigures]) -> dict[str, float]:
    """Anatomy and physics of the motion itself (``PLAUSIBILITY``)."""
    t = np.linspace(0.0, T_END_S, 281)
    q, v, a = motion.evaluate(t)
    incl = anatomical_degrees(q)
    out = {}
    for i, j in enumerate(LEG_JOINTS):
        out[f"{j}_included_min_deg"] = float(incl[:, i].min())
        out[f"{j}_included_max_deg"] = float(incl[:, i].max())
    toe = incl[:, 0]
    early = t <= 0.08
    imin = int(np.argmin(toe[early]))
    out["toe_drop_deg"] = float(toe[0] - toe[imin])
    out["toe_min_time_s"] = float(t[imin])
    t_soft = figs["soft"].take_off_time_s or T_END_S
    out["toe_rise_by_take_off_deg"] = float(np.interp(t_soft, t, toe) - toe[imin])
    P = body_kinematics(geo, q, v, a)[0]
    x0 = float(P[0, 0])
    out["cog_x0_over_foot"] = (x0 - geo.rear_toe_x) / geo.foot_length
    flat = t <= HEEL_START_KNOT * KNOT_INTERVAL_S  # the design's foot is flat until then
    out["cog_below_start_max_m"] = float(max(0.0, P[0, 1] - P[flat, 1].min()))
    speeds = [f.take_off_speed_m_s for f in figs.values() if f.take_off_speed_m_s is not None]
    out["take_off_speed_min_m_s"] = min(speeds) if speeds else float("nan")
    out["take_off_speed_max_m_s"] = max(speeds) if speeds else float("nan")
    angles = [f.take_off_angle_deg for f in figs.values() if f.take_off_angle_deg is not None]
    out["take_off_angle_min_deg"] = min(angles) if angles else float("nan")
    out["take_off_angle_max_deg"] = max(angles) if angles else float("nan")
    pitch = [f.body_pitch_change_deg for f in figs.values() if f.body_pitch_change_deg is not None]
    out["pitch_change_min_deg"] = min(pitch) if pitch else float("nan")
    out["pitch_change_max_deg"] = max(pitch) if pitch else float("nan")
    for k in ("ankle", "knee", "hip"):
        i = LEG_JOINTS.index(k)
        out[f"{k}_change_to_take_off_deg"] = float(np.interp(t_soft, t, incl[:, i]) - incl[0, i])
    return out


# ---------------------------------------------------------------------------------------
# Fitting
# ---------------------------------------------------------------------------------------


def _hinge(v: float) -> float:
    return max(0.0, float(v))


def _target_penalty(tg: Target, value: float, scale: float) -> float:
    """Zero inside the target's bounds shrunk by its margin; linear outside (per scale)."""
    if not math.isfinite(value):
        return 10.0
    p = 0.0
    if tg.lo is not None:
        p += _hinge(tg.lo + tg.margin - value)
    if tg.hi is not None:
        p += _hinge(value - (tg.hi - tg.margin))
    return p / scale


_SCALES = {
    "soft_cop_offset_frames_1_3_over_foot": 0.02, "soft_rear_toe_off_time_s": 0.002,
    "soft_tipping_time_s": 0.002, "soft_min_fy_over_mg_mid_push": 0.05,
    "soft_cop_ahead_of_front_toe_at_rear_toe_off_over_foot": 0.01,
    "soft_peak_fy_over_mg": 0.2, "firm_first_stutter_over_toe_off": 0.02,
    "firm_touchdown_peak_fy_over_mg": 0.33, "firm_touchdown_peak_time_over_toe_off": 0.007,
    "firm_take_off_before_soft_s": 0.002, "hard_first_stutter_over_toe_off": 0.02,
    "take_off_time_min_s": 0.002, "take_off_time_max_s": 0.002,
    "take_off_speed_spread": 0.01, "take_off_angle_spread_deg": 0.5,
    "foot_pitch_difference_soft_firm_deg": 0.3, "leg_extension_rate_at_take_off_m_s": 0.05,
}


def penalties(ev: Evaluation, d: FowlDesign, geo: LegGeometry, cos_a: np.ndarray
              ) -> dict[str, float]:
    """Non-negative penalties of an evaluated design (zero = every target and check met
    with its margin).  Event targets get graded stand-ins where the event is missing:
    the rear-toe load share (rocking, rear-toe-off, tipping), the least vertical force in
    the window (stutters)."""
    m, runs, figs = ev.metrics, ev.runs, ev.figures
    pen = {key: _target_penalty(TARGET_BY_KEY[key], m[key], s) for key, s in _SCALES.items()
           if math.isfinite(m[key])}
    T = TOE_OFF_TIME_S
    weight = geo.mass * G
    so = runs["soft"]
    share, _, _ = _share_rear(so)
    if figs["soft"].rear_toe_off_time_s is None:
        w = _window(so, 0.055, 0.07)
        pen["soft_rear_toe_off_time_s"] = 3.0 + (np.nanmin(share[w]) / 0.1
                                                 if np.any(np.isfinite(share[w])) else 2.0)
    else:
        # the rear toe must stay off after it first leaves
        w = _window(so, figs["soft"].rear_toe_off_time_s + 1e-4, figs["soft"].take_off_time_s)
        sh = share[w][np.isfinite(share[w])]
        pen["soft_tipping_time_s"] = (pen.get("soft_tipping_time_s", 10.0) if
                                      figs["soft"].tipping_time_s is not None else 10.0)
        pen["soft_tipping_time_s"] += float(sh.max()) / 0.05 if sh.size else 0.0
    pen["soft_stutters"] = 3.0 * m["soft_stutters"]
    pen["firm_stutters"] = 3.0 * _hinge(m["firm_stutters"] - 1)
    pen["hard_stutters"] = 3.0 * _hinge(m["hard_stutters"] - 1)
    pen["firm_rocking"] = _hinge(ROCKING_SHARE + 0.01 - rocking_score(runs["firm"])) / 0.02
    for name in ("firm", "hard"):
        if not figs[name].stutter_times_s:
            r = runs[name]
            w = _window(r, 0.4 * T, 0.6 * T)
            pen[f"{name}_first_stutter_over_toe_off"] = 3.0 + float(np.min(r.grf[w, 1])) / weight / 0.1
    if not figs["firm"].stutter_times_s:
        pen["firm_touchdown_peak_fy_over_mg"] = 10.0
    tip = 0.0
    for r, f in zip(runs.values(), figs.values(), strict=True):
        if f.tipping_time_s is None:
            sh, _, _ = _share_rear(r)
            w = _window(r, f.take_off_time_s - 0.008, f.take_off_time_s)
            tip += 1.0 + (np.nanmax(sh[w]) / 0.1 if np.any(np.isfinite(sh[w])) else 0.0)
    pen["tipping_before_take_off"] = tip
    # plausibility
    p = PLAUSIBILITY
    lo, hi = p["included_angle_min_deg"], p["included_angle_max_deg"]
    t = np.linspace(0.0, T_END_S, 281)
    incl = anatomical_degrees(ev.motion.evaluate(t)[0])
    pen["angles"] = float(np.sum(np.maximum(0, lo - incl)) + np.sum(np.maximum(0, incl - hi))) / 2
    pen["reach"] = float(np.sum(np.maximum(0, cos_a - p["ik_reach_cos_max"]))) / 0.01
    t0, t1 = p["toe_drop_by_s"]
    pen["toe"] = (_hinge(p["toe_drop_min_deg"] + 1 - m["toe_drop_deg"])
                  + _hinge(m["toe_min_time_s"] - t1) / 0.005 + _hinge(t0 - m["toe_min_time_s"]) / 0.005
                  + _hinge(p["toe_rise_min_deg"] + 1 - m["toe_rise_by_take_off_deg"]))
    f = p["cog_over_foot_middle_fraction"] / 2
    pen["cog_over_foot"] = (_hinge(0.5 - f + 0.05 - m["cog_x0_over_foot"])
                            + _hinge(m["cog_x0_over_foot"] - 0.5 - f + 0.05)) / 0.02
    pen["lowest"] = _hinge(m["cog_below_start_max_m"] - p["cog_below_start_max_m"]) / 0.001
    vlo, vhi = p["take_off_speed_m_s"]
    pen["speed"] = (_hinge(vlo + 0.3 - m["take_off_speed_min_m_s"])
                    + _hinge(m["take_off_speed_max_m_s"] - vhi + 0.3)) / 0.1
    alo, ahi = p["take_off_angle_deg"]
    pen["angle"] = (_hinge(alo + 2 - m["take_off_angle_min_deg"])
                    + _hinge(m["take_off_angle_max_deg"] - ahi + 2)) / 0.5
    plo, phi_ = p["pitch_change_deg"]
    pen["pitch"] = _hinge(plo + 3 - m["pitch_change_min_deg"]) + _hinge(m["pitch_change_max_deg"] - phi_)
    heel = integrate_knots(design_profiles(d, geo)["heel_acc"], 0.0)[0]
    pen["heel"] = float(np.sum(np.maximum(0, heel)) / 0.01
                        + np.sum(np.maximum(0, -heel - math.radians(p["heel_rise_max_deg"]))) / 0.05)
    # keep the design's unconstrained ends tame: the tail after take-off, the start
    pen["tail"] = (_hinge(abs(d.fy_over_mg[-1]) - 3) / 0.2 + _hinge(abs(d.fx_over_mg[-1]) - 1) / 0.1
                   + _hinge(abs(d.pitch_acc_rad_s2[-1]) - 300) / 30
                   + _hinge(abs(d.heel_acc_rad_s2[-1]) - 300) / 30
                   + _hinge(1.0 - d.fy_over_mg[0]) / 0.05)
    return pen


def objective(x: np.ndarray, bird: BirdModel, geo: LegGeometry) -> float:
    """Sum of :func:`penalties` of design vector ``x`` (large where it cannot be built or
    simulated, or a run never takes off)."""
    try:
        d = FowlDesign.from_vector(x)
        q, cos_a, err = design_knots(d, geo)
        if err > 1e-6 or not np.all(np.isfinite(q)):
            return 1e4
        motion = JointMotion.cubic_spline(knot_times(), q, LEG_JOINTS)
        ev = evaluate_motion(motion, bird, geo)
    except (AvianidError, np.linalg.LinAlgError, ValueError):
        return 1e4
    if any(f.take_off_time_s is None for f in ev.figures.values()):
        return 5e3
    return float(sum(penalties(ev, d, geo, cos_a).values()))


def cma_es(f, x0: np.ndarray, scale: np.ndarray, *, sigma0: float, generations: int,
           seed: int, log=None) -> tuple[np.ndarray, float]:
    """Minimise f(x) by CMA-ES (Hansen's (mu/mu_w, lambda) with rank-one and rank-mu
    covariance updates) in the coordinates (x - x0) / scale; deterministic for a seed.
    The objective is piecewise smooth at best (contact events appear and vanish), which a
    population method tolerates.  Returns the best point seen and its value."""
    n = len(x0)
    rng = np.random.default_rng(seed)
    lam = 4 + int(3 * math.log(n))
    mu = lam // 2
    w = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    w /= w.sum()
    mueff = 1.0 / np.sum(w ** 2)
    cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
    cs = (mueff + 2) / (n + mueff + 5)
    c1 = 2 / ((n + 1.3) ** 2 + mueff)
    cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
    damps = 1 + 2 * max(0.0, math.sqrt((mueff - 1) / (n + 1)) - 1) + cs
    chi_n = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
    mean, sigma = np.zeros(n), sigma0
    C, pc, ps = np.eye(n), np.zeros(n), np.zeros(n)
    best_x, best_f = np.array(x0, dtype=float), f(np.array(x0, dtype=float))
    for g in range(generations):
        ev, B = np.linalg.eigh(C)
        D = np.sqrt(np.maximum(ev, 1e-20))
        Y = (rng.standard_normal((lam, n)) * D) @ B.T
        F = np.empty(lam)
        for i in range(lam):
            x = x0 + (mean + sigma * Y[i]) * scale
            F[i] = f(x)
            if F[i] < best_f:
                best_f, best_x = F[i], x.copy()
        order = np.argsort(F, kind="stable")
        Ysel = Y[order[:mu]]
        yw = w @ Ysel
        mean = mean + sigma * yw
        inv_sqrt = B @ np.diag(1.0 / D) @ B.T
        ps = (1 - cs) * ps + math.sqrt(cs * (2 - cs) * mueff) * (inv_sqrt @ yw)
        hsig = (np.linalg.norm(ps) / math.sqrt(1 - (1 - cs) ** (2 * (g + 1))) / chi_n
                < 1.4 + 2 / (n + 1))
        pc = (1 - cc) * pc + hsig * math.sqrt(cc * (2 - cc) * mueff) * yw
        C = ((1 - c1 - cmu) * C + c1 * (np.outer(pc, pc) + (1 - hsig) * cc * (2 - cc) * C)
             + cmu * (Ysel.T * w) @ Ysel)
        sigma *= math.exp((cs / damps) * (np.linalg.norm(ps) / chi_n - 1))
        if log is not None:
            log(g, float(F[order[0]]), best_f, sigma)
    return best_x, best_f


_SCALE = FowlDesign(
    # search scale of each parameter (the fit's unit step)
    cog_x0_m=0.004, cog_y0_m=0.005, pitch0_rad=0.05, tmt0_rad=0.05,
    fy_over_mg=(0.5,) * 11, fx_over_mg=(0.3,) * 11, pitch_acc_rad_s2=(150.0,) * 7,
    cop_ahead_m=(0.005,) * 4, tmt_acc_rad_s2=(150.0,) * 11,
    heel_acc_rad_s2=(150.0,) * len(HEEL_KNOTS) + (150.0,)).vector()


def fit(bird: BirdModel, geo: LegGeometry, start: FowlDesign, *, generations: int,
        seed: int = 7, sigma0: float = 0.3, verbose: bool = True) -> tuple[FowlDesign, float]:
    """Tune the design against the targets (deterministic for a seed)."""
    def log(g, f_gen, f_best, sigma):
        if verbose:
            print(f"generation {g + 1:3d}: best of generation {f_gen:9.4f}, best so far "
                  f"{f_best:9.4f}, step {sigma:.3f}", flush=True)

    x, fx = cma_es(lambda v: objective(v, bird, geo), start.vector(), _SCALE, sigma0=sigma0,
                   generations=generations, seed=seed, log=log)
    return FowlDesign.from_vector(x), fx


# ---------------------------------------------------------------------------------------
# The data file
# ---------------------------------------------------------------------------------------

ANATOMICAL_LABELS = ("toe", "ankle", "knee", "hip")

NOTES = ("RECONSTRUCTION, NOT MEASURED DATA. Henry et al. 2005 included angles (toe, ankle, "
         "knee, hip; avianid.conventions) at 15 knots 0.01 s apart from the crouch (t = 0, "
         "lowest CoG) to 0.05 s after take-off, made so that avianid's ground model (massless "
         "legs, 1.42 kg body, slenderness-2 spheroid inertia, no wings; static start on the "
         "springs; adaptive integrator) shows the behaviour Parslew et al. 2018 report for their "
         "guinea fowl trial on soft, firm and hard ground. toe_off_time_s = 0.09 is assumed "
         "(take-off follows the 5th 0.02-s frame of fig. 10). The target_* keys give each "
         "published statement, its accepted range and the value achieved; x_soft_*, x_firm_*, "
         "x_hard_* the simulated figures; x_check_* the plausibility checks; x_design_* the "
         "design parameters. Made and documented by data/kinematics/reconstruct_guinea_fowl.py")


def _target_text(tg: Target, m: dict | None) -> str:
    text = tg.bounds_text()
    if m is not None:
        v = m[tg.key]
        text += f"; achieved {_g(v)} ({'met' if tg.met(v) else 'NOT MET'})"
    return f"{text}; {tg.statement}"


def _fmt_opt(v, unit: str, digits: int = 4) -> str:
    return "none" if v is None else f"{_g(v, digits)} {unit}"


def run_texts(figs: dict[str, RunFigures]) -> list[tuple[str, str]]:
    out = []
    for k, f in figs.items():
        stut = ", ".join(f"{_g(t)}" for t in f.stutter_times_s) or "none"
        rock = ", ".join(f"{_g(t)}" for t in f.rocking_phase_times_s) or "none"
        cop = ", ".join(f"{v:.2f}" for v in f.cop_along_foot_at_frames)
        out += [
            (f"x_{k}_take_off", f"{_fmt_opt(f.take_off_time_s, 's')}, "
             f"{_fmt_opt(f.take_off_speed_m_s, 'm/s')} at {_fmt_opt(f.take_off_angle_deg, 'deg')}"),
            (f"x_{k}_foot_pitch_before_take_off_deg", _fmt_opt(f.foot_pitch_before_take_off_deg, "")),
            (f"x_{k}_body_pitch_change_to_take_off_deg", _fmt_opt(f.body_pitch_change_deg, "")),
            (f"x_{k}_rear_toe_off_s", f"first {_fmt_opt(f.rear_toe_off_time_s, 's')}; tipping "
             f"(last, onto the front toe) {_fmt_opt(f.tipping_time_s, 's')}"),
            (f"x_{k}_stutter_times_s", stut),
            (f"x_{k}_peak_fy_over_mg", _g(f.peak_fy_over_mg)),
            (f"x_{k}_cop_along_foot_frames_1_5", f"{cop} (0 rear toe, 1 front toe; t = 0, 0.02, "
             "0.04, 0.06, 0.08 s)"),
            (f"x_{k}_single_toe_phases_front_rear_front_s", f"{rock} (t <= 0.05 s)"),
        ]
    return out


def check_texts(m: dict) -> list[tuple[str, str]]:
    p = PLAUSIBILITY
    out = []
    for j, label in zip(LEG_JOINTS, ANATOMICAL_LABELS, strict=True):
        out.append((f"x_check_{label}_included_angle_deg",
                    f"{_g(m[j + '_included_min_deg'])} to {_g(m[j + '_included_max_deg'])} "
                    f"(kept within {p['included_angle_min_deg']:g} to "
                    f"{p['included_angle_max_deg']:g})"))
    t0, t1 = p["toe_drop_by_s"]
    out += [
        ("x_check_toe_angle_drop_deg",
         f"{_g(m['toe_drop_deg'], 3)} to a minimum at {_g(m['toe_min_time_s'], 3)} s, then "
         f"+{_g(m['toe_rise_by_take_off_deg'], 3)} by take-off (at least "
         f"{p['toe_drop_min_deg']:g} deg, minimum within {t0:g}-{t1:g} s, rise at least "
         f"{p['toe_rise_min_deg']:g} deg)"),
        ("x_check_extension_to_take_off_deg",
         f"ankle {_g(m['ankle_change_to_take_off_deg'], 3)}, knee "
         f"{_g(m['knee_change_to_take_off_deg'], 3)}, hip {_g(m['hip_change_to_take_off_deg'], 3)} "
         "(included angles, crouch to soft take-off; the hip angle is measured from the "
         "posterior back line, so hip extension lowers it)"),
        ("x_check_cog_over_foot_at_t0",
         f"{_g(m['cog_x0_over_foot'], 3)} of the foot from the rear toe (kept within the "
         f"middle {p['cog_over_foot_middle_fraction']:g})"),
        ("x_check_cog_below_crouch_m",
         f"{_g(m['cog_below_start_max_m'], 3)} (the crouch is the lowest CoG; at most "
         f"{p['cog_below_start_max_m']:g}, flat-foot kinematics to 0.05 s)"),
        ("x_check_take_off_speed_m_s",
         f"{_g(m['take_off_speed_min_m_s'], 3)} to {_g(m['take_off_speed_max_m_s'], 3)} (kept "
         f"within {p['take_off_speed_m_s'][0]:g} to {p['take_off_speed_m_s'][1]:g})"),
        ("x_check_take_off_angle_deg",
         f"{_g(m['take_off_angle_min_deg'], 3)} to {_g(m['take_off_angle_max_deg'], 3)} (kept "
         f"within {p['take_off_angle_deg'][0]:g} to {p['take_off_angle_deg'][1]:g})"),
        ("x_check_body_pitch_change_deg",
         f"{_g(m['pitch_change_min_deg'], 3)} to {_g(m['pitch_change_max_deg'], 3)} nose-up, "
         f"crouch to take-off (kept within {p['pitch_change_deg'][0]:g} to "
         f"{p['pitch_change_deg'][1]:g})"),
    ]
    return out


def kinematics_file(d: FowlDesign, geo: LegGeometry, ev: Evaluation | None = None,
                    fit_note: str = "") -> KinematicsFile:
    """The data file of design ``d`` (metadata with the achieved values if evaluated)."""
    q, _, _ = design_knots(d, geo)
    anat = np.radians(anatomical_degrees(q))
    m = ev.metrics if ev is not None else None
    extra = [(f"target_{tg.key}", _target_text(tg, m)) for tg in TARGETS]
    if ev is not None:
        extra += run_texts(ev.figures) + check_texts(m)
    extra += [(f"x_design_{name}", ", ".join(repr(float(v)) for v in
                                             np.atleast_1d(getattr(d, name))))
              for name, _ in _GROUPS]
    if fit_note:
        extra.append(("x_fit", fit_note))
    meta = KinematicsMetadata(species="Numida meleagris (helmeted guinea fowl)",
                              convention="anatomical", provenance="reconstructed",
                              source=SOURCES, angle_unit="deg", sampling="knots",
                              toe_off_time_s=TOE_OFF_TIME_S, notes=NOTES, extra=tuple(extra))
    return KinematicsFile(meta, knot_times(), LEG_JOINTS, anat, labels=ANATOMICAL_LABELS,
                          source=OUTPUT.name)


def evaluate_file(kf: KinematicsFile, bird: BirdModel, geo: LegGeometry,
                  integrator: str = "adaptive") -> Evaluation:
    """The three ground trials of a kinematics file."""
    return evaluate_motion(kf.motion(), bird, geo, integrator)


def report(ev: Evaluation) -> str:
    """A table of targets (accepted range, achieved, met) and the per-run figures."""
    m = ev.metrics
    lines = [f"{'target':56s} {'accepted':>20s} {'achieved':>10s}  ok"]
    for tg in TARGETS:
        v = m[tg.key]
        lines.append(f"{tg.key:56s} {tg.bounds_text():>20s} {_g(v):>10s}  "
                     f"{'yes' if tg.met(v) else 'NO'}")
    lines += [f"  {k}: {v}" for k, v in run_texts(ev.figures) + check_texts(m)]
    return "\n".join(lines)


def all_met(m: dict) -> bool:
    return all(tg.met(m[tg.key]) for tg in TARGETS)


_D = math.radians
ZERO_START = FowlDesign(
    # a neutral start: crouch at the TMT joint, weight support only, no rotations
    cog_x0_m=0.0, cog_y0_m=0.0, pitch0_rad=0.0, tmt0_rad=_D(130.0),
    fy_over_mg=(1.0,) * 11, fx_over_mg=(0.0,) * 11, pitch_acc_rad_s2=(0.0,) * 7,
    cop_ahead_m=(0.0,) * 4, tmt_acc_rad_s2=(0.0,) * 11, heel_acc_rad_s2=(0.0,) * 6,
)


def stored_design(kf: KinematicsFile) -> FowlDesign:
    """The design a file written by this script stores in its ``x_design_*`` metadata."""
    extras = dict(kf.metadata.extra)
    vals = {}
    for name, n in _GROUPS:
        key = f"x_design_{name}"
        if key not in extras:
            raise ValueError(f"{kf.source}: no '{key}' metadata; it was not written by this script")
        v = tuple(float(x) for x in extras[key].split(","))
        if len(v) != n:
            raise ValueError(f"{kf.source}: '{key}' has {len(v)} values, expected {n}")
        vals[name] = v[0] if n == 1 else v
    return FowlDesign(**vals)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="evaluate the existing file instead of fitting and writing it")
    ap.add_argument("--rk4", action="store_true",
                    help="with --check: integrate with the paper's RK4 at 1e-5 s (slow)")
    ap.add_argument("--rewrite", action="store_true",
                    help="regenerate the file from the design stored in it (no fit)")
    ap.add_argument("--start", choices=("bundled", "zero"), default="bundled",
                    help="fit start: the design stored in the bundled file, or a neutral one")
    ap.add_argument("--output", default=str(OUTPUT), help="CSV to write (or check)")
    ap.add_argument("--generations", type=int, default=40, help="CMA-ES generations")
    ap.add_argument("--seed", type=int, default=7, help="CMA-ES seed")
    ap.add_argument("--sigma", type=float, default=0.3, help="CMA-ES initial step (in _SCALE units)")
    args = ap.parse_args(argv)
    bird = load_ground_bird()
    geo = LegGeometry.of(bird)
    out = Path(args.output)
    if args.check:
        ev = evaluate_file(read_kinematics(out), bird, geo,
                           "rk4" if args.rk4 else "adaptive")
        print(report(ev))
        return 0 if all_met(ev.metrics) else 1
    if args.rewrite:
        kf = read_kinematics(out)
        design = stored_design(kf)
        note = dict(kf.metadata.extra).get("x_fit", "")
    else:
        history = ""
        if args.start == "bundled":
            bundled = read_kinematics(OUTPUT)
            start = stored_design(bundled)
            history = dict(bundled.metadata.extra).get("x_fit", "")
        else:
            start = ZERO_START
        design, value = fit(bird, geo, start, generations=args.generations, seed=args.seed,
                            sigma0=args.sigma)
        note = (f"CMA-ES seed {args.seed}, sigma {args.sigma:g}, {args.generations} generations "
                f"(final penalty {value:.4g}; 0 = every target and check met with its margin) "
                f"from the {args.start} start")
        if history:
            note += f", itself made by: {history}"
    # evaluate exactly what the reader will see (angles pass through degrees on the way)
    write_kinematics(out, kinematics_file(design, geo, fit_note=note))
    ev = evaluate_file(read_kinematics(out), bird, geo)
    write_kinematics(out, kinematics_file(design, geo, ev, fit_note=note))
    check = evaluate_file(read_kinematics(out), bird, geo).metrics
    drift = max(abs(check[k] - ev.metrics[k]) for k in check if math.isfinite(check[k]))
    if drift > 1e-9:
        raise RuntimeError(f"re-reading {out} changed the results by {drift:g}")
    print(f"wrote {out}")
    print(report(ev))
    return 0 if all_met(ev.metrics) else 1

if __name__ == "__main__":
    sys.exit(main())
