"""Renderer pixels on an offscreen EGL context, checked against projected anim geometry.

Oracles: the camera's projection (itself checked against closed forms in test_camera),
dense curve samples from `curve.evaluate`, arc length by scipy quadrature, connected
components by scipy.ndimage.label.
"""

from __future__ import annotations

import gc
import itertools
from collections.abc import Iterator
from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, framebuffer, load, read_rgb
from glsupport import project as project_to
from scipy import integrate, ndimage
from scipy.spatial import cKDTree

from viewer import renderer as rmod
from viewer.camera import OrbitCamera
from viewer.options import ViewOptions
from viewer.renderer import Renderer

pytestmark = pytest.mark.usefixtures("no_gl_error")

W, H = 320, 240
SIZE = (W, H)  # of glsupport's `target` framebuffer
KEYS = [[0.0, 0.0, 0.0], [2.0, 0.0, 3.0], [4.0, 0.0, -1.0], [6.0, 0.0, 2.0], [8.0, 0.0, 0.0]]
TIMES = [0.0, 2.0, 3.0, 4.0, 6.0]
COLOR = (0.9, 0.3, 0.2)


def scene_toml(
    family: str, keys: list[list[float]] = KEYS, extra: str = "", weights: list[float] | None = None
) -> str:
    w = weights or [1.0] * len(keys)
    rows = ",\n".join(
        f"  {{ t = {t}, p = [{p[0]}, {p[1]}, {p[2]}], weight = {wk} }}"
        if weights
        else f"  {{ t = {t}, p = [{p[0]}, {p[1]}, {p[2]}] }}"
        for t, p, wk in zip(TIMES, keys, w, strict=True)
    )
    return f"""
title = "test scene"
fps = 10
duration = 6
[camera]
eye = [4.0, 11.0, 1.0]
target = [4.0, 0.0, 0.5]
up = [0.0, 1.0, 0.0]
fov = 50
[[objects]]
name = "dart"
spline = "{family}"
timing = "arclength"
color = [{COLOR[0]}, {COLOR[1]}, {COLOR[2]}]
{extra}
keys = [
{rows}
]
"""


def make_scene(
    family: str = "catmull-rom", extra: str = "", weights: list[float] | None = None
) -> Any:
    from anim.scene import loads_scene

    return loads_scene(scene_toml(family, extra=extra, weights=weights))


@pytest.fixture(scope="module")
def scene() -> Any:
    return make_scene()


@pytest.fixture(scope="module")
def rend(ctx: moderngl.Context, scene: Any) -> Iterator[Renderer]:
    r = Renderer(ctx, scene, (W, H), samples=4)
    yield r
    r.release()


def grab(
    r: Renderer, fbo: moderngl.Framebuffer, t: float, cam: OrbitCamera, opt: ViewOptions
) -> np.ndarray:
    """Render and read back as (H, W, 3), row 0 at the top."""
    r.render(fbo, t, cam, opt)
    return read_rgb(fbo)


def project(cam: OrbitCamera, pts: np.ndarray, size: tuple[int, int] = (W, H)) -> np.ndarray:
    """World points → pixel coordinates (x right, y down, pixel centres at +0.5)."""
    return project_to(cam, pts, size)


def lit(img: np.ndarray, background: tuple[float, float, float], tol: int = 24) -> np.ndarray:
    bg = np.rint(np.array(background) * 255)
    return np.abs(img.astype(int) - bg).max(axis=2) > tol


def pixel_centres(mask: np.ndarray) -> np.ndarray:
    ys, xs = np.nonzero(mask)
    return np.column_stack([xs + 0.5, ys + 0.5])


def dense_curve(track: Any, n: int = 20000) -> np.ndarray:
    u0, u1 = track.curve.domain
    return np.asarray(track.curve.evaluate(np.linspace(u0, u1, n)))


def cam_of(scene: Any) -> OrbitCamera:
    return OrbitCamera.from_scene(scene.camera)


