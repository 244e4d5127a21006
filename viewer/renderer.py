"""Draw one frame of a scene into any moderngl framebuffer (window screen or offscreen fbo).

The renderer does no spline math: curve samples, control polygons, tick positions, frame
spacing and the s(t) graph come from `anim` (ObjectTrack methods). Everything that
depends only on the scene is uploaded once per `set_scene` (tick marks for both tick
modes are precomputed); per frame it evaluates the poses, writes uniforms and, when the
text changed, the HUD texture.

A frame is three passes into the caller's target, the same for the window and offscreen
capture: lines and marks (grid, axes, polygon, spacing dots, curve, ticks, markers)
single-sampled back to front, each with its own anti-aliasing; the objects (lit meshes,
which need a depth buffer and gain from MSAA) in a layer of their own, cleared, drawn and
resolved only inside the box they cover, then laid over the lines; the 2-D overlays (HUD,
help, s(t) inset) on top.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import moderngl
import numpy as np
from numpy.typing import NDArray

from anim.timing import loop_code, wrap_time
from viewer import geometry as geo
from viewer import hud
from viewer import mesh as dart
from viewer.camera import OrbitCamera, gl_bytes
from viewer.options import TICK_MODES, ViewOptions
from viewer.shaderlib import get_program

# Colours (RGB or RGBA, 0..1)
GRID_MINOR = (0.24, 0.26, 0.30, 1.0)
GRID_MAJOR = (0.34, 0.37, 0.42, 1.0)
POLYGON_EDGE = (0.62, 0.64, 0.70, 0.85)
KEY_MARKER = (1.0, 0.84, 0.25, 1.0)
CONTROL_MARKER = (0.45, 0.80, 1.0, 1.0)
TICK_COLORS = {"arclength": (0.96, 0.96, 0.96, 1.0), "parameter": (1.0, 0.35, 0.85, 1.0)}
SPACING_DOT = (0.55, 0.95, 0.85, 1.0)
GRAPH_AXES = (0.6, 0.62, 0.68, 1.0)
GRAPH_PANEL = (0.04, 0.05, 0.07, 0.72)
CURSOR = (1.0, 0.9, 0.3, 1.0)

# Sizes in pixels
CURVE_WIDTH = 3.0
CURVE_TOLERANCE = 5e-5  # chord error / scene diagonal: < 1/4 px at 1280x720, zoomed in 2x
MITER_LIMIT = 1.5  # as in shaders/line.vert
POLYGON_WIDTH = 1.5
GRID_WIDTH = 1.0
AXIS_WIDTH = 2.5
TRIAD_WIDTH = 2.0
KEY_RADIUS = 5.5
CROWD_MARKER_SCALE = 0.55  # marker radii in scenes of more than HUD_OBJECTS objects
CONTROL_RADIUS = 4.5
TICK_HALF = (7.0, 1.1)  # half length across the curve, half thickness along it
SPACING_RADIUS = 2.6  # drawn under the 3 px curve: 1 px shows each side
SPACING_BUDGET = 6_000  # frame dots are drawn for objects until this many are placed
HUD_OBJECTS = 4  # objects with a line of their own in the HUD
GRAPH_OBJECTS = 8  # s(t) curves in the inset graph (the first objects)
TARGET_TICKS = 30  # default Δs gives about this many ticks on the longest curve
OBJECT_DEPTH_BIAS = 2e-3  # the dart sits on its curve; keep it in front of the line
# Dart length (world units) from the scene, the smallest of: a fraction of the scene's
# key-box diagonal, of the object's own key-box diagonal, and of the distance to the
# nearest other object (crowds), so darts never hide the paths they fly along.
OBJECT_SCALE = 0.09
OBJECT_PATH_SCALE = 0.3
OBJECT_SPACING_SCALE = 0.4
OBJECT_MIN_SIZE = 1e-3  # but never below this fraction of the scene diagonal
# With few objects (<= HUD_OBJECTS) a dart far from the eye grows, up to OBJECT_MAX_GROW
# times (and never past its spacing limit), to stay OBJECT_MIN_PX x frame height long.
OBJECT_MIN_PX = 0.06
OBJECT_MAX_GROW = 2.5
LAYER_PAD = 3.0  # pixels around the darts' projected box: edge feather and MSAA samples
HUD_SIZE = (760, 400)
LABEL_SIZE = (240, 28)  # one key label's texture ("P3  35 s", or "P1  0 s, P9  8 s")
LABEL_OFFSET = 6  # pixels right of the key's marker centre
LABEL_KEYS = 64  # keys labelled at most (the first object's, in scenes of few objects)
HELP_SIZE = (820, 640)
CAPTION_SIZE = (300, 32)


def curve_color(color: Sequence[float]) -> tuple[float, float, float, float]:
    """The spline's colour: the object's colour lightened, so the two stay distinguishable."""
    c = np.asarray(color, dtype=np.float64)[:3]
    r, g, b = 0.55 * c + 0.45
    return float(r), float(g), float(b), 1.0


def key_bounds(scene: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Box around every object's keys: grid, axes and object size depend on it, and not on
    the spline family, so switching families changes only the curve-dependent pixels."""
    pts = [np.asarray(o.curve.keys, dtype=np.float64)[:, :3] for o in scene.objects]
    if not pts:
        lo, hi = scene.bounds()
        return np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    allp = np.vstack(pts)
    return allp.min(axis=0), allp.max(axis=0)


