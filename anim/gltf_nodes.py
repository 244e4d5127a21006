"""The node hierarchy of a glTF file: names, parents and rest transforms (T, R, S).

A node's rest transform is its `translation`/`rotation`/`scale` (defaults 0, identity, 1)
or its decomposed `matrix` (column-major, M = T·R·S; glTF requires it decomposable).
Unnamed nodes are called `node<index>`; repeated names get `#<index>` appended, so every
object name is unique.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.gltf_io import GltfFile
from anim.gltf_limits import UNIT_QUATERNION_TOLERANCE
from anim.orientation import matrix_to_quat

F64 = NDArray[np.float64]

__all__ = ["NodeInfo", "read_nodes"]


@dataclass(frozen=True)
class NodeInfo:
    """One node: unique name, parent index (None for roots), rest T (3,), R (4,), S (3,)."""

    index: int
    name: str
    parent: int | None
    translation: F64
    rotation: F64
    scale: F64
    mesh: int | None


def read_nodes(gf: GltfFile) -> list[NodeInfo]:
    """Every node of the file, with parents from `children` (cycles and sharing refused)."""
    raw = gf.items("nodes")
    parents = _parents(gf, raw)
    names = _unique_names(raw)
    out = []
    for i, node in enumerate(raw):
        if not isinstance(node, dict):
            raise gf.fail(f"nodes[{i}] must be an object")
        t, r, s = _rest_trs(gf, node, f'node "{names[i]}" (nodes[{i}])')
        mesh = node.get("mesh")
        if mesh is not None:
            gf.item("meshes", mesh, f"nodes[{i}].mesh")
        out.append(NodeInfo(i, names[i], parents[i], t, r, s, mesh))
    return out


def _unique_names(raw: list[Any]) -> list[str]:
    names: list[str] = []
    for i, node in enumerate(raw):
        name = node.get("name") if isinstance(node, dict) else None
        if not isinstance(name, str) or not name:
            name = f"node{i}"
        names.append(name)
    seen: dict[str, int] = {}
    for n in names:
        seen[n] = seen.get(n, 0) + 1
    return [f"{n}#{i}" if seen[n] > 1 else n for i, n in enumerate(names)]


def _parents(gf: GltfFile, raw: list[Any]) -> list[int | None]:
    parents: list[int | None] = [None] * len(raw)
    for i, node in enumerate(raw):
        children = node.get("children", []) if isinstance(node, dict) else []
        if not isinstance(children, list):
            raise gf.fail(f"nodes[{i}].children must be an array")
        for c in children:
            if isinstance(c, bool) or not isinstance(c, int) or not 0 <= c < len(raw):
                raise gf.fail(f"nodes[{i}].children names node {c!r}; the file has "
                              f"{len(raw)} nodes")
            if parents[c] is not None or c == i:
                raise gf.fail(f"node {c} has more than one parent (glTF nodes form a forest)")
            parents[c] = i
    for i in range(len(raw)):
        seen, j = set(), parents[i]
        while j is not None:
            if j in seen or j == i:
                raise gf.fail(f"nodes[{i}]: the children links form a cycle")
            seen.add(j)
            j = parents[j]
    return parents


def _floats(gf: GltfFile, v: Any, n: int, name: str) -> F64:
    arr = np.asarray(v, dtype=object)
    if arr.shape != (n,) or not all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in arr):
        raise gf.fail(f"{name} must be {n} numbers")
    out = arr.astype(np.float64)
    if not np.isfinite(out).all():
        raise gf.fail(f"{name} must be finite")
    return out


def _rest_trs(gf: GltfFile, node: dict[str, Any], label: str) -> tuple[F64, F64, F64]:
    if "matrix" in node:
        return decompose_matrix(gf, _floats(gf, node["matrix"], 16, f"{label}: matrix"), label)
    t = _floats(gf, node.get("translation", [0, 0, 0]), 3, f"{label}: translation")
    r = _floats(gf, node.get("rotation", [0, 0, 0, 1]), 4, f"{label}: rotation")
    s = _floats(gf, node.get("scale", [1, 1, 1]), 3, f"{label}: scale")
    n = float(np.linalg.norm(r))
    if abs(n - 1.0) > UNIT_QUATERNION_TOLERANCE:
        raise gf.fail(f"{label}: rotation has length {n:.6g}, not 1")
    return t, r / n, s


def decompose_matrix(gf: GltfFile, m16: F64, label: str) -> tuple[F64, F64, F64]:
    """T, R, S of a column-major 4x4 M = T·R·S (a negative determinant flips sx)."""
    m = m16.reshape(4, 4).T  # column-major storage → row-major matrix
    if not np.allclose(m[3], [0, 0, 0, 1]):
        raise gf.fail(f"{label}: matrix has a projective last row; it must be T·R·S")
    a = m[:3, :3]
    scale = np.linalg.norm(a, axis=0)
    if np.any(scale < 1e-12):
        raise gf.fail(f"{label}: matrix has a zero scale")
    if np.linalg.det(a) < 0:
        scale[0] = -scale[0]
    rot = a / scale
    if not np.allclose(rot.T @ rot, np.eye(3), atol=UNIT_QUATERNION_TOLERANCE):
        raise gf.fail(f"{label}: matrix has shear; glTF node matrices must decompose to T·R·S")
    return m[:3, 3].copy(), np.asarray(matrix_to_quat(rot), dtype=np.float64), scale
