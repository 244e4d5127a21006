"""Per-channel animation data in a scene file: translation, rotation and scale channels.

A channel is what a glTF sampler, a three.js KeyframeTrack or a Blender F-curve holds: its
own key times, values and interpolation (DESIGN.md "Channels and glTF"). This module only
checks scene data (plain dicts whose lists may also be numpy arrays) into `ChannelSpec`s;
anim.track builds them. Checks are vectorised, so a 50 000-key channel parses in
milliseconds, and every problem is one message naming the channel and the key.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from anim._validate import unknown_field
from anim.curves import FAMILIES, normalize_family
from anim.errors import AnimError, CurveError

F64 = NDArray[np.float64]

__all__ = ["CHANNELS", "CHANNEL_FIELDS", "INTERPOLATIONS", "ChannelSpec", "parse_channel"]

CHANNELS = ("translation", "rotation", "scale")
CHANNEL_FIELDS = ("times", "values", "interpolation", "in_tangents", "out_tangents")
WIDTH = {"translation": 3, "rotation": 4, "scale": 3}
# Accepted interpolation names per channel (case-insensitive; glTF writes them upper case).
INTERPOLATIONS: dict[str, tuple[str, ...]] = {
    "translation": ("step", "linear", "cubicspline", *FAMILIES),
    "rotation": ("step", "slerp", "linear", "squad", "cubicspline"),
    "scale": ("step", "linear", "cubicspline"),
}
DEFAULT = {"translation": "linear", "rotation": "slerp", "scale": "linear"}
UNIT_SLACK = 1e-3  # a rotation value may be off unit length by this much (then normalised)
MAX_MAGNITUDE = 1e12  # as for keys (anim.scene_schema): beyond this cubes overflow
MAX_KEYS = 1_000_000


class _Context(Protocol):
    """anim.scene_schema's message context: `at(key=i)` and `fail(what) -> AnimError`."""

    def at(self, obj: str | None = None, key: int | None = None) -> _Context: ...
    def fail(self, what: str) -> AnimError: ...


@dataclass(frozen=True, eq=False)
class ChannelSpec:
    """One checked channel: times (N,) strictly increasing, values (N, D), interpolation
    (canonical: 'step', 'linear', 'slerp', 'squad', 'cubicspline' or a spline family),
    and for cubicspline glTF's in/out tangents (N, D) in value units per second."""

    times: F64
    values: F64
    interpolation: str
    in_tangents: F64 | None = None
    out_tangents: F64 | None = None

    @property
    def count(self) -> int:
        return int(self.times.shape[0])


def _array(ctx: _Context, v: Any, name: str, width: int | None) -> F64:
    """A finite float array (N,) or (N, width), each entry within ±MAX_MAGNITUDE."""
    if isinstance(v, str | bytes | Mapping) or v is None or isinstance(v, bool | int | float):
        raise ctx.fail(f"{name} must be a list of {'numbers' if width is None else 'rows'}")
    try:
        arr = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError):
        raise ctx.fail(f"{name} must be a list of numbers"
                       + ("" if width is None else f" rows of {width}")) from None
    want = 1 if width is None else 2
    if arr.ndim != want or (width is not None and arr.shape[1] != width):
        shape = "(N,)" if width is None else f"(N, {width})"
        raise ctx.fail(f"{name} must have shape {shape} (a list of "
                       f"{'numbers' if width is None else f'{width}-number rows'}), "
                       f"got {arr.shape}")
    bad = ~np.isfinite(arr) | (np.abs(arr) > MAX_MAGNITUDE)
    if bad.any():
        i = int(np.argwhere(bad)[0][0])
        raise ctx.at(key=i).fail(f"{name} {arr[i].tolist()!r} must be finite numbers within "
                                 f"±{MAX_MAGNITUDE:g}")
    return np.ascontiguousarray(arr)


def _interpolation(ctx: _Context, v: Any, kind: str) -> str:
    allowed = INTERPOLATIONS[kind]
    if not isinstance(v, str):
        raise ctx.fail(f"{kind}.interpolation must be a string, one of {', '.join(allowed)}")
    name = v.strip().lower()
    if kind == "translation" and name not in ("step", "linear", "cubicspline"):
        try:
            name = normalize_family(name)
        except CurveError:
            pass
    if kind == "rotation" and name == "linear":
        name = "slerp"  # glTF LINEAR rotation is shortest-arc slerp
    if name not in allowed:
        hint = difflib.get_close_matches(name, allowed, n=1, cutoff=0.5)
        extra = f"; did you mean {hint[0]!r}?" if hint else ""
        raise ctx.fail(f"{kind}.interpolation {v!r} is not one of {', '.join(allowed)}{extra}")
    return name


def parse_channel(ctx: _Context, v: Any, kind: str) -> ChannelSpec:
    """Check one channel table (`[objects.translation]` etc.) of scene data."""
    if not isinstance(v, Mapping):
        raise ctx.fail(f"{kind} must be a table with times and values")
    problem = unknown_field(v, CHANNEL_FIELDS, kind)
    if problem is not None:
        raise ctx.fail(problem)
    for req in ("times", "values"):
        if req not in v:
            raise ctx.fail(f"{kind} needs {req!r}")
    width = WIDTH[kind]
    times = _array(ctx, v["times"], f"{kind}.times", None)
    n = times.shape[0]
    if n < 1 or n > MAX_KEYS:
        raise ctx.fail(f"{kind}.times has {n} keys; give 1 to {MAX_KEYS}")
    steps = np.flatnonzero(~(np.diff(times) > 0))
    if steps.size:
        i = int(steps[0]) + 1
        raise ctx.at(key=i).fail(f"{kind} time {float(times[i])!r} is not after key {i - 1} "
                                 f"({float(times[i - 1])!r})")
    values = _array(ctx, v["values"], f"{kind}.values", width)
    if values.shape[0] != n:
        raise ctx.fail(f"{kind} has {n} times but {values.shape[0]} values")
    interp = _interpolation(ctx, v.get("interpolation", DEFAULT[kind]), kind)
    tangents: list[F64 | None] = [None, None]
    for j, name in enumerate(("in_tangents", "out_tangents")):
        if name in v:
            if interp != "cubicspline":
                raise ctx.fail(f"{kind}.{name} only apply to interpolation 'cubicspline'")
            tangents[j] = _array(ctx, v[name], f"{kind}.{name}", width)
            if tangents[j].shape[0] != n:  # type: ignore[union-attr]
                raise ctx.fail(f"{kind}.{name} has {tangents[j].shape[0]} rows for "  # type: ignore[union-attr]
                               f"{n} keys")
        elif interp == "cubicspline":
            raise ctx.fail(f"{kind} interpolation 'cubicspline' needs {name} (glTF a_k / b_k, "
                           "units per second)")
    if kind == "rotation":
        values = _unit_rows(ctx, values)
    return ChannelSpec(times, values, interp, tangents[0], tangents[1])


def _unit_rows(ctx: _Context, q: F64) -> F64:
    """Rotation values: unit quaternions (x, y, z, w) within UNIT_SLACK, then normalised."""
    n = np.sqrt(np.sum(q * q, axis=1))
    bad = np.flatnonzero(np.abs(n - 1.0) > UNIT_SLACK)
    if bad.size:
        i = int(bad[0])
        what = "is zero" if n[i] < 1e-12 else f"has length {n[i]:.6g}, not 1"
        raise ctx.at(key=i).fail(f"rotation value {q[i].tolist()!r} {what}; give a unit "
                                 "quaternion [x, y, z, w]")
    return q / n[:, None]
