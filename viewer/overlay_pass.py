"""The frame's 2-D overlay pass: the s(t) inset, key labels (with leader lines), the HUD
and the help, drawn straight into the target in pixels.

Everything here is anti-aliased on its own (line ramps, text coverage), so it skips the
objects' MSAA layer. All text of a frame (inset title, labels, HUD, help) goes into one
instanced draw from the glyph atlas (`viewer.text`). The inset's panel, axes, s(t)
curves and keys are drawn once per scene and frame size into a layer of their own
(premultiplied, transparent around) and laid over each frame inside the panel; only its
cursor is drawn per frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import moderngl
import numpy as np
from numpy.typing import NDArray

from viewer import geometry as geo
from viewer import hud, overlays
from viewer.backdrop import Backdrop
from viewer.batches import Batch, Lines, Scratch, Sprites, release_all
from viewer.camera import gl_bytes
from viewer.labels import LabelPlacer, Placement
from viewer.layout import Layout
from viewer.options import ViewOptions
from viewer.projection import project
from viewer.scene_geometry import KEY_MARKER, KEY_RADIUS, SceneGeometry
from viewer.shaderlib import get_program
from viewer.text import TextBatch, text_block

GRAPH_AXES = (0.6, 0.62, 0.68, 1.0)
GRAPH_PANEL = (0.04, 0.05, 0.07, 0.72)
CURSOR = (1.0, 0.9, 0.3, 1.0)
LEADER = (1.0, 0.84, 0.25, 0.7)
LABEL_LEADERS = 64  # leader lines at most (one per label)
LABEL_PANEL: hud.RGBA = (10, 12, 16, 150)  # behind a key label: readable over grid lines
LABEL_PAD = 2
HELP_MIN_FONT = 9  # the help overlay shrinks its text down to this to fit the frame
OBJECT_CLEARANCE = 3.0  # pixels kept between a label and an object's box
INSET_PAD = 4  # pixels around the inset's panel laid over the frame (its edge's ramp)


def _u(prog: moderngl.Program, name: str) -> moderngl.Uniform:
    return cast(moderngl.Uniform, prog[name])


@dataclass(frozen=True)
class OverlayFrame:
    """What one frame's overlays depend on."""

    size: tuple[int, int]
    t: float
    poses: Any
    options: ViewOptions
    vp: NDArray[np.float64]  # world -> clip, for the key labels
    object_boxes: NDArray[np.float64]  # (B, 4) x0, y0, x1, y1: labels keep clear
    version: int = 0  # the scene's build (the inset's layer is redrawn for a new one)


