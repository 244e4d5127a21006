"""Piecewise cubics from the lecture: C_i = M · G_i for linear, Hermite, Catmull-Rom and Bézier.

Every family here has unit segments: segment i covers u in [i, i+1], w = u - i, and
Q_i(w) = [w³ w² w 1] · M · G_i with the basis matrices of DESIGN.md.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from anim._validate import as_bool, as_finite_array, as_real
from anim.curves.base import Built, ControlPolygon, Curve
from anim.curves.piecewise import Piecewise
from anim.errors import CurveError
from anim.tolerances import JOINT_MATCH

__all__ = [
    "M_BEZIER",
    "M_CATMULL_ROM",
    "M_HERMITE",
    "BezierCurve",
    "CatmullRomCurve",
    "HermiteCurve",
    "LinearCurve",
    "bezier_continuity",
    "cubic_table",
    "default_tangents",
]

M_HERMITE = np.array(
    [[2.0, -2.0, 1.0, 1.0], [-3.0, 3.0, -2.0, -1.0], [0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0]]
)
M_CATMULL_ROM = 0.5 * np.array(
    [[-1.0, 3.0, -3.0, 1.0], [2.0, -5.0, 4.0, -1.0], [-1.0, 0.0, 1.0, 0.0], [0.0, 2.0, 0.0, 0.0]]
)
M_BEZIER = np.array(
    [[-1.0, 3.0, -3.0, 1.0], [3.0, -6.0, 3.0, 0.0], [-3.0, 3.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]
)


def cubic_table(m: NDArray[np.float64], g: NDArray[np.float64]) -> Piecewise:
    """Unit-segment piecewise cubic from basis M (4, 4) and geometry G (S, 4, D): C = M·G."""
    coef = np.matmul(m, g)
    return Piecewise(np.arange(g.shape[0] + 1, dtype=np.float64), coef)


def _windows(p: NDArray[np.float64], width: int) -> NDArray[np.float64]:
    """(len - width + 1, width, D) consecutive windows of rows of p (a copy)."""
    n = p.shape[0] - width + 1
    idx = np.arange(n)[:, None] + np.arange(width)[None, :]
    return p[idx]


def phantom_extended(keys: NDArray[np.float64], closed: bool) -> NDArray[np.float64]:
    """Keys with one extra point at each end: phantoms 2P0 - P1, 2P_{N-1} - P_{N-2}, or wrapped."""
    if closed:
        return np.vstack([keys[-1:], keys, keys[:2]])
    first = 2.0 * keys[0] - keys[1]
    last = 2.0 * keys[-1] - keys[-2]
    return np.vstack([first[None], keys, last[None]])


def default_tangents(keys: NDArray[np.float64]) -> NDArray[np.float64]:
    """Hermite tangents where none are given: central differences, one-sided at the ends."""
    r = np.empty_like(keys)
    r[1:-1] = 0.5 * (keys[2:] - keys[:-2])
    r[0] = keys[1] - keys[0]
    r[-1] = keys[-1] - keys[-2]
    return r


def _bezier_polygon(ctrl: NDArray[np.float64]) -> ControlPolygon:
    """Bézier control polygon: every control point, keys at multiples of 3."""
    is_key = np.zeros(ctrl.shape[0], bool)
    is_key[::3] = True
    return ControlPolygon.chain(ctrl, is_key=is_key)


def _unit_key_parameters(n: int) -> NDArray[np.float64]:
    return np.arange(n, dtype=np.float64)


class LinearCurve(Curve):
    """Straight segments between consecutive keys; `closed=True` adds the segment back to key 0."""

    family = "linear"
    OPTIONS: ClassVar[dict[str, Any]] = {"closed": False}

    def _build(self, keys: NDArray[np.float64], options: dict[str, Any]) -> Built:
        closed = as_bool(options["closed"], "linear option closed")
        self._need(
            keys, 3 if closed else 2, "a closed linear curve" if closed else "a linear curve"
        )
        pts = np.vstack([keys, keys[:1]]) if closed else keys
        coef = np.stack([pts[1:] - pts[:-1], pts[:-1]], axis=1)
        pp = Piecewise(np.arange(pts.shape[0], dtype=np.float64), coef)
        label = "Linear (closed)" if closed else "Linear"
        return Built(
            pp,
            ControlPolygon.chain(keys, closed=closed),
            _unit_key_parameters(keys.shape[0]),
            "C0",
            True,
            label,
        )


class HermiteCurve(Curve):
    """Cubic Hermite through every key with tangents R (given, or finite differences).

    `in_tangents` (optional, same shape) gives each key a separate tangent for the segment
    arriving at it, `tangents` then being the one leaving it (glTF CUBICSPLINE's a_k, b_k,
    in units of u); the curve is C1 only where the two agree.
    """

    family = "hermite"
    OPTIONS: ClassVar[dict[str, Any]] = {"tangents": None, "in_tangents": None}

    def _build(self, keys: NDArray[np.float64], options: dict[str, Any]) -> Built:
        self._need(keys, 2, "a Hermite curve")
        given = options["tangents"]
        if given is None:
            r = default_tangents(keys)
        else:
            r = as_finite_array(given, "hermite tangents", error=CurveError, shape=keys.shape)
        r_in = r
        if options["in_tangents"] is not None:
            r_in = as_finite_array(options["in_tangents"], "hermite in_tangents",
                                   error=CurveError, shape=keys.shape)
        g = np.stack([keys[:-1], keys[1:], r[:-1], r_in[1:]], axis=1)
        pp = cubic_table(M_HERMITE, g)
        # Draw the tangents as their equivalent Bézier handles P ± R/3.
        ctrl = np.empty((3 * (keys.shape[0] - 1) + 1, keys.shape[1]))
        ctrl[0::3] = keys
        ctrl[1::3] = keys[:-1] + r[:-1] / 3.0
        ctrl[2::3] = keys[1:] - r_in[1:] / 3.0
        label = "Hermite" if given is not None else "Hermite (finite-difference tangents)"
        smooth = r_in is r or bool(np.array_equal(r_in[1:-1], r[1:-1]))
        return Built(pp, _bezier_polygon(ctrl), _unit_key_parameters(keys.shape[0]),
                     "C1" if smooth else "C0", True, label)


def _centripetal_tangents(
    ext: NDArray[np.float64], alpha: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-segment Hermite end tangents (in unit w) of the non-uniform Catmull-Rom (Barry-Goldman).

    Knot gaps dt = |P_{j+1} - P_j|^alpha; zero-length gaps get a tiny positive gap, so repeated
    keys give a degenerate (point) segment instead of a division by zero.
    """
    d = np.linalg.norm(np.diff(ext, axis=0), axis=1) ** alpha
    pos = d[d > 0]
    floor = (pos.mean() if pos.size else 1.0) * 1e-12
    dt = np.maximum(d, floor)
    p0, p1, p2, p3 = ext[:-3], ext[1:-2], ext[2:-1], ext[3:]
    t01, t12, t23 = dt[:-2, None], dt[1:-1, None], dt[2:, None]
    m1 = t12 * ((p1 - p0) / t01 - (p2 - p0) / (t01 + t12) + (p2 - p1) / t12)
    m2 = t12 * ((p2 - p1) / t12 - (p3 - p1) / (t12 + t23) + (p3 - p2) / t23)
    return m1, m2


