"""Saving edited scenes: only the edit changes in the text, exact round trips, safe saves."""

from __future__ import annotations

import difflib
import json
import os
import re
import shutil
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anim.edit import (
    delete_key,
    move_key,
    retime_key,
    set_handle,
    set_handle_type,
    set_key_ease,
    set_tangent,
    set_weight,
)
from anim.edit_data import EditError, validate, with_object
from anim.edit_insert import insert_key
from anim.errors import SceneError
from anim.scene import DEFAULT_SCENE, scene_path
from anim.scene_schema import parse_scene
from anim.scene_write import SceneFile, is_packaged, render

SCENES = sorted(p.name for p in scene_path("").iterdir() if p.suffix in (".toml", ".json"))

# Every field of the format, in every family, with comments in all the places TOML allows.
ALL_FIELDS = '''\
# A scene using every field the format has.
title = "all fields"   # shown in the window
description = "round-trip fixture"
fps = 24
duration = 12.0

[camera]  # where we look from
eye = [0.0, 10.0, 20.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 50.0

[[objects]]
name = "lin"
spline = "linear"
closed = true
period = 8.0
loop = "loop"
rate = 1.5
color = "#56b4e9"
orientation = "fixed"
keys = [
  { t = 0.0, p = [0.0, 0.0, 0.0] },   # start
  { t = 2.0, p = [2.0, 0.0, 0.0] },
  { t = 4.0, p = [2.0, 2.0, 0.0] },
  { t = 6.0, p = [0.0, 2.0, 1.0] },
]

[[objects]]
name = "herm"
spline = "hermite"
orientation = "keys"
rotation = "squad"
euler_order = "zyx"
loop = "ping-pong"
color = [0.1, 0.2, 0.3]

[[objects.keys]]   # K0
t = 0.0
p = [0.0, 1.0, 0.0]
euler = [0, 0, 0]
tangent = [1.0, 0.0, 0.0]

[[objects.keys]]   # K1
t = 3.0
p = [3.0, 1.0, 1.0]    # the middle
euler = [10, 20, 30]

[[objects.keys]]   # K2
t = 5.0
p = [5.0, 2.0, 0.0]
euler = [40, 0, 0]
tangent = [0.0, 1.0, 0.0]

[[objects]]
name = "cr"
spline = "catmull-rom"
alpha = "centripetal"
timing = "keys-cubic"
ease = { name = "cubic-bezier", x1 = 0.3, y1 = 0.0, x2 = 0.2, y2 = 1.0 }
keys = [
  { t = 0.0, p = [0.0, 0.0, 3.0], q = [0.0, 0.0, 0.0, 1.0] },
  { t = 1.0, p = [1.0, 0.5, 3.0], q = [0.0, 0.7071068, 0.0, 0.7071068] },
  { t = 2.5, p = [2.0, 0.0, 3.5], q = [0.0, 1.0, 0.0, 0.0] },
]

[[objects]]
name = "bez"
spline = "bezier"
orientation = "look-at"
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]

[[objects.keys]]
t = 0.0
p = [0.0, 0.0, -3.0]
handles = [[-1.0, 0.0, -3.0], [1.0, 0.0, -3.0]]
handle_type = "aligned"

[[objects.keys]]
t = 2.0
p = [3.0, 1.0, -3.0]
ease = "quad-out"   # per-key easing

[[objects.keys]]
t = 4.0
p = [5.0, 0.0, -2.0]
handles = [[4.0, -1.0, -2.0], [6.0, 1.0, -2.0]]

[[objects]]
name = "bs"
spline = "bspline"
timing = "arclength"
ease = "sine"
keys = [
  { t = 0.0, p = [0.0, 3.0, 0.0] },
  { t = 1.0, p = [1.0, 4.0, 0.0] },
  { t = 2.0, p = [2.0, 3.0, 1.0] },
  { t = 3.0, p = [3.0, 4.0, 0.0] },
  { t = 4.0, p = [4.0, 3.0, 0.0] },
]

[[objects]]
name = "nu"
spline = "nurbs"
degree = 2
knots = [0, 0, 0, 1, 2, 3, 3, 3]
timing = "arclength-keys"
keys = [
  { t = 0.0, p = [0.0, -2.0, 0.0], weight = 1 },
  { t = 1.0, p = [1.0, -1.0, 0.0], weight = 0.7 },
  { t = 2.0, p = [2.0, -2.0, 0.0] },
  { t = 3.0, p = [3.0, -1.0, 0.0], weight = 2 },
  { t = 4.0, p = [4.0, -2.0, 0.0] },
]

[[objects]]
name = "nu3"
spline = "nurbs"
timing = "parametric"
keys = [
  { t = 0.0, p = [0.0, -4.0, 0.0] },
  { t = 1.0, p = [1.0, -3.0, 0.0] },
  { t = 2.0, p = [2.0, -4.0, 0.0] },
  { t = 3.0, p = [3.0, -3.0, 0.0] },
  { t = 4.0, p = [4.0, -4.0, 0.0] },
]
'''

