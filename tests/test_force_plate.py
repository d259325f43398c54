"""Force plates: a record made from a known run plus noise and a known time offset.

Closed forms: with Gaussian noise of standard deviation sigma added to a record that lies on
the run's own sample grid (a whole-sample offset, so no interpolation), the RMS error is the
sample RMS of n noise values, sigma (1 +- sqrt(1 / (2 n))); R^2 = 1 - SS_res / SS_tot with
E[SS_res] = n sigma^2.  A zero-noise record gives errors at round-off.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from avianid.errors import InputError
from avianid.jobs.force_plate import (
    PredictedLoads,
    compare_force_plate,
    estimate_time_offset,
    ground_loads,
)
from avianid.jobs.ground import GroundOptions, ground_job
from avianid.jobs.perch import PerchOptions, perch_job
from avianid.kinematics.force_plate_file import ForcePlateRecord, read_force_plate

DT = 1e-3
W = 10.0  # body weight [N]
COP = 0.02  # [m]


def _fy(t):
    return W * (1.0 + 1.5 * np.exp(-((t - 0.7) / 0.15) ** 2) + 0.3 * np.sin(3.0 * t))


def _fx(t):
    return W * 0.3 * np.sin(2.1 * t + 0.4)


def _predicted(t_end=2.0):
    t = np.arange(int(round(t_end / DT)) + 1) * DT
    f = np.c_[_fx(t), _fy(t)]
    return PredictedLoads(t, f, COP * f[:, 1] + 0.0 * t, W, what="synthetic run")


def _record(offset_s, sigma_x=0.0, sigma_y=0.0, seed=0, pad_s=0.5, t_end=2.0, **extra):
    """The run's loads as a plate whose clock runs ``offset_s`` behind the run's (record
    time = run time - offset), sampled on the record's own grid of the run's step (whole
    multiples of DT, so a fractional offset falls between samples), padded by ``pad_s``
    each side, plus noise.  A whole-sample offset puts the run's samples on the record's."""
    k = int(round(pad_s / DT))
    t_rec = (np.arange(-k, int(round(t_end / DT)) + k + 1) - round(offset_s / DT)) * DT
    t_run = t_rec + offset_s
    rng = np.random.default_rng(seed)
    f = np.c_[_fx(t_run) + sigma_x * rng.standard_normal(t_run.size),
              _fy(t_run) + sigma_y * rng.standard_normal(t_run.size)]
    cols = {"cop_x_m": COP + 0 * t_run, "moment_z_n_m": COP * f[:, 1]}
    return ForcePlateRecord(t_rec, f, **{k: cols[k] for k in extra if extra[k]})


def test_zero_noise_record_given_offset_has_round_off_errors():
    c = compare_force_plate(_record(0.137, cop_x_m=True), _predicted(), offset_s=0.137)
    i = c.info
    assert i["rms_error_fx_over_weight"] < 1e-9
    assert i["rms_error_fy_over_weight"] < 1e-9
    assert i["r2_fy"] == pytest.approx(1.0, abs=1e-12)
    assert i["peak_fy_measured_over_weight"] == pytest.approx(i["peak_fy_predicted_over_weight"],
                                                             abs=1e-9)
    assert i["rms_error_cop_x_m"] < 1e-12
    assert i["time_offset_s"] == 0.137 and i["time_offset_estimated"] is False


@pytest.mark.parametrize("offset", [0.137, -0.2113, 0.05035])
def test_estimated_offset_recovers_the_known_one_within_a_hundredth_of_a_sample(offset):
    """Zero noise: the correlation peak lies at the known lag; the parabola puts a
    fractional offset (0.05035 s = 50.35 samples) within 0.01 sample of the truth (2e-5
    measured; the whole-sample lag alone would be 0.35 sample off)."""
    rec = _record(offset)
    est, r = estimate_time_offset(rec, _predicted())
    assert abs(est - offset) < 0.01 * DT
    assert r > 0.999
    c = compare_force_plate(rec, _predicted())
    assert c.info["time_offset_estimated"] is True
    assert c.info["rms_error_fy_over_weight"] < 1e-4  # 4e-6 measured: resampling between samples


def test_noisy_record_rms_errors_match_the_noise_and_offset_within_one_sample():
    sx, sy = 0.05 * W, 0.03 * W
    pred = _predicted()
    rec = _record(0.137, sx, sy, seed=3)
    n = pred.t_s.size
    tol = 5.0 / np.sqrt(2 * n)  # five standard deviations of a sample RMS, relative
    given = compare_force_plate(rec, pred, offset_s=0.137).info
    assert given["rms_error_fx_over_weight"] == pytest.approx(sx / W, rel=tol)
    assert given["rms_error_fy_over_weight"] == pytest.approx(sy / W, rel=tol)
    var_true = np.var(pred.force_n[:, 1])
    assert given["r2_fy"] == pytest.approx(1 - sy**2 / (var_true + sy**2),
                                           abs=5 * sy**2 / var_true * np.sqrt(2 / n))
    est = compare_force_plate(rec, pred).info
    assert abs(est["time_offset_s"] - 0.137) <= DT
    assert est["rms_error_fy_over_weight"] == pytest.approx(sy / W, rel=2 * tol)
    assert est["r2_fy"] > 0.99


def test_cop_from_the_moment_and_the_moment_itself():
    c = compare_force_plate(_record(0.1, moment_z_n_m=True), _predicted(), offset_s=0.1).info
    assert c["rms_error_cop_x_m"] < 1e-12 and c["rms_error_mz_n_m"] < 1e-9
    assert c["cop_compared_samples"] == _predicted().t_s.size  # F_y >= 0.1 m g throughout
    none = compare_force_plate(_record(0.1), _predicted(), offset_s=0.1).info
    assert none["rms_error_cop_x_m"] is None and none["rms_error_mz_n_m"] is None


def _write_csv(path, t, fx, fy, extra=()):
    lines = ["# plate 1, 1 kHz, synthetic", "time_s,fx_n,fy_n" + "".join(f",{n}" for n, _ in extra)]
    for i in range(len(t)):
        lines.append(",".join(repr(float(v)) for v in [t[i], fx[i], fy[i]] + [c[i] for _, c in extra]))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_csv_and_opensim_external_loads_read_the_same(tmp_path):
    """Two force groups (rear and front toe: 30 and 70 % of the load at x = -0.01 and
    0.03 m, y = 0) sum to the CSV's total; the moment about the origin gives the CoP."""
    rec = _record(0.0, cop_x_m=True)
    t, f = rec.t, rec.force_n
    csv = _write_csv(tmp_path / "plate.csv", t, f[:, 0], f[:, 1], [("cop_x_m", 0.018 + 0 * t)])
    a = read_force_plate(csv)
    np.testing.assert_array_equal(a.force_n, f)
    head = ["rear_ground_force_vx", "rear_ground_force_vy", "rear_ground_force_vz",
            "rear_ground_force_px", "rear_ground_force_py", "rear_ground_force_pz",
            "1_ground_force_vx", "1_ground_force_vy", "1_ground_force_px", "1_ground_force_py",
            "1_ground_torque_z", "rear_ground_torque_x"]
    rows = []
    for i in range(t.size):
        fx, fy = f[i]
        rows.append([t[i], 0.3 * fx, 0.3 * fy, 5.0, -0.01, 0.0, 0.1,
                     0.7 * fx, 0.7 * fy, 0.03, 0.0, 0.0, 9.0])
    text = ["loads", "version=1", f"nRows={t.size}", f"nColumns={len(head) + 1}", "endheader",
            "\t".join(["time"] + head)] + ["\t".join(repr(float(v)) for v in r) for r in rows]
    mot = tmp_path / "loads.mot"
    mot.write_text("\n".join(text) + "\n")
    b = read_force_plate(mot)
    assert b.format == "mot" and b.cop_x_m is None
    np.testing.assert_allclose(b.force_n, f, rtol=1e-15, atol=1e-12)
    np.testing.assert_allclose(b.moment_z_n_m, (0.3 * -0.01 + 0.7 * 0.03) * f[:, 1], atol=1e-12)


