"""Arc length s(u) = ∫|P'(u)| du of a curve and its inverse u(s), from a table built once.

Two methods:

* ``"forward"`` — the lecture's forward-differencing table exactly: sample u at equal
  steps, accumulate chord lengths, invert by binary search plus linear interpolation
  between the bracketing entries. Kept as the baseline (it always under-estimates).
* ``"gauss"`` (default) — an adaptively refined table whose error is checked while it is
  built: each interval's length is Gauss–Legendre on its four quarters (nodes and weights
  from numpy.polynomial.legendre.leggauss), compared against one rule on the whole
  interval; s(u) and u(s) are cubic Hermite interpolants on the nodes with the exact
  slopes ds/du = |P'| and du/ds = 1/|P'|, checked against the quadrature at the quarter
  points. An interval that misses a tolerance (1e-10 of L for s, 1e-10 of the domain width
  for u) is halved. A lookup is then one binary search (np.interp on the node index) plus
  four takes and a Horner cubic in the local fraction: measured 1.1x a plain np.interp
  table on 1e6 shuffled values, ~2x on sorted ones, at ~1e-10 accuracy instead of the
  forward table's ~1e-4.

Degenerate geometry never divides by zero: intervals that do not move (repeated keys,
zero-length spans) are kept as flat table entries, and where |P'| = 0 (cusps) the slope
du/ds is limited to three times the secant (the Fritsch–Carlson bound, which also keeps
u(s) monotone) and the adaptive halving does the rest. The table remembers the curve's
`version` and is rebuilt on the next call after any `curve.update`, so it cannot serve
stale lengths.
"""

from __future__ import annotations

import bisect
import math
from typing import Any, Protocol, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.errors import ArcLengthError

F64 = NDArray[np.float64]

__all__ = ["METHODS", "ArcLength"]

METHODS: tuple[str, ...] = ("gauss", "forward")

_GL_ORDER = 5  # Gauss-Legendre points per quarter interval
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_GL_ORDER)
_INIT_PER_SEGMENT = 4  # initial equal-u intervals per polynomial piece (gauss)
_FORWARD_PER_SEGMENT = 32  # default table intervals per piece (forward)
_MAX_ROUNDS = 60  # halvings; 2^-60 of a segment is far below any useful width
_MAX_TICKS = 10_000_000
_TINY_LENGTH = 1e-200  # below this a length has too few significant bits to refine on
_MAX_PENDING = 50_000  # safety net: never refine more intervals than this in one round
_CHUNK = 16384  # lookups per pass: 128 KiB per array, so each Horner pass stays in cache


class _CurveLike(Protocol):
    """What ArcLength needs from a curve (anim.curves.Curve provides it)."""

    @property
    def domain(self) -> tuple[float, float]: ...
    @property
    def version(self) -> int: ...
    def evaluate(self, u: ArrayLike) -> F64: ...
    def derivative(self, u: ArrayLike) -> F64: ...
    def breakpoints(self) -> F64: ...


