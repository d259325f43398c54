"""Figures of avianid.viz.plots: the plotted data are the results' data, checked against
closed forms and identities computed here (not read back from the plotting code)."""

from __future__ import annotations

import dataclasses

# tests/conftest.py selects the Agg backend (MPLBACKEND); pyplot is imported only to check
# that the figure functions leave nothing registered in it.
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.quiver import Quiver

from avianid.analytic import (
    fig3_cases,
    fig6_cases,
    massless_leg_jump,
    planar_tipping,
    spring_leg_jump,
    spring_stutter_case,
)
from avianid.conventions import G
from avianid.errors import InputError, UnknownNameError
from avianid.jobs import VALID_T_OVER_T, run_perch
from avianid.kinematics import JointMotion, WingKinematicsParams, wing_motion
from avianid.model import load_bird
from avianid.simulate import SimulationSettings, simulate
from avianid.stability import stability_map
from avianid.viz import plots
from avianid.viz.frame_strip import _take_windows

LEG = ("tmt", "ankle", "knee", "hip")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------------ helpers


def by_gid(fig, gid):
    """The one artist of ``fig`` with this gid."""
    found = [a for ax in fig.axes for a in (*ax.lines, *ax.patches, *ax.collections)
             if a.get_gid() == gid]
    assert len(found) == 1, f"{len(found)} artists with gid {gid!r}"
    return found[0]


def gids(fig, prefix):
    return [a.get_gid() for ax in fig.axes for a in (*ax.lines, *ax.patches, *ax.collections)
            if (a.get_gid() or "").startswith(prefix)]


def raised_cosine(start, change, duration):
    """Joint motion q = start + change (1 - cos(pi t / D)) / 2 on [0, D], then held (exact
    derivatives: velocity continuous, acceleration steps at both ends)."""
    start, change = np.asarray(start, float), np.asarray(change, float)
    w = np.pi / duration

    def f(t):
        t = np.asarray(t, float)
        s = np.clip(t / duration, 0.0, 1.0)[:, None]
        on = (t <= duration)[:, None]
        return (start + change * (1 - np.cos(np.pi * s)) / 2,
                on * change * w * np.sin(np.pi * s) / 2,
                on * change * w * w * np.cos(np.pi * s) / 2)

    return f


# Postures chosen so the CoM is above the foot (dove: above the perch; guinea fowl: between
# the toes, so the simulator finds a static equilibrium on the springs).
DOVE_CROUCH = np.array([1.92, -0.87, 1.74, -2.44])
FOWL_CROUCH = np.array([1.75, -0.87, 1.74, -2.30])
PERCH_T = 0.2  # toe-off time of the synthetic perch trial [s]


@pytest.fixture(scope="module")
def perch_pair():
    """Diamond dove perch trials, with and without wings, on a synthetic sinusoidal leg
    extension (and a flapping upstroke for the winged bird)."""
    def leg(t):
        c, amp, w = DOVE_CROUCH, np.array([-0.3, 0.35, -0.6, 0.5]), np.pi / PERCH_T
        return (c + amp * (1 - np.cos(w * t))[:, None] / 2,
                amp * w * np.sin(w * t)[:, None] / 2, amp * w * w * np.cos(w * t)[:, None] / 2)

    t_end = 1.1 * PERCH_T
    legs = JointMotion.analytic(leg, LEG, 0.0, t_end)
    wings = wing_motion(WingKinematicsParams(upstroke_period_s=0.12,
                                             elevation_amplitude_rad=0.6), t_end)
    t = np.linspace(0.0, t_end, 111)
    with_w = run_perch(load_bird("diamond_dove", "ground"),
                       JointMotion.stack([legs, wings]).sample(t), PERCH_T)
    without = run_perch(load_bird("diamond_dove", "ground", wings=False), legs.sample(t),
                        PERCH_T)
    return with_w, without


@pytest.fixture(scope="module")
def ground_runs():
    """A small guinea-fowl jump (0.12 s extension) on soft and firm ground."""
    bird = load_bird("guinea_fowl", "ground", wings=False)
    motion = JointMotion.analytic(raised_cosine(FOWL_CROUCH, [-0.5, 0.6, -0.9, 0.5], 0.12),
                                  LEG, 0.0, 0.16)
    settings = SimulationSettings(integrator="adaptive", output_step_s=5e-4)
    runs = {k: simulate(bird.model, motion, k, settings=settings) for k in ("soft", "firm")}
    return bird, runs


