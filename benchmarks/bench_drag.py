"""Drag latency of the curve editor: what one mouse move costs, and the window's fps while dragging.

    python benchmarks/bench_drag.py [--moves 15] [--keys 200] [--seconds 5] [--no-window]

Part 1, in one process (offscreen EGL, 1280x720): a key is dragged by real
`EditSession.drag_to` calls (edit + rebuild the Scene + show it); each move is followed by
`Renderer.set_scene` (the static geometry: curve, ticks, dots, s(t) graph, labels) and one
frame (`render` + `finish`). Scenes: the lecture, and a 200-key Catmull-Rom track (fixed
orientation, as bench_edit.py; the path-frame orientation is the engine's to speed up).
The peer in the same run is an outside save: `load_scene` of the file + `set_scene` + a
frame (what the hot reload does). Medians over `--moves` moves.
Goal (issue 12): move + rebuild <= 8 ms for the 200-key track.

Part 2, the real window under Xvfb (python -m viewer.view_cli, 1280x720, --stats): the
lecture played for `--seconds` while xdotool drags key P2 round a circle (one chained
xdotool command, a move every ~10 ms), against a run with the mouse still. Goal: >= 60 fps
while dragging. Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_edit import scene_text  # noqa: E402
from benchtools import fmt_time  # noqa: E402
from xvfb import Xvfb  # noqa: E402

from anim.scene import DEFAULT_SCENE, load_scene  # noqa: E402
from viewer.camera import OrbitCamera  # noqa: E402
from viewer.layout import framed_view_projection  # noqa: E402
from viewer.picking import project  # noqa: E402

SIZE = (1280, 720)
GOAL_S = 8e-3
P2 = (-6.0, 3.0, -6.0)


def _pixel(path: Path, p: object) -> np.ndarray:
    """Where `p` shows in the window of a scene with its own camera (the lecture)."""
    scene = load_scene(path)
    cam = OrbitCamera.from_scene(scene.camera)  # type: ignore[arg-type]
    vp = framed_view_projection(cam, SIZE, True)
    return project(np.asarray(p, dtype=np.float64).reshape(1, 3), vp, SIZE)[0][0]


def _median(fn: Callable[[], None], n: int) -> float:
    times = []
    for _ in range(n):
        a = time.perf_counter()
        fn()
        times.append(time.perf_counter() - a)
    return statistics.median(times)


def move_row(path: Path, key: int, moves: int) -> tuple[float, float, float, float]:
    """(drag_to, set_scene, frame, peer reload) medians for dragging `key` of `path`."""
    import moderngl

    from viewer.edit_session import EditSession, EditView
    from viewer.editor import Editor
    from viewer.renderer import Renderer

    s = EditSession(Editor.open(path), now=lambda: 0.0)
    ctx = moderngl.create_standalone_context(backend="egl")
    fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer(SIZE)])
    r = Renderer(ctx, s.scene, SIZE)
    r.render(fbo, 1.5, s.camera, s.options)
    vp = framed_view_projection(s.camera, SIZE, True)
    view = EditView(vp, SIZE, np.asarray(s.camera.target) - s.camera.eye)
    p = np.asarray(s.editor.data["objects"][0]["keys"][key]["p"], dtype=np.float64)
    start = project(p.reshape(1, 3), vp, SIZE)[0][0]  # through the camera as rendered (fitted)
    assert s.press(start, view), "the key is not where the benchmark looks"
    step = iter(range(1, 10**9))
    stages: list[list[float]] = [[], [], []]
    for _ in range(moves + 1):
        i = next(step)
        a = time.perf_counter()
        s.drag_to(start + np.array([2.0 * i, -1.0 * i]))
        b = time.perf_counter()
        r.set_scene(s.scene)
        c = time.perf_counter()
        r.render(fbo, 1.5, s.camera, s.options)
        ctx.finish()
        d = time.perf_counter()
        for col, v in zip(stages, (b - a, c - b, d - c), strict=True):
            col.append(v)
    s.release()

    def reload() -> None:
        r.set_scene(load_scene(path))
        r.render(fbo, 1.5, s.camera, s.options)
        ctx.finish()

    peer = _median(reload, max(3, moves // 3))
    r.release()
    ctx.release()
    drag, geometry, frame = (statistics.median(col[1:]) for col in stages)  # first: warm-up
    return drag, geometry, frame, peer


def window_fps(display: str, scene: Path, seconds: float, drag: bool) -> float:
    """The viewer's own fps (--stats) over a run, dragging key P2 round a circle or not."""
    env = {**os.environ, "DISPLAY": display}
    env.pop("WAYLAND_DISPLAY", None)
    size = f"{SIZE[0]}x{SIZE[1]}"
    cmd = [sys.executable, "-m", "viewer.view_cli", str(scene), "--size", size,
           "--quit-after", str(seconds + 1.5), "--stats", "--no-watch"]  # fmt: skip
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True, cwd=ROOT)
    assert proc.stdout is not None
    stats = None
    for line in proc.stdout:
        if line.startswith("first frame") and drag:
            wid = str(int(re.search(r"window (0x[0-9a-f]+)", line).group(1), 16))  # type: ignore[union-attr]
            c = _pixel(scene, P2)
            chain = ["mousemove", "--window", wid, str(round(c[0])), str(round(c[1])),
                     "sleep", "0.2", "mousedown", "1"]  # fmt: skip
            for k in range(int(seconds / 0.012)):
                a = 2 * math.pi * k / 120
                x, y = c + 40.0 * np.array([math.sin(a), 1 - math.cos(a)])
                chain += ["mousemove", "--window", wid, str(round(x)), str(round(y)),
                          "sleep", "0.01"]  # fmt: skip
            chain += ["mouseup", "1"]
            subprocess.Popen(["xdotool", *chain], env=env)
        found = re.search(r"fps=([\d.]+)", line)
        stats = float(found.group(1)) if found and line.startswith("stats:") else stats
    proc.wait(timeout=seconds + 60)
    if stats is None:
        raise SystemExit(f"viewer run failed (exit {proc.returncode})")
    return stats


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--moves", type=int, default=15)
    ap.add_argument("--keys", type=int, default=200)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--no-window", action="store_true")
    a = ap.parse_args()
    print(f"inbetween bench_drag — one mouse move of a key drag, {SIZE[0]}x{SIZE[1]}, "
          f"median of {a.moves} moves; load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    head = (f"{'scene':<26} {'move+rebuild':>12} {'geometry':>10} {'frame':>9} {'total':>9} "
            f"{'reload peer':>11} {'total/peer':>10}  goal move+rebuild <= 8 ms")  # fmt: skip
    print(head)
    print("-" * len(head))
    with tempfile.TemporaryDirectory() as tmp:
        lecture = Path(tmp) / "lecture.toml"
        shutil.copyfile(DEFAULT_SCENE, lecture)
        track = Path(tmp) / "track.toml"
        track.write_text(scene_text("catmull-rom", a.keys))
        for name, path, key in (("lecture (6 keys)", lecture, 1),
                                (f"{a.keys}-key Catmull-Rom", track, a.keys // 2)):  # fmt: skip
            drag, geom, frame, peer = move_row(path, key, a.moves)
            total = drag + geom + frame
            ok = "yes" if drag <= GOAL_S else "no"
            print(
                f"{name:<26} {fmt_time(drag):>12} {fmt_time(geom):>10} {fmt_time(frame):>9} "
                f"{fmt_time(total):>9} {fmt_time(peer):>11} {total / peer:>9.2f}x  {ok}"
            )
        if a.no_window or not shutil.which("xdotool"):
            return 0
        xvfb = None
        display = os.environ.get("DISPLAY")
        if not display:
            xvfb = Xvfb(screen="1920x1080x24")
            display = xvfb.start()
        try:
            still = window_fps(display, lecture, a.seconds, drag=False)
            dragging = window_fps(display, lecture, a.seconds, drag=True)
        finally:
            if xvfb is not None:
                xvfb.stop()
        print(
            f"window, lecture, {a.seconds:g} s: {still:.1f} fps with the mouse still, "
            f"{dragging:.1f} fps while dragging P2 ({dragging / still:.2f}x); goal >= 60 fps"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
