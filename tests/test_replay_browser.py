"""The replays and REPORT.html as a new user sees them: headless Chromium screenshots,
read by colour (avianid.viz.palette keeps the bird's hues apart from every overlay's).

Each bundled replay (the perch dove, the guinea fowl on soft, firm and hard ground) and a
pigeon-like test species, halfway through the animation (in the stance the view is framed
on): the bird's pixels (body and legs; the grey wing bones may reach past the view) fill at
least 10 % of the frame without touching its edges, the leg colour shows inside the
translucent body, every arrow lies inside the frame, the legend is drawn, and the time
readout changes with the frame.  ``AVIANID_SCREENSHOT_DIR`` keeps the screenshots (the
README's come from here).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from avianid.viz import ReplayStyle, write_static_html
from avianid.viz.palette import COLOURS

pytestmark = pytest.mark.browser

W, H = 800, 600
MENU = (slice(0, 24), slice(540, W))  # meshcat's black "Open Controls" bar


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(page: Path | str, out: Path, tmp: Path, *, fragment: str = "", size=(W, H),
               budget_ms: int = 8000):
    """``page``: a file (offline: every request goes to a dead proxy) or an
    http://127.0.0.1 URL (the live viewer: only loopback is reachable)."""
    exe = _chromium()
    if exe is None:
        pytest.skip("Chromium not found; CI installs Debian's chromium package")
    live = isinstance(page, str)
    # any network request but (for the live viewer) loopback goes to a dead proxy
    proxy = ["--proxy-server=http://127.0.0.1:9"]
    proxy += ["--proxy-bypass-list=127.0.0.1"] if live else ["--proxy-bypass-list=<-loopback>"]
    cmd = [exe, "--headless", "--no-sandbox", "--use-angle=swiftshader",
           "--enable-unsafe-swiftshader", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run", *proxy,
           f"--user-data-dir={tmp / ('profile-' + out.stem)}", f"--virtual-time-budget={budget_ms}",
           f"--window-size={size[0]},{size[1]}", f"--screenshot={out}",
           (page if live else page.as_uri()) + fragment]
    out.unlink(missing_ok=True)  # never read a stale screenshot
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert out.exists(), proc.stderr[-2000:]
    import matplotlib.image as mpimg

    return mpimg.imread(out)[..., :3]


def _hsv(rgb):
    from matplotlib.colors import rgb_to_hsv

    hsv = rgb_to_hsv(np.clip(rgb, 0, 1))
    return hsv[..., 0], hsv[..., 1], hsv[..., 2]


def masks(rgb):
    """Pixel classes by colour: body (blue, any shading, blended with white), leg
    (orange), reaction (red), acceleration (black), legend background."""
    h, s, v = _hsv(rgb)
    menu = np.zeros(rgb.shape[:2], bool)
    menu[MENU] = True
    legend = np.all(np.abs(rgb - COLOURS["legend_background"]) < 0.02, axis=-1)
    # the legend is the largest region of its background colour (a blended overlay edge
    # may match that colour in a few stray pixels)
    from scipy import ndimage

    labels, n = ndimage.label(legend)
    if n:
        legend = labels == 1 + int(np.argmax(ndimage.sum(legend, labels, range(1, n + 1))))
    lrows, lcols = np.nonzero(legend)
    legend_box = np.zeros_like(menu)
    if lrows.size:
        legend_box[lrows.min():lrows.max() + 4, lcols.min():lcols.max() + 4] = True
    keep = ~menu & ~legend_box
    return {
        "body": (h > 0.55) & (h < 0.72) & (s > 0.12) & (v > 0.3) & keep,
        "leg": (h > 0.03) & (h < 0.10) & (s > 0.45) & (v > 0.3) & keep,
        "reaction": ((h < 0.02) | (h > 0.97)) & (s > 0.7) & (v > 0.5) & keep,
        "acceleration": (v < 0.12) & keep,
        "legend": legend, "legend_box": legend_box,
    }


def _bbox(mask):
    rows, cols = np.nonzero(mask)
    return rows.min(), rows.max(), cols.min(), cols.max()


