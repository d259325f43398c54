"""``perch`` and ``ground``: one job each, through the job layer."""

from __future__ import annotations

import argparse

from ._common import FORCE_HELP, NON_NEGATIVE, POSITIVE, figures, number, output, print_json

# The job options' field names -> the command-line options that set them: the job layer's
# errors name the field, the CLI's name the option (:func:`named_for_the_cli`).
OPTION_OF_FIELD = {"joint_stiffness": "--joint-stiffness", "joint_damping": "--joint-damping",
                   "actuation": "--actuation", "foot_stiffness": "--foot-stiffness",
                   "foot_damping": "--foot-damping", "mu": "--mu", "friction": "--friction",
                   "tangential_damping": "--tangential-damping",
                   "aero": "--aero", "wings": "--wings",
                   "species_dirs": "--species-dir", "dt_s": "--dt", "sample_step_s": "--sample-step"}
# fields that also name a kinematics file's metadata key: mapped only when no file is named
_OPTION_OF_FIELD_WITHOUT_FILE = {"toe_off_time_s": "--toe-off-time", "foot": "--foot"}


def named_for_the_cli(err):
    """``err`` (an avianid error from the job layer) naming the command-line option instead
    of the job option's field (:data:`OPTION_OF_FIELD`); other errors as they are."""
    from ..errors import InputError, UnknownNameError

    if isinstance(err, UnknownNameError):
        kind = err.kind
        for fld, option in OPTION_OF_FIELD.items():
            kind = kind.replace(f"'{fld}'", option)
        return err if kind == err.kind else UnknownNameError(kind, err.name, err.valid)
    if not isinstance(err, InputError):
        return err
    option = OPTION_OF_FIELD.get(err.field)
    if option is None and err.source is None:
        option = _OPTION_OF_FIELD_WITHOUT_FILE.get(err.field)
    if option is None:
        return err
    return type(err)(err.message, source=err.source, field=option, row=err.row, value=err.value)


def _model_options(args):
    from ..jobs.inputs import ModelOptions

    return ModelOptions(wings=getattr(args, "wings", None),
                        massive_legs=getattr(args, "massive_legs", False),
                        slenderness=getattr(args, "slenderness", None),
                        cog_shift_m=getattr(args, "cog_shift", 0.0) or 0.0,
                        foot=getattr(args, "foot", "rigid"),
                        allow_implausible=getattr(args, "allow_implausible", False))


def _data_options(args) -> dict:
    """The interpolation and force-plate options perch and ground share."""
    return {"interpolation": getattr(args, "interpolation", None),
            "force_plate": getattr(args, "force_plate", None),
            "force_plate_offset_s": getattr(args, "force_plate_offset", None)}


def perch_options(args):
    """The perch job's options from the command line."""
    from ..jobs.perch import PerchOptions

    return PerchOptions(kinematics=args.kinematics, species=args.species, model=_model_options(args),
                        species_dirs=tuple(args.species_dir or ()),
                        cutoff_hz=args.cutoff_hz, toe_off_time_s=args.toe_off_time,
                        sample_step_s=args.sample_step, aero=bool(args.aero),
                        **_data_options(args))


def _run_and_print(args, make_options, summary) -> int:
    """Run one perch or ground job (``make_options(args)``; ``--out`` checked first) and print
    its JSON or summary; the job layer's errors name the command-line options."""
    from ..errors import AvianidError
    from ..jobs.run import run_job

    try:
        options = make_options(args)
        output(args, "--out", directory=True)
        info = run_job(options, out=args.out, figures=figures, force=args.force).info
    except AvianidError as err:
        mapped = named_for_the_cli(err)
        if mapped is err:
            raise
        raise mapped from err
    if args.json:
        print_json(info)
        return 0
    print(summary(info))
    if args.out:
        print(f"  wrote {args.out}/ (timeseries.csv, run.json, figures)")
    return 0


def _cmd_perch(args) -> int:
    from ..jobs.summaries import format_perch

    return _run_and_print(args, perch_options, format_perch)


def _stiffness(text: str):
    from ..dynamics.contact import STIFFNESS_PRESETS_N_PER_M

    if text in STIFFNESS_PRESETS_N_PER_M:
        return text
    try:
        return POSITIVE(text)
    except argparse.ArgumentTypeError as err:
        raise argparse.ArgumentTypeError(
            f"expected {', '.join(STIFFNESS_PRESETS_N_PER_M)} or a number > 0 in N/m, got "
            f"{text!r}") from err