class CatmullRomCurve(Curve):
    """Catmull-Rom through every key: uniform (alpha=0, the seed's matrix), centripetal
    (alpha=0.5) or chordal (alpha=1); open ends use phantom points, `closed=True` wraps."""

    family = "catmull-rom"
    OPTIONS: ClassVar[dict[str, Any]] = {"alpha": 0.0, "closed": False}

    def _build(self, keys: NDArray[np.float64], options: dict[str, Any]) -> Built:
        alpha = as_real(options["alpha"], "catmull-rom option alpha", low=0.0, high=1.0)
        closed = as_bool(options["closed"], "catmull-rom option closed")
        self._need(keys, 3 if closed else 2, "a closed Catmull-Rom" if closed else "a Catmull-Rom")
        ext = phantom_extended(keys, closed)
        if alpha == 0.0:
            pp = cubic_table(M_CATMULL_ROM, _windows(ext, 4))
            continuity = "C1"
        else:
            m1, m2 = _centripetal_tangents(ext, alpha)
            g = np.stack([ext[1:-2], ext[2:-1], m1, m2], axis=1)
            pp = cubic_table(M_HERMITE, g)
            continuity = "G1"  # tangent direction continuous; |dP/du| jumps at keys
        name = {0.0: "uniform", 0.5: "centripetal", 1.0: "chordal"}.get(alpha, f"alpha={alpha:g}")
        label = f"Catmull-Rom ({name}{', closed' if closed else ''})"
        return Built(
            pp,
            ControlPolygon.chain(keys, closed=closed),
            _unit_key_parameters(keys.shape[0]),
            continuity,
            True,
            label,
        )


