"""Unit quaternions (x, y, z, w) for orientation keys: algebra, conversions, slerp and squad.

Order (x, y, z, w) as in pyrr and glTF. Every function is vectorised over leading axes and
broadcasts like numpy: a (..., 4) array is a stack of quaternions, (..., 3) of vectors.
`multiply(a, b)` is the Hamilton product, so `to_matrix(multiply(a, b)) ==
to_matrix(a) @ to_matrix(b)`: rotate by b first, then by a.

slerp and squad are written here (not taken from pyrr, whose slerp neither negates
consistently in its lerp branch nor renormalises). slerp takes θ from atan2 (accurate at
every angle) and its weights as sin(uθ)/sin θ, which is exact for every θ > 0, so there is
no lerp fallback for small angles; the result is renormalised anyway. The same `squad_eval`
serves the batched per-frame path (anim.engine), so there is one slerp in the project.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim._validate import _as_float_array, _check_finite
from anim.errors import QuaternionError

F64 = NDArray[np.float64]

__all__ = [
    "angle_between",
    "angular_velocity",
    "conjugate",
    "exp",
    "from_axis_angle",
    "from_euler",
    "identity",
    "inverse",
    "log",
    "multiply",
    "normalize",
    "rotate",
    "slerp",
    "slerp_along",
    "slerp_arc",
    "slerp_keys",
    "squad",
    "squad_at",
    "squad_controls",
    "squad_controls_many",
    "squad_derivative",
    "squad_ends",
    "squad_eval",
    "to_axis_angle",
    "to_matrix",
]

_ZERO_NORM = 1e-12  # below this a quaternion or axis is treated as zero (cannot be a rotation)


# --------------------------------------------------------------------------- input checks


def _as_array(value: Any, last: int, what: str) -> F64:
    """Finite float64 array whose last axis has length `last`, or one QuaternionError."""
    arr = _as_float_array(value, what, QuaternionError)
    if arr.ndim == 0 or arr.shape[-1] != last:
        raise QuaternionError(
            f"{what} must have shape (..., {last})"
            + (" as (x, y, z, w)" if last == 4 else "")
            + f", got shape {arr.shape}"
        )
    _check_finite(arr, what, QuaternionError)
    return arr


def _as_param(value: Any, what: str) -> F64:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise QuaternionError(f"{what} must be a number or an array of numbers") from None
    _check_finite(arr, what, QuaternionError)
    return arr


def _norm(q: F64) -> F64:
    return np.sqrt(np.sum(q * q, axis=-1))


def _unit(q: F64, what: str = "quaternion") -> F64:
    n = _norm(q)
    if np.any(n <= _ZERO_NORM):
        idx = np.argwhere(np.atleast_1d(n) <= _ZERO_NORM)[0]
        where = f" at index {tuple(int(i) for i in idx)}" if q.ndim > 1 else ""
        raise QuaternionError(
            f"{what}{where} is zero (norm {float(np.atleast_1d(n)[tuple(idx)]):.3g}); a rotation "
            "needs a non-zero (x, y, z, w), e.g. (0, 0, 0, 1) for no rotation"
        )
    return q / n[..., None]


# --------------------------------------------------------------------------- algebra


def identity() -> F64:
    """The identity rotation (0, 0, 0, 1)."""
    return np.array([0.0, 0.0, 0.0, 1.0])


def normalize(q: ArrayLike) -> F64:
    """q/|q|; a zero (or non-finite) quaternion raises QuaternionError."""
    return _unit(_as_array(q, 4, "quaternion"))


def multiply(a: ArrayLike, b: ArrayLike) -> F64:
    """Hamilton product a·b (rotation b, then a); broadcasts over leading axes."""
    qa = _as_array(a, 4, "quaternion a")
    qb = _as_array(b, 4, "quaternion b")
    return _mul(qa, qb)


def _mul(a: F64, b: F64) -> F64:
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


_CONJ = np.array([-1.0, -1.0, -1.0, 1.0])


def conjugate(q: ArrayLike) -> F64:
    """(−x, −y, −z, w): the inverse rotation of a unit quaternion."""
    return _as_array(q, 4, "quaternion") * _CONJ


def inverse(q: ArrayLike) -> F64:
    """q⁻¹ = q*/|q|² (zero raises), so multiply(q, inverse(q)) is the identity."""
    arr = _as_array(q, 4, "quaternion")
    _unit(arr)  # zero check
    return arr * _CONJ / np.sum(arr * arr, axis=-1)[..., None]


def log(q: ArrayLike) -> F64:
    """Log of the unit quaternion q/|q|: the (..., 3) vector axis·(angle/2).

    exp(log(q)) == q/|q|; the angle comes from atan2, accurate near 0 and π.
    """
    return _log(_unit(_as_array(q, 4, "quaternion")))


def _log(q: F64) -> F64:
    v = q[..., :3]
    w = q[..., 3]
    # |v| as m·|v/m| (m the largest |component|): squaring a component below ~1e-154 would
    # underflow and lose the direction that matters near a full turn (w ≈ −1)
    m = np.max(np.abs(v), axis=-1)
    vm = v / np.where(m > 0.0, m, 1.0)[..., None]
    sm = _norm(vm)  # in [1, √3] where v ≠ 0
    half = np.arctan2(m * sm, w)
    # axis·half: as v/sinc(half/π) near half = 0 (|v| = sin(half) for unit q), as the unit
    # direction times half near π
    near_zero = v / np.sinc(half / np.pi)[..., None]
    near_pi = vm * (half / np.where(sm > 0.0, sm, 1.0))[..., None]
    out = np.where((w >= 0.0)[..., None], near_zero, near_pi)
    # q = −1 (a full turn): log is π·n for any unit n; pick n = x so exp(log(q)) == q
    minus_one = (m == 0.0) & (w < 0.0)
    return np.where(minus_one[..., None], np.array([np.pi, 0.0, 0.0]), out)


def exp(v: ArrayLike) -> F64:
    """Exp of the pure quaternion (v, 0), v (..., 3): (sin|v|·v/|v|, cos|v|), a unit quaternion."""
    return _exp(_as_array(v, 3, "rotation vector"))


def _exp(v: F64) -> F64:
    a = _norm(v)
    return np.concatenate([v * np.sinc(a / np.pi)[..., None], np.cos(a)[..., None]], axis=-1)


# --------------------------------------------------------------------------- conversions


def from_axis_angle(axis: ArrayLike, radians: ArrayLike) -> F64:
    """Rotation by `radians` about `axis` (right-handed; the axis is normalised, zero raises)."""
    ax = _as_array(axis, 3, "rotation axis")
    n = _norm(ax)
    if np.any(n <= _ZERO_NORM):
        raise QuaternionError("rotation axis is zero; give a non-zero direction like (0, 0, 1)")
    ang = _as_param(radians, "rotation angle")
    half = 0.5 * ang
    shape = np.broadcast_shapes(n.shape, half.shape)
    vec = np.broadcast_to(ax / n[..., None], (*shape, 3)) * np.sin(half)[..., None]
    w = np.broadcast_to(np.cos(half), shape)[..., None]
    return np.concatenate([vec, w], axis=-1)


def to_axis_angle(q: ArrayLike) -> tuple[F64, F64]:
    """(unit axis (..., 3), angle in [0, π]) of q; the axis is (1, 0, 0) for no rotation."""
    u = _unit(_as_array(q, 4, "quaternion"))
    u = np.where((u[..., 3] < 0)[..., None], -u, u)
    v = u[..., :3]
    s = _norm(v)
    angle = 2.0 * np.arctan2(s, u[..., 3])
    safe = np.where(s > 0, s, 1.0)[..., None]
    axis = np.where((s > 0)[..., None], v / safe, np.array([1.0, 0.0, 0.0]))
    return axis, angle


_AXES = {"x": 0, "y": 1, "z": 2}


def from_euler(degrees: ArrayLike, order: str = "XYZ") -> F64:
    """Rotation from three Euler angles in degrees, scipy's convention for `order`.

    Upper case ("XYZ", "ZYX", "ZXZ", ...) is intrinsic: rotate about X, then about the new
    Y, then the new Z, i.e. R = Rx(a)·Ry(b)·Rz(c). Lower case ("xyz", ...) is extrinsic:
    about the fixed x, then fixed y, then fixed z, i.e. R = Rz(c)·Ry(b)·Rx(a). Angle k
    belongs to axis order[k]; consecutive axes must differ (Euler "ZXZ" and Tait-Bryan
    "XYZ" both work). `degrees` is (..., 3).
    """
    if (
        not isinstance(order, str)
        or len(order) != 3
        or not (set(order) <= set("xyz") or set(order) <= set("XYZ"))
        or order[0].lower() == order[1].lower()
        or order[1].lower() == order[2].lower()
    ):
        raise QuaternionError(
            f"Euler order {order!r} not understood: use three axis letters with no two "
            "neighbours equal, upper case for intrinsic (e.g. 'XYZ', 'ZYX', 'ZXZ') or lower "
            "case for extrinsic (e.g. 'xyz')"
        )
    ang = np.radians(_as_array(degrees, 3, "Euler angles (degrees)"))
    elementary = []
    for k, letter in enumerate(order.lower()):
        axis = np.zeros(3)
        axis[_AXES[letter]] = 1.0
        half = 0.5 * ang[..., k]
        elementary.append(
            np.concatenate([axis * np.sin(half)[..., None], np.cos(half)[..., None]], axis=-1)
        )
    q0, q1, q2 = elementary
    if order.isupper():  # intrinsic: R = R0·R1·R2
        return _mul(_mul(q0, q1), q2)
    return _mul(_mul(q2, q1), q0)  # extrinsic: R = R2·R1·R0


def to_matrix(q: ArrayLike) -> F64:
    """4×4 rotation matrix for column vectors (GL convention: p' = M @ p), from q/|q|.

    GL reads mat4 uniforms column-major, so upload `m.T.astype("f4").tobytes()`.
    pyrr's `matrix44.create_from_quaternion` returns this same array but pyrr applies
    matrices to row vectors (v @ M), which rotates the other way.
    """
    u = _unit(_as_array(q, 4, "quaternion"))
    x, y, z, w = u[..., 0], u[..., 1], u[..., 2], u[..., 3]
    m = np.zeros((*u.shape[:-1], 4, 4))
    m[..., 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    m[..., 0, 1] = 2.0 * (x * y - z * w)
    m[..., 0, 2] = 2.0 * (x * z + y * w)
    m[..., 1, 0] = 2.0 * (x * y + z * w)
    m[..., 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    m[..., 1, 2] = 2.0 * (y * z - x * w)
    m[..., 2, 0] = 2.0 * (x * z - y * w)
    m[..., 2, 1] = 2.0 * (y * z + x * w)
    m[..., 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    m[..., 3, 3] = 1.0
    return m


def rotate(q: ArrayLike, v: ArrayLike) -> F64:
    """Rotate vectors v (..., 3) by q/|q| (broadcasting): v + 2w(u×v) + 2u×(u×v)."""
    u = _unit(_as_array(q, 4, "quaternion"))
    vec = _as_array(v, 3, "vector")
    qv = u[..., :3]
    t = 2.0 * np.cross(qv, vec)
    return vec + u[..., 3:4] * t + np.cross(qv, t)


def angle_between(q0: ArrayLike, q1: ArrayLike) -> F64:
    """Rotation angle in [0, π] radians taking q0 to q1 (q and −q are the same rotation)."""
    a = _unit(_as_array(q0, 4, "quaternion q0"))
    b = _unit(_as_array(q1, 4, "quaternion q1"))
    b = np.where((np.sum(a * b, axis=-1) < 0)[..., None], -b, b)
    return 4.0 * np.arctan2(_norm(a - b), _norm(a + b))


# --------------------------------------------------------------------------- slerp


_REDUCE_MAX = 256  # rows up to which one add.reduce beats column-by-column sums


def _dot(a: F64, b: F64) -> F64:
    """Dot products of (…, 4) rows, summed left to right: numpy reduces an axis shorter
    than 8 in order, which is also the column-by-column sum used for many rows (a reduction
    costs numpy a loop per row there, and einsum's order depends on the array's size, while
    a batched evaluation must round exactly like one object alone)."""
    p = a * b
    if p.size <= 4 * _REDUCE_MAX:
        return np.add.reduce(p, axis=-1)
    return (p[..., 0] + p[..., 1]) + p[..., 2] + p[..., 3]


def _slerp(q0: F64, q1: F64, u: F64, shortest: bool) -> F64:
    """slerp of unit quaternions without input checks (squad and the per-frame path use it).

    θ comes from atan2 of |q1 − q0| and |q1 + q0| (accurate near 0 and π, unlike acos of the
    dot product); the weights sin((1−u)θ)/sin θ and sin(uθ)/sin θ are plain quotients, exact
    for every θ > 0 in floating point, and tend to 1 − u and u as θ → 0.
    """
    if shortest:
        flip = _dot(q0, q1) < 0.0
        q1 = np.where(flip[..., None], -q1, q1)
    return slerp_along(q0, q1, u, *slerp_arc(q0, q1))


def slerp_arc(q0: F64, q1: F64) -> tuple[F64, F64]:
    """θ, the 4-D angle between unit quaternions q0 and q1 (…, 4), and 1/sin θ: all slerp
    needs of its ends, so fixed ends (key intervals) compute them once."""
    dm = q1 - q0
    dp = q1 + q0
    # θ ≥ 1e-300 instead of a branch: there sin x = x exactly, so the weights are 1 − u and u
    theta = np.maximum(2.0 * np.arctan2(np.sqrt(_dot(dm, dm)), np.sqrt(_dot(dp, dp))), 1e-300)
    return theta, 1.0 / np.sin(theta)


def slerp_along(q0: F64, q1: F64, u: F64, theta: F64, inv: F64) -> F64:
    """slerp at u along the arc (θ, 1/sin θ) from q0 to q1 (`slerp_arc`): the per-frame
    form, for ends that do not move (key intervals), unit output."""
    w0 = np.sin((1.0 - u) * theta) * inv
    w1 = np.sin(u * theta) * inv
    out = w0[..., None] * q0 + w1[..., None] * q1
    return out / np.sqrt(_dot(out, out))[..., None]


def slerp(q0: ArrayLike, q1: ArrayLike, u: ArrayLike, shortest: bool = True) -> F64:
    """Spherical linear interpolation, unit output, vectorised and broadcast over u.

    q0, q1 (..., 4), u (...) → broadcast(...) + (4,); u = 0 gives q0/|q0|, u = 1 gives
    ±q1/|q1|. Takes the shorter arc (negates q1 when q0·q1 < 0) unless `shortest=False`
    (the 4-D arc as given; undefined for exactly opposite q0, q1). By default antipodal
    inputs are the same rotation, so the result is constant. u outside [0, 1]
    extrapolates along the same great circle.
    """
    a = _unit(_as_array(q0, 4, "quaternion q0"), "quaternion q0")
    b = _unit(_as_array(q1, 4, "quaternion q1"), "quaternion q1")
    uu = _as_param(u, "slerp parameter u")
    return _slerp(a, b, uu, shortest)


# --------------------------------------------------------------------------- key sequences


def _as_keys(keys: ArrayLike) -> F64:
    q = _as_array(keys, 4, "rotation keys")
    if q.ndim != 2 or q.shape[0] < 1:
        raise QuaternionError(
            f"rotation keys must have shape (N, 4) with N >= 1, got shape {q.shape}"
        )
    return _unit(q, "rotation key")


def _align(q: F64) -> F64:
    """Flip signs so every key is in the hemisphere of the one before (same rotations)."""
    return _align_runs(q, np.array([q.shape[0]], dtype=np.intp))


def _locate(n: int, u: ArrayLike) -> tuple[NDArray[np.intp], F64, bool]:
    """Segment index and local h for global u clamped to [0, n − 1]."""
    uu = _as_param(u, "rotation parameter u")
    scalar = uu.ndim == 0
    uu = np.clip(np.atleast_1d(uu), 0.0, max(n - 1, 0))
    i = np.minimum(np.floor(uu), max(n - 2, 0)).astype(np.intp)
    return i, uu - i, scalar


def _wrap(q: F64) -> F64:
    """Aligned keys (N, 4) of a closed loop → (N + 1, 4): the closing key ±q_0 appended."""
    return _close_runs(q, np.array([q.shape[0]], dtype=np.intp), np.array([True]))


def squad_controls(keys: ArrayLike, closed: bool = False) -> tuple[F64, F64]:
    """Hemisphere-aligned unit keys q and Shoemake's inner points a, both (N, 4).

    a_i = q_i·exp(−(log(q_i⁻¹q_{i+1}) + log(q_i⁻¹q_{i−1}))/4). Open: at the two ends a = q.
    `closed=True`: the keys form a loop (key 0 follows key N−1), so q and a are (N + 1, 4)
    with the closing key ±q_0 last, and a_0, a_N come from the neighbours across the seam
    (a_N = ±a_0): squad is C¹ there too, not only C⁰.
    """
    q = _as_keys(keys)
    runs = _KeyRuns(q, np.array([q.shape[0]], dtype=np.intp), np.array([bool(closed)]))
    return runs.controls()[0]


def squad_controls_many(keys: Sequence[ArrayLike], closed: Sequence[bool]
                        ) -> list[tuple[F64, F64]]:
    """`squad_controls` of many key sequences (keys[i], closed[i]) in one pass of numpy
    calls: each pair is bit for bit the one of its keys alone, as every step is per key or
    per key and its neighbours. Bad keys get the error `squad_controls` gives them."""
    def one_by_one() -> list[tuple[F64, F64]]:
        return [squad_controls(k, c) for k, c in zip(keys, closed, strict=True)]

    if not keys:
        return []
    if not all(_plain_keys(k) for k in keys):
        return one_by_one()  # a shape or type `squad_controls` refuses: its message
    try:
        unit = _as_keys(np.concatenate(keys))  # the checks and unit scaling of one run
    except QuaternionError:
        return one_by_one()  # the message names the run's own key
    n = np.array([np.shape(k)[0] for k in keys], dtype=np.intp)
    return _KeyRuns(unit, n, np.asarray(closed, dtype=bool)).controls()


def _align_runs(q: F64, n: NDArray[np.intp]) -> F64:
    """`_align` of each run of n[i] keys of q: flipped into the hemisphere of the one
    before, within its run."""
    d = np.sum(q[1:] * q[:-1], axis=-1)
    flips = np.concatenate([[0], np.cumsum(d < 0.0)])  # over all runs, then per run
    start = np.concatenate([[0], np.cumsum(n)[:-1]])
    odd = (flips - np.repeat(flips[start], n)) % 2 == 1
    return q * np.where(odd, -1.0, 1.0)[:, None]


def _close_runs(q: F64, n: NDArray[np.intp], closed: NDArray[np.bool_]) -> F64:
    """Aligned runs of n[i] keys with each closed run's closing key ±q_0 inserted after its
    last, flipped into that key's hemisphere."""
    if not closed.any():
        return q
    first = np.concatenate([[0], np.cumsum(n)[:-1]])[closed]
    last = np.cumsum(n)[closed] - 1
    flip = np.sum(q[first] * q[last], axis=-1) < 0.0
    return np.insert(q, last + 1, q[first] * np.where(flip, -1.0, 1.0)[:, None], axis=0)


def _plain_keys(k: ArrayLike) -> bool:
    """(N, 4) float keys, N ≥ 1: what the batch takes (anything else goes one by one)."""
    return isinstance(k, np.ndarray) and k.dtype == np.float64 and k.ndim == 2 \
        and k.shape[0] >= 1 and k.shape[1] == 4


class _KeyRuns:
    """Unit keys of several sequences end to end (run i has n[i] keys), hemisphere-aligned
    run by run, a closed run followed by its closing key ±q_0; with Shoemake's inner
    points (`controls`)."""

    def __init__(self, unit: F64, n: NDArray[np.intp], closed: NDArray[np.bool_]) -> None:
        self.q = _close_runs(_align_runs(unit, n), n, closed)
        self.closed = closed
        self.n = n + closed
        self.start = np.concatenate([[0], np.cumsum(self.n)[:-1]])

    def controls(self) -> list[tuple[F64, F64]]:
        """(q, a) per run, as `squad_controls` gives them."""
        q = self.q
        a = q.copy()
        rows, prev, nxt = self._neighbours()
        if rows.size:
            inv = q[rows] * _CONJ
            l_next = _log(_mul(inv, nxt))
            l_prev = _log(_mul(inv, prev))
            a[rows] = _mul(q[rows], _exp(-(l_next + l_prev) / 4.0))
        cut = self.start[1:]
        return list(zip(np.split(q, cut), np.split(a, cut), strict=True))

    def _neighbours(self) -> tuple[NDArray[np.intp], F64, F64]:
        """Rows with inner points and their neighbours: an open run's interior rows, every
        row of a closed run of 2 or more keys (across the seam: ±q_{N−1} before row 0,
        ±q_1 after row N, the sign that puts them in q_0's hemisphere)."""
        q, n, start = self.q, self.n, self.start
        run = np.repeat(np.arange(n.size), n)
        at = np.arange(q.shape[0]) - start[run]  # index within the run
        last = n[run] - 1
        closed = self.closed[run] & (n[run] >= 3)
        inner = np.where(closed, True, (at > 0) & (at < last))
        rows = np.flatnonzero(inner)
        first, end = start[run], start[run] + last
        sign = np.where(np.sum(q[end] * q[first], axis=-1) >= 0.0, 1.0, -1.0)[:, None]
        # a closed run's row 0 (after its last key N − 1) and row N (before key 1)
        prev_row = np.where(at == 0, end - 1, np.arange(q.shape[0]) - 1)
        next_row = np.where(at == last, first + 1, np.arange(q.shape[0]) + 1)
        prev = np.where((at == 0)[:, None], sign * q[np.maximum(prev_row, 0)],
                        q[np.maximum(prev_row, 0)])
        nxt = np.where((at == last)[:, None], sign * q[np.minimum(next_row, q.shape[0] - 1)],
                       q[np.minimum(next_row, q.shape[0] - 1)])
        return rows, prev[rows], nxt[rows]


def squad_eval(q0: F64, q1: F64, a0: F64, a1: F64, h: F64) -> F64:
    """Shoemake's squad on one interval: slerp(slerp(q0,q1,h), slerp(a0,a1,h), 2h(1−h))."""
    return squad_at(*squad_ends(q0, q1, a0, a1), h)


def squad_ends(q0: F64, q1: F64, a0: F64, a1: F64) -> tuple[F64, F64, F64, F64]:
    """What squad needs of intervals (…, 4) that do not move: the start and end pairs
    (2, …, 4) of the outer (q) and inner (a) slerp, and their arcs θ, 1/sin θ (2, …)."""
    start = np.stack([q0, a0])
    end = np.stack([q1, a1])
    return (start, end, *slerp_arc(start, end))


_MINUS_PLUS = np.array([-1.0, 1.0]).reshape(2, 1, 1)


def squad_at(start: F64, end: F64, theta: F64, inv: F64, h: F64) -> F64:
    """squad at h (…) from `squad_ends`: the outer and inner slerp in one pass, then the
    slerp between them at 2h(1−h) (the inner results are unit up to rounding, so only the
    result is normalised)."""
    ht = h * theta
    inner = ((np.sin(theta - ht) * inv)[..., None] * start
             + (np.sin(ht) * inv)[..., None] * end)
    q, a = inner[0], inner[1]
    d = a + _MINUS_PLUS * q  # [a − q, a + q] (a + (−1)·q is a − q exactly), no stack
    n = np.sqrt(_dot(d, d))
    arc = np.maximum(2.0 * np.arctan2(n[0], n[1]), 1e-300)  # as in slerp_arc
    inv_arc = 1.0 / np.sin(arc)  # weights → 1 − k and k as arc → 0 (no underflow)
    kt = 2.0 * h * (1.0 - h) * arc
    out = ((np.sin(arc - kt) * inv_arc)[..., None] * q
           + (np.sin(kt) * inv_arc)[..., None] * a)
    return out / np.sqrt(_dot(out, out))[..., None]


def squad(keys: ArrayLike, u: ArrayLike, closed: bool = False) -> F64:
    """C¹ rotation through N keys (Shoemake's squad), global u in [0, N − 1] (clamped).

    Key k is reached at u = k, like a curve's global parameter. Scalar u → (4,), (M,) → (M, 4).
    `closed=True` adds the segment from the last key back to the first, u in [0, N] (like a
    closed curve's domain), C¹ across that seam as well.
    """
    q, a = squad_controls(keys, closed)
    i, h, scalar = _locate(q.shape[0], u)
    if q.shape[0] == 1:
        out = np.repeat(q, h.shape[0], axis=0)
    else:
        out = squad_eval(q[i], q[i + 1], a[i], a[i + 1], h)
    return out[0] if scalar else out


def slerp_keys(keys: ArrayLike, u: ArrayLike, closed: bool = False) -> F64:
    """Piecewise slerp through N keys, global u in [0, N − 1]: C⁰ only (speed jumps at keys).

    `closed=True` adds the segment back to the first key, u in [0, N].
    """
    q = _align(_as_keys(keys))
    if closed:
        q = _wrap(q)
    i, h, scalar = _locate(q.shape[0], u)
    out = q[i] if q.shape[0] == 1 else _slerp(q[i], q[i + 1], h, shortest=False)
    return out[0] if scalar else out


# --------------------------------------------------------------------------- derivatives
# d/dh of slerp(p(h), q(h), t(h)) = p·exp(t·L), L = log(p*q), written out so squad's
# derivative is analytic. sinc forms keep every quotient finite as angles go to 0.


def _dexp(v: F64, dv: F64) -> F64:
    """Derivative of exp(v(h)) given v and dv/dh (both (..., 3))."""
    a = _norm(v)
    sa = np.sinc(a / np.pi)  # sin a / a
    n_dot = np.sum(v * dv, axis=-1)  # a·ȧ
    # d/dh [v·sin(a)/a] = dv·sin(a)/a + v·(a cos a − sin a)/a³·(a ȧ)
    # (a cos a − sin a)/a³ = −(1/3)·(1 − a²/10 + …): use the series where a is small
    big = a > 1e-4
    safe = np.where(big, a, 1.0)
    k = np.where(big, (np.cos(a) - sa) / (safe * safe), -1.0 / 3.0 + a * a / 30.0)
    dvec = dv * sa[..., None] + v * (k * n_dot)[..., None]
    dw = -sa * n_dot  # d cos a = −sin a · ȧ = −(sin a / a)(a ȧ)
    return np.concatenate([dvec, dw[..., None]], axis=-1)


def _dlog(r: F64, dr: F64) -> F64:
    """Derivative of log(r(h)) for unit r, given dr/dh (both (..., 4))."""
    rv, rw = r[..., :3], r[..., 3]
    s = _norm(rv)
    phi = np.arctan2(s, rw)
    inv_sinc = 1.0 / np.sinc(phi / np.pi)  # φ/sin φ = φ/s
    drv, drw = dr[..., :3], dr[..., 3]
    sdot_times_s = np.sum(rv * drv, axis=-1)  # s·ṡ
    # L = rv·φ/s ;  dL = drv·φ/s + rv·d(φ/s)
    # φ̇ = rw ṡ − s ṙw (unit r);  d(φ/s) = (φ̇ s − φ ṡ)/s² = (rw − φ/s)·ṡ/s − ṙw
    big = s > 1e-4
    safe = np.where(big, s, 1.0)
    # (rw − φ/s)/s² → −(1/3)·(…) as s → 0 with rw ≈ 1: series of (cos φ − φ/sin φ)/sin² φ
    k = np.where(big, (rw - inv_sinc) / (safe * safe), -2.0 / 3.0 + 0.0 * s)
    d_ratio = k * sdot_times_s - drw
    return drv * inv_sinc[..., None] + rv * d_ratio[..., None]


def _dslerp(p: F64, dp: F64, q: F64, dq: F64, t: F64, dt: F64) -> tuple[F64, F64]:
    """slerp(p, q, t) (no flipping) and its derivative for unit p, q moving with h."""
    r = _mul(p * _CONJ, q)
    dr = _mul(dp * _CONJ, q) + _mul(p * _CONJ, dq)
    big_l = _log(r)
    d_l = _dlog(r, dr)
    e = _exp(t[..., None] * big_l)
    de = _dexp(t[..., None] * big_l, dt[..., None] * big_l + t[..., None] * d_l)
    return _mul(p, e), _mul(dp, e) + _mul(p, de)


def squad_derivative(
    keys: ArrayLike, u: ArrayLike, closed: bool = False
) -> tuple[F64, F64]:
    """(squad(keys, u, closed), d squad/du), analytic; u clamped (one-sided at keys)."""
    q, a = squad_controls(keys, closed)
    i, h, scalar = _locate(q.shape[0], u)
    if q.shape[0] == 1:
        val = np.repeat(q, h.shape[0], axis=0)
        der = np.zeros_like(val)
    else:
        q0, q1, a0, a1 = q[i], q[i + 1], a[i], a[i + 1]
        zero = np.zeros_like(h)
        one = np.ones_like(h)
        outer, d_outer = _dslerp(q0, zero[..., None] * q0, q1, zero[..., None] * q1, h, one)
        inner, d_inner = _dslerp(a0, zero[..., None] * a0, a1, zero[..., None] * a1, h, one)
        val, der = _dslerp(outer, d_outer, inner, d_inner, 2.0 * h * (1.0 - h), 2.0 - 4.0 * h)
        val = val / _norm(val)[..., None]
    return (val[0], der[0]) if scalar else (val, der)


def angular_velocity(q: ArrayLike, dq: ArrayLike) -> F64:
    """World-frame angular velocity ω (..., 3) of a unit quaternion path: (0, ω) = 2·q̇·q*.

    In radians per unit of the path parameter; e.g. `angular_velocity(*squad_derivative(k, u))`.
    """
    qq = _as_array(q, 4, "quaternion")
    dd = _as_array(dq, 4, "quaternion derivative")
    return 2.0 * _mul(dd, qq * _CONJ)[..., :3]
