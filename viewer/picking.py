"""Screen-space picking and dragging for the curve editor: pure numpy, no GL.

Conventions: world points (N, 3); `view_proj` is the (4, 4) view-projection matrix for column
vectors (OrbitCamera.view_projection); `viewport` is (width, height) in pixels; cursor positions
are pixels with the origin at the top left and y down (what glfw reports, times the framebuffer
scale). The s(t) inset rectangle is (x, y, w, h) with the origin at the bottom left, as
`viewer.hud.graph_rect` gives it.

* `pick` — the nearest marker within a few pixels, keys before handles before the curve.
* `Drag` — moves a picked point in the plane facing the camera through it; X/Y/Z lock to a
  world axis, Shift is fine (motion × 0.1), Ctrl snaps to the grid.
* `inset_time` / `retime_drag` — the s(t) inset: a key marker dragged sideways gives a new time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.curves import Curve

F64 = NDArray[np.float64]

__all__ = [
    "KIND_PRIORITY",
    "NO_MODIFIERS",
    "CurveSamples",
    "Drag",
    "Hit",
    "Markers",
    "Modifiers",
    "Ray",
    "curve_samples",
    "inset_time",
    "inset_x",
    "pick",
    "pick_inset_key",
    "project",
    "retime_drag",
    "unproject_ray",
]

PICK_RADIUS_PX = 6.0        # how close (pixels) the cursor must be to pick something
FINE_SCALE = 0.1            # Shift: motion scaled by this
PARALLEL_EPS = 1e-9         # below this (1 - cos², |cos|) a ray is parallel to an axis / plane
MIN_RETIME_GAP = 1e-3       # seconds kept between a retimed key and its neighbours
CURVE_SAMPLES_PER_SEGMENT = 64

KIND_PRIORITY = {"key": 0, "handle": 1, "curve": 2}


# --------------------------------------------------------------------------- projection


def project(points: ArrayLike, view_proj: ArrayLike, viewport: tuple[int, int]
            ) -> tuple[F64, F64, NDArray[np.bool_]]:
    """Pixels (N, 2) (top-left origin), NDC depth (N,), and whether each point is in front."""
    p = np.atleast_2d(np.asarray(points, dtype=np.float64))
    m = np.asarray(view_proj, dtype=np.float64)
    clip = p @ m[:3, :3].T + m[:3, 3]
    w = p @ m[3, :3] + m[3, 3]
    front = w > 1e-12
    safe = np.where(front, w, 1.0)
    ndc = clip / safe[:, None]
    width, height = viewport
    px = np.column_stack([(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height])
    return px, ndc[:, 2], front


@dataclass(frozen=True)
class Ray:
    """origin (3,) + s · direction (3,, unit), s >= 0."""

    origin: F64
    direction: F64


def unproject_ray(cursor: ArrayLike, view_proj: ArrayLike, viewport: tuple[int, int]) -> Ray:
    """The world ray under the cursor: from the near plane through the far plane."""
    cx, cy = np.asarray(cursor, dtype=np.float64)
    width, height = viewport
    x, y = 2.0 * cx / width - 1.0, 1.0 - 2.0 * cy / height
    inv = np.linalg.inv(np.asarray(view_proj, dtype=np.float64))
    near = inv @ np.array([x, y, -1.0, 1.0])
    far = inv @ np.array([x, y, 1.0, 1.0])
    a, b = near[:3] / near[3], far[:3] / far[3]
    d = b - a
    return Ray(a, d / np.linalg.norm(d))


# --------------------------------------------------------------------------- picking


@dataclass(frozen=True)
class Markers:
    """Pickable points of one kind ("key" or "handle"); ids[i] says what point i is."""

    kind: str
    points: F64
    ids: Sequence[Any]


@dataclass(frozen=True)
class CurveSamples:
    """A dense sample of object `obj`'s curve: world points (M, 3) at parameters (M,)."""

    obj: int
    points: F64
    params: F64


def curve_samples(obj: int, curve: Curve, per_segment: int = CURVE_SAMPLES_PER_SEGMENT
                  ) -> CurveSamples:
    """Samples for picking a point on the curve (built once per change, not per frame)."""
    lo, hi = curve.domain
    u = np.linspace(lo, hi, per_segment * max(curve.segment_count, 1) + 1)
    return CurveSamples(obj, np.asarray(curve.evaluate(u), dtype=np.float64)[:, :3], u)


@dataclass(frozen=True)
class Hit:
    """What the cursor picks: kind, id (e.g. (obj, key) or (obj, key, side)), pixel distance,
    the world point, and for the curve its parameter u."""

    kind: str
    id: Any
    distance: float
    world: F64
    u: float | None = None


