"""The curve editor in the real window (Xvfb): real xdotool mouse drags and key presses.

Each test copies the lecture scene, opens it in `python -m inbetween view` at 640x360,
finds key P2's pixel with the same projection the renderer draws with
(viewer.layout.framed_view_projection from the scene camera, HUD on), drags it with
`xdotool mousedown / mousemove / mouseup` and checks what Ctrl+S writes: exactly that key's
`p` line changes, every comment stays, and the new position projects back onto the pixel
where the mouse let go. No Xvfb / xdotool: skipped locally, a failure when CI is set.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
from test_window import Viewer, _viewer_env

SIZE = (640, 360)
KEY = 1  # P2, at t = 10 s (0-based index, as the HUD counts)
DROP = np.array([70.0, -40.0])  # pixels the mouse moves the key by
STEPS = 6


@pytest.fixture
def scene_file(tmp_path: Path) -> Path:
    from anim.scene import DEFAULT_SCENE

    path = tmp_path / "lecture.toml"
    shutil.copyfile(DEFAULT_SCENE, path)
    return path


def _pixel(scene_path: Path, p: object) -> np.ndarray:
    """Where world point p is drawn in the window's first view (camera of the file)."""
    from anim.scene import load_scene
    from viewer.camera import OrbitCamera
    from viewer.layout import framed_view_projection
    from viewer.picking import project

    scene = load_scene(scene_path)
    vp = framed_view_projection(OrbitCamera.from_scene(scene.camera), SIZE, True)  # type: ignore[arg-type]
    px, _, front = project(np.asarray(p, dtype=np.float64).reshape(1, 3), vp, SIZE)
    assert front[0]
    return px[0]


def _key_p(path: Path, k: int = KEY) -> list[float]:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return [float(v) for v in data["objects"][0]["keys"][k]["p"]]


def _mouse(v: Viewer, *args: str) -> None:
    subprocess.run(["xdotool", *args], env=_viewer_env(v.display), check=True, timeout=10)


def _drag(v: Viewer, start: np.ndarray, by: np.ndarray) -> np.ndarray:
    """A real left drag from `start` by `by` pixels (window coordinates); the drop pixel."""
    x0, y0 = (round(float(c)) for c in start)
    _mouse(v, "mousemove", "--window", v.wid, str(x0), str(y0))
    time.sleep(0.3)  # the window sees the pointer arrive before the press
    _mouse(v, "mousedown", "1")
    for i in range(1, STEPS + 1):
        x, y = (round(float(c)) for c in start + by * i / STEPS)
        _mouse(v, "mousemove", "--window", v.wid, str(x), str(y))
        time.sleep(0.05)
    time.sleep(0.2)
    _mouse(v, "mouseup", "1")
    return np.array([x, y], dtype=np.float64)


def _open(display: str, scene: Path, shots: Path) -> Viewer:
    v = Viewer(display, scene, shots, size=SIZE, command=("inbetween", "view"))
    v.keys("space")  # paused: nothing but the edit changes the picture
    return v


def _changed_lines(before: str, after: str) -> list[tuple[str, str]]:
    a, b = before.splitlines(), after.splitlines()
    assert len(a) == len(b), "lines were added or removed"
    return [(x, y) for x, y in zip(a, b, strict=True) if x != y]


def _comments(text: str) -> list[str]:
    return [line[line.index("#") :] for line in text.splitlines() if "#" in line]


def test_drag_a_key_save_undo_save_and_quit(display: str, scene_file: Path, tmp_path: Path) -> None:
    original = scene_file.read_text(encoding="utf-8")
    start = _pixel(scene_file, _key_p(scene_file))
    v = _open(display, scene_file, tmp_path)
    try:
        drop = _drag(v, start, DROP)
        v.keys("ctrl+s")
        v.expect(r"^saved .*lecture\.toml$")
        edited = scene_file.read_text(encoding="utf-8")
        changed = _changed_lines(original, edited)
        assert len(changed) == 1, changed
        assert changed[0][1].lstrip().startswith("p = [")
        assert _comments(edited) == _comments(original)
        assert np.linalg.norm(_pixel(scene_file, _key_p(scene_file)) - drop) < 2.5
        others = [_key_p(scene_file, k) for k in range(6) if k != KEY]
        (tmp_path / "orig.toml").write_text(original, encoding="utf-8")
        assert others == [_key_p(tmp_path / "orig.toml", k) for k in range(6) if k != KEY]

        time.sleep(1.0)  # long enough for the file watcher to see the save
        v.keys("ctrl+z")
        v.expect(r"^undo$")
        assert not any("reloaded" in line for line in v.seen), "the window reloaded its own save"
        v.keys("ctrl+s")
        v.expect(r"^saved ")
        assert tomllib.loads(scene_file.read_text(encoding="utf-8")) == tomllib.loads(original)
        assert v.quit() == 0
    finally:
        v.close()


