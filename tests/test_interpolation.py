"""Interpolation order: the quintic's accelerations on exactly sampled 1 kHz data against the
paper's not-a-knot cubic, both measured against the analytic second derivative."""

import json
import subprocess
import sys

import numpy as np
import pytest

from avianid.dynamics import support_reactions
from avianid.errors import InputError
from avianid.kinematics.csv_file import KinematicsFile, KinematicsMetadata, read_kinematics, write_kinematics
from avianid.kinematics.trajectory import JointMotion
from avianid.kinematics.trials import trial_path
from avianid.model import load_bird

NAMES = ("tmt", "ankle", "knee", "hip")
CENTRE = np.array([1.3, -2.0, 2.0, -1.8])
AMP = np.array([0.3, 0.4, 0.35, 0.25])
OMEGA = 2 * np.pi * np.array([4.0, 5.5, 7.0, 3.2])  # [rad/s]
PHASE = np.array([0.1, 0.7, 1.9, 2.6])
T_END = 0.2
EDGE_S = 0.02  # "interior": 20 ms in from each end


def analytic(t):
    t = np.asarray(t, dtype=float)[:, None]
    s, c = np.sin(OMEGA * t + PHASE), np.cos(OMEGA * t + PHASE)
    return CENTRE + AMP * s, AMP * OMEGA * c, -AMP * OMEGA**2 * s


def _knots(dt=1e-3):
    t = np.arange(int(round(T_END / dt)) + 1) * dt
    return t, analytic(t)[0]


def _accel_errors(motion, t):
    """Max |a - a_exact| over the whole span and over the interior, as a fraction of the
    largest analytic acceleration A w^2."""
    scale = np.max(AMP * OMEGA**2)
    err = np.abs(motion.evaluate(t)[2] - analytic(t)[2]) / scale
    inner = (t > EDGE_S) & (t < T_END - EDGE_S)
    return err.max(), err[inner].max()


def test_quintic_accelerations_far_more_accurate_than_cubic_on_exact_1khz_samples():
    """Measured (dt = 1 ms, between the samples, over A w^2): cubic 1.2e-3 overall and
    1.6e-4 inside, quintic 1.5e-6 and 5e-9 (errors scale as h^2 and h^4); asserted with
    margins of 3 to 30."""
    t, q = _knots()
    tm = np.linspace(0, T_END, 4001)[1:-1]
    cubic = _accel_errors(JointMotion.cubic_spline(t, q, NAMES), tm)
    quintic = _accel_errors(JointMotion.quintic_spline(t, q, NAMES), tm)
    assert quintic[1] < cubic[1] / 1000  # interior: ~1e4 measured
    assert quintic[0] < cubic[0] / 100  # including the ends: ~1e3 measured
    assert quintic[1] < 1e-7 and quintic[0] < 5e-6
    assert cubic[1] > 1e-5  # the cubic really is this coarse (the test can fail both ways)


def test_quintic_interpolates_and_converges_at_fourth_order():
    t, q = _knots()
    m = JointMotion.quintic_spline(t, q, NAMES)
    np.testing.assert_allclose(m.evaluate(t)[0], q, atol=1e-12)
    tm = np.linspace(0, T_END, 4001)[1:-1]
    e1 = _accel_errors(m, tm)[1]
    e2 = _accel_errors(JointMotion.quintic_spline(*_knots(2e-3), NAMES), tm)[1]
    assert 8 < e2 / e1 < 32  # h^4: 16 for half the step


def test_reactions_quintic_against_cubic_on_exact_samples():
    """The perch reaction (RNEA) of each spline against that of the analytic motion, over
    the interior, in m g: measured 1.9e-4 (cubic) against 4.3e-9 (quintic)."""
    bird = load_bird("diamond_dove", "ground", wings=False)
    t, q = _knots()
    tt = np.arange(int(round(T_END / 5e-4)) + 1) * 5e-4
    inner = (tt > EDGE_S) & (tt < T_END - EDGE_S)

    def reactions(motion):
        return support_reactions(bird, motion.sample(tt), toe_off_time_s=T_END).force_over_weight

    exact = reactions(JointMotion.analytic(analytic, NAMES, 0.0, T_END))
    err_c = np.abs(reactions(JointMotion.cubic_spline(t, q, NAMES)) - exact)[inner].max()
    err_q = np.abs(reactions(JointMotion.quintic_spline(t, q, NAMES)) - exact)[inner].max()
    assert err_q < err_c / 100
    assert err_q < 1e-5


def _file(tmp_path, interpolation=None, n=201, sampling="knots"):
    t, q = _knots()
    md = KinematicsMetadata("Geopelia cuneata", "relative", "measured", "analytic test",
                            angle_unit="rad", sampling=sampling, toe_off_time_s=0.15,
                            interpolation=interpolation)
    path = tmp_path / f"k_{interpolation}.csv"
    write_kinematics(path, KinematicsFile(md, t[:n], NAMES, q[:n]))
    return path


