"""Building adaptive Gauss–Legendre arc-length tables (anim.arclength) for many curves at once.

A scene of a thousand short tracks would otherwise pay the fixed cost of a table build — a
few hundred small numpy calls — a thousand times. Here the panels of every curve are
refined in one pass: each round of the adaptive rule, the second-quadrature check and the
fits (anim.panels) is one set of numpy calls for all of them. Every step is per panel, and
the only per-curve sums (the length estimate, s along the table) run in each curve's own
panel order, so a table comes out bit for bit the same whether it is built alone or with
others.

Each panel is handed to the speed function by a row key: its global segment in the
curves' stacked `Piecewise` tables (anim.curves), so the coefficients of all nodes of a
panel are gathered once; a curve-like object without a piecewise table is built alone,
with row 0 and its own `derivative`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.curves.piecewise import Piecewise
from anim.panels import (
    FittedPanels,
    PanelRules,
    PanelTable,
    checked_lengths,
    fit_panels,
    panel_order,
    partial_lengths,
)
from anim.ragged import RaggedTable

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]

__all__ = ["GaussTable", "PanelCurves", "fit_tables", "gauss_tables", "norm_of_columns",
           "stackable"]

MAX_ROUNDS = 60  # halvings; 2^-60 of a segment is far below any useful width
TINY_LENGTH = 1e-200  # below this a length has too few significant bits to refine on
MAX_PENDING = 2_000_000  # safety net: never refine more of one curve's panels in a round
_NOISE_ULPS = 64.0  # a table's floor: this many ulps of the curve's largest coordinate
_MIN_WIDTH_SHARE = 1e-13  # panels are never cut narrower than this share of the domain
_STILL_SHARE = 1e-12  # a panel slower than this share of L per domain width stands still


@dataclass(frozen=True)
class GaussTable:
    """One curve's table: panel ends u and s at them (P + 1,), and the thresholds its fits
    are held to (tol_s: |s| tolerance; still_speed; the minimum width follows from u)."""

    u: F64
    s: F64
    tol_s: float
    still_speed: float


def norm_of_columns(columns: Sequence[F64]) -> F64:
    """|v| of vectors given by their coordinate arrays, squares summed in order (numpy's
    reduction over a short axis costs several times more, and rounds the same for D ≤ 3)."""
    sq = columns[0] * columns[0]
    for c in columns[1:]:
        sq += c * c
    return np.sqrt(sq)


def stackable(curve: Any) -> bool:
    """True for curves with a piecewise table (anim.curves.Curve): they build together."""
    return isinstance(getattr(curve, "piecewise", None), Piecewise)


class PanelCurves:
    """|P'| and P for panels of several curves, by row key (see the module docstring)."""

    def __init__(self, curves: Sequence[Any]) -> None:
        self.curves = list(curves)
        if all(stackable(c) for c in curves):
            pieces: list[Piecewise] = [c.piecewise for c in curves]
            self._stacked(pieces[0] if len(pieces) == 1 else Piecewise.stack(pieces), pieces)
        elif len(curves) == 1:
            self.pp: Piecewise | None = None
            self.seg_off = np.zeros(1, dtype=np.intp)
            self.owner = np.zeros(1, dtype=np.intp)
        else:
            raise ValueError("curves without a piecewise table are built one at a time")

    @classmethod
    def of_stack(cls, pp: Piecewise, pieces: Sequence[Piecewise]) -> PanelCurves:
        """Row keys over an existing stack `pp` of `pieces` (the engine's): no second copy."""
        out = cls.__new__(cls)
        out.curves = []
        out._stacked(pp, pieces)
        return out

    def _stacked(self, pp: Piecewise, pieces: Sequence[Piecewise]) -> None:
        self.pp = pp
        counts = np.array([p.segments for p in pieces], dtype=np.intp)
        self.seg_off = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)
        self.owner = np.repeat(np.arange(len(pieces), dtype=np.intp), counts)
        self._breaks = [p.breaks for p in pieces]

    def rows_of(self, starts: Sequence[F64]) -> I64:
        """Row keys of panels starting at starts[c] in curve c, for every curve at once
        (the segment holding each start), flat in curve order."""
        a = np.concatenate(starts)
        if self.pp is None:
            return np.zeros(a.shape[0], dtype=np.intp)
        owner = np.repeat(np.arange(len(starts), dtype=np.intp), [x.size for x in starts])
        local = np.minimum(np.maximum(self._break_table.search(owner, a, "right") - 1, 0),
                           self._break_table.n[owner] - 2)
        return self.seg_off[owner] + local

    @cached_property
    def _break_table(self) -> RaggedTable:
        """Every curve's breaks, searched exactly per curve (anim.ragged)."""
        return RaggedTable(self._breaks)

    def _local(self, rows: I64, u: F64) -> F64:
        assert self.pp is not None
        return (u - self.pp.breaks[rows]) * self.pp.inv_h[rows]

    def speed(self, rows: I64, u: F64) -> F64:
        """|P'| at u (k, M) of panels rows (M,)."""
        if self.pp is None:
            d = np.moveaxis(np.asarray(self.curves[0].derivative(u.reshape(-1)),
                                       dtype=np.float64).reshape(*u.shape, -1), -1, 0)
        else:
            d = self.pp.deriv_rows(rows, self._local(rows, u))
        return norm_of_columns(list(d))

    def largest(self, rows: I64, u: F64) -> F64:
        """Per curve, the largest |coordinate| at points u (M,) of panels rows."""
        if self.pp is None:
            return np.array([float(np.abs(np.asarray(self.curves[0].evaluate(u))).max())])
        p = self.pp.value_at(rows, np.clip(self._local(rows, u), 0.0, 1.0))
        out = np.zeros(self.seg_off.size)
        np.maximum.at(out, self.owner[rows], np.abs(p).max(axis=1))
        return out


