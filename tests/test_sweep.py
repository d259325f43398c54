"""Parameter sweeps: spec validation, backends giving identical tables, kill-and-resume,
failing cases, and the dove scaling laws through the perch job."""

import io
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from avianid.errors import InputError
from avianid.model import load_species
from avianid.studies import sweep
from avianid.studies.sweep.files import _locked
from avianid.studies.sweep.runner import _Progress

from .conftest import ROOT

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

# 16 perch cases of equal cost on the built-in synthetic trial (8001 samples: ~0.1 s each,
# slow enough to kill a run midway, fast enough for the suite).
PERCH_SPEC = """
job = "perch"
[base]
kinematics = "synthetic"
n_samples = 8001
[grid]
cog_shift_m = [-0.003, -0.001, 0.001, 0.003]
mass_scale = [1.0, 2.0]
wings = [true, false]
"""
N_PERCH = 16


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def case_files(out: Path) -> list[Path]:
    return sorted((out / "cases").glob("*.json"))


@pytest.fixture(scope="module")
def perch_spec_path(tmp_path_factory) -> Path:
    return write(tmp_path_factory.mktemp("spec") / "perch16.toml", PERCH_SPEC)


@pytest.fixture(scope="module")
def reference(tmp_path_factory, perch_spec_path) -> Path:
    """An uninterrupted in-process run of the 16-case perch sweep."""
    out = tmp_path_factory.mktemp("reference")
    rep = sweep.run_sweep(sweep.load_spec(perch_spec_path), out, workers=0, progress=False)
    assert rep.ok and rep.ran == N_PERCH and rep.skipped == 0
    return out


# ---- spec validation --------------------------------------------------------------------

BAD_SPECS = [
    ("unknown parameter", 'job = "ground"\n[grid]\nstifness = [1e3]\n', "stifness"),
    ("parameter of the other job", 'job = "perch"\n[grid]\ndt = [1e-5]\n', "dt"),
    ("empty grid list", 'job = "ground"\n[grid]\ndt = []\n', "dt"),
    ("empty grid table", 'job = "ground"\n[grid]\n', "grid"),
    ("no cases at all", 'job = "ground"\n[base]\ndt = 1e-5\n', "grid"),
    ("string for a number", 'job = "ground"\n[grid]\ndt = ["1e-5"]\n', "dt"),
    ("number for a bool", 'job = "perch"\n[grid]\nwings = [1, 0]\n', "wings"),
    ("fraction for an int", 'job = "perch"\n[grid]\nn_samples = [100.5]\n', "n_samples"),
    ("out of range", 'job = "ground"\n[grid]\nslenderness = [0.5]\n', "slenderness"),
    ("non-positive", 'job = "ground"\n[grid]\ndt = [0.0]\n', "dt"),
    ("scalar in grid", 'job = "ground"\n[grid]\ndt = 1e-5\n', "dt"),
    ("unknown choice", 'job = "ground"\n[grid]\nintegrator = ["euler"]\n', "integrator"),
    ("unknown preset", 'job = "ground"\n[grid]\nstiffness = ["squishy"]\n', "stiffness"),
    ("unknown species", 'job = "perch"\nspecies = "dodo"\n[grid]\nwings = [true]\n', "species"),
    ("missing kinematics file", 'job = "perch"\n[grid]\nkinematics = ["nope.csv"]\n',
     "kinematics"),
    ("both base and grid", 'job = "ground"\n[base]\ndt = 1e-5\n[grid]\ndt = [1e-5]\n', "dt"),
    ("unknown top-level key", 'job = "ground"\nspecies_name = "x"\n[grid]\ndt = [1e-5]\n',
     "species_name"),
    ("missing job", '[grid]\ndt = [1e-5]\n', "job"),
    ("unknown job", 'job = "hover"\n[grid]\ndt = [1e-5]\n', "job"),
    ("duplicate cases", 'job = "perch"\n[base]\nkinematics = "synthetic"\n[[case]]\n'
     'wings = true\n[[case]]\nmass_scale = 1\n', "case"),
    ("unknown trial", 'job = "perch"\n[base]\nkinematics = "no_such_trial"\n[grid]\n'
     'wings = [true]\n', "kinematics"),
    ("cut-off for knots", 'job = "ground"\n[base]\ncutoff_hz = 10.0\n[grid]\ndt = [1e-5]\n',
     "cutoff_hz"),
    ("aerodynamics without wings",
     'job = "perch"\n[base]\nwings = false\nkinematics = "synthetic"\n[grid]\n'
     'aerodynamics = [true]\n', "aerodynamics"),
]


