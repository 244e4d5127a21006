"""Picking and dragging in screen space (pure numpy): projections, priorities, drag rules."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from anim.curves import make_curve
from viewer.camera import OrbitCamera
from viewer.picking import (
    FINE_SCALE,
    Drag,
    Markers,
    Modifiers,
    curve_samples,
    inset_time,
    inset_x,
    pick,
    pick_inset_key,
    project,
    retime_drag,
    unproject_ray,
)

VIEWPORT = (640, 360)


def camera(yaw: float = 0.6, pitch: float = 0.4, distance: float = 20.0) -> OrbitCamera:
    cam = OrbitCamera.look_at([0.0, 5.0, 20.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 45.0)
    cam.yaw, cam.pitch, cam.distance = yaw, pitch, distance
    return cam


def vp(cam: OrbitCamera) -> np.ndarray:
    return cam.view_projection(VIEWPORT[0] / VIEWPORT[1])


def forward(cam: OrbitCamera) -> np.ndarray:
    f = cam.target - cam.eye
    return f / np.linalg.norm(f)


def test_target_projects_to_the_centre_and_matches_the_matrix() -> None:
    cam = camera()
    px, depth, front = project([cam.target], vp(cam), VIEWPORT)
    np.testing.assert_allclose(px[0], [320.0, 180.0], atol=1e-6)
    assert front[0] and -1.0 < depth[0] < 1.0
    p = np.array([1.0, 2.0, -3.0])
    clip = vp(cam) @ np.append(p, 1.0)
    ndc = clip[:3] / clip[3]
    px, _, _ = project([p], vp(cam), VIEWPORT)
    np.testing.assert_allclose(px[0], [(ndc[0] + 1) * 320, (1 - ndc[1]) * 180], atol=1e-9)


def test_up_in_the_world_is_up_on_screen() -> None:
    cam = camera(pitch=0.0)
    px, _, _ = project([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vp(cam), VIEWPORT)
    assert px[1, 1] < px[0, 1]  # smaller y = higher on screen (top-left origin)


points = st.lists(st.floats(-8, 8), min_size=3, max_size=3).map(np.array)
angles = st.tuples(st.floats(-3.0, 3.0), st.floats(-1.2, 1.2))


@given(p=points, a=angles)
def test_unprojected_ray_passes_through_the_projected_point(p: np.ndarray,
                                                            a: tuple[float, float]) -> None:
    cam = camera(*a)
    px, _, front = project([p], vp(cam), VIEWPORT)
    assume(front[0])
    ray = unproject_ray(px[0], vp(cam), VIEWPORT)
    off = p - ray.origin
    dist = np.linalg.norm(off - np.dot(off, ray.direction) * ray.direction)
    assert dist < 1e-6 * max(1.0, np.linalg.norm(off))


def test_pick_priority_key_before_handle_before_curve() -> None:
    cam = camera()
    m = vp(cam)
    key = np.array([0.0, 0.0, 0.0])
    px, _, _ = project([key], m, VIEWPORT)
    # a handle nearer to the cursor than the key, both within the radius
    handle_world = unproject_ray(px[0] + [2.0, 0.0], m, VIEWPORT)
    handle = handle_world.origin + 10.0 * handle_world.direction
    cursor = px[0] + [3.0, 0.0]
    keys = Markers("key", np.array([key]), [(0, 1)])
    handles = Markers("handle", np.array([handle]), [(0, 1, 0)])
    line = make_curve("linear", [[-5.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    curves = [curve_samples(0, line)]
    assert pick(cursor, [keys, handles], curves, m, VIEWPORT).kind == "key"
    assert pick(cursor, [handles], curves, m, VIEWPORT).kind == "handle"
    hit = pick(cursor, [], curves, m, VIEWPORT)
    assert hit is not None and hit.kind == "curve" and hit.id == 0
    assert pick(cursor + np.array([0.0, 40.0]), [keys, handles], curves, m, VIEWPORT) is None


def test_pick_nearest_of_a_kind_and_ignores_points_behind_the_camera() -> None:
    cam = camera()
    m = vp(cam)
    pts = np.array([[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], cam.eye - 5 * forward(cam)])
    px, _, front = project(pts, m, VIEWPORT)
    assert not front[2]
    hit = pick(px[1], [Markers("key", pts, ["a", "b", "behind"])], [], m, VIEWPORT)
    assert hit is not None and hit.id == "b" and hit.distance == pytest.approx(0.0, abs=1e-6)


def test_curve_pick_gives_the_curve_parameter() -> None:
    cam = camera()
    m = vp(cam)
    curve = make_curve("linear", [[-4.0, 0.0, 0.0], [0.0, 2.0, 0.0], [4.0, 0.0, 1.0]])
    samples = curve_samples(0, curve, per_segment=8)
    for u in (0.3, 1.0, 1.77):
        px, _, _ = project([curve.evaluate(u)], m, VIEWPORT)
        hit = pick(px[0], [], [samples], m, VIEWPORT)
        assert hit is not None and hit.u == pytest.approx(u, abs=1e-6)
        np.testing.assert_allclose(hit.world, curve.evaluate(u), atol=1e-6)


@given(a=angles, start=points, dx=st.floats(-200, 200), dy=st.floats(-150, 150))
def test_free_drag_follows_the_cursor_in_the_plane_facing_the_camera(
        a: tuple[float, float], start: np.ndarray, dx: float, dy: float) -> None:
    cam = camera(*a)
    m = vp(cam)
    px, _, front = project([start], m, VIEWPORT)
    assume(front[0])
    drag = Drag.begin(start, px[0], m, VIEWPORT, forward(cam))
    cursor = px[0] + [dx, dy]
    pos = drag.position(cursor)
    assert abs(np.dot(pos - start, forward(cam))) < 1e-6 * max(1.0, np.linalg.norm(pos - start))
    back, _, ok = project([pos], m, VIEWPORT)
    assume(ok[0])
    np.testing.assert_allclose(back[0], cursor, atol=1e-4 * max(1.0, np.linalg.norm(pos)))


@given(a=angles, axis=st.integers(0, 2), dx=st.floats(-100, 100), dy=st.floats(-100, 100))
def test_axis_lock_moves_along_that_axis_only_to_the_closest_point(
        a: tuple[float, float], axis: int, dx: float, dy: float) -> None:
    cam = camera(*a)
    m = vp(cam)
    start = np.array([1.0, 0.5, -1.0])
    px, _, _ = project([start], m, VIEWPORT)
    drag = Drag.begin(start, px[0], m, VIEWPORT, forward(cam))
    pos = drag.position(px[0] + [dx, dy], Modifiers(axis=axis))
    off = np.delete(pos - start, axis)
    np.testing.assert_allclose(off, 0.0, atol=1e-12)
    # the point on the axis line closest to the cursor ray (no other point on the line is closer)
    ray = unproject_ray(px[0] + [dx, dy], m, VIEWPORT)

    def dist(q: np.ndarray) -> float:
        o = q - ray.origin
        return float(np.linalg.norm(o - np.dot(o, ray.direction) * ray.direction))
    e = np.eye(3)[axis]
    assume(abs(np.dot(e, ray.direction)) < 0.999)
    assert dist(pos) <= min(dist(pos + 1e-3 * e), dist(pos - 1e-3 * e)) + 1e-9


def test_fine_scales_the_motion_and_snap_lands_on_the_grid() -> None:
    cam = camera()
    m = vp(cam)
    start = np.array([0.3, 0.2, 0.1])
    px, _, _ = project([start], m, VIEWPORT)
    drag = Drag.begin(start, px[0], m, VIEWPORT, forward(cam), grid=0.5)
    cursor = px[0] + [57.0, -23.0]
    full = drag.position(cursor)
    fine = drag.position(cursor, Modifiers(fine=True))
    np.testing.assert_allclose(fine - start, FINE_SCALE * (full - start), atol=1e-12)
    snapped = drag.position(cursor, Modifiers(snap=True))
    np.testing.assert_allclose(snapped / 0.5, np.round(snapped / 0.5), atol=1e-12)
    assert np.linalg.norm(snapped - full) <= 0.5 * np.sqrt(3) / 2 + 1e-12
    on_x = drag.position(cursor, Modifiers(axis=0, snap=True))
    assert on_x[0] / 0.5 == pytest.approx(round(on_x[0] / 0.5))
    np.testing.assert_allclose(on_x[1:], start[1:])


def test_rebased_drag_does_not_jump() -> None:
    cam = camera()
    m = vp(cam)
    start = np.zeros(3)
    px, _, _ = project([start], m, VIEWPORT)
    drag = Drag.begin(start, px[0], m, VIEWPORT, forward(cam))
    cursor = px[0] + [40.0, 10.0]
    here = drag.position(cursor)
    slow = drag.rebased(cursor, Modifiers())
    np.testing.assert_allclose(slow.position(cursor, Modifiers(fine=True)), here, atol=1e-9)
    further = slow.position(cursor + np.array([10.0, 0.0]), Modifiers(fine=True))
    step = drag.position(cursor + np.array([10.0, 0.0])) - here
    np.testing.assert_allclose(further - here, FINE_SCALE * step, atol=1e-9)


def test_drag_looking_down_the_locked_axis_falls_back_to_the_plane() -> None:
    cam = OrbitCamera.look_at([0.0, 0.0, 20.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 45.0)
    m = vp(cam)
    drag = Drag.begin(np.zeros(3), [320.0, 180.0], m, VIEWPORT, forward(cam))
    pos = drag.position([350.0, 180.0], Modifiers(axis=2))
    np.testing.assert_allclose(pos, 0.0, atol=1e-9)  # no motion along the view axis: none


RECT = (400.0, 30.0, 200.0, 100.0)


def test_inset_time_and_marker_x_are_inverse() -> None:
    for t in (0.0, 12.5, 60.0):
        x = float(inset_x(t, RECT, (0.0, 60.0)))
        assert inset_time(x, RECT, (0.0, 60.0)) == pytest.approx(t)
    assert float(inset_x(0.0, RECT, (0.0, 60.0))) == 400.0
    assert float(inset_x(60.0, RECT, (0.0, 60.0))) == 600.0


def test_inset_key_pick_and_retime_stays_between_neighbours() -> None:
    times = [0.0, 10.0, 35.0, 50.0, 55.0, 60.0]
    y = VIEWPORT[1] - 60.0  # inside the rect (bottom-left origin y 30..130)
    x2 = float(inset_x(35.0, RECT, (0.0, 60.0)))
    assert pick_inset_key([x2 + 2.0, y], times, RECT, (0.0, 60.0), VIEWPORT[1]) == 2
    assert pick_inset_key([x2 + 2.0, 10.0], times, RECT, (0.0, 60.0), VIEWPORT[1]) is None
    assert retime_drag(35.0, 20.0, RECT, (0.0, 60.0), 10.0, 50.0) == pytest.approx(41.0)
    assert retime_drag(35.0, 500.0, RECT, (0.0, 60.0), 10.0, 50.0) < 50.0
    assert retime_drag(35.0, -500.0, RECT, (0.0, 60.0), 10.0, 50.0) > 10.0
    assert retime_drag(35.0, 21.0, RECT, (0.0, 60.0), 10.0, 50.0, snap=0.5) == 41.5
    assert retime_drag(60.0, 100.0, RECT, (0.0, 60.0), 55.0, None) == pytest.approx(90.0)
