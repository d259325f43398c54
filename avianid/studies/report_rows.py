"""The rows of ``avianid reproduce``'s report: one paper statement each, and the run that
collects them (:class:`Reproduction`)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Row:
    """One statement: ``paper`` and ``toolkit`` as text, ``agrees`` True/False/None
    (None: not checkable here), ``criterion`` how agreement was judged; ``cause``, for a
    row that does not agree, the measured explanation (or "unexplained: ...")."""

    section: str
    statement: str
    paper: str
    toolkit: str
    agrees: bool | None
    criterion: str = ""
    cause: str = ""

    def __post_init__(self) -> None:
        # a verdict computed with numpy is a numpy bool, which `is True` does not match:
        # store a plain bool so that every count of the report sees it
        if self.agrees is not None:
            object.__setattr__(self, "agrees", bool(self.agrees))


@dataclass
class Reproduction:
    """What one reproduction collects.

    rows: the report's statements, in report order.
    results: the result objects the figures, tables and replays are drawn from.
    timings_s: wall time of each step [s].
    """

    rows: list[Row] = field(default_factory=list)
    results: dict = field(default_factory=dict)
    timings_s: dict = field(default_factory=dict)
