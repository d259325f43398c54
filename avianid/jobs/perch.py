"""The perch take-off job: inverse dynamics of a gripping bird, its stability, a summary.

The foot is held on the perch at the TMT joint; :func:`avianid.dynamics.inverse.support_reactions`
gives the gripping force (F_x, F_y) and torque M about the contact.  Stability follows the
paper's fig. 8b: the CoP is drawn at the contact (the grip reacts the couple), so the
torque-shifted window is the acceleration direction itself and the zero-torque window is
the line from the perch to the CoM; the angle between them is the window extension the
grip buys.

The summary's "valid region" is t/T <= 0.7, where the paper stops trusting the perch
model because the real toes begin to disengage (section 4.1, fig. 9 greyed region).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import stability
from .._checks import finite, in_range, positive, work_bound
from ..dynamics.inverse import Reactions, support_reactions
from ..errors import InputError
from ..kinematics.interpolants import quintic_warnings
from ..model.bird import BirdModel
from ..model.morphology import Morphology
from .force_plate import ForcePlateComparison, check_force_plate_options, force_plate_comparison, perch_loads
from .inputs import ModelOptions, as_dirs, check_foot_level, check_motion, job_bird, job_model
from .sign_changes import DEFAULT_MIN_HOLD_OVER_T, sign_change_summary

MAX_SAMPLES = 200_000
"""Most inverse-dynamics samples one perch job computes (refused up front past it)."""

VALID_T_OVER_T = 0.7
"""End of the perch model's trusted region, as a fraction of the toe-off time T."""


@dataclass(frozen=True)
class PerchResult:
    """A perch trial's reactions, stability windows and summary.

    ``windows``: :class:`avianid.stability.StabilityWindows` over the reactions' samples
    (single contact at the perch).  ``summary``: JSON-ready dict (see :func:`summarise`).
    ``trajectory``: the sampled kinematics used.
    """

    bird: BirdModel
    trajectory: object
    reactions: Reactions
    windows: stability.StabilityWindows
    summary: dict


def perch_windows(reactions: Reactions) -> stability.StabilityWindows:
    """Stability windows of a gripping perch trial (CoP drawn at the contact)."""
    R = reactions.force_world
    com = reactions.com_position_world
    cx, cy = reactions.contact_point_world
    torque = stability.torque_for_cop(com, R, np.full(len(R), cx), y_ground=cy)
    return stability.stability_windows(com, R, torque, cx, cx, y_ground=cy,
                                       body_weight_n=reactions.weight_n)


def summarise(reactions: Reactions, windows: stability.StabilityWindows, *,
              min_sign_hold_over_T: float = DEFAULT_MIN_HOLD_OVER_T) -> dict:
    """Headline numbers of a perch trial, normalised as in the paper (fig. 9).

    The zero crossings of F_y and F_x count only when the new sign holds for
    ``min_sign_hold_over_T`` of T (:mod:`avianid.jobs.sign_changes`); ``sign_changes``
    gives every counted crossing and the longest interval of each sign of F_x, F_y and the
    grip torque over the whole record."""
    T = reactions.toe_off_time_s
    if not T or T <= 0:
        raise InputError("the perch summary needs the toe-off time T (toe_off_time_s > 0)",
                         field="toe_off_time_s", value=T)
    tt = reactions.t_over_T
    fxy = reactions.force_over_weight
    torque = reactions.torque_normalised
    valid = tt <= VALID_T_OVER_T + 1e-12
    if valid.sum() < 2:
        raise InputError(f"no samples with t/T <= {VALID_T_OVER_T}", field="t")
    i_pk = int(np.argmax(np.where(valid, fxy[:, 1], -np.inf)))
    ext = np.interp(VALID_T_OVER_T, tt, windows.extension_deg)
    signs = {name: sign_change_summary(reactions.t, y, T, min_sign_hold_over_T)
             for name, y in (("horizontal_force", fxy[:, 0]), ("vertical_force", fxy[:, 1]),
                             ("grip_torque", torque))}

    def first(name, to):
        return next((c["t_over_T"] for c in signs[name]["crossings"] if c["to"] == to),
                    float("nan"))

    return {
        "toe_off_time_s": float(T),
        "valid_region_t_over_T": VALID_T_OVER_T,
        "peak_vertical_force_over_weight": float(fxy[i_pk, 1]),
        "peak_vertical_force_t_over_T": float(tt[i_pk]),
        "min_vertical_force_over_weight": float(np.min(fxy[valid, 1])),
        "vertical_force_zero_crossing_over_T": first("vertical_force", "positive"),
        "horizontal_force_turns_negative_over_T": first("horizontal_force", "negative"),
        "peak_grip_torque_normalised": float(np.max(torque[valid])),
        "min_grip_torque_normalised": float(np.min(torque[valid])),
        "window_extension_deg_at_disengagement": float(ext),
        # |a_G| / g, and |R| / mg = |a_G - g| / g: the "take-off acceleration in g" of
        # force-plate studies (Provini et al. 2012) is the latter
        "peak_com_acceleration_g": float(np.max(np.hypot(*(
            reactions.com_acceleration_world[valid].T))) / 9.81),
        "peak_resultant_force_over_weight": float(np.max(np.hypot(*fxy[valid].T))),
        "sign_changes": {"min_hold_over_T": min_sign_hold_over_T,
                         "min_hold_s": min_sign_hold_over_T * float(T), **signs},
    }


