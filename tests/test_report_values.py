"""The main job's report, checked by value: the agreement counts, each row's toolkit
numbers against the JSON of the job that computes them (``avianid perch --json``,
``avianid ground --json``, run separately here), and the rows that have closed forms
against those closed forms.

A printed number is compared at its printed precision: it must equal the job's value
rounded the way it is shown (half a unit of its last digit).
"""

from __future__ import annotations

import json
import math
import re

import pytest

from .conftest import run_cli

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _numbers(text: str) -> list[str]:
    return _NUMBER.findall(text)


def _shown(printed: str, value: float, *, scale: float = 1.0) -> bool:
    """``printed`` (e.g. "0.0548", "+12.9", "2.1") is ``value * scale`` at its precision."""
    mantissa = printed.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(printed.lower().split("e")[1]) if "e" in printed.lower() else 0
    half_unit = 0.5 * 10.0 ** (exponent - decimals)
    return abs(float(printed) - value * scale) <= half_unit * (1 + 1e-9) + 1e-12


def test_printed_precision_helper():
    assert _shown("0.0548", 0.05482683)
    assert _shown("2.1", 2.1043)
    assert not _shown("2.1", 2.16)
    assert _shown("+12.9", 0.129178, scale=100)
    assert not _shown("-0.220", -0.2206)


@pytest.fixture(scope="module")
def rows(reproduced_report) -> dict[str, dict]:
    doc = json.loads((reproduced_report / "report.json").read_text())
    return {r["statement"]: r for r in doc["rows"]}


def _row(rows, start: str) -> dict:
    hits = [r for s, r in rows.items() if s.startswith(start)]
    assert len(hits) == 1, f"{len(hits)} rows start with {start!r}"
    return hits[0]


