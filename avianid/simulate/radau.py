"""Radau IIA of order 5 (scipy; implicit, L-stable) with error control, for stiff runs.

The free foot is light and sits on ground springs and dampers sized for the whole bird,
and the friction damper is stiff: eigenvalues reach 1e5-1e6 /s, which no explicit method
crosses in reasonable time.  Contact switches are located on the dense output of the step
in which the contact mode changes (bisection to ``event_tolerance_s``) and the integration
restarts just after each one, so every step lies within one smooth piece of the contact
law.
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from .monitor import output_grid
from .switching import bisect_switch, contact_mode, loaded_mask, record_surface, record_transition
from .tables import _ReferenceTable
from .tolerances import table_step, tolerances


def radau(run, t0: float, t1: float, s0: np.ndarray) -> None:
    """Integrate a multibody run from s0 at t0 [s] to t1 [s] (outputs into run.mon).

    run: a :class:`avianid.simulate.multibody_run._MultibodyRun` (deriv, check_state,
    engine.reference)
    t0, t1: span [s]
    s0: the full state (q, v) (2 nv,)
    """
    from scipy.integrate import Radau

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

    bd = mon.breakdown
    for key in ("stages", "jacobian", "contact_checks"):
        bd.setdefault(key, 0)

    def fun(t, s):
        bd["stages"] += 1
        return run.deriv(s, ref_at(t))

    def aux_at(t, s):
        bd["contact_checks"] += 1
        aux = []
        run.deriv(s, ref_at(t), aux)
        return aux

    def jac(t, s):
        # forward differences with bounded steps: scipy's own num_jac grows the step
        # without limit for a coordinate that has no effect (the root height in
        # flight) until it perturbs it by 1e300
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
    aux = aux_at(t, s)
    mon.check_contacts(t, aux)
    mon.track_peak(aux)
    mode, loaded = contact_mode(aux), loaded_mask(aux)
    h0 = min(st.max_step_s, 1e-4, t1 - t0)
    steps = 0
    stalled = 0
    eps = st.event_tolerance_s
    while t < t1:
        solver = Radau(
            fun,
            t,
            s,
            t1,
            rtol=rtol,
            atol=atol,
            max_step=st.max_step_s,
            first_step=max(min(h0, t1 - t), 1e-12),
            jac=jac,
        )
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
            auxb = aux_at(tb, sb)
            dense = None
            if contact_mode(auxb) != mode:
                dense = solver.dense_output()
                def changed(x, dense=dense, mode=mode):
                    return contact_mode(aux_at(x, dense(x))) != mode

                _, hi = bisect_switch(changed, ta, tb, 0.25 * eps)
                tb, sb = hi, dense(hi)
                auxb = aux_at(tb, sb)
                restart = True
            if i_out < n_out and out_grid[i_out] <= tb:
                dense = dense or solver.dense_output()
                while i_out < n_out and out_grid[i_out] <= tb:
                    mon.out_t.append(float(out_grid[i_out]))
                    mon.out_s.append(sb.copy() if out_grid[i_out] >= tb else dense(out_grid[i_out]))
                    i_out += 1
            new_loaded = loaded_mask(auxb)
            if new_loaded != loaded:
                record_transition(run, tb, sb, auxb)
                loaded = new_loaded
            if restart:
                record_surface(run, tb, sb, auxb)
            mon.check_contacts(tb, auxb)
            mon.track_peak(auxb)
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
                h0 = solver.step_size if solver.step_size else h0
                t, s, mode = tb, sb, contact_mode(auxb)
                break
            t, s = tb, sb
        if not restart:
            break
    if mon.out_t[-1] < t1 - 1e-12:
        mon.out_t.append(t1)
        mon.out_s.append(s.copy())

