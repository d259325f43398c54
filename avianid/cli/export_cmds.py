"""``export-opensim`` and ``export-mjcf``: the model (and a result's motion) for OpenSim and MuJoCo."""

from __future__ import annotations

from ._common import FORCE_HELP, number, output, print_json


def _model_options(args, given: bool):
    from ..jobs.inputs import ModelOptions

    if not given:
        return None
    return ModelOptions(wings=not args.no_wings, massive_legs=args.massive_legs, foot=args.foot,
                        allow_implausible=args.allow_implausible)


def _model_given(args) -> bool:
    return bool(args.no_wings or args.massive_legs or args.foot != "rigid" or args.allow_implausible)


def _cmd_export_opensim(args) -> int:
    from ..jobs.export_opensim import export_opensim

    if args.result_dir is not None and args.allow_implausible:
        from ..errors import InputError

        raise InputError("a result directory carries its own morphology (its run.json records "
                         "allow_implausible); drop the flag", field="--allow-implausible")
    output(args, "--out", directory=True)
    info = export_opensim(args.out, result_dir=args.result_dir, species=args.species,
                          model=_model_options(args, _model_given(args)), step_s=args.step,
                          force=args.force, species_dirs=tuple(args.species_dir))
    if args.json:
        print_json(info)
        return 0
    print(f"wrote {args.out}/: {', '.join(info['files'].values())}")
    light = info["negligible_mass_links"]
    print(f"  {len(info['coordinates'])} coordinates; " + (
        f"massless links ({', '.join(light)}) carry {info['negligible_mass_kg']:g} kg each"
        if light else "no massless links"))
    if "rows" in info:
        print(f"  {info['rows']} rows every {info['step_s']:g} s over [{info['t_start_s']:g}, "
              f"{info['t_end_s']:g}] s; coordinates from the {info['coordinates_source']}")
    if info.get("warning"):
        print(f"  warning: {info['warning']}")
    return 0


def _cmd_export_mjcf(args) -> int:
    from ..jobs.export_mjcf import export_mjcf

    info = export_mjcf(args.out, args.species, _model_options(args, True),
                       species_dirs=tuple(args.species_dir))
    if args.json:
        print_json(info)
        return 0
    print(f"wrote {args.out}: MuJoCo model {info['model']}, {info['mass_kg']:g} kg, "
          f"{len(info['joints'])} joints; massless links carry {info['negligible_mass_kg']:g} kg each")
    return 0


def _model_args(s) -> None:
    from ..model.urdf import FOOT_MODELS

    s.add_argument("--no-wings", action="store_true", help="model without wings")
    s.add_argument("--massive-legs", action="store_true",
                   help="leg segments carry mass (default: massless legs, as the paper)")
    s.add_argument("--foot", choices=FOOT_MODELS, default="rigid", help="foot model")
    s.add_argument("--species-dir", action="append", default=[], metavar="DIR",
                   help="a directory of species TOMLs to search too (repeatable)")
    s.add_argument("--allow-implausible", action="store_true",
                   help="accept a morphology outside the plausible bird ranges")
    s.add_argument("--json", action="store_true")


def _add_export_opensim(sub) -> None:
    s = sub.add_parser("export-opensim", help="OpenSim model (.osim) of a species, or of a "
                       "result with its coordinates (.mot), toe loads and an inverse-dynamics "
                       "setup")
    s.add_argument("result_dir", nargs="?", default=None,
                   help="result directory of `avianid perch|ground --out` (or give --species)")
    s.add_argument("--species", default=None, metavar="NAME|PATH",
                   help="species name (among the bundled ones, --species-dir and "
                   "AVIANID_SPECIES_PATH) or species TOML: the model only")
    s.add_argument("--out", required=True, help="output directory (replaced whole)")
    s.add_argument("--step", type=number(1e-6, 0.1, unit="s"), default=None,
                   help="time step of the exported coordinates and toe loads [s] (default: "
                   "the result's own sampling step, nothing resampled)")
    s.add_argument("--force", action="store_true", help=FORCE_HELP)
    _model_args(s)
    s.set_defaults(func=_cmd_export_opensim)


def _add_export_mjcf(sub) -> None:
    s = sub.add_parser("export-mjcf", help="MuJoCo model (MJCF) of a species")
    s.add_argument("--species", required=True, metavar="NAME|PATH",
                   help="species name (among the bundled ones, --species-dir and "
                   "AVIANID_SPECIES_PATH) or species TOML")
    s.add_argument("--out", required=True, help="MJCF file to write (FILE.xml)")
    _model_args(s)
    s.set_defaults(func=_cmd_export_mjcf)


PARSERS = {"export-opensim": _add_export_opensim, "export-mjcf": _add_export_mjcf}
"""Each subcommand of this module -> the function adding its parser to the subparsers."""
