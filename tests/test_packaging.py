"""The installed wheel carries its shaders and scenes and works away from the checkout."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(out)],
        check=True, capture_output=True, timeout=300,
    )  # fmt: skip
    (whl,) = out.glob("inbetween-*.whl")
    return whl


def test_wheel_holds_every_shader_and_scene(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    for f in (ROOT / "shaders").glob("*.*"):
        if f.suffix in (".vert", ".frag"):
            assert f"viewer/shaders/{f.name}" in names
    for f in (ROOT / "scenes").glob("*"):
        if f.suffix in (".toml", ".json", ".md"):
            assert f"anim/scenes/{f.name}" in names
    (entry,) = [n for n in names if n.endswith("entry_points.txt")]
    scripts = zipfile.ZipFile(wheel).read(entry).decode()
    assert "inbetween = inbetween.cli:main" in scripts  # the console script is outside anim
    assert {"inbetween/cli.py", "inbetween/__main__.py", "anim/commands.py"} <= names


def test_installed_wheel_loads_the_default_scene_and_renders_away_from_the_checkout(
    wheel: Path, tmp_path: Path
) -> None:
    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site),
         str(wheel)],
        check=True, capture_output=True, timeout=300,
    )  # fmt: skip
    probe = """
import sys
from pathlib import Path
import anim, viewer
from anim.scene import DEFAULT_SCENE, load_scene
from viewer.shaderlib import shader_dir
from viewer.offscreen import OffscreenRenderer
site = Path(sys.argv[1]).resolve()
for p in (Path(anim.__file__), Path(viewer.__file__), DEFAULT_SCENE, shader_dir()):
    assert site in p.resolve().parents, (p, site)
scene = load_scene(DEFAULT_SCENE)
with OffscreenRenderer(scene, (160, 90), samples=0) as off:
    img = off.render_frame(300)
assert img.shape == (90, 160, 3) and img.std() > 0
print("ok", scene.frame_count)
"""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    done = subprocess.run(
        [sys.executable, "-c", probe, str(site)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["ok", "1801"]