@pytest.mark.parametrize("text, key", [(t, k) for _, t, k in BAD_SPECS],
                         ids=[n for n, _, _ in BAD_SPECS])
def test_bad_spec_fails_before_any_case_runs_naming_the_key(tmp_path, text, key):
    path = write(tmp_path / "bad.toml", text)
    out = tmp_path / "out"
    with pytest.raises(InputError) as info:
        sweep.main_sweep(path, workers=0, out=out, quiet=True)
    assert info.value.field == key, str(info.value)
    assert info.value.source == str(path)
    assert not out.exists()  # nothing ran, nothing written


def test_case_ids_are_canonical_and_grid_order_is_first_key_slowest():
    a = sweep.spec_from_dict({"job": "perch", "base": {"kinematics": "synthetic"},
                              "grid": {"slenderness": [2, 3], "wings": [True, False]}})
    # same cases written differently: floats vs ints, other key order, explicit defaults
    b = sweep.spec_from_dict({"job": "perch", "base": {"kinematics": "synthetic",
                                                        "mass_scale": 1},
                              "grid": {"wings": [True, False], "slenderness": [2.0, 3.0]}})
    assert [c.params["slenderness"] for c in a.cases] == [2.0, 2.0, 3.0, 3.0]
    assert [c.params["wings"] for c in a.cases] == [True, False, True, False]
    assert {c.case_id for c in a.cases} == {c.case_id for c in b.cases}
    assert len({c.case_id for c in a.cases}) == 4
    assert a.swept == ("wings", "slenderness")  # table order, not spec order
    # [[case]] x [grid]
    c = sweep.spec_from_dict({"job": "perch", "base": {"kinematics": "synthetic"},
                              "case": [{"label": "light"}, {"label": "heavy",
                                                            "mass_scale": 8.0}],
                              "grid": {"wings": [True, False]}})
    assert [(x.label, x.params["mass_scale"], x.params["wings"]) for x in c.cases] == [
        ("light", 1.0, True), ("light", 1.0, False), ("heavy", 8.0, True),
        ("heavy", 8.0, False)]


def test_editing_an_input_file_changes_the_case_ids(tmp_path):
    species = tmp_path / "my_fowl.toml"
    species.write_bytes((ROOT / "data" / "species" / "guinea_fowl.toml").read_bytes())
    doc = {"job": "ground", "species": "my_fowl.toml", "base": {"kinematics": "synthetic"},
           "grid": {"dt": [1e-5]}}
    before = sweep.spec_from_dict(doc, base_dir=tmp_path).cases[0]
    assert before.params["species"] == str(species)  # relative to the spec's directory
    assert sweep.spec_from_dict(doc, base_dir=tmp_path).cases[0].case_id == before.case_id
    with open(species, "a", encoding="utf-8") as fh:
        fh.write("# edited\n")
    after = sweep.spec_from_dict(doc, base_dir=tmp_path).cases[0]
    assert after.params == before.params and after.case_id != before.case_id


def test_parameter_table_matches_the_simulator():
    from avianid.dynamics import STIFFNESS_PRESETS_N_PER_M
    from avianid.simulate import INTEGRATORS

    assert sweep.PARAMETERS["integrator"].choices == INTEGRATORS
    assert sweep.PARAMETERS["dt"].default == 1e-5  # the paper's RK4 step
    assert sweep.PARAMETERS["stiffness"].default in STIFFNESS_PRESETS_N_PER_M


def _bundled_doc(name: str) -> dict:
    return tomllib.loads((sweep.SWEEPS_DIR / f"{name}.toml").read_text(encoding="utf-8"))


