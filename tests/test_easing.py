"""anim.easing against closed forms typed in independently, scipy brentq and hypothesis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from scipy.optimize import brentq

from anim.easing import (
    EASINGS,
    ease,
    ease_derivative,
    get_easing,
    get_easing_derivative,
    get_easing_kernels,
    is_monotone,
)
from anim.errors import AnimError, EasingError

T = np.linspace(0.0, 1.0, 2001)

# ------------------------------------------------------------------ independent closed forms
# Scalar formulas written from easings.net / Penner's ActionScript and Parent's book, one
# t at a time with `math`, so they share no code (and no vectorisation tricks) with anim.


def _bounce_out(t: float) -> float:
    n1, d1 = 7.5625, 2.75
    if t < 1 / d1:
        return n1 * t * t
    if t < 2 / d1:
        t -= 1.5 / d1
        return n1 * t * t + 0.75
    if t < 2.5 / d1:
        t -= 2.25 / d1
        return n1 * t * t + 0.9375
    t -= 2.625 / d1
    return n1 * t * t + 0.984375


def _penner_elastic_in(t: float, a: float = 1.0, p: float = 0.3) -> float:
    if t == 0:
        return 0.0
    if t == 1:
        return 1.0
    s = p / (2 * math.pi) * math.asin(1 / a)
    t -= 1
    return -(a * 2 ** (10 * t) * math.sin((t - s) * (2 * math.pi) / p))


def _penner_elastic_out(t: float, a: float = 1.0, p: float = 0.3) -> float:
    if t == 0:
        return 0.0
    if t == 1:
        return 1.0
    s = p / (2 * math.pi) * math.asin(1 / a)
    return a * 2 ** (-10 * t) * math.sin((t - s) * (2 * math.pi) / p) + 1


def _penner_elastic_in_out(t: float, a: float = 1.0, p: float = 0.45) -> float:
    if t == 0:
        return 0.0
    if t == 1:
        return 1.0
    s = p / (2 * math.pi) * math.asin(1 / a)
    t = 2 * t - 1
    if t < 0:
        return -0.5 * (a * 2 ** (10 * t) * math.sin((t - s) * (2 * math.pi) / p))
    return a * 2 ** (-10 * t) * math.sin((t - s) * (2 * math.pi) / p) * 0.5 + 1


C1 = 1.70158
C2 = C1 * 1.525
C3 = C1 + 1

CLOSED = {
    "linear": lambda t: t,
    "smoothstep": lambda t: 3 * t**2 - 2 * t**3,
    "sine": lambda t: (math.sin(math.pi * t - math.pi / 2) + 1) / 2,
    "sine-in": lambda t: 1 - math.cos(t * math.pi / 2),
    "sine-out": lambda t: math.sin(t * math.pi / 2),
    "sine-in-out": lambda t: -(math.cos(math.pi * t) - 1) / 2,
    "quad-in": lambda t: t * t,
    "quad-out": lambda t: 1 - (1 - t) * (1 - t),
    "quad-in-out": lambda t: 2 * t * t if t < 0.5 else 1 - (-2 * t + 2) ** 2 / 2,
    "cubic-in": lambda t: t**3,
    "cubic-out": lambda t: 1 - (1 - t) ** 3,
    "cubic-in-out": lambda t: 4 * t**3 if t < 0.5 else 1 - (-2 * t + 2) ** 3 / 2,
    "quart-in": lambda t: t**4,
    "quart-out": lambda t: 1 - (1 - t) ** 4,
    "quart-in-out": lambda t: 8 * t**4 if t < 0.5 else 1 - (-2 * t + 2) ** 4 / 2,
    "quint-in": lambda t: t**5,
    "quint-out": lambda t: 1 - (1 - t) ** 5,
    "quint-in-out": lambda t: 16 * t**5 if t < 0.5 else 1 - (-2 * t + 2) ** 5 / 2,
    # expo: documented renormalisation of Penner's 2^(10t-10) (see test_expo_close_to_penner)
    "expo-in": lambda t: (2 ** (10 * t) - 1) / 1023,
    "expo-out": lambda t: 1 - (2 ** (10 * (1 - t)) - 1) / 1023,
    "expo-in-out": lambda t: (
        (2 ** (20 * t) - 1) / 2046 if t < 0.5 else 1 - (2 ** (20 - 20 * t) - 1) / 2046
    ),
    "circ-in": lambda t: 1 - math.sqrt(1 - t * t),
    "circ-out": lambda t: math.sqrt(1 - (t - 1) ** 2),
    "circ-in-out": lambda t: (
        (1 - math.sqrt(1 - (2 * t) ** 2)) / 2
        if t < 0.5
        else (math.sqrt(1 - (-2 * t + 2) ** 2) + 1) / 2
    ),
    "back-in": lambda t: C3 * t**3 - C1 * t**2,
    "back-out": lambda t: 1 + C3 * (t - 1) ** 3 + C1 * (t - 1) ** 2,
    "back-in-out": lambda t: (
        ((2 * t) ** 2 * ((C2 + 1) * 2 * t - C2)) / 2
        if t < 0.5
        else ((2 * t - 2) ** 2 * ((C2 + 1) * (t * 2 - 2) + C2) + 2) / 2
    ),
    "elastic-in": _penner_elastic_in,
    "elastic-out": _penner_elastic_out,
    "elastic-in-out": _penner_elastic_in_out,
    "bounce-out": _bounce_out,
    "bounce-in": lambda t: 1 - _bounce_out(1 - t),
    "bounce-in-out": lambda t: (
        (1 - _bounce_out(1 - 2 * t)) / 2 if t < 0.5 else (1 + _bounce_out(2 * t - 1)) / 2
    ),
}


def _parent_sine(t: float, k1: float, k2: float) -> float:
    f = 2 * k1 / math.pi + (k2 - k1) + 2 * (1 - k2) / math.pi
    if t < k1:
        return k1 * (2 / math.pi) * (math.sin(math.pi * t / (2 * k1) - math.pi / 2) + 1) / f
    if t < k2:
        return (2 * k1 / math.pi + t - k1) / f
    return (
        2 * k1 / math.pi
        + k2
        - k1
        + (1 - k2) * (2 / math.pi) * math.sin(math.pi * (t - k2) / (2 * (1 - k2)))
    ) / f


def _parent_parabolic(t: float, t1: float, t2: float) -> float:
    v0 = 2 / (1 + t2 - t1)
    if t <= t1:
        return v0 * t * t / (2 * t1)
    if t <= t2:
        return v0 * t1 / 2 + v0 * (t - t1)
    return v0 * t1 / 2 + v0 * (t2 - t1) + v0 * (t - t2) - v0 * (t - t2) ** 2 / (2 * (1 - t2))


def _css_oracle(t: float, x1: float, y1: float, x2: float, y2: float) -> float:
    """y of CSS cubic-bezier at x = t, τ found by scipy brentq (an independent root finder)."""

    def bx(u: float) -> float:
        return 3 * (1 - u) ** 2 * u * x1 + 3 * (1 - u) * u * u * x2 + u**3 - t

    if t <= 0:
        u = 0.0
    elif t >= 1:
        u = 1.0
    else:
        u = brentq(bx, 0.0, 1.0, xtol=1e-18, rtol=4 * np.finfo(float).eps, maxiter=500)
    return 3 * (1 - u) ** 2 * u * y1 + 3 * (1 - u) * u * u * y2 + u**3


# ------------------------------------------------------------------ registry and ends


def test_registry_has_the_issue_names() -> None:
    required = {"linear", "smoothstep", "sine", "sine-constant", "parabolic", "cubic-bezier"}
    for stem in ("quad", "cubic", "quart", "quint", "expo", "circ", "back", "elastic", "bounce"):
        required |= {f"{stem}-in", f"{stem}-out", f"{stem}-in-out"}
    assert required <= set(EASINGS)
    for name in ("back-in", "back-out", "elastic-in-out", "bounce-out"):
        assert EASINGS[name].monotone is False
    assert EASINGS["back-in"].params == {"overshoot": 1.70158}
    assert set(EASINGS["elastic-out"].params) == {"amplitude", "period"}
    assert set(EASINGS["cubic-bezier"].params) == {"x1", "y1", "x2", "y2"}


@pytest.mark.parametrize("name", list(EASINGS))
def test_ends_are_exact(name: str) -> None:
    assert ease(name, 0.0) == 0.0
    assert ease(name, 1.0) == 1.0
    out = ease(name, np.array([0.0, 1.0]))
    assert out.tolist() == [0.0, 1.0]


@pytest.mark.parametrize("name", sorted(CLOSED))
def test_matches_closed_form(name: str) -> None:
    ref = np.array([CLOSED[name](float(t)) for t in T])
    got = ease(name, T)
    np.testing.assert_allclose(got, ref, rtol=0, atol=2e-15)


def test_expo_close_to_penner() -> None:
    """The renormalised expo differs from Penner's 2^(10t−10) by less than 2^-10."""
    penner = np.where(T == 0, 0.0, 2.0 ** (10 * T - 10))
    diff = np.abs(ease("expo-in", T) - penner)
    assert diff.max() < 2.0**-10
    assert diff.max() > 1e-4  # it *is* a different (continuous) function


