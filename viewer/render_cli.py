"""``inbetween render``: frames of a scene, offscreen, to a PNG folder, a GIF or an MP4.

``inbetween.cli`` registers this as the ``render`` subcommand (``add_arguments`` +
``run``); ``python -m viewer.render_cli`` runs it on its own. Nothing heavy (moderngl,
PyAV) is imported until ``run``. Bad input raises a ``ViewerError`` (CaptureError) or an
``AnimError`` (SceneError, a bad --frames or --fps), which the CLI prints as one line with
exit status 2. A finished render prints one summary line (frames, output, time) on stdout,
with a progress bar on stderr while it runs if stderr is a terminal; Ctrl-C publishes the
frames finished so far, says so, and exits 130.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

from anim.commands import (
    add_animation_option,
    add_override_options,
    check_fps,
    load,
    normalize_spline,
    parse_frames,
)
from viewer import cli_args
from viewer.writers import CaptureError

__all__ = ["add_arguments", "main", "parse_size", "run"]

EXIT_INTERRUPTED = 130
log = logging.getLogger(__name__)


def parse_size(text: str) -> tuple[int, int]:
    """Parse "1280x720" → (1280, 720), the same range as `view`; CaptureError otherwise."""
    return cli_args.parse_size(text, option="--size", smallest=cli_args.MIN_SIZE,
                               largest=cli_args.MAX_SIZE, error=CaptureError)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``render`` options to ``parser`` (values are validated in ``run``)."""
    parser.add_argument(
        "scene", nargs="?", default=None,
        help="scene file (TOML/JSON/glTF/GLB); default: the lecture scene"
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
    add_override_options(parser)
    add_animation_option(parser)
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
    """Render as asked; 0 on success, 1 without headless GL (one line saying what to
    install), 130 after Ctrl-C. Bad input raises ViewerError / AnimError."""
    from anim.scene import DEFAULT_SCENE
    from viewer.capture import CaptureInterrupted, capture_scene
    from viewer.offscreen import OffscreenUnavailable, scene_at_rate

    size = parse_size(args.size)
    if args.samples < 0:
        raise CaptureError(f"--samples {args.samples}: must be 0 (no MSAA) or more")
    check_fps(args.fps)
    encoder: dict[str, object] = {}
    if str(args.out).lower().endswith(".mp4"):
        if not 0 <= args.crf <= 51:
            raise CaptureError(f"--crf {args.crf}: must be between 0 and 51")
        if args.preset not in _PRESETS:
            raise CaptureError(f"--preset {args.preset!r}: use one of {', '.join(_PRESETS)}")
        encoder = {"crf": args.crf, "preset": args.preset}
    scene = load(args.scene if args.scene is not None else DEFAULT_SCENE, args.animation)
    changes = {k: v for k, v in (("spline", normalize_spline(args.spline)),
                                 ("timing", args.timing)) if v}
    if changes:
        scene = scene.with_options(**changes)
    scene, fps = scene_at_rate(scene, args.fps)
    frames = parse_frames(args.frames, scene.frame_count)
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
    except OffscreenUnavailable as err:  # a set-up problem, not an internal error
        log.error("%s", err)
        return 1
    except CaptureInterrupted as stop:
        log.warning("render interrupted; %s (every frame written is complete)",
                    stop.result.summary())
        return EXIT_INTERRUPTED
    note = f" ({samples}x MSAA, asked {args.samples})" if samples < args.samples else ""
    print(f"{result.summary()}{note}", flush=True)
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
