"""anim.track: keys → curve → timing → poses, checked against independent oracles."""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

from anim.easing import ease
from anim.errors import AnimError, TrackError
from anim.track import ObjectTrack, auto_handles, default_tangents

TIMES = np.array([0.0, 10.0, 35.0, 50.0, 55.0, 60.0])
KEYS = np.array([[-12, 0, 0], [-6, 3, -6], [2, 5, -3], [8, 2, 2], [4, 1, 7], [-4, 0, 5]], float)
INTERPOLATING = [("linear", {}), ("hermite", {}), ("catmull-rom", {"alpha": 0.0}),
                 ("catmull-rom", {"alpha": 0.5}), ("catmull-rom", {"alpha": 1.0}),
                 ("bezier", {})]


def lecture(**opts: object) -> ObjectTrack:
    return ObjectTrack.from_keys(TIMES, KEYS, name="ship", **opts)


@functools.cache
def looping(mode: str) -> ObjectTrack:
    """Tracks are immutable, so the property tests can share one per loop mode."""
    return lecture(loop=mode)


def arc(track: ObjectTrack, a: float, b: float) -> float:
    """Independent arc length between parameters a < b (adaptive quadrature, per segment)."""
    c = track.curve
    br = [x for x in c.breakpoints() if a < x < b]
    return quad(lambda u: float(np.linalg.norm(c.derivative(u))), a, b, points=br or None,
                epsabs=1e-13, epsrel=1e-13, limit=200)[0]


@pytest.mark.parametrize(("spline", "opts"), INTERPOLATING)
@pytest.mark.parametrize("timing", ["keys", "keys-cubic", "arclength-keys"])
def test_interpolating_families_hit_every_key_at_its_time(
    spline: str, opts: dict[str, float], timing: str
) -> None:
    tr = lecture(spline=spline, timing=timing, **opts)
    p = tr.evaluate_many(TIMES)
    assert np.abs(p.position - KEYS).max() < 1e-9
    assert p.u == pytest.approx(np.arange(6), abs=1e-9)
    assert p.key_index.tolist() == [0, 1, 2, 3, 4, 4]


@pytest.mark.parametrize("spline", ["bspline", "nurbs"])
def test_approximating_families_pass_each_key_time_at_its_key_parameter(spline: str) -> None:
    tr = lecture(spline=spline, timing="keys")
    p = tr.evaluate_many(TIMES)
    assert p.u == pytest.approx(tr.key_u, abs=1e-12)
    assert np.abs(p.position - tr.curve.evaluate(tr.key_u)).max() < 1e-12


def test_keys_timing_is_linear_in_time_between_keys() -> None:
    tr = lecture(timing="keys")
    t = np.linspace(10.0, 35.0, 11)
    assert tr.evaluate_many(t).u == pytest.approx(1.0 + (t - 10.0) / 25.0, abs=1e-12)


def test_per_key_easing_eases_each_interval() -> None:
    tr = ObjectTrack.from_keys([0.0, 1.0, 3.0], [[0, 0, 0], [0, 4, 0], [0, 0, 0]],
                               spline="linear", ease="linear", orientation="fixed")
    from anim.scene_schema import EaseSpec, KeySpec

    keys = list(tr.spec.keys)
    keys[0] = KeySpec(keys[0].t, keys[0].p, ease=EaseSpec("quad-out"))
    keys[1] = KeySpec(keys[1].t, keys[1].p, ease=EaseSpec("quad-in"))
    import dataclasses

    ball = ObjectTrack(dataclasses.replace(tr.spec, keys=tuple(keys)))
    t = np.array([0.25, 0.5, 1.5, 2.5])
    u = ball.evaluate_many(t).u
    want = [ease("quad-out", 0.25), ease("quad-out", 0.5), 1 + ease("quad-in", 0.25),
            1 + ease("quad-in", 0.75)]
    assert u == pytest.approx(want, abs=1e-12)
    # Slow at the top (key 1), fast at the floor: the bouncing-ball profile.
    sp = ball.evaluate_many([0.01, 0.99, 1.02, 2.98]).speed
    assert sp[0] > 5 * sp[1] and sp[3] > 5 * sp[2]


