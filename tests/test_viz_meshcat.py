"""meshcat replay: overlay geometry against closed forms, the drawn scene against Pinocchio's
kinematics, the static HTML offline in headless Chromium, the live server on loopback only."""

from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

from avianid.conventions import FRAME_BODY_COG, FRAME_FRONT_TOE, FRAME_REAR_TOE, G
from avianid.dynamics import support_reactions
from avianid.errors import InputError
from avianid.model import load_bird
from avianid.viz import ReplayData, ReplayStyle, replay_from_reactions, write_static_html
from avianid.viz import scene as sc

CROUCH = {"tmt": 1.3, "ankle": -2.0, "knee": 2.0, "hip": -1.8}
# Leg extension from the crouch (and a wing beat), reached at t = T; fast enough that
# the deceleration at the end exceeds g, so the perch grip pulls (F_y < 0) there.
EXTENSION = {"tmt": 0.2, "ankle": 0.9, "knee": -0.9, "hip": 0.5,
             "left_shoulder_elevation": 0.6, "right_shoulder_elevation": 0.6}


@dataclass
class Traj:
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    joint_names: tuple


def extension(bird, t, duration=0.1):
    """q = crouch + d (1 - cos(pi t / T)) / 2 for every model joint, with exact v and a."""
    names = bird.joint_names
    c = np.array([CROUCH.get(n, 0.0) for n in names])
    d = np.array([EXTENSION.get(n, 0.0) for n in names])
    w = np.pi / duration
    arg = np.outer(t, np.full(len(names), w))
    return Traj(t, c + 0.5 * d * (1 - np.cos(arg)), 0.5 * d * w * np.sin(arg),
                0.5 * d * w**2 * np.cos(arg), names)


@pytest.fixture(scope="module")
def dove():
    return load_bird("diamond_dove", "ground")


@pytest.fixture(scope="module")
def perch_case(dove):
    traj = extension(dove, np.linspace(0.0, 0.1, 61))
    reactions = support_reactions(dove, traj)
    return traj, reactions, replay_from_reactions(dove, traj, reactions)


# ----------------------------------------------------------------------------- ReplayData


def test_replay_data_rejects_bad_shapes_naming_the_field(dove, perch_case):
    _, _, rep = perch_case
    base = dict(bird=dove, t=rep.t, q=rep.q, com_world=rep.com_world,
                acceleration_world=rep.acceleration_world, cop_world=rep.cop_world,
                window_zero_torque_rad=rep.window_zero_torque_rad,
                window_torque_rad=rep.window_torque_rad)
    ReplayData(**base)  # valid as given
    bad = {"q": rep.q[:, :-1], "com_world": rep.com_world[:-1],
           "cop_world": np.full_like(rep.cop_world, np.inf), "t": rep.t[::-1]}
    for field, value in bad.items():
        with pytest.raises(InputError) as err:
            ReplayData(**{**base, field: value})
        assert err.value.field == field
    with pytest.raises(InputError, match="both"):
        ReplayData(**base, contact_points_world=np.zeros((rep.n_frames, 1, 2)))
    with pytest.raises(InputError) as err:
        ReplayData(**base, contact_points_world=np.zeros((rep.n_frames, 2, 2)),
                   contact_forces_world=np.zeros((rep.n_frames, 1, 2)))
    assert err.value.field == "contact_forces_world"
    assert ReplayData(**base).n_contacts == 0


# ------------------------------------------------------------------- replay_from_reactions


def test_joints_mapped_by_name_and_perch_kind_gives_the_same_pose(dove, perch_case):
    traj, reactions, rep = perch_case
    order = np.random.default_rng(1).permutation(len(traj.joint_names))
    shuffled = Traj(traj.t, np.c_[traj.q[:, order], traj.t], None, None,
                    tuple(np.array(traj.joint_names)[order]) + ("extra",))
    np.testing.assert_array_equal(replay_from_reactions(dove, shuffled, reactions).q, rep.q)
    perch = load_bird("diamond_dove", "perch")
    np.testing.assert_array_equal(replay_from_reactions(perch, traj, reactions).q, rep.q[:, 3:])
    # A contact pose other than the one the reactions were computed with is refused.
    with pytest.raises(InputError, match="CoM differs"):
        replay_from_reactions(dove, traj, reactions, root_pitch_rad=0.1)
    with pytest.raises(InputError) as err:
        replay_from_reactions(dove, Traj(traj.t, traj.q[:, 1:], None, None,
                                         traj.joint_names[1:]), reactions)
    assert err.value.field == "tmt"


def test_acceleration_arrow_is_com_second_derivative_minus_gravity(dove):
    """Independent of the RNEA: central differences of the CoM path; error O(dt^2)."""
    traj = extension(dove, np.linspace(0.0, 0.1, 401))
    rep = replay_from_reactions(dove, traj, support_reactions(dove, traj))
    dt = traj.t[1] - traj.t[0]
    fd = (rep.com_world[2:] - 2 * rep.com_world[1:-1] + rep.com_world[:-2]) / dt**2
    err = np.max(np.abs(fd + [0.0, G] - rep.acceleration_world[1:-1]))
    assert err < 2e-3 * G, err


