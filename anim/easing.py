"""Easing: named distance-time functions s(t) on [0, 1], with s(0) = 0 and s(1) = 1 exactly.

An easing is the animator's speed control: clock time (normalised to [0, 1]) in, fraction
of the distance travelled out. Every easing is a plain vectorised function of `t` and its
parameters (manim's rate_functions style) registered in `EASINGS` together with its exact
derivative (for speed read-outs), its default parameters, a validator and a flag saying
whether it is monotone or overshoots/turns back (back, elastic, bounce).

Formulas: Penner's set as on easings.net (quad ... circ, back, elastic, bounce; in/out/in-out),
Parent's sine with a constant-speed middle and constant acceleration (Computer Animation,
ch. 3), CSS cubic-bezier solved to full double precision.

Two documented departures from Penner's originals, both so curves stay continuous:
`expo-*` is renormalised, (2^(10t) − 1)/1023 instead of 2^(10t − 10) (differs by < 1e-3);
`elastic-*` keeps Penner's formula, whose end values are off by up to 2^-10·amplitude, and
pins s(0) = 0 and s(1) = 1 as Penner's code does.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.errors import EasingError

FloatArray = NDArray[np.float64]
EaseFunc = Callable[..., FloatArray]
Validator = Callable[[Mapping[str, float]], None]

__all__ = [
    "EASINGS",
    "Easing",
    "ease",
    "ease_derivative",
    "easing_names",
    "get_easing",
    "get_easing_derivative",
    "get_easing_kernels",
    "is_monotone",
    "suggest_easings",
]


@dataclass(frozen=True)
class Easing:
    """One registered easing: value function, exact derivative, defaults and a monotone flag.

    `func(t, **params)` and `derivative(t, **params)` take an array t already clamped to
    [0, 1]; `monotone` is the flag for the default parameters (`is_monotone` evaluates it for
    given parameters, which matters for cubic-bezier and back).
    """

    name: str
    func: EaseFunc
    monotone: bool
    params: dict[str, float] = field(default_factory=dict)
    derivative: EaseFunc | None = None
    validate: Validator | None = None
    monotone_for: Callable[[Mapping[str, float]], bool] | None = None
    description: str = ""


# --------------------------------------------------------------------------- basic shapes


def linear(t: FloatArray) -> FloatArray:
    """s = t: constant speed."""
    return t.copy()


def _d_linear(t: FloatArray) -> FloatArray:
    return np.ones_like(t)


def smoothstep(t: FloatArray) -> FloatArray:
    """s = 3t² − 2t³: zero speed at both ends."""
    return t * t * (3.0 - 2.0 * t)


def _d_smoothstep(t: FloatArray) -> FloatArray:
    return 6.0 * t * (1.0 - t)


def sine(t: FloatArray) -> FloatArray:
    """s = (1 − cos πt)/2 = (sin(πt − π/2) + 1)/2: the lecture's sine ease-in/ease-out."""
    return 0.5 * (1.0 - np.cos(np.pi * t))


def _d_sine(t: FloatArray) -> FloatArray:
    return 0.5 * np.pi * np.sin(np.pi * t)


def sine_in(t: FloatArray) -> FloatArray:
    """s = 1 − cos(πt/2): ease in only (Penner sine-in)."""
    return 1.0 - np.cos(0.5 * np.pi * t)


def _d_sine_in(t: FloatArray) -> FloatArray:
    return 0.5 * np.pi * np.sin(0.5 * np.pi * t)


def sine_out(t: FloatArray) -> FloatArray:
    """s = sin(πt/2): ease out only (Penner sine-out)."""
    return np.sin(0.5 * np.pi * t)


def _d_sine_out(t: FloatArray) -> FloatArray:
    return 0.5 * np.pi * np.cos(0.5 * np.pi * t)


# --------------------------------------------------------------------------- Parent's two


def _check_pair(name: str, a_name: str, b_name: str) -> Validator:
    """Validator for Parent's (a, b) with 0 < a ≤ b < 1."""

    def check(p: Mapping[str, float]) -> None:
        a, b = p[a_name], p[b_name]
        if not (0.0 < a <= b < 1.0):
            raise EasingError(
                f"easing {name!r}: need 0 < {a_name} <= {b_name} < 1, got "
                f"{a_name}={a!r}, {b_name}={b!r}"
            )

    return check


