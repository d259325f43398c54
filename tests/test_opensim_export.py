"""OpenSim export: the .osim model against the Pinocchio model, and OpenSim's inverse dynamics
against avianid's perch reactions (skipped only when opensim cannot be imported; CI has it).

(a) ``InverseDynamicsSolver`` on the exported model and coordinates, with speeds and
    accelerations exact from avianid's motion: the perch reactions to 1e-9 of m g.
(b) ``InverseDynamicsTool`` from the exported setup alone (it differentiates the sampled
    coordinates): to 1e-3 of m g away from the first and last 10 ms, on the wingless
    dove (the wing model's accelerations step, which no sampled file carries).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from avianid.jobs.export_opensim import export_opensim
from avianid.jobs.inputs import ModelOptions, job_bird, job_trial
from avianid.jobs.perch import PerchOptions, perch_job
from avianid.jobs.result_dir import write_result
from avianid.kinematics.mot import read_mot
from avianid.model.osim import NEGLIGIBLE_MASS_KG, ROOT_COORDINATES, negligible_mass_links

from .conftest import run_cli

osim = pytest.importorskip("opensim")
osim.Logger.removeFileSink()  # no opensim.log in the working directory
osim.Logger.setLevelString("warn")

G = 9.81
TOL_SOLVER = 1e-9  # of m g (forces) and m g L_max (moments)
TOL_TOOL = 1e-3
EDGE_S = 0.01


def _perch_export(tmp_path, wings: bool, step_s: float):
    job = perch_job(PerchOptions(model=ModelOptions(wings=wings), compare_without_wings=False))
    write_result(tmp_path / "result", job)
    info = export_opensim(tmp_path / "osim", result_dir=tmp_path / "result", step_s=step_s)
    return job, info, tmp_path / "osim"


@pytest.fixture(scope="module")
def perch_with_wings(tmp_path_factory):
    return _perch_export(tmp_path_factory.mktemp("perch_wings"), True, 1e-3)


@pytest.fixture(scope="module")
def perch_without_wings(tmp_path_factory):
    return _perch_export(tmp_path_factory.mktemp("perch_nowings"), False, 1e-4)


def _u_index(model, state) -> dict[str, int]:
    """Each coordinate's index in the state's U (mobility order, not coordinate order)."""
    cs = model.getCoordinateSet()
    out = {}
    for i in range(cs.getSize()):
        for k in range(cs.getSize()):
            cs.get(k).setSpeedValue(state, 0.0)
        cs.get(i).setSpeedValue(state, 1.0)
        u = np.array([state.getU().get(k) for k in range(state.getNU())])
        assert np.count_nonzero(u) == 1
        out[cs.get(i).getName()] = int(np.argmax(u))
    return out


def test_solver_reproduces_the_perch_reactions(perch_with_wings):
    job, info, d = perch_with_wings
    r = job.result.reactions
    bird = job.result.bird
    assert info["coordinates_source"].startswith("kinematics file re-evaluated")
    mot = read_mot(d / info["files"]["coordinates"])
    assert mot.labels == tuple(info["coordinates"]) == ROOT_COORDINATES + bird.joint_names
    assert len(mot.labels) == 3 + 4 + 12  # root, leg, both wings
    np.testing.assert_allclose(mot.t, r.t, rtol=0, atol=1e-12)
    q_mot = mot.si_values()
    motion = job_trial("perch", None, bird, wings=True, cutoff_hz=None).motion
    q, v, a = motion.evaluate(mot.t)
    cols = bird.columns_of(motion.joint_names)
    np.testing.assert_allclose(q_mot[:, 3:], q[:, cols], rtol=0, atol=1e-12)
    assert np.all(q_mot[:, :3] == 0.0)

    model = osim.Model(str(d / info["files"]["model"]))
    state = model.initSystem()
    cs = model.getCoordinateSet()
    uidx = _u_index(model, state)
    solver = osim.InverseDynamicsSolver(model)
    weight = r.weight_n
    moment_scale = weight * r.leg_length_max_m
    worst = {"force": 0.0, "moment": 0.0, "torque": 0.0}
    for i in range(mot.t.size):
        udot = osim.Vector(state.getNU(), 0.0)
        for k, name in enumerate(mot.labels):
            c = cs.get(name)
            c.setValue(state, q_mot[i, k], False)
            c.setSpeedValue(state, 0.0 if k < 3 else v[i, cols[k - 3]])
            if k >= 3:
                udot.set(uidx[name], a[i, cols[k - 3]])
        model.realizeVelocity(state)
        tau = solver.solve(state, udot)
        gen = {n: tau.get(uidx[n]) for n in mot.labels}
        f = np.array([gen["root_x"], gen["root_y"]])
        worst["force"] = max(worst["force"], np.max(np.abs(f - r.force_world[i])) / weight)
        worst["moment"] = max(worst["moment"], abs(gen["root_pitch"] - r.moment_contact[i]) / moment_scale)
        jt = np.array([gen[n] for n in bird.joint_names])
        worst["torque"] = max(worst["torque"], np.max(np.abs(jt - r.joint_torques[i])) / moment_scale)
    assert max(worst.values()) < TOL_SOLVER, worst
    # the reactions are not trivially small: the comparison has something to compare
    assert np.max(np.abs(r.force_world[:, 1])) > 1.5 * weight


def _tool_output(info, d):
    tool = osim.InverseDynamicsTool(str(d / info["files"]["inverse_dynamics_setup"]))
    assert tool.run()
    table = osim.TimeSeriesTable(str(d / info["inverse_dynamics_output"]))
    t = np.array(table.getIndependentColumn())
    return t, {lab: table.getDependentColumn(lab).to_numpy() for lab in table.getColumnLabels()}


def test_tool_from_the_exported_setup_reproduces_the_perch_reactions(perch_without_wings):
    from avianid.dynamics.inverse import support_reactions

    job, info, d = perch_without_wings
    bird = job.result.bird
    t, out = _tool_output(info, d)
    assert t.size == info["rows"] and abs(t[1] - t[0] - 1e-4) < 1e-12
    motion = job_trial("perch", None, bird, wings=False, cutoff_hz=None).motion
    ref = support_reactions(bird, motion.sample(t))
    # the same reactions as the job's, where their samples coincide (every 10th)
    np.testing.assert_allclose(ref.force_world[::10], job.result.reactions.force_world,
                               rtol=0, atol=1e-9 * ref.weight_n)
    inner = (t >= t[0] + EDGE_S) & (t <= t[-1] - EDGE_S)
    w = ref.weight_n
    err_f = np.abs(np.column_stack([out["root_x_force"], out["root_y_force"]]) - ref.force_world) / w
    err_m = np.abs(out["root_pitch_moment"] - ref.moment_contact) / (w * ref.leg_length_max_m)
    assert err_f[inner].max() < TOL_TOOL, err_f[inner].max()
    assert err_m[inner].max() < TOL_TOOL, err_m[inner].max()


@pytest.mark.parametrize("species, options", [
    ("diamond_dove", ModelOptions()),
    ("guinea_fowl", ModelOptions(wings=False)),
    ("guinea_fowl", ModelOptions(massive_legs=True)),
    ("diamond_dove", ModelOptions(foot="articulated")),
])
def test_osim_masses_and_kinematics_equal_the_pinocchio_model(tmp_path, species, options):
    bird = job_bird(species, options)
    info = export_opensim(tmp_path / "m", species=species, model=options)
    assert set(info["files"]) == {"model"}
    model = osim.Model(str(tmp_path / "m" / info["files"]["model"]))
    state = model.initSystem()
    light = negligible_mass_links(bird.morphology, bird.variant)
    assert info["negligible_mass_links"] == list(light)
    total = model.getTotalMass(state)
    assert abs(total - bird.total_mass_kg - len(light) * NEGLIGIBLE_MASS_KG) < 1e-15 * max(1.0, total)
    assert abs(total - bird.total_mass_kg) < 1e-11 * bird.total_mass_kg

    # body by body: mass, and pose at a random configuration (origins and joint axes)
    rng = np.random.default_rng(7)
    lo, hi = bird.model.lowerPositionLimit.copy(), bird.model.upperPositionLimit.copy()
    lo[:3], hi[:3] = (-0.1, -0.1, -0.5), (0.1, 0.1, 0.5)
    q = rng.uniform(lo, hi)
    cs = model.getCoordinateSet()
    for k, name in enumerate(("root_x", "root_y", "root_pitch") + bird.joint_names):
        cs.get(name).setValue(state, float(q[k]), False)
    model.realizePosition(state)
    pm, pd = bird.model, bird.model.createData()
    pin.forwardKinematics(pm, pd, q)
    bodies = model.getBodySet()
    assert bodies.getSize() == pm.njoints - 1
    for jid in range(1, pm.njoints):
        name = next(f.name for f in pm.frames if f.parentJoint == jid and f.type == pin.FrameType.BODY)
        body = bodies.get(name)
        expected = pm.inertias[jid].mass or NEGLIGIBLE_MASS_KG
        assert abs(body.getMass() - expected) <= 1e-15, name
        p = body.getPositionInGround(state).to_numpy()
        R = np.array([[body.getTransformInGround(state).R().get(i, j) for j in range(3)]
                      for i in range(3)])
        np.testing.assert_allclose(p, pd.oMi[jid].translation, rtol=0, atol=1e-12)
        np.testing.assert_allclose(R, pd.oMi[jid].rotation, rtol=0, atol=1e-12)


def test_ground_export_carries_the_toe_forces(tmp_path):
    from avianid.jobs.ground import GroundOptions, ground_job

    job = ground_job(GroundOptions())
    write_result(tmp_path / "result", job)
    info = export_opensim(tmp_path / "osim", result_dir=tmp_path / "result", step_s=1e-4)
    d = tmp_path / "osim"
    assert {"external_loads", "external_loads_data"} <= set(info["files"])
    s = job.result.simulation
    loads = read_mot(d / info["files"]["external_loads_data"], in_degrees=False)
    fy = sum(loads.column(f"{c}_force_vy") for c in s.contact_names)
    np.testing.assert_allclose(fy, np.interp(loads.t, s.t, s.grf[:, 1]), rtol=0,
                               atol=1e-6 * s.total_mass_kg * G)
    t, out = _tool_output(info, d)
    w = s.total_mass_kg * G
    # with the toe forces applied, the root needs (almost) no force: the simulated bird is
    # free.  Not zero: the tool differentiates a sampled simulation with contact events.
    # A toe force missing or of the wrong sign would leave about one body weight.
    residual = np.hypot(out["root_x_force"], out["root_y_force"]) / w
    grf = np.hypot(np.interp(t, s.t, s.grf[:, 0]), np.interp(t, s.t, s.grf[:, 1])) / w
    loaded = grf > 0.5
    assert loaded.sum() > 100
    assert np.median(residual[loaded]) < 0.05, np.median(residual[loaded])
    # the exported loads read back as a force-plate record (OpenSim's column naming): with
    # no offset they equal the run's ground force (measured: 5e-9 m g RMS; the record is
    # resampled at 1e-4 s and read back at the run's own times)
    from avianid.jobs.force_plate import compare_force_plate, ground_loads
    from avianid.kinematics.force_plate_file import read_force_plate

    plate = compare_force_plate(read_force_plate(d / info["files"]["external_loads_data"]),
                                ground_loads(s), offset_s=0.0).info
    assert plate["rms_error_fx_over_weight"] < 1e-6, plate
    assert plate["rms_error_fy_over_weight"] < 1e-6, plate
    assert plate["peak_fy_measured_over_weight"] == pytest.approx(
        plate["peak_fy_predicted_over_weight"], rel=1e-6)


def test_cli_export_opensim(tmp_path, capsys):
    from avianid.cli import main

    r = run_cli("export-opensim", "--species", "diamond_dove", "--out", str(tmp_path / "m"), "--json")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "m").iterdir() if not p.name.startswith(".")) == [
        "diamond_dove.osim"]
    for argv in (["--out", str(tmp_path / "x")],
                 [str(tmp_path), "--species", "diamond_dove", "--out", str(tmp_path / "x")]):
        assert main(["export-opensim", *argv]) == 2
        assert "one of the two" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_result_whose_kinematics_file_is_gone_is_exported_from_its_table(tmp_path):
    import shutil

    from avianid._paths import KINEMATICS_DIR

    trial = tmp_path / "dove.csv"
    shutil.copy(KINEMATICS_DIR / "diamond_dove_perch.csv", trial)
    job = perch_job(PerchOptions(kinematics=trial, model=ModelOptions(wings=False),
                                 compare_without_wings=False))
    write_result(tmp_path / "result", job)
    motion = job_trial("perch", trial, job.result.bird, wings=False, cutoff_hz=None).motion
    trial.unlink()
    info = export_opensim(tmp_path / "osim", result_dir=tmp_path / "result", step_s=5e-4)
    assert info["coordinates_source"].startswith("timeseries.csv coordinates")
    mot = read_mot(tmp_path / "osim" / info["files"]["coordinates"])
    assert info["rows"] == mot.t.size == 2 * job.result.trajectory.t.size - 1
    # on the result's own samples the interpolation returns the stored (12-digit) values
    traj = job.result.trajectory
    cols = [traj.joint_names.index(n) for n in mot.labels[3:]]
    np.testing.assert_allclose(mot.si_values()[::2, 3:], traj.q[:, cols], rtol=0, atol=1e-8)
    # between them the cubic spline through the 1 kHz samples stays close to the motion
    # (measured 1.2e-6 rad, at the knots of the trial, where its jerk steps)
    q = motion.evaluate(mot.t)[0][:, [motion.joint_names.index(n) for n in mot.labels[3:]]]
    err = np.abs(mot.si_values()[:, 3:] - q)
    assert err.max() < 1e-5, err.max()


def test_export_of_a_directory_that_is_not_a_result_is_refused(tmp_path):
    from avianid.errors import InputError

    (tmp_path / "notes").mkdir()
    with pytest.raises(InputError, match="not a complete avianid result"):
        export_opensim(tmp_path / "osim", result_dir=tmp_path / "notes")
    with pytest.raises(InputError, match="--step"):
        export_opensim(tmp_path / "osim", species="diamond_dove", step_s=1.0)
    assert not (tmp_path / "osim").exists()


def test_export_into_the_result_itself_is_refused(perch_with_wings):
    from avianid.errors import InputError

    result = perch_with_wings[2].parent / "result"
    with pytest.raises(InputError, match="the result directory itself"):
        export_opensim(result, result_dir=result)
    assert (result / "run.json").is_file()
