"""Insert a key at a curve parameter, keeping the curve's shape where the family allows.

* linear — the new key sits on the segment: exact.
* Bézier — de Casteljau split of the segment: the new key gets the split handles, its two
  neighbours get their shortened handles written explicitly: exact.
* Hermite — one tangent per key cannot hold both halves of a split segment exactly, so the
  neighbours' tangents are frozen as they are and the new key gets the curve point with the
  derivative scaled to the mean sub-interval: close, not exact (the deviation is reported).
* Catmull-Rom, B-spline, NURBS — a key at the curve point; the shape changes nearby (tangents
  or the control polygon follow the new key), and the result says so.

The new key's time is interpolated linearly between its neighbours' times (by parameter), and
its rotation, where the keys have rotations, is slerped at that time.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.curves import Curve
from anim.edit import bezier_handles, family
from anim.edit_data import (
    EditError,
    SceneData,
    checked,
    key_data,
    object_curve,
    object_data,
    object_label,
    plain,
    with_keys,
    with_object,
)
from anim.quaternion import from_euler, slerp
from anim.tolerances import DEVIATION_SAMPLES, INSERT_MIN_DU, NEAREST_NEWTON_STEPS

F64 = NDArray[np.float64]

__all__ = ["Insertion", "de_casteljau_split", "insert_key"]

EXACT_FAMILIES = ("linear", "bezier")


@dataclass(frozen=True)
class Insertion:
    """The result of inserting a key: new data, the new key's index, and what happened."""

    data: dict[str, Any]
    key: int
    exact: bool          # True when the family keeps the curve's shape exactly
    deviation: float     # largest distance from the new curve to the old one near the key
    message: str


def de_casteljau_split(b: F64, w: float) -> tuple[F64, F64]:
    """A cubic Bézier segment b (4, D) split at w into its left and right halves (4, D each)."""
    b01, b12, b23 = (1 - w) * b[0] + w * b[1], (1 - w) * b[1] + w * b[2], (1 - w) * b[2] + w * b[3]
    b012, b123 = (1 - w) * b01 + w * b12, (1 - w) * b12 + w * b23
    m = (1 - w) * b012 + w * b123
    return np.stack([b[0], b01, b012, m]), np.stack([m, b123, b23, b[3]])


@dataclass(frozen=True)
class _Slot:
    """Where a new key goes: between keys `index - 1` and `index` (index may be N when closed)."""

    index: int
    fraction: float   # 0..1 between the two neighbours' parameters
    t: float


def _slot(data: SceneData, obj: int, curve: Curve, u: float) -> _Slot:
    keys = object_data(data, obj)["keys"]
    kp = np.asarray(curve.key_parameters(), dtype=np.float64)
    times = [float(k["t"]) for k in keys]
    lo, hi = curve.domain
    if hi > kp[-1] + INSERT_MIN_DU:  # closed: the closing segment runs back to key 0
        kp = np.append(kp, hi)
        times.append(times[0] + float(object_data(data, obj)["period"]))
    if not lo < u < hi:
        raise EditError(f"object {object_label(data, obj)}: u = {u:g} is not inside the curve's "
                        f"domain ({lo:g}, {hi:g})")
    j = min(max(int(np.searchsorted(kp, u, side="right")), 1), len(kp) - 1)
    f = float(np.clip((u - kp[j - 1]) / max(kp[j] - kp[j - 1], INSERT_MIN_DU), 0.0, 1.0))
    if min(f, 1.0 - f) * (kp[j] - kp[j - 1]) < INSERT_MIN_DU:
        if curve.interpolates:
            raise EditError(f"object {object_label(data, obj)}: a key is already at u = {u:g}")
        f = 0.5  # a control point's own abscissa: the new one goes halfway to the next (in time)
    return _Slot(j, f, times[j - 1] + f * (times[j] - times[j - 1]))


def _rotation(data: SceneData, obj: int, slot: _Slot) -> list[float] | None:
    """The new key's quaternion (slerp of its neighbours), or None if keys have no rotation."""
    keys = object_data(data, obj)["keys"]
    a, b = keys[slot.index - 1], keys[slot.index % len(keys)]
    if not all("q" in k or "euler" in k for k in (a, b)):
        return None
    order = str(object_data(data, obj).get("euler_order", "XYZ"))
    qa, qb = (np.asarray(k["q"], float) if "q" in k else from_euler(k["euler"], order=order)
              for k in (a, b))
    return [float(x) for x in slerp(qa, qb, slot.fraction)]


def _new_key(data: SceneData, obj: int, slot: _Slot, p: F64) -> dict[str, Any]:
    left = key_data(data, obj, slot.index - 1)
    key: dict[str, Any] = {"t": slot.t, "p": plain(p)}
    q = _rotation(data, obj, slot)
    if q is not None:
        key["q"] = q
    if "ease" in left:
        key["ease"] = left["ease"]
    return key


def _bezier(data: SceneData, obj: int, curve: Curve, u: float, slot: _Slot,
            keys: list[Mapping[str, Any]], new: dict[str, Any]) -> None:
    """Split segment index-1 at w; write the three keys' handles (the split is exact)."""
    i = slot.index - 1
    ctrl = np.asarray(curve.control_polygon().points, dtype=np.float64)
    left, right = de_casteljau_split(ctrl[3 * i:3 * i + 4], u - i)
    h_i, h_j = bezier_handles(data, obj, i), bezier_handles(data, obj, i + 1)
    new["handles"] = plain(np.stack([left[2], right[1]]))
    keys[i] = {**keys[i], "handles": plain(np.stack([h_i[0], left[1]]))}
    keys[i + 1] = {**keys[i + 1], "handles": plain(np.stack([right[2], h_j[1]]))}