OBJECTS = ("lin", "herm", "cr", "bez", "bs", "nu", "nu3")


def write_fixture(tmp_path: Path, fmt: str) -> Path:
    if fmt == "toml":
        path = tmp_path / "all.toml"
        path.write_text(ALL_FIELDS)
    else:
        path = tmp_path / "all.json"
        path.write_text(json.dumps(tomllib.loads(ALL_FIELDS), indent=4) + "\n")
    return path


def comments(text: str) -> list[str]:
    """The comment of every line (a '#' outside a string to the end of the line)."""
    out = []
    for line in text.splitlines():
        bare = re.sub(r'"[^"]*"', '""', line)
        if "#" in bare:
            out.append(bare[bare.index("#"):])
    return out


def spec_of(data: Any) -> Any:
    return parse_scene(data, "x")


def midway(d: Any, i: int) -> float:
    """Halfway between object i's first two key times."""
    keys = d["objects"][i]["keys"]
    return 0.5 * (keys[0]["t"] + keys[1]["t"])


# Edits per object: every operation, and a change of every object-level and top-level field.
def _edits() -> list[tuple[str, Any]]:
    cases: list[tuple[str, Any]] = []
    for i, name in enumerate(OBJECTS):
        cases += [
            (f"{name}-move", lambda d, i=i: move_key(d, i, 1, [7.5, -1.25, 0.5])),
            (f"{name}-retime", lambda d, i=i: retime_key(d, i, 1, midway(d, i))),
            (f"{name}-insert", lambda d, i=i: insert_key(d, i, 0.55).data),
            (f"{name}-ease", lambda d, i=i: set_key_ease(d, i, 0, "cubic-in")),
        ]
        if name not in ("herm", "bez"):
            cases.append((f"{name}-delete", lambda d, i=i: delete_key(d, i, 1)))
    cases += [
        ("herm-tangent", lambda d: set_tangent(d, 1, 1, [0.5, 0.5, 0.5])),
        ("bez-handle", lambda d: set_handle(d, 3, 1, 0, [2.0, 2.0, -3.0])),
        ("bez-handle-type-auto", lambda d: set_handle_type(d, 3, 0, "auto")),
        ("nu-weight", lambda d: set_weight(d, 5, 2, 3.0)),
        ("nu-degree-knots", lambda d: with_object(d, 5, {"degree": 3, "knots": [0, 0, 0, 0, 1, 2,
                                                                            2, 2, 2]})),
        ("title", lambda d: {**d, "title": "renamed"}),
        ("description-drop", lambda d: {k: v for k, v in d.items() if k != "description"}),
        ("fps-duration", lambda d: {**d, "fps": 60, "duration": 5.5}),
        ("camera", lambda d: {**d, "camera": {**d["camera"], "eye": [1.0, 2.0, 3.0],
                                              "fov": 30.0}}),
        ("camera-drop", lambda d: {k: v for k, v in d.items() if k != "camera"}),
    ]
    object_fields: dict[str, Any] = {
        "name": "renamed", "spline": "linear", "timing": "parametric", "ease": "quad-in",
        "orientation": "path", "rotation": "slerp", "euler_order": "XYZ", "up": [1.0, 0.0, 0.0],
        "loop": "once", "rate": 0.5, "color": "#000000", "alpha": 1.0, "period": 9.0,
        "closed": False, "look_at": [1.0, 1.0, 1.0],
    }
    for n, (field, value) in enumerate(object_fields.items()):
        i = n % len(OBJECTS)  # each field changed on one object, the objects taken in turn

        def edit(d: Any, i: int = i, field: str = field, value: Any = value) -> Any:
            return with_object(d, i, {field: value})
        cases.append((f"{OBJECTS[i]}-{field}", edit))
    return cases


