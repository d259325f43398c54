"""``avianid landmarks``: from a DeepLabCut-style file to a kinematics file that ``perch`` runs
on as is, checked against the bundled trial the landmarks were made from."""

import json
import math

import numpy as np
import pytest

from avianid.conventions import LEG_JOINTS
from avianid.errors import InputError
from avianid.kinematics import read_kinematics, relative_to_absolute
from avianid.model import load_species

from .conftest import ROOT, run_cli

DOVE = ROOT / "data" / "kinematics" / "diamond_dove_perch.csv"
FPS = 500.0
TOE_OFF_S = 0.165  # the bundled trial's toe-off time
PX_PER_M = 4000.0
NOISE_PX = 0.5
LOW_KNEE_FRAMES = (40, 41, 42)  # 0-based frames where the knee detection is bad


def _unit(a):
    return np.column_stack([np.cos(a), np.sin(a)])


def dove_points(lift: bool = True):
    """Forward kinematics of the bundled dove perch trial through the diamond dove's segment
    lengths: (t, q (n, 4) [rad], phi {segment: (n,)} [rad], {landmark: (n, 2)} [m]).  After
    toe-off the whole bird rises at 2 g (``lift``), which changes no angle."""
    kf = read_kinematics(DOVE)
    t = np.arange(0.0, kf.t[-1] + 1e-12, 1 / FPS)
    q = np.asarray(kf.motion().sample(t).q)[:, :4]
    phi = relative_to_absolute(dict(zip(LEG_JOINTS, q.T, strict=True)), np.zeros(t.size))
    sp = load_species("diamond_dove")
    tmt = np.zeros((t.size, 2))
    pts = {"tmt": tmt, "toe_rear": tmt + sp.rear_toe_x_m * _unit(phi["foot"]),
           "toe_front": tmt + sp.front_toe_x_m * _unit(phi["foot"])}
    pts["ankle"] = tmt + sp.tarsometatarsus_m * _unit(phi["tarsometatarsus"])
    pts["knee"] = pts["ankle"] + sp.tibiotarsus_m * _unit(phi["tibiotarsus"])
    pts["hip"] = pts["knee"] + sp.femur_m * _unit(phi["femur"])
    pts["back_rear"] = (pts["hip"] + 0.006 * _unit(phi["body"] + np.pi / 2)
                        - 0.01 * _unit(phi["body"]))
    pts["back_front"] = pts["back_rear"] + 0.03 * _unit(phi["body"])
    if lift:
        rise = np.where(t > TOE_OFF_S, 0.5 * 2 * 9.81 * (t - TOE_OFF_S) ** 2, 0.0)
        pts = {k: p + np.column_stack([0.3 * rise, rise]) for k, p in pts.items()}
    return t, q, phi, pts


def write_dlc(path, t, pts, *, seed=0, names=None, low=None):
    """A DeepLabCut CSV in pixels (image y down, bird facing right) with a beak body part,
    Gaussian noise of NOISE_PX and likelihood columns; ``low`` {part: frames} get likelihood
    0.2 and a point 50 px off (a bad detection)."""
    rng = np.random.default_rng(seed)
    beak = pts["back_front"] + 0.02 * _unit(np.full(t.size, 0.6))
    parts = {**pts, "beak": beak}
    labels = [(names or {}).get(p, p) for p in parts]
    lines = [",".join(["scorer"] + ["DLC_resnet50_doveDec17shuffle1_100000"] * 3 * len(parts)),
             ",".join(["bodyparts"] + [lab for lab in labels for _ in range(3)]),
             ",".join(["coords"] + ["x", "y", "likelihood"] * len(parts))]
    for i in range(t.size):
        cells = [str(i)]
        for p, xy in parts.items():
            x = 300 + PX_PER_M * xy[i, 0] + NOISE_PX * rng.standard_normal()
            y = 400 - PX_PER_M * xy[i, 1] + NOISE_PX * rng.standard_normal()
            likelihood = 0.5 if p == "beak" else 0.99
            if low and i in low.get(p, ()):
                likelihood, x, y = 0.2, x + 40, y - 30
            cells += [f"{x:.3f}", f"{y:.3f}", str(likelihood)]
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def one_run(tmp_path_factory):
    """One ``landmarks`` call, then one ``perch`` call on its output, and the direct perch run
    on the bundled trial."""
    tmp = tmp_path_factory.mktemp("landmarks")
    t, q, phi, pts = dove_points()
    dlc = write_dlc(tmp / "dove_dlc.csv", t, pts, low={"knee": LOW_KNEE_FRAMES})
    out = tmp / "dove_angles.csv"
    conv = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak",
                   "--min-likelihood", "0.9", "--species", "Geopelia cuneata", "--out", str(out))
    assert conv.returncode == 0, conv.stderr
    perch = run_cli("perch", str(out), "--no-wings", "--json")
    assert perch.returncode == 0, perch.stderr
    direct = run_cli("perch", str(DOVE), "--no-wings", "--json")
    assert direct.returncode == 0, direct.stderr
    return dict(t=t, q=q, phi=phi, out=out, stdout=conv.stdout, perch=json.loads(perch.stdout),
                direct=json.loads(direct.stdout))