@pytest.mark.parametrize("body, field, row, match", [
    ("time_s,fx_n,fy_n\n0,1,2\n0.002,1,2\n0.001,1,2\n", "time_s", 3, "increase strictly"),
    ("time_s,fx_n,fy_n\n0,1,2\n0.001,nan,2\n", "fx_n", 2, "NaN"),
    ("time_s,fx_n\n0,1\n0.001,1\n", "fy_n", None, "missing column"),
    ("time_s,fx_n,fy_n,fz_n\n0,1,2,3\n0.001,1,2,3\n", "fz_n", None, "unknown force-plate column"),
    ("time_s,fx_n,fy_n\n0,1,2\n0.001,1,\n", "fy_n", 2, "empty cell"),
])
def test_bad_csv_names_file_column_and_row(tmp_path, body, field, row, match):
    p = tmp_path / "bad.csv"
    p.write_text(body)
    with pytest.raises(InputError, match=match) as err:
        read_force_plate(p)
    assert err.value.field == field and err.value.row == row
    assert "bad.csv" in str(err.value)


def test_bad_mot_and_records_that_do_not_cover_the_run(tmp_path):
    p = tmp_path / "loads.mot"
    p.write_text("x\nendheader\ntime\tground_force_vx\tgrf_y\n0\t1\t2\n0.001\t1\t2\n")
    with pytest.raises(InputError, match="external-loads column") as err:
        read_force_plate(p)
    assert err.value.field == "grf_y"
    p.write_text("x\nendheader\ntime\tground_force_vx\tground_force_px\n0\t1\t2\n0.001\t1\t2\n")
    with pytest.raises(InputError, match="force_vy") as err:
        read_force_plate(p)
    short = _record(0.0, pad_s=0.0, t_end=1.0)
    short = ForcePlateRecord(short.t, short.force_n, source="short.csv")
    with pytest.raises(InputError, match="does not cover") as err:
        compare_force_plate(short, _predicted(), offset_s=0.0)
    assert err.value.field == "time_s" and "short.csv" in str(err.value)
    with pytest.raises(InputError, match="less than"):
        compare_force_plate(short, _predicted())
    with pytest.raises(InputError, match="needs a force-plate record"):
        PerchOptions(force_plate_offset_s=0.1)


