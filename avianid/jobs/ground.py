"""The ground take-off job: a trial simulated on compliant toe springs, with its stability.

:func:`run_ground` runs :func:`avianid.simulate.simulate` on a bird's ground model and adds
the stability windows over time (:func:`simulation_windows`).  The support at each sample
is the set of loaded toes (normal force > 0): both toes give the foot's window, one toe a
line (the paper's collapsed window after rear-toe off), none no window (NaN, in flight).
The torque in eq. 4 is the moment of the ground reaction about the CoM,
T_B = sum (p_toe - G) x f_toe (gravity has none), so the acceleration direction lies in
the window exactly when the CoP lies between the loaded toes.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._checks import in_range, non_negative, positive, work_bound
from ..conventions import G
from ..dynamics.contact import DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M, PAPER_BIRD_MASS_KG, mass_scaled_contact
from ..kinematics.interpolants import quintic_warnings
from ..model.bird import BirdModel
from ..model.morphology import Morphology
from ..simulate import SimulationSettings, simulate
from .checked_motions import check_motion_once
from .inputs import ModelOptions, as_dirs, check_foot_level, job_bird, job_model

MAX_STEPS = 5_000_000
"""Most integration steps (span / dt) one ground job may take (refused up front past it)."""
MAX_CHECK_SAMPLES = 100_000
"""Most samples of the motion checked for joint ranges and the support before a run."""

if TYPE_CHECKING:
    from ..simulate import SimulationResult
    from ..stability import StabilityWindows


def _nan_windows(n: int) -> StabilityWindows:
    from ..stability import StabilityWindows

    return StabilityWindows(**{f.name: np.full(n, np.nan) for f in fields(StabilityWindows)})


def simulation_windows(result: SimulationResult, indices=None) -> StabilityWindows:
    """Stability windows of a ground simulation at ``indices`` (default: every sample):
    where some toe is loaded; elsewhere NaN but the acceleration angle, the ground force's
    direction wherever the result defines it."""
    from ..stability import StabilityWindows, stability_windows

    idx = (np.arange(result.t.shape[0]) if indices is None
           else np.atleast_1d(np.asarray(indices, dtype=int)))
    out = _nan_windows(idx.size)
    # the angle of the ground's force wherever it is defined (the result's series: above
    # its force threshold), also where no toe is loaded (a penetrating toe's friction)
    out.acceleration_angle_rad[:] = result.acceleration_angle[idx]
    f = result.contact_force[idx]
    p = result.contact_position[idx]
    g = result.com_position[idx]
    loaded = f[:, :, 1] > 0.0
    any_loaded = loaded.any(axis=1)
    if not any_loaded.any():
        return out
    r = p - g[:, None, :]
    torque = np.sum(r[:, :, 0] * f[:, :, 1] - r[:, :, 1] * f[:, :, 0], axis=1)
    xs = np.where(loaded, p[:, :, 0], np.nan)
    k = np.flatnonzero(any_loaded)
    w = stability_windows(g[k], f[k].sum(axis=1), torque[k], np.nanmin(xs[k], axis=1),
                          np.nanmax(xs[k], axis=1), body_weight_n=result.total_mass_kg * G)
    for fld in fields(StabilityWindows):
        getattr(out, fld.name)[k] = getattr(w, fld.name)
    return out


@dataclass(frozen=True)
class GroundResult:
    """A ground trial's simulation and stability windows (per output sample; computed on
    first use, :func:`simulation_windows`: a sweep's summary does not need them)."""

    bird: BirdModel
    simulation: SimulationResult
    stiffness: str | float

    @cached_property
    def windows(self) -> StabilityWindows:
        return simulation_windows(self.simulation)

    @property
    def summary(self) -> dict:
        return self.simulation.summary.to_dict()


FOOT_DEFAULT_STIFFNESS_N_M_PER_RAD = 4.0
FOOT_DEFAULT_DAMPING_N_M_S_PER_RAD = 0.02