# ----------------------------------------------------------------------------- object
def test_object_has_its_colour_at_its_projected_position_and_moves(rend, target, scene) -> None:
    cam = cam_of(scene)
    opt_off = ViewOptions(**{**NOTHING, "show_grid": True, "show_curve": True})
    opt_on = ViewOptions(**{**NOTHING, "show_grid": True, "show_curve": True, "show_object": True})
    centres = []
    for t in (1.0, 4.5):
        without = grab(rend, target, t, cam, opt_off)
        with_obj = grab(rend, target, t, cam, opt_on)
        diff = np.abs(with_obj.astype(int) - without.astype(int)).max(axis=2) > 10
        assert diff.sum() > 30, "the object covers a visible patch"
        pos = scene.evaluate(t).positions[0]
        px, py = project(cam, pos)[0]
        ix, iy = int(px), int(py)
        assert diff[iy, ix], "the object is drawn where its pose projects"
        rgb = with_obj[iy - 1 : iy + 2, ix - 1 : ix + 2].reshape(-1, 3).astype(float).mean(0)
        cos = rgb @ np.array(COLOR) / (np.linalg.norm(rgb) * np.linalg.norm(COLOR))
        assert cos > 0.98, f"object pixel {rgb} is not the object's colour {COLOR}"
        centres.append(pixel_centres(diff).mean(axis=0))
        # the patch is centred on the projected pose (within the dart's own size)
        assert np.linalg.norm(centres[-1] - (px, py)) < np.sqrt(diff.sum())
    moved = np.linalg.norm(centres[1] - centres[0])
    expect = np.linalg.norm(
        np.diff(project(cam, scene.evaluate_many([1.0, 4.5]).positions[:, 0]), axis=0)
    )
    assert moved == pytest.approx(expect, rel=0.25, abs=3.0)
    assert moved > 20


# ----------------------------------------------------------------------------- curve
def test_curve_pixels_lie_along_the_projected_curve_and_cover_it(rend, target, scene) -> None:
    cam = cam_of(scene)
    opt = ViewOptions(**{**NOTHING, "show_curve": True})
    img = grab(rend, target, 0.0, cam, opt)
    mask = lit(img, opt.background)
    samples = project(cam, dense_curve(scene.objects[0]))
    tree = cKDTree(samples)
    dist, _ = tree.query(pixel_centres(mask))
    # constant pixel width: nothing lit farther than half the width (+ AA ramp, + pixel)
    assert dist.max() <= rmod.CURVE_WIDTH / 2 + 1.5
    # the line is solid: every projected sample has lit pixels next to it
    inside = (
        (samples[:, 0] > 2)
        & (samples[:, 0] < W - 2)
        & (samples[:, 1] > 2)
        & (samples[:, 1] < H - 2)
    )
    back, _ = cKDTree(pixel_centres(mask)).query(samples[inside])
    assert back.max() <= 1.0
    # and about CURVE_WIDTH wide: lit area / projected length
    length_px = np.linalg.norm(np.diff(samples, axis=0), axis=1).sum()
    assert mask.sum() / length_px == pytest.approx(rmod.CURVE_WIDTH + 1, abs=1.2)


@pytest.mark.parametrize(
    ("name", "family"),
    [("lecture", f) for f in ("catmull-rom", "bspline", "nurbs", "bezier", "linear")]
    + [("nurbs_circle", "nurbs"), ("catmull_rom_cusp", "catmull-rom")],
)
def test_no_facet_shows_at_1280x720(name, family) -> None:
    """The drawn polyline stays within a quarter pixel of the true curve on screen."""
    scene = load(f"{name}.toml")
    scene = scene.with_options(spline=family)
    cam = cam_of(scene)
    size = (1280, 720)
    track = scene.objects[0]
    truth = project(cam, dense_curve(track, 200_000), size)
    diag = float(np.linalg.norm(np.subtract(*rmod.key_bounds(scene))))
    drawn = rmod.curve_samples(track, diag)
    assert _chord_error(project(cam, drawn, size), truth) < 0.25
    assert len(drawn) < 400  # thinned: few triangles for a software rasteriser
    # the check can fail: a coarse polyline shows its facets
    if family != "linear":
        coarse = rmod.curve_samples(track, diag, tol=3e-3)
        assert _chord_error(project(cam, coarse, size), truth) > 1.0


def _chord_error(drawn: np.ndarray, truth: np.ndarray) -> float:
    """Largest distance (pixels) from a true curve point to the drawn polyline, measured
    against the polyline resampled every 1/20 pixel."""
    seg = np.diff(drawn, axis=0)
    n = np.maximum(np.ceil(np.linalg.norm(seg, axis=1) * 20).astype(int), 1)
    w = np.concatenate([np.arange(k) / k for k in n])
    fine = np.vstack(
        [np.repeat(drawn[:-1], n, axis=0) + w[:, None] * np.repeat(seg, n, axis=0), drawn[-1:]]
    )
    return float(cKDTree(fine).query(truth)[0].max())


