"""``avianid reproduce`` on several processes: the independent studies at once.

The reproduction's work is dozens of independent simulations: the three paper runs, the
step-halving and inertial-variant runs, the kinematic modulations, the dynamic (joint
actuation, articulated foot: the PD study and the compliance experiment, two tasks) runs
and the friction-law and cause runs.  Here they are
tasks on a pool of spawned worker processes (:class:`concurrent.futures.ProcessPoolExecutor`)
while this process does the light studies (stability map, analytical jumpers, dove
perch); then the rows are put together in the report's order and every row's cause is
set from the runs, as :func:`avianid.studies.reproduce.run_reproduction` does in one
process.

Results are identical to the one-process run: each task is the same function on the same
inputs (the models and trials rebuilt from the bundled files give the same numbers), and
what is shared is computed once: the paper's firm run goes from the guinea fowl task to
the step-halving task and into the cause runs' table instead of being run again.  The
longest tasks are queued first and the step-halving study as soon as its base run is in.
"""

from __future__ import annotations

import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from ..kinematics.trials import DEFAULT_TRIALS, load_trial
from ..model.bird import load_bird
from .report_rows import Reproduction
from .reproduce_causes import FRICTION_LAWS, SENSITIVITY_VARIANTS, _Runs, causes_and_friction
from .reproduce_compliance import compliance_experiment, compliance_pd, compliance_rows


def _guinea_fowl():
    bird = load_bird("guinea_fowl", "ground", wings=False)
    return bird, load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits())


def _section(name: str, ground=None):
    """Run one section on a fresh Reproduction (in a worker): (rows, results, seconds)."""
    from . import reproduce as r

    rep = Reproduction()
    t0 = time.perf_counter()
    if name == "guinea fowl":
        r.guinea_fowl_rows(rep)
    elif name == "numerics":
        rep.results["ground"] = ground
        r.numerics_rows(rep, ground[0], _guinea_fowl()[1])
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
    """One run of the causes' table (:class:`avianid.studies.reproduce_causes._Runs`)."""
    t0 = time.perf_counter()
    runs = _Runs(*_guinea_fowl())
    variant = dict(key[0]) if isinstance(key[0], tuple) else key[0]
    return key, runs.get(variant, *key[1:]), time.perf_counter() - t0


def cause_run_keys() -> list:
    """The (variant, friction, stiffness) runs the friction-law comparison and the causes
    ask for, besides the three paper runs (a key left out is only run later, in turn)."""
    keys = [(None, law, s) for s in ("soft", "firm", "hard") for law in FRICTION_LAWS
            if law != "paper"]
    for variant, _ in SENSITIVITY_VARIANTS.values():
        v = tuple(sorted(variant.items())) if isinstance(variant, dict) else variant
        keys += [(v, law, "firm") for law in FRICTION_LAWS]
    return keys + [("legs added", "paper", "firm")]


def run_parallel(bar, light_steps, workers: int) -> Reproduction:
    """The reproduction with ``workers`` worker processes (``light_steps``: the (label,
    function) steps run here meanwhile; ``bar``: the progress bar, one step per section)."""
    import multiprocessing

    t_start = time.perf_counter()
    rep = Reproduction()
    sections: dict[str, tuple] = {}
    cause_runs: dict = {}
    cause_time = 0.0
    ctx = multiprocessing.get_context("spawn")  # no copy of this process's threads or locks
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        queue = [("compliance pd",), ("compliance experiment",), ("guinea fowl",), ("modulation",)]
        queue += [("cause", k) for k in cause_run_keys()]
        running: dict = {}

        def fill():
            while queue and len(running) < workers + 1:  # one queued ahead per pool
                task = queue.pop(0)
                fut = (pool.submit(_cause_run, task[1]) if task[0] == "cause"
                       else pool.submit(_section, *task))
                running[fut] = task

        fill()
        for label, fn in light_steps:  # here, while the pool works
            t0 = time.perf_counter()
            fn(rep)
            rep.timings_s[label] = time.perf_counter() - t0
            bar.step(label)
        while running:
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                task = running.pop(fut)
                if task[0] == "cause":
                    key, value, seconds = fut.result()
                    cause_runs[key] = value
                    cause_time += seconds
                    continue
                sections[task[0]] = fut.result()
                if task[0] == "guinea fowl":  # its firm run is the step-halving base
                    queue.insert(0, ("numerics", sections[task[0]][1]["ground"]))
            fill()
    labels = {"guinea fowl": "guinea fowl, 3 stiffnesses", "numerics": "numerics and sensitivity",
              "modulation": "kinematic modulation",
              "compliance": "joint actuation and articulated foot"}
    pd, experiment = sections.pop("compliance pd"), sections.pop("compliance experiment")
    part = Reproduction()
    t0 = time.perf_counter()
    compliance_rows(part, pd[1]["pd_convergence"], experiment[1]["compliance"])
    sections["compliance"] = (part.rows, part.results, pd[2] + experiment[2] + time.perf_counter() - t0)
    for name in ("guinea fowl", "numerics", "modulation", "compliance"):
        rows, results, seconds = sections[name]
        rep.rows += rows
        if name != "numerics":  # its copy of the ground runs is the guinea fowl task's
            rep.results.update(results)
        else:
            rep.results["sensitivity"] = results["sensitivity"]
        rep.timings_s[labels[name]] = seconds
        bar.step(labels[name])
    bird, runs_by_stiffness, _ = rep.results["ground"]
    runs = _Runs(bird, _guinea_fowl()[1])
    runs.cache.update(cause_runs)
    t0 = time.perf_counter()
    causes_and_friction(rep, bird, runs.trial, runs=runs)
    rep.timings_s["friction laws and causes"] = cause_time + time.perf_counter() - t0
    bar.step("friction laws and causes")
    rep.timings_s[f"all studies, wall time on {workers} worker processes"] = (
        time.perf_counter() - t_start)
    return rep
