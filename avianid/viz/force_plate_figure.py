"""The force-plate overlay: measured against predicted F_x, F_y and CoP of one job.

Drawn from a :class:`avianid.jobs.force_plate.ForcePlateComparison` (force on the bird, +x
forward, +y up, over m g; CoP x on y = 0 of the run's world frame, where both F_y are at
least ``COP_MIN_FY_OVER_WEIGHT`` m g).  Black = measured (the plate), blue = predicted.
Line gids: ``F_x:measured``, ``F_x:predicted``, ``F_y:...``, ``CoP:...``.

:func:`with_force_plate_figure` wraps a job-figure writer so that a job run with a plate
also writes ``force_plate.<fmt>`` (:data:`FORCE_PLATE_FIGURE`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..jobs.force_plate import ForcePlateComparison
from ._mpl import WITH_WINGS_COLOUR, Figure, PathLike, _finish, axes_title

FORCE_PLATE_FIGURE = "force_plate"
"""Stem of the overlay figure a perch or ground job writes with ``--force-plate``."""

MEASURED_COLOUR = "k"


def plot_force_plate(comparison: ForcePlateComparison, *, title: str | None = None,
                     path: PathLike | None = None) -> Figure:
    """Measured (black) against predicted (blue) F_x / mg, F_y / mg and CoP x [m] over the
    run's time [s]; the panel titles give the RMS errors and R^2 of F_y."""
    if not isinstance(comparison, ForcePlateComparison):
        raise InputError(f"expected a ForcePlateComparison, got {type(comparison).__name__}",
                         field="comparison")
    c = comparison
    info = c.info
    fig = Figure(figsize=(12.0, 3.8), layout="constrained")
    axes = fig.subplots(1, 3)
    w = c.weight_n
    panels = (
        ("F_x", r"$F_x / mg$ [-]", c.measured_force_n[:, 0] / w, c.predicted_force_n[:, 0] / w,
         f"(a) RMS error {info['rms_error_fx_over_weight']:.3g} mg"),
        ("F_y", r"$F_y / mg$ [-]", c.measured_force_n[:, 1] / w, c.predicted_force_n[:, 1] / w,
         f"(b) RMS error {info['rms_error_fy_over_weight']:.3g} mg, $R^2$ {info['r2_fy']:.3f}"),
        ("CoP", "CoP x [m]", c.measured_cop_x_m, c.predicted_cop_x_m,
         "(c) CoP" + (f", RMS error {1e3 * info['rms_error_cop_x_m']:.3g} mm"
                      if info.get("rms_error_cop_x_m") is not None else
                      " (the record gives none)" if c.measured_cop_x_m is None else "")),
    )
    for ax, (key, ylabel, meas, pred, heading) in zip(axes, panels, strict=True):
        ax.axhline(0.0, color="0.6", linewidth=0.6)
        if meas is not None:
            ax.plot(c.t_s, meas, color=MEASURED_COLOUR, linewidth=1.0, label="measured (plate)",
                    gid=f"{key}:measured")
        ax.plot(c.t_s, pred, color=WITH_WINGS_COLOUR, linewidth=1.6, label="predicted",
                gid=f"{key}:predicted")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        axes_title(ax, heading, fontsize=9)
        if np.all(np.isnan(pred)) and meas is None:
            ax.text(0.5, 0.5, "no CoP", transform=ax.transAxes, ha="center")
    axes[0].legend(fontsize=8)
    offset = info["time_offset_s"]
    how = "estimated from F_y" if info["time_offset_estimated"] else "given"
    name = Path(info["source"]).name if info.get("source") else "record"
    fig.suptitle(title or f"Force plate {name} against the prediction "
                 f"(time offset {1e3 * offset:.2f} ms, {how})", fontsize=10)
    return _finish(fig, path)


def with_force_plate_figure(writer):
    """``writer(job, out_dir, *, fmt="png", **results) -> paths`` extended: with
    ``force_plate=`` a comparison (not None) it also writes ``force_plate.<fmt>``."""

    def figures_for_job(job: str, out_dir: PathLike, *, fmt: str = "png", force_plate=None,
                        **results) -> list[Path]:
        written = list(writer(job, out_dir, fmt=fmt, **results))
        if force_plate is not None:
            target = Path(out_dir) / f"{FORCE_PLATE_FIGURE}.{fmt}"
            plot_force_plate(force_plate, path=target)
            written.append(target)
        return written

    figures_for_job.__doc__ = (writer.__doc__ or "") + (
        "\n    With ``force_plate=`` (a ForcePlateComparison) also ``force_plate.<fmt>``, the "
        "measured against predicted overlay (:mod:`avianid.viz.force_plate_figure`).\n")
    return figures_for_job


__all__ = ["FORCE_PLATE_FIGURE", "plot_force_plate", "with_force_plate_figure"]
