"""Sweep specs: reading and validating the TOML, expanding it into cases with stable ids.

A spec is a TOML file::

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
Every key is checked against :data:`~.parameters.PARAMETERS` (type, range, which jobs accept
it) before any case runs; an error names the key (``InputError.field``) and the spec file.

A ground case that does not set ``integrator`` runs the adaptive one (:data:`SWEEP_INTEGRATOR`:
Dormand-Prince for the paper's kinematic model, Radau for a dynamic run; a sweep runs many
cases, and the adaptive integrator is several times faster than RK4 at errors well below
RK4's at the paper's step), written into its parameters, so the table and the id say which
integrator ran; a case that names an integrator keeps it.

Each case has a deterministic id: a hash of the job name, the canonical JSON of all its
parameters (the job's defaults filled in) and the SHA-256 of the species and kinematics
files they name, so the id does not depend on how the spec is written, on the order of
cases, or on the machine, and an edited input file gives new cases.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
from collections.abc import Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any

from ..._files import path_exists, read_bytes, read_text
from ..._paths import SWEEPS_DIR
from ...dynamics.contact import DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M
from ...errors import InputError, UnknownNameError
from ...kinematics.synthetic import SYNTHETIC
from .parameters import JOB_NAMES, PARAMETERS, job_parameters, kinematics_file

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_TOP_KEYS = ("job", "species", "description", "base", "grid", "case")


MAX_CASES = 10_000
"""Most cases a sweep spec may define unless raised (``--max-cases``, :func:`case_limit`);
each case is checked and recorded before any runs, so the count is refused up front."""

_MAX_CASES: ContextVar[int] = ContextVar("max_cases", default=MAX_CASES)


@contextmanager
def case_limit(max_cases: int):
    """Within the block, specs may define up to ``max_cases`` cases (``--max-cases``)."""
    if isinstance(max_cases, bool) or not isinstance(max_cases, int) or max_cases < 1:
        raise InputError(f"must be a whole number >= 1, got {max_cases!r}", field="--max-cases",
                         value=max_cases)
    token = _MAX_CASES.set(max_cases)
    try:
        yield
    finally:
        _MAX_CASES.reset(token)


def canonical_json(obj) -> str:
    """Deterministic JSON (sorted keys, no spaces, shortest round-trip floats)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


IDENTITY_NEUTRAL: dict[str, Any] = {"allow_implausible": False,
                                    "tangential_damping": DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M}
"""Parameters added after sweeps had been written, left out of a case's identity (its id
and the comparison with a stored record) at these values: the cases of a sweep written
before they existed keep their ids and resume."""


def case_identity(params: Mapping[str, Any] | None) -> dict | None:
    """``params`` without the :data:`IDENTITY_NEUTRAL` entries at their neutral values."""
    if params is None:
        return None
    return {k: v for k, v in params.items()
            if not (k in IDENTITY_NEUTRAL and v == IDENTITY_NEUTRAL[k])}


def case_id(job: str, params: Mapping[str, Any],
            input_files: Mapping[str, str] | None = None) -> str:
    """Deterministic id of a case: 16 hex digits of SHA-256.

    job: "perch" or "ground".
    params: every parameter of the case (JSON types; :func:`case_identity` of them counts).
    input_files: parameter -> SHA-256 of the file it names, so editing a species or
        kinematics file gives new ids instead of stale results.
    """
    text = canonical_json({"job": job, "params": case_identity(params),
                           "input_files": dict(input_files or {})})
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _input_file(kind: str, value: str) -> Path | None:
    """The file a species or kinematics value names (None for the synthetic trial)."""
    from ...model.morphology import SPECIES_DIR

    if kind == "species":
        return Path(value) if value.endswith(".toml") else SPECIES_DIR / f"{value}.toml"
    return None if value == SYNTHETIC else kinematics_file(value)


def _file_digest(path: Path) -> str:
    return hashlib.sha256(read_bytes(path, what="input file")).hexdigest()


def _has_wing_motion(name: str, known: dict[str, bool]) -> bool:
    """Whether the kinematics ``name`` have wing motion (wing columns, or the x_wing_*
    parameters of the sinusoidal wing model; the synthetic kinematics do), each file read
    once into ``known``."""
    from ...kinematics.trials import load_trial

    if name not in known:
        known[name] = name == SYNTHETIC or load_trial(kinematics_file(name), wings=True).has_wings
    return known[name]


def _check_wing_columns(cases, source: str, known: dict[str, bool]) -> None:
    """A model with wings needs wing kinematics: check each kinematics file once, now
    (``known``: :func:`_has_wing_motion`'s answers so far)."""
    for name in sorted({c.params["kinematics"] for c in cases if c.params["wings"]}):
        if not _has_wing_motion(name, known):
            raise InputError(f"the kinematics {name!r} have no wing motion (no wing columns, "
                             "no x_wing_* parameters), so the model cannot have wings; set "
                             "wings = false", source=source, field="wings", value=True)


def _check_cutoffs(cases, source: str) -> None:
    """A smoothing cut-off applies to dense (frame-by-frame) kinematics only: check each
    file a case gives one for once, now, rather than in every case."""
    from ...kinematics.csv_file import read_kinematics

    for name in sorted({c.params["kinematics"] for c in cases if c.params.get("cutoff_hz")}):
        if name == SYNTHETIC:
            continue
        sampling = read_kinematics(kinematics_file(name)).metadata.sampling
        if sampling != "dense":
            raise InputError(f"cutoff_hz applies to 'sampling: dense' kinematics; {name!r} has "
                             f"'sampling: {sampling}' (its knots are interpolated, not "
                             "smoothed): remove cutoff_hz", source=source, field="cutoff_hz")


