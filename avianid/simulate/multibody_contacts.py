"""The ground's loads on the multibody engine's contact points, as the dynamics take them.

Per point, the contact law's (f_t, f_n) at its penetration, penetration rate and
tangential velocity.  Points on the root enter as generalised forces of the root; on a
planar chain (revolute z joints below the planar root) every point does, ``tau_x += f_t``,
``tau_y += f_n`` and ``tau_r += (p - o_r) x f`` over the rotations r on its path (root
included, o_r their origins), which is ``J_p^T f``; otherwise the loads of the points off
the root go to their joints as external forces (``fext``) for ABA / RNEA.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin


class ContactLoads:
    """Loads of the contact points (frame id, parent joint id, on the root) of ``model``."""

    def __init__(self, model: pin.Model, contacts: list):
        self.contacts = contacts
        self.nv = model.nv
        self.contact_joints = sorted({j for _, j, root in contacts if not root})
        # per point, the (velocity index, joint) of the rotations on its path below the root
        self.planar_paths = None
        if all(model.joints[j].shortname() == "JointModelRZ" for j in range(2, model.njoints)):
            self.planar_paths = []
            for _, jid, _ in contacts:
                path = []
                j = jid
                while j > 1:
                    path.append((int(model.joints[j].idx_v), j))
                    j = int(model.parents[j])
                self.planar_paths.append(path[::-1])
        self.path_joints = sorted({j for path in self.planar_paths or [] for _, j in path})
        self.on_root = tuple(bool(root) for _, _, root in contacts)
        self._joints = tuple(int(j) for _, j, _ in contacts)
        self.last_kinematics = None
        self.contact_tau = np.zeros(model.nv)
        """The generalised forces of the points off the root, from the last call (planar)."""
        self.kinematics = PlanarPoints(model, contacts) if self.planar_paths is not None else None
        if self.kinematics is not None and not self.kinematics.ok:
            self.kinematics = None

    def needs_forward_kinematics(self, planar: bool = True) -> bool:
        """Whether a call with this ``planar`` reads Pinocchio's kinematics (data)."""
        return not (planar and self.kinematics is not None)

    def __call__(self, model, data, q, v, forces, aux, tau, fext, planar: bool = True) -> None:
        """Add the loads at (q, v) to tau (nv,) and, off a planar chain or with ``planar``
        False, to fext; append (px, py, vt, f_t, f_n) per point to aux.  ``data`` must hold
        the forward kinematics at (q, v) where :meth:`needs_forward_kinematics`."""
        if planar and self.kinematics is not None:
            self._planar(q, v, forces, aux, tau)
            return
        lwa = pin.LOCAL_WORLD_ALIGNED
        planar = planar and self.planar_paths is not None
        oMi = data.oMi
        points = []
        for fid, _, _ in self.contacts:
            # updateFramePlacement returns the placement it wrote: indexing oMf costs more
            px, py = pin.updateFramePlacement(model, data, fid).translation[:2].tolist()
            vx, vy = pin.getFrameVelocity(model, data, fid, lwa).linear[:2].tolist()
            points.append((px, py, vx, vy))
        acc = None if planar else {}
        # the origins of the joints on the paths (all points share them), as floats
        origin = {j: oMi[j].translation[:2].tolist() for j in self.path_joints} if planar else {}
        origin[1] = (float(q[0]), float(q[1]))
        rx, ry, rz, tc = self._planar_sums(points, origin, forces, aux, acc)
        tau[0] += rx
        tau[1] += ry
        tau[2] += rz
        if tc is None:
            self.contact_tau[:] = 0.0
        else:
            self.contact_tau[:] = tc
            tau += self.contact_tau
        if planar:
            return
        for jid in self.contact_joints:
            fx, fy, mz = acc[jid]
            world = pin.Force(np.array([fx, fy, 0.0]), np.array([0.0, 0.0, mz]))
            fext[jid] = oMi[jid].actInv(world)

    def _planar(self, q, v, forces, aux, tau) -> None:
        """:meth:`__call__` on a planar chain from the closed-form kinematics."""
        tau[:] = self.planar_torques(q, v, forces, aux, tau.tolist())

    def planar_torques(self, q, v, forces, aux, base: list) -> list:
        """The generalised forces base + the contact loads at (q, v) (nv floats) on a planar
        chain with closed-form kinematics (:attr:`kinematics` not None), in floats: the
        operations, in their order, of adding the loads to a torque array (root entries,
        then the points off the root); base: nv floats [N, N m].  Keeps the contact part in
        ``contact_tau`` and the points and origins in ``last_kinematics`` (for the exact
        Jacobian at this (q, v)); aux receives (px, py, vt, f_t, f_n) per point."""
        points, origin = self.last_kinematics = self.kinematics(q, v)
        rx, ry, rz, tc = self._planar_sums(points, origin, forces, aux)
        out = list(base)
        out[0] += rx
        out[1] += ry
        out[2] += rz
        if tc is None:
            self.contact_tau[:] = 0.0
            return out
        self.contact_tau[:] = tc
        return [a + b for a, b in zip(out, tc, strict=True)]

    def planar_torques_arrays(self, Q: np.ndarray, V: np.ndarray, forces, base: np.ndarray):
        """:meth:`planar_torques` at n states at once, (Q, V) (n, nv) each, base (n, nv):
        (generalised forces (n, nv), their contact part (n, nv), per point (px, py, vt,
        f_t, f_n) arrays (n,) each)."""
        points, origin = self.kinematics.arrays(Q, V)
        aux = []
        rx, ry, rz, tc = self._planar_sums(points, origin, forces, aux)
        tau = base.copy()
        tau[:, 0] += rx
        tau[:, 1] += ry
        tau[:, 2] += rz
        contact = np.zeros_like(tau)
        for i, x in enumerate(tc or ()):
            contact[:, i] = x
        tau += contact
        return tau, contact, aux

    def _planar_sums(self, points, origin, forces, aux, acc=None):
        """(root x, y, theta generalised forces of the points on the root, the generalised
        forces of the points off it (nv entries) or None) from the points' kinematics and
        the joints' origins (``origin[1]``: the root's); floats or arrays alike.  ``acc``
        (not a planar chain): a dict that receives, per parent joint, the world (f_x, f_y,
        m_z about the world origin) of the points off the root instead."""
        tc = [0.0] * self.nv if self.path_joints and acc is None else None
        q0, q1 = origin[1]
        rx = ry = rz = 0.0
        paths = self.planar_paths if acc is None else self._joints
        for (px, py, vx, vy), on_root, path in zip(points, self.on_root, paths, strict=True):
            ft, fn = forces(-py, -vy, vx)
            aux.append((px, py, vx, ft, fn))
            if on_root:
                rx += ft
                ry += fn
                rz += (px - q0) * fn - (py - q1) * ft
            elif acc is not None:  # path: the point's parent joint
                fx, fy, mz = acc.get(path, (0.0, 0.0, 0.0))
                acc[path] = (fx + ft, fy + fn, mz + px * fn - py * ft)
            else:
                tc[0] += ft
                tc[1] += fn
                tc[2] += (px - q0) * fn - (py - q1) * ft
                for vi, j in path:
                    ox, oy = origin[j]
                    tc[vi] += (px - ox) * fn - (py - oy) * ft
        return rx, ry, rz, tc


