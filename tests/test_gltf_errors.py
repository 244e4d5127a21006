"""Bad glTF files: one SceneError line naming the file, the animation/channel and the problem.

Also: nothing in a file makes the importer read outside the file's folder (absolute paths,
`..`, percent-encoded `..`, symlinks out, remote and file: URIs are refused), and a file
that was refused is never half-used.
"""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path

import numpy as np
import pytest
from gltf_build import GltfBuilder, simple_clip

from anim.errors import SceneError
from anim.gltf import gltf_info, import_gltf


def refused(path: Path, *parts: str) -> str:
    """Import must fail with one line naming the file and every part given."""
    with pytest.raises(SceneError) as info:
        import_gltf(path)
    msg = str(info.value)
    assert "\n" not in msg, msg
    assert msg.startswith(str(path) + ":"), msg
    for part in parts:
        assert part in msg, f"{part!r} not in {msg!r}"
    return msg


def test_truncated_json(tmp_path: Path) -> None:
    good = simple_clip().write(tmp_path / "full.gltf", "embedded")
    cut = tmp_path / "cut.gltf"
    cut.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    refused(cut, "JSON syntax error at line 1", "truncated")


@pytest.mark.parametrize("damage, expect", [
    (lambda raw: b"glTX" + raw[4:], "broken GLB header: magic is b'glTX'"),
    (lambda raw: raw[:4] + struct.pack("<I", 1) + raw[8:], "broken GLB header: version 1"),
    (lambda raw: raw[: len(raw) - 10], "broken GLB header: it declares"),
    (lambda raw: raw[:10], "broken GLB header: only 10 bytes"),
    (lambda raw: raw[:12] + struct.pack("<I", 10**6) + raw[16:], "declares 1000000 bytes"),
])
def test_broken_glb(tmp_path: Path, damage, expect: str) -> None:  # type: ignore[no-untyped-def]
    good = simple_clip().write(tmp_path / "good.glb", "glb")
    bad = tmp_path / "bad.glb"
    bad.write_bytes(damage(good.read_bytes()))
    refused(bad, expect)


def test_missing_buffer_file(tmp_path: Path) -> None:
    path = simple_clip().write(tmp_path / "clip.gltf", "external")
    path.with_suffix(".bin").unlink()
    refused(path, "buffer file 'clip.bin' not found", "buffers[0]")


def test_truncated_buffer_file(tmp_path: Path) -> None:
    path = simple_clip().write(tmp_path / "clip.gltf", "external")
    binf = path.with_suffix(".bin")
    binf.write_bytes(binf.read_bytes()[:20])
    refused(path, "buffers[0] has 20 bytes, but byteLength says")


def test_channel_targeting_a_missing_node(tmp_path: Path) -> None:
    b = simple_clip()
    b.doc["animations"][0]["channels"][1]["target"]["node"] = 7
    msg = refused(b.write(tmp_path / "c.gltf", "embedded"),
                  'animation "move" (#0), channel 1', "targets node 7, but the file has 1 nodes")
    assert "rotation" in msg


def test_non_increasing_times(tmp_path: Path) -> None:
    b = GltfBuilder()
    n = b.node(name="Box")
    b.channel(n, "translation", [0.0, 1.0, 1.0, 2.0], np.zeros((4, 3)), name="slide")
    refused(b.write(tmp_path / "t.gltf", "embedded"),
            'animation "slide" (#0), channel 0 (node "Box" translation)',
            "key times are not strictly increasing: key 2 at 1.0 s is not after key 1 at 1.0 s")


def test_cubicspline_output_count(tmp_path: Path) -> None:
    b = GltfBuilder()
    n = b.node(name="Box")
    b.channel(n, "translation", [0.0, 1.0, 2.0, 3.0], np.zeros((4, 3)),
              interpolation="CUBICSPLINE")
    refused(b.write(tmp_path / "cs.gltf", "embedded"),
            'animation #0, channel 0 (node "Box" translation)',
            "output has 4 values for 4 key times; CUBICSPLINE needs 3 x 4 = 12")


def test_non_unit_rotation(tmp_path: Path) -> None:
    b = GltfBuilder()
    n = b.node(name="Spinner")
    b.channel(n, "rotation", [0.0, 1.0], [[0, 0, 0, 1], [0, 0, 0.5, 0.5]], name="spin")
    refused(b.write(tmp_path / "r.gltf", "embedded"),
            'animation "spin" (#0), channel 0 (node "Spinner" rotation)',
            "rotation key 1 has length 0.707107, not 1")


