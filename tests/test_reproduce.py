"""The README's main job, end to end: `avianid reproduce` writes the report, figures,
tables and replays, and the report has a row for each of the paper's statements; its
report.json is the one stored before the package was layered (numbers to 1e-9)."""

import json
import re

from .conftest import ROOT

EXPECTED_FILES = [
    "REPORT.md", "REPORT.html", "report.json",
    "figures/stability_map.png", "figures/toe_off_1d.png", "figures/planar_tipping.png",
    "figures/perch_reactions.png", "figures/perch_frames.png", "figures/ground_jump.png",
    "figures/frames_soft.png", "figures/frames_firm.png", "figures/frames_hard.png",
    "csv/perch_diamond_dove_wings.csv", "csv/ground_guinea_fowl_firm.csv",
    "replays/perch_diamond_dove.html", "replays/ground_guinea_fowl_firm.html",
    "figures/joint_compliance.png", "joint_compliance.json",
]

BASELINE = ROOT / "tests" / "data" / "reproduce_report_baseline.json"
REL_TOL = 1e-9
"""Relative tolerance on the numbers in the report's ``toolkit`` strings."""
ABS_TOL = 1e-9
"""Absolute floor [s for event times; the same for the dimensionless numbers]: the event
location tolerance, and room for round-off printed as e.g. 6.12e-17 instead of 0."""

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def test_reproduce_writes_report_figures_and_replays(reproduced_report):
    out = reproduced_report
    for f in EXPECTED_FILES:
        assert (out / f).is_file(), f
    report = (out / "REPORT.md").read_text()
    assert "reconstructions, not measurements" in report
    rows = json.loads((out / "report.json").read_text())["rows"]
    sections = {row["section"].split(" (")[0] for row in rows}
    for s in ("stability map", "diamond dove perch", "guinea fowl ground take-off",
              "numerics and sensitivity", "kinematic modulation", "beyond the paper"):
        assert any(x.startswith(s) for x in sections), s
    # every row says what the paper says and what avianid found
    assert all(row["paper"] and row["toolkit"] for row in rows)
    assert len(rows) >= 35
    # each row of the JSON is in the markdown table
    for row in rows:
        assert row["statement"] in report
    # the joint-compliance experiment is written whole, with its findings
    doc = json.loads((out / "joint_compliance.json").read_text())
    assert {"inputs", "rigid", "joint_compliance", "articulated_foot", "findings"} <= set(doc["experiment"])
    assert doc["pd_convergence"]["runs"]


def _split_numbers(text: str) -> tuple[list[str], list[float]]:
    """``text``'s non-numeric pieces and its numbers, in order."""
    return _NUMBER.split(text), [float(x) for x in _NUMBER.findall(text)]


def _same_toolkit_text(got: str, want: str) -> bool:
    words_got, nums_got = _split_numbers(got)
    words_want, nums_want = _split_numbers(want)
    if words_got != words_want or len(nums_got) != len(nums_want):
        return False
    return all(abs(a - b) <= max(REL_TOL * max(abs(a), abs(b)), ABS_TOL)
               for a, b in zip(nums_got, nums_want, strict=True))


def test_number_comparison_of_the_toolkit_strings():
    assert _same_toolkit_text("[6.12e-17, 1]", "[0, 1]")
    assert _same_toolkit_text("firm 0.09309 s", "firm 0.09309 s")
    assert not _same_toolkit_text("firm 0.09310 s", "firm 0.09309 s")
    assert not _same_toolkit_text("soft yes", "soft no")
    assert not _same_toolkit_text("+12.9 %", "+12.9 % (x)")


def test_report_json_equals_the_stored_baseline(reproduced_report):
    rows = json.loads((reproduced_report / "report.json").read_text())["rows"]
    base = json.loads(BASELINE.read_text())["rows"]
    assert [(r["section"], r["statement"]) for r in rows] == [
        (r["section"], r["statement"]) for r in base]
    for got, want in zip(rows, base, strict=True):
        where = f"{want['section']}: {want['statement']}"
        assert set(got) == set(want), where
        for key in ("paper", "agrees", "criterion", "fitted"):
            assert got[key] == want[key], f"{where}: {key}"
        assert _same_toolkit_text(got["toolkit"], want["toolkit"]), (
            f"{where}: toolkit {got['toolkit']!r}, baseline {want['toolkit']!r}")


