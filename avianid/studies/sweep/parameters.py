"""The sweep's parameter table: every key a spec may set, its type, range, default and jobs.

Choice lists come from the library (integrators from :mod:`avianid.simulate`, actuation
modes from :mod:`avianid.dynamics.actuation`, foot models from :mod:`avianid.model.urdf`),
so a new choice there is sweepable without editing this table.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..._paths import KINEMATICS_DIR
from ...dynamics.actuation import ACTUATION_MODES
from ...dynamics.contact import DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M, FRICTION_LAWS
from ...errors import AvianidError, InputError, UnknownNameError
from ...kinematics.synthetic import SYNTHETIC
from ...model.urdf import FOOT_MODELS
from ...simulate import INTEGRATORS

JOB_NAMES = ("perch", "ground")

_KINDS = ("float", "int", "bool", "str", "stiffness", "species", "kinematics")


def kinematics_file(name: str) -> Path:
    """The file of a kinematics value: a .csv / .txt path, or a bundled trial's name."""
    return Path(name) if name.endswith((".csv", ".txt")) else KINEMATICS_DIR / f"{name}.csv"


def species_value(name: str) -> str:
    """The canonical value of a species name: a bundled species' file name, or the absolute
    path of the TOML the name means among the ``AVIANID_SPECIES_PATH`` directories (by any
    of its names, :func:`avianid.model.species_search.find_species`)."""
    from ..._paths import SPECIES_DIR
    from ...model.species_search import find_species

    path = Path(name) if name.endswith(".toml") else find_species(name, source="species")
    if path.parent.resolve() == Path(SPECIES_DIR).resolve():
        return path.stem
    return str(path.resolve())


def available_kinematics() -> list[str]:
    """Names of the bundled trials (stems of ``data/kinematics/*.csv``)."""
    return sorted(p.stem for p in KINEMATICS_DIR.glob("*.csv"))


def _existing_path(value: str, base_dir: Path | None, bad) -> str:
    """Absolute path of an existing file; relative paths are relative to the spec file."""
    p = Path(value).expanduser()
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    if not p.is_file():
        raise bad(f"file not found: {p}")
    return str(p.resolve())


@dataclass(frozen=True)
class Parameter:
    """One sweepable input.

    name: the spec key.
    kind: "float", "int", "bool", "str", or one of the resolved kinds "stiffness" (a
        preset name or a number [N/m]), "species" (bundled name or TOML path),
        "kinematics" (bundled trial name, file path or "synthetic").
    jobs: the jobs that accept it.
    doc: one line for ``--help`` and error messages.
    default: a value, or a dict job -> value.
    unit: unit of a number, for messages ("" if none).
    low, high: inclusive bounds of a number (None: unbounded).
    positive: a number must be strictly > 0.
    choices: allowed values of a "str".
    requires: "module:function" that applies a non-default value to the case's joint
        motion (the kinematic modulations), resolved by :func:`_resolve_hook`.
    """

    name: str
    kind: str
    jobs: tuple[str, ...]
    doc: str
    default: Any = None
    unit: str = ""
    low: float | None = None
    high: float | None = None
    positive: bool = False
    choices: tuple = ()
    requires: str | None = None

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise InputError(f"kind must be one of {', '.join(_KINDS)}", source="Parameter",
                             field="kind", value=self.kind)
        if not self.jobs or any(j not in JOB_NAMES for j in self.jobs):
            raise InputError(f"jobs must be a non-empty subset of {JOB_NAMES}",
                             source="Parameter", field="jobs", value=self.jobs)

    def default_for(self, job: str):
        return self.default.get(job) if isinstance(self.default, dict) else self.default

    def check(self, value, *, where: str, source: str | None, base_dir: Path | None):
        """The canonical (JSON-ready) form of ``value``; InputError naming this key if bad.

        value: the spec's value.
        where: the spec location, for the message ("[base]", "[grid] dt[1]").
        source: the spec file, for the message.
        base_dir: directory relative file paths are taken from (the spec's).
        """
        def bad(msg: str):
            return InputError(f"{msg} (in {where}); {self.name}: {self.doc}", source=source,
                              field=self.name, value=value)

        kind = self.kind
        if kind in ("float", "int"):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise bad(f"must be a number{', in ' + self.unit if self.unit else ''}, got "
                          f"{type(value).__name__} {value!r}")
            if kind == "int":
                if isinstance(value, float):
                    if not value.is_integer():
                        raise bad(f"must be an integer, got {value!r}")
                    value = int(value)
            else:
                value = float(value)
            if not math.isfinite(value):
                raise bad(f"must be finite, got {value!r}")
            if self.positive and not value > 0:
                raise bad(f"must be > 0, got {value!r}")
            if (self.low is not None and value < self.low) or (
                    self.high is not None and value > self.high):
                raise bad(f"must lie in [{self.low}, {self.high}], got {value!r}")
            return value
        if kind == "bool":
            if not isinstance(value, bool):
                raise bad(f"must be true or false, got {type(value).__name__} {value!r}")
            return value
        if kind == "stiffness":
            from ...dynamics.contact import contact_stiffness

            if isinstance(value, bool) or not isinstance(value, str | int | float):
                raise bad(f"must be a preset name or a number [N/m], got {value!r}")
            try:
                contact_stiffness(value)
            except AvianidError as err:
                raise bad(str(err)) from err
            return value.strip().lower() if isinstance(value, str) else float(value)
        if not isinstance(value, str) or not value.strip():
            raise bad(f"must be a non-empty string, got {type(value).__name__} {value!r}")
        value = value.strip()
        if kind == "str":
            if self.choices and value not in self.choices:
                raise bad(f"must be one of {', '.join(map(str, self.choices))}, got {value!r}")
            return value
        if kind == "species":
            if value.endswith(".toml"):
                return _existing_path(value, base_dir, bad)
            try:
                return species_value(value)
            except AvianidError as err:
                raise bad(str(err)) from err
        # kinematics
        if value == SYNTHETIC:
            return value
        if value.endswith((".csv", ".txt")):
            return _existing_path(value, base_dir, bad)
        bundled = available_kinematics()
        if value not in bundled:
            raise bad(f"unknown kinematics {value!r}; bundled: "
                      f"{', '.join(bundled) or '(none yet)'}, '{SYNTHETIC}', or a path to a "
                      ".csv file")
        return value


