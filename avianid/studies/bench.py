"""``avianid bench``: speed of the toolkit's two headline jobs, measured, not asserted.

* Ground: the firm-ground guinea fowl trial with RK4 at the paper's 1e-5 s and with the
  adaptive integrator, each compared with a reference run (RK4 at 2.5e-6 s): wall time,
  dynamics evaluations, microseconds per evaluation, take-off speed and angle errors.
* Inverse dynamics: samples per second of the perch job's RNEA pass on the dove trial.
* Sweeps: cases per second of a 16-case ground sweep on 1 and 2 local workers, and per
  worker (``sweep_cases_per_s_per_worker``: the 1-worker pool, starting it included).
* Start-up (:mod:`avianid.studies.bench_startup`): ``import avianid``, ``avianid perch``
  on the dove trial and ``import pinocchio, numpy``, each in fresh interpreters (medians).
* Dynamic runs (joint actuation, articulated foot): the same trial with PD joints
  (K_p = 1e4 N m/rad), series-elastic joints (10 m g L_max per rad) and the articulated
  foot, on the implicit Radau integrator: wall time (best of the repeats, as for RK4: the
  first run in a process also pays for importing scipy's solvers, a start-up cost),
  evaluations and the take-off change from the kinematic run.

The machine is shared and noisy: compare ratios within one run, not absolute numbers
across runs.  Each timing is the best of ``repeats`` runs; RK4, the adaptive run and the
dynamic runs are timed in turn, one of each per round (:func:`best_of_interleaved`), so the
ratios between them come from the same stretch of time.
"""

from __future__ import annotations

import time

from ..dynamics.inverse import support_reactions
from ..jobs.ground import run_ground
from ..kinematics.trials import DEFAULT_TRIALS, load_trial
from ..model.bird import load_bird
from ..simulate import SimulationSettings