def test_elastic_and_back_parameters() -> None:
    for a, p in ((1.0, 0.3), (1.5, 0.4), (3.0, 0.2)):
        ref = np.array([_penner_elastic_in(float(t), a, p) for t in T])
        np.testing.assert_allclose(ease("elastic-in", T, amplitude=a, period=p), ref, atol=2e-15)
        ref = np.array([_penner_elastic_out(float(t), a, p) for t in T])
        np.testing.assert_allclose(ease("elastic-out", T, amplitude=a, period=p), ref, atol=2e-15)
        ref = np.array([_penner_elastic_in_out(float(t), a, p) for t in T])
        got = ease("elastic-in-out", T, amplitude=a, period=p)
        np.testing.assert_allclose(got, ref, atol=2e-15)
    c = 3.0
    ref = (c + 1) * T**3 - c * T**2
    np.testing.assert_allclose(ease("back-in", T, overshoot=c), ref, atol=2e-15)
    np.testing.assert_allclose(ease("back-in", T, overshoot=0.0), T**3, atol=2e-15)
    assert is_monotone("back-in", overshoot=0.0)
    assert not is_monotone("back-in")


def test_overshooting_flags_are_true() -> None:
    """Every easing flagged non-monotone really leaves [0, 1] or runs backwards, and every
    monotone-flagged one stays in [0, 1] on a dense grid."""
    for name, e in EASINGS.items():
        y = ease(name, T)
        backwards = bool(np.any(np.diff(y) < -1e-12))
        outside = bool(np.any((y < -1e-12) | (y > 1 + 1e-12)))
        assert e.monotone == (not (backwards or outside)), name


