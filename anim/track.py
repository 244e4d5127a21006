"""ObjectTrack: one animated object — keys → curve, timing, easing, orientation, loop.

A track is immutable. Everything that depends only on its keys and options (the curve's
coefficient table, the arc-length table, key parameters, monotone slopes, squad controls,
path frames) is built once in the constructor; `with_options` returns a rebuilt track, so
nothing can go stale. Evaluation runs through the batched `Engine` with O = 1.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim import scene_schema as schema
from anim.arclength import ArcLength
from anim.channel_spec import ChannelSpec
from anim.curves import Curve, make_curve
from anim.curves.cubic import default_tangents, phantom_extended
from anim.easing import get_easing_kernels
from anim.engine import Engine, EngineResult, PathFrames
from anim.errors import TrackError
from anim.orientation import rmf_detail_along, rmf_table
from anim.quaternion import from_euler, squad_controls, squad_controls_many
from anim.scene_schema import EaseSpec, KeySpec, ObjectSpec
from anim.timing import check_time, check_times, monotone_slopes

F64 = NDArray[np.float64]
EaseFns = tuple[object, Callable[[F64], Any], Callable[[F64], Any]]
FRAME_SAMPLES_PER_SEGMENT = 32  # path-frame samples per curve segment (O(keys) table)
FRAME_SAMPLES_FINE = 512  # per segment where the frame is pulled partly towards up
FRAME_BUDGET = 2  # the whole table holds at most this many times the coarse samples (+4096)
NEAREST_SAMPLES_PER_SEGMENT = 64  # where a B-spline/NURBS key sits: its nearest curve point

__all__ = ["ObjectTrack", "Pose", "Poses"]


@dataclass(frozen=True)
class Pose:
    """One object at one time."""

    position: F64  # (3,)
    quaternion: F64  # (4,) unit (x, y, z, w)
    u: float
    s: float
    speed: float
    key_index: int  # current key interval i: t_i <= t < t_i+1 (clipped to 0..N-2)
    scale: F64 | None = None  # (3,) local scale (1, 1, 1 without a scale channel)


@dataclass(frozen=True)
class Poses:
    """One object at T times: leading axis T on every field."""

    times: F64  # (T,)
    position: F64  # (T, 3)
    quaternion: F64  # (T, 4)
    u: F64  # (T,)
    s: F64
    speed: F64
    key_index: NDArray[np.intp]
    scale: F64 | None = None  # (T, 3) local scale

    def __len__(self) -> int:
        return int(self.times.shape[0])

    def __getitem__(self, i: int) -> Pose:
        sc = None if self.scale is None else self.scale[i].copy()
        return Pose(self.position[i].copy(), self.quaternion[i].copy(), float(self.u[i]),
                    float(self.s[i]), float(self.speed[i]), int(self.key_index[i]), sc)


def _ease_fns(spec: EaseSpec) -> EaseFns:
    params = spec.kwargs()
    return ((spec.name, spec.params), *get_easing_kernels(spec.name, **params))


def auto_handles(p: F64) -> F64:
    """Automatic Bézier handles (S, 2, 3): P_i ± (P_i+1 − P_i−1)/6 with phantom end points."""
    ext = phantom_extended(p, closed=False)
    out = np.empty((p.shape[0] - 1, 2, 3))
    out[:, 0] = p[:-1] + (ext[2:-1] - ext[:-3]) / 6.0
    out[:, 1] = p[1:] - (ext[3:] - ext[1:-2]) / 6.0
    return out


def curve_options(spec: ObjectSpec, points: F64, times: F64 | None = None) -> dict[str, Any]:
    """make_curve options for the spec's family (fields for other families are ignored).

    A cubicspline translation channel under the Hermite family gives its own in/out
    tangents (`times` are then the channel's key times).
    """
    keys = spec.keys
    fam = spec.spline
    tr = spec.translation
    if tr is not None and fam == "hermite" and tr.interpolation == "cubicspline":
        if tr.count > 1 and times is not None:
            return cubic_tangents(tr, times)
        return {}
    if fam == "catmull-rom":
        return {"alpha": spec.alpha, "closed": is_closed(spec)}
    if fam == "linear" and is_closed(spec):
        return {"closed": True}
    if fam == "hermite" and any(k.tangent is not None for k in keys):
        r = default_tangents(points)
        for i, k in enumerate(keys):
            if k.tangent is not None:
                r[i] = k.tangent
        return {"tangents": r}
    if fam == "bezier" and any(k.handles is not None for k in keys):
        h = auto_handles(points)
        for i, k in enumerate(keys):
            if k.handles is not None:
                if i > 0:
                    h[i - 1, 1] = k.handles[0]
                if i < len(keys) - 1:
                    h[i, 0] = k.handles[1]
        return {"handles": h}
    if fam == "nurbs":
        opts: dict[str, Any] = {"degree": spec.degree}
        if any(k.weight is not None for k in keys):
            opts["weights"] = np.array([1.0 if k.weight is None else k.weight for k in keys])
        n = points.shape[0]
        if spec.knots is not None:
            if len(spec.knots) != n + spec.degree + 1:
                raise TrackError(f"knots has {len(spec.knots)} entries; degree {spec.degree} "
                                 f"with {n} keys needs {n + spec.degree + 1}")
            opts["knots"] = np.array(spec.knots)
        return opts
    return {}


_NEAREST_CHUNK = 2048  # keys searched per block


def nearest_parameters(curve: Curve, greville: F64) -> F64:
    """u of the curve point nearest each key, for curves that do not pass through their keys.

    Key k is looked for between its neighbours' Greville abscissae (so a curve that comes
    back near a key later does not steal it); the first and last keys take the domain ends,
    so timing runs over the whole curve and the object never stands still at either end
    (the Greville abscissae of an open B-spline lie outside its domain). Increasing.
    """
    u0, u1 = curve.domain
    b = np.asarray(curve.breakpoints(), dtype=np.float64)
    n = NEAREST_SAMPLES_PER_SEGMENT
    u = np.append((b[:-1, None] + np.diff(b)[:, None] * (np.arange(n) / n)).ravel(), b[-1])
    p = np.asarray(curve.evaluate(u), dtype=np.float64)
    g = np.clip(greville, u0, u1)
    lo = np.concatenate([[u0], g[:-2], [u1]])
    hi = np.concatenate([[u0], g[2:], [u1]])
    ia = np.searchsorted(u, lo, side="left")
    ib = np.maximum(np.searchsorted(u, hi, side="right"), ia + 1)
    width = np.arange(int((ib - ia).max()))[None, :]
    keys = np.asarray(curve.keys, dtype=np.float64)
    best = np.empty(keys.shape[0], dtype=np.intp)
    for a in range(0, keys.shape[0], _NEAREST_CHUNK):  # (keys × window × 3) in bounded blocks
        z = slice(a, a + _NEAREST_CHUNK)
        idx = np.minimum(ia[z, None] + width, (ib[z] - 1)[:, None])
        d = p[idx] - keys[z, None, :]
        best[z] = idx[np.arange(idx.shape[0]), np.argmin(np.einsum("kwd,kwd->kw", d, d), axis=1)]
    out = u[best]
    out[0], out[-1] = u0, u1
    # A key whose nearest point is the curve's own end (an open B-spline's second key) would
    # share its parameter with the first key and freeze the object in between: keep every
    # key at least a quarter of its window after the previous one (and before the next).
    gap = (0.125 * (hi - lo)).tolist()
    v = out.tolist()  # a scalar recurrence: Python floats (the same IEEE arithmetic)
    for k in range(1, len(v) - 1):
        v[k] = max(v[k], v[k - 1] + gap[k])
    for k in range(len(v) - 2, 0, -1):
        v[k] = min(v[k], v[k + 1] - gap[k])
    return np.array(v)


def is_closed(spec: ObjectSpec) -> bool:
    """Whether the path wraps from the last key back to the first (closable families only)."""
    return bool(spec.closed and spec.period is not None and spec.spline in schema.CLOSABLE)


def _rotations(spec: ObjectSpec) -> F64 | None:
    if not spec.keys or not all(k.q is not None or k.euler is not None for k in spec.keys):
        return None
    out = np.empty((len(spec.keys), 4))
    euler = [i for i, k in enumerate(spec.keys) if k.q is None]
    for i, k in enumerate(spec.keys):
        if k.q is not None:
            out[i] = k.q
    if euler:  # every Euler key in one call (elementwise: each as if alone)
        out[euler] = from_euler(np.array([spec.keys[i].euler for i in euler]),
                                order=spec.euler_order)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def _segment_grid(b: F64, counts: NDArray[np.intp]) -> tuple[F64, NDArray[np.intp]]:
    """counts[i] equal steps in each segment [b_i, b_i+1) plus the end: u and its segment."""
    seg = np.repeat(np.arange(b.size - 1), counts)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    j = np.arange(seg.size) - first[seg]
    u = b[seg] + (b[seg + 1] - b[seg]) * (j / counts[seg])
    return np.append(u, b[-1]), np.append(seg, b.size - 2)


def _step(x: F64) -> F64:
    """The hold 'easing' of STEP channels: 0 inside an interval, 1 only at its end."""
    return (np.asarray(x) >= 1.0).astype(np.float64)


def _no_slope(x: F64) -> F64:
    return np.zeros(np.shape(x))


STEP_EASE: EaseFns = (("step", ()), _step, _no_slope)


def _two_keys(times: F64, values: F64) -> tuple[F64, F64]:
    """A one-key channel is a constant: the key twice, one second apart."""
    if times.shape[0] > 1:
        return times, values
    return np.array([times[0], times[0] + 1.0]), np.repeat(values, 2, axis=0)


def cubic_tangents(ch: ChannelSpec, times: F64) -> dict[str, F64]:
    """glTF CUBICSPLINE tangents (per second) as Hermite options in units of u = key index:
    segment k leaves v_k along b_k·t_d and arrives at v_k+1 along a_k+1·t_d (DESIGN.md)."""
    assert ch.in_tangents is not None and ch.out_tangents is not None
    dt = np.diff(times)
    return {"tangents": ch.out_tangents * np.append(dt, dt[-1])[:, None],
            "in_tangents": ch.in_tangents * np.insert(dt, 0, dt[0])[:, None]}


def _channel_curve(ch: ChannelSpec) -> tuple[F64, Curve, bool]:
    """(times, curve with key k at u = k, hold?) of a rotation/scale channel."""
    t, v = _two_keys(ch.times, ch.values)
    if ch.interpolation == "cubicspline" and ch.count > 1:
        return t, make_curve("hermite", v, **cubic_tangents(ch, t)), False
    return t, make_curve("linear", v), ch.interpolation == "step"


def _path_arrays(spec: ObjectSpec) -> tuple[F64, F64]:
    """Key times (N,) and positions (N, 3) of the path: the keys, or the translation channel
    (absent: the origin over the object's span; one key: that key twice)."""
    if spec.keys:
        return (np.array([k.t for k in spec.keys], dtype=np.float64),
                np.array([k.p for k in spec.keys], dtype=np.float64))
    tr = spec.translation
    if tr is None:
        return np.array([spec.span[0], spec.span[0] + 1.0]), np.zeros((2, 3))
    return _two_keys(tr.times, tr.values)


def _given_keys(spec: ObjectSpec, times: F64, points: F64) -> tuple[F64, F64]:
    """The path's keys as the file gives them: (K,) times and (K, 3) positions. Unlike
    `key_times` (the span the curve is built on, two keys for a constant), a one-key
    translation channel gives one key and an absent one none."""
    if spec.keys:
        out = times, points.copy()
    elif spec.translation is None:
        out = np.zeros(0), np.zeros((0, 3))
    else:
        out = spec.translation.times.copy(), spec.translation.values.copy()
    for a in out:
        a.flags.writeable = False
    return out


def _is_constant(spec: ObjectSpec) -> bool:
    """True for an object given as channels of at most one key each: it never moves in its
    parent's space (a static glTF node)."""
    chans = (spec.translation, spec.rotation_channel, spec.scale)
    return spec.channels and all(c is None or c.count == 1 for c in chans)


def _quat4(q: F64) -> tuple[float, float, float, float]:
    n = float(np.linalg.norm(q))
    if not np.isfinite(q).all() or n < 1e-12:
        raise TrackError(f"quaternion {q.tolist()} is zero or not finite; give unit (x, y, z, w)")
    x, y, z, w = (float(v) / n for v in q)
    return (x, y, z, w)


def _clean_options(options: dict[str, Any], name: str) -> dict[str, Any]:
    """ObjectSpec options given in code, checked by the scene rules (TrackError otherwise)."""
    fields = {f.name for f in dataclasses.fields(ObjectSpec)} - {"keys", "name"}
    unknown = sorted(set(options) - fields)
    if unknown:
        raise TrackError(f"unknown track option {unknown[0]!r}; known: "
                         f"{', '.join(sorted(fields))}")
    return {k: schema.check_option(k, v, name, TrackError) for k, v in options.items()}


class ObjectTrack:
    """One animated object built from an `ObjectSpec` (see anim.scene_schema)."""

    def __init__(self, spec: ObjectSpec) -> None:
        self.spec = spec
        self.name = spec.name
        self.family = spec.spline
        self.timing = spec.timing
        self.ease = spec.ease.name
        self.orientation = spec.orientation
        self.rotation = spec.rotation
        self.loop = spec.loop
        self.rate = spec.rate
        self.color = spec.color
        self.up = spec.up
        self.look_at = spec.look_at
        schema.check_object(schema.code_context(spec.name, TrackError), spec)  # the one check
        times, points = _path_arrays(spec)
        self.key_times = times
        self.path_key_times, self.path_key_points = _given_keys(spec, times, points)
        self.is_constant = _is_constant(spec)
        self.key_times.flags.writeable = False
        constant = spec.translation is not None and spec.translation.count == 1
        # A one-key channel is a constant: two equal points on a line, whatever the family
        # (the family's own options, e.g. Catmull-Rom alpha, do not apply to it).
        family = "linear" if constant else spec.spline
        options = {} if constant else curve_options(spec, points, times)
        self.curve: Curve = make_curve(family, points, **options)
        self._build_timing(spec, times)
        self._build_rotation(spec)
        self._build_scale(spec)
        self.span = spec.span if spec.channels else (float(self.timing_times[0]),
                                                     float(self.timing_times[-1]))
        if not self.span[1] > self.span[0]:  # every channel constant: any period will do
            self.span = (self.span[0], self.span[0] + 1.0)
        self.parent = spec.parent

    def _build_timing(self, spec: ObjectSpec, times: F64) -> None:
        """Closed-loop timing nodes, key parameters, monotone slopes and easings."""
        self.closed = is_closed(spec)
        if self.closed:
            assert spec.period is not None  # check_object made sure
            # The closing segment runs from the last key back to key 0 at t0 + period.
            self.timing_times = np.append(times, times[0] + spec.period)
        else:
            self.timing_times = times
        self.key_u = self._key_parameters()
        self.key_slopes = monotone_slopes(self.timing_times, self.key_u)
        self._built_version = self.curve.version
        tr = spec.translation
        stepping = tr is not None and tr.interpolation == "step" and self.family == "linear"
        self.ease_funcs = STEP_EASE if stepping else _ease_fns(spec.ease)
        interval_keys = spec.keys if self.closed else spec.keys[:-1]
        self.interval_ease_funcs = [
            _ease_fns(k.ease) if k.ease is not None else self.ease_funcs for k in interval_keys
        ] or [self.ease_funcs] * (self.timing_times.shape[0] - 1)

    def _build_rotation(self, spec: ObjectSpec) -> None:
        """Rotation keys: squad/slerp controls on their times, or a 4-D curve (step,
        cubicspline) evaluated then normalised. Keys-form rotations share the key times."""
        self.rotation_curve: Curve | None = None
        self.rotation_step = False
        self.rotation_times = self.timing_times
        self.rotation_eased = not spec.channels  # keys form: the interval's easing applies
        rc = spec.rotation_channel
        self._rotation_keys: F64 | None = None  # unit keys for slerp/squad (checked upstream)
        self._controls: tuple[F64, F64] | None = None
        if rc is not None and rc.interpolation in ("step", "cubicspline"):
            self.rotation_times, self.rotation_curve, self.rotation_step = _channel_curve(rc)
        elif rc is not None:
            self.rotation_times, self._rotation_keys = _two_keys(rc.times, rc.values)
            self.rotation = rc.interpolation
        else:
            self._rotation_keys = _rotations(spec)
        if (spec.orientation == "keys" and self._rotation_keys is None
                and self.rotation_curve is None):
            raise TrackError(f"object {spec.name!r}: orientation 'keys' needs a rotation channel")

    @property
    def rotation_controls(self) -> tuple[F64, F64] | None:
        """Aligned rotation keys and squad inner points (None without slerp/squad keys),
        built on first use or by `prepare`; a closed track wraps both (the closing key ±q_0
        last, inner points from neighbours across the seam: C¹ there)."""
        if self._rotation_keys is not None and self._controls is None:
            self._controls = squad_controls(self._rotation_keys, closed=self.closed)
        return self._controls

    @property
    def rotations(self) -> F64 | None:
        """The hemisphere-aligned rotation keys (None without slerp/squad keys)."""
        c = self.rotation_controls
        return None if c is None else c[0]

    @staticmethod
    def prepare(tracks: Sequence[ObjectTrack]) -> None:
        """Build the squad controls of every track that has not built them yet, in one pass
        (anim.quaternion.squad_controls_many): the values each track would build alone."""
        todo = [t for t in tracks if t._rotation_keys is not None and t._controls is None]
        keys = [k for k in (t._rotation_keys for t in todo) if k is not None]
        if todo:
            controls = squad_controls_many(keys, [t.closed for t in todo])
            for t, c in zip(todo, controls, strict=True):
                t._controls = c

    def _build_scale(self, spec: ObjectSpec) -> None:
        """Scale channel as a 3-D curve on its own times (None: scale 1)."""
        self.scale_times: F64 | None = None
        self.scale_curve: Curve | None = None
        self.scale_step = False
        if spec.scale is not None:
            self.scale_times, self.scale_curve, self.scale_step = _channel_curve(spec.scale)

    def _key_parameters(self) -> F64:
        """u of each timing node: where each key sits on the curve (+ the domain end when
        closed). Interpolating families pass through key k at the curve's key parameter;
        approximating ones (B-spline, NURBS) at the curve point nearest the key."""
        ku = np.asarray(self.curve.key_parameters(), dtype=np.float64)
        if ku.shape != self.key_times.shape:
            raise TrackError(f"object {self.name!r}: the {self.family} curve reports "
                             f"{ku.shape[0]} key parameters for {self.key_times.shape[0]} keys; "
                             "if it was changed in place, build a new track instead")
        if not self.curve.interpolates:
            ku = nearest_parameters(self.curve, ku)
        if self.closed:
            ku = np.append(ku, self.curve.domain[1])
        return ku

    @cached_property
    def arclength(self) -> ArcLength:
        """The curve's arc-length table (anim.arclength), built on first use; checked
        against the curve's version so it never serves an edited curve."""
        return ArcLength(self.curve)

    @cached_property
    def path_frames(self) -> PathFrames:
        """Rotation-minimising frame table along the curve, built on first use.

        Sampled in proportion to the path: FRAME_SAMPLES_PER_SEGMENT per segment, and
        FRAME_SAMPLES_FINE in the segments where the frame is partly pulled towards `up` or
        the tangent turns fast (the only places the sampling shows), so the table is O(keys).
        """
        b = np.asarray(self.curve.breakpoints(), dtype=np.float64)
        up = np.asarray(self.up, dtype=np.float64)
        up = up / np.linalg.norm(up)
        coarse = np.full(b.size - 1, FRAME_SAMPLES_PER_SEGMENT, dtype=np.intp)
        u, seg = _segment_grid(b, coarse)
        fine = np.zeros(b.size - 1, dtype=bool)
        np.logical_or.at(fine, seg[:-1], rmf_detail_along(self.curve.derivative, u, up))
        budget = FRAME_SAMPLES_PER_SEGMENT * FRAME_BUDGET * (b.size - 1) + 4096
        n_fine = int(np.clip(budget // max(int(fine.sum()), 1), FRAME_SAMPLES_PER_SEGMENT,
                             FRAME_SAMPLES_FINE))
        counts = np.where(fine, n_fine, coarse)
        u, _ = _segment_grid(b, counts)
        nrm, tan = rmf_table(self.curve.evaluate, self.curve.derivative, u, up)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)
        return PathFrames(counts, starts, nrm, tan)

    @cached_property
    def _engine(self) -> Engine:
        """This track alone in the batched engine (the same code a Scene runs)."""
        return Engine([self])

    def check_current(self) -> None:
        """TrackError if the curve was changed in place since the track was built.

        A track is immutable: an edit builds a new track from its spec (`with_options`).
        """
        if self.curve.version != self._built_version:
            raise TrackError(f"object {self.name!r}: its curve was changed in place; build a "
                             "new track (with_options or ObjectTrack(spec)) instead")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_keys(
        cls,
        times: ArrayLike,
        positions: ArrayLike,
        quaternions: ArrayLike | None = None,
        name: str = "object",
        **options: Any,
    ) -> ObjectTrack:
        """Build a track from arrays: times (N,), positions (N, 3), optional quaternions (N, 4).

        `options` are ObjectSpec fields (spline, timing, ease, orientation, loop, …).
        """
        try:
            t = np.asarray(times, dtype=np.float64)
            p = np.asarray(positions, dtype=np.float64)
            q = None if quaternions is None else np.asarray(quaternions, dtype=np.float64)
        except (TypeError, ValueError):
            raise TrackError("times, positions and quaternions must be arrays of numbers "
                             "(N,), (N, 3), (N, 4)") from None
        if t.ndim != 1 or p.shape != (t.shape[0], 3):
            raise TrackError(f"times must be (N,) and positions (N, 3); got {t.shape} and "
                             f"{p.shape}")
        if q is not None and q.shape != (t.shape[0], 4):
            raise TrackError(f"quaternions must be (N, 4) like the {t.shape[0]} keys, got "
                             f"{q.shape}")
        keys = tuple(
            KeySpec(float(t[i]), (float(p[i, 0]), float(p[i, 1]), float(p[i, 2])),
                    None if q is None else _quat4(q[i]))
            for i in range(t.shape[0])
        )
        options.setdefault("orientation", "keys" if q is not None else "path")
        return cls(ObjectSpec(name=name, keys=keys, **_clean_options(options, name)))

    def with_options(self, **changes: Any) -> ObjectTrack:
        """A rebuilt copy with some options changed: spline=, alpha=, timing=, ease=, loop=, …

        `ease` may be a name, an EaseSpec or a dict with 'name' and parameters.
        """
        return ObjectTrack(dataclasses.replace(self.spec, **_clean_options(changes, self.name)))

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, t: float) -> Pose:
        """The pose at clock time t (seconds)."""
        return self._poses(check_time(t, "t"))[0]

    def evaluate_many(self, times: ArrayLike) -> Poses:
        """Poses at many clock times, vectorised (leading axis T)."""
        return self._poses(check_times(times))

    def _poses(self, t: F64) -> Poses:
        """Poses at checked clock times."""
        self.check_current()
        r = self._engine.evaluate(t)
        return Poses(t, r.position[:, 0], r.quaternion[:, 0], r.u[:, 0], r.s[:, 0],
                     r.speed[:, 0], r.key_index[:, 0], r.scale[:, 0])

    # ------------------------------------------------------------------ drawing helpers
    def polyline(self, samples_per_segment: int = 64) -> F64:
        """(M, 3) dense samples of the curve, every segment join included."""
        n = int(samples_per_segment)
        if n < 1:
            raise TrackError(f"samples_per_segment must be >= 1, got {samples_per_segment}")
        b = np.asarray(self.curve.breakpoints(), dtype=np.float64)
        w = np.arange(n) / n
        u = (b[:-1, None] + np.diff(b)[:, None] * w[None, :]).ravel()
        u = np.append(u, b[-1])
        return np.asarray(self.curve.evaluate(u), dtype=np.float64)

    def tick_parameters(
        self, mode: str = "arclength", count: int | None = None, ds: float | None = None
    ) -> F64:
        """u of tick marks: equal arc length (`arclength`) or equal parameter steps (`parameter`).

        `ds` is the spacing (distance, or Δu), ends included where they fall on the grid;
        otherwise `count` ticks from end to end (default 8 per segment + 1).
        """
        if mode not in ("arclength", "parameter"):
            raise TrackError(f"tick mode {mode!r} is not 'arclength' or 'parameter'")
        u0, u1 = self.curve.domain
        total = self.length if mode == "arclength" else u1 - u0
        if ds is not None:
            try:
                step = float(ds)
            except (TypeError, ValueError):
                raise TrackError(f"tick spacing ds must be a number, got {ds!r}") from None
            if not (np.isfinite(step) and step > 0):
                raise TrackError(f"tick spacing ds must be > 0, got {ds}")
            n = int(np.floor(total / step * (1 + 1e-12))) + 1
            if n > 1_000_000:
                raise TrackError(f"tick spacing ds = {ds} would make {n} ticks; at most 1000000")
            x: F64 = np.arange(n, dtype=np.float64) * step
        else:
            x = np.linspace(0.0, total, self._tick_count(count), dtype=np.float64)
        if mode == "parameter":
            return u0 + x
        self.check_current()
        return self._engine.arc.u(np.zeros(x.shape[0], dtype=np.intp), x)

    def ticks(
        self, mode: str = "arclength", count: int | None = None, ds: float | None = None
    ) -> tuple[F64, F64]:
        """Tick positions (K, 3) and unit tangents (K, 3) at equal arc length or equal u."""
        u = self.tick_parameters(mode, count, ds)
        pos = np.asarray(self.curve.evaluate(u), dtype=np.float64).reshape(-1, 3)
        d = np.asarray(self.curve.derivative(u), dtype=np.float64).reshape(-1, 3)
        ln = np.linalg.norm(d, axis=1, keepdims=True)
        tan = np.where(ln > 1e-12, d / np.where(ln > 1e-12, ln, 1.0), 0.0)
        return pos, tan

    def _tick_count(self, count: int | None) -> int:
        if count is None:
            return 8 * self.curve.segment_count + 1
        if isinstance(count, bool) or not isinstance(count, int | np.integer) or int(count) < 2:
            raise TrackError(f"tick count must be >= 2, got {count}")
        return int(count)

    def frame_times(self, fps: float) -> F64:
        """Clock times of the frames n/fps that fall within the track's first..last key."""
        if not fps > 0:
            raise TrackError(f"fps must be > 0, got {fps}")
        a = self.timing_times[0] / self.rate
        b = self.timing_times[-1] / self.rate
        n0 = int(np.ceil(a * fps - 1e-9))
        n1 = int(np.floor(b * fps + 1e-9))
        return np.arange(n0, n1 + 1) / fps

    def _one_pass(self, times: F64) -> EngineResult:
        """Positions, u, s and speed over one pass (no loop wrap, no orientation)."""
        self.check_current()
        return self._engine.evaluate(check_times(times), orientation=False, wrap=False)

    def spacing(self, fps: float) -> F64:
        """(F, 3): the position at every frame n/fps from the first to the last key (inbetweens)."""
        return self._one_pass(self.frame_times(fps)).position[:, 0]

    def distance_graph(self, n: int = 256) -> tuple[F64, F64]:
        """t (n,) and s (n,) over one pass of the track: the distance-time curve."""
        if int(n) < 2:
            raise TrackError(f"distance_graph needs n >= 2, got {n}")
        t = np.linspace(self.timing_times[0], self.timing_times[-1], int(n)) / self.rate
        return t, self._one_pass(t).s[:, 0]

    @cached_property
    def length(self) -> float:
        """Path length L (the track's ArcLength table, documented to 1e-10 of L)."""
        self.check_current()
        return float(self.arclength.length)

    def describe(self) -> str:
        return (f"{self.name}: {self.curve.describe()}, timing {self.timing}, ease {self.ease},"
                f" orientation {self.orientation}, loop {self.loop}")

    def __repr__(self) -> str:
        return f"ObjectTrack({self.name!r}, {self.family}, {len(self.key_times)} keys)"

