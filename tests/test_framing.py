"""Automatic camera framing: a scene without a camera (and Home) fills the free part of
the frame tightly and keeps out from under the HUD and the s(t) inset.

Oracles: pixels of real offscreen frames (content = what changes when the scene's marks
are drawn over the same HUD and inset), the layout's own rectangles.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, framebuffer, load
from nested_loops import nested_loops

from viewer.camera import OrbitCamera
from viewer.framing import is_automatic, scene_camera
from viewer.layout import Layout
from viewer.options import ViewOptions
from viewer.renderer import Renderer
from viewer.session import Session

pytestmark = pytest.mark.usefixtures("no_gl_error")

SIZES = [(640, 360), (1280, 720)]
MIN_FILL = 0.7  # the content's pixel box spans this share of the free band in one axis

CONTENT = {"show_curve": True, "show_keys": True, "show_spacing": True, "show_object": True,
           "show_polygon": True, "show_ticks": True}  # fmt: skip
PANELS = {"show_hud": True, "show_graph": True}


_TARGETS: dict[tuple[int, int], moderngl.Framebuffer] = {}


def _target(ctx: moderngl.Context, size: tuple[int, int]) -> moderngl.Framebuffer:
    """One target per size for the module (releasing a bound target is a GL error)."""
    if size not in _TARGETS:
        _TARGETS[size] = framebuffer(ctx, size)
    return _TARGETS[size]


def _frame(ctx: moderngl.Context, scene: Any, size: tuple[int, int], cam: OrbitCamera,
           opts: dict[str, bool]) -> np.ndarray:  # fmt: skip
    fbo = _target(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    try:
        r.render(fbo, 2.0, cam, ViewOptions(**{**NOTHING, **opts}))
        w, h = size
        img = np.frombuffer(fbo.read(components=3), np.uint8).reshape(h, w, 3)[::-1]
        return img.astype(int)
    finally:
        r.release()


def _content_box(ctx: moderngl.Context, scene: Any, size: tuple[int, int]) -> Any:
    """(mask of content pixels, the camera after its automatic fit)."""
    cam = scene_camera(scene)
    assert cam.fit_pending
    full = _frame(ctx, scene, size, cam, {**CONTENT, **PANELS})
    assert not cam.fit_pending  # fitted once, at the first frame
    panels = _frame(ctx, scene, size, cam, PANELS)
    mask = np.abs(full - panels).max(axis=2) > 0
    # the HUD's text differs with what is shown: leave its panel (top left) out, and
    # require the content to keep clear of it
    _, top, _, _ = Layout(size).free_rect(True)
    bg = np.rint(np.array(ViewOptions().background) * 255)
    hud = (np.abs(full - bg).max(axis=2) > 0)[: int(top), : size[0] // 2]
    hy, hx = np.nonzero(hud)
    mask[: hy.max() + 1, : hx.max() + 1] = False
    return mask


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("name", ["nested", "crowd"])
def test_automatic_camera_fills_the_free_band(ctx: moderngl.Context, name: str,
                                              size: tuple[int, int]) -> None:  # fmt: skip
    scene = nested_loops() if name == "nested" else load("crowd.json")
    assert is_automatic(scene)
    mask = _content_box(ctx, scene, size)
    ys, xs = np.nonzero(mask)
    lay = Layout(size)
    _, top, fw, fh = lay.free_rect(True)
    fill_x = (xs.max() - xs.min() + 1) / fw
    fill_y = (ys.max() - ys.min() + 1) / fh
    assert max(fill_x, fill_y) >= MIN_FILL, (fill_x, fill_y)
    assert ys.min() >= top, "content in the HUD band"
    px, py, pw, ph = lay.graph_panel_rect()  # origin bottom left
    y0, y1 = size[1] - (py + ph), size[1] - py
    under = mask[int(y0) : int(np.ceil(y1)), int(px) : int(np.ceil(px + pw))]
    assert not under.any(), "content under the s(t) inset"


def test_a_scene_camera_is_kept(ctx: moderngl.Context) -> None:
    lecture = load("lecture.toml")
    assert not is_automatic(lecture)
    cam = scene_camera(lecture)
    assert not cam.fit_pending
    np.testing.assert_allclose(cam.eye, lecture.camera.eye, atol=1e-9)


def test_home_refits_from_the_current_direction(ctx: moderngl.Context) -> None:
    scene = nested_loops()
    session = Session(scene)
    size = (640, 360)
    first = _content_box(ctx, scene, size)
    session.camera.orbit(40.0, 10.0)
    session.camera.zoom(-6)  # far away: the content is small
    session.frame_all()
    assert session.camera.fit_pending
    yaw = session.camera.yaw
    r = Renderer(ctx, scene, size, samples=0)
    try:
        r.render(_target(ctx, size), 2.0, session.camera, ViewOptions())
    finally:
        r.release()
    assert session.camera.yaw == yaw  # the direction is kept
    assert first.any()
    # refit: the camera is back at a distance comparable to the first fit
    cam0 = scene_camera(scene)
    r2 = Renderer(ctx, scene, size, samples=0)
    try:
        r2.fit_camera(cam0, ViewOptions())
    finally:
        r2.release()
    assert 0.5 < session.camera.distance / cam0.distance < 2.0
