"""A made-up trial for tests and benchmarks: a smooth leg extension and one wing upstroke.

Not a bird's measured motion.  Each leg joint moves from a crouch q_0 to an extended pose
q_1 with a half-cosine profile over the extension time D,

    q(t) = q_0 + (q_1 - q_0) (1 - cos(pi t / D)) / 2,   t <= D,

(exact velocity and acceleration, at rest at both ends) and then holds q_1; the wings make
one upstroke (0.1 s, 40 deg elevation amplitude: assumed values).
"""

from __future__ import annotations

import math

import numpy as np

from ..conventions import LEG_JOINTS
from ..errors import UnknownNameError
from .trajectory import JointMotion

SYNTHETIC = "synthetic"
"""Kinematics name by which sweeps and studies ask for the synthetic trial."""

SYNTHETIC_TOE_OFF_S = 0.16
"""Toe-off time [s] of the synthetic perch trial."""

# The synthetic trials, per job: (crouch, extended pose) [rad, relative coordinates], the
# extension time and the span [s].  Perch: the inverse-dynamics tests' crouch.  Ground: a
# crouch whose CoM lies over the guinea fowl's foot (a static start on the springs needs
# it), extending in 0.15 s and then held, so that the bird leaves the ground clearly,
# mid-extension (t ~ 0.075 s, ~1.5 m/s for the guinea fowl), and flies to the end; an
# extension still decelerating at the end of the span would make take-off marginal.
_SYNTHETIC = {
    "perch": ({"tmt": 1.3, "ankle": -2.0, "knee": 2.0, "hip": -1.8},
              {"tmt": 0.9, "ankle": -0.7, "knee": 0.9, "hip": -1.1}, 0.2, 0.2),
    "ground": ({"tmt": 2.0, "ankle": -1.45, "knee": 2.3, "hip": -2.2},
               {"tmt": 1.5, "ankle": -0.5, "knee": 0.9, "hip": -1.0}, 0.15, 0.25),
}


def synthetic_motion(job: str = "perch") -> JointMotion:
    """The synthetic trial of ``job`` (leg joints and both wings).

    job: "perch" (0.2 s of extension in a 0.2 s span, toe-off at
        :data:`SYNTHETIC_TOE_OFF_S`) or "ground" (0.15 s of extension in a 0.25 s span).
    """
    if job not in _SYNTHETIC:
        raise UnknownNameError("synthetic trial", str(job), tuple(_SYNTHETIC))
    start, end, duration_s, span_s = _SYNTHETIC[job]
    q0 = np.array([start[j] for j in LEG_JOINTS])
    dq = np.array([end[j] for j in LEG_JOINTS]) - q0
    w = math.pi / duration_s

    def legs(t):
        moving = (t < duration_s)[:, None]
        phase = w * np.minimum(t, duration_s)[:, None]
        return (q0 + dq * 0.5 * (1 - np.cos(phase)),
                np.where(moving, dq * 0.5 * w * np.sin(phase), 0.0),
                np.where(moving, dq * 0.5 * w * w * np.cos(phase), 0.0))

    from .wing import WingKinematicsParams, wing_motion  # only the synthetic trial needs it

    leg = JointMotion.analytic(legs, LEG_JOINTS, 0.0, span_s)
    wings = wing_motion(WingKinematicsParams(upstroke_period_s=0.1,
                                             elevation_amplitude_rad=math.radians(40.0)), span_s)
    return JointMotion.stack([leg, wings])


__all__ = ["SYNTHETIC", "SYNTHETIC_TOE_OFF_S", "synthetic_motion"]
