"""Parameter sweeps: a grid or list of cases over the perch or ground job, run locally or on Dask.

A sweep spec is a TOML file::

    job = "ground"              # or "perch"
    species = "guinea_fowl"     # shorthand for base.species
    description = "free text"   # optional

    [base]                      # fixed parameters of every case
    stiffness = "firm"

    [grid]                      # Cartesian product, first key slowest
    dt = [1e-5, 5e-6]

    [[case]]                    # and/or an explicit list; each may carry a text label
    label = "heavy"
    mass_scale = 8.0

With both ``[[case]]`` and ``[grid]`` every listed case is combined with every grid point.
Every key is checked against :data:`PARAMETERS` (type, range, which jobs accept it) before
any case runs; an error names the key (``InputError.field``) and the spec file.

Each case has a deterministic id: a hash of the job name, the canonical JSON of all its
parameters (the job's defaults filled in) and the SHA-256 of the species and kinematics
files they name, so the id does not depend on how the spec is written, on the order of
cases, or on the machine, and an edited input file gives new cases.  Its result is written atomically
(temporary file, then ``os.replace``) to ``OUT/cases/<id>.json``: parameters, status
(``"ok"`` or ``"error"``), outputs or the error with its traceback, and the wall time.
Only the process that drives the sweep writes files; workers return records.  So a sweep
that is killed loses at most the cases in flight, and re-running it skips every case that
already has a file.  Cases that failed are skipped too (an error is a deterministic function
of the parameters and the code) unless ``retry_failed`` is set.  Changing the code does not
change the ids: use a fresh output directory after changing the toolkit.

``OUT/table.csv`` and ``OUT/table.json`` are rebuilt from the case files at the end, one row
per case in spec order: inputs, status and the job's summary outputs (no timings), so they
are byte-identical whatever the execution order or backend.  ``OUT/spec.json`` is the
resolved spec (case order, ids, parameters).

Back ends: ``workers=0`` runs the cases in this process; ``workers=N`` uses a pool of N
spawned processes (Pinocchio objects are not picklable, so every worker builds its models
from the plain parameter dict); ``scheduler=ADDRESS`` submits the same function to an
existing Dask distributed cluster (the workers need avianid installed; they do not need to
share the file system, since the client writes the files).  One sweep at a time may write to
an output directory (an advisory lock, released by the OS even if the process is killed).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import importlib
import io
import json
import math
import numbers
import os
import platform
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any

from ..errors import AvianidError, InputError, UnknownNameError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from .._paths import KINEMATICS_DIR, SWEEPS_DIR

CASE_FORMAT = "avianid-sweep-case/1"
JOB_NAMES = ("perch", "ground")
SYNTHETIC = "synthetic"
"""Kinematics name of the built-in synthetic perch trial (see :func:`synthetic_motion`)."""

# ---------------------------------------------------------------------------------------
# The parameter table
# ---------------------------------------------------------------------------------------

_KINDS = ("float", "int", "bool", "str", "stiffness", "species", "kinematics")


@dataclass(frozen=True)
class Parameter:
    """One sweepable input.

    ``kind``: "float", "int", "bool", "str", or one of the resolved kinds "stiffness" (a
    preset name or a number [N/m]), "species" (bundled name or TOML path), "kinematics"
    (bundled trial name, file path or "synthetic").  ``default``: a value, or a dict
    job -> value.  ``low``/``high``: inclusive bounds for numbers (None: unbounded);
    ``positive``: strictly > 0.  ``choices``: allowed values of a "str".  ``requires``:
    "module:attribute" that must exist for a non-default value to be usable (a declared
    parameter whose implementation lives elsewhere).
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
        """The canonical (JSON-ready) form of ``value``; InputError naming this key if bad."""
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
            from ..dynamics.contact import contact_stiffness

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
            from ..model.morphology import available_species

            if value.endswith(".toml"):
                return _existing_path(value, base_dir, bad)
            if value not in available_species():
                raise bad(f"unknown species {value!r}; bundled: "
                          f"{', '.join(available_species())}, or give a path to a .toml")
            return value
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


def _existing_path(value: str, base_dir: Path | None, bad) -> str:
    """Absolute path of an existing file; relative paths are relative to the spec file."""
    p = Path(value).expanduser()
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    if not p.is_file():
        raise bad(f"file not found: {p}")
    return str(p.resolve())


def available_kinematics() -> list[str]:
    """Names of the bundled trials (stems of ``data/kinematics/*.csv``)."""
    return sorted(p.stem for p in KINEMATICS_DIR.glob("*.csv"))


_BOTH = ("perch", "ground")
_PARAMETER_LIST = (
    Parameter("species", "species", _BOTH,
              "bundled species name or path to a species TOML",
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
    Parameter("wings", "bool", _BOTH, "model the two three-segment wings",
              default={"perch": True, "ground": False}),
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
              "add the blade-element wing aerodynamic forces (avianid.dynamics.aero, default wing "
              "parameters) to the perch reactions or, as external forces, to the ground "
              "simulation; needs wings", default=False),
    Parameter("stiffness", "stiffness", ("ground",),
              "ground stiffness: 'soft' (2 kN/m), 'firm' (40 kN/m), 'hard' (80 kN/m) or a "
              "number", default="firm", unit="N/m"),
    Parameter("integrator", "str", ("ground",),
              "'rk4' (fixed step, the paper's) or 'adaptive' (Dormand-Prince with contact "
              "events)", default="rk4", choices=("rk4", "adaptive")),
    Parameter("dt", "float", ("ground",), "RK4 step", default=1e-5, unit="s",
              positive=True, high=1e-2),
    Parameter("t_end_s", "float", ("ground",),
              "end of the simulated span (default: the end of the kinematics)", unit="s",
              positive=True),
    # joint actuation and the foot model (GitHub issue 8; avianid.dynamics.actuation)
    Parameter("actuation", "str", ("ground",),
              "'kinematic' (joints follow the kinematics exactly, the paper's), 'pd' "
              "(PD tracking, full forward dynamics) or 'elastic' (series-elastic joints)",
              default="kinematic", choices=("kinematic", "pd", "elastic")),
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
              "front_toe)", default="rigid", choices=("rigid", "articulated")),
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
    """The parameters ``job`` accepts, in table order."""
    if job not in JOB_NAMES:
        raise UnknownNameError("sweep job", job, JOB_NAMES)
    return tuple(p for p in _PARAMETER_LIST if job in p.jobs)


