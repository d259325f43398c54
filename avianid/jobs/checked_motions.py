"""The motion check of a ground job, remembered: a motion that passed on a model's geometry
is not sampled and checked again in this process.

:func:`avianid.jobs.inputs.check_motion` samples the motion densely and runs the model's
forward kinematics on it (about as long as the simulation itself in a sweep), yet a sweep
over masses, CoG shifts, stiffnesses or integrators checks the same motion on the same
leg geometry case after case.  The check reads only the model's kinematics (joints,
their placements, limits and q indices, and the support frames), never its inertias, so
the key is a digest of exactly those (:func:`geometry_key`), of the motion's content
(:meth:`avianid.kinematics.trajectory.JointMotion.content_key`) and of the sample count.
Only passes are kept: a failing check runs again and raises the same error, naming the
caller's source.  The whole-body CoM's height above the support depends on the inertias
too, so where the geometry check is remembered it is checked again on its own (on at most
:data:`COM_CHECK_SAMPLES` samples).  A motion with analytic parts, or a model with a joint type whose
parameters the key does not read, is always checked.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict

import numpy as np

from ..model.bird import BirdModel
from .inputs import SUPPORT_FRAMES, SUPPORT_TOLERANCE_M, check_com_above_support, check_motion

COM_CHECK_SAMPLES = 200
"""Samples of the CoM check where the geometry check was remembered."""

MEMORY_ENTRIES = 256
"""Most (geometry, motion, sample count) passes kept (the least recently used go first)."""

# joint types whose motion is fixed by the type; the unaligned ones add their axis, a
# composite its parts (any other type is not keyed: its motions are always checked)
_PLAIN_JOINTS = frozenset(f"JointModel{k}" for k in (
    "RX", "RY", "RZ", "PX", "PY", "PZ", "RUBX", "RUBY", "RUBZ", "Planar", "FreeFlyer",
    "Spherical", "SphericalZYX", "Translation"))
_AXIS_JOINTS = frozenset(("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned",
                          "JointModelRevoluteUnboundedUnaligned"))

_passed: OrderedDict[bytes, None] = OrderedDict()


def _joint_signature(joint) -> tuple | None:
    name = joint.shortname()
    if name in _PLAIN_JOINTS:
        return (name,)
    inner = joint.extract() if hasattr(joint, "extract") else joint
    if name in _AXIS_JOINTS:
        return name, np.asarray(inner.axis, dtype=float).tobytes()
    if name == "JointModelComposite":
        parts = []
        for sub, placement in zip(inner.joints, inner.jointPlacements, strict=True):
            sig = _joint_signature(sub)
            if sig is None:
                return None
            parts.append((sig, placement.homogeneous.tobytes()))
        return name, tuple(parts)
    return None


def geometry_key(bird: BirdModel) -> bytes | None:
    """A digest of what the motion check reads of ``bird`` (bit for bit): its joint names,
    the tree (parents, joint types and axes, placements, q indices), the joint limits and
    the support frames (parent joint and placement); None for a joint type it cannot key.
    Inertias and the other frames are not part of it (a CoG shift keeps the key)."""
    model = bird.model
    h = hashlib.blake2b(digest_size=20)
    h.update(repr((bird.kind, bird.joint_names, model.nq, model.njoints, tuple(model.names),
                   tuple(model.parents), tuple(model.idx_qs), SUPPORT_TOLERANCE_M)).encode())
    for jid in range(model.njoints):
        sig = _joint_signature(model.joints[jid])
        if sig is None:
            return None
        h.update(repr(sig).encode())
        h.update(model.jointPlacements[jid].homogeneous.tobytes())
    h.update(np.asarray(model.lowerPositionLimit, dtype=float).tobytes())
    h.update(np.asarray(model.upperPositionLimit, dtype=float).tobytes())
    for name in SUPPORT_FRAMES:
        fid = bird.frames.get(name)
        if fid is None:
            h.update(f"no {name}".encode())
            continue
        frame = model.frames[fid]
        h.update(repr((name, fid, frame.name, int(frame.parentJoint))).encode())
        h.update(frame.placement.homogeneous.tobytes())
    return h.digest()


def check_motion_once(bird: BirdModel, motion, n_samples: int, source: str) -> None:
    """:func:`avianid.jobs.inputs.check_motion` of ``motion`` sampled at ``n_samples`` evenly
    spaced times over its span, unless the same check passed before in this process."""
    motion_key = motion.content_key()
    geometry = geometry_key(bird) if motion_key is not None else None
    key = (None if geometry is None else
           hashlib.blake2b(motion_key + geometry + repr(int(n_samples)).encode(),
                           digest_size=20).digest())
    if key is not None and key in _passed:
        _passed.move_to_end(key)
        # the geometry passed; the CoM depends on the inertias too (a CoG shift): checked
        # again, on a coarser sampling (a gross error: a CoM in the ground)
        n = min(int(n_samples), COM_CHECK_SAMPLES)
        check_com_above_support(bird, motion.sample(np.linspace(motion.t_start, motion.t_end, n)),
                                source)
        return
    check_motion(bird, motion.sample(np.linspace(motion.t_start, motion.t_end, n_samples)),
                 source)
    if key is not None:
        _passed[key] = None
        while len(_passed) > MEMORY_ENTRIES:
            _passed.popitem(last=False)


def clear_memory() -> None:
    """Forget every remembered pass."""
    _passed.clear()


__all__ = ["check_motion_once", "clear_memory", "geometry_key", "MEMORY_ENTRIES",
           "SUPPORT_FRAMES"]
