"""What a job reads in: the bird model's options and the trial, loaded once for every caller.

The CLI, the sweeps, ``reproduce`` and notebooks describe a run with the same frozen options
objects (:class:`ModelOptions` here, :class:`avianid.jobs.perch.PerchOptions`,
:class:`avianid.jobs.ground.GroundOptions`), so each rule about a run is stated once, here
and in the job modules.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

from .._checks import finite, flag, in_range
from ..conventions import ALL_WING_JOINTS
from ..errors import InputError, UnknownNameError
from ..kinematics.csv_file import read_kinematics
from ..kinematics.trials import (
    DEFAULT_SPECIES,
    DEFAULT_TRIALS,
    NO_WING_MOTION,
    Trial,
    file_species,
    load_trial,
    trial_from_file,
    trial_path,
    wing_motion_of,
)
from ..model.bird import BirdModel, load_bird
from ..model.morphology import Morphology, load_species
from ..model.urdf import FOOT_MODELS, ModelVariant


@dataclass(frozen=True)
class ModelOptions(ModelVariant):
    """How the bird model is built: a :class:`avianid.model.urdf.ModelVariant` (wings,
    massive_legs, slenderness, cog_shift_m, foot) plus the job's own choices.

    wings: True (the wings; the trial must drive them), False (the wingless model), or None
        (the default): by the data, wings exactly when the kinematics file has wing motion
        (every wing column, or the x_wing_* metadata of the sinusoidal wing model).
    allow_implausible: accept a morphology outside the plausible bird ranges
        (:data:`avianid.model.morphology.PLAUSIBLE`); recorded in ``run.json``.
    """

    wings: bool | None = None
    allow_implausible: bool = False
    _UNDECIDED_WINGS = True

    def __post_init__(self) -> None:
        if self.foot not in FOOT_MODELS:
            raise UnknownNameError("foot model", str(self.foot), FOOT_MODELS)
        object.__setattr__(self, "allow_implausible",
                           flag(self.allow_implausible, "allow_implausible"))
        finite(self.cog_shift_m, "--cog-shift (cog_shift_m)")
        if not self.allow_implausible:
            in_range(self.cog_shift_m, "--cog-shift (cog_shift_m)", -0.5, 0.5, unit="m",
                     advice="a CoG shift is a fraction of the body length (or pass "
                     "--allow-implausible)")
            if self.slenderness is not None:
                in_range(self.slenderness, "--slenderness (slenderness)", 1.0, 10.0,
                         advice="a bird's body is 1 to 10 times as long as wide (or pass "
                         "--allow-implausible)")
        elif self.slenderness is not None:
            finite(self.slenderness, "--slenderness (slenderness)")
        super().__post_init__()

    @property
    def variant(self) -> ModelVariant:
        """The model variant these options build (``wings`` must be decided)."""
        if self.wings is None:
            raise InputError("the wings are decided by the data: resolve them first "
                             "(avianid.jobs.inputs.job_model)", field="wings")
        return ModelVariant(wings=self.wings, massive_legs=self.massive_legs,
                            slenderness=self.slenderness, cog_shift_m=self.cog_shift_m,
                            foot=self.foot)

    def to_dict(self) -> dict:
        """The ``model_options`` of a result's ``run.json``."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict, *, source: str = "model_options") -> ModelOptions:
        unknown = sorted(set(d) - set(cls.__dataclass_fields__))
        if unknown:
            raise InputError(f"unknown model option(s) {', '.join(unknown)}; known: "
                             f"{', '.join(cls.__dataclass_fields__)}", source=source,
                             field=unknown[0])
        return cls(**d)


def as_dirs(dirs) -> tuple:
    """``species_dirs`` as a tuple (one directory given alone counts as one)."""
    return (dirs,) if isinstance(dirs, str | Path) else tuple(dirs or ())


