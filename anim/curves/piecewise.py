"""Piecewise power-basis polynomials: the one evaluation kernel behind every curve family.

Each family converts its keys once into a coefficient table (segment i, power of w, coordinate),
with w = (u - b_i) / h_i in [0, 1] the normalised local parameter of segment i. Rational curves
(NURBS) store homogeneous coordinates (w·P, w) and divide at the end. Evaluation is then a
segment lookup plus Horner's rule — vectorised, and for sorted input done per segment on
contiguous slices (no gathers at all).
"""

from __future__ import annotations

import bisect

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
_RUN_MIN = 48


def _differentiate(coef: NDArray[np.float64], inv_h: NDArray[np.float64]) -> NDArray[np.float64]:
    """Table of d/du of a table in local w (highest power first): d/du = (1/h) d/dw."""
    s, order, dh = coef.shape
    if order == 1:
        return np.zeros((s, 1, dh))
    powers = np.arange(order - 1, 0, -1, dtype=np.float64)
    return np.ascontiguousarray(coef[:, :-1, :] * powers[None, :, None] * inv_h[:, None, None])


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
        # Exactly uniform breaks (the common case: integers) allow an O(1) segment lookup.
        self.uniform = bool(np.all(breaks == breaks[0] + h[0] * np.arange(s + 1)))
        self._h0 = float(h[0])
        self._inv_h0 = 1.0 / self._h0
        self._inner = breaks[1:-1].copy()
        self._inner_list = self._inner.tolist()
        # d/dw of the table, scaled by 1/h so it is dP/du (homogeneous for rational curves).
        self.dcoef = _differentiate(coef, self.inv_h)
        self.d2coef = _differentiate(self.dcoef, self.inv_h)
        # Per-coordinate contiguous layout (Dh, order, S) for the gather kernel.
        self._cT = np.ascontiguousarray(coef.transpose(2, 1, 0))
        self._dT = np.ascontiguousarray(self.dcoef.transpose(2, 1, 0))
        self._pows = np.arange(order - 1, -1, -1, dtype=np.float64)
        self._dpows = np.arange(max(order - 2, 0), -1, -1, dtype=np.float64)

    # ---------------------------------------------------------------- lookup
    def locate(self, u: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
        """Segment index and local w for parameters already clamped to [u0, u1]."""
        s = self.segments
        if self.uniform:
            x = (u - self.u0) * self._inv_h0
            idx = x.astype(np.intp)
            np.minimum(idx, s - 1, out=idx)
            w = x - idx
        else:
            idx = np.searchsorted(self._inner, u, side="right")
            w = (u - self.breaks[idx]) * self.inv_h[idx]
        return idx, w

    def locate1(self, u: float) -> tuple[int, float]:
        """Scalar `locate` without numpy overhead."""
        s = self.segments
        if self.uniform:
            x = (u - self.u0) * self._inv_h0
            i = min(int(x), s - 1)
            return i, x - i
        i = bisect.bisect_right(self._inner_list, u)
        return i, (u - float(self.breaks[i])) * float(self.inv_h[i])

    # ---------------------------------------------------------------- kernels
    def _horner(
        self, table_t: NDArray[np.float64], table: NDArray[np.float64], u: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Homogeneous values (M, Dh) of the table at clamped, 1-D u."""
        m = u.shape[0]
        dh = table.shape[2]
        order = table.shape[1]
        out = np.empty((dh, m))
        s = self.segments
        if m >= _RUN_MIN * s and m > 1 and bool(np.all(u[1:] >= u[:-1])):
            # Sorted: each segment is one contiguous run, evaluated with scalar coefficients.
            cuts = np.searchsorted(u, self._inner, side="left")  # u == b_i starts run i
            starts = np.concatenate(([0], cuts))
            stops = np.concatenate((cuts, [m]))
            for i in range(s):
                a, b = int(starts[i]), int(stops[i])
                if a == b:
                    continue
                w = (u[a:b] - float(self.breaks[i])) * float(self.inv_h[i])
                c = table[i]
                for d in range(dh):
                    r = out[d, a:b]
                    r.fill(c[0, d])
                    for k in range(1, order):
                        r *= w
                        r += c[k, d]
            return out.T
        idx, w = self.locate(u)
        for d in range(dh):
            cd = table_t[d]
            r = out[d]
            np.take(cd[0], idx, out=r)
            for k in range(1, order):
                r *= w
                r += np.take(cd[k], idx)
        return out.T

    def value(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points (M, D) at clamped 1-D parameters u."""
        hv = self._horner(self._cT, self.coef, u)
        if not self.rational:
            return hv
        return hv[:, :-1] / hv[:, -1:]

    def deriv(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """dP/du (M, D) at clamped 1-D parameters u (quotient rule for rational curves)."""
        dv = self._horner(self._dT, self.dcoef, u)
        if not self.rational:
            return dv
        hv = self._horner(self._cT, self.coef, u)
        wt = hv[:, -1:]
        return (dv[:, :-1] - hv[:, :-1] / wt * dv[:, -1:]) / wt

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
        """One point (D,) at a clamped scalar u — the per-frame path, kept lean."""
        i, w = self.locate1(u)
        hv = (w**self._pows) @ self.coef[i]
        if not self.rational:
            return hv
        return hv[:-1] / hv[-1]

    def deriv1(self, u: float) -> NDArray[np.float64]:
        """dP/du (D,) at a clamped scalar u."""
        i, w = self.locate1(u)
        dv = (w**self._dpows) @ self.dcoef[i]
        if not self.rational:
            return dv
        hv = (w**self._pows) @ self.coef[i]
        return (dv[:-1] - hv[:-1] / hv[-1] * dv[-1]) / hv[-1]
