"""The viewer's state and verbs (viewer.session.Session) on real scenes, without a window.

The keys go through the same table as in the window (viewer.hotkeys.dispatch); the oracle
for each effect is the scene file itself (key times, families) or a freshly loaded scene.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from anim.curves import FAMILIES
from anim.easing import EASINGS
from anim.scene import DEFAULT_SCENE, load_scene
from anim.scene_schema import TIMINGS as SCHEMA_TIMINGS
from viewer.clock import LOOP_MODES
from viewer.hotkeys import dispatch
from viewer.session import Session

THREE_KEYS = """
title = "three keys"
fps = 10
duration = 2.0
[[objects]]
name = "dot"
spline = "catmull-rom"
loop = "loop"
[[objects.keys]]
t = 0.0
p = [0.0, 0.0, 0.0]
[[objects.keys]]
t = 1.0
p = [1.0, 1.0, 0.0]
[[objects.keys]]
t = 2.0
p = [2.0, 0.0, 0.0]
"""


class Wall:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def lecture(tmp_path: Path) -> tuple[Session, Path, Wall]:
    path = tmp_path / "lecture.toml"
    shutil.copyfile(DEFAULT_SCENE, path)
    wall = Wall()
    return Session(load_scene(path), path, now=wall, screenshot_dir=tmp_path), path, wall


def family(session: Session) -> str:
    return str(session.scene.objects[0].family)


def test_number_keys_and_tab_pick_every_family_in_order(
    lecture: tuple[Session, Path, Wall],
) -> None:
    session, _, _ = lecture
    for n, name in enumerate(FAMILIES, start=1):
        before = session.version
        assert dispatch(session, str(n))
        assert family(session) == name and session.version > before
    seen = []
    for _ in FAMILIES:
        dispatch(session, "TAB")
        seen.append(family(session))
    assert seen == list(FAMILIES)  # from nurbs, Tab wraps to linear and walks the table
    dispatch(session, "TAB", shift=True)
    assert family(session) == FAMILIES[-2]


def test_timing_easing_loop_and_alpha_keys_change_the_scene(
    lecture: tuple[Session, Path, Wall],
) -> None:
    session, _, _ = lecture
    obj0 = session.scene.objects[0]
    dispatch(session, "T")
    assert session.scene.objects[0].timing != obj0.timing
    dispatch(session, "E")
    assert session.scene.objects[0].ease != obj0.ease
    dispatch(session, "L")
    loop = session.scene.objects[0].loop
    assert loop != obj0.loop and session.clock.loop == loop
    dispatch(session, "3")
    p_before = session.scene.evaluate(3.0).positions.copy()
    alpha = session.scene.objects[0].spec.alpha
    dispatch(session, "A")
    assert session.overrides["alpha"] != alpha
    assert session.overrides["alpha"] in (0.0, 0.5, 1.0)
    assert not np.allclose(session.scene.evaluate(3.0).positions, p_before)
    dispatch(session, "A")
    dispatch(session, "A")
    assert session.overrides["alpha"] == alpha  # uniform → centripetal → chordal → uniform
    assert np.allclose(session.scene.evaluate(3.0).positions, p_before)


def test_up_down_jump_to_the_key_times_of_the_file(lecture: tuple[Session, Path, Wall]) -> None:
    session, _, _ = lecture
    times = [0.0, 10.0, 35.0, 50.0, 55.0, 60.0]  # the lecture's keys, as the file gives them
    for want in times[1:]:
        dispatch(session, "UP")
        assert session.clock.t == pytest.approx(want) and not session.clock.playing
    for want in reversed(times[:-1]):
        dispatch(session, "DOWN")
        assert session.clock.t == pytest.approx(want)


def test_overrides_survive_a_reload_and_a_broken_file_keeps_the_last_good_scene(
    lecture: tuple[Session, Path, Wall],
) -> None:
    session, path, _ = lecture
    good = path.read_text()
    dispatch(session, "1")
    assert family(session) == "linear"
    shown = session.scene

    path.write_text(good.replace("t = 35.0", "t = 5.0"))  # key times no longer increase
    assert not session.reload()
    assert session.scene is shown  # the last good scene stays on screen
    assert session.options.error and path.name in session.options.error

    path.write_text(good.replace("t = 35.0", "t = 30.0"))
    assert session.reload()
    assert session.options.error is None
    assert family(session) == "linear"  # the hotkey choice is re-applied
    assert 30.0 in set(np.asarray(session.scene.objects[0].key_times).tolist())


def test_a_family_the_keys_cannot_make_is_refused_with_a_message(tmp_path: Path) -> None:
    path = tmp_path / "three.toml"
    path.write_text(THREE_KEYS)
    session = Session(load_scene(path), path, now=Wall())
    scene = session.scene
    dispatch(session, "5")  # a cubic B-spline needs 4 control points
    assert session.scene is scene and family(session) == "catmull-rom"
    assert session.message.startswith("cannot:")


def test_hud_status_carries_messages_for_a_while(lecture: tuple[Session, Path, Wall]) -> None:
    session, _, wall = lecture
    dispatch(session, "2")
    session.refresh_hud(fps=60.0)
    assert "hermite" in session.options.status and session.options.fps == 60.0
    wall.now += 10.0
    session.refresh_hud(fps=None)
    assert session.options.status == ""


def test_home_frames_the_scene_bounds(lecture: tuple[Session, Path, Wall]) -> None:
    session, _, _ = lecture
    session.camera.orbit(40.0, 10.0)
    session.camera.pan(3.0, -2.0)
    dispatch(session, "HOME")
    lo, hi = session.scene.bounds()
    assert np.allclose(session.camera.target, (lo + hi) / 2)
    eye_to_target = np.linalg.norm(session.camera.eye - session.camera.target)
    assert eye_to_target >= np.linalg.norm(hi - lo) / 2  # the whole box is in front of the eye


def test_reload_keeps_the_users_view_unless_the_file_moves_the_camera(
    lecture: tuple[Session, Path, Wall],
) -> None:
    session, path, _ = lecture
    good = path.read_text()
    session.camera.orbit(30.0, 5.0)
    turned = session.camera.eye.copy()
    path.write_text(good.replace('ease = "linear"', 'ease = "smoothstep"'))
    assert session.reload()
    assert np.allclose(session.camera.eye, turned)  # an edit elsewhere: the view stays
    path.write_text(good.replace("eye = [4.0, 14.0, 24.0]", "eye = [0.0, 5.0, 30.0]"))
    assert session.reload()
    assert np.allclose(session.camera.eye, [0.0, 5.0, 30.0])  # the file's new camera wins


def test_the_window_module_still_exports_the_session_and_needs_no_display(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Moving Session out of viewer.window kept the old import path (same objects)."""
    import subprocess
    import sys

    from viewer import session, window

    for name in ("Session", "FAMILIES", "ALPHAS", "TIMINGS", "MESSAGE_SECONDS"):
        assert getattr(window, name) is getattr(session, name)
    # viewer.session is GL-free: importing it pulls in neither glfw nor moderngl.
    code = "import sys, viewer.session; print(sorted({'glfw', 'moderngl'} & set(sys.modules)))"
    monkeypatch.delenv("DISPLAY", raising=False)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize(
    ("key", "shift", "attr", "label", "names"),
    [
        ("T", False, "timing", "timing", tuple(SCHEMA_TIMINGS)),
        ("E", False, "ease", "easing", tuple(EASINGS)),
        ("E", True, "ease", "easing", tuple(reversed(EASINGS))),
        ("L", False, "loop", "loop", LOOP_MODES),
    ],
)
def test_each_cycling_key_walks_anims_whole_list_in_order_and_back_to_the_start(
    lecture: tuple[Session, Path, Wall],
    key: str,
    shift: bool,
    attr: str,
    label: str,
    names: tuple[str, ...],
) -> None:
    session, _, _ = lecture
    start = getattr(session.scene.objects[0], attr)
    seen = []
    for _ in names:
        dispatch(session, key, shift=shift)
        seen.append(getattr(session.scene.objects[0], attr))
        assert session.message == f"{ {'ease': 'easing'}.get(attr, attr) }: {seen[-1]}"
    i = names.index(start)
    assert seen == [*names[i + 1 :], *names[: i + 1]]
