"""A job's result directory, the one writer and the one reader of it.

``write_result(out, job)`` writes, replacing ``out`` whole and atomically
(:func:`avianid.jobs.files.staged_output`; the completion marker ``.avianid-complete`` last):

* ``timeseries.csv``: the job's table (:mod:`avianid.jobs.tables`) and the replay columns
  (:func:`avianid.jobs.replay.replay_columns`), 12 significant digits
  (:data:`avianid.jobs.files.CSV_SIGNIFICANT_DIGITS`);
* ``run.json``: the job's ``info`` (its JSON summary, as ``--json`` prints it);
* the job's figures, through a ``figures`` callable given by the caller (the figures live
  in the leaf :mod:`avianid.viz`, above this layer).

``load_result(dir)`` reads it back, only when complete (with the marker): the info, the
columns, the bird model rebuilt from the morphology and model options the info embeds
(so a result replays anywhere, without the species TOML), and the replay.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model.bird import BirdModel
from .files import (
    COMPLETE_MARKER,
    interrupted_backup,
    read_csv_columns,
    read_marker,
    staged_output,
    write_csv,
    write_json,
)
from .ground import GroundJob
from .inputs import ModelOptions, job_bird
from .perch import PerchJob
from .replay import (
    ReplayData,
    replay_columns,
    replay_from_columns,
    replay_from_reactions,
    replay_from_simulation,
)
from .tables import ground_columns, perch_columns

RUN_FILE = "run.json"
TIMESERIES_FILE = "timeseries.csv"

FiguresWriter = Callable[..., list]
"""``figures(job_name, stage_dir, **results)``: writes a job's figures into ``stage_dir``
(e.g. :func:`avianid.viz.jobs.figures_for_job`)."""


def _label(info: dict) -> str:
    return f"{info['species']} {info['job']} take-off"


def job_replay(job: PerchJob | GroundJob) -> ReplayData:
    """What the replay of ``job`` draws (the perch reactions or the ground simulation).

    job: a :class:`avianid.jobs.perch.PerchJob` or :class:`avianid.jobs.ground.GroundJob`.
    """
    r, info = job.result, job.info
    if isinstance(job, PerchJob):
        return replay_from_reactions(r.bird, r.trajectory, r.reactions, label=_label(info),
                                     perch_diameter_m=info.get("perch_diameter_m"),
                                     toe_off_time_s=info["toe_off_time_s"])
    return replay_from_simulation(r.bird, r.simulation, label=_label(info),
                                  toe_off_time_s=info["experimental_toe_off_time_s"])


def job_columns(job: PerchJob | GroundJob) -> dict[str, np.ndarray]:
    """The job's time-series table (without the replay columns).

    job: a :class:`avianid.jobs.perch.PerchJob` or :class:`avianid.jobs.ground.GroundJob`.
    """
    if isinstance(job, PerchJob):
        return perch_columns(job.result)
    return ground_columns(job.result, job.info["experimental_toe_off_time_s"])


def job_figures(job: PerchJob | GroundJob) -> dict:
    """The keywords of the job's figures (see :func:`avianid.viz.jobs.figures_for_job`).

    job: a :class:`avianid.jobs.perch.PerchJob` or :class:`avianid.jobs.ground.GroundJob`.
    """
    # with a force-plate record, also its comparison (the overlay figure)
    plate = {} if job.force_plate is None else {"force_plate": job.force_plate}
    if isinstance(job, PerchJob):
        return {"result": job.result, "without_wings": job.without_wings, **plate}
    info = job.info
    return {"results": {str(info["stiffness"]): job.result.simulation}, "bird": job.result.bird,
            "toe_off_time_s": info["experimental_toe_off_time_s"], **plate}


def write_result(out: str | Path, job: PerchJob | GroundJob, *,
                 figures: FiguresWriter | None = None, force: bool = False) -> Path:
    """Write ``job``'s result directory ``out``, replacing it whole; returns ``out``.

    out: the result directory (created or replaced atomically; untouched when anything fails).
    job: a :class:`avianid.jobs.perch.PerchJob` or :class:`avianid.jobs.ground.GroundJob`.
    figures: ``figures(job_name, stage_dir, **results)`` writing the figures into the
        staging directory; None: no figures.
    force: replace an existing ``out`` that is not an avianid result (else refused).
    """
    info = job.info
    name = info["job"]
    with staged_output(out, job=name, force=force) as stage:
        cols = dict(job_columns(job))
        cols.update(replay_columns(job_replay(job)))
        write_csv(stage / TIMESERIES_FILE, cols,
                  header_lines=[f"avianid {name} result; units in the column names; angles in deg"
                                " except the replay columns (rad)",
                                "replay columns (what the viewer draws, SI units): replay_t [s], "
                                "q_<coordinate> [m or rad], com_x/_y [m], net_acc_x/_y [m/s^2], "
                                "cop_x/_y [m], window*_rear/_front [rad], contact<k>_x/_y [m], "
                                "contact<k>_fx/_fy [N]",
                                "kinematics: " + ("RECONSTRUCTED (not measured)"
                                                  if info.get("reconstructed") else
                                                  "as given by the user")])
        write_json(stage / RUN_FILE, info)
        if figures is not None:
            figures(name, stage, **job_figures(job))
    return Path(out)


@dataclass(frozen=True)
class LoadedResult:
    """A result directory read back.

    path: the directory.
    info: ``run.json`` (the job's JSON summary; NaN and inf were written as null).
    columns: ``timeseries.csv``, column name -> (n,) array, in the file's order.
    bird: the job's model rebuilt from ``info``'s ``morphology`` (the species as the job
        ran it; no TOML needed) and ``model_options``.
    replay: the replay rebuilt from the columns (:func:`avianid.jobs.replay.replay_from_columns`).
    """

    path: Path
    info: dict
    columns: dict[str, np.ndarray]
    bird: BirdModel
    replay: ReplayData

    @property
    def job(self) -> str:
        """"perch" or "ground"."""
        return self.info["job"]


_NOT_A_RESULT = ("not an avianid result directory (write one with `avianid perch --out DIR` or "
                 "`avianid ground --out DIR`)")


def _read_info(path: Path) -> dict:
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InputError(f"unreadable run summary ({err}); {_NOT_A_RESULT}",
                         source=str(path)) from err
    if not isinstance(info, dict):
        raise InputError(f"expected a JSON object; {_NOT_A_RESULT}", source=str(path))
    for key in ("job", "species", "model_options"):
        if key not in info:
            raise InputError(f"missing key; {_NOT_A_RESULT}", source=str(path), field=key)
    if info["job"] not in ("perch", "ground"):
        raise InputError("expected 'perch' or 'ground'", source=str(path), field="job",
                         value=info["job"])
    if not isinstance(info["model_options"], dict):
        raise InputError("expected an object", source=str(path), field="model_options")
    return info


def _morphology(info: dict, source: str):
    """The result's morphology: the one ``run.json`` embeds (no TOML needed), or for a result
    written before results embedded it, the species named."""
    from ..model.morphology import Morphology

    if "morphology" in info:
        return Morphology.from_dict(info["morphology"], source=f"{source}: morphology")
    return info["species"]


def load_result(result_dir: str | Path) -> LoadedResult:
    """Read a result directory written by :func:`write_result` (``avianid perch|ground --out``).

    result_dir: the directory holding ``run.json``, ``timeseries.csv`` and the completion
        marker ``.avianid-complete``.
    Raises :class:`avianid.errors.InputError` naming the file when one is missing or invalid.
    """
    d = Path(result_dir)
    backup = interrupted_backup(d)
    if backup is not None:
        raise InputError(f"missing: a run that replaced it died; the previous result is in "
                         f"{backup} (rename it back, or the next --out run into it will)",
                         source=str(d))
    marker = read_marker(d)
    if marker is None:
        raise InputError(f"not a complete avianid result: no valid {COMPLETE_MARKER} (an "
                         "unfinished run, or not an avianid result directory; write one with "
                         "`avianid perch --out DIR` or `avianid ground --out DIR`)", source=str(d))
    if marker.get("job") not in ("perch", "ground"):
        raise InputError(f"a complete avianid {marker.get('job')} result, not a perch or "
                         "ground one; give the --out directory of `avianid perch` or "
                         "`avianid ground`", source=str(d))
    run, ts = d / RUN_FILE, d / TIMESERIES_FILE
    for p in (run, ts):
        if not p.is_file():
            raise InputError(_NOT_A_RESULT, source=str(p))
    info = _read_info(run)
    bird = job_bird(_morphology(info, str(run)), ModelOptions.from_dict(info["model_options"],
                                                                        source=str(run)))
    columns = read_csv_columns(ts)
    replay = replay_from_columns(bird, columns, label=_label(info), source=str(ts))
    return LoadedResult(path=d, info=info, columns=columns, bird=bird, replay=replay)


def load_replays(result_dirs) -> tuple:
    """The replays of several result directories for one scene: each labelled with its
    directory, drawn on its support (perch or ground) and with its toe-off time, so that
    the first can be drawn in full and the others as ghosts on one time line."""
    from dataclasses import replace

    replays = []
    for d in result_dirs:
        loaded = load_result(d)
        info = loaded.info
        replays.append(replace(
            loaded.replay, label=f"{loaded.replay.label} ({d})", support=info["job"],
            perch_diameter_m=info.get("perch_diameter_m"),
            toe_off_time_s=info.get("toe_off_time_s", info.get("experimental_toe_off_time_s"))))
    return tuple(replays)


__all__ = ["LoadedResult", "RUN_FILE", "load_replays", "TIMESERIES_FILE", "job_columns", "job_figures",
           "job_replay", "load_result", "write_result"]