def test_no_pyplot_figure_is_left_behind():
    before = plt.get_fignums()
    plots.plot_stability_map([stability_map(1.0, 0.0)])
    assert plt.get_fignums() == before


# ------------------------------------------------------------------ fig. 5


def test_stability_map_draws_the_bounds_in_the_paper_colours(tmp_path):
    maps = [stability_map(1.0, 0.0), stability_map(1.0, -0.3), stability_map(1.0, 0.3)]
    path = tmp_path / "sub" / "fig5.png"
    fig = plots.plot_stability_map(maps, path=path)
    assert path.read_bytes()[:8] == PNG_MAGIC  # written, into a folder it created
    colours = ("tab:red", "tab:blue", "tab:green")  # zero, nose-down, nose-up
    for i, (m, colour) in enumerate(zip(maps, colours, strict=True)):
        for side, bound in (("x_aft", m.x_aft), ("x_fore", m.x_fore)):
            line = by_gid(fig, f"{side}[{i}]")
            np.testing.assert_array_equal(line.get_xdata(), bound)
            np.testing.assert_array_equal(line.get_ydata(), m.angles_deg)
            assert to_rgba(line.get_color()) == to_rgba(colour)
    # eqs. 7-8 with y' = 1, T' = 0 (paper section 2.3): vertical -> [0, 1], 45 deg -> [1, 2]
    aft, fore = by_gid(fig, "x_aft[0]"), by_gid(fig, "x_fore[0]")
    theta = np.asarray(aft.get_ydata())
    np.testing.assert_allclose(np.asarray(aft.get_xdata()), 1.0 / np.tan(np.radians(theta)),
                               atol=1e-12)
    i90, i45 = int(np.argmin(abs(theta - 90))), int(np.argmin(abs(theta - 45)))
    assert (aft.get_xdata()[i90], fore.get_xdata()[i90]) == pytest.approx((0, 1), abs=1e-12)
    assert (aft.get_xdata()[i45], fore.get_xdata()[i45]) == pytest.approx((1, 2), abs=1e-12)
    # nose-up torque moves the range aft: T'/sin(theta) behind the zero-torque one
    np.testing.assert_allclose(by_gid(fig, "x_aft[2]").get_xdata(),
                               1 / np.tan(np.radians(theta)) - 0.3 / np.sin(np.radians(theta)),
                               atol=1e-12)
    assert by_gid(fig, "rear_toe").get_xdata()[0] == 0.0
    assert by_gid(fig, "front_toe").get_xdata()[0] == 1.0
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert ["zero" in labels[0], "nose-down" in labels[1], "nose-up" in labels[2]] == [True] * 3


def test_stability_map_input_errors():
    with pytest.raises(InputError):
        plots.plot_stability_map([])
    with pytest.raises(InputError):
        plots.plot_stability_map([np.zeros(3)])
    with pytest.raises(InputError):
        plots.plot_stability_map(stability_map(), x_limits=(2.0, 1.0))


# ------------------------------------------------------------------ fig. 3


