"""What a job reads in: the bird model's options and the trial, loaded once for every caller.

The CLI, the sweeps, ``reproduce`` and notebooks describe a run with the same frozen options
objects (:class:`ModelOptions` here, :class:`avianid.jobs.perch.PerchOptions`,
:class:`avianid.jobs.ground.GroundOptions`), so each rule about a run is stated once, here
and in the job modules.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

from ..errors import InputError, UnknownNameError
from ..kinematics.trials import DEFAULT_SPECIES, DEFAULT_TRIALS, Trial, load_trial
from ..model.bird import BirdModel, load_bird
from ..model.morphology import Morphology
from ..model.urdf import FOOT_MODELS


@dataclass(frozen=True)
class ModelOptions:
    """How the bird model is built (see :func:`avianid.model.bird.load_bird`).

    wings: include the wings.
    massive_legs: leg segments carry mass (the paper's model: massless legs).
    slenderness: body spheroid length / width [-]; None: the species value.
    cog_shift_m: body CoG shifted forward along the body axis [m].
    foot: "rigid" (the paper's single segment) or "articulated".
    """

    wings: bool = True
    massive_legs: bool = False
    slenderness: float | None = None
    cog_shift_m: float = 0.0
    foot: str = "rigid"

    def __post_init__(self) -> None:
        if self.foot not in FOOT_MODELS:
            raise UnknownNameError("foot model", str(self.foot), FOOT_MODELS)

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
    return load_bird(species, "ground", **model.to_dict())


def job_trial(job: str, kinematics: str | Path | None, bird: BirdModel, *, wings: bool,
              cutoff_hz: float | None) -> Trial:
    """The job's trial: ``kinematics`` (bundled name or file; None: the job's bundled
    reconstruction) read with the model's joint limits."""
    return load_trial(kinematics or DEFAULT_TRIALS[job], wings=wings, limits=bird.joint_limits(),
                      cutoff_hz=cutoff_hz)


__all__ = ["DEFAULT_SPECIES", "DEFAULT_TRIALS", "ModelOptions", "job_bird", "job_trial"]
