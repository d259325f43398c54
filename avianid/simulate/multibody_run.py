"""One integration of the multibody engine: state the full (q, v) as a numpy array, the
contact-switch hooks and the result assembly.  Its integrators are the generic ones of
:mod:`avianid.simulate.integrators` (RK4) and :mod:`avianid.simulate.radau`."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..conventions import ROOT_COORDINATES, G
from ..dynamics.actuation import tracking_error_summary
from ..dynamics.contact import ContactLaw, forces_on_floats
from .events_root import switch_parameters
from .monitor import start_run
from .multibody import _Dynamic
from .multibody_jacobian import analytic_jacobian
from .planar_centroidal import planar_centroidal, planar_tree, world_com
from .result import assemble_result, ground_wrench


class _MultibodyRun:
    """One integration of a multibody run (the :class:`SwitchingRun` of it)."""

    ADAPTIVE_METHOD = "radau"

    def __init__(self, dyn: _Dynamic, law: ContactLaw, settings, toe_length: float):
        start_run(self, dyn, law, settings, toe_length)
        self.nc = len(dyn.contacts)
        self.fast_paths = {}
        self.forces = forces_on_floats(law)  # per state, on floats
        self.forces_arrays = law.forces  # the output samples at once
        nv = dyn.nv
        self.nv = nv
        self.ke_data = dyn.model.createData()
        self._nodes = None
        self._jacobian = analytic_jacobian(dyn, law)
        self.switch_law = switch_parameters(law)
        self.switch_data = dyn.model.createData()
        self.vectorised_output = dyn._float_torques is not None and dyn.external_forces is None
        """Whether :meth:`result` takes the output samples at once (:meth:`_samples_at_once`)."""

    def switch_values(self, s: np.ndarray, ref) -> list[float] | None:
        """[g_pen, g_load] per contact point at state s (the motion's ref then), whose signs
        are the contact mode (:mod:`avianid.simulate.events_root`), or None for a contact
        law that is not a spring-damper.  Kinematics only: no dynamics evaluation."""
        if self.switch_law is None:
            return None
        dyn = self.engine
        m, d = dyn.model, self.switch_data
        nv = self.nv
        q = s[:nv].copy()
        v = s[nv:].copy()
        if dyn.has_prescribed:
            q[dyn._P_v] = ref[0][dyn._P_r]
            v[dyn._P_v] = ref[1][dyn._P_r]
        k, c = self.switch_law
        out = []
        if dyn.loads.kinematics is not None:  # closed forms on a planar chain
            for _, py, _, vy in dyn.loads.kinematics(q, v)[0]:
                out.append(-py)
                out.append(min(k * -py + c * -vy, k * -py))
            return out
        pin.forwardKinematics(m, d, q, v)
        lwa = pin.LOCAL_WORLD_ALIGNED
        for fid, _, _ in dyn.contacts:
            pen = -float(pin.updateFramePlacement(m, d, fid).translation[1])
            rate = -float(pin.getFrameVelocity(m, d, fid, lwa).linear[1])
            out.append(pen)
            out.append(min(k * pen + c * rate, k * pen))
        return out

    @property
    def has_exact_jacobian(self) -> bool:
        """Whether :meth:`jacobian` gives the exact Jacobian (else None)."""
        return self._jacobian is not None

    def jacobian(self, s: np.ndarray, ref):
        """(ds/dt, its exact Jacobian d(ds/dt)/ds (2 nv, 2 nv)) at state s
        (:mod:`.multibody_jacobian`), or None where that does not apply (external forces,
        another joint type or contact law)."""
        if self._jacobian is None:
            return None
        f, (q, v, a, aux) = self._evaluated(s, ref)
        return f, self._jacobian(q, v, a, aux)

    @property
    def free_states(self) -> np.ndarray | None:
        """The states (q_U, v_U) of the free coordinates, the only rows and columns of the
        exact Jacobian that can be nonzero (the engine overwrites the prescribed ones), or
        None where there is no exact Jacobian."""
        return None if self._jacobian is None else self._jacobian.free_states

    def jacobian_block(self, s: np.ndarray, ref):
        """(ds/dt, d(ds/dt)_K/ds_K) with K = :attr:`free_states`: :meth:`jacobian` without
        its zero rows and columns."""
        f, (q, v, a, aux) = self._evaluated(s, ref)
        return f, self._jacobian.block(q, v, a, aux)

    def _evaluated(self, s, ref, aux=None):
        """(ds/dt, (q, v, a, aux)) at state s: the engine's evaluation, counted; aux (a new
        list if None) receives the contact entries."""
        nv = self.nv
        q = s[:nv].copy()
        v = s[nv:].copy()
        aux = [] if aux is None else aux
        a = self.engine.evaluate(q, v, ref[0], ref[1], ref[2], self.forces, aux)
        self.mon.evaluations += 1
        return np.concatenate((v, a)), (q, v, a, aux)

    def deriv(self, s: np.ndarray, ref, aux=None) -> np.ndarray:
        """ds/dt (2 nv,) at state s; ref: (q_ref, v_ref, a_ref) of the motion then; aux, if
        a list, receives the contact entries."""
        return self._evaluated(s, ref, aux)[0]

    # -- what switching and the integrators use --------------------------------------

    def pitch_rate(self, s) -> float:
        return s[self.nv + 2]

    def frozen_state(self, s) -> np.ndarray:
        return np.array(s, dtype=float)

    def nodes(self, grid: np.ndarray) -> list:
        """The motion's (q_ref, v_ref, a_ref) at the fixed-step grid nodes."""
        QR, VR, AR = self.engine.reference(grid)
        self._nodes = [(QR[j], VR[j], AR[j]) for j in range(len(grid))]
        return self._nodes

    def contacts_between(self, sa, sb, u: float, j: int):
        """State and motion linear in u between nodes j - 2 and j."""
        ra, rb = self._nodes[j - 2], self._nodes[j]
        s = sa + u * (sb - sa)
        ref = tuple(x + u * (y - x) for x, y in zip(ra, rb, strict=True))
        aux = []
        self.deriv(s, ref, aux)
        return s, aux

    def check_state(self, t: float, s: np.ndarray) -> None:
        """SimulationError if s is not finite or the kinetic energy runs away."""
        if not np.all(np.isfinite(s)):
            self.mon.fail_nonfinite(t)
        nv = self.nv
        ke = pin.computeKineticEnergy(self.engine.model, self.ke_data, s[:nv], s[nv:])
        self.mon.check_kinetic_energy(t, ke, ", a larger armature or softer gains")

    # -- results --------------------------------------------------------------------

    def _kinematics_at(self, q, v):
        """(CoM position (2,), CoM velocity (2,), body pitch, body pitch rate) at (q, v)."""
        dyn = self.engine
        m, d = dyn.model, dyn.data
        pin.centerOfMass(m, d, q, v)
        com = d.com[0][:2].copy()
        vcom = d.vcom[0][:2].copy()
        if dyn.body_id is None:
            return com, vcom, math.nan, math.nan
        pin.updateFramePlacement(m, d, dyn.body_id)
        R = d.oMf[dyn.body_id].rotation
        rate = pin.getFrameVelocity(m, d, dyn.body_id, pin.LOCAL_WORLD_ALIGNED).angular[2]
        return com, vcom, math.atan2(R[1, 0], R[0, 0]), float(rate)

    def _kinematics_all(self, Q: np.ndarray, V: np.ndarray):
        """(CoM positions (n, 2), CoM velocities (n, 2), body pitch (n,)) at the states
        (Q, V) (n, nv): for a planar tree all at once from planar kinematics
        (:func:`avianid.simulate.planar_centroidal.planar_centroidal`, the root at rest,
        then moved by the root's state: G = r + R(theta) c, G' = r' + omega z x R c + R c'),
        else sample by sample (:meth:`_kinematics_at`)."""
        dyn = self.engine
        n = len(Q)
        frames = [] if dyn.body_id is None else [dyn.body_id]
        tree = planar_tree(dyn.model, frames)
        if tree is None:
            com, com_v, body = np.empty((n, 2)), np.empty((n, 2)), np.empty(n)
            for k in range(n):
                com[k], com_v[k], body[k], _ = self._kinematics_at(Q[k], V[k])
            return com, com_v, body
        P, fr = planar_centroidal(tree, Q[:, 3:], V[:, 3:], np.zeros_like(Q[:, 3:]))
        com, com_v = world_com(*Q[:, :3].T, *V[:, :3].T, P[:, 0:2], P[:, 2:4])
        if dyn.body_id is None:
            return com, com_v, np.full(n, math.nan)
        a = Q[:, 2] + fr[:, 0, 4]
        return com, com_v, np.arctan2(np.sin(a), np.cos(a))

    def _samples(self, S, QR, VR, AR):
        """(q, v, root accelerations, contact positions (n, nc, 2), contact forces, joint
        torques, external force) at the output states S (n, 2 nv) with the motion's
        (QR, VR, AR) then, one evaluation each."""
        dyn = self.engine
        nv, n, nc = self.nv, len(S), self.nc
        q_all = np.empty((n, nv))
        v_all = np.empty((n, nv))
        root_acc = np.empty((n, 3))
        pos = np.empty((n, nc, 2))
        force = np.empty((n, nc, 2))
        torque = np.empty((n, nv - 3))
        external = np.zeros((n, 2))
        for k in range(n):
            q = S[k, :nv].copy()
            v = S[k, nv:].copy()
            aux = []
            a = dyn.evaluate(q, v, QR[k], VR[k], AR[k], self.forces, aux)
            if dyn.external_forces is not None:
                external[k] = dyn.external_force_world()
            torque[k] = dyn.generalised_forces(q, v, a)[3:]
            q_all[k], v_all[k], root_acc[k] = q, v, a[:3]
            for i, (px, py, _, ft, fn) in enumerate(aux):
                pos[k, i] = (px, py)
                force[k, i] = (ft, fn)
        return q_all, v_all, root_acc, pos, force, torque, external

    def _samples_at_once(self, S, QR, VR, AR):
        """:meth:`_samples` for the engine's float path (planar closed forms, the torque
        laws of driven and passive joints, no external forces): the torque
        laws and contact loads on all samples at once, then per sample only RNEA and CRBA;
        the free accelerations from one stacked solve, the joint torques
        rnea(q, v, a) = rnea(q, v, a_P) + M[:, U] a_U."""
        dyn = self.engine
        m, d = dyn.model, dyn.data
        nv, n = self.nv, len(S)
        Q = S[:, :nv].copy()
        V = S[:, nv:].copy()
        Q[:, dyn._P_v] = QR[:, dyn._P_r]
        V[:, dyn._P_v] = VR[:, dyn._P_r]
        base = dyn.torques(Q, V, QR, VR, AR)
        tau, contact, aux = dyn.loads.planar_torques_arrays(Q, V, self.forces_arrays, base)
        A = np.zeros((n, nv))
        A[:, dyn._P_v] = AR[:, dyn._P_r]
        R = np.empty((n, nv))
        M = np.empty((n, nv, nv))
        for k in range(n):
            R[k] = pin.rnea(m, d, Q[k], V[k], A[k], dyn.fext)
            M[k] = pin.crba(m, d, Q[k])
        M = np.triu(M) + np.swapaxes(np.triu(M, 1), 1, 2)  # crba fills the upper triangle
        U = dyn.U
        MU = M[:, U][:, :, U]
        A[:, U] = np.linalg.solve(MU, (tau - R)[:, U, None])[:, :, 0]
        torque = (R + np.einsum("kij,kj->ki", M[:, :, U], A[:, U]) - contact)[:, 3:]
        pos = np.stack([np.stack((px, py), axis=-1) for px, py, _, _, _ in aux], axis=1)
        force = np.stack([np.stack((ft, fn), axis=-1) for _, _, _, ft, fn in aux], axis=1)
        return Q, V, A[:, :3].copy(), pos, force, torque, np.zeros((n, 2))

    def result(self, t0: float, s0, rear: int, front: int, wall0: float):
        dyn = self.engine
        nv = self.nv
        t_out = np.array(self.mon.out_t)
        S = np.array(self.mon.out_s, dtype=float).reshape(-1, 2 * nv)
        keep = np.concatenate([[True], np.diff(t_out) > 0])
        t_out, S = t_out[keep], S[keep]
        QR, VR, AR = dyn.reference(t_out)
        if self.vectorised_output:
            q_all, v_all, root_acc, pos, force, torque, external = self._samples_at_once(S, QR, VR, AR)
        else:
            q_all, v_all, root_acc, pos, force, torque, external = self._samples(S, QR, VR, AR)
        com, com_v, body = self._kinematics_all(q_all, v_all)
        grf, moment, cop, ang = ground_wrench(pos, force, dyn.mass, self.settings.min_force_over_weight)
        com_a = (grf + external) / dyn.mass + np.array([0.0, -G])
        series = dict(
            t=t_out,
            q=q_all,
            v=v_all,
            root_acceleration=root_acc,
            com_position=com,
            com_velocity=com_v,
            com_acceleration=com_a,
            contact_position=pos,
            contact_force=force,
            grf=grf,
            grf_moment_origin=moment,
            cop_x=cop,
            acceleration_angle=ang,
            foot_pitch=q_all[:, 2].copy(),
            body_pitch=body,
        )
        qr0, vr0, ar0 = dyn.reference(np.array([t0]))
        aux0 = []
        self.deriv(np.asarray(s0, dtype=float), (qr0[0], vr0[0], ar0[0]), aux0)
        self.mon.evaluations -= 1  # not an integration step

        def take_off_figures(s_to, t_to):
            q, v = s_to[:nv].copy(), s_to[nv:].copy()
            qr, vr, _ = dyn.reference(np.array([t_to]))
            q[dyn.P_v], v[dyn.P_v] = qr[0, dyn.P_r], vr[0, dyn.P_r]
            _, vg, pitch, rate = self._kinematics_at(q, v)
            to = dict(speed=math.hypot(vg[0], vg[1]), angle=math.degrees(math.atan2(vg[1], vg[0])),
                      pitch=None, rate=None)
            if dyn.body_id is not None:
                to["pitch"] = math.degrees(pitch)
                to["rate"] = math.degrees(rate)
            return to

        err = QR[:, dyn.D_r] - q_all[:, dyn.D_v]

        def tracking(t_to):
            rms, emax = tracking_error_summary(t_out, err, t_to)
            return dict(actuation=dyn.actuation.mode, tracking_rms_deg=rms, tracking_max_deg=emax)

        return assemble_result(self.mon, t_out, series, aux0, rear, front, wall0, take_off_figures,
                               ROOT_COORDINATES + dyn.joint_names, dyn.mass, summary_extra=tracking,
                               result_extra=dict(driven_joints=dyn.driven_names, tracking_error=err,
                                                 passive_joints=dyn.passive_names, joint_torque=torque))
