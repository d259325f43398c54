"""Any bytes given to a file reader give a parsed object or an AvianidError, nothing else.

Inputs are raw bytes and valid files with lines dropped, duplicated, cut or garbled, so
the fuzzing reaches the parsers behind the opener, not only its encoding checks.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from avianid._paths import KINEMATICS_DIR, SPECIES_DIR, SWEEPS_DIR
from avianid.errors import AvianidError
from avianid.kinematics import read_kinematics, read_landmarks, read_mot
from avianid.model.morphology import morphology_from_toml
from avianid.studies.sweep.spec import load_spec

KINEMATICS = (KINEMATICS_DIR / "guinea_fowl_ground.csv").read_text(encoding="utf-8")
SPECIES = (SPECIES_DIR / "guinea_fowl.toml").read_text(encoding="utf-8")
SPEC = next(iter(sorted(SWEEPS_DIR.glob("*.toml")))).read_text(encoding="utf-8")
LANDMARKS = ("# fps: 100\n# unit: m\ntime_s,toe_rear_x,toe_rear_y,toe_front_x,toe_front_y,"
             "tmt_x,tmt_y,ankle_x,ankle_y,knee_x,knee_y,hip_x,hip_y\n"
             + "".join(f"{i / 100},-0.02,0,0.05,0,0,0,-0.03,0.08,0.04,0.15,-0.02,0.2\n"
                       for i in range(5)))
MOT = ("motion\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\nendheader\n"
       "time\ttmt\tknee\n0\t10\t20\n0.01\t11\t21\n0.02\t12\t22\n")

_SETTINGS = settings(max_examples=30, deadline=None, derandomize=True,
                     suppress_health_check=[HealthCheck.too_slow])


def mutated(text: str):
    """Valid text with some lines dropped, repeated, truncated or replaced by junk."""
    lines = text.splitlines(keepends=True)
    edit = st.tuples(st.integers(0, len(lines) - 1),
                     st.sampled_from(["drop", "dup", "cut", "junk", "nan"]),
                     st.text(max_size=20))

    def apply(edits):
        out = list(lines)
        for i, kind, junk in edits:
            i = min(i, len(out) - 1)
            if not out:
                break
            if kind == "drop":
                del out[i]
            elif kind == "dup":
                out.insert(i, out[i])
            elif kind == "cut":
                out[i] = out[i][: len(out[i]) // 2]
            elif kind == "junk":
                out[i] = junk + "\n"
            else:
                out[i] = out[i].replace("0", "nan", 1).replace("1", "1e400", 1)
        return "".join(out).encode("utf-8", "surrogatepass")

    return st.lists(edit, min_size=1, max_size=4).map(apply)


def inputs(text: str):
    return st.one_of(st.binary(max_size=400), mutated(text))


def _check(reader, data: bytes, suffix: str) -> None:
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"input{suffix}"
        p.write_bytes(data)
        try:
            reader(p)
        except AvianidError:
            pass


@_SETTINGS
@given(inputs(KINEMATICS))
def test_kinematics_reader(data):
    _check(lambda p: read_kinematics(p).motion(), data, ".csv")


@_SETTINGS
@given(inputs(LANDMARKS))
def test_landmark_reader(data):
    _check(read_landmarks, data, ".csv")


@_SETTINGS
@given(inputs(MOT))
def test_mot_reader(data):
    _check(read_mot, data, ".mot")


@_SETTINGS
@given(inputs(SPECIES))
def test_species_reader(data):
    _check(morphology_from_toml, data, ".toml")


@_SETTINGS
@given(inputs(SPEC))
def test_sweep_spec_reader(data):
    _check(load_spec, data, ".toml")


def test_the_seeds_parse():
    """The unmutated seeds are valid, so the mutations start from files that parse."""
    with tempfile.TemporaryDirectory() as d:
        for name, text, reader in (("k.csv", KINEMATICS, read_kinematics),
                                   ("l.csv", LANDMARKS, read_landmarks),
                                   ("m.mot", MOT, read_mot),
                                   ("s.toml", SPECIES, morphology_from_toml)):
            p = Path(d) / name
            p.write_text(text, encoding="utf-8")
            reader(p)