def test_quantised_rotations_within_their_step_are_accepted(tmp_path: Path) -> None:
    b = GltfBuilder()
    n = b.node(name="Spinner")
    q = [[0, 0, 0, 1], [0, 0, np.sin(0.3), np.cos(0.3)]]
    b.channel(n, "rotation", [0.0, 1.0], q, output_ctype=5120, normalized=True)
    rot = import_gltf(b.write(tmp_path / "q.gltf", "embedded")).data["objects"][0]["rotation"]
    np.testing.assert_allclose(rot["values"], q, atol=1 / 127)


def test_wrong_output_type(tmp_path: Path) -> None:
    b = GltfBuilder()
    n = b.node(name="Box")
    b.channel(n, "rotation", [0.0, 1.0], np.zeros((2, 3)))
    refused(b.write(tmp_path / "w.gltf", "embedded"), "output must be VEC4, not VEC3")


def test_no_animations(tmp_path: Path) -> None:
    b = GltfBuilder()
    b.node(name="Still")
    path = b.write(tmp_path / "still.gltf", "embedded")
    refused(path, "has no animations")
    with pytest.raises(SceneError, match="has no animations"):
        gltf_info(path)


def test_info_reports_structural_problems_too(tmp_path: Path) -> None:
    b = simple_clip()
    b.doc["animations"][0]["channels"][0]["target"]["node"] = 3
    with pytest.raises(SceneError, match="targets node 3"):
        gltf_info(b.write(tmp_path / "i.gltf", "embedded"))


# --------------------------------------------------------------------------- URIs


def _with_uri(tmp_path: Path, uri: str) -> Path:
    inner = tmp_path / "inner"
    inner.mkdir(exist_ok=True)
    path = simple_clip().write(inner / "clip.gltf", "external")
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] = uri
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture
def secret(tmp_path: Path) -> Path:
    """A perfectly good buffer outside the file's folder: reading it would succeed."""
    simple_clip().write(tmp_path / "secret.gltf", "external")
    return tmp_path / "secret.bin"


@pytest.mark.parametrize("uri, expect", [
    ("../secret.bin", "leaves the file's folder"),
    ("..%2Fsecret.bin", "leaves the file's folder"),
    ("sub/../../secret.bin", "leaves the file's folder"),
    ("http://example.invalid/secret.bin", "is remote or has a scheme"),
    ("file:///etc/hostname", "is remote or has a scheme"),
    ("data:application/octet-stream,AAAA", "not base64"),
    ("data:application/octet-stream;base64,@@@@", "invalid base64"),
])
def test_uris_that_leave_the_folder_are_refused(tmp_path: Path, secret: Path, uri: str,
                                                expect: str) -> None:
    refused(_with_uri(tmp_path, uri), "buffers[0]", expect)


def test_absolute_paths_are_refused(tmp_path: Path, secret: Path) -> None:
    refused(_with_uri(tmp_path, str(secret)), "is an absolute path")


def test_symlinks_out_of_the_folder_are_refused(tmp_path: Path, secret: Path) -> None:
    path = _with_uri(tmp_path, "link.bin")
    os.symlink(secret, path.parent / "link.bin")
    refused(path, "resolves outside the file's folder")


def test_relative_buffers_in_subfolders_and_percent_encoding_work(tmp_path: Path) -> None:
    folder = tmp_path / "a"
    path = simple_clip().write(folder / "clip.gltf", "external") if folder.mkdir() is None \
        else None
    assert path is not None
    sub = folder / "my data"
    sub.mkdir()
    path.with_suffix(".bin").rename(sub / "clip.bin")
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] = "my%20data/clip.bin"
    path.write_text(json.dumps(doc))
    assert len(import_gltf(path).data["objects"]) == 1


def test_compressed_buffer_extensions_are_refused(tmp_path: Path) -> None:
    b = simple_clip()
    b.doc["extensionsUsed"] = b.doc["extensionsRequired"] = ["EXT_meshopt_compression"]
    refused(b.write(tmp_path / "mo.gltf", "embedded"),
            "requires extension 'EXT_meshopt_compression', which inbetween cannot read")


def test_draco_meshes_are_skipped_with_a_note(tmp_path: Path) -> None:
    b = simple_clip()
    b.doc["extensionsUsed"] = b.doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    imp = import_gltf(b.write(tmp_path / "d.gltf", "embedded"))
    assert any("compressed meshes not supported" in n for n in imp.notes)