def run_perch(bird: BirdModel, trajectory, toe_off_time_s: float, *, aero=None,
              min_sign_hold_over_T: float = DEFAULT_MIN_HOLD_OVER_T) -> PerchResult:
    """Inverse dynamics, windows and summary of one perch trial.

    ``bird``: ground-kind model (its root is held at the perch); ``trajectory``: sampled
    kinematics (t, q, v, a, joint_names) covering the model's joints.  ``aero``: optional
    :class:`avianid.dynamics.aero.WingAeroParams`; the support then also balances the wings'
    blade-element forces (exact: RNEA is linear in external forces), and the joint
    torques those on the wings.  The CoM acceleration and T_B stay the kinematic ones; the
    windows (and the acceleration angle) use the support force.  ``toe_off_time_s`` [s]
    must lie in the trajectory's span (t[0], t[-1]].
    """
    missing = [a for a in ("t", "q", "v", "a", "joint_names") if not hasattr(trajectory, a)]
    if missing:
        raise InputError(f"must be sampled kinematics with t, q, v, a and joint_names (e.g. "
                         f"trial.sample(n=1000) or motion.sample(t)); a "
                         f"{type(trajectory).__name__} has no {missing[0]}", field="trajectory")
    T = finite(toe_off_time_s, "toe_off_time_s")
    t = np.asarray(trajectory.t, dtype=float)
    # the samples' grid may stop short of the file's end (a 1 ms grid on a 240 fps file):
    # a toe-off up to one sample step beyond the last sample is the file's end, not outside
    step = float(np.max(np.diff(t))) if t.size > 1 else 0.0
    if t.size and not t[0] < T <= t[-1] + step + 1e-9:
        raise InputError(f"toe-off at {T:g} s is outside the sampled kinematics' span ({t[0]:g} "
                         f"s, {t[-1]:g} s]; give a time within it", field="toe_off_time_s", value=T)
    reactions = support_reactions(bird, trajectory, toe_off_time_s=T)
    if aero is not None:
        from ..dynamics.aero import aero_generalised_forces

        d = aero_generalised_forces(bird, trajectory, aero)  # root (the support), then joints
        reactions = replace(reactions, force_world=reactions.force_world + d[:, :2],
                            moment_contact=reactions.moment_contact + d[:, 2],
                            joint_torques=reactions.joint_torques + d[:, 3:])
    windows = perch_windows(reactions)
    return PerchResult(bird=bird, trajectory=trajectory, reactions=reactions, windows=windows,
                       summary=summarise(reactions, windows,
                                         min_sign_hold_over_T=min_sign_hold_over_T))


# ---------------------------------------------------------------------------------------
# The job as every caller runs it (CLI, sweeps, notebooks)
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PerchOptions:
    """One perch job.

    kinematics: bundled trial name or kinematics file; None: the bundled dove trial.
    species: None (the default): the species the kinematics file's ``species`` metadata
        names; else a species name (bundled or in ``species_dirs``), a TOML path, or a
        :class:`avianid.model.morphology.Morphology`, which the file's species must match.
    species_dirs: more directories of species TOMLs (besides the bundled ones and
        ``AVIANID_SPECIES_PATH``'s).
    model: how the bird model is built (``wings`` None: by the data).
    cutoff_hz: smoothing cut-off for 'sampling: dense' kinematics [Hz].
    toe_off_time_s: toe-off time T [s]; None: the file's ``toe_off_time_s``.
    sample_step_s: time step of the inverse dynamics [s].
    aero: add the wings' blade-element aerodynamics (still air); needs wings.
    compare_without_wings: with wings, also run the wingless model (the wings' effect).
    interpolation: "cubic" or "quintic" for 'sampling: knots' files; None: the file's (cubic).
    force_plate: a force-plate record to compare (:mod:`avianid.jobs.force_plate`).
    force_plate_offset_s: its time offset [s]; None: estimated from F_y.
    """

    kinematics: str | Path | None = None
    species: str | Path | Morphology | None = None
    model: ModelOptions = ModelOptions()
    cutoff_hz: float | None = None
    toe_off_time_s: float | None = None
    sample_step_s: float = 1e-3
    aero: bool = False
    compare_without_wings: bool = True
    interpolation: str | None = None
    force_plate: str | Path | None = None
    force_plate_offset_s: float | None = None
    species_dirs: tuple[str | Path, ...] = ()

    def __post_init__(self) -> None:
        check_force_plate_options(self.interpolation, self.force_plate, self.force_plate_offset_s)
        in_range(self.sample_step_s, "--sample-step (sample_step_s)", 1e-6, 0.05, unit="s",
                 advice="the paper samples every 1e-3 s")
        if self.toe_off_time_s is not None:
            positive(self.toe_off_time_s, "--toe-off-time (toe_off_time_s)")
        if self.cutoff_hz is not None:
            positive(self.cutoff_hz, "--cutoff-hz (cutoff_hz)")
        object.__setattr__(self, "species_dirs", as_dirs(self.species_dirs))


