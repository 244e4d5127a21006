"""The editing model: every operation returns new, valid scene data and never mutates its input."""

from __future__ import annotations

import copy
import tomllib
from typing import Any

import numpy as np
import pytest

from anim.edit import (
    bezier_handles,
    delete_key,
    handle_type,
    move_key,
    retime_key,
    set_handle,
    set_handle_type,
    set_key_ease,
    set_tangent,
    set_weight,
)
from anim.edit_data import EditError, object_curve
from anim.edit_insert import de_casteljau_split, insert_key
from anim.scene import scene_path

FAMILIES = ("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs")


def lecture(family: str = "catmull-rom", **fields: Any) -> dict[str, Any]:
    """The lecture scene's data with its object switched to `family` (and other fields)."""
    with open(scene_path("lecture.toml"), "rb") as f:
        data = tomllib.load(f)
    data["objects"][0] = {**data["objects"][0], "spline": family, **fields}
    return data


def keys_of(data: dict[str, Any]) -> list[dict[str, Any]]:
    return data["objects"][0]["keys"]


@pytest.fixture
def data() -> dict[str, Any]:
    return lecture()


def test_move_key_changes_only_that_keys_position(data: dict[str, Any]) -> None:
    before = copy.deepcopy(data)
    new = move_key(data, 0, 2, [1.0, 2.0, 3.0])
    assert data == before  # input untouched
    assert keys_of(new)[2]["p"] == [1.0, 2.0, 3.0]
    changed = [i for i, (a, b) in enumerate(zip(keys_of(data), keys_of(new), strict=True))
               if a != b]
    assert changed == [2]
    assert {k: v for k, v in keys_of(new)[2].items() if k != "p"} == {
        k: v for k, v in keys_of(data)[2].items() if k != "p"}
    assert new["camera"] == data["camera"] and new["title"] == data["title"]


def test_move_key_carries_explicit_bezier_handles() -> None:
    d = set_handle(lecture("bezier"), 0, 2, 1, [3.0, 6.0, -2.0])
    h0 = np.array(keys_of(d)[2]["handles"])
    delta = np.array([1.0, 0.0, -2.0])
    new = move_key(d, 0, 2, np.array(keys_of(d)[2]["p"]) + delta)
    np.testing.assert_allclose(np.array(keys_of(new)[2]["handles"]), h0 + delta)


def test_move_key_rejects_nan(data: dict[str, Any]) -> None:
    with pytest.raises(EditError, match="key 1: position"):
        move_key(data, 0, 1, [np.nan, 0.0, 0.0])


def test_retime_key_between_neighbours(data: dict[str, Any]) -> None:
    new = retime_key(data, 0, 2, 20.0)
    assert keys_of(new)[2]["t"] == 20.0
    assert keys_of(data)[2]["t"] == 35.0


@pytest.mark.parametrize(("t", "neighbour"), [(10.0, "key 1"), (5.0, "key 1"),
                                               (50.0, "key 3"), (51.0, "key 3")])
def test_retime_key_refuses_crossing_a_neighbour(data: dict[str, Any], t: float,
                                                 neighbour: str) -> None:
    with pytest.raises(EditError, match=f'"starfighter", key 2: cannot move.*{neighbour}'):
        retime_key(data, 0, 2, t)


def test_retime_last_key_beyond_duration_is_allowed(data: dict[str, Any]) -> None:
    assert keys_of(retime_key(data, 0, 5, 70.0))[5]["t"] == 70.0


def test_delete_key(data: dict[str, Any]) -> None:
    new = delete_key(data, 0, 1)
    assert len(keys_of(new)) == 5 and keys_of(new)[1] == keys_of(data)[2]
    assert len(keys_of(data)) == 6


@pytest.mark.parametrize(("family", "minimum"), [("linear", 2), ("catmull-rom", 2),
                                                 ("bezier", 2), ("hermite", 2),
                                                 ("bspline", 4), ("nurbs", 4)])