def test_toe_off_1d_plots_the_jumps_and_marks_toe_off():
    cases = {k: massless_leg_jump(p, 1.0, 0.3) for k, p in fig3_cases().items()}
    cases["stutter"] = spring_leg_jump(**spring_stutter_case())
    fig = plots.plot_toe_off_1d(cases, n_frames=6)
    for label, r in cases.items():
        np.testing.assert_array_equal(by_gid(fig, f"y:{label}").get_xdata(), r.t)
        np.testing.assert_array_equal(by_gid(fig, f"y:{label}").get_ydata(), r.y)
        np.testing.assert_allclose(by_gid(fig, f"ydd:{label}").get_ydata(), r.ydd / G,
                                   rtol=1e-15)
        np.testing.assert_array_equal(by_gid(fig, f"R:{label}").get_ydata(), r.reaction_n)
        foot = np.asarray(by_gid(fig, f"foot:{label}").get_ydata())
        leg = np.asarray(by_gid(fig, f"leg:{label}").get_ydata())
        # the foot is on the ground exactly while in contact, and leg + foot = body height
        assert np.all(foot[r.in_contact] == 0.0) and np.all(foot[~r.in_contact] >= 0.0)
        assert np.mean(foot[~r.in_contact] > 0.0) > 0.95  # zero only as it leaves/lands
        np.testing.assert_allclose(leg + foot, r.y, atol=1e-15)
        marks = by_gid(fig, f"toe_off:{label}")
        np.testing.assert_array_equal(marks.get_xdata(), r.toe_off_times)
        # eq. 2: each toe-off is where the body acceleration reaches -g
        i_off = np.searchsorted(r.t, r.toe_off_times)
        np.testing.assert_allclose(r.ydd[i_off] / G, -1.0, atol=1e-9)
        # the frames: 6 bodies, first at the start and last at the end, on the y(t) curve,
        # each leg running from its foot up to its body, airborne legs drawn differently
        for k in range(6):
            centre = by_gid(fig, f"body_frame[{k}]:{label}").center
            zig = by_gid(fig, f"leg_frame[{k}]:{label}")
            match = np.flatnonzero((r.y == centre[1]) & (foot == zig.get_ydata()[0]))
            assert match.size, "a frame that is not a sample of the result"
            if k == 0:
                assert centre[1] == r.y[0]
            if k == 5:
                assert centre[1] == r.y[-1]
            airborne = to_rgba(zig.get_color()) == to_rgba("tab:cyan")
            assert airborne == (not r.in_contact[match[0]])
    # the spring leg in flight sits at its rest length: foot height = y - L0
    r = cases["stutter"]
    flight = ~r.in_contact
    np.testing.assert_allclose(by_gid(fig, "foot:stutter").get_ydata()[flight],
                               r.y[flight] - r.rest_length[flight], atol=1e-15)
    for label in cases:
        assert list(by_gid(fig, f"minus_g:{label}").get_ydata()) == [-1.0, -1.0]
    with pytest.raises(InputError):
        plots.plot_toe_off_1d(cases, n_frames=1)


# ------------------------------------------------------------------ fig. 6


@pytest.fixture(scope="module")
def tipping():
    jumpers = fig6_cases()
    return jumpers, {k: planar_tipping(j, n_samples=201) for k, j in jumpers.items()}


def test_planar_tipping_cop_arrows_and_windows(tipping):
    jumpers, results = tipping
    fig = plots.plot_planar_tipping(results, jumpers, n_frames=5)
    for label, r in results.items():
        j = jumpers[label]
        xc = j.foot_length_m
        a = j.com_acceleration_world
        ry = a[1] + G
        torque = j.inertia_kg_m2 * j.angular_acceleration_rad_s2
        # eq. 4 in closed form: x_P = x_G - y_G a_x / (a_y + g) + T_B / (m (a_y + g))
        com = np.asarray(j.com_start_m) + 0.5 * r.t[:, None] ** 2 * a
        cop = com[:, 0] - com[:, 1] * a[0] / ry + torque / (j.mass_kg * ry)
        line = by_gid(fig, f"cop_x:{label}")
        np.testing.assert_array_equal(line.get_xdata(), r.t)
        np.testing.assert_allclose(np.asarray(line.get_ydata()) * xc, cop, atol=1e-12)
        # every case tips forwards: the plotted CoP ends on the front toe
        assert line.get_ydata()[-1] == pytest.approx(1.0, abs=1e-9)
        marks = np.asarray(by_gid(fig, f"cop_frames:{label}").get_xdata())
        assert marks.size == 5 and np.all(np.min(abs(marks[:, None] - cop[None, :]), 1) < 1e-12)
        assert marks[-1] == pytest.approx(xc, abs=1e-9)
        # the arrows are the net acceleration R/m = (a_x, a_y + g), one common scale
        q = by_gid(fig, f"net_acceleration:{label}")
        assert isinstance(q, Quiver)
        scale = np.hypot(q.U, q.V) / np.hypot(a[0], ry)
        np.testing.assert_allclose(q.U * ry - q.V * a[0], 0.0, atol=1e-12)
        np.testing.assert_allclose(scale, scale[0], rtol=1e-12)
        # last frame: the zero-torque window meets the ground at the toes; the torque-shifted
        # one at the toes displaced back by d = T / R_y
        top = fig.axes[list(results).index(label)]  # top row, this case's column
        last = r.t.size - 1
        tri = patch_in(top, f"zero_torque_window[{last}]").get_xy()
        np.testing.assert_allclose(tri[1:3], [[0.0, 0.0], [xc, 0.0]], atol=1e-12)
        tri = patch_in(top, f"window[{last}]").get_xy()
        d = torque / (j.mass_kg * ry)
        np.testing.assert_allclose(tri[1:3], [[-d, 0.0], [xc - d, 0.0]], atol=1e-12)
    with pytest.raises(UnknownNameError):
        plots.plot_planar_tipping(results, {"other": jumpers["b_45deg"]})