def _sums(owner: I64, x: F64, n: int) -> F64:
    """Per-curve sums of x, each curve's entries added in order (as alone)."""
    return np.asarray(np.bincount(owner, weights=x, minlength=n), dtype=np.float64)


def gauss_tables(pc: PanelCurves, start_nodes: Sequence[F64],
                 tolerances: Sequence[float]) -> list[GaussTable]:
    """Adaptive tables of curves (starting panels between `start_nodes`, the breaks at
    least): accept a panel when the 8-point rule on it matches the rule on its halves to
    its share (∝ Δu) of tolerance · L, then check every length by a second quadrature
    (anim.panels.checked_lengths)."""
    n = len(pc.curves)
    rows = pc.rows_of([b[:-1] for b in start_nodes])
    a = np.concatenate([b[:-1] for b in start_nodes])
    e = np.concatenate([b[1:] for b in start_nodes])
    ends = pc.rows_of([b[-1:] for b in start_nodes])
    scale = pc.largest(np.concatenate([rows, ends]),
                       np.concatenate([a, [b[-1] for b in start_nodes]]))
    width = np.array([float(b[-1] - b[0]) for b in start_nodes])
    noise = _NOISE_ULPS * np.finfo(np.float64).eps * scale
    whole = partial_lengths(pc.speed, rows, a, e)[0]
    estimate = _sums(pc.owner[rows], whole, n)
    tol_s = np.maximum(np.asarray(tolerances) * estimate, noise)
    still = np.maximum(_STILL_SHARE * estimate, noise) / width
    rules = _rules(pc, tol_s, width, still)
    tiny = (estimate < TINY_LENGTH)[pc.owner]
    rows, a, ds = _refine(pc, rows, a, e, whole, rules, tiny)
    e = _panel_ends(pc.owner[rows], a, np.array([b[-1] for b in start_nodes]))
    rows, a, ds = checked_lengths(pc.speed, rows, a, e, ds, rules)
    counts = np.bincount(pc.owner[rows], minlength=n)
    cut = np.cumsum(counts)[:-1]
    out = []
    for c, (ac, dc) in enumerate(zip(np.split(a, cut), np.split(ds, cut), strict=True)):
        out.append(GaussTable(np.append(ac, start_nodes[c][-1]),
                              np.concatenate([[0.0], np.cumsum(dc)]), float(tol_s[c]),
                              float(still[c])))
    return out


