"""Shared offscreen-GL pieces for the renderer tests.

Loaded as a pytest plugin by conftest.py: `ctx` is one EGL context per test module, and a
module that sets `pytestmark = pytest.mark.usefixtures("no_gl_error")` has the GL error state
checked after every test. `NOTHING` turns every layer off so a test can enable one. `target`
is one offscreen framebuffer per module, of the module's `SIZE`.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest

SCENES = Path(__file__).resolve().parent.parent / "scenes"
NOTHING = dict(
    show_grid=False,
    show_axes=False,
    show_polygon=False,
    show_keys=False,
    show_curve=False,
    show_ticks=False,
    show_spacing=False,
    show_graph=False,
    show_hud=False,
    show_object=False,
    show_triad=False,
)


@pytest.fixture(scope="module")
def ctx() -> Iterator[moderngl.Context]:
    c = moderngl.create_standalone_context(backend="egl")
    yield c
    c.release()


@pytest.fixture
def no_gl_error(ctx: moderngl.Context) -> Iterator[None]:
    yield
    assert ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="module")
def target(ctx: moderngl.Context, request: pytest.FixtureRequest) -> moderngl.Framebuffer:
    return framebuffer(ctx, request.module.SIZE)


def framebuffer(ctx: moderngl.Context, size: tuple[int, int]) -> moderngl.Framebuffer:
    """An offscreen RGBA8 target of `size` (width, height)."""
    return ctx.framebuffer(ctx.renderbuffer(size, 4))


def load(name: str) -> Any:
    """A scene of `scenes/` by file name, e.g. ``load("lecture.toml")``."""
    from anim.scene import load_scene

    return load_scene(SCENES / name)


def read_rgb(fbo: moderngl.Framebuffer) -> np.ndarray:
    """The framebuffer as (H, W, 3) uint8, row 0 at the top."""
    w, h = fbo.size
    return np.frombuffer(fbo.read(components=3), np.uint8).reshape(h, w, 3)[::-1].copy()


def project(cam: Any, pts: Any, size: tuple[int, int]) -> np.ndarray:
    """World points → pixel coordinates through the camera's own matrices (x right, y down)."""
    w, h = size
    p = np.atleast_2d(np.asarray(pts, dtype=np.float64))
    clip = np.column_stack([p, np.ones(len(p))]) @ cam.view_projection(w / h).T
    ndc = clip[:, :3] / clip[:, 3:]
    return np.column_stack([(ndc[:, 0] + 1) / 2 * w, (1 - ndc[:, 1]) / 2 * h])