def test_delete_key_refused_below_family_minimum(family: str, minimum: int) -> None:
    d = lecture(family)
    while len(keys_of(d)) > minimum:
        d = delete_key(d, 0, 1)
    with pytest.raises(EditError, match=f"cannot delete .*key 0.*needs at least {minimum} keys"):
        delete_key(d, 0, 0)


def nurbs_circle() -> dict[str, Any]:
    with open(scene_path("nurbs_circle.toml"), "rb") as f:
        return tomllib.load(f)


def test_delete_and_insert_keep_explicit_nurbs_knots_consistent() -> None:
    d = nurbs_circle()
    n, knots = len(keys_of(d)), d["objects"][0]["knots"]
    fewer = delete_key(d, 0, 3)
    assert len(fewer["objects"][0]["knots"]) == len(knots) - 1 == n - 1 + 2 + 1
    more = insert_key(d, 0, 1.5)
    assert len(more.data["objects"][0]["knots"]) == len(knots) + 1
    assert 1.5 in more.data["objects"][0]["knots"]


def test_unknown_object_or_key_is_a_clear_error(data: dict[str, Any]) -> None:
    with pytest.raises(EditError, match="no object #3"):
        move_key(data, 3, 0, [0, 0, 0])
    with pytest.raises(EditError, match=r"has no key 6 \(keys 0..5\)"):
        move_key(data, 0, 6, [0, 0, 0])


# --------------------------------------------------------------------------- insert


def test_de_casteljau_halves_trace_the_segment() -> None:
    b = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])
    left, right = de_casteljau_split(b, 0.3)

    def bez(c: np.ndarray, s: np.ndarray) -> np.ndarray:
        s = s[:, None]
        return ((1 - s) ** 3 * c[0] + 3 * (1 - s) ** 2 * s * c[1] + 3 * (1 - s) * s ** 2 * c[2]
                + s ** 3 * c[3])

    s = np.linspace(0, 1, 11)
    np.testing.assert_allclose(bez(left, s), bez(b, 0.3 * s), atol=1e-12)
    np.testing.assert_allclose(bez(right, s), bez(b, 0.3 + 0.7 * s), atol=1e-12)


@pytest.mark.parametrize("family", ["linear", "bezier"])
@pytest.mark.parametrize("u", [0.25, 1.5, 3.9, 4.01])
def test_insert_keeps_the_shape_exactly(family: str, u: float) -> None:
    d = lecture(family)
    old = object_curve(d, 0)
    ins = insert_key(d, 0, u)
    new = object_curve(ins.data, 0)
    i, w = int(u), u - int(u)
    s = np.linspace(0.0, 1.0, 33)
    # The split segment's halves trace the old segment; every other segment is untouched.
    np.testing.assert_allclose(new.evaluate(i + s), old.evaluate(i + w * s), atol=1e-9)
    np.testing.assert_allclose(new.evaluate(i + 1 + s), old.evaluate(i + w + (1 - w) * s),
                               atol=1e-9)
    for seg in range(old.segment_count):
        if seg != i:
            shifted = seg + (seg > i)
            np.testing.assert_allclose(new.evaluate(shifted + s), old.evaluate(seg + s),
                                       atol=1e-9)
    assert ins.exact and ins.deviation < 1e-9 and "keeps its shape" in ins.message


@pytest.mark.parametrize("family", FAMILIES)
def test_insert_puts_the_key_on_the_curve_with_an_interpolated_time(family: str) -> None:
    d = lecture(family)
    old = object_curve(d, 0)
    u = 1.4
    ins = insert_key(d, 0, u)
    key = keys_of(ins.data)[ins.key]
    np.testing.assert_allclose(key["p"], old.evaluate(u), atol=1e-12)
    kp = old.key_parameters()
    j = ins.key
    f = (u - kp[j - 1]) / (kp[j] - kp[j - 1])
    times = [k["t"] for k in keys_of(d)]
    assert key["t"] == pytest.approx(times[j - 1] + f * (times[j] - times[j - 1]))
    assert len(keys_of(ins.data)) == len(keys_of(d)) + 1
    assert np.linalg.norm(key["q"]) == pytest.approx(1.0)  # the lecture keys have rotations