@pytest.mark.parametrize("spline", ["catmull-rom", "bspline", "nurbs", "bezier", "linear"])
def test_arclength_timing_moves_at_constant_speed(spline: str) -> None:
    tr = lecture(spline=spline, timing="arclength", ease="linear")
    frames = np.arange(0, 61) * 1.0  # one frame per second
    u = tr.evaluate_many(frames).u
    d = np.array([arc(tr, a, b) for a, b in itertools.pairwise(u)])
    assert np.abs(d / d.mean() - 1).max() < 1e-9
    assert d.sum() == pytest.approx(arc(tr, *tr.curve.domain), rel=1e-12)
    assert tr.evaluate_many(frames).speed[:-1] == pytest.approx(tr.length / 60.0, rel=1e-9)


def test_arclength_with_easing_follows_the_easing_in_distance() -> None:
    tr = lecture(timing="arclength", ease="sine")
    t = np.linspace(0, 60, 13)
    p = tr.evaluate_many(t)
    assert p.s == pytest.approx(tr.length * ease("sine", t / 60.0), abs=1e-9)
    # s reported is the true arc length to u.
    for ui, si in zip(p.u[1:-1:3], p.s[1:-1:3], strict=True):
        assert si == pytest.approx(arc(tr, 0.0, ui), rel=1e-10)


def test_arclength_keys_reaches_each_key_with_constant_speed_between() -> None:
    tr = lecture(timing="arclength-keys")
    p = tr.evaluate_many(TIMES)
    assert np.abs(p.position - KEYS).max() < 1e-9
    t = np.linspace(10.0, 35.0, 6)
    s = tr.evaluate_many(t).s
    assert np.diff(s) == pytest.approx(np.full(5, np.diff(s).mean()), rel=1e-9)


@given(st.lists(st.floats(0.05, 5.0), min_size=2, max_size=8), st.data())
def test_keys_cubic_never_runs_backwards(gaps: list[float], data: st.DataObject) -> None:
    n = len(gaps) + 1
    times = np.concatenate([[0.0], np.cumsum(gaps)])
    pts = np.array(data.draw(st.lists(st.tuples(*[st.floats(-10, 10)] * 3), min_size=n,
                                      max_size=n)))
    tr = ObjectTrack.from_keys(times, pts, spline="catmull-rom", timing="keys-cubic",
                               orientation="fixed")
    t = np.linspace(times[0], times[-1], 400)
    p = tr.evaluate_many(t)
    assert np.all(np.diff(p.u) >= -1e-12)
    assert np.all(np.diff(p.s) >= -1e-9)
    assert tr.evaluate_many(times).u == pytest.approx(np.arange(n), abs=1e-9)


def test_parametric_timing_is_u_proportional_to_t() -> None:
    tr = lecture(timing="parametric")
    t = np.linspace(0, 60, 7)
    assert tr.evaluate_many(t).u == pytest.approx(5.0 * t / 60.0, abs=1e-12)


@given(t=st.floats(-500, 500), k=st.integers(-50, 50))
def test_loop_wraps_across_many_periods(t: float, k: int) -> None:
    tr = looping("loop")
    a, b = tr.evaluate(t), tr.evaluate(t + 60.0 * k)
    if abs(t % 60.0) < 1e-6 or abs((t % 60.0) - 60.0) < 1e-6:
        return  # at the seam either end is right
    assert np.abs(a.position - b.position).max() < 1e-7


@given(x=st.floats(0.0, 60.0), k=st.integers(-20, 20))
def test_ping_pong_mirrors_and_wraps(x: float, k: int) -> None:
    tr = looping("ping-pong")
    fwd = tr.evaluate(x + 120.0 * k)
    back = tr.evaluate(120.0 - x + 120.0 * k)
    assert np.abs(fwd.position - back.position).max() < 1e-7
    assert fwd.speed == pytest.approx(back.speed, rel=1e-6, abs=1e-9)


def test_large_time_steps_and_once_holds() -> None:
    once = lecture(loop="once")
    assert once.evaluate(-100.0).position == pytest.approx(KEYS[0])
    assert once.evaluate(1e6).position == pytest.approx(KEYS[-1])
    assert once.evaluate(1e6).speed == 0.0
    loop = lecture(loop="loop")
    t = np.arange(0.0, 1e5, 7919.0)  # huge jumps between samples
    assert np.abs(loop.evaluate_many(t).position
                  - loop.evaluate_many(np.mod(t, 60.0)).position).max() < 1e-6


