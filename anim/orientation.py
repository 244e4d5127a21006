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

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from anim.errors import QuaternionError
from anim.quaternion import (
    slerp,
    slerp_along,
    squad_at,
    squad_controls,
    squad_ends,
    squad_eval,
)

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]

__all__ = [
    "check_unit_quaternions",
    "fill_tangents",
    "frame_quat",
    "look_at_frame",
    "matrix_to_quat",
    "path_frame",
    "path_normals",
    "rmf_detail_along",
    "rmf_needs_detail",
    "rmf_normals",
    "rmf_table",
    "slerp",
    "slerp_along",
    "squad_at",
    "squad_controls",
    "squad_ends",
    "squad_eval",
]

# Pull of the path frame towards the up vector, by |tangent × up|: none below LO, full above HI.
UP_PULL_LO = 0.15
UP_PULL_HI = 0.5
# The pull is this many steps of (1 − w) per unit of u (the table density it was tuned at).
PULL_STEPS_PER_UNIT = 32.0
RMF_CHUNK = 65_536  # frame-table samples per vectorised pass (bounded working memory)
RMF_COARSE_TURN = 0.05  # radians of tangent turn per coarse table step before refining



def cross3(a: F64, b: F64) -> F64:
    """Cross product of (…, 3) arrays (np.cross without its axis bookkeeping: hot path)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def dot3(a: F64, b: F64) -> F64:
    """Row-wise dot product of (…, 3) arrays, summed left to right (one product of the
    whole rows, then its columns: fewer calls, and faster for long arrays too)."""
    p = a * b
    return p[..., 0] + p[..., 1] + p[..., 2]


def _unit(v: F64) -> F64:
    """Rows (…, 3) or (…, 4) scaled to length 1 (zero rows stay zero); column sums, not a
    reduction over the short last axis (numpy loops per row there)."""
    sq = v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1] + v[..., 2] * v[..., 2]
    if v.shape[-1] == 4:
        sq = sq + v[..., 3] * v[..., 3]
    n = np.sqrt(sq)[..., None]
    return v / np.where(n > 0, n, 1.0)


def matrix_to_quat(m: F64) -> F64:
    """Rotation matrices (…, 3, 3) (column-vector convention) → unit quaternions (…, 4), w ≥ 0."""
    m = np.asarray(m, dtype=np.float64)
    return _quat_from_matrix(m.reshape(-1, 9)).reshape((*m.shape[:-2], 4))


def frame_quat(forward: F64, normal: F64) -> F64:
    """Quaternion taking local +x to `forward` and local +y to `normal` (⊥ forward, unit).

    The rotation whose matrix has columns (forward, normal, forward × normal); this runs for
    every path-following object every frame, so the columns are written straight into one
    (M, 3, 3) array.
    """
    shape = forward.shape if forward.shape == normal.shape else np.broadcast_shapes(
        forward.shape, normal.shape)
    m = np.empty((*shape[:-1], 3, 3))
    m[..., 0] = forward
    m[..., 1] = normal
    m[..., 2] = cross3(forward, normal)
    return _quat_from_matrix(m.reshape(-1, 9)).reshape((*shape[:-1], 4))


# Shepperd's K = 4·q·qᵀ, as 10 distinct entries: the diagonal (x, y, z, w), then the
# off-diagonal xy, xz, yz, xw, yw, zw. Row-major matrix entries m_ij sit at 3i + j.
_K_DIAG_SIGNS = np.array([[1.0, -1.0, -1.0, 1.0],  # times m00, m11, m22 (after 1 +)
                          [-1.0, 1.0, -1.0, 1.0],
                          [-1.0, -1.0, 1.0, 1.0]])
_K_OFF_A = np.array([1, 2, 5, 7, 2, 3])  # m01 m02 m12 m21 m02 m10
_K_OFF_B = np.array([3, 6, 7, 5, 6, 1])  # m10 m20 m21 m12 m20 m01
_K_OFF_SIGNS = np.array([1.0, 1.0, 1.0, -1.0, -1.0, -1.0])  # a + (−1)·b is a − b exactly
_K_ROWS = np.array([[0, 4, 5, 7], [4, 1, 6, 8], [5, 6, 2, 9], [7, 8, 9, 3]])  # row i of K


def _quat_from_matrix(flat: F64) -> F64:
    """Unit quaternions (M, 4), w ≥ 0, of rotation matrices given row-major as (M, 9).

    Shepperd's method: 4·q·qᵀ = K; take the row of K with the largest diagonal entry, so
    the division is always by a number ≥ 1 (accurate for every rotation). K's entries are
    formed once each, as columns of one array, and the row is one gather.
    """
    s = _K_DIAG_SIGNS
    k = np.empty((flat.shape[0], 10))
    k[:, :4] = ((1.0 + flat[:, 0:1] * s[0]) + flat[:, 4:5] * s[1]) + flat[:, 8:9] * s[2]
    k[:, 4:] = flat[:, _K_OFF_A] + flat[:, _K_OFF_B] * _K_OFF_SIGNS
    i = np.argmax(k[:, :4], axis=1)
    at = np.arange(0, 10 * flat.shape[0], 10)  # row starts in k, flat
    kf = k.reshape(-1)
    q = kf.take(at[:, None] + _K_ROWS[i]) / np.sqrt(kf.take(at + i))[:, None]
    q *= np.where(q[:, 3:4] < 0, -1.0, 1.0)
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

    `rmf_normals` per object (each object's table is its own, whatever it is stacked with).
    """
    return np.stack([rmf_normals(points[o], tangents[o], up[o]) for o in range(points.shape[0])])


