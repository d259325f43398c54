"""The replay's fixed, named colours and its one arrow-scale rule (shared by the scene,
its legend and the browser tests).

Arrow rule: one body weight m g of support reaction, and one g of net acceleration, are
drawn ``ARROW_LENGTH_PER_WEIGHT`` x L_max long (L_max: the species' maximum leg length);
an arrow longer than ``ARROW_CLAMP`` x L_max is drawn at that length with a cross bar
near its tip (the clamp mark).
"""

from __future__ import annotations

from ..jobs.replay import DEFAULT_PERCH_DIAMETER_M

ARROW_LENGTH_PER_WEIGHT = 1 / 6
"""Arrow length of one body weight (or of g) [L_max]."""
ARROW_CLAMP = 0.4
"""Longest arrow [L_max] (2.4 body weights); longer ones carry the clamp mark.  Short
enough that the arrows above a standing bird leave it a good part of the frame."""

# RGB in [0, 1].  Hues are kept apart so that a screenshot can be read by colour: the
# bird is blue (body) and orange (legs), nothing else is.
COLOURS = {
    "body": (0.30, 0.45, 0.85),
    "leg": (0.90, 0.45, 0.05),
    "joint": (0.60, 0.25, 0.02),
    "wing": (0.50, 0.50, 0.54),  # grey: a wing beat may leave the framed view
    "reaction": (0.85, 0.05, 0.10),
    "acceleration": (0.0, 0.0, 0.0),
    "com_path": (0.75, 0.10, 0.65),
    "com_marker": (0.10, 0.10, 0.10),
    "cop": (0.0, 0.45, 0.10),
    "window_zero_torque": (0.10, 0.70, 0.20),
    "window_torque": (1.0, 0.80, 0.0),
    "ground": (0.62, 0.58, 0.52),
    "perch": (0.42, 0.33, 0.25),
    "legend_background": (0.99, 0.97, 0.88),
}
BODY_OPACITY = 0.3
"""The body spheroid's opacity: the legs and wing bones show through it."""

# Ghost birds of a comparison (the second, third, ... result), in this order.
GHOST_COLOURS = (
    ("teal", (0.0, 0.60, 0.60)),
    ("purple", (0.55, 0.20, 0.85)),
    ("olive", (0.50, 0.50, 0.0)),
    ("grey", (0.45, 0.45, 0.45)),
)
GHOST_OPACITY = 0.45

_PER_WEIGHT = f"L_max/{1 / ARROW_LENGTH_PER_WEIGHT:g}"
LEGEND = (
    ("reaction", f"support reaction at the CoP (1 body weight = {_PER_WEIGHT})"),
    ("acceleration", f"net acceleration R/m at the CoM (g = {_PER_WEIGHT})"),
    ("clamp", f"arrow clamped at {ARROW_CLAMP:g} L_max (cross bar)"),
    ("com_path", "CoM trail"),
    ("cop", "centre of pressure (CoP)"),
    ("window_zero_torque", "stability window, zero torque"),
    ("window_torque", "stability window, torque-shifted"),
    ("leg", "legs and toes (through the translucent body)"),
)
"""(colour name, text) of each legend row; "clamp" is drawn as the clamp mark."""


def perch_legend(diameter_m: float | None) -> str:
    """The perch's legend row: its diameter, and where it comes from (the kinematics file's
    metadata key ``perch_diameter_m``, else the default)."""
    if diameter_m is None:
        return f"perch, {DEFAULT_PERCH_DIAMETER_M * 1e3:g} mm diameter (default; key perch_diameter_m)"
    return f"perch, {diameter_m * 1e3:.3g} mm diameter (key perch_diameter_m)"


__all__ = ["ARROW_CLAMP", "ARROW_LENGTH_PER_WEIGHT", "BODY_OPACITY", "COLOURS",
           "DEFAULT_PERCH_DIAMETER_M", "GHOST_COLOURS", "GHOST_OPACITY", "LEGEND", "perch_legend"]
