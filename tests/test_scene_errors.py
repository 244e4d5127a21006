"""Bad scenes: one SceneError naming file, object, key and problem — and nothing else escapes."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from anim.errors import AnimError, SceneError
from anim.scene import load_scene, loads_scene

BASE: dict[str, Any] = {
    "title": "fuzz",
    "fps": 24,
    "camera": {"eye": [0, 5, 10], "target": [0, 0, 0], "fov": 40},
    "objects": [
        {"name": "ship", "spline": "catmull-rom", "timing": "keys", "ease": "sine",
         "orientation": "keys", "rotation": "squad", "loop": "loop",
         "keys": [{"t": 0, "p": [0, 0, 0], "q": [0, 0, 0, 1]},
                  {"t": 1, "p": [1, 2, 0], "euler": [0, 90, 0]},
                  {"t": 2.5, "p": [3, 1, 1], "q": [0, 0.7071068, 0, 0.7071068]},
                  {"t": 4, "p": [4, 0, 2], "q": [0, 0, 0, 1]}]},
        {"name": "arc", "spline": "nurbs", "degree": 2, "knots": [0, 0, 0, 1, 2, 2, 2],
         "timing": "arclength", "ease": {"name": "cubic-bezier", "x1": 0.3, "y1": 0.0,
                                         "x2": 0.2, "y2": 1.0},
         "keys": [{"t": 0, "p": [0, 0, 0], "weight": 1}, {"t": 1, "p": [1, 1, 0], "weight": 2},
                  {"t": 2, "p": [2, 0, 0]}, {"t": 3, "p": [3, 1, 0]}]},
    ],
}


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def error_of(tmp_path: Path, text: str, name: str = "x.toml") -> str:
    with pytest.raises(SceneError) as info:
        load_scene(write(tmp_path, name, text))
    msg = str(info.value)
    assert "\n" not in msg
    return msg


SHIP = """
[[objects]]
name = "ship"
{extra}
"""


def keys_toml(times: list[float], extra: str = "") -> str:
    if "spline" not in extra:
        extra = 'spline = "catmull-rom"\n' + extra
    body = SHIP.format(extra=extra)
    for i, t in enumerate(times):
        body += f"\n[[objects.keys]]\nt = {t}\np = [{i}.0, 0.0, {i % 2}.0]\n"
    return body


def test_times_not_increasing_names_file_object_and_keys(tmp_path: Path) -> None:
    msg = error_of(tmp_path, keys_toml([0.0, 10.0, 35.0, 12.0]))
    where = tmp_path / "x.toml"
    assert msg == f'{where}: object "ship", key 3: time 12.0 is not after key 2 (35.0)'


def test_equal_times_are_refused_naming_the_key(tmp_path: Path) -> None:
    """Two keys at the same time are not 'increasing' either: the message keeps its index."""
    msg = error_of(tmp_path, keys_toml([0.0, 10.0, 10.0, 20.0]))
    where = tmp_path / "x.toml"
    assert msg == f'{where}: object "ship", key 2: time 10.0 is not after key 1 (10.0)'


def test_every_spelling_make_curve_accepts_is_accepted_in_files(tmp_path: Path) -> None:
    for spelling, family in (("catmullrom", "catmull-rom"), ("Catmull-Rom", "catmull-rom"),
                             ("B-spline", "bspline"), ("polyline", "linear")):
        body = keys_toml([0.0, 1.0, 2.0, 3.0], f'spline = "{spelling}"\n')
        assert load_scene(write(tmp_path, "s.toml", body)).objects[0].family == family
        sc = load_scene(write(tmp_path, "s.toml", keys_toml([0.0, 1.0, 2.0, 3.0])))
        assert sc.with_options(spline=spelling).objects[0].family == family
    assert "did you mean 'bspline'" in error_of(tmp_path, keys_toml([0, 1, 2, 3],
                                                                    'spline = "bsplin"\n'))


def test_an_option_refusal_names_the_file_and_the_object(tmp_path: Path) -> None:
    """`--spline bspline` on three keys: the scene's own context, not a bare curve error."""
    path = write(tmp_path, "three_keys.toml", keys_toml([0.0, 1.0, 2.0]))
    sc = load_scene(path)
    with pytest.raises(SceneError) as info:
        sc.with_options(spline="bspline")
    assert str(info.value) == f'{path}: object "ship": bspline needs at least 4 keys, got 3'
    with pytest.raises(SceneError, match=r'^three\.toml: object "ship": rate must be > 0'):
        loads_scene(keys_toml([0.0, 1.0, 2.0]), "toml", "three.toml").with_options(rate=0.0)


