"""Offscreen rendering on EGL (llvmpipe): real pixels, repeatability, MSAA clamp, memory.

Oracles: the object's position from `anim` projected with a closed-form pinhole camera
(eye/target/up/fov only, not viewer.camera), GL's own state (`ctx.error`, max samples),
and /proc/self/statm for memory.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from glsupport import NOTHING
from numpy.typing import NDArray

from anim.scene import DEFAULT_SCENE, Scene, load_scene
from viewer.offscreen import (
    OffscreenRenderer,
    OffscreenUnavailable,
    check_size,
    supported_samples,
)
from viewer.options import ViewOptions
from viewer.writers import CaptureError

SIZE = (192, 108)
ONLY_OBJECT = ViewOptions(**{**NOTHING, "show_object": True})


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene(DEFAULT_SCENE)


@pytest.fixture(scope="module")
def renderer(scene: Scene) -> Iterator[OffscreenRenderer]:
    with OffscreenRenderer(scene, SIZE, samples=4) as r:
        yield r


@pytest.fixture(autouse=True)
def gl_clean(request: pytest.FixtureRequest) -> Iterator[None]:
    """Every test that used the shared renderer leaves GL without an error."""
    yield
    if "renderer" in request.fixturenames:
        r = request.getfixturevalue("renderer")
        assert r.gl_error() == "GL_NO_ERROR"


def project(scene: Scene, point: NDArray[np.float64], size: tuple[int, int]) -> tuple[float, float]:
    """Pixel (x right, y down from the top-left) of a world point: a textbook pinhole camera."""
    cam = scene.camera
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (cam.eye, cam.target, cam.up))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    d = point - eye
    depth = d @ forward
    f = 1.0 / math.tan(math.radians(cam.fov) / 2.0)
    w, h = size
    x_ndc = f / (w / h) * (d @ right) / depth
    y_ndc = f * (d @ true_up) / depth
    return float((x_ndc + 1.0) / 2.0 * w), float((1.0 - y_ndc) / 2.0 * h)


def object_pixels(img: NDArray[np.uint8], background: NDArray[np.uint8]) -> NDArray[np.intp]:
    """(K, 2) x, y of pixels that differ from the background."""
    ys, xs = np.nonzero(np.any(np.abs(img.astype(int) - background.astype(int)) > 8, axis=2))
    return np.stack([xs, ys], axis=1)


def test_frame_shape_dtype_and_no_gl_error(renderer: OffscreenRenderer) -> None:
    img = renderer.render_frame(0)
    assert img.shape == (SIZE[1], SIZE[0], 3)
    assert img.dtype == np.uint8
    assert img.flags.c_contiguous
    assert img.std() > 0  # not a blank frame


def test_object_where_the_camera_puts_it_top_row_first(scene: Scene) -> None:
    size = (320, 180)
    with OffscreenRenderer(scene, size, samples=0, options=ONLY_OBJECT) as r:
        bg = np.round(np.array(ONLY_OBJECT.background) * 255).astype(np.uint8)
        centres = []
        for n in (0, 450, 1200, 1650):
            img = r.render_frame(n)
            pix = object_pixels(img, bg)
            assert len(pix) > 5, f"frame {n}: object not visible"
            want = project(scene, np.asarray(scene.evaluate(n / scene.fps).positions[0]), size)
            centre = pix.mean(axis=0)
            # The dart is a few pixels long at this size; its centre sits on the projection.
            assert np.hypot(*(centre - want)) < 12, (n, centre, want)
            # And the object is drawn in its own colour (the brightest pixels are orange).
            colour = img[pix[:, 1], pix[:, 0]].astype(int)
            brightest = colour[colour.sum(axis=1).argmax()]
            assert brightest[0] > brightest[2], (n, brightest)
            centres.append(centre)
        assert r.gl_error() == "GL_NO_ERROR"
    steps = np.linalg.norm(np.diff(np.array(centres), axis=0), axis=1)
    assert np.all(steps > 5)  # it moves between frames


def test_frames_are_repeatable_bit_for_bit(scene: Scene, renderer: OffscreenRenderer) -> None:
    first = renderer.render_frame(700)
    renderer.render_frame(5)
    renderer.render_frame(1799)
    again = renderer.render_frame(700)
    np.testing.assert_array_equal(first, again)
    with OffscreenRenderer(scene, SIZE, samples=4) as other:  # a fresh context, too
        np.testing.assert_array_equal(first, other.render_frame(700))
    assert not np.array_equal(first, renderer.render_frame(701))


def test_render_time_matches_frame(renderer: OffscreenRenderer, scene: Scene) -> None:
    np.testing.assert_array_equal(renderer.render_time(321 / scene.fps), renderer.render_frame(321))
    out = np.zeros((SIZE[1], SIZE[0], 3), np.uint8)
    renderer.render_into(321, out)
    np.testing.assert_array_equal(out, renderer.render_frame(321))


def test_msaa_is_clamped_to_the_context(scene: Scene) -> None:
    with OffscreenRenderer(scene, (64, 36), samples=64) as r:
        assert r.samples == supported_samples(64, r.ctx.max_samples)
        assert 0 < r.samples <= r.ctx.max_samples
        r.render_frame(10)
        assert r.gl_error() == "GL_NO_ERROR"


def test_msaa_smooths_the_object_edges(scene: Scene) -> None:
    """With MSAA the dart's silhouette has in-between colours; without, far fewer."""
    levels = {}
    for samples in (0, 4):
        with OffscreenRenderer(scene, (320, 180), samples=samples, options=ONLY_OBJECT) as r:
            img = r.render_frame(900)
            levels[samples] = len(np.unique(img.reshape(-1, 3), axis=0))
    assert levels[4] > levels[0]