EXPECTED_BUNDLED = {
    "step_halving": ("ground", "dt", [1e-5, 5e-6]),
    "slenderness": ("ground", "slenderness", [2.0, 3.0]),
    "leg_mass": ("ground", "massive_legs", [False, True]),
    "cog_shift": ("ground", "cog_shift_m", [-0.007, 0.0, 0.007]),
    "stiffness": ("ground", "stiffness", [2e3, 4e4, 8e4]),
    "dove_scaling": ("perch", "geometric_scale", [1.0, 2.0, 1.0]),
}


@pytest.mark.parametrize("name", sorted(EXPECTED_BUNDLED))
def test_bundled_specs_are_the_papers_studies(name):
    # the paper's sensitivity studies are all bundled (others exist: modulation, joint compliance)
    assert set(EXPECTED_BUNDLED) <= set(sweep.bundled_specs())
    doc = _bundled_doc(name)
    # validate everything but the bundled trial, which may not be shipped yet
    doc.setdefault("base", {})["kinematics"] = "synthetic"
    spec = sweep.spec_from_dict(doc, source=name, base_dir=sweep.SWEEPS_DIR)
    job, key, values = EXPECTED_BUNDLED[name]
    assert spec.job == job
    assert [c.params[key] for c in spec.cases] == values
    if name == "cog_shift":  # +-10 % of the guinea fowl's foot length
        foot = load_species("guinea_fowl").foot_length_m
        assert [c.params[key] for c in spec.cases] == pytest.approx(
            [-0.1 * foot, 0.0, 0.1 * foot], abs=1e-15)
    if name == "dove_scaling":
        assert [c.params["mass_scale"] for c in spec.cases] == [1.0, 1.0, 8.0]
        s = spec.cases[1].params["geometric_scale"]
        assert spec.cases[2].params["mass_scale"] == s**3  # same mass, other geometry


@pytest.mark.parametrize("name", sorted(sweep.bundled_specs()))
def test_bundled_specs_load_with_the_bundled_trials(name):
    spec = sweep.load_spec(name)
    assert spec.cases


# ---- running: backends, resume, failures -----------------------------------------------

def _same_results(out: Path, ref: Path) -> None:
    assert (out / "table.csv").read_bytes() == (ref / "table.csv").read_bytes()
    assert (out / "table.json").read_bytes() == (ref / "table.json").read_bytes()
    mine, theirs = case_files(out), case_files(ref)
    assert [p.name for p in mine] == [p.name for p in theirs]
    for p, q in zip(mine, theirs, strict=True):
        a, b = json.loads(p.read_text()), json.loads(q.read_text())
        for key in ("id", "job", "params", "status", "outputs", "error"):
            assert a[key] == b[key], (p.name, key)


def test_table_is_one_row_per_case_in_spec_order(reference, perch_spec_path):
    spec = sweep.load_spec(perch_spec_path)
    lines = (reference / "table.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert len(lines) == 1 + N_PERCH
    assert header[:6] == ["case", "case_id", "status", "wings", "cog_shift_m", "mass_scale"]
    assert "peak_vertical_force_over_weight" in header and header[-1] == "error"
    assert len(header) == len(set(header))  # input toe_off_time_s vs the output's
    rows = json.loads((reference / "table.json").read_text())["rows"]
    assert [r["case_id"] for r in rows] == [c.case_id for c in spec.cases]
    assert all(r["status"] == "ok" for r in rows)
    # inputs really reached the model: total mass = species mass x mass_scale
    m = load_species("diamond_dove").mass_kg
    for r in rows:
        assert r["total_mass_kg"] == pytest.approx(m * r["mass_scale"], rel=1e-12)


def test_local_pool_and_dask_cluster_give_identical_tables(tmp_path, reference,
                                                           perch_spec_path):
    psutil = pytest.importorskip("psutil")
    distributed = pytest.importorskip("distributed")
    spec = sweep.load_spec(perch_spec_path)
    rep = sweep.run_sweep(spec, tmp_path / "pool", workers=2, progress=False)
    assert rep.ok and rep.ran == N_PERCH and rep.backend == "2 local processes"
    _same_results(tmp_path / "pool", reference)

    with distributed.LocalCluster(host="127.0.0.1", n_workers=2, threads_per_worker=1,
                                  processes=False, protocol="tcp",
                                  dashboard_address="127.0.0.1:0") as cluster:
        listening = [c.laddr for c in psutil.Process().net_connections(kind="inet")
                     if c.status == psutil.CONN_LISTEN]
        assert listening and all(addr.ip == "127.0.0.1" for addr in listening), listening
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        rep = sweep.run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address,
                              progress=False)
    assert rep.ok and rep.ran == N_PERCH and rep.backend.startswith("dask")
    _same_results(tmp_path / "dask", reference)


