"""Tests of the kinematics file modules (csv_file, mot, landmark_files): bad input included."""

import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import avianid.kinematics.csv_file as aio
from avianid.conventions import LEG_JOINTS
from avianid.errors import InputError
from avianid.kinematics import (
    LANDMARK_NAMES,
    JointMotion,
    KinematicsFile,
    KinematicsMetadata,
    Trajectory,
    landmarks_to_angles,
    read_kinematics,
    read_landmarks,
    read_mot,
    relative_to_absolute,
    write_kinematics,
    write_mot,
)

HEADER = """# species: Numida meleagris
# convention: {convention}
# angle_unit: {unit}
# provenance: reconstructed
# source: test
"""


def write(tmp_path, text, name="trial.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def anatomical_file(tmp_path, rows, columns="time_s,toe,ankle,knee,hip", unit="deg",
                    extra_meta=""):
    text = HEADER.format(convention="anatomical", unit=unit) + extra_meta + columns + "\n"
    text += "\n".join(rows) + "\n"
    return write(tmp_path, text)


GOOD_ROWS = ["0.00,60,60,80,60", "0.02,62,70,85,64", "0.04,70,95,95,72",
             "0.06,85,125,108,85", "0.08,100,150,120,100"]


# --- the documented format -------------------------------------------------------------


def test_documented_example_reads_and_converts(tmp_path):
    example = re.search(r"```text\n(.*?)```", aio.__doc__, re.S).group(1)
    kf = read_kinematics(write(tmp_path, example))
    md = kf.metadata
    assert (md.species, md.convention, md.angle_unit, md.provenance, md.sampling) == (
        "Numida meleagris", "anatomical", "deg", "reconstructed", "knots")
    assert md.toe_off_time_s == 0.09
    q = kf.relative()
    # first row: toe 141.6, ankle 38.9, knee 40.3, hip 139.7 (included, deg) -> relative
    expected = np.radians([141.6, 38.9 - 180.0, 180.0 - 40.3, -139.7])
    np.testing.assert_allclose(q[0], expected, atol=1e-12)
    m = kf.motion()
    np.testing.assert_allclose(m.evaluate(kf.t)[0], q, atol=1e-12)  # through every knot


def test_the_readme_example_is_the_documented_one_and_the_jobs_run_it(tmp_path):
    """The README's example file (its "File format" block) is the module's, and perch and
    ground run it as it is (a take-off is found)."""
    from avianid.jobs.ground import GroundOptions, ground_job
    from avianid.jobs.perch import PerchOptions, perch_job

    readme = (Path(__file__).parent.parent / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("### File format"):]
    example = re.search(r"```text\n(.*?)```", section, re.S).group(1)
    assert example == re.search(r"```text\n(.*?)```", aio.__doc__, re.S).group(1)
    path = write(tmp_path, example)
    ground = ground_job(GroundOptions(kinematics=path)).result.simulation.summary
    assert 0.05 < ground.take_off_time_s < 0.14
    perch = perch_job(PerchOptions(kinematics=path, compare_without_wings=False))
    assert perch.result.summary["peak_vertical_force_over_weight"] > 1.0