def _rules(pc: PanelCurves, tol_s: F64, width: F64, still: F64) -> PanelRules:
    """Per-curve thresholds (tolerance, domain width, still speed) as rules by row key."""
    return PanelRules(*(x[pc.owner] for x in (tol_s, tol_s / width, _MIN_WIDTH_SHARE * width,
                                              still)))


def _refine(pc: PanelCurves, rows: I64, a: F64, e: F64, whole: F64, rules: PanelRules,
            tiny: NDArray[np.bool_]) -> tuple[I64, F64, F64]:
    """The adaptive rounds: halve every panel whose rule disagrees with its halves'."""
    done: list[tuple[I64, F64, F64]] = []
    for r in range(MAX_ROUNDS):
        m = 0.5 * (a + e)
        n = a.shape[0]  # both halves in one pass (each panel's own arithmetic)
        halves = partial_lengths(pc.speed, np.concatenate([rows, rows]),
                                 np.concatenate([a, m]), np.concatenate([m, e]))[0]
        left, right = halves[:n], halves[n:]
        du = e - a
        ok = np.abs(whole - left - right) <= rules.tol_per_u[rows] * du
        # panels that (all but) stand still, or too narrow / too small to resolve
        ok |= ((whole <= rules.still_speed[rows] * du) | (du <= rules.min_width[rows])
               | tiny[rows] | (r == MAX_ROUNDS - 1))
        if not ok.all():  # safety net: a curve with too many pending panels stops here
            pending = np.bincount(pc.owner[rows[~ok]], minlength=pc.seg_off.size)
            ok |= (pending > MAX_PENDING)[pc.owner[rows]]
        done += [(rows[ok], a[ok], left[ok]), (rows[ok], m[ok], right[ok])]
        if ok.all():
            break
        bad = ~ok
        rows = np.concatenate([rows[bad], rows[bad]])
        a, e = np.concatenate([a[bad], m[bad]]), np.concatenate([m[bad], e[bad]])
        whole = np.concatenate([left[bad], right[bad]])
    dr = np.concatenate([d[0] for d in done])
    da, dl = np.concatenate([d[1] for d in done]), np.concatenate([d[2] for d in done])
    order = panel_order(dr, da)
    return dr[order], da[order], dl[order]


def _panel_ends(owner: I64, a: F64, table_end: F64) -> F64:
    """Each panel's end: the next panel's start, or its table's end for a table's last."""
    e = np.append(a[1:], 0.0)
    last = np.append(owner[1:] != owner[:-1], True)
    e[last] = table_end[owner[last]]
    return e


def fit_tables(pc: PanelCurves, tables: Sequence[GaussTable]) -> list[PanelTable]:
    """Fitted panels (anim.panels.fit_panels) of the tables of curves pc, all in one pass."""
    rows = pc.rows_of([t.u[:-1] for t in tables])
    a, e = np.concatenate([t.u[:-1] for t in tables]), np.concatenate([t.u[1:] for t in tables])
    sa, se = np.concatenate([t.s[:-1] for t in tables]), np.concatenate([t.s[1:] for t in tables])
    rules = _rules(pc, np.array([t.tol_s for t in tables]),
                   np.array([float(t.u[-1] - t.u[0]) for t in tables]),
                   np.array([t.still_speed for t in tables]))
    fitted = fit_panels(pc.speed, rows, a, e, sa, se, rules)
    return _split_tables(fitted, pc.owner[fitted.rows], tables)


def _split_tables(f: FittedPanels, owner: I64, tables: Sequence[GaussTable]
                  ) -> list[PanelTable]:
    """Each table's own PanelTable out of fitted panels of several (in table order): views
    of one stack built in one pass."""
    counts = np.bincount(owner, minlength=len(tables))
    ends = np.array([(float(t.u[-1]), float(t.s[-1])) for t in tables])
    return PanelTable.of_tables(f, counts, ends[:, 0], ends[:, 1]).parts(counts)