def sine_constant(t: FloatArray, k1: float = 0.25, k2: float = 0.75) -> FloatArray:
    """Parent's sine ease-in on [0, k1], constant speed on [k1, k2], sine ease-out after."""
    f = 2.0 * k1 / np.pi + (k2 - k1) + 2.0 * (1.0 - k2) / np.pi
    ts = np.minimum(t, k1)
    te = np.maximum(t, k2)
    s_in = k1 * (2.0 / np.pi) * (np.sin(np.pi * ts / (2.0 * k1) - np.pi / 2.0) + 1.0)
    s_mid = 2.0 * k1 / np.pi + t - k1
    s_out = (
        2.0 * k1 / np.pi
        + (k2 - k1)
        + (1.0 - k2) * (2.0 / np.pi) * np.sin(np.pi * (te - k2) / (2.0 * (1.0 - k2)))
    )
    return np.where(t < k1, s_in, np.where(t < k2, s_mid, s_out)) / f


def _d_sine_constant(t: FloatArray, k1: float = 0.25, k2: float = 0.75) -> FloatArray:
    f = 2.0 * k1 / np.pi + (k2 - k1) + 2.0 * (1.0 - k2) / np.pi
    ts = np.minimum(t, k1)
    te = np.maximum(t, k2)
    v_in = np.sin(np.pi * ts / (2.0 * k1))
    v_out = np.cos(np.pi * (te - k2) / (2.0 * (1.0 - k2)))
    return np.where(t < k1, v_in, np.where(t < k2, 1.0, v_out)) / f


def parabolic(t: FloatArray, t1: float = 0.25, t2: float = 0.75) -> FloatArray:
    """Parent's constant acceleration on [0, t1], constant speed, constant deceleration."""
    v0 = 2.0 / (1.0 + t2 - t1)
    s_acc = v0 * t * t / (2.0 * t1)
    s_mid = v0 * t1 / 2.0 + v0 * (t - t1)
    d = t - t2
    s_dec = v0 * t1 / 2.0 + v0 * (t2 - t1) + v0 * d - v0 * d * d / (2.0 * (1.0 - t2))
    return np.where(t <= t1, s_acc, np.where(t <= t2, s_mid, s_dec))


def _d_parabolic(t: FloatArray, t1: float = 0.25, t2: float = 0.75) -> FloatArray:
    v0 = 2.0 / (1.0 + t2 - t1)
    return np.where(t <= t1, v0 * t / t1, np.where(t <= t2, v0, v0 * (1.0 - t) / (1.0 - t2)))


# --------------------------------------------------------------------------- CSS cubic-bezier


def _check_bezier(p: Mapping[str, float]) -> None:
    for k in ("x1", "x2"):
        if not 0.0 <= p[k] <= 1.0:
            raise EasingError(
                f"easing 'cubic-bezier': {k}={p[k]!r} is outside [0, 1]; CSS requires the "
                "x coordinates of both handles in [0, 1] (y1, y2 may be any finite number)"
            )


def _bez(t: FloatArray, a: float, b: float) -> FloatArray:
    """1-D cubic Bézier with control values 0, a, b, 1."""
    mt = 1.0 - t
    return 3.0 * mt * mt * t * a + 3.0 * mt * t * t * b + t * t * t


def _dbez(t: FloatArray, a: float, b: float) -> FloatArray:
    mt = 1.0 - t
    return 3.0 * mt * mt * a + 6.0 * mt * t * (b - a) + 3.0 * t * t * (1.0 - b)


def _ddbez(t: FloatArray, a: float, b: float) -> FloatArray:
    return 6.0 * (1.0 - t) * (b - 2.0 * a) + 6.0 * t * (1.0 - 2.0 * b + a)


def _bezier_solve(x: FloatArray, x1: float, x2: float) -> FloatArray:
    """Bézier parameter τ with X(τ) = x, to full double precision.

    Newton from τ = x, safeguarded by a bracket [lo, hi] that every evaluation shrinks;
    a step leaving the bracket (flat X', e.g. x1 = 1, x2 = 0) becomes a bisection. Runs
    until the bracket or the step is at the rounding level — not the 1e-6/1e-7 tolerances
    browsers use.
    """
    tau = x.copy()
    lo = np.zeros_like(x)
    hi = np.ones_like(x)
    active = np.ones(x.shape, dtype=bool)
    for _ in range(200):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            break
        tt, xx = tau[idx], x[idx]
        f = _bez(tt, x1, x2) - xx
        below = f < 0.0
        lo_i = np.where(below, tt, lo[idx])
        hi_i = np.where(below, hi[idx], tt)
        d = _dbez(tt, x1, x2)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = tt - f / d
        ok = np.isfinite(newton) & (newton > lo_i) & (newton < hi_i)
        nxt = np.where(ok, newton, 0.5 * (lo_i + hi_i))
        done = (f == 0.0) | (np.abs(nxt - tt) <= 2e-16) | (hi_i - lo_i <= 4e-16)
        tau[idx] = np.where(f == 0.0, tt, nxt)
        lo[idx], hi[idx] = lo_i, hi_i
        active[idx[done]] = False
    return tau


