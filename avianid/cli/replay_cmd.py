"""``replay``: meshcat replays of result directories (static HTML or a live viewer)."""

from __future__ import annotations

from ._common import POSITIVE, number, output


def _cmd_replay(args) -> int:
    from ..errors import InputError
    from ..jobs.result_dir import load_replays

    if not (args.html or args.open):
        raise InputError("say what to do: --html FILE and/or --open", field="replay")
    output(args, "--html", directory=False)
    replays = load_replays(args.result_dir)  # the first in full, the others as labelled ghosts
    replay, ghosts = replays[0], replays[1:]
    from ..viz import ReplayStyle, write_static_html

    style = ReplayStyle(fps=args.fps, max_frames=args.max_frames, speed=args.speed)
    if args.html:
        write_static_html(replay, args.html, style, ghosts=ghosts)
        print(f"wrote {args.html}")
    if args.open:
        import time

        from ..viz import LiveViewer, draw_replay

        with LiveViewer() as viewer:
            draw_replay(viewer.vis, replay, style, ghosts=ghosts)
            print(f"meshcat replay at {viewer.url} (127.0.0.1 only); Ctrl-C to stop")
            try:
                while True:
                    time.sleep(1.0)
            except KeyboardInterrupt:
                pass
    return 0


def _add_replay(sub) -> None:
    s = sub.add_parser("replay", help="meshcat replay of a perch or ground result directory")
    s.add_argument("result_dir", nargs="+",
                   help="result directories; the second and later are drawn as labelled ghosts")
    s.add_argument("--html", help="write a self-contained static HTML replay (opens offline)")
    s.add_argument("--open", action="store_true",
                   help="serve a live meshcat viewer on 127.0.0.1 and wait")
    s.add_argument("--fps", type=number(0.0, 1000.0, lo_open=True), default=30.0)
    s.add_argument("--max-frames", type=number(2, 100_000, integer=True), default=200)
    s.add_argument("--speed", type=POSITIVE, default=None,
                   help="playback speed as a fraction of real time (0.1: slow motion); "
                        "default: --fps frames per second")
    s.set_defaults(func=_cmd_replay)


PARSERS = {"replay": _add_replay}
"""Each subcommand of this module -> the function adding its parser to the subparsers."""
