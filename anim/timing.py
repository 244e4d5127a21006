"""Clock time → track time → curve parameter: loop modes, key intervals, monotone cubics, easing.

Everything here is vectorised over many objects at once: per-object data are arrays with a
leading object axis O (key tables padded with +inf), times have shape (T,), results (T, O).
One track is simply the case O = 1, so a single track and a 100-object scene share one code path.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim import scene_schema
from anim.errors import TrackError
from anim.ragged import RaggedTable

F64 = NDArray[np.float64]
LOOP_MODES = scene_schema.LOOPS
TIMING_MODES = scene_schema.TIMINGS
# Timings that work key interval by key interval (per-key easing applies) vs over the whole track.
INTERVAL_TIMINGS = ("keys", "keys-cubic", "arclength-keys")

EaseFn = Callable[[F64], "F64 | float"]


def clip(x: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> NDArray[Any]:
    """np.clip as two ufunc calls (np.clip's wrapper costs more than the work on small arrays)."""
    return np.minimum(np.maximum(x, lo), hi)


def loop_code(mode: str) -> int:
    """0 once, 1 loop, 2 ping-pong; TrackError for anything else."""
    try:
        return LOOP_MODES.index(mode)
    except ValueError:
        raise TrackError(f"loop mode {mode!r} is not one of {', '.join(LOOP_MODES)}") from None


def check_times(times: ArrayLike, what: str = "times") -> F64:
    """Clock times as a finite float64 1-D array (scalars become shape (1,))."""
    try:
        t = np.asarray(times, dtype=np.float64)
    except (TypeError, ValueError):
        raise TrackError(f"{what} must be numbers, got {type(times).__name__}") from None
    t = np.atleast_1d(t)
    if t.ndim != 1:
        raise TrackError(f"{what} must be a scalar or a 1-D array, got shape {t.shape}")
    if not np.isfinite(t).all():
        raise TrackError(f"{what} must be finite, found NaN or inf")
    return t


def check_time(t: ArrayLike, what: str = "t") -> F64:
    """`check_times` of one clock time, as shape (1,): a plain float (the per-frame call) is
    checked without numpy's array machinery, anything else by `check_times`."""
    if type(t) is float:
        if not math.isfinite(t):
            raise TrackError(f"{what} must be finite, found NaN or inf")
        return np.array([t], dtype=np.float64)
    return check_times(t, what)


def wrap_time(t: F64, t0: F64, t1: F64, rate: F64, loop: NDArray[np.int_]) -> tuple[F64, F64]:
    """Map clock times (T,) to each object's track time (T, O) and d(track time)/d(clock).

    Track time is `t · rate`; `once` holds the first/last pose outside [t0, t1], `loop` wraps
    with period t1 − t0, `ping-pong` runs forward then backward (period 2·(t1 − t0)).
    A caller mapping times every frame builds the `LoopTable` once instead.
    """
    return LoopTable(t0, t1, rate, loop).wrap(t)


class LoopTable:
    """The objects' periods, rates and loop modes, with what `wrap` needs of them computed
    once (periods, the loop codes present, each code's objects): built per scene change,
    applied per frame."""

    def __init__(self, t0: F64, t1: F64, rate: F64, loop: NDArray[np.int_]) -> None:
        self.t0 = np.asarray(t0, dtype=np.float64)
        self.t1 = np.asarray(t1, dtype=np.float64)
        self.rate = np.asarray(rate, dtype=np.float64)
        code = np.asarray(loop)
        self.period = self.t1 - self.t0
        self.period2 = 2.0 * self.period
        self.neg_rate = -self.rate
        present = sorted(set(code.reshape(-1).tolist()))
        self.first = present[0]
        self.others = [(c, code == c) for c in present[1:]]  # mixed modes: picked per object

    def wrap(self, t: F64) -> tuple[F64, F64]:
        """Track time (T, O) and its clock rate at clock times (T,) (see `wrap_time`)."""
        x = t[:, None] * self.rate
        tw, dtw = self._mode(self.first, x)
        for code, mask in self.others:
            tw_c, dtw_c = self._mode(code, x)
            tw = np.where(mask, tw_c, tw)
            dtw = np.where(mask, dtw_c, dtw)
        return tw, dtw

    def _mode(self, code: int, x: F64) -> tuple[F64, F64]:
        """Every object's track time and rate as if all had loop code `code`."""
        if code == 0:  # held outside [t0, t1]: rate · (inside) is rate or +0, as np.where
            return clip(x, self.t0, self.t1), self.rate * ((x >= self.t0) & (x < self.t1))
        if code == 1:
            dtw = np.empty_like(x)
            dtw[...] = self.rate
            return self.t0 + np.mod(x - self.t0, self.period), dtw
        m = np.mod(x - self.t0, self.period2)
        back = m > self.period
        return (self.t0 + np.where(back, self.period2 - m, m),
                np.where(back, self.neg_rate, self.rate))


def key_interval(keys: RaggedTable, oi: NDArray[np.intp], tw: F64
                 ) -> tuple[NDArray[np.intp], F64, F64, NDArray[np.intp]]:
    """Key interval k (t_k <= t < t_k+1, clipped to 0..N−2) of each (object oi, track time
    tw) pair, its local fraction f in [0, 1], its length, and the flat index of key k.

    `keys` holds every object's key times (anim.ragged): one binary search for all pairs,
    O(log keys) each, whatever the number of objects or keys.
    """
    if keys.n.shape[0] == 1:  # one row (one object): its offset is 0, its bound one int
        k = clip(keys.search(oi, tw, "right") - 1, 0, int(keys.n[0]) - 2)
        ki = k
    else:
        k = clip(keys.search(oi, tw, "right") - 1, 0, keys.n[oi] - 2)  # intp throughout
        ki = keys.off[oi] + k
    ta = keys.values[ki]
    dt = keys.steps[ki]  # values[ki + 1] − ta, subtracted at build
    return k, clip((tw - ta) / dt, 0.0, 1.0), dt, ki


def monotone_slopes(x: ArrayLike, y: ArrayLike) -> F64:
    """Fritsch–Carlson / PCHIP slopes: the cubic through (x_k, y_k) never overshoots.

    Same formulas as scipy's PchipInterpolator (weighted harmonic mean inside, the
    shape-preserving three-point rule at the ends), so y(x) never runs backwards.
    """
    xs = np.asarray(x, dtype=np.float64)
    ys = np.asarray(y, dtype=np.float64)
    h = np.diff(xs)
    m = np.diff(ys) / h
    n = xs.shape[0]
    d = np.zeros(n)
    if n == 2:
        d[:] = m[0]
        return d
    w1 = 2.0 * h[1:] + h[:-1]
    w2 = h[1:] + 2.0 * h[:-1]
    same = (m[:-1] * m[1:]) > 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inner = (w1 + w2) / (w1 / m[:-1] + w2 / m[1:])
    d[1:-1] = np.where(same, inner, 0.0)
    d[0] = _edge_slope(h[0], h[1], m[0], m[1])
    d[-1] = _edge_slope(h[-1], h[-2], m[-1], m[-2])
    return d


def _edge_slope(h0: float, h1: float, m0: float, m1: float) -> float:
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > abs(3.0 * m0):
        return 3.0 * m0
    return float(d)


def hermite_interval(
    ya: F64, yb: F64, da: F64, db: F64, h: F64, f: F64
) -> tuple[F64, F64]:
    """Cubic Hermite on one interval of length h at local fraction f: value and d/dx."""
    f2 = f * f
    f3 = f2 * f
    h00 = 2 * f3 - 3 * f2 + 1
    h10 = f3 - 2 * f2 + f
    h01 = -2 * f3 + 3 * f2
    h11 = f3 - f2
    val = h00 * ya + h10 * h * da + h01 * yb + h11 * h * db
    d00 = 6 * f2 - 6 * f
    d10 = 3 * f2 - 4 * f + 1
    d01 = -6 * f2 + 6 * f
    d11 = 3 * f2 - 2 * f
    der = (d00 * ya + d01 * yb) / h + d10 * da + d11 * db
    return val, der


class EaseTable:
    """Distinct easing functions, addressed by small integer ids, applied in groups.

    Objects share easing callables, so a 100-object scene calls each easing once per frame
    on all the samples that use it, never once per object.
    """

    def __init__(self) -> None:
        self.funcs: list[tuple[EaseFn, EaseFn]] = []
        self.linear: list[bool] = []
        self._ids: dict[object, int] = {}

    def add(self, key: object, func: EaseFn, deriv: EaseFn, linear: bool = False) -> int:
        """Register an easing and its derivative under a hashable key; returns its id.

        `linear` marks the identity easing, which is then applied without calling it.
        """
        if key not in self._ids:
            self._ids[key] = len(self.funcs)
            self.funcs.append((func, deriv))
            self.linear.append(linear)
        return self._ids[key]

    def _one(self, e: int, xe: F64) -> tuple[F64, F64]:
        """Easing e's value and slope at xe, already clamped to [0, 1]."""
        if self.linear[e]:
            return xe, np.ones_like(xe)
        func, deriv = self.funcs[e]
        return (np.asarray(func(xe), dtype=np.float64).reshape(xe.shape),
                np.asarray(deriv(xe), dtype=np.float64).reshape(xe.shape))

    def apply(self, ids: NDArray[np.intp], x: F64, clamped: bool = False) -> tuple[F64, F64]:
        """Eased value g(x) and slope g'(x) for x in [0, 1] (clamped here unless `clamped`
        says the caller did), per-sample easing ids."""
        if not clamped:
            x = clip(x, 0.0, 1.0)  # once for every easing (elementwise: the same values)
        if len(self.funcs) == 1:
            return self._one(0, x)
        g = np.empty_like(x)
        dg = np.empty_like(x)
        for e in range(len(self.funcs)):
            mask = ids == e
            if mask.any():
                g[mask], dg[mask] = self._one(e, x[mask])
        return g, dg

    def apply_columns(self, groups: Sequence[tuple[int, NDArray[np.intp]]], x: F64,
                      clamped: bool = False) -> tuple[F64, F64]:
        """Like `apply` when each column (object) uses one easing: groups of (id, columns)."""
        if not clamped:
            x = clip(x, 0.0, 1.0)
        if len(groups) == 1:
            return self._one(groups[0][0], x)
        g = np.empty_like(x)
        dg = np.empty_like(x)
        for e, cols in groups:
            ge, de = self._one(e, x.take(cols, axis=1))
            if x.shape[0] == 1:  # one time: a 1-D scatter (numpy's 2-D one costs far more)
                g[0][cols], dg[0][cols] = ge[0], de[0]
            else:
                g[:, cols], dg[:, cols] = ge, de
        return g, dg
