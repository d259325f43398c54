"""MuJoCo export of a species model: one MJCF file (:mod:`avianid.model.mjcf`), written whole."""

from __future__ import annotations

from pathlib import Path

from .._files import check_output, replaced_file
from ..errors import InputError
from ..model.mjcf import ROOT_JOINTS, mjcf_tree
from ..model.osim import NEGLIGIBLE_MASS_KG, negligible_mass_links
from ..model.urdf import build_robot
from .inputs import ModelOptions, job_bird


def export_mjcf(out: str | Path, species, model: ModelOptions | None = None, *,
                species_dirs=()) -> dict:
    """Write the MJCF model of ``species`` (a name among the bundled species, ``species_dirs``
    and ``AVIANID_SPECIES_PATH``'s, or a TOML path; ``model`` options as for the jobs) to
    the file ``out`` (replaced in one step: written beside it, then renamed); returns the
    info (file, masses, the negligible mass and its links)."""
    out = Path(out)
    if out.suffix.lower() != ".xml":
        raise InputError("an MJCF file name ends in .xml", source=str(out), field="--out")
    check_output(out, "--out", directory=False)
    bird = job_bird(species, model or ModelOptions(), species_dirs=tuple(species_dirs))
    robot = build_robot(bird.morphology, bird.variant)
    with replaced_file(out) as tmp, open(tmp, "wb") as fh:
        mjcf_tree(robot).write(fh, encoding="utf-8", xml_declaration=False)
    return {"job": "export-mjcf", "out": str(out), "model": robot.name,
            "mass_kg": bird.total_mass_kg, "negligible_mass_kg": NEGLIGIBLE_MASS_KG,
            "negligible_mass_links": list(negligible_mass_links(bird.morphology, bird.variant)),
            "joints": list(ROOT_JOINTS + bird.joint_names)}


__all__ = ["export_mjcf"]