@given(
    name=st.sampled_from([n for n, e in EASINGS.items() if e.monotone]),
    ts=st.lists(st.floats(0.0, 1.0), min_size=2, max_size=40),
)
def test_monotone_where_flagged(name: str, ts: list[float]) -> None:
    t = np.sort(np.array(ts))
    y = ease(name, t)
    assert np.all(np.diff(y) >= -4e-16)
    assert np.all((y >= 0.0) & (y <= 1.0))


# ------------------------------------------------------------------ Parent's two


@given(k1=st.floats(0.01, 0.98), dk=st.floats(0.0, 1.0))
def test_sine_constant_closed_form_and_joins(k1: float, dk: float) -> None:
    k2 = k1 + dk * (0.99 - k1)
    ref = np.array([_parent_sine(float(t), k1, k2) for t in T])
    np.testing.assert_allclose(ease("sine-constant", T, k1=k1, k2=k2), ref, atol=1e-14)
    f = 2 * k1 / math.pi + (k2 - k1) + 2 * (1 - k2) / math.pi
    for j in (k1, k2):  # value and speed continuous at both joins; middle speed 1/f
        lo, hi = np.nextafter(j, 0.0), np.nextafter(j, 1.0)
        v = ease("sine-constant", np.array([lo, j, hi]), k1=k1, k2=k2)
        assert np.ptp(v) < 1e-14
        d = ease_derivative("sine-constant", np.array([lo, j, hi]), k1=k1, k2=k2)
        np.testing.assert_allclose(d, 1 / f, rtol=1e-12)
    assert ease_derivative("sine-constant", 0.0, k1=k1, k2=k2) == 0.0
    assert abs(ease_derivative("sine-constant", 1.0, k1=k1, k2=k2)) < 1e-15