def best_of(fn, repeats: int):
    """(the shortest wall time of ``repeats`` calls of ``fn`` [s], the last call's result)."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def best_of_interleaved(fns: dict, repeats: int) -> dict:
    """{name: (the shortest wall time of ``repeats`` calls of ``fns[name]`` [s], the last
    call's result)}, the calls taken in turn, one of each per round: every best then comes
    from the same stretch of time, so their ratios do not depend on which function ran while
    the shared machine was fast (its speed drifts about twofold within minutes)."""
    best = dict.fromkeys(fns, float("inf"))
    last = dict.fromkeys(fns)
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            last[name] = fn()
            best[name] = min(best[name], time.perf_counter() - t0)
    return {name: (best[name], last[name]) for name in fns}


def bench_ground(repeats: int = 3, trial: str = DEFAULT_TRIALS["ground"], *,
                 dynamic: bool = False) -> dict:
    """RK4 at 1e-5 s and the adaptive integrator on the firm-ground trial against RK4 at
    2.5e-6 s.  dynamic: also the dynamic runs (:func:`dynamic_cases`), timed in the same
    rounds as the two kinematic runs (:func:`best_of_interleaved`) and reported under
    "dynamic" (:func:`_dynamic_report`: their take-off change from the adaptive run)."""
    bird = load_bird("guinea_fowl", "ground", wings=False)
    motion = load_trial(trial, wings=False, limits=bird.joint_limits()).motion

    def run(**kw):
        return run_ground(bird, motion, "firm", SimulationSettings(**kw)).simulation.summary

    ref = run(integrator="rk4", dt_s=2.5e-6)
    fns = {"rk4": lambda: run(integrator="rk4", dt_s=1e-5), "fast": lambda: run(integrator="adaptive")}
    if dynamic:
        fns.update(dynamic_cases(trial))
    timed = best_of_interleaved(fns, repeats)
    (rk4_wall, rk4), (fast_wall, fast) = timed.pop("rk4"), timed.pop("fast")

    def errors(s):
        return (abs(s.take_off_speed_m_s / ref.take_off_speed_m_s - 1),
                abs(s.take_off_angle_deg - ref.take_off_angle_deg))

    e_rk4, e_fast = errors(rk4), errors(fast)
    out = {
        "trial": trial, "stiffness": "firm",
        "reference": {"integrator": "rk4", "dt_s": 2.5e-6,
                      "take_off_speed_m_s": ref.take_off_speed_m_s,
                      "take_off_angle_deg": ref.take_off_angle_deg},
        "rk4_wall_s": rk4_wall, "rk4_dynamics_evaluations": rk4.dynamics_evaluations,
        "rk4_us_per_evaluation": 1e6 * rk4_wall / rk4.dynamics_evaluations,
        "rk4_take_off_speed_rel_error": e_rk4[0], "rk4_take_off_angle_error_deg": e_rk4[1],
        "fast_integrator": "adaptive (Dormand-Prince 5(4), contact events)",
        "fast_wall_s": fast_wall, "fast_dynamics_evaluations": fast.dynamics_evaluations,
        "fast_speedup_vs_rk4": rk4_wall / fast_wall,
        "fast_take_off_speed_rel_error": e_fast[0], "fast_take_off_angle_error_deg": e_fast[1],
    }
    if dynamic:
        out["dynamic"] = _dynamic_report(timed, fast)
    return out


def dynamic_cases(trial: str = DEFAULT_TRIALS["ground"]) -> dict:
    """{name: run() -> the simulation summary} of the bench's dynamic runs on ``trial`` with
    the adaptive (Radau IIA) integrator at its default tolerances: PD joints (K_p = 1e4
    N m/rad), series-elastic joints (10 m g L_max per rad) and the articulated foot, on firm
    ground (:func:`avianid.studies.precision_dynamic.dynamic_cases`, the same runs over
    tolerances)."""
    from .precision_dynamic import dynamic_cases as cases_over_settings

    st = SimulationSettings(integrator="adaptive")
    return {name: (lambda run=run: run(st)) for name, run in cases_over_settings(trial).items()}


def _dynamic_report(timed: dict, kin) -> dict:
    """{name: wall time, evaluations, take-off change from the kinematic run's summary
    ``kin``, stutter} from :func:`best_of_interleaved`'s timings of the dynamic cases."""
    return {name: {"wall_s": wall, "dynamics_evaluations": s.dynamics_evaluations,
                   "take_off_speed_change": s.take_off_speed_m_s / kin.take_off_speed_m_s - 1,
                   "take_off_angle_change_deg": s.take_off_angle_deg - kin.take_off_angle_deg,
                   "stutter": s.stutter}
            for name, (wall, s) in timed.items()}


def bench_inverse(repeats: int = 5, trial: str = DEFAULT_TRIALS["perch"]) -> dict:
    bird = load_bird("diamond_dove", "ground", wings=True)
    tr = load_trial(trial, wings=True, limits=bird.joint_limits())
    traj = tr.sample(n=5000)
    wall, _ = best_of(lambda: support_reactions(bird, traj), repeats)
    return {"trial": trial, "samples": int(traj.t.size), "nv": int(bird.model.nv),
            "inverse_dynamics_wall_s": wall,
            "inverse_dynamics_samples_per_s": traj.t.size / wall}


HEADLINE_FIELDS = (
    "rk4_wall_s", "rk4_us_per_evaluation", "fast_wall_s", "fast_speedup_vs_rk4",
    "fast_take_off_speed_rel_error", "fast_take_off_angle_error_deg",
    "inverse_dynamics_samples_per_s", "import_s", "perch_cli_wall_s", "python_pinocchio_import_s",
    "dynamic_pd_wall_s", "dynamic_elastic_wall_s", "dynamic_articulated_wall_s",
    "sweep_cases_per_s_per_worker", "reproduce_wall_s", "reproduce_rk4_jumps",
)
"""The top-level numbers of one ``avianid bench --json`` run ("fast": the adaptive
integrator; its errors are against RK4 at 2.5e-6 s).  A part skipped (``--no-sweep``,
``--no-dynamic``, or ``--reproduce`` not given) leaves its fields None."""

_DYNAMIC_FIELDS = {"dynamic_pd_wall_s": "pd_kp_1e4", "dynamic_elastic_wall_s": "elastic_10_mgl",
                   "dynamic_articulated_wall_s": "articulated_foot"}


def run_bench(*, sweep: bool = True, repeats: int = 3, dynamic: bool = True,
              sweep_cases: int = 16, startup_runs: int | None = None,
              reproduce: bool = False) -> dict:
    """Every measurement of ``avianid bench`` in one run: the :data:`HEADLINE_FIELDS` at the
    top level, the details under "ground", "inverse", "startup", "sweep", "dynamic" and
    "reproduce".  ``sweep_cases`` / ``startup_runs``: the sweep's size and the
    fresh-interpreter runs per start-up figure (None: 2 ``repeats`` + 1; smaller: a
    quicker, noisier bench); ``reproduce``: also time one ``avianid reproduce``
    (:mod:`avianid.studies.bench_reproduce`, half a minute or more)."""
    from .bench_startup import bench_startup

    out = dict.fromkeys(HEADLINE_FIELDS)
    g = bench_ground(repeats, dynamic=dynamic)
    dyn = g.pop("dynamic", None)
    inv = bench_inverse(max(repeats, 3))
    out.update({k: g[k] for k in ("rk4_wall_s", "rk4_us_per_evaluation", "fast_wall_s",
                                  "fast_speedup_vs_rk4", "fast_take_off_speed_rel_error",
                                  "fast_take_off_angle_error_deg")})
    out["inverse_dynamics_samples_per_s"] = inv["inverse_dynamics_samples_per_s"]
    start = bench_startup(2 * repeats + 1 if startup_runs is None else startup_runs)
    out.update({k: start[k] for k in ("import_s", "perch_cli_wall_s", "python_pinocchio_import_s")})
    out["ground"] = g
    out["inverse"] = inv
    out["startup"] = start
    if sweep:
        from .sweep import bench_sweep

        sw = bench_sweep(sweep_cases, (1, 2))
        out["sweep"] = sw
        rates = {r["workers"]: r["cases_per_s"] for r in sw["runs"]}
        out["sweep_cases_per_s_1_worker"] = rates.get(1)
        out["sweep_cases_per_s_2_workers"] = rates.get(2)
        out["sweep_cases_per_s_per_worker"] = next(
            r["cases_per_s_per_worker"] for r in sw["runs"] if r["workers"] == 1)
    if dynamic:
        out["dynamic"] = dyn
        out.update({k: out["dynamic"][name]["wall_s"] for k, name in _DYNAMIC_FIELDS.items()})
    if reproduce:
        from .bench_reproduce import bench_reproduce

        out["reproduce"] = bench_reproduce(g["rk4_wall_s"])
        out.update({k: out["reproduce"][k] for k in ("reproduce_wall_s", "reproduce_rk4_jumps")})
    out["note"] = ("best of repeated runs on a shared machine; compare ratios within one run")
    return out


def format_bench(r: dict) -> str:
    """The human summary of :func:`run_bench`'s result ``r`` (what ``avianid bench`` prints).

    r: the dict :func:`run_bench` returns.
    """
    g, inv = r["ground"], r["inverse"]
    lines = [
        f"ground take-off, guinea fowl, firm ground ({g['trial']}); reference RK4 at 2.5e-6 s: "
        f"{g['reference']['take_off_speed_m_s']:.4f} m/s at "
        f"{g['reference']['take_off_angle_deg']:.3f} deg",
        f"  RK4 1e-5 s : {g['rk4_wall_s']:.3f} s, {g['rk4_dynamics_evaluations']} evaluations, "
        f"{g['rk4_us_per_evaluation']:.2f} us/evaluation; speed error "
        f"{100 * g['rk4_take_off_speed_rel_error']:.4f} %, angle error "
        f"{g['rk4_take_off_angle_error_deg']:.4f} deg",
        f"  adaptive   : {g['fast_wall_s']:.3f} s, {g['fast_dynamics_evaluations']} evaluations, "
        f"{g['fast_speedup_vs_rk4']:.1f}x faster than RK4; speed error "
        f"{100 * g['fast_take_off_speed_rel_error']:.4f} %, angle error "
        f"{g['fast_take_off_angle_error_deg']:.4f} deg",
        f"inverse dynamics (dove perch trial, nv = {inv['nv']}): "
        f"{inv['inverse_dynamics_samples_per_s']:,.0f} samples/s",
    ]
    if "startup" in r:
        st = r["startup"]
        lines.append(f"start-up (median of {st['runs']} fresh interpreters): import avianid "
                     f"{st['import_s']:.2f} s; avianid perch --json {st['perch_cli_wall_s']:.2f} s "
                     f"= {st['perch_over_pinocchio_import']:.2f} x python -c 'import pinocchio, "
                     f"numpy' ({st['python_pinocchio_import_s']:.2f} s)")
    if "sweep" in r:
        lines += [f"sweep ({r['sweep']['n_cases']} ground cases): {run['workers']} worker(s) "
                  f"{run['cases_per_s']:.2f} cases/s, {run['cases_per_s_per_worker']:.2f} per worker"
                  for run in r["sweep"]["runs"]]
    lines += [f"dynamic run {name:17s}: {d['wall_s']:.2f} s, {d['dynamics_evaluations']} "
              f"evaluations (Radau); take-off {100 * d['take_off_speed_change']:+.3f} %, "
              f"{d['take_off_angle_change_deg']:+.3f} deg vs kinematic"
              for name, d in r.get("dynamic", {}).items()]
    if "reproduce" in r:
        rep = r["reproduce"]
        lines.append(f"avianid reproduce: {rep['reproduce_wall_s']:.1f} s = "
                     f"{rep['reproduce_rk4_jumps']:.1f} RK4 jumps ({rep['cpu_count']} cores)")
    lines.append(r["note"])
    return "\n".join(lines)