def test_landmarks_then_perch_matches_the_direct_run(one_run):
    """Peak vertical force from the landmark route within 0.1 body weights of the direct run
    on the trial the landmarks were made from (measured over noise seeds 0-5: differences
    -0.088..+0.055, 1.864 direct; seed 0 used here: +0.012)."""
    got = one_run["perch"]["peak_vertical_force_over_weight"]
    want = one_run["direct"]["peak_vertical_force_over_weight"]
    assert got == pytest.approx(want, abs=0.1)
    assert one_run["perch"]["toe_off_time_s"] == pytest.approx(TOE_OFF_S, abs=0.006)


def test_output_file_is_ready_for_perch(one_run):
    kf = read_kinematics(one_run["out"])
    md = kf.metadata
    assert (md.species, md.convention, md.sampling, md.provenance) == (
        "Geopelia cuneata", "relative", "dense", "measured")
    assert "dove_dlc.csv" in md.source
    # toe-off detected by the stated rule: within 6 ms (3 frames) after the true 0.165 s
    assert TOE_OFF_S - 1e-9 <= md.toe_off_time_s <= TOE_OFF_S + 0.006
    assert "toe_front" in md.extras["x_toe_off_method"]
    # cut-off by residual analysis, stated in the file and on stdout
    assert 5.0 < md.cutoff_hz < 50.0
    assert "residual analysis" in md.extras["x_cutoff_method"]
    assert f"cut-off {md.cutoff_hz:.4g} Hz by residual analysis" in one_run["stdout"]
    assert "toe-off" in one_run["stdout"] and "knee interpolated in 3 frame(s)" in one_run["stdout"]
    assert md.extras["x_likelihood_filled_frames"] == "knee 3"
    assert float(md.extras["x_frame_rate_hz"]) == pytest.approx(FPS)
    # joints smoothed with the file's own cut-off against the trial's (0.5 px noise on
    # 64-120 px segments is ~0.4 deg per frame); stated: RMS below 1 deg
    t = one_run["t"]
    inner = (t > 0.01) & (t < t[-1] - 0.01)
    q = np.asarray(kf.motion().sample(t[inner]).q)
    rms_deg = np.degrees(np.sqrt(np.mean((q - one_run["q"][inner]) ** 2, axis=0)))
    assert np.all(rms_deg < 1.0), rms_deg
    # the measured absolute angles are kept, in degrees, unsmoothed
    for col, seg in (("foot_absolute_angle", "foot"), ("body_absolute_angle", "body")):
        assert col in kf.columns and col not in kf.joint_names
        err = np.degrees(kf.column(col) - one_run["phi"][seg])
        assert np.sqrt(np.mean(err**2)) < 1.0
    text = one_run["out"].read_text()
    assert "foot_absolute_angle,body_absolute_angle" in text
    # an ordinary new file's permissions (the temporary file it is renamed from is 0600)
    from avianid._files import umask

    assert one_run["out"].stat().st_mode & 0o777 == 0o666 & ~umask()


