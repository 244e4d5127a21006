"""The editor's interaction state: real picks and drags through a camera, undo, save, quit."""

from __future__ import annotations

import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from anim.scene import scene_path
from anim.scene_write import SceneFile
from viewer.camera import OrbitCamera
from viewer.editor import Editor, Selection
from viewer.picking import NO_MODIFIERS, Modifiers, inset_x, project

VIEWPORT = (640, 360)


@pytest.fixture
def lecture(tmp_path: Path) -> Path:
    path = tmp_path / "lecture.toml"
    shutil.copy(scene_path("lecture.toml"), path)
    return path


def view(editor: Editor) -> tuple[np.ndarray, np.ndarray]:
    cam = OrbitCamera.from_scene(editor.scene.camera)  # type: ignore[arg-type]
    fwd = cam.target - cam.eye
    return cam.view_projection(VIEWPORT[0] / VIEWPORT[1]), fwd / np.linalg.norm(fwd)


def screen(editor: Editor, world: np.ndarray) -> np.ndarray:
    m, _ = view(editor)
    return project([world], m, VIEWPORT)[0][0]


def key_p(editor: Editor, k: int) -> np.ndarray:
    return np.asarray(editor.data["objects"][0]["keys"][k]["p"], dtype=np.float64)


def drag_key(editor: Editor, k: int, offset: tuple[float, float],
             modifiers: Modifiers = NO_MODIFIERS) -> None:
    m, fwd = view(editor)
    start = screen(editor, key_p(editor, k))
    assert editor.press(start, m, VIEWPORT, fwd)
    for f in (0.25, 0.5, 1.0):  # a few motion events: still one undo step
        assert editor.move(start + f * np.array(offset), modifiers)
    assert editor.release()


def test_drag_a_key_then_save_changes_exactly_its_p(lecture: Path) -> None:
    editor = Editor.open(lecture)
    original = lecture.read_text()
    drag_key(editor, 2, (40.0, -25.0))
    assert editor.selected == Selection(0, 2)
    moved = key_p(editor, 2)
    assert np.linalg.norm(moved - [2.0, 5.0, -3.0]) > 0.5
    np.testing.assert_allclose(screen(editor, moved),
                               screen(Editor.open(lecture), np.array([2.0, 5.0, -3.0]))
                               + np.array([40.0, -25.0]), atol=1e-6)
    assert editor.dirty and any("unsaved" in line for line in editor.hud_lines())
    assert editor.save() and not editor.dirty
    new = lecture.read_text()
    changed = [(a, b) for a, b in zip(original.splitlines(), new.splitlines(), strict=True)
               if a != b]
    assert len(changed) == 1 and changed[0][1].startswith("p = [")
    assert tomllib.loads(new)["objects"][0]["keys"][2]["p"] == pytest.approx(list(moved))
    # undo the drag and save: the file reads as the original again
    assert editor.undo() and editor.dirty
    assert editor.save()
    assert tomllib.loads(lecture.read_text()) == tomllib.loads(original)


def test_axis_locked_drag_moves_along_one_axis(lecture: Path) -> None:
    editor = Editor.open(lecture)
    before = key_p(editor, 1)
    drag_key(editor, 1, (30.0, 20.0), Modifiers(axis=1))
    delta = key_p(editor, 1) - before
    assert abs(delta[1]) > 0.1 and delta[0] == 0.0 and delta[2] == 0.0


def test_click_without_motion_is_no_step_and_empty_space_orbits(lecture: Path) -> None:
    editor = Editor.open(lecture)
    m, fwd = view(editor)
    start = screen(editor, key_p(editor, 0))
    assert editor.press(start, m, VIEWPORT, fwd)
    assert not editor.release() and not editor.history.can_undo
    assert not editor.press([5.0, 5.0], m, VIEWPORT, fwd)  # nothing there: the window orbits


def test_bezier_handle_drag_and_hud(tmp_path: Path) -> None:
    path = tmp_path / "b.toml"
    path.write_text(scene_path("lecture.toml").read_text().replace(
        'spline = "catmull-rom"', 'spline = "bezier"'))
    editor = Editor.open(path)
    markers, _ = editor.pickables()
    handles = markers[1]
    i = handles.ids.index(Selection(0, 2, 1))
    m, fwd = view(editor)
    start = project([handles.points[i]], m, VIEWPORT)[0][0]
    assert editor.press(start, m, VIEWPORT, fwd)
    assert editor.move(start + np.array([25.0, 0.0]))
    editor.release()
    assert editor.selected == Selection(0, 2, 1)
    assert "handles aligned" in editor.hud_lines()[0]