def check_replay_screenshot(rgb):
    m = masks(rgb)
    bird = m["body"] | m["leg"]
    r0, r1, c0, c1 = _bbox(bird)
    frame = rgb.shape[0] * rgb.shape[1]
    box_fraction = (r1 - r0 + 1) * (c1 - c0 + 1) / frame
    silhouette = bird.sum() / frame
    # the bird's pixels (body and legs) fill at least 10 % of the frame ...
    assert silhouette >= 0.10, silhouette
    # ... and does not touch its edges
    assert r0 > 2 and c0 > 2 and r1 < rgb.shape[0] - 3 and c1 < rgb.shape[1] - 3, (r0, r1, c0, c1)
    # the leg colour inside the body's outline: leg pixels with body pixels on both sides
    body_rows = {}
    for r, c in zip(*np.nonzero(m["body"]), strict=True):
        lo, hi = body_rows.get(r, (c, c))
        body_rows[r] = (min(lo, c), max(hi, c))
    inside = sum(1 for r, c in zip(*np.nonzero(m["leg"]), strict=True)
                 if r in body_rows and body_rows[r][0] < c - 3 and c + 3 < body_rows[r][1])
    assert inside > 30, inside
    # every arrow is drawn, and inside the frame (no arrow pixel on the border)
    for name in ("reaction", "acceleration"):
        assert m[name].sum() > 50, name
        edge = m[name].copy()
        edge[3:-3, 3:-3] = False
        assert edge.sum() == 0, (name, np.argwhere(edge)[:5])
    # the legend: its background, with the reaction and leg swatches inside it
    assert m["legend"].sum() > 5000
    lb = m["legend_box"]
    h, s, v = _hsv(rgb)
    assert np.sum(lb & (s > 0.7) & ((h < 0.02) | (h > 0.97))) > 50  # reaction swatch
    assert np.sum(lb & (h > 0.03) & (h < 0.10) & (s > 0.45)) > 50   # leg swatch
    return {"box_fraction": box_fraction, "silhouette": silhouette}


# --------------------------------------------------------------------------- replays

@pytest.fixture(scope="module")
def bundled_replays():
    from avianid.jobs.ground import GroundOptions, ground_job
    from avianid.jobs.perch import PerchOptions, perch_job
    from avianid.jobs.result_dir import job_replay

    reps = {"perch": job_replay(perch_job(PerchOptions(compare_without_wings=False)))}
    for k in ("soft", "firm", "hard"):
        reps[f"ground_{k}"] = job_replay(ground_job(GroundOptions(stiffness=k)))
    return reps


@pytest.fixture(scope="module")
def pigeon_replay(tmp_path_factory):
    from avianid.dynamics import support_reactions
    from avianid.jobs.replay import replay_from_reactions
    from avianid.model import load_bird

    from .test_model_parameters import TEST_SPECIES_TOML
    from .test_viz_meshcat import extension

    p = tmp_path_factory.mktemp("species") / "test_pigeon.toml"
    p.write_text(TEST_SPECIES_TOML, encoding="utf-8")
    bird = load_bird(p, "ground")
    # a 0.2 s extension: its deceleration stays below g, so the flat foot never pulls
    traj = extension(bird, np.linspace(0.0, 0.2, 61), duration=0.2)
    return replay_from_reactions(bird, traj, support_reactions(bird, traj), grip=False,
                                 label="test pigeon, flat foot on the ground")


def _shot_dir(tmp_path) -> Path:
    d = os.environ.get("AVIANID_SCREENSHOT_DIR")
    return Path(d) if d else tmp_path