def test_a_torque_without_its_point_and_a_record_in_milliseconds_are_errors(tmp_path):
    """Nothing is silently dropped: a group's torque_z without the points of application
    (the moment about the origin needs them), and times 1000 times too long."""
    p = tmp_path / "loads.mot"
    p.write_text("x\nendheader\ntime\tground_force_vx\tground_force_vy\tground_torque_z\n"
                 "0\t1\t2\t0.1\n0.001\t1\t2\t0.1\n")
    with pytest.raises(InputError, match="point of application") as err:
        read_force_plate(p)
    assert err.value.field == "ground_force_px" and "ground_torque_z" in str(err.value)
    q = tmp_path / "ms.csv"
    q.write_text("time_s,fx_n,fy_n\n" + "".join(f"{i * 1.0},0,1\n" for i in range(200)))
    with pytest.raises(InputError, match="milliseconds") as err:
        read_force_plate(q)
    assert err.value.field == "time_s" and "ms.csv" in str(err.value)
    long = tmp_path / "long.csv"  # a long record in seconds is fine (the offset aligns it)
    long.write_text("time_s,fx_n,fy_n\n" + "".join(f"{i * 1e-3!r},0,1\n" for i in range(12001)))
    assert read_force_plate(long).t[-1] == 12.0


def _dove_plate(tmp_path, offset, sigma, seed=1):
    """A plate record from the bundled dove run (a reconstruction): its reaction on its own
    1 ms grid, held constant 0.1 s before and after, shifted by ``offset``, plus noise."""
    r = perch_job(PerchOptions(compare_without_wings=False)).result.reactions
    k = 100
    t = np.arange(-k, r.t.size + k) * 1e-3
    idx = np.clip(np.arange(-k, r.t.size + k), 0, r.t.size - 1)
    rng = np.random.default_rng(seed)
    f = r.force_world[idx] + sigma * r.weight_n * rng.standard_normal((t.size, 2))
    return _write_csv(tmp_path / "dove_plate.csv", t - offset, f[:, 0], f[:, 1]), r