def _resolve_species(points: list[dict], given: list[bool], source: str) -> None:
    """Each case's species: where the spec sets none, the one its kinematics file's
    ``species`` names (the job's bundled species for the synthetic kinematics); where it
    sets one, checked against the file's (a disagreement is an error, never a silent
    default)."""
    from ...kinematics.trials import file_species
    from ...model.morphology import load_species
    from ...model.species_search import check_file_species, resolve_species_path
    from .parameters import species_value

    said: dict[str, str | None] = {}
    checked: set[tuple[str, str]] = set()
    for params, explicit in zip(points, given, strict=True):
        kin = params["kinematics"]
        if kin == SYNTHETIC:
            continue
        path = kinematics_file(kin)
        if kin not in said:
            said[kin] = file_species(path)
        if not explicit:
            where = resolve_species_path(None, said[kin], source=str(path))
            params["species"] = species_value(str(where))
        key = (kin, params["species"])
        if key not in checked:
            checked.add(key)
            value = params["species"]
            morph = load_species(value, species_dirs=())
            check_file_species(said[kin], morph, source=str(path),
                               chooser=f"the spec's species ({source})")


SWEEP_INTEGRATOR = "adaptive"
"""The integrator of a ground case that names none (the single ground job's default is rk4
for the paper's kinematic model: :meth:`avianid.jobs.ground.GroundOptions.resolved_integrator`)."""


def _resolve_wings(points: list[dict], known: dict[str, bool]) -> None:
    """A case that leaves ``wings`` unset (None, the perch default) has wings exactly when
    its kinematics have wing motion, as the perch command decides (:func:`_has_wing_motion`)."""
    for params in points:
        if params.get("wings") is None:
            params["wings"] = _has_wing_motion(params["kinematics"], known)


def _resolve_integrators(job: str, points: list[dict]) -> None:
    """Fill in :data:`SWEEP_INTEGRATOR` where a ground case leaves ``integrator`` unset."""
    if job != "ground":
        return
    for params in points:
        if params["integrator"] is None:
            params["integrator"] = SWEEP_INTEGRATOR


@dataclass(frozen=True)
class SweepCase:
    """One case of a sweep.

    index: 0-based position in the spec.
    params: every parameter of the job, defaults filled in, JSON types.
    case_id: see :func:`case_id`.
    label: free text, not part of the id.
    input_files: SHA-256 of the species / kinematics files the parameters name, by
        parameter.
    """

    index: int
    params: dict
    case_id: str
    label: str = ""
    input_files: dict = field(default_factory=dict)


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


def bundled_specs() -> list[str]:
    """Names of the bundled sweep specs (stems of ``data/sweeps/*.toml``)."""
    return sorted(p.stem for p in SWEEPS_DIR.glob("*.toml"))


def _find_spec_file(path_or_name: str | Path) -> Path:
    p = Path(path_or_name)
    if p.suffix == ".toml" or "/" in str(path_or_name) or path_exists(p):
        return p  # the opener names what is wrong with it (missing, a directory, ...)
    bundled = SWEEPS_DIR / f"{path_or_name}.toml"
    if not bundled.is_file():
        raise UnknownNameError("bundled sweep spec", str(path_or_name), bundled_specs())
    return bundled


def load_spec(path_or_name: str | Path) -> SweepSpec:
    """Read and validate a sweep spec.

    path_or_name: a TOML path or a bundled spec name (:func:`bundled_specs`).
    """
    path = _find_spec_file(path_or_name)
    try:
        doc = tomllib.loads(read_text(path, what="sweep spec"))
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"not valid TOML: {err}", source=str(path)) from err
    return spec_from_dict(doc, source=str(path), base_dir=path.parent)


def spec_from_dict(doc: Mapping[str, Any], *, source: str = "<spec>",
                   base_dir: Path | None = None) -> SweepSpec:
    """Validate a parsed spec into a :class:`SweepSpec`.

    doc: the TOML document as a dict.
    source: the spec's name in error messages.
    base_dir: directory relative file paths in the spec are taken from.

    Every key is checked before anything runs; errors are :class:`InputError` with
    ``field`` = the key.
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
    n_cases = len(listed) * math.prod(len(v) for v in grid.values())
    limit = _MAX_CASES.get()
    if n_cases > limit:
        raise InputError(f"defines {n_cases} cases, more than the limit of {limit}; split the "
                         "sweep into smaller specs, thin the [grid], or raise the limit with "
                         "--max-cases", source=source, field="grid", value=n_cases)

    defaults = {p.name: p.default_for(job) for p in accepted.values()}
    points = [{**defaults, **base, **entries, **dict(zip(grid, point, strict=True))}
              for entries, _ in listed for point in product(*grid.values())]
    labels = [label for _, label in listed for _ in product(*grid.values())]
    given = ["species" in base or "species" in grid or "species" in entries
             for entries, _ in listed for _ in product(*grid.values())]
    _resolve_species(points, given, source)
    _resolve_integrators(job, points)
    wing_motion: dict[str, bool] = {}
    _resolve_wings(points, wing_motion)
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
    _check_wing_columns(cases, source, wing_motion)
    _check_cutoffs(cases, source)
    for c in cases:
        if c.params.get("aerodynamics") and not c.params.get("wings"):
            raise InputError(f"case {c.index + 1} asks for aerodynamics without wings; set "
                             "wings = true", source=source, field="aerodynamics")
    swept = tuple(p for p in accepted
                  if len({canonical_json(c.params[p]) for c in cases}) > 1)
    return SweepSpec(job=job, cases=tuple(cases), swept=swept, source=source,
                     description=description)
