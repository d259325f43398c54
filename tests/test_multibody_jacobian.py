"""The exact Jacobian of the multibody engine (avianid.simulate.multibody_jacobian)
against central differences of the engine's own state derivative, on the bundled guinea
fowl with PD joints, series-elastic joints and the articulated foot, and under each
friction law; the contact law's slopes against differences; the chain-root copy's RNEA
derivatives against differences of RNEA."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from avianid.conventions import G
from avianid.dynamics.actuation import Actuation
from avianid.dynamics.contact import SpringDamperContact
from avianid.jobs.ground import simulation_options
from avianid.simulate.multibody_jacobian import analytic_jacobian, chain_root_model

from .conftest import integrate_arguments


def _run(ground_birds, case: str, contact="firm"):
    """The multibody run object (set up, at its start state) of one dynamic case."""
    bird, foot, motion = ground_birds
    mgl = bird.total_mass_kg * G * bird.morphology.leg_length_max_m
    b, kw = {"pd": (bird, {"actuation": Actuation.pd(1e4)}),
             "elastic": (bird, {"actuation": Actuation.elastic(10.0 * mgl)}),
             "feed-forward": (bird, {"actuation": Actuation.elastic(10.0 * mgl, feedforward=True)}),
             "foot": (foot, simulation_options(foot="articulated"))}[case]
    got = integrate_arguments(b, motion, contact, **kw)
    run = got["run_class"](got["engine"], got["law"], got["settings"], 0.05)
    return run, got["t0"], got["s0"]


def _central_differences(run, s, ref):
    n = s.size
    J = np.empty((n, n))
    for i in range(n):
        h = 1e-7 * max(abs(s[i]), 1e-2)
        sp, sm = s.copy(), s.copy()
        sp[i] += h
        sm[i] -= h
        J[:, i] = (run.deriv(sp, ref) - run.deriv(sm, ref)) / (2 * h)
    return J


def _states(run, t0, s0, n=4, seed=0):
    """Start states with random joint and root velocities and offsets: toes in and out of
    the ground, loaded and not."""
    rng = np.random.default_rng(seed)
    nv = run.nv
    for k in range(n):
        s = s0.copy()
        s[:nv] += rng.normal(0, 0.01, nv)
        s[1] = s0[1] - 2e-5 * k + 1e-5
        s[nv:] += rng.normal(0, 0.3, nv)
        r = run.engine.reference(np.array([t0 + 0.02 * k]))
        yield s, (r[0][0], r[1][0], r[2][0])


@pytest.mark.parametrize("case", ["pd", "elastic", "feed-forward", "foot"])
def test_jacobian_equals_central_differences(ground_birds, case):
    """Every row within 1e-5 of its largest entry (the differences' own noise is ~1e-7
    there: entries reach 1e9 /s^2 on the light foot), and ds/dt exactly the engine's."""
    run, t0, s0 = _run(ground_birds, case)
    for s, ref in _states(run, t0, s0):
        f, J = run.jacobian(s, ref)
        np.testing.assert_allclose(f, run.deriv(s, ref), rtol=1e-14, atol=1e-12)
        Jd = _central_differences(run, s, ref)
        for i in range(J.shape[0]):
            scale = np.max(np.abs(Jd[i]))
            assert np.max(np.abs(J[i] - Jd[i])) <= 1e-5 * scale + 1e-9, (case, i)


@pytest.mark.parametrize("friction", ["loaded", "coulomb"])
def test_jacobian_under_other_friction_laws(ground_birds, friction):
    run, t0, s0 = _run(ground_birds, "pd", SpringDamperContact(friction=friction, friction_coefficient=0.3))
    for s, ref in _states(run, t0, s0, seed=1):
        _, J = run.jacobian(s, ref)
        Jd = _central_differences(run, s, ref)
        for i in range(J.shape[0]):
            assert np.max(np.abs(J[i] - Jd[i])) <= 1e-5 * np.max(np.abs(Jd[i])) + 1e-9


@pytest.mark.parametrize("friction", ["paper", "loaded", "coulomb"])
def test_contact_slopes_equal_differences(friction):
    """Away from the kinks, each law's force_derivatives are the slopes of its forces."""
    law = SpringDamperContact(friction=friction, friction_coefficient=0.3).resolved(1.0, 2)
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(200):
        x = np.array([rng.uniform(-1e-3, 2e-3), rng.uniform(-0.3, 0.3), rng.uniform(-0.5, 0.5)])
        d = np.array(law.force_derivatives(*x)).reshape(2, 3)
        num = np.empty((2, 3))
        for j in range(3):
            h = 1e-4 * max(abs(x[j]), 1e-3)  # the laws are piecewise linear
            xp, xm = x.copy(), x.copy()
            xp[j] += h
            xm[j] -= h
            fp, fm = np.array(law.forces(*xp)), np.array(law.forces(*xm))
            num[:, j] = (fp - fm) / (2 * h)
        # skip points within a difference step of a kink (the slope jumps there)
        steps = np.diag([1e-4 * max(abs(xj), 1e-3) for xj in x])
        slopes = {tuple(np.round(law.force_derivatives(*(x + sg * e)), 9)) for e in steps for sg in (-1, 1)}
        if len(slopes) > 1:
            continue
        np.testing.assert_allclose(d, num, rtol=1e-7, atol=1e-6)
        checked += 1
    assert checked > 50


