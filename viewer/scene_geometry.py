"""Everything the renderer draws that depends only on the scene, as plain numpy arrays.

Built once per scene (`build_geometry`), testable without GL: the grid and axes, every
object's curve, control polygon, key and control-point markers, frame dots (with the
frame number, arc length and speed of each), the s(t) graphs, key labels, and the dart
size limits. The renderer uploads these arrays and never recomputes them per frame.
Curve samples, polygons, ticks and frame positions come from `anim` (ObjectTrack).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.timing import loop_code, wrap_time
from viewer import geometry as geo
from viewer import hud
from viewer.options import TICK_MODES

F64 = NDArray[np.float64]
F32 = NDArray[np.float32]
LineData = tuple[NDArray[np.float32], NDArray[np.uint32]]

# Colours (RGB or RGBA, 0..1)
GRID_MINOR = (0.24, 0.26, 0.30, 1.0)
GRID_MAJOR = (0.34, 0.37, 0.42, 1.0)
POLYGON_EDGE = (0.62, 0.64, 0.70, 0.85)
KEY_MARKER = (1.0, 0.84, 0.25, 1.0)
CONTROL_MARKER = (0.45, 0.80, 1.0, 1.0)
TICK_COLORS = {"arclength": (0.96, 0.96, 0.96, 1.0), "parameter": (1.0, 0.35, 0.85, 1.0)}
SPACING_DOT = (0.55, 0.95, 0.85, 1.0)

# Sizes in pixels
CURVE_WIDTH = 3.0
CURVE_TOLERANCE = 5e-5  # chord error / scene diagonal: < 1/4 px at 1280x720, zoomed in 2x
POLYGON_WIDTH = 1.5
GRID_WIDTH = 1.0
AXIS_WIDTH = 2.5
KEY_RADIUS = 5.5
CROWD_MARKER_SCALE = 0.55  # marker radii in scenes of more than HUD_OBJECTS objects
CROWD_KEY_SCALE = 0.45  # key disc radii in a crowd, where they also take the object's
# colour: hundreds of gold discs would outshine the paths and darts they sit on
CONTROL_RADIUS = 4.5
GRAPH_KEY_RADIUS = 3.5  # a key on the s(t) graph (drag it sideways to retime the key)
GRAPH_KEY = (0.95, 0.95, 0.97, 1.0)  # white beads: the graph's yellow is its time cursor
TICK_HALF = (7.0, 1.1)  # half length across the curve, half thickness along it
SPACING_BUDGET = 6_000  # frame dots are built for objects until this many are placed
DOT_GAP_PERCENTILE = 10  # the stride keeps even the slow stretches' dots (this percentile
# of an object's frame-to-frame steps; the median over objects) apart on screen
HUD_OBJECTS = 4  # objects with a line of their own in the HUD (more: a crowd)
GRAPH_OBJECTS = 8  # s(t) curves in the inset graph (the first objects)
TARGET_TICKS = 30  # default Δs gives about this many ticks on the longest curve
LABEL_KEYS = 64  # keys labelled at most (the first object's, in scenes of few objects)
PARENTED_PATH_SAMPLES = 2048  # world-space samples of a parented object's path (one pass)
LABEL_PATH_SAMPLES = 160  # points per labelled curve that labels keep clear of
# Dart length: OBJECT_FRAME_FRACTION of the frame diagonal on screen (see
# `viewer.renderer.screen_sizes`), clamped to [smallest, largest] world lengths:
# never below OBJECT_MIN_SIZE of the scene diagonal; with few objects never above
# OBJECT_PATH_SCALE of the object's own key box (a small loop keeps a small dart) or
# OBJECT_STILL_SCALE of the scene's, whichever is larger; in a
# crowd never above OBJECT_CROWD_SCALE of the scene, OBJECT_CROWD_PATH of its own box
# and OBJECT_SPACING_SCALE of the distance to the nearest other object, so darts never
# hide the paths they fly along.
OBJECT_FRAME_FRACTION = 0.07
OBJECT_PATH_SCALE = 0.6
OBJECT_CROWD_SCALE = 0.09
OBJECT_CROWD_PATH = 0.3
OBJECT_SPACING_SCALE = 0.4
OBJECT_MIN_SIZE = 1e-3
OBJECT_STILL_SCALE = 0.05  # an object that hardly moves still gets this share of the scene


def curve_color(color: Sequence[float]) -> tuple[float, float, float, float]:
    """The spline's colour: the object's colour lightened, so the two stay distinguishable."""
    c = np.asarray(color, dtype=np.float64)[:3]
    r, g, b = 0.55 * c + 0.45
    return float(r), float(g), float(b), 1.0


def is_parented(track: Any) -> bool:
    """An object posed in its parent's space (glTF node hierarchy): its curve is local, so
    what is drawn for it is traced in world space through the scene (`Scene.path_points`)."""
    return getattr(track, "parent", None) is not None


def is_still(scene: Any, i: int) -> bool:
    """Object i never moves in world space: its own path has zero length (it may still
    turn or scale in place) and every ancestor is constant (a static glTF node). Nothing
    but its mesh or dart is drawn for it: no path, keys, labels, dots or s(t) curve."""
    track = scene.objects[i]
    if float(track.length) > 0.0:
        return False
    while track.parent is not None:
        track = scene.object(track.parent)
        if not track.is_constant:
            return False
    return True


def key_points(scene: Any, i: int) -> F64:
    """(K, 3) object i's real keys (`path_key_points`: one for a constant channel, none
    without a translation channel) where they are drawn: as given, or for a parented
    object its world positions at its key times."""
    track = scene.objects[i]
    if not is_parented(track):
        return np.asarray(track.path_key_points, dtype=np.float64).reshape(-1, 3)
    return _world_at(scene, i, np.asarray(track.path_key_times, dtype=np.float64))


def _world_at(scene: Any, i: int, key_times: F64) -> F64:
    """(K, 3) world positions of object i at its own key times (one pass, no wrap)."""
    if not len(key_times):
        return np.zeros((0, 3))
    times = key_times / float(scene.objects[i].rate)
    return np.asarray(scene.evaluate_many(times, wrap=False).positions[:, i], dtype=np.float64)


def _bound_points(scene: Any, i: int) -> F64:
    """Object i's keys, or where it rests if it has none (bounds and sizes need a point)."""
    pts = key_points(scene, i)
    if len(pts):
        return pts
    track = scene.objects[i]
    if not is_parented(track):
        return np.asarray(track.curve.keys, dtype=np.float64)[:1, :3]
    return _world_at(scene, i, np.asarray(track.key_times, dtype=np.float64)[:1])


