"""The frame dots' GPU buffers: each stride's buffer holds exactly the dots that stride
draws, and the near-time buffer exactly the dots inside each object's arc-length windows
(the rule shaders/dots.vert applies). Oracle: numpy masks over the scene's dot rows."""

from __future__ import annotations

import moderngl
import numpy as np
import pytest
from glsupport import load
from hypothesis import given, settings
from hypothesis import strategies as st

from viewer import geometry as geo
from viewer import scene_geometry as sg
from viewer.dots_layer import DotsLayer
from viewer.renderer import DOT_STRIDES, MAX_WINDOWS
from viewer.shaderlib import get_program

pytestmark = pytest.mark.usefixtures("no_gl_error")


@pytest.fixture(scope="module")
def layer(ctx: moderngl.Context):
    dots = sg.frame_dots(load("crowd.json"), sg.SPACING_BUDGET)
    quad = ctx.buffer(geo.QUAD_CORNERS.tobytes())
    prog = get_program(ctx, "dots.vert", "sprite.frag")
    lay = DotsLayer(ctx, prog, quad, dots, DOT_STRIDES)
    yield lay, dots
    lay.release()
    quad.release()


def _rows(buf: moderngl.Buffer, count: int) -> np.ndarray:
    if count == 0:  # reading 0 bytes is a GL error
        return np.zeros((0, 7), "f4")
    return np.frombuffer(buf.read(size=count * 28), "f4").reshape(count, 7)


def test_each_stride_buffer_holds_exactly_its_dots(layer) -> None:
    lay, dots = layer
    frame = np.rint(dots.frame).astype(int)
    for s in DOT_STRIDES:
        batch = lay.by_stride[s]
        want = dots.rows()[frame % s == 0]
        assert batch is not None and batch.count == len(want)
        np.testing.assert_array_equal(_rows(batch.vbo, batch.count), want)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(*[st.integers(0, 960)] * 4), min_size=1, max_size=12))
def test_near_buffer_holds_the_dots_in_the_windows(layer, spans) -> None:
    lay, dots = layer
    n = min(dots.objects, MAX_WINDOWS)
    w = np.tile(np.array([1.0, 0.0, 1.0, 0.0], np.float32), (n, 1))
    for i, (a, da, b, db) in enumerate(spans[:n]):  # in 1/16 units (exact in float32)
        w[i] = (a / 16, (a + da / 8) / 16, b / 16, (b + db / 8) / 16)
    lay.write_near(w)
    obj = np.rint(dots.obj).astype(int)
    ww = w[np.minimum(obj, n - 1)].astype(np.float64)
    s = dots.s
    inside = (obj < n) & (((s >= ww[:, 0]) & (s <= ww[:, 1])) | ((s >= ww[:, 2]) & (s <= ww[:, 3])))
    want = dots.rows()[inside]
    assert lay.near_count == len(want)
    got = _rows(lay._near.vbo, lay.near_count)
    np.testing.assert_array_equal(np.unique(got, axis=0), np.unique(want, axis=0))