def job_bird(species: str | Path | Morphology, model: ModelOptions, *,
             species_dirs=None) -> BirdModel:
    """The ground-kind model of ``species`` (species name, TOML path or a Morphology) that
    every job runs on (the perch job holds its root at the perch); ``model.wings`` None
    counts as True here (:func:`job_model` decides it by the data).  ``species_dirs``: more
    directories to find a species name in (:mod:`avianid.model.species_search`)."""
    if model.wings is None:
        model = replace(model, wings=True)
    variant = model.variant
    if not isinstance(species, Morphology):
        species = load_species(species, allow_implausible=model.allow_implausible,
                               species_dirs=species_dirs)
    elif model.allow_implausible and not species.allow_implausible:
        species = replace(species, allow_implausible=True)
    return load_bird(species, "ground", wings=variant.wings, massive_legs=variant.massive_legs,
                     slenderness=variant.slenderness, cog_shift_m=variant.cog_shift_m,
                     foot=variant.foot)


def job_morphology(species: str | Path | Morphology | None, kinematics: str | Path, *,
                   allow_implausible: bool = False, species_dirs=()) -> Morphology:
    """The species a job runs: ``species`` (name among the bundled species and
    ``species_dirs``, TOML path, or a Morphology) checked against the kinematics file's
    ``species`` metadata, or (``species`` None) the species that metadata names.  Never a
    default: no match, a disagreement or an ambiguous name is an InputError naming the file."""
    from ..model.species_search import check_file_species, resolve_species_path

    path = trial_path(kinematics)
    said = file_species(path)
    if isinstance(species, Morphology):
        morph = species
    else:
        where = resolve_species_path(species, said, source=str(path), dirs=species_dirs)
        morph = load_species(where, allow_implausible=allow_implausible)
    check_file_species(said, morph, source=str(path), dirs=species_dirs)
    return morph


def job_wings(requested: bool | None, trial_file, source: str) -> tuple[bool, str]:
    """(wings, why): the wings a job models for a kinematics file (``requested`` as
    :class:`ModelOptions`'s ``wings``).  ``wings=True`` on a file without wing motion is an
    InputError naming the file and the missing wing columns."""
    where, missing = wing_motion_of(trial_file)
    has = {"columns": "the kinematics file gives every wing column",
           "metadata": "the kinematics file's x_wing_* metadata give the sinusoidal wing motion"}
    if requested is False:
        return False, "the wingless model asked for (--no-wings, wings=False)" + (
            f"; {has[where]}, unused" if where else "")
    if where is not None:
        return True, has[where] + ("" if requested is None else " (--wings, wings=True)")
    partial = len(missing) < len(ALL_WING_JOINTS)
    if requested:
        lack = (f"only some wing columns (missing {', '.join(missing)})" if partial else
                f"no wing columns (the wing model needs all {len(missing)}: "
                f"{', '.join(missing)}) and no x_wing_* metadata")
        raise InputError(f"the wings need wing motion, but the file has no wing motion the "
                         f"model can use: {lack}; run the "
                         "wingless model with --no-wings (wings=False in the API), or add the "
                         "wing columns or the x_wing_* metadata", source=source, field="wings",
                         value=True)
    lack = (f"only some wing columns (missing {', '.join(missing)})" if partial else
            NO_WING_MOTION)
    return False, f"by the data: the kinematics file has {lack}"


@dataclass(frozen=True)
class JobInputs:
    """What :func:`job_model` gives: the model, the trial, the model options with the
    wings decided, and why the wings are (not) modelled."""

    bird: BirdModel
    trial: Trial
    model: ModelOptions
    wings_reason: str


def job_model(job: str, kinematics: str | Path | None, species, model: ModelOptions, *,
              cutoff_hz: float | None, species_dirs=(), interpolation: str | None = None) -> JobInputs:
    """The job's species (:func:`job_morphology`), wings (:func:`job_wings`), model and trial
    (read with the model's joint limits)."""
    path = trial_path(kinematics or DEFAULT_TRIALS[job])
    morph = job_morphology(species, path, allow_implausible=model.allow_implausible,
                           species_dirs=species_dirs)
    first = replace(model, wings=model.wings is not False)
    bird = job_bird(morph, first)
    kf = read_kinematics(path, limits=bird.joint_limits())
    wings, why = job_wings(model.wings, kf, str(path))
    resolved = replace(model, wings=wings)
    if wings != first.wings:
        bird = job_bird(morph, resolved)
    trial = trial_from_file(path, kf, wings=wings, cutoff_hz=cutoff_hz, interpolation=interpolation)
    return JobInputs(bird=bird, trial=trial, model=resolved, wings_reason=why)