def test_sweep_killed_midway_resumes_with_every_case_once(tmp_path, reference,
                                                          perch_spec_path):
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "avianid.studies.sweep", str(perch_spec_path), "--out", str(out),
         "--workers", "1", "--quiet"], cwd=ROOT, start_new_session=True,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    try:
        while not (out / "cases").is_dir() or len(case_files(out)) < 3:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no case finished in 120 s"
            time.sleep(0.005)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and its pool, as a crash would
        proc.wait()
        proc.stderr.close()
    done = {p.name for p in case_files(out)}
    assert 3 <= len(done) < N_PERCH, "the kill came too late to test anything"
    assert not (out / "table.csv").exists()

    rep = sweep.run_sweep(sweep.load_spec(perch_spec_path), out, workers=0, progress=False)
    assert (rep.skipped, rep.ran) == (len(done), N_PERCH - len(done))
    assert rep.ok
    assert not list((out / "cases").glob(".*.tmp"))
    _same_results(out, reference)
    # a third run does nothing
    rep = sweep.run_sweep(sweep.load_spec(perch_spec_path), out, workers=0, progress=False)
    assert (rep.skipped, rep.ran) == (N_PERCH, 0)


def test_failing_case_is_recorded_and_the_sweep_goes_on(tmp_path):
    # toe-off at 1 ms: no samples with t/T <= 0.7 beyond the first, so the perch summary
    # raises -- at run time, inside the worker, not during validation
    path = write(tmp_path / "fail.toml", 'job = "perch"\n[base]\nkinematics = "synthetic"\n'
                 '[grid]\ntoe_off_time_s = [0.16, 0.001, 0.12]\n')
    out = tmp_path / "out"
    assert sweep.main_sweep(path, workers=0, out=out, quiet=True) == 1
    spec = sweep.load_spec(path)
    recs = [sweep.read_case(out, c.case_id) for c in spec.cases]
    assert [r["status"] for r in recs] == ["ok", "error", "ok"]
    err = recs[1]["error"]
    assert err["type"] == "InputError" and "t/T" in err["message"]
    assert "Traceback" in err["traceback"] and "summarise" in err["traceback"]
    rows = json.loads((out / "table.json").read_text())["rows"]
    assert rows[1]["status"] == "error" and rows[1]["error"].startswith("InputError: ")
    assert rows[1]["peak_vertical_force_over_weight"] is None
    assert rows[0]["peak_vertical_force_over_weight"] is not None
    # errors are skipped on a re-run unless asked for
    rep = sweep.run_sweep(spec, out, workers=0, progress=False)
    assert (rep.ran, rep.skipped, rep.failed) == (0, 3, 1)
    rep = sweep.run_sweep(spec, out, workers=0, progress=False, retry_failed=True)
    assert (rep.ran, rep.skipped, rep.failed) == (1, 2, 1)


def test_one_sweep_at_a_time_per_output_directory(tmp_path):
    spec = sweep.spec_from_dict({"job": "perch", "base": {"kinematics": "synthetic"},
                                 "grid": {"wings": [False]}})
    out = tmp_path / "out"
    out.mkdir()
    with _locked(out), pytest.raises(InputError) as info:
        sweep.run_sweep(spec, out, workers=0, progress=False)
    assert info.value.field == "out"
    assert not case_files(out)


def test_progress_bar_counts_cases_and_failures():
    buf = io.StringIO()
    bar = _Progress(4, buf, True)
    for failed in (False, True, False, False):
        bar.update(failed)
    lines = buf.getvalue().splitlines()
    assert len(lines) == 4 and lines[-1].startswith("sweep [" + "#" * 24 + "] 4/4 (1 failed)")
    quiet = io.StringIO()
    _Progress(4, quiet, False).update()
    assert quiet.getvalue() == ""


