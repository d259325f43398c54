"""Radau IIA of order 5 (implicit, L-stable; :mod:`avianid.simulate.radau_iia`) with
error control, for stiff runs.

The free foot is light and sits on ground springs and dampers sized for the whole bird,
and the friction damper is stiff: eigenvalues reach 1e5-1e6 /s, which no explicit method
crosses in reasonable time.  The Newton matrix uses the exact Jacobian at each stage
(:mod:`avianid.simulate.multibody_jacobian`; forward differences where that does not
apply, with external forces, and then one Jacobian per step, reused); where some joints
are prescribed, the Newton systems are those of the free coordinates' states alone (the
prescribed states' rows and columns of the Jacobian are zero: the same iterates).  Contact switches
are the sign changes of the penetration and the unclamped normal force of each point
(:mod:`avianid.simulate.events_root`, from the kinematics alone): a trial step in which
one changes sign is redone to end just past it before its error test (or, when the
redo's own polynomial puts it just beyond its end, crosses it along that polynomial), and
the integration restarts there, so every step lies within one smooth piece of the
contact law.  A switch not seen that way (none seen in the bundled runs) is bisected on
the step's dense output to ``event_tolerance_s``.
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from .events_root import illinois
from .monitor import output_grid
from .radau_iia import RadauIIA, RadauIIAStageJacobians
from .switching import bisect_switch, contact_mode, loaded_mask, record_surface, record_transition
from .tables import _ReferenceTable
from .tolerances import table_step, tolerances


def initial_step(fun, t: float, y: np.ndarray, f: np.ndarray, rtol: float, atol: float,
                 h_max: float) -> float:
    """A first step [s] from (t, y) with derivative f for an error estimate of order 3
    (Hairer, Norsett & Wanner I, sec. II.4: the size at which an Euler step's change of f
    meets the tolerance); one evaluation of fun."""
    scale = atol + np.abs(y) * rtol
    d0 = float(np.sqrt(np.mean((y / scale) ** 2)))
    d1 = float(np.sqrt(np.mean((f / scale) ** 2)))
    h = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h = min(h, h_max)
    f1 = fun(t + h, y + h * f)
    d2 = float(np.sqrt(np.mean(((f1 - f) / scale) ** 2))) / h
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.25
    return min(100.0 * h, h1, h_max)


def radau(run, t0: float, t1: float, s0: np.ndarray) -> None:
    """Integrate a multibody run from s0 at t0 [s] to t1 [s] (outputs into run.mon).

    run: a :class:`avianid.simulate.multibody_run._MultibodyRun` (deriv, check_state,
    engine.reference)
    t0, t1: span [s]
    s0: the full state (q, v) (2 nv,)
    """
    st = run.settings
    mon = run.mon
    rtol, atol = tolerances(st, "radau")
    table = _ReferenceTable(run.engine, t0, t1, table_step(st, "radau"))
    cache: dict[float, tuple] = {}

    def ref_at(t: float):
        # the Newton iterations revisit the same stage times: one table lookup each
        r = cache.get(t)
        if r is None:
            if len(cache) > 256:
                cache.clear()
            r = cache[t] = table([t])[0]
        return r

    def prefetch(times) -> None:
        """The motion at a step's stage times, in one table lookup."""
        if len(cache) > 256:
            cache.clear()
        cache.update(zip(times.tolist(), table(times), strict=True))

    bd = mon.breakdown
    for key in ("stages", "jacobian", "contact_checks", "step_ends", "switch_location"):
        bd.setdefault(key, 0)

    def fun(t, s):
        bd["stages"] += 1
        return run.deriv(s, ref_at(t))

    def with_aux(t, s):
        aux = []
        return run.deriv(s, ref_at(t), aux), aux

    width = 0.25 * st.event_tolerance_s

    def locate(ta, ya, h, Q, u_max=1.0):
        """Just past the first contact switch on a trial step's polynomial (theta in
        [0, u_max]), or None."""
        def values(u):
            return run.switch_values(ya + np.array([u, u * u, u * u * u]) @ Q, ref_at(ta + u * h))

        ga = run.switch_values(ya, ref_at(ta))
        if ga is None:
            return None
        bd["switch_location"] += 1
        gb = values(1.0)
        best = None
        for j, (a, b) in enumerate(zip(ga, gb, strict=True)):
            if (a > 0.0) != (b > 0.0):
                _, hi = illinois(lambda u, j=j: values(u)[j], 0.0, 1.0, a, b, width / h)
                best = hi if best is None else min(best, hi)
        if best is None and u_max > 1.0:
            gc = values(u_max)
            for j, (b, c) in enumerate(zip(gb, gc, strict=True)):
                if (b > 0.0) != (c > 0.0):
                    _, hi = illinois(lambda u, j=j: values(u)[j], 1.0, u_max, b, c, width / h)
                    best = hi if best is None else min(best, hi)
        return None if best is None else ta + best * h

    def step_end(t, s):
        bd["step_ends"] += 1
        return with_aux(t, s)

    def aux_at(t, s):
        bd["contact_checks"] += 1
        return with_aux(t, s)[1]

    exact = run.has_exact_jacobian
    # the Newton systems on the free coordinates' states alone where the prescribed ones
    # are states too (their rows and columns of the Jacobian are zero)
    block = run.free_states if exact else None
    if block is not None and len(block) == len(s0):
        block = None

    def stage_jac(t, s):
        bd["jacobian"] += 1
        if block is not None:
            return run.jacobian_block(s, ref_at(t))
        return run.jacobian(s, ref_at(t))

    def jac(t, s):
        # forward differences with bounded steps (growing the step without limit for a
        # coordinate that has no effect, the root height in flight, would perturb it by
        # 1e300)
        ref = ref_at(t)
        bd["jacobian"] += s.size + 1
        f0 = run.deriv(s, ref)
        J = np.empty((s.size, s.size))
        step = 1e-8 * np.maximum(np.abs(s), 1e-2)
        for i in range(s.size):
            si = s.copy()
            si[i] += step[i]
            J[:, i] = (run.deriv(si, ref) - f0) / step[i]
        return J

    out_grid = output_grid(t0, t1, st.output_step_s)
    n_out = len(out_grid)
    t, s = t0, np.array(s0, dtype=float)
    mon.out_t.append(t0)
    mon.out_s.append(s.copy())
    i_out = 1
    bd["contact_checks"] += 1
    f, aux = with_aux(t, s)
    mon.check_contacts(t, aux)
    mon.track_peak(aux, t)
    mode, loaded = contact_mode(aux), loaded_mask(aux)
    h0 = min(st.max_step_s, 1e-4, t1 - t0)
    steps = 0
    stalled = 0
    eps = st.event_tolerance_s
    while t < t1:
        options = dict(rtol=rtol, atol=atol, max_step=st.max_step_s, first_step=max(min(h0, t1 - t), 1e-12),
                       f0=f, fun_end=step_end, locate=locate, event_width=st.event_tolerance_s)
        if exact:
            solver = RadauIIAStageJacobians(fun, stage_jac, t, s, t1, prefetch=prefetch, block=block,
                                            **options)
        else:
            solver = RadauIIA(fun, jac, t, s, t1, **options)
        restart = False
        while solver.status == "running":
            steps += 1
            if steps > st.max_steps:
                raise SimulationError(
                    f"more than {st.max_steps} steps; loosen rtol/atol or raise max_steps", time=solver.t
                )
            message = solver.step()
            if solver.status == "failed":
                raise SimulationError(
                    f"the implicit integrator failed ({message}); use softer gains,"
                    " a larger armature or looser tolerances",
                    time=solver.t,
                )
            ta, tb, sb = solver.t_old, solver.t, solver.y
            if not np.all(np.isfinite(sb)):
                mon.fail_nonfinite(tb)
            auxb = solver.end_extra  # the contact entries at the step's end
            dense = None
            if solver.cross_to is not None:
                # the step ends just short of a located switch: cross it on its polynomial
                dense = solver.dense_output()
                tb = min(solver.cross_to, t1)
                sb = dense(tb)
                bd["contact_checks"] += 1
                f, auxb = with_aux(tb, sb)
                restart = True
            elif contact_mode(auxb) != mode and solver.ended_at_switch:
                restart = True  # the step ends just past the switch it was redone to meet
                f = solver.f
            elif contact_mode(auxb) != mode:
                dense = solver.dense_output()
                def changed(x, dense=dense, mode=mode):
                    return contact_mode(aux_at(x, dense(x))) != mode

                _, hi = bisect_switch(changed, ta, tb, 0.25 * eps)
                tb, sb = hi, dense(hi)
                bd["contact_checks"] += 1
                f, auxb = with_aux(tb, sb)
                restart = True
            if i_out < n_out and out_grid[i_out] <= tb:
                # this step's samples on its polynomial, all at once (the last one, if at
                # the step's end, its state)
                j = int(np.searchsorted(out_grid, tb, side="right"))
                times = out_grid[i_out:j]
                rows = list(solver.dense_states(times))
                if times[-1] >= tb:
                    rows[-1] = sb.copy()
                mon.out_t.extend(times.tolist())
                mon.out_s.extend(rows)
                i_out = j
            new_loaded = loaded_mask(auxb)
            if new_loaded != loaded:
                record_transition(run, tb, sb, auxb)
                loaded = new_loaded
            if restart:
                record_surface(run, tb, sb, auxb)
            mon.check_contacts(tb, auxb)
            mon.track_peak(auxb, tb)
            run.check_state(tb, sb)
            if restart:
                # contact chatter would restart forever without advancing
                stalled = stalled + 1 if tb - t < 1e3 * eps else 0
                if stalled > 1000:
                    raise SimulationError(
                        "the contact mode chatters (1000 switches without "
                        "progress: a light free foot grazing the ground); use a larger "
                        "rotor inertia (Actuation(..., armature_kg_m2=...), e.g. 10x the "
                        "default), a softer contact or more damping",
                        time=tb,
                    )
                h_met = (solver.h_met if solver.ended_at_switch and solver.h_met
                         else solver.step_size or h0)
                t, s, mode = tb, sb, contact_mode(auxb)
                # the law changed: the step that met the switch may be too long for the
                # transient that follows it (a toe's impact on the light foot)
                h0 = min(h_met, initial_step(fun, t, s, f, rtol, atol, h_met))
                break
            t, s = tb, sb
        if not restart:
            break
    if mon.out_t[-1] < t1 - 1e-12:
        mon.out_t.append(t1)
        mon.out_s.append(s.copy())