def test_kinematics_round_trip_all_conventions(tmp_path):
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.01, 0.02, 12))
    q = np.column_stack([rng.uniform(0.2, 2.9, 12), rng.uniform(-2.9, -0.2, 12),
                         rng.uniform(0.2, 2.9, 12), rng.uniform(-2.9, -0.2, 12)])
    wing = rng.uniform(-1, 1, (12, 1))
    phi = relative_to_absolute(dict(zip(LEG_JOINTS, q.T, strict=True)),
                               rng.uniform(-0.3, 0.3, 12))
    anat = np.column_stack([np.pi - q[:, 2] if j == "knee" else
                            (np.pi + q[:, 1] if j == "ankle" else np.abs(q[:, k]))
                            for k, j in enumerate(LEG_JOINTS)])
    tables = {
        "relative": (LEG_JOINTS, q),
        "anatomical": (LEG_JOINTS, anat),
        # measured-style absolute angles in 0..360 deg
        "absolute": (("foot", "tarsometatarsus", "tibiotarsus", "femur", "body"),
                     np.mod(np.column_stack([phi[s] for s in phi]), 2 * np.pi)),
    }
    for conv, (cols, values) in tables.items():
        for unit in ("deg", "rad"):
            md = KinematicsMetadata("Geopelia cuneata", conv, "measured", "unit test",
                                    angle_unit=unit, notes="round trip",
                                    extra=(("target_peak_fy_over_mg", "2"),))
            kf = KinematicsFile(md, t, cols + ("left_elbow",), np.hstack([values, wing]))
            path = tmp_path / f"{conv}_{unit}.csv"
            write_kinematics(path, kf)
            back = read_kinematics(path)
            assert back.metadata == md and back.columns == kf.columns
            np.testing.assert_array_equal(back.t, t)
            if unit == "rad":
                np.testing.assert_array_equal(back.values, kf.values)
            else:
                np.testing.assert_allclose(back.values, kf.values, rtol=1e-15, atol=1e-15)
            np.testing.assert_allclose(back.relative(), np.hstack([q, wing]), atol=1e-12)
            assert back.joint_names == LEG_JOINTS + ("left_elbow",)


def test_columns_match_by_name_and_alias_not_position(tmp_path):
    path = anatomical_file(tmp_path, ["0.0,80,60,60,60", "0.1,85,62,61,62", "0.2,90,64,62,64",
                                      "0.3,95,66,63,66"],
                           columns="Time,Knee,Intertarsal, TOE ,hip")
    kf = read_kinematics(path)
    assert kf.columns == ("knee", "ankle", "tmt", "hip")
    q = kf.relative()  # returned in model order
    np.testing.assert_allclose(q[0], np.radians([60, 60 - 180, 180 - 80, -60]), atol=1e-12)


def test_dense_file_needs_a_cutoff(tmp_path):
    t = np.arange(60) / 500
    rows = [f"{ti},{60 + 5 * math.sin(20 * ti)},60,80,60" for ti in t]
    path = anatomical_file(tmp_path, rows, extra_meta="# sampling: dense\n")
    kf = read_kinematics(path)
    with pytest.raises(InputError, match="cutoff_hz"):
        kf.motion()
    m = kf.motion(cutoff_hz=30)
    assert isinstance(m, JointMotion) and m.joint_names == LEG_JOINTS


# --- bad input: each names file, column and row ------------------------------------------

