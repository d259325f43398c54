"""The exact Jacobian of the multibody engine's state derivative, for the implicit
integrator: d(v, a)/d(q, v) from Pinocchio's RNEA derivatives, the torque laws and the
contact law's slopes, in place of finite differences (2 nv + 1 dynamics evaluations).

With the generalised contact force ``tau_c = sum_p J_p(q)^T f_p(p, v_p)`` the free
accelerations solve ``M_UU a_U = [tau + tau_c - b(q, v, a_P)]_U``, so at fixed a

    da_U/dx = M_UU^-1 [d tau/dx + d tau_c/dx - d rnea(q, v, a)/dx]_U,    x in (q_U, v_U),

with ``d tau_c/dq = sum_p [H_p + J_p^T (df/dp J_p + df/dv_p dv_p/dq)]`` and
``d tau_c/dv = sum_p J_p^T df/dv_p J_p``.  For the planar chains this engine runs (a
planar root of world x, y translations and a rotation about z, then revolute joints about
z) the point Jacobian, its rate and the geometric term ``H_p = d(J_p^T f)/dq`` at fixed
world force are closed forms in the joint origins o_r: column r of J_p is
``z x (p - o_r)``, ``dv_p/dq_m = -sum_r v_r (p - o_later(r, m))`` and
``H_p[r, m] = -f . (p - o_later(r, m))`` over the rotations r, m on the path to p.
Prescribed coordinates are not states of the dynamics (the engine overwrites them), so
their columns and rows are zero: :meth:`MultibodyJacobian.block` gives the rest, the
Jacobian over the free coordinates' states (q_U, v_U).  The contact terms are summed in
floats per point as rows of the point's Jacobian and of its force's slopes (then one
matrix product), which for a few points on short paths costs less than arrays would.

The RNEA derivatives are taken on a copy of the model whose planar root is a chain of
three joints (PX, PY, RZ, the first two massless): the same coordinates, velocities and
dynamics, but Pinocchio 4.1's derivatives of the composite root joint are wrong in its
rotation column and its velocity columns (errors of order 10 N m/rad against central
differences, measured), and those of the chain are not.

:func:`analytic_jacobian` returns None where this does not apply (another joint type,
external forces, a contact law without ``force_derivatives``); the caller then differences.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..dynamics.contact import forces_on_floats


def chain_root_model(model: pin.Model) -> pin.Model:
    """A copy of ``model`` (planar composite root PX-PY-RZ at joint 1) whose root is three
    joints PX, PY, RZ with the root body on the last: same q, v and dynamics (frames are
    not copied)."""
    m = pin.Model()
    m.gravity = model.gravity
    eye = pin.SE3.Identity()
    j = m.addJoint(0, pin.JointModelPX(), eye, "root_x")
    m.appendBodyToJoint(j, pin.Inertia.Zero(), eye)
    j = m.addJoint(j, pin.JointModelPY(), eye, "root_y")
    m.appendBodyToJoint(j, pin.Inertia.Zero(), eye)
    j = m.addJoint(j, pin.JointModelRZ(), model.jointPlacements[1], "root_theta")
    m.appendBodyToJoint(j, model.inertias[1], eye)
    ids = {0: 0, 1: j}
    for k in range(2, model.njoints):
        ids[k] = m.addJoint(ids[model.parents[k]], model.joints[k], model.jointPlacements[k], model.names[k])
        m.appendBodyToJoint(ids[k], model.inertias[k], eye)
    m.armature[:] = model.armature
    return m


class MultibodyJacobian:
    """The exact state Jacobian of one multibody engine (see the module docstring), after
    the engine's set-up (armature, gains)."""

    def __init__(self, dyn, law):
        from scipy.linalg.lapack import dposv  # here: scipy.linalg costs ~0.3 s to import

        self._dposv = dposv
        m = dyn.model
        self.dyn = dyn
        self.derivatives = law.force_derivatives
        self.forces = forces_on_floats(law)
        self.chain = chain_root_model(m)
        self.data = self.chain.createData()
        nv = dyn.nv
        self.nv = nv
        # per contact point: its frame and the rotations on its path (velocity indices and
        # joint ids, root first), each with its position among the free coordinates U
        # (None for a prescribed one: its column and row of the Jacobian are zero)
        U = np.asarray(dyn.U, dtype=int)
        at_u = {int(c): i for i, c in enumerate(U)}
        self.points = []
        for fid, jid, _ in dyn.contacts:
            chain = []
            j = jid
            while j > 1:
                chain.append((int(m.joints[j].idx_v), j))
                j = int(m.parents[j])
            path = [(2, 1)] + chain[::-1]
            self.points.append((fid, [(at_u.get(vi), vi, j) for vi, j in path]))
        # per point, per free rotation b on its path: (b, its column, [(r, later of r and b,
        # column of r)] over the rotations r on the path) for dv_p/dq_b and H
        self.pairs = []
        for _, path in self.points:
            cols = [c for c, _, _ in path]
            self.pairs.append([(b, cb, [(a_, max(a_, b), cols[a_]) for a_ in range(len(path))])
                               for b, cb in enumerate(cols) if cb is not None])
        self.U = U
        n_u = len(U)
        self.n_u = n_u
        self.all_free = n_u == nv
        self.free_states = np.concatenate((U, nv + U))
        """The states whose rows and columns of the Jacobian can be nonzero: (q_U, v_U)."""
        self.U_free = np.ix_(U, self.free_states)
        self.UU = np.ix_(U, U)
        # rows d q_U'/d(q_U, v_U) = [0 I], the rows of a_U below them
        self.top = np.vstack((np.hstack((np.zeros((n_u, n_u)), np.eye(n_u))), np.zeros((n_u, 2 * n_u))))
        self.unit_rows = np.eye(n_u).tolist()
        self.zero_row = [0.0] * n_u
        if U[:3].tolist() != [0, 1, 2]:
            raise ValueError("the root's coordinates must be free")
        # the torque laws' slopes: constant over the run
        dQ0 = np.zeros((nv, nv))
        dV0 = np.zeros((nv, nv))
        if dyn.driven_names:
            dQ0[dyn.D_v, dyn.D_v] = -dyn.K
            dV0[dyn.D_v, dyn.D_v] = -dyn.C
        if dyn.passive_names:
            dQ0[dyn.F_v, dyn.F_v] = -dyn.F_k
            dV0[dyn.F_v, dyn.F_v] = -dyn.F_c
        self.B0 = np.hstack((dQ0, dV0))[self.U_free]

    def block(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, aux=None) -> np.ndarray:
        """d(v_U, a_U)/d(q_U, v_U) (2 n_u, 2 n_u) at the state (q, v) whose accelerations are
        a, after the engine's evaluate(q, v, ...) (whose data then hold the placements at q,
        or whose contact loads keep the planar closed forms' kinematics at q, v); aux: the
        contact entries that evaluate appended (px, py, vt, f_t, f_n), if kept (their
        forces are then not recomputed).  Every other row and column of the full Jacobian
        is zero (:meth:`__call__`)."""
        n_u = self.n_u
        dtq, dtv, M = pin.computeRNEADerivatives(self.chain, self.data, q, v, a)
        B = self.B0 - np.concatenate((dtq, dtv), axis=1)[self.U_free]
        G = self._contact_rows(q, v, aux)
        B += G[:, :n_u].T @ G[:, n_u:]  # rows U of [d tau_c/dq_U | d tau_c/dv_U]
        J = self.top.copy()
        J[n_u:] = self._dposv(M[self.UU], B, lower=0)[1]  # M: its upper triangle
        return J

    def _contact_rows(self, q, v, aux) -> np.ndarray:
        """G (rows, 3 n_u) with [d tau_c/dq_U | d tau_c/dv_U] = G[:, :n_u]^T G[:, n_u:] on
        the free coordinates: per point the rows [J_x | df_t/dq | df_t/dv] and
        [J_y | df_n/dq | df_n/dv] of its Jacobian and of its force's slopes (with
        df/dq = df/dp J_p + df/dv_p dv_p/dq, df/dv = df/dv_p J_p), then the rows [e_r | H_r | 0]
        of the geometric term H summed over the points."""
        dyn = self.dyn
        loads = dyn.loads
        kinematics = loads.kinematics
        vv = v.tolist()
        if kinematics is not None:
            points, origins = loads.last_kinematics  # velocities as the loads took them
        else:
            m, d = dyn.model, dyn.data
            origins = {j: tuple(d.oMi[j].translation[:2].tolist()) for _, path in self.points
                       for _, _, j in path[1:]}
            origins[1] = (float(q[0]), float(q[1]))
            points = []
            for fid, path in self.points:
                px, py = pin.updateFramePlacement(m, d, fid).translation[:2].tolist()
                vx, vy = vv[0], vv[1]
                for _, vi, j in path:
                    vx -= vv[vi] * (py - origins[j][1])
                    vy += vv[vi] * (px - origins[j][0])
                points.append((px, py, vx, vy))
        n_u = self.n_u
        n1, n2 = n_u + 1, 2 * n_u
        H = [[0.0] * n_u for _ in range(n_u)]
        flat = []
        law_d, law_f = self.derivatives, self.forces
        for i, (_, path) in enumerate(self.points):
            px, py, vx, vy = points[i]
            rx = [px - origins[j][0] for _, _, j in path]
            ry = [py - origins[j][1] for _, _, j in path]
            w = [vv[vi] for _, vi, _ in path]
            pen, rate = -py, -vy
            # d(f_t, f_n)/d(pen, rate, v_t), with pen = -py, rate = -vy, v_t = vx
            t_pen, t_rate, t_vt, n_pen, n_rate, n_vt = law_d(pen, rate, vx)
            if aux is not None:
                ft, fn = aux[i][3], aux[i][4]
            else:
                ft, fn = law_f(pen, rate, vx)
            gx = [0.0] * (3 * n_u)  # [J_x | df_t/dq | df_t/dv] on U
            gy = [0.0] * (3 * n_u)  # [J_y | df_n/dq | df_n/dv]
            gx[0] = gy[1] = 1.0  # x and y (U starts with the root's x, y, theta)
            gx[n1], gy[n1] = -t_pen, -n_pen
            gx[n2], gx[n2 + 1], gy[n2], gy[n2 + 1] = t_vt, -t_rate, n_vt, -n_rate
            # dv_p/dq_b = -sum_r w_r (p - o_later(r, b)); H[r, b] = -f . (p - o_later(r, b))
            g = [ft * x + fn * y for x, y in zip(rx, ry, strict=True)]
            for b, cb, pairs in self.pairs[i]:
                sx = sy = 0.0
                for a_, L, ca in pairs:
                    sx += w[a_] * rx[L]
                    sy += w[a_] * ry[L]
                    if ca is not None:
                        H[ca][cb] -= g[L]
                ax, ay = rx[b], ry[b]
                gx[cb], gy[cb] = -ay, ax
                gx[n_u + cb] = -t_pen * ax - t_vt * sx + t_rate * sy
                gy[n_u + cb] = -n_pen * ax - n_vt * sx + n_rate * sy
                gx[n2 + cb] = -t_vt * ay - t_rate * ax
                gy[n2 + cb] = -n_vt * ay - n_rate * ax
            flat += gx
            flat += gy
        for r in range(n_u):
            flat += self.unit_rows[r]
            flat += H[r]
            flat += self.zero_row
        return np.array(flat).reshape(-1, 3 * n_u)

    def __call__(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, aux=None) -> np.ndarray:
        """d(v, a)/d(q, v) (2 nv, 2 nv) (see :meth:`block`, whose entries it spreads)."""
        Jb = self.block(q, v, a, aux)
        if self.all_free:
            return Jb
        nv = self.nv
        J = np.zeros((2 * nv, 2 * nv))
        J[np.ix_(self.free_states, self.free_states)] = Jb
        return J


def analytic_jacobian(dyn, law) -> MultibodyJacobian | None:
    """The exact Jacobian of engine ``dyn`` under contact law ``law``, or None where the
    closed forms do not apply (then difference the dynamics)."""
    m = dyn.model
    if getattr(dyn, "external_forces", None) is not None:
        return None
    if not hasattr(law, "force_derivatives"):
        return None
    if m.joints[1].shortname() != "JointModelComposite":
        return None
    root = m.joints[1].extract()
    if [j.shortname() for j in root.joints] != ["JointModelPX", "JointModelPY", "JointModelRZ"]:
        return None
    if any(m.joints[j].shortname() != "JointModelRZ" for j in range(2, m.njoints)):
        return None
    return MultibodyJacobian(dyn, law)
