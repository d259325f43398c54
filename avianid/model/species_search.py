"""Which species TOML a name means: the bundled species plus the user's species directories.

A species is found by any of its names, compared case-, underscore-, hyphen- and
space-insensitively: the ``[species]`` table's ``name``, ``common_name`` and
``scientific_name`` (the binomial), or the TOML file's name without ``.toml``.  The
directories searched, in order: the bundled ``data/species/``, the ``species_dirs`` a
caller gives (``--species-dir DIR``, repeatable), then the directories of the environment
variable :data:`SPECIES_PATH_ENV` (separated by ``os.pathsep``).

A kinematics file's ``species`` metadata may give the binomial, the common name or both
(``Geopelia cuneata (diamond dove)``); :func:`resolve_species` picks the TOML it names, or
checks it against an explicit choice.  Nothing falls back to a default species: a name that
matches nothing, or two different TOMLs, is an error listing what is available and how to
add a species.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .._paths import SPECIES_DIR
from ..errors import InputError, MorphologyError
from .morphology import read_species_toml, species_names

SPECIES_PATH_ENV = "AVIANID_SPECIES_PATH"
"""Environment variable: more species directories, separated by ``os.pathsep``."""

PLACEHOLDER_SPECIES = ("unknown", "unspecified", "none", "n/a", "-")
"""File ``species`` values that name no species (``avianid landmarks`` writes "unknown"):
such a file needs ``--species``, and takes it without a disagreement."""

HOW_TO_ADD = ("to add a species, write its TOML (copy a bundled one, e.g. data/species/"
              "diamond_dove.toml, and give every value a unit and a source) into a directory "
              f"and pass --species-dir DIR (or list the directory in {SPECIES_PATH_ENV}), or "
              "pass --species PATH.toml")


def normalise_name(text: str) -> str:
    """``text`` lower-cased, with runs of spaces, '_' and '-' as one space."""
    return re.sub(r"[\s_\-]+", " ", str(text)).strip().lower()


@dataclass(frozen=True)
class SpeciesEntry:
    """One species TOML found in a species directory (only its ``[species]`` table read)."""

    path: Path
    name: str
    common_name: str
    scientific_name: str

    @property
    def keys(self) -> frozenset[str]:
        """The normalised names this TOML answers to."""
        return frozenset(normalise_name(k) for k in
                         (self.name, self.common_name, self.scientific_name, self.path.stem) if k)

    def describe(self) -> str:
        names = " / ".join(dict.fromkeys(x for x in (self.scientific_name, self.common_name) if x))
        return f"{self.name} ({names}; {self.path})" if names else f"{self.name} ({self.path})"


def env_species_dirs() -> tuple[Path, ...]:
    """The directories listed in :data:`SPECIES_PATH_ENV` (empty entries skipped)."""
    text = os.environ.get(SPECIES_PATH_ENV, "")
    return tuple(Path(p).expanduser() for p in text.split(os.pathsep) if p.strip())


def species_dirs(extra: Iterable[str | Path] = ()) -> tuple[Path, ...]:
    """The directories searched: bundled, ``extra`` (in order), then the environment's;
    each once.  A directory that does not exist is an error naming it."""
    out: list[Path] = []
    seen: set[Path] = set()
    given = [(Path(d).expanduser(), "--species-dir") for d in extra]
    env = [(d, SPECIES_PATH_ENV) for d in env_species_dirs()]
    for d, origin in [(Path(SPECIES_DIR), None), *given, *env]:
        if origin is not None and not d.is_dir():
            raise InputError("species directory not found (or not a directory); give a "
                             "directory holding species TOMLs", source=str(d), field=origin)
        key = d.resolve()
        if key not in seen:
            seen.add(key)
            out.append(d)
    return tuple(out)


def _entry(path: Path) -> SpeciesEntry:
    return SpeciesEntry(path=path, **species_names(read_species_toml(path), path))


def _scan(dirs: Iterable[str | Path]) -> tuple[tuple[SpeciesEntry, ...], tuple[MorphologyError, ...]]:
    """(the readable species TOMLs, the errors of the unreadable ones) in the searched
    directories."""
    entries, problems = [], []
    for d in species_dirs(dirs):
        for p in sorted(Path(d).glob("*.toml")):
            try:
                entries.append(_entry(p))
            except InputError as err:  # MorphologyError, or the file could not be read
                problems.append(err)
    return tuple(entries), tuple(problems)


def species_catalogue(dirs: Iterable[str | Path] = ()) -> tuple[SpeciesEntry, ...]:
    """Every readable species TOML in the searched directories (:func:`species_dirs` of
    ``dirs``); a ``.toml`` there that cannot be read as one is left out (a lookup that
    finds nothing names it, see :func:`find_species`)."""
    return _scan(dirs)[0]


def _unreadable(problems, name: str) -> str:
    """The part of a no-match message about the directories' unreadable ``.toml`` files;
    raises the file's own error when its file name is the name looked for."""
    for err in problems:
        if normalise_name(Path(err.source).stem) == normalise_name(name):
            raise err
    if not problems:
        return ""
    return "; not read as species: " + "; ".join(str(e) for e in problems)