def parameters_text() -> str:
    """The parameter table as text (for ``--help``): name, jobs, default, unit, doc."""
    lines = ["sweep parameters (keys of [base], [grid] and [[case]]):"]
    for p in _PARAMETER_LIST:
        default = (", ".join(f"{j}: {v!r}" for j, v in p.default.items())
                   if isinstance(p.default, dict) else repr(p.default))
        unit = f" [{p.unit}]" if p.unit else ""
        lines.append(f"  {p.name}{unit} ({'/'.join(p.jobs)}; default {default}): {p.doc}")
    return "\n".join(lines)


def _resolve_hook(spec: str) -> Callable | None:
    """The callable named by "module:attribute", or None if it does not exist (yet)."""
    module, _, attr = spec.partition(":")
    try:
        return getattr(importlib.import_module(module), attr, None)
    except ImportError:
        return None


# ---------------------------------------------------------------------------------------
# Specs
# ---------------------------------------------------------------------------------------

_TOP_KEYS = ("job", "species", "description", "base", "grid", "case")


def canonical_json(obj) -> str:
    """Deterministic JSON (sorted keys, no spaces, shortest round-trip floats)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def case_id(job: str, params: Mapping[str, Any],
            input_files: Mapping[str, str] | None = None) -> str:
    """Deterministic id of a case: 16 hex digits of SHA-256 over the job, the parameters and
    the SHA-256 of the input files they name (``input_files``: parameter -> digest), so
    editing a species or kinematics file gives new ids instead of stale results."""
    text = canonical_json({"job": job, "params": dict(params),
                           "input_files": dict(input_files or {})})
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _input_file(kind: str, value: str) -> Path | None:
    """The file a species or kinematics value names (None for the synthetic trial)."""
    from ..model.morphology import SPECIES_DIR

    if kind == "species":
        return Path(value) if value.endswith(".toml") else SPECIES_DIR / f"{value}.toml"
    return None if value == SYNTHETIC else _kinematics_file(value)


def _check_wing_columns(cases, source: str) -> None:
    """A model with wings needs wing kinematics (wing columns, or the x_wing_* parameters
    of the sinusoidal wing model): check each kinematics file once, now."""
    from ..kinematics.trials import load_trial

    for name in sorted({c.params["kinematics"] for c in cases if c.params["wings"]}):
        if name == SYNTHETIC:
            continue
        if not load_trial(_kinematics_file(name), wings=True).has_wings:
            raise InputError(f"the kinematics {name!r} have no wing motion (no wing columns, "
                             "no x_wing_* parameters), so the model cannot have wings; set "
                             "wings = false", source=source, field="wings", value=True)


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@dataclass(frozen=True)
class SweepCase:
    """One case: ``index`` (0-based position in the spec), ``params`` (every parameter of
    the job, defaults filled in, JSON types), ``case_id`` (see :func:`case_id`), ``label``
    (free text, not part of the id)."""

    index: int
    params: dict
    case_id: str
    label: str = ""
    input_files: dict = field(default_factory=dict)
    """SHA-256 of the species / kinematics files the parameters name, by parameter."""


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the job, its cases in spec order and which parameters vary."""

    job: str
    cases: tuple[SweepCase, ...]
    swept: tuple[str, ...]
    source: str
    description: str = ""

    def __post_init__(self):
        if self.job not in JOB_NAMES:
            raise UnknownNameError("sweep job", self.job, JOB_NAMES)
        if not self.cases:
            raise InputError("the sweep has no cases", source=self.source, field="grid")
        ids = [c.case_id for c in self.cases]
        if len(set(ids)) != len(ids):
            raise InputError("duplicate case ids", source=self.source, field="case")


def _find_spec_file(path_or_name: str | Path) -> Path:
    p = Path(path_or_name)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise InputError("sweep spec not found", source=str(p))
        return p
    bundled = SWEEPS_DIR / f"{path_or_name}.toml"
    if not bundled.is_file():
        raise UnknownNameError("bundled sweep spec", str(path_or_name), bundled_specs())
    return bundled


def bundled_specs() -> list[str]:
    """Names of the bundled sweep specs (stems of ``data/sweeps/*.toml``)."""
    return sorted(p.stem for p in SWEEPS_DIR.glob("*.toml"))


def load_spec(path_or_name: str | Path) -> SweepSpec:
    """Read and validate a sweep spec: a TOML path or a bundled spec name."""
    path = _find_spec_file(path_or_name)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"not valid TOML: {err}", source=str(path)) from err
    return spec_from_dict(doc, source=str(path), base_dir=path.parent)


