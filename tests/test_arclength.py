"""anim.arclength against scipy quad, closed forms, the lecture's worked example, hypothesis."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import IntegrationWarning, quad

from anim.arclength import ArcLength
from anim.curves import FAMILIES, Curve, make_curve
from anim.curves.cubic import BezierCurve
from anim.errors import AnimError, ArcLengthError
from anim.panels import PanelTable

# the lecture scene's six keys, lifted to 3-D
KEYS = np.array(
    [[0, 0, 0], [1, 2, 0.5], [3, 3, 1], [4, 0, 2], [6, 1, 0], [7, 3, 3.0]], dtype=np.float64
)


class QuadOracle:
    """s(u) of a curve by scipy's adaptive quadrature, segment by segment (joins are kinks)."""

    def __init__(self, curve: Curve) -> None:
        self.c = curve
        self.b = curve.breakpoints()
        self.seg = [self._quad(self.b[i], self.b[i + 1]) for i in range(len(self.b) - 1)]
        self.length = math.fsum(self.seg)

    def _quad(self, lo: float, hi: float) -> float:
        def speed(x: float) -> float:
            return float(np.linalg.norm(self.c.derivative(x)))

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IntegrationWarning)
            return quad(speed, lo, hi, epsabs=1e-15, epsrel=1e-14, limit=400)[0]

    def s(self, u: float) -> float:
        i = min(int(np.searchsorted(self.b, u, side="right")) - 1, len(self.seg) - 1)
        return math.fsum(self.seg[:i]) + self._quad(self.b[i], u)


def _curve(family: str, keys: np.ndarray = KEYS) -> Curve:
    if family == "nurbs":
        w = np.linspace(0.5, 2.0, keys.shape[0])
        return make_curve("nurbs", keys, weights=w)
    return make_curve(family, keys)


# ------------------------------------------------------------------ accuracy vs oracles


@pytest.mark.parametrize("family", FAMILIES)
def test_gauss_meets_error_bounds_against_quad(family: str) -> None:
    c = _curve(family)
    oracle = QuadOracle(c)
    a = ArcLength(c)
    assert abs(a.length - oracle.length) <= 1e-9 * oracle.length
    u0, u1 = c.domain
    us = np.random.default_rng(1).uniform(u0, u1, 40)
    ref = np.array([oracle.s(float(u)) for u in us])
    assert np.abs(a.s(us) - ref).max() <= 1e-9 * oracle.length
    # inverse: the u that the oracle says is at distance ref is recovered
    assert np.abs(a.u(ref) - us).max() <= 1e-9 * (u1 - u0)


@pytest.mark.parametrize("family", ["catmull-rom", "bspline"])
def test_forward_is_much_worse_but_underestimates(family: str) -> None:
    c = _curve(family)
    oracle = QuadOracle(c)
    f = ArcLength(c, method="forward")
    rel = (oracle.length - f.length) / oracle.length
    assert 1e-7 < rel < 1e-2  # chords are shorter than arcs: always below, and visibly so


def test_parabola_closed_form() -> None:
    """P(t) = (t, t²) as a cubic Bézier: s(t) = (t√(1+4t²) + asinh(2t)/2)/2."""
    c = BezierCurve.from_control_points([[0, 0], [1 / 3, 0], [2 / 3, 1 / 3], [1, 1]])
    a = ArcLength(c)
    t = np.linspace(0, 1, 201)
    exact = (t * np.sqrt(1 + 4 * t * t) + np.arcsinh(2 * t) / 2) / 2
    np.testing.assert_allclose(a.s(t), exact, rtol=0, atol=1e-10 * exact[-1])
    assert abs(a.length - exact[-1]) <= 1e-14 * exact[-1]
    np.testing.assert_allclose(a.u(exact), t, rtol=0, atol=1e-10)


def test_nurbs_circle_length_is_two_pi_r() -> None:
    s = np.sqrt(0.5)
    pts = 2.5 * np.array(
        [[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0.0]]
    )
    w = np.array([1, s, 1, s, 1, s, 1, s, 1])
    t = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4.0])
    c = make_curve("nurbs", pts, degree=2, weights=w, knots=t)
    a = ArcLength(c)
    assert abs(a.length - 2 * np.pi * 2.5) <= 1e-13 * a.length
    # a quarter circle per knot span, by symmetry
    np.testing.assert_allclose(a.s(np.arange(5.0)), np.arange(5) * np.pi * 2.5 / 2, atol=1e-12)


