"""Figure of the joint-compliance experiment (:mod:`avianid.studies.joint_compliance`).

:func:`plot_joint_compliance` draws, against the series-elastic joint stiffness (log
axis, in units of m g L_max): stutter yes/no, the peak vertical ground force (and the
post-touch-down peak) over body weight, and the take-off speed and angle changes from
the rigid model, per spring variant (solid: sagging, dashed: preloaded; the rigid model
dotted); the articulated-foot runs
sit in a fourth panel against the foot-joint stiffness.  Built with ``Figure()`` (no
pyplot state), like :mod:`avianid.viz.plots`; every data artist has a ``gid``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ._mpl import Figure, axes_title, save_figure


def _column(entries, key):
    return np.array([np.nan if e.get(key) is None else float(e[key]) for e in entries])


def plot_joint_compliance(doc: dict, path: str | Path | None = None) -> Figure:
    """The experiment dict of :func:`avianid.studies.joint_compliance.joint_compliance_experiment` as a
    four-panel figure (module docstring; the spring variants as solid / dashed lines, the
    stutter flags of the second variant drawn 0.04 higher so both stay visible); written
    to ``path`` if given."""
    for key in ("rigid", "joint_compliance", "articulated_foot"):
        if key not in doc:
            raise InputError("not a joint-compliance experiment result", field=key)
    rigid = doc["rigid"]
    variants = doc.get("inputs", {}).get("spring_variants") or sorted(
        {e.get("springs", "sagging") for e in doc["joint_compliance"]}
    )
    fig = Figure(figsize=(11.0, 7.5), constrained_layout=True)
    axs = fig.subplots(2, 2)
    style = {"sagging": ("o", "-"), "preloaded": ("s", "--")}
    for i, variant in enumerate(variants):
        joints = [
            e for e in doc["joint_compliance"] if "error" not in e and e.get("springs", "sagging") == variant
        ]
        k = _column(joints, "stiffness_over_mgl")
        marker, ls = style.get(variant, ("^", ":"))
        series = (
            (axs[0, 0], "stutter", 0.04 * i, "C3", "stutter", f"{variant} springs"),
            (axs[0, 1], "peak_vertical_force_over_weight", 0.0, "C0", "peak", f"peak F_y / m g, {variant}"),
            (axs[0, 1], "post_touch_down_peak_over_weight", 0.0, "C1", "post_touch_down",
             f"after the stutter touch-down, {variant}"),
            (axs[1, 0], "take_off_speed_change_percent", 0.0, "C2", "speed", f"speed [%], {variant}"),
            (axs[1, 0], "take_off_angle_change_deg", 0.0, "C4", "angle", f"angle [deg], {variant}"),
        )
        for ax, key, offset, color, gid, label in series:
            # the overall peak often is the post-touch-down one: drawn larger and hollow
            # under it, so both stay visible where they coincide
            big = dict(markersize=10, markerfacecolor="none", lw=2.5) if gid == "peak" else {}
            ax.plot(k, _column(joints, key) + offset, marker=marker, ls=ls, color=color,
                    gid=f"{gid}:{variant}", label=label, **big)

    ax = axs[0, 0]
    ax.axhline(float(rigid["stutter"]), ls=":", color="k", gid="stutter:rigid", label="rigid model")
    ax.set_yticks([0, 1], ["no", "yes"])
    ax.set_ylim(-0.2, 1.3)
    ax.set_ylabel("stutter")
    axes_title(ax, "series-elastic joints: stutter")
    ax = axs[0, 1]
    ax.axhline(
        rigid["peak_vertical_force_over_weight"], ls=":", color="k", gid="peak:rigid", label="rigid model"
    )
    ax.set_ylabel("F_y / m g")
    axes_title(ax, "peak vertical ground force")
    ax = axs[1, 0]
    ax.axhline(0.0, ls=":", color="k")
    ax.set_ylabel("change from the rigid model")
    axes_title(ax, "cost in take-off speed and angle")
    for ax in (axs[0, 0], axs[0, 1], axs[1, 0]):
        ax.set_xscale("log")
        ax.set_xlabel("joint stiffness / (m g L_max) [1/rad]")
        ax.legend(fontsize=7)

    ax = axs[1, 1]
    foot = [e for e in doc["articulated_foot"] if "error" not in e]
    kf = _column(foot, "foot_stiffness_n_m_per_rad")
    ax.plot(kf, _column(foot, "stutter"), "o-", color="C3", gid="stutter:foot", label="stutter (0/1)")
    for key, fmt, color, gid, label in (
        ("peak_vertical_force_over_weight", "s-", "C0", "peak:foot", "peak F_y / rigid peak"),
        ("cop_travel_over_foot", "d-", "C5", "cop_travel:foot", "CoP travel / rigid"),
    ):
        ax.plot(kf, _column(foot, key) / max(rigid[key], 1e-12), fmt, color=color, gid=gid,
                label=label)
    ax.axhline(1.0, ls=":", color="0.5")
    ax.set_xscale("log")
    ax.set_xlabel("foot-joint stiffness [N m/rad]")
    ax.set_ylabel("ratio to the rigid foot (stutter: 0 / 1)")
    axes_title(ax, "articulated foot (kinematic leg)")
    ax.legend(fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return fig
