"""anim.timing: loop wrapping, key intervals, monotone cubics, grouped easing."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

from anim.easing import get_easing, get_easing_derivative
from anim.errors import TrackError
from anim.ragged import RaggedTable
from anim.timing import (
    EaseTable,
    LoopTable,
    check_time,
    check_times,
    hermite_interval,
    key_interval,
    loop_code,
    monotone_slopes,
    wrap_time,
)

finite = st.floats(-1e4, 1e4, allow_nan=False)


def _wrap(t: float, t0: float, t1: float, mode: str, rate: float = 1.0) -> tuple[float, float]:
    tw, d = wrap_time(np.array([t]), np.array([t0]), np.array([t1]), np.array([rate]),
                      np.array([loop_code(mode)]))
    return float(tw[0, 0]), float(d[0, 0])


@given(t=finite, k=st.integers(-1000, 1000), t0=st.floats(-5, 5), span=st.floats(0.5, 50))
def test_loop_is_periodic_across_many_periods(t: float, k: int, t0: float, span: float) -> None:
    a, _ = _wrap(t, t0, t0 + span, "loop")
    b, _ = _wrap(t + k * span, t0, t0 + span, "loop")
    assert t0 <= a <= t0 + span
    # Equal up to wrapping at the seam (a == t0 vs t0 + span) and rounding of t + k*span.
    d = abs(a - b)
    assert min(d, abs(d - span)) <= 1e-9 * max(1.0, abs(t) + abs(k * span))


@given(t=finite, t0=st.floats(-5, 5), span=st.floats(0.5, 50))
def test_ping_pong_is_a_triangle_wave(t: float, t0: float, span: float) -> None:
    a, d = _wrap(t, t0, t0 + span, "ping-pong")
    # Independent closed form: the triangle wave t0 + (P/π)·arccos(cos(π(t − t0)/P)).
    ref = t0 + span / np.pi * np.arccos(np.cos(np.pi * (t - t0) / span))
    assert a == pytest.approx(ref, abs=1e-6 * max(1.0, abs(t)))
    assert abs(d) == 1.0


def test_once_holds_outside_and_rate_scales_time() -> None:
    assert _wrap(-3.0, 0.0, 10.0, "once") == (0.0, 0.0)
    assert _wrap(12.0, 0.0, 10.0, "once") == (10.0, 0.0)
    assert _wrap(4.0, 0.0, 10.0, "once", rate=2.0) == (8.0, 2.0)
    # Ping-pong runs backwards in odd periods.
    tw, d = _wrap(13.0, 0.0, 10.0, "ping-pong")
    assert tw == pytest.approx(7.0) and d == -1.0


def test_loop_code_rejects_unknown_modes() -> None:
    with pytest.raises(TrackError, match="ping-pong"):
        loop_code("bounce")


def test_key_interval_hits_keys_exactly_and_clips_at_ends() -> None:
    keys = RaggedTable([[0.0, 10.0, 35.0, 50.0, 55.0, 60.0], [0.0, 1.0]])
    tw = np.array([[0.0, 0.0], [10.0, 0.5], [60.0, 1.0], [54.999, 1.0]])
    oi = np.tile([0, 1], 4)
    k, f, dt, ki = key_interval(keys, oi, tw.ravel())
    k, f = k.reshape(4, 2), f.reshape(4, 2)
    assert k[:, 0].tolist() == [0, 1, 4, 3]
    assert f[:, 0].tolist()[:3] == [0.0, 0.0, 1.0]
    assert k[:, 1].tolist() == [0, 0, 0, 0] and f[1, 1] == 0.5
    assert dt.reshape(4, 2)[:, 0].tolist() == [10.0, 25.0, 5.0, 5.0]
    assert np.array_equal(keys.values[ki], np.where(oi == 0, [0, 0, 10, 0, 55, 0, 50, 0], 0))


@given(gaps=st.lists(st.floats(1e-3, 5.0), min_size=1, max_size=40),
       others=st.lists(st.lists(st.floats(0.1, 3.0), min_size=1, max_size=8), max_size=4),
       data=st.data())
def test_key_interval_matches_searchsorted_on_and_between_keys(
    gaps: list[float], others: list[list[float]], data: st.DataObject
) -> None:
    """Many objects in one table answer as each alone: exact key times, between, outside."""
    rows = [np.cumsum([0.0, *g]) - 1.0 for g in [gaps, *others]]
    keys = RaggedTable(rows)
    times = rows[0]
    picks = data.draw(st.lists(st.sampled_from(times.tolist()), min_size=1, max_size=20))
    between = data.draw(st.lists(st.floats(float(times[0]) - 2, float(times[-1]) + 2),
                                 max_size=20))
    tw = np.array([*picks, *between, times[0], times[-1]])
    oi = np.zeros(tw.shape[0], dtype=np.intp)
    k, f, _, _ = key_interval(keys, oi, tw)
    ref = np.clip(np.searchsorted(times, tw, side="right") - 1, 0, times.size - 2)
    assert np.array_equal(k, ref)
    on_key = np.isin(tw, times[:-1])
    assert np.all(f[on_key] == 0.0)  # an exact key time starts its interval
    assert np.all(f[tw >= times[-1]] == 1.0) and np.all((f >= 0) & (f <= 1))
    # the same times asked of every object at once give object 0 the same answer
    allo = np.repeat(np.arange(len(rows)), tw.shape[0])
    k_all = key_interval(keys, allo, np.tile(tw, len(rows)))[0]
    assert np.array_equal(k_all[: tw.shape[0]], k)


increasing = st.lists(st.floats(0.01, 5.0), min_size=1, max_size=12).map(
    lambda d: np.concatenate([[0.0], np.cumsum(d)])
)


@given(x=increasing, data=st.data())
def test_monotone_slopes_match_scipy_pchip(x: np.ndarray, data: st.DataObject) -> None:
    y = np.array(data.draw(st.lists(st.floats(-10, 10), min_size=len(x), max_size=len(x))))
    d = monotone_slopes(x, y)
    if len(x) == 2:
        assert d == pytest.approx([(y[1] - y[0]) / (x[1] - x[0])] * 2)
        return
    with np.errstate(over="ignore", divide="ignore"):  # scipy's harmonic mean of tiny slopes
        ref = PchipInterpolator(x, y).derivative()(x)
    assert d == pytest.approx(ref, rel=1e-9, abs=1e-9)


@given(x=increasing, data=st.data())
def test_monotone_cubic_never_runs_backwards(x: np.ndarray, data: st.DataObject) -> None:
    steps = data.draw(st.lists(st.floats(0.0, 3.0), min_size=len(x) - 1, max_size=len(x) - 1))
    y = np.concatenate([[0.0], np.cumsum(steps)])
    d = monotone_slopes(x, y)
    f = np.linspace(0, 1, 50)
    for i in range(len(x) - 1):
        v, der = hermite_interval(y[i], y[i + 1], d[i], d[i + 1], x[i + 1] - x[i], f)
        assert np.all(np.diff(v) >= -1e-12)
        assert np.all(der >= -1e-9)


def test_hermite_interval_matches_scipy() -> None:
    x = np.array([1.0, 3.5])
    y = np.array([2.0, -1.0])
    dy = np.array([0.7, 4.0])
    ref = CubicHermiteSpline(x, y, dy)
    f = np.linspace(0, 1, 11)
    v, der = hermite_interval(y[0], y[1], dy[0], dy[1], 2.5, f)
    assert v == pytest.approx(ref(1.0 + 2.5 * f), abs=1e-12)
    assert der == pytest.approx(ref.derivative()(1.0 + 2.5 * f), abs=1e-12)


def test_ease_table_groups_and_matches_direct_calls() -> None:
    table = EaseTable()
    names = ["linear", "sine", "quad-in", "sine"]
    ids = np.array([table.add(n, get_easing(n), get_easing_derivative(n)) for n in names])
    assert len(table.funcs) == 3 and ids[1] == ids[3]
    x = np.array([[0.0, 0.25, 0.5, 1.0]])
    g, dg = table.apply(ids[None, :], x)
    for j, n in enumerate(names):
        assert g[0, j] == pytest.approx(float(get_easing(n)(x[0, j])))
        assert dg[0, j] == pytest.approx(float(get_easing_derivative(n)(x[0, j])))


def test_check_times_rejects_nan_and_matrices() -> None:
    assert check_times(2.0).shape == (1,)
    with pytest.raises(TrackError, match="finite"):
        check_times([0.0, float("nan")])
    with pytest.raises(TrackError, match="1-D"):
        check_times(np.zeros((2, 2)))
    with pytest.raises(TrackError, match="numbers"):
        check_times("soon")


@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10),
                 st.just(np.float64(1.5)), st.just([0.25]), st.just("soon")))
def test_check_time_is_check_times_of_one_value(t: object) -> None:
    """The per-frame check of one time answers exactly as check_times: the same array (a
    float64 copy of shape (1,)), or the same error message."""
    try:
        want = check_times(t, "t")
    except TrackError as e:
        with pytest.raises(TrackError) as got:
            check_time(t, "t")
        assert str(got.value) == str(e)
        return
    got_t = check_time(t, "t")
    assert got_t.dtype == np.float64 and got_t.shape == (1,)
    assert np.array_equal(got_t, want)


@given(st.lists(st.tuples(st.floats(-5, 5), st.floats(0.1, 5), st.floats(0.25, 4),
                          st.integers(0, 2)), min_size=1, max_size=6),
       st.lists(st.floats(-50, 50), min_size=1, max_size=5))
def test_loop_table_wraps_each_object_as_it_would_alone(
        objs: list[tuple[float, float, float, int]], times: list[float]) -> None:
    """A LoopTable over mixed loop modes maps every object's times exactly as a table of
    that object alone (the mode picked per object changes no bit)."""
    t0, width, rate, code = (np.array(c) for c in zip(*objs, strict=True))
    t = np.array(times)
    tw, dtw = LoopTable(t0, t0 + width, rate, code).wrap(t)
    for o in range(len(objs)):
        one = LoopTable(t0[o : o + 1], t0[o : o + 1] + width[o : o + 1], rate[o : o + 1],
                        code[o : o + 1])
        a, b = one.wrap(t)
        assert np.array_equal(tw[:, o], a[:, 0]) and np.array_equal(dtw[:, o], b[:, 0])


@given(rows=st.lists(st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=20), min_size=2,
                     max_size=6),
       xs=st.lists(st.floats(-4.0, 4.0), min_size=1, max_size=40),
       many=st.booleans(), side=st.sampled_from(["left", "right"]))
def test_ragged_search_is_searchsorted_per_row_for_few_pairs_and_many(
        rows: list[list[float]], xs: list[float], many: bool, side: str) -> None:
    """RaggedTable.search answers np.searchsorted of each pair's own row, whether it counts
    entries (few pairs) or binary-searches (many), on entries, between and outside."""
    sorted_rows = [np.sort(np.array(r)) for r in rows]
    table = RaggedTable(sorted_rows)
    vals = np.array([*xs, *np.concatenate(sorted_rows)])
    reps = 2000 if many else 1  # 2000 × (rows · values) pairs: past the counting limit
    oi = np.tile(np.repeat(np.arange(len(rows), dtype=np.intp), vals.size), reps)
    x = np.tile(np.tile(vals, len(rows)), reps)
    want = np.concatenate([np.searchsorted(r, vals, side=side) for r in sorted_rows] * reps)
    got = table.search(oi, x, side)
    assert got.dtype == np.intp and np.array_equal(got, want)
    flat = RaggedTable.from_flat(np.concatenate(sorted_rows), [r.size for r in sorted_rows])
    assert np.array_equal(flat.search(oi, x, side), want)


def test_ragged_table_refuses_empty_rows_however_it_is_given() -> None:
    for make in (lambda: RaggedTable([[0.0], []]), lambda: RaggedTable([]),
                 lambda: RaggedTable.from_flat(np.array([0.0, 1.0]), [2, 0]),
                 lambda: RaggedTable.from_flat(np.array([0.0, 1.0]), [1])):
        with pytest.raises(ValueError, match="non-empty row"):
            make()
