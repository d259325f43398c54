"""Figures of the perch take-off (diamond dove): reactions (fig. 9) and frames (fig. 8b).

Fig. 9: blue = with wings, grey = without, t/T > 0.7 greyed.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, UnknownNameError
from ..jobs.perch import VALID_T_OVER_T, PerchResult
from ._mpl import (
    INVALID_REGION_COLOUR,
    WITH_WINGS_COLOUR,
    WITHOUT_WINGS_COLOUR,
    Figure,
    PathLike,
    _finish,
)
from .frame_strip import (
    _frame_indices,
    _take_windows,
    plot_frame_strip,
)

__all__ = [
    "plot_perch_frames",
    "plot_perch_reactions",
]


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
