"""glTF meshes drawn rigidly at their objects' world poses (flat-shaded, base colour factor).

A scene imported from glTF carries `Scene.meshes` (object name → node-local triangle soup and
base colours, `anim.gltf_mesh.NodeMesh`). `NodeMeshes` uploads all of them into one vertex
buffer once per scene; per frame each meshed object is one draw whose world matrix is a
uniform, so nothing is allocated on the GPU per frame. No skinning, no morph targets: such
nodes are drawn rigid / at rest (the HUD says so). The pure parts (`mesh_rows`,
`world_matrices`, `mesh_corners`) need no GL.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import moderngl
import numpy as np
from numpy.typing import NDArray

from anim.hierarchy import local_matrices
from viewer.camera import gl_bytes

F64 = NDArray[np.float64]
F32 = NDArray[np.float32]
VERTEX_FORMAT = "3f 3f 3f"
VERTEX_ATTRS = ("in_pos", "in_normal", "in_color")

__all__ = ["NodeMeshes", "linear_to_srgb", "mesh_corners", "mesh_rows", "normal_matrix",
           "posed_corners", "world_matrices"]


def linear_to_srgb(c: F64) -> F64:
    """glTF colour factors are linear; the frame is shown as sRGB (IEC 61966-2-1)."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def mesh_rows(triangles: F64, colors: F64) -> F32:
    """(3n, 9) vertex rows for (n, 3, 3) triangles: position, face normal, sRGB colour.

    Degenerate triangles (zero area) get a zero normal: lit by the ambient term only."""
    tri = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    rgb = linear_to_srgb(np.asarray(colors, dtype=np.float64).reshape(-1, 4)[:, :3])
    rows = np.concatenate([tri, np.repeat(n[:, None], 3, 1), np.repeat(rgb[:, None], 3, 1)], 2)
    return rows.reshape(-1, 9).astype("f4")


def mesh_corners(triangles: F64) -> F64:
    """(8, 3) corners of the node-local bounding box of a triangle soup."""
    pts = np.asarray(triangles, dtype=np.float64).reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pick = (np.arange(8)[:, None] >> np.arange(3)[None, :]) & 1
    return np.where(pick == 1, hi, lo)


def world_matrices(poses: Any) -> F64:
    """(O, 4, 4) world T·R·S of every object at one time: the hierarchy's own matrices
    where the scene has parents, else composed from the poses (anim.hierarchy)."""
    if getattr(poses, "matrices", None) is not None:
        return np.asarray(poses.matrices, dtype=np.float64).reshape(-1, 4, 4)
    pos = np.asarray(poses.positions, dtype=np.float64).reshape(-1, 3)
    quat = np.asarray(poses.quaternions, dtype=np.float64).reshape(-1, 4)
    scale = getattr(poses, "scale", None)
    sc = np.ones_like(pos) if scale is None else np.asarray(scale, np.float64).reshape(-1, 3)
    return local_matrices(pos, quat, sc)


def posed_corners(matrices: F64, corners: F64) -> F64:
    """(k, 8, 3) box corners (k, 8, 3) moved by world matrices (k, 4, 4)."""
    m = np.asarray(matrices, dtype=np.float64)
    return np.einsum("kij,kcj->kci", m[:, :3, :3], corners) + m[:, None, :3, 3]


def normal_matrix(model: F64) -> F64:
    """Inverse transpose of the 3x3 part (normals under non-uniform scale); a singular
    matrix (a zero scale) falls back to its own 3x3."""
    m = model[:3, :3]
    if abs(np.linalg.det(m)) < 1e-12:
        return m
    return np.asarray(np.linalg.inv(m).T, dtype=np.float64)


@dataclass(frozen=True)
class _Range:
    obj: int  # object index in the scene
    first: int  # first vertex
    count: int  # vertices


class NodeMeshes:
    """The meshed objects of one scene on the GPU: one buffer, one draw per object."""

    def __init__(self, ctx: moderngl.Context, prog: moderngl.Program, scene: Any) -> None:
        self.prog = prog
        names = list(scene.names)
        meshes = getattr(scene, "meshes", {}) or {}
        parts, ranges, corners, first = [], [], [], 0
        for name, mesh in meshes.items():
            if name not in names or not len(mesh.triangles):
                continue
            rows = mesh_rows(mesh.triangles, mesh.colors)
            parts.append(rows)
            ranges.append(_Range(names.index(name), first, len(rows)))
            corners.append(mesh_corners(mesh.triangles))
            first += len(rows)
        self.ranges: Sequence[_Range] = ranges
        self.objects = np.array([r.obj for r in ranges], dtype=np.intp)
        self.corners = np.array(corners, dtype=np.float64).reshape(-1, 8, 3)
        self.vbo: moderngl.Buffer | None = None
        self.vao: moderngl.VertexArray | None = None
        if parts:
            self.vbo = ctx.buffer(np.vstack(parts).tobytes())
            self.vao = ctx.vertex_array(prog, [(self.vbo, VERTEX_FORMAT, *VERTEX_ATTRS)])

    def __len__(self) -> int:
        return len(self.ranges)

    def hull(self, matrices: F64) -> F64:
        """(k, 8, 3) world corners of each meshed object's box (for the layer's scissor)."""
        return posed_corners(matrices[self.objects], self.corners)

    def draw(self, vp: F64, matrices: F64, light: tuple[float, float, float],
             depth_bias: float) -> None:
        """Every meshed object at its world matrix (rows of `matrices`, by object index)."""
        if self.vao is None:
            return
        prog = self.prog
        _uniform(prog, "u_vp").write(gl_bytes(vp))
        _uniform(prog, "u_light").value = light
        _uniform(prog, "u_depth_bias").value = depth_bias
        for r in self.ranges:
            model = matrices[r.obj]
            _uniform(prog, "u_model").write(gl_bytes(model))
            _uniform(prog, "u_normal").write(
                np.asarray(normal_matrix(model), dtype="f4").tobytes(order="F"))
            self.vao.render(moderngl.TRIANGLES, vertices=r.count, first=r.first)

    def release(self) -> None:
        for obj in (self.vao, self.vbo):
            if obj is not None:
                obj.release()
        self.vao = self.vbo = None


def _uniform(prog: moderngl.Program, name: str) -> moderngl.Uniform:
    return cast(moderngl.Uniform, prog[name])
