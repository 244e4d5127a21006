"""Read and validate scene files (TOML or JSON) into plain, checked specifications.

This module only parses and checks: it never builds curves and never executes anything
from the file. Every problem becomes one `SceneError` whose message names the file, the
object, the key and what is wrong, e.g.
``scenes/x.toml: object "ship", key 3: time 12.0 is not after key 2 (35.0)``.
Keys are numbered from 0, in file order.
"""

from __future__ import annotations

import difflib
import itertools
import json
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from anim._validate import unknown_field
from anim.channel_spec import CHANNELS, ChannelSpec, parse_channel
from anim.curves import normalize_family
from anim.errors import AnimError, CurveError, SceneError
from anim.file_read import read_bytes

FAMILIES = ("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs")
TIMINGS = ("keys", "keys-cubic", "arclength", "arclength-keys", "parametric")
ORIENTATIONS = ("keys", "path", "look-at", "fixed")
ROTATIONS = ("slerp", "squad")
LOOPS = ("once", "loop", "ping-pong")
ALPHAS = {"uniform": 0.0, "centripetal": 0.5, "chordal": 1.0}
CLOSABLE = ("linear", "catmull-rom")  # families that can wrap their last key back to the first
MIN_KEYS = {"linear": 2, "hermite": 2, "catmull-rom": 2, "bezier": 2, "bspline": 4}
EULER_ORDERS = tuple(
    "".join(c) for case in (str.upper, str.lower)
    for c in itertools.product(case("xyz"), repeat=3) if c[0] != c[1] and c[1] != c[2]
)

MAX_FILE_BYTES = 20_000_000
MAX_KEYS = 100_000
MAX_OBJECTS = 10_000
# Larger magnitudes overflow cubes and squared norms on the way to a frame; no scene needs them.
MAX_MAGNITUDE = 1e12

SCENE_FIELDS = ("title", "fps", "duration", "camera", "objects", "description")
CAMERA_FIELDS = ("eye", "target", "up", "fov")
OBJECT_FIELDS = (
    "name", "spline", "alpha", "degree", "knots", "closed", "period", "timing", "ease",
    "orientation",
    "rotation", "euler_order", "up", "look_at", "loop", "rate", "color", "keys",
)
# Object fields of the per-channel form and the hierarchy (anim.channel_spec); `rotation`
# may then be a channel table too. Kept apart so OBJECT_FIELDS stays the keys form's list.
CHANNEL_OBJECT_FIELDS = ("parent", "translation", "scale")
KEY_FIELDS = ("t", "p", "q", "euler", "tangent", "weight", "handles", "handle_type", "ease")
# How the curve editor treats a Bezier key's handles (the curve itself ignores it).
HANDLE_TYPES = ("auto", "aligned", "free")
# Object options that name one of a fixed set of choices.
CHOICES: dict[str, tuple[str, ...]] = {
    "spline": FAMILIES, "timing": TIMINGS, "orientation": ORIENTATIONS, "rotation": ROTATIONS,
    "loop": LOOPS, "euler_order": EULER_ORDERS,
}

# A colour-blind friendly default palette (Okabe-Ito), cycled by object index.
PALETTE: tuple[tuple[float, float, float], ...] = (
    (0.902, 0.624, 0.000),
    (0.337, 0.706, 0.914),
    (0.000, 0.620, 0.451),
    (0.941, 0.894, 0.259),
    (0.000, 0.447, 0.698),
    (0.835, 0.369, 0.000),
    (0.800, 0.475, 0.655),
    (0.900, 0.900, 0.900),
)

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]


@dataclass(frozen=True)
class EaseSpec:
    """An easing by name plus its parameters (validated later by anim.easing)."""

    name: str = "linear"
    params: tuple[tuple[str, float], ...] = ()

    def kwargs(self) -> dict[str, float]:
        return dict(self.params)


