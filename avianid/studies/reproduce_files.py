"""``avianid reproduce``'s output directory: figures, CSV tables, HTML replays, report.json
and REPORT.md, from one :func:`avianid.studies.reproduce.run_reproduction`, written
atomically (:func:`avianid.jobs.files.staged_output`)."""

from __future__ import annotations

import time
from pathlib import Path

from ..jobs.files import check_output, staged_output, write_csv, write_json
from ..jobs.replay import replay_from_reactions, replay_from_simulation
from ..jobs.tables import ground_columns, perch_columns
from .report_html import write_report_html
from .reproduce import Reproduction, report_markdown, run_reproduction


def write_reproduction(out: str | Path, *, max_frames: int = 120,
                       progress: bool = True, force: bool = False,
                       workers: int | None = None) -> Reproduction:
    """Reproduce the paper on the bundled data and write everything into ``out``.

    out: the output directory, replaced whole (untouched when anything fails).
    max_frames: frames per HTML replay.
    progress: print a progress bar on stderr.
    force: replace an existing ``out`` that is not an avianid result (else refused before
        the work starts).
    workers: worker processes for the studies (None: one per CPU; 0: none), as
        :func:`avianid.studies.reproduce.run_reproduction`.
    Returns the :class:`avianid.studies.reproduce.Reproduction` (its ``timings_s`` gain
    the file-writing time).
    """
    from ..viz import ReplayStyle, write_static_html
    from ..viz.compliance import plot_joint_compliance
    from ..viz.jobs import figures_for_job

    check_output(out, force=force)
    rep = run_reproduction(progress=progress, workers=workers)
    t0 = time.perf_counter()
    files: list[str] = []
    with staged_output(out, job="reproduce", force=force) as stage:
        def rel(paths):
            files.extend(str(p.relative_to(stage)) for p in paths)

        fig = stage / "figures"
        fig.mkdir()
        rel(figures_for_job("stability_map", fig, maps=rep.results["stability_maps"]))
        rel(figures_for_job("toe_off", fig, results=rep.results["toe_off"]))
        tips, jumpers = rep.results["tipping"]
        rel(figures_for_job("tipping", fig, results=tips, jumpers=jumpers))
        rw, rn = rep.results["perch"]
        rel(figures_for_job("perch", fig, result=rw, without_wings=rn))
        bird, runs, T = rep.results["ground"]
        rel(figures_for_job("ground", fig, results={k: r.simulation for k, r in runs.items()},
                            bird=bird, toe_off_time_s=T))
        plot_joint_compliance(rep.results["compliance"], path=fig / "joint_compliance.png")
        rel([fig / "joint_compliance.png"])
        csv = stage / "csv"
        csv.mkdir()
        rel([write_csv(csv / "perch_diamond_dove_wings.csv", perch_columns(rw)),
             write_csv(csv / "perch_diamond_dove_no_wings.csv", perch_columns(rn))])
        rel([write_csv(csv / f"ground_guinea_fowl_{k}.csv", ground_columns(r, T))
             for k, r in runs.items()])
        html = stage / "replays"
        html.mkdir()
        style = ReplayStyle(max_frames=max_frames)
        for name, replay in reproduction_replays(rep).items():
            rel([write_static_html(replay, html / f"{name}.html", style)])
        rep.timings_s["figures, tables and replays"] = time.perf_counter() - t0
        rows = [dict(r.__dict__) for r in rep.rows]
        rel([write_json(stage / "report.json", {"rows": rows, "timings_s": rep.timings_s}),
             write_json(stage / "joint_compliance.json",
                        {"experiment": rep.results["compliance"],
                         "pd_convergence": rep.results["pd_convergence"]})])
        (stage / "REPORT.md").write_text(report_markdown(rep, files=files), encoding="utf-8")
        write_report_html(stage, rep.rows, files, rep.timings_s)  # the same, one offline page
    return rep


def reproduction_replays(rep: Reproduction) -> dict:
    """The replays ``avianid reproduce`` writes (file stem -> ReplayData): the perch dove
    and the guinea fowl on soft and firm ground, each with its trial's toe-off time as the
    T of t/T (not the last simulated time)."""
    rw, _ = rep.results["perch"]
    _, runs, T = rep.results["ground"]
    out = {"perch_diamond_dove": replay_from_reactions(
        rw.bird, rw.trajectory, rw.reactions, label="diamond dove perch take-off",
        toe_off_time_s=rw.reactions.toe_off_time_s)}
    for k in ("soft", "firm"):
        out[f"ground_guinea_fowl_{k}"] = replay_from_simulation(
            runs[k].bird, runs[k].simulation, label=f"guinea fowl, {k} ground", toe_off_time_s=T)
    return out


__all__ = ["reproduction_replays", "write_reproduction"]
