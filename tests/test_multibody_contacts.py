"""The multibody engine's contact loads: the planar closed forms for the contact points'
positions and velocities against Pinocchio's kinematics, the generalised contact forces
against Pinocchio's external-force route (ABA with fext), and the implicit integrator's
bookkeeping (evaluations by purpose add up; the cyclic collector is back on after a run)."""

from __future__ import annotations

import gc

import numpy as np
import pinocchio as pin
import pytest

from avianid.dynamics.actuation import Actuation
from avianid.jobs.ground import run_ground, simulation_options
from avianid.simulate import SimulationSettings
from avianid.simulate.multibody_contacts import ContactLoads, PlanarPoints

from .conftest import integrate_arguments


def _engine(bird, motion, **kw):
    got = integrate_arguments(bird, motion, **kw)
    return got["engine"], got["law"], got["s0"]


@pytest.mark.parametrize("which", ["rigid", "articulated"])
def test_planar_points_equal_pinocchio_kinematics(ground_birds, which):
    bird, foot, motion = ground_birds
    model = (bird if which == "rigid" else foot).model
    dyn, _, _ = _engine(bird if which == "rigid" else foot, motion,
                        **({"actuation": Actuation.pd(1e4)} if which == "rigid"
                           else simulation_options(foot="articulated")))
    kin = PlanarPoints(dyn.model, dyn.contacts)
    assert kin.ok
    data = model.createData()
    rng = np.random.default_rng(4)
    for _ in range(20):
        q, v = rng.uniform(-2, 2, model.nq), rng.uniform(-3, 3, model.nv)
        pin.forwardKinematics(model, data, q, v)
        points, origins = kin(q, v)
        for (fid, _, _), (px, py, vx, vy) in zip(dyn.contacts, points, strict=True):
            p = pin.updateFramePlacement(model, data, fid).translation
            u = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
            np.testing.assert_allclose([px, py, vx, vy], [p[0], p[1], u[0], u[1]], rtol=0, atol=1e-13)
        for j, o in origins.items():
            np.testing.assert_allclose(o, data.oMi[j].translation[:2], rtol=0, atol=1e-13)


def test_generalised_contact_forces_equal_the_external_force_route(ground_birds):
    """On the articulated foot (points off the root), ABA with the generalised contact
    forces equals ABA with the same loads as Pinocchio external forces on the toe joints."""
    _, foot, motion = ground_birds
    dyn, law, s0 = _engine(foot, motion, **simulation_options(foot="articulated"))
    m = dyn.model
    loads = ContactLoads(m, dyn.contacts)
    assert loads.kinematics is not None
    d = m.createData()
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = s0[:m.nv] + rng.normal(0, 0.01, m.nv)
        q[1] = s0[1] - 1e-4  # toes in the ground
        v = rng.normal(0, 0.3, m.nv)
        tau = rng.normal(0, 0.1, m.nv)
        tau_planar = tau.copy()
        loads(m, d, q, v, law.forces, [], tau_planar, None, planar=True)
        fext = pin.StdVec_Force()
        for _ in range(m.njoints):
            fext.append(pin.Force.Zero())
        tau_ext = tau.copy()
        pin.forwardKinematics(m, d, q, v)
        loads(m, d, q, v, law.forces, [], tau_ext, fext, planar=False)
        a_planar = pin.aba(m, d, q, v, tau_planar).copy()
        a_ext = pin.aba(m, d, q, v, tau_ext, fext).copy()
        np.testing.assert_allclose(a_planar, a_ext, rtol=1e-10, atol=1e-8 * np.max(np.abs(a_ext)))


def test_implicit_run_counts_its_evaluations_and_restores_the_collector(ground_birds):
    bird, _, motion = ground_birds
    assert gc.isenabled()
    sim = run_ground(bird, motion, "firm", SimulationSettings(integrator="adaptive"),
                     actuation=Actuation.pd(1e4)).simulation
    assert gc.isenabled()
    bd = sim.evaluation_breakdown
    # switch location reads the kinematics only: not a dynamics evaluation
    counted = bd["stages"] + bd["jacobian"] + bd["contact_checks"] + bd["step_ends"]
    assert counted == sim.summary.dynamics_evaluations
    gc.disable()
    try:
        run_ground(bird, motion, "firm", SimulationSettings(integrator="adaptive"))
        assert not gc.isenabled()  # left as the caller had it
    finally:
        gc.enable()