def test_domain_not_starting_at_zero() -> None:
    """NURBS keep their knot domain [t_p, t_n]: s is measured from t_p."""
    c = make_curve(
        "nurbs", KEYS, knots=[2, 2, 2, 2, 3.5, 4, 7, 7, 7, 7], weights=[1, 2, 1, 0.5, 1, 1]
    )
    assert c.domain == (2.0, 7.0)
    a = ArcLength(c)
    oracle = QuadOracle(c)
    assert abs(a.length - oracle.length) <= 1e-9 * oracle.length
    assert a.s(2.0) == 0.0 and a.u(0.0) == 2.0 and a.u(a.length) == 7.0
    us = np.array([2.5, 3.5, 3.9, 4.0, 6.2])
    ref = np.array([oracle.s(float(x)) for x in us])
    np.testing.assert_allclose(a.s(us), ref, atol=1e-9 * oracle.length)
    np.testing.assert_allclose(a.u(ref), us, atol=1e-9 * 5.0)
    assert a.equal_arc_parameters(3)[[0, -1]].tolist() == [2.0, 7.0]


def test_straight_line_with_uneven_speed() -> None:
    """A straight Bézier with bunched handles: length is the distance, u(s) is not linear."""
    c = BezierCurve.from_control_points([[0, 0, 0], [0.05, 0, 0], [0.1, 0, 0], [3, 0, 0]])
    a = ArcLength(c)
    assert abs(a.length - 3.0) <= 1e-14
    u = np.linspace(0, 1, 101)
    x = c.evaluate(u)[:, 0]
    np.testing.assert_allclose(a.s(u), x, atol=1e-10)
    np.testing.assert_allclose(c.evaluate(a.u(x))[:, 0], x, atol=1e-9)


# ------------------------------------------------------------------ the lecture's table


LECTURE_S = [0.0, 0.08, 0.15, 0.23, 0.32, 0.40, 0.50, 0.60, 0.72]


def test_forward_reproduces_the_worked_example() -> None:
    """Slide: u = 0, .05, ..., .40 with s = 0, .08, .15, .23, .32, .40, .50, .60, .72;
    s = 0.25 falls between .23 (u = .15) and .32 (u = .20): (0.25 − 0.23)/(0.32 − 0.23) = 0.222,
    u = 0.15 + 0.222·(0.20 − 0.15) ≈ 0.161.

    A polyline along x through x = s_k gives exactly these chord sums at u = k (u = k·0.05
    in the slide's units).
    """
    keys = np.c_[LECTURE_S, np.zeros(9)]
    f = ArcLength(make_curve("linear", keys), method="forward", samples=8)
    u_nodes, s_nodes = f.table
    np.testing.assert_array_equal(u_nodes, np.arange(9.0))
    np.testing.assert_allclose(s_nodes, LECTURE_S, atol=1e-15)
    u = f.u(0.25) * 0.05  # back to the slide's parameter
    frac = (0.25 - 0.23) / (0.32 - 0.23)
    assert round(frac, 3) == 0.222
    assert abs(u - (0.15 + frac * (0.20 - 0.15))) <= 1e-15
    assert round(u, 3) == 0.161
    # the forward table's s(u) is linear between entries, u(s) is its inverse
    assert abs(f.s(0.161 / 0.05) - (0.23 + (0.161 - 0.15) / 0.05 * 0.09)) <= 1e-14
    np.testing.assert_allclose(f.u(np.array(LECTURE_S)), np.arange(9.0), atol=1e-14)


def test_forward_table_is_equal_u_cumulative_chords() -> None:
    c = _curve("catmull-rom")
    f = ArcLength(c, method="forward", samples=37)
    u_nodes, s_nodes = f.table
    u = np.linspace(*c.domain, 38)
    chords = np.linalg.norm(np.diff(c.evaluate(u), axis=0), axis=1)
    np.testing.assert_allclose(u_nodes, u, atol=0)
    np.testing.assert_allclose(s_nodes, np.concatenate([[0], np.cumsum(chords)]), rtol=1e-15)
    # lookups interpolate linearly between bracketing entries
    s = np.random.default_rng(0).uniform(0, f.length, 50)
    np.testing.assert_allclose(f.u(s), np.interp(s, s_nodes, u_nodes), atol=1e-15)


