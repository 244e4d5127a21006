"""The s(t) inset and the HUD text on real frames: the title belongs to the graph panel
(same rectangle, aligned with the axes), text blends like the shader expects.

Oracles: pixel rectangles found in rendered frames, the float "over" formula.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, framebuffer, load
from hypothesis import given
from hypothesis import strategies as st

from viewer import hud
from viewer.camera import OrbitCamera
from viewer.options import ViewOptions
from viewer.renderer import Renderer

pytestmark = pytest.mark.usefixtures("no_gl_error")

GRAPH_ONLY = {**NOTHING, "show_graph": True}


def render(ctx: moderngl.Context, scene: Any, size: tuple[int, int], t: float = 13.3) -> Any:
    fbo = framebuffer(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    try:
        r.render(fbo, t, OrbitCamera.from_scene(scene.camera), ViewOptions(**GRAPH_ONLY))
        img = np.frombuffer(fbo.read(components=3), np.uint8).reshape(size[1], size[0], 3)
    finally:
        r.release()
        _spare(ctx).use()  # never release the bound framebuffer (moderngl re-binds it)
        fbo.release()
    return img[::-1].astype(int)


_SPARE: dict[int, moderngl.Framebuffer] = {}


def _spare(ctx: moderngl.Context) -> moderngl.Framebuffer:
    if id(ctx) not in _SPARE:
        _SPARE[id(ctx)] = framebuffer(ctx, (4, 4))
    return _SPARE[id(ctx)]


def lecture() -> Any:
    return load("lecture.toml")


@pytest.mark.parametrize("size", [(1280, 720), (640, 360), (320, 240)])
def test_graph_title_is_inside_one_panel_aligned_with_the_axes(ctx, size) -> None:
    """Before: the title had a box of its own, narrower than the panel and offset from it."""
    img = render(ctx, lecture(), size)
    bg = np.rint(np.array(ViewOptions().background) * 255)
    drawn = np.abs(img - bg).max(axis=2) > 3
    ys, xs = np.nonzero(drawn)
    y0, y1, x0, x1 = ys.min(), ys.max(), xs.min(), xs.max()
    # everything drawn is one solid rectangle: background shows nowhere inside its bounding
    # box (but where anti-aliased text edges pass through its colour: a few pixels a row)
    box = drawn[y0 : y1 + 1, x0 : x1 + 1]
    assert (~box).mean(axis=1).max() < 0.1
    assert box[[0, -1]].all() and box[:, [0, -1]].all()  # a panel edge all round
    # the rectangle is the panel the layout promises (origin bottom left there)
    px, py, pw, ph = hud.graph_panel_rect(size)
    assert (x0, x1 + 1) == pytest.approx((px, px + pw), abs=1)
    assert (y0, y1 + 1) == pytest.approx((size[1] - py - ph, size[1] - py), abs=1)
    # the title's text sits in the band above the axes, starting at the left axis
    gx, gy, _, gh = hud.graph_rect(size)
    top_of_axes = int(size[1] - (gy + gh))
    band = img[y0:top_of_axes, x0 : x1 + 1]
    ink = band.max(axis=2) > 90
    assert ink.sum() > 30, "the title is drawn"
    cols = np.nonzero(ink.any(axis=0))[0] + x0
    assert abs(cols.min() - gx) <= 2.5  # glyph side bearing
    assert cols.max() < x1 - 2  # fits inside the panel


def test_title_says_what_the_graph_shows() -> None:
    r_scene = lecture()
    choices = []
    for size in ((1280, 720), (320, 240)):
        w = hud.graph_rect(size)[2]
        length = r_scene.objects[0].arclength.length
        full = f"s(t)   L = {length:.4g}   T = 60 s"
        fitted = hud.fit_title([full, "s(t)"], w, 13)
        choices.append(fitted)
    assert choices[0].startswith("s(t)   L = 41.99")
    assert choices[1] == "s(t)"  # 106 px: the short form


@given(
    st.tuples(*[st.integers(0, 255) for _ in range(3)]),
    st.tuples(*[st.integers(0, 255) for _ in range(4)]),
    st.integers(0, 255),
)
def test_text_over_panel_is_straight_alpha_over(color, panel, a) -> None:
    """draw_text_image's integer blend = the float "over" for straight alpha, within 1."""
    out = hud._over(
        np.array(color, dtype=np.uint32),
        np.array([[a]], dtype=np.uint32),
        np.array(panel, dtype=np.uint32),
    )[0, 0].astype(float)
    ca, pa = a / 255.0, panel[3] / 255.0
    alpha = ca + pa * (1 - ca)
    assert out[3] == pytest.approx(255 * alpha, abs=0.51)
    if alpha > 0:
        rgb = (np.array(color) * ca + np.array(panel[:3]) * pa * (1 - ca)) / alpha
        np.testing.assert_allclose(out[:3], rgb, atol=0.51)
    else:
        np.testing.assert_array_equal(out[:3], 0)


