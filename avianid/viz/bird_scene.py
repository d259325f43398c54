"""The bird of a replay as meshcat shapes: bones as capsules with joint spheres, the foot
and toe tips, and the body spheroid, translucent so the legs and wing bones show through.

:func:`bird_shapes` returns the static shapes (each attached to a Pinocchio joint's node)
and the animated joint nodes; a ghost (a compared result) is the same bird in one colour.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE
from ._meshcat import mg
from .palette import BODY_OPACITY, COLOURS
from .shapes import CYLINDER_Y_TO_Z, Node, phong

_JOINT_SPHERE = 1.5  # joint sphere radius [bone radii]
_TOE_SPHERE = 1.8    # toe-tip sphere radius [foot radii]


def _translate(z: float) -> np.ndarray:
    m = np.eye(4)
    m[2, 3] = z
    return m


def _is_wing(name: str) -> bool:
    return any(k in name for k in ("humerus", "forearm", "hand", "wing"))


def bird_shapes(replay, frames: np.ndarray, root: str, ghost_rgb=None, ghost_opacity=0.45):
    """Shapes and joint nodes of ``replay.bird`` on ``frames`` (indices into the replay).

    Returns (shapes, nodes, points, span_z): shapes are (path, meshcat object, 4x4
    placement in the joint's node, extent [m], joint id); nodes the animated joint poses;
    points (F, k, 2) the world extent of every shape but the wing bones on each frame
    (the body's outline, the capsules' padded ends, the spheres' bounding squares; the
    view is framed on the body and legs, a wing beat may reach past it);
    span_z [m] the depth of the bird.  ``ghost_rgb``: draw every shape in this colour with
    ``ghost_opacity`` (a compared result) instead of the bird's colours.
    """
    bird = replay.bird
    model, data = bird.model, bird.data
    morph = bird.morphology
    body_frame = bird.frames.get("body") if morph is not None else None

    def material(name: str, opaque: bool = True):
        if ghost_rgb is not None:
            return phong((*ghost_rgb, ghost_opacity))
        return phong((*COLOURS[name], 1.0 if opaque else BODY_OPACITY))

    shapes, joints = [], set()
    foot_radius = body_path = None
    for go in bird.visual_model().geometryObjects:
        j = int(go.parentJoint)
        joints.add(j)
        path = f"{root}/bird/{model.names[j]}/{go.name}"
        geom = go.geometry
        if body_frame is not None and go.parentFrame == body_frame:
            a, b = morph.body_semi_axes_m
            centre = pin.SE3(np.eye(3), np.array([*morph.cog_from_hip_m, 0.0]))
            placement = (model.frames[body_frame].placement * centre).homogeneous
            body_path = path
            shapes.append((path, mg.Mesh(mg.Ellipsoid([a, b, b]), material("body", False)),
                           placement, a, j))
        elif hasattr(geom, "halfLength") and hasattr(geom, "radius"):
            kind = "wing" if _is_wing(go.name) else "leg"
            r, hl = float(geom.radius), float(geom.halfLength)
            if go.name.startswith("foot"):
                foot_radius = r
            base = go.placement.homogeneous
            shapes.append((path, mg.Mesh(mg.Cylinder(2.0 * hl, r), material(kind)),
                           base @ CYLINDER_Y_TO_Z, hl + r, j))
            for e, z in enumerate((-hl, hl)):  # capsule ends, and a joint sphere at each
                shapes.append((f"{path}_joint{e}",
                               mg.Mesh(mg.Sphere(_JOINT_SPHERE * r),
                                       material("joint" if kind == "leg" else kind)),
                               base @ _translate(z), _JOINT_SPHERE * r, j))
        elif hasattr(geom, "radius"):
            shapes.append((path, mg.Mesh(mg.Sphere(geom.radius), material("leg")),
                           go.placement.homogeneous, geom.radius, j))
    if foot_radius is not None:  # the toe tips, at the rear and front toe contact frames
        for name in (FRAME_REAR_TOE, FRAME_FRONT_TOE):
            fid = bird.frames.get(name)
            if fid is None:
                continue
            frame = model.frames[fid]
            j = int(frame.parentJoint if hasattr(frame, "parentJoint") else frame.parent)
            joints.add(j)
            shapes.append((f"{root}/bird/{model.names[j]}/{name}_tip",
                           mg.Mesh(mg.Sphere(_TOE_SPHERE * foot_radius), material("joint")),
                           frame.placement.homogeneous, _TOE_SPHERE * foot_radius, j))
    f = frames.size
    poses = {j: np.empty((f, 4, 4)) for j in joints}
    for k, i in enumerate(frames):
        pin.forwardKinematics(model, data, replay.q[i])
        for j in joints:
            poses[j][k] = data.oMi[j].homogeneous
    nodes, points = [], []
    span_z = 0.0
    for j in sorted(joints):
        pose = poses[j]
        quat = np.array([pin.Quaternion(m[:3, :3]).coeffs() for m in pose])  # (x, y, z, w)
        if j != 0:
            nodes.append(Node(path=f"{root}/bird/{model.names[j]}", position=pose[:, :3, 3],
                              quaternion=quat))
    ellipse = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    for path, obj, placement, extent, j in shapes:
        if _is_wing(path.rsplit("/", 1)[-1]):
            continue
        if path == body_path:  # the spheroid's outline, not its bounding square
            a, b = morph.body_semi_axes_m
            local = np.stack([a * np.cos(ellipse), b * np.sin(ellipse),
                              np.zeros_like(ellipse), np.ones_like(ellipse)])
            world = poses[j] @ (placement @ local)  # (F, 4, 24)
            points.append(world[:, :2, :].transpose(0, 2, 1))
            continue
        geom = obj.geometry
        if isinstance(geom, mg.Cylinder):  # a capsule: its two ends, padded by its radius
            hl, pad = 0.5 * float(geom.height), float(geom.radiusTop)
            local = np.array([[0.0, -hl, 0.0, 1.0], [0.0, hl, 0.0, 1.0]]).T
        else:  # a sphere
            pad, local = extent, np.array([[0.0, 0.0, 0.0, 1.0]]).T
        centres = poses[j] @ (placement @ local)  # (F, 4, e)
        for dx, dy in ((-pad, -pad), (-pad, pad), (pad, -pad), (pad, pad)):
            points.append(centres[:, :2, :].transpose(0, 2, 1) + [dx, dy])
        span_z = max(span_z, float(np.max(np.abs(centres[:, 2]))) + pad)
    return shapes, nodes, np.concatenate(points, axis=1), span_z


__all__ = ["bird_shapes"]