@given(t1=st.floats(0.01, 0.98), dt=st.floats(0.0, 1.0))
def test_parabolic_closed_form_and_joins(t1: float, dt: float) -> None:
    t2 = t1 + dt * (0.99 - t1)
    ref = np.array([_parent_parabolic(float(t), t1, t2) for t in T])
    np.testing.assert_allclose(ease("parabolic", T, t1=t1, t2=t2), ref, atol=1e-14)
    v0 = 2 / (1 + t2 - t1)
    for j in (t1, t2):
        lo, hi = np.nextafter(j, 0.0), np.nextafter(j, 1.0)
        v = ease("parabolic", np.array([lo, j, hi]), t1=t1, t2=t2)
        assert np.ptp(v) < 1e-14
        d = ease_derivative("parabolic", np.array([lo, j, hi]), t1=t1, t2=t2)
        np.testing.assert_allclose(d, v0, rtol=1e-12)
    # constant acceleration v0/t1, then deceleration v0/(1-t2): second differences
    h = 1e-3
    t = np.array([t1 / 2])
    acc = (
        ease("parabolic", t + h, t1=t1, t2=t2)
        - 2 * ease("parabolic", t, t1=t1, t2=t2)
        + ease("parabolic", t - h, t1=t1, t2=t2)
    ) / h**2
    np.testing.assert_allclose(acc, v0 / t1, rtol=1e-5)


# ------------------------------------------------------------------ CSS cubic-bezier


def test_css_ease_reference_value() -> None:
    v = ease("cubic-bezier", 0.5, x1=0.25, y1=0.1, x2=0.25, y2=1.0)
    assert abs(v - 0.8024033875848570) <= 2e-16
    assert abs(ease("cubic-bezier", 0.5) - 0.8024033875848570) <= 2e-16  # CSS `ease` default
    assert abs(_css_oracle(0.5, 0.25, 0.1, 0.25, 1.0) - 0.8024033875848570) <= 2e-16


@given(
    x1=st.floats(0.0, 1.0),
    y1=st.floats(-2.0, 3.0),
    x2=st.floats(0.0, 1.0),
    y2=st.floats(-2.0, 3.0),
    ts=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=8),
)
@example(x1=0.0, y1=0.0, x2=1.0, y2=0.0, ts=[float(np.nextafter(1.0, 0.0))])
@example(x1=1.0, y1=2.0, x2=0.0, y2=0.0, ts=[float(np.nextafter(0.0, 1.0)), 0.5])
def test_cubic_bezier_against_brentq(
    x1: float, y1: float, x2: float, y2: float, ts: list[float]
) -> None:
    t = np.array(ts)
    got = ease("cubic-bezier", t, x1=x1, y1=y1, x2=x2, y2=y2)
    ref = np.array([_css_oracle(float(v), x1, y1, x2, y2) for v in t])
    # Compare to a tolerance scaled by the y range, plus the function's own conditioning:
    # where X'(τ) = 0 (x2 = 1 at t → 1, x1 = 0 at t → 0, ...) y(x) has an infinite slope,
    # so no double implementation can do better than how far y moves over a few ulps of x
    # (at t = 1 − ulp with x2 = 1, y2 = 0 that is ~1e-8).
    scale = 1 + abs(y1) + abs(y2)
    wiggle = np.array([_x_conditioning(float(v), x1, y1, x2, y2) for v in t])
    assert np.all(np.abs(got - ref) <= 5e-14 * scale + wiggle), (got, ref, wiggle)


X_ROUNDING = 8 * np.finfo(float).eps
"""How far a computed X(τ) in [0, 1] may be from the exact value: a few roundings."""


def _x_conditioning(t: float, x1: float, y1: float, x2: float, y2: float) -> float:
    """|y(t + δ) − y(t − δ)| for δ = X_ROUNDING: the error y inherits from x's rounding."""
    lo, hi = max(0.0, t - X_ROUNDING), min(1.0, t + X_ROUNDING)
    return abs(_css_oracle(hi, x1, y1, x2, y2) - _css_oracle(lo, x1, y1, x2, y2))


