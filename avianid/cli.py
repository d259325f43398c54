"""The ``avianid`` command: parse, call the library, print.  Thin on purpose.

Every subcommand prints a human summary, or one JSON object with ``--json``.  Any
:class:`avianid.errors.AvianidError` becomes a one-line ``avianid: error: ...`` message on
stderr and exit status 2; nothing is written half-way (outputs go to a temporary
directory that is moved into place only when complete).
"""

from __future__ import annotations

import argparse
import math
import re
import sys

from .errors import AvianidError

# argparse takes "-1e-5" or "-inf" for an option unless it looks like a negative number
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*([eE][-+]?\d+)?|\.\d+([eE][-+]?\d+)?|inf|infinity|nan)$",
                              re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``avianid: error: ...``, exit 2) and negative numbers
    in any notation taken as values."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):
        self.exit(2, f"avianid: error: {message} (see '{self.prog} --help')\n")


def number(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           integer: bool = False, unit: str = ""):
    """An argparse type: a finite number (an integer if ``integer``) in [lo, hi] (or (lo, hi]
    with ``lo_open``); argparse adds the option's name to the message."""

    def parse(text: str):
        kind = "an integer" if integer else "a number"
        try:
            x = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}") from None
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        u = f" {unit}" if unit else ""
        if lo is not None and (x <= lo if lo_open else x < lo):
            raise argparse.ArgumentTypeError(f"must be {'>' if lo_open else '>='} {lo:g}{u}, "
                                             f"got {text}")
        if hi is not None and x > hi:
            raise argparse.ArgumentTypeError(f"must be <= {hi:g}{u}, got {text}")
        return x

    parse.__name__ = "integer" if integer else "number"
    return parse


_POSITIVE = number(0.0, lo_open=True)
_NON_NEGATIVE = number(0.0)


def _output(args, option: str, *, directory: bool) -> None:
    """Refuse an unusable output path before any work (see avianid._files.check_output)."""
    from ._files import check_output

    value = getattr(args, option.lstrip("-").replace("-", "_"), None)
    if value:
        check_output(value, option, directory=directory)


def print_json(obj) -> None:
    from .jobs.files import dumps

    print(dumps(obj))


# ---- info / build-urdf ------------------------------------------------------------------
def _cmd_info(args) -> int:
    from .jobs.model_info import model_info
    from .jobs.summaries import format_model_info

    info = model_info(args.species)
    if args.json:
        print_json(info)
        return 0
    print(format_model_info(info))
    return 0


def _cmd_build_urdf(args) -> int:
    from .errors import InputError
    from .model.morphology import available_species
    from .model.urdf import URDF_DIR, write_urdfs

    if bool(args.out) == bool(args.in_package):
        raise InputError("say where to write: --out DIR, or --in-package for the package's "
                         "own urdf/ (not both)", field="--out")
    _output(args, "--out", directory=True)
    for p in write_urdfs(args.species or available_species(), args.out or URDF_DIR):
        print(p)
    return 0