def test_hermite_tangent_tip_drag_sets_the_tangent(tmp_path: Path) -> None:
    path = tmp_path / "h.toml"
    path.write_text(scene_path("lecture.toml").read_text().replace(
        'spline = "catmull-rom"', 'spline = "hermite"'))
    editor = Editor.open(path)
    markers, _ = editor.pickables()
    i = markers[1].ids.index(Selection(0, 3, 1))
    tip = markers[1].points[i]
    m, fwd = view(editor)
    start = project([tip], m, VIEWPORT)[0][0]
    assert editor.press(start, m, VIEWPORT, fwd)
    assert editor.move(start + np.array([0.0, -30.0]))
    editor.release()
    key = editor.data["objects"][0]["keys"][3]
    new_tip = np.asarray(key["p"]) + np.asarray(key["tangent"]) / 3.0
    np.testing.assert_allclose(screen(editor, new_tip), start + np.array([0.0, -30.0]), atol=1e-6)


def test_ctrl_click_inserts_and_delete_removes(lecture: Path) -> None:
    editor = Editor.open(lecture)
    curve = editor.scene.objects[0].curve
    m, fwd = view(editor)
    at = screen(editor, curve.evaluate(2.5))
    assert not editor.press(at, m, VIEWPORT, fwd)  # a plain click on the curve: orbit
    assert editor.press(at, m, VIEWPORT, fwd, ctrl=True)
    assert len(editor.data["objects"][0]["keys"]) == 7
    assert editor.selected == Selection(0, 3)
    assert "new key 3" in editor.message
    assert editor.delete_selected()
    assert len(editor.data["objects"][0]["keys"]) == 6
    assert editor.undo() and editor.undo()
    assert editor.data == SceneFile.load(lecture).data


def test_inset_drag_retimes_and_stops_at_neighbours(lecture: Path) -> None:
    editor = Editor.open(lecture)
    rect, span = (400.0, 30.0, 200.0, 100.0), (0.0, 60.0)
    x = float(inset_x(35.0, rect, span))
    y = VIEWPORT[1] - 60.0
    assert editor.press_inset([x, y], rect, span, VIEWPORT[1])
    assert editor.move([x + 20.0, y])
    assert editor.data["objects"][0]["keys"][2]["t"] == pytest.approx(41.0)
    assert editor.move([x + 400.0, y])  # far past key 3 (t = 50): held just before it
    assert 49.9 < editor.data["objects"][0]["keys"][2]["t"] < 50.0
    editor.release()
    assert editor.undo() and editor.data["objects"][0]["keys"][2]["t"] == 35.0


def test_quit_asks_once_with_unsaved_changes(lecture: Path) -> None:
    editor = Editor.open(lecture)
    assert editor.request_quit()  # nothing unsaved
    drag_key(editor, 1, (10.0, 0.0))
    assert not editor.request_quit() and "press Q again" in editor.message
    assert editor.request_quit()


def test_reload_keeps_unsaved_edits_and_save_goes_beside(lecture: Path) -> None:
    editor = Editor.open(lecture)
    drag_key(editor, 1, (10.0, 0.0))
    lecture.write_text(lecture.read_text() + "# touched elsewhere\n")
    assert not editor.reload() and "edits are kept" in editor.message
    assert editor.save()
    assert editor.file.path == lecture.with_name("lecture.edited.toml")
    assert "changed on disk" in editor.message
    assert lecture.read_text().endswith("# touched elsewhere\n")


def test_reload_when_clean_picks_up_outside_edits(lecture: Path) -> None:
    editor = Editor.open(lecture)
    lecture.write_text(lecture.read_text().replace("p = [8.0, 2.0, 2.0]", "p = [9.0, 2.0, 2.0]"))
    assert editor.reload()
    assert key_p(editor, 3).tolist() == [9.0, 2.0, 2.0]
    assert editor.scene.objects[0].curve.evaluate(3.0).tolist() == [9.0, 2.0, 2.0]


def test_cancel_restores_and_escape_during_drag(lecture: Path) -> None:
    editor = Editor.open(lecture)
    m, fwd = view(editor)
    start = screen(editor, key_p(editor, 4))
    editor.press(start, m, VIEWPORT, fwd)
    editor.move(start + np.array([30.0, 30.0]))
    editor.cancel()
    assert not editor.dirty and key_p(editor, 4).tolist() == [4.0, 1.0, 7.0]
