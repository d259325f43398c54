"""``kinematics`` and ``landmarks``: check, convert and derive joint-angle files."""

from __future__ import annotations

from ..errors import InputError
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


def _map_pairs(values) -> dict[str, str]:
    """--map MODEL=LANDMARK pairs -> {file name: landmark name}."""
    out = {}
    for text in values or ():
        model, sep, name = text.partition("=")
        if not sep or not model.strip() or not name.strip():
            raise InputError("expected MODEL=LANDMARK, e.g. --map toe_front=digit3 (the model's "
                             "landmark name = the file's body-part name)", field="--map",
                             value=text)
        out[name.strip()] = model.strip()
    return out


def _names(values) -> list[str]:
    return [n.strip() for v in values or () for n in v.split(",") if n.strip()]


def _cutoff(text: str):
    if text.strip().lower() == "auto":
        return "auto"
    return POSITIVE(text)


def _cmd_landmarks(args) -> int:
    from ..jobs.conversions import convert_landmarks

    output(args, "--out", directory=False)
    conv = convert_landmarks(args.file, fps=args.fps, facing=args.facing, y_axis=args.y_axis,
                             max_length_variation=args.max_length_variation,
                             species=args.species, out=args.out, names=_map_pairs(args.map),
                             ignore=_names(args.ignore), min_likelihood=args.min_likelihood,
                             max_gap_frames=args.max_gap_frames, cutoff_hz=args.cutoff_hz,
                             toe_off_time_s=args.toe_off_time, sagittal_axes=args.sagittal_axes)
    if args.json:
        print_json(conv.to_dict())
        return 0
    print(conv.angles.lengths.summary())
    for name, frames in conv.landmarks.filled:
        print(f"likelihood below {args.min_likelihood}: {name} interpolated in {frames} frame(s)")
    if conv.projection:
        p = conv.projection
        print(f"sagittal plane ({p.method}): forward {[round(float(v), 4) for v in p.forward]}, up "
              f"{[round(float(v), 4) for v in p.up]} (lab axes); out-of-plane RMS "
              f"{1e3 * p.out_of_plane_rms_m:.3g} mm")
    if conv.residual:
        r = conv.residual
        joints = ", ".join(f"{c} {r.channel_cutoff_hz[i]:.3g}" for i, c in enumerate(r.channels))
        print(f"cut-off {conv.cutoff_hz:.4g} Hz by residual analysis (Winter; per joint: "
              f"{joints} Hz; the highest is used)")
    elif conv.cutoff_hz is not None:
        print(f"cut-off {conv.cutoff_hz:.4g} Hz (given)")
    else:
        print(f"cut-off not found: {conv.cutoff_error}")
    if conv.toe_off:
        print(f"toe-off {conv.toe_off_time_s:.6g} s (row {conv.toe_off.row}), detected: "
              f"{conv.toe_off.rule}")
    elif conv.toe_off_time_s is not None:
        print(f"toe-off {conv.toe_off_time_s:.6g} s (given)")
    else:
        print(f"toe-off not detected: {conv.toe_off_error}")
    if args.out:
        print(f"wrote {args.out} ({len(conv.angles.t)} frames, relative joint angles plus "
              "foot_absolute_angle and body_absolute_angle [deg], sampling: dense, cutoff_hz "
              "and toe_off_time_s in the metadata)")
    return 0


def _add_kinematics(sub) -> None:
    s = sub.add_parser("kinematics", help="check a kinematics file (and convert it to .mot)")
    s.add_argument("file")
    s.add_argument("--cutoff-hz", type=POSITIVE, default=None,
                   help="smoothing cut-off for 'sampling: dense' files")
    s.add_argument("--to-mot", help="write the file's rows and joints as an OpenSim .mot file "
                   "(every coordinate of a run, resampled, with its model: export-opensim)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_kinematics)


def _add_landmarks(sub) -> None:
    s = sub.add_parser("landmarks", help="digitised 2D landmarks or C3D markers -> joint angles "
                       "ready for perch/ground, with a segment-length (digitising error) check")
    s.add_argument("file")
    s.add_argument("--fps", type=number(0.0, 1e7, lo_open=True), default=None,
                   help="frame rate (DeepLabCut/DLTdv)")
    s.add_argument("--facing", choices=("right", "left"), default=None)
    s.add_argument("--y-axis", choices=("up", "down"), default=None)
    s.add_argument("--max-length-variation", type=number(0.0, 1.0, lo_open=True), default=0.05,
                   help="warn when a segment length varies more than this fraction")
    s.add_argument("--species", default="unknown", help="species name for the output file")
    s.add_argument("--ignore", action="append", metavar="NAME",
                   help="body part or marker to leave out (repeatable or comma-separated)")
    s.add_argument("--map", action="append", metavar="MODEL=LANDMARK",
                   help="the file's name LANDMARK gives the model landmark MODEL (repeatable)")
    s.add_argument("--min-likelihood", type=number(0.0, 1.0), default=None, metavar="P",
                   help="DeepLabCut: drop points below this likelihood; interior gaps up to "
                   "--max-gap-frames are interpolated linearly, longer gaps are an error")
    s.add_argument("--max-gap-frames", type=number(0, 1e6, integer=True), default=5,
                   help="longest low-likelihood gap interpolated (default 5 frames)")
    s.add_argument("--cutoff-hz", type=_cutoff, default="auto", metavar="auto|HZ",
                   help="smoothing cut-off written into the output; auto (default): Winter's "
                   "residual analysis")
    s.add_argument("--toe-off-time", type=number(), default=None, metavar="S",
                   help="toe-off time [s] (default: detected from the toe landmarks)")
    s.add_argument("--sagittal-axes", default=None, metavar="AXES",
                   help="C3D: lab axes forward,up (e.g. x,z or -y,z) or 'fit' (default; "
                   "'fit:y' if y is up)")
    s.add_argument("--out", help="write a kinematics CSV ready for perch/ground")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_landmarks)


PARSERS = {"kinematics": _add_kinematics, "landmarks": _add_landmarks}
"""Each subcommand of this module -> the function adding its parser to the subparsers."""
