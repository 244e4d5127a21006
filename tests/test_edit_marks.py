"""The curve editor's marks in real offscreen frames: hover and selection rings where the
picking projection puts the point, handles hidden on request, key beads on the s(t) inset.

Oracles: viewer.layout.framed_view_projection (what picking uses) for where a ring must be,
the s(t) graph's own normalisation for where a bead must be, frames without the option.
"""

from __future__ import annotations

from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, load, read_rgb

from viewer import renderer as rmod
from viewer import scene_geometry as sg
from viewer.camera import OrbitCamera
from viewer.layout import Layout, framed_view_projection
from viewer.options import ViewOptions
from viewer.picking import project
from viewer.renderer import Renderer

pytestmark = pytest.mark.usefixtures("no_gl_error")

SIZE = (640, 360)
P2 = (-6.0, 3.0, -6.0)


def _frame(ctx: moderngl.Context, target: Any, scene: Any, **opt: Any) -> np.ndarray:
    r = Renderer(ctx, scene, SIZE, samples=0)
    try:
        r.render(target, 0.0, OrbitCamera.from_scene(scene.camera), ViewOptions(**opt))
        return read_rgb(target).astype(int)
    finally:
        r.release()


def _near(img: np.ndarray, color: Any, tol: int = 40) -> np.ndarray:
    want = np.rint(np.array(color[:3]) * 255)
    return np.abs(img - want).max(axis=2) < tol


@pytest.mark.parametrize(
    ("option", "color"), [("hover_point", rmod.HOVER_RING), ("selected_point", rmod.SELECTED_RING)]
)
def test_a_ring_sits_round_the_point_picking_projects_to(ctx, target, option, color) -> None:
    scene = load("lecture.toml")
    img = _frame(ctx, target, scene, **{**NOTHING, option: P2})
    bare = _frame(ctx, target, scene, **NOTHING)
    cam = OrbitCamera.from_scene(scene.camera)
    px = project(np.array([P2]), framed_view_projection(cam, SIZE, False), SIZE)[0][0]
    ys, xs = np.nonzero(_near(img, color) & ~_near(bare, color))
    assert len(xs) > 20
    r = np.hypot(xs + 0.5 - px[0], ys + 0.5 - px[1])
    assert abs(np.mean(xs + 0.5) - px[0]) < 1.0 and abs(np.mean(ys + 0.5) - px[1]) < 1.0
    assert r.min() > 4.0 and r.max() < 12.0  # a ring, not a disc


def test_hide_handles_leaves_the_keys_and_hides_the_handles_and_their_edges(ctx, target) -> None:
    scene = load("lecture.toml").with_options(spline="bezier")
    shown = {**NOTHING, "show_polygon": True, "show_keys": True}
    handles = _near(_frame(ctx, target, scene, **shown), rmod.CONTROL_MARKER).sum()
    hidden_img = _frame(ctx, target, scene, **shown, hide_handles=True)
    assert handles > 50
    assert _near(hidden_img, rmod.CONTROL_MARKER).sum() < 0.05 * handles
    assert _near(hidden_img, rmod.KEY_MARKER).sum() > 50
    no_polygon = _frame(ctx, target, scene, **{**shown, "show_polygon": False})
    assert np.array_equal(hidden_img, no_polygon)  # the edges to the handles go too


def test_the_s_t_inset_shows_each_key_at_its_time(ctx, target) -> None:
    scene = load("lecture.toml")
    img = _frame(ctx, target, scene, **{**NOTHING, "show_graph": True})
    x, y, w, h = Layout(SIZE).graph_rect()
    track = scene.objects[0]
    gt, gs = track.distance_graph()
    for tk in np.asarray(track.key_times)[1:-1]:  # the inner keys: off the panel's edges
        s_k = np.interp(tk, gt, gs) / np.max(np.abs(gs))
        cx, cy = x + (tk - gt[0]) / (gt[-1] - gt[0]) * w, SIZE[1] - (y + s_k * h)
        r = round(sg.GRAPH_KEY_RADIUS)
        patch = _near(img[round(cy) - r : round(cy) + r + 1, round(cx) - r : round(cx) + r + 1],
                      sg.GRAPH_KEY)  # fmt: skip
        assert patch.sum() >= 3, f"no bead at the key t = {tk}"
