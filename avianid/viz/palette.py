"""The replay's fixed, named colours and its one arrow-scale rule (shared by the scene,
its legend and the browser tests).

Arrow rule: one body weight m g of support reaction, and one g of net acceleration, are
drawn ``ARROW_LENGTH_PER_WEIGHT`` x L_max long (L_max: the species' maximum leg length);
an arrow longer than ``ARROW_CLAMP`` x L_max is drawn at that length with a cross bar
near its tip (the clamp mark).
"""

from __future__ import annotations

ARROW_LENGTH_PER_WEIGHT = 0.2
"""Arrow length of one body weight (or of g) [L_max]."""
ARROW_CLAMP = 0.6
"""Longest arrow [L_max] (three body weights); longer ones carry the clamp mark."""
DEFAULT_PERCH_DIAMETER_M = 0.012
"""Perch diameter drawn when the trial does not give ``perch_diameter_m`` [m] (a 12 mm
dowel, the size of a small bird's perch)."""

# RGB in [0, 1].  Hues are kept apart so that a screenshot can be read by colour: the
# bird is blue (body) and orange (legs), nothing else is.
COLOURS = {
    "body": (0.30, 0.45, 0.85),
    "leg": (0.90, 0.45, 0.05),
    "joint": (0.60, 0.25, 0.02),
    "wing": (0.40, 0.42, 0.62),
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

LEGEND = (
    ("reaction", "support reaction at the CoP (1 body weight = L_max/5)"),
    ("acceleration", "net acceleration R/m at the CoM (g = L_max/5)"),
    ("clamp", "arrow clamped at 0.6 L_max (cross bar)"),
    ("com_path", "CoM trail"),
    ("cop", "centre of pressure (CoP)"),
    ("window_zero_torque", "stability window, zero torque"),
    ("window_torque", "stability window, torque-shifted"),
    ("leg", "legs and toes (through the translucent body)"),
)
"""(colour name, text) of each legend row; "clamp" is drawn as the clamp mark."""

__all__ = ["ARROW_CLAMP", "ARROW_LENGTH_PER_WEIGHT", "BODY_OPACITY", "COLOURS",
           "DEFAULT_PERCH_DIAMETER_M", "GHOST_COLOURS", "GHOST_OPACITY", "LEGEND"]
