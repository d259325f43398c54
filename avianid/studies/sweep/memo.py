"""What the cases of a sweep share, read once per process: species and trials.

A worker runs case after case on the same species TOML and kinematics file; parsing them
again for every case costs more than a tenth of the case.  Each entry is keyed by
everything the loaded object depends on: the file's path and the SHA-256 of its bytes
(read again for every case, so an edited file is read anew), plus the loader's
arguments (the scales of a morphology; the wings, joint limits and cut-off of a trial).
Callers get a deep copy, never the kept object, so no case can change another's inputs.
Only successful loads are kept: a failing one runs again and raises the same error.
"""

from __future__ import annotations

import copy
import hashlib
from collections import OrderedDict
from collections.abc import Callable, Hashable
from dataclasses import replace
from pathlib import Path
from typing import Any

MEMORY_ENTRIES = 32
"""Most entries of each kind kept (the least recently used go first)."""

_species: OrderedDict[Hashable, Any] = OrderedDict()
_trials: OrderedDict[Hashable, Any] = OrderedDict()


def _file_key(path: Path) -> tuple[str, str] | None:
    """(path, SHA-256 of its bytes), or None when it cannot be read (the loader then says
    why)."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    return str(path), hashlib.sha256(data).hexdigest()


def _remembered(store: OrderedDict, key: Hashable | None, load: Callable[[], Any]):
    if key is None:
        return load()
    if key in store:
        store.move_to_end(key)
    else:
        store[key] = load()
        while len(store) > MEMORY_ENTRIES:
            store.popitem(last=False)
    return copy.deepcopy(store[key])


def species_morphology(species: str, geometric_scale: float, mass_scale: float,
                       allow_implausible: bool = False):
    """The :class:`avianid.model.morphology.Morphology` of a sweep's species value (bundled
    name or TOML path), lengths x ``geometric_scale`` s and masses x ``mass_scale`` k s^3
    (``allow_implausible``: accept values, the scaled ones included, outside the plausible
    bird ranges)."""
    from ...model.morphology import SPECIES_DIR, load_species

    def load():
        morph = load_species(species, allow_implausible=allow_implausible)
        if allow_implausible and not morph.allow_implausible:
            morph = replace(morph, allow_implausible=True)
        if geometric_scale != 1.0 or mass_scale != 1.0:
            morph = morph.scaled(length=geometric_scale, mass=mass_scale * geometric_scale**3)
        return morph

    path = Path(species) if species.endswith(".toml") else SPECIES_DIR / f"{species}.toml"
    file = _file_key(path) if "/" not in species or species.endswith(".toml") else None
    key = None if file is None else (species, file, float(geometric_scale), float(mass_scale),
                                     bool(allow_implausible))
    return _remembered(_species, key, load)


def trial_motion(job: str, kinematics: Path, bird, *, wings: bool, cutoff_hz: float | None):
    """(JointMotion, toe-off time [s] or None) of the kinematics file ``kinematics`` as the
    job reads it for ``bird`` (:func:`avianid.jobs.inputs.job_trial`, which reads only the
    model's joint limits, so the limits are the key, not the model)."""
    from ...jobs.inputs import job_trial

    def load():
        trial = job_trial(job, kinematics, bird, wings=wings, cutoff_hz=cutoff_hz)
        return trial.motion, trial.toe_off_time_s

    file = _file_key(Path(kinematics))
    limits = tuple((name, float(lo), float(hi)) for name, (lo, hi) in bird.joint_limits().items())
    key = None if file is None else (
        job, file, bool(wings), None if cutoff_hz is None else float(cutoff_hz), limits)
    return _remembered(_trials, key, load)


def clear_memory() -> None:
    """Forget every kept species and trial."""
    _species.clear()
    _trials.clear()


__all__ = ["clear_memory", "MEMORY_ENTRIES", "species_morphology", "trial_motion"]