@dataclass(frozen=True)
class KeySpec:
    """One key as written in the file (positions absolute, rotation as given)."""

    t: float
    p: Vec3
    q: Vec4 | None = None
    euler: Vec3 | None = None
    tangent: Vec3 | None = None
    weight: float | None = None
    handles: tuple[Vec3, Vec3] | None = None
    ease: EaseSpec | None = None
    handle_type: str | None = None


@dataclass(frozen=True)
class CameraSpec:
    eye: Vec3
    target: Vec3
    up: Vec3 = (0.0, 1.0, 0.0)
    fov: float = 45.0


@dataclass(frozen=True)
class ObjectSpec:
    """One animated object, checked for everything that can be checked without curves."""

    name: str
    keys: tuple[KeySpec, ...]
    spline: str = "catmull-rom"
    alpha: float = 0.0
    degree: int = 3
    knots: tuple[float, ...] | None = None
    timing: str = "keys"
    ease: EaseSpec = field(default_factory=EaseSpec)
    orientation: str = "path"
    rotation: str = "slerp"
    euler_order: str = "XYZ"
    up: Vec3 = (0.0, 1.0, 0.0)
    look_at: Vec3 | None = None
    loop: str = "once"
    rate: float = 1.0
    closed: bool = False
    period: float | None = None
    color: Vec3 = PALETTE[0]
    # per-channel objects (anim.channel_spec); `keys` is then empty
    parent: str | None = None
    translation: ChannelSpec | None = None
    rotation_channel: ChannelSpec | None = None
    scale: ChannelSpec | None = None

    @property
    def channels(self) -> bool:
        """True for an object given as channels instead of keys."""
        return bool(self.translation or self.rotation_channel or self.scale)

    @property
    def span(self) -> tuple[float, float]:
        """(first, last) key time over the object's keys or channels (the loop period)."""
        if self.keys:
            t0 = self.keys[0].t
            return t0, (t0 + self.period if self.closed and self.period else self.keys[-1].t)
        chans = [c for c in (self.translation, self.rotation_channel, self.scale) if c]
        return (min(float(c.times[0]) for c in chans), max(float(c.times[-1]) for c in chans))


@dataclass(frozen=True)
class SceneSpec:
    title: str
    fps: float
    duration: float
    camera: CameraSpec | None
    objects: tuple[ObjectSpec, ...]
    path: Path | None = None


# --------------------------------------------------------------------------- parsing


def parse_text(text: str, fmt: str, where: str) -> dict[str, Any]:
    """Parse TOML or JSON text into a dict; syntax errors give line and column."""
    if fmt == "toml":
        try:
            data: Any = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise SceneError(f"{where}: TOML syntax error: {exc}") from None
        except RecursionError:
            raise SceneError(f"{where}: TOML is nested too deeply") from None
    elif fmt == "json":
        try:
            data = json.loads(text, parse_constant=_reject_constant)
        except json.JSONDecodeError as exc:
            raise SceneError(
                f"{where}: JSON syntax error at line {exc.lineno}, column {exc.colno}: {exc.msg}"
            ) from None
        except _BadConstant as exc:
            raise SceneError(f"{where}: {exc}") from None
        except RecursionError:
            raise SceneError(f"{where}: JSON is nested too deeply") from None
    else:
        raise SceneError(f"{where}: unknown scene format {fmt!r}; use .toml or .json")
    if not isinstance(data, dict):
        raise SceneError(f"{where}: the top level must be a table/object, not {_kind(data)}")
    return data


class _BadConstant(Exception):
    pass


def _reject_constant(name: str) -> float:
    raise _BadConstant(f"{name} is not a valid number in a scene; use a finite number")


