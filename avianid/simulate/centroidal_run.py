"""One integration of the centroidal engine: state (x, y, theta, xdot, ydot, thetadot) as
six floats, its fast RK4 path, the contact-switch hooks and the result assembly.

The RK4 loop here is hand-unrolled on the six state components (tuples and list
comprehensions would cost more than the dynamics evaluations themselves); it shares the
contact switching (:mod:`avianid.simulate.switching`) and the bookkeeping
(:mod:`avianid.simulate.monitor`) with every other integrator.
"""

from __future__ import annotations

import math

import numpy as np

from ..conventions import ROOT_COORDINATES, G
from ..dynamics.contact import ContactLaw, forces_on_floats
from .centroidal import _Engine, _make_dynamics, _make_dynamics_two_fixed, _Prescribed
from .monitor import start_run
from .planar_centroidal import world_com
from .result import assemble_result, ground_wrench
from .switching import watch_fixed_step
from .tables import lerp_geometry


class _CentroidalRun:
    """One integration of the centroidal engine (the :class:`SwitchingRun` of it)."""

    ADAPTIVE_METHOD = "dp5"

    def __init__(self, engine: _Engine, law: ContactLaw, settings, toe_length: float):
        start_run(self, engine, law, settings, toe_length)
        self.nc = len(engine.contact_ids)
        # the integrators' (floats, the law's float kernel) and the output pass's (arrays)
        self.dynamics = _make_dynamics(engine.mass, forces_on_floats(law))
        self.dynamics_arrays = _make_dynamics(engine.mass, law.forces)
        # two contacts fixed on the root (the bundled birds' toes): the loop written out
        geo = engine.geo_const
        self.dynamics_fixed = (_make_dynamics_two_fixed(engine.mass, forces_on_floats(law), geo)
                               if geo is not None and len(geo) == 2 else None)
        self.table = None  # the Hermite table, when an adaptive integrator built one
        self.fast_paths = {"rk4": rk4_unrolled}
        self._rk4_nodes = None

    # -- what switching and the integrators use --------------------------------------

    def pitch_rate(self, s) -> float:
        return s[5]

    def frozen_state(self, s) -> tuple:
        return tuple(float(v) for v in s)

    def contacts_between(self, sa, sb, u: float, j: int):
        """RK4 step from node j - 2 to j: state linear in u, contact geometry too (moving
        contacts), the whole-body quantities those of node j (O(h^2), like the step)."""
        P, GEO = self._rk4_nodes
        geo_const = self.engine.geo_const
        p = P[j]
        geo_a = GEO[j - 2] if GEO is not None else geo_const
        geo_b = geo_const if GEO is None else GEO[j]
        s = [a + u * (b - a) for a, b in zip(sa, sb, strict=True)]
        if geo_a is not geo_b:
            geo = lerp_geometry(geo_a, geo_b, u)
        else:
            geo = geo_a
        aux = []
        self.dynamics(*s, p, geo, aux)
        self.mon.evaluations += 1
        return s, aux

    def check_energy(self, t: float, s, p) -> None:
        """SimulationError if the kinetic energy at state s (p: whole-body row) runs away."""
        x, y, th, vx, vy, w = s
        cx, cy, cdx, cdy = p[0], p[1], p[2], p[3]
        C, S = math.cos(th), math.sin(th)
        cwx, cwy = C * cx - S * cy, S * cx + C * cy
        gx = vx - w * cwy + C * cdx - S * cdy
        gy = vy + w * cwx + S * cdx + C * cdy
        ke = 0.5 * self.engine.mass * (gx * gx + gy * gy) + 0.5 * p[6] * w * w
        self.mon.check_kinetic_energy(t, ke, " or a softer contact")

    # -- results --------------------------------------------------------------------

    def result(self, t0: float, s0: tuple, rear: int, front: int, wall0: float):
        eng = self.engine
        t_out = np.array(self.mon.out_t)
        S = np.array(self.mon.out_s, dtype=float).reshape(-1, 6)
        keep = np.concatenate([[True], np.diff(t_out) > 0])
        t_out, S = t_out[keep], S[keep]
        if self.table is None:
            pre = eng.prescribed(t_out, body=True)
        else:
            p, geo, body = self.table.all_at(t_out)
            if geo is None:
                geo = np.broadcast_to(np.array(eng.geo_const), (len(t_out), self.nc, 4))
            qj, vj, _ = eng.joint_motion(t_out)
            pre = _Prescribed(p=p, geo=geo, qj=qj, vj=vj, body=body)
        series = self.series(t_out, S, pre)
        # contact flags at t_start, from the initial state
        pre0 = eng.prescribed(np.array([t0]))
        aux0 = []
        geo0 = eng.geo_const if eng.geo_const is not None else [tuple(r) for r in pre0.geo[0]]
        self.dynamics(*s0, tuple(pre0.p[0]), geo0, aux0)

        def take_off_figures(s_to, t_to):
            pre = eng.prescribed(np.array([t_to]), body=True)
            cx, cy, cdx, cdy = pre.p[0, :4]
            x, y, th, vx, vy, w = s_to
            C, Sn = math.cos(th), math.sin(th)
            gx = vx - w * (Sn * cx + C * cy) + C * cdx - Sn * cdy
            gy = vy + w * (C * cx - Sn * cy) + Sn * cdx + C * cdy
            to = dict(speed=math.hypot(gx, gy), angle=math.degrees(math.atan2(gy, gx)), pitch=None,
                      rate=None)
            if pre.body is not None:
                to["pitch"] = math.degrees(th + pre.body[0, 0])
                to["rate"] = math.degrees(w + pre.body[0, 1])
            return to

        return assemble_result(self.mon, t_out, series, aux0, rear, front, wall0, take_off_figures,
                               ROOT_COORDINATES + eng.joint_names, eng.mass)

    def series(self, t_out: np.ndarray, S: np.ndarray, pre: _Prescribed) -> dict:
        """All time series at the output samples (vectorised over samples)."""
        eng = self.engine
        p = tuple(pre.p[:, j] for j in range(10))
        geo = [tuple(pre.geo[:, i, j] for j in range(4)) for i in range(self.nc)]
        aux = []
        x, y, th, vx, vy, w = (S[:, j] for j in range(6))
        acc = self.dynamics_arrays(x, y, th, vx, vy, w, p, geo, aux, cos=np.cos, sin=np.sin)
        n = len(t_out)
        bcast = np.broadcast_to
        pos = np.stack([np.stack([bcast(a[0], (n,)), bcast(a[1], (n,))], -1) for a in aux], 1)
        force = np.stack([np.stack([bcast(a[3], (n,)), bcast(a[4], (n,))], -1) for a in aux], 1)
        grf, moment, cop, ang = ground_wrench(pos, force, eng.mass, self.settings.min_force_over_weight)
        com, com_v = world_com(x, y, th, vx, vy, w, pre.p[:, 0:2], pre.p[:, 2:4])
        com_a = grf / eng.mass + np.array([0.0, -G])
        q = np.concatenate([S[:, :3], pre.qj], axis=1)
        v = np.concatenate([S[:, 3:], pre.vj], axis=1)
        body = th + pre.body[:, 0] if pre.body is not None else np.full(n, np.nan)
        return dict(
            t=t_out,
            q=q,
            v=v,
            root_acceleration=np.stack([np.asarray(acc[3]), np.asarray(acc[4]), np.asarray(acc[5])], -1),
            com_position=com,
            com_velocity=com_v,
            com_acceleration=com_a,
            contact_position=pos,
            contact_force=force,
            grf=grf,
            grf_moment_origin=moment,
            cop_x=cop,
            acceleration_angle=ang,
            foot_pitch=np.array(th),
            body_pitch=body,
        )


