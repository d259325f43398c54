"""Joint angle conventions and joint ranges (see :mod:`avianid.conventions` for the definitions).

Converters between the model's relative joint coordinates [rad], Henry et al. (2005)
anatomical included angles [rad] and absolute segment angles to the horizontal [rad];
:func:`check_limits` and :func:`find_limit_violation` for joint ranges.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..conventions import ALL_WING_JOINTS, LEG_JOINTS, LEG_SEGMENTS
from ..errors import InputError, UnknownNameError

__all__ = [
    "ABSOLUTE_SEGMENTS",
    "DEFAULT_LIMITS",
    "LIMIT_TOLERANCE_RAD",
    "absolute_to_relative",
    "anatomical_to_relative",
    "check_limits",
    "find_limit_violation",
    "relative_to_absolute",
    "relative_to_anatomical",
]

_PI = math.pi


DEFAULT_LIMITS: dict[str, tuple[float, float]] = {
    "tmt": (0.0, _PI),
    "ankle": (-_PI, 0.0),
    "knee": (0.0, _PI),
    "hip": (-_PI, 0.0),
    **{name: (-_PI, _PI) for name in ALL_WING_JOINTS},
}
"""Default joint ranges [rad] in relative coordinates.  The leg ranges are the anatomical
included angles' (0, pi) mapped through :mod:`avianid.conventions`; the wing ranges are a
placeholder until the model layer supplies limits from the URDF."""

LIMIT_TOLERANCE_RAD = 1e-9
"""Slack on joint limits so that a value written as exactly 180 deg, which becomes pi only to
rounding, is not rejected.  Values are never clipped."""


def _merged_limits(limits: Mapping[str, tuple[float, float]] | None):
    merged = dict(DEFAULT_LIMITS)
    if limits:
        for name, (lo, hi) in limits.items():
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InputError(f"joint limits must be finite with lo < hi, got ({lo}, {hi})",
                                 source="limits", field=name, value=(lo, hi))
            merged[name] = (float(lo), float(hi))
    return merged


def find_limit_violation(q: np.ndarray, joint_names: Sequence[str],
                         limits: Mapping[str, tuple[float, float]] | None = None
                         ) -> tuple[int, int, int, float, float] | None:
    """First out-of-range value as (column, row index, count in that column, lo, hi), or None.

    ``q``: (n, n_joints) relative joint coordinates [rad]; ``limits`` overrides or extends
    :data:`DEFAULT_LIMITS`.  A joint with no known limits is an :class:`UnknownNameError`: an
    unchecked joint would be a silent hole.
    """
    q = np.asarray(q, dtype=float)
    merged = _merged_limits(limits)
    for j, name in enumerate(joint_names):
        if name not in merged:
            raise UnknownNameError("joint (no limits known)", name, merged)
        lo, hi = merged[name]
        col = q[:, j]
        bad = np.flatnonzero((col < lo - LIMIT_TOLERANCE_RAD) | (col > hi + LIMIT_TOLERANCE_RAD))
        if bad.size:
            return j, int(bad[0]), int(bad.size), lo, hi
    return None


def check_limits(q: np.ndarray, joint_names: Sequence[str],
                 limits: Mapping[str, tuple[float, float]] | None = None, *,
                 source: str | None = None) -> None:
    """Raise :class:`InputError` naming joint, 1-based row and value at the first value of
    ``q`` (n, n_joints) [rad] outside its joint's range (see :func:`find_limit_violation`)."""
    hit = find_limit_violation(q, joint_names, limits)
    if hit is None:
        return
    j, i, count, lo, hi = hit
    name = joint_names[j]
    val = float(np.asarray(q, dtype=float)[i, j])
    raise InputError(
        f"joint '{name}' = {val:.6g} rad ({math.degrees(val):.4g} deg) is outside its range "
        f"[{lo:.4g}, {hi:.4g}] rad ([{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg); "
        f"{count} sample(s) out of range. Check the angle convention and unit, or pass wider "
        "limits", source=source, field=name, row=i + 1, value=val)


