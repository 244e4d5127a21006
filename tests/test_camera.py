"""OrbitCamera against closed-form look-at / perspective matrices (no pyrr in the oracle)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from viewer.camera import OrbitCamera, gl_bytes

coord = st.floats(-50, 50, allow_nan=False, width=64)
vec3 = st.tuples(coord, coord, coord).map(np.array)


def closed_form_view(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """gluLookAt, written out."""
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def closed_form_perspective(fov: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective, written out."""
    f = 1.0 / math.tan(math.radians(fov) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def _ok(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> bool:
    d = eye - target
    n = np.linalg.norm(d)
    return bool(n > 1e-2 and abs(d @ up) / n < 0.99)


@given(vec3, vec3, st.sampled_from([(0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]))
def test_view_matrix_matches_closed_form_look_at(eye, target, up) -> None:
    up = np.array(up)
    assume(_ok(eye, target, up))
    cam = OrbitCamera.look_at(eye, target, up)
    np.testing.assert_allclose(cam.eye, eye, atol=1e-9 * max(1.0, np.abs(eye).max()))
    expected = closed_form_view(eye, target, up)
    scale = max(1.0, float(np.abs(eye).max()))
    np.testing.assert_allclose(cam.view_matrix(), expected, atol=2e-5 * scale)


@given(st.floats(10, 120), st.floats(0.2, 5.0), st.floats(0.01, 1.0), st.floats(2.0, 1000.0))
def test_projection_matches_closed_form_perspective(fov, aspect, near, far) -> None:
    cam = OrbitCamera.look_at((0, 0, 5), (0, 0, 0), fov=fov)
    cam.near, cam.far = near, far
    np.testing.assert_allclose(
        cam.projection_matrix(aspect),
        closed_form_perspective(fov, aspect, near, far),
        rtol=1e-5,
        atol=1e-6,
    )


def test_matrices_are_float32_and_upload_column_major() -> None:
    cam = OrbitCamera.look_at((1, 2, 3), (0, 0, 0))
    v = cam.view_matrix()
    assert v.dtype == np.float32 and v.shape == (4, 4)
    raw = np.frombuffer(gl_bytes(v), dtype="f4")
    # GLSL reads column by column: the first four floats are the first column.
    np.testing.assert_array_equal(raw[:4], v[:, 0])


def test_view_projection_puts_target_at_screen_centre_and_near_plane_at_minus_one() -> None:
    cam = OrbitCamera.look_at((3, 4, 5), (1, 0, -1), fov=50)
    clip = cam.view_projection(16 / 9) @ np.array([1.0, 0.0, -1.0, 1.0])
    np.testing.assert_allclose(clip[:2] / clip[3], 0.0, atol=1e-6)
    near, _ = cam.clip_planes()
    eye_to_target = np.array([1.0, 0.0, -1.0]) - cam.eye
    p = cam.eye + eye_to_target / np.linalg.norm(eye_to_target) * near
    clip = cam.view_projection(1.0) @ np.append(p, 1.0)
    assert clip[2] / clip[3] == pytest.approx(-1.0, abs=1e-4)


@given(st.floats(-720, 720), st.floats(-200, 200))
def test_orbit_keeps_target_and_distance_and_clamps_pitch(dx, dy) -> None:
    cam = OrbitCamera.look_at((0, 3, 8), (1, 1, 1))
    d0 = np.linalg.norm(cam.eye - cam.target)
    cam.orbit(dx, dy)
    np.testing.assert_allclose(cam.target, (1, 1, 1))
    assert np.linalg.norm(cam.eye - cam.target) == pytest.approx(d0, rel=1e-9)
    assert abs(cam.pitch) <= math.radians(89.0) + 1e-12
    assert np.all(np.isfinite(cam.view_matrix()))


def test_orbit_by_yaw_rotates_eye_about_up() -> None:
    cam = OrbitCamera.look_at((0, 0, 5), (0, 0, 0))
    cam.orbit(90.0, 0.0)
    # a quarter turn about +y takes +z to +x (right-handed)
    np.testing.assert_allclose(cam.eye, (5, 0, 0), atol=1e-9)


def test_pan_moves_target_in_the_view_plane_and_zoom_scales_distance() -> None:
    cam = OrbitCamera.look_at((0, 0, 10), (0, 0, 0), fov=60)
    forward = cam.target - cam.eye
    cam.pan(0.5, 0.0)
    moved = cam.target - np.zeros(3)
    assert abs(moved @ forward) < 1e-9
    height = 2 * 10 * math.tan(math.radians(30))
    assert np.linalg.norm(moved) == pytest.approx(0.5 * height)
    assert moved[0] < 0  # dragging right slides the world right: the target goes left
    cam.zoom(2)
    assert cam.distance == pytest.approx(10 * 0.81)
    cam.zoom(-2)
    assert cam.distance == pytest.approx(10)


@given(vec3, st.tuples(st.floats(0.01, 30), st.floats(0.01, 30), st.floats(0.01, 30)))
def test_frame_fits_every_corner_of_the_box_in_view(lo, size) -> None:
    hi = lo + np.array(size)
    cam = OrbitCamera.look_at((3, 5, 7), (0, 0, 0), fov=45)
    cam.frame(lo, hi)
    corners = np.array(
        [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    clip = corners @ cam.view_projection(1.0).T
    ndc = clip[:, :3] / clip[:, 3:]
    assert np.all(clip[:, 3] > 0)
    assert np.all(np.abs(ndc) <= 1.0 + 1e-9)


def test_copy_is_independent() -> None:
    cam = OrbitCamera.look_at((0, 0, 5), (0, 0, 0))
    other = cam.copy()
    other.pan(1, 1)
    other.orbit(10, 10)
    np.testing.assert_allclose(cam.target, 0)
    assert cam.yaw != other.yaw


def test_from_scene_uses_eye_target_up_fov() -> None:
    class Cam:
        eye = np.array([2.0, 3.0, 4.0])
        target = np.array([1.0, 0.0, 0.0])
        up = np.array([0.0, 0.0, 1.0])
        fov = 30.0

    cam = OrbitCamera.from_scene(Cam())
    np.testing.assert_allclose(cam.eye, Cam.eye, atol=1e-12)
    assert cam.fov == 30.0
    np.testing.assert_allclose(
        cam.view_matrix(), closed_form_view(Cam.eye, Cam.target, Cam.up), atol=1e-6
    )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"eye": (0, 0, 0), "target": (0, 0, 0)}, "eye and target must differ"),
        ({"eye": (0, 0, 1), "target": (0, 0, 0), "up": (0, 0, 0)}, "up"),
        ({"eye": (0, np.nan, 1), "target": (0, 0, 0)}, "eye must be 3 finite"),
        ({"eye": (0, 0, 1), "target": (0, 0, 0), "fov": 0.0}, "fov"),
    ],
)
def test_bad_camera_input_is_one_clear_error(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        OrbitCamera.look_at(**kwargs)
    with pytest.raises(ValueError, match="aspect"):
        OrbitCamera.look_at((0, 0, 1), (0, 0, 0)).projection_matrix(0.0)
