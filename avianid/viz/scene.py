"""The meshcat scene of a replay, and its self-contained static HTML (no server needed).

:func:`draw_replay` draws a :class:`~avianid.jobs.replay.ReplayData` into any meshcat
``Visualizer`` and loads its animation: the bird (:mod:`avianid.viz.bird_scene`: bones as
capsules with joint spheres, foot and toe tips, the body spheroid translucent), what it
stands on (a ground plane, or a perch cylinder of the trial's diameter), and per frame the
CoP (green triangle), the support reaction drawn at the CoP (red arrow) and the net
acceleration R_P/m at the CoG (black arrow), the torque-shifted (yellow) and zero-torque
(green) stability windows and the CoM trail (magenta).  Both arrows follow one rule
(:mod:`avianid.viz.palette`: one body weight, or g, is L_max/6 long; clamped at 0.4 L_max
with a cross bar).  A legend and a time readout (t, t/T) are drawn into the scene, so the
live viewer and the static page show them alike.  ``ghosts``: other results drawn in the
same scene as single-colour translucent birds with their CoM trails, labelled, on one
time line.  :func:`static_html` / :func:`write_static_html` render the scene into one
HTML file that opens offline (meshcat's JavaScript inline).

Design choices (why):

* Everything sits under one node, ``/meshcat/avianid``, rotated by +90 deg about x so that
  the avianid world (y up) appears upright in meshcat's z-up scene, and shifted so the
  framed box is centred on the origin -- the orbit controls look at the origin.  The
  camera is orthographic and looks along -z (a side view, a true sagittal projection like
  the paper's figures); the box holds the body and legs, the CoM trail and the arrows on
  every frame of the stance (:func:`view_end_time`), not the flight: a ground jump climbs
  several body heights, and a view holding all of it would leave the bird a few per cent
  of the frame.  The legend (top left, else bottom left) and the time readout (top right)
  go into corners the motion leaves free, the view sliding sideways within its slack to
  make room; else into a band above the motion.
* Overlays use materials with ``depthTest`` off in the transparent pass, so they are drawn
  over the bird (as in the paper); their small z offsets only order them.
* The static page (:mod:`avianid.viz.html_page`) replays the recorded commands in order.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import replaced_file
from ..conventions import G
from ..errors import InputError
from ..jobs.replay import ReplayData
from ._meshcat import Animation, meshcat, mg
from .bird_scene import bird_shapes
from .html_page import RecordingWindow
from .labels import image_plane, legend_png, readout_text, text_png
from .palette import (
    ARROW_CLAMP,
    ARROW_LENGTH_PER_WEIGHT,
    COLOURS,
    DEFAULT_PERCH_DIAMETER_M,
    GHOST_COLOURS,
    GHOST_OPACITY,
    perch_legend,
)
from .shapes import (  # noqa: F401  (the kernels are part of this module's interface)
    CYLINDER_Y_TO_Z,
    Node,
    arrow_pose,
    clamp_vectors,
    compose,
    disc,
    flat_mesh,
    frame_indices,
    hex_colour,
    quat_z,
    ribbon,
    sector_rays,
    segment_pose,
    sparse_visibility,
    strip,
    tracks,
    triangle_pose,
)

ROOT = "avianid"
"""Name of the node (under /meshcat) that holds the whole replay."""

_Z_ORDER = {  # z offsets (in units of the overlay size) that order the overlays, back first
    "window_fill": 0.0, "window_edge": 0.1, "com_path": 0.2, "force": 0.3,
    "acceleration": 0.4, "com_marker": 0.5, "cop": 0.6, "text": 0.9,
}


@dataclass(frozen=True)
class ReplayStyle:
    """How a replay is drawn and played.

    fps: animation frame rate [1/s] (when ``speed`` is None); max_frames: at most this
    many frames (the replay is resampled uniformly in time); loop: repeat the animation
    forever (else play once).  speed: playback speed as a fraction of real time (0.1: ten
    times slower than the bird); None: ``fps`` frames per second.
    acceleration_scale_s2: arrow length per unit net acceleration [m per m/s^2]; None:
    g is drawn L_max/6 long.  force_scale_m_per_n: support-reaction arrow length per
    newton [m/N]; None: acceleration_scale_s2 / mass (one body weight is L_max/6 long).
    arrow_clamp_m: longest arrow [m]; None: 0.4 L_max.  size_m: reference size of
    markers and strips [m]; None: the leg length L_max (or the largest CoM height).
    view_half_height_m: half height of the orthographic view [m]; None: fit the motion.
    """

    fps: float = 30.0
    max_frames: int = 200
    loop: bool = True
    acceleration_scale_s2: float | None = None
    force_scale_m_per_n: float | None = None
    size_m: float | None = None
    view_half_height_m: float | None = None
    speed: float | None = None
    arrow_clamp_m: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise InputError("must be positive", field="fps", value=self.fps)
        if (isinstance(self.max_frames, bool) or not isinstance(self.max_frames, (int, np.integer))
                or self.max_frames < 1):
            raise InputError("must be a positive integer", field="max_frames",
                             value=self.max_frames)
        for name in ("acceleration_scale_s2", "force_scale_m_per_n", "size_m",
                     "view_half_height_m", "speed", "arrow_clamp_m"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InputError("must be positive (or None for automatic)", field=name,
                                 value=value)


@dataclass(frozen=True)
class _Layout:
    center: np.ndarray      # (2,) world point shown at the origin [m]
    half_width: float       # [m]
    half_height: float      # [m]
    depth: float            # camera distance [m]


def _layout(points: np.ndarray, span_z: float, style: ReplayStyle, top_band: float = 0.0,
            aspect: float = 4 / 3) -> _Layout:
    """The box holding ``points`` with a margin, plus a band of ``top_band`` [fraction of
    its height] above them for the legend, widened to ``aspect``."""
    pts = points[np.all(np.isfinite(points), axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * 1.04 + 1e-6
    lo, hi = mid - half, mid + half + np.array([0.0, top_band * 2 * half[1]])
    center = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo)
    hh = max(half[1], half[0] / aspect)
    if style.view_half_height_m is not None:
        hh = style.view_half_height_m
    depth = 10.0 * max(hh * aspect, span_z, 1e-3)
    return _Layout(center=center, half_width=hh * aspect, half_height=hh, depth=depth)


_LEGEND_W = 0.34   # legend width [view width]
_READOUT_W = 0.3   # time readout width [view width]
_READOUT_H = 0.15  # readout and title height [view half height]


def _place_text(pts: np.ndarray, span_z: float, style: ReplayStyle,
                legend_aspect: float) -> tuple[_Layout, float, bool]:
    """The view, the legend width [m] and whether the legend sits at the bottom: the time
    readout goes into the view's top right corner and the legend into its top (else
    bottom) left corner when nothing is drawn there -- the view slides sideways within
    its slack to make room, nearest the centre first --, else both go into a band above
    the motion."""
    fin = pts[np.all(np.isfinite(pts), axis=1)]
    layout = _layout(fin, span_z, style)
    hw, hh = layout.half_width, layout.half_height
    lw = _LEGEND_W * 2 * hw
    lh = lw * legend_aspect * 1.1
    rw, rh = _READOUT_W * 2 * hw * 1.05, _READOUT_H * hh
    top, bottom = layout.center[1] + hh, layout.center[1] - hh
    slack = max(hw - 0.5 * float(np.ptp(fin[:, 0])) * 1.04, 0.0)
    for at_bottom in (False, True):
        for dx in sorted(np.linspace(-slack, slack, 41), key=abs):
            x0 = layout.center[0] + dx - hw
            x1 = x0 + 2 * hw
            in_legend = fin[:, 0] < x0 + lw * 1.05
            in_legend &= (fin[:, 1] < bottom + lh) if at_bottom else (fin[:, 1] > top - lh)
            if not np.any(in_legend | ((fin[:, 0] > x1 - rw) & (fin[:, 1] > top - rh))):
                return _Layout(center=layout.center + [dx, 0.0], half_width=hw,
                               half_height=hh, depth=layout.depth), lw, at_bottom
    content_h = float(np.ptp(fin[:, 1])) * 1.04
    band = _layout(fin, span_z, style, top_band=lh / max(content_h, 1e-9))
    return band, min(_LEGEND_W * 2 * band.half_width, lw), False

def _timeline(replays, style: ReplayStyle):
    """Times shown (F,) and, per replay, the sample index drawn on each (F,): a single
    replay keeps its nearest-to-uniform samples; several share one uniform time line,
    each holding its first / last sample outside its own span."""
    if len(replays) == 1:
        frames = frame_indices(replays[0].t, int(style.max_frames))
        return replays[0].t[frames], [frames]
    t0 = min(r.t[0] for r in replays)
    t1 = max(r.t[-1] for r in replays)
    n = min(int(style.max_frames), max(r.n_frames for r in replays))
    times = np.linspace(t0, t1, max(n, 1))
    out = []
    for r in replays:
        idx = np.clip(np.searchsorted(r.t, times), 1, max(r.n_frames - 1, 1))
        if r.n_frames == 1:
            out.append(np.zeros(times.size, dtype=int))
            continue
        idx = np.where(times - r.t[idx - 1] <= r.t[idx] - times, idx - 1, idx)
        out.append(idx)
    return times, out


def _arrow_shapes(statics, nodes, path, start, vector, rgb, z, strip_w, head_len, clamp_m):
    """An arrow from ``start`` along ``vector`` (F, 2), clamped at ``clamp_m`` with a cross
    bar near the tip when clamped.  Returns the tips (F, 2)."""
    vector, clamped = clamp_vectors(vector, clamp_m)
    (p, q, visible), shaft, head_p, head_s = arrow_pose(start, vector, head_len)
    p[:, 2] = z
    nodes.append(Node(path, position=p, quaternion=q, visible=visible))
    nodes.append(Node(f"{path}/shaft", scale=shaft))
    nodes.append(Node(f"{path}/head", position=head_p, scale=head_s))
    statics.append((f"{path}/shaft/shape", strip(2.0 * strip_w, rgb), np.eye(4)))
    hw = 0.45 * head_len
    statics.append((f"{path}/head/shape",
                    flat_mesh([(0, -hw), (head_len, 0), (0, hw)], [(0, 1, 2)], rgb), np.eye(4)))
    bar_pos = np.zeros_like(head_p)
    bar_pos[:, 0] = np.maximum(head_p[:, 0] - 0.6 * head_len, 0.0)
    nodes.append(Node(f"{path}/clamp", position=bar_pos, visible=clamped & visible))
    bw = 0.8 * head_len
    statics.append((f"{path}/clamp/shape",
                    flat_mesh([(-0.12 * head_len, -bw), (0.12 * head_len, -bw),
                               (0.12 * head_len, bw), (-0.12 * head_len, bw)],
                              [(0, 1, 2), (0, 2, 3)], rgb), np.eye(4)))
    return np.where(visible[:, None], start + vector, np.nan), clamped

def view_end_time(replay: ReplayData) -> float:
    """The last time [s] the view is framed on, the end of the stance: the last sample
    with a loaded contact, or (contacts that never unload, e.g. a perch grip) the toe-off
    time T; the whole replay when neither is known.  In flight the bird may rise out of
    the view through its top (a ground jump climbs several body heights)."""
    t = replay.t
    t_end = float(t[-1])
    if replay.n_contacts:
        f = replay.contact_forces_world
        loaded = np.any(np.all(np.isfinite(f), axis=2)
                        & (np.hypot(f[..., 0], f[..., 1]) > 0), axis=1)
        if loaded.any() and not loaded[-1]:
            return float(t[np.nonzero(loaded)[0][-1]])
        if replay.toe_off_time_s is not None:
            return min(t_end, replay.toe_off_time_s)
    return t_end


def draw_replay(vis, replay: ReplayData, style: ReplayStyle | None = None, *,
                ghosts=()) -> dict:
    """Draw ``replay`` into a meshcat ``Visualizer`` and load (and play) its animation.

    ``ghosts``: other :class:`ReplayData` drawn in the same scene as translucent birds in
    distinct colours (:data:`avianid.viz.palette.GHOST_COLOURS`) with their CoM trails,
    labelled in the legend, on one time line.  Replaces any earlier replay in that
    visualizer.  Returns a summary: the frame indices into the replay that were animated,
    the times shown, the frame rate, the view (centre, half width and height [m]), the
    arrow scales and whether each arrow was clamped on each frame.
    """
    style = style or ReplayStyle()
    replays = [replay, *ghosts]
    for r in replays:
        if not isinstance(r, ReplayData):
            raise InputError(f"expected a ReplayData, got {type(r).__name__}", field="replay")
    if len(ghosts) > len(GHOST_COLOURS):
        raise InputError(f"at most {len(GHOST_COLOURS) + 1} results in one scene",
                         field="replay", value=len(replays))
    times, all_frames = _timeline(replays, style)
    frames = all_frames[0]
    f = frames.size
    bird = replay.bird
    morph = bird.morphology
    size = style.size_m or (morph.leg_length_max_m if morph is not None
                            else float(np.max(replay.com_world[:, 1] - replay.ground_y_m)))
    mass = bird.total_mass_kg
    acc_scale = style.acceleration_scale_s2 or ARROW_LENGTH_PER_WEIGHT * size / G
    force_scale = style.force_scale_m_per_n or acc_scale / mass
    clamp_m = style.arrow_clamp_m or ARROW_CLAMP * size
    strip_w, head_len, marker = 0.012 * size, 0.07 * size, 0.06 * size
    speed = style.speed
    span_t = float(times[-1] - times[0])
    fps = style.fps if speed is None or span_t <= 0 or f < 2 else speed * (f - 1) / span_t
    shapes, nodes, points, span_z = bird_shapes(replay, frames, ROOT)
    statics = []  # (path, object, 4x4 transform)
    legend_rows = []
    t_view = max(view_end_time(r) for r in replays)
    view = times <= t_view + 1e-12  # the frames the view is framed on

    def z_of(kind: str) -> float:
        return _Z_ORDER[kind] * size * 0.01

    com_all = replay.com_world
    com = com_all[frames]
    frame_points = [points[view], com[view], com_all[replay.t <= t_view + 1e-12]]
    for g, (ghost, gframes) in enumerate(zip(ghosts, all_frames[1:], strict=True)):
        name, rgb = GHOST_COLOURS[g]
        gs, gn, gp, gz = bird_shapes(ghost, gframes, f"{ROOT}/ghost{g}", ghost_rgb=rgb,
                                     ghost_opacity=GHOST_OPACITY)
        shapes += gs
        nodes += gn
        span_z = max(span_z, gz)
        frame_points += [gp[view], ghost.com_world[gframes][view]]
        trail = ribbon(ghost.com_world[::max(1, ghost.n_frames // 2000)], 0.6 * strip_w, rgb)
        if trail is not None:
            statics.append((f"{ROOT}/ghost{g}/com_path", trail,
                            compose([0, 0, z_of("com_path")], (0, 0, 0, 1))))
        legend_rows.append((rgb, f"{name}: {ghost.label}"))

    # CoM trail (all samples, thinned to at most 2000 points).
    step = max(1, com_all.shape[0] // 2000)
    trail = ribbon(com_all[::step], 0.6 * strip_w, COLOURS["com_path"])
    if trail is not None:
        statics.append((f"{ROOT}/com_path", trail,
                        compose([0, 0, z_of("com_path")], (0, 0, 0, 1))))

    # Stability windows: filled sector + its two edges.
    cap = 3.0 * float(np.max(np.maximum(com_all[:, 1] - replay.ground_y_m, 0.0))) + 1e-9
    for name, edges, opacity in (
            ("window_zero_torque", replay.window_zero_torque_rad[frames], 0.35),
            ("window_torque", replay.window_torque_rad[frames], 0.45)):
        rgb = COLOURS[name]
        rays, visible = sector_rays(com, edges, replay.ground_y_m, cap)
        pq, ps, cq = triangle_pose(rays[:, 0], rays[:, 1])
        pos = np.column_stack([com, np.full(f, z_of("window_fill"))])
        nodes.append(Node(f"{ROOT}/{name}/fill", position=pos, quaternion=pq, scale=ps,
                          visible=visible))
        nodes.append(Node(f"{ROOT}/{name}/fill/v", quaternion=cq))
        statics.append((f"{ROOT}/{name}/fill/v/shape",
                        flat_mesh([(0, 0), (1, 0), (0, 1)], [(0, 1, 2)], rgb, opacity),
                        np.eye(4)))
        for e in (0, 1):
            p, q, s, vis_e = segment_pose(com, rays[:, e])
            p[:, 2] = z_of("window_edge")
            path = f"{ROOT}/{name}/edge{e}"
            nodes.append(Node(path, position=p, quaternion=q, scale=s, visible=vis_e & visible))
            statics.append((f"{path}/shape", strip(strip_w, rgb), np.eye(4)))

    # The support reaction at the CoP (at the loaded contact where the CoP is undefined,
    # e.g. while a perch grip pulls) and the net acceleration at the CoG.
    acc = replay.acceleration_world[frames]
    cop = replay.cop_world[frames]
    cop_ok = np.all(np.isfinite(cop), axis=1)
    if replay.n_contacts:
        # Near unloading, eq. 4's CoP can run far off the foot (a small normal force); it
        # is then not drawn, and the reaction is drawn at the loaded contact instead.
        px = replay.contact_points_world[frames, :, 0]
        with np.errstate(invalid="ignore"):
            near = ((cop[:, 0] >= np.nanmin(px, axis=1) - 0.25 * size)
                    & (cop[:, 0] <= np.nanmax(px, axis=1) + 0.25 * size))
        cop_ok &= near
    cop = np.where(cop_ok[:, None], cop, np.nan)
    anchor = cop.copy()
    if replay.n_contacts:
        loaded = np.all(np.isfinite(replay.contact_forces_world[frames]), axis=2)
        first = np.argmax(loaded, axis=1)
        contact = replay.contact_points_world[frames, first]
        use = ~cop_ok & loaded.any(axis=1)
        anchor[use] = contact[use]
    reaction_tip, reaction_clamped = _arrow_shapes(
        statics, nodes, f"{ROOT}/reaction", anchor, acc * mass * force_scale,
        COLOURS["reaction"], z_of("force"), strip_w, head_len, clamp_m)
    acc_tip, acc_clamped = _arrow_shapes(
        statics, nodes, f"{ROOT}/acceleration", com, acc * acc_scale,
        COLOURS["acceleration"], z_of("acceleration"), strip_w, head_len, clamp_m)
    frame_points += [reaction_tip[view], acc_tip[view], anchor[view]]
    nodes.append(Node(f"{ROOT}/com_marker",
                      position=np.column_stack([com, np.full(f, z_of("com_marker"))])))
    statics.append((f"{ROOT}/com_marker/shape", disc(0.35 * marker, COLOURS["com_marker"]),
                    np.eye(4)))
    nodes.append(Node(f"{ROOT}/cop",
                      position=np.column_stack([np.where(cop_ok[:, None], cop, 0.0),
                                                np.full(f, z_of("cop"))]),
                      visible=cop_ok))
    statics.append((f"{ROOT}/cop/shape",
                    flat_mesh([(0, 0), (-0.5 * marker, -0.85 * marker),
                               (0.5 * marker, -0.85 * marker)], [(0, 1, 2)], COLOURS["cop"]),
                    np.eye(4)))

    # What the bird stands on: a perch cylinder (its top is the ground line under the
    # contact) or the ground line; both in view.
    ground_x = float(replay.contact_points_world[0, 0, 0]) if replay.n_contacts else com[0, 0]
    if not np.isfinite(ground_x):
        ground_x = float(com[0, 0])
    perch_r = 0.5 * (replay.perch_diameter_m or DEFAULT_PERCH_DIAMETER_M)
    if replay.support == "perch":
        frame_points.append(np.array([[ground_x - perch_r, replay.ground_y_m - 2 * perch_r],
                                      [ground_x + perch_r, replay.ground_y_m]]))
    else:
        # the ground line and the CoP triangle under it (0.85 marker deep)
        frame_points.append(np.array([[com[0, 0], replay.ground_y_m - 0.06 * size]]))

    # The legend (above the motion, left) and the time readout (above, right).
    if replay.support == "perch":
        legend_rows.insert(0, (COLOURS["perch"], perch_legend(replay.perch_diameter_m)))
    legend, legend_px = legend_png([*_default_legend(), *legend_rows])
    pts = np.vstack([p.reshape(-1, 2) for p in frame_points])
    layout, legend_w, legend_low = _place_text(pts, span_z, style, legend_px[1] / legend_px[0])
    hw, hh = layout.half_width, layout.half_height
    cx, cy = layout.center
    legend_mesh, legend_h = image_plane(legend, legend_w, legend_px)
    margin = 0.02 * hh
    legend_y = cy - hh + margin + 0.5 * legend_h if legend_low else cy + hh - margin - 0.5 * legend_h
    statics.append((f"{ROOT}/legend", legend_mesh,
                    compose([cx - hw + margin + 0.5 * legend_w, legend_y, z_of("text")],
                            (0, 0, 0, 1))))
    t_over = replay.duration_s
    readout_w = _READOUT_W * 2 * hw
    title, title_px = text_png(replay.label)
    title_mesh, title_h = image_plane(title, min(readout_w, 2 * hw * title_px[0] / 1600),
                                      title_px)
    title_w = min(readout_w, 2 * hw * title_px[0] / 1600)
    readout_h = readout_w * 1.4 * 30 / 700
    statics.append((f"{ROOT}/title", title_mesh,
                    compose([cx + hw - margin - 0.5 * title_w,
                             cy + hh - 4 * margin - readout_h - 0.5 * title_h, z_of("text")],
                            (0, 0, 0, 1))))
    readout_clips = {}
    for k in range(f):
        png, px = text_png(readout_text(float(times[k]), t_over, speed))
        mesh, rh = image_plane(png, readout_w, px)
        path = f"{ROOT}/readout/{k}"
        statics.append((path, mesh, compose([cx + hw - margin - 0.5 * readout_w,
                                             cy + hh - 3 * margin - 0.5 * rh,
                                             z_of("text")], (0, 0, 0, 1))))
        if f > 1:
            readout_clips[path] = sparse_visibility(f, k, fps)

    # Ground: a slab whose top is the ground line, wide enough to zoom out; or the perch.
    if replay.support == "perch":
        perch = mg.Mesh(mg.Cylinder(2.0 * max(span_z, size), perch_r),
                        mg.MeshLambertMaterial(color=hex_colour(COLOURS["perch"])))
        statics.append((f"{ROOT}/perch", perch,
                        compose([ground_x, replay.ground_y_m - perch_r, 0.0], (0, 0, 0, 1))
                        @ CYLINDER_Y_TO_Z))
    else:
        gw, gh = 6.0 * hw, 0.25 * hh
        ground = mg.Mesh(mg.Box([gw, gh, 2.0 * max(span_z, size)]),
                         mg.MeshLambertMaterial(color=hex_colour(COLOURS["ground"])))
        statics.append((f"{ROOT}/ground", ground,
                        compose([cx, replay.ground_y_m - 0.5 * gh, 0.0], (0, 0, 0, 1))))

    # ---- send: viewer defaults, camera, root, shapes, frame-0 poses, animation
    vis[ROOT].delete()
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("visible", False)
    vis["/Cameras/default"].set_transform(np.eye(4))
    vis["/Cameras/default/rotated"].set_object(
        mg.OrthographicCamera(-hw, hw, hh, -hh, 0.01 * layout.depth, 10.0 * layout.depth))
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.0, 0.0, layout.depth])
    root_tf = CYLINDER_Y_TO_Z.copy()  # R_x(+90): avianid y up -> meshcat z up
    root_tf[:3, 3] = root_tf[:3, :3] @ np.array([-cx, -cy, 0.0])
    vis[ROOT].set_transform(root_tf)
    for path, obj, placement, _extent, _joint in shapes:
        vis[path].set_object(obj)
        vis[path].set_transform(placement)
    for path, obj, tf in statics:
        vis[path].set_object(obj)
        vis[path].set_transform(tf)
    anim = Animation(default_framerate=fps)
    for node in nodes:
        vis[node.path].set_transform(node.matrix(0))
        if node.visible is not None:
            vis[node.path].set_property("visible", bool(node.visible[0]))
        clip = tracks(node, fps)
        if clip is not None:
            anim.clips[vis[node.path].path] = clip
    for path, clip in readout_clips.items():
        vis[path].set_property("visible", path.endswith("/0"))
        anim.clips[vis[path].path] = clip
    if anim.clips:
        vis.set_animation(anim, play=True, repetitions=float("inf") if style.loop else 1)
    return {"frames": frames, "times_s": times, "fps": fps, "center_m": layout.center,
            "half_width_m": hw, "half_height_m": hh, "acceleration_scale_s2": acc_scale,
            "force_scale_m_per_n": force_scale, "arrow_clamp_m": clamp_m,
            "reaction_clamped": reaction_clamped, "acceleration_clamped": acc_clamped,
            "ghost_frames": all_frames[1:]}


def _default_legend():
    from .palette import LEGEND

    return [("clamp" if n == "clamp" else COLOURS[n], text) for n, text in LEGEND]


def static_html(replay: ReplayData, style: ReplayStyle | None = None, *, ghosts=()) -> str:
    """The replay (and ``ghosts``, as in :func:`draw_replay`) as one self-contained HTML
    page (about 1-2 MB; opens offline).  The page URL may end in ``#frame=0.5``: it then
    stops the animation at that fraction of its length (for screenshots)."""
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    summary = draw_replay(vis, replay, style, ghosts=ghosts)
    window.title = replay.label
    window.view_half_size_m = (float(summary["half_width_m"]), float(summary["half_height_m"]))
    return vis.static_html()


def write_static_html(replay: ReplayData, path: str | os.PathLike,
                      style: ReplayStyle | None = None, *, ghosts=()) -> Path:
    """Write :func:`static_html` to ``path`` atomically (a temporary file in the same
    directory, then renamed), so a reader never sees half a page.  Returns the path."""
    path = Path(path)
    if not path.parent.is_dir():
        raise InputError("directory does not exist", source=str(path.parent), field="path")
    text = static_html(replay, style, ghosts=ghosts)
    with replaced_file(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path
