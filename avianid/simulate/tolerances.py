"""Default error tolerances and table steps of the adaptive integrators (where the settings
leave them None)."""

from __future__ import annotations

# (rtol, atol) of each adaptive method where the settings leave them None, picked from
# work-precision diagrams on the bundled firm-ground trial: Dormand-Prince's
# (avianid.studies.precision) steps in contact are bounded by stability rather than
# accuracy, so a loose atol costs little accuracy there.  Radau's
# (avianid.studies.precision_dynamic: the PD, series-elastic and articulated-foot runs
# against the same runs at 1e-9 / 1e-11): the articulated foot's take-off angle is the
# sensitive figure (its stutter's touch-down time moves with the position error, ~atol /
# speed), and varying the step sequence (first steps after switches, max_step_s) spreads
# it to 8.9e-3 deg at 1e-5 / 1e-6, the edge of the 0.01 deg target, but to 3e-4 deg at
# 1e-5 / 1e-7 (1.8e-6 in speed) for 12 % more evaluations, and 1.2e-5 deg at 1e-6 / 1e-7
# for 47 % more
DEFAULT_TOLERANCES: dict[str, tuple[float, float]] = {"dp5": (1e-7, 1e-5), "radau": (1e-5, 1e-7)}


def tolerances(settings, method: str) -> tuple[float, float]:
    """(rtol, atol) of an adaptive method under ``settings`` (its own where they are None)."""
    rtol, atol = DEFAULT_TOLERANCES[method]
    return (rtol if settings.rtol is None else settings.rtol,
            atol if settings.atol is None else settings.atol)


# node spacing [s] of each adaptive method's table of the prescribed motion where the
# settings leave table_step_s None: Dormand-Prince's Hermite table of the centroidal
# quantities at 5e-4 s is within 4e-8 (relative to each column's range) of direct
# Pinocchio evaluation on the bundled guinea-fowl ground trial (the CoM acceleration; the
# CoM and its rate within 2e-10), moves its take-off speed by 4e-10 (relative) and angle
# by 2e-7 deg, and costs 2.5 x fewer Pinocchio passes than 2e-4 s (for out-of-plane
# models; a planar tree's nodes cost ~3 us each, see avianid.simulate.planar_centroidal);
# Radau's reference-motion table keeps 2e-4 s
DEFAULT_TABLE_STEPS: dict[str, float] = {"dp5": 5e-4, "radau": 2e-4}


def table_step(settings, method: str) -> float:
    """Table node spacing [s] of an adaptive method under ``settings``."""
    step = settings.table_step_s
    return DEFAULT_TABLE_STEPS[method] if step is None else step
