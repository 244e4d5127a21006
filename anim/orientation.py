"""Orientation of a moving object: quaternion keys (slerp / squad) or frames from the path.

Model space convention (shared with viewer/mesh.py): the object's nose is local +x and its
top is local +y. Quaternions are (x, y, z, w), unit. All functions are batched: leading axes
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

F64 = NDArray[np.float64]

_NLERP_COS = 0.9995  # above this cosine slerp falls back to normalised lerp
# Pull of the path frame towards the up vector, by |tangent × up|: none below LO, full above HI.
UP_PULL_LO = 0.15
UP_PULL_HI = 0.5


def _unit(v: F64, axis: int = -1) -> F64:
    n = np.linalg.norm(v, axis=axis, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def qmul(a: F64, b: F64) -> F64:
    """Hamilton product of (…, 4) arrays in (x, y, z, w) order."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def qconj(q: F64) -> F64:
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def qlog(q: F64) -> F64:
    """Log of unit quaternions: (…, 3) rotation vector halves (axis · angle/2)."""
    v = q[..., :3]
    s = np.linalg.norm(v, axis=-1)
    ang = np.arctan2(s, q[..., 3])
    scale = np.where(s > 1e-12, ang / np.where(s > 1e-12, s, 1.0), 1.0)
    return v * scale[..., None]


def qexp(v: F64) -> F64:
    """Exp of pure quaternions (…, 3) → unit quaternions (…, 4)."""
    a = np.linalg.norm(v, axis=-1)
    sinc = np.where(a > 1e-12, np.sin(a) / np.where(a > 1e-12, a, 1.0), 1.0)
    return np.concatenate([v * sinc[..., None], np.cos(a)[..., None]], axis=-1)


def slerp(q0: F64, q1: F64, h: F64, shortest: bool = True) -> F64:
    """Spherical linear interpolation of (…, 4) quaternions at fractions h (…).

    Takes the shorter arc (negates q1 when q0·q1 < 0) unless `shortest` is False; falls
    back to normalised lerp for tiny angles; always returns unit quaternions.
    """
    d = np.sum(q0 * q1, axis=-1)
    if shortest:
        sign = np.where(d < 0, -1.0, 1.0)
        q1 = q1 * sign[..., None]
        d = d * sign
    d = np.clip(d, -1.0, 1.0)
    theta = np.arccos(d)
    st = np.sin(theta)
    small = (d > _NLERP_COS) | (st < 1e-9)
    safe = np.where(small, 1.0, st)
    h = np.asarray(h, dtype=np.float64)
    w0 = np.where(small, 1.0 - h, np.sin((1.0 - h) * theta) / safe)
    w1 = np.where(small, h, np.sin(h * theta) / safe)
    out = w0[..., None] * q0 + w1[..., None] * q1
    return _unit(out)


def align_hemisphere(keys: F64) -> F64:
    """Negate keys so each is in the same hemisphere as the previous (q and −q are one rotation)."""
    q = np.array(keys, dtype=np.float64)
    for i in range(1, q.shape[0]):
        if np.dot(q[i - 1], q[i]) < 0:
            q[i] = -q[i]
    return q


def squad_controls(keys: F64) -> tuple[F64, F64]:
    """Hemisphere-aligned keys and Shoemake's inner quadrangle points a_i (ends: a = q)."""
    q = align_hemisphere(keys)
    a = q.copy()
    if q.shape[0] > 2:
        qi = q[1:-1]
        inv = qconj(qi)
        l1 = qlog(qmul(inv, q[2:]))
        l0 = qlog(qmul(inv, q[:-2]))
        a[1:-1] = _unit(qmul(qi, qexp(-(l1 + l0) / 4.0)))
    return q, a


def squad_eval(q0: F64, q1: F64, a0: F64, a1: F64, h: F64) -> F64:
    """Shoemake's squad on one interval: slerp(slerp(q0,q1,h), slerp(a0,a1,h), 2h(1−h))."""
    outer = slerp(q0, q1, h, shortest=False)
    inner = slerp(a0, a1, h, shortest=False)
    return slerp(outer, inner, 2.0 * h * (1.0 - h), shortest=False)