def bezier_continuity(ctrl: NDArray[np.float64]) -> str:
    """The weakest joint of Bézier control points B_0 … B_3S (unit segments): "C1" where the
    one-sided derivatives 3(B_3k − B_3k−1) and 3(B_3k+1 − B_3k) are equal, "G1" where they
    point the same way, else "C0" (JOINT_MATCH, relative). No joint (one segment): "C1"."""
    joint = ctrl[3:-1:3]
    before, after = joint - ctrl[2:-2:3], ctrl[4::3] - joint
    if joint.shape[0] == 0:
        return "C1"
    nb, na = np.linalg.norm(before, axis=1), np.linalg.norm(after, axis=1)
    scale = np.maximum(nb, na)
    if np.all(np.linalg.norm(before - after, axis=1) <= JOINT_MATCH * scale):
        return "C1"
    along = np.einsum("ij,ij->i", after, before) / np.where(nb > 0, nb * nb, 1.0)
    across = np.linalg.norm(after - along[:, None] * before, axis=1)
    if np.all((nb > 0) & (na > 0) & (along > 0) & (across <= JOINT_MATCH * na)):
        return "G1"
    return "C0"


class BezierCurve(Curve):
    """Piecewise cubic Bézier, one segment per key interval.

    Handles: `handles=` (S, 2, D) absolute positions (B_3i+1, B_3i+2) per segment; absent ->
    automatic handles P_i ± (P_i+1 - P_i-1)/6 with phantom ends (equal to uniform Catmull-Rom).
    `raw=True`: the keys are the 3S+1 control points themselves (on-curve every third).
    """

    family = "bezier"
    OPTIONS: ClassVar[dict[str, Any]] = {"handles": None, "raw": False}

    @classmethod
    def from_control_points(cls, points: Any) -> BezierCurve:
        """Bézier from raw control points B_0 … B_3S (3S + 1 rows)."""
        return cls(points, raw=True)

    def _build(self, keys: NDArray[np.float64], options: dict[str, Any]) -> Built:
        raw = as_bool(options["raw"], "bezier option raw")
        handles = options["handles"]
        n, d = keys.shape
        if raw:
            if handles is not None:
                raise CurveError("bezier: give either raw control points or handles=, not both")
            if n < 4 or (n - 1) % 3:
                raise CurveError(
                    f"raw Bézier control points must number 3·S + 1 (4, 7, 10, …), got {n}"
                )
            ctrl = keys
            key_params = np.arange(n, dtype=np.float64) / 3.0
            label = "Bézier (control points)"
        else:
            self._need(keys, 2, "a Bézier curve")
            s = n - 1
            ctrl = np.empty((3 * s + 1, d))
            ctrl[0::3] = keys
            if handles is None:
                ext = phantom_extended(keys, closed=False)
                ctrl[1::3] = keys[:-1] + (ext[2:-1] - ext[:-3]) / 6.0
                ctrl[2::3] = keys[1:] - (ext[3:] - ext[1:-2]) / 6.0
                label = "Bézier (automatic handles)"
            else:
                h = as_finite_array(handles, "bezier handles", error=CurveError, shape=(s, 2, d))
                ctrl[1::3] = h[:, 0]
                ctrl[2::3] = h[:, 1]
                label = "Bézier (explicit handles)"
            key_params = np.arange(n, dtype=np.float64)
        continuity = bezier_continuity(ctrl)
        pp = cubic_table(M_BEZIER, _windows(ctrl, 4)[::3])
        # Raw control points are only hit every third one, so the curve is not "interpolating".
        return Built(pp, _bezier_polygon(ctrl), key_params, continuity, not raw, label)