def test_perch_job_and_cli_with_a_plate_from_the_dove_run(tmp_path):
    sigma = 0.02
    plate, r = _dove_plate(tmp_path, 0.137, sigma)
    job = perch_job(PerchOptions(force_plate=plate, compare_without_wings=False))
    fp = job.info["force_plate"]
    n = fp["n_samples"]
    assert n == int(np.sum(r.t_over_T <= 0.7 + 1e-12))
    assert abs(fp["time_offset_s"] - 0.137) <= 1e-3  # one sample
    tol = 5.0 / np.sqrt(2 * n)
    assert fp["rms_error_fx_over_weight"] == pytest.approx(sigma, rel=2 * tol)
    assert fp["rms_error_fy_over_weight"] == pytest.approx(sigma, rel=2 * tol)
    assert fp["r2_fy"] > 0.995
    assert fp["peak_fy_predicted_over_weight"] == pytest.approx(
        job.info["peak_vertical_force_over_weight"], abs=1e-12)
    out = tmp_path / "res"
    cmd = [sys.executable, "-m", "avianid", "perch", "--force-plate", str(plate),
           "--force-plate-offset", "0.137", "--interpolation", "cubic", "--json", "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    info = json.loads(done.stdout)
    fp = info["force_plate"]
    for key in ("time_offset_s", "rms_error_fx_over_weight", "rms_error_fy_over_weight",
                "peak_fy_measured_over_weight", "peak_fy_predicted_over_weight", "r2_fy"):
        assert key in fp
    assert fp["time_offset_s"] == 0.137 and info["interpolation"] == "cubic"
    assert (out / "force_plate.png").stat().st_size > 10_000
    assert json.loads((out / "run.json").read_text())["force_plate"]["r2_fy"] == fp["r2_fy"]
    bad = subprocess.run(cmd[:4] + [str(tmp_path / "missing.csv")], capture_output=True,
                         text=True, timeout=300)
    assert bad.returncode != 0 and "missing.csv" in bad.stderr


@pytest.fixture(scope="module")
def ground_sim():
    return ground_job().result.simulation


def test_ground_job_with_a_zero_noise_plate_recovers_offset_and_errors(ground_sim):
    sim = ground_sim
    loads = ground_loads(sim)
    dt = float(sim.t[1] - sim.t[0])
    k = 500
    idx = np.clip(np.arange(-k, sim.t.size + k), 0, sim.t.size - 1)
    t = np.arange(-k, sim.t.size + k) * dt + sim.t[0]
    rec = ForcePlateRecord(t + 0.0421, sim.grf[idx], moment_z_n_m=sim.grf_moment_origin[idx])
    c = compare_force_plate(rec, loads)
    assert abs(c.info["time_offset_s"] + 0.0421) <= dt
    assert c.info["rms_error_fy_over_weight"] < 0.05
    exact = compare_force_plate(rec, loads, offset_s=-0.0421).info
    assert exact["rms_error_fy_over_weight"] < 1e-9 and exact["rms_error_fx_over_weight"] < 1e-9
    assert exact["rms_error_cop_x_m"] < 1e-9 and exact["r2_fy"] == pytest.approx(1, abs=1e-12)


def test_ground_job_hook(tmp_path, ground_sim):
    sim = ground_sim
    csv = _write_csv(tmp_path / "g.csv", sim.t - 0.01, sim.grf[:, 0], sim.grf[:, 1],
                     [("mz_n_m", sim.grf_moment_origin)])
    info = ground_job(GroundOptions(force_plate=csv, force_plate_offset_s=0.01)).info
    assert info["force_plate"]["rms_error_fy_over_weight"] < 1e-8
    assert info["force_plate"]["rms_error_cop_x_m"] < 1e-8
    assert info["interpolation"] == "cubic"


def test_text_summaries_report_the_plate():
    from avianid.jobs.summaries import _force_plate_line

    info = {"force_plate": compare_force_plate(_record(0.137, cop_x_m=True), _predicted()).info}
    (line,) = _force_plate_line(info)
    assert "estimated from F_y" in line and "137.00 ms" in line and "R^2 of F_y 1.000" in line
    assert _force_plate_line({}) == []


def test_a_record_of_the_force_on_the_plate_is_refused():
    """Negated forces (the plate's reaction, not the bird's) would align at a spurious offset
    with a high correlation of -F_y; they are refused, naming the fix."""
    rec = _record(0.05)
    plate = ForcePlateRecord(rec.t, -rec.force_n)
    with pytest.raises(InputError, match="negate the force columns") as err:
        compare_force_plate(plate, _predicted())
    assert err.value.field == "fy_n"


def test_doubtful_comparisons_warn_and_a_clean_one_does_not():
    """A good record: no warnings.  Swapped columns, newtons read as kilonewtons, and a
    record starting too late for the correlation to see the peak each warn (the comparison
    is still made: none is certainly wrong input)."""
    pred = _predicted()
    assert compare_force_plate(_record(0.05), pred).info["warnings"] == []
    rec = _record(0.05)
    swapped = ForcePlateRecord(rec.t, rec.force_n[:, ::-1])
    assert any("swapped" in w for w in compare_force_plate(swapped, pred, offset_s=0.05).info["warnings"])
    kilo = ForcePlateRecord(rec.t, rec.force_n / 1000.0)
    assert any("units" in w for w in compare_force_plate(kilo, pred, offset_s=0.05).info["warnings"])
    weak = compare_force_plate(_record(0.05, sigma_y=3 * W, seed=1), pred)
    assert weak.info["fy_correlation_at_offset"] < 0.8
    assert any("weak F_y correlation" in w for w in weak.info["warnings"])
