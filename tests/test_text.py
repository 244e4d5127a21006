"""The text room: glyphs drawn once into an atlas, lines as quads, one draw for all text.

Oracles: a numpy painter of the quads (the atlas' coverage, straight-alpha "over"), the
same quads drawn by the GPU, Pillow's own text widths.
"""

from __future__ import annotations

import moderngl
import numpy as np
import pytest
from glsupport import framebuffer, read_rgb

from viewer import geometry as geo
from viewer import hud
from viewer.shaderlib import get_program
from viewer.text import GlyphAtlas, TextBatch, text_block

SIZE = (320, 120)
BG = np.array([28.0, 31.0, 36.0])


def paint(atlas: GlyphAtlas, quads: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """CPU oracle: each quad's atlas texels blended over a plain background, in order."""
    img = np.tile(BG, (size[1], size[0], 1))
    aw, ah = atlas.size
    for x, y, w, h, u0, v0, u1, _, r, g, b, a in quads:
        tx, ty = round(u0 * aw), round(v0 * ah)
        if round((u1 - u0) * aw) != round(w):  # a panel: stretched from the solid block
            cov = np.full((int(h), int(w)), float(a))
        else:
            cov = atlas.image[ty : ty + int(h), tx : tx + int(w)] / 255.0 * a
        region = img[int(y) : int(y) + int(h), int(x) : int(x) + int(w)]
        c = cov[: region.shape[0], : region.shape[1], None]
        region[:] = np.array([r, g, b]) * 255.0 * c + region * (1.0 - c)
    return img


def test_lines_are_laid_out_once_and_repeatably() -> None:
    atlas = GlyphAtlas()
    lines = [hud.TextLine("t = 1.234 s"), hud.TextLine("error: boom", hud.ERROR_COLOR)]
    a = text_block(atlas, lines, (10, 10), 13, 17, 6)
    version = atlas.version
    b = text_block(atlas, lines, (10, 10), 13, 17, 6)
    np.testing.assert_array_equal(a.quads, b.quads)
    assert atlas.version == version  # no glyph drawn again
    # the panel fits the text: as wide as Pillow's own measure of the longest line
    width = max(hud.glyph_cache(13).line_width(line.text) for line in lines)
    assert a.box[2] == pytest.approx(width + 12, abs=1.0)
    img = paint(atlas, a.quads, SIZE)
    x0, y0, w, h = a.box
    outside = np.ones(img.shape[:2], bool)
    outside[int(y0) : int(y0 + h), int(x0) : int(x0 + w)] = False
    assert np.all(img[outside] == BG)
    red = (img[:, :, 0] > 200) & (img[:, :, 1] < 150)
    assert red[int(y0) + 6 + 17 : int(y0 + h)].sum() > 20  # the error line, in red


def test_a_tab_starts_an_aligned_second_column() -> None:
    atlas = GlyphAtlas()
    lines = [hud.TextLine("A\tfirst"), hud.TextLine("Shift+Right\tsecond")]
    block = text_block(atlas, lines, (0, 0), 13, 17, 4, panel=None)
    first_glyphs = []
    for row in (0, 1):
        q = block.quads[np.isclose(block.quads[:, 1], 4 + 17 * row, atol=1.0)]
        xs = np.sort(q[:, 0])
        gaps = np.diff(xs)
        first_glyphs.append(xs[int(np.argmax(gaps)) + 1])  # the second column's first glyph
    assert first_glyphs[0] == pytest.approx(first_glyphs[1], abs=1.0)


def test_the_gpu_draws_the_quads_as_the_oracle_paints_them(ctx: moderngl.Context) -> None:
    prog = get_program(ctx, "text.vert", "text.frag")
    corners = ctx.buffer(geo.HUD_CORNERS.tobytes())
    batch = TextBatch(ctx, prog, corners)
    fbo = framebuffer(ctx, SIZE)
    try:
        lines = [hud.TextLine("frame 399 / 1800"), hud.TextLine("dots: 5", hud.DIM_COLOR)]
        block = text_block(batch.atlas, lines, (12, 9), 14, 18, 6)
        fbo.use()
        ctx.viewport = (0, 0, *SIZE)
        fbo.clear(*(BG / 255.0), 1.0)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        prog["u_viewport"].value = SIZE  # type: ignore[index, union-attr]
        batch.draw([block.quads])
        got = read_rgb(fbo).astype(float)
        want = paint(batch.atlas, block.quads, SIZE)
        assert np.abs(got - want).max() <= 2.0
        assert np.abs(got - BG).max() > 100  # text is there
        assert batch.atlas_writes == 1
        batch.draw([block.quads])
        assert batch.atlas_writes == 1  # drawn again: nothing uploaded
    finally:
        batch.release()
        corners.release()
        ctx.screen.use() if ctx.screen is not None else None