def spec_from_dict(doc: Mapping[str, Any], *, source: str = "<spec>",
                   base_dir: Path | None = None) -> SweepSpec:
    """Validate a parsed spec (the TOML document as a dict) into a :class:`SweepSpec`.

    Relative file paths in it are taken relative to ``base_dir``.  Every key is checked
    before anything runs; errors are :class:`InputError` with ``field`` = the key.
    """
    for key in doc:
        if key not in _TOP_KEYS:
            raise InputError(f"unknown top-level key; valid: {', '.join(_TOP_KEYS)}",
                             source=source, field=key)
    job = doc.get("job")
    if not isinstance(job, str):
        raise InputError(f"required: job = one of {', '.join(JOB_NAMES)}", source=source,
                         field="job", value=job)
    if job not in JOB_NAMES:
        raise InputError(f"unknown job {job!r}; valid: {', '.join(JOB_NAMES)}",
                         source=source, field="job", value=job)
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise InputError("must be a string", source=source, field="description")
    accepted = {p.name: p for p in job_parameters(job)}

    def table(key: str) -> dict:
        value = doc.get(key, {})
        if not isinstance(value, dict):
            raise InputError(f"must be a table [{key}]", source=source, field=key)
        return dict(value)

    def check(name: str, value, where: str):
        p = PARAMETERS.get(name)
        if p is None:
            raise InputError(f"unknown parameter (in {where}); parameters of the {job} job: "
                             f"{', '.join(accepted)}", source=source, field=name, value=value)
        if name not in accepted:
            raise InputError(f"parameter not accepted by the {job} job (in {where}); it "
                             f"applies to: {', '.join(p.jobs)}", source=source, field=name,
                             value=value)
        return p.check(value, where=where, source=source, base_dir=base_dir)

    base = table("base")
    if "species" in doc:
        if "species" in base:
            raise InputError("given both at the top level and in [base]", source=source,
                             field="species")
        base["species"] = doc["species"]
    base = {k: check(k, v, "[base]") for k, v in base.items()}

    grid_doc = table("grid")
    if "grid" in doc and not grid_doc:
        raise InputError("[grid] is empty: give each swept parameter a list of values",
                         source=source, field="grid")
    grid: dict[str, list] = {}
    for key, values in grid_doc.items():
        if key in base:
            raise InputError("given in both [base] and [grid]", source=source, field=key)
        if not isinstance(values, list):
            raise InputError(f"a [grid] entry must be a list of values, got {values!r}; put "
                             "fixed values in [base]", source=source, field=key, value=values)
        if not values:
            raise InputError("empty list in [grid]: give at least one value", source=source,
                             field=key, value=values)
        grid[key] = [check(key, v, f"[grid] {key}[{i}]") for i, v in enumerate(values)]

    raw_cases = doc.get("case", [])
    if not isinstance(raw_cases, list) or not all(isinstance(c, dict) for c in raw_cases):
        raise InputError("must be an array of tables [[case]]", source=source, field="case")
    if "case" in doc and not raw_cases:
        raise InputError("[[case]] list is empty", source=source, field="case")
    listed: list[tuple[dict, str]] = []
    for i, raw in enumerate(raw_cases, start=1):
        label = raw.get("label", "")
        if not isinstance(label, str):
            raise InputError(f"must be a string (in [[case]] {i})", source=source,
                             field="label", value=label)
        entries = {}
        for key, value in raw.items():
            if key == "label":
                continue
            if key in grid:
                raise InputError(f"given in both [[case]] {i} and [grid]", source=source,
                                 field=key)
            entries[key] = check(key, value, f"[[case]] {i}")
        listed.append((entries, label))
    if not grid and not listed:
        raise InputError("the spec defines no cases: add a [grid] of values or [[case]] "
                         "tables", source=source, field="grid")
    listed = listed or [({}, "")]

    # Parameters implemented elsewhere: a non-default value needs its implementation now,
    # not after half the sweep has run.
    used: dict[str, set] = {}
    for values in [base, *(e for e, _ in listed)]:
        for k, v in values.items():
            used.setdefault(k, set()).add(canonical_json(v))
    for k, vs in grid.items():
        used.setdefault(k, set()).update(canonical_json(v) for v in vs)
    for name, values in used.items():
        p = accepted[name]
        if p.requires and values != {canonical_json(p.default_for(job))} \
                and _resolve_hook(p.requires) is None:
            raise InputError(f"is declared but not implemented in this version (needs "
                             f"{p.requires.replace(':', '.')}); use the default "
                             f"{p.default_for(job)!r}", source=source, field=name)
    if job == "ground" and _ground_api() is None:
        raise InputError("the ground job needs avianid.simulate.engine, which this version does not "
                         "provide yet", source=source, field="job", value=job)

    defaults = {p.name: p.default_for(job) for p in accepted.values()}
    points = [{**defaults, **base, **entries, **dict(zip(grid, point, strict=True))}
              for entries, _ in listed for point in product(*grid.values())]
    labels = [label for _, label in listed for _ in product(*grid.values())]
    # Defaults that name files (the bundled trial) must exist too, before anything runs;
    # the files' contents enter the case ids.
    files = [p for p in accepted.values() if p.kind in ("species", "kinematics")]
    digests: dict[tuple[str, str], str] = {}
    for p in files:
        for value in sorted({params[p.name] for params in points}):
            p.check(value, where="the job's defaults" if value == p.default_for(job)
                    else "the spec", source=source, base_dir=base_dir)
            path = _input_file(p.kind, value)
            if path is not None:
                digests[p.name, value] = _file_digest(path)
    cases: list[SweepCase] = []
    seen: dict[str, int] = {}
    for params, label in zip(points, labels, strict=True):
        used = {p.name: digests[p.name, params[p.name]] for p in files
                if (p.name, params[p.name]) in digests}
        cid = case_id(job, params, used)
        if cid in seen:
            raise InputError(f"case {len(cases) + 1} has the same parameters as case "
                             f"{seen[cid] + 1}; remove one", source=source, field="case")
        seen[cid] = len(cases)
        cases.append(SweepCase(index=len(cases), params=params, case_id=cid, label=label,
                               input_files=used))
    _check_wing_columns(cases, source)
    for c in cases:
        if c.params.get("aerodynamics") and not c.params.get("wings"):
            raise InputError(f"case {c.index + 1} asks for aerodynamics without wings; set "
                             "wings = true", source=source, field="aerodynamics")
    swept = tuple(p for p in accepted
                  if len({canonical_json(c.params[p]) for c in cases}) > 1)
    return SweepSpec(job=job, cases=tuple(cases), swept=swept, source=source,
                     description=description)


