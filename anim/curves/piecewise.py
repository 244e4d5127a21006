"""Piecewise power-basis polynomials: the one evaluation kernel behind every curve family.

Each family converts its keys once into a coefficient table (segment i, power of w, coordinate),
with w = (u - b_i) / h_i in [0, 1] the normalised local parameter of segment i. Rational curves
(NURBS) store homogeneous coordinates (w·P, w) and divide at the end. Evaluation is then a
segment lookup plus Horner's rule — vectorised, and for sorted input done per segment on
contiguous slices (no gathers at all).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["Piecewise"]


def _gather_horner(
    table: NDArray[np.float64], idx: NDArray[np.intp], w: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Plain gather + Horner on (S, order, Dh) — the simple reference kernel."""
    g = table[idx]
    r = g[:, 0].copy()
    for k in range(1, table.shape[1]):
        r *= w[:, None]
        r += g[:, k]
    return r


# Sorted input with at least this many samples per segment is evaluated slice by slice.
_RUN_MIN = 256
# At most this many (segment, w) pairs are evaluated by one gather per power (fewer calls).
_GATHER_MAX = 256
# Up to this many samples, value_deriv_at gathers every coefficient of both tables in one
# call (measured: faster than the chunked kernels below ~2 000 samples).
_FUSED_GATHER_MAX = 2048
# Floats per kernel chunk buffer (~128 KiB): keeps every Horner pass inside the L2 cache.
_CHUNK_FLOATS = 1 << 16


class _Table:
    """A coefficient table (S, order, Dh) in the two layouts the kernels read."""

    def __init__(self, coef: NDArray[np.float64]) -> None:
        self.order = coef.shape[1]
        self.dh = coef.shape[2]
        self.cols = np.ascontiguousarray(coef.transpose(2, 1, 0))  # (Dh, order, S) for np.take
        self._coef = coef
        self.coef = coef
        self._rows: list[list[list[float]]] | None = None

    @property
    def rows(self) -> list[list[list[float]]]:
        """[segment][coordinate][power] as Python floats (built on first use)."""
        if self._rows is None:
            self._rows = self._coef.transpose(0, 2, 1).tolist()
        return self._rows


def _kernel_tables(coef: NDArray[np.float64], dcoef: NDArray[np.float64], rational: bool
                   ) -> tuple[_Table, _Table, _Table]:
    """The value table, the derivative table (rational: stacked next to the value table,
    since the quotient rule needs both) and the two side by side (value coordinates first,
    the derivative padded with a leading zero power): one Horner pass gives P and dP/du."""
    s, order, dh = coef.shape
    pad = np.zeros((s, order - dcoef.shape[1], dh))
    both = np.concatenate([coef, np.concatenate([pad, dcoef], axis=1)], axis=2)
    if rational:
        der = _Table(both)
        return _Table(coef), der, der
    return _Table(coef), _Table(dcoef), _Table(both)


def _differentiate(coef: NDArray[np.float64], inv_h: NDArray[np.float64]) -> NDArray[np.float64]:
    """Table of d/du of a table in local w (highest power first): d/du = (1/h) d/dw."""
    s, order, dh = coef.shape
    if order == 1:
        return np.zeros((s, 1, dh))
    powers = np.arange(order - 1, 0, -1, dtype=np.float64)
    return np.ascontiguousarray(coef[:, :-1, :] * powers[None, :, None] * inv_h[:, None, None])


def _segment_grid(
    breaks: NDArray[np.float64],
) -> tuple[float, int, NDArray[np.intp], NDArray[np.float64], int] | None:
    """Uniform grid over the domain for O(1) segment lookup with non-uniform breaks.

    Cell c(x) = floor((x - u0) / g) is monotone in x even in floating point, so a u in cell c
    lies above every break of an earlier cell and below every break of a later one: start at
    first[c] (breaks in earlier cells) and step past the few breaks inside cell c. Returns
    None (use searchsorted) when some cell would hold more than 3 breaks.
    """
    inner = breaks[1:-1]
    u0, u1 = float(breaks[0]), float(breaks[-1])
    if inner.size == 0:
        return None
    hmin = float(np.diff(breaks).min())
    cells = int(min(1 << 16, max(2 * inner.size + 2, np.ceil((u1 - u0) / hmin))))
    inv_g = cells / (u1 - u0)
    cb = ((inner - u0) * inv_g).astype(np.intp)
    np.clip(cb, 0, cells - 1, out=cb)
    steps = int(np.bincount(cb, minlength=cells).max())
    if steps > 3:
        return None
    first = np.searchsorted(cb, np.arange(cells), side="left").astype(np.intp)
    nxt = np.concatenate([inner, [np.inf]])  # nxt[i]: the break that ends segment i
    return inv_g, cells, first, nxt, steps


