import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("MPLBACKEND", "Agg")

SPECIES = ("guinea_fowl", "diamond_dove")


IN_CI = os.environ.get("CI", "").lower() == "true"


def pytest_configure(config):
    config.addinivalue_line("markers", "mutation: planted physics bugs that independent tests must catch")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """In CI (CI=true) nothing skips silently: a test that would skip because a tool
    (Chromium, OpenSim, ...) or a package is missing fails instead, naming the reason, since
    CI must have everything the project needs.  Expected failures (xfail) are not skips."""
    outcome = yield
    report = outcome.get_result()
    if IN_CI and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped in CI, where every optional tool must be installed: {reason}"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory):
    """One `avianid reproduce` run for the whole session (~100 s): (output directory, stdout)."""
    out = tmp_path_factory.mktemp("reproduce") / "results"
    r = run_cli("reproduce", "--out", str(out), "--quiet", "--max-frames", "40")
    assert r.returncode == 0, r.stderr[-3000:]
    return out, r.stdout


@pytest.fixture(scope="session")
def reproduced_report(reproduced):
    return reproduced[0]


@pytest.fixture(scope="session")
def reproduced_stdout(reproduced):
    return reproduced[1]


@pytest.fixture(scope="session")
def ground_birds():
    """(the rigid-foot guinea fowl, the articulated-foot one, the bundled ground trial's
    motion), for the dynamic runs' tests."""
    from avianid.kinematics.trials import DEFAULT_TRIALS, load_trial
    from avianid.model.bird import load_bird

    bird = load_bird("guinea_fowl", "ground", wings=False)
    foot = load_bird("guinea_fowl", "ground", wings=False, foot="articulated")
    motion = load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits()).motion
    return bird, foot, motion


class _Integrating(Exception):
    pass


def integrate_arguments(bird, motion, contact="firm", **options) -> dict:
    """The arguments an adaptive ground run of ``bird`` hands to the integrator
    (``avianid.simulate.api._integrate``: run_class, engine, law, settings, local, t0, t1,
    s0, wall0), taken there: the run is set up (start state included), not integrated."""
    import importlib

    from avianid.jobs.ground import run_ground
    from avianid.simulate import SimulationSettings

    api = importlib.import_module("avianid.simulate.api")
    box = {}

    def capture(run_class, engine, law, settings, local, t0, t1, s0, wall0):
        box.update(run_class=run_class, engine=engine, law=law, settings=settings, local=local,
                   t0=t0, t1=t1, s0=s0, wall0=wall0)
        raise _Integrating

    original = api._integrate
    api._integrate = capture
    try:
        run_ground(bird, motion, contact, SimulationSettings(integrator="adaptive"), **options)
    except _Integrating:
        pass
    finally:
        api._integrate = original
    return box


def run_cli(*argv):
    """Run ``avianid`` in a subprocess; returns CompletedProcess (text)."""
    import subprocess

    return subprocess.run([sys.executable, "-m", "avianid", *argv], capture_output=True,
                          text=True, cwd=ROOT, timeout=600)


OUTPUT_SERIES = ("q", "v", "root_acceleration", "contact_position", "contact_force", "grf",
                 "com_position", "com_velocity", "joint_torque", "cop_x")
"""The time series of a run's result that its output pass computes."""


def assert_output_series_close(fast, slow, rtol: float = 1e-11, rtols: dict | None = None) -> None:
    """Every :data:`OUTPUT_SERIES` of the results ``fast`` and ``slow`` of one run (two
    output passes): same shape, same non-finite entries, and within ``rtol`` (``rtols``:
    per series) of the series' largest magnitude."""
    import numpy as np

    for name in OUTPUT_SERIES:
        a, b = np.asarray(getattr(fast, name)), np.asarray(getattr(slow, name))
        assert a.shape == b.shape, name
        ok = np.isfinite(b)
        assert np.array_equal(ok, np.isfinite(a)), name
        tol = (rtols or {}).get(name, rtol)
        assert np.max(np.abs(a[ok] - b[ok])) <= tol * max(np.max(np.abs(b[ok])), 1e-300), name