def test_metadata_key_option_and_default(tmp_path):
    t, q = _knots()
    tm = np.linspace(0, T_END, 777)
    plain = read_kinematics(_file(tmp_path))
    assert plain.metadata.interpolation is None and plain.interpolation_used() == "cubic"
    assert "interpolation" not in _file(tmp_path).read_text()
    # without the key: bit-identical to the paper's cubic
    ref = JointMotion.cubic_spline(plain.t, plain.relative(), NAMES).evaluate(tm)
    for a, b in zip(plain.motion().evaluate(tm), ref, strict=True):
        np.testing.assert_array_equal(a, b)
    quint = read_kinematics(_file(tmp_path, "quintic"))
    assert quint.metadata.interpolation == "quintic" and quint.interpolation_used() == "quintic"
    qref = JointMotion.quintic_spline(quint.t, quint.relative(), NAMES).evaluate(tm)
    np.testing.assert_array_equal(quint.motion().evaluate(tm)[2], qref[2])
    # the option overrides the file
    assert quint.interpolation_used("cubic") == "cubic"
    np.testing.assert_array_equal(quint.motion(interpolation="cubic").evaluate(tm)[2], ref[2])


def test_bad_interpolation_input(tmp_path):
    p = _file(tmp_path)
    p.write_text(p.read_text().replace("# sampling: knots", "# sampling: knots\n# interpolation: septic"))
    with pytest.raises(InputError, match="cubic, quintic") as err:
        read_kinematics(p)
    assert err.value.field == "interpolation" and str(p) in str(err.value)
    with pytest.raises(InputError, match="at least 6"):
        _file(tmp_path, "quintic", n=5)
    with pytest.raises(InputError, match="knots"):
        _file(tmp_path, "quintic", sampling="dense")
    dense = read_kinematics(_file(tmp_path, sampling="dense"))
    assert dense.interpolation_used() == "smoothing"
    with pytest.raises(InputError, match="sampling: knots"):
        dense.motion(cutoff_hz=30, interpolation="quintic")
    with pytest.raises(InputError, match="a quintic spline needs at least 6"):
        JointMotion.quintic_spline(np.arange(5.0), np.zeros((5, 1)), ["tmt"])


def test_cli_records_the_interpolation_used(tmp_path):
    path = tmp_path / "dove_quintic.csv"
    src = trial_path("diamond_dove_perch").read_text()
    path.write_text(src.replace("# sampling: knots", "# sampling: knots\n# interpolation: quintic"))
    run = [sys.executable, "-m", "avianid", "perch", str(path), "--no-wings", "--json"]
    out = subprocess.run(run, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["interpolation"] == "quintic"
    out = subprocess.run(run + ["--interpolation", "cubic"], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["interpolation"] == "cubic"


def _scipy_disagreement(kf):
    """max |a_quintic - a_cubic| / max |a_cubic| per column, from scipy's own splines (the
    not-a-knot cubic and make_interp_spline(k=5)) on the file's relative angles."""
    from scipy.interpolate import CubicSpline, make_interp_spline

    t, q = np.asarray(kf.t), kf.relative()
    grid = np.linspace(t[0], t[-1], 20 * (len(t) - 1) + 1)
    a_c = CubicSpline(t, q, bc_type="not-a-knot", axis=0)(grid, 2)
    a_q = make_interp_spline(t, q, k=5, axis=0)(grid, 2)
    return np.abs(a_q - a_c).max(0) / np.abs(a_c).max(0)


@pytest.mark.parametrize("trial", ["diamond_dove_perch", "guinea_fowl_ground"])
def test_acceleration_disagreement_of_sparse_knots_against_scipy(trial):
    """The bundled reconstructions' knots (10-15, 10-26 ms apart): the two interpolants'
    accelerations differ by 70-360 % of the peak (measured), as scipy's splines say to 1e-6."""
    from avianid.kinematics.interpolants import acceleration_disagreement

    kf = read_kinematics(trial_path(trial))
    got = acceleration_disagreement(kf)
    want = _scipy_disagreement(kf)
    np.testing.assert_allclose([got[n] for n in kf.joint_names], want, rtol=1e-6)
    assert min(want) > 0.5


def test_quintic_through_sparse_knots_is_warned_dense_exact_samples_not(tmp_path):
    from avianid.jobs.perch import PerchOptions, perch_job
    from avianid.kinematics.interpolants import QUINTIC_DISAGREEMENT_WARNING, acceleration_disagreement

    dense = _file(tmp_path, "quintic")
    worst = max(acceleration_disagreement(read_kinematics(dense)).values())
    assert worst < 0.05 * QUINTIC_DISAGREEMENT_WARNING  # 1 kHz exact sinusoids: 1.3e-3 (the ends)
    from avianid.kinematics.interpolants import quintic_warnings
    from avianid.kinematics.trials import load_trial

    trial = load_trial(dense, wings=False)
    assert trial.interpolation == "quintic" and quintic_warnings(trial) == []
    info = perch_job(PerchOptions(interpolation="quintic", model=_no_wings())).info
    (w,) = info["warnings"]
    kf = read_kinematics(trial_path("diamond_dove_perch"))
    d = _scipy_disagreement(kf)
    joint = kf.joint_names[int(np.argmax(d))]
    assert f"up to {100 * d.max():.0f} % of their peak ({joint})" in w
    assert f"these {len(kf.t)} knots" in w
    assert perch_job(PerchOptions(model=_no_wings())).info["warnings"] == []  # the cubic: none


def _no_wings():
    from avianid.jobs.inputs import ModelOptions

    return ModelOptions(wings=False)
