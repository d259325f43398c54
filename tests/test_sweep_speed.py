"""What makes sweep cases fast, checked against what it replaces.

The remembered motion check (:mod:`avianid.jobs.checked_motions`) keys on the leg geometry
and the motion's content: a CoG shift keeps the key, a scaled leg or another foot does
not, and a motion changed in place is checked again.  The per-process species and trial
memo (:mod:`avianid.studies.sweep.memo`) hands out copies and reads an edited file anew.
A case gives the same record, bit for bit, with the memos empty or full, and a pool
worker imports neither the spec reader, the tables, the CLI nor the other jobs.
"""

import importlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from avianid.errors import InputError
from avianid.jobs import checked_motions
from avianid.jobs.inputs import check_motion
from avianid.model import load_species
from avianid.studies import sweep
from avianid.studies.sweep import cases, memo


def _params(**changes) -> dict:
    base = sweep.spec_from_dict({"job": "ground", "base": changes, "case": [{}]})
    return dict(base.cases[0].params)


def _bird(**changes):
    return cases._bird(_params(**changes))


def _trial_motion(bird):
    from avianid.jobs.inputs import job_trial

    return job_trial("ground", None, bird, wings=False, cutoff_hz=None).motion


def _n(motion) -> int:
    return int((motion.t_end - motion.t_start) / 1e-5) + 1


@pytest.fixture(autouse=True)
def _empty_memos():
    checked_motions.clear_memory()
    memo.clear_memory()
    yield
    checked_motions.clear_memory()
    memo.clear_memory()


def test_geometry_key_ignores_inertias_but_not_the_legs():
    aft, fore = _bird(cog_shift_m=-0.007), _bird(cog_shift_m=0.007)
    # a different model (the body's CoG moved) with the same kinematics
    assert not np.allclose([i.lever for i in aft.model.inertias],
                           [i.lever for i in fore.model.inertias])
    assert checked_motions.geometry_key(aft) == checked_motions.geometry_key(fore)
    assert checked_motions.geometry_key(_bird(massive_legs=True)) == (
        checked_motions.geometry_key(aft))
    keys = {checked_motions.geometry_key(b) for b in (
        aft, _bird(geometric_scale=1.2), _bird(foot="articulated"))}
    assert None not in keys and len(keys) == 3


def test_content_key_follows_the_coefficients():
    bird = _bird()
    motion = _trial_motion(bird)
    again = _trial_motion(bird)
    assert motion is not again and motion.content_key() == again.content_key()
    again._blocks[0].g[0, 0, -1, 0] += 1e-12  # the first knot's angle, one bit-ish off
    assert motion.content_key() != again.content_key()
    assert sweep.synthetic_motion("ground").content_key() is None  # analytic: not keyed


def _overshooting(motion, joint: int = 0, by_rad: float = 3.0):
    """``motion`` with one joint's angle raised by ``by_rad`` everywhere, in place."""
    motion._blocks[0].g[:, 0, -1, joint] += by_rad
    return motion


def test_a_remembered_pass_does_not_hide_a_failing_motion():
    bird = _bird()
    motion = _trial_motion(bird)
    n = _n(motion)
    checked_motions.check_motion_once(bird, motion, n, "trial")
    assert len(checked_motions._passed) == 1
    checked_motions.check_motion_once(bird, _trial_motion(bird), n, "trial")  # a hit
    assert len(checked_motions._passed) == 1
    _overshooting(motion)  # the same object, changed in place: checked again, refused
    with pytest.raises(InputError) as remembered:
        checked_motions.check_motion_once(bird, motion, n, "trial")
    with pytest.raises(InputError) as direct:
        check_motion(bird, motion.sample(np.linspace(motion.t_start, motion.t_end, n)), "trial")
    assert str(remembered.value) == str(direct.value)
    assert len(checked_motions._passed) == 1  # failures are not kept


def test_a_remembered_geometry_pass_still_checks_the_com():
    """The geometry key leaves out the inertias, but the CoM's height depends on them: a
    CoG moved into the ground on a remembered geometry is still refused."""
    import dataclasses

    from avianid.model.bird import load_bird

    bird = _bird()
    motion = _trial_motion(bird)
    n = _n(motion)
    checked_motions.check_motion_once(bird, motion, n, "trial")
    morph = bird.morphology
    sunk = load_bird(dataclasses.replace(morph, cog_from_hip_m=(morph.cog_from_hip_m[0], -0.3)),
                     "ground", wings=False)
    assert checked_motions.geometry_key(sunk) == checked_motions.geometry_key(bird)
    with pytest.raises(InputError, match="centre of mass goes"):
        checked_motions.check_motion_once(sunk, motion, n, "trial")


