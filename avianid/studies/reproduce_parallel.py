"""``avianid reproduce`` on several processes: the independent studies at once.

The reproduction's work is dozens of independent simulations: the three paper runs, the
step-halving and inertial-variant runs, the kinematic modulations, the dynamic (joint
actuation, articulated foot: the PD study and the compliance experiment, one task per
compliant run, see :func:`~avianid.studies.reproduce_compliance.compliance_experiment_parts`)
runs and the friction-law and cause runs.  Here they are
tasks on a pool of spawned worker processes (:class:`concurrent.futures.ProcessPoolExecutor`)
while this process does the light studies (stability map, dove perch; the analytical
jumpers go to the pool, see :data:`POOLED_STEPS`) and then, while it waits, whatever its
caller's ``idle`` does (``avianid reproduce`` writes the figures, tables and replays of
the sections already done); then the rows are put together in the report's order and
every row's cause is set from the runs, as
:func:`avianid.studies.reproduce.run_reproduction` does in one process.

Results are identical to the one-process run: each task is the same function on the same
inputs (the models and trials rebuilt from the bundled files give the same numbers), and
what is shared is computed once: the paper's firm run goes from the guinea fowl task to
the step-halving task and into the cause runs' table instead of being run again, and the
inertial variants' runs are the cause runs' (the sensitivity rows read them from the
table).  The paper's runs and the analytical jumpers are queued first (figures wait for
them), then the dynamic runs (the joint-compliance figure waits for them), the RK4 cause
runs and the adaptive ones; the step-halving study as soon as its base run is in.  Small
tasks keep both workers busy to the end: a pool of two with one long task left waits
for it on one core.
"""

from __future__ import annotations

import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from ..kinematics.trials import DEFAULT_TRIALS, load_trial
from ..model.bird import load_bird
from .report_rows import Reproduction
from .reproduce_causes import (
    FRICTION_LAWS,
    SENSITIVITY_VARIANTS,
    _Runs,
    causes_and_friction,
    run_settings,
)
from .reproduce_compliance import (
    compliance_experiment,
    compliance_experiment_parts,
    compliance_pd,
    compliance_pd_parts,
    compliance_rows,
    merge_compliance_experiment,
    merge_compliance_pd,
)


def _guinea_fowl():
    bird = load_bird("guinea_fowl", "ground", wings=False)
    return bird, load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits())


def _section(name: str, ground=None):
    """Run one section on a fresh Reproduction (in a worker): (rows, results, seconds)."""
    from . import reproduce as r

    rep = Reproduction()
    t0 = time.perf_counter()
    if name in POOLED_STEPS:
        dict(r.STEPS)[name](rep)
    elif name == "guinea fowl":
        r.guinea_fowl_rows(rep)
    elif name == "numerics":  # the step halving; the sensitivity rows take the cause runs
        rep.results["ground"] = ground
        r.step_halving_rows(rep, ground[0], _guinea_fowl()[1])
        rep.results = {}  # the ground runs are the guinea fowl task's: not sent back
    elif name == "modulation":
        r.modulation_rows(rep, *_guinea_fowl())
    else:  # pragma: no cover - a programming error
        raise ValueError(name)
    return rep.rows, rep.results, time.perf_counter() - t0


def _compliance_part(kind: str, part):
    """One part of the compliance studies (``kind`` "experiment": a
    :func:`~avianid.studies.reproduce_compliance.compliance_experiment_parts` entry, "pd":
    a :func:`~avianid.studies.reproduce_compliance.compliance_pd_parts` entry): (its
    document, seconds)."""
    t0 = time.perf_counter()
    doc = compliance_experiment(part) if kind == "experiment" else compliance_pd(part)
    return doc, time.perf_counter() - t0


def _cause_run(key):
    """One run of the causes' table (:class:`avianid.studies.reproduce_causes._Runs`):
    (key, (bird, simulation) or the exception it raised, seconds).  A failed run is not
    cached: the row that needs it runs it again and reports the failure."""
    t0 = time.perf_counter()
    runs = _Runs(*_guinea_fowl())
    variant = dict(key[0]) if isinstance(key[0], tuple) else key[0]
    try:
        value = runs.get(variant, *key[1:])
    except Exception as err:  # noqa: BLE001 -- reported where the run is needed
        value = err
    return key, value, time.perf_counter() - t0


def _sensitivity_key(key) -> bool:
    """Whether a cause run is one of the sensitivity rows' (a variant, the paper's law)."""
    variants = [tuple(sorted(v.items())) if isinstance(v, dict) else v
                for v, _ in SENSITIVITY_VARIANTS.values()]
    return key[1] == "paper" and key[2] == "firm" and key[0] in variants


def cause_run_keys() -> list:
    """The (variant, friction, stiffness) runs the sensitivity rows, the friction-law
    comparison and the causes ask for, besides the three paper runs (a key left out is
    only run later, in turn), the RK4 runs first (the longest first)."""
    keys = [(None, law, s) for s in ("soft", "firm", "hard") for law in FRICTION_LAWS
            if law != "paper"]
    for variant, _ in SENSITIVITY_VARIANTS.values():
        v = tuple(sorted(variant.items())) if isinstance(variant, dict) else variant
        keys += [(v, law, "firm") for law in FRICTION_LAWS]
    keys.append(("legs added", "paper", "firm"))
    return sorted(keys, key=lambda k: run_settings(k[1]).integrator != "rk4")  # stable


POOLED_STEPS = ("analytical jumpers",)
"""Light steps run on the pool, not here: this process writes every figure, and the
analytical jumpers' imports (scipy.optimize, which the workers' dynamic runs import
anyway, and yourdfpy for the toy jumper) cost more than their computation."""