def test_switching_family_changes_pixels_only_where_the_curves_differ(ctx) -> None:
    a, b = make_scene("linear"), make_scene("catmull-rom")
    cam = cam_of(a)
    size = (2 * W, 2 * H)
    opt = ViewOptions(**{**NOTHING, "show_curve": True, "show_grid": True})
    fbo = framebuffer(ctx, size)
    r = Renderer(ctx, a, size, samples=4)
    try:
        img_a = grab(r, fbo, 0.0, cam, opt)
        r.set_scene(b)
        img_b = grab(r, fbo, 0.0, cam, opt)
    finally:
        r.release()
        fbo.release()
    diff = np.abs(img_a.astype(int) - img_b.astype(int)).max(axis=2) > 0
    pa = project(cam, dense_curve(a.objects[0]), size)
    pb = project(cam, dense_curve(b.objects[0]), size)
    assert diff.sum() > 200, "linear and Catmull-Rom differ between the keys"
    reach = rmod.CURVE_WIDTH / 2 + 2.0  # + feather + MSAA samples off the pixel centre
    corner = (rmod.CURVE_WIDTH / 2 + 1.0) * rmod.MITER_LIMIT + 1.0  # mitred corners of linear
    near_key = cKDTree(project(cam, np.array(KEYS), size)).query(pixel_centres(diff))[0] < 8
    da, _ = cKDTree(pa).query(pixel_centres(diff))
    db, _ = cKDTree(pb).query(pixel_centres(diff))
    allowed = np.where(near_key, corner, reach)
    assert np.all(np.minimum(da, db) <= allowed), "pixels changed away from both curves"
    # where the two curves are far apart, both must show up in the difference
    far = cKDTree(pb).query(pa)[0] > 2.5 * reach
    assert far.any()
    hits = cKDTree(pixel_centres(diff)).query(pa[far])[0]
    assert np.all(hits <= 1.0)


def test_families_that_agree_give_identical_frames(rend, target) -> None:
    """Hermite with default tangents is Catmull-Rom (DESIGN.md: the same end tangents and
    central differences): switching between them changes no pixel outside the HUD and
    the control polygon (Hermite shows its tangents there)."""
    a, b = make_scene("hermite"), make_scene("catmull-rom")
    u = np.linspace(*a.objects[0].curve.domain, 501)
    np.testing.assert_array_equal(a.objects[0].curve.evaluate(u), b.objects[0].curve.evaluate(u))
    cam = cam_of(a)
    opt = ViewOptions(show_hud=False, show_polygon=False)
    try:
        rend.set_scene(a)
        img_a = grab(rend, target, 2.2, cam, opt)
        rend.set_scene(b)
        img_b = grab(rend, target, 2.2, cam, opt)
    finally:
        rend.set_scene(make_scene())
    np.testing.assert_array_equal(img_a, img_b)


# ----------------------------------------------------------------------------- ticks
def _quad_length(track: Any) -> float:
    br = np.asarray(track.curve.breakpoints())

    def speed(u: float) -> float:
        return float(np.linalg.norm(track.curve.derivative(u)))

    return sum(
        integrate.quad(speed, lo, hi, epsabs=1e-11, epsrel=1e-11)[0]
        for lo, hi in itertools.pairwise(br)
    )


