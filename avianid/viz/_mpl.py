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



TIGHT_PAD_INCHES = 0.1
"""White margin [in] kept around a figure's drawing when it is saved (matplotlib's
``savefig.pad_inches``)."""


PNG_COMPRESS_LEVEL = 3
"""zlib level of the PNG files: on the reproduction's fig. 3 (toe-off) figure, 2070 x 1453 px,
level 3 encodes in 0.24 s against 0.43 s at Pillow's default 6, for a 6 % larger file
(measured)."""


def save_figure(fig: Figure, path: PathLike, *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path`` (format from the suffix), creating the folder; returns it.

    The figure is cropped to its drawing with :data:`TIGHT_PAD_INCHES` of margin, as
    ``bbox_inches="tight"`` does; a PNG is cropped after drawing it once
    (:func:`_png_cropped`), which costs about half of the tight bounding box's two layouts
    and two drawings."""
    path = Path(path)
    supported = fig.canvas.get_supported_filetypes()
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in supported:
        raise InputError(f"unsupported figure format '.{suffix}'; use one of "
                         f"{', '.join('.' + s for s in sorted(supported))}",
                         field="path", value=str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == "png":
        _png_cropped(fig, dpi).save(path, format="png", dpi=(dpi, dpi), pnginfo=_png_info(),
                                    compress_level=PNG_COMPRESS_LEVEL)
    else:
        fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=TIGHT_PAD_INCHES)
    return path


def _png_info():
    from matplotlib import __version__
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    info.add_text("Software", f"Matplotlib version{__version__}, https://matplotlib.org/")
    return info


def _png_cropped(fig: Figure, dpi: int):
    """``fig`` drawn once at ``dpi`` (layout included) as a PIL image, cropped to the
    pixels that differ from the figure's background plus :data:`TIGHT_PAD_INCHES`."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    canvas, old_dpi = fig.canvas, fig.dpi
    try:
        fig.dpi = dpi
        agg = FigureCanvasAgg(fig)
        agg.draw()
        rgba = np.array(agg.buffer_rgba())
    finally:
        fig.dpi = old_dpi
        fig.set_canvas(canvas)
    background = np.round(255 * np.asarray(to_rgba(fig.get_facecolor()))).astype(np.uint8)
    rows, cols = np.nonzero(np.any(rgba != background, axis=2))
    if rows.size:
        pad = int(round(TIGHT_PAD_INCHES * dpi))
        top, bottom = max(rows.min() - pad, 0), min(rows.max() + 1 + pad, rgba.shape[0])
        left, right = max(cols.min() - pad, 0), min(cols.max() + 1 + pad, rgba.shape[1])
        rgba = rgba[top:bottom, left:right]
    return Image.fromarray(rgba, "RGBA")


def axes_title(ax, text: str, **kwargs):
    """``ax.set_title(text, **kwargs)`` at the title's fixed place, the top of the axes plus
    the pad, where that is where matplotlib's automatic placement would put it; call it once
    the axes has its data and limits.

    matplotlib places a title automatically unless it is given its height: at every draw
    it measures the y tick labels of the axes and of its siblings, to lift the title above
    the y axis' offset text (the "1e-10" or "+2.5e3" printed above the axis), which was a
    fifth of the drawing of the eight-panel ground figure (measured).  None of these
    figures has ticks, a label or an axis above its axes, so where the y axis prints no
    offset text the automatic place is the fixed one (the same pixels, tests/test_viz_plots.py).
    Where it would print one (its formatter asked now, on the axes' current ticks), and
    where the caller gives ``y``, the title is left to matplotlib."""
    if "y" in kwargs or _has_y_offset_text(ax):
        return ax.set_title(text, **kwargs)
    return ax.set_title(text, y=1.0, **kwargs)


def _has_y_offset_text(ax) -> bool:
    """Whether the y axis of ``ax`` would print an offset or multiplier text above it, on
    its current ticks and limits."""
    formatter = ax.yaxis.get_major_formatter()
    formatter.set_locs(ax.yaxis.get_majorticklocs())  # set again from the drawn ticks at draw
    return bool(formatter.get_offset())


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
