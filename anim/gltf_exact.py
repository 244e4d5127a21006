"""Exact glTF channels for tracks whose math maps one-to-one (DESIGN.md "Channels and glTF").

A track with `keys` timing, linear easing, `once` loop, an open path and no parent maps
exactly: family `linear` → LINEAR on the key positions; Hermite / Catmull-Rom / Bézier →
CUBICSPLINE (each segment is a cubic in τ = (t − t_k)/t_d; tangents per second = dP/du ÷ t_d,
read from the curve's own coefficient table, left and right of every key); slerp key
rotations → LINEAR. A per-channel object in scene data (translation / rotation / scale
tables with step, linear, slerp or cubicspline keys) maps to its own channels exactly.
Anything else returns None and is baked (anim.gltf_bake).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from anim.gltf_bake import ExportChannel, align_quaternions

if TYPE_CHECKING:
    from anim.scene import Scene

F64 = NDArray[np.float64]
EXACT_FAMILIES = ("linear", "hermite", "catmull-rom", "bezier")

__all__ = ["channels_view", "exact_from_data", "exact_rotation", "exact_translation"]


def _is_linear_keys(track: Any) -> bool:
    """keys timing, linear easing everywhere, no loop, open path, rate-only time change."""
    spec = getattr(track, "spec", None)
    keys = getattr(spec, "keys", None)
    if spec is None or not keys or getattr(track, "timing", None) != "keys":
        return False
    eases = [spec.ease] + [k.ease for k in keys[:-1] if k.ease is not None]
    return (all(e.name == "linear" for e in eases) and track.loop == "once"
            and not getattr(track, "closed", False) and getattr(track, "parent", None) is None
            and float(track.key_times[0]) >= 0.0)


def exact_translation(track: Any, oi: int) -> ExportChannel | None:
    """LINEAR / CUBICSPLINE keys that reproduce the track exactly, or None (bake instead)."""
    if not _is_linear_keys(track) or track.family not in EXACT_FAMILIES:
        return None
    curve = track.curve
    n = track.key_times.shape[0]
    if curve.segment_count != n - 1 or not np.allclose(curve.breakpoints(), np.arange(n)) \
            or not np.allclose(curve.key_parameters(), np.arange(n)):
        return None
    times = np.asarray(track.key_times, dtype=np.float64) / track.rate
    if np.unique(times.astype(np.float32)).shape[0] != n:
        return None  # keys closer than float32 can tell apart
    coef = np.asarray(curve.coefficients, dtype=np.float64)  # (S, order, 3), highest first
    values = np.vstack([coef[:, -1], _poly_at_one(coef)[-1:]])
    if track.family == "linear":
        return ExportChannel(oi, "translation", "LINEAR", times, values, exact=True)
    td = np.diff(times)[:, None]
    right = coef[:, -2] / td  # dP/dτ at τ = 0, per second
    left = _derivative_at_one(coef) / td  # dP/dτ at τ = 1, per second
    zero = np.zeros((1, 3))
    return ExportChannel(oi, "translation", "CUBICSPLINE", times, values,
                         np.vstack([zero, left]), np.vstack([right, zero]), exact=True)


def _poly_at_one(coef: F64) -> F64:
    return coef.sum(axis=1)


def _derivative_at_one(coef: F64) -> F64:
    order = coef.shape[1]
    powers = np.arange(order - 1, -1, -1, dtype=np.float64)  # exponent of each row
    return np.einsum("j,sjd->sd", powers, coef)


def exact_rotation(scene: Scene, track: Any, oi: int) -> ExportChannel | None:
    """LINEAR (slerp) key rotations when the track slerps its keys on key timing, else None."""
    if not _is_linear_keys(track) or getattr(track, "orientation", None) != "keys" \
            or getattr(track, "rotation", None) != "slerp":
        return None
    times = np.asarray(track.key_times, dtype=np.float64) / track.rate
    q = np.asarray(scene.evaluate_many(times).quaternions[:, oi], dtype=np.float64)
    return ExportChannel(oi, "rotation", "LINEAR", times, align_quaternions(q), exact=True)


# Scene-data channel interpolation → glTF sampler interpolation (the same math, 1:1).
CHANNEL_MODES = {"linear": "LINEAR", "slerp": "LINEAR", "step": "STEP",
                 "cubicspline": "CUBICSPLINE"}
# Object fields that change how a channel's own keys play (or where it sits): when any is
# given with a non-neutral value, the object is baked instead.
NEUTRAL_FIELDS = {"loop": "once", "rate": 1.0}
RETIMING_FIELDS = ("keys", "parent", "timing", "ease", "closed", "period")


def exact_from_data(obj: Mapping[str, Any], oi: int) -> dict[str, ExportChannel] | None:
    """Exact glTF channels of a per-channel scene-data object (e.g. one `anim.gltf` made),
    or None when its motion is more than its channels (keys form, a parent, loop, rate,
    easing, a spline-family channel): then it is baked."""
    if any(f in obj for f in RETIMING_FIELDS) or any(
            f in obj and obj[f] != v for f, v in NEUTRAL_FIELDS.items()):
        return None
    out: dict[str, ExportChannel] = {}
    for path in ("translation", "rotation", "scale"):
        ch = obj.get(path)
        if ch is None:
            continue
        mode = CHANNEL_MODES.get(ch.get("interpolation", "linear"))
        times = np.asarray(ch.get("times"), dtype=np.float64).reshape(-1)
        if mode is None or times.size == 0 or times[0] < 0:
            return None
        values = np.asarray(ch["values"], dtype=np.float64)
        tangents = [np.asarray(ch[k], dtype=np.float64) if mode == "CUBICSPLINE" else None
                    for k in ("in_tangents", "out_tangents")]
        out[path] = ExportChannel(oi, path, mode, times, values, tangents[0], tangents[1],
                                  exact=True)
    return out


def channels_view(track: Any) -> dict[str, Any] | None:
    """A per-channel track's own channels as scene data (the form `exact_from_data` reads),
    with every non-neutral option that changes their playing; None for a keys-form track."""
    spec = getattr(track, "spec", None)
    if spec is None or getattr(spec, "keys", True):
        return None
    view: dict[str, Any] = {}
    for path, attr in (("translation", "translation"), ("rotation", "rotation_channel"),
                       ("scale", "scale")):
        ch = getattr(spec, attr, None)
        if ch is not None:
            view[path] = {"times": ch.times, "values": ch.values,
                          "interpolation": ch.interpolation, "in_tangents": ch.in_tangents,
                          "out_tangents": ch.out_tangents}
    if getattr(spec, "parent", None) is not None:
        view["parent"] = spec.parent
    if getattr(spec, "timing", "keys") != "keys":
        view["timing"] = spec.timing
    if getattr(getattr(spec, "ease", None), "name", "linear") != "linear":
        view["ease"] = spec.ease.name
    view["loop"] = getattr(spec, "loop", "once")
    view["rate"] = float(getattr(spec, "rate", 1.0))
    return view
