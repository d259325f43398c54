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

:func:`figures_for_job` writes the figures of one CLI job (``--out``).  The figures live in
:mod:`.plots_analytic` (figs. 3, 5, 6), :mod:`.plots_perch` (figs. 8b, 9),
:mod:`.plots_ground` (figs. 10, 11) and :mod:`.frame_strip`; this module gathers them.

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

from pathlib import Path

from ..errors import InputError, UnknownNameError
from ._mpl import CASE_COLOURS, PathLike, save_figure
from .frame_strip import plot_frame_strip
from .plots_analytic import plot_planar_tipping, plot_stability_map, plot_toe_off_1d
from .plots_ground import plot_ground_jump, plot_simulation_frames, simulation_frame_windows
from .plots_perch import plot_perch_frames, plot_perch_reactions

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
