"""Undo/redo: any random edit sequence undoes to the original data and redoes to the edited."""

from __future__ import annotations

import copy
import tomllib
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from anim.edit import delete_key, move_key, retime_key, set_handle, set_weight
from anim.edit_data import EditError, key_count
from anim.edit_history import History
from anim.edit_insert import insert_key
from anim.scene import scene_path

FAMILIES = ("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs")


def lecture(family: str) -> dict[str, Any]:
    with open(scene_path("lecture.toml"), "rb") as f:
        data = tomllib.load(f)
    data["objects"][0] = {**data["objects"][0], "spline": family}
    return data


def apply_op(data: dict[str, Any], op: tuple[Any, ...]) -> dict[str, Any]:
    """One random edit; raises EditError when the edit is refused (e.g. crossing a neighbour)."""
    kind, a, b = op
    n = key_count(data, 0)
    k = a % n
    keys = data["objects"][0]["keys"]
    if kind == "move":
        return move_key(data, 0, k, np.asarray(keys[k]["p"]) + b)
    if kind == "retime":
        return retime_key(data, 0, k, keys[k]["t"] + float(b[0]))
    if kind == "insert":
        return insert_key(data, 0, (a % 50) / 10.0 + 0.05).data
    if kind == "delete":
        return delete_key(data, 0, k)
    if kind == "handle":
        return set_handle(data, 0, k, a % 2, np.asarray(keys[k]["p"]) + b)
    return set_weight(data, 0, k, 0.5 + abs(float(b[0])))


vec = st.lists(st.floats(-3, 3, allow_nan=False), min_size=3, max_size=3).map(np.array)
ops = st.lists(st.tuples(st.sampled_from(["move", "retime", "insert", "delete", "handle",
                                           "weight"]),
                         st.integers(0, 200), vec), min_size=1, max_size=8)


@given(family=st.sampled_from(FAMILIES), sequence=ops, gestures=st.booleans())
def test_undo_everything_gives_the_original_and_redo_the_edited(
        family: str, sequence: list[tuple[Any, ...]], gestures: bool) -> None:
    original = lecture(family)
    snapshot = copy.deepcopy(original)
    history = History(original)
    steps = 0
    for op in sequence:
        try:
            new = apply_op(history.current, op)  # type: ignore[arg-type]
        except EditError:
            continue
        if gestures:  # a drag: several previews, one step
            history.begin()
            history.preview(apply_op(history.current, ("move", 0, np.zeros(3))))  # type: ignore[arg-type]
            history.preview(new)
            assert history.commit()
        else:
            history.apply(new)
        steps += 1
    edited = history.current
    assert history.dirty == (steps > 0)
    for _ in range(steps):
        assert history.undo() is not None
    assert history.undo() is None
    assert history.current == snapshot and history.current is original
    assert not history.dirty
    for _ in range(steps):
        assert history.redo() is not None
    assert history.redo() is None
    assert history.current is edited
    assert original == snapshot  # nothing was mutated along the way


def test_gesture_is_one_step_and_cancel_restores() -> None:
    d = lecture("catmull-rom")
    h = History(d)
    h.begin()
    for x in range(5):
        h.preview(move_key(h.current, 0, 1, [float(x), 0.0, 0.0]))
    assert h.commit()
    assert h.current["objects"][0]["keys"][1]["p"] == [4.0, 0.0, 0.0]
    assert h.undo() is d and not h.can_undo
    h.begin()
    h.preview(move_key(h.current, 0, 1, [1.0, 0.0, 0.0]))
    assert h.cancel() is d
    h.begin()
    assert not h.commit()  # a click without motion records nothing
    assert not h.can_undo and h.can_redo


def test_new_edit_clears_redo_and_depth_is_bounded() -> None:
    d = lecture("linear")
    h = History(d, depth=3)
    for x in range(5):
        h.apply(move_key(h.current, 0, 1, [float(x), 0.0, 0.0]))
    assert sum(1 for _ in iter(h.undo, None)) == 3
    assert h.current["objects"][0]["keys"][1]["p"] == [1.0, 0.0, 0.0]
    h.apply(move_key(h.current, 0, 2, [9.0, 0.0, 0.0]))
    assert not h.can_redo


def test_saved_marker() -> None:
    d = lecture("linear")
    h = History(d)
    h.apply(move_key(d, 0, 1, [1.0, 0.0, 0.0]))
    assert h.dirty
    h.mark_saved()
    assert not h.dirty
    h.undo()
    assert h.dirty
    h.redo()
    assert not h.dirty


def test_gesture_misuse_is_reported() -> None:
    h = History(lecture("linear"))
    with pytest.raises(EditError, match="begin"):
        h.preview(h.current)
    with pytest.raises(EditError, match="no gesture"):
        h.commit()
    h.begin()
    with pytest.raises(EditError, match="already in progress"):
        h.begin()