def _horner1(rows: list[list[float]], w: float) -> list[float]:
    """Horner's rule on Python floats, one coefficient row per coordinate."""
    out = []
    for cd in rows:
        r = cd[0]
        for x in cd[1:]:
            r = r * w + x
        out.append(r)
    return out


class Piecewise:
    """A piecewise polynomial on breaks b_0 < ... < b_S with coefficients (S, order, Dh).

    `coef[i, k]` multiplies w**(order - 1 - k) (highest power first, as in [w³ w² w 1]·M·G).
    If `rational`, the last coordinate is the weight and values are divided by it.
    """

    def __init__(
        self, breaks: NDArray[np.float64], coef: NDArray[np.float64], rational: bool = False
    ) -> None:
        breaks = np.ascontiguousarray(breaks, dtype=np.float64)
        coef = np.ascontiguousarray(coef, dtype=np.float64)
        s, order, dh = coef.shape
        if breaks.shape != (s + 1,):
            raise ValueError("breaks must have one more entry than there are segments")
        self.breaks = breaks
        self.coef = coef
        self.rational = rational
        self.segments = s
        self.order = order
        self.dim = dh - 1 if rational else dh
        self.u0 = float(breaks[0])
        self.u1 = float(breaks[-1])
        h = np.diff(breaks)
        self.h = h
        self.inv_h = 1.0 / h
        # Breaks 0, h, 2h, … with h a power of two (the common case: integers) make
        # floor(u / h) exact in floating point, so it agrees with searchsorted for every u.
        # Any other breaks use the grid lookup, which is exact too.
        h0 = float(h[0])
        self.uniform = bool(
            self.u0 == 0.0 and math.frexp(h0)[0] == 0.5 and np.all(breaks == h0 * np.arange(s + 1))
        )
        self._inv_h0 = 1.0 / h0
        self._inner = breaks[1:-1].copy()
        self._inner_list = self._inner.tolist()
        self._grid: tuple[float, int, NDArray[np.intp], NDArray[np.float64], int] | None = None
        if not self.uniform:
            self._grid = _segment_grid(breaks)
        # d/dw of the table, scaled by 1/h so it is dP/du (homogeneous for rational curves).
        self.dcoef = _differentiate(coef, self.inv_h)
        self.d2coef = _differentiate(self.dcoef, self.inv_h)
        # Kernel tables: the value table, and for derivatives the derivative table (rational:
        # stacked next to the value table, since the quotient rule needs both).
        self._val, self._der, self._both = _kernel_tables(coef, self.dcoef, rational)

    # ---------------------------------------------------------------- lookup
    def locate(self, u: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
        """Segment index and local w for parameters already clamped to [u0, u1]."""
        s = self.segments
        if self.uniform:
            x = u * self._inv_h0
            idx = x.astype(np.intp)
            np.minimum(idx, s - 1, out=idx)
            w = x - idx
        else:
            idx = self._search(u)
            w = u - self.breaks.take(idx, mode="clip")
            w *= self.inv_h.take(idx, mode="clip")
        return idx, w

    def _search(self, u: NDArray[np.float64]) -> NDArray[np.intp]:
        """searchsorted(inner breaks, u, 'right'), via a uniform grid when one was built."""
        if self._grid is None:
            return np.searchsorted(self._inner, u, side="right")
        inv_g, cells, first, nxt, steps = self._grid
        c = ((u - self.u0) * inv_g).astype(np.intp)
        np.minimum(c, cells - 1, out=c)
        idx = first.take(c, mode="clip")
        for _ in range(steps):
            idx += nxt.take(idx, mode="clip") <= u
        return idx

    def locate1(self, u: float) -> tuple[int, float]:
        """Scalar `locate` without numpy overhead."""
        s = self.segments
        if self.uniform:
            x = u * self._inv_h0
            i = min(int(x), s - 1)
            return i, x - i
        i = bisect.bisect_right(self._inner_list, u)
        return i, (u - float(self.breaks[i])) * float(self.inv_h[i])

    # ---------------------------------------------------------------- kernels
    def _run(
        self,
        tab: _Table,
        u: NDArray[np.float64],
        finish: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None,
    ) -> NDArray[np.float64]:
        """Evaluate `tab` at clamped 1-D u into a C-ordered (M, D) array.

        Work is done in cache-sized chunks laid out (coordinate, sample), so every Horner step
        is one contiguous numpy call; `finish` maps a chunk's rows to the output rows (the
        division by the weight for rational curves) before the transposed write-out.
        """
        m = u.shape[0]
        width = self.dim
        out = np.empty((m, width))
        ch = max(2048, _CHUNK_FLOATS // tab.dh)
        buf = np.empty((tab.dh, min(ch, m)))
        s = self.segments
        if m >= _RUN_MIN * s and m > 1 and bool(np.all(u[1:] >= u[:-1])):
            # Sorted: each segment is one contiguous run with scalar coefficients (no gathers).
            cuts = np.searchsorted(u, self._inner, side="left")  # u == b_i starts run i
            bounds = np.concatenate(([0], cuts, [m])).tolist()
            wbuf = np.empty(buf.shape[1])
            rows = tab.rows
            for i in range(s):
                a, b = bounds[i], bounds[i + 1]
                bi = float(self.breaks[i])
                ih = float(self.inv_h[i])
                c = rows[i]
                for a2 in range(a, b, ch):
                    b2 = min(a2 + ch, b)
                    n = b2 - a2
                    w = wbuf[:n]
                    np.subtract(u[a2:b2], bi, out=w)
                    w *= ih
                    for d in range(tab.dh):
                        r = buf[d, :n]
                        cd = c[d]
                        r.fill(cd[0])
                        for k in range(1, tab.order):
                            r *= w
                            r += cd[k]
                    blk = buf[:, :n]
                    out[a2:b2] = (blk if finish is None else finish(blk)).T
            return out
        for a in range(0, m, ch):
            b = min(a + ch, m)
            idx, w = self.locate(u[a:b])
            self._kernel(tab, idx, w, finish, buf, out[a:b])
        return out

    def _kernel(
        self,
        tab: _Table,
        idx: NDArray[np.intp],
        w: NDArray[np.float64],
        finish: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None,
        buf: NDArray[np.float64],
        out: NDArray[np.float64],
    ) -> None:
        """Gather + Horner of one chunk of (segment, local w) pairs into out (n, D)."""
        n = idx.shape[0]
        t = np.empty(n)
        for d in range(tab.dh):
            cd = tab.cols[d]
            r = buf[d, :n]
            cd[0].take(idx, out=r, mode="clip")  # not 'raise': that buffers `out`
            for k in range(1, tab.order):
                r *= w
                cd[k].take(idx, out=t, mode="clip")
                r += t
        blk = buf[:, :n]
        out[:] = (blk if finish is None else finish(blk)).T

    def _run_at(
        self,
        tab: _Table,
        idx: NDArray[np.intp],
        w: NDArray[np.float64],
        finish: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None,
    ) -> NDArray[np.float64]:
        """`_run` for given segments and local w (1-D), in cache-sized chunks."""
        m = idx.shape[0]
        if m <= _GATHER_MAX:  # few samples: one gather for all powers and coordinates
            c = tab.cols.take(idx, axis=2)  # (Dh, order, M): each Horner step contiguous
            blk = c[:, 0].copy()
            for k in range(1, tab.order):
                blk *= w
                blk += c[:, k]
            return np.ascontiguousarray((blk if finish is None else finish(blk)).T)
        out = np.empty((m, self.dim))
        ch = max(2048, _CHUNK_FLOATS // tab.dh)
        buf = np.empty((tab.dh, min(ch, m)))
        for a in range(0, m, ch):
            b = min(a + ch, m)
            self._kernel(tab, idx[a:b], w[a:b], finish, buf, out[a:b])
        return out

    def value_deriv_at(self, idx: NDArray[np.intp], w: NDArray[np.float64]
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """`value_at` and `deriv_at` of the same samples in one gather and Horner pass over
        the two tables side by side (the per-frame path; the same sums, so the same bits)."""
        if idx.shape[0] > _FUSED_GATHER_MAX:  # many samples: the chunked kernels
            return self.value_at(idx, w), self.deriv_at(idx, w)
        c = self._both.cols.take(idx, axis=2)  # (value + derivative coordinates, order, M)
        if self.order == 1:
            blk = c[:, 0].copy()
        else:  # c₀·w first (the same product Horner starts with), no copy of c₀
            blk = c[:, 0] * w
            for k in range(1, self.order - 1):
                blk += c[:, k]
                blk *= w
            blk += c[:, -1]
        d = self.dim
        if self.rational:
            return (np.ascontiguousarray(self._divide(blk[: d + 1]).T),
                    np.ascontiguousarray(self._quotient(blk).T))
        return np.ascontiguousarray(blk[:d].T), np.ascontiguousarray(blk[d:].T)

    def value_at(self, idx: NDArray[np.intp], w: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points (M, D) at segments idx and local parameters w in [0, 1] (both 1-D)."""
        return self._run_at(self._val, idx, w, self._divide if self.rational else None)

    def deriv_at(self, idx: NDArray[np.intp], w: NDArray[np.float64]) -> NDArray[np.float64]:
        """dP/du (M, D) at segments idx and local parameters w (quotient rule if rational)."""
        return self._run_at(self._der, idx, w, self._quotient if self.rational else None)

    def deriv_rows(self, idx: NDArray[np.intp], w: NDArray[np.float64]) -> NDArray[np.float64]:
        """dP/du (D, k, M) at k local parameters w (k, M) per segment idx (M,): the nodes of
        a quadrature panel share their segment, so its coefficients are gathered once."""
        c = self._der.cols.take(idx, axis=2)[:, :, None, :]  # (Dh, order, 1, M)
        if c.shape[1] == 1:
            r = np.repeat(c[:, 0], w.shape[0], axis=1)
            return self._quotient(r) if self.rational else r
        r = c[:, 0] * w
        for k in range(1, c.shape[1] - 1):
            r += c[:, k]
            r *= w
        r += c[:, -1]
        return self._quotient(r) if self.rational else r

    @classmethod
    def stack(cls, pieces: Sequence[Piecewise]) -> Piecewise:
        """Every piece's segments in one table, for evaluating many curves at once.

        Orders are padded with leading zero powers and, if any piece is rational, plain
        pieces get the weight 1 (both exact in floating point, so a piece's values do not
        change by being stacked). Use `value_at`/`deriv_at` with global segment indices
        (piece offsets = cumulative segment counts); breaks are each piece's own, end to end.
        """
        order = max(p.order for p in pieces)
        rational = any(p.rational for p in pieces)
        dim = pieces[0].dim
        if any(p.dim != dim for p in pieces):
            raise ValueError("stacked pieces must share their dimension")
        dh = dim + 1 if rational else dim
        coefs, dcoefs = [], []
        for p in pieces:
            c = np.zeros((p.segments, order, dh))
            c[:, order - p.order :, : p.coef.shape[2]] = p.coef
            dc = np.zeros((p.segments, max(order - 1, 1), dh))
            dc[:, dc.shape[1] - p.dcoef.shape[1] :, : p.dcoef.shape[2]] = p.dcoef
            if rational and not p.rational:
                c[:, order - 1, dim] = 1.0
            coefs.append(c)
            dcoefs.append(dc)
        out = cls.__new__(cls)
        out.coef = np.concatenate(coefs)
        out.dcoef = np.concatenate(dcoefs)
        out.rational = rational
        out.segments = out.coef.shape[0]
        out.order = order
        out.dim = dim
        out.h = np.concatenate([p.h for p in pieces])
        out.inv_h = np.concatenate([p.inv_h for p in pieces])
        out.breaks = np.concatenate([p.breaks[:-1] for p in pieces] + [pieces[-1].breaks[-1:]])
        out._val, out._der, out._both = _kernel_tables(out.coef, out.dcoef, rational)
        return out

    def _divide(self, blk: NDArray[np.float64]) -> NDArray[np.float64]:
        """Homogeneous (w·P, w) rows -> P rows."""
        return blk[:-1] / blk[-1]

    def _quotient(self, blk: NDArray[np.float64]) -> NDArray[np.float64]:
        """Rows (A, W, A', W') -> P' = (A' - P W') / W."""
        d = self.dim
        wt = blk[d]
        p = blk[:d] / wt
        return (blk[d + 1 : 2 * d + 1] - p * blk[2 * d + 1]) / wt

    def value(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points (M, D), C-ordered, at clamped 1-D parameters u."""
        return self._run(self._val, u, self._divide if self.rational else None)

    def deriv(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """dP/du (M, D) at clamped 1-D parameters u (quotient rule for rational curves)."""
        return self._run(self._der, u, self._quotient if self.rational else None)

    def deriv2(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """d²P/du² (M, D) at clamped 1-D parameters u (not on the per-frame path)."""
        idx, w = self.locate(u)
        d2 = _gather_horner(self.d2coef, idx, w)
        if not self.rational:
            return d2
        hv = _gather_horner(self.coef, idx, w)
        d1 = _gather_horner(self.dcoef, idx, w)
        wt = hv[:, -1:]
        p = hv[:, :-1] / wt
        p1 = (d1[:, :-1] - p * d1[:, -1:]) / wt
        return (d2[:, :-1] - 2.0 * p1 * d1[:, -1:] - p * d2[:, -1:]) / wt

    def value1(self, u: float) -> NDArray[np.float64]:
        """One point (D,) at a clamped scalar u — the per-frame path: plain-float Horner."""
        i, w = self.locate1(u)
        hv = _horner1(self._val.rows[i], w)
        if not self.rational:
            return np.array(hv)
        wt = hv[-1]
        return np.array([x / wt for x in hv[:-1]])

    def deriv1(self, u: float) -> NDArray[np.float64]:
        """dP/du (D,) at a clamped scalar u (quotient rule for rational curves)."""
        i, w = self.locate1(u)
        v = _horner1(self._der.rows[i], w)
        if not self.rational:
            return np.array(v)
        d = self.dim
        wt, dwt = v[d], v[2 * d + 1]
        return np.array([(v[d + 1 + k] - v[k] / wt * dwt) / wt for k in range(d)])
