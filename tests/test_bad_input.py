"""Malformed input to every command: exit status 2, one line on stderr naming the file or
option, no traceback, and nothing written.

Each case builds its inputs in a fresh folder, runs ``avianid.cli.main`` in-process (an
exception escaping ``main`` fails the case, as a traceback would) and compares the folder
before and after.
"""

from __future__ import annotations

import os
import re
import textwrap
from pathlib import Path

import pytest

from avianid._paths import SPECIES_DIR
from avianid.cli import main

GUINEA_FOWL = (SPECIES_DIR / "guinea_fowl.toml").read_text(encoding="utf-8")


def kinematics_csv(rows, *, sampling="knots", extra="", unit="deg", toe_off=0.1,
                   species="Numida meleagris"):
    """A relative-convention kinematics file: rows of (t, tmt, ankle, knee, hip); its species
    picks the model (the guinea fowl unless told)."""
    head = (f"# species: {species}\n# convention: relative\n# angle_unit: {unit}\n"
            f"# provenance: measured\n# source: test\n# sampling: {sampling}\n"
            f"# toe_off_time_s: {toe_off}\n{extra}"
            "time_s,tmt,ankle,knee,hip\n")
    return head + "".join(",".join(f"{x:.9g}" for x in r) + "\n" for r in rows)


DOVE = "Geopelia cuneata"  # a file saying so runs the dove (the perch cases)


def good_rows(n=11, span=0.2):
    return [(span * i / (n - 1), 60 + 20 * i / (n - 1), -80, 70, -60) for i in range(n)]


def species(old: str, new: str) -> str:
    assert old in GUINEA_FOWL, old
    return GUINEA_FOWL.replace(old, new)


def mass(value: str) -> str:
    return species('total = { value = 1.42,', f'total = {{ value = {value},')


def tilted_dove(extra_deg) -> str:
    """The bundled dove trial (absolute convention) with extra_deg(t) [deg] added to every
    segment angle: a tilted camera, or a foot that turns."""
    from avianid._paths import KINEMATICS_DIR

    out, header = [], None
    for line in (KINEMATICS_DIR / "diamond_dove_perch.csv").read_text(encoding="utf-8").splitlines():
        if line.startswith("#") or not line.strip():
            out.append(line)
        elif header is None:
            header = line.split(",")
            out.append(line)
        else:
            cells = line.split(",")
            shift = extra_deg(float(cells[0]))
            out.append(",".join(repr(float(c) + shift) if h in ("foot", "tarsometatarsus", "tibiotarsus",
                                                                "femur", "body") else c
                                for h, c in zip(header, cells, strict=True)))
    return "\n".join(out) + "\n"