@pytest.mark.parametrize("mode", ["arclength", "parameter"])
def test_number_of_tick_marks_is_length_over_ds(rend, target, scene, mode) -> None:
    track = scene.objects[0]
    length = _quad_length(track)
    ds = length / 20.4  # 21 ticks, none exactly at the end
    cam = cam_of(scene)
    opt = ViewOptions(**{**NOTHING, "show_ticks": True}, tick_mode=mode, tick_ds=ds)
    img = grab(rend, target, 0.0, cam, opt)
    mask = lit(img, opt.background, tol=60)
    _, count = ndimage.label(mask, structure=np.ones((3, 3)))
    assert count == int(length // ds) + 1 == 21
    # each mode has its own colour; the marks sit on the projected curve
    want = np.rint(np.array(rmod.TICK_COLORS[mode][:3]) * 255)
    ys, xs = np.nonzero(mask)
    strong = np.abs(img[ys, xs].astype(int) - want).max(axis=1) < 40
    assert strong.mean() > 0.3
    d, _ = cKDTree(project(cam, dense_curve(track))).query(pixel_centres(mask))
    assert d.max() <= rmod.TICK_HALF[0] + 2.0


def test_tick_modes_differ_where_u_is_not_distance(rend, target, scene) -> None:
    cam = cam_of(scene)
    imgs = [
        grab(
            rend,
            target,
            0.0,
            cam,
            ViewOptions(**{**NOTHING, "show_ticks": True}, tick_mode=m, tick_ds=1.0),
        )
        for m in ("arclength", "parameter")
    ]
    masks = [lit(i, ViewOptions().background, tol=60) for i in imgs]
    # same number of marks, but in different places
    counts = [ndimage.label(m, structure=np.ones((3, 3)))[1] for m in masks]
    assert counts[0] == counts[1]
    assert (masks[0] ^ masks[1]).sum() > 0.3 * masks[0].sum()


# ----------------------------------------------------------------------------- markers
def test_keys_and_pure_control_points_have_distinct_markers(ctx, target) -> None:
    scene = make_scene("bezier")
    cam = cam_of(scene)
    poly = scene.objects[0].curve.control_polygon()
    opt = ViewOptions(**{**NOTHING, "show_polygon": True, "show_keys": True})
    r = Renderer(ctx, scene, (W, H))
    try:
        img = grab(r, target, 0.0, cam, opt)
        only_p = grab(r, target, 0.0, cam, ViewOptions(**{**NOTHING, "show_polygon": True}))
        only_n = grab(r, target, 0.0, cam, ViewOptions(**{**NOTHING, "show_keys": True}))
    finally:
        r.release()
    px = project(cam, np.asarray(poly.points))
    key_rgb = np.rint(np.array(rmod.KEY_MARKER[:3]) * 255)
    ctl_rgb = np.rint(np.array(rmod.CONTROL_MARKER[:3]) * 255)
    is_key = np.asarray(poly.is_key)
    assert is_key.any() and (~is_key).any()
    for (x, y), k in zip(px, is_key, strict=True):
        if not (3 < x < W - 3 and 3 < y < H - 3):
            continue
        rgb = img[int(y), int(x)].astype(int)
        want, other = (key_rgb, ctl_rgb) if k else (ctl_rgb, key_rgb)
        assert np.abs(rgb - want).max() < 30, (rgb, want)
        assert np.abs(rgb - other).max() > 60
        # P shows the handles (not the keys), N the keys (not the handles)
        alone = (only_n if k else only_p)[int(y), int(x)].astype(int)
        without = (only_p if k else only_n)[int(y), int(x)].astype(int)
        assert np.abs(alone - want).max() < 30
        assert np.abs(without - want).max() > 60


def test_nurbs_weight_shows_as_marker_size(ctx, target) -> None:
    scene = make_scene("nurbs", weights=[1.0, 1.0, 4.0, 1.0, 1.0])
    cam = cam_of(scene)
    opt = ViewOptions(**{**NOTHING, "show_polygon": True, "show_keys": True})
    r = Renderer(ctx, scene, (W, H))
    try:
        img = grab(r, target, 0.0, cam, opt)
    finally:
        r.release()
    poly = scene.objects[0].curve.control_polygon()
    np.testing.assert_allclose(poly.weights, [1, 1, 4, 1, 1])
    marker = np.zeros(img.shape[:2], bool)
    for rgb in (rmod.KEY_MARKER, rmod.CONTROL_MARKER):
        want = np.rint(np.array(rgb[:3]) * 255)
        marker |= np.abs(img.astype(int) - want).max(axis=2) < 40
    labels, _ = ndimage.label(marker)
    px = project(cam, np.asarray(poly.points)).astype(int)
    areas = [(labels == labels[y, x]).sum() if labels[y, x] else 0 for x, y in px]
    assert min(areas) > 0
    # radius grows with sqrt(weight): weight 4 doubles it, about 4x the area
    assert areas[2] / np.mean([areas[1], areas[3]]) == pytest.approx(4.0, rel=0.35)


def test_spacing_dots_keep_apart_on_screen_and_the_ones_near_now_stand_out(
    rend, target, scene
) -> None:
    """Before: a dot at every frame, merged into one band at the default zoom. Now every
    stride-th frame's dot (drawn dots MIN_DOT_GAP apart, slow stretches too), and every frame's
    dot near the current time, larger and brighter."""
    cam = cam_of(scene)
    opt = ViewOptions(**{**NOTHING, "show_spacing": True})
    t = 3.0
    img = grab(rend, target, t, cam, opt)
    stride = rend.dot_stride_shown
    track = scene.objects[0]
    frames = track.spacing(scene.fps)
    dots = project(cam, frames)
    gaps = np.linalg.norm(np.diff(dots, axis=0), axis=1)
    typical = np.percentile(gaps[gaps > 0], 10)  # slow stretches' spacing on screen
    # (the renderer measures it at the scene centre's depth: within a factor 1.5 here)
    assert stride * typical >= rmod.MIN_DOT_GAP / 1.5
    if stride > 1:  # the stride is the smallest that keeps them apart
        smaller = max(s for s in rmod.DOT_STRIDES if s < stride)
        assert smaller * typical < rmod.MIN_DOT_GAP * 1.5
    pose = scene.evaluate(t)
    reach = pose.speed[0] * rmod.NEAR_FRAMES / scene.fps
    ds = np.abs(np.asarray(rend.geometry.dots.s) - pose.s[0])
    n = np.arange(len(frames))
    want = np.rint(np.array(rmod.SPACING_DOT[:3]) * 255)
    inside = (dots[:, 0] > 3) & (dots[:, 0] < W - 3) & (dots[:, 1] > 3) & (dots[:, 1] < H - 3)
    shown = inside & (n % stride == 0) & (ds > 1.2 * reach + 0.05)
    assert shown.sum() >= 5
    for x, y in dots[shown]:
        assert np.abs(img[int(y), int(x)].astype(int) - want).max() < 40
    mask = lit(img, opt.background)
    d, _ = cKDTree(dots).query(pixel_centres(mask))
    assert d.max() <= rmod.NEAR_RADIUS + 1.5
    # the frames within NEAR_FRAMES of now: every one drawn, brighter than the rest
    window = inside & (n % stride != 0) & (ds < 0.8 * reach)
    assert window.sum() >= 3
    for x, y in dots[window]:
        px = img[int(y), int(x)].astype(int)
        assert px.sum() > want.sum() + 30, "a near dot is brighter than the plain ones"


# ----------------------------------------------------------------------------- frames
def test_frames_are_repeatable_bit_for_bit(ctx, rend, target, scene) -> None:
    cam = cam_of(scene)
    opt = ViewOptions(status="status line", help_lines=[("Space", "play")])
    a = grab(rend, target, 2.5, cam, opt)
    grab(rend, target, 0.7, cam, opt)
    b = grab(rend, target, 2.5, cam, opt)
    other = Renderer(ctx, scene, (W, H), samples=4)
    try:
        c = grab(other, target, 2.5, cam, opt)
    finally:
        other.release()
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)


