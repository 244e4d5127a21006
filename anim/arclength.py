"""Arc length s(u) = ∫|P'(u)| du of a curve and its inverse u(s), from a table built once.

Two methods:

* ``"forward"`` — the lecture's forward-differencing table exactly: sample u at equal
  steps, accumulate chord lengths, invert by binary search plus linear interpolation
  between the bracketing entries. Kept as the baseline (it always under-estimates).
* ``"gauss"`` (default) — adaptive Gauss–Legendre panels whose error is checked while they
  are built: a panel is accepted when the 8-point rule on it agrees with the rule on its two
  halves to its share of the tolerance (1e-10 of L), and the halves are kept. A smooth
  segment needs one or two panels, so the table is O(keys) in memory and build time.
  Each panel then carries polynomial fits of s(u) and of u(s), checked against the
  quadrature to 1 % of the tolerance (anim.panels: panels are cut until they pass), so
  a lookup is one binary search and one Horner pass either way. Panels whose fits never
  pass fall back to the 8-point rule on [panel start, u] for s(u) and to safeguarded Newton
  steps on it (a bracket is kept, so it never leaves the panel) for u(s).

A table is built on its first use. `ArcLength.prepare` builds many at once (anim.arc_tables:
the panels of every curve refined in one pass, each table bit for bit as built alone), which
is how a scene of many short tracks avoids paying a table's fixed cost per track. The same
kernels serve `ArcLengthStack`, which puts many objects' panels side by side for the batched
per-frame engine (anim.engine): one table per object, one lookup for all.

Degenerate geometry never divides by zero: panels that do not move (repeated keys,
zero-length spans) are kept as flat entries, and where |P'| = 0 (cusps) the fits are
checked in s (|δu|·|P'|), so positions stay exact where u(s) is ill-conditioned. On a flat
stretch (s stops growing) u(s) is the *first* u reaching s. The table remembers the curve's
`version` and is rebuilt on the next call after any `curve.update`, so it cannot serve stale
lengths.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Protocol, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.arc_tables import (
    GaussTable,
    PanelCurves,
    fit_tables,
    gauss_tables,
    norm_of_columns,
    stackable,
)
from anim.errors import ArcLengthError
from anim.panels import PanelTable
from anim.ragged import RaggedTable, sorted_distinct

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]

__all__ = ["METHODS", "ArcLength", "ArcLengthStack"]

METHODS: tuple[str, ...] = ("gauss", "forward")

_FORWARD_PER_SEGMENT = 32  # default table intervals per piece (forward)
_MAX_TICKS = 10_000_000
_NEWTON_SHARPEN = 1.0  # Newton stops at |s(u) − s| <= this × the table's tolerance (then
# takes one more step)


class _CurveLike(Protocol):
    """What ArcLength needs from a curve (anim.curves.Curve provides it)."""

    @property
    def domain(self) -> tuple[float, float]: ...
    @property
    def version(self) -> int: ...
    def evaluate(self, u: ArrayLike) -> F64: ...
    def derivative(self, u: ArrayLike) -> F64: ...
    def breakpoints(self) -> F64: ...


# ---------------------------------------------------------------------- one curve


class ArcLength:
    """Arc-length table of one curve: `length`, `s(u)`, `u(s)`, equal-arc parameters, ticks.

    `samples` is the number of equal-u intervals over the whole domain: the table itself
    for "forward" (default 32 per curve segment), extra starting panels before adaptive
    refinement for "gauss" (default: one per segment). `tolerance` (gauss only) is the
    relative target for s (of L); u(s) is solved far below it. The curve's domain is checked
    at once; the table is built on first use (or by `prepare`, with others).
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
        self._u_nodes: F64 = np.zeros(2)
        self._s_nodes: F64 = np.zeros(2)
        self._panels: PanelTable | None = None  # gauss: the fitted panels, on first lookup
        self._gauss: GaussTable | None = None  # the table's thresholds, for its fits
        self._linear = method == "forward"
        self._length = 0.0
        self._tol_abs = 0.0
        self._checked: tuple[int, F64] | None = None  # (curve version, its checked breaks)
        self._breaks()  # a bad domain is refused now; the table is built on first use

    # ------------------------------------------------------------------ building

    @property
    def curve(self) -> Any:
        """The curve this table measures."""
        return self._curve

    def _fresh(self) -> None:
        """Rebuild if the curve changed since the table was built."""
        if self._curve.version != self._version:
            ArcLength.prepare([self])

    @staticmethod
    def prepare(tables: Sequence[ArcLength], fits: bool = False) -> None:
        """Bring every table up to date at once: stale gauss tables of curves with a
        piecewise table are built together (anim.arc_tables: one pass of numpy calls for all
        their panels, each table's panels, tolerance and fits its own — bit for bit the
        table it would build alone), others one by one; `fits` also fits every gauss
        table's panels (what lookups need) in one pass."""
        stale = [t for t in tables if t._curve.version != t._version]
        for t in stale:
            if t.method == "forward":
                t._build_forward()
        gauss = [t for t in stale if t.method == "gauss"]
        curves: dict[tuple[int, ...], PanelCurves] = {}  # a group's curves, stacked once
        for group in _batches(gauss):
            pc = curves[_key(group)] = PanelCurves([t._curve for t in group])
            built = gauss_tables(pc, [t._start_nodes() for t in group],
                                 [t.tolerance for t in group])
            for t, g in zip(group, built, strict=True):
                t._set_gauss(g)
        for t in stale:
            t._version = t._curve.version
            t.rebuilds += 1
        if fits:
            unfitted = [t for t in tables if t.method == "gauss" and t._panels is None]
            for group in _batches(unfitted):
                ArcLength._fit(group, curves.get(_key(group)))

    def _breaks(self) -> F64:
        """The checked domain ends and joins (u0, …, u1) of the curve's current version
        (the constructor's check serves the first build)."""
        v = self._curve.version
        if self._checked is not None and self._checked[0] == v:
            return self._checked[1]
        b = np.asarray(self._curve.breakpoints(), dtype=np.float64)
        u0, u1 = (float(x) for x in self._curve.domain)
        if not (math.isfinite(u0) and math.isfinite(u1) and u1 > u0):
            raise ArcLengthError(f"curve domain must be finite with u1 > u0, got ({u0}, {u1})")
        b = sorted_distinct(np.clip(np.concatenate([[u0, u1], b]), u0, u1))[0]
        self._checked = (v, b)
        return b

    def _speed(self, u: F64) -> F64:
        """|P'(u)|."""
        d = np.asarray(self._curve.derivative(u), dtype=np.float64)
        return norm_of_columns([d[..., i] for i in range(d.shape[-1])])

    def _panel_speed(self, rows: I64, u: F64) -> F64:
        """SpeedFn of one curve: the curve finds each u's segment itself."""
        return self._speed(u.reshape(-1)).reshape(u.shape)

    def _build_forward(self) -> None:
        """The seed's table: equal u steps, cumulative chord lengths."""
        b = self._breaks()
        n = self.samples or _FORWARD_PER_SEGMENT * (b.size - 1)
        u = np.linspace(b[0], b[-1], n + 1)
        p = np.asarray(self._curve.evaluate(u), dtype=np.float64)
        chords = np.sqrt(np.sum(np.diff(p, axis=0) ** 2, axis=-1))
        s = np.concatenate([[0.0], np.cumsum(chords)])
        self._set_table(u, s)
        self._linear = True
        self._tol_abs = 0.0

    def _start_nodes(self) -> F64:
        """The gauss table's first panel ends: the breaks, plus `samples` equal steps."""
        b = self._breaks()
        if self.samples is None:
            return b
        return sorted_distinct(np.concatenate([b, np.linspace(b[0], b[-1],
                                                              self.samples + 1)]))[0]

    def _set_gauss(self, g: GaussTable) -> None:
        self._set_table(g.u, g.s)
        self._gauss = g
        self._linear = False
        self._tol_abs = _NEWTON_SHARPEN * g.tol_s

    @staticmethod
    def _fit(tables: Sequence[ArcLength], pc: PanelCurves | None = None) -> None:
        """Fit the panels of gauss tables (built, not yet fitted) in one pass (pc: their
        curves, if already stacked); s at every node and L are the same before and after."""
        gauss = [t._gauss for t in tables]
        assert all(g is not None for g in gauss)
        pc = PanelCurves([t._curve for t in tables]) if pc is None else pc
        fitted = fit_tables(pc, gauss)  # type: ignore[arg-type]
        for t, table in zip(tables, fitted, strict=True):
            t._u_nodes, t._s_nodes = table.u_start, table.s_start
            t._last = t._u_nodes.size - 2
            t._panels = table

    def _fitted(self) -> PanelTable:
        """The panels with their fits, built on the first lookup (a length alone needs
        none)."""
        if self._panels is None:
            ArcLength._fit([self])
        assert self._panels is not None
        return self._panels

    def _set_table(self, u: F64, s: F64) -> None:
        """Store the table's nodes (u, s) and its length."""
        self._u_nodes = u
        self._s_nodes = s
        self._length = float(s[-1])
        ds = np.diff(s)
        self._inv_ds = np.where(ds > 0.0, 1.0 / np.where(ds > 0.0, ds, 1.0), 0.0)
        self._last = u.size - 2  # index of the last panel
        self._panels = None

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
        if not self._linear:
            self._fitted()
        return self._u_nodes.copy(), self._s_nodes.copy()

    @property
    def panels(self) -> tuple[PanelTable, float]:
        """(fitted panels, Newton's |s| tolerance): what ArcLengthStack stacks (gauss only)."""
        self._fresh()
        if self._linear:
            raise ArcLengthError("a forward-differencing table has no fitted panels")
        return self._fitted(), self._tol_abs

    @overload
    def s(self, u: float) -> float: ...
    @overload
    def s(self, u: NDArray[Any] | list[float]) -> F64: ...
    def s(self, u: ArrayLike) -> float | F64:
        """Distance along the curve from the domain start to u (u clamped to the domain)."""
        self._fresh()
        scalar = isinstance(u, float | int) and not isinstance(u, bool)
        uu = _as_values(u, "curve parameter u")
        flat = np.clip(uu.reshape(-1), self._u_nodes[0], self._u_nodes[-1])
        if self._linear:
            out = np.interp(flat, self._u_nodes, self._s_nodes)
        else:
            table = self._fitted()
            j = np.searchsorted(table.u_start, flat, side="right") - 1  # u1: the sentinel
            out = table.s(self._panel_speed, j, flat)
        return float(out[0]) if scalar else out.reshape(uu.shape)

    @overload
    def u(self, s: float) -> float: ...
    @overload
    def u(self, s: NDArray[Any] | list[float]) -> F64: ...
    def u(self, s: ArrayLike) -> float | F64:
        """Inverse arc length: the first parameter u at distance s (s clamped to [0, L])."""
        self._fresh()
        scalar = isinstance(s, float | int) and not isinstance(s, bool)
        ss = _as_values(s, "arc length s")
        flat = np.clip(ss.reshape(-1), 0.0, self._length)
        if not self._linear:
            table = self._fitted()
            j = np.maximum(np.searchsorted(table.s_start, flat, side="left") - 1, 0)
            out = table.u(self._panel_speed, j, flat, np.full(flat.shape, self._tol_abs))
        else:  # the seed's lookup: binary search + linear interpolation
            j = np.maximum(np.searchsorted(self._s_nodes, flat, side="left") - 1, 0)
            j = np.minimum(j, self._last)
            s0 = self._s_nodes[j]
            t = np.minimum((flat - s0) * self._inv_ds[j], 1.0)
            out = self._u_nodes[j] + t * (self._u_nodes[j + 1] - self._u_nodes[j])
        return float(out[0]) if scalar else out.reshape(ss.shape)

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
        self._fresh()
        return (
            f"<ArcLength {self.method}: L={self._length:.12g}, {self._u_nodes.size - 1} intervals>"
        )