def test_rate_is_a_playback_speed() -> None:
    slow, fast = lecture(), lecture(rate=2.0)
    assert fast.evaluate(5.0).position == pytest.approx(slow.evaluate(10.0).position)
    assert fast.evaluate(5.0).speed == pytest.approx(2 * slow.evaluate(10.0).speed)


def test_speed_is_the_time_derivative_of_distance() -> None:
    for timing in ("keys", "keys-cubic", "arclength", "parametric"):
        tr = lecture(timing=timing, ease="sine")
        t = np.array([3.0, 17.0, 42.0, 52.5])
        h = 1e-5
        ds = (tr.evaluate_many(t + h).s - tr.evaluate_many(t - h).s) / (2 * h)
        assert tr.evaluate_many(t).speed == pytest.approx(ds, rel=1e-5), timing


def test_engine_is_the_curve_and_its_arclength_table() -> None:
    """One path: positions are Curve.evaluate(u), s is ArcLength.s(u), u is ArcLength.u(s)."""
    for spline in ("catmull-rom", "bspline", "nurbs", "hermite", "bezier", "linear"):
        for timing in ("keys", "arclength"):
            tr = lecture(spline=spline, timing=timing)
            t = np.linspace(-5, 65, 71)
            a = tr.evaluate_many(t)
            length = tr.arclength.length
            assert np.abs(a.position - tr.curve.evaluate(a.u)).max() < 1e-12 * length
            assert np.abs(a.s - tr.arclength.s(a.u)).max() < 1e-11 * length
            if timing == "arclength":
                width = tr.curve.domain[1] - tr.curve.domain[0]
                assert np.abs(a.u - tr.arclength.u(a.s)).max() < 1e-10 * width
                moving = (t > 0) & (t < 60)
                assert a.speed[moving] == pytest.approx(length / 60.0, rel=1e-12)


def test_s_agrees_with_anim_arclength() -> None:
    tr = lecture(spline="nurbs")
    p = tr.evaluate_many(np.linspace(0, 60, 31))
    assert p.s == pytest.approx(tr.arclength.s(p.u), abs=1e-8)


def test_with_options_rebuilds_and_leaves_the_original_alone() -> None:
    tr = lecture()
    b = tr.with_options(spline="bspline", timing="arclength", ease="sine", loop="loop")
    assert (b.family, b.timing, b.ease, b.loop) == ("bspline", "arclength", "sine", "loop")
    assert b.curve is not tr.curve and b.curve.family == "bspline"
    assert tr.curve.family == "catmull-rom" and tr.timing == "keys"
    assert b.length == pytest.approx(b.arclength.length)
    assert b.length != pytest.approx(tr.length)
    c = tr.with_options(alpha="centripetal")
    assert "centripetal" in c.curve.describe()
    with pytest.raises(TrackError, match="did you mean 'nurbs'"):
        tr.with_options(spline="nurb")
    with pytest.raises(TrackError, match="unknown track option"):
        tr.with_options(colour=(1, 0, 0))
    with pytest.raises(AnimError):
        tr.with_options(ease="wobbly")


