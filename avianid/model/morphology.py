"""Species morphology: a species TOML file -> a frozen, validated :class:`Morphology`.

A species file (``data/species/<name>.toml``) gives every number as
``key = { value = ..., unit = "...", source = "..." }``.  The unit must be the one the
schema below expects (so a file in centimetres fails loudly instead of building a bird ten
times too big), and the source must be non-empty: a citation, or ``assumed: <why>``.

Derived quantities (all SI):

* ``leg_length_max_m`` (L_max) = femur + tibiotarsus + tarsometatarsus + front-toe length
  (TMT joint to the front toe, digit III): the paper's "sum of the four leg segment
  lengths", taking the foot as the fourth segment of the extensible leg.
* body semi-axes: the frontal area S = A m^B (allometry) is the spheroid's circular
  cross-section, so b = sqrt(S / pi); a = slenderness * b (slenderness = length / width).
* body inertia: solid prolate spheroid, I_long = 2/5 m b^2, I_transverse = 1/5 m (a^2 + b^2).
* wing mass per wing m_w = A m^B and wing length l_w = A m^B (van den Berg & Rayner 1995),
  split over humerus, forearm and hand by the file's length fractions, mass equally.
"""

from __future__ import annotations

import math
import os
import re
import sys
from dataclasses import MISSING, dataclass, field, fields, replace
from pathlib import Path

from ..errors import MorphologyError, UnknownNameError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from .._files import path_exists, read_text
from .._paths import SPECIES_DIR

# (section, key, unit, rule) — rule: "pos" > 0, "neg" < 0, "frac" in [0, 1], "any".
_SCHEMA: tuple[tuple[str, str, str, str], ...] = (
    ("mass", "total", "kg", "pos"),
    ("leg", "femur", "m", "pos"),
    ("leg", "tibiotarsus", "m", "pos"),
    ("leg", "tarsometatarsus", "m", "pos"),
    ("foot", "rear_toe_x", "m", "neg"),
    ("foot", "front_toe_x", "m", "pos"),
    ("body", "cog_from_hip_x", "m", "any"),
    ("body", "cog_from_hip_y", "m", "any"),
    ("body", "slenderness", "1", "pos"),
    ("body", "frontal_area_coefficient", "m2/kg^B", "pos"),
    ("body", "frontal_area_exponent", "1", "pos"),
    ("wing", "mass_coefficient", "kg/kg^B", "pos"),
    ("wing", "mass_exponent", "1", "pos"),
    ("wing", "length_coefficient", "m/kg^B", "pos"),
    ("wing", "length_exponent", "1", "pos"),
    ("wing", "humerus_fraction", "1", "frac"),
    ("wing", "forearm_fraction", "1", "frac"),
    ("wing", "hand_fraction", "1", "frac"),
    ("wing", "shoulder_from_cog_x", "m", "any"),
    ("wing", "shoulder_from_cog_y", "m", "any"),
    ("wing", "shoulder_from_cog_z", "m", "pos"),
    ("leg_masses", "femur", "1", "frac"),
    ("leg_masses", "tibiotarsus", "1", "frac"),
    ("leg_masses", "tarsometatarsus", "1", "frac"),
    ("leg_masses", "foot", "1", "frac"),
)


_ENTRY_KEYS = ("value", "unit", "source")
"""The keys of one number's table in a species TOML."""
_SPECIES_KEYS = ("name", "common_name", "scientific_name", "allow_implausible")
"""The keys of a species TOML's ``[species]`` table."""

#: The species-TOML keys each :class:`Morphology` field comes from (what a user edits),
#: with the law for the derived ones.
TOML_KEYS: dict[str, str] = {
    "mass_kg": "mass.total",
    "femur_m": "leg.femur",
    "tibiotarsus_m": "leg.tibiotarsus",
    "tarsometatarsus_m": "leg.tarsometatarsus",
    "rear_toe_x_m": "foot.rear_toe_x",
    "front_toe_x_m": "foot.front_toe_x",
    "cog_from_hip_m": "body.cog_from_hip_x / body.cog_from_hip_y",
    "slenderness": "body.slenderness",
    "frontal_area_m2": "body.frontal_area_coefficient x mass.total ^ body.frontal_area_exponent",
    "wing_mass_kg": "wing.mass_coefficient x mass.total ^ wing.mass_exponent",
    "wing_length_m": "wing.length_coefficient x mass.total ^ wing.length_exponent",
    "wing_segment_fractions": "wing.humerus_fraction / wing.forearm_fraction / wing.hand_fraction",
    "shoulder_from_cog_m": "wing.shoulder_from_cog_x / _y / _z",
    "leg_mass_fractions": "[leg_masses] femur / tibiotarsus / tarsometatarsus / foot",
    "body_inertia": "mass.total, body.slenderness, body.frontal_area_coefficient / _exponent",
}