def test_grip_windows_are_the_contact_line_and_the_acceleration_line(perch_case):
    """Paper fig. 8b: CoP under the contact, yellow line along R_P/m, green line from the
    contact through the CoG."""
    _, reactions, rep = perch_case
    c = reactions.contact_point_world
    com, acc = rep.com_world, rep.acceleration_world
    pushing = acc[:, 1] * reactions.mass_kg >= 1e-3 * reactions.mass_kg * G
    assert 0 < pushing.sum() < rep.n_frames  # both cases occur (the grip pulls at first)
    theta = np.arctan2(acc[:, 1], acc[:, 0])
    np.testing.assert_allclose(rep.window_torque_rad[pushing], np.c_[theta, theta][pushing],
                               atol=1e-12)
    assert np.all(np.isnan(rep.window_torque_rad[~pushing]))
    zero = np.arctan2(com[:, 1] - c[1], com[:, 0] - c[0])
    np.testing.assert_allclose(rep.window_zero_torque_rad, np.c_[zero, zero], atol=1e-12)
    np.testing.assert_array_equal(rep.cop_world[pushing], np.broadcast_to(c, (pushing.sum(), 2)))
    assert np.all(np.isnan(rep.cop_world[~pushing]))
    np.testing.assert_allclose(rep.contact_forces_world[:, 0], reactions.force_world)


def test_flat_foot_cop_from_kinematics_matches_the_support_wrench(dove, perch_case):
    traj, reactions, _ = perch_case
    rep = replay_from_reactions(dove, traj, reactions, grip=False)
    f, c = reactions.force_world, reactions.contact_point_world
    moment_origin = reactions.moment_contact + c[0] * f[:, 1] - c[1] * f[:, 0]
    ok = f[:, 1] >= 1e-3 * reactions.weight_n
    np.testing.assert_allclose(rep.cop_world[ok, 0], moment_origin[ok] / f[ok, 1],
                               rtol=1e-9, atol=1e-12)
    pin.framesForwardKinematics(dove.model, dove.data, rep.q[0])
    toes = [dove.data.oMf[dove.frames[n]].translation[:2] for n in (FRAME_REAR_TOE,
                                                                     FRAME_FRONT_TOE)]
    com = rep.com_world
    for e, toe in enumerate(toes):  # zero-torque edges: from each toe up through the CoG
        np.testing.assert_allclose(rep.window_zero_torque_rad[:, e],
                                   np.arctan2(com[:, 1] - toe[1], com[:, 0] - toe[0]),
                                   atol=1e-12)


# ----------------------------------------------------------------------------- kernels


def _apply(m, xy):
    return (m @ np.array([xy[0], xy[1], 0.0, 1.0]))[:2]


def _same_pair(got, want, atol) -> bool:
    """The two points equal the two expected ones, in either order."""
    def close(a, b):
        return np.allclose(a, b, rtol=0.0, atol=atol)
    return ((close(got[0], want[0]) and close(got[1], want[1]))
            or (close(got[0], want[1]) and close(got[1], want[0])))


def test_triangle_pose_maps_the_unit_triangle_onto_any_triangle():
    rng = np.random.default_rng(7)
    v1 = rng.normal(size=(200, 2))
    v2 = rng.normal(size=(200, 2))
    v2[:20] = 0.3 * v1[:20]  # degenerate: a line
    v2[20:40] = -v1[20:40] * 2.0  # degenerate through the apex
    pq, ps, cq = sc.triangle_pose(v1, v2)
    for k in range(200):
        m = sc.compose(np.zeros(3), pq[k], ps[k]) @ sc.compose(np.zeros(3), cq[k])
        assert _same_pair([_apply(m, (1, 0)), _apply(m, (0, 1))], [v1[k], v2[k]], 1e-8), k


def test_arrow_tip_and_shaft_end_land_on_the_vector():
    rng = np.random.default_rng(3)
    start = rng.normal(size=(50, 2))
    vec = rng.normal(size=(50, 2)) * rng.uniform(0.01, 2.0, (50, 1))
    vec[-1] = np.nan
    head = 0.2
    (pos, quat, visible), shaft, head_p, head_s = sc.arrow_pose(start, vec, head)
    assert not visible[-1] and visible[:-1].all()
    for k in range(49):
        arrow = sc.compose(pos[k], quat[k])
        tip = _apply(arrow @ sc.compose(head_p[k], (0, 0, 0, 1), head_s[k]), (head, 0.0))
        np.testing.assert_allclose(tip, start[k] + vec[k], atol=1e-12)
        length = np.hypot(*vec[k])
        shaft_end = _apply(arrow @ sc.compose(np.zeros(3), (0, 0, 0, 1), shaft[k]), (1, 0))
        np.testing.assert_allclose(shaft_end, start[k] + vec[k] * max(length - head, 1e-9)
                                   / length, atol=1e-9)


def test_sector_rays_reach_the_ground_line_through_the_toes():
    rng = np.random.default_rng(5)
    apex = np.c_[rng.uniform(-1, 1, 30), rng.uniform(0.2, 1.0, 30)]
    toes = np.c_[rng.uniform(-1.5, 1.5, 30), rng.uniform(-1.5, 1.5, 30)]
    y0 = -0.1
    edges = np.arctan2(apex[:, 1:2] - y0, apex[:, 0:1] - toes)  # from each toe up through G
    rays, visible = sc.sector_rays(apex, edges, y0, cap=100.0)
    assert visible.all()
    ends = apex[:, None, :] + rays
    np.testing.assert_allclose(ends[..., 0], toes, atol=1e-12)
    np.testing.assert_allclose(ends[..., 1], y0, atol=1e-12)
    capped, _ = sc.sector_rays(apex, edges, y0, cap=0.05)
    np.testing.assert_allclose(np.hypot(capped[..., 0], capped[..., 1]), 0.05, rtol=1e-12)
    _, vis = sc.sector_rays(apex, np.full((30, 2), np.nan), y0, cap=1.0)
    assert not vis.any()