def test_cubic_bezier_flat_x_derivative() -> None:
    """x1 = 1, x2 = 0 makes X'(½) = 0: Newton alone stalls there, the bisection must not."""
    t = np.linspace(0.0, 1.0, 101)
    got = ease("cubic-bezier", t, x1=1.0, y1=0.0, x2=0.0, y2=1.0)
    ref = np.array([_css_oracle(float(v), 1.0, 0.0, 0.0, 1.0) for v in t])
    np.testing.assert_allclose(got, ref, atol=1e-13)


def test_cubic_bezier_monotone_flag() -> None:
    assert is_monotone("cubic-bezier", x1=0.42, y1=0.0, x2=0.58, y2=1.0)
    assert not is_monotone("cubic-bezier", x1=0.68, y1=-0.55, x2=0.265, y2=1.55)
    y = ease("cubic-bezier", T, x1=0.68, y1=-0.55, x2=0.265, y2=1.55)
    assert y.min() < 0 and y.max() > 1


@given(y1=st.floats(-1.0, 2.0), y2=st.floats(-1.0, 2.0), x1=st.floats(0, 1), x2=st.floats(0, 1))
def test_cubic_bezier_monotone_flag_agrees_with_samples(
    x1: float, y1: float, x2: float, y2: float
) -> None:
    y = ease("cubic-bezier", T, x1=x1, y1=y1, x2=x2, y2=y2)
    if is_monotone("cubic-bezier", x1=x1, y1=y1, x2=x2, y2=y2):
        assert np.all(np.diff(y) >= -1e-13)


# ------------------------------------------------------------------ derivatives


KINKS = {  # easings whose derivative jumps: skip a neighbourhood of these t
    "bounce-out": [1 / 2.75, 2 / 2.75, 2.5 / 2.75],
    "bounce-in": [1 - 1 / 2.75, 1 - 2 / 2.75, 1 - 2.5 / 2.75],
    "bounce-in-out": [(1 + s * k / 2.75) / 2 for k in (1, 2, 2.5) for s in (-1, 1)],
    "circ-in-out": [0.5],
}


@pytest.mark.parametrize("name", list(EASINGS))
def test_derivative_matches_finite_differences(name: str) -> None:
    t = np.linspace(0.01, 0.99, 397)
    joins = [0.5] if name.endswith("-in-out") else []  # second derivative jumps at the join
    for k in KINKS.get(name, []) + joins:
        t = t[np.abs(t - k) > 1e-3]
    h = 1e-6
    fd = (ease(name, t + h) - ease(name, t - h)) / (2 * h)
    d = ease_derivative(name, t)
    np.testing.assert_allclose(d, fd, rtol=1e-6, atol=1e-6 * (1 + np.abs(fd).max()))


def test_derivative_special_points() -> None:
    assert ease_derivative("linear", 0.3) == 1.0
    assert ease_derivative("smoothstep", 0.0) == 0.0
    assert ease_derivative("circ-in", 1.0) == math.inf
    assert ease_derivative("circ-out", 0.0) == math.inf
    # CSS ease-in (.42, 0, 1, 1) at t = 1: X' = Y' = 0; the end tangent is the chord from
    # the first handle (.42, 0) to (1, 1), slope 1/0.58 (the limit Y''/X'')
    d1 = ease_derivative("cubic-bezier", 1.0, x1=0.42, y1=0.0, x2=1.0, y2=1.0)
    assert d1 == pytest.approx(1 / 0.58, rel=1e-14)
    assert ease_derivative("cubic-bezier", 0.0, x1=0.42, y1=0.0, x2=1.0, y2=1.0) == 0.0
    # linear bezier (x = y) has speed 1 everywhere, even where X' = Y' = 0
    d = ease_derivative("cubic-bezier", T, x1=0.3, y1=0.3, x2=0.7, y2=0.7)
    np.testing.assert_allclose(d, 1.0, rtol=1e-9)


# ------------------------------------------------------------------ API shape and errors