def _marker_hits(cursor: F64, markers: Markers, view_proj: ArrayLike,
                 viewport: tuple[int, int], radius: float) -> list[Hit]:
    if len(markers.points) == 0:
        return []
    pts = np.asarray(markers.points, dtype=np.float64)
    px, _, front = project(pts, view_proj, viewport)
    d = np.where(front, np.linalg.norm(px - cursor, axis=1), np.inf)
    i = int(np.argmin(d))
    return [Hit(markers.kind, markers.ids[i], float(d[i]), pts[i])] if d[i] <= radius else []


def _nearest_on_polyline(cursor: F64, px: F64, front: NDArray[np.bool_]
                         ) -> tuple[float, int, float]:
    """(pixel distance, segment, fraction) of the polyline point nearest the cursor."""
    a, b = px[:-1], px[1:]
    ab = b - a
    ll = np.maximum(np.einsum("sd,sd->s", ab, ab), 1e-300)
    f = np.clip(np.einsum("sd,sd->s", cursor - a, ab) / ll, 0.0, 1.0)
    d = np.linalg.norm(a + f[:, None] * ab - cursor, axis=1)
    d = np.where(front[:-1] & front[1:], d, np.inf)
    s = int(np.argmin(d))
    return float(d[s]), s, float(f[s])


def _curve_hit(cursor: F64, c: CurveSamples, view_proj: ArrayLike,
               viewport: tuple[int, int], radius: float) -> list[Hit]:
    if len(c.points) < 2:
        return []
    px, _, front = project(c.points, view_proj, viewport)
    d, s, f_screen = _nearest_on_polyline(cursor, px, front)
    if d > radius:
        return []
    # perspective-correct: the screen fraction of a segment is not its world fraction
    m = np.asarray(view_proj, dtype=np.float64)
    wa, wb = (float(c.points[i] @ m[3, :3] + m[3, 3]) for i in (s, s + 1))
    f = f_screen * wa / ((1 - f_screen) * wb + f_screen * wa)
    world = (1 - f) * c.points[s] + f * c.points[s + 1]
    u = float((1 - f) * c.params[s] + f * c.params[s + 1])
    return [Hit("curve", c.obj, d, world, u)]


def pick(cursor: ArrayLike, markers: Sequence[Markers], curves: Sequence[CurveSamples],
         view_proj: ArrayLike, viewport: tuple[int, int], radius: float = PICK_RADIUS_PX
         ) -> Hit | None:
    """What a click at `cursor` picks: within `radius` pixels, keys before handles before
    curves, the nearest of a kind; None when nothing is that close."""
    cur = np.asarray(cursor, dtype=np.float64)
    hits: list[Hit] = []
    for m in markers:
        hits += _marker_hits(cur, m, view_proj, viewport, radius)
    for c in curves:
        hits += _curve_hit(cur, c, view_proj, viewport, radius)
    if not hits:
        return None
    return min(hits, key=lambda h: (KIND_PRIORITY.get(h.kind, len(KIND_PRIORITY)), h.distance))


# --------------------------------------------------------------------------- dragging


@dataclass(frozen=True)
class Modifiers:
    """Drag modifiers: axis lock (0 x, 1 y, 2 z, or None), Shift fine, Ctrl snap."""

    axis: int | None = None
    fine: bool = False
    snap: bool = False


NO_MODIFIERS = Modifiers()


def _plane_hit(ray: Ray, point: F64, normal: F64) -> F64 | None:
    denom = float(np.dot(ray.direction, normal))
    if abs(denom) < PARALLEL_EPS:
        return None
    s = float(np.dot(point - ray.origin, normal)) / denom
    return ray.origin + s * ray.direction


def _axis_param(ray: Ray, point: F64, axis: F64) -> float | None:
    """Parameter along the line point + a·axis of its closest approach to the ray."""
    b = float(np.dot(axis, ray.direction))
    denom = 1.0 - b * b
    if denom < PARALLEL_EPS:
        return None
    w = point - ray.origin
    return float((b * np.dot(w, ray.direction) - np.dot(w, axis)) / denom)