def test_frame_indices_are_nearest_to_uniform_times():
    t = np.sort(np.random.default_rng(2).uniform(0.0, 1.0, 1000))
    idx = sc.frame_indices(t, 50)
    assert idx[0] == 0 and idx[-1] == 999 and len(idx) == 50
    targets = np.linspace(t[0], t[-1], 50)
    nearest = np.abs(t[None, :] - targets[:, None]).argmin(axis=1)
    np.testing.assert_array_equal(idx, nearest)
    np.testing.assert_array_equal(sc.frame_indices(t[:30], 50), np.arange(30))


# ------------------------------------------------------------------------ the drawn scene


class Scene:
    """The scene a static HTML page builds, read back from the page's own command list
    (what the browser executes), applied in order as meshcat's viewer does."""

    def __init__(self, page: str):
        body = page.split("var commands = [", 1)[1].split("];", 1)[0]
        blobs = re.findall(r'"([A-Za-z0-9+/=]+)"', body)
        self.objects, self.transform, self.props, self.clips = {}, {}, {}, {}
        self.options = None
        for blob in blobs:
            cmd = umsgpack.unpackb(base64.b64decode(blob))
            path = cmd["path"].rstrip("/")
            if cmd["type"] == "set_object":
                self.objects[path] = cmd["object"]
            elif cmd["type"] == "set_transform":
                self.transform[path] = np.array(cmd["matrix"]).reshape(4, 4).T
            elif cmd["type"] == "set_property":
                self.props.setdefault(path, {})[cmd["property"]] = cmd["value"]
            elif cmd["type"] == "set_animation":
                self.clips = {a["path"]: a["clip"] for a in cmd["animations"]}
                self.options = cmd["options"]
            else:
                raise AssertionError(f"unexpected command {cmd['type']}")

    def geometry(self, path: str) -> dict:
        return self.objects[path]["geometries"][0]

    def local(self, path: str, k: int) -> np.ndarray:
        m = self.transform.get(path, np.eye(4))
        clip = self.clips.get(path)
        if clip is None:
            return m
        scale = np.linalg.norm(m[:3, :3], axis=0)
        pos, quat = m[:3, 3], pin.Quaternion(m[:3, :3] / scale).coeffs()
        for track in clip["tracks"]:
            key = track["keys"][k]
            assert key["time"] == k
            if track["name"] == ".position":
                pos = key["value"]
            elif track["name"] == ".quaternion":
                quat = key["value"]
            elif track["name"] == ".scale":
                scale = key["value"]
        return sc.compose(pos, quat, scale)

    def visible(self, path: str, k: int) -> bool:
        for track in self.clips.get(path, {"tracks": []})["tracks"]:
            if track["name"] == ".visible":  # a boolean track holds its last key's value
                return bool([key for key in track["keys"] if key["time"] <= k][-1]["value"])
        return bool(self.props.get(path, {}).get("visible", True))

    def world(self, path: str, k: int = 0) -> np.ndarray:
        """Pose of a node in the avianid world (the chain below /meshcat/avianid)."""
        parts = path.strip("/").split("/")
        assert parts[:2] == ["meshcat", sc.ROOT]
        m = np.eye(4)
        for i in range(3, len(parts) + 1):
            m = m @ self.local("/" + "/".join(parts[:i]), k)
        return m


def _scene(replay, style=None):
    page = sc.static_html(replay, style)
    import meshcat

    summary = sc.draw_replay(meshcat.Visualizer(window=sc.RecordingWindow()), replay, style)
    return Scene(page), summary


P = f"/meshcat/{sc.ROOT}"


