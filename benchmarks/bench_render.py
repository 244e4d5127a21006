"""Offscreen render and capture speed of the lecture and the 100-object crowd; prints tables.

    python benchmarks/bench_render.py            # full: 1800-frame MP4 captures
    python benchmarks/bench_render.py --quick    # 300-frame captures, extrapolated

Rows: offscreen fps at 1280×720 with 4× MSAA (and without MSAA for comparison), drawing
only (``ctx.finish()`` after each frame, so the GPU work is really done) and with
readback into a numpy array, for the lecture and the crowd (scenes/crowd.json); then
the wall time to capture the lecture's frames to MP4 (H.264 veryfast, crf 20) through
the real pipeline, and its real-time ratio (60 s of animation / capture time; the goal
is ≥ 3×, i.e. ≤ 20 s for 1800 frames). A second table gives each layer's cost: the
draw time with only that layer on minus the draw time with every layer off (which is
the frame's fixed cost: clear, evaluation, state), per scene. The static layers (grid,
axes, polygon, curve, ticks, strided dots, keys) are drawn once per view into the
renderer's backdrop, so with a fixed camera their rows are ~0 (noise can make them
negative); what they cost per frame is the backdrop's copy, inside "none".

CPU time (all threads) per frame is printed too: it does not depend on other load on the
machine, while wall time does (the 1-minute load average is shown for that reason).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from anim.scene import DEFAULT_SCENE, Scene, load_scene
from viewer.capture import capture_scene
from viewer.cli_args import parse_size
from viewer.offscreen import OffscreenRenderer

NOTES: list[str] = []


def timed(step: Callable[[int], None], frames: range) -> tuple[float, float]:
    """(wall seconds, CPU seconds of this process) for calling step(n) for every n."""
    c0, t0 = time.process_time(), time.perf_counter()
    for n in frames:
        step(n)
    return time.perf_counter() - t0, time.process_time() - c0


def bench_offscreen(
    scene: Scene, size: tuple[int, int], samples: int, count: int
) -> list[tuple[str, str, str, str]]:
    """Rows for drawing only and drawing + readback."""
    rows = []
    with OffscreenRenderer(scene, size, samples=samples) as r:
        out = np.empty((size[1], size[0], 3), np.uint8)
        step = max(1, scene.frame_count // count)
        frames = range(0, step * count, step)
        for n in range(10):  # warm-up: shader JIT, glyph cache
            r.render_into(n, out)

        def draw(n: int) -> None:
            r.draw_time(n / r.fps)
            r.ctx.finish()

        label = f"{size[0]}x{size[1]} {r.samples}x MSAA"
        for name, fn in (("draw only", draw), ("draw + readback", lambda n: r.render_into(n, out))):
            wall, cpu = timed(fn, frames)
            rows.append(
                (
                    f"offscreen {label}, {name}",
                    f"{count / wall:7.1f} fps",
                    f"{1000 * wall / count:6.1f} ms",
                    f"{1000 * cpu / count:6.1f} ms",
                )
            )
        assert r.gl_error() == "GL_NO_ERROR"
    return rows


LAYERS = ("grid", "axes", "polygon", "keys", "spacing", "curve", "ticks", "object",
          "graph", "hud")  # fmt: skip
"""ViewOptions.show_<name> of each layer the per-layer table times."""


def layer_costs(scene: Scene, size: tuple[int, int], samples: int, count: int) -> list[str]:
    """Per-layer cost cells (ms) for one scene: only-this-layer minus nothing."""
    from viewer.options import ViewOptions

    off = {f"show_{name}": False for name in LAYERS} | {"show_triad": False}
    with OffscreenRenderer(scene, size, samples=samples) as r:
        step = max(1, scene.frame_count // count)
        frames = range(0, step * count, step)

        def cost(**on: bool) -> float:
            r.options = ViewOptions(**{**off, **on})
            for n in range(3):
                r.draw_time(n / r.fps)
            r.ctx.finish()
            wall, _ = timed(lambda n: (r.draw_time(n / r.fps), r.ctx.finish()), frames)
            return 1000 * wall / count

        base = cost()
        cells = [f"{base:6.2f}"]
        for name in LAYERS:
            cells.append(f"{cost(**{f'show_{name}': True}) - base:6.2f}")
        return cells


def bench_capture(
    scene: Scene, size: tuple[int, int], samples: int, frames: range, preset: str
) -> tuple[str, str, str, str]:
    """One row: wall time of a real MP4 capture, extrapolated to the full scene if short."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mp4"
        c0, t0 = time.process_time(), time.perf_counter()
        result, used = capture_scene(
            scene, out, frames, size, samples, overwrite=True, progress=False, preset=preset
        )
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        mb = out.stat().st_size / 2**20
    full = scene.frame_count
    total = wall * full / len(frames)
    ratio = scene.duration / total
    note = "" if len(frames) == full else f" (extrapolated from {len(frames)})"
    floor = cpu * full / len(frames) / (os.cpu_count() or 1)
    NOTES.append(
        f"{used}x MSAA capture: {cpu * full / len(frames):.0f} CPU-seconds for {full} frames, "
        f"so at least {floor:.1f} s on an idle {os.cpu_count()}-CPU machine"
    )
    return (
        f"MP4 {size[0]}x{size[1]} {used}x MSAA {preset}, {full} frames{note}",
        f"{total:6.1f} s = {ratio:4.2f}x real time",
        f"{1000 * wall / result.frames_written:6.1f} ms",
        f"{1000 * cpu / result.frames_written:6.1f} ms  ({mb:.1f} MB)",
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="300-frame captures")
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--preset", default="veryfast")
    args = parser.parse_args()
    wh = parse_size(args.size)
    scene = load_scene(DEFAULT_SCENE)
    crowd = load_scene(Path(DEFAULT_SCENE).with_name("crowd.json"))
    count = 60 if args.quick else 150
    frames = range(300) if args.quick else range(scene.frame_count)

    rows: list[tuple[str, str, str, str]] = []
    for name, sc in (("lecture", scene), ("crowd", crowd)):
        for samples in (4, 0):
            rows += [(f"{name}: {r[0]}", *r[1:]) for r in bench_offscreen(sc, wh, samples, count)]
    for samples in (4, 0):
        rows.append(bench_capture(scene, wh, samples, frames, args.preset))
    layer_rows = [
        (name, *layer_costs(sc, wh, 4, count // 2))
        for name, sc in (("lecture", scene), ("crowd", crowd))
    ]

    load = os.getloadavg()[0]
    print(f"\ninbetween render benchmark: {scene.title!r}, {scene.frame_count} frames")
    print(f"{os.cpu_count()} CPUs, 1-min load average {load:.2f} at the end (others' work)")
    header = ("measurement", "rate", "wall/frame", "CPU/frame")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    line = " | ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))
    print(line)
    print("-+-".join("-" * w for w in widths))
    for r in rows:
        print(" | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
    for note in NOTES:
        print(note)
    print(f"\nper-layer draw cost, ms ({wh[0]}x{wh[1]}, 4x MSAA): only that layer on, minus none")
    head = ("scene", "none", *LAYERS)
    print(" | ".join(h.rjust(7) for h in head))
    for lr in layer_rows:
        print(" | ".join(c.rjust(7) for c in lr))


if __name__ == "__main__":
    main()
