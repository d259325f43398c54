"""Work-precision diagram of the ground job's integrators (``avianid bench --precision``).

On the bundled guinea fowl trial on firm ground, the take-off speed and angle of each run
are compared with a fine reference (RK4 at 2.5e-6 s, the bench's reference):

* the adaptive integrator (Dormand-Prince 5(4) with contact events) over a grid of
  relative and absolute tolerances (rtol, atol);
* fixed-step RK4 at a few steps, the paper's 1e-5 s among them.

Each point carries its work (dynamics evaluations, wall time: best of ``repeats``), its
errors and, for the adaptive runs, where the evaluations went (accepted and rejected
steps, steps straddling a contact switch, crossings; ``evaluation_breakdown``).  The
Dormand-Prince defaults (rtol 1e-7, atol 1e-5, see
:data:`avianid.simulate.tolerances.DEFAULT_TOLERANCES`) were picked from this diagram: a
cheap point whose errors stay well inside the accuracy target (0.01 % in speed, 0.01 deg
in angle), with a wide margin because near the target the errors do not fall
monotonically with the tolerances (the located contact events move with them).  Each
run re-checks it (``defaults_within_target``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from ..jobs.ground import run_ground
from ..kinematics.trials import DEFAULT_TRIALS, load_trial
from ..model.bird import load_bird
from ..simulate import SimulationSettings
from ..simulate.tolerances import tolerances
from .bench import best_of

RTOLS: tuple[float, ...] = (1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3)
ATOLS: tuple[float, ...] = (1e-9, 1e-7, 1e-5)
RK4_STEPS_S: tuple[float, ...] = (2e-5, 1e-5, 5e-6)
REFERENCE_STEP_S = 2.5e-6
# the accuracy the adaptive default must keep against the reference
TARGET_SPEED_REL_ERROR = 1e-4  # 0.01 %
TARGET_ANGLE_ERROR_DEG = 0.01


@dataclass(frozen=True)
class PrecisionPoint:
    """One run of the diagram: integrator "rk4" (dt_s set) or "adaptive" (rtol, atol
    set); work (wall_s best of the repeats [s], dynamics_evaluations) and the take-off
    errors against the reference (relative speed error [-], angle error [deg])."""

    integrator: str
    rtol: float | None
    atol: float | None
    dt_s: float | None
    wall_s: float
    dynamics_evaluations: int
    take_off_speed_rel_error: float
    take_off_angle_error_deg: float
    evaluation_breakdown: dict | None = None


def work_precision(rtols=RTOLS, atols=ATOLS, rk4_steps_s=RK4_STEPS_S, *, repeats: int = 1,
                   trial: str = DEFAULT_TRIALS["ground"]) -> dict:
    """Run the diagram (module docstring); returns a JSON-ready dict with the reference,
    the points (list of :class:`PrecisionPoint` dicts), the settings' defaults and whether
    the default point keeps the target accuracy."""
    bird = load_bird("guinea_fowl", "ground", wings=False)
    motion = load_trial(trial, wings=False, limits=bird.joint_limits()).motion

    def simulate(**kw):
        return run_ground(bird, motion, "firm", SimulationSettings(**kw)).simulation

    ref = simulate(integrator="rk4", dt_s=REFERENCE_STEP_S).summary

    def point(kw, **fields) -> PrecisionPoint:
        wall, sim = best_of(lambda: simulate(**kw), repeats)
        s = sim.summary
        return PrecisionPoint(
            wall_s=wall, dynamics_evaluations=int(s.dynamics_evaluations),
            take_off_speed_rel_error=abs(s.take_off_speed_m_s / ref.take_off_speed_m_s - 1.0),
            take_off_angle_error_deg=abs(s.take_off_angle_deg - ref.take_off_angle_deg),
            evaluation_breakdown=sim.evaluation_breakdown, **fields)

    points = [point(dict(integrator="rk4", dt_s=dt), integrator="rk4", rtol=None, atol=None, dt_s=dt)
              for dt in rk4_steps_s]
    for atol in atols:
        for rtol in rtols:
            points.append(point(dict(integrator="adaptive", rtol=rtol, atol=atol), integrator="adaptive",
                                rtol=rtol, atol=atol, dt_s=None))
    rtol0, atol0 = tolerances(SimulationSettings(), "dp5")
    default = point(dict(integrator="adaptive"), integrator="adaptive", rtol=rtol0, atol=atol0, dt_s=None)
    rk4_paper = next((p for p in points if p.integrator == "rk4" and p.dt_s == 1e-5), None)
    return {
        "trial": trial, "stiffness": "firm",
        "reference": {"integrator": "rk4", "dt_s": REFERENCE_STEP_S,
                      "take_off_speed_m_s": ref.take_off_speed_m_s,
                      "take_off_angle_deg": ref.take_off_angle_deg},
        "target": {"take_off_speed_rel_error": TARGET_SPEED_REL_ERROR,
                   "take_off_angle_error_deg": TARGET_ANGLE_ERROR_DEG},
        "points": [asdict(p) for p in points],
        "default": asdict(default),
        "defaults_within_target": bool(default.take_off_speed_rel_error <= TARGET_SPEED_REL_ERROR
                                       and default.take_off_angle_error_deg <= TARGET_ANGLE_ERROR_DEG),
        "default_speedup_vs_rk4": (rk4_paper.wall_s / default.wall_s) if rk4_paper else None,
        "default_evaluations_ratio_vs_rk4": (rk4_paper.dynamics_evaluations / default.dynamics_evaluations
                                            if rk4_paper else None),
        "repeats": repeats,
        "note": "wall times: best of the repeats on a shared machine; compare within one run",
    }


def format_precision(doc: dict) -> str:
    """The table ``avianid bench --precision`` prints for a :func:`work_precision` result."""
    ref = doc["reference"]
    lines = [f"work-precision, guinea fowl, firm ground ({doc['trial']}); reference RK4 at "
             f"{ref['dt_s']:g} s: {ref['take_off_speed_m_s']:.5f} m/s at {ref['take_off_angle_deg']:.4f} deg",
             f"{'integrator':10s} {'rtol':>7s} {'atol':>7s} {'dt_s':>7s} {'evals':>7s} {'wall_s':>7s} "
             f"{'speed err %':>11s} {'angle err deg':>13s}"]

    def row(p, name):
        def g(x):
            return "-" if x is None else f"{x:.0e}"
        return (f"{name:10s} {g(p['rtol']):>7s} {g(p['atol']):>7s} {g(p['dt_s']):>7s} "
                f"{p['dynamics_evaluations']:7d} {p['wall_s']:7.3f} "
                f"{100 * p['take_off_speed_rel_error']:11.2e} {p['take_off_angle_error_deg']:13.2e}")

    lines += [row(p, p["integrator"]) for p in doc["points"]]
    d = doc["default"]
    lines.append(row(d, "default"))
    bd = d.get("evaluation_breakdown") or {}
    if bd:
        lines.append("default's evaluations: " + ", ".join(f"{k} {v}" for k, v in bd.items()))
    ok = "within" if doc["defaults_within_target"] else "OUTSIDE"
    lines.append(f"default (adaptive, rtol {d['rtol']:g}, atol {d['atol']:g}) is {ok} the target "
                 f"(0.01 % speed, 0.01 deg angle)")
    if doc.get("default_speedup_vs_rk4"):
        lines.append(f"default vs RK4 1e-5 s: {doc['default_speedup_vs_rk4']:.1f}x faster, "
                     f"{doc['default_evaluations_ratio_vs_rk4']:.1f}x fewer evaluations")
    if doc.get("figure"):
        lines.append(f"figure: {doc['figure']}")
    lines.append(doc["note"])
    return "\n".join(lines)


def run_precision(figure: str | None = None, *, repeats: int = 1) -> dict:
    """:func:`work_precision`, its diagram written to ``figure`` (a path; format from the
    suffix) when given (via :mod:`avianid.viz.precision_figure`)."""
    doc = work_precision(repeats=repeats)
    if figure:
        from ..viz.precision_figure import plot_work_precision

        doc["figure"] = str(plot_work_precision(doc, figure))
    return doc