# ---- physics through the sweep ---------------------------------------------------------

def _dove_scaling_spec(tmp_path):
    doc = _bundled_doc("dove_scaling")
    doc.setdefault("base", {})["kinematics"] = "synthetic"
    return sweep.spec_from_dict(doc, source="dove_scaling")


def test_dove_mass_only_scaling_leaves_normalised_reactions_unchanged(tmp_path):
    spec = _dove_scaling_spec(tmp_path)
    out = tmp_path / "out"
    assert sweep.run_sweep(spec, out, workers=0, progress=False).ok
    ref, _, heavy = (sweep.read_case(out, c.case_id)["outputs"] for c in spec.cases)
    assert heavy["total_mass_kg"] == pytest.approx(8 * ref["total_mass_kg"], rel=1e-12)
    for key, value in ref.items():
        if key == "total_mass_kg" or value is None:
            assert key == "total_mass_kg" or heavy[key] is None
            continue
        assert heavy[key] == pytest.approx(value, rel=1e-12, abs=1e-14), key
    # and the whole normalised time series, not just the summary
    r0 = sweep.perch_case_result(spec.cases[0].params).reactions
    r8 = sweep.perch_case_result(spec.cases[2].params).reactions
    np.testing.assert_allclose(r8.force_over_weight, r0.force_over_weight, rtol=1e-12,
                               atol=1e-14)
    np.testing.assert_allclose(r8.torque_normalised, r0.torque_normalised, rtol=1e-12,
                               atol=1e-14)


def test_dove_geometric_scaling_follows_dimensional_analysis(tmp_path):
    """Lengths x s with the same joint angles in time: accelerations x s, so every
    F/mg - (0, 1) and the peak acceleration in g scale by s (same sample), L_max by s,
    mass by s^3; the paper: a bigger bird needs larger normalised reactions."""
    spec = _dove_scaling_spec(tmp_path)
    s = spec.cases[1].params["geometric_scale"]
    ref, big = (sweep.run_perch_case(spec.cases[i].params) for i in (0, 1))
    assert big["peak_vertical_force_t_over_T"] == ref["peak_vertical_force_t_over_T"]
    for key in ("peak_vertical_force_over_weight", "min_vertical_force_over_weight"):
        assert big[key] - 1 == pytest.approx(s * (ref[key] - 1), rel=1e-9), key
    assert big["peak_com_acceleration_g"] == pytest.approx(
        s * ref["peak_com_acceleration_g"], rel=1e-9)
    assert big["leg_length_max_m"] == pytest.approx(s * ref["leg_length_max_m"], rel=1e-12)
    assert big["total_mass_kg"] == pytest.approx(s**3 * ref["total_mass_kg"], rel=1e-12)
    assert big["peak_grip_torque_normalised"] > ref["peak_grip_torque_normalised"]


