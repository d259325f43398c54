"""Bundled trials and user kinematics files -> the motion a job runs on.

A trial is a kinematics file (``avianid.kinematics.csv_file`` format) plus what the jobs need from its
metadata: the toe-off time T and, optionally, wing-kinematics parameters stored as
``x_wing_<field>`` keys (the fields of :class:`avianid.kinematics.wing.WingKinematicsParams`), which
become the sinusoidal wing model stacked onto the leg motion.  Wing columns in the file
itself are used as they are.

The bundled trials in ``data/kinematics/`` are RECONSTRUCTIONS from the published
descriptions (their metadata say so and list the targets); users bring measured data.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import path_exists
from .._paths import KINEMATICS_DIR
from ..conventions import ALL_WING_JOINTS, LEG_JOINTS
from ..errors import InputError, UnknownNameError
from .csv_file import KinematicsFile, read_kinematics
from .trajectory import JointMotion

DEFAULT_TRIALS = {"perch": "diamond_dove_perch", "ground": "guinea_fowl_ground"}
"""The bundled trial each job runs when no file is given."""

DEFAULT_SPECIES = {"perch": "diamond_dove", "ground": "guinea_fowl"}
"""The species the bundled trials name (their ``species`` metadata picks them; the jobs
never fall back to these)."""

NO_WING_MOTION = "no wing columns and no x_wing_* metadata"


def file_species(name_or_path: str | Path) -> str | None:
    """The ``species`` metadata of a kinematics file (None when it has none), read from its
    metadata block only: the species picks the model before the file is read in full."""
    from ._tables import _read_lines, _read_metadata

    source, lines = _read_lines(trial_path(name_or_path))
    raw, _ = _read_metadata(lines, source)
    value = raw.get("species")
    return None if value is None else str(value[0]).strip()


def wing_motion_of(kf: KinematicsFile) -> tuple[str | None, tuple[str, ...]]:
    """(where a file's wing motion comes from, the wing columns it lacks): "columns" (every
    wing joint a column), "metadata" (the x_wing_* sinusoidal model) or None, and the
    wing joints missing from its columns."""
    present = [c for c in ALL_WING_JOINTS if c in kf.columns]
    missing = tuple(c for c in ALL_WING_JOINTS if c not in kf.columns)
    if present and not missing:
        return "columns", missing
    if not present and any(k.startswith("x_wing_") for k in kf.metadata.extras):
        return "metadata", missing
    return None, missing


def bundled_trials() -> list[str]:
    return sorted(p.stem for p in KINEMATICS_DIR.glob("*.csv"))


def trial_path(name_or_path: str | Path) -> Path:
    """A bundled trial name, or a path to a kinematics file."""
    p = Path(name_or_path)
    if p.suffix.lower() in (".csv", ".mot") or "/" in str(name_or_path) or path_exists(p):
        return p  # the reader names what is wrong with it (missing, a directory, ...)
    cand = KINEMATICS_DIR / f"{name_or_path}.csv"
    if not path_exists(cand):
        raise UnknownNameError("trial", str(name_or_path), bundled_trials())
    return cand


@dataclass(frozen=True)
class Trial:
    """A kinematics file ready for a job.

    ``motion``: leg (+ wing) joint motion; ``has_wings``: whether it drives the wing
    joints; ``toe_off_time_s``: T from the metadata (None if absent).
    """

    path: Path
    file: KinematicsFile
    motion: JointMotion
    has_wings: bool
    toe_off_time_s: float | None
    interpolation: str = "cubic"
    """How the leg motion was made: "cubic" or "quintic" (knots) or "smoothing" (dense)."""

    @property
    def reconstructed(self) -> bool:
        return self.file.metadata.provenance == "reconstructed"

    @property
    def name(self) -> str:
        return self.path.stem

    def sample(self, n: int | None = None, dt: float | None = None):
        """The motion sampled on a uniform grid over its span (n samples or step dt)."""
        m = self.motion
        if dt is not None:
            t = np.arange(m.t_start, m.t_end + 0.5 * dt, dt)
            t[-1] = min(t[-1], m.t_end)
        else:
            t = np.linspace(m.t_start, m.t_end, n or 1001)
        return m.sample(t)


def _wing_params(extras: dict[str, str], source: str):
    if not any(key.startswith("x_wing_") for key in extras):
        return None
    from .wing import WingKinematicsParams

    fields = {f.name for f in dataclasses.fields(WingKinematicsParams)}
    kw = {}
    for key, text in extras.items():
        if not key.startswith("x_wing_"):
            continue
        name = key[len("x_wing_"):]
        if name not in fields:
            raise InputError(f"unknown wing parameter; valid: {', '.join(sorted(fields))}",
                             source=source, field=key)
        try:
            kw[name] = float(text)
        except ValueError as err:
            raise InputError(f"must be a number, got {text!r}", source=source,
                             field=key) from err
    if not kw:
        return None
    required = [f.name for f in dataclasses.fields(WingKinematicsParams)
                if f.default is dataclasses.MISSING]
    missing = [n for n in required if n not in kw]
    if missing:
        raise InputError(f"wing metadata is incomplete: add '# x_wing_{missing[0]}: ...' "
                         f"(the wing model needs {', '.join('x_wing_' + n for n in required)})",
                         source=source, field=f"x_wing_{missing[0]}")
    try:
        return WingKinematicsParams(**kw)
    except InputError as err:
        raise InputError(err.message, source=source,
                         field=f"x_wing_{err.field}", value=err.value) from err


def load_trial(name_or_path: str | Path, *, wings: bool = True, limits=None,
               cutoff_hz: float | None = None, interpolation: str | None = None) -> Trial:
    """Read a trial; ``wings=False`` drops any wing motion (for wingless models);
    ``interpolation`` ("cubic" or "quintic") overrides the file's for ``sampling: knots``."""
    path = trial_path(name_or_path)
    return trial_from_file(path, read_kinematics(path, limits=limits), wings=wings,
                           cutoff_hz=cutoff_hz, interpolation=interpolation)


def trial_from_file(path: Path, kf: KinematicsFile, *, wings: bool = True,
                    cutoff_hz: float | None = None, interpolation: str | None = None) -> Trial:
    """The trial of an already read kinematics file ``kf`` (see :func:`load_trial`)."""
    motion = kf.motion(cutoff_hz=cutoff_hz, interpolation=interpolation)
    has_wing_columns = any(c in ALL_WING_JOINTS for c in kf.columns)
    params = _wing_params(kf.metadata.extras, str(path))
    has_wings = has_wing_columns or params is not None
    if wings and params is not None and not has_wing_columns:
        from .wing import wing_motion

        wm = wing_motion(params, motion.t_end, t_begin=motion.t_start)
        motion = JointMotion.stack([motion, wm])
    elif not wings and has_wing_columns:
        motion = _select(motion, LEG_JOINTS)
    return Trial(path=path, file=kf, motion=motion, has_wings=has_wings and wings,
                 toe_off_time_s=kf.metadata.toe_off_time_s,
                 interpolation=kf.interpolation_used(interpolation))


def _select(motion: JointMotion, names) -> JointMotion:
    """The same motion restricted to ``names`` (evaluated through the full motion)."""
    idx = [motion.joint_names.index(n) for n in names]

    def f(t):
        q, v, a = motion.evaluate(t)
        return q[:, idx], v[:, idx], a[:, idx]

    return JointMotion.analytic(f, tuple(names), motion.t_start, motion.t_end)
