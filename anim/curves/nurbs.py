"""NURBS of any degree, converted once per span to power-basis tables in homogeneous coordinates.

Per non-empty knot span [t_i, t_i+1) the B-spline basis functions N_{i-p..i, p} are polynomials;
the Cox–de Boor recursion is run on their coefficient arrays (all spans at once), so the curve
becomes the same `Piecewise` table as every cubic family: one segment lookup and Horner's rule
per sample, then a division by the weight. Domain is [t_p, t_N] of the knots as given.
"""

from __future__ import annotations

import operator
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from anim._validate import as_finite_array, as_positive_array
from anim.curves.base import Built, ControlPolygon, Curve
from anim.curves.piecewise import Piecewise
from anim.errors import CurveError
from anim.ragged import sorted_distinct

__all__ = [
    "NurbsCurve",
    "bspline_table",
    "clamped_uniform_knots",
    "greville",
    "validate_knots",
]


def clamped_uniform_knots(n: int, p: int) -> NDArray[np.float64]:
    """p+1 zeros, 1 … n-p-1, p+1 copies of n-p: the default knots (domain [0, n-p])."""
    inner = np.arange(1, n - p, dtype=np.float64)
    end = float(n - p)
    return np.concatenate([np.zeros(p + 1), inner, np.full(p + 1, end)])


def greville(knots: NDArray[np.float64], n: int, p: int) -> NDArray[np.float64]:
    """Greville abscissae g_k = mean(t_k+1 … t_k+p), clamped into the domain [t_p, t_n]."""
    if p == 0:
        g = knots[:n].copy()
    else:
        c = np.concatenate([[0.0], np.cumsum(knots)])
        k = np.arange(n)
        g = (c[k + p + 1] - c[k + 1]) / p
    return np.clip(g, knots[p], knots[n])


def validate_knots(value: Any, n: int, p: int) -> NDArray[np.float64]:
    """Knot vector of length n+p+1, finite, non-decreasing, non-empty domain, interior
    multiplicity at most p (so the curve stays connected)."""
    m = n + p + 1
    t = as_finite_array(value, "nurbs knots", error=CurveError)
    if t.ndim != 1 or t.shape[0] != m:
        raise CurveError(
            f"nurbs knots must be a list of N + degree + 1 = {n} + {p} + 1 = {m} numbers "
            f"for {n} keys of degree {p}, got shape {t.shape}"
        )
    dec = np.nonzero(np.diff(t) < 0)[0]
    if dec.size:
        i = int(dec[0])
        raise CurveError(
            f"nurbs knots must be non-decreasing, but knot {i + 1} ({t[i + 1]:g}) < knot {i} "
            f"({t[i]:g})"
        )
    lo, hi = t[p], t[n]
    if not hi > lo:
        raise CurveError(
            f"nurbs knot domain [t_p, t_N] = [{lo:g}, {hi:g}] is empty; knots p={p} and N={n} "
            "must differ"
        )
    knot, count = _max_interior_multiplicity(t, n, p)
    if count > p:
        raise CurveError(
            f"nurbs interior knot {knot:g} is repeated {count} times; at most the "
            f"degree ({p}) keeps the curve connected"
        )
    return t


def _max_interior_multiplicity(t: NDArray[np.float64], n: int, p: int) -> tuple[float, int]:
    """The most repeated knot strictly inside the domain (t_p, t_N) and its count ((nan, 1)
    when there is none: the curve is then C^(p-1) everywhere)."""
    inner = t[p + 1 : n]
    inner = inner[(inner > t[p]) & (inner < t[n])]
    if not inner.size:
        return float("nan"), 1
    vals, counts = sorted_distinct(inner)
    j = int(np.argmax(counts))
    return float(vals[j]), int(counts[j])