def test_toml_syntax_error_gives_line_and_column(tmp_path: Path) -> None:
    msg = error_of(tmp_path, 'title = "x"\nfps = 30\n[camera\neye = [0, 0, 1]\n')
    assert "TOML syntax error" in msg and "line 3" in msg and "column" in msg


def test_json_syntax_error_gives_line_and_column(tmp_path: Path) -> None:
    msg = error_of(tmp_path, '{\n  "fps": 30,\n  "objects": [}\n', "x.json")
    assert msg.startswith(str(tmp_path / "x.json")) and "line 3, column" in msg


def test_unknown_fields_are_errors_with_did_you_mean(tmp_path: Path) -> None:
    assert "did you mean 'timing'" in error_of(tmp_path, keys_toml([0, 1], 'timeing = "keys"'))
    assert "did you mean 'duration'" in error_of(tmp_path, "durration = 3\n" + keys_toml([0, 1]))
    msg = error_of(tmp_path, keys_toml([0, 1]).replace("p = [1.0", "pos = [1.0"))
    assert 'object "ship", key 1' in msg and "'pos'" in msg


@pytest.mark.parametrize(
    ("extra", "keys_extra", "needle"),
    [
        ('spline = "bspline"', "", "bspline needs at least 4 keys, got 3"),
        ("", "q = [0.0, 0.0, 0.0, 0.0]", "quaternion q is zero"),
        ("", "q = [0.0, 0.0, 1.0, 1.0]", "not 1"),
        ('spline = "nurbs"\ndegree = 2', "weight = -1.0", "weight must be > 0"),
        ('spline = "nurbs"\ndegree = 2\nknots = [0, 0, 0, 1, 1]', "", "knots has 5 entries"),
        ('spline = "nurbs"\ndegree = 2\nknots = [0, 0, 0, 2, 1, 1]', "", "must not decrease"),
        ("", "t = nan", "finite"),
        ('ease = "wobble"', "", "wobble"),
        ('loop = "forever"', "", "loop 'forever' is not one of once, loop, ping-pong"),
        ('timing = "arclenght"', "", "did you mean 'arclength'"),
        ('orientation = "look-at"', "", "needs look_at"),
        ("", 'p = "here"', "position p must be a list of 3 numbers"),
        ("", "p = [1, 2]", "position p must have 3 numbers, got 2"),
        ("", "p = [1, true, 3]", "must be a number, not a boolean"),
    ],
)
def test_each_problem_gets_one_clear_message(
    tmp_path: Path, extra: str, keys_extra: str, needle: str
) -> None:
    text = keys_toml([0.0, 1.0, 2.0], extra)
    if keys_extra:
        # Apply the key-level change to key 1 (replacing its t/p line when it redefines it).
        field = keys_extra.split(" = ")[0]
        lines = text.split("\n")
        idx = [i for i, ln in enumerate(lines) if ln == "[[objects.keys]]"][1]
        block = [ln for ln in lines[idx + 1: idx + 3] if not ln.startswith(field + " =")]
        lines[idx + 1: idx + 3] = [*block, keys_extra]
        text = "\n".join(lines)
    msg = error_of(tmp_path, text)
    assert needle in msg
    assert msg.startswith(str(tmp_path / "x.toml") + ": ")
    assert "Traceback" not in msg


def test_missing_file_and_wrong_suffix(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="no such scene file"):
        load_scene(tmp_path / "nope.toml")
    with pytest.raises(SceneError, match=r"use \.toml or \.json"):
        load_scene(write(tmp_path, "x.yaml", "a: 1"))
    with pytest.raises(SceneError, match="not UTF-8"):
        p = tmp_path / "bin.toml"
        p.write_bytes(b"title = \xff\xfe")
        load_scene(p)


def test_scene_files_never_execute_code(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    payload = f"__import__('os').system('touch {marker}')"
    for text in (f'title = "x"\nfps = "{payload}"\n' + keys_toml([0, 1]),
                 f'title = "{payload}"\n' + keys_toml([0, 1]).replace('"ship"', f'"{payload}"')):
        try:
            load_scene(write(tmp_path, "x.toml", text))
        except SceneError:
            pass
    assert not marker.exists()


def test_json_nan_and_deep_nesting_are_scene_errors() -> None:
    with pytest.raises(SceneError, match="NaN is not a valid number"):
        loads_scene('{"fps": NaN, "objects": []}', "json")
    with pytest.raises(SceneError):
        loads_scene("[" * 100_000 + "]" * 100_000, "json")
    with pytest.raises(SceneError):
        loads_scene("a = " + "[" * 100_000 + "]" * 100_000, "toml")


def test_an_empty_key_list_is_refused_like_too_few_keys() -> None:
    """`keys = []` is a key object with no keys, not a channel object (the random profile
    found it slipping through to a ValueError)."""
    with pytest.raises(SceneError, match=r'^fuzz\.json: object "arc": nurbs of degree 2 needs '
                                         r"at least 3 keys, got 0$"):
        loads_scene('{"objects": [{"name": "arc", "spline": "nurbs", "degree": 2, '
                    '"keys": []}]}', "json", "fuzz.json")


# --------------------------------------------------------------------------- fuzzing


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, (*prefix, i))
    return out


