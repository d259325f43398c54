"""``avianid reproduce``'s output directory: figures, CSV tables, HTML replays, report.json
and REPORT.md, from one :func:`avianid.studies.reproduce.run_reproduction`, written
atomically (:func:`avianid.jobs.files.staged_output`: the directory is staged whole and
moved into place only when everything is in).

With worker processes the files are written in the staging directory while the studies
run: this process, which would otherwise wait for the workers, writes each figure, table
and replay as soon as the results it is drawn from are in (:class:`_FileWriter`); the
files and the report's list of them are the same as when everything is written after the
studies."""

from __future__ import annotations

import time
from pathlib import Path

from ..jobs.files import check_output, staged_output, write_csv, write_json
from ..jobs.replay import replay_from_reactions, replay_from_simulation
from ..jobs.tables import ground_columns, perch_columns
from .report_html import write_report_html
from .reproduce import Reproduction, report_markdown, run_reproduction
from .reproduce_causes import friction_markdown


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
        :func:`avianid.studies.reproduce.run_reproduction`.  With workers, each figure,
        table and replay is written (in the staging directory) while the studies it does
        not depend on still run.
    Returns the :class:`avianid.studies.reproduce.Reproduction` (its ``timings_s`` gain
    the file-writing times).
    """
    check_output(out, force=force)
    with staged_output(out, job="reproduce", force=force) as stage:
        writer = _FileWriter(stage, _file_jobs(max_frames))
        rep = run_reproduction(progress=progress, workers=workers, idle=writer.write_one)
        t0 = time.perf_counter()
        writer.write_all(rep.results)
        rep.timings_s["figures, tables and replays"] = writer.seconds
        rep.timings_s["figures, tables and replays after the studies"] = time.perf_counter() - t0
        files = writer.files()
        rows = [dict(r.__dict__) for r in rep.rows]
        files += [str(p.relative_to(stage)) for p in (
            write_json(stage / "report.json", {"rows": rows, "timings_s": rep.timings_s}),
            write_json(stage / "joint_compliance.json",
                       {"experiment": rep.results["compliance"],
                        "pd_convergence": rep.results["pd_convergence"]}))]
        (stage / "REPORT.md").write_text(report_markdown(rep, files=files), encoding="utf-8")
        friction = (friction_markdown(rep.results["friction_laws"])
                    if rep.results.get("friction_laws") else [])
        write_report_html(stage, rep.rows, files, rep.timings_s, friction)  # the same, one page
    return rep


class _FileWriter:
    """Writes the file jobs (:func:`_file_jobs`) into ``stage`` as their results come in.

    seconds: time spent writing [s].
    """

    def __init__(self, stage: Path, jobs: list):
        self.stage, self.pending, self.written, self.seconds = stage, list(enumerate(jobs)), {}, 0.0
        for sub in ("figures", "csv", "replays"):
            (stage / sub).mkdir()

    def write_one(self, results: dict) -> bool:
        """Write the first pending job whose results are all in; False if there is none."""
        for item in self.pending:
            i, (needs, write) = item
            if all(k in results for k in needs):
                t0 = time.perf_counter()
                self.written[i] = [str(p.relative_to(self.stage)) for p in write(self.stage, results)]
                self.seconds += time.perf_counter() - t0
                self.pending.remove(item)
                return True
        return False

    def write_all(self, results: dict) -> None:
        while self.write_one(results):
            pass
        if self.pending:  # pragma: no cover - a programming error
            raise RuntimeError(f"results missing for {[needs for _, (needs, _) in self.pending]}")

    def files(self) -> list[str]:
        """The files written, in the jobs' order (not the order they were written in)."""
        return [f for i in sorted(self.written) for f in self.written[i]]


def _file_jobs(max_frames: int) -> list:
    """(result keys needed, write(stage, results) -> paths) for every figure, table and
    replay, in the order the report lists them."""
    from ..viz import ReplayStyle, write_static_html
    from ..viz.compliance import plot_joint_compliance
    from ..viz.jobs import figures_for_job

    def figures(job, arguments):
        return lambda stage, res: figures_for_job(job, stage / "figures", **arguments(res))

    def compliance(stage, res):
        path = stage / "figures" / "joint_compliance.png"
        plot_joint_compliance(res["compliance"], path=path)
        return [path]

    def perch_csv(stage, res):
        rw, rn = res["perch"]
        return [write_csv(stage / "csv" / "perch_diamond_dove_wings.csv", perch_columns(rw)),
                write_csv(stage / "csv" / "perch_diamond_dove_no_wings.csv", perch_columns(rn))]

    def ground_csv(stage, res):
        _, runs, T = res["ground"]
        return [write_csv(stage / "csv" / f"ground_guinea_fowl_{k}.csv", ground_columns(r, T))
                for k, r in runs.items()]

    def replay(name):
        def write(stage, res):
            return [write_static_html(_replay(res, name), stage / "replays" / f"{name}.html",
                                      ReplayStyle(max_frames=max_frames))]
        return write

    def ground_figures(res):
        bird, runs, T = res["ground"]
        return dict(results={k: r.simulation for k, r in runs.items()}, bird=bird,
                    toe_off_time_s=T)

    return [
        (("stability_maps",), figures("stability_map", lambda r: {"maps": r["stability_maps"]})),
        (("toe_off",), figures("toe_off", lambda r: {"results": r["toe_off"]})),
        (("tipping",), figures("tipping", lambda r: dict(zip(("results", "jumpers"), r["tipping"],
                                                             strict=True)))),
        (("perch",), figures("perch", lambda r: dict(zip(("result", "without_wings"), r["perch"],
                                                         strict=True)))),
        (("ground",), figures("ground", ground_figures)),
        (("compliance",), compliance),
        (("perch",), perch_csv),
        (("ground",), ground_csv),
        *((("perch",) if name.startswith("perch") else ("ground",), replay(name))
          for name in REPLAYS),
    ]


REPLAYS = ("perch_diamond_dove", "ground_guinea_fowl_soft", "ground_guinea_fowl_firm")
"""The replays ``avianid reproduce`` writes (file stems, in the report's order)."""


def _replay(results: dict, name: str):
    """The ReplayData of replay ``name`` (:data:`REPLAYS`) from the reproduction's results."""
    if name == "perch_diamond_dove":
        rw, _ = results["perch"]
        return replay_from_reactions(rw.bird, rw.trajectory, rw.reactions,
                                     label="diamond dove perch take-off",
                                     toe_off_time_s=rw.reactions.toe_off_time_s)
    _, runs, T = results["ground"]
    k = name.rsplit("_", 1)[1]
    return replay_from_simulation(runs[k].bird, runs[k].simulation, label=f"guinea fowl, {k} ground",
                                  toe_off_time_s=T)


def reproduction_replays(rep: Reproduction) -> dict:
    """The replays ``avianid reproduce`` writes (file stem -> ReplayData): the perch dove
    and the guinea fowl on soft and firm ground, each with its trial's toe-off time as the
    T of t/T (not the last simulated time)."""
    return {name: _replay(rep.results, name) for name in REPLAYS}


__all__ = ["reproduction_replays", "write_reproduction"]
