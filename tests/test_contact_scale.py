"""The contact constants on a bird of another mass: the similarity law that scaling the toe
springs and the friction damper with the mass keeps (the same trajectory and forces per
body weight, run through the whole ground job), the warning a ground job gives when the
paper's constants meet a much lighter or heavier bird, and the ``--tangential-damping``
option."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

from avianid.dynamics.contact import (
    DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M,
    PAPER_BIRD_MASS_KG,
    STIFFNESS_PRESETS_N_PER_M,
    mass_scaled_contact,
)
from avianid.errors import InputError
from avianid.jobs.ground import GroundOptions, ground_job
from avianid.kinematics.trials import DEFAULT_TRIALS, trial_path
from avianid.model.bird import load_bird

from .conftest import run_cli

SIMILAR = ("take_off_time_s", "take_off_speed_m_s", "take_off_angle_deg", "body_pitch_at_take_off_deg",
           "peak_vertical_force_over_weight", "peak_horizontal_force_over_weight",
           "max_slip_over_toe_length", "tipping_time_s", "rear_toe_off_time_s")


def test_mass_scaled_contact_keeps_the_trajectory_and_the_forces_per_weight():
    """Every mass and inertia x 0.1 (geometry and motion fixed) with k and c_t x 0.1: every
    acceleration is the same, so the job's figures agree to rounding (the same RK4 steps)."""
    base = GroundOptions()
    ref = ground_job(base).info
    morph = load_bird("guinea_fowl", "ground", wings=False).morphology.scaled(mass=0.1)
    k, ct = mass_scaled_contact(0.1 * PAPER_BIRD_MASS_KG, STIFFNESS_PRESETS_N_PER_M["firm"],
                                DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M)
    assert (k, ct) == pytest.approx((4000.0, 100.0), rel=1e-12)
    got = ground_job(replace(base, species=morph, stiffness=k, tangential_damping=ct)).info
    assert got["morphology"]["mass_kg"] == pytest.approx(0.1 * ref["morphology"]["mass_kg"], rel=1e-12)
    for key in SIMILAR:
        assert got[key] == pytest.approx(ref[key], rel=1e-9, abs=1e-12), key
    assert got["stutter_times_s"] == pytest.approx(ref["stutter_times_s"], rel=1e-9)
    assert got["dynamics_evaluations"] == ref["dynamics_evaluations"]
    assert got["warnings"] == [] and ref["warnings"] == []  # both contacts are the paper's
    # the paper's constants unscaled on the lighter bird are another contact
    other = ground_job(replace(base, species=morph)).info
    assert abs(other["peak_horizontal_force_over_weight"] / ref["peak_horizontal_force_over_weight"] - 1) > 0.1


@pytest.fixture(scope="module")
def dove_ground_file(tmp_path_factory):
    """The bundled ground trial's joint motion as a diamond dove's (52 g) file."""
    src = trial_path(DEFAULT_TRIALS["ground"]).read_text().splitlines()
    lines = ["# species: diamond_dove" if line.startswith("# species:") else line for line in src]
    path = tmp_path_factory.mktemp("dove") / "dove_ground.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def _dove(path, foot="rigid", **kw):
    opts = GroundOptions(kinematics=path, integrator="adaptive", t_end_s=0.02, **kw)
    return ground_job(replace(opts, model=replace(opts.model, wings=False, foot=foot))).info


def test_a_light_bird_on_the_paper_constants_is_warned_with_the_scaled_ones(dove_ground_file):
    info = _dove(dove_ground_file)
    m = info["morphology"]["mass_kg"]
    assert m == pytest.approx(0.052)
    (w,) = info["warnings"]
    k, ct = mass_scaled_contact(m, 4e4, 1e3)
    assert f"--stiffness {float(f'{k:.3g}'):g}" in w and f"--tangential-damping {ct:.3g}" in w
    assert f"{PAPER_BIRD_MASS_KG / m:.3g} times the paper's" in w
    # the toe springs' period on the dove and on the paper's bird, two contact points
    assert f"{2e3 * math.pi * math.sqrt(m / 8e4):.3g} ms" in w
    assert f"{2e3 * math.pi * math.sqrt(PAPER_BIRD_MASS_KG / 8e4):.3g} ms" in w
    # a chosen stiffness leaves only the damper to mention; both chosen: no warning
    (w,) = _dove(dove_ground_file, stiffness=1500.0)["warnings"]
    assert "--tangential-damping" in w and "--stiffness" not in w
    assert _dove(dove_ground_file, stiffness=1500.0, tangential_damping=40.0)["warnings"] == []


def test_tangential_damping_reaches_the_contact_law(dove_ground_file):
    info = _dove(dove_ground_file, tangential_damping=36.6)
    assert info["tangential_damping_n_s_per_m"] == 36.6
    assert ground_job(GroundOptions(t_end_s=0.01)).info["tangential_damping_n_s_per_m"] == 1000.0
    with pytest.raises(InputError, match="tangential"):
        GroundOptions(tangential_damping=-1.0)


def test_cli_tangential_damping_and_the_warning(dove_ground_file):
    r = run_cli("ground", str(dove_ground_file), "--no-wings", "--integrator", "adaptive",
                "--tangential-damping", "36.6", "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["tangential_damping_n_s_per_m"] == 36.6
    (w,) = info["warnings"]
    assert "--stiffness 1460" in w and "--tangential-damping" not in w
    r = run_cli("ground", str(dove_ground_file), "--no-wings", "--integrator", "adaptive")
    assert r.returncode == 0 and "  warning: the contact constants are the paper's" in r.stdout
    r = run_cli("ground", "--tangential-damping", "-5")
    assert r.returncode != 0 and "--tangential-damping" in r.stderr


def test_the_warning_without_a_damper_and_on_the_articulated_foot(dove_ground_file):
    """c_t = 0 (no friction damper) names no damper time; the articulated foot's three
    contact points give its springs' period 2 pi sqrt(m / (3 k)), and a dynamic run's
    warning names the joints' constants."""
    (w,) = _dove(dove_ground_file, tangential_damping=0.0)["warnings"]
    assert "no damper" in w and "--stiffness 1460" in w and "--tangential-damping" not in w
    info = _dove(dove_ground_file, foot="articulated")
    (w,) = info["warnings"]
    m = info["morphology"]["mass_kg"]
    assert "on its 3 contact points" in w
    assert f"{2e3 * math.pi * math.sqrt(m / 1.2e5):.3g} ms, {1e3 * m / 3e3:.3g} ms" in w
    assert "joints' gains" in w and "foot's joint stiffness" in w
    assert "dynamic run" not in _dove(dove_ground_file)["warnings"][0]
