"""Per-channel objects against glTF 2.0 Appendix C, computed independently from the spec text.

The oracle below is written from the formulas (clamp, STEP hold, LINEAR lerp, shortest-arc
slerp, CUBICSPLINE Hermite with tangents × t_d, normalised rotations), not from the engine.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from anim.errors import SceneError
from anim.scene import Scene, build_scene
from anim.scene_schema import parse_scene

RNG = np.random.default_rng(11)
TIMES = np.array([0.0, 0.8, 2.0, 2.5, 4.0])


def spec_value(times: np.ndarray, v: np.ndarray, mode: str, t: float,
               a: np.ndarray | None = None, b: np.ndarray | None = None,
               rotation: bool = False) -> np.ndarray:
    """glTF Appendix C for one time (written from the spec, independently of anim)."""
    if t <= times[0]:
        out = v[0]
    elif t >= times[-1]:
        out = v[-1]
    else:
        k = int(np.searchsorted(times, t, side="right") - 1)
        td = times[k + 1] - times[k]
        tau = (t - times[k]) / td
        if mode == "step":
            out = v[k]
        elif mode == "linear" and rotation:
            q0, q1 = v[k], v[k + 1]
            if np.dot(q0, q1) < 0:
                q1 = -q1
            ang = np.arccos(min(1.0, abs(float(np.dot(q0, q1)))))
            if ang < 1e-12:
                out = (1 - tau) * q0 + tau * q1
            else:
                out = (np.sin((1 - tau) * ang) * q0 + np.sin(tau * ang) * q1) / np.sin(ang)
        elif mode == "linear":
            out = (1 - tau) * v[k] + tau * v[k + 1]
        else:  # cubicspline
            assert a is not None and b is not None
            t2, t3 = tau * tau, tau * tau * tau
            out = ((2 * t3 - 3 * t2 + 1) * v[k] + td * (t3 - 2 * t2 + tau) * b[k]
                   + (-2 * t3 + 3 * t2) * v[k + 1] + td * (t3 - t2) * a[k + 1])
    out = np.asarray(out, dtype=np.float64)
    return out / np.linalg.norm(out) if rotation else out


def probe_times(times: np.ndarray) -> np.ndarray:
    mids = (times[:-1] + times[1:]) / 2
    return np.concatenate([[times[0] - 1.0], times, mids, times[:-1] + 0.1 * np.diff(times),
                           [times[-1] + 2.0]])


def unit_quats(n: int, seed: int) -> np.ndarray:
    q = Rotation.random(n, random_state=seed).as_quat()
    q[1::2] *= -1.0  # signs flip between neighbours: shortest arc must still be taken
    return q


def scene_of(*objects: dict[str, Any], duration: float | None = None) -> Scene:
    data: dict[str, Any] = {"objects": list(objects)}
    if duration is not None:
        data["duration"] = duration
    return build_scene(parse_scene(data, "chan.toml"), "chan.toml")


def channel(values: np.ndarray, mode: str, times: np.ndarray = TIMES,
            tangents: bool = False) -> dict[str, Any]:
    ch: dict[str, Any] = {"times": times.tolist(), "values": values.tolist(),
                          "interpolation": mode.upper()}
    if tangents:
        ch["in_tangents"] = RNG.normal(size=values.shape).tolist()
        ch["out_tangents"] = RNG.normal(size=values.shape).tolist()
    return ch


@pytest.mark.parametrize("mode", ["step", "linear", "cubicspline"])
@pytest.mark.parametrize("kind", ["translation", "scale"])
def test_vector_channels_follow_appendix_c(kind: str, mode: str) -> None:
    v = RNG.normal(size=(TIMES.size, 3)) + (2.0 if kind == "scale" else 0.0)
    ch = channel(v, mode, tangents=mode == "cubicspline")
    sc = scene_of({"name": "box", kind: ch})
    t = probe_times(TIMES)
    p = sc.evaluate_many(t)
    got = p.positions[:, 0] if kind == "translation" else p.scale[:, 0]  # type: ignore[index]
    a = np.array(ch.get("in_tangents", v))
    b = np.array(ch.get("out_tangents", v))
    want = np.array([spec_value(TIMES, v, mode, x, a, b) for x in t])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    if kind == "scale":
        assert np.all(p.positions == 0.0)
    else:
        assert np.all(p.scale == 1.0)


@pytest.mark.parametrize("mode", ["step", "linear", "cubicspline"])
def test_rotation_channels_follow_appendix_c(mode: str) -> None:
    q = unit_quats(TIMES.size, 4)
    ch = channel(q, mode, tangents=mode == "cubicspline")
    sc = scene_of({"name": "spin", "rotation": ch})
    t = probe_times(TIMES)
    got = sc.evaluate_many(t).quaternions[:, 0]
    a = np.array(ch.get("in_tangents", q))
    b = np.array(ch.get("out_tangents", q))
    want = np.array([spec_value(TIMES, q, mode, x, a, b, rotation=True) for x in t])
    dots = np.abs(np.sum(got * want, axis=1))  # q and −q are the same rotation
    assert np.abs(dots - 1.0).max() < 1e-12
    if mode == "linear":  # and scipy's Slerp (shortest arc) agrees inside the range
        inside = (t >= TIMES[0]) & (t <= TIMES[-1])
        aligned = q.copy()
        for k in range(1, len(q)):
            if np.dot(aligned[k - 1], aligned[k]) < 0:
                aligned[k] *= -1
        ref = Slerp(TIMES, Rotation.from_quat(aligned))(t[inside]).as_quat()
        assert np.abs(np.abs(np.sum(got[inside] * ref, axis=1)) - 1).max() < 1e-12


def test_squad_rotation_channel_hits_keys_and_stays_unit() -> None:
    q = unit_quats(TIMES.size, 6)
    sc = scene_of({"name": "s", "rotation": channel(q, "squad")})
    at_keys = sc.evaluate_many(TIMES).quaternions[:, 0]
    assert np.abs(np.abs(np.sum(at_keys * q, axis=1)) - 1).max() < 1e-12
    dense = sc.evaluate_many(np.linspace(-1, 5, 301)).quaternions[:, 0]
    assert np.abs(np.linalg.norm(dense, axis=1) - 1).max() < 1e-12


def test_channels_keep_their_own_times_and_one_key_is_a_constant() -> None:
    """BoxAnimated-like: rotation keys at 1.25-2.5 s, translation keys at 0-3.7 s."""
    tr_t = np.array([0.0, 1.2, 3.7])
    rot_t = np.array([1.25, 2.5])
    tv = np.array([[0, 0, 0], [0, 2, 0], [1, 2, 0.0]])
    rq = unit_quats(2, 9)
    sc = scene_of({"name": "box", "translation": channel(tv, "linear", tr_t),
                   "rotation": channel(rq, "linear", rot_t),
                   "scale": {"times": [0.5], "values": [[2.0, 3.0, 4.0]]}})
    assert sc.duration == 3.7 and sc.objects[0].span == (0.0, 3.7)
    t = probe_times(tr_t)
    p = sc.evaluate_many(t)
    np.testing.assert_allclose(p.positions[:, 0],
                               [spec_value(tr_t, tv, "linear", x) for x in t], atol=1e-12)
    want = np.array([spec_value(rot_t, rq, "linear", x, rotation=True) for x in t])
    assert np.abs(np.abs(np.sum(p.quaternions[:, 0] * want, axis=1)) - 1).max() < 1e-12
    assert np.all(p.scale[:, 0] == [2.0, 3.0, 4.0])  # type: ignore[index]


def test_a_spline_family_translation_is_the_keys_form() -> None:
    pts = RNG.normal(size=(TIMES.size, 3))
    keys = [{"t": float(t), "p": p.tolist()} for t, p in zip(TIMES, pts, strict=True)]
    a = scene_of({"name": "k", "spline": "catmull-rom", "keys": keys, "orientation": "fixed"})
    b = scene_of({"name": "k", "translation": channel(pts, "catmull-rom")})
    t = np.linspace(-1, 5, 61)
    assert np.array_equal(a.evaluate_many(t).positions, b.evaluate_many(t).positions)
    assert b.with_options(spline="bspline").objects[0].family == "bspline"


def test_parents_compose_world_transforms_with_animated_parents() -> None:
    root_q = unit_quats(TIMES.size, 1)
    root = {"name": "root", "translation": channel(RNG.normal(size=(5, 3)), "linear"),
            "rotation": channel(root_q, "linear"),
            "scale": channel(1.0 + RNG.uniform(size=(5, 3)), "linear")}
    child = {"name": "child", "parent": "root",
             "translation": channel(RNG.normal(size=(5, 3)), "cubicspline", tangents=True),
             "rotation": channel(unit_quats(5, 2), "step")}
    leaf = {"name": "leaf", "parent": "child",
            "translation": {"times": [0.0], "values": [[0.0, 1.0, 0.0]]}}
    sc = scene_of(leaf, child, root)  # children before parents in the file: order is free
    loose = scene_of({k: v for k, v in leaf.items() if k != "parent"},
                     {k: v for k, v in child.items() if k != "parent"}, root)
    t = probe_times(TIMES)
    world = sc.evaluate_many(t)
    local = loose.evaluate_many(t)
    assert world.matrices is not None and local.matrices is None

    def trs(i: int, j: int) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3] = Rotation.from_quat(local.quaternions[i, j]).as_matrix() * local.scale[i, j]
        m[:3, 3] = local.positions[i, j]
        return m

    for i in range(t.size):
        w_root = trs(i, 2)
        w_child = w_root @ trs(i, 1)
        w_leaf = w_child @ trs(i, 0)
        for o, w in ((2, w_root), (1, w_child), (0, w_leaf)):
            np.testing.assert_allclose(world.matrices[i, o], w, atol=1e-12)
            np.testing.assert_allclose(world.positions[i, o], w[:3, 3], atol=1e-12)
    # the world path of an object under an animated parent is its traced world position
    path = sc.path_points("leaf", 64)
    tt = np.linspace(0.0, 4.0, 64)
    np.testing.assert_allclose(path, sc.evaluate_many(tt).positions[:, 0], atol=1e-12)
    np.testing.assert_allclose(sc.path_points("root"), sc.objects[2].polyline())
    lo, hi = sc.bounds()
    assert np.all(path >= lo - 1e-9) and np.all(path <= hi + 1e-9)


def test_channel_data_may_be_numpy_arrays() -> None:
    v = RNG.normal(size=(TIMES.size, 3))
    a = scene_of({"name": "n", "translation": {"times": TIMES, "values": v}})
    b = scene_of({"name": "n", "translation": {"times": TIMES.tolist(), "values": v.tolist()}})
    t = np.linspace(-1, 5, 31)
    assert np.array_equal(a.evaluate_many(t).positions, b.evaluate_many(t).positions)


@pytest.mark.parametrize(
    ("obj", "needle"),
    [
        ({"translation": {"times": [0, 1, 1], "values": [[0, 0, 0]] * 3}},
         'object "x", key 2: translation time 1.0 is not after key 1 (1.0)'),
        ({"rotation": {"times": [0, 1], "values": [[0, 0, 0, 1], [0, 0, 0, 2]]}},
         'object "x", key 1: rotation value [0.0, 0.0, 0.0, 2.0] has length 2'),
        ({"translation": {"times": [0, 1], "values": [[0, 0, 0]] * 2,
                          "interpolation": "CUBICSPLINE"}}, "needs in_tangents"),
        ({"translation": {"times": [0, 1], "values": [[0, 0, 0]] * 2,
                          "out_tangents": [[0, 0, 0]] * 2}}, "only apply to interpolation"),
        ({"translation": {"times": [0, 1], "values": [[0, 0]] * 2}}, "shape (N, 3)"),
        ({"translation": {"times": [0, 1], "values": [[0, 0, 0]]}}, "2 times but 1 values"),
        ({"scale": {"times": [0, 1], "values": [[1, 1, 1]] * 2, "interpolation": "squad"}},
         "scale.interpolation 'squad' is not one of"),
        ({"translation": {"times": [0, 1], "value": [[0, 0, 0]] * 2}},
         "unknown translation field 'value'; did you mean 'values'?"),
        ({"translation": {"times": [0, 1], "values": [[0, 0, 0]] * 2},
          "keys": [{"t": 0, "p": [0, 0, 0]}]}, "either keys or channels"),
        ({"translation": {"times": [0, 1], "values": [[0, 0, 0]] * 2}, "parent": "nobody"},
         "parent 'nobody' is not an object"),
        ({"translation": {"times": [0, 1], "values": [[0, 0, 0]] * 2}, "parent": "x"},
         "parent chain loops"),
        ({"translation": {"times": [0, 1], "values": [[0, 0, float("nan")]] * 2}},
         "must be finite"),
    ],
)
def test_bad_channels_get_one_clear_message(obj: dict[str, Any], needle: str) -> None:
    with pytest.raises(SceneError) as info:
        scene_of({"name": "x", **obj})
    msg = str(info.value)
    assert needle in msg and msg.startswith("chan.toml: ") and "\n" not in msg


@st.composite
def channel_object(draw: st.DrawFn, i: int) -> dict[str, Any]:
    out: dict[str, Any] = {"name": f"c{i}", "loop": draw(st.sampled_from(["once", "loop"]))}
    for kind, width, modes in (("translation", 3, ["step", "linear", "cubicspline",
                                                   "catmull-rom"]),
                               ("rotation", 4, ["step", "linear", "squad", "cubicspline"]),
                               ("scale", 3, ["step", "linear", "cubicspline"])):
        if draw(st.booleans()) or (kind == "translation" and len(out) == 2):
            n = draw(st.integers(2, 5))
            gaps = draw(st.lists(st.floats(0.1, 2.0), min_size=n - 1, max_size=n - 1))
            times = np.cumsum([0.0, *gaps])
            vals = np.array(draw(st.lists(st.tuples(*[st.floats(-3, 3)] * width), min_size=n,
                                          max_size=n)))
            if kind == "rotation":
                vals = vals + np.array([0, 0, 0, 4.0])
                vals /= np.linalg.norm(vals, axis=1, keepdims=True)
            out[kind] = channel(vals, draw(st.sampled_from(modes)), times, tangents=True)
            if out[kind]["interpolation"] != "CUBICSPLINE":
                out[kind].pop("in_tangents")
                out[kind].pop("out_tangents")
    return out


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_batched_channel_objects_equal_each_alone(data: st.DataObject) -> None:
    objs = [data.draw(channel_object(i)) for i in range(data.draw(st.integers(1, 4)))]
    sc = scene_of(*objs, duration=5.0)
    t = np.array(data.draw(st.lists(st.floats(-2, 8), min_size=1, max_size=5)))
    r = sc.evaluate_many(t)
    for o, obj in enumerate(objs):
        a = scene_of(obj, duration=5.0).evaluate_many(t)
        assert np.array_equal(r.positions[:, o], a.positions[:, 0])
        assert np.array_equal(r.quaternions[:, o], a.quaternions[:, 0])
        assert np.array_equal(r.scale[:, o], a.scale[:, 0])  # type: ignore[index]