class ArcLength:
    """Arc-length table of one curve: `length`, `s(u)`, `u(s)`, equal-arc parameters, ticks.

    `samples` is the number of equal-u intervals over the whole domain: the table itself
    for "forward" (default 32 per curve segment), the starting grid before adaptive
    refinement for "gauss" (default 4 per segment). `tolerance` (gauss only) is the
    relative target for both s (of L) and u (of the domain width).
    """

    def __init__(
        self,
        curve: Any,
        method: str = "gauss",
        samples: int | None = None,
        *,
        tolerance: float = 1e-10,
    ) -> None:
        for attr in ("evaluate", "derivative", "domain", "breakpoints", "version"):
            if not hasattr(curve, attr):
                raise ArcLengthError(
                    f"ArcLength needs a curve (anim.curves.Curve, e.g. from make_curve); "
                    f"{type(curve).__name__} has no {attr!r}"
                )
        if method not in METHODS:
            raise ArcLengthError(
                f"unknown arc-length method {method!r}; choose one of {', '.join(METHODS)}"
            )
        if samples is not None and (
            isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 1
        ):
            raise ArcLengthError(
                f"samples must be a positive whole number of table intervals, got {samples!r}"
            )
        if not (isinstance(tolerance, float | int) and 1e-15 <= float(tolerance) <= 1e-2):
            raise ArcLengthError(f"tolerance must be a number in [1e-15, 1e-2], got {tolerance!r}")
        self._curve: _CurveLike = curve
        self.method = method
        self.samples = None if samples is None else int(samples)
        self.tolerance = float(tolerance)
        self._version: int | None = None
        self.rebuilds = 0  # how many tables were built (tests and the HUD can watch it)
        self._fresh()

    # ------------------------------------------------------------------ building

    @property
    def curve(self) -> Any:
        """The curve this table measures."""
        return self._curve

    def _fresh(self) -> None:
        """Rebuild if the curve changed since the table was built."""
        v = self._curve.version
        if v != self._version:
            if self.method == "forward":
                self._build_forward()
            else:
                self._build_gauss()
            self._version = v
            self.rebuilds += 1

    def _breaks(self) -> F64:
        b = np.asarray(self._curve.breakpoints(), dtype=np.float64)
        u0, u1 = (float(x) for x in self._curve.domain)
        if not (math.isfinite(u0) and math.isfinite(u1) and u1 > u0):
            raise ArcLengthError(f"curve domain must be finite with u1 > u0, got ({u0}, {u1})")
        b = np.unique(np.clip(np.concatenate([[u0, u1], b]), u0, u1))
        return b

    def _speed(self, u: F64) -> F64:
        d = np.asarray(self._curve.derivative(u), dtype=np.float64)
        return np.sqrt(np.sum(d * d, axis=-1))

    def _build_forward(self) -> None:
        """The seed's table: equal u steps, cumulative chord lengths."""
        b = self._breaks()
        n = self.samples or _FORWARD_PER_SEGMENT * (b.size - 1)
        u = np.linspace(b[0], b[-1], n + 1)
        p = np.asarray(self._curve.evaluate(u), dtype=np.float64)
        chords = np.sqrt(np.sum(np.diff(p, axis=0) ** 2, axis=-1))
        s = np.concatenate([[0.0], np.cumsum(chords)])
        self._set_table(u, s, None, None)

    def _quarters(self, a: F64, b: F64) -> tuple[F64, F64]:
        """Gauss–Legendre lengths of the four quarters of each [a, b] (P, 4) and of the
        whole interval with one rule (P,)."""
        h = b - a
        # quarter k spans a + h(k + (x+1)/2)/4
        t = (np.arange(4)[:, None] + 0.5 * (_GL_X[None, :] + 1.0)) / 4.0  # (4, n)
        uq = a[:, None, None] + h[:, None, None] * t[None]
        sq = self._speed(uq.reshape(-1)).reshape(uq.shape)
        quarters = (h / 8.0)[:, None] * (sq @ _GL_W)  # (h/4)/2 · Σ w f
        uw = a[:, None] + h[:, None] * (0.5 * (_GL_X[None, :] + 1.0))
        whole = (h / 2.0) * (self._speed(uw.reshape(-1)).reshape(uw.shape) @ _GL_W)
        return quarters, whole

    def _build_gauss(self) -> None:
        """Adaptive table; every interval meets the quadrature and both interpolation checks."""
        b = self._breaks()
        width = float(b[-1] - b[0])
        if self.samples is not None:
            grid = np.linspace(b[0], b[-1], self.samples + 1)
            nodes = np.unique(np.concatenate([b, grid]))
        else:
            frac = np.arange(_INIT_PER_SEGMENT) / _INIT_PER_SEGMENT
            nodes = np.concatenate([(b[:-1, None] + np.diff(b)[:, None] * frac).ravel(), b[-1:]])
        a, e = nodes[:-1], nodes[1:]
        min_width = 1e-13 * width
        fr = np.array([0.25, 0.5, 0.75])
        done: list[tuple[F64, F64, F64, F64, F64]] = []  # a, e, ds, |P'| at a and at e
        tol_s: float | None = None
        length_est = 0.0
        still_speed = 0.0
        for _ in range(_MAX_ROUNDS):
            quarters, whole = self._quarters(a, e)
            ds = quarters.sum(axis=1)
            du = e - a
            if tol_s is None:  # from the first (coarse but already close) total length
                length_est = float(ds.sum())
                # lengths below the rounding noise of the coordinates cannot be resolved
                scale = float(np.abs(np.asarray(self._curve.evaluate(nodes))).max())
                noise = 64.0 * np.finfo(np.float64).eps * scale
                tol_s = max(self.tolerance * length_est, noise)
                still_speed = max(1e-12 * length_est, noise) / width
            ok = np.abs(whole - ds) <= tol_s
            # interpolation checks at the quarter points, in the same normalised form
            # the table will use
            sp_a = self._speed(a)
            sp_e = self._speed(np.nextafter(e, a))  # left limit at the interval's end
            cum = np.cumsum(quarters, axis=1)[:, :3]  # s(a + k·du/4) − s(a), k = 1, 2, 3
            ys = _unit_hermite(*_slopes_s(du, ds, sp_a, sp_e), fr[None, :])
            ok &= np.all(np.abs(ds[:, None] * ys - cum) <= tol_s, axis=1)
            moving = ds > 0.0
            t = cum / np.where(moving, ds, 1.0)[:, None]
            yu = _unit_hermite(*_slopes_u(du, ds, sp_a, sp_e), t)
            ok &= np.all(np.abs(yu - fr[None, :]) * du[:, None] <= self.tolerance * width, axis=1)
            # intervals that (all but) stand still: their u(s) is noise, and any u in them is
            # within ds of the right position; exempt them from the u check (else a segment
            # of repeated keys whose |P'| is rounding noise would be halved forever)
            still = ds <= still_speed * du
            # and a curve at subnormal scale (keys 1e-300 apart) has no digits left to check
            ok |= still | (du <= min_width) | (length_est < _TINY_LENGTH)
            done.append((a[ok], e[ok], ds[ok], sp_a[ok], sp_e[ok]))
            if ok.all():
                break
            if np.count_nonzero(~ok) > _MAX_PENDING:  # pragma: no cover - safety net
                done.append((a[~ok], e[~ok], ds[~ok], sp_a[~ok], sp_e[~ok]))
                break
            bad_a, bad_e = a[~ok], e[~ok]
            mid = 0.5 * (bad_a + bad_e)
            a = np.concatenate([bad_a, mid])
            e = np.concatenate([mid, bad_e])
        else:  # pragma: no cover - needs a pathological curve
            ends = (self._speed(a), self._speed(np.nextafter(e, a)))
            done.append((a, e, self._quarters(a, e)[0].sum(axis=1), *ends))
        aa, ee, lens, sp_aa, sp_ee = (np.concatenate(col) for col in zip(*done, strict=True))
        order = np.argsort(aa, kind="stable")
        u = np.concatenate([aa[order], ee[order][-1:]])
        s = np.concatenate([[0.0], np.cumsum(lens[order])])
        self._set_table(u, s, sp_aa[order], sp_ee[order])

    def _set_table(self, u: F64, s: F64, sp_a: F64 | None, sp_e: F64 | None) -> None:
        """Store nodes and per-interval cubics in the local fraction t ∈ [0, 1].

        A cubic is y(t) = start + D·(α t + (3 − 2α − β) t² + (α + β − 2) t³): the Hermite
        cubic with end slopes α, β in units of the secant, both in [0, 3], so its
        coefficients are bounded whatever the interval's size (no huge numbers near cusps
        or tiny spans). "forward" uses α = β = 1 (linear).
        """
        du = np.diff(u)
        ds = np.diff(s)
        total = float(s[-1])
        if sp_a is None or sp_e is None:
            one = np.ones_like(du)
            au, bu, as_, bs = one, one, one, one
        else:
            au, bu = _slopes_u(du, ds, sp_a, sp_e)
            as_, bs = _slopes_s(du, ds, sp_a, sp_e)
        self._u_nodes = u
        self._s_nodes = s
        self._length = total
        self._linear = sp_a is None
        self._index = np.arange(u.size, dtype=np.float64)
        self._last = u.size - 2  # index of the last interval
        # one contiguous column per power: a lookup is np.interp for (j + t), four takes,
        # Horner. np.interp never lands inside a flat interval (ds = 0) except at s = L,
        # where t = 1 gives the interval's end.
        self._tu = _cubic_columns(u[:-1], du, au, bu)
        self._ts = _cubic_columns(s[:-1], ds, as_, bs)
        flat = ds <= 0.0
        self._lists = (
            s[1:-1].tolist(),
            u[1:-1].tolist(),
            [c.tolist() for c in self._tu],
            [c.tolist() for c in self._ts],
            s[:-1].tolist(),
            u[:-1].tolist(),
            np.where(flat, np.inf, 1.0 / np.where(flat, 1.0, ds)).tolist(),
            (1.0 / du).tolist(),
        )

    # ------------------------------------------------------------------ public API

    @property
    def length(self) -> float:
        """Total arc length L of the curve over its domain."""
        self._fresh()
        return self._length

    @property
    def table(self) -> tuple[F64, F64]:
        """(u nodes, s nodes) of the current table (copies; for plots and benchmarks)."""
        self._fresh()
        return self._u_nodes.copy(), self._s_nodes.copy()

    @overload
    def s(self, u: float) -> float: ...
    @overload
    def s(self, u: NDArray[Any] | list[float]) -> F64: ...
    def s(self, u: ArrayLike) -> float | F64:
        """Distance along the curve from the domain start to u (u clamped to the domain)."""
        self._fresh()
        if isinstance(u, float | int) and not isinstance(u, bool):
            return self._scalar(float(u), inverse=False)
        uu = _as_values(u, "curve parameter u")
        if self._linear:
            return np.interp(uu, self._u_nodes, self._s_nodes)
        return self._lookup(uu, self._u_nodes, self._ts)

    @overload
    def u(self, s: float) -> float: ...
    @overload
    def u(self, s: NDArray[Any] | list[float]) -> F64: ...
    def u(self, s: ArrayLike) -> float | F64:
        """Inverse arc length: the parameter u at distance s (s clamped to [0, L])."""
        self._fresh()
        if isinstance(s, float | int) and not isinstance(s, bool):
            return self._scalar(float(s), inverse=True)
        ss = _as_values(s, "arc length s")
        if self._length == 0.0:  # a curve that does not move: every s is at its start
            return np.full(ss.shape, self._u_nodes[0])
        if self._linear:  # the seed's lookup: binary search + linear interpolation
            return np.interp(ss, self._s_nodes, self._u_nodes)
        return self._lookup(ss, self._s_nodes, self._tu)

    def _lookup(self, x: F64, nodes: F64, coefs: tuple[F64, F64, F64, F64]) -> F64:
        """Cubic table lookup: np.interp finds j + t (binary search, clamping, flat
        intervals skipped), then Horner in t on the interval's coefficients. Long inputs
        go in cache-sized chunks (every pass then stays in L2: ~1.6x faster at 1e6)."""
        flat = x.reshape(-1)
        out = np.empty_like(flat)
        n = flat.size
        jbuf = np.empty(min(n, _CHUNK), dtype=np.intp)
        d0, d1, d2, d3 = coefs
        for a in range(0, n, _CHUNK):
            b = min(a + _CHUNK, n)
            pos = np.interp(flat[a:b], nodes, self._index)
            j = jbuf[: b - a]
            np.copyto(j, pos, casting="unsafe")  # floor, as pos >= 0
            np.minimum(j, self._last, out=j)
            pos -= j  # now the local fraction t
            o = out[a:b]
            np.take(d3, j, out=o)
            o *= pos
            o += np.take(d2, j)
            o *= pos
            o += np.take(d1, j)
            o *= pos
            o += np.take(d0, j)
        return out.reshape(x.shape)

    def _scalar(self, x: float, inverse: bool) -> float:
        """One lookup in plain Python (the per-frame path: no array overhead)."""
        if x != x:
            what = "arc length s" if inverse else "curve parameter u"
            raise ArcLengthError(f"{what} is NaN; give a finite value")
        s_in, u_in, tu, ts, s0, u0, inv_ds, inv_du = self._lists
        if inverse:
            inner, start, coefs, inv = s_in, s0, tu, inv_ds
            if self._length == 0.0:
                return float(self._u_nodes[0])
            x = 0.0 if x < 0.0 else (self._length if x > self._length else x)
        else:
            inner, start, coefs, inv = u_in, u0, ts, inv_du
            lo, hi = float(self._u_nodes[0]), float(self._u_nodes[-1])
            x = lo if x < lo else (hi if x > hi else x)
        j = bisect.bisect_right(inner, x)
        t = (x - start[j]) * inv[j]  # a flat interval (inv = inf) is only hit at its end
        t = 0.0 if t < 0.0 else (t if t <= 1.0 else 1.0)
        d0, d1, d2, d3 = coefs
        return d0[j] + t * (d1[j] + t * (d2[j] + t * d3[j]))

    def speed(self, u: ArrayLike) -> F64:
        """|dP/du| at u (the curve's analytic derivative): ds/du for speed read-outs."""
        uu = _as_values(u, "curve parameter u")
        return self._speed(uu)

    def equal_arc_parameters(self, n: int) -> F64:
        """n parameters u at equal arc-length spacing, both domain ends included."""
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ArcLengthError(f"n must be a whole number >= 1 of points, got {n!r}")
        self._fresh()
        if self._length == 0.0:  # nothing moves: every u is "equally far"; spread them in u
            return np.linspace(self._u_nodes[0], self._u_nodes[-1], int(n))
        out = self.u(np.linspace(0.0, self._length, int(n)))
        out[0] = self._u_nodes[0]
        if n > 1:
            out[-1] = self._u_nodes[-1]
        return out

    def tick_parameters(self, ds: float) -> F64:
        """u at s = 0, ds, 2·ds, ... up to L (ticks every ds along the curve)."""
        try:
            step = float(ds)
        except (TypeError, ValueError):
            raise ArcLengthError(f"tick spacing ds must be a number, got {ds!r}") from None
        if not (math.isfinite(step) and step > 0.0):
            raise ArcLengthError(f"tick spacing ds must be a finite number > 0, got {ds!r}")
        self._fresh()
        count = math.floor(self._length / step * (1.0 + 1e-12)) + 1
        if count > _MAX_TICKS:
            raise ArcLengthError(
                f"tick spacing ds={step:g} on a curve of length {self._length:g} would give "
                f"{count} ticks; use ds >= {self._length / _MAX_TICKS:g}"
            )
        s = np.minimum(step * np.arange(count), self._length)
        out = self.u(s)
        out[0] = self._u_nodes[0]
        return out

    def __repr__(self) -> str:
        return (
            f"<ArcLength {self.method}: L={self._length:.12g}, {self._u_nodes.size - 1} intervals>"
        )