_LOOKAHEAD = 8
"""Tasks submitted beyond one per worker, so that the workers do not run dry while this
process writes a figure: the pool is only refilled between two figures (up to ~4 s
apart), and most tasks (one compliance or cause run each) take 0.1-4 s."""


def run_parallel(bar, light_steps, workers: int, idle=None) -> Reproduction:
    """The reproduction with ``workers`` worker processes (``light_steps``: the (label,
    function) steps run here meanwhile; ``bar``: the progress bar, one step per section).

    idle: called here with the results so far (``Reproduction.results``, the keys of the
        sections done) whenever this process would wait for a worker; it does one piece of
        work (a figure of a finished section) and returns True, or returns False when none
        of its work is ready yet.
    """
    import multiprocessing

    from .reproduce import sensitivity_rows

    t_start = time.perf_counter()
    rep = Reproduction()
    sections: dict[str, tuple] = {}
    cause_runs: dict = {}
    cause_time = sensitivity_time = 0.0
    from .pool_start import pool_start_method

    # forked where no other thread runs here (a worker then starts with this process's
    # imports, instead of importing the toolkit and Pinocchio again), else spawned
    ctx = multiprocessing.get_context(pool_start_method())
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        # the paper's runs and the analytical jumpers at once: the figures (written here
        # meanwhile) and the step halving wait for them; then the compliance parts (the
        # longest, and a figure waits for the experiment), the rest; the cause runs,
        # which no figure needs, last
        queue = [("guinea fowl",)]
        queue += [(label,) for label, _ in light_steps if label in POOLED_STEPS]
        queue += [("compliance", "experiment", i, part)
                  for i, part in enumerate(compliance_experiment_parts())]
        queue += [("compliance", "pd", i, part) for i, part in enumerate(compliance_pd_parts())]
        queue += [("modulation",)]
        queue += [("cause", k) for k in cause_run_keys()]
        n_parts = {kind: sum(t[:2] == ("compliance", kind) for t in queue)
                   for kind in ("experiment", "pd")}
        parts: dict = {"experiment": {}, "pd": {}}
        part_time = 0.0
        running: dict = {}

        def fill():
            while queue and len(running) < workers + _LOOKAHEAD:
                task = queue.pop(0)
                if task[0] == "cause":
                    fut = pool.submit(_cause_run, task[1])
                elif task[0] == "compliance":
                    fut = pool.submit(_compliance_part, task[1], task[3])
                else:
                    fut = pool.submit(_section, *task)
                running[fut] = task

        fill()
        for label, fn in light_steps:  # here, while the pool works
            if label in POOLED_STEPS:
                continue
            part = Reproduction()
            t0 = time.perf_counter()
            fn(part)
            sections[label] = (part.rows, part.results, time.perf_counter() - t0)
            rep.results.update(part.results)
            bar.step(label)
        while running:
            if idle is not None and idle(rep.results):
                done = {fut for fut in running if fut.done()}
            else:
                done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                task = running.pop(fut)
                if task[0] == "cause":
                    key, value, seconds = fut.result()
                    if not isinstance(value, Exception):
                        cause_runs[key] = value
                    if _sensitivity_key(key):
                        sensitivity_time += seconds
                    else:
                        cause_time += seconds
                    continue
                if task[0] == "compliance":
                    kind, i = task[1], task[2]
                    parts[kind][i], seconds = fut.result()
                    part_time += seconds
                    if len(parts[kind]) == n_parts[kind]:  # the figure can be drawn now
                        merge = merge_compliance_experiment if kind == "experiment" else merge_compliance_pd
                        key = "compliance" if kind == "experiment" else "pd_convergence"
                        rep.results[key] = merge([parts[kind][j] for j in range(n_parts[kind])])
                    continue
                sections[task[0]] = fut.result()
                rep.results.update(sections[task[0]][1])  # for the figures, at once
                if task[0] in POOLED_STEPS:
                    bar.step(task[0])
                if task[0] == "guinea fowl":  # its firm run is the step-halving base
                    queue.insert(0, ("numerics", sections[task[0]][1]["ground"]))
            fill()
    for label, _ in light_steps:  # their rows first, in the report's order
        rows, _, seconds = sections.pop(label)
        rep.rows += rows
        rep.timings_s[label] = seconds
    labels = {"guinea fowl": "guinea fowl, 3 stiffnesses", "numerics": "numerics and sensitivity",
              "modulation": "kinematic modulation",
              "compliance": "joint actuation and articulated foot"}
    part = Reproduction()
    t0 = time.perf_counter()
    compliance_rows(part, rep.results["pd_convergence"], rep.results["compliance"])
    sections["compliance"] = (part.rows, part.results, part_time + time.perf_counter() - t0)
    bird = rep.results["ground"][0]
    runs = _Runs(bird, _guinea_fowl()[1])
    runs.cache.update(cause_runs)
    part = Reproduction(results={"ground": rep.results["ground"]})
    t0 = time.perf_counter()
    sensitivity_rows(part, runs)
    rows, _, seconds = sections["numerics"]
    sections["numerics"] = (rows + part.rows, {"sensitivity": part.results["sensitivity"]},
                            seconds + sensitivity_time + time.perf_counter() - t0)
    for name in ("guinea fowl", "numerics", "modulation", "compliance"):
        rows, results, seconds = sections[name]
        rep.rows += rows
        rep.results.update(results)
        rep.timings_s[labels[name]] = seconds
        bar.step(labels[name])
    t0 = time.perf_counter()
    causes_and_friction(rep, bird, runs.trial, runs=runs)
    rep.timings_s["friction laws and causes"] = cause_time + time.perf_counter() - t0
    bar.step("friction laws and causes")
    rep.timings_s[f"all studies, wall time on {workers} worker processes"] = (
        time.perf_counter() - t_start)
    return rep