def patch_in(ax, gid):
    found = [p for p in ax.patches if p.get_gid() == gid]
    assert len(found) == 1
    return found[0]


# ------------------------------------------------------------------ fig. 9


def test_perch_reactions_normalised_and_greyed_after_0_7(perch_pair, tmp_path):
    with_w, without = perch_pair
    path = tmp_path / "fig9.pdf"
    fig = plots.plot_perch_reactions(with_w, without, path=path)
    assert path.read_bytes()[:4] == b"%PDF"
    assert VALID_T_OVER_T == 0.7
    for label, res, colour in (("with wings", with_w, "tab:blue"),
                               ("without wings", without, "0.55")):
        r = res.reactions
        m = res.bird.morphology
        weight = res.bird.total_mass_kg * G
        l_max = m.femur_m + m.tibiotarsus_m + m.tarsometatarsus_m + m.front_toe_x_m
        expected = {"F_x": r.force_world[:, 0] / weight, "F_y": r.force_world[:, 1] / weight,
                    "torque": r.moment_contact / (weight * l_max)}
        for key, y in expected.items():
            line = by_gid(fig, f"{key}:{label}")
            np.testing.assert_allclose(line.get_xdata(), r.t / PERCH_T, rtol=1e-15)
            np.testing.assert_allclose(line.get_ydata(), y, rtol=1e-12, atol=1e-15)
            assert to_rgba(line.get_color()) == to_rgba(colour)
    # the wing changes the reactions (else the comparison figure would show nothing)
    assert not np.allclose(with_w.reactions.force_world, without.reactions.force_world)
    spans = [p for ax in fig.axes for p in ax.patches if p.get_gid() == "invalid_region"]
    assert len(spans) == 3
    t_end = with_w.reactions.t[-1] / PERCH_T
    for span in spans:
        assert span.get_x() == pytest.approx(0.7, abs=1e-15)
        assert span.get_x() + span.get_width() == pytest.approx(t_end, rel=1e-12)
    with pytest.raises(InputError):
        plots.plot_perch_reactions(with_w.reactions)


# ------------------------------------------------------------------ fig. 8b


def nearest(t, targets):
    return np.array([int(np.argmin(abs(t - x))) for x in targets])


def check_stick_figures(fig, bird, q_frames, offsets, y_ground):
    """Segment lengths and absolute angles of the drawn legs against the morphology and the
    conventions (phi_tmt = pitch + q_tmt, ...), and the body ellipse."""
    m = bird.morphology
    lengths = (m.tarsometatarsus_m, m.tibiotarsus_m, m.femur_m)
    a, b = m.body_semi_axes_m
    cols = [bird.joint_q_index(j) for j in LEG]
    for k, (q, dx) in enumerate(zip(q_frames, offsets, strict=True)):
        pts = np.column_stack(by_gid(fig, f"leg[{k}]").get_data())
        seg = np.diff(pts, axis=0)
        np.testing.assert_allclose(np.hypot(seg[:, 0], seg[:, 1]), lengths, rtol=1e-12)
        phi = q[2] + np.cumsum(q[cols])  # tmt, tibiotarsus, femur, body directions
        np.testing.assert_allclose(np.arctan2(seg[:, 1], seg[:, 0]),
                                   np.angle(np.exp(1j * phi[:3])), atol=1e-12)
        # the foot: rear toe to front toe, TMT joint at the root position
        toes = np.column_stack(by_gid(fig, f"foot[{k}]").get_data())
        tmt = np.array([q[0] + dx, q[1]])
        np.testing.assert_allclose(pts[0], tmt, atol=1e-12)
        u = np.array([np.cos(q[2]), np.sin(q[2])])
        np.testing.assert_allclose(toes, [tmt + m.rear_toe_x_m * u, tmt + m.front_toe_x_m * u],
                                   atol=1e-12)
        body = by_gid(fig, f"body[{k}]")
        c, s = np.cos(phi[3]), np.sin(phi[3])
        cx, cy = m.cog_from_hip_m
        np.testing.assert_allclose(body.center, pts[3] + [c * cx - s * cy, s * cx + c * cy],
                                   atol=1e-12)
        assert (body.width, body.height) == pytest.approx((2 * a, 2 * b), rel=1e-12)
        assert np.radians(body.angle) == pytest.approx(phi[3], abs=1e-12)