def test_perch_aerodynamics_add_the_aero_support_wrench():
    """Second route: support reactions + avianid.dynamics.aero's support wrench, by hand."""
    from avianid.dynamics import WingAeroParams, aero_support_wrench, support_reactions

    spec = sweep.spec_from_dict({"job": "perch", "base": {"kinematics": "synthetic"},
                                 "grid": {"aerodynamics": [False, True]}})
    dry, wet = (sweep.perch_case_result(c.params) for c in spec.cases)
    bird, traj = dry.bird, dry.trajectory
    r = support_reactions(bird, traj, toe_off_time_s=sweep.SYNTHETIC_TOE_OFF_S)
    dw = aero_support_wrench(bird, traj, WingAeroParams())
    assert np.max(np.abs(dw[:, 1])) > 0  # the flapping wings do make a force
    np.testing.assert_allclose(wet.reactions.force_world, r.force_world + dw[:, :2],
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(dry.reactions.force_world, r.force_world, rtol=1e-12)


def test_perch_aerodynamics_add_the_air_loads_to_the_joint_torques():
    """The perch sweep case with aerodynamics (run_perch(aero=...), as the CLI's perch job):
    the kinematic joint torques plus the air loads' (finite, not NaN)."""
    from avianid.dynamics import WingAeroParams, aero_generalised_forces
    from avianid.jobs import run_perch

    spec = sweep.spec_from_dict({"job": "perch", "base": {"kinematics": "synthetic"},
                                 "grid": {"aerodynamics": [False, True]}})
    dry, wet = (sweep.perch_case_result(c.params) for c in spec.cases)
    assert np.all(np.isfinite(wet.reactions.joint_torques))
    air = aero_generalised_forces(dry.bird, dry.trajectory, WingAeroParams())[:, 3:]
    assert np.max(np.abs(air)) > 1e-4
    np.testing.assert_allclose(wet.reactions.joint_torques, dry.reactions.joint_torques + air,
                               rtol=0, atol=1e-12)
    direct = run_perch(dry.bird, dry.trajectory, sweep.SYNTHETIC_TOE_OFF_S, aero=WingAeroParams())
    assert sweep.run_perch_case(spec.cases[1].params)["peak_vertical_force_over_weight"] == (
        direct.summary["peak_vertical_force_over_weight"])


def test_ground_case_matches_a_direct_simulation():
    """The ground job's summary is the simulator's for the same model, motion, contact
    and settings (built here by hand), with its timing removed and stutters counted."""
    from avianid.model import load_bird
    from avianid.simulate import SimulationSettings, simulate

    spec = sweep.spec_from_dict({"job": "ground", "base": {"kinematics": "synthetic",
                                                           "dt": 1e-4, "integrator": "rk4"},
                                 "grid": {"stiffness": ["hard"]}})
    out = sweep.run_ground_case(spec.cases[0].params)
    bird = load_bird("guinea_fowl", "ground", wings=False)
    res = simulate(bird.model, sweep.synthetic_motion("ground"), 8e4,
                   settings=SimulationSettings(integrator="rk4", dt_s=1e-4))
    s = res.summary
    assert s.took_off and out["took_off"] is True
    for key in ("take_off_time_s", "take_off_speed_m_s", "take_off_angle_deg",
                "peak_vertical_force_over_weight", "dynamics_evaluations"):
        assert out[key] == getattr(s, key), key
    assert out["stutter_count"] == len(s.stutter_times_s)
    assert "wall_time_s" not in out and "integrator" not in out
    i = int(np.flatnonzero(res.t <= s.take_off_time_s)[-1])
    assert out["foot_pitch_at_take_off_deg"] == pytest.approx(math.degrees(res.foot_pitch[i]))
    assert out["total_mass_kg"] == pytest.approx(load_species("guinea_fowl").mass_kg)


def test_ground_case_integrator_defaults_to_adaptive_in_a_sweep():
    """A case that leaves ``integrator`` unset runs the adaptive integrator (the sweep's
    default, whatever the single job would choose); a case that sets it keeps it."""
    from avianid.jobs.ground import GroundOptions
    from avianid.studies.sweep.spec import SWEEP_INTEGRATOR

    assert SWEEP_INTEGRATOR == "adaptive"
    spec = sweep.spec_from_dict({"job": "ground", "base": {"kinematics": "synthetic"},
                                 "case": [{}, {"actuation": "elastic", "joint_stiffness": 1e3},
                                          {"foot": "articulated"},
                                          {"foot": "articulated", "integrator": "rk4"},
                                          {"integrator": "rk4"}]})
    assert [c.params["integrator"] for c in spec.cases] == [
        "adaptive", "adaptive", "adaptive", "rk4", "rk4"]
    assert GroundOptions().resolved_integrator() == "rk4"  # the single job's default stays
    # the unset case's parameters (and so its id) are those of an explicit adaptive case
    explicit = sweep.spec_from_dict({"job": "ground", "base": {"kinematics": "synthetic",
                                                               "integrator": "adaptive"},
                                     "case": [{}]})
    assert explicit.cases[0].case_id == spec.cases[0].case_id
    assert "integrator" in spec.swept
    # and the case runs it: the adaptive integrator's evaluation count, not RK4's
    rec = sweep.run_case("ground", spec.cases[0].params)
    rk4 = sweep.run_case("ground", spec.cases[4].params)
    assert rec["status"] == rk4["status"] == "ok"
    assert rec["outputs"]["dynamics_evaluations"] < rk4["outputs"]["dynamics_evaluations"] / 2


def test_bench_sweep_reports_rates():
    res = sweep.bench_sweep(n_cases=3, workers=(0,), job="perch")
    (run,) = res["runs"]
    assert res["n_cases"] == 3 and run["workers"] == 0
    assert run["cases_per_s"] == pytest.approx(3 / run["wall_s"])
    assert run["cases_per_s_per_worker"] == run["cases_per_s"]  # in-process: one worker
    assert res["speedup"] == {0: 1.0}


def test_sweep_report_gives_cases_per_second_per_worker(tmp_path):
    spec = sweep.spec_from_dict({"job": "perch", "base": {"kinematics": "synthetic",
                                                          "n_samples": 201},
                                 "grid": {"cog_shift_m": [0.0, 0.001]}})
    rep = sweep.run_sweep(spec, tmp_path / "a", workers=0, progress=False)
    d = rep.to_dict()
    assert rep.workers == d["workers"] == 1
    assert d["cases_per_s_per_worker"] == pytest.approx(2 / rep.elapsed_s)
    again = sweep.run_sweep(spec, tmp_path / "a", workers=0, progress=False)
    assert again.ran == 0 and again.cases_per_s_per_worker is None  # nothing ran: no rate
    pool = sweep.run_sweep(spec, tmp_path / "b", workers=2, progress=False)
    assert pool.workers == 2
    assert pool.cases_per_s_per_worker == pytest.approx(2 / pool.elapsed_s / 2)


KINEMATICS_CSV = """# species: Geopelia cuneata
# convention: relative
# provenance: reconstructed
# source: made up for this test
# angle_unit: rad
# toe_off_time_s: 0.15
time_s,tmt,ankle,knee,hip
0.00,1.3,-2.0,2.0,-1.8
0.05,1.2,-1.7,1.8,-1.6
0.10,1.1,-1.3,1.4,-1.4
0.15,1.0,-1.0,1.1,-1.2
0.20,0.9,-0.7,0.9,-1.1
"""


def test_kinematics_file_route_and_wing_columns(tmp_path):
    from avianid.jobs import run_perch
    from avianid.kinematics import read_kinematics
    from avianid.model import load_bird

    write(tmp_path / "trial.csv", KINEMATICS_CSV)
    doc = {"job": "perch", "base": {"kinematics": "trial.csv"}, "grid": {"wings": [True]}}
    with pytest.raises(InputError) as info:  # no wing columns: caught before running
        sweep.spec_from_dict(doc, base_dir=tmp_path)
    assert info.value.field == "wings"
    doc["grid"] = {"wings": [False]}
    (case,) = sweep.spec_from_dict(doc, base_dir=tmp_path).cases
    out = sweep.run_perch_case(case.params)
    # by hand: the file's spline, 201 samples, the file's toe-off time
    motion = read_kinematics(tmp_path / "trial.csv").motion()
    traj = motion.sample(np.linspace(0.0, 0.2, 201))
    ref = run_perch(load_bird("diamond_dove", "ground", wings=False), traj, 0.15).summary
    assert out["toe_off_time_s"] == 0.15
    scalars = {k: v for k, v in ref.items() if not isinstance(v, dict)}
    assert set(ref) - set(scalars) == {"sign_changes"}  # nested: the single job's JSON only
    for key, value in scalars.items():
        assert out[key] == pytest.approx(value, rel=1e-12, nan_ok=True), key


def test_an_out_holding_another_jobs_sweep_or_foreign_files_is_refused(tmp_path, reference,
                                                                        perch_spec_path):
    """A sweep adds to its directory: another job's sweep there, or files that are no
    sweep's, would be mixed with its cases; the same job's sweep is taken (resumed)."""
    ground = sweep.load_spec(write(tmp_path / "g.toml", 'job = "ground"\n[grid]\ndt = [1e-5]\n'))
    with pytest.raises(InputError, match="'perch' sweep") as err:
        sweep.run_sweep(ground, reference, workers=0, progress=False)
    assert err.value.field == "out"
    foreign = tmp_path / "notes"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine\n", encoding="utf-8")
    with pytest.raises(InputError, match="holds no sweep"):
        sweep.run_sweep(ground, foreign, workers=0, progress=False)
    assert sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]  # nothing written
    again = sweep.run_sweep(sweep.load_spec(perch_spec_path), reference, workers=0, progress=False)
    assert again.ok and again.ran == 0 and again.skipped == N_PERCH


