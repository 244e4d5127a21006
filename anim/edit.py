"""Edit operations on scene data: move, retime, delete keys; tangents, handles, weights, easing.

Every operation takes scene data (the dict a scene file parses to), returns NEW scene data
(the input is never changed; untouched parts are shared) and checks the result exactly as a
file is checked, raising `EditError` with a message naming the object and key. Inserting a key
lives in `anim.edit_insert`; the undo history in `anim.edit_history`.

Bézier handle types per key (Blender's): ``auto`` — no handles stored, computed from the
neighbours; ``aligned`` — explicit handles kept collinear through the key (dragging one turns the
other, keeping its length); ``free`` — each handle on its own. The first drag of an auto handle
makes the key aligned. Only ``free`` needs writing as ``handle_type = "free"``: a key without
handles is auto, collinear handles read as aligned.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.easing import get_easing
from anim.edit_data import (
    HANDLE_TYPES,
    EditError,
    SceneData,
    checked,
    key_count,
    key_data,
    object_curve,
    object_data,
    object_label,
    with_key,
    with_keys,
    with_object,
)
from anim.errors import AnimError
from anim.tolerances import HANDLE_COLLINEAR_SINE

F64 = NDArray[np.float64]

__all__ = [
    "EditError",
    "bezier_handles",
    "delete_key",
    "family",
    "handle_type",
    "move_key",
    "retime_key",
    "set_handle",
    "set_handle_type",
    "set_key_ease",
    "set_tangent",
    "set_weight",
]

IN, OUT = 0, 1  # Bézier handle sides: before the key, after it


def family(data: SceneData, obj: int) -> str:
    """The spline family object `obj` is drawn with (the file's default: catmull-rom)."""
    return str(object_data(data, obj).get("spline", "catmull-rom"))


def _where(data: SceneData, obj: int, key: int) -> str:
    return f"object {object_label(data, obj)}, key {key}"


def _vec3(value: ArrayLike, what: str) -> F64:
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.isfinite(v).all():
        raise EditError(f"{what} must be three finite numbers, got {value!r}")
    return v


def _checked(data: dict[str, Any]) -> dict[str, Any]:
    """The edited data, validated (it carries its spec into the rebuild)."""
    return checked(data)


def move_key(data: SceneData, obj: int, key: int, p: ArrayLike) -> dict[str, Any]:
    """Key `key` moved to position p; its explicit Bézier handles travel with it."""
    k = key_data(data, obj, key)
    new_p = _vec3(p, f"{_where(data, obj, key)}: position")
    fields: dict[str, Any] = {"p": new_p}
    if "handles" in k:
        delta = new_p - np.asarray(k["p"], dtype=np.float64)
        fields["handles"] = np.asarray(k["handles"], dtype=np.float64) + delta
    return _checked(with_key(data, obj, key, fields))


def retime_key(data: SceneData, obj: int, key: int, t: float) -> dict[str, Any]:
    """Key `key` moved to time t, strictly between its neighbours' times (keys keep their order)."""
    t = float(t)
    if not np.isfinite(t):
        raise EditError(f"{_where(data, obj, key)}: time must be a finite number, got {t!r}")
    key_data(data, obj, key)
    n = key_count(data, obj)
    for other in (key - 1, key + 1):
        if 0 <= other < n:
            t_other = float(key_data(data, obj, other)["t"])
            if (t <= t_other) if other < key else (t >= t_other):
                side = "after" if other < key else "before"
                raise EditError(
                    f"{_where(data, obj, key)}: cannot move to t = {t:g}: it must stay {side} "
                    f"key {other} (t = {t_other:g}); keys keep their order")
    return _checked(with_key(data, obj, key, {"t": t}))


def delete_key(data: SceneData, obj: int, key: int) -> dict[str, Any]:
    """Object `obj` without key `key`; refused when the family would have too few keys."""
    key_data(data, obj, key)
    keys = list(object_data(data, obj)["keys"])
    del keys[key]
    new = with_keys(data, obj, keys)
    knots = object_data(data, obj).get("knots")
    if knots is not None and family(data, obj) == "nurbs":
        new = _drop_knot(new, obj, list(knots), key)
    try:
        return _checked(new)
    except EditError as exc:
        raise EditError(f"cannot delete {_where(data, obj, key)}: {exc}") from None


def _drop_knot(data: dict[str, Any], obj: int, knots: list[float], key: int) -> dict[str, Any]:
    """Explicit NURBS knots lose the interior knot nearest the deleted key's Greville abscissa."""
    p = int(object_data(data, obj).get("degree", 3))
    interior = range(p + 1, len(knots) - p - 1)
    if not interior:
        return data  # too few keys anyway: validation says so
    g = float(np.mean(knots[key + 1:key + p + 1])) if p else float(knots[key])
    drop = min(interior, key=lambda i: abs(knots[i] - g))
    return with_object(data, obj, {"knots": knots[:drop] + knots[drop + 1:]})


def set_tangent(data: SceneData, obj: int, key: int, r: ArrayLike) -> dict[str, Any]:
    """Hermite tangent R of key `key` (dP/du at the key)."""
    _require_family(data, obj, key, "hermite", "a tangent")
    return _checked(with_key(data, obj, key, {"tangent": _vec3(r, "tangent")}))


def set_weight(data: SceneData, obj: int, key: int, weight: float) -> dict[str, Any]:
    """NURBS weight (> 0) of key `key`."""
    _require_family(data, obj, key, "nurbs", "a weight")
    w = float(weight)
    if not (np.isfinite(w) and w > 0):
        raise EditError(f"{_where(data, obj, key)}: weight must be > 0, got {weight!r}")
    return _checked(with_key(data, obj, key, {"weight": w}))


def set_key_ease(data: SceneData, obj: int, key: int,
                 ease: str | Mapping[str, Any] | None) -> dict[str, Any]:
    """Easing of the interval starting at key `key` (None: the object's easing again)."""
    key_data(data, obj, key)
    if ease is None:
        return _checked(with_key(data, obj, key, {}, remove=("ease",)))
    name = ease if isinstance(ease, str) else str(ease.get("name", ""))
    params = {} if isinstance(ease, str) else {k: v for k, v in ease.items() if k != "name"}
    try:
        get_easing(name, **params)
    except AnimError as exc:
        raise EditError(f"{_where(data, obj, key)}: {exc}") from None
    value = ease if isinstance(ease, str) else dict(ease)
    return _checked(with_key(data, obj, key, {"ease": value}))


def _require_family(data: SceneData, obj: int, key: int, fam: str, what: str) -> None:
    key_data(data, obj, key)
    if family(data, obj) != fam:
        raise EditError(f"{_where(data, obj, key)}: only spline {fam!r} keys have {what}; "
                        f"this object is {family(data, obj)!r}")


# --------------------------------------------------------------------------- Bézier handles


def bezier_handles(data: SceneData, obj: int, key: int) -> F64:
    """(2, 3) in and out handle of key `key` as drawn now (the end keys' missing side mirrored)."""
    _require_family(data, obj, key, "bezier", "handles")
    ctrl = np.asarray(object_curve(data, obj).control_polygon().points, dtype=np.float64)
    p = ctrl[3 * key]
    h_in = ctrl[3 * key - 1] if key > 0 else None
    h_out = ctrl[3 * key + 1] if 3 * key + 1 < len(ctrl) else None
    if h_in is None:
        assert h_out is not None
        h_in = 2 * p - h_out
    if h_out is None:
        h_out = 2 * p - h_in
    return np.stack([h_in, h_out])


def _collinear(p: F64, h: F64) -> bool:
    a, b = h[0] - p, h[1] - p
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na == 0.0 or nb == 0.0:
        return True
    sine = float(np.linalg.norm(np.cross(a, b))) / (na * nb)
    return sine <= HANDLE_COLLINEAR_SINE and float(np.dot(a, b)) < 0


def handle_type(data: SceneData, obj: int, key: int) -> str:
    """'auto' (no handles stored), else the stored handle_type, else aligned/free by geometry."""
    k = key_data(data, obj, key)
    if "handles" not in k:
        return "auto"
    stored = k.get("handle_type")
    if stored is not None:
        return str(stored)
    h = np.asarray(k["handles"], dtype=np.float64)
    return "aligned" if _collinear(np.asarray(k["p"], dtype=np.float64), h) else "free"


def _align(p: F64, moved: F64, other: F64) -> F64:
    """`other` turned to point opposite `moved` through p, keeping its length."""
    d = moved - p
    nd = float(np.linalg.norm(d))
    if nd == 0.0:
        return other
    return p - d / nd * float(np.linalg.norm(other - p))


def _handle_fields(k: Mapping[str, Any], h: F64, kind: str) -> dict[str, Any]:
    """Fields to write for handles `h` of type `kind`: `free` is stored, aligned is implied."""
    fields: dict[str, Any] = {"handles": h}
    if kind == "free" or "handle_type" in k:
        fields["handle_type"] = kind
    return fields


def set_handle(data: SceneData, obj: int, key: int, side: int, position: ArrayLike
               ) -> dict[str, Any]:
    """Bézier handle `side` (0 in, 1 out) of key `key` moved to `position` (absolute).

    auto becomes aligned; aligned turns the opposite handle to stay collinear (its length kept);
    free moves this handle only.
    """
    if side not in (IN, OUT):
        raise EditError(f"{_where(data, obj, key)}: handle side must be 0 (in) or 1 (out)")
    kind = handle_type(data, obj, key)
    k = key_data(data, obj, key)
    h = bezier_handles(data, obj, key) if kind == "auto" else np.asarray(
        k["handles"], dtype=np.float64).copy()
    h[side] = _vec3(position, f"{_where(data, obj, key)}: handle")
    kind = "aligned" if kind == "auto" else kind
    if kind == "aligned":
        p = np.asarray(k["p"], dtype=np.float64)
        h[1 - side] = _align(p, h[side], h[1 - side])
    return _checked(with_key(data, obj, key, _handle_fields(k, h, kind)))


def set_handle_type(data: SceneData, obj: int, key: int, kind: str) -> dict[str, Any]:
    """Change key `key`'s handle type: auto drops the handles, aligned straightens them."""
    if kind not in HANDLE_TYPES:
        raise EditError(f"{_where(data, obj, key)}: handle type {kind!r} is not one of "
                        f"{', '.join(HANDLE_TYPES)}")
    k = key_data(data, obj, key)
    if kind == "auto":
        _require_family(data, obj, key, "bezier", "handles")
        return _checked(with_key(data, obj, key, {}, remove=("handles", "handle_type")))
    h = bezier_handles(data, obj, key)
    if kind == "aligned":
        h[IN] = _align(np.asarray(k["p"], dtype=np.float64), h[OUT], h[IN])
    return _checked(with_key(data, obj, key, _handle_fields(k, h, kind)))