# ------------------------------------------------------------------ properties

point_rows = arrays(
    np.float64, (6, 3), elements=st.floats(-10, 10, allow_nan=False, allow_infinity=False)
)


@given(family=st.sampled_from(FAMILIES), keys=point_rows, fr=st.lists(st.floats(0, 1), max_size=30))
def test_round_trip_and_monotone(family: str, keys: np.ndarray, fr: list[float]) -> None:
    c = _curve(family, keys)
    a = ArcLength(c)
    u0, u1 = c.domain
    u = np.sort(u0 + (u1 - u0) * np.array([*fr, 0.0, 1.0]))
    s = a.s(u)
    assert np.all(np.diff(s) >= 0)
    assert s[0] == 0.0 and abs(s[-1] - a.length) <= 1e-12 * max(a.length, 1)
    back = a.u(s)
    assert np.all(np.diff(back) >= 0)
    assert np.isfinite(back).all()
    # u(s(u)) = u wherever the curve moves; where it stops (repeated keys: a plateau of s)
    # the position is what matters
    p = c.evaluate(back)
    scale = max(1.0, float(np.abs(keys).max()))
    assert np.abs(p - c.evaluate(u)).max() <= 2e-9 * scale
    if a.length > 1e-9 * scale:  # not a point whose "length" is rounding noise
        # where it moves on both sides: at the right end of a plateau u(s) is the plateau's
        # start (the first u reaching s), as documented
        thr = 1e-3 * a.length / (u1 - u0)
        left = a.speed(np.maximum(u - 1e-7 * (u1 - u0), u0))
        moving = (a.speed(u) > thr) & (left > thr)
        assert np.all(np.abs(back - u)[moving] <= 2e-9 * (u1 - u0))
    # a curve whose keys all coincide has a "length" of rounding noise: allow that floor
    noise = 1e-13 * float(np.abs(keys).max())
    np.testing.assert_allclose(a.s(back), s, rtol=0, atol=2e-9 * a.length + noise)


@given(
    family=st.sampled_from(["linear", "hermite", "catmull-rom", "bezier", "bspline"]),
    keys=point_rows,
    dup=st.integers(0, 4),
    times=st.integers(1, 3),
    fr=st.lists(st.floats(0, 1), min_size=1, max_size=20),
)
# a stop at the start (repeated first key): the first panel's u(s) ~ √s has no fit, and
# its Newton stopped within tol at once from a fit that ran backwards (random profile)
@example(family="hermite", keys=np.array([[0.0, 1.0, 1.0]] + [[1.0, 1.0, 1.0]] * 5), dup=0,
         times=1, fr=[1e-13, 1.175494351e-38])
def test_repeated_keys_property(
    family: str, keys: np.ndarray, dup: int, times: int, fr: list[float]
) -> None:
    """Key `dup` repeated: stops and zero-length spans, never a NaN or a step backwards."""
    keys = np.insert(keys, dup, np.repeat(keys[dup : dup + 1], times, axis=0), axis=0)
    c = _curve(family, keys)
    with np.errstate(divide="raise", invalid="raise", over="raise"):
        a = ArcLength(c)
        s = np.sort(np.array(fr)) * a.length
        u = a.u(s)
        back = a.s(u)
    assert np.isfinite(u).all() and np.all(np.diff(u) >= 0)
    noise = 1e-13 * float(np.abs(keys).max())  # floor for keys that all coincide
    np.testing.assert_allclose(back, s, rtol=0, atol=2e-9 * a.length + noise)


# ------------------------------------------------------------------ degenerate geometry


def test_cusp_never_divides_by_zero() -> None:
    c = BezierCurve.from_control_points([[0, 0], [1, 1], [0, 1], [1, 0.0]])  # P'(½) = 0
    assert np.linalg.norm(c.derivative(0.5)) == 0.0
    with np.errstate(divide="raise", invalid="raise", over="raise"):
        a = ArcLength(c)
        s = np.linspace(0, a.length, 2001)
        u = a.u(s)
        f = ArcLength(c, method="forward")
        f.u(s)
    oracle = QuadOracle(c)
    assert abs(a.length - oracle.length) <= 1e-9 * oracle.length
    # the inverse is ill-conditioned at the cusp (s − s* ∝ (u − ½)²) but positions are exact
    us = np.array([0.1, 0.3, 0.49, 0.5, 0.51, 0.8])
    ref = np.array([oracle.s(float(x)) for x in us])
    np.testing.assert_allclose(c.evaluate(a.u(ref)), c.evaluate(us), atol=1e-9)
    assert np.all(np.diff(u) >= 0)
    assert abs(a.u(a.length / 2) - 0.5) <= 1e-7  # symmetric curve: half way is the cusp


