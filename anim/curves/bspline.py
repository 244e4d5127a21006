"""Uniform cubic B-spline: the seed's open (unclamped) matrix form, or clamped to reach both ends.

open (default): S = N - 3 segments, u in [0, N-3], C_i = M_B · (P_i … P_i+3); the curve
starts near, not at, P_0. clamped: knots 0,0,0,0,1,…,N-4,N-3,N-3,N-3,N-3 — same domain
and segment count, but the curve starts at P_0 and ends at P_N-1.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from anim.curves.base import Built, ControlPolygon, Curve
from anim.curves.cubic import _windows, cubic_table
from anim.curves.nurbs import bspline_table, clamped_uniform_knots, greville
from anim.errors import CurveError

__all__ = ["M_BSPLINE", "BSplineCurve"]

M_BSPLINE = (
    np.array(
        [[-1.0, 3.0, -3.0, 1.0], [3.0, -6.0, 3.0, 0.0], [-3.0, 0.0, 3.0, 0.0], [1.0, 4.0, 1.0, 0.0]]
    )
    / 6.0
)

_ENDS = ("open", "clamped")


class BSplineCurve(Curve):
    """Approximating uniform cubic B-spline, C2; `ends="open"` (seed form) or `"clamped"`."""

    family = "bspline"
    OPTIONS: ClassVar[dict[str, Any]] = {"ends": "open"}

    def _build(self, keys: NDArray[np.float64], options: dict[str, Any]) -> Built:
        ends = options["ends"]
        if ends not in _ENDS:
            raise CurveError(f"bspline option ends must be 'open' or 'clamped', got {ends!r}")
        self._need(keys, 4, "a cubic B-spline")
        n = keys.shape[0]
        if ends == "open":
            pp = cubic_table(M_BSPLINE, _windows(keys, 4))
            # Greville abscissa of control point k is k - 1; clamp the outer two into [0, N-3].
            kp = np.clip(np.arange(n, dtype=np.float64) - 1.0, 0.0, float(n - 3))
        else:
            t = clamped_uniform_knots(n, 3)
            pp = bspline_table(t, 3, keys)
            kp = greville(t, n, 3)
        return Built(
            pp,
            ControlPolygon.chain(keys),
            kp,
            "C2",
            False,
            f"B-spline (uniform cubic, {ends})",
        )
