"""EditSession, GL-free: the window's editing verbs on a real scene file and the Session.

The cursor positions come from the projection the renderer draws with
(viewer.layout.framed_view_projection); the oracles are the scene file on disk (read with
tomllib) and the Scene the session shows.
"""

from __future__ import annotations

import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from viewer.edit_session import EditSession, EditView
from viewer.editor import Editor
from viewer.hotkeys import dispatch
from viewer.layout import Layout, framed_view_projection
from viewer.picking import project

SIZE = (640, 360)
P2 = [-6.0, 3.0, -6.0]


class Wall:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture
def lecture(tmp_path: Path) -> Path:
    from anim.scene import DEFAULT_SCENE

    path = tmp_path / "lecture.toml"
    shutil.copyfile(DEFAULT_SCENE, path)
    return path


def _session(path: Path) -> EditSession:
    s = EditSession(Editor.open(path), now=Wall(), screenshot_dir=path.parent)
    s.clock.pause()
    return s


def _view(s: EditSession, inset: bool = False) -> EditView:
    vp = framed_view_projection(s.camera, SIZE, True)
    forward = np.asarray(s.camera.target) - s.camera.eye
    rect = Layout(SIZE).graph_rect()
    return EditView(vp, SIZE, forward, (rect, (0.0, 60.0)) if inset else None)


def _px(s: EditSession, p: object) -> np.ndarray:
    return project(np.asarray(p, dtype=np.float64).reshape(1, 3), _view(s).view_proj, SIZE)[0][0]


def _file_p(path: Path, k: int = 1) -> list[float]:
    return tomllib.loads(path.read_text(encoding="utf-8"))["objects"][0]["keys"][k]["p"]


def _drag(s: EditSession, start: np.ndarray, by: tuple[float, float], **mods: bool) -> None:
    assert s.press(start, _view(s))
    for f in (0.25, 0.5, 1.0):
        s.drag_to(start + f * np.asarray(by), **mods)
    s.release()


def test_a_drag_shows_live_keeps_camera_and_clock_and_is_one_undo_step(lecture: Path) -> None:
    s = _session(lecture)
    s.clock.seek(7.0)
    eye, version = s.camera.eye.copy(), s.version
    start = _px(s, P2)
    assert s.press(start, _view(s))
    s.drag_to(start + np.array([40.0, -20.0]))
    live = np.asarray(s.scene.objects[0].curve.keys)[1, :3]
    assert not np.allclose(live, P2) and s.version > version  # shown before the release
    assert np.allclose(_px(s, live), start + np.array([40.0, -20.0]), atol=1e-6)
    s.release()
    assert np.allclose(s.camera.eye, eye) and s.clock.t == pytest.approx(7.0)
    s.refresh_hud(None)
    assert any("key 1 (P2)" in line for line in s.options.edit_lines)
    assert any("unsaved" in line for line in s.options.edit_lines)
    assert s.options.selected_point == pytest.approx(tuple(live))
    dispatch(s, "Z", ctrl=True)
    assert np.allclose(np.asarray(s.scene.objects[0].curve.keys)[1, :3], P2)
    assert not s.editor.dirty


def test_axis_lock_shift_and_escape(lecture: Path) -> None:
    s = _session(lecture)
    start = _px(s, P2)
    assert s.press(start, _view(s))
    s.drag_to(start + np.array([30.0, 30.0]))
    dispatch(s, "Y")  # lock to y mid-drag: only y differs from the start
    p = np.asarray(s.scene.objects[0].curve.keys)[1, :3]
    assert p[0] == pytest.approx(P2[0]) and p[2] == pytest.approx(P2[2]) and p[1] != P2[1]
    dispatch(s, "ESCAPE")  # cancels the drag, does not quit
    assert not s.should_quit and not s.dragging
    assert np.allclose(np.asarray(s.scene.objects[0].curve.keys)[1, :3], P2)
    assert not s.editor.dirty


def test_q_asks_once_and_ctrl_s_saves_one_line(lecture: Path) -> None:
    original = lecture.read_text(encoding="utf-8")
    s = _session(lecture)
    _drag(s, _px(s, P2), (25.0, 10.0))
    dispatch(s, "Q")
    assert not s.should_quit and "press Q again" in s.message
    dispatch(s, "S", ctrl=True)
    assert s.saves == 1 and s.message.startswith("saved ")
    changed = [
        (a, b)
        for a, b in zip(original.splitlines(), lecture.read_text().splitlines(), strict=True)
        if a != b
    ]
    assert len(changed) == 1 and changed[0][1].startswith("p = [")
    dispatch(s, "Q")
    assert s.should_quit  # nothing unsaved any more: Q quits at once


