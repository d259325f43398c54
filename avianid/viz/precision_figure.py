"""Work-precision diagram of the ground job's integrators (:mod:`avianid.studies.precision`).

:func:`plot_work_precision` draws, on log axes, the take-off speed error (relative) and
angle error [deg] against the work -- dynamics evaluations (top) and wall time (bottom) --
for the adaptive integrator (one line per atol, along rtol) and fixed-step RK4 (one line
along the step), the default settings starred and the accuracy target dashed.  Built with
``Figure()`` (no pyplot state), like :mod:`avianid.viz.plots`; every data artist has a
``gid``.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ._mpl import Figure, save_figure

_FLOOR = 1e-12  # errors of exactly zero are drawn here (log axes)


def plot_work_precision(doc: dict, path: str | Path | None = None) -> Figure | Path:
    """The dict of :func:`avianid.studies.precision.work_precision` as a 2 x 2 figure
    (module docstring); written to ``path`` if given (then the path is returned)."""
    for key in ("points", "default", "target", "reference"):
        if key not in doc:
            raise InputError("not a work-precision result", field=key)
    fig = Figure(figsize=(10.0, 7.5), constrained_layout=True)
    axs = fig.subplots(2, 2)
    errors = (("take_off_speed_rel_error", "take-off speed error (relative)"),
              ("take_off_angle_error_deg", "take-off angle error [deg]"))
    works = (("dynamics_evaluations", "dynamics evaluations"), ("wall_s", "wall time [s]"))
    pts = doc["points"]
    series = {}
    for p in pts:
        key = ("rk4", None) if p["integrator"] == "rk4" else ("adaptive", p["atol"])
        series.setdefault(key, []).append(p)
    for i, (wk, wlabel) in enumerate(works):
        for j, (ek, elabel) in enumerate(errors):
            ax = axs[i, j]
            for (name, atol), ps in series.items():
                ps = sorted(ps, key=lambda p: p[wk])
                if name == "rk4":
                    label = "RK4 (dt " + ", ".join(f"{p['dt_s']:g}" for p in ps) + " s)"
                else:
                    rt = [p["rtol"] for p in ps]
                    label = f"adaptive, atol {atol:g} (rtol {min(rt):g}..{max(rt):g})"
                ax.plot([p[wk] for p in ps], [max(p[ek], _FLOOR) for p in ps],
                        "s--" if name == "rk4" else "o-", label=label, gid=f"{name}-{atol}-{wk}-{ek}")
            d = doc["default"]
            ax.plot([d[wk]], [max(d[ek], _FLOOR)], "*", markersize=14, color="k",
                    label=f"default (rtol {d['rtol']:g}, atol {d['atol']:g})", gid=f"default-{wk}-{ek}")
            ax.axhline(doc["target"][ek], color="0.4", linestyle=":", label="target", gid=f"target-{ek}")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(wlabel)
            ax.set_ylabel(elabel)
            ax.grid(True, which="both", alpha=0.3)
    axs[0, 0].legend(fontsize=7)
    ref = doc["reference"]
    fig.suptitle(f"work-precision, {doc.get('trial', '')} firm ground; reference RK4 at {ref['dt_s']:g} s")
    if path is not None:
        return save_figure(fig, path)
    return fig
