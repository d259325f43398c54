"""Where the bundled data live: inside the package when installed from a wheel
(``avianid/_data``, ``avianid/_urdf``, mapped from the repository's top-level ``data/`` and
``urdf/`` at build time), beside the package in a source checkout."""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def _bundled(installed: str, checkout: str) -> Path:
    inside = _PACKAGE_DIR / installed
    return inside if inside.is_dir() else _PACKAGE_DIR.parent / checkout


DATA_DIR = _bundled("_data", "data")
"""The bundled data: ``species/``, ``kinematics/``, ``sweeps/``."""
SPECIES_DIR = DATA_DIR / "species"
KINEMATICS_DIR = DATA_DIR / "kinematics"
SWEEPS_DIR = DATA_DIR / "sweeps"
URDF_DIR = _bundled("_urdf", "urdf")
"""The committed URDFs of the bundled species."""
