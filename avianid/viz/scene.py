"""The meshcat scene of a replay, and its self-contained static HTML (no server needed).

:func:`draw_replay` draws a :class:`~avianid.jobs.replay.ReplayData` into any meshcat
``Visualizer`` and loads its animation: the bird (its URDF cylinder visuals, the body as
the ellipsoid with semi-axes (a, b, b) about the geometric centre), and per frame the CoP
(green triangle on the ground), the net acceleration R_P/m from the CoG (black arrow), the
torque-shifted (yellow) and zero-torque (green) stability windows, the ground-force arrows
(red) and the CoM path (blue line).  :func:`static_html` / :func:`write_static_html`
render the same scene into one HTML file that opens offline (meshcat's JavaScript inline).

Design choices (why):

* Everything sits under one node, ``/meshcat/avianid``, rotated by +90 deg about x so that
  the avianid world (y up) appears upright in meshcat's z-up scene, and shifted so the
  bird's motion is centred on the origin -- the orbit controls look at the origin.  The
  camera is orthographic and looks along -z (a true sagittal projection, like the paper's
  figures), so overlays drawn in the plane z = 0 line up with the bird at any depth.
* meshcat animations animate transforms and properties, not geometry.  Each overlay is
  therefore a fixed unit shape whose node transform (position, rotation about z, scale) is
  animated: a segment is a unit-length strip scaled along x; an arrow is a strip plus a
  head moved to the tip; a sector (any triangle with its apex at G) is the unit right
  triangle under the linear map [v1 v2] = U S V^T, written as two nested nodes (U with
  scale S, then V^T) because one node can only rotate and scale along its own axes.
  Undefined frames (NaN) animate ``visible`` to false.
* Overlays use materials with ``depthTest`` off in the transparent pass, so they are drawn
  over the bird (as in the paper); their small z offsets only order them.
* The static page (:mod:`avianid.viz.html_page`) is built from a recording "window" that
  keeps the scene tree like meshcat's server does, and replays the commands synchronously
  in order (meshcat's own ``static_html`` issues one asynchronous ``fetch`` per command,
  whose completion order is not guaranteed).  A few lines of JavaScript re-fit the
  orthographic view on resize.
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..conventions import G
from ..errors import InputError
from ..jobs.replay import ReplayData
from ._meshcat import (
    Animation,
    AnimationClip,
    AnimationTrack,
    meshcat,
    mg,
)
from .html_page import RecordingWindow

ROOT = "avianid"
"""Name of the node (under /meshcat) that holds the whole replay."""

# Colours (RGB in [0, 1]); the paper's: green CoP triangle, black acceleration arrow,
# yellow torque-shifted window, green zero-torque window.
COLOR_COP = (0.05, 0.6, 0.1)
COLOR_ACCELERATION = (0.0, 0.0, 0.0)
COLOR_WINDOW_TORQUE = (1.0, 0.8, 0.0)
COLOR_WINDOW_ZERO_TORQUE = (0.1, 0.7, 0.2)
COLOR_FORCE = (0.85, 0.1, 0.1)
COLOR_COM_PATH = (0.15, 0.3, 0.85)
COLOR_COM_MARKER = (0.1, 0.1, 0.1)
COLOR_GROUND = (0.62, 0.58, 0.52)

_MIN_SCALE = 1e-9  # three.js cannot decompose a zero scale; 1e-9 of a unit shape is nothing
_Z_ORDER = {  # z offsets (in units of the overlay size) that order the overlays, back first
    "window_fill": 0.0, "window_edge": 0.1, "com_path": 0.2, "force": 0.3,
    "acceleration": 0.4, "com_marker": 0.5, "cop": 0.6,
}


@dataclass(frozen=True)
class ReplayStyle:
    """How a replay is drawn and played.

    fps: animation frame rate [1/s]; max_frames: at most this many frames (the replay is
    resampled uniformly in time); loop: repeat the animation forever (else play once).
    acceleration_scale_s2: arrow length per unit net acceleration [m per m/s^2]; None:
    g is drawn 0.4 leg lengths long.  force_scale_m_per_n: ground-force arrow length per
    newton [m/N]; None: acceleration_scale_s2 / mass, so a single support force and the
    acceleration arrow have the same length.  size_m: reference size of markers and
    strips [m]; None: the leg length L_max (or the largest CoM height).
    view_half_height_m: half height of the orthographic view [m]; None: fit the motion.
    """

    fps: float = 30.0
    max_frames: int = 200
    loop: bool = True
    acceleration_scale_s2: float | None = None
    force_scale_m_per_n: float | None = None
    size_m: float | None = None
    view_half_height_m: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise InputError("must be positive", field="fps", value=self.fps)
        if (isinstance(self.max_frames, bool) or not isinstance(self.max_frames, (int, np.integer))
                or self.max_frames < 1):
            raise InputError("must be a positive integer", field="max_frames",
                             value=self.max_frames)
        for name in ("acceleration_scale_s2", "force_scale_m_per_n", "size_m",
                     "view_half_height_m"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InputError("must be positive (or None for automatic)", field=name,
                                 value=value)


# --------------------------------------------------------------------------- pure kernels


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


# --------------------------------------------------------------------------- scene graph


@dataclass
class _Node:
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


def _hex(rgb) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def _overlay_material(rgb, opacity: float = 1.0):
    # transparent: drawn after the opaque bird; depthTest off: never hidden by it.
    return mg.MeshBasicMaterial(color=_hex(rgb), transparent=True, opacity=opacity,
                                depthTest=False, depthWrite=False)


def _flat_mesh(vertices_xy, faces, rgb, opacity: float = 1.0):
    v = np.zeros((len(vertices_xy), 3))
    v[:, :2] = vertices_xy
    return mg.Mesh(mg.TriangularMeshGeometry(v, np.asarray(faces)),
                   _overlay_material(rgb, opacity))


def _strip(width: float, rgb, opacity: float = 1.0):
    """Unit-length strip along +x, ``width`` across."""
    h = 0.5 * width
    return _flat_mesh([(0, -h), (1, -h), (1, h), (0, h)], [(0, 1, 2), (0, 2, 3)], rgb, opacity)


def _disc(radius: float, rgb, segments: int = 24):
    ang = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    pts = np.vstack([[0.0, 0.0], radius * np.column_stack([np.cos(ang), np.sin(ang)])])
    faces = [(0, 1 + i, 1 + (i + 1) % segments) for i in range(segments)]
    return _flat_mesh(pts, faces, rgb)


def _ribbon(points: np.ndarray, width: float, rgb):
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
    return _flat_mesh(verts, faces, rgb)


def _phong(rgba):
    return mg.MeshPhongMaterial(color=_hex(rgba), opacity=float(rgba[3]))


_CYLINDER_Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])  # R_x(+90)


@dataclass(frozen=True)
class _Layout:
    center: np.ndarray      # (2,) world point shown at the origin [m]
    half_width: float       # [m]
    half_height: float      # [m]
    depth: float            # camera distance [m]


def _layout(points: np.ndarray, span_z: float, style: ReplayStyle, aspect: float = 4 / 3):
    lo, hi = np.nanmin(points, axis=0), np.nanmax(points, axis=0)
    center = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo) * 1.15 + 1e-6
    hh = max(half[1], half[0] / aspect)
    if style.view_half_height_m is not None:
        hh = style.view_half_height_m
    depth = 10.0 * max(hh * aspect, span_z, 1e-3)
    return _Layout(center=center, half_width=hh * aspect, half_height=hh, depth=depth)


def _bird_nodes(replay: ReplayData, frames: np.ndarray, root: str):
    """Static shapes (path, object, joint_M_shape, extent, joint id) and animated joint nodes of the bird,
    plus points for framing the view.  Returns (shapes, nodes, points (k, 2), span_z)."""
    bird = replay.bird
    model, data = bird.model, bird.data
    gmodel = bird.visual_model()
    morph = bird.morphology
    body_frame = bird.frames.get("body") if morph is not None else None
    shapes, joints = [], set()
    for go in gmodel.geometryObjects:
        j = int(go.parentJoint)
        joints.add(j)
        path = f"{root}/bird/{model.names[j]}/{go.name}"
        geom = go.geometry
        rgba = np.asarray(go.meshColor, dtype=float)
        if body_frame is not None and go.parentFrame == body_frame:
            a, b = morph.body_semi_axes_m
            centre = pin.SE3(np.eye(3), np.array([*morph.cog_from_hip_m, 0.0]))
            placement = (model.frames[body_frame].placement * centre).homogeneous
            shapes.append((path, mg.Mesh(mg.Ellipsoid([a, b, b]), _phong(rgba)), placement,
                           a, j))
        elif hasattr(geom, "halfLength") and hasattr(geom, "radius"):
            obj = mg.Mesh(mg.Cylinder(2.0 * geom.halfLength, geom.radius), _phong(rgba))
            shapes.append((path, obj, go.placement.homogeneous @ _CYLINDER_Y_TO_Z,
                           geom.halfLength + geom.radius, j))
        elif hasattr(geom, "radius"):
            shapes.append((path, mg.Mesh(mg.Sphere(geom.radius), _phong(rgba)),
                           go.placement.homogeneous, geom.radius, j))
        # other geometry types do not occur in avianid URDFs; they are skipped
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
        node = _Node(path=f"{root}/bird/{model.names[j]}", position=pose[:, :3, 3],
                     quaternion=quat)
        if j != 0:
            nodes.append(node)
    for _path, _obj, placement, extent, j in shapes:
        centre = poses[j] @ placement[:, 3]  # (F, 4) shape centre in the world
        for s in (-extent, extent):
            points.append(centre[:, :2] + s)
        span_z = max(span_z, float(np.max(np.abs(centre[:, 2]))) + extent)
    return shapes, nodes, np.vstack(points), span_z


def _tracks(node: _Node, fps: float) -> AnimationClip | None:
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


def draw_replay(vis, replay: ReplayData, style: ReplayStyle | None = None) -> dict:
    """Draw ``replay`` into a meshcat ``Visualizer`` and load (and play) its animation.

    Replaces any earlier replay in that visualizer.  Returns a summary: the frame
    indices into the replay that were animated, the frame rate, and the view
    (centre, half width and height [m]).
    """
    style = style or ReplayStyle()
    if not isinstance(replay, ReplayData):
        raise InputError(f"expected a ReplayData, got {type(replay).__name__}", field="replay")
    frames = frame_indices(replay.t, int(style.max_frames))
    f = frames.size
    bird = replay.bird
    morph = bird.morphology
    size = style.size_m or (morph.leg_length_max_m if morph is not None
                            else float(np.max(replay.com_world[:, 1] - replay.ground_y_m)))
    mass = bird.total_mass_kg
    acc_scale = style.acceleration_scale_s2 or 0.4 * size / G
    force_scale = style.force_scale_m_per_n or acc_scale / mass
    strip_w, head_len, marker = 0.012 * size, 0.07 * size, 0.06 * size
    shapes, nodes, points, span_z = _bird_nodes(replay, frames, ROOT)
    com_all = replay.com_world
    contacts = replay.contact_points_world[frames].reshape(-1, 2)
    layout = _layout(np.vstack([points, com_all, contacts[np.all(np.isfinite(contacts), 1)],
                                [[com_all[0, 0], replay.ground_y_m]]]), span_z, style)
    statics = []  # (path, object, 4x4 transform)

    def z_of(kind: str) -> float:
        return _Z_ORDER[kind] * size * 0.01

    # Ground: a slab whose top is the ground line, wide enough to zoom out.
    gw = 6.0 * layout.half_width
    gh = 0.25 * layout.half_height
    ground = mg.Mesh(mg.Box([gw, gh, 2.0 * max(span_z, size)]),
                     mg.MeshLambertMaterial(color=_hex(COLOR_GROUND)))
    statics.append((f"{ROOT}/ground", ground,
                    compose([layout.center[0], replay.ground_y_m - 0.5 * gh, 0.0],
                            (0, 0, 0, 1))))
    # CoM path (all samples, thinned to at most 2000 points).
    step = max(1, com_all.shape[0] // 2000)
    ribbon = _ribbon(com_all[::step], 0.6 * strip_w, COLOR_COM_PATH)
    if ribbon is not None:
        statics.append((f"{ROOT}/com_path", ribbon,
                        compose([0, 0, z_of("com_path")], (0, 0, 0, 1))))

    com = replay.com_world[frames]
    # Stability windows: filled sector + its two edges.
    cap = 3.0 * float(np.max(np.maximum(com_all[:, 1] - replay.ground_y_m, 0.0))) + 1e-9
    for name, edges, rgb, opacity in (
            ("window_zero_torque", replay.window_zero_torque_rad[frames],
             COLOR_WINDOW_ZERO_TORQUE, 0.35),
            ("window_torque", replay.window_torque_rad[frames], COLOR_WINDOW_TORQUE, 0.45)):
        rays, visible = sector_rays(com, edges, replay.ground_y_m, cap)
        pq, ps, cq = triangle_pose(rays[:, 0], rays[:, 1])
        pos = np.column_stack([com, np.full(f, z_of("window_fill"))])
        nodes.append(_Node(f"{ROOT}/{name}/fill", position=pos, quaternion=pq, scale=ps,
                           visible=visible))
        nodes.append(_Node(f"{ROOT}/{name}/fill/v", quaternion=cq))
        statics.append((f"{ROOT}/{name}/fill/v/shape",
                        _flat_mesh([(0, 0), (1, 0), (0, 1)], [(0, 1, 2)], rgb, opacity),
                        np.eye(4)))
        for e in (0, 1):
            p, q, s, vis_e = segment_pose(com, rays[:, e])
            p[:, 2] = z_of("window_edge")
            path = f"{ROOT}/{name}/edge{e}"
            nodes.append(_Node(path, position=p, quaternion=q, scale=s,
                               visible=vis_e & visible))
            statics.append((f"{path}/shape", _strip(strip_w, rgb), np.eye(4)))

    def add_arrow(path: str, start, vector, rgb, kind: str):
        (p, q, visible), shaft, head_p, head_s = arrow_pose(start, vector, head_len)
        p[:, 2] = z_of(kind)
        nodes.append(_Node(path, position=p, quaternion=q, visible=visible))
        nodes.append(_Node(f"{path}/shaft", scale=shaft))
        nodes.append(_Node(f"{path}/head", position=head_p, scale=head_s))
        statics.append((f"{path}/shaft/shape", _strip(2.0 * strip_w, rgb), np.eye(4)))
        hw = 0.45 * head_len
        statics.append((f"{path}/head/shape",
                        _flat_mesh([(0, -hw), (head_len, 0), (0, hw)], [(0, 1, 2)], rgb),
                        np.eye(4)))

    for c in range(replay.n_contacts):
        add_arrow(f"{ROOT}/force{c}", replay.contact_points_world[frames, c],
                  replay.contact_forces_world[frames, c] * force_scale, COLOR_FORCE, "force")
    add_arrow(f"{ROOT}/acceleration", com, replay.acceleration_world[frames] * acc_scale,
              COLOR_ACCELERATION, "acceleration")
    nodes.append(_Node(f"{ROOT}/com_marker",
                       position=np.column_stack([com, np.full(f, z_of("com_marker"))])))
    statics.append((f"{ROOT}/com_marker/shape", _disc(0.35 * marker, COLOR_COM_MARKER),
                    np.eye(4)))
    cop = replay.cop_world[frames]
    cop_ok = np.all(np.isfinite(cop), axis=1)
    nodes.append(_Node(f"{ROOT}/cop",
                       position=np.column_stack([np.where(cop_ok[:, None], cop, 0.0),
                                                 np.full(f, z_of("cop"))]),
                       visible=cop_ok))
    statics.append((f"{ROOT}/cop/shape",
                    _flat_mesh([(0, 0), (-0.5 * marker, -0.85 * marker),
                                (0.5 * marker, -0.85 * marker)], [(0, 1, 2)], COLOR_COP),
                    np.eye(4)))

    # ---- send: viewer defaults, camera, root, shapes, frame-0 poses, animation
    vis[ROOT].delete()
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("visible", False)
    hw, hh = layout.half_width, layout.half_height
    vis["/Cameras/default"].set_transform(np.eye(4))
    vis["/Cameras/default/rotated"].set_object(
        mg.OrthographicCamera(-hw, hw, hh, -hh, 0.01 * layout.depth, 10.0 * layout.depth))
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.0, 0.0, layout.depth])
    root_tf = _CYLINDER_Y_TO_Z.copy()  # R_x(+90): avianid y up -> meshcat z up
    root_tf[:3, 3] = root_tf[:3, :3] @ np.array([-layout.center[0], -layout.center[1], 0.0])
    vis[ROOT].set_transform(root_tf)
    for path, obj, placement, _extent, _joint in shapes:
        vis[path].set_object(obj)
        vis[path].set_transform(placement)
    for path, obj, tf in statics:
        vis[path].set_object(obj)
        vis[path].set_transform(tf)
    anim = Animation(default_framerate=style.fps)
    for node in nodes:
        vis[node.path].set_transform(node.matrix(0))
        if node.visible is not None:
            vis[node.path].set_property("visible", bool(node.visible[0]))
        clip = _tracks(node, style.fps)
        if clip is not None:
            anim.clips[vis[node.path].path] = clip
    if anim.clips:
        vis.set_animation(anim, play=True,
                          repetitions=float("inf") if style.loop else 1)
    return {"frames": frames, "fps": style.fps, "center_m": layout.center,
            "half_width_m": hw, "half_height_m": hh}


def static_html(replay: ReplayData, style: ReplayStyle | None = None) -> str:
    """The replay as one self-contained HTML page (about 1-2 MB; opens offline)."""
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    summary = draw_replay(vis, replay, style)
    window.title = replay.label
    window.view_half_size_m = (float(summary["half_width_m"]), float(summary["half_height_m"]))
    return vis.static_html()


def write_static_html(replay: ReplayData, path: str | os.PathLike,
                      style: ReplayStyle | None = None) -> Path:
    """Write :func:`static_html` to ``path`` atomically (a temporary file in the same
    directory, then renamed), so a reader never sees half a page.  Returns the path."""
    path = Path(path)
    if not path.parent.is_dir():
        raise InputError("directory does not exist", source=str(path.parent), field="path")
    text = static_html(replay, style)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; a replay is meant to be shared
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
