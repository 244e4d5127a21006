"""The heads-up display's pieces: text lines and colours, glyphs, the s(t) inset's geometry.

Text uses Pillow's built-in font (`ImageFont.load_default(size=...)`), the same on every
machine, so offscreen frames are repeatable. Each glyph is drawn by Pillow once
(`GlyphCache`) and packed into the text room's atlas (`viewer.text`).
"""

from __future__ import annotations

import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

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


def fit_title(choices: Sequence[str], width: float, font_size: int) -> str:
    """The first (longest, most informative) of `choices` whose text fits `width` pixels
    (the graph's width); the last one if none does."""
    cache = glyph_cache(font_size)
    for text in choices:
        if cache.line_width(text) <= width:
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