FOOT_LEVEL_TOLERANCE_DEG = 5.0
"""How far from the horizontal an absolute-convention file's ``foot`` column may be where
the model holds the foot level: the whole perch record, the start of a ground run."""


def check_foot_level(job: str, kf, toe_off_time_s: float | None = None) -> None:
    """InputError where an absolute-convention file's foot is tilted where the job's model
    holds it level (perch: every row up to the toe-off ``toe_off_time_s``, the foot welded
    to the perch; ground: the first row, the foot standing on the ground, whose pitch the
    simulation then finds): the joint angles come from differences of the segment angles,
    so the tilt would otherwise be dropped without a word (a tilted camera, an inclined
    perch or slope)."""
    import math

    import numpy as np

    phi = kf.root_pitch
    if phi is None:
        return
    deg = np.degrees(np.angle(np.exp(1j * np.asarray(phi))))  # any 2 pi branch -> (-180, 180]
    if job == "perch":
        rows = deg if toe_off_time_s is None else deg[np.asarray(kf.t) <= toe_off_time_s + 1e-12]
    else:
        rows = deg[:1]
    bad = np.flatnonzero(np.abs(rows) > FOOT_LEVEL_TOLERANCE_DEG)
    if bad.size == 0:
        return
    i = int(bad[0])
    held = ("holds the foot level on the perch until the toe-off" if job == "perch" else
            "starts with the foot level on the ground (the simulation then finds its pitch)")
    slope = "an inclined perch" if job == "perch" else "sloping ground"
    raise InputError(f"the foot is at {deg[i]:+.1f} deg to the horizontal at t = {kf.t[i]:g} s, "
                     f"beyond +-{FOOT_LEVEL_TOLERANCE_DEG:g} deg: the {job} model {held}; if the "
                     "camera was tilted, subtract the foot angle from every segment angle "
                     f"({slope} is not modelled)", source=kf.source, field="foot", row=i + 1,
                     value=math.radians(deg[i]))


def job_trial(job: str, kinematics: str | Path | None, bird: BirdModel, *, wings: bool,
              cutoff_hz: float | None, interpolation: str | None = None) -> Trial:
    """The job's trial: ``kinematics`` (bundled name or file; None: the job's bundled
    reconstruction) read with the model's joint limits; ``interpolation`` overrides the
    file's ("cubic" or "quintic", knots only)."""
    return load_trial(kinematics or DEFAULT_TRIALS[job], wings=wings, limits=bird.joint_limits(),
                      cutoff_hz=cutoff_hz, interpolation=interpolation)


__all__ = ["DEFAULT_SPECIES", "DEFAULT_TRIALS", "JobInputs", "ModelOptions", "job_bird",
           "check_foot_level", "job_model", "job_morphology", "job_trial", "job_wings"]


#: How far [m] a leg joint may dip below the support line before the motion is refused.
SUPPORT_TOLERANCE_M = 1e-3


