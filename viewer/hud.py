"""The heads-up display: text drawn with Pillow into a texture, and the s(t) inset graph.

Text uses Pillow's built-in font (`ImageFont.load_default(size=...)`), the same on every
machine, so offscreen frames are repeatable. A `TextLayer` owns one texture of fixed size
and rewrites it in place only when its text changes.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import moderngl
import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image, ImageDraw, ImageFont

RGBA = tuple[int, int, int, int]
TEXT_COLOR: RGBA = (235, 235, 235, 255)
DIM_COLOR: RGBA = (170, 175, 185, 255)
ERROR_COLOR: RGBA = (255, 110, 100, 255)
STATUS_COLOR: RGBA = (140, 220, 255, 255)
PANEL_COLOR: RGBA = (10, 12, 16, 170)
HELP_PANEL_COLOR: RGBA = (10, 12, 16, 238)


_MISSING_PROBE = "\uffff"  # a non-character: every font draws its "missing glyph" box


@dataclass(frozen=True)
class TextLine:
    """One line of HUD text and its colour."""

    text: str
    color: RGBA = TEXT_COLOR


@lru_cache(maxsize=8)
def font(size: int) -> ImageFont.FreeTypeFont:
    """Pillow's default font at `size` pixels (cached); needs Pillow built with FreeType."""
    f = ImageFont.load_default(size=size)
    if not isinstance(f, ImageFont.FreeTypeFont):
        raise RuntimeError("Pillow was built without FreeType; the HUD needs a scalable font")
    return f


class GlyphCache:
    """Glyph alpha masks of one font size, rendered once by Pillow, pasted with numpy.

    Pillow's text rendering costs ~2 ms a line on this machine, too slow to redo the HUD
    every frame; pasting cached glyphs is ~50x faster and gives identical pixels each time.
    Kerning is ignored (the HUD is a few short lines of numbers).
    """

    def __init__(self, font_size: int) -> None:
        self.font = font(font_size)
        ascent, descent = self.font.getmetrics()
        self.height = int(ascent + descent)
        self._glyphs: dict[str, tuple[NDArray[np.uint8], float]] = {}

    def _render(self, ch: str) -> tuple[NDArray[np.uint8], float]:
        advance = float(self.font.getlength(ch))
        img = Image.new("L", (int(np.ceil(advance)) + 4, self.height), 0)
        ImageDraw.Draw(img).text((0, 0), ch, font=self.font, fill=255)
        return np.asarray(img, dtype=np.uint8), advance

    def glyph(self, ch: str) -> tuple[NDArray[np.uint8], float]:
        """(alpha mask (height, w), advance in pixels) of one character. A character the
        font lacks (its "missing" box) is drawn as its unaccented base letter ("é" as
        "e", so "Bézier" reads "Bezier"), or "?" if it has none."""
        g = self._glyphs.get(ch)
        if g is None:
            g = self._render(ch)
            if ch not in _MISSING_PROBE and not ch.isspace() and self._is_missing(g):
                base = unicodedata.normalize("NFKD", ch)[:1]
                g = self.glyph(base) if base and base != ch and base.isascii() else self.glyph("?")
            self._glyphs[ch] = g
        return g

    def _is_missing(self, g: tuple[NDArray[np.uint8], float]) -> bool:
        probe = self._glyphs.get(_MISSING_PROBE)
        if probe is None:
            probe = self._glyphs[_MISSING_PROBE] = self._render(_MISSING_PROBE)
        return g[0].shape == probe[0].shape and bool(np.array_equal(g[0], probe[0]))

    def line_width(self, text: str) -> int:
        return int(np.ceil(sum(self.glyph(c)[1] for c in text)))

    def paste(self, alpha: NDArray[np.uint8], text: str, x: int, y: int) -> None:
        """Draw `text` into the coverage image `alpha` with its top left at (x, y)."""
        h, w = alpha.shape
        pen = float(x)
        for ch in text:
            mask, advance = self.glyph(ch)
            x0 = round(pen)
            pen += advance
            if ch == " " or x0 >= w:
                continue
            mh, mw = mask.shape
            x1, y1 = min(x0 + mw, w), min(y + mh, h)
            if x1 <= x0 or y1 <= y:
                continue
            region = alpha[y:y1, x0:x1]
            np.maximum(region, mask[: y1 - y, : x1 - x0], out=region)


@lru_cache(maxsize=8)
def glyph_cache(font_size: int) -> GlyphCache:
    """The shared glyph cache of one font size."""
    return GlyphCache(font_size)


@lru_cache(maxsize=512)
def text_alpha(text: str, font_size: int) -> NDArray[np.uint8]:
    """Coverage (glyph height, text width) of one line, cached: HUD lines that did not
    change since the last frame cost nothing to redraw."""
    cache = glyph_cache(font_size)
    alpha = np.zeros((cache.height, max(cache.line_width(text), 1) + 4), dtype=np.uint8)
    cache.paste(alpha, text, 0, 0)
    alpha.flags.writeable = False
    return alpha