def _per_joint_arg(text: str):
    """A number, or joint=value pairs separated by commas (each joint once)."""
    usage = f"expected a number or joint=value pairs (tmt=500,ankle=500,...), got {text!r}"
    try:
        if "=" not in text:
            return NON_NEGATIVE(text)
        out = {}
        for part in text.split(","):
            name, _, value = part.partition("=")
            name = name.strip()
            if not name:
                raise argparse.ArgumentTypeError(f"a value without a joint name; {usage}")
            if name in out:
                raise argparse.ArgumentTypeError(f"joint {name!r} given twice; {usage}")
            out[name] = NON_NEGATIVE(value)
        return out
    except argparse.ArgumentTypeError as err:
        if "joint" in str(err):
            raise
        raise argparse.ArgumentTypeError(f"{err}; {usage}") from err
    except ValueError as err:
        raise argparse.ArgumentTypeError(usage) from err


def ground_options(args, stiffness=None):
    """The ground job's options from the command line."""
    from ..jobs.ground import GroundOptions

    return GroundOptions(kinematics=args.kinematics, species=args.species, model=_model_options(args),
                         species_dirs=tuple(args.species_dir or ()), cutoff_hz=args.cutoff_hz,
                         stiffness=args.stiffness if stiffness is None else stiffness,
                         integrator=args.integrator, dt_s=args.dt, actuation=args.actuation,
                         joint_stiffness=args.joint_stiffness, joint_damping=args.joint_damping,
                         feedforward=bool(args.feedforward), foot_stiffness=args.foot_stiffness,
                         foot_damping=args.foot_damping, aero=bool(args.aero),
                         friction=getattr(args, "friction", "paper"), mu=getattr(args, "mu", 1.0),
                         tangential_damping=args.tangential_damping, **_data_options(args))


def _cmd_ground(args) -> int:
    from ..jobs.summaries import format_ground

    return _run_and_print(args, ground_options, format_ground)


def add_trial_args(s, job) -> None:
    """The options perch and ground share: the trial, the species and the model."""
    import os

    from ..kinematics.trials import DEFAULT_SPECIES, DEFAULT_TRIALS
    from ..model.species_search import SPECIES_PATH_ENV

    s.add_argument("kinematics", nargs="?", default=None,
                   help=f"kinematics file (default: the bundled {DEFAULT_TRIALS[job]} "
                   "trial, a reconstruction)")
    s.add_argument("--species", default=None, metavar="NAME|PATH",
                   help="the species model: a name (binomial, common name or TOML file name, "
                   "among the bundled species and --species-dir) or a species TOML path "
                   f"(default: the one the kinematics file's 'species' names; the bundled "
                   f"trial's is {DEFAULT_SPECIES[job]}); the file's species must match it")
    s.add_argument("--species-dir", action="append", default=[], metavar="DIR",
                   help="a directory of species TOMLs to search too (repeatable; also "
                   f"{SPECIES_PATH_ENV}, {os.pathsep!r}-separated)")
    wings = s.add_mutually_exclusive_group()
    wings.add_argument("--wings", dest="wings", action="store_const", const=True, default=None,
                       help="model the wings (the file must have wing motion: every wing "
                       "column, or x_wing_* metadata); default: by the data")
    wings.add_argument("--no-wings", dest="wings", action="store_const", const=False,
                       help="the wingless model (wing motion in the file unused); default: "
                       "wings exactly when the file has wing motion")
    s.add_argument("--cutoff-hz", type=POSITIVE, default=None,
                   help="smoothing cut-off for 'sampling: dense' kinematics")
    s.add_argument("--interpolation", choices=("cubic", "quintic"), default=None,
                   help="spline through 'sampling: knots' data (overrides the file's "
                   "'interpolation'; default cubic, the paper's): quintic for densely, exactly "
                   "sampled motion")
    s.add_argument("--force-plate", metavar="GRF", default=None,
                   help="force-plate record to compare (CSV time_s, fx_n, fy_n[, cop_x_m, mz_n_m] "
                   "or an OpenSim external-loads .mot): force on the bird, +x forward, +y up")
    s.add_argument("--force-plate-offset", metavar="S", type=number(), default=None,
                   help="time offset [s] of the record (run time = record time + S); default: "
                   "estimated by cross-correlating F_y")
    s.add_argument("--massive-legs", action="store_true",
                   help="leg segments carry mass (default: massless legs, as the paper)")
    s.add_argument("--slenderness", type=number(1.0), default=None,
                   help="body spheroid length/width (default: the species value)")
    s.add_argument("--cog-shift", type=number(), default=0.0,
                   help="shift the body CoG forward along the body axis [m]")
    s.add_argument("--allow-implausible", action="store_true",
                   help="accept a morphology outside the plausible bird ranges "
                   "(recorded in run.json)")
    s.add_argument("--json", action="store_true")
    s.add_argument("--out", help="directory for timeseries.csv, run.json and figures")
    s.add_argument("--force", action="store_true", help=FORCE_HELP)