bad_values = st.one_of(
    st.none(), st.booleans(), st.integers(-10**30, 10**30), st.just(10**400),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.just([]), st.just({}), st.lists(st.floats(-1e3, 1e3), max_size=6),
    st.just([[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]),
    st.just(list(range(200_000))),
    st.just([0.0, 0.0, 0.0, 0.0]), st.just([5, 4, 3, 2, 1, 0, -1]),
    st.sampled_from(["nurbs", "bspline", "hermite", "bezier", "linear", "keys-cubic",
                     "parametric", "arclength-keys", "ping-pong", "path", "look-at",
                     "fixed", "slerp", "back-in-out", "elastic-out", "zyx"]),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    scene = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        paths = _paths(scene)
        path = draw(st.sampled_from(paths))
        if not path:
            continue
        parent = scene
        for p in path[:-1]:
            parent = parent[p]
        action = draw(st.sampled_from(["replace", "delete", "add"]))
        if action == "delete" and isinstance(parent, dict):
            del parent[path[-1]]
        elif action == "delete" and isinstance(parent, list):
            parent.pop(path[-1])
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["colour", "tangent", "handles", "weight", "t",
                                         "look_at", "up", "rate", "alpha", "knots"]))] = (
                copy.deepcopy(draw(bad_values)))
        else:
            parent[path[-1]] = copy.deepcopy(draw(bad_values))
    return scene


@settings(max_examples=100, suppress_health_check=[HealthCheck.too_slow,
                                                   HealthCheck.data_too_large])
@given(mutated())
def test_fuzzed_scenes_raise_only_scene_error(scene: dict[str, Any]) -> None:
    text = json.dumps(scene, allow_nan=True)
    try:
        sc = loads_scene(text, "json", "fuzz.json")
    except SceneError as exc:
        assert str(exc).startswith("fuzz.json")
        return
    # What loads must also evaluate: finite poses, unit quaternions.
    r = sc.evaluate_many(np.linspace(-1.0, sc.duration + 1.0, 7))
    assert np.isfinite(r.positions).all() and np.isfinite(r.quaternions).all()
    assert np.abs(np.linalg.norm(r.quaternions, axis=2) - 1).max() < 1e-9


@given(st.text(max_size=300))
def test_random_toml_text_raises_only_scene_error(text: str) -> None:
    try:
        loads_scene(text, "toml")
    except SceneError:
        pass


def test_base_scene_of_the_fuzzer_is_valid() -> None:
    sc = loads_scene(json.dumps(BASE), "json")
    assert [o.name for o in sc.objects] == ["ship", "arc"]
    assert math.isclose(sc.duration, 4.0)
    assert isinstance(SceneError("x"), AnimError)


def test_closed_path_errors(tmp_path: Path) -> None:
    assert "needs period" in error_of(tmp_path, keys_toml([0, 1, 2], "closed = true"))
    assert "longer than" in error_of(tmp_path, keys_toml([0, 1, 2], "closed = true\nperiod = 1.5"))
    assert "closed paths are linear or catmull-rom" in error_of(
        tmp_path, keys_toml([0, 1, 2, 3], 'spline = "bspline"\nclosed = true\nperiod = 9'))
    assert "only applies to closed" in error_of(tmp_path, keys_toml([0, 1, 2], "period = 5"))
    assert "true or false" in error_of(tmp_path, keys_toml([0, 1, 2], 'closed = "yes"'))
    sc = loads_scene(keys_toml([0, 1, 2], "closed = true\nperiod = 4"))
    assert sc.duration == 4.0 and sc.objects[0].closed


def test_numbers_too_large_to_evaluate_are_refused(tmp_path: Path) -> None:
    # 1e200 is finite, but its cube (Hermite/Bezier coefficients) overflows to inf.
    f = tmp_path / "huge.toml"
    f.write_text('[[objects]]\nname = "ship"\nspline = "linear"\n'
                 '[[objects.keys]]\nt = 0.0\np = [0.0, 0.0, 0.0]\n'
                 '[[objects.keys]]\nt = 1.0\np = [1e200, 0.0, 0.0]\n')
    with pytest.raises(SceneError, match=r'object "ship", key 1: .*p\[0\].*within'):
        load_scene(f)