def cubic_bezier(
    t: FloatArray, x1: float = 0.25, y1: float = 0.1, x2: float = 0.25, y2: float = 1.0
) -> FloatArray:
    """CSS cubic-bezier(x1, y1, x2, y2): y at the Bézier parameter whose x equals t."""
    return _bez(_bezier_solve(t, x1, x2), y1, y2)


def _d_cubic_bezier(
    t: FloatArray, x1: float = 0.25, y1: float = 0.1, x2: float = 0.25, y2: float = 1.0
) -> FloatArray:
    """dy/dx = Y'(τ)/X'(τ); where X' = 0 exactly, the limit Y''/X'' (L'Hôpital)."""
    tau = _bezier_solve(t, x1, x2)
    dx, dy = _dbez(tau, x1, x2), _dbez(tau, y1, y2)
    ddx, ddy = _ddbez(tau, x1, x2), _ddbez(tau, y1, y2)
    with np.errstate(divide="ignore", invalid="ignore"):
        first = dy / dx
        second = np.where(dy == 0.0, ddy / ddx, np.copysign(np.inf, dy))
    return np.where(dx != 0.0, first, second)


def _bezier_monotone(p: Mapping[str, float]) -> bool:
    """Y(τ) non-decreasing on [0, 1]: the quadratic Y'(τ) is ≥ 0 at the ends and the vertex."""
    y1, y2 = p["y1"], p["y2"]
    a, b, c = y1, y2 - y1, 1.0 - y2  # Bernstein coefficients of Y'/3
    cand = [0.0, 1.0]
    denom = a - 2.0 * b + c
    if denom != 0.0:
        v = (a - b) / denom
        if 0.0 < v < 1.0:
            cand.append(v)
    vals = _dbez(np.array(cand), y1, y2)
    return bool(np.all(vals >= -1e-15))


# --------------------------------------------------------------------------- Penner set


# Penner builds each family from one motion, `in` (or, for bounce, `out`): the other is the
# same motion played backwards, out(t) = 1 − in(1 − t), and in-out plays in over the first
# half of the time and out over the second, each squeezed to half the distance. The three
# helpers below are that construction, written once, for values and derivatives alike.

EasePair = tuple[EaseFunc, EaseFunc]  # (s(t, **params), ds/dt(t, **params))


def _reverse(pair: EasePair, doc: str) -> EasePair:
    """The motion played backwards: 1 − f(1 − t), with derivative f'(1 − t)."""
    f0, d0 = pair

    def f(t: FloatArray, **p: float) -> FloatArray:
        return 1.0 - f0(1.0 - t, **p)

    def d(t: FloatArray, **p: float) -> FloatArray:
        return d0(1.0 - t, **p)

    f.__doc__ = doc
    return f, d


def _in_out(ease_in: EasePair, ease_out: EasePair, doc: str) -> EasePair:
    """`in` over the first half of the time and distance, `out` over the second."""
    fi, di = ease_in
    fo, do = ease_out

    def f(t: FloatArray, **p: float) -> FloatArray:
        return np.where(t < 0.5, fi(2.0 * t, **p) / 2.0, (1.0 + fo(2.0 * t - 1.0, **p)) / 2.0)

    def d(t: FloatArray, **p: float) -> FloatArray:
        return np.where(t < 0.5, di(2.0 * t, **p), do(2.0 * t - 1.0, **p))

    f.__doc__ = doc
    return f, d


