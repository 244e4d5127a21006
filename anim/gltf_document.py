"""The glTF document of an export: one dart-carrying node per object and one animation.

Built with pygltflib's dataclasses; one binary buffer of 4-byte aligned float32 views,
written into a .gltf as a base64 data URI or into a .glb's BIN chunk.
"""

from __future__ import annotations

import base64
import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pygltflib as gl
from numpy.typing import NDArray

from anim.gltf_bake import ExportChannel
from anim.gltf_io import CHUNK_BIN, CHUNK_JSON, GLB_HEADER, GLB_MAGIC

F64 = NDArray[np.float64]
F32 = NDArray[np.float32]
# inbetween's object dart (length 1, origin on the wing's centre line); scaled per scene.
_NOSE, _TAIL = (0.6, 0.0, 0.0), (-0.25, 0.0, 0.0)
_LEFT, _RIGHT, _KEEL = (-0.4, 0.06, -0.42), (-0.4, 0.06, 0.42), (-0.3, -0.09, 0.0)
_FIN = ((-0.02, 0.0, 0.0), (-0.42, 0.0, 0.0), (-0.45, 0.34, 0.0))
DART_TRIANGLES = ((_NOSE, _LEFT, _TAIL), (_NOSE, _TAIL, _RIGHT), (_NOSE, _KEEL, _TAIL), _FIN)
DART_FRACTION = 0.06  # dart length as a fraction of the scene's bounding-box diagonal

__all__ = ["ExportNode", "build_document", "dart_geometry", "dart_size", "glb_bytes",
           "gltf_bytes"]


class _Buffer:
    """One binary buffer of 4-byte aligned float32 views; accessors appended as they come."""

    def __init__(self, doc: gl.GLTF2) -> None:
        self.doc = doc
        self.parts: list[bytes] = []
        self.length = 0

    def add(self, array: F64, atype: str, target: int | None = None,
            bounds: bool = False) -> int:
        data: F32 = np.ascontiguousarray(array, dtype="<f4")
        raw = data.tobytes()
        self.doc.bufferViews.append(gl.BufferView(buffer=0, byteOffset=self.length,
                                                  byteLength=len(raw), target=target))
        self.parts.append(raw + b"\0" * (-len(raw) % 4))
        self.length += len(raw) + (-len(raw) % 4)
        rows = data.reshape(data.shape[0], -1)
        acc = gl.Accessor(bufferView=len(self.doc.bufferViews) - 1, componentType=gl.FLOAT,
                          count=rows.shape[0], type=atype)
        if bounds:
            acc.min = [float(v) for v in rows.min(axis=0)]
            acc.max = [float(v) for v in rows.max(axis=0)]
        self.doc.accessors.append(acc)
        return len(self.doc.accessors) - 1

    def blob(self) -> bytes:
        return b"".join(self.parts)


def dart_geometry(size: float) -> tuple[F64, F64]:
    """Flat-shaded dart (non-indexed): positions (12, 3) scaled to `size`, unit normals."""
    tri = np.array(DART_TRIANGLES, dtype=np.float64)  # (4, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return (tri * size).reshape(-1, 3), np.repeat(n, 3, axis=0)


@dataclass(frozen=True)
class ExportNode:
    """One exported object: node name, dart colour (linear RGB 0..1)."""

    name: str
    color: tuple[float, float, float]


def dart_size(lo: F64, hi: F64) -> float:
    """Dart length for a scene spanning the box lo..hi (a fraction of its diagonal)."""
    return max(float(np.linalg.norm(np.asarray(hi) - np.asarray(lo))) * DART_FRACTION, 1e-3)


def build_document(nodes: Sequence[ExportNode], title: str, size: float,
                   channels: Sequence[ExportChannel], static: dict[int, dict[str, F64]]
                   ) -> tuple[gl.GLTF2, bytes]:
    """The glTF document (pygltflib) and its single binary buffer."""
    doc = gl.GLTF2(asset=gl.Asset(version="2.0", generator="inbetween"), scene=0)
    buf = _Buffer(doc)
    pos, nrm = dart_geometry(size)
    pos_acc = buf.add(pos, gl.VEC3, gl.ARRAY_BUFFER, bounds=True)
    nrm_acc = buf.add(nrm, gl.VEC3, gl.ARRAY_BUFFER)
    for oi, node in enumerate(nodes):
        color = [float(c) for c in node.color] + [1.0]
        doc.materials.append(gl.Material(
            name=node.name, doubleSided=True,
            pbrMetallicRoughness=gl.PbrMetallicRoughness(
                baseColorFactor=color, metallicFactor=0.0, roughnessFactor=0.7)))
        doc.meshes.append(gl.Mesh(name=f"{node.name} dart", primitives=[gl.Primitive(
            attributes=gl.Attributes(POSITION=pos_acc, NORMAL=nrm_acc), material=oi)]))
        rest = static.get(oi, {})
        doc.nodes.append(gl.Node(name=node.name, mesh=oi, **{
            k: [float(x) for x in v] for k, v in rest.items()}))
    doc.scenes.append(gl.Scene(name=title, nodes=list(range(len(nodes)))))
    if channels:
        doc.animations.append(_animation(title, channels, buf))
    doc.buffers.append(gl.Buffer(byteLength=buf.length))
    return doc, buf.blob()


def _animation(title: str, channels: Sequence[ExportChannel], buf: _Buffer) -> gl.Animation:
    anim = gl.Animation(name=title)
    inputs: dict[bytes, int] = {}  # baked channels share one time accessor
    for ch in channels:
        key = ch.times.astype("<f4").tobytes()
        if key not in inputs:
            inputs[key] = buf.add(ch.times, gl.SCALAR, bounds=True)
        atype = gl.VEC4 if ch.path == "rotation" else gl.VEC3
        if ch.interpolation == "CUBICSPLINE":
            assert ch.in_tangents is not None and ch.out_tangents is not None
            out = np.stack([ch.in_tangents, ch.values, ch.out_tangents], axis=1)
            out = out.reshape(-1, ch.values.shape[1])
        else:
            out = ch.values
        output = buf.add(out, atype)
        anim.samplers.append(gl.AnimationSampler(input=inputs[key], output=output,
                                                 interpolation=ch.interpolation))
        anim.channels.append(gl.AnimationChannel(
            sampler=len(anim.samplers) - 1,
            target=gl.AnimationChannelTarget(node=ch.object_index, path=ch.path)))
    return anim


def gltf_bytes(doc: gl.GLTF2, blob: bytes) -> bytes:
    """A .gltf: JSON with the buffer embedded as a base64 data URI."""
    doc.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(
        blob).decode("ascii")
    return doc.gltf_to_json(indent=None).encode("utf-8")


def glb_bytes(doc: gl.GLTF2, blob: bytes) -> bytes:
    """A .glb: 12-byte header, JSON chunk (space-padded), BIN chunk (zero-padded)."""
    text = doc.gltf_to_json(separators=(",", ":"), indent=None).encode("utf-8")
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    total = GLB_HEADER.size + 8 + len(text) + 8 + len(blob)
    return b"".join([GLB_HEADER.pack(GLB_MAGIC, 2, total),
                     struct.pack("<II", len(text), CHUNK_JSON), text,
                     struct.pack("<II", len(blob), CHUNK_BIN), blob])
