"""The real window on a real X server (Xvfb): keys in, the window's own pixels out.

Each test runs `python -m viewer.view_cli` in a subprocess on a private Xvfb (or the
DISPLAY already set), sends real key events with xdotool (XTEST, to the focused window)
and reads back the window's framebuffer through the viewer's own S screenshot. The
oracle for what the pixels should be is the offscreen renderer on EGL at the time the
viewer reports, so these tests check the window shell — keys, clock, reload, exit codes
— while the offscreen tests carry the pixel detail. No Xvfb: skipped locally, a failure
when CI is set.
"""

from __future__ import annotations

import os
import queue
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from viewer.window import NO_DISPLAY

SIZE = (480, 270)
TIMEOUT = 30.0  # per expected line; generous for a loaded 2-core CI machine


def _viewer_env(display: str | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    if display is not None:
        env["DISPLAY"] = display
    return env


class Viewer:
    """A running viewer subprocess, its output lines and its X window."""

    def __init__(
        self, display: str, scene: Path, shots: Path, *extra: str, size: tuple[int, int] = SIZE,
        command: tuple[str, ...] = ("viewer.view_cli",),
    ) -> None:
        self.display = display
        self.size = size
        size_arg = f"{size[0]}x{size[1]}"
        cmd = [sys.executable, "-m", *command, str(scene),
               "--size", size_arg, "--screenshot-dir", str(shots), *extra]  # fmt: skip
        self.proc = subprocess.Popen(
            cmd, env=_viewer_env(display), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        self.lines: queue.Queue[tuple[str, str]] = queue.Queue()
        self.seen: list[str] = []
        for name, stream in (("out", self.proc.stdout), ("err", self.proc.stderr)):
            threading.Thread(target=self._pump, args=(name, stream), daemon=True).start()
        first = self.expect(r"first frame: window (0x[0-9a-f]+) .* samples (\d+)")
        self.wid = str(int(first.group(1), 16))
        self.samples = int(first.group(2))  # what the window chose; the oracle uses the same

    def _pump(self, name: str, stream: object) -> None:
        for line in stream:  # type: ignore[attr-defined]
            self.lines.put((name, line.rstrip("\n")))

    def expect(self, pattern: str, timeout: float = TIMEOUT) -> re.Match[str]:
        """Wait for an output line matching `pattern` (stdout or stderr)."""
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            try:
                _, line = self.lines.get(timeout=max(left, 0.01))
            except queue.Empty:
                if left <= 0 or self.proc.poll() is not None:
                    self.proc.kill()
                    raise AssertionError(
                        f"no line matching {pattern!r}; output so far:\n" + "\n".join(self.seen)
                    ) from None
                continue
            self.seen.append(line)
            match = re.search(pattern, line)
            if match:
                return match

    def keys(self, *keys: str) -> None:
        """Real key events: focus the window, then XTEST key presses."""
        env = _viewer_env(self.display)
        subprocess.run(["xdotool", "windowfocus", self.wid], env=env, check=True, timeout=10)
        subprocess.run(["xdotool", "key", "--delay", "40", *keys], env=env, check=True,
                       timeout=10)  # fmt: skip

    def screenshot(self) -> tuple[np.ndarray, int]:
        """Press S; the PNG the viewer wrote from its framebuffer, and the frame it shows."""
        self.keys("s")
        match = self.expect(r"screenshot: (.*-f(\d+)-\d+\.png)$")
        return np.asarray(Image.open(match.group(1)).convert("RGB")), int(match.group(2))

    def quit(self) -> int:
        self.keys("q")
        try:
            return self.proc.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture
def scene_file(tmp_path: Path) -> Path:
    """A private copy of the lecture scene (tests edit it)."""
    from anim.scene import DEFAULT_SCENE

    path = tmp_path / Path(DEFAULT_SCENE).name
    shutil.copyfile(DEFAULT_SCENE, path)
    return path


def _offscreen(
    scene: object, t: float, samples: int, camera: object = None, **options: object
) -> np.ndarray:
    from viewer.offscreen import OffscreenRenderer
    from viewer.options import ViewOptions

    opts = ViewOptions(**options)  # type: ignore[arg-type]
    with OffscreenRenderer(scene, SIZE, samples=samples, options=opts) as off:  # type: ignore[arg-type]
        if camera is not None:
            off.camera = camera  # type: ignore[assignment]
        return off.render_time(t)


def _diff(a: np.ndarray, b: np.ndarray) -> float:
    """Mean absolute difference, leaving out differences of 1 or 2: the window's and the
    offscreen framebuffer's blending round a few hundred grid pixels differently by one
    (measured: the same with the code before issue 10), which is not a different picture."""
    d = np.abs(a.astype(np.int16) - b.astype(np.int16))
    return float(np.mean(np.where(d > 2, d, 0)))


def _error_pixels(img: np.ndarray) -> int:
    """Pixels in the HUD's error colour (viewer.hud.ERROR_COLOR)."""
    from viewer.hud import ERROR_COLOR

    want = np.array(ERROR_COLOR[:3], dtype=np.int16)
    return int(np.count_nonzero(np.all(np.abs(img.astype(np.int16) - want) <= 24, axis=-1)))


def test_keys_pause_step_switch_family_resize_and_quit(
    display: str, scene_file: Path, tmp_path: Path
) -> None:
    from anim.scene import load_scene

    scene = load_scene(scene_file)
    family = scene.objects[0].family
    other = "linear" if family != "linear" else "bspline"
    other_key = str(("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs")
                    .index(other) + 1)  # fmt: skip
    viewer = Viewer(display, scene_file, tmp_path)
    try:
        viewer.keys("i", "space")  # HUD off (its fps text changes every frame), pause
        first, f1 = viewer.screenshot()
        again, f2 = viewer.screenshot()
        assert f2 == f1 and np.array_equal(first, again), "paused, yet the picture moved"

        viewer.keys("Right")
        stepped, n = viewer.screenshot()
        assert n in (f1 + 1, f1 + 2)  # pause lands between frames; a step snaps to the grid
        t = n / scene.fps
        reference = _offscreen(scene, t, viewer.samples, show_hud=False)
        assert stepped.shape == (SIZE[1], SIZE[0], 3)
        moved = _diff(first, reference)  # the step moved the object (and the s(t) cursor)
        assert moved > 0, "a frame step changed nothing"
        assert _diff(stepped, reference) < 0.1 * moved, "window pixels differ from offscreen at t"

        viewer.keys(other_key)
        switched, n2 = viewer.screenshot()
        assert n2 == n
        expected = _offscreen(scene.with_options(spline=other), t, viewer.samples, show_hud=False)
        gap = _diff(reference, expected)
        assert gap > 0.2, "test cannot tell the families apart"
        assert _diff(switched, expected) < 0.2 * gap < _diff(switched, reference)

        # Left-drag orbits (180 degrees per window height), the wheel zooms (0.9 per step).
        env = _viewer_env(display)
        subprocess.run(["xdotool", "mousemove", "--window", viewer.wid, "240", "135",
                        "mousedown", "1", "mousemove", "--window", viewer.wid, "300", "155",
                        "mouseup", "1", "click", "4"], env=env, check=True, timeout=10)  # fmt: skip
        dragged, _ = viewer.screenshot()
        from viewer.camera import OrbitCamera

        camera = OrbitCamera.from_scene(scene.camera)  # type: ignore[arg-type]
        camera.orbit(-60 * 180 / SIZE[1], 20 * 180 / SIZE[1])
        camera.zoom(1)
        turned = _offscreen(scene.with_options(spline=other), t, viewer.samples, camera,
                            show_hud=False)  # fmt: skip
        assert _diff(dragged, turned) < 0.1 * _diff(switched, turned), "drag/wheel missed"

        viewer.keys("shift+Right")
        _, end = viewer.screenshot()
        assert end == scene.last_frame

        subprocess.run(["xdotool", "windowsize", viewer.wid, "320", "200"],
                       env=_viewer_env(display), check=True, timeout=10)  # fmt: skip
        for _ in range(20):  # the resize reaches the window asynchronously
            resized, _ = viewer.screenshot()
            if resized.shape[:2] == (200, 320):
                break
        assert resized.shape[:2] == (200, 320)
        assert resized.std() > 5  # a picture, not a cleared buffer

        assert viewer.quit() == 0
    finally:
        viewer.close()


def test_broken_edit_keeps_the_last_good_scene_and_shows_the_error(
    display: str, scene_file: Path, tmp_path: Path
) -> None:
    good = scene_file.read_text()
    viewer = Viewer(display, scene_file, tmp_path, "--paused")
    try:
        before, _ = viewer.screenshot()
        assert _error_pixels(before) < 20

        scene_file.write_text(good + "\nthis line = = is not valid\n")
        viewer.expect(r"reload failed: .*" + re.escape(scene_file.name))
        broken, _ = viewer.screenshot()
        assert viewer.proc.poll() is None, "the window died on a broken scene"
        assert _error_pixels(broken) > 200, "no error text in the HUD"

        scene_file.write_text(good + "\n# fixed\n")
        viewer.expect(r"reloaded " + re.escape(scene_file.name))
        fixed, _ = viewer.screenshot()
        assert _error_pixels(fixed) < 20, "the error stayed after the fix"
        assert viewer.quit() == 0
    finally:
        viewer.close()


@pytest.mark.parametrize(
    ("display_value", "command"),
    [(None, ["viewer.view_cli", "--max-frames", "1"]), (None, ["inbetween"]),
     (":4711", ["inbetween"])],
)
def test_no_display_is_one_line_and_exit_2(display_value: str | None, command: list[str]) -> None:
    """DISPLAY unset, or naming no server: one line on stderr, exit 2, no traceback —
    also for a bare `inbetween` (python -m inbetween), the default command."""
    proc = subprocess.run(
        [sys.executable, "-m", *command],
        env=_viewer_env(display_value), capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip() == NO_DISPLAY
    assert "Traceback" not in proc.stdout + proc.stderr


def test_a_paused_window_with_no_input_draws_once_and_idles(display: str, scene_file: Path) -> None:
    """Paused and untouched, the loop waits for events instead of redrawing (no spinning
    core); --quit-after still ends it, with exit 0."""
    proc = subprocess.run(
        [sys.executable, "-m", "viewer.view_cli", str(scene_file), "--size", "160x90",
         "--paused", "--quit-after", "1.5", "--stats", "--no-watch"],
        env=_viewer_env(display), capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    match = re.search(r"stats: frames=(\d+)", proc.stdout)
    assert match and int(match.group(1)) == 1, proc.stdout