def _penner(
    stem: str,
    ease_in: EasePair | None = None,
    ease_out: EasePair | None = None,
    in_out_doc: str | None = None,
) -> dict[str, EasePair]:
    """`{stem}-in`, `-out`, `-in-out` from the one or two motions given (the missing one is
    the other reversed)."""
    if ease_out is None:
        assert ease_in is not None
        ease_out = _reverse(ease_in, f"Penner {stem}-out: 1 − {stem}-in(1 − t).")
    if ease_in is None:
        ease_in = _reverse(ease_out, f"Penner {stem}-in: 1 − {stem}-out(1 − t).")
    doc = in_out_doc or f"Penner {stem}-in-out: {stem}-in, then {stem}-out, half the time each."
    return {"in": ease_in, "out": ease_out, "in-out": _in_out(ease_in, ease_out, doc)}


def _power(n: int, stem: str) -> EasePair:
    def f(t: FloatArray) -> FloatArray:
        return t**n

    def d(t: FloatArray) -> FloatArray:
        return n * t ** (n - 1)

    f.__doc__ = f"Penner {stem}-in: t^{n}."
    return f, d


_EXPO_K = 10.0 * math.log(2.0)
_EXPO_N = 2.0**10 - 1.0


def expo_in(t: FloatArray) -> FloatArray:
    """(2^(10t) − 1)/1023: Penner's expo renormalised so it is continuous at both ends."""
    return np.expm1(_EXPO_K * t) / _EXPO_N


def _d_expo_in(t: FloatArray) -> FloatArray:
    return _EXPO_K * np.exp(_EXPO_K * t) / _EXPO_N


def circ_in(t: FloatArray) -> FloatArray:
    """1 − √(1 − t²): a quarter circle; speed is infinite at t = 1 (circ-in-out: at t = 1/2)."""
    return 1.0 - np.sqrt(np.maximum(1.0 - t * t, 0.0))


def _d_circ_in(t: FloatArray) -> FloatArray:
    r = np.sqrt(np.maximum(1.0 - t * t, 0.0))
    with np.errstate(divide="ignore"):
        return np.where(r > 0.0, t / np.where(r > 0.0, r, 1.0), np.inf)


def _check_overshoot(name: str) -> Validator:
    def check(p: Mapping[str, float]) -> None:
        if p["overshoot"] < 0.0:
            raise EasingError(
                f"easing {name!r}: overshoot={p['overshoot']!r} must be >= 0 "
                "(0 gives a plain cubic, Penner's default is 1.70158)"
            )

    return check


def back_in(t: FloatArray, overshoot: float = 1.70158) -> FloatArray:
    """(c+1)t³ − c t²: pulls back below 0 before going (Penner back-in, c = overshoot)."""
    return (overshoot + 1.0) * t**3 - overshoot * t * t


def _d_back_in(t: FloatArray, overshoot: float = 1.70158) -> FloatArray:
    return 3.0 * (overshoot + 1.0) * t * t - 2.0 * overshoot * t


def _back_in_out(plain: EasePair) -> EasePair:
    """Penner's back-in-out: the plain in-out construction with overshoot·1.525."""
    f0, d0 = plain

    def f(t: FloatArray, overshoot: float = 1.70158) -> FloatArray:
        return f0(t, overshoot=overshoot * 1.525)

    def d(t: FloatArray, overshoot: float = 1.70158) -> FloatArray:
        return d0(t, overshoot=overshoot * 1.525)

    f.__doc__ = "Penner back-in-out: both halves with overshoot·1.525, as in his code."
    return f, d


def _check_elastic(name: str) -> Validator:
    def check(p: Mapping[str, float]) -> None:
        if p["amplitude"] < 1.0:
            raise EasingError(
                f"easing {name!r}: amplitude={p['amplitude']!r} must be >= 1 "
                "(Penner's code silently replaces smaller values by 1)"
            )
        if p["period"] <= 0.0:
            raise EasingError(
                f"easing {name!r}: period={p['period']!r} must be > 0 (Penner uses 0.3, "
                "0.45 for in-out)"
            )

    return check


def _elastic_phase(amplitude: float, period: float) -> float:
    return period / (2.0 * np.pi) * math.asin(1.0 / amplitude)


def elastic_in(t: FloatArray, amplitude: float = 1.0, period: float = 0.3) -> FloatArray:
    """Penner elastic-in: −a·2^(10(t−1))·sin((t − 1 − σ)·2π/p), pinned to 0 at t = 0."""
    sg = _elastic_phase(amplitude, period)
    w = 2.0 * np.pi / period
    v = -amplitude * np.exp2(10.0 * (t - 1.0)) * np.sin((t - 1.0 - sg) * w)
    return np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, v))