def test_drawing_helpers() -> None:
    tr = lecture()
    line = tr.polyline(16)
    assert line.shape == (5 * 16 + 1, 3)
    assert np.abs(line[::16] - KEYS).max() < 1e-12
    pos, tan = tr.ticks("arclength", count=11)
    u = tr.tick_parameters("arclength", count=11)
    gaps = [arc(tr, a, b) for a, b in itertools.pairwise(u)]
    assert gaps == pytest.approx([arc(tr, *tr.curve.domain) / 10] * 10, rel=1e-10)
    assert tr.length == pytest.approx(tr.arclength.length, rel=1e-9)
    assert pos == pytest.approx(tr.curve.evaluate(u))
    assert pos.shape == (11, 3) and np.linalg.norm(tan, axis=1) == pytest.approx(1.0)
    d = tr.curve.derivative(u)
    assert tan == pytest.approx(d / np.linalg.norm(d, axis=1, keepdims=True))
    with pytest.raises(TrackError, match="at most"):
        tr.ticks(ds=1e-9)
    with pytest.raises(TrackError, match="must be a number"):
        tr.ticks(ds="small")  # type: ignore[arg-type]
    upos, _ = tr.ticks("parameter", count=6)
    assert np.abs(upos - KEYS).max() < 1e-12
    ds_pos, _ = tr.ticks("arclength", ds=5.0)
    assert len(ds_pos) == int(tr.length // 5.0) + 1
    ds_u = tr.tick_parameters("arclength", ds=5.0)  # every tick 5 further along the path
    assert [arc(tr, a, b) for a, b in itertools.pairwise(ds_u)] == pytest.approx(
        [5.0] * (len(ds_u) - 1), rel=1e-10)
    assert ds_pos == pytest.approx(tr.curve.evaluate(ds_u))
    for n in (2, 7, 40):  # a count of ticks is equal spacing in s too, ends included
        un = tr.tick_parameters("arclength", count=n)
        gaps_n = [arc(tr, a, b) for a, b in itertools.pairwise(un)]
        assert gaps_n == pytest.approx([tr.length / (n - 1)] * (n - 1), rel=1e-10)
    sp = tr.spacing(30.0)
    assert sp.shape == (1801, 3)  # frames 0..1800 inclusive: first key to last key
    assert np.abs(sp[[0, 300, 1050, 1500, 1650, 1800]] - KEYS).max() < 1e-9
    t, s = tr.distance_graph(64)
    assert t[0] == 0.0 and t[-1] == 60.0 and np.all(np.diff(s) >= 0)
    with pytest.raises(TrackError):
        tr.ticks("random")


def test_hermite_tangents_and_bezier_handles_from_keys() -> None:
    p = KEYS
    r = default_tangents(p)
    assert r[0] == pytest.approx(p[1] - p[0]) and r[2] == pytest.approx((p[3] - p[1]) / 2)
    h = auto_handles(p)
    assert h[1, 0] == pytest.approx(p[1] + (p[2] - p[0]) / 6)
    assert h[1, 1] == pytest.approx(p[2] - (p[3] - p[1]) / 6)


def test_bad_track_input_raises_track_error() -> None:
    # the same check and message as a scene file (one validator: scene_schema.check_object)
    with pytest.raises(TrackError, match=r'^object "object", key 1: time 0\.0 is not after'):
        ObjectTrack.from_keys([0, 0], [[0, 0, 0], [1, 1, 1]])
    with pytest.raises(TrackError, match="key 2: time nan is not after"):
        ObjectTrack.from_keys([0, 1, np.nan], [[0, 0, 0], [1, 1, 1], [2, 2, 2]])
    with pytest.raises(TrackError, match=r"\(N, 3\)"):
        ObjectTrack.from_keys([0, 1], [[0, 0], [1, 1]])
    with pytest.raises(TrackError, match="zero"):
        ObjectTrack.from_keys([0, 1], [[0, 0, 0], [1, 1, 1]], [[0, 0, 0, 0], [0, 0, 0, 1]])
    tr = lecture()
    with pytest.raises(TrackError, match="finite"):
        tr.evaluate(float("nan"))
    with pytest.raises(TrackError, match="rate"):
        tr.with_options(rate=0.0)


def test_a_curve_changed_in_place_is_refused_not_served_stale() -> None:
    """Tracks are immutable (an edit builds a new track); changing the curve under a track
    or scene makes every evaluation refuse, never answer from the old tables."""
    from anim.scene import Scene

    tr = lecture(timing="arclength")
    sc = Scene([tr])
    sc.evaluate(20.0)
    tr.curve.update(keys=KEYS + np.array([0.0, 10.0, 0.0]))
    for call in (lambda: tr.evaluate(1.0), lambda: sc.evaluate(1.0), lambda: tr.length,
                 lambda: tr.spacing(30.0), lambda: tr.tick_parameters()):
        with pytest.raises(TrackError, match="changed in place"):
            call()
    fresh = tr.with_options(spline="catmull-rom")  # built from the spec: the file's keys
    assert np.abs(fresh.evaluate_many([0.0, 60.0]).position - KEYS[[0, -1]]).max() < 1e-9


junk = st.one_of(st.none(), st.booleans(), st.integers(-5, 12), st.floats(allow_nan=True),
                 st.text(max_size=8), st.lists(st.floats(-2, 2), max_size=5),
                 st.sampled_from(["nurbs", "bspline", "keys-cubic", "ping-pong", "look-at",
                                  "squad", "centripetal", "sine", "#ff0000"]))
OPTION_NAMES = ["spline", "alpha", "degree", "knots", "timing", "ease", "orientation",
                "rotation", "euler_order", "up", "look_at", "loop", "rate", "color"]


@given(st.dictionaries(st.sampled_from(OPTION_NAMES), junk, min_size=1, max_size=3))
def test_with_options_rejects_junk_with_anim_errors_only(changes: dict[str, object]) -> None:
    base = looping("once")
    try:
        tr = base.with_options(**changes)
    except AnimError:
        return
    p = tr.evaluate_many([0.0, 17.0, 60.0])
    assert np.isfinite(p.position).all() and np.isfinite(p.quaternion).all()


def test_from_keys_rejects_non_numbers() -> None:
    with pytest.raises(TrackError, match="arrays of numbers"):
        ObjectTrack.from_keys(["a", "b"], [[0, 0, 0], [1, 1, 1]])
    with pytest.raises(TrackError, match="unknown track option"):
        ObjectTrack.from_keys([0, 1], [[0, 0, 0], [1, 1, 1]], splin="linear")
    with pytest.raises(TrackError, match="rate must be a number"):
        ObjectTrack.from_keys([0, 1], [[0, 0, 0], [1, 1, 1]], rate="fast")


def test_closed_paths_wrap_smoothly_back_to_the_first_key() -> None:
    pts = np.array([[4, 0, 0], [0, 1, 4], [-4, 0, 0], [0, -1, -4]], float)
    tr = ObjectTrack.from_keys([0.0, 2.0, 4.0, 6.0], pts, spline="catmull-rom", closed=True,
                               period=8.0, loop="loop", timing="keys-cubic")
    assert tr.curve.segment_count == 4 and tr.timing_times[-1] == 8.0
    p = tr.evaluate_many([0.0, 2.0, 4.0, 6.0, 8.0 - 1e-12, 8.0])
    assert np.abs(p.position[:4] - pts).max() < 1e-9
    assert np.abs(p.position[4] - pts[0]).max() < 1e-9
    assert p.key_index[3] == 3  # the closing interval: last key -> first key
    # C1 through the seam in loop mode: velocity just before = just after t = 8.
    h = 1e-6
    v_before = (tr.evaluate(8.0 - h).position - tr.evaluate(8.0 - 2 * h).position) / h
    v_after = (tr.evaluate(8.0 + 2 * h).position - tr.evaluate(8.0 + h).position) / h
    assert v_before == pytest.approx(v_after, rel=1e-4, abs=1e-4)
    assert tr.spacing(10.0).shape == (81, 3)
    # Switching to a family that cannot close gives its ordinary open curve.
    b = tr.with_options(spline="bspline")
    assert not b.closed and b.timing_times[-1] == 6.0
    with pytest.raises(TrackError, match="period"):
        ObjectTrack.from_keys([0.0, 2.0, 4.0], pts[:3], closed=True)
    with pytest.raises(TrackError, match="longer"):
        ObjectTrack.from_keys([0.0, 2.0, 4.0], pts[:3], closed=True, period=3.0)


def _angular_velocity(tr: ObjectTrack, t: float, dt: float = 1e-6) -> np.ndarray:
    """Finite-difference world angular velocity (rad/s) of a track's orientation at t."""
    from anim.quaternion import conjugate, log, multiply

    q0, q1 = tr.evaluate(t).quaternion, tr.evaluate(t + dt).quaternion
    d = multiply(q1, conjugate(q0))
    return 2.0 * log(d * np.sign(d[3])) / dt


@pytest.mark.parametrize("spline", ["catmull-rom", "linear"])
def test_squad_on_a_closed_path_is_c1_across_the_seam(spline: str) -> None:
    """Closed path, equally spaced keys: angular velocity just before the last key → first key
    seam equals the one just after it, as at every other key (squad wraps its controls)."""
    pts = np.array([[4, 0, 0], [0, 1, 4], [-4, 0, 0], [0, -1, -4]], float)
    rots = np.array([[0, 0, 0, 1], [0, 0.6, 0, 0.8], [0.5, 0.5, 0.5, 0.5], [0.8, 0, 0, 0.6]],
                    float)
    tr = ObjectTrack.from_keys([0.0, 2.0, 4.0, 6.0], pts, rots, spline=spline, closed=True,
                               period=8.0, loop="loop", rotation="squad")
    d = 1e-4
    for t_key in (2.0, 4.0, 6.0, 8.0):  # 8.0 is the seam (back at key 0)
        before = _angular_velocity(tr, t_key - d)
        after = _angular_velocity(tr, t_key + d)
        np.testing.assert_allclose(before, after, atol=1e-2 * np.abs(after).max())
    # slerp keys stay C0 at the seam: the velocity jumps there.
    sl = tr.with_options(rotation="slerp")
    assert np.abs(_angular_velocity(sl, 8.0 - d) - _angular_velocity(sl, 8.0 + d)).max() > 0.05


@pytest.mark.parametrize("mode", ["loop", "ping-pong"])
def test_one_pass_helpers_do_not_wrap_at_the_end_of_the_pass(mode: str) -> None:
    # The s(t) inset and the frame dots show one pass: at the last key the object is at the
    # end of its path (s = L), not wrapped back to the start of the next period.
    tr = looping(mode)
    t, s = tr.distance_graph(64)
    assert t[-1] == pytest.approx(tr.key_times[-1] / tr.rate)
    assert s[-1] == pytest.approx(tr.length, rel=1e-9)
    assert np.all(np.diff(s) >= -1e-12)
    dots = tr.spacing(30.0)
    np.testing.assert_allclose(dots[-1], tr.curve.evaluate(tr.curve.domain[1]), atol=1e-9)


@pytest.mark.parametrize("spline", ["bspline", "nurbs"])
def test_approximating_families_keep_moving_under_keys_timing(spline: str) -> None:
    """No freeze at either end (issue 9.4): speed > 0 all through, and at each key time the
    object is at the curve point nearest that key (searched between its neighbours)."""
    tr = lecture(spline=spline, timing="keys")
    t = np.linspace(0.0, 60.0, 601)[1:-1]
    assert np.all(tr.evaluate_many(t).speed > 1e-3)
    at_keys = tr.evaluate_many(TIMES).position
    u = np.linspace(*tr.curve.domain, 20001)
    dense = tr.curve.evaluate(u)
    for k in range(1, 5):  # inner keys: the nearest point within the neighbours' span
        near = (u >= tr.key_u[k - 1]) & (u <= tr.key_u[k + 1])
        best = np.linalg.norm(dense[near] - KEYS[k], axis=1).min()
        got = np.linalg.norm(at_keys[k] - KEYS[k])
        assert got <= best + 1e-3 * tr.length or k in (1, 4), (k, got, best)
    assert np.all(np.diff(tr.key_u) > 0)
    assert tr.key_u[0] == tr.curve.domain[0] and tr.key_u[-1] == tr.curve.domain[1]


def test_zero_length_path_under_arclength_timing_is_at_u0() -> None:
    """Issue 9.9: a path that does not move has s = 0 everywhere and u = u0 (not the far end)."""
    for spline in ("catmull-rom", "linear", "hermite", "bspline"):
        tr = ObjectTrack.from_keys([0.0, 1.0, 2.0, 3.0], np.ones((4, 3)), spline=spline,
                                   timing="arclength")
        p = tr.evaluate_many(np.linspace(-1.0, 4.0, 11))
        assert np.all(p.s <= 1e-15), spline  # a B-spline's "length" here is rounding noise
        assert np.all(p.u[p.s == 0.0] == tr.curve.domain[0]) and p.s[0] == 0.0, spline
        assert np.all(p.speed <= 1e-15) and np.isfinite(p.quaternion).all()



OVERSHOOT_ROTATION = """
[[objects]]
name = "a"
spline = "linear"
timing = "keys"
ease = "back-in-out"
orientation = "keys"
rotation = "slerp"
[[objects.keys]]
t = 0.0
p = [0.0, 0.0, 0.0]
euler = [0, 0, 0]
[[objects.keys]]
t = 1.0
p = [1.0, 0.0, 0.0]
euler = [90, 0, 0]
"""


@pytest.mark.parametrize("t", [0.05, 0.1, 0.5, 0.9, 0.95])
def test_rotation_keys_follow_an_overshooting_easing_outside_0_1(t: float) -> None:
    """back-in-out dips below 0 and rises above 1: the rotation follows the eased fraction
    there too (slerp extrapolates), never falling back to the uneased one."""
    from anim import quaternion
    from anim.scene import loads_scene

    got = loads_scene(OVERSHOOT_ROTATION).evaluate(t).quaternions[0]
    want = quaternion.slerp(quaternion.from_euler([0, 0, 0]), quaternion.from_euler([90, 0, 0]),
                            float(ease("back-in-out", t)))
    assert np.allclose(got, want, rtol=0, atol=1e-12)
