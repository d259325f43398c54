"""One job run and, when asked, written: what ``avianid perch`` and ``avianid ground`` do."""

from __future__ import annotations

from pathlib import Path

from .files import check_output
from .ground import GroundJob, GroundOptions, ground_job
from .perch import PerchJob, PerchOptions, perch_job
from .result_dir import FiguresWriter, write_result


def run_job(options: PerchOptions | GroundOptions, *, out: str | Path | None = None,
            figures: FiguresWriter | None = None,
            force: bool = False) -> PerchJob | GroundJob:
    """Run the job ``options`` describe; with ``out``, write its result directory.

    options: a :class:`avianid.jobs.perch.PerchOptions` or
        :class:`avianid.jobs.ground.GroundOptions`.
    out: the result directory (:func:`avianid.jobs.result_dir.write_result`); None: not written.
    figures: ``figures(job_name, stage_dir, **results)`` for the result directory.
    force: replace an existing ``out`` that is not an avianid result (else refused, before
        the job runs).
    """
    if out:
        check_output(out, force=force)
    job = perch_job(options) if isinstance(options, PerchOptions) else ground_job(options)
    if out:
        write_result(out, job, figures=figures, force=force)
    return job


__all__ = ["run_job"]