def _count_creations(ctx: moderngl.Context) -> tuple[dict[str, int], list[str]]:
    counts: dict[str, int] = {}
    names = [
        "buffer",
        "texture",
        "depth_texture",
        "texture_array",
        "texture3d",
        "texture_cube",
        "renderbuffer",
        "depth_renderbuffer",
        "framebuffer",
        "vertex_array",
        "simple_vertex_array",
        "program",
        "sampler",
        "query",
        "scope",
    ]
    for name in names:
        orig = getattr(ctx, name)

        def wrapper(*a: Any, _orig: Any = orig, _name: str = name, **k: Any) -> Any:
            counts[_name] = counts.get(_name, 0) + 1
            return _orig(*a, **k)

        setattr(ctx, name, wrapper)
    return counts, names


def _gl_objects() -> int:
    kinds = (
        moderngl.Buffer,
        moderngl.VertexArray,
        moderngl.Texture,
        moderngl.Framebuffer,
        moderngl.Renderbuffer,
        moderngl.Program,
    )
    return sum(isinstance(o, kinds) for o in gc.get_objects())


def test_no_gpu_object_is_created_per_frame(ctx, scene) -> None:
    fbo = framebuffer(ctx, (160, 120))
    r = Renderer(ctx, scene, (160, 120), samples=4)
    cam = cam_of(scene)
    opt = ViewOptions(help_lines=[("H", "help")], fps=60.0, show_help=True, status="frame 0")
    for warm in (0.0, 1.2345678, 9.87):  # the first frames build tick marks and glyphs
        r.render(fbo, warm, cam, opt)
    counts, names = _count_creations(ctx)
    try:
        before = _gl_objects()
        writes = r.text.atlas_writes
        for i in range(200):
            opt.tick_mode = "parameter" if i % 50 == 25 else opt.tick_mode
            opt.show_help = i % 40 == 0
            opt.status = f"frame {i // 20}"
            cam.orbit(1.0, 0.0)
            r.render(fbo, i * 0.03, cam, opt)
        assert counts == {}, f"GPU objects created while rendering: {counts}"
        assert _gl_objects() == before
        # the HUD text changes every frame here, but every glyph is in the atlas already
        assert r.text.atlas_writes == writes
    finally:
        for name in names:
            delattr(ctx, name)
        r.release()
        fbo.release()


