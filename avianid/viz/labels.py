"""Text in the replay scene: the legend and the time readout, as textured planes.

meshcat (this version) has no text object, and the live viewer's page is meshcat's own,
so text is drawn where both the live viewer and the static page show it: into the scene,
as PNG images (rendered here with Pillow and matplotlib's DejaVu Sans) on flat boxes.  The
time readout is one image per animation frame, each shown on its own frame only.
"""

from __future__ import annotations

import io
from functools import lru_cache

from ._meshcat import mg
from .palette import COLOURS, LEGEND

_FONT_PX = 30
_ROW_PX = 42
_PAD_PX = 12


@lru_cache(maxsize=4)
def _font(size: int):
    from matplotlib import font_manager
    from PIL import ImageFont

    return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)


def _rgb255(rgb) -> tuple[int, int, int]:
    return tuple(int(round(255 * float(c))) for c in rgb[:3])


def _png(image) -> bytes:
    buf = io.BytesIO()
    image.save(buf, format="PNG")
    return buf.getvalue()


def legend_png(entries=None) -> tuple[bytes, tuple[int, int]]:
    """The legend image: a swatch (or the clamp mark) and a name per row, on the legend
    background.  ``entries``: (rgb or "clamp", text) rows; default: :data:`palette.LEGEND`
    with its colours.  Returns (PNG bytes, (width, height) [px])."""
    from PIL import Image, ImageDraw

    if entries is None:
        entries = [("clamp" if name == "clamp" else COLOURS[name], text)
                   for name, text in LEGEND]
    font = _font(_FONT_PX)
    text_w = max(int(font.getlength(text)) for _, text in entries)
    w = _PAD_PX * 3 + 60 + text_w
    h = _PAD_PX * 2 + _ROW_PX * len(entries)
    img = Image.new("RGB", (w, h), _rgb255(COLOURS["legend_background"]))
    draw = ImageDraw.Draw(img)
    draw.rectangle([0, 0, w - 1, h - 1], outline=(60, 60, 60), width=3)
    for i, (rgb, text) in enumerate(entries):
        y = _PAD_PX + i * _ROW_PX
        x0, x1 = _PAD_PX, _PAD_PX + 60
        if rgb == "clamp":  # an arrow shaft with the cross bar
            draw.rectangle([x0, y + 17, x1, y + 23], fill=(0, 0, 0))
            draw.rectangle([x1 - 16, y + 6, x1 - 10, y + 34], fill=(0, 0, 0))
        else:
            draw.rectangle([x0, y + 6, x1, y + 34], fill=_rgb255(rgb))
        draw.text((x1 + _PAD_PX, y + 4), text, fill=(20, 20, 20), font=font)
    return _png(img), (w, h)


def text_png(text: str, *, rgb=(0.08, 0.08, 0.08), size_px: int = _FONT_PX,
             background=None) -> tuple[bytes, tuple[int, int]]:
    """One line of text (transparent background unless ``background`` rgb is given)."""
    from PIL import Image, ImageDraw

    font = _font(size_px)
    w = int(font.getlength(text)) + 2 * _PAD_PX
    h = int(size_px * 1.4)
    fill = (*_rgb255(background), 255) if background is not None else (255, 255, 255, 0)
    img = Image.new("RGBA", (w, h), fill)
    ImageDraw.Draw(img).text((_PAD_PX, int(0.15 * size_px)), text, fill=_rgb255(rgb),
                             font=font)
    return _png(img), (w, h)


def image_plane(png: bytes, width_m: float, size_px: tuple[int, int]):
    """A flat box ``width_m`` wide showing ``png`` upright (height from the aspect ratio),
    drawn over everything; its origin is at the box centre.  Returns (mesh, height_m)."""
    height_m = width_m * size_px[1] / size_px[0]
    # side 0 (front only): the box's back face would show the image mirrored
    material = mg.MeshBasicMaterial(map=mg.ImageTexture(mg.PngImage(png)), transparent=True,
                                    depthTest=False, depthWrite=False, side=0)
    return mg.Mesh(mg.Box([width_m, height_m, 1e-6 * width_m]), material), height_m


def readout_text(t_s: float, toe_off_time_s: float, speed: float | None) -> str:
    """The time readout of one frame: t [ms], t/T and the playback speed."""
    text = f"t = {1e3 * t_s:6.1f} ms   t/T = {t_s / toe_off_time_s:4.2f}"
    if speed is not None:
        text += f"   (x{speed:g} speed)"
    return text


__all__ = ["image_plane", "legend_png", "readout_text", "text_png"]