def simulation_options(actuation: str = "kinematic", *, joint_stiffness=None, joint_damping=None,
                       joint_damping_ratio: float = 1.0, feedforward: bool = False,
                       armature=None, foot: str = "rigid",
                       foot_stiffness: float = FOOT_DEFAULT_STIFFNESS_N_M_PER_RAD,
                       foot_damping: float = FOOT_DEFAULT_DAMPING_N_M_S_PER_RAD) -> dict:
    """The :func:`avianid.simulate.simulate` keywords of a joint-actuation and foot choice,
    as the CLI and the sweeps name them; {} for the paper's model.

    actuation "kinematic" | "pd" | "elastic" with joint_stiffness (K_p or spring k, a number
    or a mapping joint -> N m/rad; required unless kinematic), joint_damping (K_d or c;
    default critical-type with joint_damping_ratio), feedforward (fixed-foot inverse
    dynamics), armature (rotor inertia [kg m^2]; default :mod:`avianid.dynamics.actuation`'s).
    foot "rigid" | "articulated": the articulated foot's passive joints get foot_stiffness
    [N m/rad] and foot_damping [N m s/rad] (defaults assumed, see
    :func:`avianid.simulate.articulated_foot_joints`) and its three contacts.  The model
    must be loaded with the same ``foot`` (``load_bird(..., foot=foot)``).
    """
    from ..dynamics.actuation import ACTUATION_MODES, Actuation
    from ..errors import InputError, UnknownNameError
    from ..model.urdf import ARTICULATED_FOOT_CONTACTS, FOOT_MODELS

    if actuation not in ACTUATION_MODES:
        raise UnknownNameError("actuation mode", str(actuation), ACTUATION_MODES)
    if foot not in FOOT_MODELS:
        raise UnknownNameError("foot model", str(foot), FOOT_MODELS)
    out: dict = {}
    if actuation != "kinematic":
        if joint_stiffness is None:
            raise InputError(f"actuation '{actuation}' needs a joint stiffness (N m/rad)",
                             field="joint_stiffness")
        out["actuation"] = Actuation(actuation, joint_stiffness, joint_damping, joint_damping_ratio,
                                     feedforward, armature)
    elif joint_stiffness is not None or joint_damping is not None or feedforward:
        raise InputError("joint stiffness, damping and feed-forward need actuation 'pd' or "
                         "'elastic'", field="actuation", value=actuation)
    elif armature is not None:
        out["actuation"] = Actuation.kinematic(armature_kg_m2=armature)
    if foot == "articulated":
        from ..simulate import articulated_foot_joints

        out["passive_joints"] = articulated_foot_joints(foot_stiffness, foot_damping)
        out["contact_frames"] = ARTICULATED_FOOT_CONTACTS
    return out


def run_ground(bird: BirdModel, motion, stiffness: str | float = "firm",
               settings: SimulationSettings | None = None, *, aero=None, **kwargs) -> GroundResult:
    """Simulate ``motion`` (prescribed joints) on ground of ``stiffness`` (preset or N/m).

    aero: an :class:`avianid.dynamics.aero.WingAeroParams` to apply the blade-element wing forces
    (still air) as external forces (the bird needs wings; the run is then dynamic, see
    :func:`avianid.simulate.simulate`'s ``external_forces``).  Other keywords go to
    :func:`avianid.simulate.simulate` (:func:`simulation_options` makes them).
    """
    if aero is not None:
        from ..dynamics.aero import aero_external_forces

        if kwargs.get("external_forces") is not None:
            from ..errors import InputError

            raise InputError("give aero or external_forces, not both (combine them in one "
                             "external_forces callable)", field="aero")

        if not any(name.endswith("_shoulder_elevation") for name in bird.joint_names):
            from ..errors import InputError

            raise InputError("aerodynamics needs a model with wings (load_bird(..., wings=True))",
                             field="aero")
        kwargs["external_forces"] = lambda q, v: aero_external_forces(bird, q, v, aero)
    sim = simulate(bird.model, motion, stiffness, settings=settings, **kwargs)
    return GroundResult(bird=bird, simulation=sim, stiffness=stiffness)


# ---------------------------------------------------------------------------------------
# The job as every caller runs it (CLI, sweeps, notebooks)
# ---------------------------------------------------------------------------------------

# The names the simulation layer gives its parameters -> the GroundOptions fields they come
# from: the job's errors name the field the caller set (the CLI maps fields to options).
FIELD_OF = {"stiffness": "joint_stiffness", "joint_stiffness": "joint_stiffness",
            "damping": "joint_damping", "actuation": "actuation", "mode": "actuation",
            "stiffness_n_m_per_rad": "foot_stiffness", "damping_n_m_s_per_rad": "foot_damping",
            "friction_coefficient": "mu", "friction": "friction"}


