"""``kinematics`` and ``landmarks``: check, convert and derive joint-angle files."""

from __future__ import annotations

from ._common import POSITIVE, number, output, print_json


def _cmd_kinematics(args) -> int:
    from ..jobs.conversions import kinematics_summary

    output(args, "--to-mot", directory=False)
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
    from ..jobs.conversions import convert_landmarks

    output(args, "--out", directory=False)
    ang = convert_landmarks(args.file, fps=args.fps, facing=args.facing, y_axis=args.y_axis,
                            max_length_variation=args.max_length_variation,
                            species=args.species, out=args.out)
    print(ang.lengths.summary())
    if args.out:
        print(f"wrote {args.out} ({len(ang.t)} frames, relative joint angles, sampling: dense)")
    return 0


def add_parsers(sub) -> None:
    s = sub.add_parser("kinematics", help="check a kinematics file (and convert it to .mot)")
    s.add_argument("file")
    s.add_argument("--cutoff-hz", type=POSITIVE, default=None,
                   help="smoothing cut-off for 'sampling: dense' files")
    s.add_argument("--to-mot", help="write the file's rows and joints as an OpenSim .mot file "
                   "(every coordinate of a run, resampled, with its model: export-opensim)")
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
