"""Inverse dynamics (RNEA) over a trajectory: the support's reaction wrench and joint torques.

For a foot held still (the perch, or a ground foot flat with both toes down) the ground
model's planar root is held at the contact pose with zero velocity and acceleration; RNEA
then returns, in its first three entries, the generalised force the support must supply:
(F_x, F_y) in the world frame and M_z about the root origin (the TMT joint, which is the
perch contact).  For the perch these *are* the gripping force and torque (positive
nose-up).  The remaining entries are the joint torques.

Derived per sample (no further dynamics calls): the whole-body CoM G from
``pin.centerOfMass``; the CoM acceleration a_G = F / m + g (Newton); the rate of angular
momentum about G, T_B = M_c + (r_c - r_G) x F (the reaction is the only external force
with a moment about G).  Tests check these against Pinocchio's centroidal algorithms and
a finite-difference momentum rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..conventions import G
from ..errors import InputError
from ..model.bird import BirdModel


@dataclass(frozen=True)
class Reactions:
    """Support reaction on the bird over time (n samples, nj joints).

    t: (n,) [s].  force_world: (n, 2) F_x, F_y [N].  moment_contact: (n,) M_z about the
    contact point [N m], positive nose-up.  joint_torques: (n, nj) [N m] in
    ``joint_names`` order.  com_position_world: (n, 2) [m]; com_acceleration_world: (n, 2)
    [m/s^2]; angular_momentum_rate: (n,) dL_G/dt about the CoM [N m] (T_B of eq. 4).
    contact_point_world: (2,) [m].  toe_off_time_s: T for t/T (None if unknown).
    """

    t: np.ndarray
    force_world: np.ndarray
    moment_contact: np.ndarray
    joint_torques: np.ndarray
    joint_names: tuple[str, ...]
    com_position_world: np.ndarray
    com_acceleration_world: np.ndarray
    angular_momentum_rate: np.ndarray
    contact_point_world: np.ndarray
    mass_kg: float
    leg_length_max_m: float
    toe_off_time_s: float | None = None

    def __post_init__(self):
        n = self.t.shape[0]
        shapes = {"force_world": (n, 2), "moment_contact": (n,),
                  "joint_torques": (n, len(self.joint_names)), "com_position_world": (n, 2),
                  "com_acceleration_world": (n, 2), "angular_momentum_rate": (n,),
                  "contact_point_world": (2,)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise InputError(f"shape {getattr(self, name).shape}, expected {shape}",
                                 field=name)

    @property
    def weight_n(self) -> float:
        return self.mass_kg * G

    @property
    def force_over_weight(self) -> np.ndarray:
        """(n, 2) F / (m g)."""
        return self.force_world / self.weight_n

    @property
    def torque_normalised(self) -> np.ndarray:
        """(n,) M_z / (m g L_max), positive nose-up."""
        return self.moment_contact / (self.weight_n * self.leg_length_max_m)

    @property
    def t_over_T(self) -> np.ndarray:
        if not self.toe_off_time_s:
            raise InputError("unknown toe-off time T; pass toe_off_time_s", field="toe_off_time_s")
        return self.t / self.toe_off_time_s


def support_reactions(bird: BirdModel, trajectory, *, contact_pose=(0.0, 0.0, 0.0),
                      toe_off_time_s: float | None = None,
                      source: str = "trajectory") -> Reactions:
    """RNEA reactions of a support holding the foot at ``contact_pose`` (x, y, pitch).

    ``bird``: a ground-kind model (planar root).  ``trajectory``: any object with t (n,),
    q, v, a (n, k) and joint_names (k,) — extra columns are ignored, missing model joints
    are an error.
    """
    if bird.kind != "ground":
        raise InputError("support reactions need the ground model (planar root); "
                         "load it with load_bird(..., 'ground')", field="kind", value=bird.kind)
    model, data = bird.model, bird.data
    cols = bird.columns_of(trajectory.joint_names, source)
    t = np.asarray(trajectory.t, dtype=float)
    n = t.shape[0]
    nv = model.nv
    Q = np.zeros((n, nv))
    V = np.zeros((n, nv))
    A = np.zeros((n, nv))
    Q[:, :3] = contact_pose
    Q[:, 3:] = np.asarray(trajectory.q)[:, cols]
    V[:, 3:] = np.asarray(trajectory.v)[:, cols]
    A[:, 3:] = np.asarray(trajectory.a)[:, cols]
    tau = np.empty((n, nv))
    com = np.empty((n, 3))
    rnea, center = pin.rnea, pin.centerOfMass
    for i in range(n):
        tau[i] = rnea(model, data, Q[i], V[i], A[i])
        com[i] = center(model, data, Q[i], False)
    mass = bird.total_mass_kg
    force = tau[:, :2].copy()
    moment = tau[:, 2].copy()
    contact = np.asarray(contact_pose[:2], dtype=float)
    com2 = com[:, :2]
    acc = force / mass + np.array([0.0, -G])
    r = contact - com2
    ldot = moment + r[:, 0] * force[:, 1] - r[:, 1] * force[:, 0]
    morph = bird.morphology
    lmax = morph.leg_length_max_m if morph is not None else float("nan")
    return Reactions(t=t, force_world=force, moment_contact=moment, joint_torques=tau[:, 3:],
                     joint_names=bird.joint_names, com_position_world=com2.copy(),
                     com_acceleration_world=acc, angular_momentum_rate=ldot,
                     contact_point_world=contact, mass_kg=mass, leg_length_max_m=lmax,
                     toe_off_time_s=toe_off_time_s)