def test_chain_root_model_has_the_same_dynamics_and_exact_derivatives(ground_birds):
    model = ground_birds[1].model.copy()
    model.armature[:] = np.linspace(1e-4, 3e-4, model.nv)
    chain = chain_root_model(model)
    dm, dc = model.createData(), chain.createData()
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, v, a = rng.normal(0, 0.5, model.nq), rng.normal(0, 1, model.nv), rng.normal(0, 1, model.nv)
        np.testing.assert_allclose(pin.rnea(chain, dc, q, v, a), pin.rnea(model, dm, q, v, a), atol=1e-12)
        dq, dv, M = (np.array(x) for x in pin.computeRNEADerivatives(chain, dc, q, v, a))
        eye = np.eye(model.nv) * 1e-6

        def rnea(dq=0.0, dv=0.0, q=q, v=v, a=a):
            return pin.rnea(model, dm, q + dq, v + dv, a)

        nq = np.array([(rnea(dq=e) - rnea(dq=-e)) / 2e-6 for e in eye]).T
        nvv = np.array([(rnea(dv=e) - rnea(dv=-e)) / 2e-6 for e in eye]).T
        np.testing.assert_allclose(dq, nq, atol=1e-7)
        np.testing.assert_allclose(dv, nvv, atol=1e-7)
        Mc = pin.crba(model, dm, q)
        np.testing.assert_allclose(np.triu(M), np.triu(Mc), atol=1e-12)


def test_external_forces_fall_back_to_differences(ground_birds):
    run, _, _ = _run(ground_birds, "pd")
    run.engine.external_forces = lambda q, v: [pin.Force.Zero()] * run.engine.model.njoints
    assert analytic_jacobian(run.engine, run.law) is None


def test_jacobian_block_is_the_free_states_block_of_central_differences(ground_birds):
    """The foot on prescribed legs: the block of the free coordinates' states (what the
    implicit integrator's Newton systems use) within 1e-5 of central differences row by
    row, equal to those rows and columns of the full Jacobian, and the differences' other
    rows and columns exactly zero (the engine overwrites the prescribed states)."""
    run, t0, s0 = _run(ground_birds, "foot")
    K = run.free_states
    out = np.setdiff1d(np.arange(s0.size), K)
    assert 0 < len(K) < s0.size and len(out) > 0
    for s, ref in _states(run, t0, s0):
        f, Jb = run.jacobian_block(s, ref)
        np.testing.assert_allclose(f, run.deriv(s, ref), rtol=1e-14, atol=1e-12)
        np.testing.assert_array_equal(run.jacobian(s, ref)[1][np.ix_(K, K)], Jb)
        Jd = _central_differences(run, s, ref)
        assert not np.any(Jd[out]) and not np.any(Jd[:, out])
        for i, row in enumerate(K):
            scale = np.max(np.abs(Jd[row]))
            assert np.max(np.abs(Jb[i] - Jd[row, K])) <= 1e-5 * scale + 1e-9, row


@pytest.mark.parametrize("case", ["pd", "elastic", "feed-forward", "foot"])
def test_closed_form_path_equals_the_pinocchio_route(ground_birds, case):
    """The float path (planar closed-form kinematics, the torque laws (PD, series-elastic,
    the foot's passive joints) and contact loads in floats) against the route through
    Pinocchio's kinematics and numpy torques: state derivative, contact entries and exact
    Jacobian within 1e-12 (relative)."""
    run, t0, s0 = _run(ground_birds, case)
    dyn = run.engine
    assert dyn.loads.kinematics is not None
    assert dyn._float_torques is not None and run.vectorised_output
    states = list(_states(run, t0, s0, seed=4))

    def outputs():
        res = []
        for s, ref in states:
            aux = []
            f = run.deriv(s, ref, aux)
            res.append((f, np.array(aux), run.jacobian(s, ref)[1]))
        return res

    fast = outputs()
    dyn._float_torques = None
    dyn.loads.kinematics = None
    slow = outputs()
    for (f1, a1, J1), (f2, a2, J2) in zip(fast, slow, strict=True):
        np.testing.assert_allclose(f1, f2, rtol=1e-12, atol=1e-12 * np.max(np.abs(f2)))
        np.testing.assert_allclose(a1, a2, rtol=1e-12, atol=1e-12 * np.max(np.abs(a2)))
        np.testing.assert_allclose(J1, J2, rtol=1e-12, atol=1e-12 * np.max(np.abs(J2)))