def test_bird_visuals_follow_pinocchio_kinematics(dove, perch_case):
    _, _, rep = perch_case
    scene, summary = _scene(rep)
    model, data = dove.model, dove.data
    frames = summary["frames"]
    for k in (0, len(frames) // 2, len(frames) - 1):
        pin.framesForwardKinematics(model, data, rep.q[frames[k]])
        joint = {n: data.oMi[model.getJointId(n)].translation
                 for n in ("tmt", "ankle", "knee", "hip")}
        # meshcat cylinders run along their own y axis, +-height/2: the ends are the joints.
        for seg, (j0, j1) in {"tarsometatarsus_0": ("tmt", "ankle"),
                              "tibiotarsus_0": ("ankle", "knee"),
                              "femur_0": ("knee", "hip")}.items():
            path = f"{P}/bird/{j0}/{seg}"
            m, h = scene.world(path, k), scene.geometry(path)["height"]
            for sign, jn in ((-1, j0), (1, j1)):
                np.testing.assert_allclose((m @ [0, sign * h / 2, 0, 1])[:3], joint[jn],
                                           atol=1e-12)
        # The body: the ellipsoid (a, b, b) on the unshifted CoG, long axis on the back line.
        path = f"{P}/bird/hip/body_0"
        assert scene.geometry(path)["type"] == "SphereGeometry"
        m = scene.world(path, k) @ np.array(scene.objects[path]["object"]["matrix"]).reshape(4, 4).T
        a, b = dove.morphology.body_semi_axes_m
        np.testing.assert_allclose(m[:3, 3], data.oMf[dove.frames[FRAME_BODY_COG]].translation,
                                   atol=1e-12)
        np.testing.assert_allclose(m[:3, :3], data.oMf[dove.frames["body"]].rotation
                                   @ np.diag([a, b, b]), atol=1e-12)
    # The root node stands the avianid world (y up) upright in meshcat's z-up scene and
    # centres the view on the origin, where the orbit controls look.
    root = scene.transform[P]
    np.testing.assert_allclose(root[:3, :3] @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(root[:3, :3] @ [1, 0, 0], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose((root @ np.r_[summary["center_m"], 0, 1])[:3], 0, atol=1e-15)
    assert not scene.props["/Background"]["visible"] and not scene.props["/Grid"]["visible"]
    assert scene.objects["/Cameras/default/rotated"]["object"]["type"] == "OrthographicCamera"
    cam = scene.props["/Cameras/default/rotated/<object>"]["position"]
    assert cam[0] == cam[1] == 0 and cam[2] > 0  # looking along -z at the sagittal plane


def test_perch_and_ground_models_draw_the_same_bird(dove, perch_case):
    traj, reactions, rep = perch_case
    perch = load_bird("diamond_dove", "perch")
    style = ReplayStyle(max_frames=12)
    ground_scene, summary = _scene(rep, style)
    perch_scene, _ = _scene(replay_from_reactions(perch, traj, reactions), style)
    shapes = [p for p in ground_scene.objects if p.startswith(f"{P}/bird/")]
    urdf = [p for p in shapes if not re.search(r"(_joint[01]|_tip)$", p)]
    assert len(urdf) == len(dove.visual_model().geometryObjects) == 11
    # every bone is a capsule: a joint sphere at each end of each of the 10 cylinders,
    # plus the two toe tips
    assert len(shapes) == 11 + 2 * 10 + 2
    for path in shapes:
        other = path.replace("/bird/root_joint/", "/bird/universe/")
        for k in range(len(summary["frames"])):
            np.testing.assert_allclose(perch_scene.world(other, k), ground_scene.world(path, k),
                                       atol=1e-12)


def test_style_is_validated():
    for field, value in (("fps", 0.0), ("max_frames", 0), ("max_frames", 2.5),
                         ("acceleration_scale_s2", -1.0), ("view_half_height_m", np.nan)):
        with pytest.raises(InputError) as err:
            ReplayStyle(**{field: value})
        assert err.value.field == field


def _vertices(scene, path) -> np.ndarray:
    packed = scene.geometry(path)["data"]["attributes"]["position"]["array"]
    return np.frombuffer(packed.data, dtype=np.float32).reshape(-1, 3).astype(float)


def test_overlays_land_where_the_paper_draws_them(perch_case):
    _, reactions, rep = perch_case
    scale = 0.003  # [m per m/s^2]
    scene, summary = _scene(rep, ReplayStyle(acceleration_scale_s2=scale, max_frames=40,
                                             arrow_clamp_m=1.0))
    frames = summary["frames"]
    assert len(frames) == 40
    assert all(len(t["keys"]) == 40 for p, c in scene.clips.items() for t in c["tracks"]
               if "/readout/" not in p)
    assert scene.options["repetitions"] == float("inf")
    c = reactions.contact_point_world
    head = _vertices(scene, f"{P}/acceleration/head/shape")
    head_tip = np.r_[head[head[:, 0].argmax()], 1.0]
    cop_apex = np.r_[_vertices(scene, f"{P}/cop/shape")[0], 1.0]
    cap = 3.0 * np.max(rep.com_world[:, 1] - rep.ground_y_m)
    n_on = 0
    for k, i in enumerate(frames):
        g, acc = rep.com_world[i], rep.acceleration_world[i]
        # Black arrow: from the CoG to CoG + scale * R_P/m.
        tip = scene.world(f"{P}/acceleration/head", k) @ head_tip
        np.testing.assert_allclose(tip[:2], g + scale * acc, atol=1e-8)
        # Red arrow: the support reaction at the contact (the CoP, or the contact while
        # the grip pulls); its default scale (acceleration scale / mass) makes it the
        # acceleration arrow again, since R = m R_P/m = the support force.
        tip = scene.world(f"{P}/reaction/head", k) @ head_tip
        np.testing.assert_allclose(tip[:2], c + scale * acc, atol=1e-8)
        np.testing.assert_allclose(scale * acc * reactions.mass_kg,
                                   scale * reactions.force_world[i], atol=1e-9)
        # Green line: from the CoG down to the ground exactly at the contact (TMT joint).
        for e in (0, 1):
            end = scene.world(f"{P}/window_zero_torque/edge{e}", k) @ [1, 0, 0, 1]
            np.testing.assert_allclose(end[:2], c, atol=1e-12)
        # Yellow line (along the net acceleration, to the ground line or the cap) and the
        # CoP (green triangle, apex at the contact): hidden while the grip pulls.
        on = bool(np.isfinite(rep.window_torque_rad[i, 0]))
        n_on += on
        for path in ("window_torque/edge0", "window_torque/fill", "cop"):
            assert scene.visible(f"{P}/{path}", k) == on, (path, k)
        if on:
            theta = np.arctan2(acc[1], acc[0])
            length = min((g[1] - rep.ground_y_m) / np.sin(theta), cap)
            end = scene.world(f"{P}/window_torque/edge1", k) @ [1, 0, 0, 1]
            np.testing.assert_allclose(end[:2], g - length * np.r_[np.cos(theta), np.sin(theta)],
                                       atol=1e-12)
            apex = scene.world(f"{P}/cop", k) @ cop_apex
            np.testing.assert_allclose(apex[:2], c, atol=1e-12)
        np.testing.assert_allclose(scene.world(f"{P}/com_marker", k)[:2, 3], g, atol=1e-15)
    assert 0 < n_on < len(frames)


def test_flat_foot_sector_spans_the_foot(dove, perch_case):
    """grip=False: the green sector is the triangle CoG - rear toe - front toe."""
    traj, reactions, _ = perch_case
    rep = replay_from_reactions(dove, traj, reactions, grip=False)
    scene, summary = _scene(rep, ReplayStyle(max_frames=10))
    pin.framesForwardKinematics(dove.model, dove.data, rep.q[0])
    toes = [dove.data.oMf[dove.frames[n]].translation[:2] for n in (FRAME_REAR_TOE,
                                                                      FRAME_FRONT_TOE)]
    for k, i in enumerate(summary["frames"]):
        m = scene.world(f"{P}/window_zero_torque/fill/v", k)
        np.testing.assert_allclose((m @ [0, 0, 0, 1])[:2], rep.com_world[i], atol=1e-15)
        got = [(m @ [x, y, 0, 1])[:2] for x, y in ((1, 0), (0, 1))]
        assert _same_pair(got, toes, 1e-12), k


def test_static_html_file_is_self_contained_and_written_atomically(perch_case, tmp_path):
    _, _, rep = perch_case
    out = write_static_html(rep, tmp_path / "replay.html", ReplayStyle(max_frames=30))
    assert out == tmp_path / "replay.html" and os.listdir(tmp_path) == ["replay.html"]
    assert (out.stat().st_mode & 0o777) == 0o644
    page = out.read_text(encoding="utf-8")
    assert 0.5e6 < len(page) < 5e6
    assert "new MeshCat.Viewer" in page and "<title>avianid replay</title>" in page
    # Nothing is loaded from elsewhere: no external scripts, styles, or fetches.
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", page)
    tail = page.split("new MeshCat.Viewer", 1)[1]
    assert "fetch(" not in tail and "http" not in tail
    with pytest.raises(InputError):
        write_static_html(rep, tmp_path / "missing" / "replay.html")
    # An existing file is replaced whole.
    out.write_text("old", encoding="utf-8")
    write_static_html(rep, out, ReplayStyle(max_frames=5))
    assert out.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


# ----------------------------------------------------------------------------- browser

BODY_RGB = np.array([0.45, 0.55, 0.75])  # avianid.model.urdf's "body" material


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return "/usr/bin/chromium" if os.access("/usr/bin/chromium", os.X_OK) else None


def _body_pixels(rgb: np.ndarray) -> int:
    """Pixels with the body's hue (any shading, blended with the white page: the body is
    translucent), and saturated enough not to be the grey wing bones."""
    from matplotlib.colors import rgb_to_hsv

    h, s, v = np.moveaxis(rgb_to_hsv(np.clip(rgb, 0, 1)), -1, 0)
    want = rgb_to_hsv(np.array(BODY_RGB))[0]
    return int(np.sum((np.abs(h - want) < 0.06) & (s > 0.12) & (v > 0.3)))


@pytest.mark.browser
def test_static_html_shows_the_bird_in_headless_chromium(perch_case, tmp_path):
    exe = _chromium()
    if exe is None:
        pytest.skip("Chromium not found (looked for chromium, chromium-browser, google-chrome); "
                    "CI installs Debian's chromium package")
    import matplotlib.image as mpimg

    _, _, rep = perch_case
    page = write_static_html(rep, tmp_path / "replay.html", ReplayStyle(max_frames=60))
    shot = Path(os.environ.get("AVIANID_SCREENSHOT_DIR", tmp_path)) / "replay.png"
    cmd = [exe, "--headless", "--no-sandbox", "--use-angle=swiftshader",
           "--enable-unsafe-swiftshader", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run",
           # offline: any network request would go to a dead proxy
           "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
           f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=8000",
           "--window-size=800,600", f"--screenshot={shot}", page.as_uri()]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert shot.exists(), proc.stderr[-2000:]
    rgb = mpimg.imread(shot)[..., :3]
    assert rgb.shape == (600, 800, 3)
    # The page background shows through (meshcat's blue sky is switched off), so blue
    # body pixels cannot be the sky: a blank canvas would be all white here.
    np.testing.assert_allclose(rgb[300, 5], 1.0, atol=0.02)
    assert _body_pixels(rgb) > 2000, _body_pixels(rgb)
    below_menu = rgb[40:]  # meshcat's black "Open Controls" bar is at the top right
    assert np.sum(below_menu.max(axis=-1) < 0.15) > 100  # the black acceleration arrow
    # a grip replay stands on the perch cylinder (lit, so shades of the perch colour)
    from avianid.viz.palette import COLOURS

    perch = np.all(np.abs(rgb - COLOURS["perch"]) < 0.12, axis=-1)
    assert perch.sum() > 300, perch.sum()
    assert _body_pixels(np.ones((600, 800, 3))) == 0  # the detector itself sees no bird


# ----------------------------------------------------------------------------- live


def _listening_sockets() -> dict[int, tuple[str, int]]:
    """inode -> (IP, port) of every TCP socket in LISTEN state (/proc/net/tcp, tcp6)."""
    out = {}
    for name, width in (("tcp", 8), ("tcp6", 32)):
        try:
            lines = Path(f"/proc/net/{name}").read_text().splitlines()[1:]
        except FileNotFoundError:
            continue
        for line in lines:
            fields = line.split()
            local, state, inode = fields[1], fields[3], int(fields[9])
            if state != "0A":
                continue
            addr_hex, port_hex = local.split(":")
            raw = bytes.fromhex(addr_hex)
            # /proc prints each 32-bit word in host (little-endian) order
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            if width == 8:
                ip = ".".join(str(b) for b in raw)
            else:
                import ipaddress

                ip = str(ipaddress.IPv6Address(raw))
            out[inode] = (ip, int(port_hex, 16))
    return out


def _process_tree(pid: int) -> set[int]:
    pids, changed = {pid}, True
    while changed:
        changed = False
        for entry in Path("/proc").iterdir():
            if entry.name.isdigit() and int(entry.name) not in pids:
                try:
                    ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
                except (OSError, IndexError, ValueError):
                    continue
                if ppid in pids:
                    pids.add(int(entry.name))
                    changed = True
    return pids


def _socket_inodes(pids) -> set[int]:
    inodes = set()
    for pid in pids:
        try:
            fds = list(Path(f"/proc/{pid}/fd").iterdir())
        except OSError:
            continue
        for fd in fds:
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(int(target[8:-1]))
    return inodes


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc/net/tcp")
def test_live_server_listens_on_loopback_only_and_stops(perch_case):
    import urllib.request

    import meshcat

    from avianid.viz import LiveViewer

    _, _, rep = perch_case
    with LiveViewer() as viewer:
        pids = _process_tree(viewer.pid)
        listening = _listening_sockets()
        mine = [listening[i] for i in _socket_inodes(pids) if i in listening]
        ports = {p for _, p in mine}
        web_port = int(re.match(r"http://127\.0\.0\.1:(\d+)/static/$", viewer.url).group(1))
        zmq_port = int(viewer.zmq_url.rsplit(":", 1)[1])
        assert {web_port, zmq_port} <= ports, (mine, viewer.url, viewer.zmq_url)
        assert all(ip == "127.0.0.1" for ip, _ in mine), mine
        with urllib.request.urlopen(viewer.url, timeout=10) as page:
            assert page.status == 200 and b"MeshCat" in page.read()
        # What the server holds after show() is what the static page replays: draw once
        # into both the live server and a recording window.
        recorder = sc.RecordingWindow()

        class Both:
            def send(self, command):
                viewer.vis.window.send(command)
                recorder.send(command)

        sc.draw_replay(meshcat.Visualizer(window=Both()), rep, ReplayStyle(max_frames=20))
        served = set(re.findall(r'base64,([A-Za-z0-9+/=]+)"', viewer.vis.static_html()))
        recorded = {base64.b64encode(c).decode() for c in recorder.commands()}
        assert served == recorded and len(served) > 50
        assert viewer.show(rep)["frames"].size == rep.n_frames
    assert not viewer.running
    assert not any(os.path.exists(f"/proc/{p}") for p in pids)
    still = {port for ip, port in _listening_sockets().values() if ip == "127.0.0.1"}
    assert not {web_port, zmq_port} & still


# ------------------------------------------------------- arrows, perch, legend, readout


def test_arrows_follow_the_stated_rule_and_carry_the_clamp_mark(dove, perch_case):
    """One body weight (and g) = L_max/6 long, clamped at 0.4 L_max with a cross bar."""
    _, reactions, rep = perch_case
    scene, summary = _scene(rep, ReplayStyle(max_frames=30))
    L = dove.morphology.leg_length_max_m
    head = _vertices(scene, f"{P}/reaction/head/shape")
    head_tip = np.r_[head[head[:, 0].argmax()], 1.0]
    weight = reactions.mass_kg * G
    n_clamped = 0
    for k, i in enumerate(summary["frames"]):
        force = reactions.force_world[i]
        want = np.linalg.norm(force) / weight * L / 6
        clamped = want > 0.4 * L
        n_clamped += clamped
        tip = scene.world(f"{P}/reaction/head", k) @ head_tip
        start = scene.world(f"{P}/reaction", k)[:2, 3]
        assert np.linalg.norm(tip[:2] - start) == pytest.approx(min(want, 0.4 * L), rel=1e-8)
        assert scene.visible(f"{P}/reaction/clamp", k) == bool(clamped)
    assert 0 < n_clamped < len(summary["frames"])
    style = ReplayStyle(max_frames=30, arrow_clamp_m=0.1 * L)  # force clamping everywhere
    scene, summary = _scene(rep, style)
    assert all(scene.visible(f"{P}/acceleration/clamp", k) for k in range(30))


def test_perch_runs_stand_on_a_perch_of_the_trial_diameter(dove, perch_case):
    traj, reactions, rep = perch_case
    scene, _ = _scene(rep)
    assert rep.support == "perch" and f"{P}/ground" not in scene.objects
    geom = scene.geometry(f"{P}/perch")
    from avianid.viz.palette import DEFAULT_PERCH_DIAMETER_M

    assert geom["radiusTop"] == pytest.approx(0.5 * DEFAULT_PERCH_DIAMETER_M)
    rep2 = replay_from_reactions(dove, traj, reactions, perch_diameter_m=0.03)
    scene2, _ = _scene(rep2)
    m = scene2.world(f"{P}/perch")
    assert scene2.geometry(f"{P}/perch")["radiusTop"] == pytest.approx(0.015)
    # the perch's top is the contact point
    np.testing.assert_allclose(m[:2, 3] + [0, 0.015], reactions.contact_point_world, atol=1e-12)
    flat = replay_from_reactions(dove, traj, reactions, grip=False)
    assert f"{P}/ground" in _scene(flat)[0].objects


def test_time_readout_shows_one_image_per_frame_in_step_with_the_animation(perch_case):
    _, _, rep = perch_case
    scene, summary = _scene(rep, ReplayStyle(max_frames=12))
    paths = sorted((p for p in scene.objects if "/readout/" in p),
                   key=lambda p: int(p.rsplit("/", 1)[1]))
    assert len(paths) == 12 and f"{P}/legend" in scene.objects
    for k in range(12):
        shown = [int(p.rsplit("/", 1)[1]) for p in paths if scene.visible(p, k)]
        assert shown == [k], (k, shown)
    # every clip lasts the whole animation (three.js loops each clip on its own length:
    # a shorter one would show its readout again on later frames of a playing viewer)
    for p in paths:
        for track in scene.clips[p]["tracks"]:
            assert max(key["time"] for key in track["keys"]) == 11, p
    from avianid.viz.labels import readout_text

    assert readout_text(0.05, 0.1, 0.1) == "t =   50.0 ms   t/T = 0.50   (x0.1 speed)"


def test_speed_sets_the_playback_rate_against_real_time(perch_case):
    _, _, rep = perch_case
    _, summary = _scene(rep, ReplayStyle(max_frames=21, speed=0.1))
    t = summary["times_s"]
    # 20 frame intervals over (t1 - t0) of bird time play in (t1 - t0) / 0.1 seconds
    assert 20 / summary["fps"] == pytest.approx((t[-1] - t[0]) / 0.1, rel=1e-12)


def test_comparison_draws_ghosts_on_one_time_line(dove, perch_case):
    traj, reactions, rep = perch_case
    slow = extension(dove, np.linspace(0.0, 0.2, 81), duration=0.2)
    other = replay_from_reactions(dove, slow, support_reactions(dove, slow), label="slow")
    scene, summary = _scene_with(rep, ReplayStyle(max_frames=25), ghosts=[other])
    t = summary["times_s"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.2)
    frames, ghost = summary["frames"], summary["ghost_frames"][0]
    np.testing.assert_allclose(rep.t[frames], np.minimum(t, rep.t[-1]), atol=0.1 / 60 / 2 + 1e-12)
    np.testing.assert_allclose(other.t[ghost], t, atol=0.2 / 80 / 2 + 1e-12)
    ghost_shapes = [p for p in scene.objects if p.startswith(f"{P}/ghost0/bird/")]
    assert len(ghost_shapes) == 33
    colours = {scene.objects[p]["materials"][0]["color"] for p in ghost_shapes}
    from avianid.viz.palette import GHOST_COLOURS

    assert colours == {sc.hex_colour(GHOST_COLOURS[0][1])}


def _scene_with(replay, style, ghosts):
    import meshcat

    page = sc.static_html(replay, style, ghosts=ghosts)
    summary = sc.draw_replay(meshcat.Visualizer(window=sc.RecordingWindow()), replay, style,
                             ghosts=ghosts)
    return Scene(page), summary


def test_cli_replay_compares_result_dirs_in_slow_motion(tmp_path):
    from .conftest import run_cli

    a, b = tmp_path / "with_wings", tmp_path / "no_wings"
    assert run_cli("perch", "--out", str(a)).returncode == 0
    assert run_cli("perch", "--no-wings", "--out", str(b)).returncode == 0
    html = tmp_path / "cmp.html"
    r = run_cli("replay", str(a), str(b), "--html", str(html), "--speed", "0.1",
                "--max-frames", "30")
    assert r.returncode == 0, r.stderr
    scene = Scene(html.read_text(encoding="utf-8"))
    assert f"{P}/perch" in scene.objects  # a perch run stands on the perch
    assert any(p.startswith(f"{P}/ghost0/bird/") for p in scene.objects)
    assert not any(p.startswith(f"{P}/ghost1/") for p in scene.objects)
    # slow motion: the 29 frame intervals over the runs' span play in span / 0.1 seconds
    from avianid.jobs.result_dir import load_result

    t = np.concatenate([load_result(d).replay.t for d in (a, b)])
    fps = {c["fps"] for c in scene.clips.values()}
    assert len(fps) == 1
    assert fps.pop() == pytest.approx(0.1 * 29 / (t.max() - t.min()), rel=1e-9)
    bad = run_cli("replay", str(a), "--html", str(html), "--speed", "-1")
    assert bad.returncode == 2 and "speed" in bad.stderr and len(bad.stderr.splitlines()) == 1


# ------------------------------------------------- perch diameter, toe-off time, framing

def _dove_trial_with(tmp_path, line: str | None) -> Path:
    from avianid.kinematics.trials import DEFAULT_TRIALS, trial_path

    text = trial_path(DEFAULT_TRIALS["perch"]).read_text(encoding="utf-8").splitlines()
    if line is not None:
        text.insert(1, line)  # among the metadata lines, before the header
    p = tmp_path / "dove.csv"
    p.write_text("\n".join(text) + "\n", encoding="utf-8")
    return p


def test_perch_diameter_from_the_kinematics_file_reaches_run_json_and_the_scene(tmp_path):
    import json

    from avianid.jobs import PerchOptions, perch_job, write_result
    from avianid.jobs.result_dir import job_replay, load_replays
    from avianid.kinematics import read_kinematics, write_kinematics

    path = _dove_trial_with(tmp_path, "# perch_diameter_m: 0.025")
    kf = read_kinematics(path)
    assert kf.metadata.perch_diameter_m == 0.025
    write_kinematics(tmp_path / "again.csv", kf)  # written back, read back the same
    assert read_kinematics(tmp_path / "again.csv").metadata.perch_diameter_m == 0.025
    job = perch_job(PerchOptions(kinematics=path, compare_without_wings=False))
    assert job.info["perch_diameter_m"] == 0.025
    out = write_result(tmp_path / "res", job)
    assert json.loads((out / "run.json").read_text())["perch_diameter_m"] == 0.025
    for rep in (job_replay(job), load_replays([out])[0]):
        assert rep.support == "perch" and rep.perch_diameter_m == 0.025
        scene, _ = _scene(rep, ReplayStyle(max_frames=5))
        assert scene.geometry(f"{P}/perch")["radiusTop"] == pytest.approx(0.0125)
    # without the key: null in run.json, and the stated default is drawn
    plain = perch_job(PerchOptions(compare_without_wings=False))
    assert plain.info["perch_diameter_m"] is None
    from avianid.viz.palette import DEFAULT_PERCH_DIAMETER_M, perch_legend

    scene, _ = _scene(job_replay(plain), ReplayStyle(max_frames=5))
    assert scene.geometry(f"{P}/perch")["radiusTop"] == pytest.approx(0.5 * DEFAULT_PERCH_DIAMETER_M)
    assert "12 mm" in perch_legend(None) and "default" in perch_legend(None)
    assert "25 mm" in perch_legend(0.025)


@pytest.mark.parametrize("value", ["-0.01", "0", "nan", "inf", "12mm", ""])
def test_bad_perch_diameter_names_the_key_and_the_file(tmp_path, value):
    from avianid.kinematics import read_kinematics

    path = _dove_trial_with(tmp_path, f"# perch_diameter_m: {value}")
    with pytest.raises(InputError) as err:
        read_kinematics(path)
    assert err.value.field == "perch_diameter_m"
    assert str(path) in str(err.value)


def test_replays_use_the_trials_toe_off_time_for_t_over_T():
    """``job_replay`` and ``avianid reproduce``'s replays: T is the trial's toe-off time
    (0.165 s for the dove, 0.09 s for the guinea fowl), not the last replayed time."""
    from types import SimpleNamespace

    from avianid.jobs import GroundOptions, PerchOptions, ground_job, perch_job
    from avianid.jobs.result_dir import job_replay
    from avianid.kinematics import read_kinematics
    from avianid.kinematics.trials import DEFAULT_TRIALS, trial_path
    from avianid.studies.reproduce_files import reproduction_replays

    t_perch, t_ground = (read_kinematics(trial_path(DEFAULT_TRIALS[k])).metadata.toe_off_time_s
                         for k in ("perch", "ground"))
    perch = perch_job(PerchOptions(compare_without_wings=False))
    runs = {k: ground_job(GroundOptions(stiffness=k)) for k in ("soft", "firm")}
    assert job_replay(perch).duration_s == t_perch < job_replay(perch).t[-1]
    assert job_replay(runs["soft"]).duration_s == t_ground < job_replay(runs["soft"]).t[-1]
    rep = SimpleNamespace(results={
        "perch": (perch.result, None),
        "ground": (runs["soft"].result.bird, {k: j.result for k, j in runs.items()}, t_ground)})
    replays = reproduction_replays(rep)
    assert set(replays) == {"perch_diamond_dove", "ground_guinea_fowl_soft",
                            "ground_guinea_fowl_firm"}
    for name, r in replays.items():
        assert r.duration_s == (t_perch if name.startswith("perch") else t_ground), name
        # the readout of the frame at t = T reads t/T = 1.00
        k = int(np.argmin(np.abs(r.t - r.duration_s)))
        assert sc.readout_text(float(r.t[k]), r.duration_s, None).endswith("= 1.00")


def test_view_holds_the_bird_and_arrows_through_the_stance(dove, perch_case):
    """Every body and leg shape of every frame up to the end of the stance lies inside the
    framed view (the browser tests check the arrows' pixels)."""
    from avianid.viz.bird_scene import bird_shapes

    _, _, rep = perch_case
    assert sc.view_end_time(rep) == rep.t[-1]  # a grip that never lets go: all of it
    _, summary = _scene(rep, ReplayStyle(max_frames=30))
    frames = summary["frames"]
    _, _, pts, _ = bird_shapes(rep, frames, "x")
    c, hw, hh = summary["center_m"], summary["half_width_m"], summary["half_height_m"]
    assert np.all(np.abs(pts[..., 0] - c[0]) < hw) and np.all(np.abs(pts[..., 1] - c[1]) < hh)
    # a stance that ends: the ground simulation's last loaded contact
    from avianid.jobs import GroundOptions, ground_job
    from avianid.jobs.result_dir import job_replay

    g = job_replay(ground_job(GroundOptions(stiffness="firm")))
    f = g.contact_forces_world
    loaded = np.any(np.isfinite(f[..., 1]), axis=1)
    t_end = sc.view_end_time(g)
    assert loaded[g.t <= t_end].any() and not loaded[g.t > t_end].any()
    _, summary = _scene(g, ReplayStyle(max_frames=60))
    frames = summary["frames"]
    stance = g.t[frames] <= t_end
    _, _, pts, _ = bird_shapes(g, frames[stance], "x")
    c, hw, hh = summary["center_m"], summary["half_width_m"], summary["half_height_m"]
    assert np.all(np.abs(pts[..., 0] - c[0]) < hw) and np.all(np.abs(pts[..., 1] - c[1]) < hh)


def test_readme_screenshots_are_small_pngs():
    """README's replay screenshots (taken by tests/test_replay_browser.py) stay small."""
    docs = Path(__file__).resolve().parents[1] / "docs"
    for name in ("replay_ground.png", "replay_perch.png"):
        data = (docs / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) < 150_000, name