def read_file(path: str | Path) -> tuple[dict[str, Any], str]:
    """Read a scene file from disk; returns the parsed dict and the name used in messages."""
    p = Path(path)
    where = str(path)
    suffix = p.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise SceneError(f"{where}: unknown scene file type {p.suffix!r}; use .toml or .json")
    raw = read_bytes(p, where, MAX_FILE_BYTES, "scene file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(f"{where}: not UTF-8 text (byte {exc.start})") from None
    return parse_text(text, suffix[1:], where), where


# --------------------------------------------------------------------------- checking


class _Ctx:
    """Builds message prefixes: 'file: object "x", key 3: ' (and the error to raise)."""

    def __init__(self, where: str, obj: str | None = None, key: int | None = None,
                 error: type[AnimError] = SceneError) -> None:
        self.where, self.obj, self.key, self.error = where, obj, key, error

    def at(self, obj: str | None = None, key: int | None = None) -> _Ctx:
        return _Ctx(self.where, obj if obj is not None else self.obj, key, self.error)

    def fail(self, what: str) -> AnimError:
        loc = []
        if self.obj is not None:
            loc.append(f"object {self.obj}")
        if self.key is not None:
            loc.append(f"key {self.key}")
        head = self.where + (": " + ", ".join(loc) if loc else "") if self.where else (
            ", ".join(loc))
        return self.error(f"{head}: {what}" if head else what)


def check_option(name: str, value: Any, obj: str, error: type[AnimError]) -> Any:
    """Validate one object option given in code (ObjectTrack.with_options / from_keys).

    Same rules and messages as in a scene file; returns the cleaned value.
    """
    ctx = _Ctx("", json.dumps(obj), None, error)
    if name == "spline":
        return _spline(ctx, value)
    if name in CHOICES:
        return _choice(ctx, value, name, CHOICES[name])
    if name == "alpha":
        return _alpha(ctx, value)
    if name == "degree":
        return _degree(ctx, value)
    if name == "closed":
        if not isinstance(value, bool):
            raise ctx.fail(f"closed must be True or False, not {_kind(value)}")
        return value
    if name == "period":
        return None if value is None else _positive(ctx, value, "period")
    if name == "rate":
        return _positive(ctx, value, "rate")
    if name in ("up", "look_at"):
        if value is None and name == "look_at":
            return None
        v = _vec3(ctx, list(value) if isinstance(value, tuple) else value, name)
        if name == "up" and math.hypot(*v) < 1e-12:
            raise ctx.fail("up must not be the zero vector")
        return v
    if name == "color":
        return parse_color(ctx, list(value) if isinstance(value, tuple) else value)
    if name == "ease":
        if isinstance(value, EaseSpec):
            return value
        return parse_ease(ctx, value)
    if name == "knots":
        if value is None:
            return None
        if not isinstance(value, list | tuple):
            raise ctx.fail(f"knots must be a list of numbers, not {_kind(value)}")
        return tuple(_number(ctx, x, f"knots[{i}]") for i, x in enumerate(value))
    raise ctx.fail(f"unknown option {name!r}")


def _kind(v: object) -> str:
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, int | float):
        return "a number"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, list | tuple):
        return "a list"
    if isinstance(v, dict):
        return "a table"
    return type(v).__name__


def _check_fields(ctx: _Ctx, table: Mapping[str, Any], allowed: Sequence[str], what: str) -> None:
    problem = unknown_field(table, allowed, what)
    if problem is not None:
        raise ctx.fail(problem)


def _plain(v: Any) -> bool:
    """A float (tomlkit's included) within the scene's magnitude, so finite: taken as a
    plain float with no message to prepare (the common case of a scene's many numbers)."""
    return isinstance(v, float) and -MAX_MAGNITUDE <= v <= MAX_MAGNITUDE


def _number(ctx: _Ctx, v: Any, name: str) -> float:
    if _plain(v):
        return float(v)
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ctx.fail(f"{name} must be a number, not {_kind(v)}")
    f = float(v) if abs(v) < 1e300 else math.inf
    if not math.isfinite(f):
        raise ctx.fail(f"{name} is {v!r}; it must be a finite number")
    if abs(f) > MAX_MAGNITUDE:
        raise ctx.fail(f"{name} is {v!r}; scene numbers must lie within ±{MAX_MAGNITUDE:g}")
    return f


def _positive(ctx: _Ctx, v: Any, name: str) -> float:
    f = _number(ctx, v, name)
    if f <= 0:
        raise ctx.fail(f"{name} must be > 0, got {f!r}")
    return f


