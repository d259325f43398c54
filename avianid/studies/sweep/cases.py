"""One sweep case through the job layer: plain parameters in, a flat record of outputs out.

A ground case is :func:`avianid.jobs.ground.ground_job`, the function the ``avianid ground``
command calls, with the case's model and joint motion prepared here (scaled morphology,
synthetic or modulated kinematics).  A perch case samples its trial at ``n_samples``
evenly spaced times, which :class:`avianid.jobs.perch.PerchOptions` cannot express (it
steps by ``sample_step_s``), so it runs the perch job's own parts: the job's model
(:func:`avianid.jobs.inputs.job_bird`), trial (:func:`avianid.jobs.inputs.job_trial`) and
:func:`avianid.jobs.perch.run_perch`.

Workers receive only the plain parameter dict (Pinocchio objects are not picklable), so
every case builds its model itself; the species and the trial it reads come from the
process's memo (:mod:`.memo`: read once, handed out as copies), and the ground job's motion
check from :mod:`avianid.jobs.checked_motions` (checked once per leg geometry).
"""

from __future__ import annotations

import math
import numbers
import os
import platform
import time
import traceback
from collections.abc import Callable, Mapping
from typing import Any

from ...errors import InputError
from ...kinematics.synthetic import SYNTHETIC, SYNTHETIC_TOE_OFF_S, synthetic_motion
from .parameters import PARAMETERS, _resolve_hook, kinematics_file

CASE_FORMAT = "avianid-sweep-case/1"

# The ground job's errors name its option fields; the spec keys that differ from them (a
# sweep case's error names the spec key).
_SPEC_KEY_OF_FIELD = {"aero": "aerodynamics", "dt_s": "dt"}


def _model_options(params: Mapping[str, Any]):
    from ...jobs.inputs import ModelOptions

    return ModelOptions(wings=params["wings"], massive_legs=params["massive_legs"],
                        slenderness=params["slenderness"], cog_shift_m=params["cog_shift_m"],
                        foot=params.get("foot", "rigid"),
                        allow_implausible=params.get("allow_implausible", False))


def _morphology(params: Mapping[str, Any]):
    """The species, scaled by geometric_scale s (lengths x s) and mass_scale k (masses
    x k s^3)."""
    from .memo import species_morphology

    return species_morphology(params["species"], params["geometric_scale"], params["mass_scale"],
                              params.get("allow_implausible", False))


def _bird(params: Mapping[str, Any]):
    from ...jobs.inputs import job_bird

    return job_bird(_morphology(params), _model_options(params))


def _motion(job: str, params: Mapping[str, Any], bird):
    """(JointMotion, toe-off time [s] of the trial or None) of the case's kinematics, read
    with the model's joint limits, with the kinematic modulations applied."""
    from .memo import trial_motion

    if params["kinematics"] == SYNTHETIC:
        motion, toe_off = synthetic_motion(job), SYNTHETIC_TOE_OFF_S
    else:
        motion, toe_off = trial_motion(job, kinematics_file(params["kinematics"]), bird,
                                       wings=params["wings"], cutoff_hz=params["cutoff_hz"])
    for name in ("tmt_rate_scale", "tmt_drop_scale"):
        if params[name] != PARAMETERS[name].default:
            motion = _resolve_hook(PARAMETERS[name].requires)(motion, params[name])
    return motion, toe_off


def perch_case_result(params: Mapping[str, Any]):
    """The :class:`avianid.jobs.perch.PerchResult` of one perch case (full time series).

    params: every perch parameter of the case (:data:`~.parameters.PARAMETERS`).
    """
    import numpy as np

    from ...jobs.perch import run_perch

    bird = _bird(params)
    motion, toe_off = _motion("perch", params, bird)
    toe_off = params["toe_off_time_s"] or toe_off
    if toe_off is None:
        raise InputError("the kinematics give no toe-off time; set toe_off_time_s",
                         field="toe_off_time_s")
    traj = motion.sample(np.linspace(motion.t_start, motion.t_end, params["n_samples"]))
    aero = None
    if params["aerodynamics"]:
        from ...dynamics.aero import WingAeroParams

        aero = WingAeroParams()
    return run_perch(bird, traj, toe_off, aero=aero)


def run_perch_case(params: Mapping[str, Any]) -> dict[str, float]:
    """Perch job of one case: the perch summary (normalised reactions, windows; see
    :func:`avianid.jobs.perch.summarise`) plus the model's total mass [kg] and L_max [m].

    params: every perch parameter of the case.
    """
    res = perch_case_result(params)
    # the scalar columns (the nested sign-change detail stays in the single perch job's JSON)
    out = {k: float(v) for k, v in res.summary.items() if not isinstance(v, dict)}
    out["total_mass_kg"] = float(res.bird.total_mass_kg)
    out["leg_length_max_m"] = float(res.bird.morphology.leg_length_max_m)
    return out