def test_perch_frames_show_the_model_cop_arrow_and_windows(perch_pair):
    res = perch_pair[0]
    r = res.reactions
    fig = plots.plot_perch_frames(res, interval_s=0.033)
    idx = nearest(r.t, np.arange(0.0, r.t[-1] + 1e-9, 0.033))
    k = idx.size
    assert k == 7  # 0 .. 0.198 s
    com = np.column_stack(by_gid(fig, "com").get_data())
    np.testing.assert_allclose(com[:, 1], r.com_position_world[idx, 1], rtol=1e-14)
    offsets = com[:, 0] - r.com_position_world[idx, 0]
    np.testing.assert_allclose(np.diff(offsets), offsets[1], rtol=1e-12)  # side by side
    q = np.zeros((k, res.bird.model.nq))
    q[:, 3:] = res.trajectory.q[idx]  # the trajectory's columns are the model's joints
    check_stick_figures(fig, res.bird, q, offsets, 0.0)
    assert gids(fig, "wing[") and len(gids(fig, "wing[")) == k
    # CoP at the perch contact (x = 0) in every frame with a positive normal force
    cop = np.asarray(by_gid(fig, "cop").get_xdata()) - offsets
    loaded = r.force_world[idx, 1] > 1e-3 * r.weight_n
    assert loaded.any()
    np.testing.assert_allclose(cop[loaded], 0.0, atol=1e-12)
    assert np.all(np.isnan(cop[~loaded]))
    # arrows along R / m, one common scale
    quiv = by_gid(fig, "net_acceleration")
    net = r.force_world[idx] / r.mass_kg
    np.testing.assert_allclose(quiv.U * net[:, 1] - quiv.V * net[:, 0], 0.0, atol=1e-12)
    ratio = quiv.U / net[:, 0]
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-10)
    for j in np.flatnonzero(loaded):
        g = r.com_position_world[idx[j]]
        # zero-torque window: the line from the CoM to the perch contact
        tri = by_gid(fig, f"zero_torque_window[{j}]").get_xy()[:3] - [offsets[j], 0.0]
        np.testing.assert_allclose(tri, [g, [0.0, 0.0], [0.0, 0.0]], atol=1e-12)
        # torque-shifted window (gripping foot): the line of R through the CoM, reaching
        # the ground at x_G - y_G R_x / R_y
        tri = by_gid(fig, f"window[{j}]").get_xy()[:3] - [offsets[j], 0.0]
        x0 = g[0] - g[1] * net[j, 0] / net[j, 1]
        np.testing.assert_allclose(tri[1], [x0, 0.0], atol=1e-12)
        np.testing.assert_allclose(tri[2], [x0, 0.0], atol=1e-12)


def test_frame_strip_rejects_bad_inputs(perch_pair):
    res = perch_pair[1]
    bird, r = res.bird, res.reactions
    idx = np.array([0, 10])
    q = np.zeros((2, bird.model.nq))
    q[:, 3:] = res.trajectory.q[idx]
    w = _take_windows(res.windows, idx)
    args = (bird, r.t[idx], q, r.com_position_world[idx], r.force_world[idx], np.zeros(2), w)
    plots.plot_frame_strip(*args)  # fine
    for i, bad in ((2, q[:, :3]), (3, r.com_position_world), (5, np.zeros(3))):
        with pytest.raises(InputError):
            plots.plot_frame_strip(*args[:i], bad, *args[i + 1:])
    with pytest.raises(InputError):
        plots.plot_frame_strip(*args[:6], _take_windows(res.windows, np.array([0])))
    with pytest.raises(UnknownNameError):
        plots.plot_frame_strip(*args, support="branch")
    with pytest.raises(InputError):
        plots.plot_perch_frames(res, interval_s=0.0)
    with pytest.raises(InputError):
        plots.plot_perch_frames(res, t_end=10.0)


# ------------------------------------------------------------------ fig. 11


