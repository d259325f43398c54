"""Forward contact dynamics: settings, results, engines, integrators and contact switching."""

from .api import simulate
from .events import (
    ContactTransition,
    Event,
    contact_timeline,
)
from .integrators import INTEGRATOR_CHOICES, INTEGRATOR_FUNCTIONS
from .multibody import articulated_foot_joints
from .result import SimulationResult, SimulationSummary
from .settings import PrescribedMotion, SimulationSettings

#: the user-facing integrator choices (the name the sweep and older callers use)
INTEGRATORS = INTEGRATOR_CHOICES

__all__ = [
    "articulated_foot_joints",
    "contact_timeline",
    "ContactTransition",
    "Event",
    "INTEGRATOR_CHOICES",
    "INTEGRATOR_FUNCTIONS",
    "INTEGRATORS",
    "PrescribedMotion",
    "simulate",
    "SimulationResult",
    "SimulationSettings",
    "SimulationSummary",
]
