"""Parent hierarchy of a scene: local T·R·S poses → world transforms.

An object with a parent is posed in its parent's space: world = parent_world · T·R·S (glTF's
node rule), animated parents included. Objects are composed level by level (all objects
of one depth in one batched matrix product), so the cost is a few numpy calls per depth.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from anim.quaternion import multiply, to_matrix

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]

__all__ = ["Hierarchy", "local_matrices"]


def local_matrices(position: F64, quaternion: F64, scale: F64) -> F64:
    """T·R·S as (…, 4, 4) matrices for column vectors."""
    m = to_matrix(quaternion)
    m[..., :3, :3] *= scale[..., None, :]
    m[..., :3, 3] = position
    return m


class Hierarchy:
    """Parent indices (−1: a root) in depth levels, parents before children."""

    def __init__(self, parents: Sequence[int]) -> None:
        self.parent = np.asarray(parents, dtype=np.intp)
        depth = np.zeros(self.parent.shape[0], dtype=np.intp)
        for o in range(depth.shape[0]):
            at, d = int(self.parent[o]), 0
            while at >= 0:
                at, d = int(self.parent[at]), d + 1
            depth[o] = d
        self.levels: list[I64] = [np.flatnonzero(depth == d) for d in range(1, depth.max() + 1)]
        self.has_parents = bool(self.levels)

    def chain(self, o: int) -> list[int]:
        """o and its ancestors, o first."""
        out = [o]
        while self.parent[out[-1]] >= 0:
            out.append(int(self.parent[out[-1]]))
        return out

    def world(self, position: F64, quaternion: F64, scale: F64
              ) -> tuple[F64, F64, F64, F64]:
        """World positions, rotations, scales and matrices from local (…, O, ·) poses.

        The matrices are exact; the world rotation is the product of the local rotations
        and the world scale the product of the scales (exact unless a parent scales
        non-uniformly under a rotated child, which shears: then only the matrix is exact).
        """
        mat = local_matrices(position, quaternion, scale)
        q = quaternion.copy()
        sc = scale.copy()
        for lev in self.levels:
            par = self.parent[lev]
            mat[..., lev, :, :] = mat[..., par, :, :] @ mat[..., lev, :, :]
            q[..., lev, :] = multiply(q[..., par, :], q[..., lev, :])
            sc[..., lev, :] = sc[..., par, :] * sc[..., lev, :]
        return mat[..., :3, 3].copy(), q, sc, mat
