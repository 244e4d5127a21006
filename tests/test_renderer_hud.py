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


def _hud_only(ctx: moderngl.Context, scene: Any, **opt: Any) -> Any:
    size = (1280, 720)
    fbo = framebuffer(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    try:
        show = {**GRAPH_ONLY, "show_graph": False, "show_hud": True, "hud_mode": "full", **opt}
        r.render(fbo, 13.3, OrbitCamera.from_scene(scene.camera), ViewOptions(**show))
        img = np.frombuffer(fbo.read(components=3), np.uint8).reshape(size[1], size[0], 3)
        lines = [x.text for x in r.hud_lines(13.3, scene.evaluate(13.3), ViewOptions(**show))]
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
    img, lines = _hud_only(ctx, scene, show_spacing=True, show_polygon=True, show_keys=True)
    dots = np.rint(np.array(rmod.SPACING_DOT[:3]) * 255)
    assert (np.abs(img[:260, :800] - dots).max(axis=2) < 30).sum() > 80
    assert any(x.startswith("dots: every ") and "(30 fps)" in x for x in lines)
    assert "keys: yellow discs" in lines  # Catmull-Rom: every marker is a key
    _, bez = _hud_only(ctx, scene.with_options(spline="bezier"), show_polygon=True)
    _, no_keys = _hud_only(ctx, scene, show_keys=False)
    assert "keys: yellow discs" not in no_keys
    assert any("handles: blue diamonds" in x for x in bez)
    _, none = _hud_only(ctx, scene, show_polygon=False, show_spacing=False, show_ticks=False,
                        show_keys=False)
    assert not any(x.startswith(("dots:", "keys:", "ticks:")) for x in none)


def _frames(ctx, scene, size, t, cam, *layers):
    """Frames of `scene` at t, one per set of layers shown, and the renderer's label and
    object boxes of the last (pixels, top-left origin)."""
    fbo = framebuffer(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    try:
        imgs = []
        for show in layers:
            r.render(fbo, t, cam, ViewOptions(**{**NOTHING, **show}))
            raw = np.frombuffer(fbo.read(components=3), np.uint8).reshape(size[1], size[0], 3)
            imgs.append(raw[::-1].astype(int))
        texts = list(r.geometry.labels.texts)
        boxes = r.label_boxes.copy()
    finally:
        r.release()
        _spare(ctx).use()
        fbo.release()
    return imgs, texts, boxes


def test_every_key_on_screen_is_labelled_with_its_number_and_time(ctx) -> None:
    """Before: keys were bare discs; which one is reached when had to be looked up."""
    from viewer import renderer as rmod

    scene = lecture()
    size = (640, 360)
    cam = OrbitCamera.from_scene(scene.camera)
    (off, on), texts, boxes = _frames(ctx, scene, size, 13.3, cam, {}, {"show_keys": True})
    times = scene.objects[0].key_times
    assert texts == [f"P{k + 1}  {t:g} s" for k, t in enumerate(times)]
    keys = project_to_px(cam, np.asarray(scene.objects[0].curve.keys), size)
    assert len(boxes) == len(keys)  # every key is in front of the camera here
    want = np.rint(np.array(rmod.KEY_MARKER[:3]) * 255)
    ink = np.abs(on - want).max(axis=2) < 60
    for (x, y), (x0, y0, x1, y1) in zip(keys, boxes, strict=True):
        # the label is near its key (the farthest ring of spots, plus the box) ...
        nearest = np.clip([x, y], [x0, y0], [x1, y1])
        assert np.hypot(*(nearest - [x, y])) < 60, f"label far from its key at ({x:.0f}, {y:.0f})"
        # ... and holds yellow text
        inside = ink[int(y0) + 1 : int(y1) - 1, int(x0) + 1 : int(x1) - 1]
        assert inside.sum() > 15, f"no text in the label of the key at ({x:.0f}, {y:.0f})"
    # labels go with the key discs (N)
    assert (np.abs(off - want).max(axis=2) < 60).sum() == 0


def project_to_px(cam: OrbitCamera, pts: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    w, h = size
    clip = np.column_stack([pts, np.ones(len(pts))]) @ cam.view_projection(w / h).T
    return np.column_stack([(clip[:, 0] / clip[:, 3] + 1) / 2 * w,
                            (1 - clip[:, 1] / clip[:, 3]) / 2 * h])  # fmt: skip


def _box_of(mask: np.ndarray) -> tuple[float, float, float, float]:
    ys, xs = np.nonzero(mask)
    return float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1)


@pytest.mark.parametrize("size", [(640, 360), (1280, 720)])
@pytest.mark.parametrize("t", [0.4, 10.0, 35.0, 50.0, 59.5])
def test_labels_keep_off_the_curve_and_never_under_the_object(ctx, size, t) -> None:
    """Before: label boxes sat over the curve and its ticks, and the dart covered labels
    ("P2 10 s" read "2 10 s"). At each key's time the dart sits on the key."""
    scene = lecture()
    cam = OrbitCamera.from_scene(scene.camera)
    bg = np.rint(np.array(ViewOptions().background) * 255)
    everything = {"show_object": True, "show_curve": True, "show_ticks": True, "show_keys": True}
    (obj, curve), _, boxes = _frames(ctx, scene, size, t, cam, {"show_object": True}, everything)
    ox0, oy0, ox1, oy1 = _box_of(np.abs(obj - bg).max(axis=2) > 10)
    curve_ink = np.abs(curve - bg).max(axis=2) > 40
    for x0, y0, x1, y1 in boxes:
        overlap = min(x1, ox1) > max(x0, ox0) and min(y1, oy1) > max(y0, oy0)
        assert not overlap, f"a label {x0, y0, x1, y1} over the object {ox0, oy0, ox1, oy1}"
    # the curve and its ticks (the label's own text aside) stay out of the label boxes:
    # a curve-only frame has (almost) no ink inside them
    (plain,), _, _ = _frames(ctx, scene, size, t, cam, {"show_curve": True, "show_ticks": True})
    ink = np.abs(plain - bg).max(axis=2) > 40
    covered = sum(ink[int(y0) : int(y1), int(x0) : int(x1)].sum() for x0, y0, x1, y1 in boxes)
    area = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in boxes)
    assert covered < 0.03 * area
    assert curve_ink.any()


def test_keys_at_one_point_share_one_label(ctx) -> None:
    """A closed path's first and last key coincide: one label names both (before the
    fix the second label was drawn exactly over the first)."""
    scene = load("nurbs_circle.toml")
    keys = np.asarray(scene.objects[0].curve.keys)
    assert np.allclose(keys[0], keys[-1])
    r = Renderer(ctx, scene, (320, 240), samples=0)
    try:
        texts = list(r.geometry.labels.texts)
    finally:
        r.release()
        _spare(ctx).use()
    n = len(keys)
    times = scene.objects[0].key_times
    assert len(texts) == n - 1
    assert texts[0] == f"P1  {times[0]:g} s, P{n}  {times[-1]:g} s"


def test_key_label_times_are_rounded_to_milliseconds() -> None:
    from viewer.scene_geometry import label_seconds

    got = [label_seconds(t) for t in (0.0, 10.0, 3.7083333, 1.25, 60.0, -0.0001, -0.5)]
    assert got == ["0", "10", "3.708", "1.25", "60", "0", "-0.5"]