@dataclass(frozen=True)
class PerchJob:
    """What one perch job gives: ``info`` (the JSON summary, ``run.json``), the result and,
    with wings, the wingless comparison."""

    options: PerchOptions
    info: dict
    result: PerchResult
    without_wings: PerchResult | None
    force_plate: ForcePlateComparison | None = None


def perch_job(options: PerchOptions = PerchOptions()) -> PerchJob:
    """Run one perch job: model, trial, inverse dynamics, windows, summary."""
    inputs = job_model("perch", options.kinematics, options.species, options.model,
                       cutoff_hz=options.cutoff_hz, species_dirs=options.species_dirs,
                       interpolation=options.interpolation)
    bird, trial, opts = inputs.bird, inputs.trial, inputs.model
    if options.aero and not opts.wings:
        raise InputError(f"aerodynamics needs the wings (and a trial with wing motion), but "
                         f"the model has none ({inputs.wings_reason}); drop the aero option",
                         source=str(trial.path), field="aero")
    T = options.toe_off_time_s if options.toe_off_time_s is not None else trial.toe_off_time_s
    if T is None:
        raise InputError("no toe-off time: add '# toe_off_time_s: ...' to the file's metadata "
                         "or pass --toe-off-time", source=str(trial.path), field="toe_off_time_s")
    check_foot_level("perch", trial.file, T)
    m = trial.motion
    if not m.t_start < T <= m.t_end + 1e-9:
        where = "toe_off_time_s"
        raise InputError(f"toe-off at {T:g} s is outside the kinematics' span "
                         f"({m.t_start:g} s, {m.t_end:g} s]; give a time within it",
                         source=None if options.toe_off_time_s is not None else str(trial.path),
                         field=where, value=T)
    if m.t_start > VALID_T_OVER_T * T:  # t/T = t / T: time zero is the take-off's start
        raise InputError(f"the kinematics start at {m.t_start:g} s, after t/T = {VALID_T_OVER_T} "
                         f"(t / T with T = {T:g} s): t/T takes the file's t = 0 as the start of "
                         "the take-off; shift the time column (and toe_off_time_s) so that the "
                         "take-off starts at 0 s", source=str(trial.path), field="time_s",
                         value=m.t_start)
    work_bound((m.t_end - m.t_start) / options.sample_step_s + 1, MAX_SAMPLES, "samples",
               "sample_step_s", f"use a coarser sample step (--sample-step, sample_step_s) or a "
               f"kinematics file spanning "
               f"less time (it spans {m.t_end - m.t_start:g} s)")
    traj = trial.sample(dt=options.sample_step_s)
    check_motion(bird, traj, str(trial.path))
    aero = None
    if options.aero:
        from ..dynamics.aero import WingAeroParams

        aero = WingAeroParams()
    result = run_perch(bird, traj, T, aero=aero)
    no_wings = None
    if opts.wings and options.compare_without_wings:
        bird_nw = job_bird(bird.morphology, replace(opts, wings=False))
        no_wings = run_perch(bird_nw, traj, T)
    s = dict(result.summary)
    info = {"job": "perch", "species": bird.morphology.name, "kinematics": str(trial.path),
            "reconstructed": trial.reconstructed, "wings": opts.wings,
            "wings_reason": inputs.wings_reason,
            "aero": aero is not None, "model_options": opts.to_dict(),
            "allow_implausible": bird.morphology.allow_implausible,
            # the kinematics file's perch_diameter_m; None: the replay draws its default
            "perch_diameter_m": trial.file.metadata.perch_diameter_m,
            "morphology": bird.morphology.to_dict(), **s}
    if no_wings is not None:
        sn = no_wings.summary
        info["without_wings"] = sn
        info["wing_effect_peak_vertical_force"] = (s["peak_vertical_force_over_weight"]
                                                   / sn["peak_vertical_force_over_weight"] - 1)
        info["wing_effect_peak_grip_torque"] = (s["peak_grip_torque_normalised"]
                                                / sn["peak_grip_torque_normalised"] - 1)
    info["interpolation"] = trial.interpolation
    info["warnings"] = quintic_warnings(trial)
    plate = None
    if options.force_plate is not None:
        plate = force_plate_comparison(options.force_plate, perch_loads(result.reactions, VALID_T_OVER_T),
                                       options.force_plate_offset_s)
        info["force_plate"] = plate.info
    return PerchJob(options=options, info=info, result=result, without_wings=no_wings,
                    force_plate=plate)
