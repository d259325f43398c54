"""The multibody engine's output series against Pinocchio, sample by sample: the CoM, its
velocity and the body pitch of a dynamic run come from planar kinematics over all samples
at once (:meth:`avianid.simulate.multibody_run._MultibodyRun._kinematics_all`); here each
sample's are recomputed with ``pin.centerOfMass`` and the body frame's placement."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from avianid.dynamics.actuation import Actuation
from avianid.jobs.ground import run_ground, simulation_options
from avianid.simulate import SimulationSettings


@pytest.mark.parametrize("which", ["pd", "articulated"])
def test_com_and_body_pitch_equal_pinocchio_per_sample(ground_birds, which):
    bird, foot, motion = ground_birds
    b = bird if which == "pd" else foot
    kw = {"actuation": Actuation.pd(1e4)} if which == "pd" else simulation_options(foot="articulated")
    settings = SimulationSettings(integrator="adaptive", t_end_s=0.06)
    sim = run_ground(b, motion, "firm", settings, **kw).simulation
    model = b.model
    data = model.createData()
    body = model.getFrameId("body")
    n = len(sim.t)
    assert n > 500
    com, vcom, pitch = np.empty((n, 2)), np.empty((n, 2)), np.empty(n)
    for k in range(n):
        pin.centerOfMass(model, data, sim.q[k], sim.v[k])
        com[k], vcom[k] = data.com[0][:2], data.vcom[0][:2]
        pin.framesForwardKinematics(model, data, sim.q[k])
        R = data.oMf[body].rotation
        pitch[k] = math.atan2(R[1, 0], R[0, 0])
    np.testing.assert_allclose(sim.com_position, com, rtol=0, atol=1e-13)
    np.testing.assert_allclose(sim.com_velocity, vcom, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (sim.body_pitch - pitch))), 0.0, rtol=0, atol=1e-13)