def test_file_writer_writes_each_job_once_its_results_are_in(tmp_path):
    """The figures and tables are written as the studies finish (with workers), but the
    report lists them in the jobs' order, and a job whose results never come is an error."""
    import pytest

    from avianid.studies.reproduce_files import _FileWriter

    def job(name):
        def write(stage, results):
            path = stage / "csv" / f"{name}.txt"
            path.write_text(str(results[name]))
            return [path]
        return (name,), write

    writer = _FileWriter(tmp_path, [job("a"), job("b"), job("c")])
    results = {"b": 2}
    assert writer.write_one(results) and not writer.write_one(results)  # only b is ready
    results.update(a=1)
    assert writer.write_one(results) and not writer.write_one(results)
    assert writer.files() == ["csv/a.txt", "csv/b.txt"]
    with pytest.raises(RuntimeError, match="missing"):
        writer.write_all(results)
    results.update(c=3)
    writer.write_all(results)
    assert writer.files() == ["csv/a.txt", "csv/b.txt", "csv/c.txt"]
    assert (tmp_path / "csv" / "c.txt").read_text() == "3"


def test_sensitivity_rows_read_the_variant_runs_from_the_causes_table():
    """The inertial variants are run once, for the sensitivity rows and the causes alike:
    the rows take a run the table already holds (here, planted) instead of running it."""
    from types import SimpleNamespace

    from avianid.studies.report_rows import Reproduction
    from avianid.studies.reproduce import SENSITIVITY_STATEMENTS, sensitivity_rows
    from avianid.studies.reproduce_causes import SENSITIVITY_VARIANTS, _Runs

    def run(angle, speed):
        return None, SimpleNamespace(summary=SimpleNamespace(take_off_angle_deg=angle,
                                                             take_off_speed_m_s=speed))

    base = SimpleNamespace(simulation=run(80.0, 2.0)[1])
    runs = _Runs(bird=None, trial=None)  # no bird: a run not planted would fail
    for i, (variant, _) in enumerate(SENSITIVITY_VARIANTS.values()):
        key = tuple(sorted(variant.items())) if isinstance(variant, dict) else variant
        runs.cache[(key, "paper", "firm")] = run(80.0 + i + 1, 2.0 * (1 + 0.001 * (i + 1)))
    rep = Reproduction(results={"ground": (None, {"firm": base}, 0.1)})
    sensitivity_rows(rep, runs)
    assert [r.statement for r in rep.rows] == [s for s, _ in SENSITIVITY_STATEMENTS]
    for i, row in enumerate(rep.rows):
        assert row.toolkit == f"trajectory {i + 1:+.2f} deg, speed {0.1 * (i + 1):+.2f} %"


def test_cause_runs_rk4_first_and_adaptive_only_where_allowed():
    from avianid.studies.reproduce_causes import run_settings
    from avianid.studies.reproduce_parallel import cause_run_keys

    keys = cause_run_keys()
    assert len(set(keys)) == len(keys)
    integrators = [run_settings(k[1]).integrator for k in keys]
    assert integrators == sorted(integrators, key=lambda i: i != "rk4")  # RK4 (longest) first
    assert run_settings("paper").integrator == run_settings("loaded").integrator == "rk4"
    assert run_settings("paper").dt_s == 1e-5
    assert run_settings("coulomb").integrator == "adaptive"


def test_compliance_parts_merge_into_the_whole_experiment_and_pd_study():
    """The pool's parts of the compliance studies (one run each) put together equal the
    studies run whole, on a short made-up motion (bookkeeping, not physics)."""
    from avianid.studies.joint_compliance import joint_compliance_experiment, pd_convergence_study
    from avianid.studies.reproduce_compliance import (
        compliance_experiment_parts,
        compliance_pd_parts,
        merge_compliance_experiment,
        merge_compliance_pd,
    )

    kw = dict(t_end_s=0.05)
    joints, feet = (1000.0, 5.0), (40.0,)
    whole = joint_compliance_experiment("synthetic", joint_stiffness_over_mgl=joints,
                                        foot_stiffness_n_m_per_rad=feet, **kw)
    parts = compliance_experiment_parts(joints, feet)
    assert len(parts) == 2 * len(joints) + len(feet)
    merged = merge_compliance_experiment([joint_compliance_experiment("synthetic", **p, **kw)
                                          for p in parts])
    assert json.dumps(merged) == json.dumps(whole)
    gains = (1e3, 1e2, 1e5)
    whole = pd_convergence_study("synthetic", gains_n_m_per_rad=gains, feedforward=(False,), **kw)
    merged = merge_compliance_pd([pd_convergence_study("synthetic", gains_n_m_per_rad=g,
                                                       feedforward=(False,), **kw)
                                  for g in compliance_pd_parts(gains)])
    assert json.dumps(merged) == json.dumps(whole)
