"""Checks of the model, motion and run span that both engines share, and the contact law
from a preset name or stiffness (done once, before integrating)."""

from __future__ import annotations

import math
import numbers

import numpy as np
import pinocchio as pin

from ..dynamics.contact import ContactLaw, SpringDamperContact, contact_stiffness
from ..errors import InputError, UnknownNameError


def resolve_contact(contact: ContactLaw | str | float, total_mass_kg: float, n_contacts: int) -> ContactLaw:
    """A contact law from a law, a stiffness preset name or a stiffness [N/m]."""
    if isinstance(contact, (str, numbers.Real)) and not isinstance(contact, bool):
        contact = SpringDamperContact(stiffness_n_per_m=contact_stiffness(contact))
    if not isinstance(contact, ContactLaw):
        raise InputError(
            "contact must be a contact law, a stiffness preset or a number", field="contact", value=contact
        )
    return contact.resolved(total_mass_kg, n_contacts)


def _check_planar_root(model: pin.Model, data: pin.Data) -> None:
    """The first joint must be a planar (x, y, theta) root with world-frame velocities."""
    if model.njoints < 2 or model.joints[1].nq != 3 or model.joints[1].nv != 3:
        raise InputError(
            "the model's first joint must be a planar root (JointModelComposite of PX, PY, RZ)",
            field="root_joint",
        )
    for i in range(2, model.njoints):
        if model.joints[i].nq != 1 or model.joints[i].nv != 1:
            raise InputError("only 1-DOF (revolute / prismatic) joints can be prescribed", field=model.names[i])
        j = i
        while model.parents[j] not in (0, 1):
            j = model.parents[j]
        if model.parents[j] == 0:
            raise InputError("every joint must hang below the root joint", field=model.names[i])
    q = pin.neutral(model)
    v = np.zeros(model.nv)
    q[:3] = (0.3, -0.2, 0.4)
    v[:3] = (1.0, 2.0, 3.0)
    pin.forwardKinematics(model, data, q, v)
    M = data.oMi[1]
    vel = pin.getVelocity(model, data, 1, pin.LOCAL_WORLD_ALIGNED)
    R = np.array([[math.cos(0.4), -math.sin(0.4), 0], [math.sin(0.4), math.cos(0.4), 0], [0, 0, 1]])
    ok = (
        np.allclose(M.translation, (0.3, -0.2, 0.0), atol=1e-12)
        and np.allclose(M.rotation, R, atol=1e-12)
        and np.allclose(vel.linear, (1.0, 2.0, 0.0), atol=1e-12)
        and np.allclose(vel.angular, (0.0, 0.0, 3.0), atol=1e-12)
    )
    if not ok:
        raise InputError(
            "the root joint does not behave as planar (x, y, theta) with "
            "world-frame translation at the root link origin; build it as "
            "JointModelComposite(PX, PY, RZ) with an identity placement",
            field="root_joint",
        )


def _model_mass(model) -> float:
    """Total mass [kg] of a model that must have some."""
    mass = float(pin.computeTotalMass(model))
    if not mass > 0:
        raise InputError("the model has no mass", field="mass", value=mass)
    return mass


def _frame_ids(model, contact_frames) -> list[int]:
    """Frame ids of the contact frames (at least two: rear and front toe), by name."""
    if len(contact_frames) < 2:
        raise InputError("need at least two contact frames (rear and front toe)", field="contact_frames",
                         value=contact_frames)
    ids = []
    for name in contact_frames:
        if not model.existFrame(name):
            raise UnknownNameError("contact frame", name, {f.name for f in model.frames})
        ids.append(int(model.getFrameId(name)))
    return ids


def _body_frame_id(model, body_frame: str | None) -> int | None:
    """Frame id of the body frame whose pitch is reported (None: none)."""
    if body_frame is None:
        return None
    if not model.existFrame(body_frame):
        raise UnknownNameError("body frame", body_frame, {f.name for f in model.frames})
    return int(model.getFrameId(body_frame))


def _motion_columns(motion, times, columns, check_shape: bool):
    """(q, v, a) of ``motion`` at ``times``, columns ``columns`` (in that order), each
    (n, len(columns)); check_shape: also check evaluate()'s shapes (once per run suffices).
    InputError at the first non-finite time."""
    times = np.asarray(times, dtype=float)
    q, v, a = (np.asarray(x, dtype=float) for x in motion.evaluate(times))
    if check_shape:
        shape = (len(times), len(motion.joint_names))
        for name, arr in (("q", q), ("v", v), ("a", a)):
            if arr.shape != shape:
                raise InputError(f"motion.evaluate returned {name} of shape {arr.shape}, expected {shape}",
                                 field=name)
    q, v, a = q[:, columns], v[:, columns], a[:, columns]
    ok = np.isfinite(q).all(1) & np.isfinite(v).all(1) & np.isfinite(a).all(1)
    if not np.all(ok):
        raise InputError(f"the motion is not finite at t = {times[~ok][0]:.6g} s", field="motion")
    return q, v, a


def _run_span(motion, settings) -> tuple[float, float]:
    """(t0, t1) [s] of a run: the settings' span or the motion's, checked to lie in it."""
    t0 = float(motion.t_start if settings.t_start_s is None else settings.t_start_s)
    t1 = float(motion.t_end if settings.t_end_s is None else settings.t_end_s)
    if not (motion.t_start - 1e-12 <= t0 < t1 <= motion.t_end + 1e-12):
        raise InputError(
            f"the run span [{t0}, {t1}] s must lie inside the motion's [{motion.t_start}, {motion.t_end}] s",
            field="t_end_s",
        )
    return t0, t1