def _reflect(v: F64, axis: F64, c: F64) -> F64:
    """Reflect rows of v in the planes normal to rows of axis (|axis|² = c; c ≈ 0: unchanged)."""
    ok = c > 1e-30
    k = np.where(ok, 2.0 / np.where(ok, c, 1.0), 0.0)
    return v - (k * dot3(axis, v))[:, None] * axis


def rmf_normals(points: F64, tangents: F64, up: F64, du: F64 | None = None) -> F64:
    """Rotation-minimising normals (G, 3) along one sampled path (G, 3), pulled onto `up`.

    Each sample has a reference normal (up projected off the tangent; any perpendicular
    where the tangent is parallel to up) and the frame is stored as an angle φ from it.
    The double-reflection step (Wang et al. 2008) carries sample i's reference to sample
    i + 1 for all samples at once, which gives the angle δ_i by which the reference turns;
    then φ_{i+1} = (1 − w_{i+1})^(e/2) · wrap((1 − w_i)^(e/2) · φ_i + δ_i), w the pull
    towards up (0 near vertical, 1 far from it) — a scalar recurrence, run as a tight float
    loop. The exponent e = PULL_STEPS_PER_UNIT · Δu makes the pull a rate per unit of the
    curve parameter (`du`: the parameter steps between samples), and splitting it around the
    transport makes the frames converge at second order as the sampling is refined; without
    `du` every step pulls once (e = 1).
    """
    g = points.shape[0]
    steps = (np.ones(max(g - 1, 0)) if du is None else
             PULL_STEPS_PER_UNIT * np.asarray(du, dtype=np.float64))
    return _rmf_over(lambda z: points[z], lambda z: tangents[z], g, steps, up)


CurveFn = Callable[[F64], F64]  # u (G,) → (G, 3): a curve's points or derivatives


def _chunks(g: int) -> list[slice]:
    """Runs of RMF_CHUNK + 1 samples, each sharing its first with the last one's end."""
    return [slice(a, min(a + RMF_CHUNK, g - 1) + 1) for a in range(0, max(g - 1, 1), RMF_CHUNK)]


def rmf_table(position: CurveFn, derivative: CurveFn, u: F64, up: F64) -> tuple[F64, F64]:
    """`rmf_normals` along a curve at parameters u (G,), and the unit tangents (both (G, 3)):
    the curve is evaluated a chunk at a time, so memory is the table plus one chunk (a long
    track's frame table holds millions of samples). Zero-length derivatives borrow the
    nearest valid tangent in their chunk."""
    g = u.shape[0]
    tan = np.empty((g, 3))

    def tangents_at(z: slice) -> F64:
        tan[z] = fill_tangents(np.asarray(derivative(u[z]), dtype=np.float64))
        return tan[z]

    nrm = _rmf_over(lambda z: np.asarray(position(u[z]), dtype=np.float64), tangents_at, g,
                    PULL_STEPS_PER_UNIT * np.diff(u), up)
    return nrm, tan


def _rmf_over(points_at: Callable[[slice], F64], tangents_at: Callable[[slice], F64], g: int,
              steps: F64, up: F64) -> F64:
    """The rotation-minimising pass over g samples in chunks (memory O(chunk)), each
    chunk's points and unit tangents given by the callables; the angle carries across."""
    out = np.empty((g, 3))
    phi = 0.0
    for z in _chunks(g):
        out[z], phi = _rmf_chunk(points_at(z), tangents_at(z), up, steps[z.start : z.stop - 1],
                                 phi)
    return out


def rmf_detail_along(derivative: CurveFn, u: F64, up: F64) -> NDArray[np.bool_]:
    """`rmf_needs_detail` of a curve's tangents at u (G,), a chunk at a time."""
    out = np.empty(max(u.shape[0] - 1, 0), dtype=bool)
    for z in _chunks(u.shape[0]):
        tan = fill_tangents(np.asarray(derivative(u[z]), dtype=np.float64))
        out[z.start : z.stop - 1] = rmf_needs_detail(tan, up)
    return out


