"""Figures of the closed-form results: the stability map (fig. 5), 1D toe-off (fig. 3) and
2D tipping (fig. 6).

Fig. 5: red = zero torque, blue = nose-down, green = nose-up.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..analytic import Jump1DResult, PlanarJumper, PlanarJumpResult, SpringJumpResult
from ..conventions import G
from ..errors import InputError, UnknownNameError
from ..stability import StabilityMap
from ._mpl import (
    COP_COLOUR,
    MINUS_G_COLOUR,
    NOSE_DOWN_COLOUR,
    NOSE_UP_COLOUR,
    ZERO_TORQUE_COLOUR,
    Circle,
    Figure,
    PathLike,
    _finish,
    _labelled,
    axes_title,
)
from .frame_strip import _frame_indices, _legend_handles, _window_patches

__all__ = [
    "plot_planar_tipping",
    "plot_stability_map",
    "plot_toe_off_1d",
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
    axes_title(ax, f"Stability map, $y'_B$ = {', '.join(f'{y:g}' for y in ys)}", pad=14)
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
        axes_title(ax, f"{name}\nframes every {t[idx[1]] - t[idx[0]]:.3f} s; toe-off at t = "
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


def _case_title(label: str) -> str:
    """'c_45deg_nose_up' -> '(c) 45 deg, nose up': fig. 6's case keys as a reader's title."""
    head, _, rest = label.partition("_")
    if len(head) != 1 or not rest:
        return label
    words = rest.replace("deg", " deg").replace("_", " ").replace("  ", " ").strip()
    return f"({head}) " + words.replace(" deg ", " deg, ")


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
            state = f"tips {r.tipping_direction} at t = {r.tipping_time:.3f} s (massless-leg model)"
        axes_title(ax, f"{_case_title(label)}\n{state}", fontsize=9)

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