@dataclass(frozen=True)
class GroundOptions:
    """One ground job.

    kinematics: bundled trial name or kinematics file; None: the bundled guinea fowl trial.
    species: None (the default): the species the kinematics file's ``species`` metadata
        names; else a species name (bundled or in ``species_dirs``), a TOML path, or a
        :class:`avianid.model.morphology.Morphology`, which the file's species must match.
    model: how the bird model is built (``wings`` None: by the data; the bundled guinea fowl
        trial has no wing motion, so its model is wingless, as the paper's).
    cutoff_hz: smoothing cut-off for 'sampling: dense' kinematics [Hz].
    stiffness: "soft" | "firm" | "hard" or the toe spring stiffness [N/m].
    integrator: "rk4" | "adaptive"; None: rk4 for the paper's (kinematic) model, adaptive
        for a dynamic run (PD / elastic joints, articulated foot, aerodynamics), which is stiff.
    dt_s: RK4 step [s] (the paper's 1e-5).
    actuation: "kinematic" | "pd" | "elastic" (see :func:`simulation_options`).
    joint_stiffness: K_p or spring k [N m/rad], a number or {joint: value}.
    joint_damping: K_d or c [N m s/rad], a number or {joint: value}; None: critical-type.
    joint_damping_ratio: damping ratio of the default joint damping [-].
    feedforward: add the fixed-foot inverse-dynamics torque.
    armature: rotor inertia [kg m^2]; None: :mod:`avianid.dynamics.actuation`'s default.
    foot_stiffness, foot_damping: articulated-foot joints [N m/rad], [N m s/rad]; None: the
        assumed defaults.
    aero: blade-element wing aerodynamics (still air) as external forces; needs wings and a
        trial with wing motion.
    t_end_s: end of the run [s]; None: the end of the kinematics.
    friction: the toes' friction law, "paper" | "loaded" | "coulomb"
        (:data:`avianid.dynamics.contact.FRICTION_LAWS`).
    mu: the "coulomb" law's friction coefficient [-].
    tangential_damping: the toes' friction damper c_t [N s/m] (the paper's 1000).
    interpolation: "cubic" or "quintic" for 'sampling: knots' files; None: the file's (cubic).
    force_plate: a force-plate record to compare (:mod:`avianid.jobs.force_plate`).
    force_plate_offset_s: its time offset [s]; None: estimated from F_y.
    species_dirs: more directories of species TOMLs (besides the bundled ones and
        ``AVIANID_SPECIES_PATH``'s).
    """

    kinematics: str | Path | None = None
    species: str | Path | Morphology | None = None
    model: ModelOptions = ModelOptions()
    cutoff_hz: float | None = None
    stiffness: str | float = "firm"
    integrator: str | None = None
    dt_s: float = 1e-5
    actuation: str = "kinematic"
    joint_stiffness: float | dict | None = None
    joint_damping: float | dict | None = None
    joint_damping_ratio: float = 1.0
    feedforward: bool = False
    armature: float | None = None
    foot_stiffness: float | None = None
    foot_damping: float | None = None
    aero: bool = False
    t_end_s: float | None = None
    friction: str = "paper"
    mu: float = 1.0
    tangential_damping: float = DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M
    interpolation: str | None = None
    force_plate: str | Path | None = None
    force_plate_offset_s: float | None = None
    species_dirs: tuple[str | Path, ...] = ()

    def __post_init__(self) -> None:
        if (self.interpolation, self.force_plate, self.force_plate_offset_s) != (None,) * 3:
            from .force_plate import check_force_plate_options  # none set: nothing to check

            check_force_plate_options(self.interpolation, self.force_plate,
                                      self.force_plate_offset_s)
        from ..dynamics.contact import STIFFNESS_PRESETS_N_PER_M
        from ..errors import UnknownNameError
        from ..simulate import INTEGRATOR_CHOICES

        if isinstance(self.stiffness, str):
            if self.stiffness not in STIFFNESS_PRESETS_N_PER_M:
                raise UnknownNameError("--stiffness preset", self.stiffness,
                                       STIFFNESS_PRESETS_N_PER_M)
        else:
            in_range(self.stiffness, "--stiffness (stiffness)", 1.0, 1e9, unit="N/m",
                     advice="the presets span 1e3 to 1e5 N/m")
        if self.integrator is not None and self.integrator not in INTEGRATOR_CHOICES:
            raise UnknownNameError("integrator", str(self.integrator), INTEGRATOR_CHOICES)
        in_range(self.dt_s, "--dt (dt_s)", 1e-7, 1e-3, unit="s", advice="the paper's RK4 step is 1e-5 s")
        in_range(self.tangential_damping, "--tangential-damping (tangential_damping)", 0.0, 1e7,
                 unit="N s/m", advice="the paper's is 1000 N s/m")
        for value, option, check in (
                (self.cutoff_hz, "--cutoff-hz (cutoff_hz)", positive),
                (self.foot_stiffness, "foot_stiffness", positive),
                (self.foot_damping, "foot_damping", non_negative),
                (self.armature, "armature", non_negative),
                (self.t_end_s, "t_end_s", positive)):
            if value is not None:
                check(value, option)
        positive(self.joint_damping_ratio, "joint_damping_ratio")
        object.__setattr__(self, "species_dirs", as_dirs(self.species_dirs))
        for value, option, check in ((self.joint_stiffness, "joint_stiffness", positive),
                                     (self.joint_damping, "joint_damping", non_negative)):
            for v in (value.values() if isinstance(value, dict) else
                      () if value is None else (value,)):
                check(v, option)

    @property
    def dynamic(self) -> bool:
        """A run with free joints or external forces (the multibody engine)."""
        return self.actuation != "kinematic" or self.model.foot != "rigid" or self.aero

    def resolved_integrator(self) -> str:
        """The integrator this run uses (a dynamic run needs the implicit adaptive one)."""
        return self.integrator or ("adaptive" if self.dynamic else "rk4")