def _hermite(curve: Curve, u: float, slot: _Slot, keys: list[Mapping[str, Any]],
             new: dict[str, Any]) -> None:
    """Freeze the neighbours' tangents; the new key's tangent is dP/du over the half interval."""
    i = slot.index - 1
    for k in (i, i + 1):
        if "tangent" not in keys[k]:
            keys[k] = {**keys[k], "tangent": plain(curve.derivative(float(k)))}
    new["tangent"] = plain(0.5 * curve.derivative(u))


def _with_knot(data: dict[str, Any], obj: int, u: float) -> dict[str, Any]:
    """Explicit NURBS knots get u as one more knot (the count must stay keys + degree + 1)."""
    knots = object_data(data, obj).get("knots")
    if knots is None:
        return data
    knots = [float(k) for k in knots]
    return with_object(data, obj, {"knots": sorted([*knots, u])})


def insert_key(data: SceneData, obj: int, u: float) -> Insertion:
    """A new key on object `obj`'s curve at parameter u (see the module docstring per family)."""
    curve = object_curve(data, obj)
    fam = family(data, obj)
    u = float(u)
    slot = _slot(data, obj, curve, u)
    keys: list[Mapping[str, Any]] = list(object_data(data, obj)["keys"])
    new = _new_key(data, obj, slot, curve.evaluate(u))
    if fam == "bezier":
        _bezier(data, obj, curve, u, slot, keys, new)
    elif fam == "hermite":
        _hermite(curve, u, slot, keys, new)
    keys.insert(slot.index, new)
    out = with_keys(data, obj, keys)
    if fam == "nurbs":
        out = _with_knot(out, obj, u)
    out = checked(out)
    local = not (fam == "nurbs" and object_data(data, obj).get("knots") is None)
    dev = _deviation(curve, object_curve(out, obj), slot.index, local)
    return Insertion(out, slot.index, fam in EXACT_FAMILIES, dev,
                     _message(data, obj, slot, fam, dev))


def _message(data: SceneData, obj: int, slot: _Slot, fam: str, dev: float) -> str:
    head = f"object {object_label(data, obj)}: new key {slot.index} at t = {slot.t:.4g}"
    if fam in EXACT_FAMILIES:
        return f"{head}; the curve keeps its shape"
    why = {"hermite": "a Hermite key has one tangent, so the split halves are approximated",
           "catmull-rom": "Catmull-Rom tangents follow the new neighbour"}.get(
        fam, f"a {fam} curve is pulled towards its new control point")
    return f"{head}; the shape changes by up to {dev:.3g} ({why})"


def _window(c: Curve, index: int, reach: int) -> tuple[float, float]:
    """The parameter range from `reach` keys before key `index` to `reach` keys after it."""
    kp = np.asarray(c.key_parameters(), dtype=np.float64)
    lo, hi = c.domain
    a = kp[max(index - reach, 0)] if index - reach > 0 else lo
    b = kp[index + reach] if index + reach < len(kp) else hi
    return float(a), float(b)


def _samples(c: Curve, window: tuple[float, float]) -> tuple[F64, F64]:
    """(parameters, points) at DEVIATION_SAMPLES per unit of u across `window`."""
    a, b = window
    u = np.linspace(a, b, int(DEVIATION_SAMPLES * max(b - a, 1.0)) + 1)
    return u, np.asarray(c.evaluate(u), dtype=np.float64)


def _deviation(old: Curve, new: Curve, index: int, local: bool) -> float:
    """Largest distance from the new curve near key `index` to the old curve.

    Insertions change a curve only near the new key (local families), so both are sampled in a
    few keys' reach of it; a NURBS with default knots re-spreads every knot and is sampled whole.
    Each sample's nearest point on the old curve starts at the nearest polyline point and is
    refined by Gauss-Newton steps on the old curve itself (the polyline alone is off by its chord
    error).
    """
    reach = 4 if local else 1 << 30
    a = _samples(new, _window(new, index, reach))[1]
    ub, b = _samples(old, _window(old, index, reach + 1))
    seg = b[1:] - b[:-1]
    ll = np.maximum(np.einsum("sd,sd->s", seg, seg), 1e-300)
    u = np.empty(a.shape[0])
    for start in range(0, a.shape[0], 256):
        pa = a[start:start + 256, None, :] - b[None, :-1, :]
        w = np.clip(np.einsum("psd,sd->ps", pa, seg) / ll, 0.0, 1.0)
        s = np.linalg.norm(pa - w[..., None] * seg[None], axis=2).argmin(axis=1)
        ws = w[np.arange(len(s)), s]
        u[start:start + 256] = ub[s] + ws * (ub[s + 1] - ub[s])
    lo, hi = old.domain
    for _ in range(NEAREST_NEWTON_STEPS):
        r, d = old.evaluate(u) - a, old.derivative(u)
        dd = np.maximum(np.einsum("md,md->m", d, d), 1e-300)
        u = np.clip(u - np.einsum("md,md->m", r, d) / dd, lo, hi)
    return float(np.linalg.norm(old.evaluate(u) - a, axis=1).max())