def test_a_pass_on_one_geometry_is_not_taken_for_another():
    bird = _bird()
    motion = _trial_motion(bird)
    checked_motions.check_motion_once(bird, motion, _n(motion), "trial")
    checked_motions.check_motion_once(_bird(geometric_scale=1.2), motion, _n(motion), "trial")
    checked_motions.check_motion_once(bird, motion, _n(motion) - 1, "trial")
    assert len(checked_motions._passed) == 3


def test_species_memo_hands_out_copies_and_rereads_an_edited_file(tmp_path):
    from avianid._paths import SPECIES_DIR

    first = memo.species_morphology("guinea_fowl", 1.0, 1.0)
    first.sources.clear()
    first.leg_mass_fractions["femur"] = 99.0
    second = memo.species_morphology("guinea_fowl", 1.0, 1.0)
    assert second is not first and second.sources and second.leg_mass_fractions != (
        first.leg_mass_fractions)
    assert second == load_species("guinea_fowl")
    scaled = memo.species_morphology("guinea_fowl", 1.5, 1.0)
    assert scaled.femur_m == pytest.approx(1.5 * second.femur_m)
    path = tmp_path / "fowl.toml"
    text = (SPECIES_DIR / "guinea_fowl.toml").read_text(encoding="utf-8")
    path.write_text(text, encoding="utf-8")
    a = memo.species_morphology(str(path), 1.0, 1.0)
    old = next(line for line in text.splitlines() if line.startswith("total"))
    heavier = old.replace("value = 1.42", "value = 1.5")
    assert heavier != old, "the test edits the total mass"
    path.write_text(text.replace(old, heavier), encoding="utf-8")
    b = memo.species_morphology(str(path), 1.0, 1.0)
    assert (a.mass_kg, b.mass_kg) == (pytest.approx(1.42), pytest.approx(1.5))


def test_trial_memo_hands_out_copies_and_rereads_an_edited_file(tmp_path):
    from avianid._paths import KINEMATICS_DIR

    bird = _bird()
    source = KINEMATICS_DIR / "guinea_fowl_ground.csv"
    path = tmp_path / "trial.csv"
    path.write_bytes(source.read_bytes())
    m1, toe_off = memo.trial_motion("ground", path, bird, wings=False, cutoff_hz=None)
    _overshooting(m1, by_rad=0.1)  # the caller's copy only
    m2, _ = memo.trial_motion("ground", path, bird, wings=False, cutoff_hz=None)
    fresh = _trial_motion(bird)
    t = np.linspace(fresh.t_start, fresh.t_end, 301)
    for got, want in zip(m2.evaluate(t), fresh.evaluate(t), strict=True):
        np.testing.assert_array_equal(got, want)
    assert toe_off == pytest.approx(0.09)
    path.write_text(source.read_text(encoding="utf-8").replace(
        "# toe_off_time_s: 0.09", "# toe_off_time_s: 0.08"), encoding="utf-8")
    _, edited = memo.trial_motion("ground", path, bird, wings=False, cutoff_hz=None)
    assert edited == pytest.approx(0.08)


def _outputs(params) -> dict:
    rec = sweep.run_case("ground", params)
    assert rec["status"] == "ok", rec["error"]
    return rec["outputs"]


def test_a_case_gives_the_same_record_with_the_memos_empty_or_full():
    """Bit for bit: the memos only skip work, never change it; a changed parameter still
    changes the result."""
    params = _params(cog_shift_m=0.003)
    cold = _outputs(params)
    _outputs(_params(cog_shift_m=-0.003))  # fills the memos with a neighbour's model
    warm = _outputs(params)
    assert json.dumps(cold, sort_keys=True) == json.dumps(warm, sort_keys=True)
    other = _outputs(_params(cog_shift_m=-0.003))
    assert other["take_off_angle_deg"] != cold["take_off_angle_deg"]


