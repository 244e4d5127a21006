"""glTF import on the real sample assets: scene data, hierarchy, meshes, info, clip choice.

Values are checked against an independent decode of the files (json + struct, no numpy
strides) and against the numbers the assets' READMEs state.
"""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from anim.errors import SceneError
from anim.gltf import gltf_info, import_gltf, info_lines, is_gltf_path

DATA = Path(__file__).parent / "data" / "gltf"
BOX = DATA / "BoxAnimated"
INTERP = DATA / "InterpolationTest" / "glTF" / "InterpolationTest.gltf"


def struct_floats(gltf: Path, accessor: int) -> np.ndarray:
    """Decode a float accessor of an external-buffer .gltf with struct (the test's oracle)."""
    doc = json.loads(gltf.read_text())
    acc = doc["accessors"][accessor]
    bv = doc["bufferViews"][acc["bufferView"]]
    raw = (gltf.parent / doc["buffers"][bv["buffer"]]["uri"]).read_bytes()
    n = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc["type"]]
    stride = bv.get("byteStride", 4 * n)
    start = bv.get("byteOffset", 0) + acc.get("byteOffset", 0)
    rows = [struct.unpack_from(f"<{n}f", raw, start + i * stride) for i in range(acc["count"])]
    return np.array(rows)


def objects(data: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {o["name"]: o for o in data["objects"]}


@pytest.mark.parametrize("variant", ["glTF/BoxAnimated.gltf", "glTF-Embedded/BoxAnimated.gltf",
                                     "glTF-Binary/BoxAnimated.glb"])
def test_box_animated_channels_keep_their_own_times(variant: str) -> None:
    imp = import_gltf(BOX / variant)
    objs = objects(imp.data)
    # node 0 translates (4 keys, 0..3.708 s), node 2 rotates (2 keys, 1.25..2.5 s); node 1
    # is their non-animated link and comes along so node 2 keeps its parent chain; node 3
    # (the outer box, a static root with a mesh) comes as a constant object after node 0.
    assert list(objs) == ["node0", "node3", "node1", "node2"]
    assert objs["node1"]["parent"] == "node0" and objs["node2"]["parent"] == "node1"
    assert "parent" not in objs["node3"] and "node3" in imp.meshes
    assert all(len(objs["node3"][c]["times"]) == 1 for c in ("translation", "rotation", "scale")
               if c in objs["node3"])
    tr, rot = objs["node0"]["translation"], objs["node2"]["rotation"]
    assert tr["interpolation"] == "linear" and rot["interpolation"] == "slerp"
    assert len(tr["times"]) == 4 and tr["times"][0] == 0.0
    assert tr["times"][-1] == pytest.approx(3.708, abs=1e-3)
    np.testing.assert_allclose(rot["times"], [1.25, 2.5], atol=1e-6)
    assert imp.data["duration"] == pytest.approx(3.708, abs=1e-3)
    # the inner box's mesh and base colour come with it
    assert "node2" in imp.meshes and imp.meshes["node2"].triangles.shape[1:] == (3, 3)
    np.testing.assert_allclose(objs["node2"]["color"], [0.8, 0.41594, 0.79529], atol=1e-5)


def test_container_variants_give_identical_scene_data() -> None:
    datas = [import_gltf(BOX / v).data for v in ("glTF/BoxAnimated.gltf",
                                                 "glTF-Embedded/BoxAnimated.gltf",
                                                 "glTF-Binary/BoxAnimated.glb")]
    for other in datas[1:]:
        for a, b in zip(datas[0]["objects"], other["objects"], strict=True):
            assert a.keys() == b.keys()
            for k in ("translation", "rotation", "scale"):
                if k in a:
                    np.testing.assert_array_equal(a[k]["times"], b[k]["times"])
                    np.testing.assert_array_equal(a[k]["values"], b[k]["values"])


def test_values_equal_an_independent_decode() -> None:
    doc = json.loads(INTERP.read_text())
    for ai, anim in enumerate(doc["animations"]):
        sampler = anim["samplers"][anim["channels"][0]["sampler"]]
        path = anim["channels"][0]["target"]["path"]
        node = doc["nodes"][anim["channels"][0]["target"]["node"]]["name"]
        ch = objects(import_gltf(INTERP, animation=anim["name"]).data)[node][path]
        times = struct_floats(INTERP, sampler["input"])[:, 0]
        out = struct_floats(INTERP, sampler["output"])
        np.testing.assert_array_equal(ch["times"], times, err_msg=anim["name"])
        if sampler["interpolation"] == "CUBICSPLINE":
            n = out.shape[1]
            triple = out.reshape(-1, 3, n)
            np.testing.assert_array_equal(ch["in_tangents"], triple[:, 0])
            np.testing.assert_array_equal(ch["values"], triple[:, 1])
            np.testing.assert_array_equal(ch["out_tangents"], triple[:, 2])
            assert ch["interpolation"] == "cubicspline"
        else:
            np.testing.assert_array_equal(ch["values"], out)
            want = {"STEP": "step", "LINEAR": "slerp" if path == "rotation" else "linear"}
            assert ch["interpolation"] == want[sampler["interpolation"]], ai


def test_animation_by_name_and_index_and_default() -> None:
    by_name = import_gltf(INTERP, animation="Linear Rotation")
    by_index = import_gltf(INTERP, animation=5)
    by_text_index = import_gltf(INTERP, animation="5")
    assert by_name.animation == by_index.animation == by_text_index.animation == 5
    assert by_name.animation_name == "Linear Rotation"
    assert import_gltf(INTERP).animation_name == "Step Scale"  # the first clip
    with pytest.raises(SceneError, match="no animation named 'Nope'"):
        import_gltf(INTERP, animation="Nope")
    with pytest.raises(SceneError, match="out of range"):
        import_gltf(INTERP, animation=9)


def test_rest_values_fill_channels_the_clip_does_not_animate() -> None:
    # "Linear Rotation" animates only the rotation of its cube; its translation is the
    # node's rest translation, held.
    doc = json.loads(INTERP.read_text())
    anim = next(a for a in doc["animations"] if a["name"] == "Linear Rotation")
    node = doc["nodes"][anim["channels"][0]["target"]["node"]]
    obj = objects(import_gltf(INTERP, animation="Linear Rotation").data)[node["name"]]
    np.testing.assert_array_equal(obj["translation"]["values"], [node["translation"]])
    assert len(obj["translation"]["times"]) == 1
    assert "scale" not in obj or np.allclose(obj["scale"]["values"], [node.get("scale", 1)])


def test_animated_triangle_keeps_every_rotation_key() -> None:
    imp = import_gltf(DATA / "AnimatedTriangle" / "glTF" / "AnimatedTriangle.gltf")
    rot = objects(imp.data)["node0"]["rotation"]  # unnamed node → node<index>
    q = np.asarray(rot["values"])
    assert q.shape == (5, 4) and rot["interpolation"] == "slerp"
    # a full turn about z in quarter steps: angles 0, 90, 180, 270, 360 degrees
    angles = np.degrees(2 * np.arctan2(q[:, 2], q[:, 3])) % 360
    np.testing.assert_allclose(np.sort(angles[:4]), [0, 90, 180, 270], atol=1e-3)
    assert imp.meshes["node0"].triangles.shape == (1, 3, 3)


def test_animated_cube_rotation_and_mesh() -> None:
    imp = import_gltf(DATA / "AnimatedCube" / "glTF" / "AnimatedCube.gltf")
    obj = objects(imp.data)["AnimatedCube"]
    assert len(obj["rotation"]["times"]) == 3 and obj["rotation"]["times"][-1] == 2.0
    tris = imp.meshes["AnimatedCube"].triangles
    assert tris.shape == (12, 3, 3)  # a cube: 6 faces x 2 triangles
    np.testing.assert_allclose(np.abs(tris).max(axis=(0, 1)), [1, 1, 1], atol=1e-6)


def test_simple_morph_weights_are_reported_not_supported() -> None:
    imp = import_gltf(DATA / "SimpleMorph" / "glTF" / "SimpleMorph.gltf")
    assert any("morph weights not supported" in n for n in imp.notes)
    obj = objects(imp.data)["node0"]
    assert "weights" not in obj and len(obj["translation"]["times"]) == 1  # drawn at rest
    assert imp.data["duration"] == 4.0  # the clip still lasts as long as its weights keys
    lines = info_lines(DATA / "SimpleMorph" / "glTF" / "SimpleMorph.gltf")
    assert any("weights" in ln and "not supported" in ln for ln in lines)


def test_info_lists_clips_channels_interpolations_and_key_counts() -> None:
    clips = gltf_info(INTERP)
    assert [c.name for c in clips][:3] == ["Step Scale", "Linear Scale", "CubicSpline Scale"]
    assert len(clips) == 9
    for c in clips:
        assert len(c.channels) == 1 and c.channels[0].keys == 5
        assert c.channels[0].interpolation.lower() in c.name.lower()
    lines = info_lines(BOX / "glTF-Binary" / "BoxAnimated.glb")
    assert lines[0].startswith("animation 0 (unnamed): 2 channels, t = 0..3.708")
    assert '  node "node2" rotation: LINEAR, 2 keys' in lines
    assert '  node "node0" translation: LINEAR, 4 keys' in lines


def test_scene_data_is_plain_and_complete() -> None:
    imp = import_gltf(INTERP, animation="CubicSpline Translation")
    assert set(imp.data) == {"title", "fps", "duration", "objects"}
    assert imp.data["title"] == "InterpolationTest: CubicSpline Translation"
    # the animated node first, then the nine static cubes and the plane, one key per channel
    obj, *static = imp.data["objects"]
    assert len(static) == 9 and all(len(o[c]["times"]) == 1 for o in static
                                    for c in ("translation", "rotation", "scale") if c in o)
    tr = obj["translation"]
    assert set(tr) == {"times", "values", "interpolation", "in_tangents", "out_tangents"}
    assert np.asarray(tr["in_tangents"]).shape == np.asarray(tr["values"]).shape == (5, 3)
    assert imp.node_index[obj["name"]] == json.loads(INTERP.read_text())["animations"][7][
        "channels"][0]["target"]["node"]


def test_matrix_nodes_are_decomposed_into_rest_trs(tmp_path: Path) -> None:
    from gltf_build import GltfBuilder

    b = GltfBuilder()
    ang = math.radians(30)
    c, s = math.cos(ang), math.sin(ang)
    # column-major M = T(1,2,3) · Rz(30°) · S(2,3,4)
    m = [2 * c, 2 * s, 0, 0, -3 * s, 3 * c, 0, 0, 0, 0, 4, 0, 1, 2, 3, 1]
    parent = b.node(name="Rig", matrix=m, children=[1])
    child = b.node(name="Hand")
    assert parent == 0
    b.channel(child, "translation", [0.0, 1.0], [[0, 0, 0], [1, 0, 0]])
    objs = objects(import_gltf(b.write(tmp_path / "m.gltf")).data)
    rig = objs["Rig"]
    np.testing.assert_allclose(rig["translation"]["values"][0], [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(rig["rotation"]["values"][0],
                               [0, 0, math.sin(ang / 2), math.cos(ang / 2)], atol=1e-12)
    np.testing.assert_allclose(rig["scale"]["values"][0], [2, 3, 4], atol=1e-12)
    assert objs["Hand"]["parent"] == "Rig"


def test_is_gltf_path() -> None:
    assert is_gltf_path("a/b.GLB") and is_gltf_path("x.gltf") and not is_gltf_path("x.toml")


@pytest.mark.parametrize("mode, want", [
    (4, [(0, 1, 2), (3, 4, 5)]),  # triangles
    # strip, glTF 2.0 spec (primitive topology): triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2})
    (5, [(0, 1, 2), (1, 3, 2), (2, 3, 4), (3, 5, 4)]),
    (6, [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5)]),  # fan around vertex 0
])
def test_mesh_primitives_become_triangle_soups(tmp_path: Path, mode: int,
                                               want: list[tuple[int, int, int]]) -> None:
    from gltf_build import UBYTE, GltfBuilder

    b = GltfBuilder()
    verts = np.array([[i, i * i, -i] for i in range(6)], dtype=np.float64)
    b.doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": b.accessor(verts)},
                                        "indices": b.accessor(np.arange(6)[:, None], UBYTE),
                                        "mode": mode, "material": 0}]}]
    b.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1]}}]
    b.node(name="M", mesh=0)
    b.channel(0, "translation", [0.0, 1.0], [[0, 0, 0], [1, 0, 0]])
    imp = import_gltf(b.write(tmp_path / "m.glb", "glb"))
    mesh = imp.meshes["M"]
    np.testing.assert_array_equal(mesh.triangles, verts[np.array(want)])
    np.testing.assert_allclose(mesh.colors, [[0.2, 0.4, 0.6, 1]] * len(want), atol=1e-7)
    np.testing.assert_allclose(imp.data["objects"][0]["color"], [0.2, 0.4, 0.6])
