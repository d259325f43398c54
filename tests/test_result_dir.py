"""A result directory written by the job layer loads back: the same info, the same columns
(as written, 9 significant digits), the same model and the replay of the run."""

from __future__ import annotations

import json
from dataclasses import fields

import numpy as np
import pytest

from avianid.errors import InputError
from avianid.jobs import (
    GroundOptions,
    LoadedResult,
    PerchOptions,
    ground_job,
    load_result,
    perch_job,
    write_result,
)
from avianid.jobs.files import COMPLETE_MARKER, CSV_SIGNIFICANT_DIGITS, dumps
from avianid.jobs.replay import ReplayData, replay_columns, replay_from_columns
from avianid.jobs.result_dir import job_columns, job_replay

CSV_REL = 1e-11
"""timeseries.csv holds 12 significant digits: the loaded replay is the run's to 5e-12."""


@pytest.fixture(scope="module")
def jobs():
    perch = perch_job(PerchOptions())
    ground = ground_job(GroundOptions(t_end_s=0.12))
    return {"perch": perch, "ground": ground}


@pytest.fixture(scope="module")
def written(jobs, tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    out = {}
    for name, job in jobs.items():
        calls: list = []
        write_result(root / name, job,
                     figures=lambda n, stage, calls=calls, **kw: calls.append((n, stage, kw)))
        out[name] = (root / name, calls)
    return out


def _as_written(col) -> np.ndarray:
    """What the CSV holds of ``col``: each value printed with CSV_SIGNIFICANT_DIGITS digits."""
    return np.array([float(f"{x:.{CSV_SIGNIFICANT_DIGITS}g}")
                     for x in np.asarray(col, dtype=float).ravel()])


@pytest.mark.parametrize("name", ["perch", "ground"])
def test_loaded_info_and_columns_are_what_was_written(jobs, written, name):
    job = jobs[name]
    loaded = load_result(written[name][0])
    assert isinstance(loaded, LoadedResult) and loaded.job == name
    assert loaded.info == json.loads(dumps(job.info))
    assert json.loads((written[name][0] / "run.json").read_text()) == loaded.info
    cols = dict(job_columns(job))
    cols.update(replay_columns(job_replay(job)))
    assert list(loaded.columns) == list(cols)
    for k, v in cols.items():
        np.testing.assert_array_equal(loaded.columns[k], _as_written(v), err_msg=k)


@pytest.mark.parametrize("name", ["perch", "ground"])
def test_loaded_model_and_replay_are_the_runs(jobs, written, name):
    job = jobs[name]
    loaded = load_result(written[name][0])
    bird = job.result.bird
    assert loaded.bird.joint_names == bird.joint_names
    assert loaded.bird.model.nq == bird.model.nq
    assert loaded.bird.total_mass_kg == pytest.approx(bird.total_mass_kg, rel=1e-15)
    run = job_replay(job)
    got = loaded.replay
    assert isinstance(got, ReplayData) and got.label == run.label
    assert got.ground_y_m == run.ground_y_m
    for f in fields(ReplayData):
        a, b = getattr(got, f.name), getattr(run, f.name)
        if isinstance(b, np.ndarray):
            scale = np.nanmax(np.abs(b)) if np.isfinite(b).any() else 1.0
            np.testing.assert_allclose(a, b, rtol=CSV_REL, atol=CSV_REL * scale, err_msg=f.name)
    # exactly the replay rebuilt from the written columns
    cols = {k: _as_written(v) for k, v in replay_columns(run).items()}
    exact = replay_from_columns(loaded.bird, cols, ground_y_m=run.ground_y_m)
    for f in fields(ReplayData):
        if isinstance(getattr(run, f.name), np.ndarray):
            np.testing.assert_array_equal(getattr(got, f.name), getattr(exact, f.name))


def test_figures_are_written_through_the_callers_function(written, jobs):
    perch_calls, ground_calls = written["perch"][1], written["ground"][1]
    assert [c[0] for c in perch_calls] == ["perch"]
    assert set(perch_calls[0][2]) == {"result", "without_wings"}
    assert [c[0] for c in ground_calls] == ["ground"]
    assert ground_calls[0][2]["results"]["firm"] is jobs["ground"].result.simulation


def test_a_failing_figure_writes_nothing(jobs, tmp_path):
    def broken(name, stage, **kw):
        (stage / "half.png").write_text("x")
        raise RuntimeError("figure failed")

    with pytest.raises(RuntimeError):
        write_result(tmp_path / "never", jobs["perch"], figures=broken)
    assert not (tmp_path / "never").exists()
    assert not list(tmp_path.glob(".never*"))


def _marked(written, tmp_path):
    """``tmp_path`` passes the completion-marker check (its files are the test's)."""
    (tmp_path / COMPLETE_MARKER).write_bytes((written["perch"][0] / COMPLETE_MARKER).read_bytes())


def test_missing_files_are_named(written, tmp_path):
    _marked(written, tmp_path)
    with pytest.raises(InputError, match="run.json.*not an avianid result directory"):
        load_result(tmp_path)
    (tmp_path / "run.json").write_text((written["perch"][0] / "run.json").read_text())
    with pytest.raises(InputError, match="timeseries.csv.*not an avianid result directory"):
        load_result(tmp_path)


@pytest.mark.parametrize("text, words", [
    ("{not json", ("run.json", "unreadable")),
    ("[1, 2]", ("run.json", "JSON object")),
    ('{"job": "perch", "species": "diamond_dove"}', ("run.json", "model_options")),
    ('{"job": "hop", "species": "diamond_dove", "model_options": {}}', ("run.json", "'job'")),
    ('{"job": "perch", "species": "diamond_dove", "model_options": {"legs": 3}}',
     ("run.json", "legs")),
])
def test_invalid_run_json_is_named(written, tmp_path, text, words):
    _marked(written, tmp_path)
    (tmp_path / "timeseries.csv").write_text((written["perch"][0] / "timeseries.csv").read_text())
    (tmp_path / "run.json").write_text(text)
    with pytest.raises(InputError) as err:
        load_result(tmp_path)
    for w in words:
        assert w in str(err.value)


def test_invalid_timeseries_is_named(written, tmp_path):
    _marked(written, tmp_path)
    (tmp_path / "run.json").write_text((written["perch"][0] / "run.json").read_text())
    (tmp_path / "timeseries.csv").write_text("t_s,fx_n\n0,abc\n")
    with pytest.raises(InputError, match="timeseries.csv.*not a numeric table"):
        load_result(tmp_path)
    (tmp_path / "timeseries.csv").write_text("t_s,fx_n\n0,1\n")
    with pytest.raises(InputError, match="timeseries.csv, 'q_root_x': missing column"):
        load_result(tmp_path)


@pytest.mark.parametrize("name", ["perch", "ground"])
def test_the_result_embeds_its_morphology_and_rebuilds_it_exactly(jobs, written, name):
    """run.json carries every Morphology field; the model rebuilt from it has the run's
    masses, inertias and joint placements bit for bit (floats round-trip through JSON)."""
    from avianid.model.morphology import Morphology

    job, loaded = jobs[name], load_result(written[name][0])
    morph = job.result.bird.morphology
    embedded = loaded.info["morphology"]
    assert {f.name for f in fields(Morphology)} <= set(embedded)
    assert embedded["toml_values"]["mass.total"] == morph.mass_kg
    assert embedded["toml_units"]["mass.total"] == "kg"
    assert Morphology.from_dict(embedded) == morph
    ran, rebuilt = job.result.bird.model, loaded.bird.model
    for a, b in zip(ran.inertias, rebuilt.inertias, strict=True):
        assert a.mass == b.mass
        np.testing.assert_array_equal(a.inertia, b.inertia)
    for a, b in zip(ran.jointPlacements, rebuilt.jointPlacements, strict=True):
        np.testing.assert_array_equal(a.homogeneous, b.homogeneous)
    assert loaded.info["wings"] == job.info["model_options"]["wings"]
    assert isinstance(loaded.info["wings_reason"], str) and loaded.info["wings_reason"]


def test_a_result_written_before_results_embedded_the_morphology_still_loads(written,
                                                                              tmp_path):
    """Older run.json files name the species only: the bundled species is loaded by name."""
    import shutil

    d = tmp_path / "old"
    shutil.copytree(written["perch"][0], d)
    info = json.loads((d / "run.json").read_text())
    del info["morphology"], info["wings_reason"]
    (d / "run.json").write_text(json.dumps(info))
    loaded = load_result(d)
    assert loaded.bird.morphology.name == "diamond_dove"
    assert loaded.bird.total_mass_kg == pytest.approx(0.052, rel=1e-12)


def test_a_bad_embedded_morphology_names_run_json(written, tmp_path):
    import shutil

    d = tmp_path / "bad"
    shutil.copytree(written["perch"][0], d)
    info = json.loads((d / "run.json").read_text())
    info["morphology"]["mass_kg"] = -1.0
    (d / "run.json").write_text(json.dumps(info))
    with pytest.raises(InputError, match="run.json: morphology"):
        load_result(d)
