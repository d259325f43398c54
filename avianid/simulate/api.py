"""The entry point: :func:`simulate` picks the engine, builds the start and integrates.

Kinematic runs (every joint prescribed, no external forces) use the centroidal engine
(:mod:`avianid.simulate.centroidal`); joint actuation ("pd" / "elastic"), passive joints
(the articulated foot) or external forces make the run dynamic, on the multibody engine
(:mod:`avianid.simulate.multibody`).  The integrator comes from the registry
(:mod:`avianid.simulate.integrators`).
"""

from __future__ import annotations

import gc
import math
import time as _time
from collections.abc import Sequence
from contextlib import contextmanager

import numpy as np
import pinocchio as pin

from ..conventions import FRAME_FRONT_TOE, FRAME_REAR_TOE
from ..dynamics.actuation import Actuation, PassiveJoint
from ..dynamics.contact import ContactLaw
from ..errors import InputError
from .centroidal import _Engine, _equilibrium
from .centroidal_run import _CentroidalRun
from .inputs import _run_span, resolve_contact
from .integrators import integrator_function
from .result import SimulationResult
from .settings import PrescribedMotion, SimulationSettings


def simulate(
    model: pin.Model,
    motion: PrescribedMotion,
    contact: ContactLaw | str | float = "firm",
    *,
    settings: SimulationSettings | None = None,
    contact_frames: tuple[str, ...] = (FRAME_REAR_TOE, FRAME_FRONT_TOE),
    body_frame: str | None = "body",
    initial_state: np.ndarray | None = None,
    actuation: Actuation | None = None,
    passive_joints: Sequence[PassiveJoint] = (),
    external_forces=None,
) -> SimulationResult:
    """Forward-simulate a prescribed-joint motion of a planar-rooted model on the ground.

    Runs to the end of the span (through any flight phase).

    model: Pinocchio model whose first joint is the planar root (x, y, theta) of the
        foot; every other joint must be named in ``motion`` or in ``passive_joints``
    motion: the prescribed joint motion (:class:`PrescribedMotion`) [rad, rad/s, rad/s^2]
    contact: a contact law, a stiffness preset ("soft", "firm", "hard") or a stiffness
        [N/m]; critical damping is resolved with the model's mass
    settings: integrator, steps, tolerances, span and failure limits (default: RK4 at
        1e-5 s over the motion's span)
    contact_frames: names of the contact points; the rear- and front-most by root-frame
        x at t_start are the rear and front toe
    body_frame: frame whose pitch [rad] is reported (None: no body pitch)
    initial_state: kinematic runs: (x, y, theta, xdot, ydot, thetadot) [m, m, rad, m/s,
        m/s, rad/s] at t_start; dynamic runs: those 6 root numbers (free joints then start
        on their reference, passive ones at rest) or the full (q, v) of the model
        (2 nv); default: at rest in static equilibrium on the springs with
        x = settings.root_x_m (free joints deflected under load)
    actuation: joint actuation (:class:`avianid.dynamics.actuation.Actuation`, default
        kinematic); "pd" or "elastic" make the motion's joints follow it through a
        torque law [N m], with forward dynamics (ABA) of every free coordinate
    passive_joints: model joints not in the motion, held by spring-dampers (e.g.
        :func:`articulated_foot_joints`); they make the run dynamic (prescribed joints
        then move exactly, the rest freely)
    external_forces: a callable ``f(q, v) -> sequence of model.njoints pin.Force`` [N,
        N m], entry i the force on joint i's link in joint i's LOCAL frame about its
        origin (as ``pin.rnea``'s ``fext``; e.g. wing aerodynamics,
        :func:`avianid.dynamics.aero.aero_external_forces`); makes the run dynamic
        (partitioned equations; prescribed joints still follow the motion exactly);
        com_acceleration includes these forces, grf stays the ground's; the static start
        ignores them (still air at rest gives no aerodynamic force)

    Raises SimulationError, naming the time, if the state becomes non-finite, a contact
    sinks deeper than the allowed multiple of the toe length, or the kinetic energy runs
    away; InputError for invalid inputs.
    """
    wall0 = _time.perf_counter()
    settings = SimulationSettings() if settings is None else settings
    if actuation is not None and not isinstance(actuation, Actuation):
        raise InputError("must be an avianid.dynamics.actuation.Actuation", field="actuation", value=actuation)
    passive_joints = tuple(passive_joints)
    for pj in passive_joints:
        if not isinstance(pj, PassiveJoint):
            raise InputError("must be avianid.dynamics.actuation.PassiveJoint objects", field="passive_joints",
                             value=pj)
    if external_forces is not None and not callable(external_forces):
        raise InputError("must be a callable f(q, v) -> list of pin.Force", field="external_forces",
                         value=external_forces)
    if (actuation is not None and actuation.dynamic) or passive_joints or external_forces is not None:
        return _simulate_multibody(
            model,
            motion,
            contact,
            settings,
            tuple(contact_frames),
            body_frame,
            initial_state,
            actuation or Actuation(),
            passive_joints,
            wall0,
            external_forces,
        )
    engine = _Engine(model, motion, tuple(contact_frames), body_frame)
    law = resolve_contact(contact, engine.mass, len(engine.contact_ids))
    t0, t1 = _run_span(motion, settings)
    pre0 = engine.prescribed(np.array([t0]))
    if initial_state is None:
        root = _equilibrium(engine, law, pre0, settings.root_x_m)
        s0 = (float(root[0]), float(root[1]), float(root[2]), 0.0, 0.0, 0.0)
    else:
        s0 = tuple(float(x) for x in np.asarray(initial_state, dtype=float).reshape(-1))
        if len(s0) != 6 or not all(math.isfinite(x) for x in s0):
            raise InputError(
                "initial_state must be 6 finite numbers (x, y, theta, xdot, ydot, thetadot)",
                field="initial_state",
            )
    return _integrate(_CentroidalRun, engine, law, settings, pre0.geo[0, :, :2], t0, t1, s0, wall0)