def matrix_to_quat(m: F64) -> F64:
    """Rotation matrices (…, 3, 3) (column-vector convention) → unit quaternions (…, 4)."""
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    tr = m00 + m11 + m22
    out = np.empty((*m.shape[:-2], 4))
    c0 = tr > 0
    c1 = ~c0 & (m00 >= m11) & (m00 >= m22)
    c2 = ~c0 & ~c1 & (m11 >= m22)
    c3 = ~c0 & ~c1 & ~c2
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.sqrt(np.maximum(tr + 1.0, 0.0)) * 2
        out0 = np.stack([(m[..., 2, 1] - m[..., 1, 2]) / s, (m[..., 0, 2] - m[..., 2, 0]) / s,
                         (m[..., 1, 0] - m[..., 0, 1]) / s, 0.25 * s], axis=-1)
        s = np.sqrt(np.maximum(1.0 + m00 - m11 - m22, 0.0)) * 2
        out1 = np.stack([0.25 * s, (m[..., 0, 1] + m[..., 1, 0]) / s,
                         (m[..., 0, 2] + m[..., 2, 0]) / s, (m[..., 2, 1] - m[..., 1, 2]) / s],
                        axis=-1)
        s = np.sqrt(np.maximum(1.0 + m11 - m00 - m22, 0.0)) * 2
        out2 = np.stack([(m[..., 0, 1] + m[..., 1, 0]) / s, 0.25 * s,
                         (m[..., 1, 2] + m[..., 2, 1]) / s, (m[..., 0, 2] - m[..., 2, 0]) / s],
                        axis=-1)
        s = np.sqrt(np.maximum(1.0 + m22 - m00 - m11, 0.0)) * 2
        out3 = np.stack([(m[..., 0, 2] + m[..., 2, 0]) / s, (m[..., 1, 2] + m[..., 2, 1]) / s,
                         0.25 * s, (m[..., 1, 0] - m[..., 0, 1]) / s], axis=-1)
    out = np.where(c0[..., None], out0, out)
    out = np.where(c1[..., None], out1, out)
    out = np.where(c2[..., None], out2, out)
    out = np.where(c3[..., None], out3, out)
    # Canonical sign (w >= 0) so equal rotations give equal quaternions.
    out = out * np.where(out[..., 3:4] < 0, -1.0, 1.0)
    return _unit(out)


def frame_quat(forward: F64, normal: F64) -> F64:
    """Quaternion taking local +x to `forward` and local +y to `normal` (⊥ forward, unit)."""
    side = np.cross(forward, normal)
    m = np.stack([forward, normal, side], axis=-1)
    return matrix_to_quat(m)


def perpendicular(t: F64) -> F64:
    """Some unit vector perpendicular to each unit vector in t (…, 3)."""
    axis = np.zeros_like(t)
    idx = np.argmin(np.abs(t), axis=-1)
    np.put_along_axis(axis, idx[..., None], 1.0, axis=-1)
    return _unit(np.cross(t, axis))


def up_normal(t: F64, up: F64) -> tuple[F64, F64]:
    """Normal from projecting `up` off the tangent, and |t × up| (0 where they are parallel)."""
    n = up - np.sum(up * t, axis=-1, keepdims=True) * t
    s = np.linalg.norm(np.cross(t, up), axis=-1)
    return _unit(n), s


def _pull_weight(s: F64) -> F64:
    x = np.clip((s - UP_PULL_LO) / (UP_PULL_HI - UP_PULL_LO), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _rotate_about(v: F64, axis: F64, angle: F64) -> F64:
    """Rodrigues rotation of v about unit axis by angle (all batched)."""
    c = np.cos(angle)[..., None]
    s = np.sin(angle)[..., None]
    return v * c + np.cross(axis, v) * s + axis * np.sum(axis * v, axis=-1, keepdims=True) * (1 - c)


def _pull_towards(r: F64, target: F64, t: F64, w: F64) -> F64:
    """Rotate normal r about tangent t by fraction w of the signed angle to target."""
    ang = np.arctan2(np.sum(np.cross(r, target) * t, axis=-1), np.sum(r * target, axis=-1))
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


def path_frame(tangent: F64, normal_guess: F64) -> F64:
    """Quaternions from exact unit tangents and interpolated table normals (re-orthogonalised)."""
    n = normal_guess - np.sum(normal_guess * tangent, -1, keepdims=True) * tangent
    ln = np.linalg.norm(n, axis=-1, keepdims=True)
    n = np.where(ln > 1e-9, n / np.where(ln > 1e-9, ln, 1.0), perpendicular(tangent))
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