def test_cutoff_and_toe_off_given(tmp_path):
    t, _, _, pts = dove_points()
    dlc = write_dlc(tmp_path / "d.csv", t, pts)
    out = tmp_path / "a.csv"
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--cutoff-hz", "15",
                "--toe-off-time", "0.165", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert (info["cutoff_hz"], info["cutoff_method"]) == (15.0, "given")
    assert (info["toe_off_time_s"], info["toe_off_method"]) == (0.165, "given")
    md = read_kinematics(out).metadata
    assert (md.cutoff_hz, md.toe_off_time_s) == (15.0, 0.165)
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--toe-off-time", "1")
    assert r.returncode != 0 and "outside the record" in r.stderr


def test_extra_and_missing_landmarks_name_the_fix(tmp_path):
    t, _, _, pts = dove_points()
    dlc = write_dlc(tmp_path / "d.csv", t, pts, names={"hip": "Hip joint"})
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak")
    assert r.returncode != 0
    assert "Hip joint" in r.stderr and "--ignore" in r.stderr and "--map" in r.stderr
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak,Hip joint")
    assert r.returncode != 0
    assert "missing landmark(s) hip" in r.stderr and "--map hip=" in r.stderr
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak",
                "--map", "hip=Hip joint", "--json")
    assert r.returncode == 0, r.stderr
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--map", "hipp=Hip joint")
    assert r.returncode != 0 and "'hipp' is not a landmark" in r.stderr
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--map", "hip=Hip")
    assert r.returncode != 0 and "no body part 'Hip'" in r.stderr and "Hip joint" in r.stderr
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--map", "hip")
    assert r.returncode != 0 and "MODEL=LANDMARK" in r.stderr


def test_likelihood_gaps_interpolated_or_refused(tmp_path):
    t, _, _, pts = dove_points()
    long_gap = tuple(range(40, 47))  # 7 frames > the default 5
    dlc = write_dlc(tmp_path / "d.csv", t, pts, low={"ankle": long_gap})
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--min-likelihood", "0.9")
    assert r.returncode != 0
    assert "ankle_likelihood" in r.stderr and "frames 41..47" in r.stderr
    assert "--max-gap-frames" in r.stderr
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--min-likelihood", "0.9",
                "--max-gap-frames", "7", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["filled_frames"] == {"ankle": 7}
    edge = write_dlc(tmp_path / "e.csv", t, pts, low={"ankle": (0, 1)})
    r = run_cli("landmarks", str(edge), "--fps", "500", "--ignore", "beak", "--min-likelihood", "0.9")
    assert r.returncode != 0 and "first or last frame" in r.stderr


def test_toe_off_not_found_is_an_error_with_out(tmp_path):
    t, _, _, pts = dove_points(lift=False)  # the toes never leave the perch
    dlc = write_dlc(tmp_path / "d.csv", t, pts)
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--out",
                str(tmp_path / "a.csv"))
    assert r.returncode != 0 and "--toe-off-time" in r.stderr
    assert not (tmp_path / "a.csv").exists()
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak")
    assert r.returncode == 0 and "toe-off not detected" in r.stdout


def test_detect_toe_off_rule_on_exact_points():
    """Without noise the scatter s is 0, so toe-off is the last frame with the toes exactly
    at their stance position: the frame at 0.164 s, just before 0.165 s."""
    from avianid.kinematics import LANDMARK_NAMES, Landmarks
    from avianid.kinematics.landmarks import detect_toe_off

    t, _, _, pts = dove_points()
    lm = Landmarks(t, LANDMARK_NAMES, np.stack([pts[n] for n in LANDMARK_NAMES], axis=1), unit="m")
    found = detect_toe_off(lm)
    assert found.time_s == pytest.approx(0.164) and found.scatter == 0.0
    assert found.threshold == pytest.approx(0.05 * 0.028)


