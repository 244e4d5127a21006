"""Where `S` puts a screenshot: `screenshots/` beside the scene file (the current folder's
`screenshots/` for the bundled scene), and the path printed — in a real window (Xvfb)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from test_window import _viewer_env

from anim.scene import DEFAULT_SCENE
from viewer.window import screenshot_folder


def test_the_default_folder_is_beside_the_scene_or_here_for_a_bundled_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    assert screenshot_folder(tmp_path / "a" / "walk.toml") == tmp_path / "a" / "screenshots"
    assert screenshot_folder(DEFAULT_SCENE) == tmp_path / "screenshots"
    assert screenshot_folder(None) == tmp_path / "screenshots"


def _press_s_and_quit(server: str, args: list[str], cwd: Path) -> str:
    """Run `inbetween view ARGS`, press S once the first frame is up, quit; stdout."""
    proc = subprocess.Popen([sys.executable, "-m", "inbetween", "view", *args, "--size",
                             "160x90", "--no-watch"], cwd=cwd, env=_viewer_env(server),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout is not None
    seen = []
    try:
        for line in proc.stdout:
            seen.append(line)
            first = re.search(r"first frame: window (0x[0-9a-f]+)", line)
            if first:
                wid = str(int(first.group(1), 16))
                env = _viewer_env(server)
                subprocess.run(["xdotool", "windowfocus", wid], env=env, check=True, timeout=10)
                subprocess.run(["xdotool", "key", "--delay", "40", "s"], env=env, check=True,
                               timeout=10)
            if line.startswith("screenshot: "):
                subprocess.run(["xdotool", "key", "q"], env=_viewer_env(server), timeout=10)
                break
        assert proc.wait(timeout=60) == 0, "".join(seen)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return "".join(seen)


def test_s_saves_beside_the_scene_file_and_prints_the_path(
    display: str, tmp_path: Path
) -> None:
    scenes, elsewhere = tmp_path / "scenes", tmp_path / "elsewhere"
    scenes.mkdir()
    elsewhere.mkdir()
    scene = scenes / "walk.toml"
    shutil.copyfile(DEFAULT_SCENE, scene)
    out = _press_s_and_quit(display, [str(scene)], cwd=elsewhere)
    match = re.search(r"^screenshot: (.*\.png)$", out, re.M)
    assert match, out
    shot = Path(match.group(1))
    assert shot.parent == (scenes / "screenshots").resolve() and shot.is_file()
    assert os.listdir(elsewhere) == []
    out = _press_s_and_quit(display, [], cwd=elsewhere)  # the bundled lecture scene
    match = re.search(r"^screenshot: (.*\.png)$", out, re.M)
    assert match and Path(match.group(1)).parent == (elsewhere / "screenshots").resolve(), out
