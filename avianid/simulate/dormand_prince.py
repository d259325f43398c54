"""Dormand-Prince 5(4) with error control and dense output, for the centroidal engine.

The contact-law switches (a contact point entering or leaving the ground, loading or
unloading: where the force is not smooth) are located as events on the dense output and
crossed within ``event_tolerance_s``, so no step straddles a force kink.  The switches are
the sign changes of two continuous functions per contact, computed from the dense state
without a dynamics evaluation (:mod:`avianid.simulate.events_root`): the penetration
-(y + r_y) and min(k delta + c delta', k delta) (the unclamped normal force, positive only
while penetrating); an Illinois root finder brackets the first one.  Contact laws without
``stiffness_n_per_m`` / ``damping_n_s_per_m`` fall back to bisection on the mode.
The counts of evaluations by purpose are kept in ``run.mon.breakdown`` (and returned as
``SimulationResult.evaluation_breakdown``).
A step straddling a switch is redone to end just before it; the redone step's dense
output, extended by at most ``event_tolerance_s``, then carries the state across (a
straddling step within ``event_tolerance_s`` of the switch does so when that fails).
The stages are hand-unrolled on the six root-state floats (the centroidal fast path;
two contacts fixed on the root use the written-out dynamics
:func:`avianid.simulate.centroidal._make_dynamics_two_fixed`); the prescribed whole-body
quantities come from a Hermite table (:mod:`avianid.simulate.tables`, one Horner row per
stage time); the output samples are evaluated after the loop, all steps at once.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationError
from .events_root import first_switch, switch_parameters
from .monitor import output_grid
from .switching import bisect_switch, contact_mode, loaded_mask, record_surface, record_transition
from .tables import _Table, fixed_contact_row, lerp_geometry
from .tolerances import table_step, tolerances


def dp5(run, t0: float, t1: float, s0: tuple) -> None:
    """Integrate a centroidal run from s0 at t0 [s] to t1 [s] (outputs into run.mon).

    run: a :class:`avianid.simulate.centroidal_run._CentroidalRun`
    t0, t1: span [s]
    s0: (x, y, theta, xdot, ydot, thetadot) [m, m, rad, m/s, m/s, rad/s]
    """
    st = run.settings
    f = getattr(run, "dynamics_fixed", None) or run.dynamics
    mon = run.mon
    geo_const = run.engine.geo_const
    table = _Table(run.engine, t0, t1, table_step(st, "dp5"))
    run.table = table
    c2, c3, c4, c5 = 0.2, 0.3, 0.8, 8.0 / 9.0
    a21 = 0.2
    a31, a32 = 3.0 / 40.0, 9.0 / 40.0
    a41, a42, a43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
    a51, a52, a53, a54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
    a61, a62, a63, a64, a65 = (
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    )
    b1, b3, b4, b5, b6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
    e1, e3, e4, e5, e6, e7 = (
        -71.0 / 57600.0,
        71.0 / 16695.0,
        -71.0 / 1920.0,
        17253.0 / 339200.0,
        -22.0 / 525.0,
        1.0 / 40.0,
    )
    rtol, atol = tolerances(st, "dp5")
    eps = st.event_tolerance_s
    out_grid = output_grid(t0, t1, st.output_step_s)
    n_out = len(out_grid)
    out_grid_list = out_grid.tolist()
    i_out = 0

    n_p = 10 + (4 * run.nc if geo_const is None else 0)
    nc = run.nc

    # fixed contacts: the ten whole-body columns by Horner's rule on plain floats (for five
    # stage times numpy's call overhead costs more than the arithmetic)
    row = fixed_contact_row(table) if geo_const is not None else None
    geo5 = (geo_const,) * 5

    def rows(times):
        if row is not None:
            return [row(t_) for t_ in times], [geo_const] * len(times)
        V = table.lookup(times)
        rows_ = V[:, :n_p].tolist()
        return (
            [r[:10] for r in rows_],
            [[r[10 + 4 * i : 14 + 4 * i] for i in range(nc)] for r in rows_],
        )

    pending = []  # accepted steps whose output samples are still to be evaluated
    pen_limit = mon.pen_limit
    bd = mon.breakdown
    for key in ("accepted", "rejected", "straddling", "event_location", "crossing", "initial"):
        bd.setdefault(key, 0)
    switch_law = switch_parameters(run.law)

    def evaluate_at(t: float, s):
        P, GEO = rows([t])
        aux = []
        k = f(*s, P[0], GEO[0], aux)
        mon.evaluations += 1
        return k, GEO[0], aux

    t = t0
    s = tuple(s0)
    k1, g1, aux1 = evaluate_at(t, s)
    bd["initial"] += 1
    mon.check_contacts(t, aux1)
    mon.track_peak(aux1, t)
    mode = contact_mode(aux1)
    loaded = loaded_mask(aux1)
    max_step, max_steps = st.max_step_s, st.max_steps
    h = min(max_step, 1e-4, t1 - t0)
    rejected = False  # the last attempt was rejected: the next step may not grow
    h_resume = None  # the step size to resume with after crossing a contact switch
    switch_at = None  # the located switch [s] that a redone step is to end just before

    def crossed(t_a, s_a, t_x, s_x, aux_x, t_event):
        """Bookkeeping of a crossing from (t_a, s_a) to (t_x, s_x): outputs in between on
        the linear interpolant, the transitions at t_event, the contact checks."""
        nonlocal i_out, loaded
        i_out = mon.emit_outputs_linear(t_a, s_a, t_x, s_x, out_grid, i_out)
        new_loaded = loaded_mask(aux_x)
        if new_loaded != loaded:
            record_transition(run, t_event, s_x, aux_x)
            loaded = new_loaded
        record_surface(run, t_event, s_x, aux_x)
        mon.check_contacts(t_x, aux_x)
        mon.track_peak(aux_x, t_x)

    attempts = 0
    while t < t1:
        attempts += 1
        if attempts > max_steps:
            raise SimulationError(
                f"more than {st.max_steps} step attempts; loosen rtol/atol or raise max_steps", time=t
            )
        h = min(h, max_step, t1 - t)
        if h < 1e-14 * max(1.0, abs(t)):
            raise SimulationError(
                "step size underflow: the dynamics are too stiff or "
                "singular here; use a softer contact or 'rk4' with a "
                "small dt_s",
                time=t,
            )
        t_end = t + h if t + h < t1 else t1
        if row is not None:
            P = (row(t + c2 * h), row(t + c3 * h), row(t + c4 * h), row(t + c5 * h), row(t_end))
            GEO = geo5
        else:
            P, GEO = rows((t + c2 * h, t + c3 * h, t + c4 * h, t + c5 * h, t_end))
        # stages written out on the six state components: list comprehensions over
        # zip() cost more than the dynamics evaluations themselves
        x, y, th, vx, vy, w = s
        K1 = k1
        p1, q1, r1, u1, v1, w1 = K1
        hc = h * a21
        K2 = f(
            x + hc * p1, y + hc * q1, th + hc * r1, vx + hc * u1, vy + hc * v1, w + hc * w1, P[0], GEO[0]
        )
        p2, q2, r2, u2, v2, w2 = K2
        c_1, c_2 = h * a31, h * a32
        K3 = f(
            x + c_1 * p1 + c_2 * p2,
            y + c_1 * q1 + c_2 * q2,
            th + c_1 * r1 + c_2 * r2,
            vx + c_1 * u1 + c_2 * u2,
            vy + c_1 * v1 + c_2 * v2,
            w + c_1 * w1 + c_2 * w2,
            P[1],
            GEO[1],
        )
        p3, q3, r3, u3, v3, w3 = K3
        c_1, c_2, c_3 = h * a41, h * a42, h * a43
        K4 = f(
            x + c_1 * p1 + c_2 * p2 + c_3 * p3,
            y + c_1 * q1 + c_2 * q2 + c_3 * q3,
            th + c_1 * r1 + c_2 * r2 + c_3 * r3,
            vx + c_1 * u1 + c_2 * u2 + c_3 * u3,
            vy + c_1 * v1 + c_2 * v2 + c_3 * v3,
            w + c_1 * w1 + c_2 * w2 + c_3 * w3,
            P[2],
            GEO[2],
        )
        p4, q4, r4, u4, v4, w4 = K4
        c_1, c_2, c_3, c_4 = h * a51, h * a52, h * a53, h * a54
        K5 = f(
            x + c_1 * p1 + c_2 * p2 + c_3 * p3 + c_4 * p4,
            y + c_1 * q1 + c_2 * q2 + c_3 * q3 + c_4 * q4,
            th + c_1 * r1 + c_2 * r2 + c_3 * r3 + c_4 * r4,
            vx + c_1 * u1 + c_2 * u2 + c_3 * u3 + c_4 * u4,
            vy + c_1 * v1 + c_2 * v2 + c_3 * v3 + c_4 * v4,
            w + c_1 * w1 + c_2 * w2 + c_3 * w3 + c_4 * w4,
            P[3],
            GEO[3],
        )
        p5, q5, r5, u5, v5, w5 = K5
        c_1, c_2, c_3, c_4, c_5 = h * a61, h * a62, h * a63, h * a64, h * a65
        K6 = f(
            x + c_1 * p1 + c_2 * p2 + c_3 * p3 + c_4 * p4 + c_5 * p5,
            y + c_1 * q1 + c_2 * q2 + c_3 * q3 + c_4 * q4 + c_5 * q5,
            th + c_1 * r1 + c_2 * r2 + c_3 * r3 + c_4 * r4 + c_5 * r5,
            vx + c_1 * u1 + c_2 * u2 + c_3 * u3 + c_4 * u4 + c_5 * u5,
            vy + c_1 * v1 + c_2 * v2 + c_3 * v3 + c_4 * v4 + c_5 * v5,
            w + c_1 * w1 + c_2 * w2 + c_3 * w3 + c_4 * w4 + c_5 * w5,
            P[4],
            GEO[4],
        )
        p6, q6, r6, u6, v6, w6 = K6
        c_1, c_3, c_4, c_5, c_6 = h * b1, h * b3, h * b4, h * b5, h * b6
        s_new = (
            x + c_1 * p1 + c_3 * p3 + c_4 * p4 + c_5 * p5 + c_6 * p6,
            y + c_1 * q1 + c_3 * q3 + c_4 * q4 + c_5 * q5 + c_6 * q6,
            th + c_1 * r1 + c_3 * r3 + c_4 * r4 + c_5 * r5 + c_6 * r6,
            vx + c_1 * u1 + c_3 * u3 + c_4 * u4 + c_5 * u5 + c_6 * u6,
            vy + c_1 * v1 + c_3 * v3 + c_4 * v4 + c_5 * v5 + c_6 * v6,
            w + c_1 * w1 + c_3 * w3 + c_4 * w4 + c_5 * w5 + c_6 * w6,
        )
        aux7 = []
        K7 = f(*s_new, P[4], GEO[4], aux7)
        mon.evaluations += 6
        p7, q7, r7, u7, v7, w7 = K7
        xn, yn, thn, vxn, vyn, wn = s_new
        # the error estimate, scaled per component, written out as the stages
        d1 = (e1 * p1 + e3 * p3 + e4 * p4 + e5 * p5 + e6 * p6 + e7 * p7) / (
            atol + rtol * max(abs(x), abs(xn)))
        d2 = (e1 * q1 + e3 * q3 + e4 * q4 + e5 * q5 + e6 * q6 + e7 * q7) / (
            atol + rtol * max(abs(y), abs(yn)))
        d3 = (e1 * r1 + e3 * r3 + e4 * r4 + e5 * r5 + e6 * r6 + e7 * r7) / (
            atol + rtol * max(abs(th), abs(thn)))
        d4 = (e1 * u1 + e3 * u3 + e4 * u4 + e5 * u5 + e6 * u6 + e7 * u7) / (
            atol + rtol * max(abs(vx), abs(vxn)))
        d5 = (e1 * v1 + e3 * v3 + e4 * v4 + e5 * v5 + e6 * v6 + e7 * v7) / (
            atol + rtol * max(abs(vy), abs(vyn)))
        d6 = (e1 * w1 + e3 * w3 + e4 * w4 + e5 * w5 + e6 * w6 + e7 * w7) / (
            atol + rtol * max(abs(w), abs(wn)))
        err = abs(h) * math.sqrt((d1 * d1 + d2 * d2 + d3 * d3 + d4 * d4 + d5 * d5 + d6 * d6) / 6.0)
        if not math.isfinite(err):
            bd["rejected"] += 6
            if not all(math.isfinite(v) for v in s):
                mon.fail_nonfinite(t)
            h *= 0.1
            rejected = True
            continue
        mode7 = contact_mode(aux7)
        Q = None
        if mode7 != mode:
            # a contact switch inside the step (whether or not the step passed the error
            # test: a kink inflates the error estimate): find it on the dense output
            bd["straddling"] += 6
            if h_resume is None:
                h_resume = h
            Q = _dense_coefficients((K1, K2, K3, K4, K5, K6, K7))
            bracket = None
            if switch_law is not None:
                bracket = first_switch(s, Q, h, g1, GEO[4], switch_law, 0.25 * eps)
            if bracket is None:
                bracket = _locate_dense(run, s, Q, h, mode, P[4], g1, GEO[4], eps)
            tau_l, tau_r = bracket
            if tau_r > eps:
                h = tau_l  # redo the step to end just before the switch
                switch_at = t + tau_r
                continue
            # the switch lies within eps of t: step across it along the dense output
            # (over <= eps the straddling step's interpolant is as good as any step)
            dt_cross = tau_r
            crossed_it = False
            while True:
                s_x = _dense_state(s, Q, h, dt_cross / h)
                kx, gx, auxx = evaluate_at(t + dt_cross, s_x)
                bd["crossing"] += 1
                if contact_mode(auxx) != mode:
                    crossed_it = True
                    break
                if dt_cross >= h or dt_cross >= _MAX_CROSSING_EVENT_WIDTHS * eps:
                    break
                dt_cross = min(h, 2.0 * dt_cross)
            if crossed_it:
                # this close to the step's start the polynomial is the Euler step from s to
                # well within the tolerance, unless the trial was beyond the stability bound
                # (its stages, and the switch it shows, its own error): then trust neither
                dev = max(abs(a - (b + dt_cross * d)) / (atol + rtol * max(abs(a), abs(b)))
                          for a, b, d in zip(s_x, s, k1, strict=True))
                crossed_it = dev <= 1.0
            if not crossed_it:
                # the mode does not change where this trial's polynomial put the switch, or
                # the polynomial is not to be trusted there: it carries nothing across;
                # retry with a shorter step, which locates the switch anew
                if h <= 64.0 * eps:
                    raise SimulationError("could not cross a contact switch; use 'rk4'", time=t)
                bd["rejected"] += 6
                h *= 0.25
                rejected = True
                continue
            t_x = t + dt_cross
            crossed(t, s, t_x, s_x, auxx, t + tau_r)
            t, s, k1, g1, aux1, mode = t_x, s_x, kx, gx, auxx, contact_mode(auxx)
            # the law is smooth again beyond the switch: resume with the step size that
            # met the switch rather than regrow from the tiny steps that located it
            h, h_resume = h_resume, None
            continue
        if err > 1.0:
            bd["rejected"] += 6
            h *= max(0.2, 0.9 * err**-0.2)
            rejected = True
            continue
        bd["accepted"] += 6
        # accepted, smooth step: outputs from the dense output
        j = i_out
        while j < n_out and out_grid_list[j] <= t_end:
            j += 1
        if j > i_out:
            # evaluated after the loop, all steps at once (see _fill_dense_outputs)
            times = out_grid_list[i_out:j]
            pending.append((len(mon.out_t), times, t, h, s + K1 + K3 + K4 + K5 + K6 + K7,
                            s_new if times[-1] >= t_end else None))
            mon.out_t.extend(times)
            mon.out_s.extend([None] * len(times))
            i_out = j
        fy = 0.0
        for entry in aux7:
            if entry[1] < -pen_limit:
                mon.check_contacts(t_end, aux7)
            fy += entry[4]
        if fy > mon.peak_fy:
            mon.peak_fy = fy
            mon.peak_fy_time = t_end
        run.check_energy(t_end, s_new, P[4])
        t_a, s_a = t, s
        t, s, k1, g1, aux1 = t_end, s_new, K7, GEO[4], aux7
        if switch_at is not None:
            ahead = switch_at - t_end
            switch_at = None
            if 0.0 <= ahead <= eps:
                # the redo ending just before a located switch: cross it on this step's
                # dense output extended by <= eps (no confirming step across it)
                Q = _dense_coefficients((K1, K2, K3, K4, K5, K6, K7))
                t_x = t_end + ahead
                s_x = _dense_state(s_a, Q, h, (t_x - t_a) / h)
                kx, gx, auxx = evaluate_at(t_x, s_x)
                bd["crossing"] += 1
                if contact_mode(auxx) != mode:
                    crossed(t_end, s_new, t_x, s_x, auxx, t_x)
                    t, s, k1, g1, aux1, mode = t_x, s_x, kx, gx, auxx, contact_mode(auxx)
                    h, h_resume = h_resume, None
                    rejected = False
                    continue
        fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err**-0.2))
        h *= min(fac, 1.0) if rejected else fac
        rejected = False
    _fill_dense_outputs(mon.out_s, pending)
    if not mon.out_t or mon.out_t[-1] < t1 - 1e-12:
        mon.out_t.append(t1)
        mon.out_s.append(s)


_MAX_CROSSING_EVENT_WIDTHS = 64.0
"""How far past a located switch (in event tolerances) a crossing may walk along the
straddling trial's dense output looking for the new contact mode before it gives that
polynomial up (the bundled runs cross within one or two tolerances)."""


def _fill_dense_outputs(out_s: list, pending: list) -> None:
    """Evaluate the deferred output samples on their steps' dense output, all at once.

    pending: per accepted step with samples, (index of its first sample in out_s, sample
    times [s], step start t [s], step h [s], start state and stages K1, K3, ..., K7 as
    one tuple of 42 floats, the step's end state if its last sample lies at the step's
    end else None)."""
    if not pending:
        return
    m = len(pending)
    counts = np.array([len(p[1]) for p in pending])
    step = np.repeat(np.arange(m), counts)
    t = np.array([p[2] for p in pending])
    h = np.array([p[3] for p in pending])
    SK = np.array([p[4] for p in pending], dtype=float)
    s = SK[:, :6]
    K = SK[:, 6:].reshape(m, 6, 6)  # (m, stage, component)
    Q = np.einsum("msj,sr->mjr", K, _DENSE_MATRIX)  # (m, 6, 4): powers u .. u^4
    times = np.array([x for p in pending for x in p[1]])
    u = (times - t[step]) / h[step]
    U = np.stack([u, u * u, u * u * u, (u * u) * (u * u)], -1)
    S = s[step] + h[step, None] * np.einsum("njr,nr->nj", Q[step], U)
    rows = S.tolist()
    k = 0
    for first, tms, _, _, _, s_end in pending:
        n = len(tms)
        out_s[first : first + n] = rows[k : k + n]
        if s_end is not None:
            out_s[first + n - 1] = s_end
        k += n


def _locate_dense(run, s, Q, h, mode, p, geo_a, geo_b, eps):
    """Bisect the dense output of the step [t, t + h] for the first mode change;
    returns the bracket (tau_l, tau_r) [s after t], width <= eps / 4."""
    f = run.dynamics
    moving = geo_a is not geo_b

    def mode_at(tau: float) -> int:
        u = tau / h
        st = _dense_state(s, Q, h, u)
        if moving:
            geo = lerp_geometry(geo_a, geo_b, u)
        else:
            geo = geo_a
        aux = []
        f(*st, p, geo, aux)
        run.mon.evaluations += 1
        run.mon.breakdown["event_location"] += 1
        return contact_mode(aux)

    return bisect_switch(lambda tau: mode_at(tau) != mode, 0.0, h, 0.25 * eps)



# Dormand-Prince dense output (Shampine 1986), as in scipy's RK45: the state at t + u h is
# s + h * sum_i K_i (P_i1 u + P_i2 u^2 + P_i3 u^3 + P_i4 u^4).
_DP_DENSE = (
    (1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432),
    (0.0, 0.0, 0.0, 0.0),
    (0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799),
    (0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072),
    (0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632),
    (0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844),
    (0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423),
)


# the rows of _DP_DENSE for K1, K3, ..., K7 (K2's is zero), as an array
_DENSE_MATRIX = np.array([_DP_DENSE[i] for i in (0, 2, 3, 4, 5, 6)])


def _dense_coefficients(K):
    """Q (6 rows of 4, nested lists) with Q[j][r] = sum_i K_i[j] P[i][r] (P: _DP_DENSE,
    whose second row is zero).  Plain floats: for one step numpy's call overhead costs
    more than the arithmetic."""
    (p11, p12, p13, p14), _, (_, p32, p33, p34), (_, p42, p43, p44), (_, p52, p53, p54), \
        (_, p62, p63, p64), (_, p72, p73, p74) = _DP_DENSE
    K1, _, K3, K4, K5, K6, K7 = K
    return [
        [k1 * p11,
         k1 * p12 + k3 * p32 + k4 * p42 + k5 * p52 + k6 * p62 + k7 * p72,
         k1 * p13 + k3 * p33 + k4 * p43 + k5 * p53 + k6 * p63 + k7 * p73,
         k1 * p14 + k3 * p34 + k4 * p44 + k5 * p54 + k6 * p64 + k7 * p74]
        for k1, k3, k4, k5, k6, k7 in zip(K1, K3, K4, K5, K6, K7, strict=True)
    ]


def _dense_state(s, Q, h, u: float):
    """State at fraction u of the step; Q as a nested list."""
    u2 = u * u
    return tuple(
        si + h * (q[0] * u + q[1] * u2 + q[2] * u2 * u + q[3] * u2 * u2) for si, q in zip(s, Q, strict=True)
    )