def test_reader_keeps_measured_angles_and_the_cutoff(tmp_path):
    path = tmp_path / "k.csv"
    rows = [f"{i / 100},{60 + i},{-90 - i},{80 + i},{-70 - i},{float(i)},{40 - i}"
            for i in range(30)]
    head = ["# species: x", "# convention: relative", "# provenance: measured", "# source: s",
            "# sampling: dense", "# cutoff_hz: 8",
            "time_s,tmt,ankle,knee,hip,foot_absolute_angle,body_absolute_angle"]
    path.write_text("\n".join(head + rows) + "\n")
    kf = read_kinematics(path)
    assert kf.joint_names == LEG_JOINTS and kf.metadata.cutoff_hz == 8.0
    np.testing.assert_allclose(kf.column("body_absolute_angle"),
                               np.radians(40 - np.arange(30)))
    assert kf.relative().shape == (30, 4)
    kf.motion()  # the file's cut-off is used
    with pytest.raises(InputError, match="dense"):
        path.write_text("\n".join(head[:4] + ["# sampling: knots", "# cutoff_hz: 8"] + head[6:]
                                  + rows) + "\n")
        read_kinematics(path)
    assert math.isfinite(kf.metadata.cutoff_hz)


def test_short_clip_without_out_reports_instead_of_failing(tmp_path):
    t, _, _, pts = dove_points()
    n = 12  # too few frames for residual analysis (20)
    dlc = write_dlc(tmp_path / "d.csv", t[:n], {k: p[:n] for k, p in pts.items()})
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak")
    assert r.returncode == 0, r.stderr
    assert "cut-off not found" in r.stdout and "at least 20" in r.stdout
    r = run_cli("landmarks", str(dlc), "--fps", "500", "--ignore", "beak", "--toe-off-time", "0.01",
                "--out", str(tmp_path / "a.csv"))
    assert r.returncode != 0 and "--cutoff-hz" in r.stderr
    assert not (tmp_path / "a.csv").exists()


def test_a_frame_rate_agrees_with_times_rounded_to_the_millisecond(tmp_path):
    """The times of a 240 fps file written to the millisecond step 4 and 5 ms: its mean
    rate is 240 Hz, so '# fps: 240' agrees with them; a frame rate they contradict is an
    error."""
    import numpy as np

    from avianid.errors import InputError
    from avianid.kinematics import read_landmarks

    t = np.round(np.arange(40) / 240, 3)
    rows = "".join(f"{x:.3f},{0.01 * i},{0.1}\n" for i, x in enumerate(t))
    good = tmp_path / "lm240.csv"
    good.write_text("# fps: 240\ntime_s,hip_x,hip_y\n" + rows)
    assert read_landmarks(good).t[-1] == t[-1]
    bad = tmp_path / "lm250.csv"
    bad.write_text("# fps: 200\ntime_s,hip_x,hip_y\n" + rows)
    with pytest.raises(InputError, match=r"sampled at 24[0-9.]* Hz but the frame rate given is 200 Hz"):
        read_landmarks(bad)


@pytest.mark.parametrize("flip, option", [((1.0, -1.0), "--y-axis down"), ((-1.0, 1.0), "--facing left")])
def test_image_axes_or_a_left_facing_bird_are_named_in_the_range_error(flip, option):
    """The dove's landmarks with y pointing down (image coordinates) or mirrored (a bird
    facing left), read as y up and facing right: the joints leave their ranges, and the
    error says which set-up option would fix it."""
    from avianid.kinematics import LANDMARK_NAMES, Landmarks, landmarks_to_angles

    t, _, _, pts = dove_points(lift=False)
    xy = np.stack([pts[n] * np.array(flip) for n in LANDMARK_NAMES], axis=1)
    with pytest.raises(InputError) as err:
        landmarks_to_angles(Landmarks(t, LANDMARK_NAMES, xy, unit="m"))
    assert option in str(err.value)
    right = np.stack([pts[n] for n in LANDMARK_NAMES], axis=1)
    assert landmarks_to_angles(Landmarks(t, LANDMARK_NAMES, right, unit="m")).q.shape == (t.size, 4)


@pytest.mark.parametrize("written, unit", [("pixels", "px"), ("Millimetres", "mm"), ("m", "m"),
                                           ("centimeters", "cm")])
def test_length_units_by_symbol_or_name(tmp_path, written, unit):
    from avianid.kinematics import read_landmarks

    path = tmp_path / "l.csv"
    path.write_text(f"# unit: {written}\ntime_s,hip_x,hip_y\n0,1,2\n0.002,1,2\n", encoding="utf-8")
    assert read_landmarks(path).unit == unit
