"""What ``avianid info`` reports about a species' model: joints, DOFs, masses, lengths."""

from __future__ import annotations

from pathlib import Path

from ..model.bird import load_bird
from ..model.morphology import Morphology, load_species


def model_info(species: str | Path | Morphology, *, species_dirs=(), allow_implausible: bool = False) -> dict:
    """A species' model summary (JSON-ready).

    species: species name (any of its names, among the bundled species, ``species_dirs``
        and ``AVIANID_SPECIES_PATH``'s; see :mod:`avianid.model.species_search`), species
        TOML path, or a :class:`avianid.model.morphology.Morphology`.
    allow_implausible: accept a TOML's values outside the plausible ranges (as its own
        ``allow_implausible`` key does).
    Lengths are in m, masses in kg, inertias in kg m^2 (about the body CoG, body axes).
    ``body_*``: the body link of the winged model; ``body_*_no_wings``: that of the
    wingless model (the default of ground runs), whose body carries the wings' mass.
    """
    morph = (species if isinstance(species, Morphology) else
             load_species(species, species_dirs=tuple(species_dirs or ()),
                          allow_implausible=allow_implausible))
    perch = load_bird(morph, "perch")
    ground = load_bird(morph, "ground")
    perch_nw = load_bird(morph, "perch", wings=False)
    a, b = morph.body_semi_axes_m
    body = perch.model.inertias[perch.model.getJointId("hip")]
    body_nw = perch_nw.model.inertias[perch_nw.model.getJointId("hip")]  # the wings lumped in
    return {
        "species": morph.name,
        "scientific_name": morph.scientific_name,
        "common_name": morph.common_name,
        "source_file": morph.path,
        "mass_kg": morph.mass_kg,
        "leg_length_max_m": morph.leg_length_max_m,
        "leg_length_max_definition": "femur + tibiotarsus + tarsometatarsus + front toe (digit III)",
        "segment_lengths_m": {"femur": morph.femur_m, "tibiotarsus": morph.tibiotarsus_m,
                              "tarsometatarsus": morph.tarsometatarsus_m,
                              "front_toe": morph.front_toe_x_m, "rear_toe": -morph.rear_toe_x_m,
                              "foot": morph.foot_length_m},
        "joints": list(perch.joint_names),
        "nq_perch": perch.model.nq,
        "nq_ground": ground.model.nq,
        "nq_perch_no_wings": perch_nw.model.nq,
        "nq_ground_no_wings": perch_nw.model.nq + 3,
        "body_semi_axes_m": [a, b],
        "body_mass_kg": body.mass,
        "body_inertia_about_cog_kg_m2": body.inertia.diagonal().tolist(),
        "body_mass_kg_no_wings": body_nw.mass,
        "body_inertia_about_cog_kg_m2_no_wings": body_nw.inertia.diagonal().tolist(),
        "wing_mass_kg_each": morph.wing_mass_kg,
        "wing_length_m": morph.wing_length_m,
        "wing_segment_lengths_m": list(morph.wing_segment_lengths_m),
    }


__all__ = ["model_info"]