def _d_elastic_in(t: FloatArray, amplitude: float = 1.0, period: float = 0.3) -> FloatArray:
    sg = _elastic_phase(amplitude, period)
    w = 2.0 * np.pi / period
    env = amplitude * np.exp2(10.0 * (t - 1.0))
    ph = (t - 1.0 - sg) * w
    return -env * (_EXPO_K * np.sin(ph) + w * np.cos(ph))


def elastic_out(t: FloatArray, amplitude: float = 1.0, period: float = 0.3) -> FloatArray:
    """Penner elastic-out: 1 + a·2^(−10t)·sin((t − σ)·2π/p), springs past 1 and rings down.

    Penner's own formula, not elastic-in reversed (that would ring with the other phase).
    """
    sg = _elastic_phase(amplitude, period)
    v = 1.0 + amplitude * np.exp2(-10.0 * t) * np.sin((t - sg) * (2.0 * np.pi / period))
    return np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, v))


def _d_elastic_out(t: FloatArray, amplitude: float = 1.0, period: float = 0.3) -> FloatArray:
    sg = _elastic_phase(amplitude, period)
    w = 2.0 * np.pi / period
    ph = (t - sg) * w
    return amplitude * np.exp2(-10.0 * t) * (w * np.cos(ph) - _EXPO_K * np.sin(ph))


_B_N = 7.5625
_B_D = 2.75
_B_EDGES = np.array([1.0, 2.0, 2.5]) / _B_D  # where the ball's 4 arcs meet
_B_CENTRES = np.array([0.0, 1.5, 2.25, 2.625]) / _B_D  # each arc's centre in t
_B_FLOORS = np.array([0.0, 0.75, 0.9375, 0.984375])  # each arc's value at its centre


def _bounce_arc(t: FloatArray) -> NDArray[np.intp]:
    """Which of the ball's 4 parabolic arcs each t falls in (0 … 3)."""
    return np.searchsorted(_B_EDGES, t, side="right")


def bounce_out(t: FloatArray) -> FloatArray:
    """Penner bounce-out: four parabolic arcs touching 1 (ball dropped on the floor)."""
    arc = _bounce_arc(t)
    d = t - _B_CENTRES[arc]
    return _B_N * d * d + _B_FLOORS[arc]


def _d_bounce_out(t: FloatArray) -> FloatArray:
    return 2.0 * _B_N * (t - _B_CENTRES[_bounce_arc(t)])


def _penner_set() -> dict[str, tuple[EaseFunc, EaseFunc, bool]]:
    """Every Penner easing by registry name: (value, derivative, monotone)."""
    out: dict[str, tuple[EaseFunc, EaseFunc, bool]] = {}
    families = {stem: _penner(stem, _power(n, stem))
                for n, stem in ((2, "quad"), (3, "cubic"), (4, "quart"), (5, "quint"))}
    families["expo"] = _penner("expo", (expo_in, _d_expo_in))
    families["circ"] = _penner("circ", (circ_in, _d_circ_in))
    back = _penner("back", (back_in, _d_back_in))
    families["back"] = {**back, "in-out": _back_in_out(back["in-out"])}
    families["elastic"] = _penner(
        "elastic", (elastic_in, _d_elastic_in), (elastic_out, _d_elastic_out),
        "Penner elastic-in-out: his in and out formulas, each over half the time.")
    families["bounce"] = _penner("bounce", ease_out=(bounce_out, _d_bounce_out))
    for stem, fam in families.items():
        for kind, (f, d) in fam.items():
            out[f"{stem}-{kind}"] = (f, d, stem not in ("back", "elastic", "bounce"))
    return out


# --------------------------------------------------------------------------- registry


