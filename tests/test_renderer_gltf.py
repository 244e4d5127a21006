"""glTF scenes in the renderer: node meshes drawn rigidly at their world poses (flat-shaded,
base colour factor, instead of the dart), the import's limits and notes in the HUD, and
parented objects' paths and keys drawn in world space.

Oracles: the scene's own world matrices (anim.hierarchy), the camera's projection, pixels
of real offscreen frames, the sRGB transfer function (IEC 61966-2-1).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, read_rgb
from glsupport import project as project_to

from anim.hierarchy import local_matrices
from anim.scene import load_scene, loads_scene
from viewer import node_meshes as nm
from viewer import overlays
from viewer import scene_geometry as sg
from viewer.camera import OrbitCamera
from viewer.options import ViewOptions
from viewer.renderer import Renderer

pytestmark = pytest.mark.usefixtures("no_gl_error")

SIZE = (640, 360)
DATA = Path(__file__).parent / "data" / "gltf"
BOX = DATA / "BoxAnimated" / "glTF-Binary" / "BoxAnimated.glb"
CUBE = DATA / "AnimatedCube" / "glTF" / "AnimatedCube.gltf"
MORPH = DATA / "SimpleMorph" / "glTF" / "SimpleMorph.gltf"
PARENTED = """
fps = 30
duration = 4.0
[[objects]]
name = "arm"
[objects.translation]
times = [0.0, 4.0]
values = [[0, 0, 0], [2, 0, 0]]
interpolation = "linear"
[objects.rotation]
times = [0.0, 2.0, 4.0]
values = [[0, 0, 0, 1], [0, 1, 0, 0], [0, 0, 0, -1]]
interpolation = "slerp"
[[objects]]
name = "hand"
parent = "arm"
[objects.translation]
times = [0.0, 2.0, 4.0]
values = [[1.5, 0, 0], [1.5, 1, 0], [1.5, 0, 0]]
interpolation = "linear"
"""


def grab(r: Renderer, fbo: moderngl.Framebuffer, t: float, cam: OrbitCamera,
         **show: bool) -> np.ndarray:
    r.render(fbo, t, cam, ViewOptions(**{**NOTHING, **show}))
    return read_rgb(fbo).astype(int)


# --------------------------------------------------------------------------- pure parts


def test_mesh_rows_carry_face_normals_and_srgb_base_colours() -> None:
    tri = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 2], [0, 3, 0]]], float)
    colors = np.array([[0.0, 0.5, 1.0, 1.0], [0.002, 0.2, 0.8, 1.0]])
    rows = nm.mesh_rows(tri, colors)
    assert rows.shape == (6, 9) and rows.dtype == np.float32
    np.testing.assert_allclose(rows[:, :3], tri.reshape(-1, 3))
    np.testing.assert_allclose(rows[:3, 3:6], [[0, 0, 1]] * 3)
    np.testing.assert_allclose(rows[3:, 3:6], [[-1, 0, 0]] * 3)
    srgb = [0.0, 1.055 * 0.5 ** (1 / 2.4) - 0.055, 1.0]
    np.testing.assert_allclose(rows[0, 6:], srgb, rtol=1e-6)
    assert rows[3, 6] == pytest.approx(12.92 * 0.002)  # the linear toe


def test_mesh_corners_bound_the_soup() -> None:
    rng = np.random.default_rng(5)
    tri = rng.normal(size=(20, 3, 3))
    c = nm.mesh_corners(tri)
    assert c.shape == (8, 3)
    np.testing.assert_allclose(c.min(axis=0), tri.reshape(-1, 3).min(axis=0))
    np.testing.assert_allclose(c.max(axis=0), tri.reshape(-1, 3).max(axis=0))
    assert len({tuple(p) for p in c}) == 8


def test_world_matrices_are_the_hierarchy_s_and_compose_roots_t_r_s() -> None:
    box = load_scene(BOX)  # has parents: the hierarchy's own matrices
    poses = box.evaluate(1.9)
    np.testing.assert_allclose(nm.world_matrices(poses), poses.matrices)
    cube = load_scene(CUBE)  # one root
    p = cube.evaluate(0.4)
    want = local_matrices(p.positions, p.quaternions, p.scale)
    np.testing.assert_allclose(nm.world_matrices(p), want)
    pos_h = np.append(p.positions[0], 1.0)
    assert np.allclose(nm.world_matrices(p)[0] @ np.array([0, 0, 0, 1.0]), pos_h)


# --------------------------------------------------------------------------- pixels


@pytest.fixture(scope="module")
def cube() -> Any:
    return load_scene(CUBE)


def test_a_node_mesh_is_drawn_at_its_pose_in_its_base_colour(ctx: moderngl.Context,
                                                            target: moderngl.Framebuffer,
                                                            cube: Any) -> None:
    cam = OrbitCamera.from_scene(cube.camera)
    r = Renderer(ctx, cube, SIZE, samples=0)
    try:
        img = grab(r, target, 0.23, cam, show_object=True)
        bare = grab(r, target, 0.23, cam)
    finally:
        r.release()
    drawn = np.abs(img - bare).max(axis=2) > 24
    mats = nm.world_matrices(cube.evaluate(0.23))
    box = nm.mesh_corners(cube.meshes["AnimatedCube"].triangles)[None]
    xy = project_to(cam, nm.posed_corners(mats[:1], box)[0], SIZE)
    x0, y0 = np.floor(xy.min(axis=0)).astype(int)
    x1, y1 = np.ceil(xy.max(axis=0)).astype(int)
    ys, xs = np.nonzero(drawn)
    assert len(xs) > 0.05 * SIZE[0] * SIZE[1]  # a cube, not a dart
    assert xs.min() >= x0 - 1 and xs.max() <= x1 + 1 and ys.min() >= y0 - 1 and ys.max() <= y1 + 1
    # flat-shaded white (base colour factor 1): grey levels, faces differently lit
    px = img[drawn]
    assert np.abs(px - px.mean(axis=1, keepdims=True)).max() <= 2
    assert len(np.unique(px[:, 0] // 8)) >= 2


def test_the_mesh_turns_with_its_node_and_no_dart_is_drawn(ctx: moderngl.Context,
                                                           target: moderngl.Framebuffer,
                                                           cube: Any) -> None:
    cam = OrbitCamera.from_scene(cube.camera)
    r = Renderer(ctx, cube, SIZE, samples=0)
    plain = Renderer(ctx, cube.replace(meshes={}), SIZE, samples=0)
    try:
        a = grab(r, target, 0.0, cam, show_object=True)
        b = grab(r, target, 0.23, cam, show_object=True)
        dart = grab(plain, target, 0.23, cam, show_object=True)
    finally:
        r.release()
        plain.release()
    assert (np.abs(a - b).max(axis=2) > 24).sum() > 1000  # a quarter turn shows
    # the dart is smaller than the cube and drawn in the object's colour: the two differ
    assert (np.abs(dart - b).max(axis=2) > 24).sum() > 0.05 * SIZE[0] * SIZE[1]


def test_box_animated_draws_the_child_mesh_under_its_moving_parent(
        ctx: moderngl.Context, target: moderngl.Framebuffer) -> None:
    box = load_scene(BOX)
    cam = OrbitCamera.from_scene(box.camera)
    r = Renderer(ctx, box, SIZE, samples=0)
    try:
        frames = {t: grab(r, target, t, cam, show_object=True) for t in (0.0, 1.0)}
    finally:
        r.release()
    for t, img in frames.items():
        name = next(iter(box.meshes))
        o = box.names.index(name)
        centre = box.evaluate(t).positions[o]
        x, y = np.rint(project_to(cam, centre[None], SIZE)[0]).astype(int)
        ys, xs = np.nonzero(img.max(axis=2) > 60)
        assert abs(np.median(xs) - x) < 40 and abs(np.median(ys) - y) < 60, t
    moved = np.abs(frames[0.0] - frames[1.0]).max(axis=2) > 24
    assert moved.sum() > 500  # the parent's translation carries the mesh


def test_hud_names_the_import_limits_and_its_notes() -> None:
    morph = load_scene(MORPH)
    lines = [x.text for x in overlays.import_lines(morph)]
    assert lines[0] == overlays.GLTF_LIMITS and "no skinning or morphing" in lines[0]
    assert any("morph weights not supported" in x for x in lines)
    assert overlays.import_lines(load_scene(CUBE)) == [overlays.import_lines(morph)[0]]
    assert overlays.import_lines(loads_scene(PARENTED)) == []


def test_the_hud_shows_them_in_a_real_frame(ctx: moderngl.Context,
                                           target: moderngl.Framebuffer) -> None:
    morph = load_scene(MORPH)
    plain = morph.replace(path=None, notes=())  # the same scene, not from a glTF file
    cam = OrbitCamera.from_scene(morph.camera)
    frames, texts = [], []
    for scene in (morph, plain):
        r = Renderer(ctx, scene, SIZE, samples=0)
        try:
            frames.append(grab(r, target, 0.2, cam, show_hud=True))
            opts = ViewOptions(**{**NOTHING, "show_hud": True})
            texts.append([x.text for x in r.hud_lines(0.2, scene.evaluate(0.2), opts)])
        finally:
            r.release()
    assert overlays.GLTF_LIMITS in texts[0] and overlays.GLTF_LIMITS not in texts[1]
    assert any("morph weights" in x for x in texts[0])
    top_left = np.abs(frames[0] - frames[1])[: SIZE[1] // 2, : SIZE[0] // 2].max(axis=2) > 40
    assert top_left.sum() > 200  # two more lines of text drawn


# --------------------------------------------------------------------------- world paths


def segment_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance of each point to the nearest segment of a polyline."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    w = np.einsum("sk,sk->s", ab, ab)
    u = np.einsum("psk,sk->ps", points[:, None] - a[None], ab) / np.where(w > 0, w, 1.0)
    near = a[None] + np.clip(u, 0.0, 1.0)[..., None] * ab[None]
    return np.asarray(np.linalg.norm(points[:, None] - near, axis=2).min(axis=1))


def test_parented_paths_and_keys_are_drawn_in_world_space() -> None:
    scene = loads_scene(PARENTED)
    diag = float(np.linalg.norm(np.subtract(*sg.key_bounds(scene)))) or 1.0
    path = sg.world_path(scene, 1, diag)
    t = np.linspace(0.0, 4.0, 41)
    world = scene.evaluate_many(t).positions[:, 1]
    assert segment_distance(world, path).max() < 1e-3 * diag  # on the drawn path
    local = np.asarray(scene.objects[1].polyline(), dtype=np.float64)
    assert np.linalg.norm(world[:, None] - local[None], axis=2).min(axis=1).max() > 0.5
    keys = sg.key_points(scene, 1)
    np.testing.assert_allclose(keys, scene.evaluate_many(np.array([0.0, 2.0, 4.0]))
                               .positions[:, 1], atol=1e-12)
    g = sg.build_geometry(scene)
    centres = g.keys[:, :3].astype(np.float64)
    for k in keys:  # the child's key markers sit at its world keys
        assert np.linalg.norm(centres - k, axis=1).min() < 1e-5
    assert len(sg.tick_rows(scene, g.infos, 0.2, 1.0)["arclength"]) > 0  # the root's ticks


def test_parented_frame_dots_follow_the_world_path() -> None:
    scene = loads_scene(PARENTED)
    dots = sg.frame_dots(scene, sg.SPACING_BUDGET)
    mine = dots.centers[dots.obj == 1]
    t = np.asarray(scene.objects[1].frame_times(scene.fps))
    np.testing.assert_allclose(mine, scene.evaluate_many(t).positions[:, 1], atol=1e-9)
