"""Forward contact dynamics: settings, results, engines, integrators and contact switching."""

from .engine import (
    INTEGRATORS,
    SimulationSettings,
    articulated_foot_joints,
    simulate,
)
from .events import (
    ContactTransition,
    Event,
    contact_timeline,
)

__all__ = [
    "articulated_foot_joints",
    "contact_timeline",
    "ContactTransition",
    "Event",
    "INTEGRATORS",
    "simulate",
    "SimulationSettings",
]