def _build_registry() -> dict[str, Easing]:
    reg: dict[str, Easing] = {}

    def add(
        name: str,
        func: EaseFunc,
        deriv: EaseFunc,
        monotone: bool,
        params: dict[str, float] | None = None,
        validate: Validator | None = None,
        monotone_for: Callable[[Mapping[str, float]], bool] | None = None,
    ) -> None:
        reg[name] = Easing(
            name=name,
            func=func,
            monotone=monotone,
            params=dict(params or {}),
            derivative=deriv,
            validate=validate,
            monotone_for=monotone_for,
            description=(func.__doc__ or "").strip().splitlines()[0],
        )

    add("linear", linear, _d_linear, True)
    add("smoothstep", smoothstep, _d_smoothstep, True)
    add("sine", sine, _d_sine, True)
    add("sine-in", sine_in, _d_sine_in, True)
    add("sine-out", sine_out, _d_sine_out, True)
    add("sine-in-out", sine, _d_sine, True)
    add(
        "sine-constant",
        sine_constant,
        _d_sine_constant,
        True,
        {"k1": 0.25, "k2": 0.75},
        _check_pair("sine-constant", "k1", "k2"),
    )
    add(
        "parabolic",
        parabolic,
        _d_parabolic,
        True,
        {"t1": 0.25, "t2": 0.75},
        _check_pair("parabolic", "t1", "t2"),
    )
    add(
        "cubic-bezier",
        cubic_bezier,
        _d_cubic_bezier,
        True,
        {"x1": 0.25, "y1": 0.1, "x2": 0.25, "y2": 1.0},
        _check_bezier,
        _bezier_monotone,
    )
    for name, (f, d, monotone) in _penner_set().items():
        stem, kind = name.split("-", 1)
        if stem == "back":
            add(name, f, d, monotone, {"overshoot": 1.70158}, _check_overshoot(name),
                lambda p: p["overshoot"] == 0.0)
        elif stem == "elastic":
            period = 0.45 if kind == "in-out" else 0.3
            add(name, f, d, monotone, {"amplitude": 1.0, "period": period}, _check_elastic(name))
        else:
            add(name, f, d, monotone)
    return reg


EASINGS: dict[str, Easing] = _build_registry()


def easing_names() -> tuple[str, ...]:
    """All registered names, in registry order."""
    return tuple(EASINGS)


_EASINGS_NET = re.compile(r"ease(inout|in|out)?([a-z]*)")
_DIRECTIONS = {"inout": "in-out", "in": "in", "out": "out"}
COMMON_FAMILIES = ("sine", "quad", "cubic")
"""What a family-less "easeInOut" most likely meant, most common first (easings.net)."""


def suggest_easings(name: str) -> list[str]:
    """Closest known names: easings.net / CSS spellings first ("easeInOutSine" →
    sine-in-out; "easeInOut", "ease-in-out" → sine-, quad-, cubic-in-out), else by spelling."""
    flat = re.sub(r"[-_\s]", "", name.lower())
    m = _EASINGS_NET.fullmatch(flat)
    if m and m[1]:
        way = _DIRECTIONS[m[1]]
        exact = f"{m[2]}-{way}"
        if exact in EASINGS:
            return [exact]
        if not m[2]:
            return [f"{family}-{way}" for family in COMMON_FAMILIES]
    return difflib.get_close_matches(name, EASINGS, n=3, cutoff=0.5)


def _lookup(name: str) -> Easing:
    if not isinstance(name, str) or name not in EASINGS:
        close = suggest_easings(str(name))
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise EasingError(f"unknown easing {name!r}{hint} (known: {', '.join(EASINGS)})")
    return EASINGS[name]


def _resolve(easing: Easing, params: Mapping[str, Any]) -> dict[str, float]:
    """Defaults overlaid with `params`, each checked to be a known, finite real number."""
    unknown = sorted(set(params) - set(easing.params))
    if unknown:
        accepted = ", ".join(easing.params) if easing.params else "none"
        raise EasingError(
            f"easing {easing.name!r} has no parameter {', '.join(map(repr, unknown))} "
            f"(accepted: {accepted})"
        )
    out = dict(easing.params)
    for k, v in params.items():
        try:
            fv = float(v)
        except (TypeError, ValueError):
            raise EasingError(
                f"easing {easing.name!r}: parameter {k}={v!r} is not a number"
            ) from None
        if not math.isfinite(fv):
            raise EasingError(f"easing {easing.name!r}: parameter {k}={v!r} must be finite")
        out[k] = fv
    if easing.validate is not None:
        easing.validate(out)
    return out


def _as_time(t: ArrayLike, name: str) -> tuple[FloatArray, bool]:
    try:
        arr = np.asarray(t, dtype=np.float64)
    except (TypeError, ValueError):
        raise EasingError(
            f"easing {name!r}: time must be a number or an array of numbers, got {t!r}"
        ) from None
    if np.isnan(arr).any():
        raise EasingError(f"easing {name!r}: time contains NaN")
    scalar = arr.ndim == 0
    return np.clip(arr.reshape(-1) if scalar else arr, 0.0, 1.0), scalar