def _line_alphas(lines: Sequence[TextLine], font_size: int) -> list[NDArray[np.uint8]]:
    """Coverage of every line; a tab starts a second column, aligned across all lines."""
    split = [line.text.split("\t", 1) for line in lines]
    lefts = [text_alpha(parts[0], font_size) for parts in split]
    tabbed = [len(parts) == 2 for parts in split]
    if not any(tabbed):
        return lefts
    tab_x = max(a.shape[1] for a, t in zip(lefts, tabbed, strict=True) if t) + 16
    out: list[NDArray[np.uint8]] = []
    for parts, left in zip(split, lefts, strict=True):
        if len(parts) == 1:
            out.append(left)
            continue
        right = text_alpha(parts[1], font_size)
        both = np.zeros((left.shape[0], tab_x + right.shape[1]), dtype=np.uint8)
        both[:, : left.shape[1]] = left
        both[:, tab_x:] = right
        out.append(both)
    return out


def panel_size(lines: Sequence[TextLine], font_size: int = 15, pad: int = 8) -> tuple[int, int]:
    """(width, height) in pixels of the panel `draw_text_image` draws for these lines."""
    if not lines:
        return 0, 0
    width = max(a.shape[1] - 4 for a in _line_alphas(lines, font_size))
    return width + 2 * pad, (font_size + 4) * len(lines) + 2 * pad - 4


def draw_text_image(
    lines: Sequence[TextLine],
    size: tuple[int, int],
    font_size: int = 15,
    pad: int = 8,
    panel_color: RGBA = PANEL_COLOR,
) -> NDArray[np.uint8]:
    """An (H, W, 4) RGBA image: a translucent panel fitted to the text, text on top.

    A tab in a line starts a second column (aligned across the lines). Everything outside
    the panel is fully transparent; lines that do not fit are cut.
    """
    w, h = size
    out = np.zeros((h, w, 4), dtype=np.uint8)
    if not lines:
        return out
    step = font_size + 4
    pw, ph = panel_size(lines, font_size, pad)
    panel_w, panel_h = min(w, pw), min(h, ph)
    panel = np.asarray(panel_color, dtype=np.uint32)
    out[:panel_h, :panel_w] = panel_color
    for i, (line, alpha) in enumerate(zip(lines, _line_alphas(lines, font_size), strict=True)):
        y = pad + i * step
        if y >= panel_h:
            break
        y1 = min(y + alpha.shape[0], panel_h)
        x1 = min(pad + alpha.shape[1], panel_w)
        if x1 <= pad:
            continue
        if "\t" in line.text:  # columns depend on the other lines: not cached
            a = alpha[: y1 - y, : x1 - pad].astype(np.uint32)
            out[y:y1, pad:x1] = _over(np.asarray(line.color[:3], dtype=np.uint32), a, panel)
        else:
            rgba = _line_image(line.text, font_size, line.color, tuple(panel_color))
            out[y:y1, pad:x1] = rgba[: y1 - y, : x1 - pad]
    return out


@lru_cache(maxsize=512)
def _line_image(text: str, font_size: int, color: RGBA, panel_color: RGBA) -> NDArray[np.uint8]:
    """One line's text over the panel colour, cached: a HUD line that did not change since
    the last frame (most of them) costs a copy, not a blend."""
    a = text_alpha(text, font_size).astype(np.uint32)
    img: NDArray[np.uint8] = _over(
        np.asarray(color[:3], dtype=np.uint32), a, np.asarray(panel_color, dtype=np.uint32)
    )
    img.flags.writeable = False
    return img


