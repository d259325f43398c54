"""The matplotlib import, the paper's colours and what every figure module shares.

Figures are made with ``Figure()`` directly, not ``pyplot``, so nothing is registered in
pyplot's global state and no GUI backend is needed.  Also: :func:`save_figure`, and the
input checks of the plotting functions (labelled results, array shapes).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

try:
    from matplotlib.colors import to_rgba
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Ellipse, Patch, Polygon
except ImportError as err:  # pragma: no cover - matplotlib is a declared dependency
    raise ImportError(
        "avianid.viz's figures need matplotlib; install it with `pip install matplotlib`"
    ) from err

from ..errors import InputError

__all__ = [
    "CASE_COLOURS",
    "Circle",
    "Ellipse",
    "Figure",
    "Line2D",
    "Patch",
    "PathLike",
    "Polygon",
    "save_figure",
    "to_rgba",
]


PathLike = str | os.PathLike

ZERO_TORQUE_COLOUR = "tab:red"
NOSE_DOWN_COLOUR = "tab:blue"
NOSE_UP_COLOUR = "tab:green"
CASE_COLOURS: tuple[str, ...] = ("tab:blue", "tab:green", "tab:red", "tab:purple",
                                 "tab:orange", "tab:brown")
"""Line colours of successive cases (fig. 11: soft, firm, hard)."""
WITH_WINGS_COLOUR = "tab:blue"
WITHOUT_WINGS_COLOUR = "0.55"
COP_COLOUR = "limegreen"
WINDOW_COLOUR = "gold"  # torque-shifted stability window
ZERO_TORQUE_WINDOW_COLOUR = "green"
INVALID_REGION_COLOUR = "0.88"
MINUS_G_COLOUR = "0.75"



def save_figure(fig: Figure, path: PathLike, *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix), creating the folder; returns it."""
    path = Path(path)
    supported = fig.canvas.get_supported_filetypes()
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in supported:
        raise InputError(f"unsupported figure format '.{suffix}'; use one of "
                         f"{', '.join('.' + s for s in sorted(supported))}",
                         field="path", value=str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return path


def _finish(fig: Figure, path: PathLike | None) -> Figure:
    if path is not None:
        save_figure(fig, path)
    return fig


def _labelled(items, kind: type | tuple[type, ...], what: str) -> list[tuple[str, Any]]:
    """A mapping {label: result}, a sequence of results or one result -> [(label, result)]."""
    if isinstance(items, kind):
        pairs = [("", items)]
    elif isinstance(items, Mapping):
        pairs = [(str(k), v) for k, v in items.items()]
    elif isinstance(items, Sequence) and not isinstance(items, str):
        pairs = [("", v) for v in items]
    else:
        raise InputError(f"expected {what}, a sequence of them or a {{label: ...}} mapping",
                         field=what, value=type(items).__name__)
    if not pairs:
        raise InputError("nothing to plot", field=what)
    for label, value in pairs:
        if not isinstance(value, kind):
            raise InputError(f"expected {what}, got {type(value).__name__}",
                             field=label or what)
    return pairs


def _xy(value, n: int, field: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n, 2):
        raise InputError(f"expected shape ({n}, 2), got {arr.shape}", field=field)
    return arr


def _series(value, n: int, field: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise InputError(f"expected shape ({n},), got {arr.shape}", field=field)
    return arr