@pytest.mark.parametrize("family", ["hermite", "catmull-rom", "bspline", "nurbs"])
def test_insert_says_when_the_shape_changes(family: str) -> None:
    ins = insert_key(lecture(family), 0, 2.5)
    assert not ins.exact
    assert f"shape changes by up to {ins.deviation:.3g}" in ins.message
    assert 0.0 < ins.deviation < 2.0  # the scene spans ~20 units: a local change


def test_hermite_insert_freezes_neighbour_tangents_and_leaves_far_segments() -> None:
    d = lecture("hermite")
    old = object_curve(d, 0)
    ins = insert_key(d, 0, 2.5)
    new = object_curve(ins.data, 0)
    s = np.linspace(0.0, 1.0, 17)
    for seg in (0, 1, 3, 4):
        shifted = seg + (seg > 2)
        np.testing.assert_allclose(new.evaluate(shifted + s), old.evaluate(seg + s), atol=1e-9)
    np.testing.assert_allclose(keys_of(ins.data)[3]["tangent"], 0.5 * old.derivative(2.5))


def test_insert_on_the_closing_segment_of_a_closed_path() -> None:
    d = lecture("catmull-rom", closed=True, period=70.0)
    ins = insert_key(d, 0, 5.5)
    assert ins.key == 6
    assert keys_of(ins.data)[6]["t"] == pytest.approx(60.0 + 0.5 * 10.0)


def test_insert_refuses_on_an_existing_key_or_outside(data: dict[str, Any]) -> None:
    with pytest.raises(EditError, match="already at u = 2"):
        insert_key(data, 0, 2.0)
    with pytest.raises(EditError, match="not inside"):
        insert_key(data, 0, 7.0)


# --------------------------------------------------------------------------- fields


def test_set_tangent_only_on_hermite() -> None:
    new = set_tangent(lecture("hermite"), 0, 1, [1.0, 0.0, 0.0])
    assert keys_of(new)[1]["tangent"] == [1.0, 0.0, 0.0]
    with pytest.raises(EditError, match="only spline 'hermite' keys have a tangent"):
        set_tangent(lecture("bezier"), 0, 1, [1.0, 0.0, 0.0])


def test_set_weight() -> None:
    assert keys_of(set_weight(lecture("nurbs"), 0, 2, 2.5))[2]["weight"] == 2.5
    with pytest.raises(EditError, match="weight must be > 0"):
        set_weight(lecture("nurbs"), 0, 2, 0.0)
    with pytest.raises(EditError, match="only spline 'nurbs'"):
        set_weight(lecture("linear"), 0, 2, 2.0)


def test_set_key_ease(data: dict[str, Any]) -> None:
    new = set_key_ease(data, 0, 1, "quad-in-out")
    assert keys_of(new)[1]["ease"] == "quad-in-out"
    table = {"name": "cubic-bezier", "x1": 0.3, "y1": 0.0, "x2": 0.2, "y2": 1.0}
    assert keys_of(set_key_ease(data, 0, 1, table))[1]["ease"] == table
    assert "ease" not in keys_of(set_key_ease(new, 0, 1, None))[1]
    with pytest.raises(EditError, match=r"key 1: .*quad-inn"):
        set_key_ease(data, 0, 1, "quad-inn")


# --------------------------------------------------------------------------- Bézier handles


