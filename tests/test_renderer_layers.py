"""How a frame is put together (the cheap path on software GL): lines and marks are drawn
single-sampled whatever the MSAA setting, only the objects go through the multisampled
layer, and that layer is cleared, resolved and composited only inside the objects' box.

Oracles: the camera's projection, bit-exact pixel comparisons between frames.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import load, read_rgb
from glsupport import project as project_to

from viewer.camera import OrbitCamera
from viewer.options import ViewOptions
from viewer.renderer import Renderer

pytestmark = pytest.mark.usefixtures("no_gl_error")

SIZE = (640, 360)


@pytest.fixture(scope="module")
def lecture() -> Any:
    return load("lecture.toml")


@pytest.fixture(scope="module")
def msaa(ctx: moderngl.Context, lecture: Any) -> Iterator[Renderer]:
    r = Renderer(ctx, lecture, SIZE, samples=4)
    yield r
    r.release()


def grab(r: Renderer, fbo: moderngl.Framebuffer, t: float, cam: OrbitCamera, **opt: Any) -> Any:
    r.render(fbo, t, cam, ViewOptions(**opt))
    return read_rgb(fbo).astype(int)


def project(cam: OrbitCamera, pts: Any) -> np.ndarray:
    return project_to(cam, pts, SIZE)


def box_mask(box: tuple[int, int, int, int]) -> np.ndarray:
    """The scissor box (origin bottom left) as a mask over image rows (row 0 at the top)."""
    x, y, w, h = box
    m = np.zeros((SIZE[1], SIZE[0]), bool)
    m[SIZE[1] - (y + h) : SIZE[1] - y, x : x + w] = True
    return m


def test_lines_and_marks_are_the_same_pixels_with_and_without_msaa(ctx, target, lecture) -> None:
    """Before: everything went through the MSAA buffer, so 0x and 4x frames differed on
    every anti-aliased edge. Now only objects are multisampled."""
    cam = OrbitCamera.from_scene(lecture.camera)
    imgs = []
    for samples in (0, 4):
        r = Renderer(ctx, lecture, SIZE, samples=samples)
        try:
            imgs.append(grab(r, target, 21.0, cam, show_object=False, show_hud=False))
        finally:
            r.release()
    np.testing.assert_array_equal(imgs[0], imgs[1])


def test_msaa_layer_covers_only_the_objects(msaa, target, lecture) -> None:
    cam = OrbitCamera.from_scene(lecture.camera)
    for t in (3.0, 21.0, 52.0):
        with_obj = grab(msaa, target, t, cam, show_hud=False)
        box = msaa.layer_box
        assert box is not None
        # a small part of the frame (before: all of it, every frame)
        assert box[2] * box[3] < 0.06 * SIZE[0] * SIZE[1]
        without = grab(msaa, target, t, cam, show_object=False, show_hud=False)
        assert msaa.layer_box is None  # nothing multisampled at all
        changed = np.abs(with_obj - without).max(axis=2) > 0
        inside = box_mask(box)
        assert changed.sum() > 20  # the dart is there ...
        assert not (changed & ~inside).any()  # ... and the layer touches nothing outside
        px, py = project(cam, lecture.evaluate(t).positions[0])[0]
        assert inside[int(py), int(px)]


def test_an_object_at_the_eye_gets_the_whole_frame(msaa, target, lecture) -> None:
    pos = lecture.evaluate(21.0).positions[0]
    cam = OrbitCamera.look_at(pos + np.array([0.0, 0.0, 1e-3]), pos - np.array([0.0, 0.0, 5.0]))
    cam.near = 1e-4
    grab(msaa, target, 21.0, cam)
    assert msaa.layer_box == (0, 0, *SIZE)


def test_a_crowd_skips_the_layer_and_draws_every_visible_dart(ctx, target) -> None:
    """A crowd's darts cover the whole frame, where the layer's clear, resolve and
    composite cost more than the rest (43 ms a frame at 1280x720 before): they go
    straight into the target, far to near, and every dart on screen is drawn."""
    crowd = load("crowd.json")
    cam = OrbitCamera.from_scene(crowd.camera)
    r = Renderer(ctx, crowd, SIZE, samples=4)
    try:
        with_obj = grab(r, target, 7.0, cam, show_hud=False, show_graph=False)
        assert r.layer_box is None
        without = grab(r, target, 7.0, cam, show_hud=False, show_graph=False, show_object=False)
    finally:
        r.release()
    changed = np.abs(with_obj - without).max(axis=2) > 10
    pos = project(cam, crowd.evaluate(7.0).positions)
    on = (pos[:, 0] >= 3) & (pos[:, 0] < SIZE[0] - 3) & (pos[:, 1] >= 3) & (pos[:, 1] < SIZE[1] - 3)
    drawn = [changed[int(y) - 3 : int(y) + 4, int(x) - 3 : int(x) + 4].any() for x, y in pos[on]]
    # (a far dart seen edge on is thinner than a pixel and fades out, as with the layer)
    assert np.mean(drawn) > 0.9
