"""Work-precision of the implicit integrator on the dynamic runs
(``avianid bench --precision-dynamic``).

The three dynamic runs of the bench (:func:`avianid.studies.bench.dynamic_cases`: PD joints,
series-elastic joints, the articulated foot; guinea fowl, firm ground) over a grid of
tolerances (rtol, atol) of Radau IIA, each compared with the same run at rtol 1e-9 /
atol 1e-11 (a self-convergence reference: no explicit method is affordable on these
stiff runs; RK4 is stable on the PD run only below ~4e-6 s, and the tests compare the two
there).  Each point carries its work (dynamics evaluations, wall time) and its take-off
errors.  The default (``avianid.simulate.tolerances.DEFAULT_TOLERANCES["radau"]``) was
picked from this table and from the spread of the articulated foot's take-off over
perturbed step sequences (see that module); each run re-checks it against the 0.01 % /
0.01 deg target (``defaults_within_target``).
"""

from __future__ import annotations

import time

from ..simulate import SimulationSettings
from ..simulate.tolerances import DEFAULT_TOLERANCES
from .precision import TARGET_ANGLE_ERROR_DEG, TARGET_SPEED_REL_ERROR

RTOLS: tuple[float, ...] = (1e-6, 1e-5, 1e-4, 1e-3)
ATOLS: tuple[float, ...] = (1e-7, 1e-6, 1e-5)
REFERENCE_TOLERANCES = (1e-9, 1e-11)


def dynamic_cases(trial: str | None = None):
    """{name: run(settings) -> the simulation summary} of the bench's three dynamic runs on
    ``trial`` (None: the bundled ground trial)."""
    from ..conventions import G
    from ..dynamics.actuation import Actuation
    from ..jobs.ground import run_ground, simulation_options
    from ..kinematics.trials import DEFAULT_TRIALS, load_trial
    from ..model.bird import load_bird

    bird = load_bird("guinea_fowl", "ground", wings=False)
    foot = load_bird("guinea_fowl", "ground", wings=False, foot="articulated")
    motion = load_trial(DEFAULT_TRIALS["ground"] if trial is None else trial, wings=False,
                        limits=bird.joint_limits()).motion
    mgl = bird.total_mass_kg * G * bird.morphology.leg_length_max_m
    options = {"pd_kp_1e4": (bird, {"actuation": Actuation.pd(1e4)}),
               "elastic_10_mgl": (bird, {"actuation": Actuation.elastic(10.0 * mgl)}),
               "articulated_foot": (foot, simulation_options(foot="articulated"))}
    return {name: (lambda st, b=b, kw=kw: run_ground(b, motion, "firm", st, **kw).simulation.summary)
            for name, (b, kw) in options.items()}


def dynamic_work_precision(rtols=RTOLS, atols=ATOLS) -> dict:
    """The table (module docstring) as a JSON-ready dict: "reference" (per case), "points"
    (rtol, atol, and per case evaluations, wall_s, speed and angle errors), "default" (the
    same at the default tolerances) and "defaults_within_target"."""
    cases = dynamic_cases()
    r_ref, a_ref = REFERENCE_TOLERANCES
    tight = SimulationSettings(integrator="adaptive", rtol=r_ref, atol=a_ref)
    ref = {n: run(tight) for n, run in cases.items()}

    def point(rtol, atol):
        out = {"rtol": rtol, "atol": atol, "cases": {}}
        for n, run in cases.items():
            t0 = time.perf_counter()
            s = run(SimulationSettings(integrator="adaptive", rtol=rtol, atol=atol))
            out["cases"][n] = {
                "wall_s": time.perf_counter() - t0, "dynamics_evaluations": s.dynamics_evaluations,
                "take_off_speed_rel_error": abs(s.take_off_speed_m_s / ref[n].take_off_speed_m_s - 1),
                "take_off_angle_error_deg": abs(s.take_off_angle_deg - ref[n].take_off_angle_deg),
                "stutter_as_reference": s.stutter == ref[n].stutter}
        return out

    points = [point(r, a) for r in rtols for a in atols]
    default = point(*DEFAULT_TOLERANCES["radau"])
    within = all(c["take_off_speed_rel_error"] < TARGET_SPEED_REL_ERROR
                 and c["take_off_angle_error_deg"] < TARGET_ANGLE_ERROR_DEG and c["stutter_as_reference"]
                 for c in default["cases"].values())
    return {"reference": {"rtol": r_ref, "atol": a_ref,
                          "cases": {n: {"take_off_speed_m_s": s.take_off_speed_m_s,
                                        "take_off_angle_deg": s.take_off_angle_deg,
                                        "dynamics_evaluations": s.dynamics_evaluations}
                                    for n, s in ref.items()}},
            "points": points, "default": default, "defaults_within_target": within,
            "note": "wall times on a shared machine; the errors are against the reference"}


def format_dynamic_precision(doc: dict) -> str:
    """The table ``avianid bench --precision-dynamic`` prints."""
    names = list(doc["reference"]["cases"])
    lines = [f"work-precision of Radau IIA, guinea fowl, firm ground; reference: the same runs at "
             f"rtol {doc['reference']['rtol']:g}, atol {doc['reference']['atol']:g}",
             f"{'rtol':>7s} {'atol':>7s}  " + "  ".join(f"{n:>34s}" for n in names),
             f"{'':>7s} {'':>7s}  " + "  ".join(f"{'evals  speed err %  angle err deg':>34s}" for _ in names)]

    def row(p, label=""):
        cells = []
        for n in names:
            c = p["cases"][n]
            cells.append(f"{c['dynamics_evaluations']:6d} {100 * c['take_off_speed_rel_error']:12.1e} "
                         f"{c['take_off_angle_error_deg']:13.1e}{'' if c['stutter_as_reference'] else ' S'}")
        return f"{p['rtol']:7.0e} {p['atol']:7.0e}  " + "  ".join(f"{x:>34s}" for x in cells) + label

    lines += [row(p) for p in doc["points"]]
    lines.append(row(doc["default"], "  <- default"))
    ok = "within" if doc["defaults_within_target"] else "OUTSIDE"
    lines.append(f"default is {ok} the target (0.01 % speed, 0.01 deg angle, the reference's stutter); "
                 "S: stutter differs from the reference")
    lines.append(doc["note"])
    return "\n".join(lines)
