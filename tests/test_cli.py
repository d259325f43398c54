"""The avianid command: JSON outputs, exit codes, all-or-nothing result directories."""

import json

import numpy as np
import pytest

from avianid.conventions import LEG_JOINTS

from .conftest import run_cli


def test_info_json():
    r = run_cli("info", "--species", "guinea_fowl", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["species"] == "guinea_fowl" and d["mass_kg"] == 1.42
    assert d["joints"][:4] == list(LEG_JOINTS)
    assert d["nq_perch"] == 16 and d["nq_ground"] == 19
    assert d["leg_length_max_m"] == pytest.approx(0.36)


def test_unknown_species_exits_nonzero_listing_species():
    r = run_cli("info", "--species", "nope")
    assert r.returncode == 2
    assert "diamond_dove" in r.stderr and "guinea_fowl" in r.stderr and "nope" in r.stderr


def test_stability_map_json_matches_paper_statements():
    r = run_cli("stability-map", "--angles", "30,45,90", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["angles_deg"] == [30.0, 45.0, 90.0]
    np.testing.assert_allclose(d["x_aft"][1:], [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(d["x_fore"][1:], [2.0, 1.0], atol=1e-12)


PERCH_KEYS = ("species", "reconstructed", "toe_off_time_s", "peak_vertical_force_over_weight",
              "min_vertical_force_over_weight", "vertical_force_zero_crossing_over_T",
              "horizontal_force_turns_negative_over_T", "peak_grip_torque_normalised",
              "window_extension_deg_at_disengagement")


def test_perch_json_on_bundled_trial():
    r = run_cli("perch", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for k in PERCH_KEYS:
        assert k in d, k
    assert d["species"] == "diamond_dove" and d["reconstructed"] is True


def test_perch_out_then_replay_html(tmp_path):
    out = tmp_path / "perch"
    r = run_cli("perch", "--out", str(out))
    assert r.returncode == 0, r.stderr
    names = {p.name for p in out.iterdir()}
    assert {"timeseries.csv", "run.json", "perch_reactions.png", "perch_frames.png"} <= names
    html = tmp_path / "replay.html"
    r = run_cli("replay", str(out), "--html", str(html))
    assert r.returncode == 0, r.stderr
    text = html.read_text()
    assert len(text) > 100_000 and "<script" in text


def test_bad_kinematics_file_exits_2_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("# species: Geopelia cuneata\n# convention: relative\n# provenance: measured\n"
                   "# source: test\ntime_s,tmt,ankle,knee,hip\n0,1,-1,1,-1\n0.1,1,-1,1,-1\n"
                   "0.1,1,-1,1,-1\n0.3,1,-1,1,-1\n")
    out = tmp_path / "never"
    r = run_cli("perch", str(bad), "--toe-off-time", "0.2", "--no-wings", "--out", str(out))
    assert r.returncode == 2
    assert "bad.csv" in r.stderr and "time_s" in r.stderr and "row 3" in r.stderr
    assert not out.exists()
    assert not list(tmp_path.glob(".never*"))  # no staging left behind


def test_replay_of_non_result_dir_is_a_clear_error(tmp_path):
    r = run_cli("replay", str(tmp_path), "--html", str(tmp_path / "x.html"))
    assert r.returncode == 2 and "not an avianid result directory" in r.stderr


def _ground_json(*args):
    r = run_cli("ground", "--json", "--integrator", "adaptive", *args)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_ground_pd_tracking_reports_its_error_and_follows_the_kinematic_jump():
    """Stiff PD on the joint angles as set-points (the paper's tuned-PD trial) on the
    bundled trial: the tracking error is reported and small, and the take-off is the
    kinematic run's within the paper's < 0.2 % and < 0.1 deg."""
    kin = _ground_json()
    pd = _ground_json("--actuation", "pd", "--joint-stiffness", "1e5")
    assert kin["actuation"] == "kinematic" and kin["tracking_max_deg"] == 0.0
    assert pd["actuation"] == "pd" and pd["actuation_setting"] == "pd kp=100000 N m/rad"
    assert 0.0 < pd["tracking_rms_deg"] <= pd["tracking_max_deg"] < 0.1
    assert pd["take_off_speed_m_s"] == pytest.approx(kin["take_off_speed_m_s"], rel=2e-3)
    assert pd["take_off_angle_deg"] == pytest.approx(kin["take_off_angle_deg"], abs=0.1)


def test_ground_articulated_foot_result_dir_replays(tmp_path):
    out = tmp_path / "foot"
    r = run_cli("ground", "--foot", "articulated", "--foot-stiffness", "40", "--out", str(out))
    assert r.returncode == 0, r.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["foot"] == "articulated" and info["integrator"] == "adaptive"
    assert info["model_options"]["foot"] == "articulated"
    html = tmp_path / "foot.html"
    r = run_cli("replay", str(out), "--html", str(html))
    assert r.returncode == 0, r.stderr
    assert html.stat().st_size > 100_000


@pytest.mark.parametrize("args, words", [
    (("--actuation", "elastic"), ("--joint-stiffness", "elastic")),
    (("--actuation", "pd", "--joint-stiffness", "tmt=1e3,elbow=5"), ("elbow",)),
    (("--joint-stiffness", "100"), ("pd", "elastic")),
    (("--actuation", "pd", "--joint-stiffness", "stiff"), ("joint=value",)),
    (("--actuation", "pd", "--joint-stiffness", "-1"), ("--joint-stiffness",)),
    (("--actuation", "pd", "--joint-stiffness", "100", "--joint-damping", "-1"), ("--joint-damping",)),
    (("--actuation", "pd", "--joint-stiffness", "tmt=1e3,tmt=5"), ("twice",)),
    (("--actuation", "pd", "--joint-stiffness", "tmt=1e3"), ("--joint-stiffness", "ankle")),
    (("--foot-stiffness", "3"), ("--foot articulated",)),
    (("--foot", "articulated", "--foot-stiffness", "-1"), ("--foot-stiffness",)),
    (("--wings", "--aero"), ("no wing motion", "--wings")),
])
def test_ground_actuation_options_are_checked(tmp_path, args, words):
    out = tmp_path / "never"
    r = run_cli("ground", *args, "--out", str(out))
    assert r.returncode == 2, r.stderr
    for w in words:
        assert w in r.stderr
    assert not out.exists()


def test_bench_json_has_the_speed_keys_and_consistent_figures():
    """The measured figures are reported, not asserted: keys present, and internal
    consistency (speed-up = ratio of the walls; errors against the finer reference)."""
    r = run_cli("bench", "--json", "--no-sweep", "--repeats", "1")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("rk4_wall_s", "rk4_us_per_evaluation", "fast_wall_s", "fast_speedup_vs_rk4",
                "fast_take_off_speed_rel_error", "fast_take_off_angle_error_deg",
                "inverse_dynamics_samples_per_s"):
        assert d[key] > 0, key
    assert d["fast_speedup_vs_rk4"] == pytest.approx(d["rk4_wall_s"] / d["fast_wall_s"])
    g = d["ground"]
    assert d["rk4_us_per_evaluation"] == pytest.approx(1e6 * g["rk4_wall_s"] / g["rk4_dynamics_evaluations"])
    # both integrators are accurate against RK4 at 2.5e-6 s (the accuracy target: 0.1 %, 0.1 deg)
    assert d["fast_take_off_speed_rel_error"] < 1e-3 and d["fast_take_off_angle_error_deg"] < 0.1
    assert set(d["dynamic"]) == {"pd_kp_1e4", "elastic_10_mgl", "articulated_foot"}
    assert abs(d["dynamic"]["pd_kp_1e4"]["take_off_speed_change"]) < 2e-3  # the paper's < 0.2 %


def test_ctrl_c_ends_with_one_line_and_exit_130(monkeypatch, capsys):
    """An interrupted command prints one line, no traceback, and exits 130 (128 + SIGINT)."""
    from avianid.cli import main, model_cmds

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(model_cmds, "_cmd_info", interrupted)
    assert main(["info", "--species", "diamond_dove"]) == 130
    err = capsys.readouterr().err
    assert err == "avianid: interrupted\n"