# (id, files {name: text | bytes | callable(path)}, argv, the token the message must name)
CASES = [
    # ---- the opener: kinematics -------------------------------------------------------
    ("kinematics-directory", {"k.csv/": None}, ["kinematics", "k.csv"], "k.csv"),
    ("kinematics-symlink-loop", {"k.csv@": "k.csv"}, ["kinematics", "k.csv"], "symlink loop"),
    ("kinematics-utf16", {"k.csv": kinematics_csv(good_rows()).encode("utf-16")},
     ["kinematics", "k.csv"], "UTF-16"),
    ("kinematics-latin1", {"k.csv": ("# notes: café\n" + kinematics_csv(good_rows()))
                           .encode("latin-1")}, ["kinematics", "k.csv"], "UTF-8"),
    ("kinematics-binary", {"k.csv": bytes(range(256)) * 4}, ["kinematics", "k.csv"], "binary"),
    ("kinematics-empty", {"k.csv": ""}, ["kinematics", "k.csv"], "empty"),
    ("kinematics-missing", {}, ["kinematics", "nothing.csv"], "nothing.csv"),
    ("kinematics-fifo", {"k.csv|": None}, ["kinematics", "k.csv"], "regular file"),
    ("kinematics-to-mot-missing-folder", {"k.csv": kinematics_csv(good_rows())},
     ["kinematics", "k.csv", "--to-mot", "no/such/k.mot"], "--to-mot"),
    ("kinematics-to-mot-directory", {"k.csv": kinematics_csv(good_rows()), "d/": None},
     ["kinematics", "k.csv", "--to-mot", "d"], "--to-mot"),
    # an output that would destroy an input: the same file, or a replaced directory holding it
    ("kinematics-to-mot-is-the-input", {"k.csv": kinematics_csv(good_rows())},
     ["kinematics", "k.csv", "--to-mot", "k.csv"], "is the input"),
    ("ground-out-holds-the-input", {"d/": None, "d/k.csv": kinematics_csv(good_rows())},
     ["ground", "d/k.csv", "--out", "d", "--force"], "holds the input"),
    ("replay-html-over-the-results-table", {"r/": None, "r/timeseries.csv": "t_s\n0\n",
                                            "r/.avianid-complete": '{"format": "avianid-result", '
                                            '"version": 1, "job": "perch", "files": ["timeseries.csv"]}'},
     ["replay", "r", "--html", "r/timeseries.csv"], "a file of the result"),
    ("landmarks-out-is-the-input", {"l.csv": "time_s,hip_x,hip_y\n0,1,2\n"},
     ["landmarks", "l.csv", "--out", "l.csv"], "is the input"),
    ("kinematics-one-column-in-radians", {"k.csv": (
        "# species: Numida meleagris\n# convention: anatomical\n# angle_unit: deg\n"
        "# provenance: measured\n# source: test\n# sampling: knots\n# toe_off_time_s: 0.1\n"
        "time_s,toe,ankle,knee,hip\n" + "".join(f"{0.02 * i:g},{140 - i},{40 + 3 * i},{0.7 + 0.03 * i},"
                                                f"{140 + i}\n" for i in range(8)))},
     ["ground", "k.csv"], "'knee'"),
    ("kinematics-time-in-ms", {"k.csv": kinematics_csv([(1000 * r[0], *r[1:]) for r in good_rows()],
                                                       toe_off=100)},
     ["kinematics", "k.csv"], "milliseconds"),
    ("kinematics-cutoff-negative", {"k.csv": kinematics_csv(good_rows())},
     ["kinematics", "k.csv", "--cutoff-hz", "-5"], "--cutoff-hz"),
    ("kinematics-dense-100kHz", {"k.csv": kinematics_csv(
        [(i * 1e-5, 60 + 1e-3 * i, -80, 70, -60) for i in range(2000)], sampling="dense", toe_off=0.01)},
     ["kinematics", "k.csv", "--cutoff-hz", "1"], "--cutoff-hz"),
    # ---- landmarks ------------------------------------------------------------------------
    ("landmarks-directory", {"l.csv/": None}, ["landmarks", "l.csv"], "l.csv"),
    ("landmarks-utf16", {"l.csv": "time_s,hip_x,hip_y\n0,1,2\n".encode("utf-16")},
     ["landmarks", "l.csv"], "UTF-16"),
    ("landmarks-binary", {"l.csv": b"\x00\x01\x02" * 100}, ["landmarks", "l.csv"], "binary"),
    ("landmarks-out-missing-folder", {"l.csv": "time_s,hip_x,hip_y\n0,1,2\n"},
     ["landmarks", "l.csv", "--out", "no/such/a.csv"], "--out"),
    ("landmarks-fps-zero", {}, ["landmarks", "l.csv", "--fps", "0"], "--fps"),
    ("landmarks-fps-against-the-times", {"l.csv": "time_s,hip_x,hip_y\n0,1,2\n0.002,1,2\n0.004,1,2\n"},
     ["landmarks", "l.csv", "--fps", "1000"], "500 Hz"),
    ("landmarks-fps-nan", {}, ["landmarks", "l.csv", "--fps", "nan"], "--fps"),
    ("landmarks-duplicate-frame-in-frames", {"l.csv": "# fps: 500\nframe,hip_x,hip_y\n1001,1,2\n1002,1,2\n"
                                                     "1002,1,2\n"},
     ["landmarks", "l.csv"], "duplicate frame 1002 after 1002"),
    ("landmarks-unknown-unit", {"l.csv": "# unit: furlongs\ntime_s,hip_x,hip_y\n0,1,2\n0.002,1,2\n"},
     ["landmarks", "l.csv"], "furlongs"),
    ("landmarks-duplicate-column", {"l.csv": "time_s,hip_x,hip_y,knee_x,knee_y,knee_x\n0,1,2,3,4,5\n"},
     ["landmarks", "l.csv"], "both give knee x"),
    ("landmarks-time-in-ms-names-the-input", {"l.csv": "time_s,hip_x,hip_y\n0,1,2\n2,1,2\n4,1,2\n"},
     ["landmarks", "l.csv", "--out", "o.csv"], "l.csv, 'time_s'"),
    ("landmarks-variation-above-1", {}, ["landmarks", "l.csv", "--max-length-variation", "2"],
     "--max-length-variation"),
    # ---- species TOML ---------------------------------------------------------------------
    ("species-directory", {"s.toml/": None}, ["info", "--species", "s.toml"], "s.toml"),
    ("species-symlink-loop", {"s.toml@": "s.toml"}, ["info", "--species", "s.toml"], "s.toml"),
    ("species-utf16", {"s.toml": GUINEA_FOWL.encode("utf-16")},
     ["info", "--species", "s.toml"], "UTF-16"),
    ("species-latin1", {"s.toml": ("# Hénry\n" + GUINEA_FOWL).encode("latin-1", "replace")},
     ["info", "--species", "s.toml"], "UTF-8"),
    ("species-binary", {"s.toml": b"\x89PNG\r\n\x1a\n\x00\x00"}, ["info", "--species", "s.toml"],
     "binary"),
    ("species-mass-1e308", {"s.toml": mass("1e308")}, ["info", "--species", "s.toml"],
     "implausible"),
    ("species-10-tonnes", {"s.toml": mass("1e4")}, ["info", "--species", "s.toml"],
     "allow_implausible"),
    ("species-femur-1e-9", {"s.toml": species("femur = { value = 0.100, unit = \"m\"",
                                              "femur = { value = 1e-9, unit = \"m\"")},
     ["info", "--species", "s.toml"], "leg.femur"),
    ("species-section-not-a-table", {"s.toml": "mass = 3\n" + GUINEA_FOWL.split("[mass]")[1]
                                     .split("\n", 1)[1]}, ["info", "--species", "s.toml"],
     "s.toml"),
    ("species-name-parent-path", {"s.toml": species('name = "guinea_fowl"', 'name = "../x"')},
     ["build-urdf", "s.toml", "--out", "urdf"], "species.name"),
    ("species-name-absolute", {"s.toml": species('name = "guinea_fowl"', 'name = "/tmp/x"')},
     ["build-urdf", "s.toml", "--out", "urdf"], "species.name"),
    ("species-unknown", {}, ["info", "--species", "dodo"], "dodo"),
    ("species-path-without-toml", {}, ["info", "--species", "birds/big_dove"], "does not end in .toml"),
    ("species-dir-is-a-file", {"f": "x"}, ["info", "--species-dir", "f", "--species", "x"],
     "--species-dir"),
    # a misspelt key or table would otherwise be ignored and its number not used
    ("species-misspelt-key", {"s.toml": species("[leg]\n", "[leg]\ntarsus = { value = 0.1, unit = "
                                                 "\"m\", source = \"x\" }\n")},
     ["info", "--species", "s.toml"], "did you mean 'tibiotarsus'"),
    ("species-misspelt-table", {"s.toml": species("[wing]", "[wings]")},
     ["info", "--species", "s.toml"], "did you mean 'wing'"),
    ("species-entry-extra-key", {"s.toml": species("total = { value = 1.42,",
                                                   "total = { value = 1.42, uncertainty = 0.1,")},
     ["info", "--species", "s.toml"], "'uncertainty'"),
    ("species-misspelt-allow", {"s.toml": "allow_implausable = true\n" + GUINEA_FOWL},
     ["info", "--species", "s.toml"], "did you mean 'allow_implausible'"),
    ("species-misspelt-species-key", {"s.toml": species("scientific_name", "scientfic_name")},
     ["info", "--species", "s.toml"], "species.scientfic_name"),
    ("species-name-not-a-string", {"s.toml": species('scientific_name = "Numida meleagris"',
                                                     "scientific_name = 5")},
     ["info", "--species", "s.toml"], "must be a string"),
    ("species-wing-law-implausible", {"s.toml": species(
        "length_coefficient = { value = 0.", "length_coefficient = { value = 30")},
     ["info", "--species", "s.toml"], "wing.length_coefficient x mass.total"),
    # allow_implausible lifts the ranges, not finiteness
    ("species-spheroid-infinite", {"s.toml": "allow_implausible = true\n" + GUINEA_FOWL.replace(
        GUINEA_FOWL[GUINEA_FOWL.index("slenderness = { value = "):].split(",", 1)[0],
        "slenderness = { value = 1e300")},
     ["info", "--species", "s.toml"], "not finite"),
    ("species-cog-1e300", {"s.toml": "allow_implausible = true\n" + GUINEA_FOWL.replace(
        GUINEA_FOWL[GUINEA_FOWL.index("cog_from_hip_x = { value = "):].split(",", 1)[0],
        "cog_from_hip_x = { value = 1e300")},
     ["info", "--species", "s.toml"], "mass matrix is not finite"),
    ("build-urdf-overflow-writes-nothing", {"a.toml": GUINEA_FOWL.replace(
        'name = "guinea_fowl"', 'name = "a"'), "s.toml": "allow_implausible = true\n" + GUINEA_FOWL
        .replace(GUINEA_FOWL[GUINEA_FOWL.index("femur = { value = "):].split(",", 1)[0],
                 "femur = { value = 1e200", 1)},
     ["build-urdf", "a.toml", "s.toml", "--out", "urdf"], "overflows"),
    ("build-urdf-two-of-one-name", {"a.toml": GUINEA_FOWL, "s.toml": GUINEA_FOWL},
     ["build-urdf", "a.toml", "s.toml", "--out", "urdf"], "overwrite each other"),
    ("build-urdf-in-package-user-file", {"s.toml": GUINEA_FOWL},
     ["build-urdf", "s.toml", "--in-package"], "--in-package"),
    ("build-urdf-without-out", {}, ["build-urdf"], "--out"),
    ("build-urdf-out-is-a-file", {"f": "x"}, ["build-urdf", "--out", "f"], "--out"),
    # ---- sweep spec -----------------------------------------------------------------------
    ("sweep-spec-directory", {"s.toml/": None}, ["sweep", "s.toml", "--workers", "0"], "s.toml"),
    ("sweep-spec-utf16", {"s.toml": 'job = "ground"\n'.encode("utf-16")},
     ["sweep", "s.toml", "--workers", "0"], "UTF-16"),
    ("sweep-spec-binary", {"s.toml": b"\x00" * 64}, ["sweep", "s.toml", "--workers", "0"],
     "binary"),
    ("sweep-spec-million-cases", {"s.toml": 'job = "ground"\n[grid]\n' + "".join(
        f"{k} = [{', '.join(str(v) for v in vals)}]\n" for k, vals in (
            ("dt", [1e-5 * (1 + i / 100) for i in range(100)]),
            ("stiffness", [1e4 * (1 + i / 100) for i in range(100)]),
            ("slenderness", [1.5 + i / 100 for i in range(100)])))},
     ["sweep", "s.toml", "--workers", "0"], "--max-cases"),
    ("sweep-max-cases-zero", {}, ["sweep", "x.toml", "--max-cases", "0"], "--max-cases"),
    ("sweep-scheduler-junk", {}, ["sweep", "stiffness", "--scheduler", "junk://x:1"],
     "--scheduler"),
    ("sweep-workers-negative", {}, ["sweep", "x.toml", "--workers", "-1"], "--workers"),
    # ---- perch ----------------------------------------------------------------------------
    # an absolute file's foot angle is not dropped where the model holds the foot level
    ("perch-foot-tilted", {"k.csv": tilted_dove(lambda t: 20.0)}, ["perch", "k.csv"],
     "the foot is at +20.0 deg"),
    ("perch-foot-turning", {"k.csv": tilted_dove(lambda t: 30.0 * t / 0.165)}, ["perch", "k.csv"],
     "'foot', row"),
    ("ground-foot-tilted", {"k.csv": tilted_dove(lambda t: -12.0).replace(
        "Geopelia cuneata (diamond dove)", "Numida meleagris")}, ["ground", "k.csv"],
     "sloping ground"),
    ("ground-com-below-the-ground", {"s.toml": re.sub(r"cog_from_hip_y = \{ value = [-0-9.]+",
                                                      "cog_from_hip_y = { value = -0.3", GUINEA_FOWL)},
     ["ground", "--species", "s.toml"], "centre of mass goes"),
    ("ground-start-posture-names-the-file", {"k.csv": tilted_dove(lambda t: 0.0)}, ["ground", "k.csv"],
     "k.csv, 'initial posture'"),
    ("perch-toe-off-zero-in-the-file", {"k.csv": tilted_dove(lambda t: 0.0).replace(
        "# toe_off_time_s: 0.165", "# toe_off_time_s: 0")}, ["perch", "k.csv"], "outside the kinematics' span"),
    ("kinematics-semicolons", {"k.csv": kinematics_csv(good_rows()).replace(",", ";")},
     ["kinematics", "k.csv"], "separated by semicolons"),
    ("kinematics-comment-among-the-data", {"k.csv": kinematics_csv(good_rows()) + "# note\n"},
     ["kinematics", "k.csv"], "belong before the header"),
    ("perch-sample-step-zero", {}, ["perch", "--sample-step", "0"], "--sample-step"),
    ("perch-sample-step-nan", {}, ["perch", "--sample-step", "nan"], "--sample-step"),
    ("perch-sample-step-inf", {}, ["perch", "--sample-step", "inf"], "--sample-step"),
    ("perch-sample-step-negative", {}, ["perch", "--sample-step", "-1e-3"], "--sample-step"),
    ("perch-sample-step-1e-8", {}, ["perch", "--sample-step", "1e-8"], "--sample-step"),
    ("perch-toe-off-zero", {}, ["perch", "--toe-off-time", "0"], "--toe-off-time"),
    ("perch-toe-off-1e9", {}, ["perch", "--toe-off-time", "1e9"], "--toe-off-time"),
    ("perch-slenderness-1e12", {}, ["perch", "--slenderness", "1e12"], "--slenderness"),
    ("perch-slenderness-below-1", {}, ["perch", "--slenderness", "0.5"], "--slenderness"),
    ("perch-cog-shift-nan", {}, ["perch", "--cog-shift", "nan"], "--cog-shift"),
    ("perch-cog-shift-huge", {}, ["perch", "--cog-shift", "1e6"], "--cog-shift"),
    ("perch-cutoff-zero", {}, ["perch", "--cutoff-hz", "0"], "--cutoff-hz"),
    ("perch-aero-without-wings", {}, ["perch", "--aero", "--no-wings"], "--aero"),
    ("perch-out-under-a-file", {"f": "x"}, ["perch", "--out", "f/run"], "--out"),
    ("perch-knee-below-perch", {"k.csv": kinematics_csv(
        [(0.02 * i, 5, -170, 170, -5) for i in range(11)], species=DOVE)}, ["perch", "k.csv"], "below"),
    ("perch-spline-overshoot", {"k.csv": kinematics_csv(
        [(0.0, 60, -80, 70, -60), (0.01, 60, -80, 70, -60), (0.02, 178, -80, 70, -60),
         (0.2, 178, -80, 70, -60), (0.21, 60, -80, 70, -60), (0.22, 60, -80, 70, -60)],
        species=DOVE)},
     ["perch", "k.csv", "--no-wings"], "overshoots"),
    ("perch-last-knot-at-1000s", {"k.csv": kinematics_csv(
        good_rows()[:-1] + [(1000.0, 70, -80, 70, -60)], species=DOVE)}, ["perch", "k.csv", "--no-wings"],
     "--sample-step"),
    ("perch-samples-beyond-the-bound", {"k.csv": kinematics_csv(
        good_rows()[:-1] + [(9.0, 70, -80, 70, -60)], species=DOVE)},
     ["perch", "k.csv", "--no-wings", "--sample-step", "1e-6"], "--sample-step"),
    ("perch-unknown-trial", {}, ["perch", "nothing"], "nothing"),
    # ---- the species the file names, the wings it has --------------------------------------
    ("perch-file-species-unknown", {"k.csv": kinematics_csv(good_rows(), species="Dodo ineptus")},
     ["perch", "k.csv"], "Dodo ineptus"),
    ("perch-file-species-unknown-lists-available", {"k.csv": kinematics_csv(
        good_rows(), species="Dodo ineptus")}, ["perch", "k.csv"], "Geopelia cuneata"),
    ("perch-file-species-unknown-says-how-to-add", {"k.csv": kinematics_csv(
        good_rows(), species="Dodo ineptus")}, ["perch", "k.csv"], "--species-dir"),
    ("perch-file-species-disagrees", {"k.csv": kinematics_csv(good_rows(), species=DOVE)},
     ["perch", "k.csv", "--species", "guinea_fowl"], "Geopelia cuneata"),
    ("perch-file-species-placeholder", {"k.csv": kinematics_csv(good_rows(), species="unknown")},
     ["perch", "k.csv"], "--species"),
    ("perch-species-dir-missing", {}, ["perch", "--species-dir", "no/such/dir"], "no/such/dir"),
    ("perch-wings-without-wing-columns", {"k.csv": kinematics_csv(good_rows(), species=DOVE)},
     ["perch", "k.csv", "--wings"], "--no-wings"),
    ("perch-wings-without-wing-columns-names-file", {"k.csv": kinematics_csv(good_rows(), species=DOVE)},
     ["perch", "k.csv", "--wings"], "k.csv"),
    ("perch-wings-without-wing-columns-names-them", {"k.csv": kinematics_csv(good_rows(), species=DOVE)},
     ["perch", "k.csv", "--wings"], "right_wrist_twist"),
    ("ground-wings-and-no-wings", {}, ["ground", "--wings", "--no-wings"], "--no-wings"),
    # ---- ground ---------------------------------------------------------------------------
    ("ground-dt-negative", {}, ["ground", "--dt", "-1e-5"], "--dt"),
    ("ground-dt-1e-8", {}, ["ground", "--dt", "1e-8"], "--dt"),
    ("ground-dt-inf", {}, ["ground", "--dt", "inf"], "--dt"),
    ("ground-dt-text", {}, ["ground", "--dt", "fast"], "--dt"),
    ("ground-stiffness-negative", {}, ["ground", "--stiffness", "-1"], "--stiffness"),
    ("ground-stiffness-zero", {}, ["ground", "--stiffness", "0"], "--stiffness"),
    ("ground-stiffness-nan", {}, ["ground", "--stiffness", "nan"], "--stiffness"),
    ("ground-stiffness-inf", {}, ["ground", "--stiffness", "inf"], "--stiffness"),
    ("ground-stiffness-name", {}, ["ground", "--stiffness", "squishy"], "--stiffness"),
    ("ground-joint-stiffness-nan", {},
     ["ground", "--actuation", "pd", "--joint-stiffness", "nan"], "--joint-stiffness"),
    ("ground-joint-damping-negative", {},
     ["ground", "--actuation", "pd", "--joint-stiffness", "300", "--joint-damping", "-1"],
     "--joint-damping"),
    ("ground-foot-stiffness-zero", {}, ["ground", "--foot", "articulated",
                                        "--foot-stiffness", "0"], "--foot-stiffness"),
    ("ground-foot-damping-negative", {}, ["ground", "--foot", "articulated",
                                          "--foot-damping", "-0.1"], "--foot-damping"),
    ("ground-integrator-unknown", {}, ["ground", "--integrator", "euler"], "--integrator"),
    ("ground-last-knot-at-1000s", {"k.csv": kinematics_csv(
        good_rows()[:-1] + [(1000.0, 70, -80, 70, -60)])}, ["ground", "k.csv"], "--dt"),
    ("ground-steps-beyond-the-bound", {"k.csv": kinematics_csv(
        good_rows()[:-1] + [(9.0, 70, -80, 70, -60)])}, ["ground", "k.csv", "--dt", "1e-8"], "--dt"),
    ("ground-wings-partial-metadata", {"k.csv": kinematics_csv(
        good_rows(), extra="# x_wing_upstroke_period_s: 0.1\n")},
     ["ground", "k.csv", "--wings"], "x_wing_elevation_amplitude_rad"),
    ("ground-out-is-a-file", {"f": "x"}, ["ground", "--out", "f"], "--out"),
    # ---- stability-map, replay, bench, reproduce --------------------------------------------
    ("stability-map-y-ratio-zero", {}, ["stability-map", "--y-ratio", "0"], "--y-ratio"),
    ("stability-map-angles-out-of-range", {}, ["stability-map", "--angles", "10,95"],
     "--angles"),
    ("stability-map-torque-nan", {}, ["stability-map", "--torque-ratio", "nan"],
     "--torque-ratio"),
    ("stability-map-out-under-a-file", {"f": "x"}, ["stability-map", "--out", "f/map"], "--out"),
    ("replay-nothing-to-do", {"r/": None}, ["replay", "r"], "--html"),
    ("replay-fps-zero", {}, ["replay", "r", "--html", "a.html", "--fps", "0"], "--fps"),
    ("replay-max-frames-one", {}, ["replay", "r", "--html", "a.html", "--max-frames", "1"],
     "--max-frames"),
    ("replay-html-missing-folder", {"r/": None}, ["replay", "r", "--html", "no/a.html"],
     "--html"),
    ("bench-repeats-zero", {}, ["bench", "--repeats", "0"], "--repeats"),
    ("bench-repeats-text", {}, ["bench", "--repeats", "3.5"], "--repeats"),
    ("reproduce-max-frames-zero", {}, ["reproduce", "--max-frames", "0"], "--max-frames"),
    ("reproduce-out-is-a-file", {"f": "x"}, ["reproduce", "--out", "f"], "--out"),
]


