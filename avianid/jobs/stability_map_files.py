"""``avianid stability-map``: the paper's fig. 5 stable CoG range, and its result files."""

from __future__ import annotations

from pathlib import Path

from .. import stability
from .files import check_output, staged_output, write_csv, write_json
from .result_dir import FiguresWriter


def stability_map_job(y_ratio: float, torque_ratio: float, angles_deg=None, *,
                      out: str | Path | None = None,
                      figures: FiguresWriter | None = None,
                      force: bool = False) -> stability.StabilityMap:
    """The stable CoG range over acceleration angles; with ``out``, its files
    (``stability_map.csv``, ``stability_map.json``, the figure) written atomically
    (:func:`avianid.jobs.files.staged_output`).

    y_ratio: y'_B = CoG height / foot length [-].
    torque_ratio: T'_B = T_B / (|R| x_C) [-]; > 0 nose-up.
    angles_deg: acceleration angles [deg]; None: 1..90.
    out: the output directory; None: nothing written.
    figures: ``figures(job_name, stage_dir, **results)``; None: no figure.
    force: replace an existing ``out`` that is not an avianid result (else refused).
    """
    if out:
        check_output(out, force=force)
    smap = stability.stability_map(y_ratio, torque_ratio, angles_deg)
    if out:
        with staged_output(out, job="stability-map", force=force) as stage:
            write_csv(stage / "stability_map.csv",
                      {"angle_deg": smap.angles_deg, "x_aft": smap.x_aft, "x_fore": smap.x_fore},
                      header_lines=[f"y_ratio: {smap.y_ratio}",
                                    f"torque_ratio: {smap.torque_ratio}",
                                    "x' = x_B / x_C (rear toe 0, front toe 1); eqs. 7-8"])
            write_json(stage / "stability_map.json", smap.to_dict())
            if figures is not None:
                # fig. 5 draws three torque cases; the requested one is among them
                ratios = sorted({0.0, -0.5, 0.5, smap.torque_ratio})
                maps = [stability.stability_map(y_ratio, r) for r in ratios]
                figures("stability_map", stage, maps=maps)
    return smap


__all__ = ["stability_map_job"]