def test_ground_windows_are_computed_on_first_use():
    from avianid.jobs.ground import GroundOptions, ground_job, simulation_windows

    job = ground_job(GroundOptions(integrator="adaptive"))
    assert "windows" not in vars(job.result)
    w = job.result.windows
    assert job.result.windows is w
    np.testing.assert_array_equal(w.margin_rad, simulation_windows(job.result.simulation).margin_rad)


@pytest.mark.parametrize("package", ["avianid.jobs", "avianid.kinematics", "avianid.model",
                                     "avianid.studies.sweep"])
def test_every_lazy_name_resolves_to_its_module_object(package):
    pkg = importlib.import_module(package)
    assert set(pkg.__all__) <= set(dir(pkg))
    for name in pkg.__all__:
        module = importlib.import_module(pkg._EXPORTS[name], package)
        assert getattr(pkg, name) is getattr(module, name), name
    with pytest.raises(AttributeError):
        pkg.no_such_name  # noqa: B018


def test_a_pool_worker_imports_only_what_its_case_runs():
    """What a spawned worker imports (the initializer's module, then the case function),
    then one case: no spec reader, tables, CLI, runner, perch job or result files."""
    code = ("import sys, json\n"
            "from avianid.studies.sweep.worker import exit_with_parent\n"
            "from avianid.studies.sweep.cases import run_case\n"
            f"rec = run_case('ground', {_params()!r})\n"
            "assert rec['status'] == 'ok', rec['error']\n"
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith('avianid'))))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    loaded = set(json.loads(r.stdout.strip().splitlines()[-1]))
    assert "avianid.jobs.ground" in loaded and "avianid.simulate.api" in loaded
    unwanted = {f"avianid.studies.sweep.{m}" for m in ("spec", "files", "cli", "runner",
                                                        "throughput")}
    unwanted |= {f"avianid.jobs.{m}" for m in ("perch", "result_dir", "run", "replay",
                                               "force_plate", "files", "tables")}
    unwanted |= {f"avianid.kinematics.{m}" for m in ("landmarks", "landmark_files", "mot",
                                                     "force_plate_file")}
    assert loaded & unwanted == set()


def test_the_pool_forks_only_while_no_other_thread_runs(monkeypatch):
    import threading

    from avianid.studies.pool_start import pool_start_method

    monkeypatch.delenv("AVIANID_POOL_START", raising=False)
    linux = sys.platform.startswith("linux")
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    assert pool_start_method() == ("fork" if linux else "spawn")
    monkeypatch.undo()
    monkeypatch.delenv("AVIANID_POOL_START", raising=False)
    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)
    other.start()
    try:
        assert pool_start_method() == "spawn"  # a kernel's or a client's thread: no fork
    finally:
        stop.set()
        other.join()
    monkeypatch.setenv("AVIANID_POOL_START", "spawn")
    assert pool_start_method() == "spawn"


def test_a_bad_start_override_fails_before_any_file(tmp_path, monkeypatch):
    monkeypatch.setenv("AVIANID_POOL_START", "threads")
    out = tmp_path / "out"
    with pytest.raises(InputError, match="AVIANID_POOL_START") as err:
        sweep.run_sweep(sweep.bench_spec(2), out, workers=1, progress=False)
    assert "spawn" in str(err.value)
    assert not out.exists()


def test_forked_and_spawned_workers_give_the_same_records(tmp_path, monkeypatch):
    """The same cases on a forked and on a spawned one-worker pool: identical records
    (all but the timing, host and pid fields), and the pool took the start asked for."""
    spec = sweep.bench_spec(2)
    recs = {}
    for method in ("fork", "spawn"):
        if method == "fork" and not sys.platform.startswith("linux"):
            continue
        monkeypatch.setenv("AVIANID_POOL_START", method)
        out = tmp_path / method
        rep = sweep.run_sweep(spec, out, workers=1, progress=False)
        assert rep.ok and rep.ran == 2, rep.problems
        recs[method] = [sweep.read_case(out, c.case_id) for c in spec.cases]
        assert all(r["pid"] != os.getpid() for r in recs[method])  # not run in this process
    if len(recs) == 2:
        for a, b in zip(recs["fork"], recs["spawn"], strict=True):
            assert {k: v for k, v in a.items() if k not in ("elapsed_s", "pid")} == \
                   {k: v for k, v in b.items() if k not in ("elapsed_s", "pid")}