BAD_CASES = {
    "duplicate time": (GOOD_ROWS[:2] + ["0.02,70,95,95,72"] + GOOD_ROWS[3:], "time_s", 3,
                       "duplicate"),
    "decreasing time": (GOOD_ROWS[:3] + ["0.01,85,125,108,85"] + GOOD_ROWS[4:], "time_s", 4,
                        "decreasing"),
    "nan": (GOOD_ROWS[:2] + ["0.04,70,nan,95,72"] + GOOD_ROWS[3:], "ankle", 3, "NaN"),
    "inf": (GOOD_ROWS[:4] + ["0.08,100,150,inf,100"], "knee", 5, "NaN or inf"),
    "empty cell": (GOOD_ROWS[:1] + ["0.02,62,,85,64"] + GOOD_ROWS[2:], "ankle", 2, "empty"),
    "text cell": (GOOD_ROWS[:1] + ["0.02,62,7O,85,64"] + GOOD_ROWS[2:], "ankle", 2,
                  "not a number"),
    "short row": (GOOD_ROWS[:3] + ["0.06,85,125"] + GOOD_ROWS[4:], "knee", 4, "field"),
    "beyond limits": (GOOD_ROWS[:2] + ["0.04,70,95,190,72"] + GOOD_ROWS[3:], "knee", 3,
                      "outside its range"),
    "negative included angle": (GOOD_ROWS[:4] + ["0.08,-5,150,120,100"], "toe", 5,
                                "outside its range"),
    "radians in degrees file": (["0.00,1.0,1.0,1.4,1.0", "0.02,1.1,1.2,1.5,1.1",
                                 "0.04,1.2,1.7,1.7,1.3", "0.06,1.5,2.2,1.9,1.5"], "ankle", 4,
                                "angle_unit: rad"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_rows_name_file_column_and_row(tmp_path, case):
    rows, column, row, message = BAD_CASES[case]
    path = anatomical_file(tmp_path, rows)
    with pytest.raises(InputError, match=re.escape(message)) as err:
        read_kinematics(path)
    e = err.value
    assert (e.source, e.field, e.row) == (str(path), column, row), str(e)
    assert str(path) in str(e) and f"row {row}" in str(e)


@pytest.mark.parametrize("columns,field,message", [
    ("time_s,toe,ankle,knee", "hip", "missing"),
    ("time_s,toe,ankle,knee,hip,elbow", "elbow", "unknown column"),
    ("time_s,toe,ankle,knee,hip,tmt", "tmt", "both give 'tmt'"),
    ("frame,toe,ankle,knee,hip", "frame", "first column must be time"),
])
def test_bad_columns(tmp_path, columns, field, message):
    n = columns.count(",")
    rows = [",".join([f"{0.1 * i}"] + ["60"] * n) for i in range(5)]
    path = anatomical_file(tmp_path, rows, columns=columns)
    with pytest.raises(InputError, match=re.escape(message)) as err:
        read_kinematics(path)
    assert err.value.field == field and err.value.source == str(path)
    if message == "unknown column":
        assert "knee" in str(err.value) and "intertarsal" in str(err.value)  # lists valid


def test_whole_file_problems(tmp_path):
    cases = [
        ("", None, "is empty"),
        ("# species: x\n", "convention", "missing metadata"),
        (HEADER.format(convention="anatomical", unit="deg") + "time_s,toe,ankle,knee,hip\n",
         None, "no data rows"),
        (HEADER.format(convention="anatomical", unit="deg") + "\n".join(GOOD_ROWS) + "\n",
         None, "header row"),
        (HEADER.format(convention="anatomical", unit="deg") + "time_s,toe,ankle,knee,hip\n"
         + "\n".join(GOOD_ROWS[:3]) + "\n", "time_s", "at least 4"),
        (HEADER.format(convention="sideways", unit="deg") + "time_s,toe\n0,1\n", "convention",
         "must be one of"),
        (HEADER.format(convention="anatomical", unit="deg") + "# provenence: measured\n"
         + "time_s,toe,ankle,knee,hip\n" + "\n".join(GOOD_ROWS) + "\n", "provenence",
         "unknown metadata key"),
        (HEADER.format(convention="relative", unit="rad") + "time_s,tmt,ankle,knee,hip\n"
         + "0,1,-1,1,-1\n0.1,1,-1,90,-1\n0.2,1,-1,1,-1\n0.3,1,-1,1,-1\n", "knee",
         "looks like degrees"),
    ]
    for i, (text, field, message) in enumerate(cases):
        path = write(tmp_path, text, f"case{i}.csv")
        with pytest.raises(InputError, match=re.escape(message)) as err:
            read_kinematics(path)
        assert err.value.source == str(path), message
        assert err.value.field == field, message
    with pytest.raises(InputError, match="not found"):
        read_kinematics(tmp_path / "nope.csv")


def test_absolute_file_limits_name_the_segment_column(tmp_path):
    text = HEADER.format(convention="absolute", unit="deg") + \
        "time_s,foot,tmt,tibia,femur,back\n"
    rows = ["0,0,110,45,135,20", "0.1,0,112,47,137,22", "0.2,0,114,50,30,24",
            "0.3,0,116,50,140,26"]  # row 3: femur turned back past the tibia (knee < 0)
    path = write(tmp_path, text + "\n".join(rows) + "\n")
    with pytest.raises(InputError, match="outside its range") as err:
        read_kinematics(path)
    assert (err.value.field, err.value.row) == ("femur", 3)


# --- OpenSim .mot ----------------------------------------------------------------------


def sample_trajectory():
    t = np.linspace(0, 0.2, 21)
    q = np.column_stack([0.5 + t, -1 + t**2, 0.01 * t, np.sin(t)])
    return Trajectory(t, q, q, q, ("tmt", "knee", "root_x", "left_elbow"),
                      ("rad", "rad", "m", "rad"))


def test_mot_round_trip(tmp_path):
    tr = sample_trajectory()
    path = tmp_path / "trial.mot"
    write_mot(path, tr)
    table = read_mot(path)
    assert table.labels == tr.joint_names and table.in_degrees
    assert table.units == ("rad", "rad", "m", "rad")
    np.testing.assert_array_equal(table.t, tr.t)
    np.testing.assert_allclose(table.si_values(), tr.q, rtol=1e-15, atol=1e-17)
    np.testing.assert_allclose(table.values[:, 0], np.degrees(tr.q[:, 0]), rtol=1e-15)
    np.testing.assert_array_equal(table.values[:, 2], tr.q[:, 2])  # metres untouched
    # a table written back reads identically
    path2 = tmp_path / "again.mot"
    write_mot(path2, table)
    again = read_mot(path2)
    assert again.labels == table.labels and again.name == table.name
    assert again.in_degrees == table.in_degrees and again.header == table.header
    np.testing.assert_array_equal(again.values, table.values)
    np.testing.assert_array_equal(again.t, table.t)
    # radians: the coordinates come back bit for bit
    write_mot(path, tr, in_degrees=False)
    np.testing.assert_array_equal(read_mot(path).si_values(), tr.q)


def test_reads_opensim_style_header(tmp_path):
    text = ("Coordinates\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\n\n"
            "Units are S.I. units (second, meters, Newtons, ...)\n"
            "If the header above contains a line with 'inDegrees', this indicates whether "
            "rotational values are in degrees (yes) or radians (no).\n\nendheader\n"
            "time\tknee_angle_r\tpelvis_tx\n"
            "0.0\t10\t0.5\n0.01\t20\t0.6\n0.02\t30\t0.7\n")
    table = read_mot(write(tmp_path, text, "ik.mot"))
    assert table.name == "Coordinates"
    np.testing.assert_allclose(table.column("knee_angle_r"), np.radians([10, 20, 30]))
    np.testing.assert_allclose(table.column("pelvis_tx"), [0.5, 0.6, 0.7])


@pytest.mark.parametrize("text,field,message", [
    ("m\nnRows=3\nnColumns=2\ninDegrees=yes\nendheader\ntime\tknee\n0\t1\n0.1\t2\n",
     "nrows", "declares 3"),
    ("m\nnRows=2\nnColumns=2\nendheader\ntime\tknee\n0\t1\n0.1\t2\n", "inDegrees",
     "no inDegrees"),
    ("m\ninDegrees=yes\nendheader\ntime\tknee\n0\t1\n0\t2\n", "time", "increase"),
    ("m\ninDegrees=yes\nendheader\ntime\tknee\n0\t1\n0.1\tnan\n", "knee", "NaN"),
    ("m\ninDegrees=yes\ntime\tknee\n0\t1\n", None, "endheader"),
])
def test_bad_mot(tmp_path, text, field, message):
    path = write(tmp_path, text, "bad.mot")
    with pytest.raises(InputError, match=message) as err:
        read_mot(path)
    assert err.value.field == field and err.value.source == str(path)


def test_write_mot_rejects_translation_named_as_rotation(tmp_path):
    t = np.linspace(0, 1, 3)
    z = np.zeros((3, 1))
    with pytest.raises(InputError, match="translation"):
        write_mot(tmp_path / "x.mot", Trajectory(t, z, z, z, ("knee",), ("m",)))
    with pytest.raises(InputError):
        write_mot(tmp_path / "x.mot", {"t": t})


# --- landmarks -------------------------------------------------------------------------


def leg_points(n, rng):
    """Landmark positions [m] (x forward, y up) of known poses; returns (q, phi_foot, xy)."""
    q = np.column_stack([rng.uniform(1.2, 2.0, n), rng.uniform(-2.2, -1.2, n),
                         rng.uniform(1.0, 2.0, n), rng.uniform(-2.0, -1.0, n)])
    phi_foot = rng.uniform(-0.2, 0.2, n)
    phi = relative_to_absolute(dict(zip(LEG_JOINTS, q.T, strict=True)), phi_foot)

    def u(a):
        return np.column_stack([np.cos(a), np.sin(a)])

    tmt = np.column_stack([rng.uniform(0, 0.05, n), np.zeros(n)])
    pts = {"tmt": tmt, "toe_rear": tmt - 0.02 * u(phi["foot"]),
           "toe_front": tmt + 0.05 * u(phi["foot"])}
    pts["ankle"] = tmt + 0.08 * u(phi["tarsometatarsus"])
    pts["knee"] = pts["ankle"] + 0.12 * u(phi["tibiotarsus"])
    pts["hip"] = pts["knee"] + 0.09 * u(phi["femur"])
    pts["back_rear"] = pts["hip"] + 0.01 * u(phi["body"] + np.pi / 2)
    pts["back_front"] = pts["back_rear"] + 0.1 * u(phi["body"])
    return q, phi_foot, np.stack([pts[k] for k in LANDMARK_NAMES], axis=1)


ALIASES = {"toe_rear": "hallux", "toe_front": "digit_III", "tmt": "TMT", "ankle": "ankle",
           "knee": "knee", "hip": "hip", "back_rear": "back1", "back_front": "back2"}


def test_plain_landmark_csv_round_trip(tmp_path):
    q, _, xy = leg_points(25, np.random.default_rng(1))
    header = ["time_s"] + [f"{ALIASES[k]}_{a}" for k in LANDMARK_NAMES for a in "xy"]
    lines = ["# unit: m", "# facing: right", ",".join(header)]
    for i in range(25):
        lines.append(",".join([repr(i / 250)] + [repr(float(v)) for v in xy[i].ravel()]))
    lm = read_landmarks(write(tmp_path, "\n".join(lines) + "\n", "pts.csv"))
    assert lm.names == LANDMARK_NAMES and lm.unit == "m"
    np.testing.assert_allclose(lm.t, np.arange(25) / 250)
    np.testing.assert_array_equal(lm.xy, xy)
    res = landmarks_to_angles(lm)
    np.testing.assert_allclose(res.q, q, atol=1e-9)


def test_deeplabcut_file_image_axes(tmp_path):
    """DLC pixels: y down, here with the bird facing left; angles must be unchanged."""
    q, _, xy = leg_points(12, np.random.default_rng(2))
    scale = 2000.0  # px per m
    img = np.empty_like(xy)
    img[..., 0] = 640 - scale * xy[..., 0]  # facing left: image x runs backwards
    img[..., 1] = 480 - scale * xy[..., 1]  # image y points down
    parts = ["bodyparts"] + [p for k in LANDMARK_NAMES for p in [ALIASES[k]] * 3]
    coords = ["coords"] + ["x", "y", "likelihood"] * len(LANDMARK_NAMES)
    scorer = ["scorer"] + ["DLC_resnet50"] * (len(parts) - 1)
    lines = [",".join(scorer), ",".join(parts), ",".join(coords)]
    for i in range(12):
        cells = [str(i)]
        for k in range(len(LANDMARK_NAMES)):
            cells += [repr(float(img[i, k, 0])), repr(float(img[i, k, 1])), "0.99"]
        lines.append(",".join(cells))
    path = write(tmp_path, "\n".join(lines) + "\n", "dlc.csv")
    with pytest.raises(InputError, match="fps"):
        read_landmarks(path)
    lm = read_landmarks(path, fps=250, facing="left")
    np.testing.assert_allclose(lm.t, np.arange(12) / 250)
    np.testing.assert_allclose(landmarks_to_angles(lm).q, q, atol=1e-9)
    with pytest.raises(InputError, match="likelihood") as err:
        read_landmarks(path, fps=250, facing="left", min_likelihood=0.995)
    assert err.value.row == 1


def test_dltdv_file_with_point_names(tmp_path):
    q, _, xy = leg_points(8, np.random.default_rng(3))
    header = [f"pt{k + 1}_cam1_{a}" for k in range(8) for a in "XY"]
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in xy[i].ravel()) for i in range(8)]
    path = write(tmp_path, "\n".join(lines) + "\n", "xypts.csv")
    with pytest.raises(InputError, match="names="):
        read_landmarks(path, fps=100)
    names = {f"pt{k + 1}": name for k, name in enumerate(LANDMARK_NAMES)}
    lm = read_landmarks(path, fps=100, names=names)
    np.testing.assert_allclose(landmarks_to_angles(lm).q, q, atol=1e-9)