# ---------------------------------------------------------------------- many curves


class ArcLengthStack:
    """Several curves' gauss tables side by side: s(u) and u(s) for (object, value) pairs.

    `speed(owner, panel_rows, u)` gives |P'| for the stacked panels (the engine evaluates
    every object's derivative table at once; only inexact panels ask for it); the panels,
    their fits and tolerances are each table's own, so an object's answer does not depend on
    the others in the stack.
    """

    def __init__(self, tables: Sequence[ArcLength],
                 speed: Callable[[I64, I64, F64], F64]) -> None:
        if any(t.method != "gauss" for t in tables):
            raise ArcLengthError("ArcLengthStack stacks gauss tables only")
        ArcLength.prepare(tables, fits=True)  # every stale table built and fitted in one pass
        parts = [t.panels for t in tables]
        fits = [p[0] for p in parts]
        self._table = PanelTable.stack(fits)
        rows = [f.u_start.size for f in fits]
        self._u = RaggedTable.from_flat(self._table.u_start, rows)  # panel starts, then u1
        self._s = RaggedTable.from_flat(self._table.s_start, rows)  # panel starts in s, then L
        self._tol = np.array([p[1] for p in parts])
        self.length = np.array([f.length for f in fits])
        self.u0 = np.array([float(f.u_start[0]) for f in fits])
        self.u1 = np.array([float(f.u_start[-1]) for f in fits])
        self._owner = np.repeat(np.arange(len(parts), dtype=np.intp), self._u.n)
        self._speed3 = speed

    @property
    def owner(self) -> I64:
        """Object of each stacked panel row (sentinels included)."""
        return self._owner

    @property
    def starts(self) -> F64:
        """u at the start of each stacked panel row."""
        return self._u.values

    def _speed(self, rows: I64, u: F64) -> F64:
        return self._speed3(self._owner[rows], rows, u)

    def s(self, oi: I64, u: F64) -> F64:
        """s(u) of object oi (u clamped to its domain)."""
        uc = np.minimum(np.maximum(u, self.u0[oi]), self.u1[oi])
        rows = self._u.off[oi] + (self._u.search(oi, uc, "right") - 1)
        return self._table.s(self._speed, rows, uc)

    def u(self, oi: I64, s: F64) -> F64:
        """The first u of object oi at distance s (s clamped to [0, L])."""
        sc = np.minimum(np.maximum(s, 0.0), self.length[oi])
        rows = self._s.off[oi] + np.maximum(self._s.search(oi, sc, "left") - 1, 0)
        return self._table.u(self._speed, rows, sc, self._tol[oi])

    def s_in_rows(self, rows: I64, u: F64) -> F64:
        """s(u) where the caller found the panel rows (u inside their objects' domains)."""
        return self._table.s(self._speed, rows, u)

    def panel_segment(self, breaks: RaggedTable) -> I64:
        """Segment (local index in each object's breaks) holding each panel's start."""
        return np.minimum(breaks.search(self._owner, self._u.values, "right") - 1,
                          breaks.n[self._owner] - 2)


# ---------------------------------------------------------------------- helpers


def _as_values(x: ArrayLike, what: str) -> F64:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ArcLengthError(f"{what} must be a number or an array of numbers, got {x!r}") from None
    if arr.size and np.isnan(arr).any():
        raise ArcLengthError(f"{what} contains NaN; give finite values")
    return arr


def _key(group: Sequence[ArcLength]) -> tuple[int, ...]:
    """A group of tables by the identity of its curves, in order."""
    return tuple(id(t._curve) for t in group)


def _batches(tables: Sequence[ArcLength]) -> list[list[ArcLength]]:
    """Tables that build together: curves with piecewise tables of one dimension; any
    other curve alone."""
    groups: dict[int, list[ArcLength]] = {}
    out: list[list[ArcLength]] = []
    for t in tables:
        if stackable(t._curve):
            groups.setdefault(t._curve.piecewise.dim, []).append(t)  # type: ignore[attr-defined]
        else:
            out.append([t])
    return [*groups.values(), *out]
