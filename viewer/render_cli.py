"""``inbetween render``: frames of a scene, offscreen, to a PNG folder, a GIF or an MP4.

``anim.cli`` registers this as the ``render`` subcommand (``add_arguments`` + ``run``);
``python -m viewer.render_cli`` runs it on its own. Nothing heavy (moderngl, PyAV) is
imported until ``run``. Bad input raises an ``anim.errors.AnimError`` (CaptureError,
SceneError, ...), which the CLI prints as one line with exit status 2; Ctrl-C publishes
the frames finished so far, says so, and exits 130.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence

from viewer import cli_args
from viewer.writers import CaptureError

__all__ = ["add_arguments", "main", "parse_frames", "parse_size", "run"]

EXIT_INTERRUPTED = 130

_FRAMES = re.compile(r"^\s*(\d*)\s*:\s*(\d*)\s*$")


def parse_size(text: str) -> tuple[int, int]:
    """Parse "1280x720" → (1280, 720); CaptureError naming the accepted form otherwise."""
    return cli_args.parse_size(text, option="--size", error=CaptureError)


def parse_frames(text: str | None, frame_count: int) -> range:
    """Parse "A:B" (half-open, like a Python slice; either end may be left out) or "N" → range.

    Checked against the scene: 0 <= A < B <= frame_count.
    """
    if text is None:
        return range(frame_count)
    stripped = text.strip()
    if stripped.isdigit():
        start, stop = int(stripped), int(stripped) + 1
    else:
        match = _FRAMES.match(text)
        if not match:
            raise CaptureError(
                f"--frames {text!r}: expected A:B (frames A to B-1, e.g. 0:900), A:, :B or N"
            )
        start = int(match[1]) if match[1] else 0
        stop = int(match[2]) if match[2] else frame_count
    if not 0 <= start < stop <= frame_count:
        raise CaptureError(
            f"--frames {text!r}: the scene has frames 0:{frame_count}; "
            f"need 0 <= A < B <= {frame_count}"
        )
    return range(start, stop)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``render`` options to ``parser`` (values are validated in ``run``)."""
    parser.add_argument(
        "scene", nargs="?", default=None, help="scene file (TOML/JSON); default: the lecture scene"
    )
    parser.add_argument(
        "--out",
        "-o",
        required=True,
        metavar="PATH",
        help="a folder (PNG sequence frame_00000.png ...), *.gif or *.mp4",
    )
    parser.add_argument("--fps", type=float, default=None, help="frame rate (default: the scene's)")
    parser.add_argument(
        "--size", default="1280x720", metavar="WxH", help="image size (default 1280x720)"
    )
    parser.add_argument(
        "--frames",
        default=None,
        metavar="A:B",
        help="frames A to B-1 (default: all); ranges rendered separately match one full run",
    )
    parser.add_argument("--spline", default=None, metavar="FAMILY", help="override spline family")
    parser.add_argument("--timing", default=None, metavar="MODE", help="override timing mode")
    parser.add_argument(
        "--samples",
        type=int,
        default=4,
        metavar="N",
        help="MSAA samples, clamped to the GL maximum (default 4; 0 = off)",
    )
    parser.add_argument("--overwrite", action="store_true", help="replace existing output files")
    parser.add_argument(
        "--crf", type=int, default=20, help="MP4 quality, 0 (lossless) to 51 (default 20)"
    )
    parser.add_argument(
        "--preset",
        default="veryfast",
        help="MP4 x264 speed preset: ultrafast ... veryslow (default veryfast)",
    )


_PRESETS = (
    "ultrafast",
    "superfast",
    "veryfast",
    "faster",
    "fast",
    "medium",
    "slow",
    "slower",
    "veryslow",
)


def run(args: argparse.Namespace) -> int:
    """Render as asked; 0 on success, 130 after Ctrl-C. Bad input raises AnimError."""
    from pathlib import Path

    from anim.scene import DEFAULT_SCENE, load_scene
    from viewer.capture import CaptureInterrupted, capture_scene
    from viewer.offscreen import scene_at_rate

    size = parse_size(args.size)
    if args.samples < 0:
        raise CaptureError(f"--samples {args.samples}: must be 0 (no MSAA) or more")
    if args.fps is not None and not args.fps > 0:
        raise CaptureError(f"--fps {args.fps}: must be a positive frame rate, e.g. 30")
    encoder: dict[str, object] = {}
    if str(args.out).lower().endswith(".mp4"):
        if not 0 <= args.crf <= 51:
            raise CaptureError(f"--crf {args.crf}: must be between 0 and 51")
        if args.preset not in _PRESETS:
            raise CaptureError(f"--preset {args.preset!r}: use one of {', '.join(_PRESETS)}")
        encoder = {"crf": args.crf, "preset": args.preset}
    scene = load_scene(Path(args.scene) if args.scene is not None else DEFAULT_SCENE)
    changes = {k: v for k, v in (("spline", args.spline), ("timing", args.timing)) if v}
    if changes:
        scene = scene.with_options(**changes)
    scene, fps = scene_at_rate(scene, args.fps)
    frames = parse_frames(args.frames, scene.frame_count)
    tty = sys.stderr.isatty()
    try:
        result, samples = capture_scene(
            scene,
            args.out,
            frames,
            size=size,
            samples=args.samples,
            overwrite=args.overwrite,
            progress=None,
            fps=fps,
            **encoder,
        )
    except CaptureInterrupted as stop:
        print(
            f"inbetween render: interrupted; {stop.result.summary()} "
            "(every frame written is complete)",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    if tty:
        note = f" ({samples}x MSAA, asked {args.samples})" if samples < args.samples else ""
        print(f"inbetween render: {result.summary()}{note}", file=sys.stderr)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry (``python -m viewer.render_cli``), same exit codes as ``inbetween``."""
    return cli_args.standalone_main(
        "inbetween render",
        __doc__,
        add_arguments,
        run,
        argv,
        error_prefix="inbetween render: error: ",
    )


if __name__ == "__main__":
    sys.exit(main())
