"""Constant channels and static glTF nodes: the keys shown are the channel's real keys (a
one-key channel shows one, none without a translation channel), static mesh nodes are
imported and drawn at rest without path, keys, labels, dots or s(t) curve, `info`/`sample`
call them static, and a parented object's dots carry its own (local) s like its inset.

Oracles: the scene data's own keys, the scene's world poses (Scene.evaluate_many), the
BoxAnimated asset (node 3, the outer box, is a static root with a mesh; glTF's
materials give its base colour), pixels of real offscreen frames.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import moderngl
import numpy as np
import pytest
from glsupport import NOTHING, read_rgb

from anim.commands import scene_info
from anim.scene import load_scene, loads_scene
from viewer import scene_geometry as sg
from viewer.camera import OrbitCamera
from viewer.options import ViewOptions
from viewer.overlay_pass import title_choices
from viewer.renderer import Renderer

BOX = Path(__file__).parent / "data" / "gltf" / "BoxAnimated" / "glTF" / "BoxAnimated.gltf"
SIZE = (640, 360)
RIDER = """
fps = 10
duration = 2.0
[[objects]]
name = "rider"
parent = "lift"
[objects.translation]
times = [0.5]
values = [[1, 0, 0]]
[[objects]]
name = "lift"
[objects.translation]
times = [0.0, 2.0]
values = [[0, 0, 0], [0, 4, 0]]
[[objects]]
name = "spinner"
[objects.rotation]
times = [0.0, 2.0]
values = [[0, 0, 0, 1], [0, 0, 1, 0]]
"""


def test_a_track_exposes_its_channel_s_real_keys() -> None:
    scene = loads_scene(RIDER)
    rider, lift, spinner = scene.objects
    np.testing.assert_array_equal(rider.path_key_times, [0.5])
    np.testing.assert_array_equal(rider.path_key_points, [[1, 0, 0]])
    np.testing.assert_array_equal(lift.path_key_times, [0.0, 2.0])
    assert spinner.path_key_times.shape == (0,) and spinner.path_key_points.shape == (0, 3)
    assert rider.is_constant and not lift.is_constant and not spinner.is_constant


def test_scene_geometry_shows_only_real_keys() -> None:
    scene = loads_scene(RIDER)
    g = sg.build_geometry(scene)
    # the rider's one key where it is at 0.5 s (the lift is then at y = 1), the lift's two
    world = scene.evaluate_many(np.array([0.5]), wrap=False).positions[0, 0]
    np.testing.assert_allclose(world, [1, 1, 0], atol=1e-12)
    assert g.labels.texts == ["P1  0.5 s"]
    np.testing.assert_allclose(g.labels.anchors, [world], atol=1e-12)
    centres = np.asarray(g.keys[:, :3], dtype=np.float64)
    want = np.array([world, [0, 0, 0], [0, 4, 0]])
    assert len(centres) == 3  # nothing for the spinner, which turns in place
    assert np.linalg.norm(centres[:, None] - want[None], axis=2).min(axis=0).max() < 1e-5
    assert [sg.is_still(scene, i) for i in range(3)] == [False, False, True]


def test_box_animated_imports_the_static_outer_box() -> None:
    box = load_scene(BOX)
    doc = json.loads(BOX.read_text())
    assert doc["nodes"][3]["mesh"] == 1 and "node3" in box.names and "node3" in box.meshes
    i = box.names.index("node3")
    poses = box.evaluate_many(np.array([0.0, 1.0, 3.0]))
    np.testing.assert_allclose(poses.positions[:, i], 0.0, atol=1e-12)  # at rest
    g = sg.build_geometry(box)
    assert sg.is_still(box, i) and not g.infos[i].graphed and i not in set(g.dots.obj)
    # keys: node0's four, the links' one each (at node0's start), none for the outer box
    assert len(g.keys) == 4 + 1 + 1
    assert g.labels.texts == ["P1  0 s, P4  3.708 s", "P2  1.25 s, P3  2.5 s"]


def test_info_lists_real_keys_and_static_objects() -> None:
    info = {o["name"]: o for o in scene_info(load_scene(BOX))["objects"]}
    assert info["node3"]["static"] and info["node3"]["keys"] == 1
    assert not info["node1"]["static"]  # constant, but carried by the moving node0
    assert info["node2"]["times"] == [0.0] and info["node0"]["keys"] == 4


def test_sample_names_the_static_objects(caplog: pytest.LogCaptureFixture) -> None:
    from anim.commands import cmd_sample
    from inbetween.cli import build_parser

    args = build_parser().parse_args(["sample", str(BOX), "--at", "1"])
    with caplog.at_level(logging.INFO, logger="anim"):
        cmd_sample(args)
    assert any("static" in r.message and r.message.endswith(": node3") for r in caplog.records)


def test_parented_dots_carry_the_object_s_own_s() -> None:
    """The renderer picks the dots near now by comparing poses.s (local for a child) with
    the dots' s: a child's dots carry its local s at each frame, as its (local) inset."""
    scene = loads_scene(RIDER.replace("times = [0.5]\nvalues = [[1, 0, 0]]",
                                      "times = [0.0, 2.0]\nvalues = [[1, 0, 0], [3, 0, 0]]"))
    dots = sg.frame_dots(scene, sg.SPACING_BUDGET)
    t = np.asarray(scene.objects[0].frame_times(scene.fps))
    poses = scene.evaluate_many(t, wrap=False)
    np.testing.assert_allclose(dots.s[dots.obj == 0], poses.s[:, 0], atol=1e-12)
    np.testing.assert_allclose(dots.centers[dots.obj == 0], poses.positions[:, 0], atol=1e-9)
    g = sg.build_geometry(scene)
    assert g.infos[0].local and g.graph_count == 2
    assert title_choices(g)[0].endswith("children: local s")


def test_a_box_animated_frame_shows_both_boxes(ctx: moderngl.Context,
                                               target: moderngl.Framebuffer) -> None:
    box = load_scene(BOX)
    cam = OrbitCamera.from_scene(box.camera)
    without = box.replace(meshes={k: v for k, v in box.meshes.items() if k != "node3"})
    frames = []
    for scene in (box, without):
        r = Renderer(ctx, scene, SIZE, samples=0)
        try:
            r.render(target, 1.0, cam, ViewOptions(**{**NOTHING, "show_object": True}))
            frames.append(read_rgb(target).astype(int))
        finally:
            r.release()
    # inner: base colour (0.8, 0.42, 0.80), pink; outer: (0.30, 0.53, 0.80), blue
    for img, outer in zip(frames, (True, False), strict=True):
        r_, g_, b_ = img[..., 0], img[..., 1], img[..., 2]
        pink = (r_ > g_ + 30) & (b_ > g_ + 30)
        blue = (b_ > r_ + 30) & (g_ > r_ + 10)
        assert pink.sum() > 2000
        assert (blue.sum() > 2000) == outer, blue.sum()