def key_bounds(scene: Any) -> tuple[F64, F64]:
    """Box around every object's keys: grid, axes and object size depend on it, and not on
    the spline family, so switching families changes only the curve-dependent pixels."""
    pts = [_bound_points(scene, i) for i in range(len(scene.objects))]
    if not pts:
        lo, hi = scene.bounds()
        return np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    allp = np.vstack(pts)
    return allp.min(axis=0), allp.max(axis=0)


def is_crowd(object_count: int) -> bool:
    """More objects than the HUD describes one by one: smaller marks, fixed-size darts."""
    return object_count > HUD_OBJECTS


def object_sizes(scene: Any) -> tuple[F64, F64]:
    """(smallest, largest) dart length per object in world units; the frame's view picks
    a length between them (`viewer.renderer.screen_sizes`). Depends only on the keys
    (not the family), like the grid; see OBJECT_FRAME_FRACTION for the rule."""
    objs = list(scene.objects)
    if not objs:
        return np.zeros(0), np.zeros(0)
    lo, hi = key_bounds(scene)
    diag = float(np.linalg.norm(hi - lo)) or 1.0
    keys = [_bound_points(scene, i) for i in range(len(objs))]
    own_lo = np.array([k.min(axis=0) for k in keys])
    own_hi = np.array([k.max(axis=0) for k in keys])
    own = np.linalg.norm(own_hi - own_lo, axis=1)
    smallest = np.full(len(objs), OBJECT_MIN_SIZE * diag)
    # every cap is continuous in the keys (a path shrinking to a point never jumps)
    if not is_crowd(len(objs)):
        largest = np.maximum(OBJECT_PATH_SCALE * own, OBJECT_STILL_SCALE * diag)
        return smallest, np.maximum(largest, smallest)
    size = np.minimum(OBJECT_CROWD_SCALE * diag, np.maximum(OBJECT_CROWD_PATH * own, smallest))
    centre = (own_lo + own_hi) / 2.0
    d = np.linalg.norm(centre[:, None, :] - centre[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    size = np.minimum(size, OBJECT_SPACING_SCALE * d.min(axis=1))
    return smallest, np.maximum(size, smallest)


def triad_count(object_count: int) -> int:
    """Objects that get an axis triad: all of a few, only the first (the one the HUD
    describes) in a crowd, where a hundred triads are clutter."""
    return min(object_count, 1) if is_crowd(object_count) else object_count


def curve_samples(
    track: Any, scale: float, tol: float = CURVE_TOLERANCE, per_segment: int = 256
) -> F64:
    """The polyline drawn for a track's spline: `per_segment` samples per segment from
    `track.polyline`, thinned so chords stay within `tol * scale` of the curve (scale =
    the scene's size) and no chord is longer than scale / 16."""
    dense = np.asarray(track.polyline(per_segment), dtype=np.float64)
    return geo.thin_polyline(dense, tol * scale, scale / 16.0)


def world_path(scene: Any, i: int, scale: float, tol: float = CURVE_TOLERANCE) -> F64:
    """A parented object's path in world space (`Scene.path_points`), thinned as
    `curve_samples` thins a curve."""
    dense = np.asarray(scene.path_points(scene.names[i], PARENTED_PATH_SAMPLES), np.float64)
    return geo.thin_polyline(dense, tol * scale, scale / 16.0)


@dataclass
class ObjectInfo:
    """What the HUD and graph need per object, computed once per scene."""

    length: float
    t_range: tuple[float, float]  # clock times of one pass (the s(t) graph's x range)
    color: tuple[float, float, float]
    rate: float = 1.0
    loop: str = "once"
    local: bool = False  # s is along the object's own path in its parent's space (parented)
    graphed: bool = False  # it has an s(t) curve in the inset

    def graph_x(self, t: float) -> float:
        """Where clock time t falls on the s(t) graph's x axis (0..1), loops wrapped by
        anim's own time map."""
        t0, t1 = self.t_range
        if not t1 > t0:
            return 0.0
        rate = np.array([self.rate])
        tw, _ = wrap_time(
            np.array([t]), np.array([t0 * self.rate]), np.array([t1 * self.rate]), rate,
            np.array([loop_code(self.loop)]),
        )  # fmt: skip
        return float(np.clip((tw[0, 0] / self.rate - t0) / (t1 - t0), 0.0, 1.0))


@dataclass
class Dots:
    """Frame dots of the first objects (up to SPACING_BUDGET dots): one row per dot."""

    centers: F64 = field(default_factory=lambda: np.zeros((0, 3)))
    frame: F64 = field(default_factory=lambda: np.zeros(0))  # frame number in the pass
    obj: F64 = field(default_factory=lambda: np.zeros(0))  # object index
    s: F64 = field(default_factory=lambda: np.zeros(0))  # arc length of the dot
    speed: F64 = field(default_factory=lambda: np.zeros(0))  # speed / the object's fastest
    objects: int = 0  # dots belong to the first this many objects (still ones have none)
    gap: float = 0.0  # world distance between consecutive dots: the DOT_GAP_PERCENTILE

    def rows(self) -> F32:
        """(N, 7) instance rows: centre, frame, object, s, speed fraction."""
        cols = [self.centers, self.frame[:, None], self.obj[:, None], self.s[:, None],
                self.speed[:, None]]  # fmt: skip
        return np.hstack(cols).astype("f4") if len(self.frame) else np.zeros((0, 7), "f4")


def frame_dots(scene: Any, budget: int) -> Dots:
    """Each object's position at every frame, until `budget` dots are placed. A dot's s
    is the chord length along the dots scaled to the path length (what `poses.s` is
    compared with to pick the dots near the current time)."""
    parts: list[tuple[F64, F64, F64, F64, F64]] = []
    placed, gaps = 0, []
    objects = 0
    for i, track in enumerate(scene.objects):
        if placed >= budget:
            break
        if is_still(scene, i) or (is_parented(track) and not float(track.length) > 0.0):
            continue  # still, or only carried by its parent: its own s never changes
        p, s = _dot_positions(scene, i)
        step = np.linalg.norm(np.diff(p, axis=0), axis=1)
        speed = np.concatenate([step[:1], np.maximum(step[:-1], step[1:]), step[-1:]])[: len(p)]
        if len(step) == 0:
            speed = np.zeros(len(p))
        top = float(speed.max()) if len(speed) else 0.0
        frac = speed / top if top > 0 else np.zeros(len(p))
        n = len(p)
        parts.append((p, np.arange(n, dtype=np.float64), np.full(n, float(i)), s, frac))
        objects = i + 1
        if (step > 0).any():
            gaps.append(float(np.percentile(step[step > 0], DOT_GAP_PERCENTILE)))
        placed += n
    if not parts:
        return Dots()
    cols = [np.concatenate([part[k] for part in parts]) for k in range(5)]
    gap = float(np.median(gaps)) if gaps else 0.0
    return Dots(cols[0], cols[1], cols[2], cols[3], cols[4], objects, gap)


def _dot_positions(scene: Any, i: int) -> tuple[F64, F64]:
    """Object i's frame dots: positions (F, 3) and the arc length s (F,) the renderer
    compares with `poses.s` to find the dots near now. A parented object's dots lie on its
    world path but carry its own (local) s at each frame, so exactly the frames near now
    light up, as in the (local) s(t) inset; others' s is the chord along the dots scaled
    to the path length."""
    track = scene.objects[i]
    if is_parented(track):
        times = np.asarray(track.frame_times(scene.fps), dtype=np.float64)
        poses = scene.evaluate_many(times, wrap=False)
        return (np.asarray(poses.positions[:, i], np.float64),
                np.asarray(poses.s[:, i], np.float64))
    p = np.asarray(track.spacing(scene.fps), dtype=np.float64).reshape(-1, 3)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    length = float(track.length)
    return p, chord * (length / chord[-1]) if chord[-1] > 0 else chord


@dataclass
class KeyLabels:
    """Key labels of the first object ("P3  35 s"), keys at one point sharing one."""

    texts: list[str] = field(default_factory=list)
    anchors: F64 = field(default_factory=lambda: np.zeros((0, 3)))  # the keys' points
    path: F64 = field(default_factory=lambda: np.zeros((0, 3)))  # curve points to avoid


def key_labels(scene: Any, path_points: F64) -> KeyLabels:
    objs = list(scene.objects)
    if not objs or is_crowd(len(objs)):
        return KeyLabels()
    track = objs[0]
    if is_still(scene, 0):
        return KeyLabels()
    keys = key_points(scene, 0)[:LABEL_KEYS]
    times = np.asarray(track.path_key_times, dtype=np.float64)[: len(keys)]
    diag = float(np.linalg.norm(np.ptp(keys, axis=0))) if len(keys) else 0.0
    # which keys sit at one point: one distance table (the editor rebuilds this per move)
    close = np.linalg.norm(keys[:, None, :] - keys[None, :, :], axis=2) <= 1e-9 * diag
    groups: list[list[int]] = []
    for k in range(len(times)):
        same = next((g for g in groups if close[g[0], k]), None)
        if same is not None:
            same.append(k)
        else:
            groups.append([k])
    texts = [", ".join(f"P{k + 1}  {label_seconds(times[k])} s" for k in g) for g in groups]
    anchors = np.array([keys[g[0]] for g in groups]).reshape(-1, 3)
    return KeyLabels(texts, anchors, path_points)


@dataclass
class SceneGeometry:
    """The static arrays of one scene (see the module docstring)."""

    bounds: tuple[F64, F64]
    light: tuple[float, float, float]
    grid: LineData
    axes: LineData
    curves: LineData
    edges: LineData
    keys: F32  # key markers (sprite rows)
    controls: F32  # control points and handles that are not keys
    dots: Dots
    graphs: LineData
    graph_count: int
    infos: list[ObjectInfo]
    labels: KeyLabels
    sizes: tuple[F64, F64]  # (smallest, largest) dart lengths
    mark_scale: float
    graph_keys: F32 = field(default_factory=lambda: np.zeros((0, geo.SPRITE_STRIDE), np.float32))
    """The first object's keys on its s(t) graph (unit square): where a key is retimed."""
    content: F64 = field(default_factory=lambda: np.zeros((0, 3)))  # drawn paths and keys:
    # what the automatic camera frames (`viewer.framing`)

    @property
    def has_controls(self) -> bool:
        return len(self.controls) > 0


def _light(up: F64) -> tuple[float, float, float]:
    """A key light from above (the world axis nearest `up`), a little to the side."""
    light = np.full(3, 0.4)
    ax = geo.up_axis(up)
    light[ax] = 0.85 * float(np.sign(up[ax]) or 1.0)
    light /= np.linalg.norm(light)
    return float(light[0]), float(light[1]), float(light[2])


def label_seconds(t: float) -> str:
    """A key time for its label: at most milliseconds, no trailing zeros ("3.708", "10")."""
    text = f"{t:.3f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _markers(track: Any, crowd: bool) -> tuple[F32, F32]:
    """(key markers, control markers) of one track's control polygon; in a crowd the
    markers are smaller and the key discs take the object's own colour."""
    poly = track.curve.control_polygon()
    pts = np.asarray(poly.points, dtype=np.float64)
    is_key = np.asarray(poly.is_key, dtype=bool)
    w = np.asarray(poly.weights, dtype=np.float64)
    scale = np.clip(np.sqrt(np.where(w > 0, w, 1.0)), 0.5, 3.0)
    key_r, ctl_r = (KEY_RADIUS * CROWD_KEY_SCALE, CONTROL_RADIUS * CROWD_MARKER_SCALE) \
        if crowd else (KEY_RADIUS, CONTROL_RADIUS)  # fmt: skip
    radius = np.where(is_key, key_r, ctl_r) * scale + geo.OUTLINE
    key_color = (*(float(c) for c in track.color[:3]), 1.0) if crowd else KEY_MARKER
    keys = geo.sprite_instances(
        pts[is_key], radius[is_key], key_color, geo.SHAPE_DISC + geo.OUTLINED
    )
    ctl = ~is_key
    controls = geo.sprite_instances(
        pts[ctl], radius[ctl], CONTROL_MARKER, geo.SHAPE_DIAMOND + geo.OUTLINED
    )
    return keys, controls


def _edges(track: Any) -> LineData:
    poly = track.curve.control_polygon()
    pts = np.asarray(poly.points, dtype=np.float64)
    e = np.asarray(poly.edges, dtype=np.intp).reshape(-1, 2)
    if not len(e):
        return geo.segment_vertices(np.zeros((0, 3)), np.zeros((0, 3)), 1.0, POLYGON_EDGE)
    return geo.segment_vertices(pts[e[:, 0]], pts[e[:, 1]], POLYGON_WIDTH, POLYGON_EDGE)


def graph_key_marks(track: Any, gt: F64, gs: F64) -> F32:
    """Sprite rows of the track's keys on its s(t) graph (unit square), each at its key
    time on the drawn polyline (normalised as hud.graph_points normalises the graph)."""
    times = np.asarray(track.path_key_times, dtype=np.float64).reshape(-1) / float(track.rate)
    times = np.clip(times, float(np.min(gt)), float(np.max(gt)))
    s_keys = np.interp(times, gt, gs)
    pts = hud.graph_points(np.r_[gt, times], np.r_[gs, s_keys])[len(gt):]
    return geo.sprite_instances(pts, GRAPH_KEY_RADIUS, GRAPH_KEY, geo.SHAPE_DISC + geo.OUTLINED)


def _info(
    track: Any, color: tuple[float, ...], with_graph: bool, keys: list[F32] | None = None
) -> tuple[ObjectInfo, Any]:
    """The object's HUD info and, if asked, its s(t) graph polyline (unit square); its
    keys on the graph go to `keys` when given."""
    t_range = (0.0, 0.0)
    graph = None
    if with_graph and float(track.length) > 0.0:  # a flat s = 0 tells nothing
        gt, gsv = track.distance_graph()
        t_range = (float(np.min(gt)), float(np.max(gt)))
        g = geo.thin_polyline(hud.graph_points(gt, gsv), 1e-3, 0.1)
        graph = geo.polyline_vertices(g, 2.0, color)
        if keys is not None:
            keys.append(graph_key_marks(track, gt, gsv))
    rate, loop = float(getattr(track, "rate", 1.0)), str(getattr(track, "loop", "once"))
    info = ObjectInfo(float(track.length), t_range, (color[0], color[1], color[2]), rate, loop,
                      graphed=graph is not None)
    return info, graph


def build_geometry(scene: Any, spacing_budget: int = SPACING_BUDGET) -> SceneGeometry:
    """All static arrays of `scene` (once per scene change)."""
    lo, hi = key_bounds(scene)
    diag = float(np.linalg.norm(hi - lo)) or 1.0
    up = np.asarray(scene.camera.up, dtype=np.float64)
    gs, ge, major, step, height = geo.grid_segments(lo, hi, up)
    gcol = np.where(major[:, None], GRID_MAJOR, GRID_MINOR)
    a_s, a_e, a_c = geo.axes_segments(step, height, up)
    objs = list(scene.objects)
    crowd = CROWD_MARKER_SCALE if is_crowd(len(objs)) else 1.0
    curves: list[LineData] = []
    edges: list[LineData] = []
    graphs: list[LineData] = []
    keys: list[F32] = []
    controls: list[F32] = []
    infos: list[ObjectInfo] = []
    graph_keys: list[F32] = []
    first_path = np.zeros((0, 3))
    content: list[F64] = []
    for i, track in enumerate(objs):
        color = tuple(float(c) for c in track.color)[:3]
        still = is_still(scene, i)
        drawn = (np.zeros((0, 3)) if still else
                 world_path(scene, i, diag) if is_parented(track) else curve_samples(track, diag))
        if i == 0 and len(drawn):
            idx = np.linspace(0, len(drawn) - 1, min(len(drawn), LABEL_PATH_SAMPLES))
            first_path = drawn[np.rint(idx).astype(int)]
        if len(drawn):
            curves.append(geo.polyline_vertices(drawn, CURVE_WIDTH, curve_color(color)))
        if still or is_parented(track) or track.is_constant:
            # world keys only: a local control polygon means nothing here (still: none)
            radius = KEY_RADIUS * crowd + geo.OUTLINE
            pts = np.zeros((0, 3)) if still else key_points(scene, i)
            content += [drawn, pts]
            keys.append(geo.sprite_instances(pts, radius, KEY_MARKER,
                                             geo.SHAPE_DISC + geo.OUTLINED))
        else:
            content += [drawn, np.asarray(track.curve.keys, dtype=np.float64)[:, :3]]
            edges.append(_edges(track))
            k, c = _markers(track, is_crowd(len(objs)))
            keys.append(k)
            controls.append(c)
        marks = graph_keys if i == 0 and not is_parented(track) else None
        info, graph = _info(track, color, not still and len(graphs) < GRAPH_OBJECTS, marks)
        info.local = is_parented(track)
        if graph is not None:
            graphs.append(graph)
        infos.append(info)
    return SceneGeometry(
        bounds=(lo, hi),
        light=_light(up),
        grid=geo.segment_vertices(gs, ge, GRID_WIDTH, gcol),
        axes=geo.segment_vertices(a_s, a_e, AXIS_WIDTH, a_c),
        curves=geo.merge_lines(curves),
        edges=geo.merge_lines(edges),
        keys=stack_sprites(keys),
        controls=stack_sprites(controls),
        dots=frame_dots(scene, spacing_budget),
        graphs=geo.merge_lines(graphs),
        graph_count=len(graphs),
        infos=infos,
        labels=key_labels(scene, first_path),
        sizes=object_sizes(scene),
        mark_scale=crowd,
        graph_keys=stack_sprites(graph_keys),
        content=np.vstack([*content, scene.mesh_corners()]),
    )


def tick_rows(
    scene: Any, infos: Sequence[ObjectInfo], ds: float, mark_scale: float
) -> dict[str, F32]:
    """Tick marks of every object for both modes: at equal arc length Δs and, as many,
    at equal steps of u (sprite rows per mode)."""
    per_mode: dict[str, list[F32]] = {m: [] for m in TICK_MODES}
    half = (TICK_HALF[0] * mark_scale, TICK_HALF[1])  # shorter marks in a crowd
    for track, info in zip(scene.objects, infos, strict=True):
        if not info.length > 0.0 or is_parented(track):  # ticks lie on local curves only
            continue
        pos, tan = track.ticks("arclength", ds=ds)
        per_mode["arclength"].append(
            geo.sprite_instances(pos, half, TICK_COLORS["arclength"], geo.SHAPE_RECT, dirs=tan)
        )
        ppos, ptan = track.ticks("parameter", count=len(pos))
        per_mode["parameter"].append(
            geo.sprite_instances(ppos, half, TICK_COLORS["parameter"], geo.SHAPE_RECT, dirs=ptan)
        )
    return {m: stack_sprites(v) for m, v in per_mode.items()}


def default_tick_ds(infos: Sequence[ObjectInfo]) -> float:
    """A round Δs giving about TARGET_TICKS ticks on the longest curve."""
    longest = max((i.length for i in infos), default=0.0)
    return geo.nice_step(longest, TARGET_TICKS)


def stack_sprites(parts: Sequence[F32]) -> F32:
    parts = [p for p in parts if len(p)]
    if not parts:
        return np.zeros((0, geo.SPRITE_STRIDE), "f4")
    return np.vstack(parts).astype("f4")
