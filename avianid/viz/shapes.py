"""The geometry kernels and flat meshes of the meshcat replay (pure functions; no scene).

meshcat animations animate transforms and properties, not geometry.  Each overlay is
therefore a fixed unit shape whose node transform (position, rotation about z, scale) is
animated: a segment is a unit-length strip scaled along x; an arrow is a strip plus a head
moved to the tip; a sector (any triangle with its apex at G) is the unit right triangle
under the linear map [v1 v2] = U S V^T, written as two nested nodes (U with scale S, then
V^T) because one node can only rotate and scale along its own axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ._meshcat import AnimationClip, AnimationTrack, mg

_MIN_SCALE = 1e-9  # three.js cannot decompose a zero scale; 1e-9 of a unit shape is nothing



def frame_indices(t: np.ndarray, max_frames: int) -> np.ndarray:
    """Indices of at most ``max_frames`` samples, nearest to uniform times over ``t``."""
    n = t.size
    if n <= max_frames:
        return np.arange(n)
    targets = np.linspace(t[0], t[-1], max_frames)
    idx = np.clip(np.searchsorted(t, targets), 1, n - 1)
    idx = np.where(targets - t[idx - 1] <= t[idx] - targets, idx - 1, idx)
    return np.unique(idx)


def quat_z(angle: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions (x, y, z, w) of rotations by ``angle`` [rad] about +z."""
    angle = np.asarray(angle, dtype=float)
    out = np.zeros(angle.shape + (4,))
    out[..., 2] = np.sin(0.5 * angle)
    out[..., 3] = np.cos(0.5 * angle)
    return out


def compose(position, quaternion, scale=(1.0, 1.0, 1.0)) -> np.ndarray:
    """4x4 matrix T R S of a node (three.js order), quaternion (x, y, z, w)."""
    x, y, z, w = quaternion
    rot = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    m = np.eye(4)
    m[:3, :3] = rot * np.asarray(scale, dtype=float)
    m[:3, 3] = position
    return m


def segment_pose(start: np.ndarray, vector: np.ndarray):
    """Node pose that maps the unit strip (x in [0, 1]) onto start -> start + vector.

    ``start``, ``vector`` (F, 2).  Returns position (F, 3), quaternion (F, 4), scale (F, 3),
    visible (F,) -- invisible where the vector is NaN or zero.
    """
    length = np.hypot(vector[:, 0], vector[:, 1])
    visible = np.isfinite(length) & (length > 0.0) & np.all(np.isfinite(start), axis=1)
    angle = np.where(visible, np.arctan2(vector[:, 1], vector[:, 0]), 0.0)
    f = start.shape[0]
    position = np.zeros((f, 3))
    position[:, :2] = np.where(visible[:, None], start, 0.0)
    scale = np.ones((f, 3))
    scale[:, 0] = np.where(visible, np.maximum(length, _MIN_SCALE), _MIN_SCALE)
    return position, quat_z(angle), scale, visible


def arrow_pose(start: np.ndarray, vector: np.ndarray, head_length: float):
    """Poses of an arrow's three nodes: the arrow (at start, along vector), its shaft
    (unit strip scaled to length - head) and its head (unit-length head moved to the end of
    the shaft, shrunk when the arrow is shorter than the head).  The tip is at start +
    vector.  Returns (position, quaternion, visible), shaft_scale, head_position,
    head_scale, each (F, ...).
    """
    position, quaternion, scale, visible = segment_pose(start, vector)
    length = np.where(visible, scale[:, 0], 0.0)
    shaft = np.ones_like(scale)
    shaft[:, 0] = np.maximum(length - head_length, _MIN_SCALE)
    head_position = np.zeros_like(scale)
    head_position[:, 0] = np.maximum(length - head_length, 0.0)
    head_scale = np.ones_like(scale) * np.clip(length / head_length, _MIN_SCALE, 1.0)[:, None]
    return (position, quaternion, visible), shaft, head_position, head_scale


