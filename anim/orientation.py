"""Orientation of a moving object: quaternion keys (slerp / squad: anim.quaternion's, the
one implementation, re-exported here) or frames from the path (forward = tangent) or
looking at a point.

Model space convention (shared with the mesh that draws it): the object's nose is local +x
and its top is local +y. Quaternions are (x, y, z, w), unit. All functions are batched: leading axes
are samples (and objects), never a Python loop per sample.

Path frames: forward = unit tangent. The normal is propagated along a dense table by the
double-reflection rotation-minimising frame (Wang et al. 2008) and pulled onto the up
vector wherever the tangent is well away from `up`; where the tangent turns parallel to
`up` the pull fades out, so the frame carries through vertical without flipping.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from anim.errors import QuaternionError
from anim.quaternion import slerp, squad_controls, squad_eval

F64 = NDArray[np.float64]

__all__ = [
    "check_unit_quaternions",
    "frame_quat",
    "look_at_frame",
    "matrix_to_quat",
    "path_frame",
    "path_normals",
    "slerp",
    "squad_controls",
    "squad_eval",
]

# Pull of the path frame towards the up vector, by |tangent × up|: none below LO, full above HI.
UP_PULL_LO = 0.15
UP_PULL_HI = 0.5



def cross3(a: F64, b: F64) -> F64:
    """Cross product of (…, 3) arrays (np.cross without its axis bookkeeping: hot path)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def dot3(a: F64, b: F64) -> F64:
    """Row-wise dot product of (…, 3) arrays."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _unit(v: F64, axis: int = -1) -> F64:
    n = np.sqrt(np.sum(v * v, axis=axis, keepdims=True))
    return v / np.where(n > 0, n, 1.0)


def matrix_to_quat(m: F64) -> F64:
    """Rotation matrices (…, 3, 3) (column-vector convention) → unit quaternions (…, 4), w ≥ 0."""
    return _quat_from_columns(m[..., :, 0], m[..., :, 1], m[..., :, 2])


def frame_quat(forward: F64, normal: F64) -> F64:
    """Quaternion taking local +x to `forward` and local +y to `normal` (⊥ forward, unit).

    The rotation whose matrix has columns (forward, normal, forward × normal); this runs for
    every path-following object every frame, so the matrix is never stacked.
    """
    return _quat_from_columns(forward, normal, cross3(forward, normal))


def _quat_from_columns(c0: F64, c1: F64, c2: F64) -> F64:
    """Unit quaternions (…, 4), w ≥ 0, of the rotation matrices with columns c0, c1, c2 (…, 3).

    Shepperd's method: 4·q·qᵀ = K; take the row of K with the largest diagonal entry, so
    the division is always by a number ≥ 1 (accurate for every rotation).
    """
    m00, m10, m20 = c0[..., 0], c0[..., 1], c0[..., 2]
    m01, m11, m21 = c1[..., 0], c1[..., 1], c1[..., 2]
    m02, m12, m22 = c2[..., 0], c2[..., 1], c2[..., 2]
    k = np.empty((*np.broadcast_shapes(c0.shape, c1.shape, c2.shape)[:-1], 4, 4))
    k[..., 0, 0] = 1 + m00 - m11 - m22
    k[..., 1, 1] = 1 - m00 + m11 - m22
    k[..., 2, 2] = 1 - m00 - m11 + m22
    k[..., 3, 3] = 1 + m00 + m11 + m22
    k[..., 0, 1] = k[..., 1, 0] = m01 + m10
    k[..., 0, 2] = k[..., 2, 0] = m02 + m20
    k[..., 1, 2] = k[..., 2, 1] = m12 + m21
    k[..., 0, 3] = k[..., 3, 0] = m21 - m12
    k[..., 1, 3] = k[..., 3, 1] = m02 - m20
    k[..., 2, 3] = k[..., 3, 2] = m10 - m01
    d = np.einsum("...ii->...i", k)
    i = np.argmax(d, axis=-1)
    row = np.take_along_axis(k, i[..., None, None], axis=-2)[..., 0, :]
    q = row / np.sqrt(np.take_along_axis(d, i[..., None], axis=-1))
    q *= np.where(q[..., 3:4] < 0, -1.0, 1.0)
    return _unit(q)


def perpendicular(t: F64) -> F64:
    """Some unit vector perpendicular to each unit vector in t (…, 3)."""
    axis = np.zeros_like(t)
    idx = np.argmin(np.abs(t), axis=-1)
    np.put_along_axis(axis, idx[..., None], 1.0, axis=-1)
    return _unit(cross3(t, axis))


def up_normal(t: F64, up: F64) -> tuple[F64, F64]:
    """Normal from projecting `up` off the tangent, and |t × up| (0 where they are parallel)."""
    n = up - dot3(up, t)[..., None] * t
    c = cross3(t, up)
    return _unit(n), np.sqrt(dot3(c, c))


def _pull_weight(s: F64) -> F64:
    x = np.minimum(np.maximum((s - UP_PULL_LO) / (UP_PULL_HI - UP_PULL_LO), 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def _rotate_about(v: F64, axis: F64, angle: F64) -> F64:
    """Rodrigues rotation of v about unit axis by angle (all batched)."""
    c = np.cos(angle)[..., None]
    s = np.sin(angle)[..., None]
    return v * c + cross3(axis, v) * s + axis * dot3(axis, v)[..., None] * (1 - c)


def _pull_towards(r: F64, target: F64, t: F64, w: F64) -> F64:
    """Rotate normal r about tangent t by fraction w of the signed angle to target."""
    ang = np.arctan2(dot3(cross3(r, target), t), dot3(r, target))
    return _rotate_about(r, t, w * ang)


def path_normals(points: F64, tangents: F64, up: F64) -> F64:
    """Normals along sampled paths: (O, G, 3) points/unit tangents, up (O, 3) → normals (O, G, 3).

    Double-reflection RMF from sample to sample, pulled onto the up vector where the
    tangent is far from it. Sequential over G, vectorised over objects.
    """
    G = points.shape[1]
    r = np.empty_like(points)
    t0 = tangents[:, 0]
    n0, s0 = up_normal(t0, up)
    r0 = np.where((s0 > 1e-9)[:, None], n0, perpendicular(t0))
    r[:, 0] = r0
    for i in range(G - 1):
        ri = r[:, i]
        v1 = points[:, i + 1] - points[:, i]
        c1 = np.sum(v1 * v1, axis=-1, keepdims=True)
        ok1 = c1 > 1e-30
        c1s = np.where(ok1, c1, 1.0)
        rl = np.where(ok1, ri - (2.0 / c1s) * np.sum(v1 * ri, -1, keepdims=True) * v1, ri)
        tl = np.where(ok1, tangents[:, i] - (2.0 / c1s) * np.sum(v1 * tangents[:, i], -1,
                                                                 keepdims=True) * v1,
                      tangents[:, i])
        t1 = tangents[:, i + 1]
        v2 = t1 - tl
        c2 = np.sum(v2 * v2, axis=-1, keepdims=True)
        ok2 = c2 > 1e-30
        rn = np.where(ok2, rl - (2.0 / np.where(ok2, c2, 1.0)) * np.sum(v2 * rl, -1,
                                                                        keepdims=True) * v2, rl)
        rn = rn - np.sum(rn * t1, -1, keepdims=True) * t1
        rn = _unit(rn)
        target, s = up_normal(t1, up)
        rn = _unit(_pull_towards(rn, target, t1, _pull_weight(s)))
        r[:, i + 1] = rn
    return r


def path_frame(tangent: F64, normal_guess: F64, up: F64) -> F64:
    """Quaternions from exact unit tangents and interpolated table normals.

    The normal is re-orthogonalised against the exact tangent and gets the same pull
    towards `up` as the table (so where the tangent is far from `up` the model's top is
    exactly in the plane of tangent and up, between table samples too).
    """
    n = normal_guess - dot3(normal_guess, tangent)[..., None] * tangent
    ln = np.sqrt(dot3(n, n))[..., None]
    bad = ln <= 1e-9
    n = n / np.where(bad, 1.0, ln)
    if bad.any():
        n = np.where(bad, perpendicular(tangent), n)
    target, s = up_normal(tangent, up)
    w = _pull_weight(s)
    if np.all(w == 1.0):  # the common case: nowhere near vertical, the top is simply up
        n = target
    elif np.any(w > 0.0):
        n = _unit(_pull_towards(n, target, tangent, w))
    return frame_quat(tangent, n)


def look_at_frame(forward: F64, up: F64) -> F64:
    """Quaternions pointing +x along `forward` (unit) with +y as close to `up` as possible."""
    n, s = up_normal(forward, up)
    n = np.where((s > 1e-9)[..., None], n, perpendicular(forward))
    return frame_quat(forward, n)


def check_unit_quaternions(q: F64, what: str = "quaternions") -> F64:
    """Reject zero / non-finite quaternions; return them normalised."""
    q = np.asarray(q, dtype=np.float64)
    if q.shape[-1:] != (4,):
        raise QuaternionError(f"{what} must have 4 components (x, y, z, w), got shape {q.shape}")
    n = np.linalg.norm(q, axis=-1)
    if not np.isfinite(q).all() or np.any(n < 1e-12):
        raise QuaternionError(f"{what} must be finite and non-zero")
    return q / n[..., None]
