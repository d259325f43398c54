"""The analytical jumpers of section 2.3: 1D toe-off, the spring leg, 2D tipping.

* :func:`massless_leg_jump` -- figure 2/3: a point-mass body on a massless, vertically
  extensible leg with prescribed length L(t).  In contact the body follows the leg,
  y = L(t), and the ground reaction is R = m (G + L''), eq. 1; the foot leaves the ground
  when L'' < -G (eq. 2), after which the body is ballistic while the leg keeps following
  its profile.
* :func:`spring_leg_jump` -- supplementary material 1: the leg is a linear spring with an
  actuated rest length L0(t); m y'' = max(0, k (L0 - y)) - m G.
* :func:`planar_tipping` -- figure 6: a body (mass m, inertia I) starting at rest above a
  two-toe foot with constant linear and angular acceleration; the CoP by eq. 4 up to the
  onset of tipping.

World frame as in :mod:`avianid.conventions` (y up, nose-up positive); SI units.

Modules: :mod:`.profiles` (leg-length profiles), :mod:`.toe_off`, :mod:`.spring_leg`,
:mod:`.tipping` and :mod:`.figures` (the paper's illustrative cases).
"""

from ._checks import TimeFunction
from .figures import (
    fig3_cases,
    fig6_cases,
    spring_stutter_case,
)
from .profiles import (
    LegProfile,
    braking_profile,
    cosine_profile,
    lock_profile,
    sampled_profile,
)
from .spring_leg import (
    SpringJumpResult,
    smoothstep_rest_length,
    spring_leg_jump,
)
from .tipping import (
    PlanarJumper,
    PlanarJumpResult,
    planar_tipping,
)
from .toe_off import (
    Jump1DResult,
    massless_leg_jump,
)

__all__ = [
    "braking_profile",
    "cosine_profile",
    "fig3_cases",
    "fig6_cases",
    "Jump1DResult",
    "LegProfile",
    "lock_profile",
    "massless_leg_jump",
    "planar_tipping",
    "PlanarJumper",
    "PlanarJumpResult",
    "sampled_profile",
    "smoothstep_rest_length",
    "spring_leg_jump",
    "spring_stutter_case",
    "SpringJumpResult",
    "TimeFunction",
]
