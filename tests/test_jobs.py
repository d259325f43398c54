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


def test_model_options_derive_the_model_variant():
    """One set of model fields: ModelOptions is a ModelVariant plus the job's choices, and
    the variant it builds is the one the job's bird is built with."""
    from dataclasses import fields

    from avianid.jobs.inputs import job_bird
    from avianid.model.urdf import ModelVariant

    opts = ModelOptions(wings=False, massive_legs=True, slenderness=3.0, cog_shift_m=0.002)
    assert isinstance(opts, ModelVariant)
    assert {f.name for f in fields(ModelVariant)} < {f.name for f in fields(ModelOptions)}
    assert opts.variant == ModelVariant(wings=False, massive_legs=True, slenderness=3.0,
                                        cog_shift_m=0.002)
    assert job_bird("guinea_fowl", opts).variant == opts.variant
    with pytest.raises(InputError, match="by the data"):
        ModelOptions().variant  # noqa: B018 - wings undecided


def test_ground_job_errors_name_the_fields_and_the_cli_the_options():
    from avianid.errors import UnknownNameError
    from avianid.jobs import ground_job

    with pytest.raises(UnknownNameError) as err:
        ground_job(GroundOptions(actuation="pd", joint_stiffness={"tmt": 1e3, "elbow": 5.0},
                                 t_end_s=0.01))
    assert "'joint_stiffness'" in str(err.value) and "--joint" not in str(err.value)
    with pytest.raises(InputError) as err:
        ground_job(GroundOptions(foot_stiffness=3.0, t_end_s=0.01))
    assert err.value.field == "foot"
    with pytest.raises(InputError) as err:
        GroundOptions(foot_damping=-1.0)
    assert err.value.field == "foot_damping"
    from avianid.cli.runs import named_for_the_cli

    mapped = named_for_the_cli(err.value)
    assert mapped.field == "--foot-damping" and str(mapped).endswith(str(err.value).split(": ", 1)[1])
    r = run_cli("ground", "--actuation", "pd", "--joint-stiffness", "tmt=1e3,elbow=5")
    assert r.returncode == 2 and "--joint-stiffness" in r.stderr and "elbow" in r.stderr


def test_wings_by_the_data_in_the_api():
    """The bundled dove trial has x_wing_* metadata (wings), the guinea fowl trial nothing
    (wingless); asking for wings on the latter names the file and suggests --no-wings."""
    from avianid.jobs import ground_job

    assert perch_job(PerchOptions(compare_without_wings=False)).info["wings"] is True
    with pytest.raises(InputError) as err:
        ground_job(GroundOptions(model=ModelOptions(wings=True), t_end_s=0.01))
    assert err.value.field == "wings" and "guinea_fowl_ground.csv" in str(err.value)
    assert "--no-wings" in str(err.value)