def _add_perch(sub) -> None:
    s = sub.add_parser("perch", help="perch take-off: gripping force and torque by inverse "
                       "dynamics, CoP, stability windows")
    add_trial_args(s, "perch")
    s.add_argument("--aero", action="store_true",
                   help="add quasi-steady blade-element wing aerodynamics (still air)")
    s.add_argument("--toe-off-time", type=POSITIVE, default=None,
                   help="toe-off time T [s] (default: the file's toe_off_time_s)")
    s.add_argument("--sample-step", type=POSITIVE, default=1e-3,
                   help="time step for the inverse dynamics [s]")
    s.set_defaults(func=_cmd_perch)


def _add_ground(sub) -> None:
    from ..dynamics.actuation import ACTUATION_MODES
    from ..dynamics.contact import (
        DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M,
        FRICTION_LAWS,
        STIFFNESS_PRESETS_N_PER_M,
    )
    from ..model.urdf import FOOT_MODELS
    from ..simulate import INTEGRATOR_CHOICES

    s = sub.add_parser("ground", help="ground take-off: forward simulation on compliant toe "
                       "springs (rocking, stutter, tipping, take-off)")
    add_trial_args(s, "ground")
    s.add_argument("--stiffness", type=_stiffness, default="firm",
                   help=", ".join(f"{k} ({v / 1e3:g} kN/m)" for k, v in STIFFNESS_PRESETS_N_PER_M.items())
                   + " or a value in N/m")
    s.add_argument("--integrator", choices=INTEGRATOR_CHOICES, default=None,
                   help="default: rk4 for the paper's model, adaptive (implicit Radau) when "
                   "joints are pd/elastic or the foot is articulated (those runs are stiff)")
    s.add_argument("--dt", type=POSITIVE, default=1e-5, help="RK4 step [s] (paper: 1e-5)")
    s.add_argument("--friction", choices=tuple(FRICTION_LAWS), default="paper",
                   help="toe friction: " + "; ".join(f"{k}: {v}" for k, v in FRICTION_LAWS.items()))
    s.add_argument("--mu", type=POSITIVE, default=1.0,
                   help="friction coefficient of --friction coulomb [-] (default 1)")
    s.add_argument("--tangential-damping", type=NON_NEGATIVE,
                   default=DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M, metavar="N_S_PER_M",
                   help="the toes' friction damper c_t [N s/m] (default 1000, the paper's, used "
                   "on its 1.42 kg guinea fowl; a bird of another mass gets a warning with the "
                   "mass-scaled value)")
    s.add_argument("--actuation", choices=ACTUATION_MODES, default="kinematic",
                   help="leg joints follow the kinematics exactly (the paper's), by PD "
                   "tracking, or through series-elastic springs")
    s.add_argument("--joint-stiffness", type=_per_joint_arg, default=None,
                   help="pd K_p or elastic spring stiffness [N m/rad]: one number, or "
                   "joint=value pairs, e.g. tmt=500,ankle=500,knee=300,hip=300")
    s.add_argument("--joint-damping", type=_per_joint_arg, default=None,
                   help="pd K_d or elastic damper [N m s/rad] (default: critically damped "
                   "on each joint's locked inertia)")
    s.add_argument("--feedforward", action="store_true",
                   help="pd/elastic: add the fixed-foot inverse-dynamics torque")
    s.add_argument("--foot", choices=FOOT_MODELS, default="rigid",
                   help="one rigid foot segment (the paper's) or hallux + two digit-III "
                   "segments on passive springs with three contacts")
    s.add_argument("--foot-stiffness", type=POSITIVE, default=None,
                   help="articulated foot joints' stiffness [N m/rad] (default 4, assumed)")
    s.add_argument("--foot-damping", type=number(0.0), default=None,
                   help="articulated foot joints' damping [N m s/rad] (default 0.02, assumed)")
    s.add_argument("--aero", action="store_true",
                   help="with --wings: blade-element wing aerodynamics (still air) as external "
                   "forces (the trial needs wing motion: wing columns or x_wing_* metadata)")
    s.set_defaults(func=_cmd_ground)


PARSERS = {"perch": _add_perch, "ground": _add_ground}
"""Each subcommand of this module -> the function adding its parser to the subparsers."""
