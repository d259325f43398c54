"""What a job reads in: the bird model's options and the trial, loaded once for every caller.

The CLI, the sweeps, ``reproduce`` and notebooks describe a run with the same frozen options
objects (:class:`ModelOptions` here, :class:`avianid.jobs.perch.PerchOptions`,
:class:`avianid.jobs.ground.GroundOptions`), so each rule about a run is stated once, here
and in the job modules.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

from .._checks import finite, in_range
from ..errors import InputError, UnknownNameError
from ..kinematics.trials import DEFAULT_SPECIES, DEFAULT_TRIALS, Trial, load_trial
from ..model.bird import BirdModel, load_bird
from ..model.morphology import Morphology, load_species
from ..model.urdf import FOOT_MODELS


@dataclass(frozen=True)
class ModelOptions:
    """How the bird model is built (see :func:`avianid.model.bird.load_bird`).

    wings: include the wings.
    massive_legs: leg segments carry mass (the paper's model: massless legs).
    slenderness: body spheroid length / width [-]; None: the species value.
    cog_shift_m: body CoG shifted forward along the body axis [m].
    foot: "rigid" (the paper's single segment) or "articulated".
    allow_implausible: accept a morphology outside the plausible bird ranges
        (:data:`avianid.model.morphology.PLAUSIBLE`); recorded in ``run.json``.
    """

    wings: bool = True
    massive_legs: bool = False
    slenderness: float | None = None
    cog_shift_m: float = 0.0
    foot: str = "rigid"
    allow_implausible: bool = False

    def __post_init__(self) -> None:
        if self.foot not in FOOT_MODELS:
            raise UnknownNameError("foot model", str(self.foot), FOOT_MODELS)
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


def job_bird(species: str | Path | Morphology, model: ModelOptions) -> BirdModel:
    """The ground-kind model of ``species`` (bundled name, TOML path or a Morphology) that
    every job runs on (the perch job holds its root at the perch)."""
    options = model.to_dict()
    allow = options.pop("allow_implausible")
    if not isinstance(species, Morphology):
        species = load_species(species, allow_implausible=allow)
    elif allow and not species.allow_implausible:
        species = replace(species, allow_implausible=True)
    return load_bird(species, "ground", **options)


def job_trial(job: str, kinematics: str | Path | None, bird: BirdModel, *, wings: bool,
              cutoff_hz: float | None) -> Trial:
    """The job's trial: ``kinematics`` (bundled name or file; None: the job's bundled
    reconstruction) read with the model's joint limits."""
    return load_trial(kinematics or DEFAULT_TRIALS[job], wings=wings, limits=bird.joint_limits(),
                      cutoff_hz=cutoff_hz)


__all__ = ["DEFAULT_SPECIES", "DEFAULT_TRIALS", "ModelOptions", "job_bird", "job_trial"]


#: How far [m] a leg joint may dip below the support line before the motion is refused.
SUPPORT_TOLERANCE_M = 1e-3


def check_motion(bird: BirdModel, traj, source: str) -> None:
    """Refuse a sampled motion (``traj``: the trajectory at the job's own sampling) whose
    joints leave the model's ranges between the file's knots (a spline overshoot), or that
    puts the knee, hip or intertarsal joint below the support (perch line or ground)."""
    import numpy as np
    import pinocchio as pin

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
    model, data = bird.model, bird.model.createData()
    legs = [n for n in ("ankle", "knee", "hip") if model.existJointName(n)]
    step = max(1, len(q) // 2000)
    # the configurations as bird.configuration builds them, all at once; only the joint and
    # support-frame placements read below are computed (the same arithmetic as a full
    # framesForwardKinematics, a fraction of the cost in a sweep's per-case budget)
    configurations = np.zeros((len(q), model.nq))
    configurations[:, [bird.joint_q_index(n) for n in names]] = q
    leg_ids = [(n, model.getJointId(n)) for n in legs]
    support = [bird.frames[n] for n in ("perch_contact", "rear_toe", "front_toe") if n in bird.frames]
    for i in range(0, len(q), step):
        pin.forwardKinematics(model, data, configurations[i])
        ground = min(float(pin.updateFramePlacement(model, data, f).translation[1]) for f in support)
        for n, jid in leg_ids:
            y = float(data.oMi[jid].translation[1])
            if y < ground - SUPPORT_TOLERANCE_M:
                raise InputError(
                    f"the {n} goes {1e3 * (ground - y):.1f} mm below the support at t = "
                    f"{traj.t[i]:.6g} s: the leg would pass through the perch or ground; check "
                    "the file's angle signs and convention", source=source, field=n,
                    value=float(traj.t[i]))
