"""``avianid bench``: one run reports every headline figure, each finite and consistent with
the details it is made from (timings are reported, never asserted: the machine is shared)."""

import math
import os
import statistics
import subprocess

import pytest

from avianid.studies import bench
from avianid.studies.bench_reproduce import bench_reproduce
from avianid.studies.bench_startup import COMMANDS, bench_startup


@pytest.fixture(scope="module")
def quick_bench():
    # the cheap mode: one repeat, a 2-case sweep, one fresh interpreter per start-up figure
    return bench.run_bench(repeats=1, sweep_cases=2, startup_runs=1)


def test_bench_reports_every_headline_field_finite(quick_bench):
    d = quick_bench
    assert set(bench.HEADLINE_FIELDS) <= set(d)
    assert len(bench.HEADLINE_FIELDS) == 16
    # the reproduction is timed only with --reproduce
    assert d["reproduce_wall_s"] is None and d["reproduce_rk4_jumps"] is None and "reproduce" not in d
    for key in (k for k in bench.HEADLINE_FIELDS if not k.startswith("reproduce_")):
        assert isinstance(d[key], float) and math.isfinite(d[key]), key
        if not key.endswith("_error") and not key.endswith("_error_deg"):
            assert d[key] > 0, key


def test_bench_fields_are_the_details_they_summarise(quick_bench):
    d = quick_bench
    g = d["ground"]
    assert d["fast_speedup_vs_rk4"] == pytest.approx(d["rk4_wall_s"] / d["fast_wall_s"])
    assert d["rk4_us_per_evaluation"] == pytest.approx(1e6 * g["rk4_wall_s"] / g["rk4_dynamics_evaluations"])
    # the adaptive integrator against RK4 at 2.5e-6 s (the bar: 0.01 %, 0.01 deg; here
    # the looser accuracy target, 0.1 % and 0.1 deg, so the test does not pin tolerances)
    assert d["fast_take_off_speed_rel_error"] < 1e-3 and d["fast_take_off_angle_error_deg"] < 0.1
    assert g["reference"]["dt_s"] == 2.5e-6
    for key, name in (("dynamic_pd_wall_s", "pd_kp_1e4"), ("dynamic_elastic_wall_s", "elastic_10_mgl"),
                      ("dynamic_articulated_wall_s", "articulated_foot")):
        assert d[key] == d["dynamic"][name]["wall_s"]
    (one,) = [r for r in d["sweep"]["runs"] if r["workers"] == 1]
    assert d["sweep_cases_per_s_per_worker"] == pytest.approx(d["sweep"]["n_cases"] / one["wall_s"])
    for r in d["sweep"]["runs"]:
        assert r["cases_per_s_per_worker"] == pytest.approx(r["cases_per_s"] / r["workers"])
    st = d["startup"]
    for key in ("import_s", "perch_cli_wall_s", "python_pinocchio_import_s"):
        assert d[key] == st[key] == statistics.median(st["times_s"][key])
    # a perch job imports avianid and pinocchio and then works: it cannot take less time
    # than importing avianid alone (interleaved runs of the same interpreter)
    assert st["perch_cli_wall_s"] > st["import_s"]
    text = bench.format_bench(d)
    assert "start-up" in text and "per worker" in text


def test_startup_ratio_is_perch_over_the_pinocchio_import():
    st = bench_startup(runs=1)
    assert set(COMMANDS) <= set(st)
    assert st["perch_over_pinocchio_import"] == pytest.approx(
        st["perch_cli_wall_s"] / st["python_pinocchio_import_s"])
    assert all(len(v) == 1 for v in st["times_s"].values())


def test_reproduce_figure_is_one_fresh_run_in_rk4_jumps(tmp_path):
    # a stand-in command that writes into the folder it is given, as reproduce does
    marker = tmp_path / "seen"
    write = ("-c", "import pathlib, sys; out = pathlib.Path(sys.argv[1]); out.mkdir(); "
             f"(out / 'REPORT.md').write_text('x'); pathlib.Path({str(marker)!r}).write_text(str(out))")
    r = bench_reproduce(0.5, command=write)
    assert set(r) == {"reproduce_wall_s", "reproduce_rk4_jumps", "cpu_count"}
    assert r["reproduce_wall_s"] > 0
    assert r["reproduce_rk4_jumps"] == pytest.approx(r["reproduce_wall_s"] / 0.5)
    out = marker.read_text()
    assert out.endswith("reproduction") and not os.path.exists(out)  # removed after
    with pytest.raises(subprocess.CalledProcessError):
        bench_reproduce(0.5, command=("-c", "raise SystemExit(3)"))


def test_reproduce_command_is_the_cli_s_and_its_line_is_printed(quick_bench):
    from avianid.cli import build_parser
    from avianid.studies.bench_reproduce import COMMAND

    assert COMMAND[:2] == ("-m", "avianid")
    args = build_parser(COMMAND[2]).parse_args([*COMMAND[2:], "some/folder"])
    assert args.command == "reproduce" and args.quiet and args.out == "some/folder"
    d = {**quick_bench, "reproduce": {"reproduce_wall_s": 30.0, "reproduce_rk4_jumps": 60.0,
                                      "cpu_count": 2}}
    assert "avianid reproduce: 30.0 s = 60.0 RK4 jumps (2 cores)" in bench.format_bench(d)


def test_best_of_interleaved_takes_the_calls_in_turn():
    """One call of each function per round, the rounds in order, each best its own."""
    calls = []
    fns = {"a": lambda: calls.append("a") or len(calls), "b": lambda: calls.append("b") or -len(calls)}
    out = bench.best_of_interleaved(fns, 3)
    assert calls == ["a", "b"] * 3
    assert out["a"][1] == 5 and out["b"][1] == -6  # the last call's result
    assert all(math.isfinite(w) and w >= 0.0 for w, _ in out.values())