def test_stops_at_keys_with_zero_tangents() -> None:
    c = make_curve("hermite", KEYS, tangents=np.zeros_like(KEYS))  # |P'| = 0 at every key
    with np.errstate(divide="raise", invalid="raise", over="raise"):
        a = ArcLength(c)
        ticks = a.tick_parameters(a.length / 7)
    oracle = QuadOracle(c)
    assert abs(a.length - oracle.length) <= 1e-9 * oracle.length
    s_keys = np.array([oracle.s(float(k)) for k in range(6)])
    np.testing.assert_allclose(c.evaluate(a.u(s_keys)), KEYS, atol=1e-9)
    assert ticks.size == 8 and np.all(np.diff(ticks) > 0)


def test_u_at_the_end_of_a_plateau_is_its_start() -> None:
    """Found by the random profile: four coincident keys, then one that moves. s(4) = 0,
    and the first u reaching s = 0 is 0, not 4."""
    keys = np.array([[1.0, 1.0, 1.0]] * 5 + [[0.0, 1.0, 1.0]])
    a = ArcLength(make_curve("linear", keys))
    s = a.s(np.array([0.0, 4.0, 4.5, 5.0]))
    np.testing.assert_allclose(s, [0.0, 0.0, 0.5, 1.0], atol=1e-15)
    np.testing.assert_allclose(a.u(s), [0.0, 0.0, 4.5, 5.0], atol=1e-12)