def test_ground_jump_time_histories(ground_runs, tmp_path):
    bird, runs = ground_runs
    path = tmp_path / "fig11.png"
    fig = plots.plot_ground_jump(runs, bird, path=path)
    assert path.read_bytes()[:8] == PNG_MAGIC
    m = bird.morphology
    l_max = m.femur_m + m.tibiotarsus_m + m.tarsometatarsus_m + m.front_toe_x_m
    mass = bird.total_mass_kg
    cols = [bird.joint_q_index(j) for j in LEG]
    for label, s in runs.items():
        assert s.summary.took_off
        T = s.summary.take_off_time_s
        line = by_gid(fig, f"dx:{label}")
        np.testing.assert_allclose(line.get_xdata(), s.t / T, rtol=1e-15)
        np.testing.assert_allclose(line.get_ydata(),
                                   (s.com_position[:, 0] - s.com_position[0, 0]) / l_max,
                                   atol=1e-15)
        np.testing.assert_allclose(by_gid(fig, f"dy:{label}").get_ydata(),
                                   (s.com_position[:, 1] - s.com_position[0, 1]) / l_max,
                                   atol=1e-15)
        assert by_gid(fig, f"dy:{label}").get_ydata()[0] == 0.0  # relative to the crouch
        # Newton: a_y / g = F_y / (m g) - 1 (two panels, one identity)
        ay = np.asarray(by_gid(fig, f"ay:{label}").get_ydata())
        fy = np.asarray(by_gid(fig, f"Fy:{label}").get_ydata())
        np.testing.assert_allclose(ay, fy - 1.0, atol=1e-9)
        # the net-force impulse m (v_y - v_y0) equals the integral of (F_y - m g) dt
        # (trapezoid on the 0.5 ms output grid; the soft/firm forces are smooth here)
        impulse = np.asarray(by_gid(fig, f"impulse:{label}").get_ydata())
        f = s.grf[:, 1] - mass * G
        quad = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(s.t))])
        peak = np.max(abs(impulse))
        assert np.max(abs(impulse - quad)) < 2e-3 * peak
        np.testing.assert_allclose(by_gid(fig, f"vy:{label}").get_ydata(), s.com_velocity[:, 1])
        # body pitch from the crouch: pitch = root pitch + sum of the leg's relative angles
        pitch = s.q[:, 2] + s.q[:, cols].sum(axis=1)
        np.testing.assert_allclose(by_gid(fig, f"pitch:{label}").get_ydata(),
                                   np.degrees(pitch - pitch[0]), atol=1e-9)
        np.testing.assert_allclose(by_gid(fig, f"foot:{label}").get_ydata(),
                                   np.degrees(s.q[:, 2]), atol=1e-12)
        # take-off circles at t/T = 1, on the curves
        mark = by_gid(fig, f"take_off:ay:{label}")
        assert mark.get_xdata()[0] == pytest.approx(1.0, rel=1e-15)
        assert mark.get_ydata()[0] == pytest.approx(np.interp(T, s.t, ay), rel=1e-12)
    assert list(by_gid(fig, "minus_g").get_ydata()) == [-1.0, -1.0]
    # soft, firm in the paper's colours
    assert to_rgba(by_gid(fig, "dx:soft").get_color()) == to_rgba("tab:blue")
    assert to_rgba(by_gid(fig, "dx:firm").get_color()) == to_rgba("tab:green")

    # a common T (the experimental toe-off time) for every case
    fig = plots.plot_ground_jump(runs, bird, toe_off_time_s=0.1)
    for label, s in runs.items():
        np.testing.assert_allclose(by_gid(fig, f"dx:{label}").get_xdata(), s.t / 0.1)
        mark = by_gid(fig, f"take_off:dx:{label}")
        assert mark.get_xdata()[0] == pytest.approx(s.summary.take_off_time_s / 0.1)

    # no take-off and no T: nothing to normalise by
    grounded = dataclasses.replace(runs["soft"], summary=dataclasses.replace(
        runs["soft"].summary, took_off=False, take_off_time_s=None))
    with pytest.raises(InputError, match="toe_off_time_s"):
        plots.plot_ground_jump({"x": grounded}, bird)
    fig = plots.plot_ground_jump({"x": grounded}, bird, toe_off_time_s=0.1)
    assert not gids(fig, "take_off:")
    with pytest.raises(InputError):
        plots.plot_ground_jump({"x": runs["soft"].summary}, bird)


# ------------------------------------------------------------------ fig. 10