def _basis_polynomials(
    t: NDArray[np.float64], p: int, spans: NDArray[np.intp]
) -> NDArray[np.float64]:
    """(S, p+1 basis, p+1 powers ascending in w) — N_{i-p+j,p}(t_i + h w) for each span i."""
    s = spans.shape[0]
    h = t[spans + 1] - t[spans]
    ti = t[spans]
    cur = np.zeros((s, p + 1, p + 1))
    cur[:, p, 0] = 1.0
    for k in range(1, p + 1):
        nxt = np.zeros_like(cur)
        for j in range(p - k, p + 1):
            b = spans - p + j  # basis index
            acc = np.zeros((s, p + 1))
            if j >= p - k + 1:  # left term uses N_{b,k-1} (slot j)
                den = t[b + k] - t[b]
                ok = den > 0
                inv = np.where(ok, 1.0 / np.where(ok, den, 1.0), 0.0)
                a0 = (ti - t[b]) * inv  # (u - t_b)/den = a0 + a1 w
                a1 = h * inv
                c = cur[:, j]
                acc += a0[:, None] * c
                acc[:, 1:] += a1[:, None] * c[:, :-1]
            if j + 1 <= p:  # right term uses N_{b+1,k-1} (slot j+1)
                den = t[b + k + 1] - t[b + 1]
                ok = den > 0
                inv = np.where(ok, 1.0 / np.where(ok, den, 1.0), 0.0)
                a0 = (t[b + k + 1] - ti) * inv  # (t_{b+k+1} - u)/den = a0 - a1 w
                a1 = h * inv
                c = cur[:, j + 1]
                acc += a0[:, None] * c
                acc[:, 1:] -= a1[:, None] * c[:, :-1]
            nxt[:, j] = acc
        cur = nxt
    return cur


def bspline_table(
    t: NDArray[np.float64],
    p: int,
    ctrl: NDArray[np.float64],
    weights: NDArray[np.float64] | None = None,
) -> Piecewise:
    """Piecewise power-basis table of the (rational if weights given) B-spline on knots t."""
    n = ctrl.shape[0]
    i = np.arange(p, n)
    spans = i[t[i + 1] > t[i]].astype(np.intp)
    basis = _basis_polynomials(t, p, spans)  # (S, p+1, p+1)
    if weights is None:
        pw = ctrl
    else:
        pw = np.hstack([ctrl * weights[:, None], weights[:, None]])
    g = pw[spans[:, None] - p + np.arange(p + 1)[None, :]]  # (S, p+1, Dh)
    coef_asc = np.einsum("sjm,sjd->smd", basis, g)
    breaks = np.concatenate([t[spans], [t[spans[-1] + 1]]])
    return Piecewise(breaks, coef_asc[:, ::-1, :], rational=weights is not None)


def _as_degree(value: Any) -> int:
    try:
        p = operator.index(value)
    except TypeError:
        raise CurveError(f"nurbs degree must be an integer >= 1, got {value!r}") from None
    if isinstance(value, bool) or p < 1:
        raise CurveError(f"nurbs degree must be an integer >= 1, got {value!r}")
    return int(p)


class NurbsCurve(Curve):
    """Non-uniform rational B-spline: `degree` (3), `weights` (N,) > 0 (all 1), `knots`
    (N + degree + 1, default clamped uniform, domain [0, N - degree])."""

    family = "nurbs"
    OPTIONS: ClassVar[dict[str, Any]] = {"degree": 3, "weights": None, "knots": None}

    def _build(self, keys: NDArray[np.float64], options: dict[str, Any]) -> Built:
        p = _as_degree(options["degree"])
        n = keys.shape[0]
        self._need(keys, p + 1, f"a degree-{p} NURBS")
        if options["weights"] is None:
            wts = np.ones(n)
        else:
            wts = as_positive_array(options["weights"], "nurbs weights", shape=(n,))
        if options["knots"] is None:
            t = clamped_uniform_knots(n, p)
        else:
            t = validate_knots(options["knots"], n, p)
        rational = bool(np.any(wts != 1.0))
        pp = bspline_table(t, p, keys, wts if rational else None)
        mult = _max_interior_multiplicity(t, n, p)[1]
        label = f"NURBS (degree {p}{', rational' if rational else ''})"
        t.flags.writeable = False
        wts.flags.writeable = False
        self._knots = t
        self._weights = wts
        return Built(
            pp,
            ControlPolygon.chain(keys, weights=wts),
            greville(t, n, p),
            f"C{p - mult}",
            False,
            label,
        )

    @property
    def knots(self) -> NDArray[np.float64]:
        """The knot vector in use (N + degree + 1, read-only)."""
        return self._knots

    @property
    def weights(self) -> NDArray[np.float64]:
        """The weights in use, one per key (read-only)."""
        return self._weights

    @property
    def degree(self) -> int:
        """Polynomial degree p."""
        return int(self._options["degree"])
