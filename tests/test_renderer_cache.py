"""What the renderer keeps between frames (the static picture of a view, the inset's
layer, label placements, the view matrices) never shows a stale frame: after any change
(camera, toggles, edit, size) a renderer that drew other frames before gives exactly the
pixels of a fresh renderer, and the kept layers do not leak into each other.

Oracles: a fresh renderer of the same inputs (bit for bit), a frame without the inset
(the world outside the inset's panel is the same), and the projection of the curve.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace
from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import framebuffer, load, read_rgb
from glsupport import project as project_to

from viewer.camera import OrbitCamera
from viewer.layout import Layout
from viewer.options import ViewOptions
from viewer.renderer import Renderer

pytestmark = pytest.mark.usefixtures("no_gl_error")

SIZE = (320, 180)
T = 21.0


@pytest.fixture(scope="module")
def lecture() -> Any:
    return load("lecture.toml")


@pytest.fixture(scope="module")
def kept(ctx: moderngl.Context, lecture: Any) -> Iterator[Renderer]:
    """One renderer that draws frame after frame (its caches full of earlier views)."""
    r = Renderer(ctx, lecture, SIZE, samples=4)
    yield r
    r.release()


def fresh(ctx: moderngl.Context, scene: Any, target: moderngl.Framebuffer, cam: OrbitCamera,
          opt: ViewOptions, t: float = T) -> np.ndarray:  # fmt: skip
    r = Renderer(ctx, scene, tuple(target.size), samples=4)
    try:
        r.render(target, t, cam.copy(), opt)
        return read_rgb(target)
    finally:
        r.release()


def drawn(r: Renderer, target: moderngl.Framebuffer, cam: OrbitCamera, opt: ViewOptions,
          t: float = T) -> np.ndarray:  # fmt: skip
    r.render(target, t, cam, opt)
    return read_rgb(target)


BASE = ViewOptions()
CHANGES: list[tuple[str, Callable[[ViewOptions], ViewOptions]]] = [
    (name, (lambda o, n=name: replace(o, **{n: not getattr(o, n)})))
    for name in ("show_grid", "show_axes", "show_polygon", "show_curve", "show_spacing",
                 "show_ticks", "show_keys", "show_graph", "show_hud", "hide_handles")
] + [
    ("tick_mode", lambda o: replace(o, tick_mode="parameter")),
    ("tick_ds", lambda o: replace(o, tick_ds=0.5)),
    ("dot_colors", lambda o: replace(o, dot_colors="speed")),
    ("background", lambda o: replace(o, background=(0.3, 0.1, 0.1))),
    ("hud_mode", lambda o: replace(o, hud_mode="full")),
]  # fmt: skip


@pytest.mark.parametrize("name,change", CHANGES, ids=[c[0] for c in CHANGES])
def test_a_toggle_after_cached_frames_gives_a_fresh_frame(
    ctx, kept, target, lecture, name, change
) -> None:
    cam = OrbitCamera.from_scene(lecture.camera)
    drawn(kept, target, cam, BASE)
    drawn(kept, target, cam, BASE, t=T + 0.5)  # the same view again: all kept
    opt = change(BASE)
    got = drawn(kept, target, cam, opt)
    want = fresh(ctx, lecture, target, cam, opt)
    np.testing.assert_array_equal(got, want)
    assert np.any(got != drawn(kept, target, cam, BASE)), f"{name} changed nothing"


@pytest.mark.parametrize("move", ["orbit", "pan", "zoom"])
def test_a_moved_camera_gives_a_fresh_frame(ctx, kept, target, lecture, move) -> None:
    cam = OrbitCamera.from_scene(lecture.camera)
    before = drawn(kept, target, cam, BASE)
    {"orbit": lambda: cam.orbit(7.0, -3.0), "pan": lambda: cam.pan(0.05, 0.02),
     "zoom": lambda: cam.zoom(1.0)}[move]()  # fmt: skip
    got = drawn(kept, target, cam, BASE)
    np.testing.assert_array_equal(got, fresh(ctx, lecture, target, cam, BASE))
    assert np.any(got != before)


def test_an_edited_scene_gives_a_fresh_frame(ctx, kept, target, lecture) -> None:
    cam = OrbitCamera.from_scene(lecture.camera)
    before = drawn(kept, target, cam, BASE)
    edited = lecture.with_options(spline="bspline")
    try:
        kept.set_scene(edited)
        got = drawn(kept, target, cam, BASE)
    finally:
        kept.set_scene(lecture)
    np.testing.assert_array_equal(got, fresh(ctx, edited, target, cam, BASE))
    assert np.any(got != before)
    np.testing.assert_array_equal(drawn(kept, target, cam, BASE), before)  # and back


def test_a_new_size_gives_a_fresh_frame(ctx, kept, target, lecture) -> None:
    cam = OrbitCamera.from_scene(lecture.camera)
    drawn(kept, target, cam, BASE)
    other = framebuffer(ctx, (200, 150))
    try:
        got = drawn(kept, other, cam, BASE)
        np.testing.assert_array_equal(got, fresh(ctx, lecture, other, cam, BASE))
    finally:
        other.release()
    np.testing.assert_array_equal(drawn(kept, target, cam, BASE),
                                  fresh(ctx, lecture, target, cam, BASE))  # fmt: skip


def test_time_moves_only_what_moves(ctx, kept, target, lecture) -> None:
    """Frames at other times from the kept picture: each the fresh renderer's frame."""
    cam = OrbitCamera.from_scene(lecture.camera)
    for t in (3.0, 10.0, 33.3, 52.0):
        np.testing.assert_array_equal(drawn(kept, target, cam, BASE, t),
                                      fresh(ctx, lecture, target, cam, BASE, t))  # fmt: skip
    assert kept._backdrop.draws >= 1


