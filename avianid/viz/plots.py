"""Matplotlib figures drawn as the paper draws them, from avianid result objects.

One function per figure; each returns a :class:`matplotlib.figure.Figure` and, given
``path``, also writes it (format from the suffix: .png, .pdf, .svg, ...).  Figures are made
with ``Figure()`` directly, not ``pyplot``, so nothing is registered in pyplot's global
state and no GUI backend is needed (in Jupyter, ``display(fig)`` shows one).

=====================================  ==================================================
paper figure                           function
=====================================  ==================================================
fig. 3  (1D toe-off, and the stutter)  :func:`plot_toe_off_1d`
fig. 5  (stability map)                :func:`plot_stability_map`
fig. 6  (2D tipping)                   :func:`plot_planar_tipping`
fig. 8b (dove frame strip)             :func:`plot_perch_frames`
fig. 9  (dove reactions)               :func:`plot_perch_reactions`
fig. 10 (guinea-fowl frame strip)      :func:`plot_simulation_frames`
fig. 11 (guinea-fowl time histories)   :func:`plot_ground_jump`
=====================================  ==================================================

:func:`figures_for_job` writes the figures of one CLI job (``--out``).

The frame strips share one drawing function, :func:`plot_frame_strip`, which takes plain
arrays (a bird model, configurations, CoM, net acceleration, CoP, stability windows); the
two adapters only pick the frames and pull those arrays out of a result.

Colours follow the paper: fig. 5 red = zero torque, blue = nose-down, green = nose-up;
fig. 8b/10 green triangle = CoP, black arrow = net acceleration R/m, yellow sector =
torque-shifted stability window, green sector = zero-torque window; fig. 9 blue = with
wings, grey = without, t/T > 0.7 greyed; fig. 11 blue, green, red for the cases in order.

Every artist that carries data has a ``gid`` (e.g. ``"F_y:with wings"``) so tests and
users can find it and read its data back.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

try:
    from matplotlib.colors import to_rgba
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Ellipse, Patch, Polygon
except ImportError as err:  # pragma: no cover - matplotlib is a declared dependency
    raise ImportError(
        "avianid.viz.plots needs matplotlib; install it with `pip install matplotlib`"
    ) from err

import pinocchio as pin

from ..analytic import Jump1DResult, PlanarJumper, PlanarJumpResult, SpringJumpResult
from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE, LEG_JOINTS, G
from ..errors import InputError, UnknownNameError
from ..jobs.perch import VALID_T_OVER_T, PerchResult
from ..model.bird import BirdModel
from ..stability import StabilityMap, StabilityWindows, stability_windows

__all__ = [
    "CASE_COLOURS",
    "JOB_FIGURES",
    "figures_for_job",
    "plot_frame_strip",
    "plot_ground_jump",
    "plot_perch_frames",
    "plot_perch_reactions",
    "plot_planar_tipping",
    "plot_simulation_frames",
    "plot_stability_map",
    "plot_toe_off_1d",
    "save_figure",
    "simulation_frame_windows",
]

PathLike = str | os.PathLike

ZERO_TORQUE_COLOUR = "tab:red"
NOSE_DOWN_COLOUR = "tab:blue"
NOSE_UP_COLOUR = "tab:green"
CASE_COLOURS: tuple[str, ...] = ("tab:blue", "tab:green", "tab:red", "tab:purple",
                                 "tab:orange", "tab:brown")
"""Line colours of successive cases (fig. 11: soft, firm, hard)."""
WITH_WINGS_COLOUR = "tab:blue"
WITHOUT_WINGS_COLOUR = "0.55"
COP_COLOUR = "limegreen"
WINDOW_COLOUR = "gold"  # torque-shifted stability window
ZERO_TORQUE_WINDOW_COLOUR = "green"
INVALID_REGION_COLOUR = "0.88"
MINUS_G_COLOUR = "0.75"


# ====================================================================== saving and checks


def save_figure(fig: Figure, path: PathLike, *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix), creating the folder; returns it."""
    path = Path(path)
    supported = fig.canvas.get_supported_filetypes()
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in supported:
        raise InputError(f"unsupported figure format '.{suffix}'; use one of "
                         f"{', '.join('.' + s for s in sorted(supported))}",
                         field="path", value=str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return path


def _finish(fig: Figure, path: PathLike | None) -> Figure:
    if path is not None:
        save_figure(fig, path)
    return fig


def _labelled(items, kind: type | tuple[type, ...], what: str) -> list[tuple[str, Any]]:
    """A mapping {label: result}, a sequence of results or one result -> [(label, result)]."""
    if isinstance(items, kind):
        pairs = [("", items)]
    elif isinstance(items, Mapping):
        pairs = [(str(k), v) for k, v in items.items()]
    elif isinstance(items, Sequence) and not isinstance(items, str):
        pairs = [("", v) for v in items]
    else:
        raise InputError(f"expected {what}, a sequence of them or a {{label: ...}} mapping",
                         field=what, value=type(items).__name__)
    if not pairs:
        raise InputError("nothing to plot", field=what)
    for label, value in pairs:
        if not isinstance(value, kind):
            raise InputError(f"expected {what}, got {type(value).__name__}",
                             field=label or what)
    return pairs


def _xy(value, n: int, field: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n, 2):
        raise InputError(f"expected shape ({n}, 2), got {arr.shape}", field=field)
    return arr


def _series(value, n: int, field: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise InputError(f"expected shape ({n},), got {arr.shape}", field=field)
    return arr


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


# ====================================================================== fig. 5


def _torque_colour(torque_ratio: float) -> str:
    if torque_ratio > 0.0:
        return NOSE_UP_COLOUR
    if torque_ratio < 0.0:
        return NOSE_DOWN_COLOUR
    return ZERO_TORQUE_COLOUR


def _torque_label(torque_ratio: float) -> str:
    kind = ("nose-up torque" if torque_ratio > 0 else
            "nose-down torque" if torque_ratio < 0 else "zero torque")
    return f"{kind} ($T'_B$ = {torque_ratio:g})"


def plot_stability_map(maps: StabilityMap | Sequence[StabilityMap] | Mapping[str, StabilityMap],
                       *, x_limits: tuple[float, float] = (-1.0, 4.0),
                       path: PathLike | None = None) -> Figure:
    """Figure 5: stable CoG range x'_B against acceleration angle, one region per map.

    ``maps``: :class:`avianid.stability.StabilityMap` objects (one per torque ratio, from
    :func:`avianid.stability.stability_map`), as a sequence or a {legend label: map}
    mapping.  Each is a filled band between its aft and fore bounds coloured by the sign
    of its torque ratio (red zero, blue nose-down, green nose-up); dashed lines mark the
    rear toe (x' = 0) and the front toe (x' = 1).  Lines ``x_aft[i]`` / ``x_fore[i]`` hold
    the bounds of the i-th map (infinite bounds are left off the drawing).
    """
    pairs = _labelled(maps, StabilityMap, "StabilityMap")
    lo, hi = (float(v) for v in x_limits)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError("must be (low, high) with low < high", field="x_limits",
                         value=x_limits)
    fig = Figure(figsize=(6.0, 4.8), layout="constrained")
    ax = fig.add_subplot()
    for i, (label, m) in enumerate(pairs):
        colour = _torque_colour(m.torque_ratio)
        # Infinite bounds (theta = 0) are clipped for the band only: a band edge at the
        # axis limit reads as "beyond the plot", which is what an infinite bound is.
        aft = np.clip(np.nan_to_num(m.x_aft, nan=np.nan, posinf=hi, neginf=lo), lo, hi)
        fore = np.clip(np.nan_to_num(m.x_fore, nan=np.nan, posinf=hi, neginf=lo), lo, hi)
        ax.fill_betweenx(m.angles_deg, aft, fore, color=colour, alpha=0.28, linewidth=0,
                         label=label or _torque_label(m.torque_ratio))
        ax.plot(m.x_aft, m.angles_deg, color=colour, linewidth=1.4, gid=f"x_aft[{i}]")
        ax.plot(m.x_fore, m.angles_deg, color=colour, linewidth=1.4, gid=f"x_fore[{i}]")
    ax.axvline(0.0, color="k", linestyle="--", linewidth=1.0, gid="rear_toe")
    ax.axvline(1.0, color="k", linestyle="--", linewidth=1.0, gid="front_toe")
    ax.text(0.0, 91.0, "rear toe", ha="center", va="bottom", fontsize=8)
    ax.text(1.0, 91.0, "front toe", ha="center", va="bottom", fontsize=8)
    ax.set_xlim(lo, hi)
    ax.set_ylim(0.0, 90.0)
    ax.set_yticks(np.arange(0, 91, 15))
    ax.set_xlabel(r"CoG fore-aft position $x'_B = x_B / x_C$ [-]")
    ax.set_ylabel(r"acceleration angle $\theta$ [deg]")
    ys = sorted({m.y_ratio for _, m in pairs})
    ax.set_title(f"Stability map, $y'_B$ = {', '.join(f'{y:g}' for y in ys)}", pad=14)
    ax.legend(loc="lower right", fontsize=8)
    return _finish(fig, path)


# ====================================================================== fig. 3


def _leg_and_foot_1d(r: Jump1DResult | SpringJumpResult) -> tuple[np.ndarray, np.ndarray]:
    """(drawn leg length, foot height) [m], each (n,)."""
    if isinstance(r, Jump1DResult):
        return r.leg_length, r.foot_height
    # Spring leg: in contact the (compressed) leg spans ground to body; in flight it is at
    # its rest length and the foot hangs y - L0 = -compression above the ground.
    foot = np.where(r.in_contact, 0.0, np.maximum(-r.compression, 0.0))
    return r.y - foot, foot


def _zigzag(x: float, y0: float, y1: float, width: float, n_zig: int = 8) -> np.ndarray:
    """(n, 2) zig-zag leg from (x, y0) to (x, y1)."""
    ys = np.linspace(y0, y1, 2 * n_zig + 3)
    xs = np.full_like(ys, x)
    xs[2:-2:2] += width
    xs[3:-2:2] -= width
    return np.column_stack([xs, ys])


def plot_toe_off_1d(results: Jump1DResult | SpringJumpResult
                    | Mapping[str, Jump1DResult | SpringJumpResult],
                    *, n_frames: int = 6, frames_until_s: float | None = None,
                    path: PathLike | None = None) -> Figure:
    """Figure 3 (and the spring-leg stutter): 1D jumps, one column per case.

    ``results``: :class:`avianid.analytic.Jump1DResult` (massless leg, e.g. the
    ``fig3_cases()`` profiles through ``massless_leg_jump``) or ``SpringJumpResult``
    (``spring_leg_jump(**spring_stutter_case())``), one or a {label: result} mapping.

    Rows: (1) ``n_frames`` frames of the body (circle) on its zig-zag leg, side by side,
    at the samples nearest to equally spaced times from the start to ``frames_until_s``
    (default: the end), the leg drawn light blue while the foot is off the ground; (2) body
    height y, leg length L and foot height [m]; (3) body acceleration y''/g with the
    toe-off condition y'' = -g (eq. 2) as a grey line; (4) ground reaction R [N].
    Circles mark the toe-offs, dotted lines the touch-downs.  Gids: ``y:<label>``,
    ``leg:<label>``, ``foot:<label>``, ``ydd:<label>``, ``R:<label>``,
    ``body_frame[k]:<label>`` (circles), ``leg_frame[k]:<label>``, ``toe_off:<label>``,
    ``minus_g:<label>``.
    """
    pairs = _labelled(results, (Jump1DResult, SpringJumpResult), "Jump1DResult")
    if not (isinstance(n_frames, int) and n_frames >= 2):
        raise InputError("must be an integer >= 2", field="n_frames", value=n_frames)
    ncol = len(pairs)
    fig = Figure(figsize=(4.6 * ncol, 10.0), layout="constrained")
    axes = fig.subplots(4, ncol, squeeze=False, gridspec_kw={"height_ratios": [1.4, 1, 1, 1]})
    for c, (label, r) in enumerate(pairs):
        name = label or f"case {c + 1}"
        leg, foot = _leg_and_foot_1d(r)
        t, y = r.t, r.y
        offs = np.asarray(r.toe_off_times, dtype=float)
        tds = np.asarray(r.touchdown_times, dtype=float)

        ax = axes[0, c]
        t_last = t[-1] if frames_until_s is None else float(frames_until_s)
        if not t[0] < t_last <= t[-1]:
            raise InputError(f"must lie in ({t[0]:g}, {t[-1]:g}] s", field="frames_until_s",
                             value=frames_until_s)
        idx = np.unique(_frame_indices(t, (t_last - t[0]) / (n_frames - 1), None, t_last,
                                       n_frames))
        y_top = float(np.max(y))
        dx = 0.6 * y_top
        radius = 0.06 * y_top
        ax.axhline(0.0, color="k", linewidth=1.0)
        for k, i in enumerate(idx):
            airborne = not r.in_contact[i]
            pts = _zigzag(k * dx, foot[i], y[i] - radius, 0.12 * dx)
            ax.plot(pts[:, 0], pts[:, 1], color="tab:cyan" if airborne else "0.3",
                    linewidth=1.2, gid=f"leg_frame[{k}]:{label}")
            ax.add_patch(Circle((k * dx, y[i]), radius, facecolor="0.35", edgecolor="k",
                                zorder=3, gid=f"body_frame[{k}]:{label}"))
            ax.text(k * dx, -0.08 * y_top, f"{k + 1}", ha="center", va="top", fontsize=8)
        ax.set_xlim(-0.5 * dx, (idx.size - 0.5) * dx)
        ax.set_ylim(-0.2 * y_top, 1.15 * y_top)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_ylabel("height [m]")
        when = ", ".join(f"{v:.3f}" for v in offs) or "none"
        ax.set_title(f"{name}\nframes every {t[idx[1]] - t[idx[0]]:.3f} s; toe-off at t = "
                     f"{when} s", fontsize=9)

        ax = axes[1, c]
        ax.plot(t, y, color="k", label="body height $y$", gid=f"y:{label}")
        ax.plot(t, leg, color="tab:orange", linestyle="--", label="leg length $L$",
                gid=f"leg:{label}")
        ax.plot(t, foot, color="tab:cyan", label="foot height", gid=f"foot:{label}")
        ax.plot(offs, np.interp(offs, t, y), "o", color="k", mfc="none",
                label="toe-off", gid=f"toe_off:{label}")
        ax.set_ylabel("[m]")
        ax.legend(fontsize=7, loc="upper left")

        ax = axes[2, c]
        ax.axhline(-1.0, color=MINUS_G_COLOUR, linewidth=2.0, gid=f"minus_g:{label}")
        ax.plot(t, r.ydd / G, color="k", gid=f"ydd:{label}")
        ax.plot(offs, np.full(offs.shape, -1.0), "o", color="k", mfc="none")
        ax.set_ylabel(r"body acceleration $\ddot y / g$ [-]")

        ax = axes[3, c]
        ax.plot(t, r.reaction_n, color="k", gid=f"R:{label}")
        ax.set_ylabel("ground reaction $R$ [N]")
        ax.set_xlabel("time $t$ [s]")
        for a in axes[1:, c]:
            for td in tds:
                a.axvline(td, color="0.5", linestyle=":", linewidth=1.0)
            a.set_xlim(t[0], t[-1])
    return _finish(fig, path)


# ====================================================================== fig. 6


def plot_planar_tipping(results: Mapping[str, PlanarJumpResult],
                        jumpers: Mapping[str, PlanarJumper], *, n_frames: int = 5,
                        path: PathLike | None = None) -> Figure:
    """Figure 6: the 2D jumper up to the onset of tipping, one column per case.

    ``results``: {label: :func:`avianid.analytic.planar_tipping` result}; ``jumpers``:
    the :class:`PlanarJumper` of each label (for the foot length), e.g. ``fig6_cases()``.
    Top row: the foot (rear toe A at x = 0, front toe C at x_C) on the ground, the CoM
    trajectory (blue dashed), ``n_frames`` equally spaced frames of the body (circle with
    a pitch mark) on a schematic leg to the foot centre, the net acceleration R/m (black
    arrows, scaled so the largest is 0.6 of the starting CoG height), the CoP (green
    triangles) and, at the last frame, the torque-shifted (yellow) and zero-torque (green)
    windows.  Bottom row: x_P / x_C against time with the toes as dashed lines and the
    tipping onset as a circle.  Gids: ``cop_frames:<label>``, ``cop_x:<label>``,
    ``net_acceleration:<label>``, ``trajectory:<label>``.
    """
    pairs = _labelled(results, PlanarJumpResult, "PlanarJumpResult")
    if not isinstance(jumpers, Mapping):
        raise InputError("expected a {label: PlanarJumper} mapping", field="jumpers")
    if not (isinstance(n_frames, int) and n_frames >= 1):
        raise InputError("must be an integer >= 1", field="n_frames", value=n_frames)
    ncol = len(pairs)
    fig = Figure(figsize=(4.6 * ncol, 7.0), layout="constrained")
    axes = fig.subplots(2, ncol, squeeze=False, gridspec_kw={"height_ratios": [1.6, 1]})
    for c, (label, r) in enumerate(pairs):
        if label not in jumpers:
            raise UnknownNameError("jumper", label, list(jumpers))
        jumper = jumpers[label]
        if not isinstance(jumper, PlanarJumper):
            raise InputError(f"expected a PlanarJumper, got {type(jumper).__name__}",
                             field=label)
        x_c = jumper.foot_length_m
        com = r.com_position
        y0 = float(com[0, 1])
        n = r.t.size
        idx = np.unique(np.round(np.linspace(0, n - 1, n_frames)).astype(int))

        ax = axes[0, c]
        ax.axhline(0.0, color="k", linewidth=1.0)
        ax.plot([0.0, x_c], [0.0, 0.0], color="k", linewidth=4, solid_capstyle="butt",
                gid=f"foot:{label}")
        ax.plot([0.0, x_c], [0.0, 0.0], "o", color="0.6", markeredgecolor="k",
                markersize=9, zorder=4)
        ax.text(0.0, -0.06 * y0, "A", ha="center", va="top")
        ax.text(x_c, -0.06 * y0, "C", ha="center", va="top")
        ax.plot(com[:, 0], com[:, 1], "--", color="tab:blue", linewidth=1.2,
                gid=f"trajectory:{label}")
        radius = 0.12 * x_c
        for i in idx:
            g = com[i]
            ax.plot([g[0], 0.5 * x_c], [g[1], 0.0], color="0.6", linewidth=1.0, zorder=1)
            ax.add_patch(Circle(g, radius, facecolor="0.8", edgecolor="k", alpha=0.8,
                                zorder=3))
            p = r.pitch_rad[i]
            ax.plot([g[0], g[0] + radius * math.cos(p)], [g[1], g[1] + radius * math.sin(p)],
                    color="k", linewidth=1.0, zorder=4)
        net = r.reaction_n[idx] / jumper.mass_kg
        scale = 0.6 * y0 / max(float(np.max(np.hypot(net[:, 0], net[:, 1]))), 1e-12)
        ax.quiver(com[idx, 0], com[idx, 1], scale * net[:, 0], scale * net[:, 1],
                  angles="xy", scale_units="xy", scale=1.0, color="k", width=0.006,
                  zorder=5, gid=f"net_acceleration:{label}")
        ax.plot(r.cop_x[idx], np.zeros(idx.size), "^", color=COP_COLOUR,
                markeredgecolor="k", markersize=10, linestyle="none", zorder=6,
                gid=f"cop_frames:{label}")
        _window_patches(ax, com[idx[-1]], r.windows, int(idx[-1]), 0.0, 0.0, 3.0 * y0)
        # quiver arrows do not take part in autoscaling: fit the limits to their tips
        tips = com[idx] + scale * net
        pts = np.vstack([com + radius, com - radius, tips, [[0.0, 0.0], [x_c, 0.0]]])
        pad = 0.08 * float(np.ptp(pts[:, 1]))
        ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
        ax.set_ylim(-1.5 * pad, pts[:, 1].max() + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        if r.tipping_time is None:
            state = "no tipping"
        else:
            state = f"tips {r.tipping_direction} at t = {r.tipping_time:.3f} s"
        ax.set_title(f"{label}\n{state}", fontsize=9)

        ax = axes[1, c]
        ax.axhline(0.0, color="k", linestyle="--", linewidth=1.0)
        ax.axhline(1.0, color="k", linestyle="--", linewidth=1.0)
        ax.plot(r.t, r.cop_x / x_c, color=COP_COLOUR, linewidth=2, gid=f"cop_x:{label}")
        if r.tipping_time is not None:
            ax.plot([r.tipping_time], [np.interp(r.tipping_time, r.t, r.cop_x) / x_c], "o",
                    color="k", mfc="none", markersize=8, gid=f"tipping:{label}")
        ax.set_xlabel("time $t$ [s]")
        ax.set_ylabel("CoP $x_P / x_C$ [-]")
    fig.legend(handles=_legend_handles(), loc="outside lower center", ncols=4, fontsize=8,
               frameon=False)
    return _finish(fig, path)


# ====================================================================== fig. 9


def plot_perch_reactions(with_wings: PerchResult, without_wings: PerchResult | None = None,
                         *, labels: tuple[str, str] = ("with wings", "without wings"),
                         path: PathLike | None = None) -> Figure:
    """Figure 9: perch reactions against t/T, with and without wings, t/T > 0.7 greyed.

    Panels (a) F_x / mg, (b) F_y / mg, (c) gripping torque T / (m g L_max) (positive
    nose-up), from each :class:`avianid.jobs.perch.PerchResult`'s ``reactions``; blue with
    wings, grey without.  The region after ``perch.VALID_T_OVER_T`` = 0.7, where the model
    ignores the toes disengaging, is shaded (gid ``invalid_region``).  Line gids:
    ``F_x:<label>``, ``F_y:<label>``, ``torque:<label>``.
    """
    cases = [(labels[0], with_wings, WITH_WINGS_COLOUR)]
    if without_wings is not None:
        cases.append((labels[1], without_wings, WITHOUT_WINGS_COLOUR))
    for label, res, _ in cases:
        if not isinstance(res, PerchResult):
            raise InputError(f"expected a PerchResult, got {type(res).__name__}", field=label)
    fig = Figure(figsize=(12.0, 3.8), layout="constrained")
    axes = fig.subplots(1, 3)
    panels = (
        ("F_x", r"(a) horizontal reaction $F_x / mg$ [-]", lambda r: r.force_over_weight[:, 0]),
        ("F_y", r"(b) vertical reaction $F_y / mg$ [-]", lambda r: r.force_over_weight[:, 1]),
        ("torque", r"(c) torque $T / (m g L_{max})$ [-]", lambda r: r.torque_normalised),
    )
    t_max = max(float(np.max(res.reactions.t_over_T)) for _, res, _ in cases)
    t_min = min(float(np.min(res.reactions.t_over_T)) for _, res, _ in cases)
    for ax, (key, ylabel, get) in zip(axes, panels, strict=True):
        ax.axvspan(VALID_T_OVER_T, max(t_max, VALID_T_OVER_T), color=INVALID_REGION_COLOUR,
                   zorder=0, linewidth=0, gid="invalid_region")
        ax.axhline(0.0, color="k", linewidth=0.6)
        for label, res, colour in cases:
            ax.plot(res.reactions.t_over_T, get(res.reactions), color=colour, linewidth=1.6,
                    label=label, gid=f"{key}:{label}")
        ax.set_xlim(min(t_min, 0.0), t_max)
        ax.set_xlabel(r"$t / T_{t\mathrm{-off}}$ [-]")
        ax.set_ylabel(ylabel)
    axes[0].legend(fontsize=8)
    bird = with_wings.bird
    name = bird.morphology.name.replace("_", " ") if bird.morphology is not None else "bird"
    fig.suptitle(f"Perch reactions, {name} (T = {with_wings.reactions.toe_off_time_s:g} s; "
                 f"t/T > {VALID_T_OVER_T:g} greyed: toes disengage)", fontsize=10)
    return _finish(fig, path)


# ====================================================================== fig. 11


def _simulation_result(result):
    """Check that ``result`` is an ``avianid.simulate.engine.SimulationResult`` (imported here so
    the figure functions for the other jobs do not need the simulator)."""
    from ..simulate import SimulationResult

    if not isinstance(result, SimulationResult):
        raise InputError(f"expected a SimulationResult, got {type(result).__name__}",
                         field="result")
    return result


def plot_ground_jump(results: Mapping[str, Any], bird: BirdModel, *,
                     toe_off_time_s: float | None = None,
                     path: PathLike | None = None) -> Figure:
    """Figure 11: ground take-off time histories for several cases (e.g. stiffnesses).

    ``results``: {label: ``avianid.simulate.engine.SimulationResult``}, in the order soft, firm,
    hard (drawn blue, green, red); ``bird``: the model simulated (its mass and
    L_max = ``bird.morphology.leg_length_max_m``).  Time is t / T with T =
    ``toe_off_time_s`` for every case (the paper uses the experimental toe-off time), or
    by default each case's own take-off time (``summary.take_off_time_s``).  Circles mark
    each case's take-off.

    Panels: (a) horizontal and (c) vertical CoM displacement from the crouch (t = 0,
    the first sample) over L_max; (b) vertical ground reaction F_y / mg; (d) vertical
    impulse of the *net* force, I_y = integral of (F_y - m g) dt = m (v_y - v_y(0))
    [N s] (computed from the CoM velocity; it plateaus in a stutter and would be m g t
    larger if the weight were left out); (e) CoM velocity [m/s]; (f) vertical CoM
    acceleration a_y / g with a light grey line at -1 g (the toe-off condition, eq. 2);
    (g) body pitch from the crouch [deg]; (h) foot pitch [deg].

    Line gids: ``<panel>:<label>`` with panel in dx, Fy, dy, impulse, vx, vy, ay, pitch,
    foot; take-off circles ``take_off:<panel>:<label>``.
    """
    if not isinstance(results, Mapping) or not results:
        raise InputError("expected a non-empty {label: SimulationResult} mapping",
                         field="results")
    for result in results.values():
        _simulation_result(result)
    if not isinstance(bird, BirdModel) or bird.morphology is None:
        raise InputError("needs the BirdModel that was simulated (with its morphology, for "
                         "L_max)", field="bird")
    if toe_off_time_s is not None and not (np.isfinite(toe_off_time_s) and toe_off_time_s > 0):
        raise InputError("must be a positive time [s]", field="toe_off_time_s",
                         value=toe_off_time_s)
    l_max = bird.morphology.leg_length_max_m
    mass = bird.total_mass_kg
    fig = Figure(figsize=(10.0, 12.0), layout="constrained")
    axes = fig.subplots(4, 2, sharex=True).ravel()
    titles = (
        (r"(a) horizontal displacement $\Delta x / L_{max}$ [-]", "dx"),
        (r"(b) vertical ground reaction $F_y / mg$ [-]", "Fy"),
        (r"(c) vertical displacement $\Delta y / L_{max}$ [-]", "dy"),
        (r"(d) vertical impulse $\int (F_y - mg)\,dt$ [N s]", "impulse"),
        (r"(e) CoM velocity [m/s] ($v_x$ solid, $v_y$ dashed)", "v"),
        (r"(f) vertical acceleration $a_y / g$ [-]", "ay"),
        (r"(g) body pitch from crouch [deg]", "pitch"),
        (r"(h) foot pitch [deg]", "foot"),
    )
    axes[5].axhline(-1.0, color=MINUS_G_COLOUR, linewidth=2.0, zorder=0, gid="minus_g")
    for c, (label, s) in enumerate(results.items()):
        t_off = s.summary.take_off_time_s if s.summary.took_off else None
        T = toe_off_time_s if toe_off_time_s is not None else t_off
        if T is None:
            raise InputError(f"case '{label}' has no take-off; pass toe_off_time_s to "
                             "normalise time", field="toe_off_time_s")
        colour = CASE_COLOURS[c % len(CASE_COLOURS)]
        x = s.t / T
        curves = {
            "dx": (0, (s.com_position[:, 0] - s.com_position[0, 0]) / l_max, "-"),
            "Fy": (1, s.grf[:, 1] / (mass * G), "-"),
            "dy": (2, (s.com_position[:, 1] - s.com_position[0, 1]) / l_max, "-"),
            "impulse": (3, mass * (s.com_velocity[:, 1] - s.com_velocity[0, 1]), "-"),
            "vx": (4, s.com_velocity[:, 0], "-"),
            "vy": (4, s.com_velocity[:, 1], "--"),
            "ay": (5, s.com_acceleration[:, 1] / G, "-"),
            "pitch": (6, np.rad2deg(s.body_pitch - s.body_pitch[0]), "-"),
            "foot": (7, np.rad2deg(s.foot_pitch), "-"),
        }
        for key, (p, y, style) in curves.items():
            axes[p].plot(x, y, style, color=colour, linewidth=1.3,
                         label=label if key == "dx" else None, gid=f"{key}:{label}")
            if t_off is not None:
                axes[p].plot([t_off / T], [np.interp(t_off, s.t, y)], "o", color=colour,
                             markeredgecolor="k", markersize=6, zorder=5,
                             gid=f"take_off:{key}:{label}")
    for ax, (title, _) in zip(axes, titles, strict=True):
        ax.set_title(title, fontsize=9, loc="left")
    for ax in axes[-2:]:
        ax.set_xlabel(r"$t / T_{t\mathrm{-off}}$ [-]")
    axes[0].legend(fontsize=8, title="circles: take-off", title_fontsize=7)
    name = bird.morphology.name.replace("_", " ")
    what = (f"T = {toe_off_time_s:g} s" if toe_off_time_s is not None
            else "T = each case's take-off time")
    fig.suptitle(f"Ground take-off, {name} ({what}; L_max = {l_max * 1e3:.0f} mm)",
                 fontsize=10)
    return _finish(fig, path)


# ====================================================================== figs. 8b, 10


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
    ax.set_title(title or f"{morph.name.replace('_', ' ')}: frames every "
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


def plot_perch_frames(result: PerchResult, *, interval_s: float = 0.033,
                      t_start: float | None = None, t_end: float | None = None,
                      max_frames: int = 12, wings: bool = True,
                      path: PathLike | None = None) -> Figure:
    """Figure 8b: frame strip of a perch trial, frames ``interval_s`` apart (0.033 s).

    Frames are the samples nearest to t_start + j interval_s (default over the whole
    trial, at most ``max_frames``).  The foot is held at the perch contact; the CoP is
    drawn at the contact (the grip reacts the couple, as in the paper) where the normal
    force is large enough for one, and the windows are ``result.windows``.
    """
    if not isinstance(result, PerchResult):
        raise InputError(f"expected a PerchResult, got {type(result).__name__}",
                         field="result")
    bird, reac = result.bird, result.reactions
    idx = _frame_indices(reac.t, interval_s, t_start, t_end, max_frames)
    traj = result.trajectory
    names = list(traj.joint_names)
    missing = [j for j in bird.joint_names if j not in names]
    if missing:
        raise UnknownNameError("trajectory joint", missing[0], names)
    cols = [names.index(j) for j in bird.joint_names]
    q = np.zeros((idx.size, bird.model.nq))
    q[:, :2] = reac.contact_point_world  # run_perch holds the foot level at the contact
    q[:, bird.n_root:] = np.asarray(traj.q, dtype=float)[idx][:, cols]
    windows = _take_windows(result.windows, idx)
    cop = np.where(np.isfinite(windows.foot_shift_m), reac.contact_point_world[0], np.nan)
    return plot_frame_strip(
        bird, reac.t[idx], q, reac.com_position_world[idx], reac.force_world[idx] / reac.mass_kg,
        cop, windows, y_ground=float(reac.contact_point_world[1]), support="perch", wings=wings,
        title=f"Perch take-off: frames every {interval_s:g} s (CoP at the perch contact)",
        path=path)


def simulation_frame_windows(result, indices) -> StabilityWindows:
    """Stability windows of a ground simulation at the given sample indices (k,).

    The support is the set of loaded toes (normal force > 0) at each sample: both toes give
    the foot's window, one toe a line (the paper's collapsed window after rear-toe off),
    none no window (NaN).  The torque is the moment of the ground reaction about the CoM,
    T = sum over toes of (p_toe - G) x f_toe, from the result's ``contact_position`` and
    ``contact_force``; with it the window holds the acceleration direction exactly when
    the result's CoP (M_z / F_y) lies between the loaded toes.
    """
    s = _simulation_result(result)
    idx = np.atleast_1d(np.asarray(indices, dtype=int))
    weight = s.total_mass_kg * G
    parts = []
    for i in idx:
        p, f, g = s.contact_position[i], s.contact_force[i], s.com_position[i]
        loaded = f[:, 1] > 0.0
        if not loaded.any():
            parts.append(_nan_windows(1))
            continue
        r = p - g
        torque = float(np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]))
        xs = p[loaded, 0]
        parts.append(stability_windows(g, f.sum(axis=0), torque, xs.min(), xs.max(),
                                       body_weight_n=weight))
    return _concat_windows(parts)


def plot_simulation_frames(result, bird: BirdModel, *, interval_s: float = 0.02,
                           t_start: float | None = None, t_end: float | None = None,
                           max_frames: int = 12, path: PathLike | None = None) -> Figure:
    """Figure 10: frame strip of a ground simulation, frames ``interval_s`` apart (0.02 s).

    ``result``: an ``avianid.simulate.engine.SimulationResult``; ``bird``: the simulated model.
    Frames are the samples nearest to t_start + j interval_s (default from the first
    sample over the whole run, at most ``max_frames``).  The CoP is the result's
    ``cop_x`` (NaN in flight), the arrow a_G - g_vec, the windows from
    :func:`simulation_frame_windows`.
    """
    s = _simulation_result(result)
    if not isinstance(bird, BirdModel) or s.q.shape[1] != bird.model.nq:
        raise InputError("pass the BirdModel that was simulated (its nq must match the "
                         "result's q)", field="bird")
    idx = _frame_indices(s.t, interval_s, t_start, t_end, max_frames)
    windows = simulation_frame_windows(s, idx)
    title = f"Ground take-off: frames every {interval_s:g} s"
    if s.summary.took_off:
        title += f" (take-off at t = {s.summary.take_off_time_s:.3f} s)"
    return plot_frame_strip(
        bird, s.t[idx], s.q[idx], s.com_position[idx],
        s.grf[idx] / s.total_mass_kg, s.cop_x[idx], windows,  # = a_G - g without external forces
        support="ground", title=title, path=path)


# ====================================================================== CLI jobs

JOB_FIGURES: dict[str, tuple[str, ...]] = {
    "stability_map": ("stability_map",),
    "toe_off": ("toe_off_1d",),
    "tipping": ("planar_tipping",),
    "perch": ("perch_reactions", "perch_frames"),
    "ground": ("ground_jump", "frames_<label>"),
}
"""Figure files (stems) each CLI job writes with ``--out``."""


def _need(results: dict, key: str, job: str):
    if results.get(key) is None:
        raise InputError(f"the '{job}' figures need {key}=...", field=key)
    return results[key]


def figures_for_job(job: str, out_dir: PathLike, *, fmt: str = "png", **results) -> list[Path]:
    """Write the figures of one CLI job into ``out_dir``; returns the paths written.

    ================  ==============================================  ====================
    job               keyword arguments                               files
    ================  ==============================================  ====================
    "stability_map"   ``smap`` (one StabilityMap) or ``maps``         stability_map
    "toe_off"         ``results`` (Jump1D / SpringJump results)       toe_off_1d
    "tipping"         ``results``, ``jumpers`` (fig. 6 cases)         planar_tipping
    "perch"           ``result`` (PerchResult), ``without_wings``     perch_reactions,
                      (optional PerchResult)                          perch_frames
    "ground"          ``results`` {label: SimulationResult} (or       ground_jump,
                      ``result``), ``bird``, ``toe_off_time_s``       frames_<label>
    ================  ==============================================  ====================

    ``fmt``: file format suffix ("png", "pdf", "svg", ...).
    """
    if job not in JOB_FIGURES:
        raise UnknownNameError("figure job", job, JOB_FIGURES)
    out = Path(out_dir)

    def target(stem: str) -> Path:
        return out / f"{stem}.{fmt}"

    written: list[Path] = []
    if job == "stability_map":
        maps = results.get("maps") or [_need(results, "smap", job)]
        plot_stability_map(maps, path=target("stability_map"))
        written.append(target("stability_map"))
    elif job == "toe_off":
        plot_toe_off_1d(_need(results, "results", job), path=target("toe_off_1d"))
        written.append(target("toe_off_1d"))
    elif job == "tipping":
        plot_planar_tipping(_need(results, "results", job), _need(results, "jumpers", job),
                            path=target("planar_tipping"))
        written.append(target("planar_tipping"))
    elif job == "perch":
        result = _need(results, "result", job)
        plot_perch_reactions(result, results.get("without_wings"),
                             path=target("perch_reactions"))
        plot_perch_frames(result, path=target("perch_frames"))
        written += [target("perch_reactions"), target("perch_frames")]
    else:  # ground
        bird = _need(results, "bird", job)
        runs = results.get("results") or {"run": _need(results, "result", job)}
        plot_ground_jump(runs, bird, toe_off_time_s=results.get("toe_off_time_s"),
                         path=target("ground_jump"))
        written.append(target("ground_jump"))
        for label, run in runs.items():
            stem = "frames_" + "".join(ch if ch.isalnum() or ch in "-_" else "_"
                                       for ch in str(label))
            plot_simulation_frames(run, bird, path=target(stem))
            written.append(target(stem))
    return written
