"""Layout that scales with the frame, and the HUD's frame counter in every loop mode.

Oracles: pixels of real offscreen frames (the HUD's and inset's footprint), the scene's
own frame count, closed-form loop arithmetic.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, framebuffer, load, read_rgb
from hypothesis import given
from hypothesis import strategies as st

from viewer import hotkeys, overlays
from viewer.camera import OrbitCamera
from viewer.layout import Layout
from viewer.options import ViewOptions
from viewer.renderer import Renderer
from viewer.timeline import timeline_frame

pytestmark = pytest.mark.usefixtures("no_gl_error")

_TARGETS: dict[tuple[int, int], moderngl.Framebuffer] = {}


@pytest.fixture(scope="module")
def lecture() -> Any:
    return load("lecture.toml")


def _target(ctx: moderngl.Context, size: tuple[int, int]) -> moderngl.Framebuffer:
    if size not in _TARGETS:
        _TARGETS[size] = framebuffer(ctx, size)
    return _TARGETS[size]


@pytest.fixture(scope="module")
def _release_targets() -> Iterator[None]:
    yield
    _TARGETS.clear()


def footprint(ctx: moderngl.Context, scene: Any, size: tuple[int, int], **opt: Any) -> float:
    """Share of the frame the HUD and the inset cover (pixels not the background colour
    with only those two shown, the default HUD mode)."""
    fbo = _target(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    try:
        show = {**NOTHING, "show_hud": True, "show_graph": True, **opt}
        r.render(fbo, 13.3, OrbitCamera.from_scene(scene.camera), ViewOptions(**show))
        img = read_rgb(fbo).astype(int)
    finally:
        r.release()
    bg = np.rint(np.array(ViewOptions().background) * 255)
    return float((np.abs(img - bg).max(axis=2) > 0).mean())


@pytest.mark.parametrize(("size", "goal"), [((640, 360), 0.20), ((1280, 720), 0.10)])
def test_hud_and_inset_leave_most_of_the_frame_free(ctx, lecture, size, goal) -> None:
    """Before: 45 % of a 640x360 frame, 14.5 % of 1280x720."""
    share = footprint(ctx, lecture, size)
    assert 0.02 < share <= goal


def test_text_grows_with_the_frame_but_stays_readable() -> None:
    sizes = [(320, 180), (640, 360), (1280, 720), (1920, 1080), (3840, 2160)]
    fonts = [Layout(s).font for s in sizes]
    assert fonts == sorted(fonts)
    assert fonts[1] >= 10  # readable at 640x360
    assert fonts[-1] <= 18  # no bigger than needed
    graphs = [Layout(s).graph_rect()[2] / s[0] for s in sizes[1:]]
    assert max(graphs) <= 0.21


def test_the_view_is_framed_below_the_hud(ctx, lecture) -> None:
    """Before: keys near the top were hidden under the HUD. With the HUD on, the picture
    is fitted into the band under it."""
    size = (640, 360)
    r = Renderer(ctx, lecture, size, samples=0)
    cam = OrbitCamera.from_scene(lecture.camera)
    try:
        on = r.view_projection(cam, ViewOptions())
        off = r.view_projection(cam, ViewOptions(show_hud=False))
    finally:
        r.release()
    keys = np.column_stack([lecture.objects[0].curve.keys, np.ones(6)])
    y_on = (1 - (keys @ on.T)[:, 1] / (keys @ on.T)[:, 3]) / 2 * size[1]
    y_off = (1 - (keys @ off.T)[:, 1] / (keys @ off.T)[:, 3]) / 2 * size[1]
    _, top, _, _ = Layout(size).free_rect(True)
    hud_bottom = Layout(size).margin + Layout(size).panel_height(3)
    assert top >= hud_bottom
    # the whole frame's picture, scaled to the free band's height and put into it
    scale = (size[1] - top) / size[1]
    np.testing.assert_allclose(y_on, top + y_off * scale, atol=1e-6)


def test_compact_hud_is_three_lines_and_says_the_dot_stride(ctx, lecture) -> None:
    r = Renderer(ctx, lecture, (640, 360), samples=0)
    try:
        r.render(_target(ctx, (640, 360)), 13.3, OrbitCamera.from_scene(lecture.camera),
                 ViewOptions())  # fmt: skip
        lines = [x.text for x in r.hud_lines(13.3, lecture.evaluate(13.3), ViewOptions())]
        stride = r.dot_stride_shown
    finally:
        r.release()
    assert len(lines) == 3
    every = "every frame" if stride == 1 else f"every {stride} frames"
    assert lines[2].startswith(f"dots: {every}")


def test_i_cycles_full_compact_off() -> None:
    class Controls:
        options = ViewOptions(hud_mode="full")

    c: Any = Controls()
    seen = []
    for _ in range(4):
        seen.append((c.options.show_hud, c.options.hud_mode if c.options.show_hud else "off"))
        assert hotkeys.dispatch(c, "I")
    assert [m for _, m in seen] == ["full", "compact", "off", "full"]


# ----------------------------------------------------------------------------- frames
def _timeline_scene(loop: str, frame_count: int, fps: float = 12.0, duration: float = 6.0) -> Any:
    from types import SimpleNamespace

    return SimpleNamespace(objects=[SimpleNamespace(loop=loop)], fps=fps, duration=duration,
                           frame_count=frame_count)  # fmt: skip


@given(st.floats(0.0, 1000.0), st.sampled_from(["once", "loop", "ping-pong"]),
       st.sampled_from([72, 73]))  # fmt: skip
def test_the_frame_counter_never_counts_past_the_scenes_last_frame(t, loop, count) -> None:
    """Before: a ping-pong scene's HUD said "frame 114 / 72". The counter reads the scene's
    own frame_count (the "once" convention may count the last key's frame, 73)."""
    scene = _timeline_scene(loop, count)
    n = timeline_frame(t, scene)
    assert 0 <= n <= count - 1
    text = overlays.frame_counter(t, scene)
    assert text == f"frame {n} / {count - 1}"


@pytest.mark.parametrize(
    ("loop", "t", "frame"),
    [("once", 6.0, 72), ("once", 100.0, 72), ("loop", 6.5, 6), ("loop", 5.99, 71),
     ("ping-pong", 7.0, 60), ("ping-pong", 11.9, 1), ("ping-pong", 12.5, 6)],
)  # fmt: skip
def test_the_frame_counter_follows_each_loop_mode(loop, t, frame) -> None:
    assert timeline_frame(t, _timeline_scene(loop, 73 if loop == "once" else 72)) == frame


def test_a_ping_pong_scene_counts_back_down_in_the_hud(ctx) -> None:
    scene = load("lecture.toml").with_options(loop="ping-pong")
    r = Renderer(ctx, scene, (320, 180), samples=0)
    try:
        last = scene.frame_count - 1
        for t, want in ((scene.duration + 10.0, round((scene.duration - 10.0) * scene.fps)),
                        (2 * scene.duration - 1.0, 30)):  # fmt: skip
            text = " ".join(x.text for x in r.hud_lines(t, scene.evaluate(t), ViewOptions()))
            assert f"frame {want} / {last}" in text
    finally:
        r.release()