def _over(color: NDArray[np.uint32], a: NDArray[np.uint32], panel: NDArray[np.uint32]) -> Any:
    """Text of `color` with coverage `a` (0..255) over the RGBA `panel`, straight (not
    premultiplied) alpha as the HUD shader blends it, in integers (same on every machine).
    A transparent panel gives the text colour itself with alpha = coverage."""
    pa = panel[3]
    wa = a * 255  # text weight, scaled by 255
    wp = pa * (255 - a)  # panel weight
    total = wa + wp  # output alpha * 255
    safe = np.maximum(total, 1)
    rgb = (color[None, None, :] * wa[:, :, None] + panel[None, None, :3] * wp[:, :, None]) + (
        safe[:, :, None] // 2
    )
    rgb = np.where(total[:, :, None] > 0, rgb // safe[:, :, None], 0)
    alpha = (total + 127) // 255
    return np.concatenate([rgb, alpha[:, :, None]], axis=2).astype(np.uint8)


class TextLayer:
    """A fixed-size RGBA texture holding rendered text, rewritten only on change."""

    def __init__(
        self,
        ctx: moderngl.Context,
        size: tuple[int, int],
        font_size: int = 15,
        panel_color: RGBA = PANEL_COLOR,
    ):
        self.size = size
        self.panel_color = panel_color
        self.font_size = font_size
        self.texture = ctx.texture(size, 4)
        self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._lines: tuple[TextLine, ...] | None = None
        self.writes = 0
        self.content_size = (0, 0)  # the visible panel, <= size

    def set_lines(self, lines: Sequence[TextLine]) -> bool:
        """Show `lines`; re-renders and uploads only if they differ. Returns True if written."""
        key = tuple(lines)
        if key == self._lines:
            return False
        self._lines = key
        pw, ph = panel_size(key, self.font_size)
        self.content_size = (min(pw, self.size[0]), min(ph, self.size[1]))
        if self.content_size[0] > 0 and self.content_size[1] > 0:
            # only the panel's pixels are uploaded and drawn (see `uv_scale`)
            img = draw_text_image(key, self.content_size, self.font_size, 8, self.panel_color)
            self.texture.write(img.tobytes(), viewport=(0, 0, *self.content_size))
        self.writes += 1
        return True

    def set_font_size(self, size: int) -> None:
        """Change the text size; the next `set_lines` re-renders."""
        if size != self.font_size:
            self.font_size = size
            self._lines = None

    @property
    def empty(self) -> bool:
        return not self._lines or min(self.content_size) <= 0

    @property
    def uv_scale(self) -> tuple[float, float]:
        """The part of the texture the current panel fills."""
        return self.content_size[0] / self.size[0], self.content_size[1] / self.size[1]

    def release(self) -> None:
        self.texture.release()


def font_size_for(height: int) -> int:
    """HUD text size for a framebuffer height: smaller text in small frames."""
    return 15 if height >= 540 else 13 if height >= 360 else 11


def help_text(help_lines: Sequence[tuple[str, str]]) -> list[TextLine]:
    """The help overlay's lines from a (key, description) table."""
    if not help_lines:
        return [TextLine("Help"), TextLine("(no hotkeys given)", DIM_COLOR)]
    out = [TextLine("Hotkeys", STATUS_COLOR)]
    out += [TextLine(f"{k}\t{d}") for k, d in help_lines]
    return out


def graph_points(t: ArrayLike, s: ArrayLike) -> NDArray[np.float64]:
    """s(t) samples mapped into the unit square: x = time fraction, y = distance fraction.

    The inset graph is drawn from these with a model matrix that places the unit square in
    pixels, so a window resize changes only a uniform.
    """
    tt = np.asarray(t, dtype=np.float64).reshape(-1)
    ss = np.asarray(s, dtype=np.float64).reshape(-1)
    if tt.shape != ss.shape or len(tt) < 2:
        raise ValueError(f"graph needs matching t and s arrays of >= 2 samples, got {tt.shape}")
    t0, t1 = float(tt.min()), float(tt.max())
    smax = float(np.max(np.abs(ss)))
    x = (tt - t0) / (t1 - t0) if t1 > t0 else np.zeros_like(tt)
    y = ss / smax if smax > 0.0 else np.zeros_like(ss)
    return np.column_stack([x, y, np.zeros_like(x)])


def graph_rect(viewport: tuple[int, int]) -> tuple[float, float, float, float]:
    """(x, y, w, h) of the inset graph in pixels, origin bottom left: the bottom-right
    corner, sized with the frame (`viewer.layout`)."""
    from viewer.layout import Layout

    return Layout((int(viewport[0]), int(viewport[1]))).graph_rect()


def graph_panel_rect(viewport: tuple[int, int]) -> tuple[float, float, float, float]:
    """(x, y, w, h), origin bottom left, of the panel behind the inset graph (axes,
    padding and the title band)."""
    from viewer.layout import Layout

    return Layout((int(viewport[0]), int(viewport[1]))).graph_panel_rect()


def fit_title(choices: Sequence[str], width: float, font_size: int, pad: int = 8) -> str:
    """The first (longest, most informative) of `choices` whose text fits `width` pixels
    (the graph's width); the last one if none does."""
    for text in choices:
        if panel_size([TextLine(text)], font_size, pad)[0] - 2 * pad <= width:
            return text
    return choices[-1] if choices else ""


def ortho_pixels(viewport: tuple[int, int]) -> NDArray[np.float64]:
    """Pixels (origin bottom left, y up) → clip space, for column vectors."""
    w, h = viewport
    m = np.eye(4)
    m[0, 0], m[1, 1] = 2.0 / w, 2.0 / h
    m[0, 3], m[1, 3] = -1.0, -1.0
    m[2, 2] = -1.0
    return m


def rect_matrix(rect: tuple[float, float, float, float]) -> NDArray[np.float64]:
    """Unit square → the pixel rectangle (x, y, w, h)."""
    x, y, w, h = rect
    m = np.eye(4)
    m[0, 0], m[1, 1] = w, h
    m[0, 3], m[1, 3] = x, y
    return m