def _rmf_chunk(points: F64, tangents: F64, up: F64, steps: F64, phi0: float
               ) -> tuple[F64, float]:
    """rmf_normals on consecutive samples, the first at angle phi0; returns the last angle.

    Only the live steps are transported: a step whose end is fully pulled (w = 1) resets the
    angle to 0 whatever came before, so far from vertical there is nothing to carry.
    """
    g = points.shape[0]
    ref, sin_up = up_normal(tangents, up)
    along = np.flatnonzero(sin_up <= 1e-9)  # tangent parallel to up: any perpendicular
    if along.size:
        ref[along] = perpendicular(tangents[along])
    side = cross3(tangents, ref)
    if g < 2:
        return _unit(math.cos(phi0) * ref + math.sin(phi0) * side), phi0
    keep_w = 1.0 - _pull_weight(sin_up)
    # Strang splitting: half the step's pull at its start, the transport, half at its end
    # (second order in the sampling); w = 1 still resets to up exactly (0 ** x = 0).
    keep_all = keep_w[1:] ** (0.5 * steps)
    live = np.flatnonzero(keep_all != 0.0)
    phi = np.zeros(g)
    phi[0] = phi0
    if live.size:
        phi[live + 1] = _transport(points, tangents, ref, side, live,
                                   keep_w[live] ** (0.5 * steps[live]), keep_all[live], phi)
    # ref and side are orthonormal: cos φ·ref + sin φ·side is unit (to rounding, which
    # path_frame's re-orthogonalisation absorbs); where φ = 0 it is ref itself
    turned = np.flatnonzero(phi)
    out = ref
    out[turned] = (np.cos(phi[turned])[:, None] * ref[turned]
                   + np.sin(phi[turned])[:, None] * side[turned])
    return out, float(phi[-1])


def _transport(points: F64, tangents: F64, ref: F64, side: F64, live: I64, before: F64,
               keep: F64, phi: F64) -> F64:
    """Angles at the ends of the live steps i → i + 1 (ascending `live`): the reference's turn
    δ_i by double reflection, then the scalar recurrence φ_{i+1} = keep_i · wrap(before_i ·
    φ_i + δ_i), with φ_i = phi[i] where step i − 1 is not live (0 after a reset, or phi0)."""
    nxt = live + 1
    v1 = points[nxt] - points[live]
    c1 = dot3(v1, v1)
    rl = _reflect(ref[live], v1, c1)
    tl = _reflect(tangents[live], v1, c1)
    v2 = tangents[nxt] - tl
    rn = _reflect(rl, v2, dot3(v2, v2))
    delta = np.arctan2(dot3(rn, side[nxt]), dot3(rn, ref[nxt]))
    # a step that follows a dead one starts from its stored angle: fold it into δ (and
    # carry nothing), so the loop below has no branch
    fresh = np.concatenate([[True], live[1:] != nxt[:-1]])
    delta = np.where(fresh, delta + before * phi[live], delta)
    carry = np.where(fresh, 0.0, before)
    out = []
    pi, tau = math.pi, 2.0 * math.pi
    x = 0.0
    for k, b, d in zip(keep.tolist(), carry.tolist(), delta.tolist(), strict=True):
        x = k * ((b * x + d + pi) % tau - pi)
        out.append(x)
    return np.array(out)


def rmf_needs_detail(tangents: F64, up: F64) -> NDArray[np.bool_]:
    """Per step between samples (G − 1,): True where the frame table needs fine sampling —
    the pull towards up is partial (0 < w < 1) at either end, or the tangent turns by more
    than RMF_COARSE_TURN radians (elsewhere the coarse table is exact or 4th-order)."""
    w = _pull_weight(up_normal(tangents, up)[1])
    partial = (w > 0.0) & (w < 1.0)
    free = w < 1.0  # a fully pulled frame (w = 1 at both ends) is up itself: no transport
    turn = np.arccos(np.clip(dot3(tangents[1:], tangents[:-1]), -1.0, 1.0))
    return partial[1:] | partial[:-1] | ((turn > RMF_COARSE_TURN) & (free[1:] | free[:-1]))


def fill_tangents(d: F64) -> F64:
    """Unit tangents (G, 3) from derivatives; zero-length ones borrow the nearest valid one."""
    ln = np.sqrt(dot3(d, d))
    ok = ln > 1e-12
    if ok.all():
        return d / ln[:, None]
    if not ok.any():
        return np.tile([1.0, 0.0, 0.0], (d.shape[0], 1))
    good = np.flatnonzero(ok)
    near = good[np.minimum(np.searchsorted(good, np.arange(d.shape[0])), good.size - 1)]
    return d[near] / ln[near][:, None]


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
    w = _pull_weight(s)[..., None]
    # Far from vertical (w = 1) the top is simply up; per sample, so a sample's frame does
    # not depend on the others evaluated with it.
    part = (w > 0.0) & (w < 1.0)
    if part.any():
        n = np.where(part, _unit(_pull_towards(n, target, tangent, w[..., 0])), n)
    n = np.where(w == 1.0, target, n)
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