@dataclass(frozen=True)
class GroundJob:
    """What one ground job gives: ``info`` (the JSON summary, ``run.json``) and the result."""

    options: GroundOptions
    info: dict
    result: GroundResult
    toe_off_time_s: float | None
    force_plate: object | None = None
    """The :class:`avianid.jobs.force_plate.ForcePlateComparison`, with a force plate."""


def _named_for_the_options(fn, *a, **kw):
    """fn(*a, **kw), its errors naming the GroundOptions field (:data:`FIELD_OF`) instead of
    the simulation layer's parameter."""
    from ..errors import InputError, UnknownNameError

    try:
        return fn(*a, **kw)
    except UnknownNameError as err:  # a joint name in joint_stiffness / joint_damping
        kind = err.kind
        for name, fld in FIELD_OF.items():
            kind = kind.replace(f"'{name}'", f"'{fld}'")
        raise UnknownNameError(kind, err.name, err.valid) from err
    except InputError as err:
        if err.field not in FIELD_OF:
            raise
        raise InputError(err.message, field=FIELD_OF[err.field], value=err.value) from err


CONTACT_MASS_RATIO_WARNING = 2.0
"""A ground job warns when the bird's mass differs from the paper's guinea fowl's by more than
this factor (either way) while it keeps the paper's contact constants (a stiffness preset,
the paper's friction damper): :func:`contact_scale_warnings`."""


def _three_digits(x: float) -> str:
    """x to three significant digits, without an exponent below 1e6 (1465.2 -> '1470')."""
    return f"{float(f'{x:.3g}'):g}" if x < 1e6 else f"{x:.3g}"