def test_repeated_keys_and_zero_length_spans() -> None:
    keys = np.array([[0, 0], [1, 0], [1, 0], [1, 0], [2, 1.0]])  # segments 1 and 2 stand still
    c = make_curve("linear", keys)
    for method in ("gauss", "forward"):
        with np.errstate(divide="raise", invalid="raise", over="raise"):
            a = ArcLength(c, method=method)
            s = a.s(np.linspace(0, 4, 41))
            u = a.u(np.linspace(0, a.length, 41))
        assert abs(a.length - (1 + math.sqrt(2))) <= 1e-14
        np.testing.assert_allclose(s[10:31], 1.0, atol=1e-15)  # u in [1, 3]: no distance
        assert np.all(np.diff(u) >= 0) and np.isfinite(u).all()
        # distance 1 is the whole plateau u in [1, 3]: u(s) is the first u reaching s,
        # from the scalar and the array path alike
        assert a.u(1.0) == pytest.approx(1.0, abs=1e-12)
        assert a.u(np.array([1.0]))[0] == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(c.evaluate(a.u(1.0)), [1.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(c.evaluate(a.u(0.5)), [0.5, 0.0], atol=1e-12)
        np.testing.assert_allclose(c.evaluate(a.u(1.0 + math.sqrt(2) / 2)), [1.5, 0.5], atol=1e-12)


@given(
    family=st.sampled_from(["linear", "hermite", "catmull-rom", "bezier"]),
    keys=point_rows,
    dup=st.integers(0, 4),
    times=st.integers(1, 3),
)
def test_flat_stretch_answers_the_first_u_on_both_paths(
    family: str, keys: np.ndarray, dup: int, times: int
) -> None:
    """Repeated key `dup`: scalar and array lookups agree everywhere; on the linear family
    u = dup … dup + times stand still, and that distance is reached first at u = dup."""
    keys = np.insert(keys, dup, np.repeat(keys[dup : dup + 1], times, axis=0), axis=0)
    c = _curve(family, keys)
    a = ArcLength(c)
    grid = np.linspace(0.0, a.length, 17)
    assert [a.u(float(x)) for x in grid] == a.u(grid).tolist()
    s_key = a.s(float(dup))
    assert a.u(s_key) == a.u(np.array([s_key]))[0]
    if family == "linear":
        assert a.s(float(dup + times)) == pytest.approx(s_key, abs=1e-12 * max(a.length, 1.0))
        if dup == 0 or a.s(float(dup - 1)) < s_key - 1e-9 * a.length:
            assert abs(a.u(s_key) - dup) <= 1e-9 * keys.shape[0]


def test_zero_length_curve() -> None:
    c = make_curve("catmull-rom", np.ones((3, 2)))
    for method in ("gauss", "forward"):
        with np.errstate(divide="raise", invalid="raise", over="raise"):
            a = ArcLength(c, method=method)
            assert a.length == 0.0
            np.testing.assert_array_equal(a.u(np.array([0.0, 1.0, -1.0])), 0.0)
            assert a.u(5.0) == 0.0
            np.testing.assert_array_equal(a.s(np.array([0.0, 1.0, 2.0])), 0.0)
            np.testing.assert_array_equal(a.equal_arc_parameters(3), [0.0, 1.0, 2.0])
            np.testing.assert_array_equal(a.tick_parameters(0.1), [0.0])


# ------------------------------------------------------------------ staleness


def test_rebuilds_after_curve_update_and_only_then() -> None:
    c = make_curve("catmull-rom", KEYS)
    a = ArcLength(c)
    L0 = a.length
    u_mid = a.u(L0 / 2)
    for _ in range(3):
        _ = (a.s(1.0), a.u(np.array([0.5])), a.length)
    assert a.rebuilds == 1
    c.update(keys=KEYS * 2.0)
    # the very first call after the update sees the new curve (no property read first)
    assert abs(a.u(L0) - u_mid) <= 1e-9 * 5  # twice as long: old L0 is now half way
    assert a.rebuilds == 2
    assert abs(a.length - 2 * L0) <= 1e-12 * L0
    np.testing.assert_allclose(
        a.s(np.arange(6.0)),
        2 * ArcLength(make_curve("catmull-rom", KEYS)).s(np.arange(6.0)),
        rtol=1e-12,
    )
    c.update(alpha=0.5)  # options too
    oracle = QuadOracle(c)
    assert abs(a.length - oracle.length) <= 1e-9 * oracle.length
    assert a.rebuilds == 3


# ------------------------------------------------------------------ helpers and API


def test_equal_arc_parameters() -> None:
    c = _curve("bspline")
    a = ArcLength(c)
    u = a.equal_arc_parameters(11)
    assert u.shape == (11,) and u[0] == c.domain[0] and u[-1] == c.domain[1]
    oracle = QuadOracle(c)
    s = np.array([oracle.s(float(x)) for x in u])
    np.testing.assert_allclose(np.diff(s), oracle.length / 10, rtol=0, atol=1e-9 * oracle.length)
    assert a.equal_arc_parameters(1).tolist() == [c.domain[0]]


def test_tick_parameters() -> None:
    c = _curve("catmull-rom")
    a = ArcLength(c)
    ds = a.length / 9.5
    u = a.tick_parameters(ds)
    assert u.size == 10 and u[0] == 0.0
    np.testing.assert_allclose(a.s(u), ds * np.arange(10), atol=1e-9 * a.length)
    exact = a.tick_parameters(a.length / 4)  # L a multiple of ds: the end is a tick
    assert exact.size == 5 and abs(exact[-1] - c.domain[1]) <= 1e-9


def test_scalar_and_array_shapes_and_clamping() -> None:
    c = _curve("hermite")
    a = ArcLength(c)
    assert isinstance(a.s(1.5), float) and isinstance(a.u(2.0), float)
    grid = np.linspace(0, 5, 12).reshape(3, 4)
    assert a.s(grid).shape == (3, 4)
    assert a.u(grid).shape == (3, 4)
    # the scalar (plain Python) path agrees with the vectorised one
    for x in (0.0, 0.3, 1.0, 2.5, 4.999, 5.0):
        assert a.s(x) == pytest.approx(float(a.s(np.array([x]))[0]), abs=1e-15)
        sx = x / 5 * a.length
        assert a.u(sx) == pytest.approx(float(a.u(np.array([sx]))[0]), abs=1e-15)
    assert a.u(-1.0) == 0.0 and a.u(a.length * 2) == 5.0
    assert a.s(-3.0) == 0.0 and a.s(99.0) == pytest.approx(a.length, abs=1e-12)
    assert a.u(np.array([])).shape == (0,)


def test_samples_option() -> None:
    c = _curve("catmull-rom")
    assert ArcLength(c, "forward", samples=10).table[0].size == 11
    dense = ArcLength(c, "gauss", samples=200)
    oracle = QuadOracle(c)
    assert abs(dense.length - oracle.length) <= 1e-9 * oracle.length
    assert dense.table[0].size > 200


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: ArcLength(_curve("linear"), method="simpson"), "choose one of gauss, forward"),
        (lambda: ArcLength(_curve("linear"), samples=0), "samples"),
        (lambda: ArcLength(_curve("linear"), samples=2.5), "samples"),  # type: ignore[arg-type]
        (lambda: ArcLength(KEYS), "needs a curve"),
        (lambda: ArcLength(_curve("linear")).u(float("nan")), "NaN"),
        (lambda: ArcLength(_curve("linear")).s(np.array([0.0, np.nan])), "NaN"),
        (lambda: ArcLength(_curve("linear")).u("far"), "number"),  # type: ignore[call-overload]
        (lambda: ArcLength(_curve("linear")).tick_parameters(0.0), "> 0"),
        (lambda: ArcLength(_curve("linear")).tick_parameters(1e-12), "would give"),
        (lambda: ArcLength(_curve("linear")).equal_arc_parameters(0), ">= 1"),
    ],
)
def test_errors_are_clear(call: object, needle: str) -> None:
    with pytest.raises(ArcLengthError) as info:
        call()  # type: ignore[operator]
    assert needle in str(info.value)
    assert isinstance(info.value, AnimError)


