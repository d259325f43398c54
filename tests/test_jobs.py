"""The job layer as every caller runs it: the same numbers as the CLI, the run rules
(dynamic runs on the implicit integrator, aerodynamics needs wings) stated once."""

from __future__ import annotations

import json

import pytest

from avianid.errors import InputError
from avianid.jobs import GroundOptions, ModelOptions, PerchOptions, perch_job
from avianid.jobs.files import dumps
from avianid.simulate import INTEGRATOR_CHOICES

from .conftest import run_cli


def test_perch_job_equals_the_cli_json():
    r = run_cli("perch", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(dumps(perch_job(PerchOptions()).info)) == json.loads(r.stdout)


@pytest.mark.parametrize("options, integrator", [
    (GroundOptions(), "rk4"),
    (GroundOptions(actuation="pd", joint_stiffness=300.0), "adaptive"),
    (GroundOptions(actuation="elastic", joint_stiffness=300.0), "adaptive"),
    (GroundOptions(model=ModelOptions(wings=False, foot="articulated")), "adaptive"),
    (GroundOptions(actuation="pd", joint_stiffness=300.0, integrator="rk4"), "rk4"),
])
def test_a_dynamic_ground_run_resolves_to_the_implicit_integrator(options, integrator):
    assert options.resolved_integrator() == integrator
    assert options.resolved_integrator() in INTEGRATOR_CHOICES


def test_ground_job_pd_runs_on_the_adaptive_integrator():
    from avianid.jobs import ground_job

    job = ground_job(GroundOptions(actuation="pd", joint_stiffness=1e5, t_end_s=0.02))
    assert job.info["integrator"] == "adaptive"
    assert job.info["actuation"] == "pd"


def test_perch_aero_without_wings_is_an_error_naming_aero():
    """The job layer names the API field, the CLI the option."""
    with pytest.raises(InputError) as err:
        perch_job(PerchOptions(aero=True, model=ModelOptions(wings=False)))
    assert err.value.field == "aero"
    r = run_cli("perch", "--aero", "--no-wings")
    assert r.returncode == 2 and "--aero" in r.stderr


def test_perch_sample_step_must_be_positive():
    with pytest.raises(InputError, match="sample_step_s"):
        PerchOptions(sample_step_s=0.0)
