"""Frame strips (figs. 8b and 10): poses of the bird with CoP, net acceleration and windows.

:func:`plot_frame_strip` takes plain arrays (a bird model, configurations, CoM, net
acceleration, CoP, stability windows); the perch and ground adapters
(:func:`avianid.viz.plots_perch.plot_perch_frames`,
:func:`avianid.viz.plots_ground.plot_simulation_frames`) only pick the frames and pull those
arrays out of a result.  Green triangle = CoP, black arrow = net acceleration R/m, yellow
sector = torque-shifted stability window, green sector = zero-torque window.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np
import pinocchio as pin

from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, LEG_JOINTS, G
from ..errors import InputError, UnknownNameError
from ..model.bird import BirdModel
from ..stability import StabilityWindows
from ._mpl import (
    COP_COLOUR,
    WINDOW_COLOUR,
    ZERO_TORQUE_WINDOW_COLOUR,
    Circle,
    Ellipse,
    Figure,
    Line2D,
    Patch,
    PathLike,
    Polygon,
    _finish,
    _series,
    _xy,
    axes_title,
    to_rgba,
)

__all__ = [
    "plot_frame_strip",
]


def _take_windows(windows: StabilityWindows, idx: np.ndarray) -> StabilityWindows:
    return StabilityWindows(**{f.name: getattr(windows, f.name)[idx] for f in fields(windows)})


def _concat_windows(parts: Sequence[StabilityWindows]) -> StabilityWindows:
    return StabilityWindows(**{f.name: np.concatenate([getattr(w, f.name) for w in parts])
                               for f in fields(StabilityWindows)})


def _nan_windows(n: int) -> StabilityWindows:
    return StabilityWindows(**{f.name: np.full(n, np.nan) for f in fields(StabilityWindows)})


def _sector(apex: np.ndarray, rear_rad: float, front_rad: float, y_ground: float,
            max_length: float) -> np.ndarray:
    """Triangle (3, 2): apex at the CoM, the two window edges followed *down* to the ground.

    A window edge is a direction of R through G (angle in (0, pi) because G is above the
    ground), so going back along it from G reaches the ground at x_G - h / tan(edge): the
    rear and front toe for the zero-torque window.  Legs longer than ``max_length`` (edges
    near horizontal) are cut there so one frame cannot swamp the figure.
    """
    h = apex[1] - y_ground
    pts = [apex]
    for edge in (rear_rad, front_rad):
        down = -np.array([math.cos(edge), math.sin(edge)])
        length = h / math.sin(edge) if math.sin(edge) > 0.0 else max_length
        pts.append(apex + min(length, max_length) * down)
    return np.array(pts)


def _window_patches(ax, apex, windows: StabilityWindows, k: int, offset: float,
                    y_ground: float, max_length: float) -> None:
    shifted = np.array([offset, 0.0])
    for rear, front, colour, gid, z in (
        (windows.zero_torque_rear_edge_rad[k], windows.zero_torque_front_edge_rad[k],
         ZERO_TORQUE_WINDOW_COLOUR, "zero_torque_window", 2),
        (windows.rear_edge_rad[k], windows.front_edge_rad[k], WINDOW_COLOUR, "window", 3),
    ):
        if not (np.isfinite(rear) and np.isfinite(front)):
            continue  # no CoP (no normal force): no window to draw
        tri = _sector(apex, rear, front, y_ground, max_length) + shifted
        # A single contact makes the window a line; the edge width keeps it visible.
        ax.add_patch(Polygon(tri, closed=True, facecolor=to_rgba(colour, 0.4),
                             edgecolor=to_rgba(colour, 0.9), linewidth=1.8, zorder=z,
                             gid=f"{gid}[{k}]"))


def _legend_handles() -> list:
    return [
        Line2D([], [], marker="^", color=COP_COLOUR, markeredgecolor="k", linestyle="none",
               markersize=9, label="centre of pressure"),
        Line2D([], [], color="k", marker=r"$\rightarrow$", markersize=12, linestyle="none",
               label="net acceleration $R/m$"),
        Patch(facecolor=WINDOW_COLOUR, alpha=0.45, label="stability window"),
        Patch(facecolor=ZERO_TORQUE_WINDOW_COLOUR, alpha=0.45,
              label="zero-torque stability window"),
    ]


def _joint_id(model: pin.Model, name: str, valid) -> int:
    if not model.existJointName(name):
        raise UnknownNameError("joint", name, valid)
    return int(model.getJointId(name))


@dataclass(frozen=True)
class _Pose:
    """Side-view points of one frame [m], world x-y."""

    toes: np.ndarray  # (2, 2): rear, front
    leg: np.ndarray  # (4, 2): tmt, ankle, knee, hip joints
    body_centre: np.ndarray  # (2,)
    body_angle: float  # [rad]
    wing: np.ndarray | None  # (4, 2): shoulder, elbow, wrist, tip of the near (left) wing


def _poses(bird: BirdModel, configurations: np.ndarray) -> list[_Pose]:
    """Forward kinematics of every frame (on a private Data, so bird.data is untouched)."""
    model = bird.model
    data = model.createData()
    morph = bird.morphology
    leg_ids = [_joint_id(model, j, bird.joint_names) for j in LEG_JOINTS]
    for frame in (FRAME_REAR_TOE, FRAME_FRONT_TOE):
        if frame not in bird.frames:
            raise UnknownNameError("frame", frame, bird.frames)
    toe_ids = [bird.frames[FRAME_REAR_TOE], bird.frames[FRAME_FRONT_TOE]]
    wing_joints = ("left_shoulder_elevation", "left_elbow", "left_wrist_flexion",
                   "left_wrist_twist")
    has_wing = all(model.existJointName(j) for j in wing_joints)
    wing_ids = [int(model.getJointId(j)) for j in wing_joints] if has_wing else []
    hand = morph.wing_segment_lengths_m[2]
    centre_body = np.array([*morph.cog_from_hip_m, 0.0])
    poses = []
    for q in configurations:
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        leg = np.array([data.oMi[j].translation[:2] for j in leg_ids])
        toes = np.array([data.oMf[f].translation[:2] for f in toe_ids])
        body = data.oMi[leg_ids[-1]]  # the hip joint frame is the body link's frame
        rot = body.rotation
        wing = None
        if has_wing:
            pts = [data.oMi[j].translation[:2] for j in wing_ids[:3]]
            # The hand spans its z axis (conventions: left wing spans +z) from the wrist.
            pts.append(data.oMi[wing_ids[3]].act(np.array([0.0, 0.0, hand]))[:2])
            wing = np.array(pts)
        poses.append(_Pose(toes=toes, leg=leg, body_centre=body.act(centre_body)[:2],
                           body_angle=math.atan2(rot[1, 0], rot[0, 0]), wing=wing))
    return poses


def _pose_extent(pose: _Pose, a: float) -> tuple[float, float]:
    xs = np.concatenate([pose.toes[:, 0], pose.leg[:, 0], [pose.body_centre[0] - a,
                                                           pose.body_centre[0] + a]])
    return float(xs.min()), float(xs.max())


def plot_frame_strip(bird: BirdModel, times, configurations, com, net_acceleration, cop,
                     windows: StabilityWindows, *, y_ground: float = 0.0,
                     spacing_m: float | None = None, arrow_scale_s2: float | None = None,
                     support: str = "ground", wings: bool = True, title: str | None = None,
                     path: PathLike | None = None) -> Figure:
    """Figures 8b / 10: side-view stick figures of the bird at k instants, side by side.

    Arguments (k frames): ``times`` (k,) [s]; ``configurations`` (k, nq) full q of
    ``bird.model``; ``com`` (k, 2) whole-body CoM [m]; ``net_acceleration`` (k, 2) R/m =
    a_G - g_vec [m/s^2] (includes gravity, as the paper's black arrows); ``cop`` (k,) CoP
    x on the ground line [m] (NaN: none); ``windows`` a :class:`StabilityWindows` over the
    same k samples.

    Each frame: the foot (rear to front toe), TMT, tibiotarsus and femur from forward
    kinematics (joint placements ``data.oMi`` of tmt, ankle, knee, hip and the toe
    frames), the body as an ellipse with semi-axes ``morphology.body_semi_axes_m`` around
    its geometric centre ``morphology.cog_from_hip_m`` (body frame), the near wing when
    the model has one (and ``wings``), the CoM (black dot), the CoP (green triangle on the ground line),
    the net acceleration (black arrow from the CoM, length ``arrow_scale_s2`` x |R/m|;
    default: the longest arrow 0.6 L_max), and the stability windows as sectors with the apex at the
    CoM and the edges followed down to the ground: torque-shifted yellow, zero-torque
    green (a single contact makes them lines).  Frame k is shifted by k x ``spacing_m``
    along x (default: 1.15 x the widest frame).  ``support``: "ground" draws the ground
    line, "perch" also a perch under the contact.

    Gids: ``cop`` (markers, x = cop + offset), ``com``, ``net_acceleration`` (quiver, U, V
    in metres of drawing), ``leg[k]``, ``foot[k]``, ``body[k]``, ``wing[k]``,
    ``window[k]``, ``zero_torque_window[k]``.
    """
    if not isinstance(bird, BirdModel) or bird.morphology is None:
        raise InputError("needs a BirdModel with its morphology (for the body shape)",
                         field="bird")
    if support not in ("ground", "perch"):
        raise UnknownNameError("support", support, ("ground", "perch"))
    t = np.atleast_1d(np.asarray(times, dtype=float))
    k = t.size
    if t.ndim != 1 or k == 0:
        raise InputError("must be a non-empty (k,) array", field="times")
    q = np.asarray(configurations, dtype=float)
    if q.shape != (k, bird.model.nq):
        raise InputError(f"expected shape ({k}, {bird.model.nq}), got {q.shape}",
                         field="configurations")
    com = _xy(com, k, "com")
    acc = _xy(net_acceleration, k, "net_acceleration")
    cop = _series(cop, k, "cop")
    if not isinstance(windows, StabilityWindows) or windows.margin_rad.shape != (k,):
        raise InputError(f"expected StabilityWindows over the same {k} frames",
                         field="windows")
    morph = bird.morphology
    a, b = morph.body_semi_axes_m
    l_max = morph.leg_length_max_m
    poses = _poses(bird, q)
    if spacing_m is None:
        widths = [hi - lo for lo, hi in (_pose_extent(p, a) for p in poses)]
        spacing_m = 1.15 * max(widths)
    if not (np.isfinite(spacing_m) and spacing_m > 0):
        raise InputError("must be positive [m]", field="spacing_m", value=spacing_m)
    if arrow_scale_s2 is None:
        # the longest arrow 0.6 L_max: readable whatever the bird's acceleration
        peak = float(np.max(np.hypot(acc[:, 0], acc[:, 1])))
        arrow_scale_s2 = 0.6 * l_max / peak if peak > 1e-9 * G else 0.5 * l_max / G
    if not (np.isfinite(arrow_scale_s2) and arrow_scale_s2 > 0):
        raise InputError("must be positive [s^2]", field="arrow_scale_s2", value=arrow_scale_s2)
    offsets = np.arange(k) * spacing_m

    fig = Figure(figsize=(min(2.0 + 1.9 * k, 24.0), 4.2), layout="constrained")
    ax = fig.add_subplot()
    x_lo = min(_pose_extent(p, a)[0] for p in poses) - 0.2 * spacing_m
    x_hi = offsets[-1] + max(_pose_extent(p, a)[1] for p in poses) + 0.2 * spacing_m
    ax.plot([x_lo, x_hi], [y_ground, y_ground], color="k", linewidth=1.0, gid="ground")
    max_leg = 2.5 * l_max
    for j, (pose, dx) in enumerate(zip(poses, offsets, strict=True)):
        shift = np.array([dx, 0.0])
        ax.plot(*(pose.toes + shift).T, color="tab:orange", linewidth=3,
                solid_capstyle="round", zorder=4, gid=f"foot[{j}]")
        ax.plot(*(pose.leg + shift).T, color="0.25", linewidth=2, marker="o", markersize=3,
                zorder=4, gid=f"leg[{j}]")
        ax.add_patch(Ellipse(pose.body_centre + shift, 2 * a, 2 * b,
                             angle=math.degrees(pose.body_angle), facecolor="lightsteelblue",
                             edgecolor="k", linewidth=0.8, alpha=0.9, zorder=1.5,
                             gid=f"body[{j}]"))
        if wings and pose.wing is not None:
            ax.plot(*(pose.wing + shift).T, color="0.45", linewidth=1.5, zorder=5,
                    gid=f"wing[{j}]")
        if support == "perch":
            r_perch = 0.15 * morph.foot_length_m
            ax.add_patch(Circle((pose.leg[0, 0] + dx, y_ground - r_perch), r_perch,
                                facecolor="saddlebrown", edgecolor="k", zorder=1))
        _window_patches(ax, com[j], windows, j, dx, y_ground, max_leg)
        ax.text(dx + com[j, 0], y_ground - 0.12 * l_max, f"{j + 1}\n{t[j]:.3f} s",
                ha="center", va="top", fontsize=7)
    ax.plot(com[:, 0] + offsets, com[:, 1], "o", color="k", markersize=3, zorder=6,
            gid="com")
    ax.plot(cop + offsets, np.full(k, y_ground), "^", color=COP_COLOUR, markeredgecolor="k",
            markersize=9, linestyle="none", zorder=7, gid="cop")
    ax.quiver(com[:, 0] + offsets, com[:, 1], arrow_scale_s2 * acc[:, 0],
              arrow_scale_s2 * acc[:, 1], angles="xy", scale_units="xy", scale=1.0,
              color="k", width=0.003, zorder=8, gid="net_acceleration")
    # quiver arrows do not take part in autoscaling: fit the limits to everything drawn
    ys = [y_ground - 0.3 * l_max, float(np.max(com[:, 1] + arrow_scale_s2 * acc[:, 1]))]
    for pose in poses:
        ys.extend([float(pose.leg[:, 1].max()), float(pose.body_centre[1]) + a])
        if wings and pose.wing is not None:
            ys.append(float(pose.wing[:, 1].max()))
    ax.set_aspect("equal")
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(min(ys), max(ys) + 0.05 * l_max)
    ax.set_axis_off()
    fig.legend(handles=_legend_handles(), loc="outside lower center", ncols=4, fontsize=8,
               frameon=False)
    axes_title(ax, title or f"{morph.name.replace('_', ' ')}: frames every "
                 f"{np.mean(np.diff(t)) if k > 1 else 0.0:.3f} s (arrow: 1 g = "
                 f"{arrow_scale_s2 * G * 1e3:.0f} mm)", fontsize=9)
    return _finish(fig, path)


def _frame_indices(t: np.ndarray, interval_s: float, t_start: float | None,
                   t_end: float | None, max_frames: int) -> np.ndarray:
    """Samples nearest to t_start + j interval_s (j = 0, 1, ...) up to t_end."""
    if not (np.isfinite(interval_s) and interval_s > 0):
        raise InputError("must be a positive time [s]", field="interval_s", value=interval_s)
    if not (isinstance(max_frames, int) and max_frames >= 1):
        raise InputError("must be an integer >= 1", field="max_frames", value=max_frames)
    t0 = float(t[0]) if t_start is None else float(t_start)
    t1 = float(t[-1]) if t_end is None else float(t_end)
    if not (t[0] - 1e-9 <= t0 <= t1 <= t[-1] + 1e-9):
        raise InputError(f"frames must lie within the result's [{t[0]:g}, {t[-1]:g}] s",
                         field="t_start", value=(t_start, t_end))
    n = min(int(math.floor((t1 - t0) / interval_s + 1e-9)) + 1, max_frames)
    targets = t0 + interval_s * np.arange(n)
    idx = np.clip(np.searchsorted(t, targets), 1, t.size - 1)
    idx = np.where(np.abs(t[idx - 1] - targets) <= np.abs(t[idx] - targets), idx - 1, idx)
    return np.unique(idx)