@pytest.mark.parametrize(
    ("requested", "maximum", "used"),
    [(0, 4, 0), (1, 4, 0), (2, 4, 2), (3, 4, 2), (4, 4, 4), (8, 4, 4), (16, 8, 8), (4, 0, 0)],
)
def test_supported_samples(requested: int, maximum: int, used: int) -> None:
    assert supported_samples(requested, maximum) == used


def test_bad_samples_and_sizes() -> None:
    with pytest.raises(CaptureError, match="samples"):
        supported_samples(-1, 4)
    for bad in [(0, 10), (10, -1), (1.5, 10), "big", (10,), (100000, 10)]:
        with pytest.raises(CaptureError, match="size"):
            check_size(bad)
    assert check_size((1280.0, 720)) == (1280, 720)


def test_close_is_idempotent_and_final(scene: Scene) -> None:
    r = OffscreenRenderer(scene, (32, 18), samples=0)
    r.render_frame(0)
    r.close()
    r.close()
    with pytest.raises(CaptureError, match="closed"):
        r.render_frame(1)


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        resident_pages = int(f.read().split()[1])
    import resource

    return resident_pages * resource.getpagesize()


def test_2000_frames_keep_memory_flat(scene: Scene) -> None:
    with OffscreenRenderer(scene, (64, 36), samples=0) as r:  # MSAA off: keeps it quick
        out = np.empty((36, 64, 3), np.uint8)
        for n in range(200):  # warm-up: caches, glyphs, driver pools
            r.render_into(n % scene.frame_count, out)
        before = rss_bytes()
        for n in range(200, 2200):
            r.render_into(n % scene.frame_count, out)
        growth = rss_bytes() - before
        assert r.gl_error() == "GL_NO_ERROR"
    assert growth <= 5 * 1024 * 1024, f"RSS grew {growth / 2**20:.1f} MB over 2000 frames"


def test_no_egl_is_a_clear_setup_error(scene: Scene, monkeypatch: pytest.MonkeyPatch) -> None:
    import moderngl

    def broken(**kwargs: object) -> None:
        raise RuntimeError("eglGetDisplay failed")

    monkeypatch.setattr(moderngl, "create_standalone_context", broken)
    with pytest.raises(OffscreenUnavailable, match=r"EGL.*libgl1-mesa-dri.*eglGetDisplay failed"):
        OffscreenRenderer(scene, (32, 18))


def test_set_scene_and_fps_override(scene: Scene) -> None:
    with OffscreenRenderer(scene, (96, 54), samples=0, fps=60) as r:
        assert r.scene.fps == 60 and r.fps == 60
        np.testing.assert_array_equal(r.render_frame(90), r.render_time(1.5))
        before = r.render_frame(600)
        r.set_scene(scene.with_options(spline="bspline"))
        after = r.render_frame(600)
        assert np.count_nonzero(np.any(before != after, axis=2)) > 20
        assert r.gl_error() == "GL_NO_ERROR"


def test_wrong_buffer_is_a_clear_error(renderer: OffscreenRenderer) -> None:
    with pytest.raises(CaptureError, match="frame buffer must be"):
        renderer.render_into(0, np.zeros((10, 10, 3), np.uint8))


def test_rgba_readback_is_the_rgb_frame_with_opaque_alpha(
    renderer: OffscreenRenderer, scene: Scene
) -> None:
    """Video capture reads four channels (a plain copy in Mesa): the same picture."""
    rgb = renderer.render_frame(400)
    rgba = np.zeros((SIZE[1], SIZE[0], 4), np.uint8)
    renderer.render_rgba_into(400, rgba)
    np.testing.assert_array_equal(rgba[..., :3], rgb)
    assert (rgba[..., 3] == 255).all()
    with pytest.raises(CaptureError, match="frame buffer must be"):
        renderer.read_rgba_into(np.zeros((SIZE[1], SIZE[0], 3), np.uint8))


def test_mp4_capture_shows_the_offscreen_frames(scene: Scene, tmp_path: Path) -> None:
    """The MP4 path (RGBA frames read from GL, swscale, x264) decodes to the frames
    `render_frame` gives, in order, within H.264's loss; and to the same video as RGB
    frames fed to the sink one by one (the way every other sink is fed)."""
    import av

    from viewer.capture import capture_scene
    from viewer.writers import Mp4Sink

    def decode(path: Path) -> list[NDArray[np.uint8]]:
        with av.open(str(path)) as container:
            return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]

    out, size, frames = tmp_path / "v.mp4", (256, 144), range(300, 312)
    result, _ = capture_scene(scene, out, frames, size, 4, progress=False, crf=12)
    assert result.frames_written == len(frames)
    with OffscreenRenderer(scene, size, samples=4) as r:
        want = [r.render_frame(n) for n in frames]
    sink = Mp4Sink(tmp_path / "rgb.mp4", size, scene.fps, crf=12)
    for n, frame in zip(frames, want, strict=True):
        sink.write(n, frame)
    sink.close()
    decoded, by_rgb = decode(out), decode(tmp_path / "rgb.mp4")
    assert len(decoded) == len(want) == len(by_rgb)
    for i, got in enumerate(decoded):
        assert np.abs(got.astype(int) - by_rgb[i].astype(int)).max() <= 1
        errors = [np.abs(got.astype(int) - w.astype(int)).mean() for w in want]
        assert errors[i] < 4.0, (i, errors[i])  # chroma halved on thin coloured lines
        assert int(np.argmin(errors)) == i  # the right frame, not a neighbour or a stale one