# ------------------------------------------------------------------ per-panel fits


def _reference(a: ArcLength, u: np.ndarray) -> np.ndarray:
    """s(u) by the table's own quadrature: the panel's start plus the 8-point rule."""
    from anim.panels import partial_lengths

    un, sn = a.table
    j = np.minimum(np.searchsorted(un, u, side="right") - 1, un.size - 2)
    return sn[j] + partial_lengths(lambda rows, x: a.speed(x), j, un[j], u)[0]


@given(family=st.sampled_from(FAMILIES), keys=point_rows,
       fr=st.lists(st.floats(0, 1), min_size=1, max_size=40))
def test_fits_agree_with_the_quadrature_to_their_share(family: str, keys: np.ndarray,
                                                        fr: list[float]) -> None:
    """s(u) and u(s) come from each panel's polynomial fits; both stay within
    ARC_FIT_SHARE of the table's tolerance of the quadrature they replace."""
    from anim.tolerances import ARC_FIT_SHARE

    c = _curve(family, keys)
    a = ArcLength(c)
    u0, u1 = c.domain
    u = u0 + (u1 - u0) * np.array(fr)
    tol = ARC_FIT_SHARE * max(1e-10 * a.length, 64 * np.finfo(float).eps
                              * float(np.abs(keys).max()))
    ref = _reference(a, u)
    assert np.abs(a.s(u) - ref).max() <= 4 * tol
    back = a.u(ref)  # the first u reaching s: on a plateau any u of it gives the same s
    assert np.abs(_reference(a, back) - ref).max() <= 4 * tol


def test_fits_pass_their_check_on_smooth_curves_and_end_exactly() -> None:
    rng = np.random.default_rng(7)
    keys = np.cumsum(rng.normal(size=(60, 3)), axis=0)
    for family in FAMILIES:
        a = ArcLength(_curve(family, keys))
        fits, _ = a.panels
        assert fits.exact.all(), family  # no panel of a smooth curve falls back to Newton
        u0, u1 = a.curve.domain
        assert a.s(u1) == a.length and a.u(a.length) == u1 and a.u(0.0) == u0
        un, sn = a.table
        assert np.array_equal(a.s(un), sn)  # every panel start is its table value


def test_cusp_keeps_positions_exact() -> None:
    """At a cusp (|P'| = 0 inside the curve) u(s) has a square-root singularity; the fits
    are checked in s (|δu|·|P'|), so panels there are halved until positions are exact."""
    c = make_curve("bezier", np.array([[0, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 0.0]]))
    a = ArcLength(c)
    oracle = QuadOracle(c)
    us = np.linspace(0.0, 1.0, 41)
    ref = np.array([oracle.s(float(x)) for x in us])
    np.testing.assert_allclose(a.s(us), ref, atol=1e-9 * oracle.length)
    np.testing.assert_allclose(c.evaluate(a.u(ref)), c.evaluate(us), atol=1e-8)


