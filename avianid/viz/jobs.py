"""Which figures each CLI job writes (the CLI's one entry into the viz leaf)."""

from .force_plate_figure import with_force_plate_figure
from .plots import JOB_FIGURES
from .plots import figures_for_job as _figures_for_job

figures_for_job = with_force_plate_figure(_figures_for_job)

__all__ = ["JOB_FIGURES", "figures_for_job"]
