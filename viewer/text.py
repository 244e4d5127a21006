"""Text as instanced quads from one glyph atlas: the HUD, key labels, titles and help.

Every glyph of every font size in use is drawn once with Pillow (through
`hud.GlyphCache`) into one coverage atlas (`GlyphAtlas`, pure numpy); a line of text
becomes one quad per glyph, cached per (text, size). Per frame the renderer only gathers
quads (`TextBlock`s) and draws them all in one instanced call (`TextBatch`): no text is
rasterised and no texture is written unless a glyph is new.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import moderngl
import numpy as np
from numpy.typing import NDArray

from viewer import hud

F32 = NDArray[np.float32]
QUAD_FLOATS = 12  # x, y, w, h (pixels, top-left origin), u0, v0, u1, v1, r, g, b, a
TEXT_FORMAT = "4f 4f 4f/i"
TEXT_ATTRS = ("in_rect", "in_uv", "in_color")
ATLAS_SIZE = (1024, 1024)
SOLID = 4  # a solid SOLID x SOLID block in the atlas' corner: panels and leader boxes
LINE_CACHE = 4096  # laid-out lines kept (a HUD makes a few new ones a frame)
TAB_GAP = 16  # pixels between a tab's two columns


@dataclass
class _Shelf:
    y: int
    height: int
    x: int = 0


@dataclass
class GlyphAtlas:
    """Coverage (alpha) of glyphs, packed on shelves; `version` counts changes."""

    size: tuple[int, int] = ATLAS_SIZE
    image: NDArray[np.uint8] = field(init=False)
    version: int = field(default=0, init=False)
    _where: dict[tuple[int, str], tuple[int, int, int, int, float]] = field(
        default_factory=dict, init=False
    )
    _shelves: list[_Shelf] = field(default_factory=list, init=False)
    _lines: dict[tuple[str, int], tuple[F32, float]] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        w, h = self.size
        self.image = np.zeros((h, w), np.uint8)
        self.image[:SOLID, :SOLID] = 255
        self._shelves.append(_Shelf(0, SOLID, SOLID + 1))
        self.version = 1

    def glyph(self, font_size: int, ch: str) -> tuple[int, int, int, int, float]:
        """(x, y, w, h) of the glyph in the atlas and its advance, packed on first use."""
        key = (font_size, ch)
        got = self._where.get(key)
        if got is None:
            mask, advance = hud.glyph_cache(font_size).glyph(ch)
            x, y = self._place(mask.shape[1], mask.shape[0])
            self.image[y : y + mask.shape[0], x : x + mask.shape[1]] = mask
            got = self._where[key] = (x, y, mask.shape[1], mask.shape[0], advance)
            self.version += 1
        return got

    def _place(self, w: int, h: int) -> tuple[int, int]:
        aw, ah = self.size
        for shelf in self._shelves:
            if shelf.height >= h and shelf.x + w <= aw:
                x, shelf.x = shelf.x, shelf.x + w + 1
                return x, shelf.y
        top = self._shelves[-1].y + self._shelves[-1].height + 1
        if top + h > ah or w > aw:
            raise RuntimeError("glyph atlas is full (too many font sizes in use)")
        self._shelves.append(_Shelf(top, h, w + 1))
        return 0, top

    def line(self, text: str, font_size: int) -> tuple[F32, float]:
        """(K, 8) quads (x, y, w, h, u0, v0, u1, v1) of one line at the origin and its
        width, cached: a HUD line that did not change costs a dictionary look-up."""
        key = (text, font_size)
        got = self._lines.get(key)
        if got is None:
            if len(self._lines) > LINE_CACHE:
                self._lines.clear()
            got = self._lines[key] = self._layout(text, font_size)
        return got

    def _layout(self, text: str, font_size: int) -> tuple[F32, float]:
        rows = []
        pen = 0.0
        for ch in text:
            x, y, w, h, advance = self.glyph(font_size, ch)
            if not ch.isspace():
                rows.append((float(round(pen)), 0.0, w, h, *self.uv(x, y, w, h)))
            pen += advance
        quads = np.array(rows, np.float32).reshape(-1, 8)
        quads.flags.writeable = False
        return quads, pen

    def uv(self, x: float, y: float, w: float, h: float) -> tuple[float, float, float, float]:
        aw, ah = self.size
        return x / aw, y / ah, (x + w) / aw, (y + h) / ah

    @property
    def solid_uv(self) -> tuple[float, float, float, float]:
        """Texture coordinates inside the solid block (coverage 1 everywhere)."""
        return self.uv(1.0, 1.0, 2.0, 2.0)


def _rgba(color: Sequence[float]) -> tuple[float, float, float, float]:
    """A 0..255 HUD colour as 0..1 floats."""
    r, g, b, a = (float(c) / 255.0 for c in color)
    return r, g, b, a


@dataclass(frozen=True)
class TextBlock:
    """A panel of text lines laid out in pixels: its quads and its box."""

    quads: F32  # (N, 12)
    box: tuple[float, float, float, float]  # x, y, w, h of the panel, top-left origin

    @property
    def empty(self) -> bool:
        return len(self.quads) == 0


def text_block(
    atlas: GlyphAtlas,
    lines: Sequence[hud.TextLine],
    origin: tuple[float, float],
    font_size: int,
    line_step: int,
    pad: int,
    panel: hud.RGBA | None = hud.PANEL_COLOR,
) -> TextBlock:
    """Lines of text at `origin` (the panel's top-left pixel), a panel behind them when
    `panel` is a colour. A tab starts a second column, aligned across the lines."""
    ox, oy = float(round(origin[0])), float(round(origin[1]))
    split = [line.text.split("\t", 1) for line in lines]
    firsts = [atlas.line(parts[0], font_size) for parts in split]
    tabbed = [w for (_, w), parts in zip(firsts, split, strict=True) if len(parts) == 2]
    tab_x = round(max(tabbed) + TAB_GAP) if tabbed else 0
    parts_out: list[F32] = []
    width = 0.0
    for i, (line, parts) in enumerate(zip(lines, split, strict=True)):
        y = oy + pad + i * line_step
        color = _rgba(line.color)
        pieces = [(firsts[i], 0.0)]
        if len(parts) == 2:
            pieces.append((atlas.line(parts[1], font_size), float(tab_x)))
        for (quads, w), dx in pieces:
            width = max(width, dx + w)
            if len(quads):
                q = np.empty((len(quads), QUAD_FLOATS), np.float32)
                q[:, :8] = quads
                q[:, 0] += ox + pad + dx
                q[:, 1] += y
                q[:, 8:] = color
                parts_out.append(q)
    box = (ox, oy, float(np.ceil(width)) + 2 * pad, float(len(lines) * line_step + 2 * pad))
    if not lines:
        return TextBlock(np.zeros((0, QUAD_FLOATS), np.float32), (ox, oy, 0.0, 0.0))
    if panel is not None and panel[3] > 0:
        parts_out.insert(0, solid_quad(atlas, box, panel))
    quads = np.vstack(parts_out) if parts_out else np.zeros((0, QUAD_FLOATS), np.float32)
    return TextBlock(quads, box)


def solid_quad(
    atlas: GlyphAtlas, box: tuple[float, float, float, float], color: hud.RGBA
) -> F32:
    """One filled rectangle (a panel) as a (1, 12) quad."""
    q = np.empty((1, QUAD_FLOATS), np.float32)
    q[0, :4] = box
    q[0, 4:8] = atlas.solid_uv
    q[0, 8:] = _rgba(color)
    return q


class TextBatch:
    """The GPU side: the atlas texture and one instance buffer, drawn in one call."""

    def __init__(self, ctx: moderngl.Context, prog: moderngl.Program, corners: moderngl.Buffer):
        self.ctx = ctx
        self.atlas = GlyphAtlas()
        self.texture = ctx.texture(self.atlas.size, 1)
        self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._uploaded = 0
        self.atlas_writes = 0
        self._prog = prog
        self._corners = corners
        self._capacity = 0
        self._buffer: moderngl.Buffer | None = None
        self._vao: moderngl.VertexArray | None = None
        self._grow(4096)

    def _grow(self, quads: int) -> None:
        if self._vao is not None and self._buffer is not None:
            self._vao.release()
            self._buffer.release()
        self._capacity = quads
        self._buffer = self.ctx.buffer(reserve=quads * QUAD_FLOATS * 4)
        self._vao = self.ctx.vertex_array(
            self._prog,
            [(self._corners, "2f", "in_corner"), (self._buffer, TEXT_FORMAT, *TEXT_ATTRS)],
        )

    def upload_atlas(self) -> None:
        """Write the atlas texture if glyphs were added since the last upload."""
        if self.atlas.version != self._uploaded:
            self.texture.write(self.atlas.image.tobytes())
            self._uploaded = self.atlas.version
            self.atlas_writes += 1

    def draw(self, blocks: Sequence[F32]) -> None:
        """Draw quads (panels and glyphs, in order) in one instanced call."""
        parts = [b for b in blocks if len(b)]
        if not parts:
            return
        quads = np.vstack(parts) if len(parts) > 1 else parts[0]
        if len(quads) > self._capacity:
            self._grow(2 * len(quads))  # rare: only a text longer than any before
        self.upload_atlas()
        assert self._buffer is not None and self._vao is not None
        self._buffer.write(np.ascontiguousarray(quads, np.float32).tobytes())
        self.texture.use(0)
        self._vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=len(quads))

    def release(self) -> None:
        if self._vao is not None and self._buffer is not None:
            self._vao.release()
            self._buffer.release()
        self.texture.release()