def _job_json(*argv) -> dict:
    r = run_cli(*argv, "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def perch():
    return _job_json("perch"), _job_json("perch", "--aero")


@pytest.fixture(scope="module")
def ground():
    return {k: _job_json("ground", "--stiffness", k) for k in ("soft", "firm", "hard")}


def test_agreement_counts_are_the_rows_verdicts(reproduced_report, reproduced_stdout):
    doc = json.loads((reproduced_report / "report.json").read_text())
    verdicts = [r["agrees"] for r in doc["rows"]]
    assert all(v in (True, False, None) for v in verdicts)
    n_ok, n_no, n_na = verdicts.count(True), verdicts.count(False), verdicts.count(None)
    assert n_ok + n_no + n_na == len(verdicts)
    n_fit = sum(r["agrees"] is True and r["fitted"] for r in doc["rows"])
    report = (reproduced_report / "REPORT.md").read_text()
    fitted = f"({n_fit} of them targets the reconstructed kinematics were built to meet)"
    assert (f"{n_ok} statements agree {fitted}, {n_no} do not, {n_na} not checkable here "
            f"(of {len(verdicts)})") in report
    assert (f"{n_ok} of {len(verdicts)} paper statements agree {fitted}, {n_no} do not"
            in reproduced_stdout)
    html = (reproduced_report / "REPORT.html").read_text()
    assert f"{n_ok} statements agree {fitted}, {n_no} do not" in html
    # the page has what REPORT.md has: every cause and the friction-law section
    import html as html_lib

    for r in doc["rows"]:
        assert html_lib.escape(r["cause"]) in html, r["statement"]
    assert "contact friction laws" in html and "contact friction laws" in report
    # the markdown table says the same verdict as the JSON, row by row
    for r in doc["rows"]:
        line = next(x for x in report.splitlines() if x.startswith(f"| {r['statement']} |"))
        verdict = {True: "yes", False: "**no**", None: "n/a"}[r["agrees"]]
        verdict += " *fitted*" if r["fitted"] else ""
        assert f" | {verdict} | " in line, (r["statement"], line)


def test_every_reconstruction_target_is_a_fitted_row(reproduced_report):
    """Each target_* key of the bundled trials is claimed by a report statement, and each
    such statement is a row, marked fitted; no other row is."""
    from avianid._paths import KINEMATICS_DIR
    from avianid.studies.report_rows import RECONSTRUCTION_TARGETS

    keys = {line.split(":", 1)[0][2:].strip() for f in KINEMATICS_DIR.glob("*.csv")
            for line in f.read_text(encoding="utf-8").splitlines() if line.startswith("# target_")}
    claimed = {k for ks in RECONSTRUCTION_TARGETS.values() for k in ks}
    assert keys == claimed, (keys - claimed, claimed - keys)
    rows = json.loads((reproduced_report / "report.json").read_text())["rows"]
    assert {r["statement"] for r in rows if r["fitted"]} == set(RECONSTRUCTION_TARGETS)


def test_perch_rows_are_the_perch_jobs_numbers(rows, perch):
    p, pa = perch
    checks = [
        ("F_y/mg starts negative", [p["min_vertical_force_over_weight"]], 1),
        ("F_y reaches 0 at t/T", [p["vertical_force_zero_crossing_over_T"]], 1),
        ("F_y/mg peaks at", [p["peak_vertical_force_over_weight"]], 1),
        ("torque then positive", [p["peak_grip_torque_normalised"]], 1),
        ("wings raise peak F_y", [p["wing_effect_peak_vertical_force"]], 100),
        ("wings raise the torque", [p["wing_effect_peak_grip_torque"]], 100),
        ("the grip extends the stable take-off angle", [p["window_extension_deg_at_disengagement"]], 1),
        ("aerodynamic forces change the reactions",
         [pa["peak_vertical_force_over_weight"] / p["peak_vertical_force_over_weight"] - 1,
          pa["peak_grip_torque_normalised"] / p["peak_grip_torque_normalised"] - 1], 100),
    ]
    for start, values, scale in checks:
        row = _row(rows, start)
        printed = _numbers(row["toolkit"])
        for got, want in zip(printed, values, strict=False):
            assert _shown(got, want, scale=scale), f"{start}: {row['toolkit']!r} vs {want}"
    row = _row(rows, "F_x positive at first")
    assert _shown(_numbers(row["toolkit"].split("negative at t/T")[1])[0],
                  p["horizontal_force_turns_negative_over_T"])
    row = _row(rows, "torque T/(m g L_max) negative")
    assert _shown(_numbers(row["toolkit"])[0], p["min_grip_torque_normalised"])


def test_ground_rows_are_the_ground_jobs_numbers(rows, ground):
    s = {k: g for k, g in ground.items()}
    row = _row(rows, "firm takes off earlier than soft")
    firm, soft = _numbers(row["toolkit"])
    assert _shown(firm, s["firm"]["take_off_time_s"]) and _shown(soft, s["soft"]["take_off_time_s"])
    row = _row(rows, "take-off speed and trajectory insensitive")
    n = [x for x in _numbers(row["toolkit"])]
    speeds, angles = n[:3], n[3:6]
    for k, v_s, v_a in zip(("soft", "firm", "hard"), speeds, angles, strict=True):
        assert _shown(v_s, s[k]["take_off_speed_m_s"]), (k, row["toolkit"])
        assert _shown(v_a, s[k]["take_off_angle_deg"]), (k, row["toolkit"])
    row = _row(rows, "peak vertical force of the order of 5.3")
    for k, printed in zip(("soft", "firm", "hard"), _numbers(row["toolkit"]), strict=True):
        assert _shown(printed, s[k]["peak_vertical_force_over_weight"]), (k, row["toolkit"])
    row = _row(rows, "soft: rear toe leaves at the 4th frame")
    assert _shown(_numbers(row["toolkit"])[0], s["soft"]["rear_toe_off_time_s"])
    row = _row(rows, "firm: a stutter at t/T")
    t_over_T, a_over_g = _numbers(row["toolkit"])
    firm = s["firm"]
    assert _shown(t_over_T, firm["stutter_times_s"][0] / firm["experimental_toe_off_time_s"])
    # in the stutter no ground force acts: free fall, a_y = -g exactly
    assert _shown(a_over_g, -1.0)


def _aft_bound(y_ratio: float, angle_deg: float, torque_ratio: float) -> float:
    """Closed form of the fig. 5 bound (eqs. 4, 7-8): with the CoP x_P = x_B - y_B cot(theta)
    - T_B / R_y and x_P in [0, x_C], the aft bound is x'_B = y'_B cot(theta) + T'_B / sin(theta)
    with T'_B = T_B / (|R| x_C) positive nose-up shifting it aft (sign as the report states)."""
    th = math.radians(angle_deg)
    return y_ratio / math.tan(th) - torque_ratio / math.sin(th)


def test_stability_map_rows_equal_the_closed_form(rows):
    lo, hi = map(float, _numbers(_row(rows, "vertical acceleration, zero torque")["toolkit"]))
    assert lo == pytest.approx(_aft_bound(1.0, 90.0, 0.0), abs=1e-9)
    assert hi == pytest.approx(1.0 + _aft_bound(1.0, 90.0, 0.0), abs=1e-9)
    lo, hi = map(float, _numbers(_row(rows, "45 deg, zero torque")["toolkit"]))
    assert lo == pytest.approx(_aft_bound(1.0, 45.0, 0.0), abs=1e-9)
    assert hi == pytest.approx(1.0 + _aft_bound(1.0, 45.0, 0.0), abs=1e-9)
    row = _row(rows, "nose-up torque shifts the range aft")
    up, down, zero = _numbers(row["toolkit"].replace("T' = +0.5", "").replace("T' = -0.5", ""))
    assert _shown(up, _aft_bound(1.0, 45.0, 0.5))
    assert _shown(down, _aft_bound(1.0, 45.0, -0.5))
    assert _shown(zero, _aft_bound(1.0, 45.0, 0.0))


def test_mass_only_scaling_row_is_exactly_invariant(rows):
    """Normalised reactions do not depend on the mass alone (every force scales with m)."""
    row = _row(rows, "raising only the mass")
    assert float(_numbers(row["toolkit"])[0]) < 1e-12 and row["agrees"] is True
