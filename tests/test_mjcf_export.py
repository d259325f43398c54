"""MuJoCo export: the MJCF compiles with the Pinocchio model's masses, and ``mj_inverse``'s
root forces equal avianid's support reactions on a posture with velocities and
accelerations (skipped only when mujoco cannot be imported; CI has it)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from avianid.dynamics.inverse import support_reactions
from avianid.jobs.export_mjcf import export_mjcf
from avianid.jobs.inputs import ModelOptions, job_bird, job_trial
from avianid.kinematics.trajectory import Trajectory
from avianid.model.mjcf import ROOT_JOINTS, mjcf_string
from avianid.model.osim import NEGLIGIBLE_MASS_KG, negligible_mass_links

from .conftest import run_cli

mujoco = pytest.importorskip("mujoco")

TOL = 1e-8  # of m g (forces) and m g L_max (moments)
VARIANTS = [("diamond_dove", ModelOptions()), ("guinea_fowl", ModelOptions(wings=False)),
            ("guinea_fowl", ModelOptions(massive_legs=True)),
            ("diamond_dove", ModelOptions(foot="articulated"))]


def _compiled(species, options):
    bird = job_bird(species, options)
    return bird, mujoco.MjModel.from_xml_string(mjcf_string(bird.morphology, bird.variant))


def _qadr(m, names):
    return np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]
                     for n in names])


@pytest.mark.parametrize("species, options", VARIANTS)
def test_mjcf_compiles_with_the_same_masses(species, options):
    bird, m = _compiled(species, options)
    assert m.nq == bird.model.nq and m.nv == bird.model.nv
    light = negligible_mass_links(bird.morphology, bird.variant)
    assert abs(m.body_mass.sum() - bird.total_mass_kg - len(light) * NEGLIGIBLE_MASS_KG) < 1e-15
    pm = bird.model
    for jid in range(1, pm.njoints):
        name = next(f.name for f in pm.frames if f.parentJoint == jid and f.type == pin.FrameType.BODY)
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        assert abs(m.body_mass[b] - (pm.inertias[jid].mass or NEGLIGIBLE_MASS_KG)) <= 1e-15, name
        # same CoM and the same inertia about it (MuJoCo stores principal axes)
        if pm.inertias[jid].mass > 0:
            np.testing.assert_allclose(m.body_ipos[b], pm.inertias[jid].lever, rtol=0, atol=1e-15)
            np.testing.assert_allclose(np.sort(m.body_inertia[b]),
                                       np.sort(np.linalg.eigvalsh(pm.inertias[jid].inertia)),
                                       rtol=1e-12, atol=0)


@pytest.mark.parametrize("species, options, t", [("diamond_dove", ModelOptions(), 0.1),
                                                 ("guinea_fowl", ModelOptions(wings=False), 0.05)])
def test_mj_inverse_root_forces_equal_the_support_reactions(species, options, t):
    """One posture of the species' bundled trial, with its velocities and accelerations."""
    bird, m = _compiled(species, options)
    job = "perch" if species == "diamond_dove" else "ground"
    motion = job_trial(job, None, bird, wings=bird.variant.wings, cutoff_hz=None).motion
    sample = motion.sample(np.array([t]))
    r = support_reactions(bird, sample)
    cols = bird.columns_of(sample.joint_names)
    d = mujoco.MjData(m)
    adr = _qadr(m, ROOT_JOINTS + bird.joint_names)
    d.qpos[adr[3:]] = sample.q[0, cols]
    d.qvel[adr[3:]] = sample.v[0, cols]
    d.qacc[adr[3:]] = sample.a[0, cols]
    assert np.any(np.abs(sample.a[0, cols]) > 10.0)  # a posture that accelerates
    mujoco.mj_inverse(m, d)
    assert d.nefc == 0  # no joint limit or contact takes part
    w = r.weight_n
    lmax = r.leg_length_max_m
    f = d.qfrc_inverse[adr]
    np.testing.assert_allclose(f[:2], r.force_world[0], rtol=0, atol=TOL * w)
    assert abs(f[2] - r.moment_contact[0]) < TOL * w * lmax
    np.testing.assert_allclose(f[3:], r.joint_torques[0], rtol=0, atol=TOL * w * lmax)
    assert abs(r.force_world[0, 1]) > 0.5 * w  # not a trivial comparison


def test_mj_inverse_agrees_on_the_wing_joints_too():
    """Random posture, speeds and accelerations of every joint (the wings' six axes each)."""
    bird, m = _compiled("diamond_dove", ModelOptions())
    rng = np.random.default_rng(3)
    names = bird.joint_names
    lo, hi = bird.model.lowerPositionLimit[3:], bird.model.upperPositionLimit[3:]
    n = len(names)
    traj = Trajectory(np.array([0.0]), rng.uniform(lo, hi)[None], rng.normal(0, 5, (1, n)),
                      rng.normal(0, 300, (1, n)), names)
    r = support_reactions(bird, traj)
    d = mujoco.MjData(m)
    adr = _qadr(m, ROOT_JOINTS + names)
    d.qpos[adr[3:]], d.qvel[adr[3:]], d.qacc[adr[3:]] = traj.q[0], traj.v[0], traj.a[0]
    mujoco.mj_inverse(m, d)
    w, lmax = r.weight_n, r.leg_length_max_m
    np.testing.assert_allclose(d.qfrc_inverse[adr[:2]], r.force_world[0], rtol=0, atol=TOL * w)
    np.testing.assert_allclose(d.qfrc_inverse[adr[3:]], r.joint_torques[0], rtol=0, atol=TOL * w * lmax)


def test_export_mjcf_writes_a_compiling_file(tmp_path, capsys):
    out = tmp_path / "dove.xml"
    info = export_mjcf(out, "diamond_dove", ModelOptions(wings=False))
    m = mujoco.MjModel.from_xml_path(str(out))
    assert abs(m.body_mass.sum() - info["mass_kg"]) < 1e-12
    assert info["joints"] == ["root_x", "root_y", "root_pitch", "tmt", "ankle", "knee", "hip"]
    r = run_cli("export-mjcf", "--species", "guinea_fowl", "--out", str(tmp_path / "gf.xml"), "--json")
    assert r.returncode == 0, r.stderr
    assert mujoco.MjModel.from_xml_path(str(tmp_path / "gf.xml")).nq == 3 + 4 + 12
    from avianid.cli import main

    assert main(["export-mjcf", "--species", "guinea_fowl", "--out", str(tmp_path / "gf.mjcf")]) == 2
    assert ".xml" in capsys.readouterr().err
    assert not (tmp_path / "gf.mjcf").exists()