# ---------------------------------------------------------------------------------------
# The jobs
# ---------------------------------------------------------------------------------------

SYNTHETIC_TOE_OFF_S = 0.16
"""Toe-off time [s] of the synthetic perch trial."""
# The synthetic trials, per job: (crouch, extended pose) [rad, relative coordinates], the
# extension time and the span [s].  Perch: the inverse-dynamics tests' crouch.  Ground: a
# crouch whose CoM lies over the guinea fowl's foot (a static start on the springs needs
# it), extending in 0.15 s and then held, so that the bird leaves the ground clearly,
# mid-extension (t ~ 0.075 s, ~1.5 m/s for the guinea fowl), and flies to the end; an
# extension still decelerating at the end of the span would make take-off marginal.
_SYNTHETIC = {
    "perch": ({"tmt": 1.3, "ankle": -2.0, "knee": 2.0, "hip": -1.8},
              {"tmt": 0.9, "ankle": -0.7, "knee": 0.9, "hip": -1.1}, 0.2, 0.2),
    "ground": ({"tmt": 2.0, "ankle": -1.45, "knee": 2.3, "hip": -2.2},
               {"tmt": 1.5, "ankle": -0.5, "knee": 0.9, "hip": -1.0}, 0.15, 0.25),
}


def synthetic_motion(job: str = "perch"):
    """A smooth made-up trial (not a bird's measured motion) for tests and benchmarks.

    Each leg joint moves from the job's crouch to its extended pose with a half-cosine
    profile (exact v, a; at rest at both ends), then holds; the wings make one upstroke
    (0.1 s, 40 deg elevation amplitude: assumed values).  Perch: 0.2 s of extension, toe-off
    at :data:`SYNTHETIC_TOE_OFF_S`.  Ground: 0.15 s of extension in a 0.25 s span.
    """
    import numpy as np

    from ..conventions import LEG_JOINTS
    from ..kinematics.trajectory import JointMotion
    from ..kinematics.wing import WingKinematicsParams, wing_motion

    start, end, duration, span = _SYNTHETIC[job]
    q0 = np.array([start[j] for j in LEG_JOINTS])
    dq = np.array([end[j] for j in LEG_JOINTS]) - q0
    w = math.pi / duration

    def legs(t):
        moving = (t < duration)[:, None]
        phase = w * np.minimum(t, duration)[:, None]
        return (q0 + dq * 0.5 * (1 - np.cos(phase)),
                np.where(moving, dq * 0.5 * w * np.sin(phase), 0.0),
                np.where(moving, dq * 0.5 * w * w * np.cos(phase), 0.0))

    leg = JointMotion.analytic(legs, LEG_JOINTS, 0.0, span)
    wings = wing_motion(WingKinematicsParams(upstroke_period_s=0.1,
                                             elevation_amplitude_rad=math.radians(40.0)), span)
    return JointMotion.stack([leg, wings])


def _kinematics_file(name: str) -> Path:
    return Path(name) if name.endswith((".csv", ".txt")) else KINEMATICS_DIR / f"{name}.csv"


def _morphology(params: Mapping[str, Any]):
    from ..model.morphology import load_species

    morph = load_species(params["species"])
    s, k = params["geometric_scale"], params["mass_scale"]
    if s != 1.0 or k != 1.0:
        morph = morph.scaled(length=s, mass=k * s**3)
    return morph


def _bird(params: Mapping[str, Any]):
    from ..model.bird import load_bird

    return load_bird(_morphology(params), "ground", wings=params["wings"],
                     massive_legs=params["massive_legs"], slenderness=params["slenderness"],
                     cog_shift_m=params["cog_shift_m"], foot=params.get("foot", "rigid"))


def _motion(job: str, params: Mapping[str, Any]):
    """(JointMotion, toe-off time from the file or None) of the case's kinematics, with the
    kinematic modulations applied."""
    from ..kinematics.trials import load_trial

    if params["kinematics"] == SYNTHETIC:
        motion, toe_off = synthetic_motion(job), SYNTHETIC_TOE_OFF_S
    else:
        trial = load_trial(_kinematics_file(params["kinematics"]), wings=params["wings"],
                           cutoff_hz=params["cutoff_hz"])
        motion, toe_off = trial.motion, trial.toe_off_time_s
    for name in ("tmt_rate_scale", "tmt_drop_scale"):
        if params[name] != PARAMETERS[name].default:
            motion = _resolve_hook(PARAMETERS[name].requires)(motion, params[name])
    return motion, toe_off