def _make(root: Path, files: dict) -> None:
    for name, content in files.items():
        if name.endswith("/"):
            (root / name[:-1]).mkdir()
        elif name.endswith("@"):
            os.symlink(content, root / name[:-1])
        elif name.endswith("|"):
            os.mkfifo(root / name[:-1])
        elif isinstance(content, bytes):
            (root / name).write_bytes(content)
        else:
            (root / name).write_text(textwrap.dedent(content), encoding="utf-8")


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")} | {
        str(p.relative_to(root)) for p in root.iterdir()}


@pytest.mark.parametrize(("files", "argv", "token"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input_gives_one_line(tmp_path, monkeypatch, capsys, files, argv, token):
    monkeypatch.chdir(tmp_path)
    _make(tmp_path, files)
    before = _tree(tmp_path)
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse
        rc = exc.code
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert rc == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("avianid: error: "), err
    assert token.lower() in lines[0].lower(), err
    assert "Traceback" not in err
    assert _tree(tmp_path) == before, "output written"


def test_outputs_that_destroy_no_input_are_taken(tmp_path, monkeypatch, capsys):
    """The input check looks at the arguments that name files only: an --out named like the
    command or a species, written twice, is a result replaced; a sweep's --out may hold its
    spec (a sweep adds files); a perch file whose foot turns after the toe-off is taken."""
    from avianid._paths import SWEEPS_DIR

    monkeypatch.chdir(tmp_path)
    for argv in (["perch", "--no-wings", "--json", "--out", "perch"],
                 ["perch", "--no-wings", "--json", "--species", "diamond_dove", "--out", "diamond_dove"]):
        assert main(argv) == 0
        assert main(argv) == 0, capsys.readouterr().err
    # a file of one's own inside a result directory is written, and written again (the
    # result's own files are refused above)
    for _ in range(2):
        assert main(["replay", "perch", "--html", "perch/replay.html"]) == 0, capsys.readouterr().err
    (tmp_path / "res").mkdir()
    spec = tmp_path / "res" / "stiffness.toml"
    spec.write_text((SWEEPS_DIR / "stiffness.toml").read_text(encoding="utf-8"), encoding="utf-8")
    assert main(["sweep", str(spec), "--out", "res", "--workers", "0"]) == 0, capsys.readouterr().err
    turned = tilted_dove(lambda t: 20.0 if t > 0.2 else 0.0)  # the last knot, after T = 0.165 s
    (tmp_path / "k.csv").write_text(turned, encoding="utf-8")
    assert main(["perch", "k.csv", "--json"]) == 0, capsys.readouterr().err


def test_corpus_is_large_and_distinct():
    assert len(CASES) >= 60
    assert len({c[0] for c in CASES}) == len(CASES)


def test_crlf_and_bom_read_as_the_plain_file(tmp_path):
    """Unusual but valid: a UTF-8 BOM and CRLF (or CR) line ends change nothing."""
    import numpy as np

    from avianid._paths import KINEMATICS_DIR
    from avianid.kinematics import read_kinematics

    src = KINEMATICS_DIR / "guinea_fowl_ground.csv"
    plain = read_kinematics(src)
    for name, data in (("crlf.csv", b"\xef\xbb\xbf" + src.read_bytes().replace(b"\n", b"\r\n")),
                       ("cr.csv", src.read_bytes().replace(b"\n", b"\r"))):
        (tmp_path / name).write_bytes(data)
        other = read_kinematics(tmp_path / name)
        assert other.columns == plain.columns
        np.testing.assert_array_equal(other.t, plain.t)
        np.testing.assert_array_equal(other.values, plain.values)


def test_implausible_morphology_is_accepted_when_asked(tmp_path):
    """`allow_implausible = true` (or the option) is the way through, and it is kept."""
    from avianid.errors import MorphologyError
    from avianid.model.morphology import load_species

    heavy = mass("1e4")
    (tmp_path / "s.toml").write_text(heavy, encoding="utf-8")
    with pytest.raises(MorphologyError, match="implausible"):
        load_species(tmp_path / "s.toml")
    assert load_species(tmp_path / "s.toml", allow_implausible=True).allow_implausible
    (tmp_path / "t.toml").write_text("allow_implausible = true\n" + heavy, encoding="utf-8")
    m = load_species(tmp_path / "t.toml")
    assert m.allow_implausible and m.mass_kg == 1e4


def test_build_urdf_writes_only_under_out(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["build-urdf", "--out", "models"]) == 0
    written = [Path(line) for line in capsys.readouterr().out.splitlines()]
    assert written and all(p.resolve().parent == (tmp_path / "models").resolve() for p in written)
    assert {p.name for p in tmp_path.iterdir()} == {"models"}