def _vector(ctx: _Ctx, v: Any, name: str, n: int) -> tuple[float, ...]:
    if not isinstance(v, list | tuple):
        raise ctx.fail(f"{name} must be a list of {n} numbers, not {_kind(v)}")
    if len(v) != n:
        raise ctx.fail(f"{name} must have {n} numbers, got {len(v)}")
    if all(_plain(x) for x in v):
        return tuple(map(float, v))
    return tuple(_number(ctx, x, f"{name}[{i}]") for i, x in enumerate(v))


def _vec3(ctx: _Ctx, v: Any, name: str) -> Vec3:
    a, b, c = _vector(ctx, v, name, 3)
    return (a, b, c)


def _choice(ctx: _Ctx, v: Any, name: str, allowed: Sequence[str]) -> str:
    if not isinstance(v, str):
        raise ctx.fail(f"{name} must be a string, one of {', '.join(allowed)}; got {_kind(v)}")
    if v not in allowed:
        hint = difflib.get_close_matches(v, allowed, n=1, cutoff=0.5)
        extra = f"; did you mean {hint[0]!r}?" if hint else ""
        raise ctx.fail(f"{name} {v!r} is not one of {', '.join(allowed)}{extra}")
    return v


def _spline(ctx: _Ctx, v: Any) -> str:
    """A family name in any spelling make_curve accepts ('catmullrom', 'B-spline', ...)."""
    if isinstance(v, str):
        try:
            return normalize_family(v)
        except CurveError:
            pass
    return _choice(ctx, v, "spline", FAMILIES)


def _alpha(ctx: _Ctx, v: Any) -> float:
    """Catmull-Rom alpha: a name (uniform, centripetal, chordal) or a number in 0..1."""
    if isinstance(v, str):
        return ALPHAS[_choice(ctx, v, "alpha", tuple(ALPHAS))]
    a = _number(ctx, v, "alpha")
    if not 0.0 <= a <= 1.0:
        raise ctx.fail(f"alpha must be in 0..1 (0 uniform, 0.5 centripetal, 1 chordal), got {a}")
    return a