def _wrap_near(angle: np.ndarray, centre: float) -> np.ndarray:
    """Angle equivalent to ``angle`` (mod 2 pi) in [centre - pi, centre + pi)."""
    return centre + np.mod(angle - centre + _PI, 2.0 * _PI) - _PI


ABSOLUTE_SEGMENTS: tuple[str, ...] = ("foot",) + LEG_SEGMENTS + ("body",)
"""Segments whose absolute angle phi (anticlockwise from the world horizontal) a file in the
absolute convention gives, from the ground up; phi_body is the back line pointing forward."""

# included angle = offset + sign * q_relative   (conventions.py)
_ANATOMICAL = {"tmt": (0.0, 1.0), "ankle": (_PI, 1.0), "knee": (_PI, -1.0), "hip": (0.0, -1.0)}


def _leg_only(angles: Mapping[str, object], valid: Sequence[str]) -> None:
    for name in angles:
        if name not in valid:
            raise UnknownNameError("leg joint", name, valid)


def anatomical_to_relative(angles: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Henry et al. (2005) included angles [rad] -> relative joint coordinates [rad].

    Keys are the model's leg joint names (the anatomical *toe* angle is keyed ``"tmt"``); any
    subset of them, each value an array of any shape.
    """
    _leg_only(angles, LEG_JOINTS)
    out = {}
    for name, value in angles.items():
        offset, sign = _ANATOMICAL[name]
        out[name] = sign * (np.asarray(value, dtype=float) - offset)
    return out


def relative_to_anatomical(q: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Relative joint coordinates [rad] -> Henry et al. included angles [rad] (same keys)."""
    _leg_only(q, LEG_JOINTS)
    out = {}
    for name, value in q.items():
        offset, sign = _ANATOMICAL[name]
        out[name] = offset + sign * np.asarray(value, dtype=float)
    return out


def _require(mapping: Mapping[str, object], names: Sequence[str], what: str) -> None:
    missing = [n for n in names if n not in mapping]
    if missing:
        raise InputError(f"missing {what} {missing}; all of {list(names)} are needed",
                         field=missing[0])
    _leg_only(mapping, names)


def relative_to_absolute(q: Mapping[str, np.ndarray],
                         phi_foot: np.ndarray | float) -> dict[str, np.ndarray]:
    """Relative leg joint coordinates + foot pitch -> absolute segment angles [rad].

    ``q`` must hold all four leg joints; ``phi_foot`` is the root pitch (direction rear toe
    -> front toe).  Returns phi for every name in :data:`ABSOLUTE_SEGMENTS`, unwrapped (plain
    sums, so a continuous input gives a continuous output).
    """
    _require(q, LEG_JOINTS, "leg joints")
    phi = {"foot": np.asarray(phi_foot, dtype=float)}
    running = phi["foot"]
    for joint, segment in zip(LEG_JOINTS, LEG_SEGMENTS + ("body",), strict=True):
        running = running + np.asarray(q[joint], dtype=float)
        phi[segment] = running
    return phi


def absolute_to_relative(phi: Mapping[str, np.ndarray],
                         limits: Mapping[str, tuple[float, float]] | None = None
                         ) -> dict[str, np.ndarray]:
    """Absolute segment angles [rad] (all of :data:`ABSOLUTE_SEGMENTS`) -> relative leg joints.

    Each joint angle is the difference of its two segments' angles taken modulo 2 pi into the
    2 pi-wide interval centred on the middle of the joint's range (``limits``, default
    :data:`DEFAULT_LIMITS`), so angles measured with atan2 (jumping at +-pi) or in 0..360 give
    the same coordinates.  The root pitch is ``phi["foot"]`` itself.
    """
    _require(phi, ABSOLUTE_SEGMENTS, "segments")
    merged = _merged_limits(limits)
    out = {}
    chain = ABSOLUTE_SEGMENTS
    for joint, parent, child in zip(LEG_JOINTS, chain[:-1], chain[1:], strict=True):
        lo, hi = merged[joint]
        diff = np.asarray(phi[child], dtype=float) - np.asarray(phi[parent], dtype=float)
        out[joint] = _wrap_near(diff, 0.5 * (lo + hi))
    return out
