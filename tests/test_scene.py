"""anim.scene: the example scenes load and sample, and batched evaluation equals per-object."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anim.errors import SceneError
from anim.scene import DEFAULT_SCENE, Camera, Scene, load_scene, loads_scene, scene_path
from anim.scene_schema import FAMILIES, TIMINGS
from anim.track import ObjectTrack

SCENES = sorted(Path(DEFAULT_SCENE).parent.glob("*.toml")) + sorted(
    Path(DEFAULT_SCENE).parent.glob("*.json"))


@functools.cache
def scene(name: str) -> Scene:
    return load_scene(scene_path(name))


def test_default_scene_is_the_lecture_example() -> None:
    assert DEFAULT_SCENE.name == "lecture.toml" and DEFAULT_SCENE.is_file()
    sc = scene("lecture.toml")
    assert sc.fps == 30 and sc.duration == 60.0 and sc.frame_count == 1801
    (ship,) = sc.objects
    assert ship.key_times.tolist() == [0, 10, 35, 50, 55, 60]
    assert ship.orientation == "keys" and ship.rotations is not None
    # A real 3-D path: the keys span all three axes and the path turns.
    k = ship.curve.keys
    assert np.all(np.ptp(k, axis=0) > 4.0)
    t = np.diff(k, axis=0)
    turn = np.degrees(np.arccos(np.sum(t[1:] * t[:-1], axis=1)
                                / np.linalg.norm(t[1:], axis=1) / np.linalg.norm(t[:-1], axis=1)))
    assert turn.max() > 45.0


def test_there_are_the_promised_example_scenes() -> None:
    names = {p.name for p in SCENES}
    assert {"lecture.toml", "bouncing_ball.toml", "nurbs_circle.toml", "catmull_rom_cusp.toml",
            "slerp_vs_squad.toml", "crowd.json"} <= names


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
def test_every_example_scene_loads_and_samples(path: Path) -> None:
    sc = scene(path.name)
    t = sc.frame_times()[:: max(1, sc.frame_count // 97)]
    r = sc.evaluate_many(t)
    o = len(sc.objects)
    assert r.positions.shape == (len(t), o, 3) and r.quaternions.shape == (len(t), o, 4)
    for a in (r.positions, r.quaternions, r.u, r.s, r.speed):
        assert np.isfinite(a).all()
    assert np.abs(np.linalg.norm(r.quaternions, axis=2) - 1).max() < 1e-12
    assert np.all(r.speed >= 0) and np.all(r.s >= -1e-12)
    lo, hi = sc.bounds()
    assert np.all(r.positions >= lo - 1e-9) and np.all(r.positions <= hi + 1e-9)
    assert sc.camera.fov > 0 and sc.title


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
def test_batched_scene_equals_each_object_alone(path: Path) -> None:
    sc = scene(path.name)
    t = np.linspace(-1.0, sc.duration + 1.0, 41)
    r = sc.evaluate_many(t)
    for o, obj in list(enumerate(sc.objects))[::7]:  # every 7th of the crowd keeps this fast
        a = obj.evaluate_many(t)
        assert np.abs(r.positions[:, o] - a.position).max() < 1e-10
        assert np.abs(r.s[:, o] - a.s).max() < 1e-10
        assert np.abs(r.speed[:, o] - a.speed).max() < 1e-9
        assert np.abs(np.abs(np.sum(r.quaternions[:, o] * a.quaternion, axis=1)) - 1).max() < 1e-12
        assert np.array_equal(r.key_index[:, o], a.key_index)


def test_crowd_batched_matches_the_per_curve_reference() -> None:
    sc = scene("crowd.json")
    assert len(sc.objects) == 100
    assert len({o.family for o in sc.objects}) == 6 and len({o.timing for o in sc.objects}) == 5
    t = np.linspace(0, sc.duration, 13)
    r = sc.evaluate_many(t)
    for o, obj in enumerate(sc.objects):
        length = obj.arclength.length
        assert np.abs(r.positions[:, o] - obj.curve.evaluate(r.u[:, o])).max() < 1e-12 * length
        assert np.abs(r.s[:, o] - obj.arclength.s(r.u[:, o])).max() < 1e-11 * length
    one = sc.evaluate(3.3)
    assert one.positions.shape == (100, 3) and one.key_index.dtype.kind == "i"
    assert one.names[0] == "walker 000"


def test_nurbs_circle_is_exact_and_the_unweighted_one_is_not() -> None:
    sc = scene("nurbs_circle.toml")
    r = sc.evaluate_many(sc.frame_times())
    radius = np.linalg.norm(r.positions[:, :, [0, 2]], axis=2)
    assert np.abs(radius[:, 0] - 4.0).max() < 1e-12
    assert np.abs(radius[:, 1] - 4.0).max() > 0.1
    circle = sc.objects[0]
    assert circle.length == pytest.approx(2 * np.pi * 4.0, rel=1e-10)
    # arclength timing: constant speed around the circle.
    assert r.speed[:-1, 0] == pytest.approx(2 * np.pi * 4.0 / 8.0, rel=1e-9)


def test_cusp_scene_uniform_runs_backwards_centripetal_does_not() -> None:
    sc = scene("catmull_rom_cusp.toml")
    for obj, backwards in zip(sc.objects, (True, False), strict=True):
        u = np.linspace(1.0, 2.0, 2001)
        d = obj.curve.derivative(u)
        chord = obj.curve.keys[2] - obj.curve.keys[1]
        assert bool(np.min(d @ chord) < 0) is backwards, obj.name


def test_slerp_and_squad_scene_differ_between_keys_and_agree_on_keys() -> None:
    sc = scene("slerp_vs_squad.toml")
    keys = sc.evaluate_many(sc.objects[0].key_times).quaternions
    assert np.abs(np.abs(np.sum(keys[:, 0] * keys[:, 1], axis=1)) - 1).max() < 1e-12
    mid = sc.evaluate_many(sc.objects[0].key_times[:-1] + 1.0).quaternions
    d = np.abs(np.sum(mid[:, 0] * mid[:, 1], axis=1))
    assert np.degrees(2 * np.arccos(np.clip(d, 0, 1))).max() > 5.0


def test_bouncing_ball_eased_ball_is_slow_at_the_top() -> None:
    sc = scene("bouncing_ball.toml")
    top = sc.evaluate(0.6 - 1e-3).speed
    floor = sc.evaluate(1.2 - 1e-3).speed
    assert top[1] < 0.05 * floor[1]  # eased: nearly still at the apex, fast at the floor
    assert top[0] == pytest.approx(floor[0], rel=1e-9)  # linear: same speed everywhere


def test_with_options_applies_to_every_object_and_rebuilds() -> None:
    sc = scene("catmull_rom_cusp.toml")
    b = sc.with_options(spline="bspline", timing="arclength")
    assert all(o.family == "bspline" and o.timing == "arclength" for o in b.objects)
    assert all(o.family == "catmull-rom" for o in sc.objects)
    r = b.evaluate(1.0)
    assert r.positions == pytest.approx(np.stack([o.evaluate(1.0).position for o in b.objects]))
    assert b.replace(fps=24.0).frame_count == round(b.duration * 24)


def test_scene_without_camera_or_duration_gets_sensible_defaults() -> None:
    sc = loads_scene("""
