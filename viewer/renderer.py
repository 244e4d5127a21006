"""Draw one frame of a scene into any moderngl framebuffer (window screen or offscreen fbo).

The renderer runs the passes; the other rooms do the rest: `scene_geometry` builds every
static array once per scene (pure numpy), `batches` holds them on the GPU, `projection`
turns world points into pixels, `layout` sizes and places the overlays from the frame's
size, `overlays` writes the HUD's text, `labels` places the key labels, `text` draws all
text from one glyph atlas, and `framebuffers` owns the objects' (MSAA) layer.

A frame is three passes into the caller's target, the same for the window and offscreen
capture: lines and marks single-sampled back to front, each with its own anti-aliasing
(grid, axes, polygon, curve, strided frame dots, ticks, markers: the static picture,
drawn once per view into `viewer.backdrop` and copied in where that is cheaper; then the
dots near now and the editor's rings); the objects (lit meshes, instanced, which need a
depth buffer and gain from MSAA) in a layer of their own, cleared, drawn and resolved
only inside the box they cover, then laid over the lines (a crowd's darts go straight
into the target, far to near, each dart's triangles ordered far to near by the shader);
the 2-D overlays (the s(t) inset from its own kept layer, its cursor, leader lines, then
all text in one draw) on top. Per frame nothing depends on the number of frames in the
scene: the dots are static, the shader picks which to highlight (the frames near now).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any, cast

import moderngl
import numpy as np
from numpy.typing import NDArray

from viewer import geometry as geo
from viewer import hud, overlays
from viewer import mesh as dart
from viewer import scene_geometry as sg
from viewer.backdrop import Backdrop
from viewer.batches import Batch, Lines, Sprites, release_all
from viewer.camera import OrbitCamera, gl_bytes
from viewer.dots_layer import ALL_STRIDES, NO_WINDOW, DotsLayer
from viewer.framebuffers import Box, ObjectLayer, clamp_samples
from viewer.framing import fit_camera
from viewer.layout import Layout, framed_view_projection
from viewer.node_meshes import NodeMeshes, world_matrices
from viewer.options import TICK_MODES, ViewOptions
from viewer.overlay_pass import CURSOR, OverlayFrame, OverlayPass
from viewer.projection import pixels_per_unit, project
from viewer.scene_geometry import (  # re-exported: the names tests and tools know
    CONTROL_MARKER,
    CROWD_MARKER_SCALE,
    CURVE_WIDTH,
    HUD_OBJECTS,
    KEY_MARKER,
    KEY_RADIUS,
    OBJECT_FRAME_FRACTION,
    SPACING_BUDGET,
    SPACING_DOT,
    TICK_COLORS,
    TICK_HALF,
    curve_color,
    curve_samples,
    key_bounds,
    object_sizes,
    triad_count,
)
from viewer.shaderlib import get_program
from viewer.text import TextBatch

__all__ = [
    "CONTROL_MARKER", "CROWD_MARKER_SCALE", "CURSOR", "CURVE_WIDTH", "HUD_OBJECTS", "KEY_MARKER",
    "KEY_RADIUS", "MITER_LIMIT", "OBJECT_FRAME_FRACTION", "SPACING_BUDGET", "SPACING_DOT",
    "TICK_COLORS", "TICK_HALF", "Lines", "Renderer", "clamp_samples", "curve_color",
    "curve_samples", "dot_stride", "key_bounds", "object_sizes", "screen_sizes", "triad_count",
]  # fmt: skip

NEAR_DOT = (1.0, 1.0, 1.0, 1.0)
TRIAD_WIDTH = 2.0
MITER_LIMIT = 1.5  # as in shaders/line.vert
SPACING_RADIUS = 2.6  # drawn over the 3 px curve, under the ticks
NEAR_RADIUS = 4.0  # the dots of the frames near the current time
NEAR_FRAMES = 15  # frames each side of the current time whose dots stand out
MIN_DOT_GAP = 6.0  # pixels between drawn dots (on slow stretches too: DOT_GAP_PERCENTILE)
DOT_STRIDES = (1, 2, 3, 5, 10, 15, 30, 60, 120, 300, 600)
MAX_WINDOWS = 64  # as in shaders/dots.vert: objects whose near dots can stand out
OBJECT_DEPTH_BIAS = 2e-3  # the dart sits on its curve; keep it in front of the line
LAYER_PAD = 3.0  # pixels around the darts' projected box: edge feather and MSAA samples
EDIT_MARKS = 2  # the editor's rings: the selection and the hover
HOVER_RING = (1.0, 1.0, 1.0, 0.95)
SELECTED_RING = (1.0, 0.45, 0.2, 1.0)
_NO_WINDOWS = np.tile(np.array(NO_WINDOW, np.float32), (MAX_WINDOWS, 1)).tobytes()
_HULL = dart.hull_points()  # model-space points bounding the dart and its triad
_INSTANCE_FLOATS = 19  # per object: model matrix (16), colour (3)


def screen_sizes(
    smallest: NDArray[np.float64],
    largest: NDArray[np.float64],
    positions: NDArray[np.float64],
    vp: NDArray[np.float64],
    size: tuple[int, int],
    focal: float,
) -> NDArray[np.float64]:
    """Dart lengths in world units this frame: OBJECT_FRAME_FRACTION of the frame
    diagonal on screen at each dart's depth, clamped to [smallest, largest]."""
    want_px = OBJECT_FRAME_FRACTION * math.hypot(*size)
    ppu = pixels_per_unit(vp, positions, size[1], focal)
    world = np.where(ppu > 0, want_px / np.where(ppu > 0, ppu, 1.0), largest)
    return np.clip(world, smallest, largest)