def test_undo_and_redo_by_real_keys(display: str, scene_file: Path, tmp_path: Path) -> None:
    start = _pixel(scene_file, _key_p(scene_file))
    v = _open(display, scene_file, tmp_path)
    try:
        _drag(v, start, DROP)
        v.keys("ctrl+z")
        v.expect(r"^undo$")
        v.keys("ctrl+y")
        v.expect(r"^redo$")
        v.keys("ctrl+z", "ctrl+shift+z")
        v.expect(r"^undo$")
        v.expect(r"^redo$")
        v.keys("ctrl+shift+z")
        v.expect(r"^nothing to redo$")
        v.keys("ctrl+s")
        v.expect(r"^saved ")
        moved = _key_p(scene_file)
        assert moved != [-6.0, 3.0, -6.0]  # the redone drag is what was saved
        assert v.quit() == 0
    finally:
        v.close()


def test_quit_with_unsaved_changes_asks_once(
    display: str, scene_file: Path, tmp_path: Path
) -> None:
    original = scene_file.read_text(encoding="utf-8")
    start = _pixel(scene_file, _key_p(scene_file))
    v = _open(display, scene_file, tmp_path)
    try:
        _drag(v, start, DROP)
        v.keys("q")
        v.expect(r"unsaved changes: press Q again")
        time.sleep(0.5)
        assert v.proc.poll() is None, "the first Q quit with unsaved changes"
        v.keys("q")
        assert v.proc.wait(timeout=30) == 0
        assert scene_file.read_text(encoding="utf-8") == original
    finally:
        v.close()


def test_s_alone_is_still_the_screenshot(display: str, scene_file: Path, tmp_path: Path) -> None:
    original = scene_file.read_text(encoding="utf-8")
    start = _pixel(scene_file, _key_p(scene_file))
    v = _open(display, scene_file, tmp_path)
    try:
        _drag(v, start, DROP)
        v.keys("s")
        match = v.expect(r"screenshot: (.*\.png)$")
        assert Path(match.group(1)).is_file()
        assert scene_file.read_text(encoding="utf-8") == original
        assert re.search(r"p = \[-6\.0, 3\.0, -6\.0\]", original)
    finally:
        v.close()


def test_drag_a_key_on_the_s_t_inset_retimes_it(
    display: str, scene_file: Path, tmp_path: Path
) -> None:
    from viewer.layout import Layout

    original = scene_file.read_text(encoding="utf-8")
    x, y, w, h = Layout(SIZE).graph_rect()  # origin bottom left; the lecture spans 0..60 s
    start = np.array([x + w * 35.0 / 60.0, SIZE[1] - (y + h / 2)])  # P3's column, t = 35 s
    v = _open(display, scene_file, tmp_path)
    try:
        drop = _drag(v, start, np.array([w * 6.0 / 60.0, 0.0]))  # 6 s later
        v.keys("ctrl+s")
        v.expect(r"^saved ")
        edited = scene_file.read_text(encoding="utf-8")
        changed = _changed_lines(original, edited)
        assert len(changed) == 1 and changed[0][1].lstrip().startswith("t = "), changed
        t_new = tomllib.loads(edited)["objects"][0]["keys"][2]["t"]
        want = 35.0 + (drop[0] - round(start[0])) / w * 60.0
        assert t_new == pytest.approx(want, abs=60.0 / w)  # within a pixel's worth of time
        assert v.quit() == 0
    finally:
        v.close()
