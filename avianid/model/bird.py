"""URDF -> Pinocchio models (the only caller of ``pin.buildModel*``).

Two kinds of model from one URDF:

* ``"perch"``: fixed base — the foot is welded to the perch at the world origin, the perch
  contact is the TMT joint.  q = the joint angles.
* ``"ground"``: planar floating root at the foot: a composite joint PX, PY, RZ named
  ``root_joint`` giving q[:3] = (x, y, pitch) of the foot frame origin (the TMT joint) in
  the world, with world-frame translation velocities.  With the root held at zero its
  generalised force is the wrench (F_x, F_y, M_z about the TMT joint) that the support
  must supply, which is how :mod:`avianid.dynamics.inverse` computes perch reactions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from .. import conventions as cv
from ..errors import InputError, MorphologyError, UnknownNameError
from .morphology import Morphology, load_species
from .urdf import FRAME_MID_TOE, ModelVariant
from .urdf_cache import cached_urdf_string

KINDS = ("perch", "ground")
ROOT_JOINT = "root_joint"


def planar_root() -> pin.JointModelComposite:
    """The planar root: translations along world x and y, then rotation about z."""
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    return root


@dataclass(frozen=True)
class BirdModel:
    """A Pinocchio model with its data and the frames the toolkit uses.

    ``joint_names``: the non-root joints in q order; ``n_root``: 3 for the ground model,
    0 for the perch.  ``frames``: frame ids of rear_toe, front_toe, perch_contact, body_cog
    and the body link ('body') where present.  ``model`` must be treated as read-only.
    """

    model: pin.Model
    data: pin.Data
    kind: str
    urdf_xml: str = field(repr=False)
    frames: dict[str, int]
    joint_names: tuple[str, ...]
    morphology: Morphology | None = None
    variant: ModelVariant | None = None

    @property
    def n_root(self) -> int:
        return 3 if self.kind == "ground" else 0

    @property
    def total_mass_kg(self) -> float:
        return float(sum(I.mass for I in self.model.inertias))

    def joint_q_index(self, name: str) -> int:
        """Index into q (and v) of a 1-DOF joint."""
        if not self.model.existJointName(name):
            raise UnknownNameError("joint", name, self.joint_names)
        return int(self.model.joints[self.model.getJointId(name)].idx_q)

    def columns_of(self, joint_names, source: str = "trajectory") -> np.ndarray:
        """For each model joint (``joint_names`` order of the model), its index among
        ``joint_names`` of some data (matched by name; extra data columns are ignored,
        a missing model joint is an InputError naming it)."""
        names = list(joint_names)
        missing = [n for n in self.joint_names if n not in names]
        if missing:
            raise InputError(f"the trajectory has no column for model joint(s) "
                             f"{', '.join(missing)}; it has {', '.join(names)}",
                             source=source, field=missing[0])
        return np.array([names.index(n) for n in self.joint_names], dtype=int)

    def joint_limits(self) -> dict[str, tuple[float, float]]:
        """Lower and upper limits [rad] of each non-root joint, from the URDF."""
        lo, hi = self.model.lowerPositionLimit, self.model.upperPositionLimit
        return {n: (float(lo[self.joint_q_index(n)]), float(hi[self.joint_q_index(n)]))
                for n in self.joint_names}

    def configuration(self, joint_q: dict[str, float] | np.ndarray | None = None,
                      root=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Full q from joint angles (dict by name, or array in ``joint_names`` order)."""
        q = np.zeros(self.model.nq)
        if self.n_root:
            q[:3] = root
        if joint_q is None:
            return q
        if isinstance(joint_q, dict):
            for name, value in joint_q.items():
                q[self.joint_q_index(name)] = value
        else:
            joint_q = np.asarray(joint_q, dtype=float)
            if joint_q.shape != (len(self.joint_names),):
                raise InputError(f"expected {len(self.joint_names)} joint angles "
                                 f"({', '.join(self.joint_names)}), got shape {joint_q.shape}",
                                 field="joint_q")
            q[self.n_root:] = joint_q
        return q

    def visual_model(self) -> pin.GeometryModel:
        """The URDF's visual geometry (cylinders, spheres) for viewers."""
        return pin.buildGeomFromUrdfString(self.model, self.urdf_xml, pin.GeometryType.VISUAL)


