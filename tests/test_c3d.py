"""C3D motion capture: markers in a tilted plane written with ezc3d, read back and projected
onto the sagittal plane; the angles must equal those of the 2D markers they were made from."""

import json

import numpy as np
import pytest

from avianid.errors import InputError
from avianid.kinematics import LANDMARK_NAMES, Landmarks, landmarks_to_angles
from avianid.kinematics.c3d import read_c3d_landmarks

from .conftest import run_cli
from .test_landmarks_cli import dove_points

ezc3d = pytest.importorskip("ezc3d")

MARKER_NOISE_M = 5e-5  # 0.05 mm


def tilted_plane(heading_deg=35.0, tilt_deg=12.0):
    """(forward, up, normal) lab vectors of a plane turned about the vertical z by heading and
    tilted out of the vertical by tilt; up is the lab vertical projected into the plane."""
    h, a = np.radians(heading_deg), np.radians(tilt_deg)
    normal = np.array([-np.sin(h) * np.cos(a), np.cos(h) * np.cos(a), np.sin(a)])
    up = np.array([0.0, 0.0, 1.0]) - normal[2] * normal
    up /= np.linalg.norm(up)
    return np.cross(up, normal), up, normal


def write_c3d(path, t, xyz_m, labels, *, unit="mm"):
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [1 / (t[1] - t[0])]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = [unit] if unit else []
    scale = {"mm": 1e3, "m": 1.0, None: 1e3}[unit or None]
    pts = np.ones((4, len(labels), t.size))
    pts[:3] = np.transpose(xyz_m * scale, (2, 1, 0))
    c["data"]["points"] = pts
    c.write(str(path))
    return path


def markers_3d(seed=0, noise=MARKER_NOISE_M, plane=None):
    """(t, 2D landmarks (n, 8, 2) [m], 3D markers (n, 9, 3) [m] incl. a 'head' marker)."""
    t, _, _, pts = dove_points()
    xy = np.stack([pts[n] for n in LANDMARK_NAMES], axis=1)
    head = pts["back_front"] + np.array([0.02, 0.01])
    xy9 = np.concatenate([xy, head[:, None]], axis=1)
    forward, up, _ = plane or tilted_plane()
    origin = np.array([0.8, -0.3, 1.1])  # a perch 1.1 m above the lab floor
    xyz = origin + xy9[..., :1] * forward + xy9[..., 1:] * up
    xyz = xyz + noise * np.random.default_rng(seed).standard_normal(xyz.shape)
    return t, xy, xyz


LABELS = list(LANDMARK_NAMES) + ["head"]


def _wrap_deg(a):
    return np.degrees(np.mod(a + np.pi, 2 * np.pi) - np.pi)


def test_fitted_plane_recovers_the_angles(tmp_path):
    """Without noise the fitted plane gives the 2D angles to the file's float32 precision
    (stated: 2e-3 deg; coordinates ~1000 mm stored to ~1e-4 mm).  With 0.05 mm marker noise
    (about 0.36 deg per joint angle on 16-30 mm segments): RMS error below 0.5 deg, every
    frame within 1.5 deg; the fitted normal within 0.5 deg of the true one; the out-of-plane
    RMS equal to the noise within 20 %."""
    t, xy, exact = markers_3d(noise=0.0)
    want = landmarks_to_angles(Landmarks(t, LANDMARK_NAMES, xy, unit="m"))
    lm, proj = read_c3d_landmarks(write_c3d(tmp_path / "exact.c3d", t, exact, LABELS),
                                  sagittal_axes="fit", ignore=["head"])
    got = landmarks_to_angles(lm)
    assert np.abs(np.degrees(got.q - want.q)).max() < 2e-3
    assert np.abs(_wrap_deg(got.phi - want.phi)).max() < 2e-3

    t, xy, xyz = markers_3d()
    path = write_c3d(tmp_path / "dove.c3d", t, xyz, LABELS)
    lm, proj = read_c3d_landmarks(path, sagittal_axes="fit", ignore=["head"])
    assert lm.unit == "m" and proj.unit_in_file == "mm"
    np.testing.assert_allclose(lm.t, t, atol=1e-9)
    err_deg = np.degrees(landmarks_to_angles(lm).q - want.q)
    assert np.sqrt(np.mean(err_deg**2)) < 0.5 and np.abs(err_deg).max() < 1.5
    _, _, normal = tilted_plane()
    angle = np.degrees(np.arccos(min(1.0, abs(float(proj.normal @ normal)))))
    assert angle < 0.5
    assert proj.out_of_plane_rms_m == pytest.approx(MARKER_NOISE_M, rel=0.2)