def _apply(
    func: EaseFunc, t: FloatArray, scalar: bool, params: dict[str, float], pin: bool
) -> float | FloatArray:
    shape = t.shape
    flat = t.reshape(-1)
    y = np.asarray(func(flat, **params), dtype=np.float64)
    if pin:
        y = np.where(flat <= 0.0, 0.0, np.where(flat >= 1.0, 1.0, y))
    if scalar:
        return float(y[0])
    return y.reshape(shape)


@overload
def ease(name: str, t: float, **params: float) -> float: ...
@overload
def ease(name: str, t: NDArray[Any] | list[float], **params: float) -> FloatArray: ...
@overload
def ease(name: str, t: ArrayLike, **params: float) -> float | FloatArray: ...
def ease(name: str, t: ArrayLike, **params: float) -> float | FloatArray:
    """Fraction of distance at normalised time t (clamped to [0, 1]); float in → float out."""
    return get_easing(name, **params)(t)


@overload
def ease_derivative(name: str, t: float, **params: float) -> float: ...
@overload
def ease_derivative(name: str, t: NDArray[Any] | list[float], **params: float) -> FloatArray: ...
@overload
def ease_derivative(name: str, t: ArrayLike, **params: float) -> float | FloatArray: ...
def ease_derivative(name: str, t: ArrayLike, **params: float) -> float | FloatArray:
    """ds/dt, analytic, at normalised time t (clamped to [0, 1]); the speed read-out's factor.

    One-sided at the ends; where an easing has a kink (bounce, the in-out joins of circ)
    the value of the right-hand piece; +inf where the speed is infinite (circ).
    """
    return get_easing_derivative(name, **params)(t)


def get_easing(name: str, **params: float) -> Callable[[ArrayLike], float | FloatArray]:
    """The easing `name` with validated parameters bound: `f(t)` like `ease(name, t, ...)`."""
    e = _lookup(name)
    p = _resolve(e, params)

    def bound(t: ArrayLike) -> float | FloatArray:
        tt, scalar = _as_time(t, name)
        return _apply(e.func, tt, scalar, p, pin=True)

    bound.__name__ = f"ease_{name.replace('-', '_')}"
    bound.__doc__ = f"{name} easing with {p or 'no parameters'}."
    return bound


def get_easing_derivative(name: str, **params: float) -> Callable[[ArrayLike], float | FloatArray]:
    """Like `get_easing`, for the analytic derivative ds/dt."""
    e = _lookup(name)
    p = _resolve(e, params)
    assert e.derivative is not None
    deriv = e.derivative

    def bound(t: ArrayLike) -> float | FloatArray:
        tt, scalar = _as_time(t, name)
        return _apply(deriv, tt, scalar, p, pin=False)

    return bound


def _pins_itself(func: EaseFunc, params: dict[str, float]) -> bool:
    """Whether `func` (elementwise, as every easing here is) gives exactly +0 at ±0 and 1 at
    1: then pinning the ends of times already clamped to [0, 1] changes nothing."""
    y = np.asarray(func(np.array([-0.0, 0.0, 1.0]), **params), dtype=np.float64)
    return bool(y[0] == 0.0 and y[1] == 0.0 and not np.signbit(y[:2]).any() and y[2] == 1.0)


def get_easing_kernels(name: str, **params: float
                       ) -> tuple[Callable[[FloatArray], FloatArray],
                                  Callable[[FloatArray], FloatArray]]:
    """The easing and its derivative, parameters validated once, for 1-D arrays the caller
    has already checked and clamped to [0, 1] (the per-frame path): the functions
    `get_easing` / `get_easing_derivative` apply, without their per-call input checks."""
    e = _lookup(name)
    p = _resolve(e, params)
    assert e.derivative is not None
    deriv = e.derivative

    pin = not _pins_itself(e.func, p)

    def value(t: FloatArray) -> FloatArray:
        return np.asarray(_apply(e.func, t, False, p, pin=pin))

    def slope(t: FloatArray) -> FloatArray:
        return np.asarray(_apply(deriv, t, False, p, pin=False))

    return value, slope


def is_monotone(name: str, **params: float) -> bool:
    """Whether `name` with these parameters never runs backwards or overshoots [0, 1]."""
    e = _lookup(name)
    p = _resolve(e, params)
    if e.monotone_for is not None:
        return e.monotone_for(p)
    return e.monotone