def sector_rays(apex: np.ndarray, edges_rad: np.ndarray, ground_y: float, cap: float):
    """The two rays of each sector, from the apex down to the ground line.

    ``apex`` (F, 2) [m]; ``edges_rad`` (F, 2) edge directions pointing up through the
    apex (the rays are these reversed).  Each ray stops on the ground line y = ground_y,
    or at length ``cap`` if that is shorter.  Returns rays (F, 2, 2) [m] and visible (F,).
    """
    height = apex[:, 1] - ground_y
    sin = np.sin(edges_rad)
    with np.errstate(divide="ignore", invalid="ignore"):
        length = np.where(sin > 0.0, height[:, None] / sin, cap)
    length = np.minimum(length, cap)
    visible = np.all(np.isfinite(edges_rad), axis=1) & (height > 0.0)
    length = np.where(visible[:, None], length, 0.0)
    rays = -length[..., None] * np.stack([np.cos(edges_rad), np.sin(edges_rad)], axis=-1)
    return np.where(visible[:, None, None], rays, 0.0), visible


def triangle_pose(v1: np.ndarray, v2: np.ndarray):
    """Two nested node rotations and a scale that map the unit right triangle
    (0,0), (1,0), (0,1) onto (0,0), v1, v2 (or v2, v1): M = [v1 v2] = U S V^T.

    ``v1``, ``v2`` (F, 2).  Returns parent quaternion (F, 4) (U), parent scale (F, 3) (S),
    child quaternion (F, 4) (V^T).  A degenerate triangle (a line) gets a zero width.
    """
    m = np.stack([v1, v2], axis=-1)  # (F, 2, 2), columns v1, v2
    flip = np.linalg.det(m) < 0.0
    m[flip] = m[flip][:, :, ::-1]  # same triangle, positive orientation
    u, s, vt = np.linalg.svd(m)
    # Make U and V^T rotations: M = U S V^T is unchanged by flipping U's second column
    # with V^T's second row, or V^T's second row alone where the second singular value is 0.
    bad_u = np.linalg.det(u) < 0.0
    u[bad_u, :, 1] *= -1.0
    vt[bad_u, 1, :] *= -1.0
    bad_v = np.linalg.det(vt) < 0.0
    vt[bad_v, 1, :] *= -1.0
    scale = np.ones((m.shape[0], 3))
    scale[:, :2] = np.maximum(s, _MIN_SCALE)
    return (quat_z(np.arctan2(u[:, 1, 0], u[:, 0, 0])), scale,
            quat_z(np.arctan2(vt[:, 1, 0], vt[:, 0, 0])))




@dataclass
class Node:
    """Per-frame pose of one scene node (F frames); None fields are constant defaults."""

    path: str
    position: np.ndarray | None = None
    quaternion: np.ndarray | None = None
    scale: np.ndarray | None = None
    visible: np.ndarray | None = None

    def matrix(self, k: int) -> np.ndarray:
        pos = self.position[k] if self.position is not None else np.zeros(3)
        quat = self.quaternion[k] if self.quaternion is not None else (0.0, 0.0, 0.0, 1.0)
        scale = self.scale[k] if self.scale is not None else np.ones(3)
        return compose(pos, quat, scale)


def hex_colour(rgb) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def overlay_material(rgb, opacity: float = 1.0):
    # transparent: drawn after the opaque bird; depthTest off: never hidden by it.
    return mg.MeshBasicMaterial(color=hex_colour(rgb), transparent=True, opacity=opacity,
                                depthTest=False, depthWrite=False)


def flat_mesh(vertices_xy, faces, rgb, opacity: float = 1.0):
    v = np.zeros((len(vertices_xy), 3))
    v[:, :2] = vertices_xy
    return mg.Mesh(mg.TriangularMeshGeometry(v, np.asarray(faces)),
                   overlay_material(rgb, opacity))