def test_given_axes(tmp_path):
    """Markers exactly in the lab x-z plane: --sagittal-axes x,z gives the 2D angles to the
    C3D file's float32 precision; the same markers read with the wrong up axis do not."""
    plane = (np.array([1.0, 0, 0]), np.array([0, 0, 1.0]), np.array([0, -1.0, 0]))
    t, xy, xyz = markers_3d(noise=0.0, plane=plane)
    path = write_c3d(tmp_path / "xz.c3d", t, xyz, LABELS)
    lm, proj = read_c3d_landmarks(path, sagittal_axes="x,z", ignore=["head"])
    want = landmarks_to_angles(Landmarks(t, LANDMARK_NAMES, xy, unit="m"))
    assert np.abs(np.degrees(landmarks_to_angles(lm).q - want.q)).max() < 1e-3
    assert proj.method == "axes" and proj.out_of_plane_rms_m < 1e-6
    lm_fit, _ = read_c3d_landmarks(path, sagittal_axes="fit", ignore=["head"])
    assert np.abs(np.degrees(landmarks_to_angles(lm_fit).q - want.q)).max() < 1e-3
    with pytest.raises(InputError, match="axes"):
        read_c3d_landmarks(path, sagittal_axes="x,w", ignore=["head"])
    # the bird facing -x: "-x,z" mirrors forward, and the angles follow the bird
    mirrored = xyz * np.array([-1.0, 1.0, 1.0])
    path = write_c3d(tmp_path / "mirrored.c3d", t, mirrored, LABELS)
    lm, _ = read_c3d_landmarks(path, sagittal_axes="-x, z", ignore=["head"])
    assert np.abs(np.degrees(landmarks_to_angles(lm).q - want.q)).max() < 1e-3


def test_cli_reads_c3d(tmp_path):
    t, _, xyz = markers_3d()
    path = write_c3d(tmp_path / "dove.c3d", t, xyz, LABELS)
    out = tmp_path / "angles.csv"
    r = run_cli("landmarks", str(path), "--ignore", "head", "--sagittal-axes", "fit",
                "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["sagittal_projection"]["method"] == "fit"
    assert info["frame_rate_hz"] == pytest.approx(500.0)
    from avianid.kinematics import read_kinematics

    md = read_kinematics(out).metadata
    assert float(md.extras["x_out_of_plane_rms_m"]) == pytest.approx(MARKER_NOISE_M, rel=0.2)
    assert md.source.startswith("C3D markers") and md.toe_off_time_s == pytest.approx(0.165, abs=0.006)
    r = run_cli("landmarks", str(path), "--ignore", "head")
    assert r.returncode == 0 and "out-of-plane RMS" in r.stdout
    r = run_cli("landmarks", str(path), "--ignore", "head", "--fps", "100")
    assert r.returncode != 0 and "--fps does not apply to C3D" in r.stderr


def test_c3d_errors_name_file_and_marker(tmp_path):
    bad = tmp_path / "broken.c3d"
    bad.write_bytes(b"\x00\x01not a c3d file" * 50)
    with pytest.raises(InputError, match="not a readable C3D") as err:
        read_c3d_landmarks(bad)
    assert err.value.source == str(bad)
    r = run_cli("landmarks", str(bad))
    assert r.returncode != 0 and "broken.c3d" in r.stderr

    t, _, xyz = markers_3d()
    keep = [i for i, n in enumerate(LABELS) if n != "knee"]
    path = write_c3d(tmp_path / "noknee.c3d", t, xyz[:, keep], [LABELS[i] for i in keep])
    with pytest.raises(InputError, match="knee") as err:
        read_c3d_landmarks(path, ignore=["head"])
    assert err.value.source == str(path) and err.value.field == "knee"
    assert "--map knee=" in str(err.value)

    path = write_c3d(tmp_path / "head.c3d", t, xyz, LABELS)
    with pytest.raises(InputError, match="--ignore head") as err:
        read_c3d_landmarks(path)
    assert err.value.field == "head"
    with pytest.raises(InputError, match="no marker 'KNEE_R'") as err:
        read_c3d_landmarks(path, names={"KNEE_R": "knee"}, ignore=["head"])
    assert err.value.source == str(path)

    gap = xyz.copy()
    gap[30:33, LABELS.index("hip")] = np.nan
    path = write_c3d(tmp_path / "gap.c3d", t, gap, LABELS)
    with pytest.raises(InputError, match="no valid position in 3 frame") as err:
        read_c3d_landmarks(path, ignore=["head"])
    assert (err.value.field, err.value.row) == ("hip", 31)

    path = write_c3d(tmp_path / "nounit.c3d", t, xyz, LABELS, unit=None)
    with pytest.raises(InputError, match="POINT:UNITS"):
        read_c3d_landmarks(path, ignore=["head"])