class OverlayPass:
    """GPU pieces of the overlays (made once) and the pass that draws them."""

    def __init__(
        self,
        ctx: moderngl.Context,
        programs: tuple[moderngl.Program, moderngl.Program, moderngl.Program],
        quad: moderngl.Buffer,
        corners: moderngl.Buffer,
    ) -> None:
        self._line, self._sprite, text_prog = programs
        self.text = TextBatch(ctx, text_prog, corners)
        unit_a = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
        unit_b = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        axes = geo.segment_vertices(unit_a, unit_b, 1.0, GRAPH_AXES)
        self._axes = Lines.build(ctx, self._line, axes)
        self._cursor = Lines.build(
            ctx, self._line, geo.segment_vertices([[0, 0, 0]], [[0, 1, 0]], 1.5, CURSOR)
        )
        self._cursor_dot = Sprites.build(
            ctx, self._sprite, quad, geo.sprite_instances([[0, 0, 0]], 4.0, CURSOR)
        )
        self._leaders = Scratch(ctx, self._line, LABEL_LEADERS)
        self._panel_vbo = ctx.buffer(reserve=geo.SPRITE_STRIDE * 4)
        self._panel = ctx.vertex_array(
            self._sprite,
            [(quad, "2f", "in_corner"), (self._panel_vbo, geo.SPRITE_FORMAT, *geo.SPRITE_ATTRS)],
        )
        self.label_boxes: NDArray[np.float64] = np.zeros((0, 4))  # last frame's, for tests
        self._ctx = ctx
        self._composite = get_program(ctx, "resolve.vert", "resolve.frag")
        self._composite_vao = ctx.vertex_array(self._composite, [])
        self._inset = Backdrop(ctx)  # the inset's panel, axes, curves and keys, kept
        self.inset_draws = 0  # times the inset's layer was drawn (for tests)
        self._caption_quads: tuple[tuple[object, ...], object, NDArray[np.float32]] | None = None
        self.placer = LabelPlacer()
        self._label_quads: tuple[tuple[object, ...], NDArray[np.float32]] | None = None

    def resize(self, size: tuple[int, int]) -> None:
        """Place the inset's panel for a frame size (its layer is made anew at the next
        frame that shows it)."""
        self._inset.release()
        px, py, pw, ph = Layout(size).graph_panel_rect()
        # the sprite shader feathers rectangles by half a pixel: half extents to pixel edges
        panel = geo.sprite_instances(
            [[px + pw / 2, py + ph / 2, 0.0]], [[pw / 2, ph / 2]], GRAPH_PANEL, geo.SHAPE_RECT
        )
        self._panel_vbo.write(panel.tobytes())

    def prepare(
        self, f: OverlayFrame, graphs: Lines | None, graph_keys: Sprites | None
    ) -> None:
        """Before the frame's target is bound: (re)draw the inset's layer if this frame
        shows the inset and the layer holds another scene's or size's (or none)."""
        if not (f.options.show_graph and graphs is not None):
            return
        key = (f.version, f.size)
        if self._inset.valid(key):
            return
        self._inset.resize(f.size)
        self._inset.begin(key, (0.0, 0.0, 0.0), alpha=0.0)
        # straight-alpha blending onto transparent black stores premultiplied colour
        self._ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self._ctx.enable(moderngl.BLEND)
        _straight_alpha(self._ctx)
        layout = Layout(f.size)
        ortho = hud.ortho_pixels(f.size)
        unit = ortho @ hud.rect_matrix(layout.graph_rect())
        for prog in (self._line, self._sprite):  # every uniform it uses, set here
            _u(prog, "u_viewport").value = (float(f.size[0]), float(f.size[1]))
            _u(prog, "u_depth_bias").value = 0.0
        _u(self._sprite, "u_mvp").write(gl_bytes(ortho))
        self._panel.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=1)
        _u(self._line, "u_mvp").write(gl_bytes(unit))
        for batch in (self._axes, graphs):
            if batch is not None:
                batch.draw()
        if graph_keys is not None:
            _u(self._sprite, "u_mvp").write(gl_bytes(unit))
            graph_keys.draw()
        self.inset_draws += 1

    def _lay_inset(self, target: moderngl.Framebuffer, layout: Layout) -> None:
        """The inset's layer over the target, premultiplied "over", inside its panel."""
        x, y, w, h = layout.graph_panel_rect()
        fw, fh = layout.size
        pad = INSET_PAD
        x0, y0 = max(int(x) - pad, 0), max(int(y) - pad, 0)
        x1, y1 = min(int(x + w) + 1 + pad, fw), min(int(y + h) + 1 + pad, fh)
        if x1 <= x0 or y1 <= y0:
            return
        target.scissor = (x0, y0, x1 - x0, y1 - y0)
        self._ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        self._inset.texture.use(0)
        _u(self._composite, "u_layer").value = 0
        self._composite_vao.render(moderngl.TRIANGLES, vertices=3)
        target.scissor = None  # type: ignore[assignment]
        _straight_alpha(self._ctx)

    def draw(
        self,
        f: OverlayFrame,
        g: SceneGeometry,
        graphs: Lines | None,
        hud_lines: Sequence[hud.TextLine],
        target: moderngl.Framebuffer,
    ) -> None:
        """The inset (its layer from `prepare`, then the cursor), the labels' leader
        lines, then every text quad in one draw."""
        layout = Layout(f.size)
        ortho = hud.ortho_pixels(f.size)
        quads: list[NDArray[np.float32]] = []
        text = layout.has_text
        if f.options.show_graph and graphs is not None:
            self._lay_inset(target, layout)
            self._draw_cursor(f, g, layout, ortho)
            if text:
                quads.append(self._caption(g, layout))
        self.label_boxes = np.zeros((0, 4))
        if f.options.show_keys and g.labels.texts and text:
            quads.append(self._labels(f, g, layout, ortho))
        if f.options.show_hud and text:
            block = text_block(self.text.atlas, hud_lines, layout.hud_origin, layout.font,
                               layout.line_step, layout.pad)  # fmt: skip
            quads.append(block.quads)
        if f.options.show_help:
            quads.append(self._help(f.size, layout, f.options.help_lines))
        self.text.draw(quads)

    def _help(
        self, size: tuple[int, int], layout: Layout, rows: Sequence[tuple[str, str]]
    ) -> NDArray[np.float32]:
        """The hotkey table, centred; its text shrinks (to HELP_MIN_FONT) to fit."""
        lines = hud.help_text(rows)
        font = layout.help_font
        room = size[1] - 2 * layout.margin - 2 * layout.pad
        while font > HELP_MIN_FONT and len(lines) * (font + max(2, font // 4)) > room:
            font -= 1
        step = font + max(2, font // 4)
        block = text_block(self.text.atlas, lines, (0, 0), font, step, layout.pad,
                           hud.HELP_PANEL_COLOR)  # fmt: skip
        _, _, bw, bh = block.box
        q = block.quads.copy()
        q[:, 0] += max((size[0] - bw) // 2, 0)
        q[:, 1] += max((size[1] - bh) // 2, 0)
        return q

    def _caption(self, g: SceneGeometry, layout: Layout) -> NDArray[np.float32]:
        """The inset's title, inside the panel's title band, aligned with the left axis
        (laid out once per scene geometry and frame size)."""
        key = (id(g), layout.size)
        if self._caption_quads is not None and self._caption_quads[0] == key:
            return self._caption_quads[2]
        x, _, gw, _ = layout.graph_rect()
        _, py, _, ph = layout.graph_panel_rect()
        font = layout.small_font
        text = hud.fit_title(title_choices(g), gw, font)
        top = layout.size[1] - (py + ph)
        origin = (round(x), round(top + (layout.graph_title - font) / 2 - 1))
        line = [hud.TextLine(text, hud.DIM_COLOR)]
        quads = text_block(self.text.atlas, line, origin, font, font + 2, 0, None).quads
        self._caption_quads = (key, g, quads)  # g kept: its id is not reused meanwhile
        return quads

    def _labels(
        self, f: OverlayFrame, g: SceneGeometry, layout: Layout, ortho: NDArray[np.float64]
    ) -> NDArray[np.float32]:
        """Key labels placed off the curve and the objects (leader lines where they had to
        move away from their key), as text quads."""
        labels = g.labels
        anchors = project(f.vp, labels.anchors, f.size)
        path = project(f.vp, labels.path, f.size)
        pad, font = LABEL_PAD, layout.small_font
        widths = [self.text.atlas.line(text, font)[1] for text in labels.texts]
        sizes = np.array([[w + 2 * pad, font + 2 * pad] for w in widths], dtype=np.float64)
        shown = anchors.in_front
        radius = KEY_RADIUS * g.mark_scale + 2.0
        c = OBJECT_CLEARANCE
        objects = np.vstack([f.object_boxes + np.array([-c, -c, c, c]), _panels(f, layout)])
        place = self.placer.place(anchors.xy[shown], sizes[shown], radius,
                                  path.xy[path.in_front], objects, f.size)  # fmt: skip
        self.label_boxes = np.column_stack([place.corners, place.corners + sizes[shown]])
        self._draw_leaders(place, f.size, ortho)
        # the text quads are the same while the labels stay where they are
        texts = [t for t, s in zip(labels.texts, shown, strict=True) if s]
        key = (place.corners.tobytes(), tuple(texts), font, pad)
        if self._label_quads is None or self._label_quads[0] != key:
            color = overlays.rgba8(KEY_MARKER)
            out = [
                text_block(self.text.atlas, [hud.TextLine(text, color)], tuple(corner), font,
                           font + 2 * pad, pad, LABEL_PANEL).quads
                for text, corner in zip(texts, place.corners, strict=True)
            ]  # fmt: skip
            quads = np.vstack(out) if out else np.zeros((0, 12), np.float32)
            self._label_quads = (key, quads)
        return self._label_quads[1]

    def _draw_leaders(self, place: Placement, size: tuple[int, int], ortho: Any) -> None:
        if not place.leader.any():
            return
        h = size[1]
        flip = np.array([1.0, -1.0])
        a = place.leader_from[place.leader] * flip + [0, h]  # pixels, origin bottom left
        b = place.leader_to[place.leader] * flip + [0, h]
        verts, _ = geo.segment_vertices(a, b, 1.2, LEADER)
        self._leaders.write(verts)
        _u(self._line, "u_mvp").write(gl_bytes(ortho))
        self._leaders.draw()

    def _draw_cursor(
        self, f: OverlayFrame, g: SceneGeometry, layout: Layout, ortho: Any
    ) -> None:
        """The inset's cursor: a line at now and a dot on the first graphed object's s(t)."""
        if not g.infos:
            return
        unit = ortho @ hud.rect_matrix(layout.graph_rect())
        s_now = np.asarray(f.poses.s, dtype=np.float64).reshape(-1)
        k = first_graphed(g)
        first = g.infos[k]
        x = first.graph_x(f.t)
        y = float(np.clip(s_now[k] / first.length, 0.0, 1.0)) if first.length > 0 else 0.0
        if self._cursor is not None:
            _u(self._line, "u_mvp").write(gl_bytes(unit @ hud.rect_matrix((x, 0.0, 1.0, 1.0))))
            self._cursor.draw()
        if self._cursor_dot is not None:
            _u(self._sprite, "u_mvp").write(gl_bytes(unit @ hud.rect_matrix((x, y, 1.0, 1.0))))
            self._cursor_dot.draw()

    def release(self) -> None:
        pieces: list[Batch | None] = [self._axes, self._cursor, self._cursor_dot]
        release_all(pieces)
        self._leaders.release()
        self._panel.release()
        self._panel_vbo.release()
        self.text.release()
        self._inset.release()
        self._composite_vao.release()


def _straight_alpha(ctx: moderngl.Context) -> None:
    """Blending for straight-alpha colours; the separate alpha factors keep an opaque
    target opaque and build premultiplied colour over transparent black."""
    ctx.blend_func = (  # type: ignore[assignment]  # the stub types only the 2-tuple form
        moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
        moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA,
    )  # fmt: skip


def first_graphed(g: SceneGeometry) -> int:
    """Index of the first object with an s(t) curve (objects that never move have none;
    0 if none has one): the inset's title and cursor describe it."""
    return next((i for i, info in enumerate(g.infos) if info.graphed), 0)


def title_choices(g: SceneGeometry) -> list[str]:
    """The s(t) panel's title, most informative first (the widest that fits is shown)."""
    if not g.infos:
        return ["s(t)"]
    if g.graph_count > 1:
        n, total = g.graph_count, len(g.infos)
        count = f"{n} of {total} objects" if n < total else f"{n} objects"
        local = "   children: local s" if any(i.local and i.graphed for i in g.infos) else ""
        return [f"s(t) / L   {count}{local}", f"s(t) / L   {count}", "s(t) / L", "s(t)"]
    first = g.infos[first_graphed(g)]
    if first.local:  # a child's s runs along its path in its parent's space
        return [f"s(t) local   L = {first.length:.4g}", "s(t) local", "s(t)"]
    span = first.t_range[1] - first.t_range[0]
    pass_ = "   one pass" if first.loop != "once" else ""
    return [
        f"s(t)   L = {first.length:.4g}   T = {span:.4g} s{pass_}",
        f"s(t)   L = {first.length:.4g}   T = {span:.4g} s",
        f"s(t)   L = {first.length:.4g}",
        "s(t)",
    ]


def _panels(f: OverlayFrame, layout: Layout) -> NDArray[np.float64]:
    """(x0, y0, x1, y1) boxes, top-left origin, of the HUD's band and the s(t) inset
    where shown: key labels keep out from under them as from under the objects."""
    boxes = []
    if f.options.show_hud and layout.has_text:
        _, top, _, _ = layout.free_rect(True)
        boxes.append((0.0, 0.0, f.size[0] / 2.0, top))
    if f.options.show_graph:
        x, y, w, h = layout.graph_panel_rect()
        boxes.append((x, f.size[1] - y - h, x + w, f.size[1] - y))
    return np.array(boxes, dtype=np.float64).reshape(-1, 4)