@pytest.mark.parametrize("name", ["perch", "ground_soft", "ground_firm", "ground_hard"])
def test_bundled_replay_screenshot(bundled_replays, name, tmp_path):
    page = write_static_html(bundled_replays[name], tmp_path / f"{name}.html",
                             ReplayStyle(max_frames=80))
    shots = _shot_dir(tmp_path)
    a = screenshot(page, shots / f"replay_{name}.png", tmp_path, fragment="#frame=0.5")
    check_replay_screenshot(a)
    # the time readout follows the animation: another frame, other readout pixels
    b = screenshot(page, tmp_path / f"{name}_late.png", tmp_path, fragment="#frame=0.9")
    readout = (slice(24, 60), slice(W // 2, W))
    assert np.abs(a[readout] - b[readout]).max() > 0.5


def test_pigeon_replay_screenshot(pigeon_replay, tmp_path):
    page = write_static_html(pigeon_replay, tmp_path / "pigeon.html", ReplayStyle(max_frames=60))
    check_replay_screenshot(screenshot(page, _shot_dir(tmp_path) / "replay_pigeon.png",
                                       tmp_path, fragment="#frame=0.5"))


def test_comparison_shows_the_ghost_in_its_colour(bundled_replays, tmp_path):
    from avianid.viz.palette import GHOST_COLOURS

    page = write_static_html(bundled_replays["ground_soft"], tmp_path / "cmp.html",
                             ReplayStyle(max_frames=60), ghosts=[bundled_replays["ground_firm"]])
    rgb = screenshot(page, tmp_path / "cmp.png", tmp_path, fragment="#frame=0.5")
    h, s, v = _hsv(rgb)
    teal_h = _hsv(np.array(GHOST_COLOURS[0][1]))[0]
    ghost = (np.abs(h - teal_h) < 0.03) & (s > 0.3) & ~masks(rgb)["legend_box"]
    assert ghost.sum() > 2000, ghost.sum()


# ------------------------------------------------------------------------ live viewer

def _mid_stance(replay):
    """The replay cut to 0.4 T .. 0.6 T: whichever frame the live page shows when the
    screenshot is taken, it is one of the framed stance."""
    from dataclasses import replace

    T = replay.duration_s
    keep = (replay.t >= 0.4 * T) & (replay.t <= 0.6 * T)
    cut = {name: getattr(replay, name)[keep] for name in (
        "t", "q", "com_world", "acceleration_world", "cop_world", "window_zero_torque_rad",
        "window_torque_rad", "contact_points_world", "contact_forces_world")}
    return replace(replay, **cut)


def test_live_viewer_screenshot(bundled_replays, tmp_path):
    """The live viewer (meshcat's server started by avianid, on 127.0.0.1) in headless
    Chromium: the same bird, arrows and legend as the static page."""
    from avianid.viz import LiveViewer

    rep = _mid_stance(bundled_replays["perch"])
    with LiveViewer() as viewer:
        assert viewer.url.startswith("http://127.0.0.1:")
        assert viewer.show(rep, ReplayStyle(max_frames=20))["frames"].size == 20
        rgb = screenshot(viewer.url, _shot_dir(tmp_path) / "replay_live.png", tmp_path,
                         budget_ms=15000)
    assert not viewer.running
    check_replay_screenshot(rgb)


# ------------------------------------------------------------------------ REPORT.html

def test_report_html_opens_offline_with_its_figures_drawn(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from avianid.studies.report_html import write_report_html
    from avianid.studies.report_rows import Row

    (tmp_path / "figures").mkdir()
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=80)
    ax.plot([0, 1], [0, 1], color=(0.0, 0.8, 0.0), lw=25)  # a green no table cell has
    fig.savefig(tmp_path / "figures" / "fig.png")
    plt.close(fig)
    fields = Row.__dataclass_fields__
    base = {k: "x" for k, f in fields.items() if f.init}  # fitted is derived
    rows = [Row(**{**base, "section": "perch", "statement": "peak F_y/mg", "agrees": True}),
            Row(**{**base, "section": "ground", "statement": "toe-off", "agrees": False})]
    page = write_report_html(tmp_path, rows, ["figures/fig.png", "replays/a.html"])
    text = page.read_text(encoding="utf-8")
    assert "<script" not in text and not re.search(r"(src|href)=['\"]?https?:", text)
    assert "href='replays/a.html'" in text and "data:image/png;base64," in text
    rgb = screenshot(page, tmp_path / "report.png", tmp_path, size=(1000, 1400))
    h, s, v = _hsv(rgb)
    green = (np.abs(h - 1 / 3) < 0.03) & (s > 0.9) & (v > 0.7)
    assert green.sum() > 3000, green.sum()  # the inline figure is drawn
    agree = np.all(np.abs(rgb - [0xD9 / 255, 0xF2 / 255, 0xD9 / 255]) < 0.02, axis=-1)
    assert agree.sum() > 200  # the table's "agrees" cell
