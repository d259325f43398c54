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
their columns and rows are zero.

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
        self.forces = law.forces
        self.chain = chain_root_model(m)
        self.data = self.chain.createData()
        nv = dyn.nv
        self.nv = nv
        # per contact point: its frame and the rotations on its path (velocity indices and
        # joint ids, root first); S: the coordinates a point's Jacobian can touch (x, y and
        # the rotations on the paths), where the contact terms live
        paths = []
        for fid, jid, _ in dyn.contacts:
            chain = []
            j = jid
            while j > 1:
                chain.append((int(m.joints[j].idx_v), j))
                j = int(m.parents[j])
            paths.append((fid, [(2, 1)] + chain[::-1]))
        S = sorted({0, 1} | {vi for _, path in paths for vi, _ in path})
        col = {c: i for i, c in enumerate(S)}
        self.n_s = len(S)
        self.SS = np.ix_(S, S)
        # (frame, [(column in S, velocity index, joint)])
        self.points = [(fid, [(col[vi], vi, j) for vi, j in path]) for fid, path in paths]
        U = np.asarray(dyn.U, dtype=int)
        self.U = U
        self.n_u = len(U)
        self.all_free = self.n_u == nv
        self.U_free = np.ix_(U, np.concatenate((U, nv + U)))
        self.UU = np.ix_(U, U)
        self.q_rows = (U, nv + U)
        self.acc_q = np.ix_(nv + U, U)
        self.acc_v = np.ix_(nv + U, nv + U)
        self.identity = np.eye(nv)
        # the torque laws' slopes: constant over the run
        self.dQ0 = np.zeros((nv, nv))
        self.dV0 = np.zeros((nv, nv))
        if dyn.driven_names:
            self.dQ0[dyn.D_v, dyn.D_v] = -dyn.K
            self.dV0[dyn.D_v, dyn.D_v] = -dyn.C
        if dyn.passive_names:
            self.dQ0[dyn.F_v, dyn.F_v] = -dyn.F_k
            self.dV0[dyn.F_v, dyn.F_v] = -dyn.F_c

    def __call__(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """d(v, a)/d(q, v) (2 nv, 2 nv) at the state (q, v) whose accelerations are a (after
        the engine's evaluate(q, v, ...), whose data then hold the placements at q unless its
        contact loads take them from the planar closed forms)."""
        dyn = self.dyn
        nv = self.nv
        m, d = dyn.model, dyn.data
        kinematics = dyn.loads.kinematics
        if kinematics is not None:
            points, origins = kinematics(q, v)
        else:
            oMi = d.oMi
        dtq, dtv, M = pin.computeRNEADerivatives(self.chain, self.data, q, v, a)
        B = np.empty((nv, 2 * nv))  # [d/dq | d/dv] of the generalised force balance
        dQ, dV = B[:, :nv], B[:, nv:]
        np.subtract(self.dQ0, dtq, out=dQ)
        np.subtract(self.dV0, dtv, out=dV)
        law_d, law_f = self.derivatives, self.forces
        # per contact point: rows x and y of J_p and of dv_p/dq, the slopes of its force and
        # H (nv x nv), on floats; then d tau_c/dq = H + J^T (df/dp J + df/dv dv/dq) and
        # d tau_c/dv = J^T df/dv J over all points at once
        jxs, jys, dxs, dys, slopes = [], [], [], [], []
        n_s = self.n_s
        H = [[0.0] * n_s for _ in range(n_s)]
        vv = v.tolist()
        for i, (fid, path) in enumerate(self.points):
            if kinematics is not None:
                px, py = points[i][0], points[i][1]
            else:
                px, py = pin.updateFramePlacement(m, d, fid).translation[:2].tolist()
            rx, ry, cols, w = [], [], [], []
            for c, vi, j in path:
                if j == 1:
                    ox, oy = float(q[0]), float(q[1])
                elif kinematics is not None:
                    ox, oy = origins[j]
                else:
                    ox, oy = oMi[j].translation[:2].tolist()
                rx.append(px - ox)
                ry.append(py - oy)
                cols.append(c)
                w.append(vv[vi])
            jx = [0.0] * n_s
            jy = [0.0] * n_s
            jx[0] = jy[1] = 1.0
            vx, vy = vv[0], vv[1]
            for c, ax, ay, wi in zip(cols, rx, ry, w, strict=True):
                jx[c] = -ay
                jy[c] = ax
                vx -= wi * ay
                vy += wi * ax
            pen, rate = -py, -vy
            d_law = law_d(pen, rate, vx)  # d(f_t, f_n)/d(pen, rate, v_t)
            ft, fn = law_f(pen, rate, vx)
            # dv_p/dq_m = -sum_r w_r (p - o_later(r, m)); H[r, m] = -f . (p - o_later(r, m))
            k = len(cols)
            dx = [0.0] * n_s
            dy = [0.0] * n_s
            for b in range(k):
                sx = sy = 0.0
                for a_ in range(k):
                    L = a_ if a_ > b else b
                    sx += w[a_] * rx[L]
                    sy += w[a_] * ry[L]
                    H[cols[a_]][cols[b]] -= ft * rx[L] + fn * ry[L]
                dx[cols[b]] = -sx
                dy[cols[b]] = -sy
            jxs.append(jx)
            jys.append(jy)
            dxs.append(dx)
            dys.append(dy)
            slopes.append(d_law)
        Jx, Jy, Dx, Dy = np.array(jxs), np.array(jys), np.array(dxs), np.array(dys)  # (points, S)
        # columns: df_t/d(pen, rate, vt), df_n/d(...); pen = -py, rate = -vy, vt = vx
        g = np.array(slopes)
        t_pen, t_rate, t_vt, n_pen, n_rate, n_vt = (g[:, i:i + 1] for i in range(6))
        Kt = -t_pen * Jy + t_vt * Dx - t_rate * Dy  # d f_t/dq
        Kn = -n_pen * Jy + n_vt * Dx - n_rate * Dy  # d f_n/dq
        SS = self.SS
        dQ[SS] += np.array(H) + Jx.T @ Kt + Jy.T @ Kn
        dV[SS] += Jx.T @ (t_vt * Jx - t_rate * Jy) + Jy.T @ (n_vt * Jx - n_rate * Jy)
        J = np.zeros((2 * nv, 2 * nv))
        if self.all_free:
            J[:nv, nv:] = self.identity
            J[nv:] = self._dposv(M, B, lower=0)[1]  # M: its upper triangle
            return J
        X = self._dposv(M[self.UU], B[self.U_free], lower=0)[1]
        n_u = self.n_u
        J[self.q_rows] = 1.0
        J[self.acc_q] = X[:, :n_u]
        J[self.acc_v] = X[:, n_u:]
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