def object_sizes(scene: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(size, largest size) per object: the dart's length in world units and how far the
    on-screen floor (`OBJECT_MIN_PX`) may grow it. Depends only on the keys (not the
    family), like the grid; see OBJECT_SCALE and friends for the rule."""
    objs = list(scene.objects)
    if not objs:
        return np.zeros(0), np.zeros(0)
    lo, hi = key_bounds(scene)
    diag = float(np.linalg.norm(hi - lo)) or 1.0
    keys = [np.asarray(o.curve.keys, dtype=np.float64)[:, :3] for o in objs]
    own_lo = np.array([k.min(axis=0) for k in keys])
    own_hi = np.array([k.max(axis=0) for k in keys])
    own = np.linalg.norm(own_hi - own_lo, axis=1)
    size = np.full(len(objs), OBJECT_SCALE * diag)
    size = np.where(own > 0.0, np.minimum(size, OBJECT_PATH_SCALE * own), size)
    spacing = np.full(len(objs), np.inf)
    if len(objs) > 1:
        centre = (own_lo + own_hi) / 2.0
        d = np.linalg.norm(centre[:, None, :] - centre[None, :, :], axis=2)
        np.fill_diagonal(d, np.inf)
        nearest = d.min(axis=1)
        spacing = np.where(nearest > 0.0, OBJECT_SPACING_SCALE * nearest, np.inf)
        size = np.minimum(size, spacing)
    size = np.maximum(size, OBJECT_MIN_SIZE * diag)
    grow = OBJECT_MAX_GROW if len(objs) <= HUD_OBJECTS else 1.0
    return size, np.maximum(np.minimum(grow * size, spacing), size)


def screen_sizes(
    sizes: NDArray[np.float64],
    largest: NDArray[np.float64],
    positions: NDArray[np.float64],
    vp: NDArray[np.float64],
    focal: float,
) -> NDArray[np.float64]:
    """Dart lengths this frame: `sizes`, grown towards `largest` where the dart would be
    shorter on screen than OBJECT_MIN_PX of the frame height. `focal` is the projection's
    [1, 1] entry (pixels per unit at depth 1 = focal * height / 2)."""
    w = np.column_stack([positions, np.ones(len(positions))]) @ vp[3]
    need = 2.0 * OBJECT_MIN_PX * np.where(w > 0.0, w, 0.0) / max(focal, 1e-12)
    return np.clip(need, sizes, largest)


def triad_count(object_count: int) -> int:
    """Objects that get an axis triad: all of a few, only the first (the one the HUD
    describes) in a crowd, where a hundred triads are clutter."""
    return object_count if object_count <= HUD_OBJECTS else min(object_count, 1)


def curve_samples(
    track: Any,
    scale: float,
    tol: float = CURVE_TOLERANCE,
    per_segment: int = 256,
) -> NDArray[np.float64]:
    """The polyline drawn for a track's spline: `per_segment` samples per segment from
    `track.polyline`, thinned so chords stay within `tol * scale` of the curve (scale =
    the scene's size) and no chord is longer than scale / 16."""
    dense = np.asarray(track.polyline(per_segment), dtype=np.float64)
    return geo.thin_polyline(dense, tol * scale, scale / 16.0)


def clamp_samples(ctx: moderngl.Context, samples: int) -> int:
    """MSAA samples the context can do: 0 (off) or 2..max_samples."""
    s = min(int(samples), int(ctx.max_samples))
    return s if s >= 2 else 0


@dataclass
class _Batch:
    """One static batch uploaded per scene: its vertex buffer, vertex array and size."""

    vbo: moderngl.Buffer
    vao: moderngl.VertexArray
    count: int

    def release(self) -> None:
        self.vao.release()
        self.vbo.release()


@dataclass
class _Lines(_Batch):
    """One batch of thick lines: vertex + index buffer and its vertex array."""

    ibo: moderngl.Buffer

    @classmethod
    def build(
        cls,
        ctx: moderngl.Context,
        prog: moderngl.Program,
        data: tuple[NDArray[np.float32], NDArray[np.uint32]],
    ) -> _Lines | None:
        verts, idx = data
        if len(idx) == 0:
            return None
        vbo = ctx.buffer(np.ascontiguousarray(verts, "f4").tobytes())
        ibo = ctx.buffer(np.ascontiguousarray(idx, "u4").tobytes())
        vao = ctx.vertex_array(
            prog, [(vbo, geo.LINE_FORMAT, *geo.LINE_ATTRS)], index_buffer=ibo, index_element_size=4
        )
        return cls(vbo, vao, len(idx), ibo)

    def draw(self) -> None:
        self.vao.render(moderngl.TRIANGLES, vertices=self.count)

    def release(self) -> None:
        super().release()
        self.ibo.release()


@dataclass
class _Sprites(_Batch):
    """One batch of instanced markers or tick marks."""

    @classmethod
    def build(
        cls,
        ctx: moderngl.Context,
        prog: moderngl.Program,
        quad: moderngl.Buffer,
        inst: NDArray[np.float32],
    ) -> _Sprites | None:
        if len(inst) == 0:
            return None
        vbo = ctx.buffer(np.ascontiguousarray(inst, "f4").tobytes())
        vao = ctx.vertex_array(
            prog, [(quad, "2f", "in_corner"), (vbo, geo.SPRITE_FORMAT, *geo.SPRITE_ATTRS)]
        )
        return cls(vbo, vao, len(inst))

    def draw(self) -> None:
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=self.count)


@dataclass
class _ObjectInfo:
    """What the HUD and graph need per object, computed once per scene."""

    length: float
    t_range: tuple[float, float]  # clock times of one pass (the s(t) graph's x range)
    color: tuple[float, float, float]
    rate: float = 1.0
    loop: str = "once"

    def graph_x(self, t: float) -> float:
        """Where clock time t falls on the s(t) graph's x axis (0..1), loops wrapped by
        anim's own time map."""
        t0, t1 = self.t_range
        if not t1 > t0:
            return 0.0
        code = loop_code(self.loop)
        rate = np.array([self.rate])
        tw, _ = wrap_time(
            np.array([t]),
            np.array([t0 * self.rate]),
            np.array([t1 * self.rate]),
            rate,
            np.array([code]),
        )
        return float(np.clip((tw[0, 0] / self.rate - t0) / (t1 - t0), 0.0, 1.0))


def _release_all(items: Sequence[_Batch | None]) -> None:
    for item in items:
        if item is not None:
            item.release()


def _u(prog: moderngl.Program, name: str) -> moderngl.Uniform:
    """A uniform of a program, typed (the shaders in `shaders/` declare every name used)."""
    return cast(moderngl.Uniform, prog[name])


class Renderer:
    """Draws frames of one scene; `render` may be called with any framebuffer of `size`."""

    def __init__(
        self, ctx: moderngl.Context, scene: Any, size: tuple[int, int], samples: int = 4
    ) -> None:
        self.ctx = ctx
        self.samples = clamp_samples(ctx, samples)
        self.size = (0, 0)
        self._line = get_program(ctx, "line.vert", "line.frag")
        self._sprite = get_program(ctx, "sprite.vert", "sprite.frag")
        self._mesh = get_program(ctx, "mesh.vert", "mesh.frag")
        self._hud = get_program(ctx, "hud.vert", "hud.frag")
        self._quad = ctx.buffer(geo.QUAD_CORNERS.tobytes())
        self._hud_quad = ctx.buffer(geo.HUD_CORNERS.tobytes())
        self._hud_vao = ctx.vertex_array(self._hud, [(self._hud_quad, "2f", "in_corner")])
        self._mesh_vbo = ctx.buffer(dart.dart_vertices().tobytes())
        self._mesh_vao: moderngl.VertexArray | None = None
        self._mesh_inst: moderngl.Buffer | None = None
        starts, ends, colors = dart.triad_segments()  # default length, as in _HULL
        self._triad = _Lines.build(
            ctx, self._line, geo.segment_vertices(starts, ends, TRIAD_WIDTH, colors)
        )
        # Inset graph pieces in unit-square coordinates (placed by a matrix per frame).
        frame_a = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
        frame_b = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        self._graph_axes = _Lines.build(
            ctx, self._line, geo.segment_vertices(frame_a, frame_b, 1.0, GRAPH_AXES)
        )
        self._cursor = _Lines.build(
            ctx, self._line, geo.segment_vertices([[0, 0, 0]], [[0, 1, 0]], 1.5, CURSOR)
        )
        self._cursor_dot = _Sprites.build(
            ctx, self._sprite, self._quad, geo.sprite_instances([[0, 0, 0]], 4.0, CURSOR)
        )
        self._graph_panel_vbo = ctx.buffer(reserve=geo.SPRITE_STRIDE * 4)
        self._graph_panel = ctx.vertex_array(
            self._sprite,
            [
                (self._quad, "2f", "in_corner"),
                (self._graph_panel_vbo, geo.SPRITE_FORMAT, *geo.SPRITE_ATTRS),
            ],
        )
        self._hud_text = hud.TextLayer(ctx, HUD_SIZE)
        self._help_text = hud.TextLayer(
            ctx, HELP_SIZE, font_size=16, panel_color=hud.HELP_PANEL_COLOR
        )
        # transparent: the title's text sits on the graph panel, which includes a band for it
        self._caption = hud.TextLayer(ctx, CAPTION_SIZE, font_size=13, panel_color=(0, 0, 0, 0))
        self._color_rb: moderngl.Renderbuffer | None = None
        self._resolved_fbo: moderngl.Framebuffer | None = None
        self._resolved_tex: moderngl.Texture | None = None
        self._layer_tex: moderngl.Texture | None = None
        self._resolve = get_program(ctx, "resolve.vert", "resolve.frag")
        self._resolve_vao = ctx.vertex_array(self._resolve, [])
        self.layer_box: tuple[int, int, int, int] | None = None  # last frame's, for tests
        self._depth_rb: moderngl.Renderbuffer | None = None
        self._fbo: moderngl.Framebuffer | None = None
        self._static: list[_Batch | None] = []
        self._ticks: dict[str, _Sprites | None] = {}
        self._tick_ds: float | None = None
        self._tick_key: float | str | None = "unset"
        self._released = False
        self.resize(size)
        self.set_scene(scene)

    # ----------------------------------------------------------------- scene (static)
    def set_scene(self, scene: Any) -> None:
        """Rebuild and upload everything that depends only on the scene."""
        ctx, line, sprite = self.ctx, self._line, self._sprite
        _release_all(self._static)
        _release_all(list(self._ticks.values()))
        self._ticks, self._tick_key = {}, "unset"
        self.scene = scene
        lo, hi = key_bounds(scene)
        self._bounds = (lo, hi)
        diag = float(np.linalg.norm(hi - lo)) or 1.0
        self._object_sizes, self._object_largest = object_sizes(scene)
        up = np.asarray(scene.camera.up, dtype=np.float64)
        light = np.full(3, 0.4)
        light[geo.up_axis(up)] = 0.85 * float(np.sign(up[geo.up_axis(up)]) or 1.0)
        light /= np.linalg.norm(light)
        self._light = (float(light[0]), float(light[1]), float(light[2]))  # from above

        gs, ge, major, step, height = geo.grid_segments(lo, hi, up)
        gcol = np.where(major[:, None], GRID_MAJOR, GRID_MINOR)
        self._grid = _Lines.build(ctx, line, geo.segment_vertices(gs, ge, GRID_WIDTH, gcol))
        a_s, a_e, a_c = geo.axes_segments(step, height, up)
        self._axes = _Lines.build(ctx, line, geo.segment_vertices(a_s, a_e, AXIS_WIDTH, a_c))

        LineData = tuple[NDArray[np.float32], NDArray[np.uint32]]
        curves: list[LineData] = []
        edges: list[LineData] = []
        graphs: list[LineData] = []
        markers: list[NDArray[np.float32]] = []
        spacing: list[NDArray[np.float32]] = []
        self._info: list[_ObjectInfo] = []
        dots, self.spacing_objects = 0, 0
        self._has_controls = False  # any marker that is not a key (handles, B-spline points)
        # a crowd's markers are smaller, or a hundred paths' keys hide the paths
        crowd = 1.0 if len(scene.objects) <= HUD_OBJECTS else CROWD_MARKER_SCALE
        self._mark_scale = crowd
        for track in scene.objects:
            color = tuple(float(c) for c in track.color)[:3]
            drawn = curve_samples(track, diag)
            curves.append(geo.polyline_vertices(drawn, CURVE_WIDTH, curve_color(color)))
            poly = track.curve.control_polygon()
            pts = np.asarray(poly.points, dtype=np.float64)
            e = np.asarray(poly.edges, dtype=np.intp).reshape(-1, 2)
            if len(e):
                edges.append(
                    geo.segment_vertices(pts[e[:, 0]], pts[e[:, 1]], POLYGON_WIDTH, POLYGON_EDGE)
                )
            is_key = np.asarray(poly.is_key, dtype=bool)
            self._has_controls = self._has_controls or not bool(is_key.all())
            w = np.asarray(poly.weights, dtype=np.float64)
            scale = np.clip(np.sqrt(np.where(w > 0, w, 1.0)), 0.5, 3.0)
            radius = np.where(is_key, KEY_RADIUS, CONTROL_RADIUS) * scale * crowd
            shape = np.where(is_key, geo.SHAPE_DISC, geo.SHAPE_DIAMOND)
            mcol = np.where(is_key[:, None], KEY_MARKER, CONTROL_MARKER)
            markers.append(
                geo.sprite_instances(pts, radius + geo.OUTLINE, mcol, shape + geo.OUTLINED)
            )
            if dots < SPACING_BUDGET:
                frames = track.spacing(scene.fps)
                dots += len(frames)
                spacing.append(geo.sprite_instances(frames, SPACING_RADIUS, SPACING_DOT))
                self.spacing_objects += 1
            t_range = (0.0, 0.0)
            if len(graphs) < GRAPH_OBJECTS:
                gt, gsv = track.distance_graph()
                t_range = (float(np.min(gt)), float(np.max(gt)))
                g = geo.thin_polyline(hud.graph_points(gt, gsv), 1e-3, 0.1)  # unit square
                graphs.append(geo.polyline_vertices(g, 2.0, color))
            self._info.append(
                _ObjectInfo(
                    float(track.length),
                    t_range,
                    (color[0], color[1], color[2]),
                    float(getattr(track, "rate", 1.0)),
                    str(getattr(track, "loop", "once")),
                )
            )
        self._curve = _Lines.build(ctx, line, geo.merge_lines(curves))
        self._edges = _Lines.build(ctx, line, geo.merge_lines(edges))
        self._markers = _Sprites.build(ctx, sprite, self._quad, _stack(markers))
        self._spacing = _Sprites.build(ctx, sprite, self._quad, _stack(spacing))
        self._graph = _Lines.build(ctx, line, geo.merge_lines(graphs))
        self._static = [
            self._grid,
            self._axes,
            self._curve,
            self._edges,
            self._markers,
            self._spacing,
            self._graph,
        ]
        self._graph_count = len(graphs)
        self._build_labels(scene)
        self._build_instances(len(self._info))

        self._set_caption()

    def _build_instances(self, count: int) -> None:
        """The objects' per-instance buffer (model matrix, colour) and its vertex array,
        sized once per scene; each frame only writes into it."""
        for obj in (self._mesh_vao, self._mesh_inst):
            if obj is not None:
                obj.release()
        self._mesh_vao = self._mesh_inst = None
        if count == 0:
            return
        self._mesh_inst = self.ctx.buffer(reserve=count * _INSTANCE_FLOATS * 4)
        self._mesh_vao = self.ctx.vertex_array(
            self._mesh,
            [
                (self._mesh_vbo, dart.MESH_FORMAT, *dart.MESH_ATTRS),
                (self._mesh_inst, "16f 3f/i", "in_model", "in_color"),
            ],
        )
        self._inst_colors = np.array([i.color for i in self._info], dtype=np.float64)

    def _build_labels(self, scene: Any) -> None:
        """One small text layer per key of the first object ("P3  35 s": which key, and
        the time it is reached), in scenes of a few objects; rebuilt once per scene."""
        for layer in getattr(self, "_labels", []):
            layer.release()
        self._labels: list[hud.TextLayer] = []
        self._label_points = np.zeros((0, 3))
        objs = list(scene.objects)
        if not objs or len(objs) > HUD_OBJECTS:
            return
        track = objs[0]
        keys = np.asarray(track.curve.keys, dtype=np.float64)[:LABEL_KEYS, :3]
        times = np.asarray(track.key_times, dtype=np.float64)[: len(keys)]
        color = _rgba8(KEY_MARKER)
        # keys at one point (a closed path's first and last) share one label
        diag = float(np.linalg.norm(np.ptp(keys, axis=0))) if len(keys) else 0.0
        groups: list[list[int]] = []
        for k in range(len(times)):
            same = [g for g in groups if np.linalg.norm(keys[g[0]] - keys[k]) <= 1e-9 * diag]
            if same:
                same[0].append(k)
            else:
                groups.append([k])
        for g in groups:
            text = ", ".join(f"P{k + 1}  {times[k]:g} s" for k in g)
            layer = hud.TextLayer(self.ctx, LABEL_SIZE, font_size=12)
            layer.set_lines([hud.TextLine(text, color)])
            self._labels.append(layer)
        self._label_points = np.array([keys[g[0]] for g in groups]).reshape(-1, 3)

    def _draw_labels(self, vp: NDArray[np.float64]) -> None:
        """Each key's label just above and right of its marker (skipped behind the eye)."""
        if not self._labels:
            return
        w, h = self.size
        p = self._label_points
        clip = np.column_stack([p, np.ones(len(p))]) @ vp.T
        for layer, c in zip(self._labels, clip, strict=True):
            if not c[3] > 1e-6:
                continue
            x = (c[0] / c[3] + 1.0) * 0.5 * w
            y = (1.0 - c[1] / c[3]) * 0.5 * h  # from the top
            lw, lh = layer.content_size
            if -lw < x < w and 0 < y < h + lh:
                xi, yi = math.floor(float(x) + 0.5), math.floor(float(y) + 0.5)
                self._blit(layer, xi + LABEL_OFFSET, yi - lh - 2)

    def _title_choices(self) -> list[str]:
        """The s(t) panel's title, most informative first (the widest that fits is shown)."""
        if not self._info:
            return ["s(t)"]
        if self._graph_count > 1:
            n, total = self._graph_count, len(self._info)
            count = f"{n} of {total} objects" if n < total else f"{n} objects"
            return [f"s(t) / L   {count}", "s(t) / L", "s(t)"]
        first = self._info[0]
        span = first.t_range[1] - first.t_range[0]
        pass_ = "   one pass" if first.loop != "once" else ""
        return [
            f"s(t)   L = {first.length:.4g}   T = {span:.4g} s{pass_}",
            f"s(t)   L = {first.length:.4g}   T = {span:.4g} s",
            f"s(t)   L = {first.length:.4g}",
            "s(t)",
        ]

    def _set_caption(self) -> None:
        """Title of the s(t) panel for this scene and frame width (once per change)."""
        if not hasattr(self, "_info"):
            return  # resize before the first set_scene
        width = hud.graph_rect(self.size)[2]
        text = hud.fit_title(self._title_choices(), width, self._caption.font_size)
        self._caption.set_lines([hud.TextLine(text, hud.DIM_COLOR)])

    def _ensure_ticks(self, tick_ds: float | None) -> None:
        """Tick marks for both modes for this Δs (rebuilt only when Δs changes)."""
        if tick_ds == self._tick_key and self._ticks:
            return
        _release_all(list(self._ticks.values()))
        longest = max((i.length for i in self._info), default=0.0)
        ds = float(tick_ds) if tick_ds is not None else geo.nice_step(longest, TARGET_TICKS)
        per_mode: dict[str, list[NDArray[np.float32]]] = {m: [] for m in TICK_MODES}
        half = (TICK_HALF[0] * self._mark_scale, TICK_HALF[1])  # shorter marks in a crowd
        for track, info in zip(self.scene.objects, self._info, strict=True):
            if not info.length > 0.0:
                continue
            pos, tan = track.ticks("arclength", ds=ds)
            per_mode["arclength"].append(
                geo.sprite_instances(pos, half, TICK_COLORS["arclength"], geo.SHAPE_RECT, dirs=tan)
            )
            ppos, ptan = track.ticks("parameter", count=len(pos))
            per_mode["parameter"].append(
                geo.sprite_instances(
                    ppos, half, TICK_COLORS["parameter"], geo.SHAPE_RECT, dirs=ptan
                )
            )
        self._ticks = {
            m: _Sprites.build(self.ctx, self._sprite, self._quad, _stack(v))
            for m, v in per_mode.items()
        }
        self._tick_key = tick_ds
        self._tick_ds = ds

    @property
    def tick_ds(self) -> float | None:
        """The Δs between arc-length tick marks last drawn (None before the first frame)."""
        return self._tick_ds

    # ----------------------------------------------------------------- framebuffer
    def resize(self, size: tuple[int, int]) -> None:
        """Re-create the MSAA framebuffer for a new size (only when the size changes)."""
        w, h = int(size[0]), int(size[1])
        if w < 1 or h < 1:
            raise ValueError(f"renderer size must be at least 1x1 pixels, got {size!r}")
        if (w, h) == self.size and self._fbo is not None:
            return
        self._release_fbo()
        self.size = (w, h)
        ctx = self.ctx
        self._depth_rb = ctx.depth_renderbuffer((w, h), samples=self.samples)
        if self.samples:
            # multisampled colour, resolved by a blit into a texture the composite reads
            self._color_rb = ctx.renderbuffer((w, h), 4, samples=self.samples)
            self._fbo = ctx.framebuffer(self._color_rb, self._depth_rb)
            self._resolved_tex = ctx.texture((w, h), 4)
            self._resolved_fbo = ctx.framebuffer([self._resolved_tex])
        else:
            self._layer_tex = ctx.texture((w, h), 4)
            self._fbo = ctx.framebuffer([self._layer_tex], self._depth_rb)
        px, py, pw, ph = hud.graph_panel_rect(self.size)
        # the sprite shader feathers rectangles by half a pixel: half extents to pixel edges
        panel = geo.sprite_instances(
            [[px + pw / 2, py + ph / 2, 0.0]], [[pw / 2, ph / 2]], GRAPH_PANEL, geo.SHAPE_RECT
        )
        self._graph_panel_vbo.write(panel.tobytes())
        self._set_caption()

    def _release_fbo(self) -> None:
        for obj in (
            self._fbo,
            self._color_rb,
            self._depth_rb,
            self._resolved_fbo,
            self._resolved_tex,
            self._layer_tex,
        ):
            if obj is not None:
                obj.release()
        self._fbo = self._resolved_fbo = None
        self._color_rb = self._depth_rb = None
        self._resolved_tex = self._layer_tex = None

    # ----------------------------------------------------------------- per frame
    def render(
        self, target: moderngl.Framebuffer, t: float, camera: OrbitCamera, options: ViewOptions
    ) -> None:
        """Draw the scene at time t with `camera` and `options`, resolved into `target`.

        The frame has the target's size (the renderer resizes itself if they differ)."""
        if self._released or self._fbo is None:
            raise RuntimeError("Renderer.render called after release()")
        if options.tick_mode not in TICK_MODES:
            raise ValueError(
                f"tick_mode must be one of {', '.join(TICK_MODES)}, got {options.tick_mode!r}"
            )
        if tuple(target.size) != self.size:
            # a window's framebuffer can change size between its resize event and this
            # frame: follow the target (new GPU objects only when the size changes)
            self.resize(target.size)
        ctx, fbo = self.ctx, self._fbo
        assert fbo is not None
        w, h = self.size
        poses = self.scene.evaluate(float(t))
        self._ensure_ticks(options.tick_ds)
        # Texture uploads first: on a tiled software rasteriser (llvmpipe) a write to a
        # texture that the frame already uses forces a flush of the multisampled tiles.
        if options.show_hud:
            self._hud_text.set_font_size(hud.font_size_for(h))
            self._hud_text.set_lines(self._hud_lines(float(t), poses, options))
        if options.show_help:
            self._help_text.set_lines(hud.help_text(options.help_lines))

        viewport = (float(w), float(h))
        _u(self._line, "u_viewport").value = viewport
        _u(self._sprite, "u_viewport").value = viewport
        _u(self._hud, "u_viewport").value = viewport
        vp = camera.view_projection(w / h)
        vp_bytes = gl_bytes(vp)
        _u(self._line, "u_mvp").write(vp_bytes)
        _u(self._sprite, "u_mvp").write(vp_bytes)
        ctx.disable(moderngl.CULL_FACE)
        # separate alpha factors keep the target's alpha opaque; moderngl's stub types only
        # the 2-tuple form
        ctx.blend_func = (  # type: ignore[assignment]
            moderngl.SRC_ALPHA,
            moderngl.ONE_MINUS_SRC_ALPHA,
            moderngl.ONE,
            moderngl.ONE_MINUS_SRC_ALPHA,
        )

        focal = float(camera.projection_matrix(w / h)[1, 1])
        positions = np.asarray(poses.positions, dtype=np.float64).reshape(-1, 3)
        sizes = screen_sizes(self._object_sizes, self._object_largest, positions, vp, focal)
        # 1. Everything made of lines and marks straight into the target, single-sampled,
        # back to front (painter's order, no depth buffer): each carries its own
        # anti-aliasing (coverage ramps in line.frag and sprite.frag), so multisampling
        # adds nothing to them but cost (on llvmpipe a 4x MSAA clear + resolve of a
        # 1280x720 frame alone is ~16 ms of CPU). Spacing dots peek out from under the
        # curve, tick marks and markers sit on top of it.
        target.scissor = None  # type: ignore[assignment]  # moderngl accepts None
        target.use()
        ctx.viewport = (0, 0, w, h)
        target.clear(*options.background, 1.0)
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.enable(moderngl.BLEND)
        self._draw_layers(
            [
                (options.show_grid, self._grid, 0.0),
                (options.show_axes, self._axes, 0.0),
                (options.show_polygon, self._edges, 0.0),
                (options.show_spacing, self._spacing, 0.0),
                (options.show_curve, self._curve, 0.0),
                (options.show_ticks, self._ticks.get(options.tick_mode), 0.0),
            ]
        )
        if options.show_polygon:  # key labels under the markers, so none hides a marker
            self._draw_labels(vp)
            self._draw_layers([(True, self._markers, 0.0)])
        # 2. The objects (meshes, which need depth and gain from MSAA) into their own
        # layer, transparent around them, and only inside the box they cover on screen.
        box = None
        if options.show_object:
            # each dart's rotation and size, R(quaternion) S(size), once for box and draw
            quats = np.asarray(poses.quaternions, dtype=np.float64).reshape(-1, 4)
            rot = dart.rotation_matrices(quats) * sizes[:, None, None]
            box = self._layer_box(vp, positions, rot)
        self.layer_box = box
        if box is not None:
            fbo.scissor = box
            fbo.use()
            ctx.viewport = (0, 0, w, h)
            fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
            ctx.enable(moderngl.DEPTH_TEST | moderngl.BLEND)
            ctx.depth_func = "<="
            self._draw_objects(vp, positions, rot, options.show_triad)
            ctx.disable(moderngl.DEPTH_TEST)
            # 3. Resolve the box (a blit obeys the scissor), then lay it over the lines:
            # premultiplied "over", so they are the same pixels inside and outside it.
            layer = self._layer_tex
            if self._resolved_fbo is not None:
                self._resolved_fbo.scissor = box
                self._resolved_fbo.use()
                ctx.copy_framebuffer(self._resolved_fbo, fbo)
                layer = self._resolved_tex
            target.scissor = box
            target.use()
            ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
            assert layer is not None
            layer.use(0)
            _u(self._resolve, "u_layer").value = 0
            self._resolve_vao.render(moderngl.TRIANGLES, vertices=3)
            target.scissor = None  # type: ignore[assignment]
            target.use()
        # The 2-D overlays go straight into the target: they are anti-aliased on their
        # own (text coverage, line ramps), and drawing them multisampled would multiply
        # their fill cost by the sample count. This also leaves the caller's framebuffer
        # bound (moderngl re-binds the "current" framebuffer after creating objects,
        # which must not be our fbo once it is released).
        ctx.blend_func = (  # type: ignore[assignment]
            moderngl.SRC_ALPHA,
            moderngl.ONE_MINUS_SRC_ALPHA,
            moderngl.ONE,
            moderngl.ONE_MINUS_SRC_ALPHA,
        )
        ctx.viewport = (0, 0, w, h)
        if options.show_graph and self._graph is not None:
            self._draw_graph(float(t), poses)
        if options.show_hud:
            self._blit(self._hud_text, 12, 12)
        if options.show_help:
            hw, hh = self._help_text.content_size
            self._blit(self._help_text, max((w - hw) // 2, 0), max((h - hh) // 2, 0))

    def _layer_box(
        self,
        vp: NDArray[np.float64],
        positions: NDArray[np.float64],
        rot: NDArray[np.float64],
    ) -> tuple[int, int, int, int] | None:
        """Scissor box (x, y, w, h; pixels, origin bottom left) around every dart and triad
        this frame (their posed hull points, projected), or None if none is on screen; a
        dart near or behind the eye gives the whole frame. `rot` is (N, 3, 3): each dart's
        rotation times its size."""
        if not len(positions):
            return None
        pts = (positions[:, None, :] + np.einsum("oij,kj->oki", rot, _HULL)).reshape(-1, 3)
        w, h = self.size
        clip = np.column_stack([pts, np.ones(len(pts))]) @ vp.T
        if not np.all(clip[:, 3] > 1e-6) or not np.all(np.isfinite(clip)):
            return 0, 0, w, h
        ndc = clip[:, :2] / clip[:, 3:]
        x = (ndc[:, 0] + 1.0) * 0.5 * w
        y = (ndc[:, 1] + 1.0) * 0.5 * h
        pad = LAYER_PAD
        x0 = max(math.floor(float(x.min()) - pad), 0)
        y0 = max(math.floor(float(y.min()) - pad), 0)
        x1 = min(math.ceil(float(x.max()) + pad), w)
        y1 = min(math.ceil(float(y.max()) + pad), h)
        if x1 <= x0 or y1 <= y0:
            return None
        return x0, y0, x1 - x0, y1 - y0

    def _draw_layers(self, layers: Sequence[tuple[bool, _Lines | _Sprites | None, float]]) -> None:
        for show, batch, bias in layers:
            if show and batch is not None:
                prog = self._line if isinstance(batch, _Lines) else self._sprite
                _u(prog, "u_depth_bias").value = bias
                batch.draw()

    def _draw_objects(
        self,
        vp: NDArray[np.float64],
        positions: NDArray[np.float64],
        rot: NDArray[np.float64],
        show_triad: bool,
    ) -> None:
        _u(self._mesh, "u_light").value = self._light
        _u(self._mesh, "u_depth_bias").value = OBJECT_DEPTH_BIAS
        _u(self._line, "u_depth_bias").value = 0.0
        n = len(self._info)
        if self._mesh_vao is None or self._mesh_inst is None or n == 0:
            return
        # model = T(position) R(quaternion) S(size), for column vectors; GLSL reads each
        # mat4 attribute column by column, i.e. the transposed rows here
        model = np.zeros((n, 4, 4))
        model[:, :3, :3] = rot
        model[:, :3, 3] = positions
        model[:, 3, 3] = 1.0
        inst = np.concatenate([model.transpose(0, 2, 1).reshape(n, 16), self._inst_colors], 1)
        self._mesh_inst.write(inst.astype("f4").tobytes())
        _u(self._mesh, "u_vp").write(gl_bytes(vp))
        self._mesh_vao.render(moderngl.TRIANGLES, instances=n)
        triads = triad_count(n) if show_triad else 0
        if self._triad is not None:
            _u(self._line, "u_depth_bias").value = OBJECT_DEPTH_BIAS
            for i in range(triads):
                _u(self._line, "u_mvp").write(gl_bytes(vp @ model[i]))
                self._triad.draw()

    def _draw_graph(self, t: float, poses: Any) -> None:
        rect = hud.graph_rect(self.size)
        ortho = hud.ortho_pixels(self.size)
        unit = ortho @ hud.rect_matrix(rect)
        _u(self._sprite, "u_mvp").write(gl_bytes(ortho))
        _u(self._sprite, "u_depth_bias").value = 0.0
        self._graph_panel.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=1)
        _u(self._line, "u_depth_bias").value = 0.0
        _u(self._line, "u_mvp").write(gl_bytes(unit))
        for batch in (self._graph_axes, self._graph):
            if batch is not None:
                batch.draw()
        s_now = np.asarray(poses.s, dtype=np.float64).reshape(-1)
        if self._info:
            first = self._info[0]
            x = first.graph_x(t)
            y = float(np.clip(s_now[0] / first.length, 0.0, 1.0)) if first.length > 0 else 0.0
            if self._cursor is not None:
                _u(self._line, "u_mvp").write(gl_bytes(unit @ hud.rect_matrix((x, 0.0, 1.0, 1.0))))
                self._cursor.draw()
            if self._cursor_dot is not None:
                _u(self._sprite, "u_mvp").write(gl_bytes(unit @ hud.rect_matrix((x, y, 1.0, 1.0))))
                self._cursor_dot.draw()
        self._blit(self._caption, *hud.graph_title_origin(self.size))

    def _blit(self, layer: hud.TextLayer, x: int, y: int) -> None:
        """Draw a text layer at (x, y) pixels from the top left, pixel for pixel."""
        if layer.empty:
            return
        lw, lh = layer.content_size
        _u(self._hud, "u_rect").value = (float(x), float(y), float(lw), float(lh))
        _u(self._hud, "u_uv_scale").value = layer.uv_scale
        layer.texture.use(0)
        _u(self._hud, "u_texture").value = 0
        self._hud_vao.render(moderngl.TRIANGLE_STRIP)

    def _hud_lines(self, t: float, poses: Any, options: ViewOptions) -> list[hud.TextLine]:
        scene = self.scene
        lines = [hud.TextLine(str(getattr(scene, "title", "") or "inbetween"))]
        frame = math.floor(t * float(scene.fps) + 1e-9)
        total = int(getattr(scene, "frame_count", round(scene.duration * scene.fps)))
        if scene.objects:
            track = scene.objects[0]
            info = self._info[0]
            us = np.asarray(poses.u).reshape(-1)
            ss = np.asarray(poses.s).reshape(-1)
            vs = np.asarray(poses.speed).reshape(-1)
            u, s, speed = float(us[0]), float(ss[0]), float(vs[0])
            frac = s / info.length * 100.0 if info.length > 0 else 0.0
            hidden = len(scene.objects) - HUD_OBJECTS
            more = f"  (+{hidden} more objects)" if hidden > 0 else ""
            lines.append(hud.TextLine(f"{track.name}: {track.curve.describe()}{more}"))
            lines.append(
                hud.TextLine(f"timing {track.timing}   easing {track.ease}   loop {track.loop}")
            )
            lines.append(hud.TextLine(f"t = {t:8.3f} s   frame {frame} / {total}"))
            lines.append(
                hud.TextLine(f"u = {u:7.4f}   s = {s:.4g} / L = {info.length:.4g}  ({frac:5.1f} %)")
            )
            lines.append(hud.TextLine(f"speed = {speed:.4g} units/s"))
            # a compact line for each further object, up to HUD_OBJECTS in all
            for i in range(1, min(len(scene.objects), HUD_OBJECTS)):
                o, inf = scene.objects[i], self._info[i]
                pct = ss[i] / inf.length * 100.0 if inf.length > 0 else 0.0
                lines.append(
                    hud.TextLine(
                        f"{o.name}: {o.family}  u = {us[i]:.3f}  s/L = {pct:5.1f} %  "
                        f"speed = {vs[i]:.3g}",
                        hud.DIM_COLOR,
                    )
                )
        extra = []
        if options.fps is not None:
            extra.append(f"{options.fps:5.1f} fps")
        if not options.playing:
            extra.append("paused")
        if options.speed != 1.0:
            extra.append(f"x{options.speed:g}")
        if extra:
            lines.append(hud.TextLine("   ".join(extra), hud.DIM_COLOR))
        lines.extend(self._legend(options))
        if options.show_spacing and self.spacing_objects < len(scene.objects):
            lines.append(
                hud.TextLine(
                    f"frame dots: first {self.spacing_objects} of {len(scene.objects)} objects",
                    hud.DIM_COLOR,
                )
            )
        if options.status:
            lines.append(hud.TextLine(options.status, hud.STATUS_COLOR))
        if options.error:
            lines.extend(hud.TextLine(e, hud.ERROR_COLOR) for e in options.error.splitlines()[:3])
        return lines

    def _legend(self, options: ViewOptions) -> list[hud.TextLine]:
        """What the marks mean, each line in the colour of what it explains."""
        out = []
        if options.show_ticks:
            if options.tick_mode == "arclength":
                ds = f" = {self._tick_ds:.4g}" if self._tick_ds else ""
                text = f"ticks: every ds{ds} of distance along the curve (equal arc length)"
            else:
                text = "ticks: equal steps of u - bunched where u runs slow, not equal distance"
            out.append(hud.TextLine(text, _rgba8(TICK_COLORS[options.tick_mode])))
        if options.show_spacing and self.spacing_objects:
            fps = float(self.scene.fps)
            out.append(
                hud.TextLine(
                    f"dots: the object at every frame ({fps:g} fps) - close = slow, apart = fast",
                    _rgba8(SPACING_DOT),
                )
            )
        if options.show_polygon:
            text = "keys: yellow discs"
            if self._has_controls:
                text += "   control points and handles: blue diamonds"
            out.append(hud.TextLine(text, _rgba8(KEY_MARKER)))
        return out

    def release(self) -> None:
        """Free every GPU object this renderer made (cached shader programs stay)."""
        if self._released:
            return
        self._released = True
        _release_all(self._static)
        _release_all(list(self._ticks.values()))
        _release_all([self._triad, self._graph_axes, self._cursor, self._cursor_dot])
        for obj in (self._mesh_vao, self._mesh_inst):
            if obj is not None:
                obj.release()
        for obj in (
            self._mesh_vbo,
            self._hud_vao,
            self._resolve_vao,
            self._hud_quad,
            self._graph_panel,
            self._graph_panel_vbo,
            self._quad,
        ):
            obj.release()
        for layer in (self._hud_text, self._help_text, self._caption, *self._labels):
            layer.release()
        self._release_fbo()


_INSTANCE_FLOATS = 19  # per object: model matrix (16), colour (3)
_HULL = dart.hull_points()  # model-space points bounding the dart and its triad


def _rgba8(color: Sequence[float]) -> hud.RGBA:
    """A 0..1 colour as the HUD's 0..255 RGBA."""
    r, g, b = (round(255 * float(c)) for c in color[:3])
    return r, g, b, 255


def _stack(parts: list[NDArray[np.float32]]) -> NDArray[np.float32]:
    if not parts:
        return np.zeros((0, geo.SPRITE_STRIDE), "f4")
    return np.vstack(parts).astype("f4")
