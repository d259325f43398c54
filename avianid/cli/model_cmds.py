"""``info``, ``build-urdf`` and ``stability-map``: the model and the analytical map."""

from __future__ import annotations

import argparse

from ._common import FORCE_HELP, POSITIVE, figures, number, output, print_json


def _cmd_info(args) -> int:
    from ..jobs.model_info import model_info
    from ..jobs.summaries import format_model_info

    info = model_info(args.species, species_dirs=tuple(args.species_dir or ()),
                      allow_implausible=args.allow_implausible)
    if args.json:
        print_json(info)
        return 0
    print(format_model_info(info))
    return 0


def _cmd_build_urdf(args) -> int:
    from ..errors import InputError
    from ..model.morphology import available_species
    from ..model.urdf import URDF_DIR, write_urdfs

    if bool(args.out) == bool(args.in_package):
        raise InputError("say where to write: --out DIR, or --in-package for the package's "
                         "own urdf/ (not both)", field="--out")
    output(args, "--out", directory=True, replaced_whole=False)
    bundled = available_species()
    if args.in_package:  # the committed models come from the bundled species files only
        for name in args.species:
            if name not in bundled:
                raise InputError("--in-package regenerates the bundled species' committed "
                                 f"models ({', '.join(bundled)}); write your own species "
                                 "with --out DIR", source=str(name), field="species")
    for p in write_urdfs(args.species or bundled, args.out or URDF_DIR):
        print(p)
    return 0


def _float_list(text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from err
    if not values or not all(0.0 < v <= 90.0 for v in values):
        raise argparse.ArgumentTypeError(f"expected angles in (0, 90] deg, got {text!r}")
    return values


def _cmd_stability_map(args) -> int:
    from ..jobs.stability_map_files import stability_map_job

    output(args, "--out", directory=True)
    smap = stability_map_job(args.y_ratio, args.torque_ratio, args.angles, out=args.out,
                             figures=figures, force=args.force)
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


def _add_info(sub) -> None:
    s = sub.add_parser("info", help="print a species' model: joints, DOFs, masses, lengths")
    s.add_argument("--species", default="guinea_fowl", metavar="NAME|PATH",
                   help="a species name (binomial, common name or TOML file name, among the "
                   "bundled species and --species-dir) or a species TOML path (default: "
                   "guinea_fowl)")
    s.add_argument("--species-dir", action="append", default=[], metavar="DIR",
                   help="a directory of species TOMLs to search too (repeatable; also "
                   "AVIANID_SPECIES_PATH)")
    s.add_argument("--allow-implausible", action="store_true",
                   help="accept a morphology outside the plausible bird ranges")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_info)


def _add_build_urdf(sub) -> None:
    s = sub.add_parser("build-urdf", help="regenerate urdf/*.urdf from data/species/*.toml")
    s.add_argument("species", nargs="*", help="species names (default: all bundled)")
    s.add_argument("--out", help="output directory (files are written only inside it)")
    s.add_argument("--in-package", action="store_true",
                   help="write into the package's own urdf/ (the committed models)")
    s.set_defaults(func=_cmd_build_urdf)


def _add_stability_map(sub) -> None:
    s = sub.add_parser("stability-map", help="figure 5: stable CoG range vs acceleration angle")
    s.add_argument("--y-ratio", type=POSITIVE, default=1.0, help="y'_B = CoG height / foot length")
    s.add_argument("--torque-ratio", type=number(-1e3, 1e3), default=0.0,
                   help="T'_B = T_B / (|R| x_C); > 0 nose-up, < 0 nose-down")
    s.add_argument("--angles", type=_float_list, default=None,
                   help="acceleration angles [deg], comma-separated (default 1..90)")
    s.add_argument("--json", action="store_true")
    s.add_argument("--out", help="directory for CSV, JSON and the figure")
    s.add_argument("--force", action="store_true", help=FORCE_HELP)
    s.set_defaults(func=_cmd_stability_map)


PARSERS = {"info": _add_info, "build-urdf": _add_build_urdf, "stability-map": _add_stability_map}
"""Each subcommand of this module -> the function adding its parser to the subparsers."""
