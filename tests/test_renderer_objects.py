"""Object size and axis triads follow the scene: darts never hide a crowd's paths, a far
dart stays readable, triads only where they can be read.

Oracles: the camera's projection (checked against closed forms in test_camera), pixels
of real offscreen frames, and scale/translation invariance of the size rule.
"""

from __future__ import annotations

from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, framebuffer, load, read_rgb
from glsupport import project as project_to
from hypothesis import assume, given
from hypothesis import strategies as st

from viewer import geometry as geo
from viewer import renderer as rmod
from viewer import scene_geometry as sg
from viewer.camera import OrbitCamera
from viewer.options import ViewOptions
from viewer.renderer import Renderer

pytestmark = pytest.mark.usefixtures("no_gl_error")

SIZE = (640, 360)


@pytest.fixture(scope="module")
def crowd() -> Any:
    return load("crowd.json")


@pytest.fixture(scope="module")
def crowd_renderer(ctx: moderngl.Context, crowd: Any) -> Iterator[Renderer]:
    r = Renderer(ctx, crowd, SIZE, samples=0)
    yield r
    r.release()


def grab(r: Renderer, fbo: moderngl.Framebuffer, t: float, cam: OrbitCamera, **show: bool) -> Any:
    r.render(fbo, t, cam, ViewOptions(**{**NOTHING, **show}))
    return read_rgb(fbo).astype(int)


def project(cam: OrbitCamera, pts: Any, size: tuple[int, int] = SIZE) -> np.ndarray:
    return project_to(cam, pts, size)


def changed(a: np.ndarray, b: np.ndarray, tol: int = 24) -> np.ndarray:
    return np.abs(a - b).max(axis=2) > tol


def test_crowd_darts_leave_the_paths_visible(crowd_renderer, target, crowd) -> None:
    """Before: darts 9 % of the scene diagonal long hid 60 % of the crowd's curve pixels."""
    cam = OrbitCamera.from_scene(crowd.camera)
    curves = grab(crowd_renderer, target, 3.3, cam, show_curve=True)
    both = grab(crowd_renderer, target, 3.3, cam, show_curve=True, show_object=True)
    bg = np.rint(np.array(ViewOptions().background) * 255)
    curve_px = np.abs(curves - bg).max(axis=2) > 24
    covered = changed(curves, both) & curve_px
    assert curve_px.sum() > 5000
    assert covered.sum() / curve_px.sum() < 0.2
    # and every dart is still there: a patch at each projected position on screen
    pos = project(cam, crowd.evaluate(3.3).positions)
    drawn = changed(curves, both, tol=10)
    inside = (
        (pos[:, 0] > 2) & (pos[:, 0] < SIZE[0] - 2) & (pos[:, 1] > 2) & (pos[:, 1] < SIZE[1] - 2)
    )
    ys, xs = np.nonzero(drawn)
    lit = np.column_stack([xs + 0.5, ys + 0.5])
    from scipy.spatial import cKDTree

    d, _ = cKDTree(lit).query(pos[inside])
    assert np.mean(d < 3.0) > 0.9


def test_only_the_first_object_of_a_crowd_has_a_triad(crowd_renderer, target, crowd) -> None:
    cam = OrbitCamera.from_scene(crowd.camera)
    plain = grab(crowd_renderer, target, 3.3, cam, show_object=True)
    triad = grab(crowd_renderer, target, 3.3, cam, show_object=True, show_triad=True)
    diff = changed(plain, triad, tol=10)
    assert diff.sum() > 5, "the first object's triad is drawn"
    first = project(cam, crowd.evaluate(3.3).positions[0])[0]
    ys, xs = np.nonzero(diff)
    dist = np.hypot(xs + 0.5 - first[0], ys + 0.5 - first[1])
    # the triad is 0.7 dart lengths; the dart is a few dozen pixels at most here
    assert dist.max() < 40, "triad pixels far from the first object"


def test_every_object_of_a_small_scene_has_a_triad(ctx, target) -> None:
    scene = load("slerp_vs_squad.toml")
    assert len(scene.objects) == 2
    cam = OrbitCamera.from_scene(scene.camera)
    r = Renderer(ctx, scene, SIZE, samples=0)
    try:
        plain = grab(r, target, 1.0, cam, show_object=True)
        triad = grab(r, target, 1.0, cam, show_object=True, show_triad=True)
    finally:
        r.release()
    diff = changed(plain, triad, tol=10)
    ys, xs = np.nonzero(diff)
    for p in project(cam, scene.evaluate(1.0).positions):
        near = np.hypot(xs + 0.5 - p[0], ys + 0.5 - p[1]) < 60
        assert near.sum() > 5, f"no triad near the object at {p}"