def _check_finite_inertia(model: pin.Model, morphology: Morphology | None) -> None:
    """InputError (MorphologyError from a species) where the model's mass matrix at its
    neutral posture is not finite: a link far from its joint (a lever of 1e300 m passes
    the URDF but not its square)."""
    data = model.createData()
    M = pin.crba(model, data, pin.neutral(model))
    if np.all(np.isfinite(M)):
        return
    message = ("the model's mass matrix is not finite: a link's mass, inertia or distance from "
               "its joint is far outside a bird's")
    if morphology is not None:
        raise MorphologyError(message + " (check the segment lengths, the body's CoG and "
                              "shoulder offsets, mass.total)", source=morphology.path or morphology.name)
    raise InputError(message, field="urdf")


def build_model(urdf_xml: str, kind: str = "ground", *, morphology: Morphology | None = None,
                variant: ModelVariant | None = None) -> BirdModel:
    """Build the perch or ground model from URDF XML (any URDF whose root link is the foot)."""
    if kind not in KINDS:
        raise UnknownNameError("model kind", kind, KINDS)
    try:
        if kind == "ground":
            model = pin.buildModelFromXML(urdf_xml, planar_root())
            model.names[1] = ROOT_JOINT
        else:
            model = pin.buildModelFromXML(urdf_xml)
    except (RuntimeError, ValueError) as err:
        raise InputError(f"Pinocchio could not build the model: {err}", field="urdf") from err
    model.gravity = pin.Motion(np.array([*cv.GRAVITY_WORLD, 0.0, 0.0, 0.0]))
    first = 2 if kind == "ground" else 1
    for jid in range(first, model.njoints):
        if model.joints[jid].nq != 1:
            raise InputError(f"joint '{model.names[jid]}' has {model.joints[jid].nq} coordinates;"
                             " only 1-DOF joints are supported below the root", field="urdf")
    _check_finite_inertia(model, morphology)
    joint_names = tuple(model.names[j] for j in range(first, model.njoints))
    frames = {}
    for name in (cv.FRAME_REAR_TOE, cv.FRAME_FRONT_TOE, cv.FRAME_PERCH, cv.FRAME_BODY_COG, "body",
                 "foot", FRAME_MID_TOE):
        if model.existFrame(name):
            frames[name] = int(model.getFrameId(name))
    return BirdModel(model=model, data=model.createData(), kind=kind, urdf_xml=urdf_xml,
                     frames=frames, joint_names=joint_names, morphology=morphology,
                     variant=variant)


def load_bird(species: str | Path | Morphology = "guinea_fowl", kind: str = "ground", *,
              wings: bool = True, massive_legs: bool = False, slenderness: float | None = None,
              cog_shift_m: float = 0.0, foot: str = "rigid") -> BirdModel:
    """Load a species' perch or ground model, generated from its morphology.

    ``species``: a bundled species name, a path to a species TOML, or a Morphology.
    Options as :class:`avianid.model.urdf.ModelVariant` (massless legs, the species'
    slenderness and a rigid foot by default, as in the paper).  ``foot="articulated"``
    gives the foot passive ``toe_hallux`` and ``toe_ip`` joints and a ``mid_toe`` contact
    frame; simulate it with passive joints for them
    (:func:`avianid.simulate.articulated_foot_joints`).
    """
    morph = species if isinstance(species, Morphology) else load_species(species)
    variant = ModelVariant(wings=wings, massive_legs=massive_legs, slenderness=slenderness,
                           cog_shift_m=cog_shift_m, foot=foot)
    # the XML from the URDF cache (avianid.model.urdf_cache): yourdfpy only on a miss
    return build_model(cached_urdf_string(morph, variant), kind, morphology=morph, variant=variant)


def load_urdf(path: str | Path, kind: str = "ground") -> BirdModel:
    """Build the perch or ground model of a URDF file (its root link is the foot)."""
    path = Path(path)
    if not path.exists():
        raise InputError("file not found", source=str(path))
    return build_model(path.read_text(encoding="utf-8"), kind)


def com_and_momentum_rate(bird: BirdModel, q: np.ndarray, v: np.ndarray, a: np.ndarray):
    """Whole-body CoM position [m], centroidal momentum and its rate (Pinocchio's
    centroidal algorithms), for cross-checks: returns (com (3,), h_G (6,), dh_G (6,))."""
    m, d = bird.model, bird.data
    pin.computeCentroidalMomentumTimeVariation(m, d, q, v, a)
    return d.com[0].copy(), d.hg.vector.copy(), d.dhg.vector.copy()