def _simulate_multibody(
    model, motion, contact, settings, contact_frames, body_frame, initial_state, actuation, passive, wall0,
    external_forces=None,
) -> SimulationResult:
    # the multibody engine is imported where a run needs it (kinematic runs never do)
    from .multibody import _Dynamic
    from .multibody_run import _MultibodyRun
    from .multibody_start import start_state

    dyn = _Dynamic(model, motion, contact_frames, body_frame, actuation, passive)
    dyn.external_forces = external_forces
    law = resolve_contact(contact, dyn.mass, len(dyn.contacts))
    t0, t1 = _run_span(motion, settings)
    dyn.setup(t0)
    qr0, _, _ = dyn.reference(np.array([t0]))
    s0 = start_state(dyn, law, t0, settings.root_x_m, initial_state)
    local = dyn.contact_points(dyn.posture(qr0[0]))
    return _integrate(_MultibodyRun, dyn, law, settings, local, t0, t1, s0, wall0)


def _integrate(run_class, engine, law, settings, local, t0, t1, s0, wall0) -> SimulationResult:
    """Integrate from s0 with the settings' integrator and assemble the result; ``local``
    (n_contacts, 2): the contact points in the root frame at t0, whose rear- and front-most
    are the rear and front toe (their distance the toe length)."""
    rear = int(np.argmin(local[:, 0]))
    front = int(np.argmax(local[:, 0]))
    toe_length = float(np.linalg.norm(local[front] - local[rear]))
    if not toe_length > 0:
        raise InputError("the rear and front contact points coincide", field="contact_frames")
    if getattr(law, "friction", None) == "loaded" and settings.integrator != "rk4":
        # friction on lowers f_n, friction off raises it: f_n = 0 attracts from both sides
        raise InputError("the 'loaded' friction law chatters where a toe unloads (a sliding "
                         "mode on f_n = 0) and stalls the adaptive integrator; use the rk4 "
                         "integrator, or the 'coulomb' law", field="friction", value="loaded")
    run = run_class(engine, law, settings, toe_length)
    integrate = integrator_function(settings.integrator, run.ADAPTIVE_METHOD, run.fast_paths)
    with _collector_paused():
        integrate(run, t0, t1, s0)
        return run.result(t0, s0, rear, front, wall0)


@contextmanager
def _collector_paused():
    """Python's cyclic garbage collector off for the integration: its loops allocate
    millions of short-lived objects (freed by reference counting, no cycles), and each
    collection walks every tracked object of the process, which in a long-lived process
    (a notebook, a reproduction worker) cost RK4 a fifth of its time (measured).  It is
    switched back on (if it was) whatever happens."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