def test_first_drag_of_an_auto_handle_makes_it_aligned() -> None:
    d = lecture("bezier")
    assert handle_type(d, 0, 2) == "auto"
    auto = bezier_handles(d, 0, 2)
    p = np.array(keys_of(d)[2]["p"])
    new = set_handle(d, 0, 2, 1, p + np.array([1.0, 1.0, 0.0]))
    h = np.array(keys_of(new)[2]["handles"])
    np.testing.assert_allclose(h[1], p + np.array([1.0, 1.0, 0.0]))
    # the in-handle turned opposite, keeping its automatic length
    np.testing.assert_allclose(h[0], p - np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
                               * np.linalg.norm(auto[0] - p))
    assert handle_type(new, 0, 2) == "aligned" and "handle_type" not in keys_of(new)[2]
    # the curve really uses them
    ctrl = object_curve(new, 0).control_polygon().points
    np.testing.assert_allclose(ctrl[5:8], [h[0], p, h[1]])


def test_aligned_handle_keeps_the_opposite_length() -> None:
    d = set_handle(lecture("bezier"), 0, 2, 1, [3.0, 6.0, -3.0])
    p = np.array(keys_of(d)[2]["p"])
    length_out = np.linalg.norm(np.array(keys_of(d)[2]["handles"][1]) - p)
    new = set_handle(d, 0, 2, 0, p + np.array([0.0, 0.0, 5.0]))
    h = np.array(keys_of(new)[2]["handles"])
    np.testing.assert_allclose(h[0], p + np.array([0.0, 0.0, 5.0]))
    np.testing.assert_allclose(h[1], p - [0.0, 0.0, length_out], atol=1e-12)


def test_free_handles_move_alone() -> None:
    d = set_handle_type(lecture("bezier"), 0, 2, "free")
    assert keys_of(d)[2]["handle_type"] == "free"
    before = np.array(keys_of(d)[2]["handles"])
    new = set_handle(d, 0, 2, 1, [9.0, 9.0, 9.0])
    h = np.array(keys_of(new)[2]["handles"])
    np.testing.assert_allclose(h[0], before[0])
    np.testing.assert_allclose(h[1], [9.0, 9.0, 9.0])
    assert handle_type(new, 0, 2) == "free"


def test_handle_type_auto_drops_handles_and_types_are_checked() -> None:
    d = set_handle(lecture("bezier"), 0, 2, 1, [3.0, 6.0, -3.0])
    assert "handles" not in keys_of(set_handle_type(d, 0, 2, "auto"))[2]
    with pytest.raises(EditError, match="not one of auto, aligned, free"):
        set_handle_type(d, 0, 2, "vector")
    with pytest.raises(EditError, match="only spline 'bezier'"):
        set_handle(lecture("hermite"), 0, 2, 1, [0.0, 0.0, 0.0])


def test_handles_are_inferred_free_when_not_collinear() -> None:
    d = lecture("bezier")
    keys_of(d)[1]["handles"] = [[-7.0, 3.0, -6.0], [-6.0, 4.0, -6.0]]
    assert handle_type(d, 0, 1) == "free"


def test_an_edit_carries_its_spec_into_the_rebuild(data: dict[str, Any],
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    """An edit parses its result once; the rebuild reuses that spec (carried by the data,
    no cache elsewhere), and the carrying data refuses changes, so the spec cannot go
    stale."""
    import anim.edit_data as ed

    calls: list[int] = []
    real = ed.parse_scene

    def counting(d: Any, where: str) -> Any:
        calls.append(1)
        return real(d, where)

    monkeypatch.setattr(ed, "parse_scene", counting)
    moved = move_key(data, 0, 1, [0.0, 1.0, 2.0])
    assert len(calls) == 1
    scene = ed.build(moved, "<test>")
    assert len(calls) == 1 and scene.objects[0].curve.keys[1].tolist() == [0.0, 1.0, 2.0]
    ed.build(data, "<test>")  # plain data is parsed every time
    assert len(calls) == 2
    with pytest.raises(TypeError, match="read-only"):
        moved["title"] = "changed"  # type: ignore[index]
    with pytest.raises(TypeError, match="read-only"):
        moved.update(title="changed")
    twin = copy.deepcopy(moved)
    assert twin == moved and twin.spec is not None