def contact_scale_warnings(sim, stiffness, tangential_damping: float, *,
                           dynamic: bool = False) -> list[str]:
    """[a warning] when the paper's contact constants meet a bird of another scale, else [].

    The stiffness presets and the friction damper (1000 N s/m) are the paper's, used on its
    1.42 kg guinea fowl; on a bird ``CONTACT_MASS_RATIO_WARNING`` times lighter or heavier
    they make another contact (relative to the bird's mass: the toe springs' period, the
    friction damper's time).  The warning gives both and the constants that keep the paper's
    contact dynamics (:func:`avianid.dynamics.contact.mass_scaled_contact`); ``dynamic`` (a
    run with driven or passive joints, or aerodynamics): it adds that the joints' constants
    need the same factor and that aerodynamic forces do not scale so.
    sim: the run's :class:`avianid.simulate.SimulationResult`; stiffness: the job's
    (a preset name or N/m); tangential_damping: the job's [N s/m]."""
    import math

    m = sim.total_mass_kg
    ratio = m / PAPER_BIRD_MASS_KG
    preset_k = isinstance(stiffness, str)
    paper_ct = tangential_damping == DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M
    if not (preset_k or paper_ct) or 1.0 / CONTACT_MASS_RATIO_WARNING <= ratio <= CONTACT_MASS_RATIO_WARNING:
        return []
    law = sim.contact
    k, ct = law.stiffness_n_per_m, law.tangential_damping_n_s_per_m
    n = len(sim.contact_names)
    k_s, ct_s = mass_scaled_contact(m, k, ct)
    paper = ([f"the {stiffness} preset {k:g} N/m"] if preset_k else []) + (
        [f"the friction damper {ct:g} N s/m"] if paper_ct else [])
    fix = ([f"--stiffness {_three_digits(k_s)}"] if preset_k else []) + (
        [f"--tangential-damping {_three_digits(ct_s)}"] if paper_ct else [])

    def times(mass, k_, ct_):  # toe springs' period, friction damper's time [ms]
        damper = f"{1e3 * mass / (n * ct_):.3g} ms" if ct_ > 0.0 else "no damper"
        return f"{2e3 * math.pi * math.sqrt(mass / (n * k_)):.3g} ms, {damper}"

    joints = ("; in this dynamic run the joints' gains, rotor inertia and the articulated "
              "foot's joint stiffness and damping need the same factor, and aerodynamic forces "
              "do not scale so" if dynamic else "")
    return [f"the contact constants are the paper's ({', '.join(paper)}), used on its "
            f"{PAPER_BIRD_MASS_KG:g} kg guinea fowl; per kilogram of this {m:.3g} kg bird they are "
            f"{1 / ratio:.3g} times the paper's (toe springs' period, friction damper's time on "
            f"its {n} contact points: {times(m, k, ct)}; at {PAPER_BIRD_MASS_KG:g} kg "
            f"{times(PAPER_BIRD_MASS_KG, k, ct)}). The paper's contact dynamics on this bird: "
            f"{' '.join(fix)} (the constants x m / {PAPER_BIRD_MASS_KG:g} kg; job fields "
            f"stiffness, tangential_damping){joints}"]


def _has_wings(bird: BirdModel) -> bool:
    return any(name.endswith("_shoulder_elevation") for name in bird.joint_names)