class PlanarPoints:
    """Positions and velocities of the contact points, and the origins of the joints on their
    paths, in floats from (q, v) alone, for a planar chain: the root's world x, y and
    rotation theta, then revolute z joints whose placements rotate about z only.

    World angle and origin of joint j: Theta_j = Theta_parent + phi_j + q_j and
    o_j = o_parent + R(Theta_parent) t_j (phi_j, t_j: its placement); angular rate
    w_j = w_parent + v_j; a point r in joint j's frame is at p = o_j + R(Theta_j) r and moves
    at v_p = v_o_j + w_j z x (p - o_j).  ``ok`` is False (use Pinocchio's kinematics) where
    the model is not such a chain or the closed forms disagree with Pinocchio at a test
    configuration.
    """

    def __init__(self, model: pin.Model, contacts: list):
        self.ok = False
        if model.njoints < 2 or model.joints[1].shortname() != "JointModelComposite":
            return
        root = model.joints[1].extract()
        if [j.shortname() for j in root.joints] != ["JointModelPX", "JointModelPY", "JointModelRZ"]:
            return
        if not np.allclose(model.jointPlacements[1].homogeneous, np.eye(4), rtol=0, atol=0):
            return
        needed = set()
        for _, jid, _ in contacts:
            j = jid
            while j > 1:
                if model.joints[j].shortname() != "JointModelRZ":
                    return
                needed.add(j)
                j = int(model.parents[j])
        self.joints = []  # (joint, parent, phi, tx, ty, q index, v index), parents first
        for j in sorted(needed):
            M = model.jointPlacements[j]
            R = M.rotation
            if abs(R[2, 2] - 1.0) > 1e-12:
                return
            self.joints.append((j, int(model.parents[j]), float(np.arctan2(R[1, 0], R[0, 0])),
                                float(M.translation[0]), float(M.translation[1]),
                                int(model.joints[j].idx_q), int(model.joints[j].idx_v)))
        self.points = [(jid, float(model.frames[fid].placement.translation[0]),
                        float(model.frames[fid].placement.translation[1])) for fid, jid, _ in contacts]
        self.ok = self._agrees_with_pinocchio(model, contacts)

    def __call__(self, q: np.ndarray, v: np.ndarray):
        """([(px, py, vx, vy)] per point [m, m/s], {joint: (ox, oy)} of the root (joint 1)
        and the path joints [m])."""
        return self._closed_forms(q.tolist(), v.tolist(), math.cos, math.sin)

    def arrays(self, Q: np.ndarray, V: np.ndarray):
        """:meth:`__call__` at n states (Q, V) (n, nv) each: the same entries as arrays (n,)."""
        return self._closed_forms(Q.T, V.T, np.cos, np.sin)

    def _closed_forms(self, qq, vv, cos, sin):
        x, y, th = qq[0], qq[1], qq[2]
        frame = {1: (x, y, th, vv[0], vv[1], vv[2])}  # joint: origin, angle, origin velocity, rate
        origins = {1: (x, y)}
        for j, parent, phi, tx, ty, iq, iv in self.joints:
            ox, oy, a, vx, vy, w = frame[parent]
            c, s = cos(a), sin(a)
            dx, dy = c * tx - s * ty, s * tx + c * ty
            frame[j] = (ox + dx, oy + dy, a + phi + qq[iq], vx - w * dy, vy + w * dx, w + vv[iv])
            origins[j] = (ox + dx, oy + dy)
        out = []
        for jid, rx, ry in self.points:
            ox, oy, a, vx, vy, w = frame[jid]
            c, s = cos(a), sin(a)
            dx, dy = c * rx - s * ry, s * rx + c * ry
            out.append((ox + dx, oy + dy, vx - w * dy, vy + w * dx))
        return out, origins

    def _agrees_with_pinocchio(self, model, contacts) -> bool:
        data = model.createData()
        rng = np.random.default_rng(0)
        lwa = pin.LOCAL_WORLD_ALIGNED
        for _ in range(3):
            q = rng.uniform(-1.0, 1.0, model.nq)
            v = rng.uniform(-1.0, 1.0, model.nv)
            pin.forwardKinematics(model, data, q, v)
            points, origins = self(q, v)
            for (fid, _, _), (px, py, vx, vy) in zip(contacts, points, strict=True):
                p = pin.updateFramePlacement(model, data, fid).translation
                u = pin.getFrameVelocity(model, data, fid, lwa).linear
                if max(abs(px - p[0]), abs(py - p[1]), abs(vx - u[0]), abs(vy - u[1])) > 1e-12:
                    return False
            for j, (ox, oy) in origins.items():
                o = data.oMi[j].translation
                if max(abs(ox - o[0]), abs(oy - o[1])) > 1e-12:
                    return False
        return True