EDITS = _edits()


@pytest.mark.parametrize("fmt", ["toml", "json"])
@pytest.mark.parametrize(("label", "edit"), EDITS, ids=[c[0] for c in EDITS])
def test_save_then_load_gives_the_edited_scene(tmp_path: Path, fmt: str, label: str,
                                               edit: Any) -> None:
    path = write_fixture(tmp_path, fmt)
    f = SceneFile.load(path)
    edited = edit(f.data)
    saved = f.save(edited)
    assert saved.path == path and not saved.redirected
    again = SceneFile.load(path)
    assert again.data == edited
    try:
        want = spec_of(edited)
    except SceneError:
        return  # an object-field change that makes the scene invalid: data round trip only
    assert spec_of(again.data) == want
    kept = comments(f.text)
    if label not in ("description-drop", "camera-drop"):
        assert [c for c in kept if c not in saved.file.text] == []


def test_the_fixture_uses_every_field_of_the_format() -> None:
    from anim import scene_schema

    data = tomllib.loads(ALL_FIELDS)
    spec_of(data)
    assert set(data) == set(scene_schema.SCENE_FIELDS)
    assert set(data["camera"]) == set(scene_schema.CAMERA_FIELDS)
    assert {f for o in data["objects"] for f in o} == set(scene_schema.OBJECT_FIELDS)
    assert {f for o in data["objects"] for k in o["keys"] for f in k} == set(
        scene_schema.KEY_FIELDS)
    assert {o["spline"] for o in data["objects"]} == set(scene_schema.FAMILIES)


P_ARRAY = re.compile(r"p = \[[^\]]*\]")


@pytest.mark.parametrize("name", SCENES)
def test_moving_a_key_changes_exactly_its_p_and_keeps_every_comment(tmp_path: Path,
                                                                    name: str) -> None:
    path = tmp_path / name
    shutil.copy(scene_path(name), path)
    f = SceneFile.load(path)
    obj = len(f.data["objects"]) - 1
    old_p = f.data["objects"][obj]["keys"][1]["p"]
    new_p = [12.125, -3.5, 0.0625]
    saved = f.save(move_key(f.data, obj, 1, new_p))
    new_text = path.read_text()
    assert new_text == saved.file.text
    if name.endswith(".json"):
        assert new_text.count(json.dumps(new_p)) == 1
        assert new_text.replace(json.dumps(new_p), json.dumps(old_p)) == f.text
    else:
        old_lines, new_lines = f.text.splitlines(), new_text.splitlines()
        changed = [(a, b) for a, b in zip(old_lines, new_lines, strict=True) if a != b]
        assert len(changed) == 1
        before, after = changed[0]
        assert P_ARRAY.sub("P", before) == P_ARRAY.sub("P", after)
        assert json.loads(P_ARRAY.findall(after)[0][4:]) == new_p
    assert comments(new_text) == comments(f.text)
    assert SceneFile.load(path).data == saved.file.data