[[objects]]
keys = [{ t = 0.0, p = [0, 0, 0] }, { t = 4.0, p = [10, 0, 0] }]
""")
    assert sc.duration == 4.0 and sc.fps == 30.0 and sc.frame_count == 121  # 0..120, once
    assert isinstance(sc.camera, Camera)
    lo, hi = sc.bounds()
    centre = (lo + hi) / 2
    assert sc.camera.target == pytest.approx(centre)
    assert np.linalg.norm(sc.camera.eye - centre) > 10.0
    assert sc.objects[0].name == "object 0" and len(sc.objects[0].color) == 3


def test_json_and_toml_give_the_same_scene() -> None:
    toml = """
title = "t"
fps = 24
[[objects]]
name = "a"
spline = "hermite"
keys = [{ t = 0, p = [0, 0, 0], tangent = [1, 0, 0] }, { t = 2, p = [1, 1, 0] },
        { t = 3, p = [2, 0, 1] }]
"""
    json_text = """{"title": "t", "fps": 24, "objects": [{"name": "a", "spline": "hermite",
      "keys": [{"t": 0, "p": [0, 0, 0], "tangent": [1, 0, 0]}, {"t": 2, "p": [1, 1, 0]},
               {"t": 3, "p": [2, 0, 1]}]}]}"""
    a, b = loads_scene(toml), loads_scene(json_text, "json")
    t = np.linspace(0, 3, 9)
    assert a.evaluate_many(t).positions == pytest.approx(b.evaluate_many(t).positions)
    # The given tangent is used at key 0 (hermite), the others are finite differences.
    d = a.objects[0].curve.derivative(0.0)
    assert d == pytest.approx([1, 0, 0])


def test_scene_built_from_tracks_directly() -> None:
    tr = ObjectTrack.from_keys([0, 1, 2], [[0, 0, 0], [1, 0, 0], [1, 1, 0]], name="x")
    sc = Scene([tr], fps=10)
    assert sc.frame_count == 21 and sc.object("x") is tr  # frames 0..20: the last key is one
    assert sc.evaluate(0.5).positions.shape == (1, 3)


def test_scenes_readme_documents_every_field() -> None:
    from anim import scene_schema as schema

    text = (Path(DEFAULT_SCENE).parent / "README.md").read_text()
    for name in (*schema.SCENE_FIELDS, *schema.CAMERA_FIELDS, *schema.OBJECT_FIELDS,
                 *schema.CHANNEL_OBJECT_FIELDS,
                 *schema.KEY_FIELDS, *schema.TIMINGS, *schema.ORIENTATIONS, *schema.LOOPS,
                 *schema.FAMILIES):
        assert f"`{name}`" in text, name
    for p in SCENES:
        assert f"`{p.name}`" in text, p.name


@st.composite
def random_track(draw: st.DrawFn, i: int) -> ObjectTrack:
    n = draw(st.integers(4, 7))
    gaps = draw(st.lists(st.floats(0.2, 3.0), min_size=n - 1, max_size=n - 1))
    # the first key anywhere in [-2, 2] but the last one after t = 0 (a scene's duration is
    # the last key time and must be > 0)
    start = max(draw(st.floats(-2.0, 2.0)), 0.05 - float(np.sum(gaps)))
    times = np.concatenate([[start], start + np.cumsum(gaps)])
    pts = np.array(draw(st.lists(st.tuples(*[st.floats(-5, 5)] * 3), min_size=n, max_size=n)))
    rots = None
    orientation = draw(st.sampled_from(["keys", "path", "look-at", "fixed"]))
    if orientation == "keys":
        rots = np.array(draw(st.lists(st.tuples(*[st.floats(-1, 1)] * 4), min_size=n,
                                      max_size=n))) + np.array([0, 0, 0, 2.0])
    return ObjectTrack.from_keys(
        times, pts, rots, name=f"o{i}",
        spline=draw(st.sampled_from(FAMILIES)), timing=draw(st.sampled_from(TIMINGS)),
        ease=draw(st.sampled_from(["linear", "sine", "quad-in-out", "back-in-out"])),
        loop=draw(st.sampled_from(["once", "loop", "ping-pong"])),
        rate=draw(st.floats(0.5, 2.0)), orientation=orientation,
        rotation=draw(st.sampled_from(["slerp", "squad"])), look_at=(1.0, 2.0, 3.0))


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_batched_engine_equals_each_track_alone_for_random_scenes(data: st.DataObject) -> None:
    tracks = [data.draw(random_track(i)) for i in range(data.draw(st.integers(1, 5)))]
    sc = Scene(tracks)
    t = np.array(data.draw(st.lists(st.floats(-10, 30), min_size=1, max_size=6)))
    r = sc.evaluate_many(t)
    for o, tr in enumerate(tracks):  # the same code on the same tables: bit for bit
        a = tr.evaluate_many(t)
        assert np.array_equal(r.positions[:, o], a.position)
        assert np.array_equal(r.quaternions[:, o], a.quaternion)
        assert np.array_equal(r.u[:, o], a.u)
        assert np.array_equal(r.s[:, o], a.s)
        assert np.array_equal(r.speed[:, o], a.speed)
        assert np.array_equal(r.key_index[:, o], a.key_index)
        length = tr.arclength.length
        scale = max(1.0, float(np.abs(a.position).max()))
        assert np.abs(a.position - tr.curve.evaluate(a.u)).max() < 1e-12 * scale
        # s overshoots [0, L] under back/elastic easing; u (and the position) stay on the path
        on_path = np.clip(a.s, 0.0, length)
        assert np.abs(on_path - tr.arclength.s(a.u)).max() <= 1e-11 * max(length, 1e-300)


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_one_time_alone_equals_the_same_time_among_others_for_random_scenes(
        data: st.DataObject) -> None:
    """At one time the engine reads its per-object tables and groups as built (the samples
    are the objects); among other times it gathers them per sample: the same bits."""
    tracks = [data.draw(random_track(i)) for i in range(data.draw(st.integers(1, 5)))]
    sc = Scene(tracks)
    t = np.array(data.draw(st.lists(st.floats(-10, 30), min_size=2, max_size=6)))
    many = sc.evaluate_many(t)
    for i, ti in enumerate(t.tolist()):
        one = sc.evaluate(ti)
        for name in ("positions", "quaternions", "u", "s", "speed", "key_index", "scale"):
            assert np.array_equal(getattr(one, name), getattr(many, name)[i]), name


def test_too_large_for_memory_is_one_clear_line(monkeypatch: pytest.MonkeyPatch) -> None:
    """A MemoryError anywhere in loading or evaluating becomes one SceneError line."""
    from anim import engine as engine_mod
    from anim import track as track_mod

    sc = scene("lecture.toml")
    t = np.linspace(0.0, 60.0, 5)
    before = sc.evaluate_many(t).positions

    def boom(*_a: object, **_k: object) -> None:
        raise MemoryError

    monkeypatch.setattr(engine_mod.Engine, "evaluate", boom)
    with pytest.raises(SceneError, match=r"lecture\.toml: 5 times × 1 object do not fit in "
                                         r"memory; evaluate fewer times at once$"):
        sc.evaluate_many(t)
    monkeypatch.undo()
    monkeypatch.setattr(track_mod.ObjectTrack, "__init__", boom)
    with pytest.raises(SceneError, match=r"lecture\.toml: the scene does not fit in memory$"):
        load_scene(scene_path("lecture.toml"))
    monkeypatch.undo()
    assert np.array_equal(sc.evaluate_many(t).positions, before)


def test_long_evaluations_run_in_bounded_passes(monkeypatch: pytest.MonkeyPatch) -> None:
    """Splitting the times into passes changes nothing (the engine is per sample)."""
    import anim.scene as scene_mod

    sc = scene("crowd.json")
    t = np.linspace(-3.0, sc.duration + 3.0, 37)
    whole = sc.evaluate_many(t)
    monkeypatch.setattr(scene_mod, "SAMPLES_PER_PASS", 250)  # 2 times per pass
    parts = sc.evaluate_many(t)
    for name in ("positions", "quaternions", "u", "s", "speed", "key_index", "scale"):
        assert np.array_equal(getattr(whole, name), getattr(parts, name)), name

