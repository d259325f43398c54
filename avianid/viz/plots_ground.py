"""Figures of the ground take-off (guinea fowl): time histories (fig. 11) and frames (fig. 10).

Fig. 11: blue, green, red for the cases in order.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..conventions import G
from ..errors import InputError
from ..model.bird import BirdModel
from ..stability import StabilityWindows, stability_windows
from ._mpl import (
    CASE_COLOURS,
    MINUS_G_COLOUR,
    Figure,
    PathLike,
    _finish,
    axes_title,
)
from .frame_strip import (
    _concat_windows,
    _frame_indices,
    _nan_windows,
    plot_frame_strip,
)

__all__ = [
    "plot_ground_jump",
    "plot_simulation_frames",
    "simulation_frame_windows",
]


# ====================================================================== fig. 11


def _simulation_result(result):
    """Check that ``result`` is an ``avianid.simulate.SimulationResult`` (imported here so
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

    ``results``: {label: ``avianid.simulate.SimulationResult``}, in the order soft, firm,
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
        axes_title(ax, title, fontsize=9, loc="left")
    for ax in axes[-2:]:
        ax.set_xlabel(r"$t / T_{t\mathrm{-off}}$ [-]")
    axes[0].legend(fontsize=8, title="circles: take-off", title_fontsize=7)
    name = bird.morphology.name.replace("_", " ")
    what = (f"T = {toe_off_time_s:g} s" if toe_off_time_s is not None
            else "T = each case's take-off time")
    fig.suptitle(f"Ground take-off, {name} ({what}; L_max = {l_max * 1e3:.0f} mm)",
                 fontsize=10)
    return _finish(fig, path)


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

    ``result``: an ``avianid.simulate.SimulationResult``; ``bird``: the simulated model.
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