def test_simulation_frames_windows_match_the_simulated_cop(ground_runs):
    bird, runs = ground_runs
    s = runs["soft"]
    fig = plots.plot_simulation_frames(s, bird, interval_s=0.02)
    idx = nearest(s.t, np.arange(0.0, s.t[-1] + 1e-9, 0.02))
    k = idx.size
    com = np.column_stack(by_gid(fig, "com").get_data())
    np.testing.assert_allclose(com[:, 1], s.com_position[idx, 1], rtol=1e-14)
    offsets = com[:, 0] - s.com_position[idx, 0]
    check_stick_figures(fig, bird, s.q[idx], offsets, 0.0)
    np.testing.assert_allclose(np.asarray(by_gid(fig, "cop").get_xdata()) - offsets,
                               s.cop_x[idx], atol=1e-12)
    windows = plots.simulation_frame_windows(s, idx)
    loaded = s.contact_force[idx, :, 1] > 0.0
    both, none = loaded.all(axis=1), ~loaded.any(axis=1)
    assert both.any() and none.any()  # double support early, flight at the end
    for j in range(k):
        present = f"zero_torque_window[{j}]" in gids(fig, "zero_torque_window")
        assert present == (not none[j])
        if none[j]:
            continue
        # the zero-torque window's edges reach the ground at the loaded toes
        tri = by_gid(fig, f"zero_torque_window[{j}]").get_xy()[:3] - [offsets[j], 0.0]
        xs = s.contact_position[idx[j], loaded[j], 0]
        np.testing.assert_allclose(tri[1:, 0], [xs.min(), xs.max()], atol=1e-12)
        np.testing.assert_allclose(tri[1:, 1], 0.0, atol=1e-12)
        # the torque-shifted window puts the CoP of eq. 4 where the simulator's M_z / F_y is
        g = s.com_position[idx[j]]
        f = s.grf[idx[j]]
        x_p = g[0] - g[1] * f[0] / f[1] + windows.foot_shift_m[j]
        assert x_p == pytest.approx(s.cop_x[idx[j]], abs=1e-10)
        # and theta lies inside it exactly when that CoP lies between the loaded toes
        if both[j]:
            inside = xs.min() < s.cop_x[idx[j]] < xs.max()
            assert (windows.margin_rad[j] > 0) == inside
    quiv = by_gid(fig, "net_acceleration")
    net = s.com_acceleration[idx] + [0.0, G]
    np.testing.assert_allclose(quiv.U * net[:, 1] - quiv.V * net[:, 0], 0.0, atol=1e-9)
    with pytest.raises(InputError):
        plots.plot_simulation_frames(s, load_bird("diamond_dove", "ground"))


def test_save_figure_rejects_unknown_format(tmp_path):
    fig = plots.plot_stability_map(stability_map())
    with pytest.raises(InputError, match="unsupported"):
        plots.save_figure(fig, tmp_path / "map.xyz")
    assert plots.save_figure(fig, tmp_path / "map.svg").read_text().lstrip().startswith("<?xml")