def test_shapes_clamping_and_binding() -> None:
    v = ease("quad-in", 0.5)
    assert isinstance(v, float) and v == 0.25
    grid = np.linspace(-1, 2, 12).reshape(3, 4)
    out = ease("quad-in", grid)
    assert out.shape == (3, 4) and out.dtype == np.float64
    np.testing.assert_array_equal(out, np.clip(grid, 0, 1) ** 2)
    f = get_easing("sine-constant", k1=0.1, k2=0.6)
    np.testing.assert_array_equal(f(T), ease("sine-constant", T, k1=0.1, k2=0.6))
    df = get_easing_derivative("parabolic", t1=0.2)
    np.testing.assert_array_equal(df(T), ease_derivative("parabolic", T, t1=0.2))
    assert ease("quad-in", [0.5, 1.5]).tolist() == [0.25, 1.0]


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: ease("quad-inn", 0.5), "did you mean 'quad-in'"),
        (lambda: ease("smothstep", 0.5), "smoothstep"),
        (lambda: ease("sine-constant", 0.5, k1=0.8, k2=0.3), "k1 <= k2"),
        (lambda: ease("sine-constant", 0.5, k1=0.0), "0 < k1"),
        (lambda: ease("parabolic", 0.5, t1=0.5, t2=1.0), "t2 < 1"),
        (lambda: ease("cubic-bezier", 0.5, x1=1.2), "x1=1.2 is outside [0, 1]"),
        (lambda: ease("cubic-bezier", 0.5, x2=-0.1), "x2"),
        (lambda: ease("cubic-bezier", 0.5, z=1), "accepted: x1, y1, x2, y2"),
        (lambda: ease("linear", 0.5, k1=0.3), "accepted: none"),
        (lambda: ease("back-in", 0.5, overshoot=-1), "overshoot"),
        (lambda: ease("elastic-out", 0.5, amplitude=0.5), "amplitude"),
        (lambda: ease("elastic-out", 0.5, period=0.0), "period"),
        (lambda: ease("quad-in", float("nan")), "NaN"),
        (lambda: ease("quad-in", "fast"), "number"),
        (lambda: ease("cubic-bezier", 0.5, y1=float("inf")), "finite"),
        (lambda: ease("cubic-bezier", 0.5, y1="a"), "not a number"),  # type: ignore[call-overload]
        (lambda: get_easing("nope"), "unknown easing"),
    ],
)
def test_errors_are_clear(call: object, needle: str) -> None:
    with pytest.raises(EasingError, match=None) as info:
        call()  # type: ignore[operator]
    assert needle in str(info.value)
    assert isinstance(info.value, AnimError) and isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("typed", "first"),
    [("easeInOut", ["sine-in-out", "quad-in-out", "cubic-in-out"]),
     ("ease-in-out", ["sine-in-out", "quad-in-out", "cubic-in-out"]),
     ("easeOut", ["sine-out", "quad-out", "cubic-out"]),
     ("easeInOutSine", ["sine-in-out"]), ("easeOutBounce", ["bounce-out"]),
     ("easeInQuad", ["quad-in"]), ("easeInOutCubic", ["cubic-in-out"])],
)
def test_did_you_mean_reads_easings_net_camel_case(typed: str, first: list[str]) -> None:
    """The names easings.net and CSS use map to ours before any spelling distance (which
    offered elastic-in-out for "easeInOut")."""
    with pytest.raises(EasingError) as info:
        ease(typed, 0.5)
    hint = str(info.value).split("; did you mean ", 1)[1].split("?", 1)[0]
    assert hint == " or ".join(repr(n) for n in first)


@pytest.mark.parametrize("name", sorted(EASINGS))
def test_per_frame_kernels_equal_the_checked_easing_bit_for_bit(name: str) -> None:
    """get_easing_kernels skips pinning the ends where the easing already gives exactly +0
    and 1 there: on clamped times (the ends, ±0 and one ulp inside included) its values and
    slopes are the checked get_easing's / get_easing_derivative's, bit for bit."""
    t = np.concatenate([[-0.0, 0.0, 1.0, 5e-324, np.nextafter(1.0, 0.0)], T])
    value, slope = get_easing_kernels(name)
    want = np.asarray(get_easing(name)(t))
    got = value(t)
    assert np.array_equal(got, want)
    assert not np.signbit(got[:2]).any() and got[2] == 1.0
    assert np.array_equal(slope(t), np.asarray(get_easing_derivative(name)(t)), equal_nan=True)