def strip(width: float, rgb, opacity: float = 1.0):
    """Unit-length strip along +x, ``width`` across."""
    h = 0.5 * width
    return flat_mesh([(0, -h), (1, -h), (1, h), (0, h)], [(0, 1, 2), (0, 2, 3)], rgb, opacity)


def disc(radius: float, rgb, segments: int = 24):
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    pts = np.vstack([[0.0, 0.0], radius * np.column_stack([np.cos(ang), np.sin(ang)])])
    faces = [(0, 1 + i, 1 + (i + 1) % segments) for i in range(segments)]
    return flat_mesh(pts, faces, rgb)


def ribbon(points: np.ndarray, width: float, rgb):
    """A polyline of ``width`` as a triangle strip (WebGL lines are always 1 px wide)."""
    d = np.gradient(points, axis=0) if len(points) > 1 else np.array([[1.0, 0.0]])
    norm = np.hypot(d[:, 0], d[:, 1])
    norm[norm == 0.0] = 1.0
    normal = np.column_stack([-d[:, 1], d[:, 0]]) / norm[:, None] * (0.5 * width)
    verts = np.empty((2 * len(points), 2))
    verts[0::2] = points + normal
    verts[1::2] = points - normal
    faces = []
    for i in range(len(points) - 1):
        a = 2 * i
        faces += [(a, a + 1, a + 3), (a, a + 3, a + 2)]
    if not faces:
        return None
    return flat_mesh(verts, faces, rgb)


def phong(rgba):
    """Shaded material; translucent (drawn after the opaque parts, not hiding them) when
    the alpha ``rgba[3]`` is below 1."""
    alpha = float(rgba[3])
    if alpha >= 1.0:
        return mg.MeshPhongMaterial(color=hex_colour(rgba), opacity=1.0)
    return mg.MeshPhongMaterial(color=hex_colour(rgba), opacity=alpha, transparent=True,
                                depthWrite=False)


CYLINDER_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])  # R_x(+90)


def tracks(node: Node, fps: float) -> AnimationClip | None:
    tracks = {}
    for name, jstype, values in (("position", "vector3", node.position),
                                 ("quaternion", "quaternion", node.quaternion),
                                 ("scale", "vector3", node.scale),
                                 ("visible", "boolean", node.visible)):
        if values is None:
            continue
        if np.all(values == values[0]):
            continue  # constant: the static transform / property already holds it
        if jstype == "boolean":
            vals = [bool(v) for v in values]
        else:
            vals = [[float(c) for c in row] for row in values]
        tracks[name] = AnimationTrack(name, jstype, frames=list(range(len(vals))), values=vals)
    if not tracks:
        return None
    return AnimationClip(tracks=tracks, fps=fps)



def sparse_visibility(n_frames: int, k: int, fps: float) -> AnimationClip:
    """A clip showing a node on frame ``k`` of ``n_frames`` only (boolean tracks hold
    their value until the next key, so a few keys suffice).  Its last key is on the last
    frame, so that every clip lasts as long as the animation: a shorter one would loop
    on its own period and show its node again on later frames."""
    keys = {0: k == 0, k: True}
    if k + 1 < n_frames:
        keys[k + 1] = False
    keys[n_frames - 1] = k == n_frames - 1
    frames = sorted(keys)
    return AnimationClip(tracks={"visible": AnimationTrack(
        "visible", "boolean", frames=frames, values=[keys[f] for f in frames])}, fps=fps)


def clamp_vectors(vector: np.ndarray, max_length: float):
    """``vector`` (F, 2) shortened to at most ``max_length``; returns (vectors, clamped (F,))."""
    length = np.hypot(vector[:, 0], vector[:, 1])
    clamped = np.isfinite(length) & (length > max_length)
    factor = np.where(clamped, max_length / np.where(clamped, length, 1.0), 1.0)
    return vector * factor[:, None], clamped