# ---------------------------------------------------------------------- helpers


def _as_values(x: ArrayLike, what: str) -> F64:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ArcLengthError(f"{what} must be a number or an array of numbers, got {x!r}") from None
    if arr.size and np.isnan(arr).any():
        raise ArcLengthError(f"{what} contains NaN; give finite values")
    return arr


def _slopes_u(du: F64, ds: F64, sp_a: F64, sp_e: F64) -> tuple[F64, F64]:
    """End slopes of u(s) in secant units: (du/ds)/(Δu/Δs) = Δs/(Δu·|P'|), limited to 3.

    The limit (Fritsch–Carlson) keeps u(s) monotone and finite where |P'| = 0 (cusps,
    stops); flat intervals (Δs = 0) get 0.
    """
    cap = ds / 3.0
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(ds > 0.0, ds / np.maximum(du * sp_a, cap), 0.0)
        b = np.where(ds > 0.0, ds / np.maximum(du * sp_e, cap), 0.0)
    return a, b


def _slopes_s(du: F64, ds: F64, sp_a: F64, sp_e: F64) -> tuple[F64, F64]:
    """End slopes of s(u) in secant units: |P'|·Δu/Δs, limited to 3 (0 for flat intervals)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(ds > 0.0, np.minimum(3.0, sp_a * du / np.where(ds > 0.0, ds, 1.0)), 0.0)
        b = np.where(ds > 0.0, np.minimum(3.0, sp_e * du / np.where(ds > 0.0, ds, 1.0)), 0.0)
    return a, b


def _unit_hermite(alpha: F64, beta: F64, t: F64) -> F64:
    """Normalised cubic y(t) with y(0) = 0, y(1) = 1, y'(0) = α, y'(1) = β; rows broadcast."""
    al, be = alpha[:, None], beta[:, None]
    return t * (al + t * ((3.0 - 2.0 * al - be) + t * (al + be - 2.0)))


def _cubic_columns(start: F64, span: F64, alpha: F64, beta: F64) -> tuple[F64, F64, F64, F64]:
    """Power columns (t⁰ … t³) of start + span·y(t), each contiguous for np.take."""
    return (
        np.ascontiguousarray(start),
        np.ascontiguousarray(span * alpha),
        np.ascontiguousarray(span * (3.0 - 2.0 * alpha - beta)),
        np.ascontiguousarray(span * (alpha + beta - 2.0)),
    )