def _available(catalogue) -> str:
    return "available: " + "; ".join(e.describe() for e in catalogue) if catalogue else \
        "no species found"


def _candidates(text: str) -> list[str]:
    """The names a ``species`` text may give: all of it, and with a parenthesis, the parts
    before and inside it ("Geopelia cuneata (diamond dove)")."""
    out = [text]
    m = re.fullmatch(r"\s*([^()]*?)\s*\(([^()]*)\)\s*", text)
    if m:
        out += [m.group(1), m.group(2)]
    return [normalise_name(c) for c in out if normalise_name(c)]


def match_species(text: str, catalogue) -> list[SpeciesEntry]:
    """The distinct entries of ``catalogue`` that ``text`` names (any of its candidates)."""
    names = _candidates(text)
    found: dict[Path, SpeciesEntry] = {}
    for e in catalogue:
        if e.keys & set(names):
            found.setdefault(e.path.resolve(), e)
    return list(found.values())


def is_placeholder(text: str | None) -> bool:
    return text is None or normalise_name(text) in PLACEHOLDER_SPECIES or not normalise_name(text)


def find_species(name: str, dirs: Iterable[str | Path] = (), *, source: str | None = None,
                 field: str = "species") -> Path:
    """The TOML that ``name`` names among the searched species directories.

    Raises :class:`avianid.errors.InputError` (naming ``source`` and ``field``) when it
    names none (listing the available species and how to add one) or two different TOMLs.
    """
    catalogue, problems = _scan(dirs)
    hits = match_species(name, catalogue)
    if len(hits) > 1:
        raise InputError(f"species {name!r} is ambiguous: it names "
                         f"{'; '.join(e.describe() for e in hits)}; pass --species PATH.toml "
                         "(or rename one of them)", source=source, field=field, value=name)
    if not hits:
        unread = _unreadable(problems, name)
        raise InputError(f"species {name!r} matches no species TOML; {_available(catalogue)}"
                         f"{unread}; {HOW_TO_ADD}", source=source, field=field, value=name)
    return hits[0].path


def names_of(morphology) -> frozenset[str]:
    """The normalised names a :class:`~avianid.model.morphology.Morphology` answers to."""
    keys = {morphology.name, getattr(morphology, "common_name", ""), morphology.scientific_name}
    if morphology.path:
        keys.add(Path(morphology.path).stem)
    return frozenset(normalise_name(k) for k in keys if k)


def check_file_species(file_species: str | None, morphology, *, source: str,
                       dirs: Iterable[str | Path] = (), chooser: str = "--species") -> None:
    """Refuse a kinematics file whose ``species`` does not name ``morphology`` (the species
    the caller chose, by ``chooser``: the option or key the fix names); a placeholder
    (:data:`PLACEHOLDER_SPECIES`) or absent value passes."""
    if is_placeholder(file_species):
        return
    if set(_candidates(file_species)) & names_of(morphology):
        return
    hits = match_species(file_species, species_catalogue(dirs))
    other = (f"; it names {'; '.join(e.describe() for e in hits)}" if hits else
             f"; it matches no species TOML either ({HOW_TO_ADD})")
    chosen = f"{morphology.name} ({morphology.path or 'given as a Morphology'})"
    raise InputError(f"the file says species {file_species!r} but the species chosen is "
                     f"{chosen}{other}; drop {chooser} to use the file's species, or fix the "
                     "file's '# species:' line", source=source, field="species",
                     value=file_species)


def resolve_species_path(requested: str | Path | None, file_species: str | None, *,
                         source: str | None, dirs: Iterable[str | Path] = ()) -> str | Path:
    """What to load: ``requested`` (a TOML path, or a name among the searched directories),
    else the species the kinematics file (``source``) names.  The file's species is checked
    against ``requested`` by the caller once loaded (:func:`check_file_species`)."""
    if requested is not None:
        text = str(requested)
        if text.endswith(".toml") or "/" in text or os.sep in text:
            return Path(requested)
        return find_species(text, dirs, source="--species" if source is None else None,
                            field="species")
    if is_placeholder(file_species):
        catalogue = species_catalogue(dirs)
        what = ("gives no species" if file_species is None else
                f"gives species {file_species!r}, which names no species")
        raise InputError(f"the kinematics file {what}: add '# species: <binomial or common "
                         f"name>' to its metadata or pass --species NAME|PATH; "
                         f"{_available(catalogue)}; {HOW_TO_ADD}", source=source,
                         field="species", value=file_species)
    return find_species(file_species, dirs, source=source, field="species")


__all__ = ["HOW_TO_ADD", "PLACEHOLDER_SPECIES", "SPECIES_PATH_ENV", "SpeciesEntry",
           "check_file_species", "env_species_dirs", "find_species", "is_placeholder",
           "match_species", "names_of", "normalise_name", "resolve_species_path",
           "species_catalogue", "species_dirs"]