def check_motion(bird: BirdModel, traj, source: str) -> None:
    """Refuse a sampled motion (``traj``: the trajectory at the job's own sampling) whose
    joints leave the model's ranges between the file's knots (a spline overshoot), or that
    puts the knee, hip or intertarsal joint, or the whole-body CoM, below the support (perch
    line or ground)."""
    import numpy as np

    from ..kinematics.angles import find_limit_violation

    # joints the motion drives (an articulated foot's passive joints start at 0)
    names = [n for n in bird.joint_names if n in traj.joint_names]
    q = np.asarray(traj.q)[:, [list(traj.joint_names).index(n) for n in names]]
    limits = bird.joint_limits()
    hit = find_limit_violation(q, names, {n: limits[n] for n in names})
    if hit is not None:
        j, i, count, lo, hi = hit
        name = names[j]
        raise InputError(
            f"the interpolated motion reaches {np.degrees(q[i, j]):.4g} deg at t = "
            f"{traj.t[i]:.6g} s ({count} samples outside [{np.degrees(lo):.4g}, "
            f"{np.degrees(hi):.4g}] deg), between the file's knots: the spline overshoots; "
            "add knots there or use 'sampling: dense' with --cutoff-hz", source=source,
            field=name, value=float(q[i, j]))
    model = bird.model
    legs = [(n, model.getJointId(n)) for n in ("ankle", "knee", "hip") if model.existJointName(n)]
    for i, data, ground in _support_walk(bird, names, q, max(1, len(q) // 2000)):
        for n, jid in legs:
            y = float(data.oMi[jid].translation[1])
            if y < ground - SUPPORT_TOLERANCE_M:
                raise InputError(
                    f"the {n} goes {1e3 * (ground - y):.1f} mm below the support at t = "
                    f"{traj.t[i]:.6g} s: the leg would pass through the perch or ground; check "
                    "the file's angle signs and convention", source=source, field=n,
                    value=float(traj.t[i]))
        _check_com_height(bird, model, data, ground, float(traj.t[i]), source)


SUPPORT_FRAMES = ("perch_contact", "rear_toe", "front_toe")
"""The frames :func:`check_motion` takes as the support (the lowest of those the model has)."""


def _support_walk(bird: BirdModel, names, q, step: int):
    """(i, data, support height [m]) at every ``step``-th row i of the joint angles ``q``
    (columns ``names``): data hold the joint placements of forwardKinematics there (the
    configurations as bird.configuration builds them, all at once; only the joint and
    support-frame placements are computed: the same arithmetic as a full
    framesForwardKinematics, a fraction of the cost in a sweep's per-case budget)."""
    import numpy as np
    import pinocchio as pin

    model, data = bird.model, bird.model.createData()
    configurations = np.zeros((len(q), model.nq))
    configurations[:, [bird.joint_q_index(n) for n in names]] = q
    support = [bird.frames[n] for n in SUPPORT_FRAMES if n in bird.frames]
    for i in range(0, len(q), step):
        pin.forwardKinematics(model, data, configurations[i])
        yield i, data, min(float(pin.updateFramePlacement(model, data, f).translation[1])
                           for f in support)


def _check_com_height(bird, model, data, ground: float, t: float, source: str) -> None:
    """InputError where the whole-body CoM of the placements in ``data`` lies below the
    support height ``ground`` [m] (by more than the tolerance) at time t [s]."""
    import pinocchio as pin

    com_y = float(pin.centerOfMass(model, data, pin.KinematicLevel.POSITION, False)[1])
    if com_y < ground - SUPPORT_TOLERANCE_M:
        morph = bird.morphology
        species = f" ({morph.path or morph.name})" if morph is not None else ""
        raise InputError(
            f"the whole-body centre of mass goes {1e3 * (ground - com_y):.1f} mm below the "
            f"support at t = {t:.6g} s: the body would be in the perch or ground, and no "
            "stability window exists; check the species' body.cog_from_hip_y (and its other "
            f"positions){species} and the file's angle signs", source=source,
            field="centre of mass", value=t)


def check_com_above_support(bird: BirdModel, traj, source: str) -> None:
    """The CoM part of :func:`check_motion` alone, at every sample of ``traj`` (it reads the
    model's inertias, which a remembered geometry check does not)."""
    import numpy as np

    names = [n for n in bird.joint_names if n in traj.joint_names]
    q = np.asarray(traj.q)[:, [list(traj.joint_names).index(n) for n in names]]
    for i, data, ground in _support_walk(bird, names, q, 1):
        _check_com_height(bird, bird.model, data, ground, float(traj.t[i]), source)