# ---- stability-map ---------------------------------------------------------------------
def _float_list(text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from err
    if not values or not all(0.0 < v <= 90.0 for v in values):
        raise argparse.ArgumentTypeError(f"expected angles in (0, 90] deg, got {text!r}")
    return values


def _cmd_stability_map(args) -> int:
    from .jobs.stability_map_files import stability_map_job

    _output(args, "--out", directory=True)
    smap = stability_map_job(args.y_ratio, args.torque_ratio, args.angles, out=args.out,
                             figures=_figures, force=args.force)
    if args.json:
        d = smap.to_dict()
        print_json({k: d[k] for k in ("angles_deg", "x_aft", "x_fore", "y_ratio", "torque_ratio")})
        return 0
    print(f"stable CoG range x'_B (x_B / foot length; rear toe 0, front toe 1) at "
          f"y'_B = {smap.y_ratio:g}, T'_B = {smap.torque_ratio:g}")
    print("  angle [deg]      aft     fore")
    for a, lo, hi in zip(smap.angles_deg, smap.x_aft, smap.x_fore, strict=True):
        print(f"  {a:11.1f} {lo:8.3f} {hi:8.3f}")
    return 0


# ---- kinematics / landmarks ------------------------------------------------------------
def _cmd_kinematics(args) -> int:
    from .jobs.conversions import kinematics_summary

    _output(args, "--to-mot", directory=False)
    info = kinematics_summary(args.file, cutoff_hz=args.cutoff_hz, to_mot=args.to_mot)
    if args.json:
        print_json(info)
        return 0
    print(f"{args.file}: {info['provenance']} {info['convention']} kinematics of "
          f"{info['species']}, {info['rows']} rows over [{info['t_start_s']:g}, "
          f"{info['t_end_s']:g}] s ({info['sampling']})")
    print(f"  source: {info['source']}")
    for n, r in info["joints"].items():
        print(f"  {n:<26} {r['min_deg']:8.2f} .. {r['max_deg']:8.2f} deg (relative coordinates)")
    if args.to_mot:
        print(f"  wrote {args.to_mot}")
    return 0


def _cmd_landmarks(args) -> int:
    from .jobs.conversions import convert_landmarks

    _output(args, "--out", directory=False)
    ang = convert_landmarks(args.file, fps=args.fps, facing=args.facing, y_axis=args.y_axis,
                            max_length_variation=args.max_length_variation,
                            species=args.species, out=args.out)
    print(ang.lengths.summary())
    if args.out:
        print(f"wrote {args.out} ({len(ang.t)} frames, relative joint angles, sampling: dense)")
    return 0


# ---- perch / ground --------------------------------------------------------------------
def _figures(job: str, stage, **results) -> list:
    """Write a job's figures into ``stage`` (matplotlib, via the leaf viz package)."""
    from .viz.jobs import figures_for_job

    return figures_for_job(job, stage, **results)


def _model_options(args):
    from .jobs.inputs import ModelOptions

    return ModelOptions(wings=not getattr(args, "no_wings", False),
                        massive_legs=getattr(args, "massive_legs", False),
                        slenderness=getattr(args, "slenderness", None),
                        cog_shift_m=getattr(args, "cog_shift", 0.0) or 0.0,
                        foot=getattr(args, "foot", "rigid"),
                        allow_implausible=getattr(args, "allow_implausible", False))


def perch_options(args):
    """The perch job's options from the command line."""
    from .jobs.perch import PerchOptions

    return PerchOptions(kinematics=args.kinematics, species=args.species, model=_model_options(args),
                        cutoff_hz=args.cutoff_hz, toe_off_time_s=args.toe_off_time,
                        sample_step_s=args.sample_step, aero=bool(args.aero))


def _run_and_print(args, options, summary) -> int:
    """Run one perch or ground job (``--out`` checked first) and print its JSON or summary."""
    from .jobs.run import run_job

    _output(args, "--out", directory=True)
    info = run_job(options, out=args.out, figures=_figures, force=args.force).info
    if args.json:
        print_json(info)
        return 0
    print(summary(info))
    if args.out:
        print(f"  wrote {args.out}/ (timeseries.csv, run.json, figures)")
    return 0


def _cmd_perch(args) -> int:
    from .jobs.summaries import format_perch

    return _run_and_print(args, perch_options(args), format_perch)


def _stiffness(text: str):
    from .dynamics.contact import STIFFNESS_PRESETS_N_PER_M

    if text in STIFFNESS_PRESETS_N_PER_M:
        return text
    try:
        return _POSITIVE(text)
    except argparse.ArgumentTypeError as err:
        raise argparse.ArgumentTypeError(
            f"expected {', '.join(STIFFNESS_PRESETS_N_PER_M)} or a number > 0 in N/m, got "
            f"{text!r}") from err


def _per_joint_arg(text: str):
    """A number, or joint=value pairs separated by commas (each joint once)."""
    usage = f"expected a number or joint=value pairs (tmt=500,ankle=500,...), got {text!r}"
    try:
        if "=" not in text:
            return _NON_NEGATIVE(text)
        out = {}
        for part in text.split(","):
            name, _, value = part.partition("=")
            name = name.strip()
            if not name:
                raise argparse.ArgumentTypeError(f"a value without a joint name; {usage}")
            if name in out:
                raise argparse.ArgumentTypeError(f"joint {name!r} given twice; {usage}")
            out[name] = _NON_NEGATIVE(value)
        return out
    except argparse.ArgumentTypeError as err:
        if "joint" in str(err):
            raise
        raise argparse.ArgumentTypeError(f"{err}; {usage}") from err
    except ValueError as err:
        raise argparse.ArgumentTypeError(usage) from err


def ground_options(args, stiffness=None):
    """The ground job's options from the command line."""
    from .jobs.ground import GroundOptions

    return GroundOptions(kinematics=args.kinematics, species=args.species, model=_model_options(args),
                         cutoff_hz=args.cutoff_hz,
                         stiffness=args.stiffness if stiffness is None else stiffness,
                         integrator=args.integrator, dt_s=args.dt, actuation=args.actuation,
                         joint_stiffness=args.joint_stiffness, joint_damping=args.joint_damping,
                         feedforward=bool(args.feedforward), foot_stiffness=args.foot_stiffness,
                         foot_damping=args.foot_damping, aero=bool(args.aero),
                         friction=getattr(args, "friction", "paper"), mu=getattr(args, "mu", 1.0))


def _cmd_ground(args) -> int:
    from .jobs.summaries import format_ground

    return _run_and_print(args, ground_options(args), format_ground)


# ---- replay / bench / reproduce ---------------------------------------------------------
def _cmd_replay(args) -> int:
    from .errors import InputError
    from .jobs.result_dir import load_replays

    if not (args.html or args.open):
        raise InputError("say what to do: --html FILE and/or --open", field="replay")
    _output(args, "--html", directory=False)
    replays = load_replays(args.result_dir)  # the first in full, the others as labelled ghosts
    replay, ghosts = replays[0], replays[1:]
    from .viz import ReplayStyle, write_static_html

    style = ReplayStyle(fps=args.fps, max_frames=args.max_frames, speed=args.speed)
    if args.html:
        write_static_html(replay, args.html, style, ghosts=ghosts)
        print(f"wrote {args.html}")
    if args.open:
        import time

        from .viz import LiveViewer, draw_replay

        with LiveViewer() as viewer:
            draw_replay(viewer.vis, replay, style, ghosts=ghosts)
            print(f"meshcat replay at {viewer.url} (127.0.0.1 only); Ctrl-C to stop")
            try:
                while True:
                    time.sleep(1.0)
            except KeyboardInterrupt:
                pass
    return 0


def _cmd_bench(args) -> int:
    from .studies.bench import format_bench, run_bench

    r = run_bench(sweep=not args.no_sweep, repeats=args.repeats, dynamic=not args.no_dynamic)
    if args.json:
        print_json(r)
    else:
        print(format_bench(r))
    return 0


def _cmd_reproduce(args) -> int:
    import time

    from .studies.reproduce_files import write_reproduction

    _output(args, "--out", directory=True)
    t0 = time.perf_counter()
    rep = write_reproduction(args.out, max_frames=args.max_frames, progress=not args.quiet,
                             force=args.force)
    n_ok = sum(r.agrees is True for r in rep.rows)
    n_no = sum(r.agrees is False for r in rep.rows)
    print(f"avianid reproduce: {n_ok} of {len(rep.rows)} paper statements agree, {n_no} do not "
          f"(kinematics are reconstructions); {time.perf_counter() - t0:.1f} s")
    print(f"  wrote {args.out}/REPORT.md, REPORT.html, figures/, csv/, replays/")
    return 0


_FORCE_HELP = ("replace --out even when it exists and is not an avianid result (it is "
               "always replaced whole, never merged)")


_DASK_SCHEMES = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


def _cmd_sweep(args) -> int:
    from .errors import InputError
    from .studies.sweep import run_from_args
    from .studies.sweep.spec import MAX_CASES, case_limit

    if args.workers is not None and args.workers < 0:
        raise InputError(f"must be >= 0 (0: in-process), got {args.workers}", field="--workers")
    if args.scheduler is not None:
        scheme, sep, rest = args.scheduler.partition("://")
        if not (sep and scheme in _DASK_SCHEMES and rest) and not re.fullmatch(
                r"[\w.-]+:\d+", args.scheduler):
            raise InputError(f"{args.scheduler!r} is not a Dask scheduler address; give "
                             "tcp://HOST:PORT (or tls://, ws://, wss://, ucx://, inproc://)",
                             field="--scheduler", value=args.scheduler)
    _output(args, "--out", directory=True)
    with case_limit(args.max_cases or MAX_CASES):
        return run_from_args(args)


def build_parser() -> argparse.ArgumentParser:
    from .dynamics.actuation import ACTUATION_MODES
    from .dynamics.contact import FRICTION_LAWS, STIFFNESS_PRESETS_N_PER_M
    from .model.urdf import FOOT_MODELS
    from .simulate import INTEGRATOR_CHOICES

    p = _Parser(prog="avianid", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("info", help="print a species' model: joints, DOFs, masses, lengths")
    s.add_argument("--species", default="guinea_fowl", help="bundled name or path to a TOML")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_info)

    s = sub.add_parser("build-urdf", help="regenerate urdf/*.urdf from data/species/*.toml")
    s.add_argument("species", nargs="*", help="species names (default: all bundled)")
    s.add_argument("--out", help="output directory (files are written only inside it)")
    s.add_argument("--in-package", action="store_true",
                   help="write into the package's own urdf/ (the committed models)")
    s.set_defaults(func=_cmd_build_urdf)

    s = sub.add_parser("stability-map", help="figure 5: stable CoG range vs acceleration angle")
    s.add_argument("--y-ratio", type=_POSITIVE, default=1.0, help="y'_B = CoG height / foot length")
    s.add_argument("--torque-ratio", type=number(-1e3, 1e3), default=0.0,
                   help="T'_B = T_B / (|R| x_C); > 0 nose-up, < 0 nose-down")
    s.add_argument("--angles", type=_float_list, default=None,
                   help="acceleration angles [deg], comma-separated (default 1..90)")
    s.add_argument("--json", action="store_true")
    s.add_argument("--out", help="directory for CSV, JSON and the figure")
    s.add_argument("--force", action="store_true", help=_FORCE_HELP)
    s.set_defaults(func=_cmd_stability_map)

    s = sub.add_parser("kinematics", help="check a kinematics file (and convert it to .mot)")
    s.add_argument("file")
    s.add_argument("--cutoff-hz", type=_POSITIVE, default=None,
                   help="smoothing cut-off for 'sampling: dense' files")
    s.add_argument("--to-mot", help="write the kinematics as an OpenSim .mot file")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_kinematics)

    s = sub.add_parser("landmarks", help="digitised 2D landmarks -> joint angles, with a "
                       "segment-length (digitising error) check")
    s.add_argument("file")
    s.add_argument("--fps", type=number(0.0, 1e7, lo_open=True), default=None,
                   help="frame rate (DeepLabCut/DLTdv)")
    s.add_argument("--facing", choices=("right", "left"), default=None)
    s.add_argument("--y-axis", choices=("up", "down"), default=None)
    s.add_argument("--max-length-variation", type=number(0.0, 1.0, lo_open=True), default=0.05,
                   help="warn when a segment length varies more than this fraction")
    s.add_argument("--species", default="unknown", help="species name for the output file")
    s.add_argument("--out", help="write a relative-convention kinematics CSV")
    s.set_defaults(func=_cmd_landmarks)

    def add_trial_args(s, job):
        from .kinematics.trials import DEFAULT_SPECIES, DEFAULT_TRIALS

        s.add_argument("kinematics", nargs="?", default=None,
                       help=f"kinematics file (default: the bundled {DEFAULT_TRIALS[job]} "
                       "trial, a reconstruction)")
        s.add_argument("--species", default=DEFAULT_SPECIES[job],
                       help="bundled species name or path to a species TOML")
        s.add_argument("--cutoff-hz", type=_POSITIVE, default=None,
                       help="smoothing cut-off for 'sampling: dense' kinematics")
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
        s.add_argument("--force", action="store_true", help=_FORCE_HELP)

    s = sub.add_parser("perch", help="perch take-off: gripping force and torque by inverse "
                       "dynamics, CoP, stability windows")
    add_trial_args(s, "perch")
    s.add_argument("--no-wings", action="store_true", help="model without wings")
    s.add_argument("--aero", action="store_true",
                   help="add quasi-steady blade-element wing aerodynamics (still air)")
    s.add_argument("--toe-off-time", type=_POSITIVE, default=None,
                   help="toe-off time T [s] (default: the file's toe_off_time_s)")
    s.add_argument("--sample-step", type=_POSITIVE, default=1e-3,
                   help="time step for the inverse dynamics [s]")
    s.set_defaults(func=_cmd_perch)

    s = sub.add_parser("ground", help="ground take-off: forward simulation on compliant toe "
                       "springs (rocking, stutter, tipping, take-off)")
    add_trial_args(s, "ground")
    s.add_argument("--stiffness", type=_stiffness, default="firm",
                   help=", ".join(f"{k} ({v / 1e3:g} kN/m)" for k, v in STIFFNESS_PRESETS_N_PER_M.items())
                   + " or a value in N/m")
    s.add_argument("--integrator", choices=INTEGRATOR_CHOICES, default=None,
                   help="default: rk4 for the paper's model, adaptive (implicit Radau) when "
                   "joints are pd/elastic or the foot is articulated (those runs are stiff)")
    s.add_argument("--dt", type=_POSITIVE, default=1e-5, help="RK4 step [s] (paper: 1e-5)")
    s.add_argument("--friction", choices=tuple(FRICTION_LAWS), default="paper",
                   help="toe friction: " + "; ".join(f"{k}: {v}" for k, v in FRICTION_LAWS.items()))
    s.add_argument("--mu", type=_POSITIVE, default=1.0,
                   help="friction coefficient of --friction coulomb [-] (default 1)")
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
    s.add_argument("--foot-stiffness", type=_POSITIVE, default=None,
                   help="articulated foot joints' stiffness [N m/rad] (default 4, assumed)")
    s.add_argument("--foot-damping", type=number(0.0), default=None,
                   help="articulated foot joints' damping [N m s/rad] (default 0.02, assumed)")
    s.add_argument("--wings", dest="no_wings", action="store_false", default=True,
                   help="include the wings (default: none, as the paper's guinea fowl)")
    s.add_argument("--aero", action="store_true",
                   help="with --wings: blade-element wing aerodynamics (still air) as external "
                   "forces (the trial needs wing motion: wing columns or x_wing_* metadata)")
    s.set_defaults(func=_cmd_ground)

    s = sub.add_parser("replay", help="meshcat replay of a perch or ground result directory")
    s.add_argument("result_dir", nargs="+",
                   help="result directories; the second and later are drawn as labelled ghosts")
    s.add_argument("--html", help="write a self-contained static HTML replay (opens offline)")
    s.add_argument("--open", action="store_true",
                   help="serve a live meshcat viewer on 127.0.0.1 and wait")
    s.add_argument("--fps", type=number(0.0, 1000.0, lo_open=True), default=30.0)
    s.add_argument("--max-frames", type=number(2, 100_000, integer=True), default=200)
    s.add_argument("--speed", type=_POSITIVE, default=None,
                   help="playback speed as a fraction of real time (0.1: slow motion); "
                        "default: --fps frames per second")
    s.set_defaults(func=_cmd_replay)

    s = sub.add_parser("reproduce", help="the whole paper on the bundled data: figures, CSV, "
                       "HTML replays and REPORT.md (the main job)")
    s.add_argument("--out", default="avianid-results", help="output directory")
    s.add_argument("--force", action="store_true", help=_FORCE_HELP)
    s.add_argument("--max-frames", type=number(2, 100_000, integer=True), default=120,
                   help="frames per HTML replay")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_reproduce)

    s = sub.add_parser("bench", help="measure the speed of the ground and perch jobs")
    s.add_argument("--json", action="store_true")
    s.add_argument("--repeats", type=number(1, 1000, integer=True), default=3)
    s.add_argument("--no-sweep", action="store_true", help="skip the sweep throughput figure")
    s.add_argument("--no-dynamic", action="store_true",
                   help="skip the PD / series-elastic / articulated-foot runs")
    s.set_defaults(func=_cmd_bench)

    from .studies import sweep
    from .studies.sweep import spec as sweep_spec

    s = sub.add_parser("sweep", help="run a parameter sweep locally or on a Dask cluster",
                       epilog=sweep.parameters_text(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    sweep.add_arguments(s)
    s.add_argument("--max-cases", type=number(1, integer=True), default=None,
                   help="allow a spec with more cases than the default limit "
                   f"({sweep_spec.MAX_CASES})")
    s.set_defaults(func=_cmd_sweep)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except AvianidError as err:
        print(f"avianid: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # the file system refused a write (full, read-only, vanished)
        where = f"{err.filename}: " if err.filename else ""
        print(f"avianid: error: {where}{err.strerror or err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
