"""The start of a multibody run: static equilibrium on the ground springs with every free
joint deflected under its load, or a given initial state."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from ..conventions import G
from ..dynamics.contact import ContactLaw
from ..errors import InputError
from .centroidal import _equilibrium
from .multibody import _Dynamic


def rigid_guess(dyn: _Dynamic, law: ContactLaw, root_x: float) -> np.ndarray:
    """Root pose of the two-contact rigid equilibrium in the posture at t0 (joints on
    the reference, passive ones at rest)."""
    q0 = dyn.posture(dyn.qr0)
    pts = dyn.contact_points(q0)
    com = pin.centerOfMass(dyn.model, dyn.data, q0)
    rear, front = int(np.argmin(pts[:, 0])), int(np.argmax(pts[:, 0]))
    geo = np.zeros((1, 2, 4))
    geo[0, 0, :2], geo[0, 1, :2] = pts[rear], pts[front]
    p = np.zeros((1, 10))
    p[0, :2] = com[:2]
    engine = SimpleNamespace(contact_ids=(0, 1), mass=dyn.mass)
    return _equilibrium(engine, law, SimpleNamespace(p=p, geo=geo), root_x)


def equilibrium(dyn: _Dynamic, t0: float, law: ContactLaw, root_x: float) -> np.ndarray:
    """Full q at rest on the springs in the posture at t0: root height and pitch and
    every free joint balanced (statics: the motion's velocities and accelerations are
    ignored, as in the kinematic mode's start)."""
    from scipy.optimize import root as find_root

    qr0, _, _ = dyn.reference(np.array([t0]))
    qr0 = qr0[0]
    q = dyn.posture(qr0, dyn.root_guess)
    unknown = dyn.U[1:]

    def residual(z):
        qq = q.copy()
        qq[unknown] = z
        return dyn.static_residual(qq, qr0, law.forces)

    sol = find_root(residual, q[unknown].copy(), method="hybr", options={"xtol": 1e-14})
    res = float(np.max(np.abs(residual(sol.x))))
    if not (math.isfinite(res) and res <= 1e-9 * dyn.mass * G):
        raise InputError(
            f"no static equilibrium on the springs in the posture at t = {t0:g} s "
            f"(largest residual {res:.3g} N or N m): the joints may be too soft to hold "
            "the posture, or the centre of mass is not above the foot; stiffen them or "
            "pass initial_state",
            field="initial posture",
            value=res,
        )
    q[unknown] = sol.x
    return q


def start_state(dyn: _Dynamic, law: ContactLaw, t0: float, root_x_m: float, initial_state) -> np.ndarray:
    """The state (q, v) (2 nv,) at t0 [s] of a multibody run, after ``dyn.setup(t0)``.

    dyn: the engine
    law: the resolved contact law
    t0: start time [s]
    root_x_m: root x [m] of the static start
    initial_state: None (static equilibrium, free joints deflected under load), the 6 root
    numbers (x, y, theta [m, m, rad], their rates; free joints on their reference, passive
    ones at rest) or the full (q, v) of the model (2 nv)
    """
    nv = dyn.nv
    qr0, vr0, _ = dyn.reference(np.array([t0]))
    ref_v = dyn.ref_v
    if initial_state is None:
        dyn.set_foot_pose(rigid_guess(dyn, law, root_x_m))
        q0 = equilibrium(dyn, t0, law, root_x_m)
        s0 = np.concatenate([q0, np.zeros(nv)])
        s0[nv + dyn.P_v] = vr0[0, dyn.P_r]
        return s0
    x = np.asarray(initial_state, dtype=float).reshape(-1)
    if x.size == 6:
        s0 = np.zeros(2 * nv)
        s0[:nv] = dyn.posture(qr0[0], x[:3])
        s0[nv : nv + 3] = x[3:]
        s0[nv + ref_v] = vr0[0]
    elif x.size == 2 * nv:
        s0 = x.copy()
    else:
        raise InputError(
            f"initial_state must be 6 root numbers or the full (q, v) ({2 * nv} numbers), got {x.size}",
            field="initial_state",
        )
    if not np.all(np.isfinite(s0)):
        raise InputError("initial_state must be finite", field="initial_state")
    dyn.set_foot_pose(s0[:3])
    return s0