def test_landmark_file_errors(tmp_path):
    q, _, xy = leg_points(6, np.random.default_rng(4))
    header = ["frame"] + [f"{k}_{a}" for k in LANDMARK_NAMES for a in "xy"]
    rows = [[str(i)] + [repr(float(v)) for v in xy[i].ravel()] for i in range(6)]

    def text(hdr, rws):
        return "# fps: 100\n" + "\n".join([",".join(hdr)] + [",".join(r) for r in rws]) + "\n"

    nan_rows = [r.copy() for r in rows]
    nan_rows[3][5] = "NaN"  # an undigitised point (tmt_x) in frame 4
    short = [r.copy() for r in rows]
    short[2] = short[2][:-1]
    dup = [r.copy() for r in rows]
    dup[4][0] = "3"
    cases = [
        (text(header, nan_rows), header[5], 4, "NaN"),
        (text(header, short), header[-1], 3, "field"),  # the first missing column
        (text(header, dup), "frame", 5, "increase"),
        (text(header[:-1], [r[:-1] for r in rows]), header[-2], None, "no y column"),
        (text(header[:-2] + ["beak_x", "beak_y"], rows), "beak_x", None, "not a landmark.*--ignore beak"),
    ]
    for i, (content, field, row, message) in enumerate(cases):
        path = write(tmp_path, content, f"lm{i}.csv")
        with pytest.raises(InputError, match=message) as err:
            read_landmarks(path)
        assert (err.value.field, err.value.row, err.value.source) == (field, row, str(path))
    # extra body parts are accepted only when listed
    path = write(tmp_path, text(header + ["beak_x", "beak_y"],
                                [r + ["1", "2"] for r in rows]), "beak.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lm = read_landmarks(path, ignore=["beak"])
    assert lm.names == LANDMARK_NAMES


def test_caller_limits_replace_the_defaults(tmp_path):
    rows = GOOD_ROWS[:2] + ["0.04,70,95,190,72"] + GOOD_ROWS[3:]  # knee 10 deg hyper-extended
    path = anatomical_file(tmp_path, rows)
    with pytest.raises(InputError, match="outside its range"):
        read_kinematics(path)
    kf = read_kinematics(path, limits={"knee": (-0.5, 3.5)})
    assert kf.relative()[2, 2] == pytest.approx(math.radians(-10.0))