def ground_options(params: Mapping[str, Any]):
    """The :class:`avianid.jobs.ground.GroundOptions` of a ground case.

    params: every ground parameter of the case; ``integrator`` None leaves the choice to
        the job (:meth:`~avianid.jobs.ground.GroundOptions.resolved_integrator`).
    """
    from ...jobs.ground import GroundOptions

    articulated = params["foot"] == "articulated"
    kinematics = params["kinematics"]
    return GroundOptions(
        kinematics=None if kinematics == SYNTHETIC else kinematics_file(kinematics),
        species=params["species"], model=_model_options(params),
        cutoff_hz=params["cutoff_hz"], stiffness=params["stiffness"],
        integrator=params["integrator"], dt_s=params["dt"], actuation=params["actuation"],
        joint_stiffness=params["joint_stiffness"], joint_damping=params["joint_damping"],
        joint_damping_ratio=params["joint_damping_ratio"], feedforward=params["feedforward"],
        armature=params["armature"],
        # the rigid foot has no joints: its (defaulted) foot parameters do not apply
        foot_stiffness=params["foot_stiffness"] if articulated else None,
        foot_damping=params["foot_damping"] if articulated else None,
        aero=params["aerodynamics"], t_end_s=params["t_end_s"],
        friction=params["friction"], mu=params["mu"],
        tangential_damping=params["tangential_damping"])


def ground_case_result(params: Mapping[str, Any]):
    """The :class:`avianid.simulate.SimulationResult` of one ground case.

    params: every ground parameter of the case.
    """
    from ...jobs.ground import ground_job

    bird = _bird(params)
    motion, _ = _motion("ground", params, bird)
    try:
        job = ground_job(ground_options(params), motion=motion, bird=bird)
    except InputError as err:
        if err.field not in _SPEC_KEY_OF_FIELD:
            raise
        raise InputError(err.message, source=err.source,
                         field=_SPEC_KEY_OF_FIELD[err.field], row=err.row,
                         value=err.value) from err
    return job.result.simulation


def run_ground_case(params: Mapping[str, Any]) -> dict[str, float]:
    """Ground job of one case: the simulation summary (take-off time, speed, angle, body
    pitch and rate, rear-toe-off, stutter, tipping, peak F_y/mg, slip, dynamics evaluations)
    without its wall time (not a result) or integrator (an input); stutter times become
    ``stutter_count`` and ``first_stutter_time_s``; plus ``foot_pitch_at_take_off_deg``
    (last output sample at or before take-off) and ``total_mass_kg``.

    params: every ground parameter of the case.
    """
    import numpy as np

    res = ground_case_result(params)
    out = {}
    for key, value in res.summary.to_dict().items():
        if key in ("wall_time_s", "integrator"):
            continue
        if key == "stutter_times_s":
            out["stutter_count"] = len(value)
            out["first_stutter_time_s"] = value[0] if value else None
            continue
        if isinstance(value, dict):  # per contact frame: one column each
            out.update({f"{key}_{name}": x for name, x in value.items()})
            continue
        out[key] = value
    t_off = res.summary.take_off_time_s
    pitch = None
    if t_off is not None:
        i = int(np.searchsorted(res.t, t_off, side="right")) - 1
        pitch = math.degrees(float(res.foot_pitch[max(i, 0)]))
    out["foot_pitch_at_take_off_deg"] = pitch
    out["total_mass_kg"] = float(res.total_mass_kg)
    return out


JOBS: dict[str, Callable[[Mapping[str, Any]], dict[str, float]]] = {
    "perch": run_perch_case,
    "ground": run_ground_case,
}
"""Job name -> case function: plain parameter dict in, flat dict of summary outputs out."""

_JOB_MODULES = {
    "perch": ("avianid.jobs.inputs", "avianid.jobs.perch"),
    "ground": ("avianid.jobs.inputs", "avianid.jobs.ground", "avianid.simulate.api"),
}
"""The modules a job's cases import on their first run (they import them lazily)."""


def preload(job: str) -> None:
    """Import what ``job``'s cases need, here: a pool that forks its workers afterwards
    imports it once instead of once per worker.  The cases' results do not depend on it."""
    import importlib

    for name in _JOB_MODULES.get(job, ()):
        importlib.import_module(name)


def _json_floats(outputs: Mapping[str, Any]) -> dict:
    """Outputs as JSON values: bools, ints, strings and None kept; other numbers as floats,
    NaN and inf as None (JSON has neither)."""
    out = {}
    for k, v in outputs.items():
        if type(v).__name__ in ("bool", "bool_"):  # numpy's bool is not a bool
            v = bool(v)
        elif isinstance(v, numbers.Integral):
            v = int(v)
        elif v is not None and not isinstance(v, str):
            v = float(v)
            v = v if math.isfinite(v) else None
        out[str(k)] = v
    return out


def run_case(job: str, params: Mapping[str, Any], cid: str = "") -> dict:
    """Run one case and return its record (what workers execute).

    job: "perch" or "ground".
    params: every parameter of the case.
    cid: the case id, copied into the record.

    Never raises for a failing case: the error and its traceback go into the record.
    """
    t0 = time.perf_counter()
    try:
        outputs = JOBS[job](dict(params))
        record = {"status": "ok", "outputs": _json_floats(outputs), "error": None}
    except Exception as err:  # noqa: BLE001 - a failing case is data, not a crash
        record = {"status": "error", "outputs": None,
                  "error": {"type": type(err).__name__, "message": str(err),
                            "traceback": traceback.format_exc()}}
    from ... import __version__

    return {"format": CASE_FORMAT, "id": cid, "job": job,
            "params": dict(params), **record,
            "elapsed_s": time.perf_counter() - t0, "avianid_version": __version__,
            "host": platform.node(), "pid": os.getpid()}