def _hud_only(ctx: moderngl.Context, scene: Any, **opt: Any) -> Any:
    size = (1280, 720)
    fbo = framebuffer(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    try:
        show = {**GRAPH_ONLY, "show_graph": False, "show_hud": True, **opt}
        r.render(fbo, 13.3, OrbitCamera.from_scene(scene.camera), ViewOptions(**show))
        img = np.frombuffer(fbo.read(components=3), np.uint8).reshape(size[1], size[0], 3)
        lines = [x.text for x in r._hud_lines(13.3, scene.evaluate(13.3), ViewOptions(**show))]
    finally:
        r.release()
        _spare(ctx).use()
        fbo.release()
    return img[::-1].astype(int), lines


@pytest.mark.parametrize("mode", ["arclength", "parameter"])
def test_hud_legend_explains_the_ticks_in_their_own_colour(ctx, mode) -> None:
    """Before: one grey line "ticks: equal u"; nothing said which marks were which."""
    from viewer import renderer as rmod

    img, lines = _hud_only(ctx, lecture(), tick_mode=mode, show_ticks=True)
    hud_px = img[:260, :800]  # the HUD panel, top left
    want = np.rint(np.array(rmod.TICK_COLORS[mode][:3]) * 255)
    ink = np.abs(hud_px - want).max(axis=2) < 30
    assert ink.sum() > 80, "a legend line in the tick colour"
    text = " ".join(lines)
    assert ("arc length" in text) if mode == "arclength" else ("equal steps of u" in text)
    # the other mode's colour is not in the HUD (magenta only where it explains magenta)
    other = "parameter" if mode == "arclength" else "arclength"
    if other == "parameter":
        oc = np.rint(np.array(rmod.TICK_COLORS[other][:3]) * 255)
        assert (np.abs(hud_px - oc).max(axis=2) < 30).sum() < 5


def test_hud_legend_for_dots_and_markers_follows_what_is_shown(ctx) -> None:
    from viewer import renderer as rmod

    scene = lecture()
    img, lines = _hud_only(ctx, scene, show_spacing=True, show_polygon=True)
    dots = np.rint(np.array(rmod.SPACING_DOT[:3]) * 255)
    assert (np.abs(img[:260, :800] - dots).max(axis=2) < 30).sum() > 80
    assert any(x.startswith("dots: the object at every frame (30 fps)") for x in lines)
    assert "keys: yellow discs" in lines  # Catmull-Rom: every marker is a key
    _, bez = _hud_only(ctx, scene.with_options(spline="bezier"), show_polygon=True)
    assert any("handles: blue diamonds" in x for x in bez)
    _, none = _hud_only(ctx, scene, show_polygon=False, show_spacing=False, show_ticks=False)
    assert not any(x.startswith(("dots:", "keys:", "ticks:")) for x in none)


def test_every_key_on_screen_is_labelled_with_its_number_and_time(ctx) -> None:
    """Before: keys were bare discs; which one is reached when had to be looked up."""
    from viewer import renderer as rmod

    scene = lecture()
    size = (640, 360)
    cam = OrbitCamera.from_scene(scene.camera)
    fbo = framebuffer(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    try:
        show = {**GRAPH_ONLY, "show_graph": False}
        imgs = {}
        for polygon in (True, False):
            r.render(fbo, 13.3, cam, ViewOptions(**{**show, "show_polygon": polygon}))
            raw = np.frombuffer(fbo.read(components=3), np.uint8).reshape(size[1], size[0], 3)
            imgs[polygon] = raw[::-1].astype(int)
        texts = [layer._lines[0].text for layer in r._labels]  # type: ignore[index]
    finally:
        r.release()
        _spare(ctx).use()
        fbo.release()
    times = scene.objects[0].key_times
    assert texts == [f"P{k + 1}  {t:g} s" for k, t in enumerate(times)]
    keys = np.asarray(scene.objects[0].curve.keys)
    w, h = size
    clip = np.column_stack([keys, np.ones(len(keys))]) @ cam.view_projection(w / h).T
    px = (clip[:, 0] / clip[:, 3] + 1) / 2 * w
    py = (1 - clip[:, 1] / clip[:, 3]) / 2 * h
    want = np.rint(np.array(rmod.KEY_MARKER[:3]) * 255)
    text_px = np.abs(imgs[True] - want).max(axis=2) < 60
    ys, xs = np.nonzero(text_px)
    for x, y in zip(px, py, strict=True):
        if not (10 < x < w - 60 and 30 < y < h):
            continue
        # yellow text up and to the right of the marker, clear of the marker disc itself
        near = (xs > x + 9) & (xs < x + 90) & (ys > y - 30) & (ys < y)
        assert near.sum() > 15, f"no label by the key at ({x:.0f}, {y:.0f})"
    # labels go with the markers
    no_poly = np.abs(imgs[False] - want).max(axis=2) < 60
    assert no_poly.sum() < 0.05 * text_px.sum()


def test_keys_at_one_point_share_one_label(ctx) -> None:
    """A closed path's first and last key coincide: one label names both (before the
    fix the second label was drawn exactly over the first)."""
    scene = load("nurbs_circle.toml")
    keys = np.asarray(scene.objects[0].curve.keys)
    assert np.allclose(keys[0], keys[-1])
    r = Renderer(ctx, scene, (320, 240), samples=0)
    try:
        texts = [layer._lines[0].text for layer in r._labels]  # type: ignore[index]
    finally:
        r.release()
        _spare(ctx).use()
    n = len(keys)
    times = scene.objects[0].key_times
    assert len(texts) == n - 1
    assert texts[0] == f"P1  {times[0]:g} s, P{n}  {times[-1]:g} s"