def test_a_switched_family_edits_the_files_keys_only(tmp_path: Path) -> None:
    path = tmp_path / "b.toml"
    path.write_text(
        "[[objects]]\nname = 'b'\nspline = 'bezier'\n"
        + "".join(
            f"[[objects.keys]]\nt = {t}\np = [{x}, 0.0, 0.0]\n"
            for t, x in ((0.0, -4.0), (1.0, 0.0), (2.0, 4.0), (3.0, 6.0))
        )
    )
    s = _session(path)
    markers, _ = s.editor.pickables()
    handle = markers[1].points[0]
    assert s.hover_at(_px(s, handle), _view(s)) is not None  # the file's family: pickable
    dispatch(s, "1")  # show it as linear
    assert s.hover_at(_px(s, handle), _view(s)) is None
    s.refresh_hud(None)
    assert not s.options.hide_handles  # linear has no handles to hide
    assert "editing the bezier keys (shown as linear)" in s.options.edit_lines[0]
    dispatch(s, "2")  # Hermite's tangent handles are not the file's Bezier handles
    s.refresh_hud(None)
    assert s.options.hide_handles and "handles hidden" in s.options.edit_lines[0]
    dispatch(s, "1")
    _drag(s, _px(s, [0.0, 0.0, 0.0]), (0.0, -30.0))
    assert s.scene.objects[0].family == "linear"  # the override survives the edit
    assert _file_p(path) == [0.0, 0.0, 0.0]  # not saved yet
    assert s.editor.dirty


def test_the_s_t_inset_retimes_a_key(lecture: Path) -> None:
    s = _session(lecture)
    x, y, w, h = Layout(SIZE).graph_rect()
    at = np.array([x + w * 10.0 / 60.0, SIZE[1] - (y + h / 2)])  # key 1 (t = 10 s)
    assert s.press(at, _view(s, inset=True))
    s.drag_to(at + np.array([w / 12.0, 0.0]))  # 5 s later
    s.release()
    assert s.scene.objects[0].key_times[1] == pytest.approx(15.0, abs=0.01)


def test_reload_keeps_unsaved_edits_and_save_then_goes_beside(lecture: Path) -> None:
    s = _session(lecture)
    outside = lecture.read_text().replace("p = [8.0, 2.0, 2.0]", "p = [8.0, 2.0, 3.0]")
    lecture.write_text(outside)  # an outside edit while nothing is unsaved: reloaded
    assert s.reload(automatic=True)
    assert np.asarray(s.scene.objects[0].curve.keys)[3, 2] == pytest.approx(3.0)
    _drag(s, _px(s, P2), (20.0, 0.0))
    lecture.write_text(outside.replace("p = [4.0, 1.0, 7.0]", "p = [4.0, 1.0, 8.0]"))
    assert not s.reload(automatic=True)  # dirty: the edits stay, the HUD says why
    assert "changed on disk" in s.message and s.editor.dirty
    dispatch(s, "S", ctrl=True)
    beside = lecture.with_name("lecture.edited.toml")
    assert beside.is_file() and s.path == beside and "edited.toml" in s.message
    assert _file_p(lecture) == P2  # the outside file is left as it is


def test_the_packaged_scene_saves_a_copy_into_the_current_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from anim.scene import DEFAULT_SCENE
    from viewer.window import _editing_session

    monkeypatch.chdir(tmp_path)
    s = _editing_session(None, tmp_path)
    assert isinstance(s, EditSession) and s.editor.file.packaged
    before = Path(DEFAULT_SCENE).read_text(encoding="utf-8")
    _drag(s, _px(s, P2), (20.0, 20.0))
    dispatch(s, "S", ctrl=True)
    assert (tmp_path / "lecture.toml").is_file() and str(tmp_path) in s.message
    assert Path(DEFAULT_SCENE).read_text(encoding="utf-8") == before
    assert _file_p(tmp_path / "lecture.toml") != P2


def test_an_outside_change_during_a_drag_waits_for_the_release(lecture: Path) -> None:
    s = _session(lecture)
    start = _px(s, P2)
    assert s.press(start, _view(s))
    s.drag_to(start + np.array([20.0, 0.0]))
    lecture.write_text(lecture.read_text().replace("p = [8.0, 2.0, 2.0]", "p = [8.0, 2.0, 3.0]"))
    assert not s.reload(automatic=True)
    assert s.dragging  # the gesture goes on
    s.drag_to(start + np.array([30.0, 0.0]))
    s.release()  # now the change is looked at: the edits are unsaved, so they are kept
    assert "changed on disk" in s.message and s.editor.dirty
    assert not np.allclose(np.asarray(s.scene.objects[0].curve.keys)[1, :3], P2)


def test_ctrl_click_on_the_curve_inserts_and_delete_removes_it(lecture: Path) -> None:
    s = _session(lecture)
    track = s.scene.objects[0]
    u = 0.5 * (float(track.key_u[1]) + float(track.key_u[2]))  # between P2 and P3
    on_curve = np.asarray(track.curve.evaluate(np.array([u])), dtype=np.float64)[0, :3]
    at = _px(s, on_curve)
    assert not s.press(at, _view(s))  # a plain click on the curve orbits
    version = s.version
    assert s.press(at, _view(s), ctrl=True)
    assert len(s.scene.objects[0].key_times) == 7 and s.version > version
    t_new = float(s.scene.objects[0].key_times[2])
    assert 10.0 < t_new < 35.0 and "new key 2" in s.message
    dispatch(s, "DELETE")
    assert len(s.scene.objects[0].key_times) == 6
    dispatch(s, "Z", ctrl=True)
    dispatch(s, "Z", ctrl=True)
    assert not s.editor.dirty