@pytest.mark.parametrize("name", SCENES)
def test_every_scene_round_trips_an_insert_and_a_delete(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    shutil.copy(scene_path(name), path)
    f = SceneFile.load(path)
    edited = delete_key(insert_key(f.data, 0, 0.5).data, 0, 2)
    f.save(edited)
    loaded = SceneFile.load(path)
    assert loaded.data == edited
    assert spec_of(loaded.data) == spec_of(edited)
    # the deleted key's own comment goes with it; every other comment stays
    gone = [c for c in comments(f.text) if c not in loaded.text]
    assert len(gone) <= 1


def test_unchanged_save_writes_identical_text(tmp_path: Path) -> None:
    for fmt in ("toml", "json"):
        path = write_fixture(tmp_path, fmt)
        f = SceneFile.load(path)
        before = path.read_bytes()
        f.save(f.data)
        assert path.read_bytes() == before


def test_json_indent_is_detected(tmp_path: Path) -> None:
    path = tmp_path / "tabs.json"
    path.write_text(json.dumps(tomllib.loads(ALL_FIELDS), indent="\t"))
    f = SceneFile.load(path)
    edited = insert_key(f.data, 4, 1.5).data
    f.save(edited)
    assert path.read_text() == json.dumps(edited, indent="\t")


def test_file_changed_on_disk_is_never_overwritten(tmp_path: Path) -> None:
    path = write_fixture(tmp_path, "toml")
    f = SceneFile.load(path)
    outside = path.read_text() + "# edited elsewhere\n"
    path.write_text(outside)
    edited = move_key(f.data, 0, 1, [9.0, 9.0, 9.0])
    saved = f.save(edited)
    assert saved.redirected and saved.path == tmp_path / "all.edited.toml"
    assert "changed on disk" in saved.message and str(saved.path) in saved.message
    assert path.read_text() == outside
    assert SceneFile.load(saved.path).data == edited
    # the edited copy is now the file in use: the next save goes there, without a detour
    again = saved.file.save(move_key(edited, 0, 1, [8.0, 8.0, 8.0]))
    assert again.path == saved.path and not again.redirected


def test_same_size_same_mtime_content_change_is_detected(tmp_path: Path) -> None:
    path = write_fixture(tmp_path, "toml")
    f = SceneFile.load(path)
    st = path.stat()
    path.write_text(path.read_text().replace("all fields", "ALL FIELDS"))
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert f.changed_on_disk()


def test_packaged_scene_saves_a_copy_in_the_current_folder(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch
                                                           ) -> None:
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    shutil.copy(DEFAULT_SCENE, pkg / "lecture.toml")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    f = SceneFile.load(pkg / "lecture.toml", packaged=True)
    saved = f.save(move_key(f.data, 0, 0, [0.0, 0.0, 0.0]))
    assert saved.path == work / "lecture.toml" and saved.redirected
    assert "packaged" in saved.message and str(work / "lecture.toml") in saved.message
    assert (pkg / "lecture.toml").read_text() == DEFAULT_SCENE.read_text()
    second = f.save(move_key(f.data, 0, 0, [1.0, 0.0, 0.0]))  # a copy exists: never clobbered
    assert second.path == work / "lecture.edited.toml"
    assert not is_packaged(DEFAULT_SCENE) or "site-packages" in str(DEFAULT_SCENE)


def test_failed_write_leaves_the_file_and_no_temporary(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    path = write_fixture(tmp_path, "toml")
    before = path.read_text()
    f = SceneFile.load(path)

    def broken(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(SceneError, match="cannot save: No space left"):
        f.save(move_key(f.data, 0, 1, [1.0, 1.0, 1.0]))
    assert path.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["all.toml"]


def test_numpy_values_are_written_as_plain_numbers(tmp_path: Path) -> None:
    path = write_fixture(tmp_path, "toml")
    f = SceneFile.load(path)
    edited = with_object(f.data, 0, {"up": np.array([0.0, 0.0, 1.0])})
    text = render(f.text, "toml", f.data, edited)
    assert 'up = [0.0, 0.0, 1.0]' in text


def test_free_handle_type_round_trips_through_the_schema(tmp_path: Path) -> None:
    path = write_fixture(tmp_path, "toml")
    f = SceneFile.load(path)
    edited = set_handle_type(f.data, 3, 1, "free")
    validate(edited)  # the editor's own check strips the field
    f.save(edited)
    assert 'handle_type = "free"' in path.read_text()
    spec_of(SceneFile.load(path).data)


def test_editor_validation_reports_bad_handle_types() -> None:
    data = tomllib.loads(ALL_FIELDS)
    data["objects"][3]["keys"][0]["handle_type"] = "vector"
    with pytest.raises(EditError, match="handle_type 'vector'"):
        validate(data)


def test_diff_of_an_insert_touches_only_neighbours(tmp_path: Path) -> None:
    path = write_fixture(tmp_path, "toml")
    f = SceneFile.load(path)
    saved = f.save(insert_key(f.data, 1, 0.5).data)  # Hermite: neighbours get tangents
    diff = [line for line in difflib.unified_diff(f.text.splitlines(), saved.file.text.splitlines(),
                                                   n=0, lineterm="")
            if line[:1] in "+-" and line[:3] not in ("+++", "---")]
    assert all(line.startswith("+") for line in diff)  # nothing removed, comments in place
    assert sum("tangent" in line for line in diff) == 2  # K1 frozen + the new key's own


def test_a_key_moved_and_retimed_keeps_its_comment_and_layout(tmp_path: Path) -> None:
    """Every field of the key changed (its identity t too), but it is the same key in the
    same place: its trailing comment and spacing stay (the random profile found this)."""
    path = write_fixture(tmp_path, "toml")
    f = SceneFile.load(path)
    data = move_key(f.data, 0, 0, np.array([1.0, 1.0, 1.0]))
    data = retime_key(data, 0, 0, 0.125)
    f.save(data)
    assert "  { t = 0.125, p = [1.0, 1.0, 1.0] },   # start\n" in path.read_text()
    assert spec_of(SceneFile.load(path).data) == spec_of(data)


edit_ops = st.lists(st.tuples(st.sampled_from(["move", "retime", "insert", "delete", "ease"]),
                              st.integers(0, 6), st.integers(0, 40),
                              st.floats(-4, 4, allow_nan=False)), min_size=1, max_size=5)


def random_edit(data: Any, op: tuple[str, int, int, float]) -> Any:
    kind, obj, k, x = op
    keys = data["objects"][obj]["keys"]
    k %= len(keys)
    if kind == "move":
        return move_key(data, obj, k, np.asarray(keys[k]["p"]) + x)
    if kind == "retime":
        return retime_key(data, obj, k, keys[k]["t"] + x / 8)
    if kind == "insert":
        return insert_key(data, obj, 0.05 + k / 20).data
    if kind == "delete":
        return delete_key(data, obj, k)
    return set_key_ease(data, obj, k, "sine" if x > 0 else None)


@settings(max_examples=25)
@given(fmt=st.sampled_from(["toml", "json"]), ops=edit_ops)
def test_any_edit_sequence_round_trips_through_the_file(tmp_path_factory: Any, fmt: str,
                                                        ops: list[Any]) -> None:
    path = write_fixture(tmp_path_factory.mktemp("rt"), fmt)
    f = SceneFile.load(path)
    data: Any = f.data
    for op in ops:
        try:
            data = random_edit(data, op)
        except EditError:
            continue
    saved = f.save(data)
    loaded = SceneFile.load(path)
    assert loaded.data == data == saved.file.data
    assert spec_of(loaded.data) == spec_of(data)
    if fmt == "toml":
        kept = comments(f.text)
        gone = [c for c in kept if c not in loaded.text]
        # only deleted keys' comments go (a key's header and its lines may carry several),
        # and the trailing comment of a field an edit removes (clearing a key's ease)
        blocks = re.split(r"(?m)^(?=\[\[)", f.text)  # one block per [[table]] header
        per_key = max(len(comments(b)) for b in blocks if b.startswith("[[objects.keys]]"))
        cleared = sum(op[0] == "ease" and op[3] <= 0 for op in ops)
        assert len(gone) <= per_key * sum(op[0] == "delete" for op in ops) + cleared


def test_a_new_table_value_is_written_inline_where_it_belongs(tmp_path: Path) -> None:
    path = write_fixture(tmp_path, "toml")
    f = SceneFile.load(path)
    table = {"name": "cubic-bezier", "x1": 0.3, "y1": 0.0, "x2": 0.2, "y2": 1.0}
    saved = f.save(set_key_ease(set_key_ease(f.data, 1, 1, table), 4, 2, table))
    text = saved.file.text
    assert text.count('ease = {name = "cubic-bezier", x1 = 0.3, y1 = 0.0, x2 = 0.2, y2 = 1.0}') == 2
    k1 = text.index("p = [3.0, 1.0, 1.0]    # the middle")
    assert text.index("ease = {", k1) < text.index("[[objects.keys]]   # K2")
    assert "[objects.keys.ease]" not in text
