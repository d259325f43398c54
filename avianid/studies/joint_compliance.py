"""The joint-compliance experiment: does compliance cure the stutter?

The paper (sections 3, 4.1, 5) attributes the simulated stutter (all contact lost and
regained before take-off) and the force spikes on firm ground to rigid, kinematically
driven joints and a single rigid toe.  :func:`joint_compliance_experiment` runs, on one
trial and one ground:

* the rigid reference (kinematic joints, rigid foot: the paper's model);
* series-elastic leg joints (:class:`avianid.dynamics.actuation.Actuation` "elastic", one
  stiffness for every leg joint) from stiff to soft, as plain springs ("sagging": the
  crouch also gives under the static load, so the posture changes) and pre-tensioned by
  the fixed-foot inverse dynamics ("preloaded": the same compliance without the sag), so
  that an effect of compliance can be told from one of a changed posture;
* the articulated foot (passive hallux and interphalangeal joints, three contacts) with
  kinematic leg joints, from stiff to soft foot joints;

and reports, per run, stutter yes/no and when, the post-touch-down force peak, the rocking
between the toes, take-off speed / angle and their change from the rigid reference, and
the tracking error.  Stiffnesses are also given relative to m g L_max (the bird's weight
times its maximum leg length), so k' = 10 means 0.1 rad of deflection under a torque of
m g L_max / 10.

Definitions (the run's output samples, from t_start to take-off):

* rocking_switches: alternations between rear-only and front-only support (the CoP
  jumping from one toe to the other, paper fig. 10b frames 1-3);
* cop_travel_over_foot: total distance travelled by the centre of pressure / foot length
  (a continuous measure of rocking), over the samples where F_y > 0.05 m g (the CoP,
  M / F_y, swings meaninglessly as the load vanishes);
* post_touch_down_peak_over_weight: the largest F_y / m g after the first touch-down
  that follows a lift-off (None without a stutter): the paper's F_y/mg > 20 spike.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..conventions import G
from ..dynamics.actuation import Actuation
from ..errors import AvianidError, UnknownNameError

DEFAULT_JOINT_STIFFNESS_OVER_MGL: tuple[float, ...] = (1e3, 200.0, 100.0, 50.0, 20.0, 10.0, 5.0, 2.0)
"""Series-elastic stiffnesses swept, / (m g L_max), stiff to soft."""
DEFAULT_FOOT_STIFFNESS_N_M_PER_RAD: tuple[float, ...] = (4e3, 40.0, 4.0, 1.0)
"""Passive foot-joint stiffnesses swept [N m/rad], stiff to soft (4: the default foot;
4e3 is in effect a rigid foot with three contacts)."""
COP_MIN_FORCE_OVER_WEIGHT = 0.05
SPRING_VARIANTS: tuple[str, ...] = ("sagging", "preloaded")
"""Series-elastic variants: plain springs, which also give under the static load (the
crouch sags), and springs pre-tensioned by the fixed-foot inverse-dynamics torque (the
same compliance, no sag)."""


def _motion(kinematics, cutoff_hz: float | None):
    """(motion, description) of a trial name / path, "synthetic" or a motion object; leg
    joints only (the experiment's models have no wings)."""
    from ..kinematics.synthetic import SYNTHETIC, synthetic_motion
    from ..kinematics.trials import load_trial

    if hasattr(kinematics, "evaluate"):
        return kinematics, "<motion object>"
    if str(kinematics) == SYNTHETIC:
        return synthetic_motion("ground"), SYNTHETIC
    trial = load_trial(kinematics, wings=False, cutoff_hz=cutoff_hz)
    return trial.motion, str(trial.path)


def run_metrics(result, *, rigid=None) -> dict:
    """The experiment's figures of one :class:`avianid.simulate.SimulationResult` (module
    docstring); with ``rigid`` (the reference result) also the take-off changes."""
    s = result.summary
    weight = result.total_mass_kg * G
    t_end = s.take_off_time_s if s.took_off else result.t[-1]
    ground = result.t <= t_end
    # rocking: alternations between single-toe supports, from the load flags
    rear = result.toe_index(_outer(result)[0])
    front = result.toe_index(_outer(result)[1])
    fn = result.contact_force[:, :, 1]
    state = np.where(
        (fn[:, rear] > 0) & ~(fn[:, front] > 0), -1, np.where((fn[:, front] > 0) & ~(fn[:, rear] > 0), 1, 0)
    )[ground]
    singles = state[state != 0]
    switches = int(np.count_nonzero(np.diff(singles))) if singles.size else 0
    cop = result.cop_x[ground]
    # the CoP swings wildly where the load vanishes (x_P = M / F_y): count firm support only
    ok = np.isfinite(cop) & (result.grf[ground, 1] > COP_MIN_FORCE_OVER_WEIGHT * weight)
    travel = float(np.sum(np.abs(np.diff(cop[ok])))) if ok.sum() > 1 else 0.0
    post = None
    lifts = [e.time_s for e in result.events if e.kind == "stutter"]
    if lifts:
        downs = [e.time_s for e in result.events if e.kind == "touch_down" and e.time_s > lifts[0]]
        if downs:
            after = (result.t >= downs[0]) & ground
            post = float(np.max(result.grf[after, 1])) / weight if np.any(after) else None
    out = {
        "took_off": bool(s.took_off),
        "take_off_time_s": s.take_off_time_s,
        "take_off_speed_m_s": s.take_off_speed_m_s,
        "take_off_angle_deg": s.take_off_angle_deg,
        "stutter": bool(s.stutter),
        "stutter_count": len(s.stutter_times_s),
        "first_stutter_time_s": s.stutter_times_s[0] if s.stutter_times_s else None,
        "peak_vertical_force_over_weight": float(np.max(result.grf[ground, 1])) / weight,
        "post_touch_down_peak_over_weight": post,
        "rocking_switches": switches,
        "cop_travel_over_foot": travel / result.toe_length_m,
        "tracking_rms_deg": s.tracking_rms_deg,
        "tracking_max_deg": s.tracking_max_deg,
        "dynamics_evaluations": s.dynamics_evaluations,
    }
    if result.passive_joints:
        idx = [result.coordinate_names.index(n) for n in result.passive_joints]
        out["passive_joint_max_deg"] = float(np.degrees(np.max(np.abs(result.q[ground][:, idx]))))
    if rigid is not None and s.took_off and rigid.summary.took_off:
        r = rigid.summary
        out["take_off_speed_change_percent"] = 100.0 * (s.take_off_speed_m_s / r.take_off_speed_m_s - 1.0)
        out["take_off_angle_change_deg"] = s.take_off_angle_deg - r.take_off_angle_deg
    return out


def _outer(result) -> tuple[str, str]:
    """Names of the rear- and front-most contacts at the start (root frame x)."""
    x = result.contact_position[0, :, 0]
    return result.contact_names[int(np.argmin(x))], result.contact_names[int(np.argmax(x))]


def joint_compliance_experiment(
    kinematics="guinea_fowl_ground",
    *,
    species: str = "guinea_fowl",
    ground: str | float = "firm",
    joint_stiffness_over_mgl: Sequence[float] = DEFAULT_JOINT_STIFFNESS_OVER_MGL,
    foot_stiffness_n_m_per_rad: Sequence[float] = DEFAULT_FOOT_STIFFNESS_N_M_PER_RAD,
    spring_variants: Sequence[str] = SPRING_VARIANTS,
    integrator: str = "adaptive",
    t_end_s: float | None = None,
    cutoff_hz: float | None = None,
    keep_results: bool = False,
    armature_kg_m2: float | None = None,
) -> dict:
    """Run the joint-compliance experiment; returns a JSON-ready dict of the findings.

    kinematics: a bundled trial name, a kinematics file path, "synthetic" (a made-up
    extension that does not stutter: for tests only) or a motion object.  ground: preset
    or N/m.  joint_stiffness_over_mgl: series-elastic stiffnesses / (m g L_max), any
    order.  foot_stiffness_n_m_per_rad: passive foot-joint stiffnesses (damping 5 ms x
    stiffness).  spring_variants: "sagging" and / or "preloaded" (:data:`SPRING_VARIANTS`);
    running both separates compliance from a changed posture.  A run that fails is
    reported with its error instead of its figures.  keep_results: also return the
    SimulationResult objects under "_results" (not JSON; for plots).  armature_kg_m2:
    rotor inertia of every free joint (default: :mod:`avianid.dynamics.actuation`'s 1e-3 m r^2; a
    larger one lets runs finish where a nearly massless foot grazing the ground makes the
    contact mode chatter).

    Keys: "inputs", "rigid" (figures), "joint_compliance" (entries with "springs", the
    stiffness and the figures or "error"), "articulated_foot" (likewise per foot
    stiffness) and "findings" (:func:`summarise_findings`).
    """
    from ..model.bird import load_bird
    from ..model.urdf import ARTICULATED_FOOT_CONTACTS
    from ..simulate import SimulationSettings, articulated_foot_joints, simulate

    for v in spring_variants:
        if v not in SPRING_VARIANTS:
            raise UnknownNameError("spring variant", str(v), SPRING_VARIANTS)
    motion, source = _motion(kinematics, cutoff_hz)
    settings = SimulationSettings(integrator=integrator, t_end_s=t_end_s)
    rigid_bird = load_bird(species, "ground", wings=False)
    morph = rigid_bird.morphology
    mgl = rigid_bird.total_mass_kg * G * morph.leg_length_max_m
    rigid = simulate(rigid_bird.model, motion, ground, settings=settings)
    results = {"rigid": rigid}
    doc = {
        "inputs": {
            "species": morph.name,
            "kinematics": source,
            "ground": ground,
            "mass_kg": rigid_bird.total_mass_kg,
            "leg_length_max_m": morph.leg_length_max_m,
            "m_g_l_max_n_m": mgl,
            "integrator": integrator,
            "spring_variants": list(spring_variants),
            "joint_damping": "ratio 1 on each joint's locked inertia at the start (assumed)",
            "armature": ("1e-3 m r^2 per free joint (regulariser; the default)" if armature_kg_m2 is None
                         else f"{armature_kg_m2:g} kg m^2 per free joint"),
        },
        "rigid": run_metrics(rigid),
        "joint_compliance": [],
        "articulated_foot": [],
    }

    def run(entry: dict, label: str, **kw) -> None:
        try:
            r = simulate(kw.pop("model"), motion, ground, settings=settings, **kw)
            results[label] = r
            entry.update(run_metrics(r, rigid=rigid))
        except AvianidError as err:
            entry["error"] = f"{type(err).__name__}: {err}"

    for variant in spring_variants:
        for kp in sorted(joint_stiffness_over_mgl, reverse=True):
            k = float(kp) * mgl
            entry = {"springs": variant, "stiffness_n_m_per_rad": k, "stiffness_over_mgl": float(kp)}
            run(
                entry,
                f"elastic {variant} {kp:g}",
                model=rigid_bird.model,
                actuation=Actuation.elastic(k, feedforward=variant == "preloaded",
                                            armature_kg_m2=armature_kg_m2),
            )
            doc["joint_compliance"].append(entry)
    art = load_bird(species, "ground", wings=False, foot="articulated")
    for kf in sorted(foot_stiffness_n_m_per_rad, reverse=True):
        kf = float(kf)
        entry = {"foot_stiffness_n_m_per_rad": kf, "foot_damping_n_m_s_per_rad": 0.005 * kf}
        run(
            entry,
            f"foot {kf:g}",
            model=art.model,
            contact_frames=ARTICULATED_FOOT_CONTACTS,
            passive_joints=articulated_foot_joints(kf, 0.005 * kf),
            actuation=None if armature_kg_m2 is None else Actuation.kinematic(armature_kg_m2=armature_kg_m2),
        )
        doc["articulated_foot"].append(entry)
    doc["findings"] = summarise_findings(doc)
    if keep_results:
        doc["_results"] = results
    return doc


def summarise_findings(doc: dict) -> dict:
    """The experiment's answers (does compliance cure the stutter?) from an experiment dict.

    stutter_rigid: the rigid model stutters.  joint_springs, per spring variant:
    stutter_free_below_n_m_per_rad (and _over_mgl), the largest swept stiffness at and
    below which every successful run takes off without a stutter (None if the softest
    still stutters or does not take off, or nothing ran), and per stiffness (keys:
    stiffness / m g L_max) stutter, peak F_y / m g, the post-touch-down peak, the
    take-off changes and the tracking error.  articulated_foot: the same per foot
    stiffness [N m/rad], with rocking and CoP travel.  failed_runs: entries that raised.
    """
    rigid = doc["rigid"]

    def by(entries, key, name):
        return {f"{e[name]:g}": e.get(key) for e in entries}

    joints = {}
    for variant in doc["inputs"]["spring_variants"]:
        runs = [e for e in doc["joint_compliance"] if e.get("springs") == variant and "error" not in e]
        free = None
        for e in sorted(runs, key=lambda e: e["stiffness_n_m_per_rad"]):
            if e["stutter"] or not e.get("took_off", False):  # no take-off: not a cure
                break
            free = e
        n = "stiffness_over_mgl"
        joints[variant] = {
            "stutter_free_below_n_m_per_rad": None if free is None else free["stiffness_n_m_per_rad"],
            "stutter_free_below_over_mgl": None if free is None else free["stiffness_over_mgl"],
            "stutter": by(runs, "stutter", n),
            "peak_force_over_weight": by(runs, "peak_vertical_force_over_weight", n),
            "post_touch_down_peak_over_weight": by(runs, "post_touch_down_peak_over_weight", n),
            "speed_change_percent": by(runs, "take_off_speed_change_percent", n),
            "angle_change_deg": by(runs, "take_off_angle_change_deg", n),
            "tracking_max_deg": by(runs, "tracking_max_deg", n),
        }
    foot = [e for e in doc["articulated_foot"] if "error" not in e]
    n = "foot_stiffness_n_m_per_rad"
    return {
        "stutter_rigid": rigid["stutter"],
        "rigid_peak_force_over_weight": rigid["peak_vertical_force_over_weight"],
        "rigid_post_touch_down_peak_over_weight": rigid["post_touch_down_peak_over_weight"],
        "rigid_rocking_switches": rigid["rocking_switches"],
        "rigid_cop_travel_over_foot": rigid["cop_travel_over_foot"],
        "joint_springs": joints,
        "articulated_foot": {
            "stutter": by(foot, "stutter", n),
            "peak_force_over_weight": by(foot, "peak_vertical_force_over_weight", n),
            "post_touch_down_peak_over_weight": by(foot, "post_touch_down_peak_over_weight", n),
            "rocking_switches": by(foot, "rocking_switches", n),
            "cop_travel_over_foot": by(foot, "cop_travel_over_foot", n),
            "speed_change_percent": by(foot, "take_off_speed_change_percent", n),
            "angle_change_deg": by(foot, "take_off_angle_change_deg", n),
            "passive_joint_max_deg": by(foot, "passive_joint_max_deg", n),
        },
        "failed_runs": [e for e in doc["joint_compliance"] + doc["articulated_foot"] if "error" in e],
    }


PAPER_PD_SPEED_PERCENT = 0.2
PAPER_PD_ANGLE_DEG = 0.1
"""The paper's motion-actuator vs tuned-PD differences (section 3): < 0.2 % in take-off
speed and < 0.1 deg in trajectory."""


def within_paper_figures_from(rows: Sequence[dict]) -> float | None:
    """The smallest gain of ``rows`` (sorted by gain) from which every larger gain's run
    took off within the paper's < 0.2 % and < 0.1 deg of the kinematic run; walking down
    from the highest gain, a failed run or one without take-off ends the walk (None if
    the highest gain is not within)."""
    first = None
    for e in reversed(rows):
        if ("take_off_speed_change_percent" in e
                and abs(e["take_off_speed_change_percent"]) < PAPER_PD_SPEED_PERCENT
                and abs(e["take_off_angle_change_deg"]) < PAPER_PD_ANGLE_DEG):
            first = e["gain_n_m_per_rad"]
        else:
            break
    return first


def pd_convergence_study(
    kinematics="guinea_fowl_ground",
    *,
    species: str = "guinea_fowl",
    ground: str | float = "firm",
    gains_n_m_per_rad: Sequence[float] = (1e2, 1e3, 1e4, 1e5),
    feedforward: Sequence[bool] = (False, True),
    integrator: str = "adaptive",
    t_end_s: float | None = None,
    cutoff_hz: float | None = None,
) -> dict:
    """PD tracking at rising gains against the kinematic run (the experiment's convergence check).

    Returns {"inputs", "kinematic": figures, "runs": [{gain, feedforward, figures with the
    take-off changes}], "within_paper_figures_from_n_m_per_rad": {"pd": K or None,
    "pd+ff": ...}} -- the smallest swept gain from which every larger one is within the
    paper's < 0.2 % / < 0.1 deg -- and "monotonic": whether |speed change| and |angle
    change| fall at every step of the sweep, per feed-forward setting.
    """
    from ..model.bird import load_bird
    from ..simulate import SimulationSettings, simulate

    motion, source = _motion(kinematics, cutoff_hz)
    settings = SimulationSettings(integrator=integrator, t_end_s=t_end_s)
    bird = load_bird(species, "ground", wings=False)
    ref = simulate(bird.model, motion, ground, settings=settings)
    mgl = bird.total_mass_kg * G * bird.morphology.leg_length_max_m
    doc = {
        "inputs": {
            "species": bird.morphology.name,
            "kinematics": source,
            "ground": ground,
            "m_g_l_max_n_m": mgl,
            "integrator": integrator,
        },
        "kinematic": run_metrics(ref),
        "runs": [],
        "within_paper_figures_from_n_m_per_rad": {},
        "monotonic": {},
    }
    for ff in feedforward:
        label = "pd+ff" if ff else "pd"
        rows = []
        for k in sorted(gains_n_m_per_rad):
            entry = {"gain_n_m_per_rad": float(k), "gain_over_mgl": float(k) / mgl, "feedforward": bool(ff)}
            try:
                r = simulate(
                    bird.model,
                    motion,
                    ground,
                    settings=settings,
                    actuation=Actuation.pd(float(k), feedforward=bool(ff)),
                )
                entry.update(run_metrics(r, rigid=ref))
            except AvianidError as err:
                entry["error"] = f"{type(err).__name__}: {err}"
            rows.append(entry)
        doc["runs"] += rows
        doc["monotonic"][label] = converges_monotonically(rows)
        doc["within_paper_figures_from_n_m_per_rad"][label] = within_paper_figures_from(rows)
    return doc


def converges_monotonically(rows: Sequence[dict]) -> bool:
    """Whether every run of ``rows`` (sorted by gain) took off and both |speed change| and
    |angle change| from the kinematic run fall at every step to the next gain."""
    ok = [e for e in rows if "take_off_speed_change_percent" in e]
    dv = [abs(e["take_off_speed_change_percent"]) for e in ok]
    da = [abs(e["take_off_angle_change_deg"]) for e in ok]
    return bool(
        len(ok) == len(rows)
        and all(b < a for a, b in zip(dv, dv[1:], strict=False))
        and all(b < a for a, b in zip(da, da[1:], strict=False))
    )