@pytest.mark.parametrize("family", FAMILIES)
def test_inexact_panels_fall_back_to_the_quadrature(family: str,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """Panels whose fits miss after every halving are solved by the quadrature and Newton:
    forced here (no halvings, an unreachable share) and checked against scipy."""
    import anim.panels

    monkeypatch.setattr(anim.panels, "_FIT_ROUNDS", 0)
    monkeypatch.setattr(anim.panels, "ARC_FIT_SHARE", 1e-9)
    c = _curve(family)
    a = ArcLength(c)
    fits, _ = a.panels
    assert not fits.exact[:-1].any()  # the last row is the end sentinel
    oracle = QuadOracle(c)
    u0, u1 = c.domain
    us = np.linspace(u0, u1, 23)
    ref = np.array([oracle.s(float(x)) for x in us])
    np.testing.assert_allclose(a.s(us), ref, atol=1e-9 * oracle.length)
    np.testing.assert_allclose(a.u(ref), us, atol=1e-9 * (u1 - u0))


def test_a_fooled_error_estimate_is_caught_by_the_second_quadrature() -> None:
    """On this curve the adaptive rule accepts panel [2, 2.25] (its whole-vs-halves
    estimate cancels by chance) although its length is off by 2e-10·L, twice the table's
    tolerance; the fits' independent Chebyshev quadrature disputes it, the panel is halved
    and measured afresh, and every node is then within 1e-10·L of scipy's quad."""
    keys = np.array([[0.1676, 0.222043, -1.173014], [-0.595263, -0.297944, -0.88127],
                     [-0.402044, 0.105106, -1.670686], [-1.313745, -0.134815, -0.681499],
                     [-1.14139, 0.257367, -0.796052], [-1.093619, -1.339097, -0.19867],
                     [-1.634419, -1.01023, 0.690674], [-1.24551, -1.196683, 1.146572]])
    c = make_curve("catmull-rom", keys)
    a = ArcLength(c)
    oracle = QuadOracle(c)
    un, sn = a.table
    ref = np.array([oracle.s(float(x)) for x in un])
    assert np.abs(sn - ref).max() <= 1e-10 * oracle.length


def test_horner_paths_round_alike() -> None:
    """One sample (numpy scalars), few (gathered rows) and many (taken columns) evaluate a
    panel fit by the same steps: bit for bit the same answers, whatever the batch."""
    from anim.panels import horner_rows

    rng = np.random.default_rng(1)
    cols = rng.normal(size=(10, 50))
    j = rng.integers(0, 50, 400)
    x = rng.random(400)
    many = horner_rows(cols, j, x)
    few = horner_rows(cols, j[:200], x[:200])
    one = np.concatenate([horner_rows(cols, j[i : i + 1], x[i : i + 1]) for i in range(400)])
    assert np.array_equal(many, one) and np.array_equal(many[:200], few)


def test_s_and_u_keep_their_order_at_panel_ends() -> None:
    """A fit's rounding at x → 1 must not carry s past the next panel's start (found by the
    random profile: s(u₁·(1 − ε)) was L + 2e-16 > s(u₁) = L on this Hermite curve)."""
    k = 0.33774668
    keys = np.array([[0, k, k], [k, k, k], [k, k, k], [0, k, k], [k, k, k], [k, k, k]])
    c = _curve("hermite", keys)
    a = ArcLength(c)
    u0, u1 = c.domain
    un, sn = a.table
    near = np.sort(np.concatenate([un, np.nextafter(un, u0), np.nextafter(un, u1),
                                   u0 + (u1 - u0) * np.linspace(0, 1, 2001)]))
    near = np.clip(near, u0, u1)
    assert np.all(np.diff(a.s(near)) >= 0)
    s = np.sort(np.concatenate([sn, np.nextafter(sn, 0.0), np.linspace(0, a.length, 2001)]))
    s = np.clip(s, 0.0, a.length)
    assert np.all(np.diff(a.u(s)) >= 0)


def test_cutting_a_panel_keeps_its_ends_and_the_order_of_s() -> None:
    """A panel whose fits miss is cut into as many pieces as its miss predicts (a degree-9
    fit's error falls as h¹⁰); the pieces tile it, s rises through them, and the panel's
    own end values stay exactly as they were."""
    from anim.panels import _pieces, _split

    assert _pieces(np.array([0.5, 2.0, 1e6, 1e30, np.inf])).tolist() == [2, 2, 5, 8, 2]
    c = make_curve("catmull-rom", KEYS)
    un, sn = ArcLength(c).table
    k = np.array([2, 3, 5])
    rows, a, e, sa, se = _split(lambda rows, x: np.linalg.norm(
        c.derivative(x.reshape(-1)), axis=-1).reshape(x.shape), np.array([0, 1, 2]), un[:3],
        un[1:4], sn[:3], sn[1:4], k)
    assert rows.tolist() == [0, 0, 1, 1, 1, 2, 2, 2, 2, 2]  # each piece keeps its panel's row
    assert a.size == k.sum() and np.array_equal(e[:-1], a[1:]) and e[-1] == un[3]
    assert np.all(e > a) and np.all(se >= sa) and np.array_equal(se[:-1], sa[1:])
    assert sa[0] == sn[0] and sa[2] == sn[1] and sa[5] == sn[2] and se[-1] == sn[3]


# ------------------------------------------------------------------ many tables at once


def _table_arrays(a: ArcLength) -> list[np.ndarray]:
    t = a.panels[0]
    return [*(getattr(t, name) for name in PanelTable._ROWS), t.s_cols, t.u_cols,
            np.array([a.length, t.any_inexact])]


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_tables_built_together_are_each_the_table_built_alone(data: st.DataObject) -> None:
    """A scene builds its tracks' tables in one pass (ArcLength.prepare); each must come out
    bit for bit as built alone, whatever it is built with (orders and rational weights of
    the others included)."""
    curves = []
    for _ in range(data.draw(st.integers(1, 5))):
        n = data.draw(st.integers(4, 8))
        keys = np.array(data.draw(st.lists(st.tuples(*[st.floats(-5, 5)] * 3), min_size=n,
                                           max_size=n)))
        family = data.draw(st.sampled_from(FAMILIES))
        curves.append(make_curve("nurbs", keys, weights=np.linspace(0.5, 2.0, n))
                      if family == "nurbs" else make_curve(family, keys))
    tol = data.draw(st.sampled_from([1e-10, 1e-6]))
    together = [ArcLength(c, tolerance=tol) for c in curves]
    ArcLength.prepare(together, fits=True)
    for c, t in zip(curves, together, strict=True):
        alone = ArcLength(c, tolerance=tol)
        for x, y in zip(_table_arrays(t), _table_arrays(alone), strict=True):
            assert np.array_equal(x, y)
        assert t.rebuilds == alone.rebuilds == 1
    # the stack of tables built together is theirs, row for row, and no copy of them
    stacked = PanelTable.stack([t.panels[0] for t in together])
    for name in PanelTable._ROWS:
        assert np.array_equal(getattr(stacked, name),
                              np.concatenate([getattr(t.panels[0], name) for t in together]))
    assert np.array_equal(stacked.s_cols, np.hstack([t.panels[0].s_cols for t in together]))
    if len(together) > 1:
        assert stacked is PanelTable.stack([t.panels[0] for t in together])
        assert stacked is not PanelTable.stack([t.panels[0] for t in together[::-1]])


def test_prepare_builds_only_stale_tables_and_fits_on_request() -> None:
    c1, c2 = make_curve("catmull-rom", KEYS), make_curve("bspline", KEYS)
    a1, a2 = ArcLength(c1), ArcLength(c2)
    assert a1.rebuilds == a2.rebuilds == 0  # built on first use
    ArcLength.prepare([a1, a2])
    assert (a1.rebuilds, a2.rebuilds) == (1, 1) and a1._panels is None  # a length needs no fits
    c1.update(keys=KEYS * 2.0)
    ArcLength.prepare([a1, a2], fits=True)
    assert (a1.rebuilds, a2.rebuilds) == (2, 1)
    assert a1.length == ArcLength(c1).length  # the updated curve's table
    assert a1._panels is not None and a2._panels is not None


def test_a_bad_domain_is_refused_when_the_table_is_made() -> None:
    class Flat:
        domain = (1.0, 1.0)
        version = 0

        def evaluate(self, u: np.ndarray) -> np.ndarray:
            return np.zeros((np.size(u), 3))

        derivative = evaluate

        def breakpoints(self) -> np.ndarray:
            return np.array([1.0, 1.0])

    with pytest.raises(ArcLengthError, match="u1 > u0"):
        ArcLength(Flat())
