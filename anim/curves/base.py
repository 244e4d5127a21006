"""The `Curve` interface every spline family implements, and the control polygon it shows.

A curve owns its keys and options, turns them once (per construction or `update`) into a
`Piecewise` coefficient table, and answers `evaluate` / `derivative` from that table. Parameters
outside the domain are clamped to it; NaN raises `CurveError`. Every rebuild draws a fresh
`version` from one process-wide counter, so a cache that remembers (curve, version) can never
serve values of an older shape — not even of another curve that happened to reuse the object id.
"""

from __future__ import annotations

import itertools
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim._validate import as_points, check_options
from anim.curves.piecewise import Piecewise
from anim.errors import CurveError

__all__ = ["Built", "ControlPolygon", "Curve", "in_place_updates"]

_VERSIONS = itertools.count(1)


def in_place_updates() -> int:
    """How many `Curve.update` calls the process has made: a cache over many curves checks
    this one number per use and compares versions only when it moved."""
    return _UPDATES[0]


_UPDATES = [0]


def _readonly(a: NDArray[Any]) -> NDArray[Any]:
    """Mark an array we hand out as read-only (callers must copy to modify)."""
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class ControlPolygon:
    """What to draw for a curve's controls: markers, polygon edges, which markers are keys."""

    points: NDArray[np.float64]  # (K, D)
    edges: NDArray[np.intp]  # (E, 2) indices into points
    is_key: NDArray[np.bool_]  # (K,) True for the user's keys, False for handles/control points
    weights: NDArray[np.float64]  # (K,) 1.0 unless NURBS

    @staticmethod
    def chain(
        points: NDArray[np.float64],
        is_key: NDArray[np.bool_] | None = None,
        weights: NDArray[np.float64] | None = None,
        closed: bool = False,
    ) -> ControlPolygon:
        """Polygon through `points` in order (optionally closed)."""
        k = points.shape[0]
        idx = np.arange(k, dtype=np.intp)
        edges = np.stack([idx[:-1], idx[1:]], axis=1)
        if closed and k > 2:
            edges = np.vstack([edges, [[k - 1, 0]]])
        return ControlPolygon(
            points=_readonly(np.array(points, dtype=np.float64)),
            edges=_readonly(edges.astype(np.intp)),
            is_key=_readonly(np.ones(k, bool) if is_key is None else np.asarray(is_key, bool)),
            weights=_readonly(np.ones(k) if weights is None else np.array(weights, np.float64)),
        )


@dataclass(frozen=True)
class Built:
    """Everything a family derives from its keys and options in one rebuild."""

    pp: Piecewise
    polygon: ControlPolygon
    key_parameters: NDArray[np.float64]
    continuity: str
    interpolates: bool
    label: str  # human name incl. variant, e.g. "Catmull-Rom (centripetal)"


