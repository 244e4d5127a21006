"""viewer.geometry / viewer.mesh / viewer.hud numpy builders: layouts, ranges, oracles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from viewer import geometry as geo
from viewer import hud, mesh

finite = st.floats(-100, 100, allow_nan=False, width=64)


@given(st.integers(2, 200))
def test_polyline_vertices_pair_every_point_with_its_neighbours(m) -> None:
    rng = np.random.default_rng(m)
    p = rng.normal(size=(m, 3))
    v, idx = geo.polyline_vertices(p, 3.0, (1, 0, 0))
    assert v.dtype == np.float32 and v.shape == (2 * m, geo.LINE_STRIDE)
    assert idx.dtype == np.uint32 and len(idx) == 6 * (m - 1)
    assert idx.max() == 2 * m - 1
    np.testing.assert_allclose(v[0::2, 0:3], p, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(v[2::2, 3:6], p[:-1], rtol=1e-6, atol=1e-6)  # prev
    np.testing.assert_allclose(v[0:-2:2, 6:9], p[1:], rtol=1e-6, atol=1e-6)  # next
    assert set(np.unique(v[:, 9])) == {-1.0, 1.0}
    np.testing.assert_array_equal(v[:, 10], 3.0)
    np.testing.assert_array_equal(v[:, 11:15], np.tile([1, 0, 0, 1], (2 * m, 1)))
    # each segment's two triangles use exactly the 4 vertices of points i and i+1
    tris = idx.reshape(-1, 6)
    for i in (0, m - 2):
        assert set(tris[i]) == {2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3}


def test_segments_and_merge_offset_indices() -> None:
    a = np.array([[0, 0, 0], [1, 1, 1.0]])
    b = np.array([[1, 0, 0], [2, 2, 2.0]])
    v1, i1 = geo.segment_vertices(a, b, [1.0, 2.0], [(1, 0, 0), (0, 1, 0)])
    v2, i2 = geo.polyline_vertices([[0, 0], [1, 1], [2, 0]], 2.0, (0, 0, 1, 0.5))
    v, i = geo.merge_lines([(v1, i1), (v2, i2)])
    assert len(v) == 8 + 6 and len(i) == 12 + 12
    assert i[12:].min() == 8 and i.max() == len(v) - 1
    np.testing.assert_array_equal(v[8:, 2], 0.0)  # 2-D points lifted to z = 0
    np.testing.assert_array_equal(v1[:4, 10], 1.0)
    np.testing.assert_array_equal(v1[4:, 10], 2.0)


def test_sprite_instances_layout() -> None:
    c = np.arange(12.0).reshape(4, 3)
    s = geo.sprite_instances(c, [1, 2, 3, 4], (1, 1, 1), geo.SHAPE_DIAMOND)
    assert s.shape == (4, geo.SPRITE_STRIDE) and s.dtype == np.float32
    np.testing.assert_array_equal(s[:, 6], [1, 2, 3, 4])
    np.testing.assert_array_equal(s[:, 12], geo.SHAPE_DIAMOND)
    t = geo.sprite_instances(c, (7.0, 1.0), (1, 1, 1), geo.SHAPE_RECT, dirs=np.ones((4, 3)))
    np.testing.assert_array_equal(t[:, 6:8], np.tile([7.0, 1.0], (4, 1)))
    np.testing.assert_array_equal(t[:, 3:6], 1.0)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: geo.polyline_vertices(np.ones((3, 4)), 1, (1, 1, 1)), r"\(N, 2\) or \(N, 3\)"),
        (lambda: geo.polyline_vertices([[0, 0, np.nan], [1, 1, 1]], 1, (1, 1, 1)), "NaN"),
        (lambda: geo.segment_vertices(np.ones((2, 3)), np.ones((3, 3)), 1, (1, 1, 1)), "differ"),
        (lambda: geo.sprite_instances(np.ones((2, 3)), [1, 2, 3], (1, 1, 1)), "marker sizes"),
        (lambda: geo.polyline_vertices(np.ones((3, 3)), 1, np.ones((2, 3))), "colours"),
    ],
)
def test_bad_geometry_input_is_one_clear_error(call, match) -> None:
    with pytest.raises(ValueError, match=match):
        call()


@given(st.floats(1e-6, 1e6), st.integers(2, 40))
def test_nice_step_is_round_and_near_the_target_count(span, count) -> None:
    step = geo.nice_step(span, count)
    mantissa = step / 10.0 ** math.floor(math.log10(step) + 1e-9)
    assert min(abs(mantissa - m) for m in (1.0, 2.0, 5.0)) < 1e-6
    n = span / step
    assert count / 2.5 - 1e-6 <= n <= count * 1.0 + 1e-6


@given(
    st.tuples(finite, finite, finite),
    st.tuples(*[st.floats(0.1, 50)] * 3),
    st.sampled_from([(0, 1, 0), (0, 0, 1), (1, 0, 0)]),
)
def test_grid_lies_below_the_scene_and_covers_it(lo, size, up) -> None:
    lo = np.array(lo)
    hi = lo + np.array(size)
    s, e, major, step, height = geo.grid_segments(lo, hi, up)
    ax = geo.up_axis(up)
    pts = np.vstack([s, e])
    np.testing.assert_array_equal(pts[:, ax], height)
    assert height < lo[ax] or height < 0
    others = [i for i in range(3) if i != ax]
    assert np.all(pts[:, others].min(axis=0) <= lo[others])
    assert np.all(pts[:, others].max(axis=0) >= hi[others])
    # every fifth line is major: on each axis, any 5 neighbouring lines hold one (an axis
    # with fewer lines may have none; the old oracle counted both axes together)
    for ax_i in others:
        along = s[:, ax_i] == e[:, ax_i]
        assert major[along].any() or along.sum() < 5
        k = np.rint(s[along, ax_i] / step).astype(int)
        np.testing.assert_array_equal(major[along], k % 5 == 0)
    # lines are spaced by exactly `step`
    xs = np.unique(np.round(s[:, others[0]][s[:, others[0]] == e[:, others[0]]] / step, 6))
    np.testing.assert_allclose(np.diff(xs), 1.0)


def test_axes_are_red_green_blue_along_xyz() -> None:
    s, e, c = geo.axes_segments(2.0)
    np.testing.assert_array_equal(e - s, 2.0 * np.eye(3))
    assert np.argmax(c, axis=1).tolist() == [0, 1, 2]


@given(
    st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 1e-3)
)
def test_rotation_matrix_matches_scipy(q) -> None:
    r = mesh.rotation_matrix(q)
    np.testing.assert_allclose(r, Rotation.from_quat(q).as_matrix(), atol=1e-12)


def test_pose_matrix_places_the_dart_nose_forward() -> None:
    q = Rotation.from_euler("z", 90, degrees=True).as_quat()  # x -> y
    m = mesh.pose_matrix((1, 2, 3), q, 2.0)
    nose = m @ np.array([0.6, 0, 0, 1.0])
    np.testing.assert_allclose(nose[:3], (1, 2 + 1.2, 3), atol=1e-12)


def test_dart_has_a_front_and_a_top() -> None:
    v = mesh.dart_vertices()
    assert v.shape[1] == mesh.MESH_STRIDE and len(v) % 3 == 0
    tris = v.reshape(-1, 3, mesh.MESH_STRIDE)
    np.testing.assert_array_equal(tris[:, :, 7:10], np.tile(np.eye(3), (len(tris), 1, 1)))
    # the edge the two wings share (nose to tail notch) never fades: no seam down the middle
    for tri in tris:
        for k in range(3):
            a, b = np.delete(tri[:, :3], k, axis=0)
            on_centre_line = abs(a[2]) < 1e-6 and abs(b[2]) < 1e-6 and abs(a[1]) + abs(b[1]) < 1e-6
            if on_centre_line:
                assert tri[0, 10 + k] == 0.0
    pos = v[:, :3]
    assert pos[:, 0].argmax() == 0 or pos[:, 0].max() == pytest.approx(0.6)
    # the fin (paler tint) sticks up, the keel only a little down: top is unmistakable
    fin = pos[v[:, 6] > 0]
    assert fin[:, 1].max() > 3 * -pos[:, 1].min()
    np.testing.assert_allclose(np.linalg.norm(v[:, 3:6], axis=1), 1.0, rtol=1e-6)
    # the origin (the point on the curve) is on the wing's centre line
    assert pos[:, 0].min() < 0 < pos[:, 0].max()


def test_graph_points_fill_the_unit_square() -> None:
    t = np.linspace(2, 12, 50)
    s = 3.0 * (t - 2) ** 2
    g = hud.graph_points(t, s)
    assert g[0, 0] == 0 and g[-1, 0] == 1 and g[-1, 1] == 1 and g[0, 1] == 0
    with pytest.raises(ValueError, match="matching t and s"):
        hud.graph_points([0.0], [0.0])


@given(st.floats(0.1, 100.0), st.floats(1e-5, 1e-2))
@example(1.0, 1.6011620919830383e-05)  # a sample past each whole count: 5.5 % over (random profile)
def test_thin_polyline_keeps_circle_chords_within_tolerance(radius, rel_tol) -> None:
    a = np.linspace(0, 2 * np.pi, 20001)
    circle = radius * np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
    tol = rel_tol * radius
    kept = geo.thin_polyline(circle, tol, max_chord=10 * radius)
    ang = np.unwrap(np.arctan2(kept[:, 1], kept[:, 0]))
    sagitta = radius * (1 - np.cos(np.diff(ang) / 2))  # closed form for a chord of a circle
    assert sagitta.max() <= tol * 1.05
    # and it is thinned: within a factor of ~2 of the fewest chords that can do it
    fewest = 2 * np.pi / (2 * np.arccos(1 - min(tol / radius, 1.0)))
    assert len(kept) - 1 <= 2.2 * fewest + 2
    np.testing.assert_array_equal(kept[[0, -1]], circle[[0, -1]])


def test_thin_polyline_keeps_corners_and_caps_chord_length() -> None:
    t = np.linspace(0, 1, 1001)[:, None]
    path = np.vstack([t * [10.0, 0, 0], [10.0, 0, 0] + t[1:] * [0, 10.0, 0]])
    kept = geo.thin_polyline(path, 1e-3, max_chord=2.5)
    assert any(np.allclose(k, [10, 0, 0]) for k in kept)  # the corner
    assert np.linalg.norm(np.diff(kept, axis=0), axis=1).max() <= 2.5 + 0.011
    assert len(kept) <= 12


@given(
    st.lists(
        st.tuples(*[st.floats(-1.0, 1.0) for _ in range(4)]).filter(
            lambda q: sum(c * c for c in q) > 1e-3
        ),
        min_size=1,
        max_size=6,
    )
)
def test_batched_rotation_matrices_match_scipy_and_the_single_one(quats) -> None:
    q = np.array(quats)
    got = mesh.rotation_matrices(q)
    np.testing.assert_allclose(got, Rotation.from_quat(q).as_matrix(), atol=1e-12)
    for qi, m in zip(q, got, strict=True):
        np.testing.assert_allclose(m, mesh.rotation_matrix(qi), atol=1e-12)
    np.testing.assert_array_equal(mesh.rotation_matrices([[0.0, 0.0, 0.0, 0.0]])[0], np.eye(3))


def test_hull_points_hold_every_dart_vertex_and_the_triad() -> None:
    hull = mesh.hull_points()
    verts = mesh.dart_vertices()[:, :3].astype(np.float64)
    assert all(np.isclose(hull, v, atol=1e-7).all(axis=1).any() for v in verts)
    _, ends, _ = mesh.triad_segments()
    assert all(np.isclose(hull, e).all(axis=1).any() for e in ends)


def test_characters_the_font_lacks_fall_back_to_their_base_letter() -> None:
    """Pillow's built-in font has no "é": before, "Bézier" showed a missing-glyph box."""
    cache = hud.glyph_cache(15)
    np.testing.assert_array_equal(cache.glyph("é")[0], cache.glyph("e")[0])
    box = hud.glyph_cache(15).glyph("\uffff")[0]
    for ch in "é→Δ":
        mask = hud.glyph_cache(15).glyph(ch)[0]
        assert not (mask.shape == box.shape and np.array_equal(mask, box))
    # characters the font has are its own (not replaced)
    assert not np.array_equal(cache.glyph("°")[0], cache.glyph("?")[0])