def test_allow_implausible_is_a_sweep_key_and_the_message_names_it(tmp_path):
    """A geometric scale that leaves the plausible bird ranges is refused with advice that
    a sweep can follow (its own allow_implausible key), and accepted with it."""
    from avianid.errors import MorphologyError
    from avianid.studies.sweep import memo

    with pytest.raises(MorphologyError, match="a sweep spec: allow_implausible = true"):
        memo.species_morphology("guinea_fowl", 0.01, 1.0)
    tiny = memo.species_morphology("guinea_fowl", 0.01, 1.0, allow_implausible=True)
    assert tiny.mass_kg == pytest.approx(load_species("guinea_fowl").mass_kg * 1e-6, rel=1e-12)
    spec = sweep.load_spec(write(tmp_path / "tiny.toml", 'job = "ground"\n[base]\nallow_implausible '
                                 '= true\n[grid]\ngeometric_scale = [1.0, 0.01]\n'))
    assert all(c.params["allow_implausible"] is True for c in spec.cases)
    # and the case's model is built with it: the guinea fowl at 1 % scale (1.4 mg)
    from avianid.studies.sweep import cases

    bird = cases._bird(spec.cases[1].params)
    assert bird.total_mass_kg == pytest.approx(tiny.mass_kg, rel=1e-9)
    with pytest.raises(MorphologyError):
        cases._bird({**spec.cases[1].params, "allow_implausible": False})


