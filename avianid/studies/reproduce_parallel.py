"""``avianid reproduce`` on several processes: the independent studies at once.

The reproduction's work is dozens of independent simulations: the three paper runs, the
step-halving and inertial-variant runs, the kinematic modulations, the dynamic (joint
actuation, articulated foot: the PD study and the compliance experiment, two tasks) runs
and the friction-law and cause runs.  Here they are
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
table).  The longest tasks are queued first (the dynamic ones, then the RK4 cause runs,
then the adaptive ones) and the step-halving study as soon as its base run is in.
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
from .reproduce_compliance import compliance_experiment, compliance_pd, compliance_rows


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
    elif name == "compliance pd":
        rep.results["pd_convergence"] = compliance_pd()
    elif name == "compliance experiment":
        rep.results["compliance"] = compliance_experiment()
    else:  # pragma: no cover - a programming error
        raise ValueError(name)
    return rep.rows, rep.results, time.perf_counter() - t0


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

_LOOKAHEAD = 2
"""Tasks submitted beyond one per worker, so that a worker finishing while this process
writes a figure finds its next task queued."""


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
    ctx = multiprocessing.get_context("spawn")  # no copy of this process's threads or locks
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        # the longest first, but the paper's runs and the analytical jumpers at once: the
        # figures (written here meanwhile) and the step halving wait for them
        queue = [("compliance experiment",), ("guinea fowl",)]
        queue += [(label,) for label, _ in light_steps if label in POOLED_STEPS]
        queue += [("compliance pd",), ("modulation",)]
        queue += [("cause", k) for k in cause_run_keys()]
        running: dict = {}

        def fill():
            while queue and len(running) < workers + _LOOKAHEAD:
                task = queue.pop(0)
                fut = (pool.submit(_cause_run, task[1]) if task[0] == "cause"
                       else pool.submit(_section, *task))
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
    pd, experiment = sections.pop("compliance pd"), sections.pop("compliance experiment")
    part = Reproduction()
    t0 = time.perf_counter()
    compliance_rows(part, pd[1]["pd_convergence"], experiment[1]["compliance"])
    sections["compliance"] = (part.rows, part.results, pd[2] + experiment[2] + time.perf_counter() - t0)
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