class Curve(ABC):
    """One spline family behind the common interface (see docs/INTERFACES.md).

    `evaluate(u)` / `derivative(u)`: scalar u -> (D,), array of shape A -> A + (D,).
    u is clamped to `domain`; NaN raises CurveError.
    """

    family: ClassVar[str]
    OPTIONS: ClassVar[dict[str, Any]] = {}  # accepted option names and their defaults

    def __init__(self, keys: ArrayLike, **options: Any) -> None:
        self._raw: dict[str, Any] = {}
        self._install(keys, options)

    # ------------------------------------------------------------- building
    @abstractmethod
    def _build(self, keys: NDArray[np.float64], options: dict[str, Any]) -> Built:
        """Validate family options against `keys` and build the coefficient table."""

    def _install(self, keys: ArrayLike, options: dict[str, Any]) -> None:
        check_options(options, self.OPTIONS, f"{self.family} curves", error=CurveError)
        raw = {**self._raw, **options}
        merged = {**self.OPTIONS, **raw}
        pts = as_points(keys, f"{self.family} keys", error=CurveError)
        built = self._build(pts, merged)  # raises before anything is replaced
        self._keys = _readonly(pts)
        self._raw = raw
        self._options = merged
        self._built = built
        self._pp = built.pp
        self._version = next(_VERSIONS)

    def update(self, keys: ArrayLike | None = None, **options: Any) -> None:
        """Rebuild in place with new keys and/or options (others kept); bumps `version`.

        On bad input the curve is left exactly as it was and CurveError is raised.
        """
        self._install(self._keys if keys is None else keys, options)
        _UPDATES[0] += 1

    @staticmethod
    def _need(keys: NDArray[np.float64], count: int, what: str) -> None:
        """Raise 'X needs at least n keys, got m' when there are too few keys."""
        if keys.shape[0] < count:
            raise CurveError(f"{what} needs at least {count} keys, got {keys.shape[0]}")

    # ------------------------------------------------------------- properties
    @property
    def dim(self) -> int:
        """Number of coordinates D."""
        return int(self._keys.shape[1])

    @property
    def domain(self) -> tuple[float, float]:
        """(u0, u1): the parameter range; evaluation clamps to it."""
        return (self._pp.u0, self._pp.u1)

    @property
    def segment_count(self) -> int:
        """Number of polynomial pieces (non-empty knot spans for NURBS)."""
        return self._pp.segments

    @property
    def continuity(self) -> str:
        """'C0', 'C1', 'C2' (or 'C{p-1}' for NURBS, 'G1' for non-uniform Catmull-Rom; Bézier:
        from its handles, 'C1' / 'G1' / 'C0' at the weakest join)."""
        return self._built.continuity

    @property
    def interpolates(self) -> bool:
        """True when the curve passes through every key."""
        return self._built.interpolates

    @property
    def version(self) -> int:
        """Changes on every rebuild to a value larger than any handed out before, by any curve
        of the process (so the step is 1 only when no other curve was built in between)."""
        return self._version

    @property
    def keys(self) -> NDArray[np.float64]:
        """(N, D) the keys as given (read-only)."""
        return self._keys

    @property
    def options(self) -> dict[str, Any]:
        """The effective options (defaults merged with what was given)."""
        return dict(self._options)

    @property
    def coefficients(self) -> NDArray[np.float64]:
        """(S, order, D or D+1) power-basis table C = M·G in local w, highest power first.

        Rational curves (NURBS) hold homogeneous coordinates (w·P, w). Read-only.
        """
        c = self._pp.coef.view()
        c.flags.writeable = False
        return c

    @property
    def piecewise(self) -> Piecewise:
        """The evaluation kernel (breaks + coefficient table); engines stack these."""
        return self._pp

    # ------------------------------------------------------------- evaluation
    def _clamped(self, u: Any) -> tuple[NDArray[np.float64], tuple[int, ...]]:
        """Flatten u to float64 1-D, reject NaN, clamp into the domain."""
        try:
            arr = np.asarray(u, dtype=np.float64)
        except (TypeError, ValueError):
            raise CurveError(
                f"curve parameter u must be a number or array of numbers, got {u!r}"
            ) from None
        flat = arr.reshape(-1)
        if flat.size:
            lo = flat.min()
            hi = flat.max()
            if lo != lo or hi != hi:  # NaN propagates through min/max
                raise CurveError("curve parameter u contains NaN; give finite values in the domain")
            pp = self._pp
            if lo < pp.u0 or hi > pp.u1:
                flat = np.clip(flat, pp.u0, pp.u1)
        return flat, arr.shape

    def _scalar(self, u: Any) -> float | None:
        """Fast path: a plain Python/numpy scalar as a clamped float, else None."""
        if isinstance(u, float | int | np.floating | np.integer) and not isinstance(u, bool):
            x = float(u)
            if x != x:
                raise CurveError("curve parameter u is NaN; give a finite value in the domain")
            pp = self._pp
            return pp.u0 if x < pp.u0 else (pp.u1 if x > pp.u1 else x)
        return None

    def evaluate(self, u: ArrayLike) -> NDArray[np.float64]:
        """Position P(u): scalar -> (D,), array shape A -> A + (D,). u is clamped to the domain."""
        x = self._scalar(u)
        if x is not None:
            return self._pp.value1(x)
        flat, shape = self._clamped(u)
        if not shape:
            return self._pp.value1(float(flat[0]))
        return np.ascontiguousarray(self._pp.value(flat)).reshape(*shape, self.dim)

    def derivative(self, u: ArrayLike) -> NDArray[np.float64]:
        """Analytic dP/du, shapes as `evaluate`; at a join, that of the segment on the right."""
        x = self._scalar(u)
        if x is not None:
            return self._pp.deriv1(x)
        flat, shape = self._clamped(u)
        if not shape:
            return self._pp.deriv1(float(flat[0]))
        return np.ascontiguousarray(self._pp.deriv(flat)).reshape(*shape, self.dim)

    def second_derivative(self, u: ArrayLike) -> NDArray[np.float64]:
        """Analytic d²P/du² (an extension of the contract: curvature, Newton steps, tests)."""
        flat, shape = self._clamped(u)
        return np.ascontiguousarray(self._pp.deriv2(flat)).reshape(*shape, self.dim)

    # ------------------------------------------------------------- structure
    def breakpoints(self) -> NDArray[np.float64]:
        """Sorted u of the segment joins, both domain ends included (S + 1 values)."""
        return self._pp.breaks.copy()

    def key_parameters(self) -> NDArray[np.float64]:
        """(N,) u where key k sits: k for interpolating families, Greville abscissae otherwise."""
        return self._built.key_parameters.copy()

    def control_polygon(self) -> ControlPolygon:
        """Markers and edges to draw (Bézier handles and B-spline control points included)."""
        return self._built.polygon

    def describe(self) -> str:
        """Short human description, e.g. 'Catmull-Rom (centripetal), G1, interpolating'."""
        kind = "interpolating" if self.interpolates else "approximating"
        return f"{self._built.label}, {self.continuity}, {kind}"

    def __repr__(self) -> str:
        return (
            f"<{type(self).__name__} {self.describe()}; {self._keys.shape[0]} keys, "
            f"{self.segment_count} segments, u in [{self.domain[0]:g}, {self.domain[1]:g}]>"
        )