def test_a_parameter_added_later_leaves_older_case_ids_alone():
    """allow_implausible at its default (False) is not part of a case's identity, so a sweep
    written before the key existed resumes instead of running every case again."""
    from avianid.studies.sweep.spec import case_id, case_identity

    params = {"dt": 1e-5, "stiffness": "firm"}
    assert case_id("ground", {**params, "allow_implausible": False}) == case_id("ground", params)
    assert case_id("ground", {**params, "allow_implausible": True}) != case_id("ground", params)
    assert case_identity({**params, "allow_implausible": False}) == case_identity(params)
    # likewise the friction damper at the paper's value, and every such key at its default
    assert case_id("ground", {**params, "tangential_damping": 1000.0}) == case_id("ground", params)
    assert case_id("ground", {**params, "tangential_damping": 500.0}) != case_id("ground", params)
    from avianid.studies.sweep import PARAMETERS
    from avianid.studies.sweep.spec import IDENTITY_NEUTRAL

    assert {k: PARAMETERS[k].default for k in IDENTITY_NEUTRAL} == IDENTITY_NEUTRAL


def test_perch_wings_default_by_the_data_as_the_perch_command(tmp_path):
    """Without a wings key a perch case has wings exactly when its kinematics have wing
    motion: the bundled dove trial gets them (the same case id as wings = true, as before),
    a file without wing motion does not (it was refused, asking for wings = false)."""
    from avianid._paths import KINEMATICS_DIR

    dove = KINEMATICS_DIR / "diamond_dove_perch.csv"
    by_data = sweep.load_spec(write(tmp_path / "a.toml", 'job = "perch"\n[grid]\nn_samples = [50]\n'))
    explicit = sweep.load_spec(write(tmp_path / "b.toml",
                                     'job = "perch"\n[base]\nwings = true\n[grid]\nn_samples = [50]\n'))
    assert by_data.cases[0].params["wings"] is True
    assert by_data.cases[0].case_id == explicit.cases[0].case_id
    wingless = tmp_path / "wingless.csv"
    wingless.write_text("".join(line for line in dove.read_text(encoding="utf-8").splitlines(True)
                                if "x_wing" not in line), encoding="utf-8")
    spec = sweep.load_spec(write(tmp_path / "c.toml", f'job = "perch"\n[base]\nkinematics = '
                                 f'"{wingless}"\n[grid]\nn_samples = [50]\n'))
    assert spec.cases[0].params["wings"] is False