#: Plausible ranges for a bird, |value| in [lo, hi] (ostrich to hummingbird, with margin).
PLAUSIBLE: dict[str, tuple[float, float, str]] = {
    "mass_kg": (1e-3, 200.0, "kg"),
    "femur_m": (1e-3, 1.0, "m"),
    "tibiotarsus_m": (1e-3, 1.0, "m"),
    "tarsometatarsus_m": (1e-3, 1.0, "m"),
    "rear_toe_x_m": (1e-4, 0.5, "m"),
    "front_toe_x_m": (1e-3, 0.5, "m"),
    "cog_from_hip_m": (0.0, 1.0, "m"),
    "slenderness": (1.0, 10.0, "(length/width)"),
    "frontal_area_m2": (1e-6, 1.0, "m^2"),
    "wing_mass_kg": (1e-5, 20.0, "kg"),
    "wing_length_m": (1e-3, 3.0, "m"),
    "shoulder_from_cog_m": (0.0, 1.0, "m"),
}


@dataclass(frozen=True)
class Morphology:
    """One species' morphology in SI units (see the module docstring for the derivations).

    Positions are in the frames of ``avianid.conventions``: toe positions along the foot
    from the TMT joint; ``cog_from_hip_m`` in the body frame (x along the back line);
    ``shoulder_from_cog_m`` in the body frame, z toward the left wing.
    """

    name: str
    scientific_name: str
    mass_kg: float
    femur_m: float
    tibiotarsus_m: float
    tarsometatarsus_m: float
    rear_toe_x_m: float
    front_toe_x_m: float
    cog_from_hip_m: tuple[float, float]
    slenderness: float
    frontal_area_m2: float
    wing_mass_kg: float
    """Mass of ONE wing [kg]."""
    wing_length_m: float
    wing_segment_fractions: tuple[float, float, float]
    """Shares of the wing length: humerus, forearm, hand."""
    shoulder_from_cog_m: tuple[float, float, float]
    leg_mass_fractions: dict[str, float] = field(default_factory=dict)
    """Both legs' segment masses as fractions of total mass: femur, tibiotarsus,
    tarsometatarsus, foot (used by the massive-legs variant only)."""
    sources: dict[str, str] = field(default_factory=dict, compare=False)
    path: str | None = field(default=None, compare=False)
    common_name: str = field(default="", compare=False)
    toml_values: dict[str, float] = field(default_factory=dict, compare=False)
    """The species TOML's values as read ("section.key" -> value, units as the schema's);
    emptied when the morphology is changed after reading (:meth:`scaled`,
    :meth:`with_slenderness`)."""
    allow_implausible: bool = False
    """Accept values outside :data:`PLAUSIBLE` (a TOML's ``allow_implausible = true`` or the
    jobs' ``allow_implausible`` option); recorded in a job's ``run.json``."""

    def __post_init__(self):
        src = self.path or self.name
        where = self._field_name

        def need(cond: bool, fld: str, what: str, value):
            if not cond:
                raise MorphologyError(what, source=src, field=where(fld), value=value)

        for fld in ("mass_kg", "femur_m", "tibiotarsus_m", "tarsometatarsus_m", "front_toe_x_m",
                    "slenderness", "frontal_area_m2", "wing_mass_kg", "wing_length_m"):
            v = getattr(self, fld)
            need(math.isfinite(v) and v > 0, fld, f"must be a positive finite number, got {v}", v)
        need(math.isfinite(self.rear_toe_x_m) and self.rear_toe_x_m < 0, "rear_toe_x_m",
             f"the rear toe must lie behind the TMT joint (x < 0), got {self.rear_toe_x_m}",
             self.rear_toe_x_m)
        need(self.slenderness >= 1.0, "slenderness",
             f"a prolate spheroid has slenderness (length/width) >= 1, got {self.slenderness}",
             self.slenderness)
        if not self.allow_implausible:
            self._check_plausible(src)
        fr = self.wing_segment_fractions
        need(len(fr) == 3 and all(0 < f < 1 for f in fr) and abs(sum(fr) - 1) < 1e-9,
             "wing_segment_fractions",
             f"humerus, forearm and hand fractions must each be in (0, 1) and sum to 1, got {fr}",
             fr)
        legs = self.leg_mass_fractions
        need(set(legs) == {"femur", "tibiotarsus", "tarsometatarsus", "foot"},
             "leg_mass_fractions", f"needs femur, tibiotarsus, tarsometatarsus, foot; got "
             f"{sorted(legs)}", legs)
        need(all(0 <= f < 1 for f in legs.values()), "leg_mass_fractions",
             f"each fraction must be in [0, 1), got {legs}", legs)
        total = sum(legs.values()) + 2 * self.wing_mass_kg / self.mass_kg
        need(total < 0.9, "leg_mass_fractions",
             f"legs ({sum(legs.values()):.3f}) plus wings ({2 * self.wing_mass_kg / self.mass_kg:.3f})"
             f" take {total:.3f} of the total mass; the body must keep at least 10 %", legs)
        # derived below: finite whatever allow_implausible lifts (the URDF needs them)
        a, b = self.body_semi_axes_m
        inertia = 0.2 * self.mass_kg * (a * a + b * b)
        need(all(math.isfinite(x) for x in (a, b, inertia, *self.cog_from_hip_m, *self.shoulder_from_cog_m))
             and inertia > 0, "body_inertia",
             f"the body spheroid (semi-axes {a:g}, {b:g} m, transverse inertia {inertia:g} kg m^2)"
             " is not finite and positive", (a, b, inertia))

    def _field_name(self, fld: str) -> str:
        """The name an error gives the field: its species-TOML keys (:data:`TOML_KEYS`)
        when the morphology came from a TOML, else the field's own name."""
        if self.toml_values and fld in TOML_KEYS:
            return TOML_KEYS[fld]
        return fld

    def _check_plausible(self, src: str) -> None:
        for fld, (lo, hi, unit) in PLAUSIBLE.items():
            v = getattr(self, fld)
            for x in (v if isinstance(v, tuple) else (v,)):
                if not lo <= abs(x) <= hi:
                    what = fld.removesuffix("_m").removesuffix("_kg").removesuffix("_m2").replace("_", " ")
                    raise MorphologyError(
                        f"{what} {x:g} {unit} is implausible for a bird (|value| expected in "
                        f"[{lo:g}, {hi:g}] {unit}); if it is really meant, add "
                        "'allow_implausible = true' at the top of the species TOML (or give a job "
                        "--allow-implausible; a sweep spec: allow_implausible = true)", source=src,
                        field=self._field_name(fld), value=v)

    # ---- derived quantities -------------------------------------------------------------
    @property
    def leg_length_max_m(self) -> float:
        """L_max = femur + tibiotarsus + tarsometatarsus + front toe (digit III) [m]."""
        return self.femur_m + self.tibiotarsus_m + self.tarsometatarsus_m + self.front_toe_x_m

    @property
    def foot_length_m(self) -> float:
        """Rear toe to front toe, x_C in the paper [m]."""
        return self.front_toe_x_m - self.rear_toe_x_m

    @property
    def body_semi_axes_m(self) -> tuple[float, float]:
        """(a, b): long and cross-section semi-axes of the body spheroid [m]."""
        b = math.sqrt(self.frontal_area_m2 / math.pi)
        return self.slenderness * b, b

    @property
    def wing_segment_lengths_m(self) -> tuple[float, float, float]:
        return tuple(f * self.wing_length_m for f in self.wing_segment_fractions)

    @property
    def leg_segment_lengths_m(self) -> dict[str, float]:
        return {"tarsometatarsus": self.tarsometatarsus_m, "tibiotarsus": self.tibiotarsus_m,
                "femur": self.femur_m}

    def with_slenderness(self, slenderness: float) -> Morphology:
        """Same bird, body spheroid of another slenderness (same cross-section)."""
        return replace(self, slenderness=float(slenderness), toml_values={})

    def scaled(self, *, length: float = 1.0, mass: float = 1.0) -> Morphology:
        """Geometric scaling: lengths x ``length``, masses x ``mass`` (frontal area x length^2)."""
        if not (length > 0 and mass > 0):
            raise MorphologyError("scale factors must be positive", source=self.name,
                                  field="scale", value=(length, mass))
        L = length
        return replace(
            self, mass_kg=self.mass_kg * mass, femur_m=self.femur_m * L,
            tibiotarsus_m=self.tibiotarsus_m * L, tarsometatarsus_m=self.tarsometatarsus_m * L,
            rear_toe_x_m=self.rear_toe_x_m * L, front_toe_x_m=self.front_toe_x_m * L,
            cog_from_hip_m=tuple(c * L for c in self.cog_from_hip_m),
            frontal_area_m2=self.frontal_area_m2 * L * L, wing_mass_kg=self.wing_mass_kg * mass,
            wing_length_m=self.wing_length_m * L,
            shoulder_from_cog_m=tuple(c * L for c in self.shoulder_from_cog_m),
            toml_values={},
        )

    # ---- the record a result embeds ------------------------------------------------------
    def to_dict(self) -> dict:
        """Every field, JSON-ready (tuples as lists): what a result's ``run.json`` embeds so
        that the model can be rebuilt without the TOML (:meth:`from_dict`)."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else (dict(v) if isinstance(v, dict) else v)
        out["toml_units"] = {f"{s}.{k}": unit for s, k, unit, _ in _SCHEMA}
        return out

    @classmethod
    def from_dict(cls, d: dict, *, source: str = "morphology") -> Morphology:
        """The morphology :meth:`to_dict` wrote (validated again, as from a TOML)."""
        if not isinstance(d, dict):
            raise MorphologyError("expected an object", source=source, value=d)
        known = {f.name for f in fields(cls)}
        d = {k: v for k, v in d.items() if k != "toml_units"}
        unknown = sorted(set(d) - known)
        missing = sorted(f.name for f in fields(cls) if f.name not in d
                         and f.default is MISSING and f.default_factory is MISSING)
        if unknown or missing:
            raise MorphologyError(f"unknown field(s) {unknown}, missing field(s) {missing}",
                                  source=source, field=(unknown or missing)[0])
        kw = dict(d)
        for name in ("cog_from_hip_m", "wing_segment_fractions", "shoulder_from_cog_m"):
            if isinstance(kw.get(name), list):
                kw[name] = tuple(kw[name])
        try:
            return cls(**kw)
        except TypeError as err:
            raise MorphologyError(f"invalid morphology record ({err})", source=source) from err
        except MorphologyError as err:  # name the record, not the TOML it once came from
            raise MorphologyError(err.message, source=source, field=err.field,
                                  value=err.value) from err


def available_species(species_dir: Path = SPECIES_DIR) -> list[str]:
    """Names of the bundled species (the stems of ``data/species/*.toml``)."""
    return sorted(p.stem for p in Path(species_dir).glob("*.toml"))


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")


def check_species_name(name: str, source: str | None = None) -> str:
    """``name`` if it can name a file (letters, digits, '_' and '-', at most 64); output file
    names are built from it, so a path ('../x', '/tmp/x') is refused, never followed."""
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise MorphologyError(f"{name!r} cannot name output files: use letters, digits, '_' "
                              "and '-' only (at most 64, no path)", source=source,
                              field="species.name", value=name)
    return name


def load_species(name_or_path: str | Path, species_dir: Path = SPECIES_DIR, *,
                 allow_implausible: bool = False, species_dirs=None) -> Morphology:
    """Load a species by name, or any species file by path (``allow_implausible``: accept
    values outside :data:`PLAUSIBLE`, as the TOML key does).

    A name is looked up in ``species_dir`` (the bundled species) by file name; with
    ``species_dirs`` (a sequence of directories, may be empty) it is looked up by any of its
    names among the bundled species, those directories and the ``AVIANID_SPECIES_PATH``
    ones (:func:`avianid.model.species_search.find_species`).
    """
    p = Path(name_or_path)
    if p.suffix.lower() != ".toml":
        if "/" in str(name_or_path) or os.sep in str(name_or_path):
            raise MorphologyError("is a path, not a species name, and does not end in .toml: "
                                  "give the species TOML's path (NAME.toml) or a species name",
                                  source=str(name_or_path), field="--species")
        if species_dirs is not None:
            from .species_search import find_species

            p = find_species(str(name_or_path), species_dirs, source="--species", field=None)
        else:
            p = Path(species_dir) / f"{name_or_path}.toml"
            if "/" in str(name_or_path) or not path_exists(p):
                raise UnknownNameError("species", str(name_or_path), available_species(species_dir))
    return morphology_from_toml(p, allow_implausible=allow_implausible)


def read_species_toml(path: Path) -> dict:
    """The parsed species TOML at ``path`` (MorphologyError naming it where it is not TOML)."""
    try:
        return tomllib.loads(read_text(path, what="species TOML"))
    except tomllib.TOMLDecodeError as err:
        raise MorphologyError(f"not valid TOML: {err}", source=str(path)) from err


def species_names(doc: dict, path: Path) -> dict[str, str]:
    """``name`` (default: the file's stem), ``common_name`` and ``scientific_name`` of a
    parsed species TOML's ``[species]`` table; MorphologyError where the table is not one or
    a name is not a string."""
    meta = doc.get("species", {})
    if not isinstance(meta, dict):
        raise MorphologyError("must be a table [species]", source=str(path), field="species")
    names = {}
    for key, default in (("name", path.stem), ("common_name", ""), ("scientific_name", "")):
        names[key] = meta.get(key, default)
        if not isinstance(names[key], str):
            raise MorphologyError(f"must be a string (in quotes), got {names[key]!r}",
                                  source=str(path), field=f"species.{key}", value=names[key])
    return names


def morphology_from_toml(path: str | Path, *, allow_implausible: bool = False) -> Morphology:
    """Parse and validate one species file (``allow_implausible``: as the TOML key)."""
    path = Path(path)
    src = str(path)
    doc = read_species_toml(path)
    _refuse_unknown_keys(doc, src)
    values: dict[tuple[str, str], float] = {}
    sources: dict[str, str] = {}
    for section, key, unit, rule in _SCHEMA:
        fld = f"{section}.{key}"
        table = doc.get(section, {})
        if not isinstance(table, dict):
            raise MorphologyError(f"must be a table [{section}]", source=src, field=section,
                                  value=table)
        entry = table.get(key)
        if entry is None:
            raise MorphologyError(
                f"missing; add {key} = {{ value = ..., unit = \"{unit}\", source = \"...\" }} "
                f"under [{section}]", source=src, field=fld)
        if not isinstance(entry, dict) or "value" not in entry:
            raise MorphologyError("must be a table { value = ..., unit = ..., source = ... }",
                                  source=src, field=fld, value=entry)
        value = entry["value"]
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise MorphologyError(f"value must be a finite number, got {value!r}",
                                  source=src, field=fld, value=value)
        if entry.get("unit") != unit:
            raise MorphologyError(f"unit must be '{unit}', got {entry.get('unit')!r}",
                                  source=src, field=fld, value=entry.get("unit"))
        source = entry.get("source")
        if not isinstance(source, str) or not source.strip():
            raise MorphologyError("needs a source: a citation, or 'assumed: <why>'",
                                  source=src, field=fld)
        value = float(value)
        bad = {"pos": value <= 0, "neg": value >= 0, "frac": not 0 <= value <= 1}.get(rule, False)
        if bad:
            want = {"pos": "> 0", "neg": "< 0", "frac": "between 0 and 1"}[rule]
            raise MorphologyError(f"must be {want}, got {value}", source=src, field=fld,
                                  value=value)
        values[(section, key)] = value
        sources[fld] = source

    names = species_names(doc, path)
    meta = doc.get("species", {})
    name = names["name"]
    check_species_name(name, src)
    allow = doc.get("allow_implausible", meta.get("allow_implausible", False))
    if not isinstance(allow, bool):
        raise MorphologyError("must be true or false", source=src, field="allow_implausible",
                              value=allow)
    m = values[("mass", "total")]
    lo, hi, _ = PLAUSIBLE["mass_kg"]
    if not (allow or allow_implausible or lo <= m <= hi):  # before the power laws use it
        raise MorphologyError(f"{m:g} kg is implausible for a bird (expected in [{lo:g}, "
                              f"{hi:g}] kg); if it is really meant, add 'allow_implausible = "
                              "true' at the top of the species TOML (or give a job "
                              "--allow-implausible; a sweep spec: allow_implausible = true)",
                              source=src, field="mass.total", value=m)
    v = lambda s, k: values[(s, k)]  # noqa: E731
    try:
        return _morphology(names, m, v, sources, src, allow or allow_implausible, values)
    except OverflowError:
        raise MorphologyError("a mass-scaling law overflows (mass^exponent is too large); "
                              "check mass.total and the wing/body exponents", source=src,
                              field="mass.total", value=m) from None


def _refuse_unknown_keys(doc: dict, src: str) -> None:
    """MorphologyError naming the first key of ``doc`` that the species format does not
    have (a misspelt key would otherwise be ignored, its number silently not used), with
    the nearest known key."""
    import difflib

    tables: dict[str, list[str]] = {}
    for section, key, _, _ in _SCHEMA:
        tables.setdefault(section, []).append(key)
    tables["species"] = list(_SPECIES_KEYS)

    def refuse(what: str, name: str, known, field_name: str, tail: str = ""):
        close = difflib.get_close_matches(name, list(known), n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        raise MorphologyError(f"unknown {what} '{name}': {hint}known: {', '.join(known)}{tail}",
                              source=src, field=field_name, value=name)

    top = [*tables, "allow_implausible"]
    for name, table in doc.items():
        if name not in top:
            refuse("table or key", name, top, name)
        if name == "allow_implausible":
            continue
        if not isinstance(table, dict):
            continue  # the readers below say what it must be
        for key, entry in table.items():
            if key not in tables[name]:
                refuse(f"key in [{name}]", key, tables[name], f"{name}.{key}")
            if name != "species" and isinstance(entry, dict):
                for part in entry:
                    if part not in _ENTRY_KEYS:
                        refuse("key in the number's table", part, _ENTRY_KEYS, f"{name}.{key}",
                               " (put remarks in its source or in a # comment)")


def _morphology(names, m, v, sources, src, allow, values) -> Morphology:
    return Morphology(
        name=names["name"],
        scientific_name=names["scientific_name"],
        mass_kg=m,
        femur_m=v("leg", "femur"),
        tibiotarsus_m=v("leg", "tibiotarsus"),
        tarsometatarsus_m=v("leg", "tarsometatarsus"),
        rear_toe_x_m=v("foot", "rear_toe_x"),
        front_toe_x_m=v("foot", "front_toe_x"),
        cog_from_hip_m=(v("body", "cog_from_hip_x"), v("body", "cog_from_hip_y")),
        slenderness=v("body", "slenderness"),
        frontal_area_m2=v("body", "frontal_area_coefficient") * m ** v("body", "frontal_area_exponent"),
        wing_mass_kg=v("wing", "mass_coefficient") * m ** v("wing", "mass_exponent"),
        wing_length_m=v("wing", "length_coefficient") * m ** v("wing", "length_exponent"),
        wing_segment_fractions=(v("wing", "humerus_fraction"), v("wing", "forearm_fraction"),
                                v("wing", "hand_fraction")),
        shoulder_from_cog_m=(v("wing", "shoulder_from_cog_x"), v("wing", "shoulder_from_cog_y"),
                             v("wing", "shoulder_from_cog_z")),
        leg_mass_fractions={k: v("leg_masses", k) for k in
                            ("femur", "tibiotarsus", "tarsometatarsus", "foot")},
        sources=sources,
        path=src,
        allow_implausible=allow,
        common_name=names["common_name"],
        toml_values={f"{s}.{k}": x for (s, k), x in values.items()},
    )