_TARGETS: dict[tuple[int, tuple[int, int]], moderngl.Framebuffer] = {}


def sized_target(ctx: moderngl.Context, size: tuple[int, int]) -> moderngl.Framebuffer:
    """One framebuffer per size for the module (never released while bound)."""
    key = (id(ctx), size)
    if key not in _TARGETS:
        _TARGETS[key] = framebuffer(ctx, size)
    return _TARGETS[key]


def _extent(img: np.ndarray) -> tuple[float, int]:
    """(longest extent in pixels, pixel count) of what differs from the background."""
    bg = np.rint(np.array(ViewOptions().background) * 255)
    ys, xs = np.nonzero(np.abs(img - bg).max(axis=2) > 24)
    if len(xs) < 2:
        return 0.0, len(xs)
    pts = np.column_stack([xs, ys]).astype(float)
    span = max(np.ptp(pts @ np.array([np.cos(a), np.sin(a)])) for a in np.linspace(0, np.pi, 36))
    return float(span), len(xs)


@pytest.mark.parametrize("size", [(640, 360), (1280, 720)])
@pytest.mark.parametrize("zoom", [0.0, -14.0, 6.0])
def test_dart_length_on_screen_is_a_share_of_the_frame_diagonal(ctx, size, zoom) -> None:
    """Before: 0.4 x the distance between key-box centres, whatever the view (0.07 % of
    the lecture's frame). Now OBJECT_FRAME_FRACTION of the diagonal, at any zoom and size,
    unless the path's own size clamps it."""
    scene = load("lecture.toml")
    fbo = sized_target(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    cam = OrbitCamera.from_scene(scene.camera)
    cam.zoom(zoom)
    want = rmod.OBJECT_FRAME_FRACTION * np.hypot(*size)
    try:
        spans = [_extent(grab(r, fbo, t, cam, show_object=True))[0] for t in (20.0, 42.0, 57.0)]
    finally:
        r.release()
    # the longest view of the dart: its length (nose to wing tip is 1.08 lengths)
    assert 0.75 * want <= max(spans) <= 1.15 * want + 2


@pytest.mark.parametrize("size", [(640, 360), (1280, 720)])
@pytest.mark.parametrize("which", ["lecture", "nested loops"])
def test_moving_objects_cover_enough_of_the_frame_to_be_seen(ctx, size, which) -> None:
    """Goal of issue 10: every moving object >= 0.12 % of the frame (before: 0.07 % in the
    lecture, 0.01 % for the inner of two nested loops), with the default view."""
    from nested_loops import nested_loops

    scene = load("lecture.toml") if which == "lecture" else nested_loops()
    fbo = sized_target(ctx, size)
    r = Renderer(ctx, scene, size, samples=0)
    cam = OrbitCamera.from_scene(scene.camera)
    try:
        for t in np.linspace(0.0, scene.duration, 7)[:-1] + 0.3:
            poses = scene.evaluate(float(t))
            for i in range(len(scene.objects)):
                # one object at a time: the others hidden by putting it alone in a scene
                alone = scene.replace(objects=[scene.objects[i]])
                r.set_scene(alone)
                r.render(fbo, float(t), cam, ViewOptions(**{**NOTHING, "show_object": True}))
                _, count = _extent(read_rgb(fbo).astype(int))
                share = count / (size[0] * size[1])
                assert share >= 0.0012, f"{scene.objects[i].name} at t={t:.1f}: {share:.3%}"
                assert poses.positions.shape[0] == len(scene.objects)
    finally:
        r.release()


def test_darts_of_different_paths_differ_in_colour_and_size(ctx) -> None:
    """Objects are told apart: their own colour each, and each dart sized by its own path
    (the inner loop's dart is smaller than the outer's)."""
    from nested_loops import nested_loops

    scene = nested_loops()
    _, largest = rmod.object_sizes(scene)
    assert largest[1] < largest[0]
    colors = {tuple(np.round(o.color, 3)) for o in scene.objects}
    assert len(colors) == len(scene.objects)


def _fake_scene(boxes: list[np.ndarray]) -> Any:
    objs = [SimpleNamespace(curve=SimpleNamespace(keys=k), path_key_points=k) for k in boxes]
    return SimpleNamespace(objects=objs)


keysets = st.lists(
    st.lists(
        st.tuples(*[st.floats(-50, 50, allow_nan=False) for _ in range(3)]),
        min_size=2,
        max_size=6,
    ),
    min_size=1,
    max_size=7,
)


@given(keysets, st.floats(0.01, 100.0), st.tuples(*[st.floats(-100, 100) for _ in range(3)]))
def test_object_sizes_scale_with_the_scene_and_ignore_where_it_is(keys, k, shift) -> None:
    boxes = [np.array(ks, dtype=np.float64) for ks in keys]
    assume(np.linalg.norm(np.ptp(np.vstack(boxes), axis=0)) > 1e-3)  # a scene with a size
    size, largest = rmod.object_sizes(_fake_scene(boxes))
    moved, moved_largest = rmod.object_sizes(_fake_scene([k * b + np.array(shift) for b in boxes]))
    # scale invariance up to the rounding of the shifted keys (|shift| <= 100)
    atol = 1e-9 * k + 1e-12 * 100
    np.testing.assert_allclose(moved, k * size, rtol=1e-6, atol=atol)
    np.testing.assert_allclose(moved_largest, k * largest, rtol=1e-6, atol=atol)
    assert np.all(size > 0) and np.all(largest >= size)
    # a dart is never longer than OBJECT_PATH_SCALE of its own keys' box (when it has one)
    own = np.array([np.linalg.norm(np.ptp(b, axis=0)) for b in boxes])
    diag = np.linalg.norm(np.ptp(np.vstack(boxes), axis=0))
    if sg.is_crowd(len(boxes)):
        limit = np.maximum(sg.OBJECT_CROWD_PATH * own, sg.OBJECT_MIN_SIZE * diag)
    else:
        limit = np.maximum(sg.OBJECT_PATH_SCALE * own, sg.OBJECT_STILL_SCALE * diag)
    assert np.all(largest <= limit * (1 + 1e-9) + atol)


def test_crowd_darts_are_shorter_than_the_gap_to_their_neighbours(crowd) -> None:
    smallest, size = rmod.object_sizes(crowd)  # a crowd's darts never grow past `size`
    assert np.all(smallest <= size)
    centres = np.array(
        [(np.min(o.curve.keys, axis=0) + np.max(o.curve.keys, axis=0)) / 2 for o in crowd.objects]
    )
    d = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    np.fill_diagonal(d, np.inf)
    # two neighbouring darts side by side still leave a gap between them
    assert np.all(size + size[d.argmin(axis=1)] < d.min(axis=1))
    assert rmod.triad_count(len(crowd.objects)) == 1
    assert rmod.triad_count(3) == 3


def test_crowd_markers_and_ticks_are_smaller(crowd_renderer, target, crowd) -> None:
    """A hundred paths' gold key discs at full size cover the paths (before: median key
    disc ~180 px at 640x360); in a crowd they shrink to CROWD_KEY_SCALE and take each
    object's own colour, so no gold disc is left."""
    from scipy import ndimage

    cam = OrbitCamera.from_scene(crowd.camera)
    img = grab(crowd_renderer, target, 3.3, cam, show_keys=True)
    bg = np.rint(np.array(ViewOptions().background) * 255)
    disc = np.abs(img - bg).max(axis=2) > 40
    labels, n = ndimage.label(disc)
    areas = np.bincount(labels.ravel())[1:]
    assert n > 100
    r = rmod.KEY_RADIUS * sg.CROWD_KEY_SCALE + geo.OUTLINE
    assert np.median(areas) <= np.pi * (r + 1.0) ** 2
    assert np.median(areas) >= np.pi * (r - 2.0) ** 2  # still a visible disc
    # each disc's fill (its brightest pixel) is one of the crowd's own colours
    palette = np.rint(np.array([o.color[:3] for o in crowd.objects]) * 255)
    at = ndimage.maximum_position(img.sum(axis=2), labels, np.arange(1, n + 1))
    fill = np.array([img[y, x] for y, x in at])
    near = np.abs(fill[:, None] - palette[None]).max(axis=2).min(axis=1) < 30
    assert near.mean() > 0.6  # the rest: discs merged with a neighbour, or anti-aliased


def test_a_lone_path_keeps_full_size_markers(ctx, target) -> None:
    from scipy import ndimage

    scene = load("lecture.toml")
    r = Renderer(ctx, scene, SIZE, samples=0)
    try:
        img = grab(r, target, 3.3, OrbitCamera.from_scene(scene.camera), show_keys=True)
    finally:
        r.release()
    want = np.rint(np.array(rmod.KEY_MARKER[:3]) * 255)
    labels, _ = ndimage.label(np.abs(img - want).max(axis=2) < 40)
    areas = np.bincount(labels.ravel())[1:]
    big = areas[areas > 20]  # the discs (label text is thin)
    assert len(big) >= 5
    assert np.median(big) >= np.pi * (rmod.KEY_RADIUS - 1.5) ** 2
