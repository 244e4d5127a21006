"""Spline families behind one `Curve` interface, and the factory `make_curve`.

Families: linear, hermite, catmull-rom, bezier, bspline, nurbs (see DESIGN.md for the math).
The same (N, D) keys work for every family, so a caller can switch families live.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from anim._validate import did_you_mean
from anim.curves.base import ControlPolygon, Curve, in_place_updates
from anim.curves.bspline import BSplineCurve
from anim.curves.cubic import BezierCurve, CatmullRomCurve, HermiteCurve, LinearCurve
from anim.curves.nurbs import NurbsCurve
from anim.errors import CurveError

__all__ = [
    "FAMILIES",
    "BSplineCurve",
    "BezierCurve",
    "CatmullRomCurve",
    "ControlPolygon",
    "Curve",
    "HermiteCurve",
    "LinearCurve",
    "NurbsCurve",
    "family_options",
    "in_place_updates",
    "make_curve",
    "normalize_family",
]

_CLASSES: dict[str, type[Curve]] = {
    cls.family: cls
    for cls in (LinearCurve, HermiteCurve, CatmullRomCurve, BezierCurve, BSplineCurve, NurbsCurve)
}

FAMILIES: tuple[str, ...] = tuple(_CLASSES)

_ALIASES = {
    "catmullrom": "catmull-rom",
    "catmull_rom": "catmull-rom",
    "catmull rom": "catmull-rom",
    "cr": "catmull-rom",
    "b-spline": "bspline",
    "b_spline": "bspline",
    "bézier": "bezier",
    "polyline": "linear",
}


def normalize_family(family: Any) -> str:
    """Canonical family name (case-insensitive, a few spellings accepted) or CurveError."""
    if not isinstance(family, str):
        raise CurveError(
            f"spline family must be a name, one of {', '.join(FAMILIES)}; got {family!r}"
        )
    name = family.strip().lower()
    name = _ALIASES.get(name, name)
    if name not in _CLASSES:
        raise CurveError(
            f"unknown spline family {family!r}{did_you_mean(name, FAMILIES)}; "
            f"choose one of {', '.join(FAMILIES)}"
        )
    return name


def family_options(family: str) -> tuple[str, ...]:
    """Option names `make_curve` accepts for `family` (to filter a shared option dict)."""
    return tuple(_CLASSES[normalize_family(family)].OPTIONS)


def make_curve(family: str, keys: ArrayLike, **options: Any) -> Curve:
    """Build a curve of `family` through/around `keys` (N, D).

    Options: linear closed; hermite tangents; catmull-rom alpha (0, 0.5, 1), closed;
    bezier handles (S, 2, D) absolute, raw; bspline ends ("open" | "clamped");
    nurbs degree, weights, knots. Unknown names raise CurveError with a suggestion.
    """
    return _CLASSES[normalize_family(family)](keys, **options)