def _degree(ctx: _Ctx, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 9:
        raise ctx.fail(f"degree must be a whole number 1..9, got {v!r}")
    return v


def _string(ctx: _Ctx, v: Any, name: str) -> str:
    if not isinstance(v, str):
        raise ctx.fail(f"{name} must be a string, not {_kind(v)}")
    return v


def parse_ease(ctx: _Ctx, v: Any, name: str = "ease") -> EaseSpec:
    """An easing is a name, or a table with `name` and numeric parameters."""
    if isinstance(v, str):
        if not v:
            raise ctx.fail(f"{name} must not be empty; give an easing name such as 'linear'")
        return EaseSpec(v)
    if isinstance(v, dict):
        if "name" not in v:
            raise ctx.fail(f"{name} table needs a 'name' (e.g. name = \"cubic-bezier\")")
        ename = _string(ctx, v["name"], f"{name}.name")
        params = tuple(
            (str(k), _number(ctx, x, f"{name}.{k}")) for k, x in v.items() if k != "name"
        )
        return EaseSpec(ename, params)
    raise ctx.fail(f"{name} must be an easing name or a table with a name, not {_kind(v)}")


def parse_color(ctx: _Ctx, v: Any) -> Vec3:
    """A colour is [r, g, b] in 0..1 or a '#rrggbb' string."""
    if isinstance(v, str):
        s = v.lstrip("#")
        if len(s) != 6 or any(c not in "0123456789abcdefABCDEF" for c in s):
            raise ctx.fail(f"color {v!r} is not '#rrggbb' or [r, g, b]")
        return (int(s[0:2], 16) / 255, int(s[2:4], 16) / 255, int(s[4:6], 16) / 255)
    r, g, b = _vec3(ctx, v, "color")
    if not all(0.0 <= c <= 1.0 for c in (r, g, b)):
        raise ctx.fail(f"color components must be in 0..1, got [{r}, {g}, {b}]")
    return (r, g, b)


def parse_key(ctx: _Ctx, v: Any) -> KeySpec:
    if not isinstance(v, dict):
        raise ctx.fail(f"a key must be a table with t and p, not {_kind(v)}")
    _check_fields(ctx, v, KEY_FIELDS, "key")
    for req in ("t", "p"):
        if req not in v:
            what = "time in seconds" if req == "t" else "position [x, y, z]"
            raise ctx.fail(f"missing {req!r} ({what})")
    t = _number(ctx, v["t"], "time t")
    p = _vec3(ctx, v["p"], "position p")
    q = None
    if "q" in v:
        if "euler" in v:
            raise ctx.fail("give either q or euler, not both")
        qx, qy, qz, qw = _vector(ctx, v["q"], "quaternion q", 4)
        n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        if n < 1e-12:
            raise ctx.fail("quaternion q is zero; give a unit quaternion [x, y, z, w]")
        if abs(n - 1.0) > 1e-3:
            raise ctx.fail(f"quaternion q has length {n:.6g}, not 1; give a unit quaternion "
                           "[x, y, z, w] (or use euler = [x, y, z] degrees)")
        q = (qx / n, qy / n, qz / n, qw / n)
    euler = _vec3(ctx, v["euler"], "euler") if "euler" in v else None
    tangent = _vec3(ctx, v["tangent"], "tangent") if "tangent" in v else None
    weight = _positive(ctx, v["weight"], "weight") if "weight" in v else None
    handles = None
    if "handles" in v:
        h = v["handles"]
        if not isinstance(h, list | tuple) or len(h) != 2:
            raise ctx.fail("handles must be two points [[in x, y, z], [out x, y, z]]")
        handles = (_vec3(ctx, h[0], "handles[0]"), _vec3(ctx, h[1], "handles[1]"))
    ease = parse_ease(ctx, v["ease"], "ease") if "ease" in v else None
    handle_type = (_choice(ctx, v["handle_type"], "handle_type", HANDLE_TYPES)
                   if "handle_type" in v else None)
    return KeySpec(t, p, q, euler, tangent, weight, handles, ease, handle_type)


def parse_object(ctx: _Ctx, v: Any, index: int) -> ObjectSpec:
    label = f"#{index}"
    if isinstance(v, dict) and isinstance(v.get("name"), str):
        label = json.dumps(v["name"])
    octx = ctx.at(obj=label)
    if not isinstance(v, dict):
        raise octx.fail(f"an object must be a table, not {_kind(v)}")
    _check_fields(octx, v, OBJECT_FIELDS + CHANNEL_OBJECT_FIELDS, "object")
    name = _string(octx, v["name"], "name") if "name" in v else f"object {index}"
    spline = _spline(octx, v.get("spline", "catmull-rom"))
    alpha = _alpha(octx, v["alpha"]) if "alpha" in v else 0.0
    degree = _degree(octx, v["degree"]) if "degree" in v else 3
    knots = None
    if "knots" in v:
        kv = v["knots"]
        if not isinstance(kv, list | tuple):
            raise octx.fail(f"knots must be a list of numbers, not {_kind(kv)}")
        if len(kv) > MAX_KEYS + 20:
            raise octx.fail(f"knots has {len(kv)} entries; at most {MAX_KEYS + 20}")
        knots = tuple(_number(octx, x, f"knots[{i}]") for i, x in enumerate(kv))
        for i in range(1, len(knots)):
            if knots[i] < knots[i - 1]:
                raise octx.fail(f"knots must not decrease: knots[{i}] = {knots[i]} < "
                                f"knots[{i - 1}] = {knots[i - 1]}")
    timing = _choice(octx, v.get("timing", "keys"), "timing", TIMINGS)
    ease = parse_ease(octx, v["ease"]) if "ease" in v else EaseSpec()
    rot_table = isinstance(v.get("rotation"), Mapping)
    rotation = "slerp" if rot_table else _choice(octx, v.get("rotation", "slerp"), "rotation",
                                                  ROTATIONS)
    euler_order = _choice(octx, v.get("euler_order", "XYZ"), "euler_order", EULER_ORDERS)
    up = _vec3(octx, v["up"], "up") if "up" in v else (0.0, 1.0, 0.0)
    if math.hypot(*up) < 1e-12:
        raise octx.fail("up must not be the zero vector")
    look_at = _vec3(octx, v["look_at"], "look_at") if "look_at" in v else None
    loop = _choice(octx, v.get("loop", "once"), "loop", LOOPS)
    rate = _positive(octx, v["rate"], "rate") if "rate" in v else 1.0
    closed = False
    if "closed" in v:
        if not isinstance(v["closed"], bool):
            raise octx.fail(f"closed must be true or false, not {_kind(v['closed'])}")
        closed = v["closed"]
    period = _positive(octx, v["period"], "period") if "period" in v else None
    color = parse_color(octx, v["color"]) if "color" in v else PALETTE[index % len(PALETTE)]

    parent = _string(octx, v["parent"], "parent") if "parent" in v else None
    given = [c for c in CHANNELS if c in v and (c != "rotation" or rot_table)]
    if given:
        if "keys" in v:
            raise octx.fail(f"give either keys or channels ({', '.join(given)}), not both")
        chans = {c: parse_channel(octx, v[c], c) for c in given}
        tr = chans.get("translation")
        family = "linear" if tr is None or tr.interpolation in ("step", "linear") else (
            "hermite" if tr.interpolation == "cubicspline" else tr.interpolation)
        if "spline" in v:
            raise octx.fail("spline comes from translation.interpolation on a channel object")
        orientation = _choice(octx, v.get("orientation", "keys" if "rotation" in chans
                                          else "fixed"), "orientation", ORIENTATIONS)
        if orientation == "keys" and "rotation" not in chans:
            raise octx.fail("orientation 'keys' needs a rotation channel")
        if orientation == "look-at" and look_at is None:
            raise octx.fail("orientation 'look-at' needs look_at = [x, y, z]")
        if closed or period is not None:
            raise octx.fail("closed paths are for keys; a channel object loops with loop = ...")
        return ObjectSpec(
            name=name, keys=(), spline=family, alpha=alpha, degree=degree, knots=knots,
            timing=timing, ease=ease, orientation=orientation, rotation="slerp",
            euler_order=euler_order, up=up, look_at=look_at, loop=loop, rate=rate, color=color,
            parent=parent, translation=tr, rotation_channel=chans.get("rotation"),
            scale=chans.get("scale"))
    if "keys" not in v:
        raise octx.fail("missing 'keys' (a list of tables with t and p) or channels "
                        "(translation, rotation, scale tables)")
    raw_keys = v["keys"]
    if not isinstance(raw_keys, list | tuple):
        raise octx.fail(f"keys must be a list of tables, not {_kind(raw_keys)}")
    if len(raw_keys) > MAX_KEYS:
        raise octx.fail(f"{len(raw_keys)} keys; at most {MAX_KEYS} per object")
    keys = tuple(parse_key(octx.at(key=i), k) for i, k in enumerate(raw_keys))

    has_rot = [k.q is not None or k.euler is not None for k in keys]
    if any(has_rot) and not all(has_rot):
        missing = has_rot.index(False)
        raise octx.at(key=missing).fail(
            "has no rotation (q or euler) but other keys do; give every key a rotation or none")
    default_orient = "keys" if all(has_rot) else "path"
    orientation = _choice(octx, v.get("orientation", default_orient), "orientation",
                          ORIENTATIONS)
    # fields that a file may not give for its family (a later family switch ignores them)
    if closed and spline not in CLOSABLE:
        raise octx.fail(f"closed paths are {' or '.join(CLOSABLE)}, not {spline!r}")
    if period is not None and not closed:
        raise octx.fail("period only applies to closed paths (closed = true)")
    if knots is not None and spline != "nurbs":
        raise octx.fail(f"knots only apply to spline 'nurbs', not {spline!r}")
    for i, k in enumerate(keys):
        kctx = octx.at(key=i)
        if k.weight is not None and spline != "nurbs":
            raise kctx.fail(f"weight only applies to spline 'nurbs', not {spline!r}")
        if k.handles is not None and spline != "bezier":
            raise kctx.fail(f"handles only apply to spline 'bezier', not {spline!r}")
        if k.handle_type is not None and spline != "bezier":
            raise kctx.fail(f"handle_type only applies to spline 'bezier', not {spline!r}")
        if k.tangent is not None and spline != "hermite":
            raise kctx.fail(f"tangent only applies to spline 'hermite', not {spline!r}")
    spec = ObjectSpec(
        name=name, keys=keys, spline=spline, alpha=alpha, degree=degree, knots=knots,
        timing=timing, ease=ease, orientation=orientation, rotation=rotation,
        euler_order=euler_order, up=up, look_at=look_at, loop=loop, rate=rate, color=color,
        closed=closed, period=period, parent=parent,
    )
    check_object(octx, spec)
    return spec


def code_context(name: str, error: type[AnimError]) -> _Ctx:
    """Message context for an object built in code: 'object "name": …' as `error`."""
    return _Ctx("", json.dumps(name), None, error)


def check_object(ctx: _Ctx, spec: ObjectSpec) -> None:
    """The one check of what makes an object spec buildable, wherever it came from (a file,
    `ObjectTrack.from_keys`, `with_options`): choices, rate, enough keys for the family,
    increasing times, rotations for 'keys', look_at for 'look-at', a closed loop's period,
    a NURBS knot vector's length and domain. Channels are checked when parsed."""
    for label in ("spline", "timing", "orientation", "rotation", "loop"):
        value = getattr(spec, label)
        if value not in CHOICES[label]:
            raise ctx.fail(f"{label} {value!r} is not one of {', '.join(CHOICES[label])}"
                           f"{_hint(str(value), CHOICES[label])}")
    if not spec.rate > 0:
        raise ctx.fail(f"rate must be > 0, got {spec.rate}")
    keys, spline, degree = spec.keys, spec.spline, spec.degree
    if spec.orientation == "look-at" and spec.look_at is None:
        raise ctx.fail("orientation 'look-at' needs look_at = [x, y, z]")
    if spec.channels:
        return  # a channel object: its channels were checked as they were parsed
    need = degree + 1 if spline == "nurbs" else MIN_KEYS[spline]
    if len(keys) < need:
        extra = f" of degree {degree}" if spline == "nurbs" else ""
        raise ctx.fail(f"{spline}{extra} needs at least {need} keys, got {len(keys)}")
    for i in range(1, len(keys)):
        if not keys[i].t > keys[i - 1].t:
            raise ctx.at(key=i).fail(
                f"time {keys[i].t!r} is not after key {i - 1} ({keys[i - 1].t!r})")
    if spec.orientation == "keys" and not all(k.q is not None or k.euler is not None
                                              for k in keys):
        raise ctx.fail("orientation 'keys' needs a rotation (q or euler) on every key; "
                       "or use orientation = 'path'")
    if spec.closed and spline in CLOSABLE:
        if len(keys) < 3:
            raise ctx.fail(f"a closed path needs at least 3 keys, got {len(keys)}")
        span = keys[-1].t - keys[0].t
        if spec.period is None:
            raise ctx.fail(f"a closed path needs period = seconds for one full loop "
                           f"(> {span!r}, the time from the first to the last key)")
        if not spec.period > span:
            raise ctx.fail(f"period {spec.period!r} must be longer than the {span!r} s from "
                           "the first to the last key (the closing segment needs time too)")
    knots = spec.knots
    if spline == "nurbs" and knots is not None:
        if len(knots) != len(keys) + degree + 1:
            raise ctx.fail(f"knots has {len(knots)} entries; degree {degree} with {len(keys)} "
                           f"keys needs {len(keys) + degree + 1}")
        if not knots[-degree - 1] > knots[degree]:
            raise ctx.fail("knots leave an empty parameter domain "
                           f"(knots[{degree}] = knots[{len(knots) - degree - 1}])")


def parse_camera(ctx: _Ctx, v: Any) -> CameraSpec:
    cctx = ctx.at(obj=None)
    if not isinstance(v, dict):
        raise cctx.fail(f"camera must be a table, not {_kind(v)}")
    _check_fields(cctx, v, CAMERA_FIELDS, "camera")
    for req in ("eye", "target"):
        if req not in v:
            raise cctx.fail(f"camera needs {req!r} = [x, y, z]")
    eye = _vec3(cctx, v["eye"], "camera.eye")
    target = _vec3(cctx, v["target"], "camera.target")
    up = _vec3(cctx, v["up"], "camera.up") if "up" in v else (0.0, 1.0, 0.0)
    fov = _number(cctx, v["fov"], "camera.fov") if "fov" in v else 45.0
    if not 1.0 <= fov <= 170.0:
        raise cctx.fail(f"camera.fov must be between 1 and 170 degrees, got {fov}")
    if math.dist(eye, target) < 1e-9:
        raise cctx.fail("camera.eye and camera.target are the same point")
    if math.hypot(*up) < 1e-12:
        raise cctx.fail("camera.up must not be the zero vector")
    return CameraSpec(eye, target, up, fov)


def check_parents(ctx: _Ctx, objects: Sequence[ObjectSpec]) -> None:
    """Every parent names another object of the scene, and no chain of parents loops."""
    parent = {o.name: o.parent for o in objects}
    for o in objects:
        octx = ctx.at(obj=json.dumps(o.name))
        if o.parent is None:
            continue
        if o.parent not in parent:
            raise octx.fail(f"parent {o.parent!r} is not an object of this scene"
                            f"{_hint(o.parent, list(parent))}")
        seen: set[str] = {o.name}
        at: str | None = o.parent
        while at is not None:
            if at in seen:
                raise octx.fail(f"parent chain loops back to {at!r}")
            seen.add(at)
            at = parent[at]


def _hint(name: str, names: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def parse_scene(data: Mapping[str, Any], where: str, path: Path | None = None) -> SceneSpec:
    """Check a parsed scene dict; raises SceneError naming file, object and key."""
    ctx = _Ctx(where)
    _check_fields(ctx, data, SCENE_FIELDS, "scene")
    title = _string(ctx, data["title"], "title") if "title" in data else (
        path.stem if path is not None else "untitled")
    if "description" in data:
        _string(ctx, data["description"], "description")
    fps = _positive(ctx, data["fps"], "fps") if "fps" in data else 30.0
    if fps > 1000:
        raise ctx.fail(f"fps must be at most 1000, got {fps}")
    camera = parse_camera(ctx, data["camera"]) if "camera" in data else None
    if "objects" not in data:
        raise ctx.fail("missing 'objects' (one or more [[objects]] tables)")
    objs = data["objects"]
    if not isinstance(objs, list | tuple) or not objs:
        raise ctx.fail("objects must be a non-empty list of tables")
    if len(objs) > MAX_OBJECTS:
        raise ctx.fail(f"{len(objs)} objects; at most {MAX_OBJECTS}")
    objects = tuple(parse_object(ctx, o, i) for i, o in enumerate(objs))
    names = [o.name for o in objects]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise ctx.at(obj=json.dumps(n)).fail("object names must be unique; this one repeats")
    check_parents(ctx, objects)
    last = max(o.span[1] / o.rate for o in objects)
    if "duration" in data:
        duration = _positive(ctx, data["duration"], "duration")
    else:
        duration = last
        if duration <= 0:
            raise ctx.fail("the last key is at t <= 0; give duration = seconds")
    if duration * fps > 10_000_000:
        raise ctx.fail(f"duration * fps = {duration * fps:.0f} frames; at most 10000000")
    return SceneSpec(title, fps, duration, camera, objects, path)
