"""Write small synthetic glTF files for the tests (independent of anim's own writer).

`GltfBuilder` collects nodes, accessors and animation channels and writes a .gltf with an
external .bin, an embedded base64 buffer, or a .glb — so the same content can be read
through every container path.
"""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path
from typing import Any

import numpy as np

FLOAT, UBYTE, USHORT, UINT, BYTE, SHORT = 5126, 5121, 5123, 5125, 5120, 5122
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}


class GltfBuilder:
    def __init__(self) -> None:
        self.doc: dict[str, Any] = {"asset": {"version": "2.0"}, "nodes": [],
                                    "accessors": [], "bufferViews": [], "animations": []}
        self.blob = bytearray()

    def node(self, **fields: Any) -> int:
        self.doc["nodes"].append(fields)
        return len(self.doc["nodes"]) - 1

    def view(self, raw: bytes, stride: int | None = None) -> int:
        self.blob += b"\0" * (-len(self.blob) % 4)
        bv: dict[str, Any] = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(raw)}
        if stride:
            bv["byteStride"] = stride
        self.blob += raw
        self.doc["bufferViews"].append(bv)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, data: Any, ctype: int = FLOAT, normalized: bool = False,
                 ncomp: int | None = None, **extra: Any) -> int:
        arr = np.asarray(data)
        arr2 = arr.reshape(arr.shape[0], -1)
        n = ncomp or arr2.shape[1]
        dtype = {FLOAT: "<f4", UBYTE: "<u1", USHORT: "<u2", UINT: "<u4", BYTE: "<i1",
                 SHORT: "<i2"}[ctype]
        view = self.view(arr2.astype(dtype).tobytes())
        acc: dict[str, Any] = {"bufferView": view, "componentType": ctype,
                               "count": arr2.shape[0], "type": TYPES[n], **extra}
        if normalized:
            acc["normalized"] = True
        if n == 1 and ctype == FLOAT:
            acc["min"] = [float(arr2.min())]
            acc["max"] = [float(arr2.max())]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def channel(self, node: int, path: str, times: Any, values: Any,
                interpolation: str = "LINEAR", animation: int = 0, name: str | None = None,
                output_ctype: int = FLOAT, normalized: bool = False) -> None:
        while len(self.doc["animations"]) <= animation:
            self.doc["animations"].append({"channels": [], "samplers": []})
        anim = self.doc["animations"][animation]
        if name is not None:
            anim["name"] = name
        vals = np.asarray(values, dtype=np.float64)
        if normalized:
            scale = {BYTE: 127, UBYTE: 255, SHORT: 32767, USHORT: 65535}[output_ctype]
            vals = np.round(vals * scale)
        anim["samplers"].append({
            "input": self.accessor(np.asarray(times, dtype=np.float64)[:, None]),
            "output": self.accessor(vals, output_ctype, normalized),
            "interpolation": interpolation})
        anim["channels"].append({"sampler": len(anim["samplers"]) - 1,
                                 "target": {"node": node, "path": path}})

    def write(self, path: Path, kind: str = "external") -> Path:
        """kind: 'external' (.gltf + .bin), 'embedded' (.gltf, base64) or 'glb'."""
        doc = json.loads(json.dumps(self.doc))
        blob = bytes(self.blob) + b"\0" * (-len(self.blob) % 4)
        buf: dict[str, Any] = {"byteLength": len(blob)}
        if kind == "external":
            bin_path = path.with_suffix(".bin")
            bin_path.write_bytes(blob)
            buf["uri"] = bin_path.name
        elif kind == "embedded":
            buf["uri"] = "data:application/octet-stream;base64," + base64.b64encode(
                blob).decode()
        doc["buffers"] = [buf]
        if not doc["animations"]:
            del doc["animations"]
        text = json.dumps(doc).encode()
        if kind == "glb":
            text += b" " * (-len(text) % 4)
            total = 12 + 8 + len(text) + 8 + len(blob)
            data = (b"glTF" + struct.pack("<II", 2, total) + struct.pack("<I", len(text))
                    + b"JSON" + text + struct.pack("<I", len(blob)) + b"BIN\0" + blob)
            path.write_bytes(data)
        else:
            path.write_bytes(text)
        return path


def simple_clip(keys: int = 4) -> GltfBuilder:
    """One node "Mover" with LINEAR translation and rotation over `keys` keys."""
    b = GltfBuilder()
    n = b.node(name="Mover")
    t = np.linspace(0.0, 2.0, keys)
    b.channel(n, "translation", t, np.stack([t, t ** 2, np.zeros_like(t)], axis=1),
              name="move")
    ang = np.linspace(0, np.pi, keys)
    q = np.stack([np.zeros_like(ang), np.sin(ang / 2), np.zeros_like(ang), np.cos(ang / 2)], 1)
    b.channel(n, "rotation", t, q)
    return b
