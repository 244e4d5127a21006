"""Automatic camera framing: fit the content's projected box into the free part of the frame.

Pure numpy, no GL. The camera keeps its direction (yaw, pitch, up, fov); its target and
distance are solved so the projected box of the content (path points, not a bounding
sphere) fills the largest rectangle the HUD band and the s(t) inset leave free, centred
in it. Perspective makes the projected box depend on the distance, so the fit is a few
fixed-point steps (pan the box's centre onto the rectangle's, scale the distance by the
box-to-rectangle ratio); it converges in 3 to 4 steps for any scene.
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from viewer.camera import OrbitCamera
from viewer.layout import Layout, framed_view_projection
from viewer.projection import project

Rect = tuple[float, float, float, float]  # x, y, w, h; pixels, top-left origin

FIT_STEPS = 8  # fixed-point steps of the fit (the box changes by < 0.1 % after ~4)
FIT_FILL = 0.96  # the content's box spans this share of the free rectangle's limiting axis


def is_automatic(scene: Any) -> bool:
    """Whether the scene gives no camera of its own (it has anim's default one)."""
    default = getattr(scene, "default_camera", None)
    if default is None:
        return False
    mine, auto = scene.camera, default()
    names = ("eye", "target", "up", "fov")
    return all(np.allclose(getattr(mine, n), getattr(auto, n)) for n in names)


def scene_camera(scene: Any) -> OrbitCamera:
    """The scene's camera as an orbit camera; a scene without one gets its default
    direction with `fit_pending` set (the renderer frames the content for its size)."""
    camera = OrbitCamera.from_scene(cast(Any, scene.camera))
    camera.fit_pending = is_automatic(scene)
    return camera


def content_rects(size: tuple[int, int], hud_on: bool, graph_on: bool) -> list[Rect]:
    """Candidate rectangles for the content: the free band (below the HUD) inset by the
    margin, and, when the s(t) inset shows, the band cut left of the inset and the band
    cut above it (the content goes in whichever fits it larger)."""
    lay = Layout(size)
    fx, fy, fw, fh = lay.free_rect(hud_on)
    m = float(lay.margin)
    band = (fx + m, fy + m, fw - 2 * m, fh - 2 * m)
    if not graph_on:
        return [band]
    px, py, _, ph = lay.graph_panel_rect()  # origin bottom left
    inset_top = size[1] - (py + ph)
    left = (band[0], band[1], max(px - m - band[0], 1.0), band[3])
    above = (band[0], band[1], band[2], max(inset_top - m - band[1], 1.0))
    return [left, above]


def _box(xy: NDArray[np.float64]) -> Rect:
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    return float(lo[0]), float(lo[1]), float(hi[0] - lo[0]), float(hi[1] - lo[1])


def _scale_into(box: Rect, rect: Rect) -> float:
    """How much the box may grow (>1) or must shrink (<1) to fit `rect` at FIT_FILL."""
    bw, bh = max(box[2], 1e-9), max(box[3], 1e-9)
    return FIT_FILL * min(rect[2] / bw, rect[3] / bh)


def fit_camera(
    camera: OrbitCamera,
    points: ArrayLike,
    size: tuple[int, int],
    hud_on: bool = True,
    graph_on: bool = True,
) -> None:
    """Move `camera` (target and distance; direction kept) so `points` (N, 3) fill the
    best free rectangle of a frame of `size`."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if not len(pts):
        return
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    camera.frame(lo, hi)  # a start that sees everything
    rects = content_rects(size, hud_on, graph_on)
    first = _box(project(framed_view_projection(camera, size, hud_on), pts, size).xy)
    rect = max(rects, key=lambda r: _scale_into(first, r))
    for _ in range(FIT_STEPS):
        vp = framed_view_projection(camera, size, hud_on)
        p = project(vp, pts, size)
        if not p.in_front.all():
            camera.distance *= 2.0
            continue
        box = _box(p.xy)
        _step(camera, box, rect, vp, size)


def _step(
    camera: OrbitCamera, box: Rect, rect: Rect, vp: NDArray[np.float64], size: tuple[int, int]
) -> None:
    """One fixed-point step: pan the box's centre onto the rectangle's, then scale."""
    ox = (box[0] + box[2] / 2.0) - (rect[0] + rect[2] / 2.0)
    oy = (box[1] + box[3] / 2.0) - (rect[1] + rect[3] / 2.0)
    # pixels per "fraction of the visible height" (what `pan` takes) at the target
    tgt = project(vp, camera.target, size).xy[0]
    one_up = project(vp, camera.target + _view_up(camera), size).xy[0]
    height = 2.0 * camera.distance * np.tan(np.radians(camera.fov) / 2.0)
    px_per_height = float(np.linalg.norm(one_up - tgt)) * height
    if px_per_height > 0.0:
        camera.pan(-ox / px_per_height, -oy / px_per_height)
    camera.distance = float(camera.distance / _scale_into(box, rect))


def _view_up(camera: OrbitCamera) -> NDArray[np.float64]:
    """The camera's screen-up direction in world space (unit)."""
    view = camera.view_matrix().astype(np.float64)
    return np.asarray(view[1, :3], dtype=np.float64)