@dataclass(frozen=True)
class Drag:
    """One drag of a picked point: `position(cursor, modifiers)` gives its new world position.

    The plane faces the camera (normal = view direction) through the start point; the start
    cursor's own plane point is the reference, so a pick a few pixels off never jumps.
    """

    start: F64            # the picked point's world position at the start
    cursor: F64           # the cursor at the start (pixels, top-left origin)
    view_proj: F64
    viewport: tuple[int, int]
    forward: F64          # unit view direction (camera target - eye)
    grid: float = 1.0

    @classmethod
    def begin(cls, start: ArrayLike, cursor: ArrayLike, view_proj: ArrayLike,
              viewport: tuple[int, int], forward: ArrayLike, grid: float = 1.0) -> Drag:
        f = np.asarray(forward, dtype=np.float64)
        return cls(np.asarray(start, dtype=np.float64), np.asarray(cursor, dtype=np.float64),
                   np.asarray(view_proj, dtype=np.float64), viewport, f / np.linalg.norm(f),
                   float(grid))

    def _ray(self, cursor: ArrayLike) -> Ray:
        return unproject_ray(cursor, self.view_proj, self.viewport)

    def _delta(self, cursor: ArrayLike, axis: int | None) -> F64:
        zero = np.zeros(3)
        if axis is not None:
            e = np.eye(3)[axis]
            a0 = _axis_param(self._ray(self.cursor), self.start, e)
            a1 = _axis_param(self._ray(cursor), self.start, e)
            if a0 is not None and a1 is not None:
                return (a1 - a0) * e
            # looking straight down the axis: fall back to the plane motion along it
            plane = self._delta(cursor, None)
            return float(np.dot(plane, e)) * e
        h0 = _plane_hit(self._ray(self.cursor), self.start, self.forward)
        h1 = _plane_hit(self._ray(cursor), self.start, self.forward)
        return zero if h0 is None or h1 is None else h1 - h0

    def position(self, cursor: ArrayLike, modifiers: Modifiers = NO_MODIFIERS) -> F64:
        """The dragged point's world position for the cursor now."""
        delta = self._delta(cursor, modifiers.axis)
        if modifiers.fine:
            delta = delta * FINE_SCALE
        pos = self.start + delta
        if modifiers.snap and self.grid > 0:
            snapped = np.round(pos / self.grid) * self.grid
            if modifiers.axis is None:
                pos = snapped
            else:
                pos[modifiers.axis] = snapped[modifiers.axis]
        return pos

    def rebased(self, cursor: ArrayLike, modifiers: Modifiers) -> Drag:
        """A drag continuing from where this one is now (call when a modifier changes, so the
        point does not jump: e.g. Shift pressed mid-drag slows only the motion from here on)."""
        return replace(self, start=self.position(cursor, modifiers),
                       cursor=np.asarray(cursor, dtype=np.float64))


# --------------------------------------------------------------------------- s(t) inset


def inset_x(t: ArrayLike, rect: tuple[float, float, float, float],
            t_range: tuple[float, float]) -> F64:
    """Pixel x (left origin) of time(s) t in the inset spanning t_range across its width."""
    x, _, w, _ = rect
    t0, t1 = t_range
    return np.asarray(x + (np.asarray(t, dtype=np.float64) - t0) / (t1 - t0) * w)


def inset_time(cursor_x: float, rect: tuple[float, float, float, float],
               t_range: tuple[float, float]) -> float:
    """The time under pixel x of the inset (not clamped: a drag may run past the ends)."""
    x, _, w, _ = rect
    t0, t1 = t_range
    return float(t0 + (cursor_x - x) / w * (t1 - t0))


def pick_inset_key(cursor: ArrayLike, key_times: ArrayLike,
                   rect: tuple[float, float, float, float], t_range: tuple[float, float],
                   viewport_height: int, radius: float = PICK_RADIUS_PX) -> int | None:
    """Index of the key marker nearest the cursor in x, if the cursor is over the inset and
    within `radius` pixels of it; None otherwise."""
    cx, cy = np.asarray(cursor, dtype=np.float64)
    x, y, w, h = rect
    y_up = viewport_height - cy
    if not (x - radius <= cx <= x + w + radius and y - radius <= y_up <= y + h + radius):
        return None
    d = np.abs(inset_x(key_times, rect, t_range) - cx)
    i = int(np.argmin(d))
    return i if d[i] <= radius else None


def retime_drag(start_t: float, dx: float, rect: tuple[float, float, float, float],
                t_range: tuple[float, float], t_prev: float | None, t_next: float | None,
                snap: float | None = None) -> float:
    """New time of a key marker dragged `dx` pixels sideways, kept strictly between its
    neighbours (MIN_RETIME_GAP away) and optionally snapped to multiples of `snap` seconds."""
    _, _, w, _ = rect
    t0, t1 = t_range
    t = start_t + dx / w * (t1 - t0)
    if snap:
        t = round(t / snap) * snap
    lo = -np.inf if t_prev is None else t_prev + MIN_RETIME_GAP
    hi = np.inf if t_next is None else t_next - MIN_RETIME_GAP
    return float(min(max(t, lo), hi))