def test_hud_text_is_not_rasterised_again_per_frame(rend, target, scene, monkeypatch) -> None:
    """Before: the HUD was drawn with Pillow and pasted every frame (~3 ms). Now glyphs
    are drawn once into the atlas; new frames only move quads."""
    from viewer import hud

    cam = cam_of(scene)
    for mode in ("full", "compact"):
        grab(rend, target, 1.0, cam, ViewOptions(hud_mode=mode))
    n = rend.text.atlas_writes

    def no_pillow(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("text rasterised during a frame")

    monkeypatch.setattr(hud.GlyphCache, "_render", no_pillow)
    for t in np.linspace(0.0, 5.9, 30):
        grab(rend, target, float(t), cam, ViewOptions())
    assert rend.text.atlas_writes == n


def test_hud_help_status_and_error_show_up(rend, target, scene) -> None:
    cam = cam_of(scene)
    base = grab(rend, target, 1.0, cam, ViewOptions(show_graph=False))
    err = grab(rend, target, 1.0, cam, ViewOptions(show_graph=False, error="scene.toml: bad key"))
    red = (err[:, :, 0] > 200) & (err[:, :, 1] < 140) & (err[:, :, 2] < 140)
    red0 = (base[:, :, 0] > 200) & (base[:, :, 1] < 140) & (base[:, :, 2] < 140)
    assert red[:, : W // 2].sum() > red0[:, : W // 2].sum() + 20
    helped = grab(
        rend,
        target,
        1.0,
        cam,
        ViewOptions(show_graph=False, show_help=True, help_lines=[("Space", "play / pause")]),
    )
    assert np.abs(helped.astype(int) - base.astype(int)).max(axis=2)[H // 3 :, W // 3 :].any()
    hidden = grab(rend, target, 1.0, cam, ViewOptions(show_graph=False, show_hud=False))
    assert (hidden != base)[:40, :80].any()


def test_inset_graph_cursor_follows_time(rend, target, scene) -> None:
    cam = cam_of(scene)
    opt = ViewOptions(**{**NOTHING, "show_graph": True})
    imgs = [grab(rend, target, t, cam, opt) for t in (0.5, 5.5)]
    want = np.rint(np.array(rmod.CURSOR[:3]) * 255)
    xs = []
    for img in imgs:
        m = np.abs(img.astype(int) - want).max(axis=2) < 30
        assert m.sum() > 10
        xs.append(np.nonzero(m)[1].mean())
    w = rmod.hud.graph_rect((W, H))[2]
    assert xs[1] - xs[0] == pytest.approx(w * 5.0 / 6.0, abs=4)


@pytest.mark.parametrize("loop", ["loop", "ping-pong"])
def test_graph_cursor_dot_stays_on_the_graph_when_the_track_loops(ctx, loop) -> None:
    scene = make_scene(extra=f'loop = "{loop}"')
    track = scene.objects[0]
    r = Renderer(ctx, scene, (W, H))
    try:
        info = r._info[0]
        gt, gs = track.distance_graph(2001)
        for t in (1.3, 7.9, 10.4, 15.0):  # past the first pass (6 s)
            x = info.graph_x(t)
            s = float(scene.evaluate(t).s[0])
            # the dot (x, s/L) lies on the drawn s(t) curve
            assert s == pytest.approx(np.interp(gt[0] + x * (gt[-1] - gt[0]), gt, gs), abs=0.02)
    finally:
        r.release()


def test_samples_are_clamped_and_resize_rebuilds(ctx, scene) -> None:
    r = Renderer(ctx, scene, (64, 48), samples=64)
    assert r.samples == ctx.max_samples
    r.release()
    r = Renderer(ctx, scene, (64, 48), samples=1)
    assert r.samples == 0
    r.resize((100, 60))
    fbo = framebuffer(ctx, (100, 60))
    img = grab(r, fbo, 1.0, cam_of(scene), ViewOptions())
    assert img.shape == (60, 100, 3)
    with pytest.raises(ValueError, match="at least 1x1"):
        r.resize((0, 10))
    small = framebuffer(ctx, (50, 60))
    assert grab(r, small, 0.0, cam_of(scene), ViewOptions()).shape == (60, 50, 3)
    assert r.size == (50, 60)  # follows the target
    fbo.use()  # never release the bound framebuffer (moderngl re-binds it later)
    small.release()
    r.release()
    r.release()  # twice is harmless
    with pytest.raises(RuntimeError, match="after release"):
        r.render(fbo, 0.0, cam_of(scene), ViewOptions())


def test_frame_dots_stop_at_the_budget_and_the_hud_says_so(ctx, target, monkeypatch) -> None:
    from anim.scene import loads_scene

    one = scene_toml("catmull-rom")
    obj = one[one.index("[[objects]]") :]
    scene = loads_scene(one + obj.replace('name = "dart"', 'name = "second"'))
    assert len(scene.objects) == 2
    frames = len(scene.objects[0].spacing(scene.fps))
    monkeypatch.setattr(rmod, "SPACING_BUDGET", frames)  # room for the first object only
    r = Renderer(ctx, scene, (W, H))
    try:
        assert r.spacing_objects == 1
        assert r._spacing is not None and r._spacing.count == frames
        full = ViewOptions(hud_mode="full")
        text = [line.text for line in r.hud_lines(0.0, scene.evaluate(0.0), full)]
        assert "frame dots: first 1 of 2 objects" in text
        monkeypatch.setattr(rmod, "SPACING_BUDGET", 10 * frames)
        r.set_scene(scene)
        assert r.spacing_objects == 2 and r._spacing.count == 2 * frames
        grab(r, target, 1.0, cam_of(scene), ViewOptions())
    finally:
        r.release()


def test_a_line_passing_behind_the_eye_is_drawn_only_where_it_is_in_front(ctx, target) -> None:
    from viewer import geometry as geo
    from viewer.camera import gl_bytes
    from viewer.shaderlib import get_program

    cam = OrbitCamera.look_at((0.0, 0.0, 0.0 + 1e-9), (0.0, 0.0, -1.0))
    cam.near, cam.far = 0.05, 100.0
    a, b = np.array([1.0, -0.5, 6.0]), np.array([1.0, -0.5, -30.0])  # a is behind the eye
    prog = get_program(ctx, "line.vert", "line.frag")
    batch = rmod.Lines.build(ctx, prog, geo.segment_vertices([a], [b], 3.0, (1, 1, 1)))
    assert batch is not None
    try:
        target.use()
        target.clear(0.0, 0.0, 0.0, 1.0)
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.enable(moderngl.BLEND)
        prog["u_mvp"].write(gl_bytes(cam.view_projection(W / H)))
        prog["u_viewport"].value = (float(W), float(H))
        prog["u_depth_bias"].value = 0.0
        batch.draw()
        img = np.frombuffer(target.read(components=3), np.uint8).reshape(H, W, 3)[::-1]
    finally:
        batch.release()
    mask = img.max(axis=2) > 40
    s = np.linspace(0, 1, 20001)[:, None]
    pts = a + s * (b - a)
    visible = pts[pts[:, 2] < -cam.near]  # in front of the near plane
    px = project(cam, visible)
    d, _ = cKDTree(px).query(pixel_centres(mask))
    assert mask.sum() > 100
    assert d.max() <= 3.0, "pixels away from the visible part of the line"


def test_frames_without_msaa_match_4x_msaa_closely(ctx, target, scene) -> None:
    """Lines, markers, text and the dart's silhouette carry their own anti-aliasing, so
    the cheap samples=0 path (the window's default on software GL) looks the same."""
    imgs = []
    for samples in (0, 4):
        r = Renderer(ctx, scene, (W, H), samples=samples)
        try:
            imgs.append(grab(r, target, 2.0, cam_of(scene), ViewOptions()).astype(int))
        finally:
            r.release()
    d = np.abs(imgs[0] - imgs[1]).max(axis=2)
    assert d.mean() < 0.5
    assert np.percentile(d, 99.5) < 30
    assert (d > 0).mean() < 0.05