def perch_case_result(params: Mapping[str, Any]):
    """The :class:`avianid.jobs.perch.PerchResult` of one perch case (full time series)."""
    import numpy as np

    from ..jobs.perch import PerchResult, perch_windows, run_perch, summarise

    bird = _bird(params)
    motion, toe_off = _motion("perch", params)
    toe_off = params["toe_off_time_s"] or toe_off
    if toe_off is None:
        raise InputError("the kinematics give no toe-off time; set toe_off_time_s",
                         field="toe_off_time_s")
    traj = motion.sample(np.linspace(motion.t_start, motion.t_end, params["n_samples"]))
    if not params["aerodynamics"]:
        return run_perch(bird, traj, toe_off)
    # RNEA is linear in the external forces, so the aerodynamic change of the support
    # reaction simply adds (avianid.dynamics.aero.aero_support_wrench).  The joint torques are not
    # recomputed with the aerodynamic loads: NaN rather than a wrong number.
    from dataclasses import replace

    from ..dynamics.aero import WingAeroParams, aero_support_wrench
    from ..dynamics.inverse import support_reactions

    r = support_reactions(bird, traj, toe_off_time_s=toe_off)
    dw = aero_support_wrench(bird, traj, WingAeroParams())
    r = replace(r, force_world=r.force_world + dw[:, :2],
                moment_contact=r.moment_contact + dw[:, 2],
                joint_torques=np.full_like(r.joint_torques, np.nan))
    windows = perch_windows(r)
    return PerchResult(bird=bird, trajectory=traj, reactions=r, windows=windows,
                       summary=summarise(r, windows))


def run_perch_case(params: Mapping[str, Any]) -> dict[str, float]:
    """Perch job of one case: the perch summary (normalised reactions, windows; see
    :func:`avianid.jobs.perch.summarise`) plus the model's total mass [kg] and L_max [m]."""
    res = perch_case_result(params)
    out = {k: float(v) for k, v in res.summary.items()}
    out["total_mass_kg"] = float(res.bird.total_mass_kg)
    out["leg_length_max_m"] = float(res.bird.morphology.leg_length_max_m)
    return out


def _ground_api():
    """avianid.simulate.engine's entry point, or None while the module does not exist."""
    return _resolve_hook("avianid.simulate:simulate")


def ground_case_result(params: Mapping[str, Any]):
    """The :class:`avianid.simulate.engine.SimulationResult` of one ground case."""
    from ..simulate import SimulationSettings, simulate

    bird = _bird(params)
    motion, _ = _motion("ground", params)
    settings = SimulationSettings(integrator=params["integrator"], dt_s=params["dt"],
                                  t_end_s=params["t_end_s"])
    extra = _actuation_options(params)
    if params["aerodynamics"]:
        from ..dynamics.aero import WingAeroParams
        from ..jobs.ground import run_ground

        return run_ground(bird, motion, params["stiffness"], settings, aero=WingAeroParams(),
                          **extra).simulation
    return simulate(bird.model, motion, params["stiffness"], settings=settings, **extra)


def _actuation_options(params: Mapping[str, Any]) -> dict:
    """simulate() keywords for the actuation and foot parameters (none for the defaults)."""
    from ..jobs.ground import simulation_options

    return simulation_options(params["actuation"], joint_stiffness=params["joint_stiffness"],
                              joint_damping=params["joint_damping"],
                              joint_damping_ratio=params["joint_damping_ratio"],
                              feedforward=params["feedforward"], armature=params["armature"],
                              foot=params["foot"], foot_stiffness=params["foot_stiffness"],
                              foot_damping=params["foot_damping"])


def run_ground_case(params: Mapping[str, Any]) -> dict[str, float]:
    """Ground job of one case: the simulation summary (take-off time, speed, angle, body
    pitch and rate, rear-toe-off, stutter, tipping, peak F_y/mg, slip, dynamics evaluations)
    without its wall time (not a result) or integrator (an input); stutter times become
    ``stutter_count`` and ``first_stutter_time_s``; plus ``foot_pitch_at_take_off_deg``
    (last output sample at or before take-off) and ``total_mass_kg``."""
    import numpy as np

    res = ground_case_result(params)
    out = {}
    for key, value in res.summary.to_dict().items():
        if key in ("wall_time_s", "integrator"):
            continue
        if key == "stutter_times_s":
            out["stutter_count"] = len(value)
            out["first_stutter_time_s"] = value[0] if value else None
            continue
        out[key] = value
    t_off = res.summary.take_off_time_s
    pitch = None
    if t_off is not None:
        i = int(np.searchsorted(res.t, t_off, side="right")) - 1
        pitch = math.degrees(float(res.foot_pitch[max(i, 0)]))
    out["foot_pitch_at_take_off_deg"] = pitch
    out["total_mass_kg"] = float(res.total_mass_kg)
    return out


JOBS: dict[str, Callable[[Mapping[str, Any]], dict[str, float]]] = {
    "perch": run_perch_case,
    "ground": run_ground_case,
}
"""Job name -> case function: plain parameter dict in, flat dict of summary outputs out."""


def run_case(job: str, params: Mapping[str, Any], cid: str = "") -> dict:
    """Run one case and return its record, ``cid`` its id (never raises for a failing case:
    the error and its traceback go into the record).  This is what workers execute."""
    t0 = time.perf_counter()
    try:
        outputs = JOBS[job](dict(params))
        record = {"status": "ok", "outputs": _json_floats(outputs), "error": None}
    except Exception as err:  # noqa: BLE001 - a failing case is data, not a crash
        record = {"status": "error", "outputs": None,
                  "error": {"type": type(err).__name__, "message": str(err),
                            "traceback": traceback.format_exc()}}
    from .. import __version__

    return {"format": CASE_FORMAT, "id": cid, "job": job,
            "params": dict(params), **record,
            "elapsed_s": time.perf_counter() - t0, "avianid_version": __version__,
            "host": platform.node(), "pid": os.getpid()}


