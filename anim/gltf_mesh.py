"""Meshes of glTF nodes as flat triangle soups for rigid drawing (no skinning, no morphing).

For drawing: each node with a mesh gets its triangles (n, 3, 3) in the node's local frame
(positions as stored; drawing applies the node's animated world transform) and the base
colour factor of each triangle's material (n, 4). Triangle strips and fans are unrolled;
points, lines and Draco-compressed primitives are skipped (nothing to shade or read).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.gltf_accessors import read_accessor, read_indices
from anim.gltf_io import GltfFile

F64 = NDArray[np.float64]
TRIANGLES, STRIP, FAN = 4, 5, 6
WHITE = (1.0, 1.0, 1.0, 1.0)
COMPRESSED = "KHR_draco_mesh_compression"  # its attributes have no readable data: skipped

__all__ = ["NodeMesh", "read_mesh"]


@dataclass(frozen=True)
class NodeMesh:
    """A mesh drawn rigidly at its node: triangle soup in the node's frame and colours."""

    mesh: int  # glTF mesh index
    name: str
    triangles: F64  # (n, 3, 3) vertex positions, node-local
    colors: F64  # (n, 4) base colour factor (linear RGBA) of each triangle's material
    base_color: tuple[float, float, float, float]  # of the first primitive's material
    morph_targets: bool  # the mesh has morph targets (drawn at rest: not supported)


def read_mesh(gf: GltfFile, index: int) -> NodeMesh:
    """Triangle soup and colours of meshes[index]."""
    mesh = gf.item("meshes", index, "a node")
    prims = mesh.get("primitives", [])
    if not isinstance(prims, list):
        raise gf.fail(f"meshes[{index}].primitives must be an array")
    tris, cols, colors = [], [], []
    morph = False
    for j, prim in enumerate(prims):
        if not isinstance(prim, dict):
            raise gf.fail(f"meshes[{index}].primitives[{j}] must be an object")
        morph = morph or bool(prim.get("targets"))
        color = base_color(gf, prim.get("material"))
        colors.append(color)
        t = _primitive_triangles(gf, prim, f"meshes[{index}].primitives[{j}]")
        tris.append(t)
        cols.append(np.tile(np.asarray(color, dtype=np.float64), (t.shape[0], 1)))
    name = mesh.get("name") if isinstance(mesh.get("name"), str) else f"mesh{index}"
    return NodeMesh(
        index, str(name),
        np.concatenate(tris) if tris else np.zeros((0, 3, 3)),
        np.concatenate(cols) if cols else np.zeros((0, 4)),
        colors[0] if colors else WHITE, morph,
    )


def base_color(gf: GltfFile, material: Any) -> tuple[float, float, float, float]:
    """pbrMetallicRoughness.baseColorFactor of a material (white when absent)."""
    if material is None:
        return WHITE
    mat = gf.item("materials", material, "a mesh primitive")
    pbr = mat.get("pbrMetallicRoughness", {})
    factor = pbr.get("baseColorFactor", WHITE) if isinstance(pbr, dict) else WHITE
    try:
        r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in factor)
    except (TypeError, ValueError):
        raise gf.fail(f"materials[{material}]: baseColorFactor must be 4 numbers") from None
    return (r, g, b, a)


def _primitive_triangles(gf: GltfFile, prim: dict[str, Any], label: str) -> F64:
    mode = prim.get("mode", TRIANGLES)
    attrs = prim.get("attributes", {})
    compressed = COMPRESSED in (prim.get("extensions") or {})
    if mode not in (TRIANGLES, STRIP, FAN) or not isinstance(attrs, dict) \
            or "POSITION" not in attrs or compressed:
        return np.zeros((0, 3, 3))
    pos = read_accessor(gf, attrs["POSITION"], f"{label}.attributes.POSITION")
    if pos.shape[1] != 3:
        raise gf.fail(f"{label}: POSITION must be VEC3")
    if "indices" in prim:
        idx = read_indices(gf, prim["indices"], f"{label}.indices")
        if idx.size and idx.max() >= pos.shape[0]:
            raise gf.fail(f"{label}: an index is >= the {pos.shape[0]} vertices")
    else:
        idx = np.arange(pos.shape[0], dtype=np.int64)
    return pos[_triangle_corners(idx, mode)]


def _triangle_corners(idx: NDArray[np.int64], mode: int) -> NDArray[np.int64]:
    """(n, 3) vertex indices of the triangles of a list, strip or fan."""
    if idx.size < 3:
        return np.zeros((0, 3), dtype=np.int64)
    if mode == TRIANGLES:
        n = idx.size // 3
        return idx[: 3 * n].reshape(n, 3)
    k = np.arange(max(idx.size - 2, 0))
    if mode == FAN:
        return np.stack([np.full_like(k, idx[0]), idx[k + 1], idx[k + 2]], axis=1)
    # glTF 2.0 spec, primitive topology: strip triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2})
    odd = k % 2
    return np.stack([idx[k], idx[k + 1 + odd], idx[k + 2 - odd]], axis=1)
