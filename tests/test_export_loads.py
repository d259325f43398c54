"""The OpenSim export's toe loads against the ground result they come from (no OpenSim needed).

By default the export takes the result's own samples: the loads file then holds the
result's toe forces exactly.  A coarser ``--step`` resamples them; the impulse change the
export reports is checked against one computed here from the two files, and a change above
1 % of the absolute impulse (the touch-down spikes falling between the samples) warns.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from avianid.jobs.export_opensim import LOAD_IMPULSE_WARNING, export_opensim
from avianid.jobs.ground import GroundOptions, ground_job
from avianid.jobs.result_dir import write_result
from avianid.kinematics.mot import read_mot

from .conftest import run_cli


@pytest.fixture(scope="module")
def ground_result(tmp_path_factory):
    out = tmp_path_factory.mktemp("ground") / "result"
    write_result(out, ground_job(GroundOptions()))
    with open(out / "timeseries.csv", newline="", encoding="utf-8") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
    cols = {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}
    return out, cols


def _summed(cols, axis):
    toes = [k[:-len("_fx_n")] for k in cols if k.endswith("_fx_n") and k != "grf_x_n"]
    return sum(cols[f"{c}_f{axis}_n"] for c in toes)


def test_default_export_holds_the_results_own_samples(ground_result, tmp_path):
    out, cols = ground_result
    info = export_opensim(tmp_path / "osim", result_dir=out)
    assert info["step_s"] == pytest.approx(1e-4, rel=1e-12)
    loads = read_mot(tmp_path / "osim" / info["files"]["external_loads_data"])
    t = cols["t_s"]
    keep = np.r_[True, np.diff(t) > 0]
    assert loads.t.size == int(keep.sum())
    np.testing.assert_allclose(loads.t, t[keep], rtol=0, atol=1e-12)
    for axis in ("x", "y"):
        exported = sum(loads.values[:, i] for i, n in enumerate(loads.labels)
                       if n.endswith(f"_force_v{axis}"))
        np.testing.assert_allclose(exported, _summed(cols, axis)[keep], rtol=1e-12, atol=1e-9)
        assert info["load_impulse_change"][axis] < 1e-9
    assert "warning" not in info


def test_coarser_step_reports_the_impulse_it_loses_and_warns(ground_result, tmp_path):
    out, cols = ground_result
    info = export_opensim(tmp_path / "osim", result_dir=out, step_s=1e-3)
    loads = read_mot(tmp_path / "osim" / info["files"]["external_loads_data"])
    t = cols["t_s"]
    keep = np.r_[True, np.diff(t) > 0]
    for axis in ("x", "y"):
        stored = _summed(cols, axis)[keep]
        exported = sum(loads.values[:, i] for i, n in enumerate(loads.labels)
                       if n.endswith(f"_force_v{axis}"))
        # by hand: the trapezoidal impulses of the two files, over the absolute one
        change = abs(np.trapezoid(exported, loads.t) - np.trapezoid(stored, t[keep]))
        expected = change / np.trapezoid(np.abs(stored), t[keep])
        assert info["load_impulse_change"][axis] == pytest.approx(expected, rel=1e-6)
    # the touch-down's horizontal spike (~ -800 N over ~0.1 ms) falls between 1 ms samples
    assert info["load_impulse_change"]["x"] > LOAD_IMPULSE_WARNING
    assert "x impulse" in info["warning"] and "drop --step" in info["warning"]
    done = run_cli("export-opensim", str(out), "--out", str(tmp_path / "cli"), "--step", "1e-3")
    assert done.returncode == 0, done.stderr
    assert "warning: the resampled toe loads' x impulse" in done.stdout