def ground_job(options: GroundOptions = GroundOptions(), *, motion=None, bird=None) -> GroundJob:
    """Run one ground job: model, trial, forward contact dynamics, windows, summary.

    ``motion`` / ``bird``: an already prepared joint motion (e.g. a modulated trial) or model
    instead of the options' kinematics / species (the sweeps' synthetic and scaled cases).
    """
    from ..errors import InputError

    opts = options.model
    trial = None
    wings_reason = "motion given"
    if motion is None:
        inputs = job_model("ground", options.kinematics,
                           bird.morphology if bird is not None else options.species,
                           opts if bird is None else replace(opts, wings=_has_wings(bird)),
                           cutoff_hz=options.cutoff_hz, species_dirs=options.species_dirs,
                           interpolation=options.interpolation)
        trial, opts, wings_reason = inputs.trial, inputs.model, inputs.wings_reason
        check_foot_level("ground", trial.file)
        bird = inputs.bird if bird is None else bird
        motion = trial.motion
    elif bird is None:
        if options.species is None:
            raise InputError("a motion given without a kinematics file names no species: give "
                             "the species (a name, TOML path or Morphology) or the bird",
                             field="species")
        opts = replace(opts, wings=bool(opts.wings))
        bird = job_bird(options.species, opts, species_dirs=options.species_dirs)
    else:
        opts = replace(opts, wings=_has_wings(bird))
    span = (options.t_end_s or motion.t_end) - motion.t_start
    work_bound(span / options.dt_s, MAX_STEPS, "integration steps", "dt_s",
               f"use a coarser --dt or a kinematics file spanning less time (it spans {span:g} s)")
    n = int(min(span / options.dt_s, MAX_CHECK_SAMPLES)) + 1
    check_motion_once(bird, motion, n, str(trial.path) if trial is not None else "motion")
    if opts.foot == "rigid" and (options.foot_stiffness is not None
                                 or options.foot_damping is not None):
        raise InputError("--foot-stiffness and --foot-damping (foot_stiffness, foot_damping) "
                         "need --foot articulated (foot='articulated')", field="foot")
    foot_k = (FOOT_DEFAULT_STIFFNESS_N_M_PER_RAD if options.foot_stiffness is None
              else options.foot_stiffness)
    foot_c = FOOT_DEFAULT_DAMPING_N_M_S_PER_RAD if options.foot_damping is None else options.foot_damping
    extra = _named_for_the_options(simulation_options, options.actuation,
                               joint_stiffness=options.joint_stiffness,
                               joint_damping=options.joint_damping,
                               joint_damping_ratio=options.joint_damping_ratio,
                               feedforward=options.feedforward, armature=options.armature,
                               foot=opts.foot, foot_stiffness=foot_k, foot_damping=foot_c)
    aero = None
    if options.aero:
        from ..dynamics.aero import WingAeroParams

        if not opts.wings:
            raise InputError(f"aerodynamics needs the wings (--wings, wings=True) and a trial "
                             f"with wing motion, but the model has none ({wings_reason})",
                             source=str(trial.path) if trial is not None else None, field="aero")
        aero = WingAeroParams()
    settings = SimulationSettings(integrator=options.resolved_integrator(), dt_s=options.dt_s,
                                  t_end_s=options.t_end_s)
    k = options.stiffness
    contact = k
    if (options.friction, options.mu, options.tangential_damping) != (
            "paper", 1.0, DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M):
        from ..dynamics.contact import ground_contact

        contact = _named_for_the_options(ground_contact, k, options.friction, options.mu,
                                         options.tangential_damping)
    try:
        result = _named_for_the_options(run_ground, bird, motion, contact, settings, aero=aero, **extra)
    except InputError as err:
        if trial is None or err.source is not None or err.field != "initial posture":
            raise
        # the start posture is the file's: name it
        raise InputError(err.message, source=str(trial.path), field=err.field,
                         value=err.value) from err
    act = extra.get("actuation")
    toe_off = trial.toe_off_time_s if trial is not None else None
    info = {"job": "ground", "species": bird.morphology.name,
            "kinematics": str(trial.path) if trial is not None else "motion given",
            "reconstructed": trial.reconstructed if trial is not None else False, "stiffness": k,
            "actuation_setting": "kinematic" if act is None else act.describe(),
            "actuation_options": {"mode": options.actuation,
                                  "joint_stiffness_n_m_per_rad": options.joint_stiffness,
                                  "joint_damping_n_m_s_per_rad": options.joint_damping,
                                  "feedforward": bool(options.feedforward)},
            "wings": opts.wings, "wings_reason": wings_reason, "foot": opts.foot,
            "foot_options": ({"stiffness_n_m_per_rad": foot_k, "damping_n_m_s_per_rad": foot_c}
                             if opts.foot != "rigid" else None),
            "aero": aero is not None,
            "stiffness_n_per_m": result.simulation.contact.stiffness_n_per_m,
            "friction": result.simulation.contact.friction,
            "mu": (result.simulation.contact.friction_coefficient
                   if result.simulation.contact.friction == "coulomb" else None),
            "tangential_damping_n_s_per_m": result.simulation.contact.tangential_damping_n_s_per_m,
            "experimental_toe_off_time_s": toe_off, "model_options": opts.to_dict(),
            "allow_implausible": bird.morphology.allow_implausible,
            "morphology": bird.morphology.to_dict(), **result.summary}
    info["interpolation"] = trial.interpolation if trial is not None else None
    info["warnings"] = (contact_scale_warnings(result.simulation, k, options.tangential_damping,
                                               dynamic=options.dynamic)
                        + (quintic_warnings(trial) if trial is not None else []))
    plate = None
    if options.force_plate is not None:
        from .force_plate import force_plate_comparison, ground_loads

        plate = force_plate_comparison(options.force_plate, ground_loads(result.simulation),
                                       options.force_plate_offset_s)
        info["force_plate"] = plate.info
    return GroundJob(options=options, info=info, result=result, toe_off_time_s=toe_off,
                     force_plate=plate)