def dot_stride(gap_px: float) -> int:
    """The smallest stride of DOT_STRIDES whose drawn dots are MIN_DOT_GAP apart, for
    consecutive frames `gap_px` apart on screen."""
    for stride in DOT_STRIDES:
        if stride * gap_px >= MIN_DOT_GAP:
            return stride
    return DOT_STRIDES[-1]


def _draw_shown(layers: Sequence[tuple[bool, Batch | None]]) -> None:
    for show, batch in layers:
        if show and isinstance(batch, Lines | Sprites):
            batch.draw()


def _u(prog: moderngl.Program, name: str) -> moderngl.Uniform:
    """A uniform of a program, typed (the shaders in `shaders/` declare every name used)."""
    return cast(moderngl.Uniform, prog[name])


class Renderer:
    """Draws frames of one scene; `render` may be called with any framebuffer of `size`."""

    def __init__(
        self, ctx: moderngl.Context, scene: Any, size: tuple[int, int], samples: int = 4
    ) -> None:
        self.ctx = ctx
        self.size = (0, 0)
        self._line = get_program(ctx, "line.vert", "line.frag")
        self._sprite = get_program(ctx, "sprite.vert", "sprite.frag")
        self._dots_prog = get_program(ctx, "dots.vert", "sprite.frag")
        self._mesh = get_program(ctx, "mesh.vert", "mesh.frag")
        self._node_prog = get_program(ctx, "node_mesh.vert", "node_mesh.frag")
        self._node_meshes: NodeMeshes | None = None
        self._text_prog = get_program(ctx, "text.vert", "text.frag")
        self._layer = ObjectLayer(ctx, samples, get_program(ctx, "resolve.vert", "resolve.frag"),
                                  get_program(ctx, "resolve.vert", "resolve_ms.frag"))
        self.samples = self._layer.samples
        self._quad = ctx.buffer(geo.QUAD_CORNERS.tobytes())
        self._corners = ctx.buffer(geo.HUD_CORNERS.tobytes())
        self._overlays = OverlayPass(ctx, (self._line, self._sprite, self._text_prog),
                                     self._quad, self._corners)  # fmt: skip
        self._mesh_vbo = ctx.buffer(dart.dart_vertices().tobytes())
        self._mesh_vao: moderngl.VertexArray | None = None
        self._mesh_inst: moderngl.Buffer | None = None
        starts, ends, colors = dart.triad_segments()  # default length, as in _HULL
        self._triad = Lines.build(
            ctx, self._line, geo.segment_vertices(starts, ends, TRIAD_WIDTH, colors)
        )
        self._marks_vbo = ctx.buffer(reserve=geo.SPRITE_STRIDE * 4 * EDIT_MARKS)
        self._marks = ctx.vertex_array(
            self._sprite,
            [(self._quad, "2f", "in_corner"),
             (self._marks_vbo, geo.SPRITE_FORMAT, *geo.SPRITE_ATTRS)],
        )  # fmt: skip
        self.layer_box: Box | None = None  # last frame's, for tests
        self.dot_stride_shown = 1  # last frame's stride, for tests and the HUD
        self.object_boxes: NDArray[np.float64] = np.zeros((0, 4))
        self._static: list[Batch | None] = []
        self._dots: DotsLayer | None = None
        self._spacing: Sprites | None = None
        self._ticks: dict[str, Sprites | None] = {}
        self._tick_ds: float | None = None
        self._tick_key: float | str | None = "unset"
        self._released = False
        self._view_cache: (
            tuple[tuple[object, ...], NDArray[np.float64], float, tuple[float, float, float]]
            | None
        ) = None
        self._scene_serial = 0
        self._eye = (0.0, 0.0, 1.0)  # this frame's eye, world space (the darts' draw order)
        self._backdrop = Backdrop(ctx)
        self.resize(size)
        self.set_scene(scene)

    # ----------------------------------------------------------------- scene (static)
    def set_scene(self, scene: Any) -> None:
        """Rebuild and upload everything that depends only on the scene."""
        ctx, line, sprite = self.ctx, self._line, self._sprite
        release_all(self._static)
        release_all(list(self._ticks.values()))
        self._ticks, self._tick_key = {}, "unset"
        self.scene = scene
        self._scene_serial += 1  # the static picture of the old scene is stale
        g = sg.build_geometry(scene, SPACING_BUDGET)
        self.geometry = g
        self._info = g.infos
        self.spacing_objects = g.dots.objects
        self._grid = Lines.build(ctx, line, g.grid)
        self._axes = Lines.build(ctx, line, g.axes)
        self._curve = Lines.build(ctx, line, g.curves)
        self._edges = Lines.build(ctx, line, g.edges)
        self._keys = Sprites.build(ctx, sprite, self._quad, g.keys)
        self._controls = Sprites.build(ctx, sprite, self._quad, g.controls)
        if self._dots is not None:
            self._dots.release()
        self._dots = DotsLayer(ctx, self._dots_prog, self._quad, g.dots, DOT_STRIDES)
        self._spacing = self._dots.by_stride[1]  # every dot (tests count them)
        self._graph = Lines.build(ctx, line, g.graphs)
        self._graph_keys = Sprites.build(ctx, sprite, self._quad, g.graph_keys)
        self._static = [self._grid, self._axes, self._curve, self._edges, self._keys,
                        self._controls, self._graph, self._graph_keys]  # fmt: skip
        self._build_instances(len(g.infos))
        if self._node_meshes is not None:
            self._node_meshes.release()
        self._node_meshes = NodeMeshes(ctx, self._node_prog, scene)  # glTF meshes, if any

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
            [(self._mesh_vbo, dart.MESH_FORMAT, *dart.MESH_ATTRS),
             (self._mesh_inst, "16f 3f/i", "in_model", "in_color")],
        )  # fmt: skip
        self._inst_colors = np.array([i.color for i in self._info], dtype=np.float64)

    def _ensure_ticks(self, tick_ds: float | None) -> None:
        """Tick marks for both modes for this Δs (rebuilt only when Δs changes)."""
        if tick_ds == self._tick_key and self._ticks:
            return
        release_all(list(self._ticks.values()))
        ds = float(tick_ds) if tick_ds is not None else sg.default_tick_ds(self._info)
        rows = sg.tick_rows(self.scene, self._info, ds, self.geometry.mark_scale)
        self._ticks = {
            m: Sprites.build(self.ctx, self._sprite, self._quad, rows[m]) for m in TICK_MODES
        }
        self._tick_key = tick_ds
        self._tick_ds = ds

    @property
    def tick_ds(self) -> float | None:
        """The Δs between arc-length tick marks last drawn (None before the first frame)."""
        return self._tick_ds

    # ----------------------------------------------------------------- framebuffer
    def resize(self, size: tuple[int, int]) -> None:
        """Re-create the objects' framebuffers for a new size (only when it changes)."""
        w, h = int(size[0]), int(size[1])
        if w < 1 or h < 1:
            raise ValueError(f"renderer size must be at least 1x1 pixels, got {size!r}")
        if (w, h) == self.size:
            return
        self.size = (w, h)
        self._layer.resize((w, h))
        self._overlays.resize((w, h))

    # ----------------------------------------------------------------- per frame
    def view_projection(self, camera: OrbitCamera, options: ViewOptions) -> NDArray[np.float64]:
        """World → clip space for this frame: the camera's, framed in the part of the frame
        the HUD leaves free."""
        return self._view(camera, options)[0].copy()

    def _view(
        self, camera: OrbitCamera, options: ViewOptions
    ) -> tuple[NDArray[np.float64], float]:
        """`view_projection` and its vertical focal factor, computed once per camera state
        (the look-at and projection matrices cost ~0.5 ms in Python): the key is every
        field the matrices are made of, so a moved camera never gets a stale view."""
        key = (np.asarray(camera.target, np.float64).tobytes(), float(camera.distance),
               float(camera.yaw), float(camera.pitch), np.asarray(camera.up, np.float64).tobytes(),
               float(camera.fov), camera.near, camera.far, self.size,
               bool(options.show_hud))  # fmt: skip
        if self._view_cache is None or self._view_cache[0] != key:
            vp = framed_view_projection(camera, self.size, options.show_hud)
            vp.flags.writeable = False  # shared by every frame of this view
            ex, ey, ez = (float(v) for v in np.asarray(camera.eye, np.float64).reshape(3))
            self._view_cache = (key, vp, self._focal(camera, options), (ex, ey, ez))
        self._eye = self._view_cache[3]  # the darts' triangle order
        return self._view_cache[1], self._view_cache[2]

    def _focal(self, camera: OrbitCamera, options: ViewOptions) -> float:
        """The vertical focal factor of `view_projection`: the camera's, times the scale
        that fits the frame into the free part."""
        w, h = self.size
        f = float(camera.projection_matrix(w / h)[1, 1])
        if options.show_hud and Layout(self.size).has_text:
            _, _, rw, rh = Layout(self.size).free_rect(True)
            f *= min(rw / w, rh / h)
        return f

    def fit_camera(self, camera: OrbitCamera, options: ViewOptions) -> None:
        """Frame the scene's paths and keys in the part of this frame the HUD and the
        s(t) inset leave free (`viewer.framing`); clears `camera.fit_pending`."""
        fit_camera(camera, self.geometry.content, self.size, options.show_hud,
                   options.show_graph)  # fmt: skip
        camera.fit_pending = False

    def render(
        self, target: moderngl.Framebuffer, t: float, camera: OrbitCamera, options: ViewOptions
    ) -> None:
        """Draw the scene at time t with `camera` and `options`, resolved into `target`.

        The frame has the target's size (the renderer resizes itself if they differ)."""
        if self._released:
            raise RuntimeError("Renderer.render called after release()")
        if options.tick_mode not in TICK_MODES:
            raise ValueError(
                f"tick_mode must be one of {', '.join(TICK_MODES)}, got {options.tick_mode!r}"
            )
        # bound first: moderngl re-binds the framebuffer bound before whenever it makes a
        # framebuffer or copies one, and that may be one released since (another
        # renderer's target): GL_INVALID_OPERATION
        target.use()
        if tuple(target.size) != self.size:
            # a window's framebuffer can change size between its resize event and this
            # frame: follow the target (new GPU objects only when the size changes)
            self.resize(target.size)
        ctx = self.ctx
        w, h = self.size
        if camera.fit_pending:
            self.fit_camera(camera, options)
        poses = self.scene.evaluate(float(t))
        self._ensure_ticks(options.tick_ds)
        vp, focal = self._view(camera, options)
        positions = np.asarray(poses.positions, dtype=np.float64).reshape(-1, 3)
        sizes = screen_sizes(*self.geometry.sizes, positions, vp, self.size, focal)
        self.text.upload_atlas()  # texture writes first (llvmpipe flushes on a used texture)
        overlay = self._overlay_frame(float(t), poses, options, vp)
        # the inset's layer first: it writes the shared programs' uniforms (pixel space)
        self._overlays.prepare(overlay, self._graph, self._graph_keys)
        self._set_common_uniforms(vp)
        crowd = self._draw_objects_layer(options, poses, positions, sizes, vp)
        self._set_common_uniforms(vp)  # the triads wrote the line program's matrix
        target.scissor = None  # type: ignore[assignment]  # moderngl accepts None
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        self.dot_stride_shown = self._stride(vp, focal)
        if self._use_backdrop(target):
            key = self._backdrop_key(options, vp)
            if not self._backdrop.valid(key):
                self._backdrop.resize(self.size)
                self._backdrop.begin(key, options.background)
                self._draw_static(options)
            self._backdrop.copy_into(target)
        else:
            target.use()
            ctx.viewport = (0, 0, w, h)
            target.clear(*options.background, 1.0)
            self._draw_static(options)
        ctx.viewport = (0, 0, w, h)
        self._draw_marks(options, poses)
        self._draw_objects_over(target, options, positions, vp, crowd)
        self._straight_alpha()
        ctx.viewport = (0, 0, w, h)
        self._draw_overlays(target, replace(overlay, object_boxes=self.object_boxes))

    def _straight_alpha(self) -> None:
        # separate alpha factors keep the target's alpha opaque; moderngl's stub types only
        # the 2-tuple form
        self.ctx.blend_func = (  # type: ignore[assignment]
            moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
            moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA,
        )  # fmt: skip

    def _set_common_uniforms(self, vp: NDArray[np.float64]) -> None:
        viewport = (float(self.size[0]), float(self.size[1]))
        vp_bytes = gl_bytes(vp)
        for prog in (self._line, self._sprite, self._dots_prog):
            _u(prog, "u_viewport").value = viewport
            _u(prog, "u_mvp").write(vp_bytes)
        _u(self._text_prog, "u_viewport").value = viewport
        _u(self._line, "u_depth_bias").value = 0.0
        _u(self._sprite, "u_depth_bias").value = 0.0
        self._straight_alpha()

    def _use_backdrop(self, target: moderngl.Framebuffer) -> bool:
        """Whether to draw the static picture once per view (`viewer.backdrop`) and copy it
        in: into a framebuffer of ours (offscreen: a memcpy) always; into the window's own
        (a full-frame draw, ~1.5 ms) only for a crowd, whose lines cost several times that."""
        if target.glo == 0:
            return sg.is_crowd(len(self._info))
        return all(getattr(a, "samples", 0) == 0 for a in target.color_attachments)

    def _backdrop_key(self, options: ViewOptions, vp: NDArray[np.float64]) -> tuple[object, ...]:
        """Everything the static picture is drawn from: the scene (its build), the frame's
        size and view, and the options of the layers in it. A change of any gives a new
        picture."""
        return (self._scene_serial, self.size, vp.tobytes(), self.dot_stride_shown,
                tuple(options.background), options.show_grid, options.show_axes,
                options.show_polygon and not options.hide_handles, options.show_curve,
                options.show_spacing, options.dot_colors, options.show_ticks,
                options.tick_mode, self._tick_key, options.show_keys)  # fmt: skip

    def _draw_static(self, options: ViewOptions) -> None:
        """Pass 1a: the lines and marks that depend only on the scene and the view, single-
        sampled, back to front (painter's order, no depth buffer): each carries its own
        anti-aliasing, so multisampling would add nothing but cost. Every stride-th frame
        dot, the tick marks, control points and keys sit on the curve."""
        polygon = options.show_polygon and not options.hide_handles
        _draw_shown([(options.show_grid, self._grid), (options.show_axes, self._axes),
                     (polygon, self._edges), (options.show_curve, self._curve)])  # fmt: skip
        if options.show_spacing and self._spacing is not None:
            self._dots_uniforms(options)
            _u(self._dots_prog, "u_stride").value = self.dot_stride_shown
            _u(self._dots_prog, "u_window").write(_NO_WINDOWS)
            assert self._dots is not None
            self._dots.draw_stride(self.dot_stride_shown)
        _draw_shown([(options.show_ticks, self._ticks.get(options.tick_mode)),
                     (polygon, self._controls), (options.show_keys, self._keys)])  # fmt: skip

    def _draw_marks(self, options: ViewOptions, poses: Any) -> None:
        """Pass 1b: what moves or is picked, over the static picture: the dots of the frames
        near now (over the marks they pass: "now" stands out), then the editor's rings."""
        if options.show_spacing and self._spacing is not None:
            self._draw_near_dots(options, poses)
        self._draw_edit_marks(options)

    def _draw_edit_marks(self, options: ViewOptions) -> None:
        """The curve editor's rings: the selected key or handle, and what a click would
        pick (written into a buffer made once; nothing drawn when there are none)."""
        marks = [(p, c, r) for p, c, r in ((options.selected_point, SELECTED_RING, 9.0),
                                           (options.hover_point, HOVER_RING, 11.0))
                 if p is not None]  # fmt: skip
        if not marks:
            return
        rows = np.vstack([geo.sprite_instances([p], r, c, geo.SHAPE_RING) for p, c, r in marks])
        self._marks_vbo.write(rows.astype("f4").tobytes())
        self._marks.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=len(marks))

    def _stride(self, vp: NDArray[np.float64], focal: float) -> int:
        """The frame dots' stride for this view: drawn dots stay MIN_DOT_GAP apart."""
        lo, hi = self.geometry.bounds
        ppu = float(pixels_per_unit(vp, (lo + hi) / 2.0, self.size[1], focal)[0])
        return dot_stride(self.geometry.dots.gap * ppu)

    def _dots_uniforms(self, options: ViewOptions) -> None:
        prog = self._dots_prog
        _u(prog, "u_radius").value = SPACING_RADIUS
        _u(prog, "u_near_radius").value = NEAR_RADIUS
        _u(prog, "u_color").value = SPACING_DOT
        _u(prog, "u_near_color").value = NEAR_DOT
        _u(prog, "u_by_speed").value = options.dot_colors == "speed"

    def _draw_near_dots(self, options: ViewOptions, poses: Any) -> None:
        """Every dot of the NEAR_FRAMES frames either side of now, larger and brighter, over
        the static picture (its every-stride-th dots, tick marks and keys)."""
        assert self._dots is not None
        self._dots_uniforms(options)
        windows = self._near_windows(poses)
        self._dots.write_near(windows[: self.spacing_objects])
        _u(self._dots_prog, "u_stride").value = ALL_STRIDES
        _u(self._dots_prog, "u_window").write(windows.tobytes())
        self._dots.draw_near()

    def _near_windows(self, poses: Any) -> NDArray[np.float32]:
        """(MAX_WINDOWS, 4) arc-length windows a0..a1, b0..b1 per object: where the object
        is within NEAR_FRAMES frames of now (s ± speed · frames / fps; a loop's window
        wraps round the end of the path)."""
        out = np.tile(np.array([1.0, 0.0, 1.0, 0.0], np.float32), (MAX_WINDOWS, 1))
        n = min(self.spacing_objects, MAX_WINDOWS)
        if n == 0:
            return out
        s = np.asarray(poses.s, dtype=np.float64).reshape(-1)[:n]
        v = np.abs(np.asarray(poses.speed, dtype=np.float64).reshape(-1)[:n])
        reach = v * NEAR_FRAMES / float(self.scene.fps) + 1e-9
        length = np.array([i.length for i in self._info[:n]])
        loops = np.array([i.loop == "loop" for i in self._info[:n]])
        a0, a1 = np.maximum(s - reach, 0.0), np.minimum(s + reach, length)
        b0 = np.where(loops & (s - reach < 0), length + (s - reach), 1.0)
        b1 = np.where(loops & (s - reach < 0), length, 0.0)
        over = loops & (s + reach > length)
        b0 = np.where(over, 0.0, b0)
        b1 = np.where(over, s + reach - length, b1)
        out[:n] = np.column_stack([a0, a1, b0, b1])
        return out

    def _draw_objects_layer(
        self,
        options: ViewOptions,
        poses: Any,
        positions: NDArray[np.float64],
        sizes: NDArray[np.float64],
        vp: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None] | None:
        """Pass 2a, first of the frame: the objects into their own layer, only inside the
        box they cover (so the layer is rendered while the lines are being set up, and
        the composite does not wait for it). Keeps each object's screen box in
        `object_boxes` (the labels keep clear of them). A crowd is only posed here: its
        (rotations, world matrices) are returned for `_draw_objects_over`."""
        self.layer_box = None
        if not options.show_object or not len(positions):
            self.object_boxes = np.zeros((0, 4))
            return None
        quats = np.asarray(poses.quaternions, dtype=np.float64).reshape(-1, 4)
        rot = dart.rotation_matrices(quats) * sizes[:, None, None]
        meshes = self._node_meshes if self._node_meshes is not None and len(self._node_meshes) \
            else None
        matrices = world_matrices(poses) if meshes is not None else None
        box = self._layer_box(vp, positions, rot, matrices)
        if sg.is_crowd(len(positions)):
            return rot, matrices
        self.layer_box = box
        if box is None:
            return None
        ctx = self.ctx
        self._layer.begin(box)
        ctx.enable(moderngl.DEPTH_TEST | moderngl.BLEND)
        ctx.depth_func = "<="
        self._draw_objects(vp, positions, rot, options.show_triad)
        self._draw_node_meshes(vp, matrices)
        ctx.disable(moderngl.DEPTH_TEST)
        return None

    def _draw_objects_over(
        self,
        target: moderngl.Framebuffer,
        options: ViewOptions,
        positions: NDArray[np.float64],
        vp: NDArray[np.float64],
        crowd: tuple[NDArray[np.float64], NDArray[np.float64] | None] | None,
    ) -> None:
        """Pass 2b: the objects' layer laid over the lines; a crowd's darts straight into
        the target, far to near. A crowd spreads over the whole frame, where a layer's
        clear and composite cost more than everything else (painter's order between
        darts, the shader's triangle order within each, edges anti-aliased by the shader)."""
        if crowd is not None:
            rot, matrices = crowd
            self._draw_objects(vp, positions, rot, options.show_triad, sort=True)
            self._draw_node_meshes(vp, matrices)
        elif self.layer_box is not None:
            self._layer.composite(target, self.layer_box)

    def _draw_node_meshes(self, vp: NDArray[np.float64],
                          matrices: NDArray[np.float64] | None) -> None:
        """glTF meshes at their objects' world matrices, instead of those objects' darts."""
        if self._node_meshes is not None and matrices is not None:
            self._node_meshes.draw(vp, matrices, self.geometry.light, OBJECT_DEPTH_BIAS)

    def _layer_box(
        self, vp: NDArray[np.float64], positions: NDArray[np.float64], rot: NDArray[np.float64],
        matrices: NDArray[np.float64] | None = None,
    ) -> Box | None:
        """Scissor box (x, y, w, h; pixels, origin bottom left) around every dart and triad
        this frame (their posed hull points, projected), or None if none is on screen; a
        dart near or behind the eye gives the whole frame. Also keeps each object's own
        box (top-left origin) in `object_boxes`. A meshed object's points are its mesh's
        posed box corners (`matrices`: the world matrices, given when the scene has meshes)."""
        n = len(positions)
        hull = positions[:, None, :] + np.einsum("oij,kj->oki", rot, _HULL)
        if matrices is not None and self._node_meshes is not None:
            corners = self._node_meshes.hull(matrices)  # (k, 8, 3) → as many points as _HULL
            hull[self._node_meshes.objects] = corners[:, np.arange(len(_HULL)) % 8]
        pts = hull.reshape(-1, 3)
        w, h = self.size
        p = project(vp, pts, self.size)
        xy = p.xy.reshape(n, -1, 2)
        front = p.in_front.reshape(n, -1).all(axis=1)
        self.object_boxes = np.column_stack([xy.min(axis=1), xy.max(axis=1)])[front]
        if not front.all():
            return 0, 0, w, h
        pad = LAYER_PAD
        x0 = max(math.floor(float(p.xy[:, 0].min()) - pad), 0)
        x1 = min(math.ceil(float(p.xy[:, 0].max()) + pad), w)
        top = max(math.floor(float(p.xy[:, 1].min()) - pad), 0)
        bottom = min(math.ceil(float(p.xy[:, 1].max()) + pad), h)
        if x1 <= x0 or bottom <= top:
            return None
        return x0, h - bottom, x1 - x0, bottom - top

    def _draw_objects(
        self,
        vp: NDArray[np.float64],
        positions: NDArray[np.float64],
        rot: NDArray[np.float64],
        show_triad: bool,
        sort: bool = False,
    ) -> None:
        """All darts in one instanced draw (sorted far to near if `sort`), then triads."""
        _u(self._mesh, "u_light").value = self.geometry.light
        _u(self._mesh, "u_depth_bias").value = OBJECT_DEPTH_BIAS
        _u(self._mesh, "u_eye").value = self._eye
        n = len(self._info)
        if self._mesh_vao is None or self._mesh_inst is None or n == 0:
            return
        # model = T(position) R(quaternion) S(size), for column vectors; GLSL reads each
        # mat4 attribute column by column, i.e. the transposed rows here
        model = np.zeros((n, 4, 4))
        model[:, :3, :3] = rot
        model[:, :3, 3] = positions
        model[:, 3, 3] = 1.0
        shown = model.copy()
        if self._node_meshes is not None and len(self._node_meshes):
            shown[self._node_meshes.objects] = 0.0  # drawn as their glTF mesh: no dart
        inst = np.concatenate([shown.transpose(0, 2, 1).reshape(n, 16), self._inst_colors], 1)
        if sort:
            depth = np.column_stack([positions, np.ones(n)]) @ vp[3]
            inst = inst[np.argsort(-depth, kind="stable")]
        self._mesh_inst.write(inst.astype("f4").tobytes())
        _u(self._mesh, "u_vp").write(gl_bytes(vp))
        self._mesh_vao.render(moderngl.TRIANGLES, instances=n)
        triads = triad_count(n) if show_triad else 0
        if self._triad is not None and triads:
            _u(self._line, "u_depth_bias").value = OBJECT_DEPTH_BIAS
            for i in range(triads):
                _u(self._line, "u_mvp").write(gl_bytes(vp @ model[i]))
                self._triad.draw()
            _u(self._line, "u_depth_bias").value = 0.0

    # ----------------------------------------------------------------- overlays
    def _overlay_frame(self, t: float, poses: Any, options: ViewOptions,
                       vp: NDArray[np.float64]) -> OverlayFrame:  # fmt: skip
        return OverlayFrame(self.size, t, poses, options, vp, self.object_boxes,
                            self._scene_serial)  # fmt: skip

    def _draw_overlays(self, target: moderngl.Framebuffer, frame: OverlayFrame) -> None:
        """Pass 3: the 2-D overlays (`viewer.overlay_pass`)."""
        options = frame.options
        lines = (
            overlays.hud_lines(frame.t, self.scene, frame.poses, options, self._facts())
            if options.show_hud else []
        )  # fmt: skip
        self._overlays.draw(frame, self.geometry, self._graph, lines, target)

    @property
    def label_boxes(self) -> NDArray[np.float64]:
        """The key labels' boxes of the last frame (x0, y0, x1, y1 pixels, top left)."""
        return self._overlays.label_boxes

    @property
    def text(self) -> TextBatch:
        """The text batch (glyph atlas and its texture)."""
        return self._overlays.text

    def _facts(self) -> overlays.HudFacts:
        return overlays.HudFacts(self._info, self._tick_ds, self.dot_stride_shown,
                                 self.spacing_objects, self.geometry.has_controls)  # fmt: skip

    def hud_lines(self, t: float, poses: Any, options: ViewOptions) -> list[hud.TextLine]:
        """The HUD text this frame would show (for tests and tools)."""
        return overlays.hud_lines(t, self.scene, poses, options, self._facts())

    def release(self) -> None:
        """Free every GPU object this renderer made (cached shader programs stay)."""
        if self._released:
            return
        self._released = True
        release_all(self._static)
        release_all(list(self._ticks.values()))
        release_all([self._triad])
        for obj in (self._mesh_vao, self._mesh_inst):
            if obj is not None:
                obj.release()
        if self._node_meshes is not None:
            self._node_meshes.release()
        for obj in (self._mesh_vbo, self._quad, self._corners, self._marks, self._marks_vbo):
            obj.release()
        self._overlays.release()
        self._layer.release()
        self._backdrop.release()
        if self._dots is not None:
            self._dots.release()

