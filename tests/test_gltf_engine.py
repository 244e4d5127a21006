"""Imported glTF clips evaluated by the engine equal the glTF spec, to 1e-6.

These load scene data through the ordinary path (`anim.scene_schema.parse_scene` +
`anim.scene.build_scene`, i.e. `anim.gltf.load_gltf`): the engine's per-channel objects
(translation/rotation/scale channels, `parent`, `ScenePoses.scale`). The oracle is
tests/gltf_oracle.py, written from glTF 2.0 Appendix C, not from any viewer's code.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from gltf_oracle import quat_of, sample_channel, world_matrix

from anim.gltf import import_gltf, load_gltf
from anim.gltf_export import export_scene
from anim.scene import load_scene, scene_path

DATA = Path(__file__).parent / "data" / "gltf"
INTERP = DATA / "InterpolationTest" / "glTF-Binary" / "InterpolationTest.glb"
CLIPS = ("Step Scale", "Linear Scale", "CubicSpline Scale", "Step Rotation",
         "CubicSpline Rotation", "Linear Rotation", "Step Translation",
         "CubicSpline Translation", "Linear Translation")
SPEC_TOL = 1e-6


def probe_times(data: dict) -> np.ndarray:
    """Every key time, every midpoint between keys, and times outside the range."""
    ts = []
    for o in data["objects"]:
        for path in ("translation", "rotation", "scale"):
            if path in o:
                t = np.asarray(o[path]["times"], dtype=np.float64)
                ts += [t, (t[:-1] + t[1:]) / 2, t[:-1] + 0.3 * np.diff(t)]
    t = np.concatenate(ts)
    return np.unique(np.concatenate([t, [t.min() - 1.0, t.min() - 0.01, t.max() + 0.01,
                                         t.max() + 5.0]]))


def check_against_spec(path: Path, animation: str | int | None = None) -> None:
    data = import_gltf(path, animation).data
    scene = load_gltf(path, animation)
    times = probe_times(data)
    poses = scene.evaluate_many(times)
    for oi, name in enumerate(scene.names):
        for ti, t in enumerate(times):
            m = world_matrix(data["objects"], name, float(t))
            np.testing.assert_allclose(poses.positions[ti, oi], m[:3, 3], atol=SPEC_TOL,
                                       err_msg=f"{path.name} {name} position at t={t}")
            q, want = poses.quaternions[ti, oi], quat_of(m)
            assert min(np.abs(q - want).max(), np.abs(q + want).max()) < SPEC_TOL, (name, t)
            obj = next(o for o in data["objects"] if o["name"] == name)
            if obj.get("parent") is None:
                s = sample_channel(obj["scale"], "scale", float(t)) if "scale" in obj \
                    else np.ones(3)
                np.testing.assert_allclose(poses.scale[ti, oi], s, atol=SPEC_TOL)


@pytest.mark.parametrize("clip", CLIPS)
def test_interpolation_test_matches_the_spec(clip: str) -> None:
    check_against_spec(INTERP, clip)


def test_box_animated_parents_and_separate_channel_times() -> None:
    check_against_spec(DATA / "BoxAnimated" / "glTF-Binary" / "BoxAnimated.glb")


def test_animated_triangle_turns_the_short_way_between_keys() -> None:
    path = DATA / "AnimatedTriangle" / "glTF" / "AnimatedTriangle.gltf"
    check_against_spec(path)
    q = load_gltf(path).evaluate(0.125).quaternions[0]  # halfway from 0° to 90° about z
    np.testing.assert_allclose(np.abs(q), [0, 0, np.sin(np.pi / 8), np.cos(np.pi / 8)],
                               atol=SPEC_TOL)


def test_animated_cube_matches_the_spec() -> None:
    check_against_spec(DATA / "AnimatedCube" / "glTF" / "AnimatedCube.gltf")


def test_simple_morph_loads_at_rest() -> None:
    scene = load_gltf(DATA / "SimpleMorph" / "glTF" / "SimpleMorph.gltf")
    assert scene.names == ("node0",)
    np.testing.assert_allclose(scene.evaluate(1.0).positions[0], [0, 0, 0])


@pytest.mark.parametrize("name", ["lecture.toml", "catmull_rom_cusp.toml"])
def test_export_then_load_equals_the_scene_at_frame_times(tmp_path: Path, name: str) -> None:
    scene = load_scene(scene_path(name))
    out = export_scene(scene, tmp_path / "x.glb").path
    back = load_gltf(out)
    times = scene.frame_times()
    a, b = scene.evaluate_many(times), back.evaluate_many(times)
    order = [back.names.index(n) for n in scene.names]
    np.testing.assert_allclose(b.positions[:, order], a.positions, atol=2e-5)
    dots = np.abs(np.einsum("toc,toc->to", b.quaternions[:, order], a.quaternions))
    np.testing.assert_allclose(dots, 1.0, atol=1e-6)


def test_the_oracle_reproduces_the_stored_keys() -> None:
    """Sanity of the oracle itself: at key times, the key."""
    doc = json.loads((DATA / "InterpolationTest" / "glTF" / "InterpolationTest.gltf")
                     .read_text())
    for clip in CLIPS:
        for o in import_gltf(INTERP, clip).data["objects"]:
            for path in ("translation", "rotation", "scale"):
                if path in o:
                    ch = o[path]
                    for t, v in zip(ch["times"], ch["values"], strict=True):
                        got = sample_channel(ch, path, float(t))
                        if path == "rotation" and ch["interpolation"] == "cubicspline":
                            v = v / np.linalg.norm(v)
                        np.testing.assert_allclose(got, v, atol=1e-12)
    assert len(doc["animations"]) == len(CLIPS)


@pytest.mark.parametrize("clip", CLIPS)
def test_imported_clips_export_and_come_back_within_the_bound(tmp_path: Path, clip: str) -> None:
    """glTF → scene → glTF: STEP jumps, slerp and cubic channels all survive the bake."""
    scene = load_gltf(INTERP, clip)
    out = export_scene(scene, tmp_path / "again.glb").path
    back = import_gltf(out).data["objects"]
    times = np.concatenate([scene.frame_times(), scene.frame_times() + 0.37 / scene.fps])
    poses = scene.evaluate_many(times)
    for oi, name in enumerate(scene.names):
        obj = next(o for o in back if o["name"] == name)
        for ti, t in enumerate(times):
            m = world_matrix([obj], name, float(t))
            np.testing.assert_allclose(m[:3, 3], poses.positions[ti, oi], atol=1e-3)
            q = quat_of(m)
            want = poses.quaternions[ti, oi]
            assert min(np.abs(q - want).max(), np.abs(q + want).max()) < 1e-3, (name, t)


def test_exporting_an_imported_scene_with_its_data_is_exact(tmp_path: Path) -> None:
    imp = import_gltf(INTERP, "Step Translation")
    scene = load_gltf(INTERP, "Step Translation")
    result = export_scene(scene, tmp_path / "x.glb", data=imp.data)
    assert result.channels and all(c.exact for c in result.channels)
    assert [c.interpolation for c in result.channels] == ["STEP"]


def test_exporting_a_hierarchy_bakes_world_poses_within_the_bound(tmp_path: Path) -> None:
    box = DATA / "BoxAnimated" / "glTF-Binary" / "BoxAnimated.glb"
    imp = import_gltf(box)
    scene = load_gltf(box)
    out = export_scene(scene, tmp_path / "box.glb", data=imp.data).path
    back = import_gltf(out).data["objects"]
    times = np.linspace(-0.5, scene.duration + 0.5, 301)
    poses = scene.evaluate_many(times)
    for oi, name in enumerate(scene.names):
        for ti, t in enumerate(times):
            m = world_matrix(back, name, float(t))
            np.testing.assert_allclose(m[:3, 3], poses.positions[ti, oi], atol=1e-3)


@pytest.mark.parametrize("clip", CLIPS)
def test_a_built_per_channel_scene_exports_its_own_channels(tmp_path: Path, clip: str) -> None:
    data = import_gltf(INTERP, clip).data
    result = export_scene(load_gltf(INTERP, clip), tmp_path / "x.gltf")
    assert result.channels and all(c.exact for c in result.channels)
    obj = data["objects"][0]  # the clip's one animated node (the static ones follow)
    path = next(p for p in ("translation", "rotation", "scale")
                if p in obj and len(obj[p]["times"]) > 1)
    (ch,) = result.channels
    assert ch.path == path
    np.testing.assert_array_equal(ch.times, obj[path]["times"])
    # the engine keeps rotation keys normalised in float64: equal to the stored float32 keys
    np.testing.assert_allclose(ch.values, obj[path]["values"], rtol=0, atol=SPEC_TOL)