_BOTH = ("perch", "ground")
_PARAMETER_LIST = (
    Parameter("species", "species", _BOTH,
              "species name (bundled or in AVIANID_SPECIES_PATH) or path to a species TOML; "
              "default: the one the kinematics file's 'species' names (the synthetic "
              "kinematics: the job's bundled species)",
              default={"perch": "diamond_dove", "ground": "guinea_fowl"}),
    Parameter("kinematics", "kinematics", _BOTH,
              f"joint kinematics: a bundled trial name, a .csv path, or '{SYNTHETIC}' (a "
              "made-up smooth extension for tests and benchmarks, not a measured jump)",
              default={"perch": "diamond_dove_perch", "ground": "guinea_fowl_ground"}),
    Parameter("cutoff_hz", "float", _BOTH,
              "smoothing cut-off for 'sampling: dense' kinematics files", unit="Hz",
              positive=True),
    Parameter("toe_off_time_s", "float", ("perch",),
              "toe-off time T (default: the kinematics file's toe_off_time_s)", unit="s",
              positive=True),
    Parameter("n_samples", "int", ("perch",), "samples of the trial for inverse dynamics",
              default=201, low=8, high=1_000_000),
    Parameter("wings", "bool", _BOTH, "model the two three-segment wings (perch default: "
              "by the data, wings exactly when the kinematics have wing motion)",
              default={"perch": None, "ground": False}),
    Parameter("massive_legs", "bool", _BOTH,
              "leg segments carry the species' leg masses (else massless)", default=False),
    Parameter("slenderness", "float", _BOTH,
              "body spheroid length/width (default: the species value; 3 doubles the "
              "guinea fowl's inertia)", low=1.0, high=20.0),
    Parameter("cog_shift_m", "float", _BOTH,
              "body CoG moved along the body x axis, forward positive", default=0.0,
              unit="m", low=-1.0, high=1.0),
    Parameter("geometric_scale", "float", _BOTH,
              "isometric scale s: lengths x s, masses x s^3 (same joint kinematics)",
              default=1.0, positive=True, low=0.01, high=100.0),
    Parameter("allow_implausible", "bool", _BOTH,
              "accept a morphology (the scaled one included) outside the plausible bird "
              "ranges, as a species TOML's allow_implausible does", default=False),
    Parameter("mass_scale", "float", _BOTH,
              "extra mass factor k on every mass (geometry fixed); with geometric_scale s "
              "the masses are x k s^3", default=1.0, positive=True, low=1e-3, high=1e3),
    Parameter("tmt_rate_scale", "float", _BOTH,
              "kinematic modulation: TMT extension rate factor in the final phase "
              "(paper section 4.2)", default=1.0, positive=True, high=10.0,
              requires="avianid.studies.modulation:scale_tmt_rate"),
    Parameter("tmt_drop_scale", "float", _BOTH,
              "kinematic modulation: depth factor of the early TMT drop (paper section 4.2)",
              default=1.0, positive=True, high=10.0,
              requires="avianid.studies.modulation:deepen_tmt_drop"),
    Parameter("aerodynamics", "bool", _BOTH,
              "add the blade-element wing aerodynamic forces (avianid.dynamics.aero, default "
              "wing parameters) to the perch reactions or, as external forces, to the ground "
              "simulation; needs wings", default=False),
    Parameter("stiffness", "stiffness", ("ground",),
              "ground stiffness: 'soft' (2 kN/m), 'firm' (40 kN/m), 'hard' (80 kN/m) or a "
              "number", default="firm", unit="N/m"),
    Parameter("integrator", "str", ("ground",),
              "'rk4' (fixed step, the paper's) or 'adaptive' (Dormand-Prince with contact "
              "events; implicit Radau for a dynamic run: pd / elastic joints, articulated "
              "foot); default in a sweep: adaptive",
              choices=INTEGRATORS),
    Parameter("friction", "str", ("ground",),
              "toe friction law: 'paper' (the damper while below the surface, the paper's), "
              "'loaded' (only while the normal force is positive) or 'coulomb' (saturated at "
              "mu times the normal force)", default="paper", choices=tuple(FRICTION_LAWS)),
    Parameter("mu", "float", ("ground",), "friction coefficient of the 'coulomb' law",
              default=1.0, positive=True, high=100.0),
    Parameter("tangential_damping", "float", ("ground",),
              "the toes' friction damper c_t (the paper's 1000, used on its 1.42 kg guinea "
              "fowl)", default=DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M, unit="N s/m", low=0.0,
              high=1e7),
    Parameter("dt", "float", ("ground",), "RK4 step", default=1e-5, unit="s",
              positive=True, high=1e-2),
    Parameter("t_end_s", "float", ("ground",),
              "end of the simulated span (default: the end of the kinematics)", unit="s",
              positive=True),
    # joint actuation and the foot model (avianid.dynamics.actuation, avianid.model.urdf)
    Parameter("actuation", "str", ("ground",),
              "'kinematic' (joints follow the kinematics exactly, the paper's), 'pd' "
              "(PD tracking, full forward dynamics) or 'elastic' (series-elastic joints)",
              default="kinematic", choices=ACTUATION_MODES),
    Parameter("joint_stiffness", "float", ("ground",),
              "K_p (pd) or spring stiffness (elastic) of every leg joint; required for "
              "those modes", unit="N m/rad", positive=True),
    Parameter("joint_damping", "float", ("ground",),
              "K_d (pd) or damper (elastic) of every leg joint (default: from "
              "joint_damping_ratio)", unit="N m s/rad", low=0.0),
    Parameter("joint_damping_ratio", "float", ("ground",),
              "damping ratio on each joint's locked inertia when joint_damping is not set",
              default=1.0, low=0.0),
    Parameter("feedforward", "bool", ("ground",),
              "pd / elastic: add the fixed-foot inverse-dynamics torque (pre-tensioned "
              "springs)", default=False),
    Parameter("armature", "float", ("ground",),
              "rotor inertia of every free joint (default 1e-3 m r^2; regularises the "
              "massless segments)", unit="kg m^2", low=0.0),
    Parameter("foot", "str", ("ground",),
              "'rigid' (one segment, the paper's) or 'articulated' (hallux and "
              "interphalangeal joint on passive springs, contacts rear_toe, mid_toe, "
              "front_toe)", default="rigid", choices=FOOT_MODELS),
    Parameter("foot_stiffness", "float", ("ground",),
              "articulated foot: stiffness of its passive joints", default=4.0,
              unit="N m/rad", positive=True),
    Parameter("foot_damping", "float", ("ground",),
              "articulated foot: damping of its passive joints", default=0.02,
              unit="N m s/rad", low=0.0),
)

PARAMETERS: dict[str, Parameter] = {p.name: p for p in _PARAMETER_LIST}
"""Every sweepable parameter, by name.  A spec key not in here is an error."""


def job_parameters(job: str) -> tuple[Parameter, ...]:
    """The parameters ``job`` accepts, in table order.

    job: "perch" or "ground".
    """
    if job not in JOB_NAMES:
        raise UnknownNameError("sweep job", job, JOB_NAMES)
    return tuple(p for p in _PARAMETER_LIST if job in p.jobs)


def _resolve_hook(spec: str) -> Callable:
    """The callable named by ``spec``, "module:attribute" (a :attr:`Parameter.requires`)."""
    module, _, attr = spec.partition(":")
    return getattr(importlib.import_module(module), attr)