def _json_floats(outputs: Mapping[str, Any]) -> dict:
    """Outputs as JSON values: bools, ints, strings and None kept; other numbers as floats,
    NaN and inf as None (JSON has neither)."""
    out = {}
    for k, v in outputs.items():
        if type(v).__name__ in ("bool", "bool_"):  # numpy's bool is not a bool
            v = bool(v)
        elif isinstance(v, numbers.Integral):
            v = int(v)
        elif v is not None and not isinstance(v, str):
            v = float(v)
            v = v if math.isfinite(v) else None
        out[str(k)] = v
    return out


# ---------------------------------------------------------------------------------------
# Files
# ---------------------------------------------------------------------------------------

def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()  # mkstemp makes 0600 files; results are for sharing


def _atomic_write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the new, never half."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, _FILE_MODE)
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def read_case(out_dir: str | Path, cid: str) -> dict | None:
    """The record of case ``cid`` in ``out_dir``, or None if absent or unreadable."""
    path = Path(out_dir) / "cases" / f"{cid}.json"
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(rec, dict) or rec.get("format") != CASE_FORMAT or rec.get("id") != cid:
        return None
    return rec


@contextlib.contextmanager
def _locked(out: Path):
    """Hold an exclusive advisory lock on ``out``; the OS drops it when the process dies."""
    import fcntl

    fh = open(out / ".lock", "a")  # noqa: SIM115 - held for the whole sweep
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError as err:
            raise InputError("another sweep is writing to this directory", source=str(out),
                             field="out") from err
        yield
    finally:
        fh.close()


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def build_table(spec: SweepSpec, out_dir: str | Path) -> tuple[list[str], list[dict]]:
    """(columns, rows) of the tidy table from the case files, one row per case in spec order.

    Columns: case (1-based), case_id, label (if any case has one), status, the swept
    parameters, the fixed ones, then the outputs (in first-seen order; one named like a
    parameter gets the suffix ``_result``), then error (type: message).
    """
    records = [read_case(out_dir, c.case_id) for c in spec.cases]
    params = [p.name for p in job_parameters(spec.job)]
    ordered = list(spec.swept) + [p for p in params if p not in spec.swept]
    outputs: list[str] = []
    for rec in records:
        if rec and rec["status"] == "ok":
            outputs += [k for k in rec["outputs"] if k not in outputs]
    # an output named like an input (the perch's effective toe_off_time_s) gets a suffix
    out_col = {k: f"{k}_result" if k in params else k for k in outputs}
    has_label = any(c.label for c in spec.cases)
    columns = (["case", "case_id"] + (["label"] if has_label else []) + ["status"]
               + ordered + [out_col[k] for k in outputs] + ["error"])
    rows = []
    for case, rec in zip(spec.cases, records, strict=True):
        row: dict[str, Any] = {"case": case.index + 1, "case_id": case.case_id}
        if has_label:
            row["label"] = case.label
        row["status"] = rec["status"] if rec else "pending"
        row.update({k: case.params[k] for k in ordered})
        ok = rec is not None and rec["status"] == "ok"
        row.update({out_col[k]: (rec["outputs"].get(k) if ok else None) for k in outputs})
        err = rec.get("error") if rec else None
        row["error"] = f"{err['type']}: {err['message']}" if err else None
        rows.append(row)
    return columns, rows