def test_save_figure_crops_a_png_to_its_drawing_with_the_pad(tmp_path):
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle
    from PIL import Image

    from avianid.viz._mpl import TIGHT_PAD_INCHES

    fig = Figure(figsize=(4.0, 3.0), dpi=72)
    ax = fig.add_axes((0.25, 0.2, 0.5, 0.5))
    ax.set_axis_off()
    ax.add_patch(Rectangle((0.0, 0.0), 1.0, 1.0, color="k", transform=ax.transAxes))
    canvas = fig.canvas
    with Image.open(plots.save_figure(fig, tmp_path / "box.png", dpi=100)) as im:
        size, px = im.size, np.asarray(im.convert("RGB"))
    pad = TIGHT_PAD_INCHES * 100
    # the box is 2 x 1.5 in at 100 dpi, plus the pad each side (antialiased edges: 1 px)
    assert abs(size[0] - (200 + 2 * pad)) <= 2 and abs(size[1] - (150 + 2 * pad)) <= 2
    assert px[size[1] // 2, size[0] // 2].tolist() == [0, 0, 0]
    assert px[2, 2].tolist() == [255, 255, 255]
    assert fig.dpi == 72 and fig.canvas is canvas  # the figure is left as it was


def test_save_figure_png_matches_the_tight_bounding_box(ground_runs, tmp_path):
    """The PNG crop (one drawing) against matplotlib's bbox_inches="tight" (two): the
    same picture, the margins within one pad (the tight box also holds the blank extent
    of texts and legends, the crop only what is drawn)."""
    from PIL import Image

    from avianid.viz._mpl import TIGHT_PAD_INCHES

    bird, runs = ground_runs
    fig = plots.plot_simulation_frames(runs["soft"], bird)  # equal-aspect panels, margins
    fig.savefig(tmp_path / "tight.png", dpi=150, bbox_inches="tight")
    plots.save_figure(fig, tmp_path / "cropped.png")
    with Image.open(tmp_path / "tight.png") as a, Image.open(tmp_path / "cropped.png") as b:
        assert np.all(np.abs(np.subtract(a.size, b.size)) <= TIGHT_PAD_INCHES * 150 + 1), (
            a.size, b.size)
    uncropped = fig.get_size_inches() * 150
    assert b.size[0] < uncropped[0] - 0.5 * 150  # the equal-aspect margins are cut off


def test_figures_for_job_writes_each_jobs_files(perch_pair, ground_runs, tmp_path):
    paths = plots.figures_for_job("stability_map", tmp_path / "a", smap=stability_map())
    assert [p.name for p in paths] == ["stability_map.png"]
    paths = plots.figures_for_job("perch", tmp_path / "b", fmt="svg", result=perch_pair[0],
                                  without_wings=perch_pair[1])
    assert sorted(p.name for p in paths) == ["perch_frames.svg", "perch_reactions.svg"]
    bird, runs = ground_runs
    paths = plots.figures_for_job("ground", tmp_path / "c", results={"soft": runs["soft"]},
                                  bird=bird)
    assert sorted(p.name for p in paths) == ["frames_soft.png", "ground_jump.png"]
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC
    with pytest.raises(UnknownNameError):
        plots.figures_for_job("perch_take_off", tmp_path)
    with pytest.raises(InputError, match="bird"):
        plots.figures_for_job("ground", tmp_path, result=runs["soft"])


def assert_same_pixels(path_a, path_b) -> None:
    """Two PNG files hold the same picture, pixel for pixel."""
    from PIL import Image

    with Image.open(path_a) as a, Image.open(path_b) as b:
        assert a.size == b.size
        assert np.array_equal(np.asarray(a), np.asarray(b))


def test_axes_title_draws_what_matplotlibs_automatic_placement_draws(ground_runs, tmp_path,
                                                                     monkeypatch):
    """The fixed titles (no measuring of tick labels at each draw) against matplotlib's
    automatic placement on the eight-panel ground figure: the same pixels."""
    from avianid.viz import plots_ground

    bird, runs = ground_runs
    fig = plots.plot_ground_jump(runs, bird)
    assert all(ax._autotitlepos is False for ax in fig.axes)  # every title fixed
    plots.save_figure(fig, tmp_path / "fixed.png")
    monkeypatch.setattr(plots_ground, "axes_title", lambda ax, text, **kw: ax.set_title(text, **kw))
    fig = plots.plot_ground_jump(runs, bird)
    assert all(ax._autotitlepos is not False for ax in fig.axes)  # automatic placement
    plots.save_figure(fig, tmp_path / "automatic.png")
    assert_same_pixels(tmp_path / "fixed.png", tmp_path / "automatic.png")


@pytest.mark.parametrize("low, high, offset", [
    (0.0, 1.0, False),           # plain ticks: the title is fixed
    (1e6, 1e6 + 1e-3, True),     # an offset above the axis ("+1e6")
    (0.0, 3e-10, True),          # a multiplier above the axis ("1e-10")
])
def test_axes_title_is_where_matplotlib_puts_it_with_or_without_offset_text(tmp_path, low, high,
                                                                           offset):
    """Where the y axis prints an offset or multiplier text the title is left to matplotlib's
    placement (which lifts it over that text), elsewhere it is fixed; the pixels are those of
    matplotlib's placement either way, and the tick labels are matplotlib's."""
    from matplotlib.figure import Figure

    from avianid.viz._mpl import axes_title

    def draw(fixed: bool, name: str):
        fig = Figure(figsize=(4.0, 3.0), layout="constrained")
        ax = fig.add_subplot()
        ax.plot([0.0, 1.0], [low, high])
        if fixed:
            axes_title(ax, "a title", loc="left")
        else:
            ax.set_title("a title", loc="left")
        plots.save_figure(fig, tmp_path / name)
        return ax

    ax = draw(True, "helper.png")
    assert (ax._autotitlepos is not False) == offset
    assert bool(ax.yaxis.offsetText.get_text()) == offset  # as drawn
    draw(False, "matplotlib.png")
    assert_same_pixels(tmp_path / "helper.png", tmp_path / "matplotlib.png")


def test_axes_title_passes_a_given_height_on():
    from matplotlib.figure import Figure

    from avianid.viz._mpl import axes_title

    ax = Figure().add_subplot()
    title = axes_title(ax, "t", y=1.1)
    assert title.get_position()[1] == 1.1 and ax._autotitlepos is False