def test_the_inset_leaves_the_world_alone(ctx, target, lecture) -> None:
    """The inset's layer (drawn in pixel space before the frame) changes nothing outside
    its panel: the world's lines are drawn with the world's projection. (Key labels off:
    they keep out from under the panel.)"""
    cam = OrbitCamera.from_scene(lecture.camera)
    opt = replace(BASE, show_keys=False)
    with_inset = fresh(ctx, lecture, target, cam, opt).astype(int)
    without = fresh(ctx, lecture, target, cam, replace(opt, show_graph=False)).astype(int)
    x, y, w, h = Layout(SIZE).graph_panel_rect()
    panel = np.zeros(SIZE[::-1], bool)
    top, bottom = max(int(SIZE[1] - y - h) - 5, 0), int(SIZE[1] - y) + 5
    panel[top:bottom, int(x) - 5 : int(x + w) + 5] = True
    np.testing.assert_array_equal(with_inset[~panel], without[~panel])
    assert np.abs(with_inset[panel] - without[panel]).sum(axis=-1).mean() > 5  # it is there


def test_first_frame_shows_the_curve_where_the_camera_puts_it(ctx, target, lecture) -> None:
    """The static picture drawn at a renderer's first frame is the world's: the curve's
    orange is at its projected points."""
    cam = OrbitCamera.from_scene(lecture.camera)
    img = fresh(ctx, lecture, target, cam, replace(BASE, show_graph=False, show_hud=False,
                                                   show_spacing=False, show_ticks=False,
                                                   show_keys=False)).astype(int)  # fmt: skip
    curve = lecture.objects[0].curve
    pts = curve.evaluate(np.linspace(*curve.domain, 60))
    px = np.rint(project_to(cam, pts, SIZE) - 0.5).astype(int)
    inside = (px[:, 0] >= 1) & (px[:, 0] < SIZE[0] - 1) & (px[:, 1] >= 1) & (px[:, 1] < SIZE[1] - 1)
    hits = 0
    for x, y in px[inside]:
        patch = img[y - 1 : y + 2, x - 1 : x + 2].reshape(-1, 3)
        hits += bool(np.any((patch[:, 0] > 150) & (patch[:, 0] > patch[:, 2] + 60)))
    assert inside.sum() > 30 and hits >= 0.9 * inside.sum()


def _darts(r: Renderer, fbo: moderngl.Framebuffer, cam: OrbitCamera, depth: bool,
           eye: tuple[float, float, float] | None = None) -> np.ndarray:  # fmt: skip
    """One big dart at the origin drawn as a crowd draws it (no depth buffer, painter's
    order) or with a depth test, into `fbo`; `eye` overrides the eye the shader is told."""
    ctx = r.ctx
    fbo.use()
    ctx.viewport = (0, 0, *fbo.size)
    fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
    ctx.disable(moderngl.CULL_FACE)
    ctx.enable(moderngl.BLEND)
    if depth:
        ctx.enable(moderngl.DEPTH_TEST)
    else:
        ctx.disable(moderngl.DEPTH_TEST)
    r._straight_alpha()
    vp = np.asarray(cam.view_projection(fbo.size[0] / fbo.size[1]), np.float64)
    x, y, z = eye or tuple(float(v) for v in cam.eye)
    r._eye = (x, y, z)
    r._draw_objects(vp, np.zeros((1, 3)), np.eye(3)[None] * 2.0, False, sort=True)
    ctx.disable(moderngl.DEPTH_TEST)
    return read_rgb(fbo).astype(int)


@pytest.mark.parametrize("pitch", [60.0, 25.0, -25.0, -60.0])
def test_a_dart_without_depth_buffer_hides_its_far_side(ctx, target, lecture, pitch) -> None:
    """Crowd darts are drawn without a depth buffer: each hides its own far side as a
    depth test would, seen from above the wings and from below."""
    size = (160, 120)
    color = ctx.renderbuffer(size, 4)
    depth = ctx.depth_renderbuffer(size)
    fbo = ctx.framebuffer([color], depth)
    r = Renderer(ctx, lecture, size, samples=0)
    try:
        cam = OrbitCamera(target=np.zeros(3), distance=4.0, yaw=0.7, pitch=np.radians(pitch),
                          up=np.array([0.0, 1.0, 0.0]))  # fmt: skip
        want = _darts(r, fbo, cam, depth=True)
        got = _darts(r, fbo, cam, depth=False)
        shown = want.sum(axis=2) > 0
        wrong = np.abs(got - want).max(axis=2) > 40
        assert shown.sum() > 300
        assert wrong.sum() < 0.03 * shown.sum(), (wrong.sum(), shown.sum())
        # the other order (the old single one, seen from the wrong side) is visibly wrong
        flipped = tuple(float(v) for v in cam.eye * np.array([1.0, -1.0, 1.0]))
        bad = _darts(r, fbo, cam, depth=False, eye=flipped)
        assert (np.abs(bad - want).max(axis=2) > 40).sum() > 0.03 * shown.sum()
    finally:
        target.use()  # moderngl re-binds the bound framebuffer: not a released one
        r.release()
        fbo.release()
        color.release()
        depth.release()
