"""The multibody engine: every coordinate not prescribed is a state (ABA / partitioned).

Dynamic runs (joint actuation ``"pd"`` / ``"elastic"``, passive joints such as the
articulated foot's, or external forces such as wing aerodynamics).  Every coordinate not
prescribed is a state, driven by a torque law (:mod:`avianid.dynamics.actuation`): full
forward dynamics with Pinocchio's ABA and the contact forces as external forces on their
links, or, when some joints stay prescribed, the partition
``M_UU a_U = tau_U - rnea(q, v, [0_U, a_P], f_ext)_U`` (CRBA).  Contact forces enter as
generalised forces for points on the root link and as external forces on their parent
joint otherwise.  Free joints of massless segments get a small rotor inertia
(``model.armature``, on a copy of the model).  The state is the full (q, v); prescribed
entries are overwritten from the motion at every evaluation.  Radau's Newton systems are
solved on the free states alone (the prescribed states' rows are the identity there), but
the prescribed states' quadrature error still enters its error norm, so they share in
choosing the steps.

The light foot on ground dampers sized for the whole bird makes these runs stiff
(eigenvalues to ~3e6 /s for the guinea fowl with massless legs): "adaptive" is then
Radau IIA (implicit, order 5, :mod:`avianid.simulate.radau`); "rk4" works only below its
stability limit (~1e-6 s there; measured, see the tests).  The start is static
equilibrium with every free joint deflected under its load
(:mod:`avianid.simulate.multibody_start`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..conventions import G
from ..dynamics.actuation import (
    DEFAULT_ARMATURE_OVER_MR2,
    Actuation,
    PassiveJoint,
    critical_damping,
    drive_torque,
    passive_torque,
    per_joint_values,
)
from ..errors import InputError, UnknownNameError
from .inputs import _body_frame_id, _check_planar_root, _frame_ids, _model_mass, _motion_columns
from .multibody_contacts import ContactLoads


def articulated_foot_joints(
    stiffness_n_m_per_rad: float = 4.0, damping_n_m_s_per_rad: float = 0.02
) -> tuple[PassiveJoint, ...]:
    """Passive spring-dampers for the articulated foot's joints (rest angle 0: flat).

    Defaults assumed (no measured digit stiffness was available): 4 N m/rad lets the
    guinea fowl's body weight on the distal digit (27.5 mm lever) bend it by ~0.1 rad;
    0.02 N m s/rad gives a 5 ms spring time constant.
    """
    from ..model.urdf import FOOT_JOINTS

    return tuple(PassiveJoint(n, stiffness_n_m_per_rad, damping_n_m_s_per_rad) for n in FOOT_JOINTS)


def _fast_index(idx: np.ndarray):
    """A slice for a run of consecutive indices (a view: cheaper to read and write than
    the integer array), else the array itself."""
    idx = np.asarray(idx, dtype=int)
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0]) + idx.size)
    return idx


class _Dynamic:
    """Model, motion and torque laws of a dynamic run: validation and the Pinocchio side."""

    def __init__(self, model, motion, contact_frames, body_frame, actuation: Actuation, passive):
        from scipy.linalg.lapack import dposv  # here: scipy.linalg costs ~0.3 s to import

        self._dposv = dposv
        m = model.copy()  # the caller's model stays read-only (armature, gravity set here)
        m.gravity = pin.Motion(np.array([0.0, -G, 0.0]), np.zeros(3))
        self.model = m
        self.data = m.createData()
        _check_planar_root(m, self.data)
        self.motion = motion
        self.actuation = actuation
        self.nv = m.nv
        names = tuple(m.names[2:])
        self.joint_names = names
        vidx = {n: int(m.joints[m.getJointId(n)].idx_v) for n in names}
        motion_names = tuple(motion.joint_names)
        by_name: dict[str, PassiveJoint] = {}
        for pj in passive:
            if pj.name not in vidx:
                raise UnknownNameError("passive joint", pj.name, names)
            if pj.name in by_name:
                raise InputError("passive joint given twice", field="passive_joints", value=pj.name)
            if pj.name in motion_names:
                raise InputError(
                    f"joint '{pj.name}' is both in the motion and passive; drop it from one",
                    field=pj.name,
                    value=pj.name,
                )
            by_name[pj.name] = pj
        missing = [n for n in names if n not in motion_names and n not in by_name]
        if missing:
            raise InputError(
                f"the motion lacks model joint(s) {', '.join(missing)}; it has: "
                f"{', '.join(motion_names) or '(none)'} (or declare them passive_joints)",
                field=missing[0],
                value=missing,
            )
        ref = [n for n in names if n not in by_name]
        self.ref_names = tuple(ref)
        self.ref_columns = np.array([motion_names.index(n) for n in ref], dtype=int)
        self.ref_v = np.array([vidx[n] for n in ref], dtype=int)
        ref_pos = {n: i for i, n in enumerate(ref)}
        driven = ref if actuation.dynamic else []
        prescribed = [] if actuation.dynamic else ref
        self.driven_names = tuple(driven)
        self.prescribed_names = tuple(prescribed)
        self.passive_names = tuple(n for n in names if n in by_name)
        self.D_v = np.array([vidx[n] for n in driven], dtype=int)
        self.D_r = np.array([ref_pos[n] for n in driven], dtype=int)
        self.P_v = np.array([vidx[n] for n in prescribed], dtype=int)
        self.P_r = np.array([ref_pos[n] for n in prescribed], dtype=int)
        self.F_v = np.array([vidx[n] for n in self.passive_names], dtype=int)
        self.F_k = np.array([by_name[n].stiffness_n_m_per_rad for n in self.passive_names])
        self.F_c = np.array([by_name[n].damping_n_m_s_per_rad for n in self.passive_names])
        self.F_rest = np.array([by_name[n].rest_angle_rad for n in self.passive_names])
        self.U = np.sort(np.concatenate([np.arange(3), self.D_v, self.F_v])).astype(int)
        self.UU = np.ix_(self.U, self.U)
        self.free_names = tuple(n for n in names if n not in prescribed)
        self.free_v = np.array([vidx[n] for n in self.free_names], dtype=int)
        self.has_prescribed = bool(prescribed)
        self._P_v, self._P_r, self._F_v = (_fast_index(x) for x in (self.P_v, self.P_r, self.F_v))
        self.mass = _model_mass(m)
        self.contact_names = tuple(contact_frames)
        self.contacts = []  # (frame id, parent joint id, on the root)
        for fid in _frame_ids(m, contact_frames):
            jid = int(m.frames[fid].parentJoint)
            self.contacts.append((fid, jid, jid == 1))
        self.contact_joints = sorted({j for _, j, root in self.contacts if not root})
        self.loads = ContactLoads(m, self.contacts)
        # the torque laws and the contact loads in floats where the contact loads are the
        # planar closed forms' (the torques: the passive and driven joints' laws, a
        # feed-forward included)
        self._passive_rows = tuple(zip(self.F_v.tolist(), self.F_k.tolist(), self.F_c.tolist(),
                                       self.F_rest.tolist(), strict=True))
        self._driven_rows = ()
        self._float_torques = self._law_floats if self.loads.kinematics is not None else None
        self.contact_joint_set = frozenset(self.contact_joints)
        self.fext = pin.StdVec_Force()
        for _ in range(m.njoints):
            self.fext.append(pin.Force.Zero())
        self.body_id = _body_frame_id(m, body_frame)
        self._checked_motion = False
        self.external_forces = None
        self.last_external = []
        self.K = self.C = np.zeros(0)
        self.feedforward = False

    # -- the motion ---------------------------------------------------------------------

    def reference(self, times: np.ndarray):
        """(q_ref, v_ref, a_ref), each (n, n_ref), of the joints that follow the motion."""
        out = _motion_columns(self.motion, times, self.ref_columns, not self._checked_motion)
        self._checked_motion = True
        return out

    def posture(self, qr: np.ndarray, root=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Full q with the root at ``root``, motion joints at qr and passive at rest."""
        q = np.zeros(self.model.nq)
        q[:3] = root
        q[self.ref_v] = qr
        q[self.F_v] = self.F_rest
        return q

    def contact_points(self, q: np.ndarray) -> np.ndarray:
        """World (x, y) of every contact point at configuration q, (nc, 2)."""
        m, d = self.model, self.data
        pin.framesForwardKinematics(m, d, q)
        return np.array([d.oMf[fid].translation[:2] for fid, _, _ in self.contacts])

    # -- set-up at t_start ----------------------------------------------------------------

    def setup(self, t0: float) -> None:
        """Armature and damping, from the posture at t0."""
        m = self.model
        qr0, _, _ = self.reference(np.array([t0]))
        q0 = self.posture(qr0[0])
        com = pin.centerOfMass(m, self.data, q0)
        r2 = float(com[0] ** 2 + com[1] ** 2)
        act = self.actuation
        if self.free_names:
            arm = act.armature_kg_m2
            if arm is None:
                arm = DEFAULT_ARMATURE_OVER_MR2 * self.mass * r2
            values = per_joint_values(arm, self.free_names, "armature_kg_m2")
            m.armature[self.free_v] = m.armature[self.free_v] + values
            self.data = m.createData()
        M = pin.crba(m, self.data, q0)
        M = np.triu(M) + np.triu(M, 1).T
        if np.min(np.linalg.eigvalsh(M[np.ix_(self.U, self.U)])) <= 1e-12 * self.mass * max(r2, 1e-12):
            raise InputError(
                "the mass matrix of the free coordinates is singular (massless segments "
                "without rotor inertia); give armature_kg_m2 > 0",
                field="armature_kg_m2",
                value=act.armature_kg_m2,
            )
        self.armature = m.armature.copy()
        if self.driven_names:
            self.K = per_joint_values(act.stiffness, self.driven_names, "stiffness")
            if act.damping is None:
                self.C = act.damping_ratio * critical_damping(self.K, np.diag(M)[self.D_v])
            else:
                self.C = per_joint_values(act.damping, self.driven_names, "damping")
        self.feedforward = bool(act.feedforward and self.driven_names)
        self._driven_rows = tuple(zip(self.D_v.tolist(), self.D_r.tolist(), np.broadcast_to(
            self.K, self.D_v.shape).tolist(), np.broadcast_to(self.C, self.D_v.shape).tolist(),
            strict=True))
        self.qr0 = qr0[0]
        self.data_ff = m.createData()
        self.set_foot_pose(np.zeros(3))

    def set_foot_pose(self, root) -> None:
        """Root pose at which the feed-forward holds the foot (and the equilibrium search
        starts)."""
        self.root_guess = np.asarray(root, dtype=float).copy()
        self.q_ff = self.posture(self.qr0, self.root_guess)

    # -- the dynamics -------------------------------------------------------------------

    def _contact_loads(self, q, v, forces, aux, tau):
        """Contact forces at (q, v) after forward kinematics into tau or self.fext
        (:class:`avianid.simulate.multibody_contacts.ContactLoads`); aux receives
        (px, py, vt, f_t, f_n) per point."""
        self.loads(self.model, self.data, q, v, forces, aux, tau, self.fext,
                   planar=self.external_forces is None)

    def _feedforward(self, qr, vr, ar) -> np.ndarray:
        """Inverse-dynamics torques of the reference with the foot held at its start pose."""
        q = self.q_ff.copy()
        v = np.zeros(self.nv)
        a = np.zeros(self.nv)
        ref_v = self.ref_v
        q[ref_v], v[ref_v], a[ref_v] = qr, vr, ar
        return pin.rnea(self.model, self.data_ff, q, v, a)[self.D_v]

    def torques(self, q, v, qr, vr, ar) -> np.ndarray:
        """Joint torques of the torque laws, root entries zero: (nv,) at one state (q, v
        (nv,), the motion's qr, vr, ar then), or (n, nv) at n states (each argument with a
        leading axis of n)."""
        tau = np.zeros(np.shape(q))
        if self.driven_names:
            D, Dr = self.D_v, self.D_r
            ff = 0.0
            if self.feedforward:
                ff = (self._feedforward(qr, vr, ar) if np.ndim(q) == 1 else
                      np.array([self._feedforward(*ref) for ref in zip(qr, vr, ar, strict=True)]))
            tau[..., D] = drive_torque(qr[..., Dr], vr[..., Dr], q[..., D], v[..., D], self.K, self.C, ff)
        if self.passive_names:
            F = self._F_v
            tau[..., F] = passive_torque(q[..., F], v[..., F], self.F_k, self.F_c, self.F_rest)
        return tau

    def _law_floats(self, q, v, qr, vr, ar) -> list:
        """:meth:`torques` at one state in floats (the same laws on Python floats: for a few
        joints numpy's call overhead costs more than the arithmetic)."""
        qq, vv = q.tolist(), v.tolist()
        tau = [0.0] * self.nv
        if self._driven_rows:
            qrr, vrr = qr.tolist(), vr.tolist()
            ff = self._feedforward(qr, vr, ar).tolist() if self.feedforward else [0.0] * len(self._driven_rows)
            for n, (i, j, k, c) in enumerate(self._driven_rows):
                tau[i] = drive_torque(qrr[j], vrr[j], qq[i], vv[i], k, c, ff[n])
        for i, k, c, rest in self._passive_rows:
            tau[i] = passive_torque(qq[i], vv[i], k, c, rest)
        return tau

    def evaluate(self, q, v, qr, vr, ar, forces, aux):
        """Accelerations (nv,) at (q, v); q and v get the prescribed entries set in place."""
        m, d = self.model, self.data
        P_v, P_r = self._P_v, self._P_r
        if self.has_prescribed:
            q[P_v] = qr[P_r]
            v[P_v] = vr[P_r]
        planar = self.external_forces is None
        if planar and self._float_torques is not None:
            tau = np.array(self.loads.planar_torques(q, v, forces, aux, self._float_torques(q, v, qr, vr, ar)))
        else:
            tau = self.torques(q, v, qr, vr, ar)
            if self.loads.needs_forward_kinematics(planar):
                pin.forwardKinematics(m, d, q, v)
            self.loads(m, d, q, v, forces, aux, tau, self.fext, planar=planar)
            if not planar:
                self._add_external(q, v)
        if not self.has_prescribed:
            return pin.aba(m, d, q, v, tau, self.fext).copy()
        a = np.zeros(self.nv)
        a[P_v] = ar[P_r]
        r = pin.rnea(m, d, q, v, a, self.fext)
        M = pin.crba(m, d, q)
        # crba fills the upper triangle, which is all the Cholesky solve reads
        a[self.U] = self._dposv(M[self.UU], (tau - r)[self.U], lower=0)[1]
        return a

    def _add_external(self, q, v) -> None:
        """Add the external_forces callable's loads at (q, v) to self.fext (after the
        contact loads; its joints' previous external entries are replaced)."""
        ext = self.external_forces(q, v)
        if len(ext) != self.model.njoints:
            raise InputError(f"external_forces returned {len(ext)} forces, the model has "
                             f"{self.model.njoints} joints", field="external_forces")
        fext = self.fext
        contact = self.contact_joint_set
        items = []
        for j in range(1, self.model.njoints):
            f = ext[j]
            if not np.any(f.vector):
                if j not in contact:
                    fext[j] = pin.Force.Zero()
                continue
            fext[j] = fext[j] + f if j in contact else pin.Force(f.vector)
            items.append((j, f))
        self.last_external = items

    def external_force_world(self) -> np.ndarray:
        """Resultant (2,) [N] in the world frame of the last external loads (after
        evaluate(), whose forward kinematics place them)."""
        total = np.zeros(2)
        for j, f in self.last_external:
            total += self.data.oMi[j].act(f).linear[:2]
        return total

    def generalised_forces(self, q, v, a) -> np.ndarray:
        """rnea with the external forces of the last evaluate(): the generalised force each
        coordinate needs for accelerations a (the torque law's, for free joints)."""
        return pin.rnea(self.model, self.data, q, v, a, self.fext) - self.loads.contact_tau

    def static_residual(self, q, qr, forces) -> np.ndarray:
        """Generalised force balance at rest in posture q (rows y, pitch and free joints):
        gravity, contact springs and the torque laws with every velocity zero (qr: the
        reference angles)."""
        zero = np.zeros(self.nv)
        tau = np.zeros(self.nv)
        if self.driven_names:
            D, Dr = self.D_v, self.D_r
            tau[D] = self.K * (qr[Dr] - q[D])
            if self.feedforward:
                tau[D] += self._feedforward(qr, np.zeros_like(qr), np.zeros_like(qr))
        if self.passive_names:
            F = self.F_v
            tau[F] = passive_torque(q[F], 0.0, self.F_k, self.F_c, self.F_rest)
        pin.forwardKinematics(self.model, self.data, q, zero)
        for j, _ in self.last_external:  # statics: no external loads (still air at rest)
            self.fext[j] = pin.Force.Zero()
        self.last_external = []
        self._contact_loads(q, zero, forces, [], tau)
        r = pin.rnea(self.model, self.data, q, zero, zero, self.fext)
        rows = self.U[1:]
        return r[rows] - tau[rows]