def rk4_unrolled(run: _CentroidalRun, t0: float, t1: float, s0: tuple) -> None:
    """Classical fixed-step RK4 on the six root-state floats (the centroidal fast path of
    :func:`avianid.simulate.integrators.rk4`: same steps, same checks, same outputs)."""
    st = run.settings
    n_steps = max(1, math.ceil((t1 - t0) / st.dt_s - 1e-9))
    h = (t1 - t0) / n_steps
    grid = t0 + 0.5 * h * np.arange(2 * n_steps + 1)
    grid[-1] = t1
    pre = run.engine.prescribed(grid)
    P = pre.p.tolist()
    geo_const = run.engine.geo_const
    GEO = None if geo_const is not None else pre.geo.tolist()
    dec = max(1, int(round(st.output_step_s / h)))
    f = run.dynamics_fixed or run.dynamics  # two contacts fixed on the root: written out
    hh = 0.5 * h
    h6 = h / 6.0
    x, y, th, vx, vy, w = s0
    prev_mask = None
    prev_s = None
    pen_prev = aux_prev = None
    mon = run.mon
    check = mon.check_contacts
    track = mon.track_peak
    run._rk4_nodes = (P, GEO)
    for n in range(n_steps + 1):
        j = 2 * n
        pa = P[j]
        ga = geo_const if GEO is None else GEO[j]
        t = t0 + n * h if n < n_steps else t1
        if not math.isfinite(x + y + th + vx + vy + w):
            mon.fail_nonfinite(t)
        aux = []
        k1 = f(x, y, th, vx, vy, w, pa, ga, aux)
        check(t, aux)
        track(aux, t)
        prev_mask, pen_prev = watch_fixed_step(run, t, h, prev_s, (x, y, th, vx, vy, w), aux, aux_prev,
                                               prev_mask, pen_prev, j)
        aux_prev = aux
        if n % dec == 0 or n == n_steps:
            mon.out_t.append(t)
            mon.out_s.append((x, y, th, vx, vy, w))
            run.check_energy(t, (x, y, th, vx, vy, w), pa)
        if n == n_steps:
            break
        prev_s = (x, y, th, vx, vy, w)
        pb = P[j + 1]
        pc = P[j + 2]
        gb = geo_const if GEO is None else GEO[j + 1]
        gc = geo_const if GEO is None else GEO[j + 2]
        a1, b1, c1, d1, e1, f1 = k1
        a2, b2, c2, d2, e2, f2 = f(
            x + hh * a1, y + hh * b1, th + hh * c1, vx + hh * d1, vy + hh * e1, w + hh * f1, pb, gb
        )
        a3, b3, c3, d3, e3, f3 = f(
            x + hh * a2, y + hh * b2, th + hh * c2, vx + hh * d2, vy + hh * e2, w + hh * f2, pb, gb
        )
        a4, b4, c4, d4, e4, f4 = f(
            x + h * a3, y + h * b3, th + h * c3, vx + h * d3, vy + h * e3, w + h * f3, pc, gc
        )
        x += h6 * (a1 + 2.0 * (a2 + a3) + a4)
        y += h6 * (b1 + 2.0 * (b2 + b3) + b4)
        th += h6 * (c1 + 2.0 * (c2 + c3) + c4)
        vx += h6 * (d1 + 2.0 * (d2 + d3) + d4)
        vy += h6 * (e1 + 2.0 * (e2 + e3) + e4)
        w += h6 * (f1 + 2.0 * (f2 + f3) + f4)
    mon.evaluations += 4 * n_steps + 1

