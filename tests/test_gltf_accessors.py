"""Accessor decoding (glTF 2.0 §3.6): component types, normalized, byteStride, sparse.

Expected values are computed here from the spec's formulas (e.g. signed normalized
c / 127 clamped at −1), not from the decoder.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from gltf_build import BYTE, FLOAT, SHORT, UBYTE, UINT, USHORT, GltfBuilder

from anim.errors import SceneError
from anim.gltf import import_gltf
from anim.gltf_accessors import read_accessor
from anim.gltf_io import read_gltf_file


def _one_accessor(tmp_path: Path, values: np.ndarray, ctype: int, normalized: bool) -> Path:
    b = GltfBuilder()
    b.node(name="n")
    b.accessor(values, ctype, normalized)
    return b.write(tmp_path / "a.gltf", "embedded")


@pytest.mark.parametrize("ctype, dtype, scale, lo", [
    (BYTE, np.int8, 127.0, -128), (UBYTE, np.uint8, 255.0, 0),
    (SHORT, np.int16, 32767.0, -32768), (USHORT, np.uint16, 65535.0, 0),
])
def test_normalized_integers(tmp_path: Path, ctype: int, dtype: type, scale: float,
                             lo: int) -> None:
    info = np.iinfo(dtype)
    raw = np.array([[lo, 0, info.max], [1, 2, 3]], dtype=np.float64)
    gf = read_gltf_file(_one_accessor(tmp_path, raw, ctype, normalized=True))
    got = read_accessor(gf, 0, "test")
    want = np.maximum(raw / scale, -1.0)  # spec: signed types clamp the extra negative code
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("ctype", [BYTE, UBYTE, SHORT, USHORT, UINT, FLOAT])
def test_plain_components_keep_their_values(tmp_path: Path, ctype: int) -> None:
    raw = np.array([[1, 2, 3, 4], [5, 6, 7, 100]], dtype=np.float64)
    gf = read_gltf_file(_one_accessor(tmp_path, raw, ctype, normalized=False))
    np.testing.assert_array_equal(read_accessor(gf, 0, "test"), raw)


def test_interleaved_byte_stride(tmp_path: Path) -> None:
    b = GltfBuilder()
    b.node(name="n")
    # 4 vertices of (position vec3 f32, pad 4 bytes): stride 16
    rows = [(i, 2 * i, 3 * i) for i in range(4)]
    raw = b"".join(struct.pack("<3f", *r) + b"\xff\xff\xff\xff" for r in rows)
    view = b.view(raw, stride=16)
    b.doc["accessors"].append({"bufferView": view, "componentType": FLOAT, "count": 4,
                               "type": "VEC3"})
    # a second accessor starting 4 bytes in (y, z and the padding word misread never)
    b.doc["accessors"].append({"bufferView": view, "byteOffset": 4, "componentType": FLOAT,
                               "count": 4, "type": "VEC2"})
    gf = read_gltf_file(b.write(tmp_path / "s.gltf", "embedded"))
    np.testing.assert_array_equal(read_accessor(gf, 0, "t"), np.array(rows, dtype=float))
    np.testing.assert_array_equal(read_accessor(gf, 1, "t"), np.array(rows, dtype=float)[:, 1:])


def test_sparse_substitution_with_and_without_a_base_view(tmp_path: Path) -> None:
    b = GltfBuilder()
    b.node(name="n")
    base = np.arange(12, dtype=np.float64).reshape(6, 2)
    b.accessor(base, FLOAT)
    idx_view = b.view(np.array([1, 4], dtype="<u2").tobytes())
    val_view = b.view(np.array([[-1, -2], [-3, -4]], dtype="<f4").tobytes())
    sparse = {"count": 2, "indices": {"bufferView": idx_view, "componentType": USHORT},
              "values": {"bufferView": val_view}}
    b.doc["accessors"][0]["sparse"] = sparse
    b.doc["accessors"].append({"componentType": FLOAT, "count": 6, "type": "VEC2",
                               "sparse": sparse})
    gf = read_gltf_file(b.write(tmp_path / "sp.glb", "glb"))
    want = base.copy()
    want[[1, 4]] = [[-1, -2], [-3, -4]]
    np.testing.assert_array_equal(read_accessor(gf, 0, "t"), want)
    zeros = np.zeros((6, 2))
    zeros[[1, 4]] = [[-1, -2], [-3, -4]]
    np.testing.assert_array_equal(read_accessor(gf, 1, "t"), zeros)


def test_accessor_past_the_end_of_its_view_is_refused(tmp_path: Path) -> None:
    b = GltfBuilder()
    b.node(name="n")
    b.accessor(np.zeros((4, 3)), FLOAT)
    b.doc["accessors"][0]["count"] = 5
    gf = read_gltf_file(b.write(tmp_path / "p.gltf", "embedded"))
    with pytest.raises(SceneError, match="needs 60 bytes of bufferViews"):
        read_accessor(gf, 0, "test")


def big_clip(tmp_path: Path, keys: int = 50_000) -> tuple[Path, np.ndarray, np.ndarray]:
    """A one-node clip with `keys` CUBICSPLINE translation keys (a .glb)."""
    t = np.arange(keys) / 60.0
    p = np.stack([np.sin(t), np.cos(t), t / 10], axis=1)
    v = np.stack([np.cos(t), -np.sin(t), np.full_like(t, 0.1)], axis=1)
    out = np.stack([v, p, v], axis=1).reshape(-1, 3)
    b = GltfBuilder()
    b.node(name="Long")
    b.channel(0, "translation", t, out, interpolation="CUBICSPLINE", name="long")
    return b.write(tmp_path / "long.glb", "glb"), t, p


def test_fifty_thousand_key_clip_decodes_exactly(tmp_path: Path) -> None:
    path, t, p = big_clip(tmp_path)
    tr = import_gltf(path).data["objects"][0]["translation"]
    np.testing.assert_array_equal(tr["times"], t.astype(np.float32))
    np.testing.assert_array_equal(tr["values"], p.astype(np.float32))
    assert tr["in_tangents"].shape == tr["out_tangents"].shape == (50_000, 3)
