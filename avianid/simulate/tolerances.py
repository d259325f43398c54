"""Default error tolerances of the adaptive integrators (where the settings leave them None)."""

from __future__ import annotations

# (rtol, atol) of each adaptive method where the settings leave them None, picked from
# work-precision diagrams on the bundled firm-ground trial (avianid.studies.precision):
# Dormand-Prince's steps in contact are bounded by stability rather than accuracy, so a
# loose atol costs little accuracy there; Radau's results drift beyond 1e-5 / 1e-7
DEFAULT_TOLERANCES: dict[str, tuple[float, float]] = {"dp5": (1e-7, 1e-5), "radau": (1e-5, 1e-7)}


def tolerances(settings, method: str) -> tuple[float, float]:
    """(rtol, atol) of an adaptive method under ``settings`` (its own where they are None)."""
    rtol, atol = DEFAULT_TOLERANCES[method]
    return (rtol if settings.rtol is None else settings.rtol,
            atol if settings.atol is None else settings.atol)
