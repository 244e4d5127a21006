"""Vertex arrays for screen-space lines and markers, the ground grid and the axes.

Pure numpy, no GL: every function returns float32 arrays in the layouts the shaders in
`shaders/` read (`LINE_FORMAT`, `SPRITE_FORMAT`), so they can be tested without a GPU.

Lines are quads pushed sideways in the vertex shader (constant pixel width, anti-aliased
edges); markers and tick marks are instanced quads sized in pixels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

# pos, prev, next, side, width (px), rgba
LINE_FORMAT = "3f 3f 3f 1f 1f 4f"
LINE_ATTRS = ("in_pos", "in_prev", "in_next", "in_side", "in_width", "in_color")
LINE_STRIDE = 15
# centre, direction (0 = axis-aligned marker), half size (px), rgba, shape
SPRITE_FORMAT = "3f 3f 2f 4f 1f/i"
SPRITE_ATTRS = ("in_center", "in_dir", "in_size", "in_color", "in_shape")
SPRITE_STRIDE = 13

SHAPE_DISC, SHAPE_RECT, SHAPE_DIAMOND, SHAPE_RING = 0.0, 1.0, 2.0, 3.0
OUTLINED = 10.0  # add to a shape: a dark outline OUTLINE px wide (shaders/sprite.frag)
OUTLINE = 1.5

# The unit quad every sprite instance is drawn from (triangle strip).
QUAD_CORNERS = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1]], dtype="f4")
HUD_CORNERS = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype="f4")

Color = Sequence[float]


def _points(a: ArrayLike, what: str) -> NDArray[np.float64]:
    p = np.asarray(a, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"{what} must be an (N, 2) or (N, 3) array of points, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{what} contains NaN or infinite coordinates")
    if p.shape[1] == 2:
        p = np.column_stack([p, np.zeros(len(p))])
    return p


def _rgba(color: ArrayLike, n: int) -> NDArray[np.float64]:
    """One colour (3 or 4 numbers) or one per item, as (n, 4) RGBA."""
    c = np.asarray(color, dtype=np.float64)
    if c.ndim == 1:
        c = np.broadcast_to(c, (n, c.shape[0]))
    if c.shape[0] != n or c.shape[1] not in (3, 4):
        raise ValueError(f"colours must be (3,), (4,), ({n}, 3) or ({n}, 4), got {c.shape}")
    if c.shape[1] == 3:
        c = np.column_stack([c, np.ones(n)])
    return c


def _no_lines() -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    return np.zeros((0, LINE_STRIDE), "f4"), np.zeros(0, "u4")


def _quad_indices(count: int, step: int) -> NDArray[np.uint32]:
    """Two triangles (0 1 2, 1 3 2) per quad for `count` quads whose first vertices are
    `step` apart (2 for a polyline's shared joins, 4 for separate segments)."""
    base = step * np.arange(count, dtype=np.uint32)[:, None]
    return (base + np.array([0, 1, 2, 1, 3, 2], dtype=np.uint32)).reshape(-1)


def polyline_vertices(
    points: ArrayLike, width: float, color: ArrayLike
) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """One open polyline (M >= 2 points) → (2M, 15) vertices and (M-1)*6 triangle indices.

    Every point becomes two vertices (side -1 and +1) that know their neighbours, so the
    vertex shader can mitre the joins in screen space.
    """
    p = _points(points, "polyline")
    m = len(p)
    if m < 2:
        return _no_lines()
    prev = np.vstack([p[:1], p[:-1]])
    nxt = np.vstack([p[1:], p[-1:]])
    col = _rgba(color, m)
    per_point = np.column_stack([p, prev, nxt, np.zeros(m), np.full(m, float(width)), col])
    verts = np.repeat(per_point, 2, axis=0)
    verts[0::2, 9] = -1.0
    verts[1::2, 9] = 1.0
    return verts.astype("f4"), _quad_indices(m - 1, 2)


def thin_polyline(points: ArrayLike, tol: float, max_chord: float) -> NDArray[np.float64]:
    """Keep just enough of a dense polyline that chords stay within `tol` of it.

    A chord c across an arc of curvature k bulges by about c^2 k / 8, so the allowed step
    is sqrt(8 tol / k); points are kept where the running count of allowed steps
    (integral of ds / step, also at least ds / max_chord, each sample's segment counted
    with its own share as a margin) passes a whole number. Ends are
    always kept. Vectorised; this is what keeps triangle counts low on a software
    rasteriser without letting facets show.
    """
    p = _points(points, "polyline")
    if len(p) <= 2 or not tol > 0.0:
        return p
    d = np.diff(p, axis=0)
    seg = np.linalg.norm(d, axis=1)
    unit = d / np.where(seg > 0, seg, 1.0)[:, None]
    # turning angle at each interior point, spread over half of each neighbouring segment
    cosang = np.clip(np.einsum("ij,ij->i", unit[:-1], unit[1:]), -1.0, 1.0)
    turn = np.arccos(cosang)
    ds_mid = 0.5 * (seg[:-1] + seg[1:])
    kappa = np.where(ds_mid > 0, turn / np.where(ds_mid > 0, ds_mid, 1.0), 0.0)
    # steps per unit length at every segment (curvature at its two ends, the larger)
    k_seg = np.zeros(len(seg))
    k_seg[:-1] = kappa
    k_seg[1:] = np.maximum(k_seg[1:], kappa)
    rate = np.maximum(np.sqrt(k_seg / (8.0 * tol)), 1.0 / max_chord)
    # a chord ends at the first sample past a whole count, so it spans up to one step plus
    # that sample's segment: counting each segment's own share on top keeps it within one
    # step (to second order), and its bulge within tol, however dense the input
    share = rate * seg
    count = np.concatenate([[0.0], np.cumsum(share * (1.0 + share))])
    keep = np.zeros(len(p), dtype=bool)
    keep[1:] = np.floor(count[1:]) > np.floor(count[:-1])
    keep[0] = keep[-1] = True
    # corners (a turn of more than 2 degrees at one sample) are never cut
    keep[1:-1] |= turn > np.radians(2.0)
    return p[keep]


def segment_vertices(
    a: ArrayLike, b: ArrayLike, width: float | ArrayLike, color: ArrayLike
) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """E independent segments a[i]–b[i] → (4E, 15) vertices and 6E indices."""
    pa, pb = _points(a, "segment starts"), _points(b, "segment ends")
    if pa.shape != pb.shape:
        raise ValueError(f"segment starts and ends differ in shape: {pa.shape} vs {pb.shape}")
    e = len(pa)
    if e == 0:
        return _no_lines()
    w = np.broadcast_to(np.asarray(width, dtype=np.float64), (e,))
    col = _rgba(color, e)
    start = np.column_stack([pa, pa, pb, np.zeros(e), w, col])
    end = np.column_stack([pb, pa, pb, np.zeros(e), w, col])
    verts = np.stack([start, start, end, end], axis=1)  # (E, 4, 15)
    verts[:, :, 9] = np.array([-1.0, 1.0, -1.0, 1.0])
    return verts.reshape(-1, LINE_STRIDE).astype("f4"), _quad_indices(e, 4)


def merge_lines(
    parts: Sequence[tuple[NDArray[np.float32], NDArray[np.uint32]]],
) -> tuple[NDArray[np.float32], NDArray[np.uint32]]:
    """Concatenate several (vertices, indices) pairs into one, offsetting the indices."""
    verts: list[NDArray[np.float32]] = []
    idx: list[NDArray[np.uint32]] = []
    offset = 0
    for v, i in parts:
        verts.append(v)
        idx.append(i + np.uint32(offset))
        offset += len(v)
    if not verts:
        return _no_lines()
    return np.vstack(verts).astype("f4"), np.concatenate(idx).astype("u4")


def sprite_instances(
    centers: ArrayLike,
    half_size: float | ArrayLike,
    color: ArrayLike,
    shape: float | ArrayLike = SHAPE_DISC,
    dirs: ArrayLike | None = None,
) -> NDArray[np.float32]:
    """Per-instance rows (K, 13) for markers (dirs None) or tick marks (dirs = tangents).

    `half_size` is the radius in pixels, one per instance or shared; for tick marks give
    (K, 2) or (2,) = (half length across the curve, half thickness along it).
    """
    c = _points(centers, "marker centres")
    k = len(c)
    hs = np.asarray(half_size, dtype=np.float64)
    if hs.ndim == 0:
        hs = np.full((k, 2), float(hs))
    elif hs.shape == (2,) and dirs is not None:
        hs = np.broadcast_to(hs, (k, 2))
    elif hs.shape == (k,):
        hs = np.column_stack([hs, hs])
    if hs.shape != (k, 2):
        raise ValueError(f"marker sizes must be a number, ({k},) or ({k}, 2), got {hs.shape}")
    d = np.zeros((k, 3)) if dirs is None else _points(dirs, "tick directions")
    if d.shape != (k, 3):
        raise ValueError(f"need one direction per marker ({k}), got {d.shape[0]}")
    sh = np.broadcast_to(np.asarray(shape, dtype=np.float64), (k,))
    return np.column_stack([c, d, hs, _rgba(color, k), sh]).astype("f4")


def nice_step(span: float, target_count: int = 10) -> float:
    """A round step (1, 2 or 5 x 10^k) giving about `target_count` steps over `span`."""
    if not span > 0.0 or not math.isfinite(span):
        return 1.0
    raw = span / max(target_count, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * mag * 1.0000001:
            return m * mag
    return 10.0 * mag


def up_axis(up: ArrayLike) -> int:
    """Index (0, 1, 2) of the world axis closest to the camera's up vector."""
    u = np.abs(np.asarray(up, dtype=np.float64).reshape(3))
    return int(np.argmax(u))


def grid_segments(
    bounds_min: ArrayLike, bounds_max: ArrayLike, up: ArrayLike, target_count: int = 12
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], float, float]:
    """A ground grid under the scene box: (starts, ends, is_major, step, height).

    The grid lies in the plane perpendicular to the world axis nearest `up`, slightly below
    the lowest point of the scene (or at 0 if the scene is above 0), covers the box plus a
    margin, with round spacing; every fifth line (and the lines through 0) is major.
    """
    lo = np.asarray(bounds_min, dtype=np.float64).reshape(3)
    hi = np.asarray(bounds_max, dtype=np.float64).reshape(3)
    ax = up_axis(up)
    a, b = [i for i in range(3) if i != ax]
    extent = float(max(hi[a] - lo[a], hi[b] - lo[b], hi[ax] - lo[ax], 1e-9))
    step = nice_step(extent * 1.4, target_count)
    margin = 0.2 * extent
    ia0, ia1 = math.floor((lo[a] - margin) / step), math.ceil((hi[a] + margin) / step)
    ib0, ib1 = math.floor((lo[b] - margin) / step), math.ceil((hi[b] + margin) / step)
    height = min(0.0, float(lo[ax])) - 0.002 * extent
    va = np.arange(ia0, ia1 + 1) * step
    vb = np.arange(ib0, ib1 + 1) * step
    starts: list[NDArray[np.float64]] = []
    ends: list[NDArray[np.float64]] = []
    major: list[NDArray[np.bool_]] = []
    for vals, fixed, other, o0, o1 in ((va, a, b, vb[0], vb[-1]), (vb, b, a, va[0], va[-1])):
        s = np.zeros((len(vals), 3))
        e = np.zeros((len(vals), 3))
        s[:, fixed] = e[:, fixed] = vals
        s[:, other], e[:, other] = o0, o1
        s[:, ax] = e[:, ax] = height
        starts.append(s)
        ends.append(e)
        k = np.rint(vals / step).astype(int)
        major.append(k % 5 == 0)
    return np.vstack(starts), np.vstack(ends), np.concatenate(major), step, height


def axes_segments(
    length: float, height: float = 0.0, up: ArrayLike = (0.0, 1.0, 0.0)
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """World axes from the origin (raised to the grid height): starts, ends, RGB colours."""
    origin = np.zeros(3)
    origin[up_axis(up)] = height
    starts = np.tile(origin, (3, 1))
    ends = starts + np.eye(3) * float(length)
    colors = np.array([[0.92, 0.3, 0.3], [0.35, 0.85, 0.35], [0.35, 0.5, 1.0]])
    return starts, ends, colors
