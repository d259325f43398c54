"""One job run and, when asked, written: what ``avianid perch`` and ``avianid ground`` do."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .files import check_output
from .perch import PerchJob, PerchOptions, perch_job

if TYPE_CHECKING:  # the ground job and the result directory are imported when used
    from .ground import GroundJob, GroundOptions
    from .result_dir import FiguresWriter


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
    if isinstance(options, PerchOptions):
        job = perch_job(options)
    else:
        from .ground import ground_job

        job = ground_job(options)
    if out:
        from .result_dir import write_result

        write_result(out, job, figures=figures, force=force)
    return job


__all__ = ["run_job"]
