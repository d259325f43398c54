"""The ground's loads on the multibody engine's contact points, as the dynamics take them.

Per point, the contact law's (f_t, f_n) at its penetration, penetration rate and
tangential velocity.  Points on the root enter as generalised forces of the root; on a
planar chain (revolute z joints below the planar root) every point does, ``tau_x += f_t``,
``tau_y += f_n`` and ``tau_r += (p - o_r) x f`` over the rotations r on its path (root
included, o_r their origins), which is ``J_p^T f``; otherwise the loads of the points off
the root go to their joints as external forces (``fext``) for ABA / RNEA.
"""

from __future__ import annotations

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
        self.contact_tau = np.zeros(model.nv)
        """The generalised forces of the points off the root, from the last call (planar)."""

    def __call__(self, model, data, q, v, forces, aux, tau, fext, planar: bool = True) -> None:
        """Add the loads at (q, v) (after forward kinematics on ``data``) to tau (nv,) and,
        off a planar chain or with ``planar`` False, to fext; append (px, py, vt, f_t, f_n)
        per point to aux."""
        lwa = pin.LOCAL_WORLD_ALIGNED
        acc = {}
        planar = planar and self.planar_paths is not None
        oMi = data.oMi
        tc = None
        if planar and self.path_joints:
            # the origins of the joints on the paths (all points share them), as floats
            origin = {j: oMi[j].translation[:2].tolist() for j in self.path_joints}
            tc = [0.0] * self.nv
        q0, q1 = float(q[0]), float(q[1])
        rx = ry = rz = 0.0  # the root's generalised forces from the points on it
        for i, (fid, jid, on_root) in enumerate(self.contacts):
            # updateFramePlacement returns the placement it wrote: indexing oMf costs more
            px, py = pin.updateFramePlacement(model, data, fid).translation[:2].tolist()
            vx, vy = pin.getFrameVelocity(model, data, fid, lwa).linear[:2].tolist()
            ft, fn = forces(-py, -vy, vx)
            aux.append((px, py, vx, ft, fn))
            if on_root:
                rx += ft
                ry += fn
                rz += (px - q0) * fn - (py - q1) * ft
            elif planar:
                tc[0] += ft
                tc[1] += fn
                tc[2] += (px - q0) * fn - (py - q1) * ft
                for vi, j in self.planar_paths[i]:
                    ox, oy = origin[j]
                    tc[vi] += (px - ox) * fn - (py - oy) * ft
            else:
                fx, fy, mz = acc.get(jid, (0.0, 0.0, 0.0))
                acc[jid] = (fx + ft, fy + fn, mz + px * fn - py * ft)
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
