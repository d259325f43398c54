"""Wing kinematics for the take-off upstroke (and, later, wing aerodynamics).

Kinematics (this part): the paper (section 3) drives the dove's wings with the sinusoidal
elevation-and-extension model of Parslew (2015, J. R. Soc. Interface 12:20140953), with the
upstroke period and elevation amplitude estimated from video and "the assumption that the
wing is initially fully flexed and extends to its maximum length at the end of the upstroke".
Here, with s = (t - t_start) / upstroke_period_s:

* shoulder elevation  e(t) = e_mean - A cos(pi s): lowest at t_start, highest at the end of
  the upstroke (s = 1), continuing sinusoidally (downstroke of equal duration) afterwards;
* elbow and wrist flexion go from their fully flexed angles to 0 (fully extended) with the
  half-cosine profile  theta(t) = theta_flexed (1 + cos(pi s)) / 2  for 0 <= s <= 1, and
  stay extended afterwards;
* shoulder sweep, shoulder pitch and wrist twist are held constant;
* before t_start the wing rests in its initial (low, flexed) pose.

Velocity is continuous everywhere; acceleration steps at t_start and (extension only) at the
end of the upstroke, as in any half-cosine profile.  Both wings get identical coordinates: the
model mirrors the right wing's axes, so this is a symmetric flap whose lateral forces cancel.

Aerodynamics (blade-element forces) are not implemented here yet; they will be separate
functions below the kinematics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..conventions import ALL_WING_JOINTS, WING_JOINTS, WING_SIDES
from ..errors import InputError
from .trajectory import JointMotion

__all__ = ["WingKinematicsParams", "wing_motion", "wing_pose"]

_COLUMN = {name: i for i, name in enumerate(WING_JOINTS)}


@dataclass(frozen=True)
class WingKinematicsParams:
    """Parameters of the upstroke wing model (angles in model coordinates, conventions.py).

    Measured (estimate them from video for each bird; no defaults):
        upstroke_period_s: duration of the upstroke [s] (> 0).
        elevation_amplitude_rad: half the peak-to-peak shoulder elevation [rad] (>= 0).

    Assumed (defaults are placeholders, not measurements for any species):
        t_start: time the upstroke begins [s].
        elevation_mean_rad: mid-stroke shoulder elevation [rad]; 0 = horizontal.
        elbow_flexed_rad: elbow angle of the fully flexed wing [rad] (0 = extended);
            140 deg, a folded wing's near-full flexion.
        wrist_flexed_rad: wrist flexion of the fully flexed wing [rad]; 140 deg likewise.
        shoulder_sweep_rad, shoulder_pitch_rad, wrist_twist_rad: constant angles [rad].
    """

    upstroke_period_s: float
    elevation_amplitude_rad: float
    t_start: float = 0.0
    elevation_mean_rad: float = 0.0
    elbow_flexed_rad: float = math.radians(140.0)
    wrist_flexed_rad: float = math.radians(140.0)
    shoulder_sweep_rad: float = 0.0
    shoulder_pitch_rad: float = 0.0
    wrist_twist_rad: float = 0.0

    def __post_init__(self):
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise InputError("must be a finite number", source="WingKinematicsParams",
                                 field=name, value=value)
        if self.upstroke_period_s <= 0:
            raise InputError("must be > 0 [s]", source="WingKinematicsParams",
                             field="upstroke_period_s", value=self.upstroke_period_s)
        if self.elevation_amplitude_rad < 0:
            raise InputError("must be >= 0 [rad]", source="WingKinematicsParams",
                             field="elevation_amplitude_rad",
                             value=self.elevation_amplitude_rad)
        for name in ("elevation_mean_rad", "elbow_flexed_rad", "wrist_flexed_rad",
                     "shoulder_sweep_rad", "shoulder_pitch_rad", "wrist_twist_rad"):
            if abs(getattr(self, name)) > math.pi:
                raise InputError("must be within [-pi, pi] rad (did you give degrees?)",
                                 source="WingKinematicsParams", field=name,
                                 value=getattr(self, name))
        low = self.elevation_mean_rad - self.elevation_amplitude_rad
        high = self.elevation_mean_rad + self.elevation_amplitude_rad
        if low < -math.pi or high > math.pi:
            raise InputError(f"elevation would span [{low:.4g}, {high:.4g}] rad, beyond "
                             "[-pi, pi]", source="WingKinematicsParams",
                             field="elevation_amplitude_rad",
                             value=self.elevation_amplitude_rad)


def wing_pose(params: WingKinematicsParams, t: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, v, a of one wing at times ``t`` (n,) [s]: each (n, 6), columns ``WING_JOINTS``
    [rad, rad/s, rad/s^2].  Pure function of the parameters (see the module docstring)."""
    t = np.asarray(t, dtype=float)
    w = math.pi / params.upstroke_period_s
    phase = w * (t - params.t_start)
    started = phase >= 0.0
    # Clamping the phase to the stroke holds the rest pose before it (cos 0 = 1, sin 0 = 0)
    # and, for the extension, the extended pose after it; only a needs masking, because
    # cos does not vanish where the profiles join the held poses.
    ph_e = np.clip(phase, 0.0, None)
    amp = params.elevation_amplitude_rad
    elev = params.elevation_mean_rad - amp * np.cos(ph_e)
    elev_v = amp * w * np.sin(ph_e)
    elev_a = amp * w * w * np.cos(ph_e) * started

    ph_x = np.clip(phase, 0.0, math.pi)
    flexed = 0.5 * (1.0 + np.cos(ph_x))  # fraction still flexed: 1 -> 0 over the upstroke
    flexed_v = -0.5 * w * np.sin(ph_x)
    flexed_a = -0.5 * w * w * np.cos(ph_x) * (started & (phase <= math.pi))

    n = t.size
    q = np.empty((n, len(WING_JOINTS)))
    v = np.zeros((n, len(WING_JOINTS)))
    a = np.zeros((n, len(WING_JOINTS)))
    col = _COLUMN
    q[:, col["shoulder_elevation"]] = elev
    v[:, col["shoulder_elevation"]] = elev_v
    a[:, col["shoulder_elevation"]] = elev_a
    for joint, flexed_angle in (("elbow", params.elbow_flexed_rad),
                                ("wrist_flexion", params.wrist_flexed_rad)):
        q[:, col[joint]] = flexed_angle * flexed
        v[:, col[joint]] = flexed_angle * flexed_v
        a[:, col[joint]] = flexed_angle * flexed_a
    q[:, col["shoulder_sweep"]] = params.shoulder_sweep_rad
    q[:, col["shoulder_pitch"]] = params.shoulder_pitch_rad
    q[:, col["wrist_twist"]] = params.wrist_twist_rad
    return q, v, a


def wing_motion(params: WingKinematicsParams, t_end: float, *,
                t_begin: float = 0.0) -> JointMotion:
    """Both wings' motion on [t_begin, t_end] [s] over ``conventions.ALL_WING_JOINTS``
    (left then right, identical coordinates).  Stack it with the leg motion using
    ``JointMotion.stack([leg, wings])``."""
    # ALL_WING_JOINTS is the left wing's six names then the right's, so tile the columns.
    def both_wings(t):
        q, v, a = wing_pose(params, t)
        return tuple(np.concatenate([x] * len(WING_SIDES), axis=1) for x in (q, v, a))

    return JointMotion.analytic(both_wings, ALL_WING_JOINTS, t_begin, t_end)
