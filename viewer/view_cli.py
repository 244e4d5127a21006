"""`inbetween view [SCENE]`: the interactive window's command-line options.

inbetween/cli.py registers this as the `view` subcommand and also runs it for a bare
`inbetween` (default scene). glfw and moderngl are imported only inside run().
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from anim.commands import add_animation_option
from viewer.cli_args import (
    MAX_SIZE,
    MIN_SIZE,
    argparse_type,
    parse_positive_int,
    parse_seconds,
    parse_size,
    standalone_main,
)
from viewer.errors import ViewerError


class ViewArgumentError(ViewerError):
    """A `view` option with a value it cannot use."""


def _window_size(text: str) -> tuple[int, int]:
    return parse_size(text, option=None, smallest=MIN_SIZE, largest=MAX_SIZE)


_size = argparse_type(_window_size, "size")
_seconds = argparse_type(parse_seconds, "seconds")
_positive_int = argparse_type(parse_positive_int, "positive int")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The `view` subcommand's arguments (scene optional → the lecture's default scene)."""
    parser.add_argument("scene", nargs="?", default=None,
                        help="scene file (TOML, JSON, glTF or GLB); default: the lecture's "
                        "scene")  # fmt: skip
    parser.add_argument("--size", type=_size, default=(1280, 720), metavar="WxH",
                        help="window size in screen units (default 1280x720)")  # fmt: skip
    parser.add_argument("--samples", type=int, choices=(0, 2, 4), default=None,
                        help="MSAA samples for the moving objects (default 4)")  # fmt: skip
    parser.add_argument("--at", type=_seconds, default=0.0, metavar="SECONDS",
                        help="start at this scene time")  # fmt: skip
    parser.add_argument("--paused", action="store_true", help="start paused")
    parser.add_argument("--speed", type=float, default=1.0, help="playback speed factor")
    parser.add_argument("--max-frames", type=_positive_int, default=None, metavar="N",
                        help="quit after N frames (tests, benchmarks)")  # fmt: skip
    parser.add_argument("--quit-after", type=_seconds, default=None, metavar="SECONDS",
                        help="quit after this many wall-clock seconds")  # fmt: skip
    parser.add_argument("--screenshot", type=Path, default=None, metavar="PNG",
                        help="save the first frame to PNG and quit")  # fmt: skip
    parser.add_argument("--screenshot-dir", type=Path, default=None, metavar="DIR",
                        help="where S saves screenshots (default: screenshots/ beside the "
                        "scene file; ./screenshots/ for a bundled scene)")  # fmt: skip
    parser.add_argument("--no-watch", action="store_true",
                        help="do not reload the scene file when it changes")  # fmt: skip
    parser.add_argument("--no-vsync", action="store_true",
                        help="swap interval 0: frames as fast as they come")  # fmt: skip
    parser.add_argument("--stats", action="store_true",
                        help="print frame-time statistics on exit")  # fmt: skip
    parser.add_argument("--keys", action="store_true",
                        help="print the hotkey table and exit (no window)")  # fmt: skip
    add_animation_option(parser)


def run(args: argparse.Namespace) -> int:
    """Open the window as the arguments say; returns the exit code (Viewer/AnimError → exit 2)."""
    from viewer import hotkeys

    if getattr(args, "keys", False):
        print("\n".join(hotkeys.help_lines()))
        return 0
    if not (math.isfinite(args.speed) and args.speed > 0):
        raise ViewArgumentError(f"--speed must be a number > 0, got {args.speed!r}")
    from viewer.window import DisplayError, WindowConfig, run_window

    config = WindowConfig(
        size=(int(args.size[0]), int(args.size[1])),
        samples=args.samples,
        start=args.at,
        paused=args.paused,
        speed=args.speed,
        max_frames=args.max_frames,
        quit_after=args.quit_after,
        screenshot=args.screenshot,
        screenshot_dir=args.screenshot_dir,
        watch=not args.no_watch,
        stats=args.stats,
        vsync=not args.no_vsync,
        animation=args.animation,
    )
    try:
        return run_window(args.scene, config)
    except DisplayError as err:
        print(err, file=sys.stderr)  # exactly one line, no "error:" prefix, no traceback
        return 2


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry (python -m viewer.view_cli), same exit codes as `inbetween view`."""
    return standalone_main("inbetween view", __doc__, add_arguments, run, argv,
                           error_prefix="inbetween: ")  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
