"""The moving object: a paper dart with a fin (clear front and top) and an axis triad.

Model space: the dart points along `FORWARD` (+x), its fin points along `UP` (+y), its
length is 1 and its origin (the point the pose puts on the curve) lies on the wing's
centre line. Pure numpy, no GL.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim import quaternion

FORWARD = np.array([1.0, 0.0, 0.0])
UP = np.array([0.0, 1.0, 0.0])

MESH_FORMAT = "3f 3f 1f 3f 3f 1f"
MESH_ATTRS = ("in_pos", "in_normal", "in_tint", "in_bary", "in_edges", "in_order")
MESH_STRIDE = 14

_NOSE = (0.6, 0.0, 0.0)
_TAIL = (-0.25, 0.0, 0.0)
_LEFT = (-0.4, 0.06, -0.42)
_RIGHT = (-0.4, 0.06, 0.42)
_KEEL = (-0.3, -0.09, 0.0)
_FIN_ROOT_FRONT = (-0.02, 0.0, 0.0)
_FIN_ROOT_BACK = (-0.42, 0.0, 0.0)
_FIN_TOP = (-0.45, 0.34, 0.0)

# (triangle, tint, outline): tint 0 = object colour, towards 1 = paler; outline[k] = 1 if
# the edge opposite vertex k is on the silhouette (faded for anti-aliasing), 0 if shared.
_TRIANGLES: tuple[
    tuple[tuple[tuple[float, float, float], ...], float, tuple[float, float, float]], ...
] = (
    # bottom to top: keel, wings, fin. Drawn in this order without a depth test (crowds)
    # the dart is right seen from above, in the reverse order seen from below
    ((_NOSE, _KEEL, _TAIL), 0.0, (1.0, 0.0, 1.0)),  # keel (under)
    ((_NOSE, _LEFT, _TAIL), 0.0, (1.0, 0.0, 1.0)),  # left wing, counter-clockwise from above
    ((_NOSE, _TAIL, _RIGHT), 0.0, (1.0, 1.0, 0.0)),  # right wing
    ((_FIN_ROOT_FRONT, _FIN_ROOT_BACK, _FIN_TOP), 0.55, (1.0, 1.0, 0.0)),  # fin (top), paler
)


def dart_vertices() -> NDArray[np.float32]:
    """Flat-shaded dart triangles as (V, 14) rows: position, normal, tint, barycentric
    coordinates, silhouette-edge flags (the shader fades silhouette edges over one pixel,
    so the dart is smooth even without MSAA) and the order. The triangles come twice:
    bottom to top (order 0), then top to bottom (order 1); the shader keeps the copy that
    draws far to near from where the eye is (above or below the wings), so a dart drawn
    without a depth buffer hides its own far side."""
    rows = []
    for order, tris in ((0.0, _TRIANGLES), (1.0, _TRIANGLES[::-1])):
        for tri, tint, outline in tris:
            p = np.array(tri, dtype=np.float64)
            n = np.cross(p[1] - p[0], p[2] - p[0])
            n /= np.linalg.norm(n)
            for k, v in enumerate(p):
                rows.append(np.concatenate([v, n, [tint], np.eye(3)[k], outline, [order]]))
    return np.array(rows, dtype="f4")


def triad_segments(length: float = 0.7) -> tuple[NDArray[np.float64], ...]:
    """Local x, y, z axes from the origin: starts, ends, RGB colours (red, green, blue)."""
    starts = np.zeros((3, 3))
    ends = np.eye(3) * float(length)
    colors = np.array([[1.0, 0.25, 0.25], [0.3, 1.0, 0.3], [0.35, 0.55, 1.0]])
    return starts, ends, colors


def rotation_matrix(q: ArrayLike) -> NDArray[np.float64]:
    """(3, 3) rotation for column vectors from a quaternion (x, y, z, w), normalised first."""
    return rotation_matrices(np.asarray(q, dtype=np.float64).reshape(4))[0]


def rotation_matrices(q: ArrayLike) -> NDArray[np.float64]:
    """(N, 3, 3) rotations for column vectors from (N, 4) quaternions (x, y, z, w), each
    normalised first (zero or non-finite ones give the identity); `anim.quaternion.to_matrix`
    without its errors."""
    qs = np.asarray(q, dtype=np.float64).reshape(-1, 4)
    n = np.einsum("ij,ij->i", qs, qs)
    ok = (n > 0.0) & np.isfinite(n)
    unit = qs / np.sqrt(np.where(ok, n, 1.0))[:, None]
    unit = np.where(ok[:, None], unit, [0.0, 0.0, 0.0, 1.0])
    return quaternion.to_matrix(unit)[:, :3, :3]


def hull_points(triad_length: float = 0.7) -> NDArray[np.float64]:
    """Model-space points whose convex hull holds the dart and its triad (for bounds)."""
    tips = np.array([_NOSE, _TAIL, _LEFT, _RIGHT, _KEEL, _FIN_ROOT_FRONT, _FIN_ROOT_BACK, _FIN_TOP])
    return np.vstack([tips, np.zeros((1, 3)), np.eye(3) * float(triad_length)])


def pose_matrix(position: ArrayLike, quaternion: ArrayLike, scale: float) -> NDArray[np.float64]:
    """Model matrix T(position) · R(quaternion) · S(scale) for column vectors, float64."""
    m = np.eye(4)
    m[:3, :3] = rotation_matrix(quaternion) * float(scale)
    m[:3, 3] = np.asarray(position, dtype=np.float64).reshape(3)
    return m