def write_table(spec: SweepSpec, out_dir: str | Path) -> Path:
    """Write ``table.csv`` and ``table.json`` (atomically); returns the CSV path."""
    out = Path(out_dir)
    columns, rows = build_table(spec, out)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row[c]) for c in columns])
    _atomic_write(out / "table.csv", buf.getvalue())
    doc = {"job": spec.job, "description": spec.description, "columns": columns,
           "rows": [{c: (None if isinstance(row[c], float) and not math.isfinite(row[c])
                         else row[c]) for c in columns} for row in rows]}
    _atomic_write(out / "table.json", json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return out / "table.csv"


# ---------------------------------------------------------------------------------------
# Running
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SweepReport:
    """What a sweep run did: counts of cases (``ran`` = run now, ``skipped`` = already done,
    ``failed`` = status error among all cases, ``not_run`` = lost to a broken worker or an
    interruption), the output directory and wall time [s]."""

    out_dir: str
    n_cases: int
    ran: int
    skipped: int
    failed: int
    not_run: int
    elapsed_s: float
    backend: str
    problems: tuple[str, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return self.failed == 0 and self.not_run == 0

    def to_dict(self) -> dict:
        return {"out_dir": self.out_dir, "n_cases": self.n_cases, "ran": self.ran,
                "skipped": self.skipped, "failed": self.failed, "not_run": self.not_run,
                "elapsed_s": self.elapsed_s, "backend": self.backend,
                "problems": list(self.problems), "table": str(Path(self.out_dir) / "table.csv")}


class _Progress:
    """A one-line progress bar on a stream (redrawn in place on a terminal, a line per
    tenth otherwise)."""

    def __init__(self, total: int, stream, enabled: bool):
        self.total, self.stream, self.enabled = total, stream, enabled and total > 0
        self.done = self.failed = 0
        self.t0 = time.perf_counter()
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self._last_tenth = -1

    def update(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += bool(failed)
        if not self.enabled:
            return
        tenth = 10 * self.done // self.total
        if not self.tty and tenth == self._last_tenth and self.done < self.total:
            return
        self._last_tenth = tenth
        el = time.perf_counter() - self.t0
        eta = el / self.done * (self.total - self.done)
        width = 24
        fill = width * self.done // self.total
        line = (f"sweep [{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total}"
                f"{f' ({self.failed} failed)' if self.failed else ''}  {el:.1f} s, "
                f"eta {eta:.1f} s")
        self.stream.write(("\r" + line + ("\n" if self.done == self.total else ""))
                          if self.tty else line + "\n")
        self.stream.flush()


def _run_serial(job, todo, sink):
    for case in todo:
        sink(case, run_case(job, case.params, case.case_id))


def _exit_with_parent(parent_pid: int) -> None:
    """Pool worker initializer: leave when the driving process dies (a SIGKILL gives it no
    chance to shut the pool down, and an idle worker would wait on its queue forever)."""
    import threading

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(0)

    threading.Thread(target=watch, name="avianid-parent-watch", daemon=True).start()


def _run_pool(job, todo, sink, workers: int, problems: list):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    # spawn, not fork: the driving process may hold threads (Dask, a notebook kernel) that
    # a fork would copy in a locked state.
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                               initializer=_exit_with_parent, initargs=(os.getpid(),))
    broken = 0
    try:
        futures = {pool.submit(run_case, job, c.params, c.case_id): c for c in todo}
        for fut in as_completed(futures):
            try:
                rec = fut.result()
            except BrokenProcessPool:
                broken += 1
                continue
            except Exception as err:  # noqa: BLE001 - not the case's fault (run_case catches)
                problems.append(f"case {futures[fut].index + 1}: {type(err).__name__}: {err}")
                continue
            sink(futures[fut], rec)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    if broken:
        problems.append(
            f"{broken} case(s) not run: a worker process died (killed, out of memory, or it "
            "could not start: a script that runs a sweep needs the "
            "`if __name__ == \"__main__\":` guard of multiprocessing, or use workers=0)")


def _run_dask(job, todo, sink, address: str, problems: list):
    try:
        from distributed import Client, as_completed
    except ImportError as err:
        raise InputError("a Dask scheduler needs the 'distributed' package "
                         "(pip install 'dask[distributed]')", field="scheduler") from err
    try:
        client = Client(address, timeout="20s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as err:
        raise InputError(f"cannot connect to the Dask scheduler: {err}", field="scheduler",
                         value=address) from err
    with client:
        # keys from case ids: resubmitting a case the cluster already holds reuses it
        futures = {client.submit(run_case, job, c.params, c.case_id,
                                 key=f"avianid-case-{c.case_id}", pure=False): c
                   for c in todo}
        for fut in as_completed(list(futures), loop=client.loop):
            try:
                rec = fut.result()
            except Exception as err:  # noqa: BLE001 - worker lost, not the case's fault
                problems.append(f"case {futures[fut].index + 1}: {type(err).__name__}: {err}")
                continue
            sink(futures[fut], rec)


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, retry_failed: bool = False,
              progress: bool = True, stream=None) -> SweepReport:
    """Run every case of ``spec`` not yet done in ``out_dir``, then rebuild the table.

    ``workers``: 0 = in this process, N >= 1 = a pool of N spawned processes (so a script
    calling this needs the usual ``if __name__ == "__main__":`` guard), None = one per CPU
    (at most one per case).  ``scheduler``: address of a Dask distributed scheduler (then
    ``workers`` is ignored).  ``retry_failed``: re-run cases recorded as errors.
    """
    stream = sys.stderr if stream is None else stream
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a directory", source=str(out), field="out")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 0):
        raise InputError("must be an integer >= 0", field="workers", value=workers)
    cases_dir = out / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with _locked(out):
        for stale in cases_dir.glob(".*.tmp"):  # left by a killed run; we hold the lock
            stale.unlink(missing_ok=True)
        _atomic_write(out / "spec.json", json.dumps(
            {"job": spec.job, "description": spec.description, "source": spec.source,
             "swept": list(spec.swept),
             "cases": [{"case": c.index + 1, "case_id": c.case_id, "label": c.label,
                        "params": c.params, "input_files": c.input_files}
                       for c in spec.cases]},
            indent=1, allow_nan=False) + "\n")
        todo, skipped = [], 0
        for c in spec.cases:
            rec = read_case(out, c.case_id)
            done = rec is not None and rec.get("params") == c.params and (
                rec["status"] == "ok" or (rec["status"] == "error" and not retry_failed))
            if done:
                skipped += 1
            else:
                todo.append(c)
        bar = _Progress(len(todo), stream, progress)
        ran = 0

        def sink(case: SweepCase, rec: dict) -> None:
            nonlocal ran
            rec = {**rec, "input_files": case.input_files}
            _atomic_write(cases_dir / f"{case.case_id}.json",
                          json.dumps(rec, indent=1, allow_nan=False) + "\n")
            ran += 1
            bar.update(failed=rec["status"] != "ok")

        problems: list[str] = []
        if not todo:
            backend = "none"
        elif scheduler:
            backend = f"dask {scheduler}"
            _run_dask(spec.job, todo, sink, scheduler, problems)
        else:
            n = (os.cpu_count() or 1) if workers is None else workers
            n = min(n, len(todo))
            if n == 0:
                backend = "serial"
                _run_serial(spec.job, todo, sink)
            else:
                backend = f"{n} local process{'es' if n > 1 else ''}"
                _run_pool(spec.job, todo, sink, n, problems)
        write_table(spec, out)
        records = [read_case(out, c.case_id) for c in spec.cases]
    failed = sum(1 for r in records if r is not None and r["status"] == "error")
    not_run = sum(1 for r in records if r is None)
    return SweepReport(out_dir=str(out), n_cases=len(spec.cases), ran=ran, skipped=skipped,
                       failed=failed, not_run=not_run, elapsed_s=time.perf_counter() - t0,
                       backend=backend, problems=tuple(problems))


def default_out_dir(spec_path: str | Path) -> Path:
    """``./sweep_<spec name>`` in the current directory."""
    return Path(f"sweep_{Path(spec_path).stem}")


def main_sweep(spec_path: str | Path, workers: int | None = None,
               scheduler: str | None = None, out: str | Path | None = None, *,
               retry_failed: bool = False, quiet: bool = False,
               json_output: bool = False) -> int:
    """The ``avianid sweep`` command: run a spec (path or bundled name), print a summary.

    Returns 0 when every case is ok, 1 when some failed or could not run (the sweep itself
    completed; re-run to fill in).  A bad spec raises :class:`InputError` before any case
    runs (the CLI turns it into exit status 2).
    """
    spec = load_spec(spec_path)
    out_dir = Path(out) if out is not None else default_out_dir(spec.source)
    report = run_sweep(spec, out_dir, workers=workers, scheduler=scheduler,
                       retry_failed=retry_failed, progress=not quiet and not json_output)
    if json_output:
        print(json.dumps(report.to_dict(), indent=2))
    elif not quiet:
        print(f"{spec.job} sweep {spec.source}: {report.n_cases} cases, {report.ran} run "
              f"({report.backend}), {report.skipped} already done, {report.failed} failed, "
              f"{report.not_run} not run; {report.elapsed_s:.1f} s")
        print(f"table: {Path(report.out_dir) / 'table.csv'}")
        for p in report.problems:
            print(f"  problem: {p}")
        if report.failed:
            for c in spec.cases:
                rec = read_case(report.out_dir, c.case_id)
                if rec and rec["status"] == "error":
                    print(f"  case {c.index + 1} failed: {rec['error']['type']}: "
                          f"{rec['error']['message']}".splitlines()[0])
    return 0 if report.ok else 1


# ---------------------------------------------------------------------------------------
# Throughput
# ---------------------------------------------------------------------------------------

def bench_spec(n_cases: int = 16, job: str = "ground") -> SweepSpec:
    """An ``n_cases`` sweep over the CoG shift (distinct cases of equal cost, within
    +-7 mm) for benchmarks, on the job's bundled trial if shipped, else the synthetic one."""
    if isinstance(n_cases, bool) or not isinstance(n_cases, int) or n_cases < 1:
        raise InputError("must be an integer >= 1", field="n_cases", value=n_cases)
    shifts = [round(-0.007 + 0.014 * i / max(n_cases - 1, 1), 12) for i in range(n_cases)]
    trial = PARAMETERS["kinematics"].default_for(job)
    base: dict[str, Any] = {"kinematics": trial if trial in available_kinematics()
                            else SYNTHETIC}
    if job == "perch":
        base["n_samples"] = 2001
    return spec_from_dict({"job": job, "base": base, "grid": {"cog_shift_m": shifts}},
                          source=f"<bench {job} {n_cases}>")


def bench_sweep(n_cases: int = 16, workers: Iterable[int] = (1, 2), *,
                job: str = "ground") -> dict:
    """Cases per second of an ``n_cases`` sweep on local process pools of each size in
    ``workers`` (fresh output directory each time; wall time includes starting the pool).
    Returns {"job", "n_cases", "cpu_count", "kinematics", "runs": [{"workers", "wall_s",
    "cases_per_s", "mean_case_s"}], "speedup": {N: rate_N / rate_first}}; ``mean_case_s``
    is the mean time inside the case function (so wall_s - n_cases * mean_case_s / N is
    the overhead: starting the pool, imports, model building is inside)."""
    spec = bench_spec(n_cases, job)
    runs = []
    with tempfile.TemporaryDirectory(prefix="avianid-bench-sweep-") as tmp:
        for n in workers:
            out = Path(tmp) / f"w{n}"
            t0 = time.perf_counter()
            rep = run_sweep(spec, out, workers=n, progress=False)
            wall = time.perf_counter() - t0
            recs = [read_case(out, c.case_id) for c in spec.cases]
            if not rep.ok:
                bad = next((r for r in recs if r and r["status"] != "ok"), None)
                why = bad["error"]["message"] if bad else "; ".join(rep.problems)
                raise AvianidError(f"benchmark sweep failed: {why}")
            runs.append({"workers": n, "wall_s": wall, "cases_per_s": n_cases / wall,
                         "mean_case_s": sum(r["elapsed_s"] for r in recs) / n_cases})
    first = runs[0]["cases_per_s"] if runs else float("nan")
    return {"job": job, "n_cases": n_cases, "cpu_count": os.cpu_count(),
            "kinematics": spec.cases[0].params["kinematics"], "runs": runs,
            "speedup": {r["workers"]: r["cases_per_s"] / first for r in runs}}


# ---------------------------------------------------------------------------------------
# Command line (``python -m avianid.studies.sweep``; the ``avianid sweep`` subcommand calls the same)
# ---------------------------------------------------------------------------------------

def add_arguments(parser) -> None:
    """The ``sweep`` subcommand's arguments (for :mod:`avianid.cli`)."""
    parser.add_argument("spec", help="sweep spec TOML, or a bundled name: "
                        + ", ".join(bundled_specs()))
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: one per CPU; 0: in-process)")
    parser.add_argument("--scheduler", default=None,
                        help="address of a Dask distributed scheduler, e.g. tcp://host:8786")
    parser.add_argument("--out", default=None, help="output directory (default: "
                        "./sweep_<spec name>)")
    parser.add_argument("--retry-failed", action="store_true",
                        help="re-run cases recorded as errors")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    parser.add_argument("--json", action="store_true", help="print the run report as JSON")


def run_from_args(args) -> int:
    return main_sweep(args.spec, args.workers, args.scheduler, args.out,
                      retry_failed=args.retry_failed, quiet=args.quiet, json_output=args.json)


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m avianid.studies.sweep",
                                     description="run a parameter sweep",
                                     epilog=parameters_text(),
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run_from_args(args)
    except AvianidError as err:
        print(f"avianid: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\navianid: sweep interrupted; finished cases are kept, re-run to continue",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
