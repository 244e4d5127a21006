"""anim.quaternion against scipy Rotation / Slerp, closed forms and hypothesis properties."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pyrr
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation, Slerp

from anim import quaternion as Q
from anim.errors import QuaternionError


def _same_rotation(a: np.ndarray, b: np.ndarray, atol: float = 1e-12) -> None:
    """Assert a and b (..., 4) are the same rotations (q and −q are one rotation)."""
    d = np.abs(np.sum(a * b, axis=-1)) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    np.testing.assert_allclose(d, 1.0, rtol=0, atol=atol)


def _random_quats(n: int, seed: int) -> np.ndarray:
    return Rotation.random(n, random_state=seed).as_quat()  # scipy is (x, y, z, w) too


finite = st.floats(-10.0, 10.0, allow_nan=False)
quat = arrays(np.float64, 4, elements=finite).filter(lambda q: np.linalg.norm(q) > 1e-3)
unit_u = st.floats(0.0, 1.0)


# ------------------------------------------------------------------ algebra


def test_identity_and_normalize() -> None:
    assert Q.identity().tolist() == [0.0, 0.0, 0.0, 1.0]
    q = Q.normalize([0.0, 0.0, 3.0, 4.0])
    np.testing.assert_allclose(q, [0, 0, 0.6, 0.8], atol=1e-16)
    stack = Q.normalize(np.arange(1.0, 25.0).reshape(2, 3, 4))
    assert stack.shape == (2, 3, 4)
    np.testing.assert_allclose(np.linalg.norm(stack, axis=-1), 1.0, rtol=1e-15)


@given(a=quat, b=quat)
def test_multiply_composes_like_scipy_and_matrices(a: np.ndarray, b: np.ndarray) -> None:
    ab = Q.multiply(a, b)
    ref = (Rotation.from_quat(a) * Rotation.from_quat(b)).as_quat()  # b first, then a
    _same_rotation(ab, ref, atol=1e-12)
    ma, mb, mab = Q.to_matrix(a), Q.to_matrix(b), Q.to_matrix(ab)
    np.testing.assert_allclose(mab, ma @ mb, atol=1e-12)
    # Hamilton product scales norms
    np.testing.assert_allclose(
        np.linalg.norm(ab), np.linalg.norm(a) * np.linalg.norm(b), rtol=1e-12
    )


@given(q=quat)
def test_inverse_and_conjugate(q: np.ndarray) -> None:
    np.testing.assert_allclose(Q.multiply(q, Q.inverse(q)), [0, 0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(Q.multiply(Q.inverse(q), q), [0, 0, 0, 1], atol=1e-12)
    c = Q.conjugate(q)
    np.testing.assert_array_equal(c, [-q[0], -q[1], -q[2], q[3]])
    u = Q.normalize(q)
    np.testing.assert_allclose(Q.conjugate(u), Q.inverse(u), atol=1e-15)


@given(q=quat)
def test_log_exp_round_trip_and_rotvec(q: np.ndarray) -> None:
    u = Q.normalize(q)
    np.testing.assert_allclose(Q.exp(Q.log(q)), u, atol=1e-13)
    v = Q.log(u)
    assert np.linalg.norm(v) <= np.pi + 1e-12
    if u[3] > 1e-9:  # scipy's rotation vector is axis·angle with angle in [0, π]: log = rotvec/2
        np.testing.assert_allclose(2 * v, Rotation.from_quat(u).as_rotvec(), atol=1e-12)


def test_log_keeps_the_axis_of_a_near_full_turn_with_tiny_components() -> None:
    """Near w = −1 log divides by |v|; squared components below ~1e-154 underflow, and the
    random profile found a 1e-160 component coming back as 8e-6."""
    for x in (6.779761e-160, 1e-300, 3e-170):
        q = np.array([x, 0.0, 0.0, -1.0])
        np.testing.assert_allclose(Q.exp(Q.log(q)), q, atol=1e-15)
        np.testing.assert_allclose(Q.log(q), [np.pi, 0.0, 0.0], rtol=1e-15)


def test_log_exp_tiny_angles_are_exact() -> None:
    v = np.array([[1e-20, 0, 0], [0, 3e-9, -4e-9], [0, 0, 0]])
    q = Q.exp(v)
    np.testing.assert_allclose(q[:, :3], v, rtol=1e-15, atol=0)
    np.testing.assert_allclose(Q.log(q), v, rtol=1e-15, atol=0)
    # near −1 (rotation by almost 2π) the half angle is near π and still round-trips
    for ang in (2 * np.pi - 1e-9, 2 * np.pi - 1e-15, 2 * np.pi):
        q = Q.from_axis_angle([0.0, 0.6, 0.8], ang)
        np.testing.assert_allclose(Q.exp(Q.log(q)), q, atol=1e-15)


# ------------------------------------------------------------------ conversions


@given(
    axis=arrays(np.float64, 3, elements=finite).filter(lambda a: np.linalg.norm(a) > 1e-3),
    angle=st.floats(-7.0, 7.0),
)
def test_from_axis_angle_vs_scipy(axis: np.ndarray, angle: float) -> None:
    q = Q.from_axis_angle(axis, angle)
    ref = Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_quat()
    _same_rotation(q, ref)
    ax, ang = Q.to_axis_angle(q)
    _same_rotation(Q.from_axis_angle(ax, ang), q)
    assert 0.0 <= float(ang) <= np.pi + 1e-15


def test_from_axis_angle_broadcasts() -> None:
    q = Q.from_axis_angle([0.0, 0.0, 2.0], np.linspace(0, np.pi, 5))
    assert q.shape == (5, 4)
    np.testing.assert_allclose(q[-1], [0, 0, 1, 0], atol=1e-16)


ORDERS = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "ZXZ", "XYX", "YZY"]
ORDERS += [o.lower() for o in ORDERS]


@given(
    order=st.sampled_from(ORDERS),
    angles=arrays(np.float64, (3, 3), elements=st.floats(-360.0, 360.0)),
)
def test_from_euler_vs_scipy(order: str, angles: np.ndarray) -> None:
    q = Q.from_euler(angles, order)
    ref = Rotation.from_euler(order, angles, degrees=True).as_quat()
    _same_rotation(q, ref, atol=1e-12)


def test_from_euler_intrinsic_extrinsic_closed_form() -> None:
    a, b, c = 30.0, 45.0, 60.0
    rx = Q.from_axis_angle([1, 0, 0], np.radians(a))
    ry = Q.from_axis_angle([0, 1, 0], np.radians(b))
    rz = Q.from_axis_angle([0, 0, 1], np.radians(c))
    intrinsic = Q.multiply(Q.multiply(rx, ry), rz)
    extrinsic = Q.multiply(Q.multiply(rz, ry), rx)
    _same_rotation(Q.from_euler([a, b, c], "XYZ"), intrinsic)
    _same_rotation(Q.from_euler([a, b, c], "xyz"), extrinsic)


def test_to_matrix_known_rotation_column_vectors() -> None:
    q = Q.from_axis_angle([0, 0, 1], np.pi / 2)  # +90° about z: x → y, y → −x
    m = Q.to_matrix(q)
    assert m.shape == (4, 4)
    np.testing.assert_allclose(m @ [1, 0, 0, 1], [0, 1, 0, 1], atol=1e-15)
    np.testing.assert_allclose(m @ [0, 1, 0, 0], [-1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(m[3], [0, 0, 0, 1])
    # pyrr's matrix for the same quaternion is this array, but pyrr multiplies row vectors
    # (v @ M), which turns x the other way
    pm = pyrr.matrix44.create_from_quaternion(q)
    np.testing.assert_allclose(np.array([1, 0, 0, 1]) @ pm, [0, -1, 0, 1], atol=1e-15)


def test_to_matrix_and_rotate_vs_scipy() -> None:
    qs = _random_quats(50, seed=3)
    m = Q.to_matrix(qs * 2.5)  # non-unit input is normalised
    np.testing.assert_allclose(m[:, :3, :3], Rotation.from_quat(qs).as_matrix(), atol=1e-14)
    v = np.random.default_rng(4).normal(size=(50, 3))
    np.testing.assert_allclose(Q.rotate(qs, v), Rotation.from_quat(qs).apply(v), atol=1e-13)
    np.testing.assert_allclose(
        Q.rotate(qs, v), np.einsum("nij,nj->ni", m[:, :3, :3], v), atol=1e-13
    )


# ------------------------------------------------------------------ slerp


def test_slerp_vs_scipy_slerp() -> None:
    q0, q1 = _random_quats(2, seed=7)
    u = np.linspace(0.0, 1.0, 41)
    ref = Slerp([0.0, 1.0], Rotation.from_quat([q0, q1]))(u).as_quat()
    got = Q.slerp(q0, q1, u)
    assert got.shape == (41, 4)
    _same_rotation(got, ref, atol=1e-13)
    _same_rotation(Q.slerp(q0, -q1, u), ref, atol=1e-13)  # sign of q1 does not matter


@given(q0=quat, q1=quat, u=st.lists(unit_u, min_size=1, max_size=20))
def test_slerp_unit_short_arc_constant_speed(
    q0: np.ndarray, q1: np.ndarray, u: list[float]
) -> None:
    uu = np.array(u)
    out = Q.slerp(q0, q1, uu)
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, rtol=0, atol=4e-16)
    total = Q.angle_between(q0, q1)
    assert total <= np.pi + 1e-12  # short arc: a rotation angle never exceeds π
    # the shorter arc is covered at constant angular speed: angle from q0 is u·total
    np.testing.assert_allclose(Q.angle_between(q0, out), uu * total, atol=2e-7)
    np.testing.assert_allclose(Q.angle_between(out, q1), (1 - uu) * total, atol=2e-7)


def test_slerp_ends_exact_and_scalar() -> None:
    q0, q1 = _random_quats(2, seed=11)
    q1 = q1 if np.dot(q0, q1) >= 0 else -q1
    np.testing.assert_allclose(Q.slerp(q0, q1, 0.0), q0, atol=1e-15)
    np.testing.assert_allclose(Q.slerp(q0, q1, 1.0), q1, atol=1e-15)
    assert Q.slerp(q0, q1, 0.5).shape == (4,)


def test_slerp_antipodal_is_constant() -> None:
    q = _random_quats(1, seed=5)[0]
    out = Q.slerp(q, -q, np.linspace(0, 1, 11))
    assert np.isfinite(out).all()
    _same_rotation(out, np.broadcast_to(q, out.shape), atol=1e-15)


def test_slerp_nearly_equal_inputs() -> None:
    q0 = _random_quats(1, seed=6)[0]
    for eps in (1e-3, 1e-8, 1e-12, 1e-16, 0.0):
        q1 = Q.multiply(q0, Q.from_axis_angle([1, 2, 3], eps))
        u = np.linspace(0, 1, 9)
        out = Q.slerp(q0, q1, u)
        assert np.isfinite(out).all()
        np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=4e-16)
        # for tiny angles the path is q0·exp(u·log(q0⁻¹q1)) to rounding
        ref = Q.multiply(q0, Q.from_axis_angle([1, 2, 3], u * eps))
        np.testing.assert_allclose(out, ref, atol=1e-15)


def test_slerp_180_degrees() -> None:
    q0 = Q.from_axis_angle([0, 1, 0], 0.3)
    q1 = Q.multiply(Q.from_axis_angle([0, 0, 1], np.pi), q0)  # q0·q1 = 0 exactly
    assert abs(np.dot(q0, q1)) < 1e-15
    mid = Q.slerp(q0, q1, 0.5)
    _same_rotation(mid, Q.multiply(Q.from_axis_angle([0, 0, 1], np.pi / 2), q0), atol=1e-15)
    ref = Slerp([0, 1], Rotation.from_quat([q0, q1]))(np.linspace(0, 1, 7)).as_quat()
    np.testing.assert_allclose(
        np.abs(np.sum(Q.slerp(q0, q1, np.linspace(0, 1, 7)) * ref, axis=-1)), 1.0, atol=1e-12
    )


def test_slerp_broadcasts_stacks() -> None:
    q0, q1 = _random_quats(5, seed=1), _random_quats(5, seed=2)
    u = np.linspace(0, 1, 5)
    out = Q.slerp(q0, q1, u)
    for k in range(5):
        np.testing.assert_allclose(out[k], Q.slerp(q0[k], q1[k], u[k]), atol=1e-15)


# ------------------------------------------------------------------ squad


def _omega_fd(
    f: Callable[[Any, Any], np.ndarray], keys: np.ndarray, u: float, side: int, h: float = 1e-6
) -> np.ndarray:
    """One-sided finite-difference angular velocity of path f at u (side −1 or +1)."""
    a = f(keys, u + side * h)
    b = f(keys, u + side * 2 * h)
    q = f(keys, u)
    b = b if np.dot(b, q) >= 0 else -b
    a = a if np.dot(a, q) >= 0 else -a
    dq = side * (-3 * q + 4 * a - b) / (2 * h)  # second-order one-sided difference
    return Q.angular_velocity(q, dq)


def test_squad_hits_keys_unit_and_continuous() -> None:
    keys = _random_quats(7, seed=21)
    out = Q.squad(keys, np.arange(7.0))
    _same_rotation(out, keys, atol=1e-14)
    u = np.linspace(0, 6, 3001)
    path = Q.squad(keys, u)
    np.testing.assert_allclose(np.linalg.norm(path, axis=-1), 1.0, atol=4e-16)
    steps = Q.angle_between(path[:-1], path[1:])
    assert steps.max() < 0.05  # no jumps anywhere, including at keys
    # clamped outside [0, N-1]
    _same_rotation(Q.squad(keys, np.array([-1.0, 9.0])), keys[[0, -1]], atol=1e-14)


def test_squad_is_c1_where_slerp_is_not() -> None:
    keys = _random_quats(6, seed=8)
    for k in (1, 2, 3, 4):
        sq_l = _omega_fd(Q.squad, keys, float(k), -1)
        sq_r = _omega_fd(Q.squad, keys, float(k), +1)
        np.testing.assert_allclose(sq_l, sq_r, atol=1e-5 * (1 + float(np.linalg.norm(sq_l))))
        sl_l = _omega_fd(Q.slerp_keys, keys, float(k), -1)
        sl_r = _omega_fd(Q.slerp_keys, keys, float(k), +1)
        assert np.linalg.norm(sl_l - sl_r) > 0.1  # piecewise slerp turns a corner at the key


def test_squad_derivative_analytic_vs_finite_differences() -> None:
    keys = _random_quats(5, seed=9)
    u = np.linspace(0.003, 3.997, 211)
    u = u[np.abs(u - np.round(u)) > 1e-3]
    val, der = Q.squad_derivative(keys, u)
    _same_rotation(val, Q.squad(keys, u), atol=1e-15)
    h = 1e-5
    fd = (Q.squad(keys, u + h) - Q.squad(keys, u - h)) / (2 * h)
    np.testing.assert_allclose(der, fd, atol=1e-8)
    # at a key the analytic one-sided derivatives agree (C1)
    _, dl = Q.squad_derivative(keys, np.nextafter(2.0, 0.0))
    _, dr = Q.squad_derivative(keys, 2.0)
    np.testing.assert_allclose(dl, dr, atol=1e-9)


def test_squad_on_a_great_circle_is_uniform_slerp() -> None:
    """Keys at equal steps about one axis: Shoemake's inner points equal the keys and squad
    is exactly the constant-speed rotation."""
    keys = Q.from_axis_angle([1.0, 1.0, 0.0], 0.4 * np.arange(5) + 0.1)
    u = np.linspace(0, 4, 101)
    ref = Q.from_axis_angle([1.0, 1.0, 0.0], 0.4 * u + 0.1)
    np.testing.assert_allclose(Q.squad(keys, u), ref, atol=1e-14)
    _, a = Q.squad_controls(keys)
    np.testing.assert_allclose(a, keys, atol=1e-15)
    w = Q.angular_velocity(*Q.squad_derivative(keys, u))
    np.testing.assert_allclose(
        w, np.broadcast_to([0.4 / np.sqrt(2), 0.4 / np.sqrt(2), 0], w.shape), atol=1e-12
    )


def test_squad_small_key_counts_and_sign_flips() -> None:
    keys = _random_quats(4, seed=12)
    u = np.linspace(0, 3, 61)
    flipped = keys * np.array([1.0, -1.0, -1.0, 1.0])[:, None]
    _same_rotation(Q.squad(flipped, u), Q.squad(keys, u), atol=1e-14)
    two = keys[:2]
    h = np.linspace(0, 1, 11)
    _same_rotation(Q.squad(two, h), Q.slerp(two[0], two[1], h), atol=1e-14)
    one = Q.squad(keys[:1], np.array([0.0, 0.5]))
    _same_rotation(one, np.repeat(keys[:1], 2, axis=0))
    assert Q.squad(keys, 1.5).shape == (4,)


@pytest.mark.parametrize("seed", [3, 21, 40])
@pytest.mark.parametrize("n", [2, 3, 5])
def test_closed_squad_is_the_periodic_extension_and_c1_at_the_seam(seed: int, n: int) -> None:
    """A closed key loop K_0..K_N−1 behaves like the middle of the open sequence
    K_N−1, K_0, …, K_N−1, K_0, K_1 (oracle: the ordinary open squad), so the seam u = N ≡ 0
    is just another interior key: same rotation and angular velocity on both sides."""
    keys = _random_quats(n, seed=seed)
    keys[1::2] *= -1.0  # signs must not matter
    ext = np.vstack([keys[-1:], keys, keys[:2]])
    u = np.linspace(0.0, n, 8 * n + 1)
    _same_rotation(Q.squad(keys, u, closed=True), Q.squad(ext, u + 1.0), atol=1e-13)
    q, a = Q.squad_controls(keys, closed=True)
    assert q.shape == a.shape == (n + 1, 4)
    _same_rotation(q[-1], q[0], atol=1e-15)
    np.testing.assert_allclose(a[-1] * np.sign(q[-1] @ q[0]), a[0], atol=0.0)
    w_end = Q.angular_velocity(*Q.squad_derivative(keys, np.nextafter(float(n), 0.0), True))
    w_start = Q.angular_velocity(*Q.squad_derivative(keys, 0.0, True))
    np.testing.assert_allclose(w_end, w_start, atol=1e-9)
    # The open squad stops there instead: a = q at the ends, a different velocity.
    w_open = Q.angular_velocity(*Q.squad_derivative(keys, 0.0))
    assert np.abs(w_open - w_start).max() > 1e-3
    # Piecewise slerp closes the loop too (C0 only).
    _same_rotation(Q.slerp_keys(keys, u, closed=True), Q.slerp_keys(ext, u + 1.0), atol=1e-13)


def test_closed_squad_of_one_key_stays_put() -> None:
    key = _random_quats(1, seed=5)
    _same_rotation(Q.squad(key, np.array([0.0, 0.3, 1.0]), closed=True),
                   np.repeat(key, 3, axis=0), atol=1e-15)


_key_run = st.tuples(
    st.integers(1, 7), st.booleans(), st.integers(0, 2**32 - 1),
    st.sampled_from(["random", "antipodal", "orthogonal", "repeated"]))


def _run_keys(n: int, seed: int, kind: str) -> np.ndarray:
    """Keys of one run: random with random signs and lengths, or edge cases of alignment
    (each key the negative of the one before; dot products of exactly 0; equal keys)."""
    rng = np.random.default_rng(seed)
    keys = _random_quats(n, seed=seed % 1000) * rng.choice([-2.0, -1.0, 0.5, 3.0], (n, 1))
    if kind == "antipodal":
        keys = np.array([keys[0] * (-1.0) ** i for i in range(n)])
    elif kind == "orthogonal":
        keys = np.eye(4)[np.arange(n) % 4] * rng.choice([-1.0, 1.0], (n, 1))
    elif kind == "repeated":
        keys = np.repeat(keys[:1], n, axis=0)
    return keys


@given(st.lists(_key_run, min_size=1, max_size=6))
def test_squad_controls_of_many_runs_are_each_run_alone(runs: list) -> None:
    """A scene's rotation keys get their squad controls in one pass; each run's (q, a) must
    be bit for bit those of its keys alone, open or closed, whatever runs it is with."""
    keys = [_run_keys(n, seed, kind) for n, _, seed, kind in runs]
    closed = [c for _, c, _, _ in runs]
    many = Q.squad_controls_many(keys, closed)
    for k, c, (q, a) in zip(keys, closed, many, strict=True):
        q1, a1 = Q.squad_controls(k, closed=c)
        assert q.shape == q1.shape and np.array_equal(q, q1) and np.array_equal(a, a1)


def test_squad_controls_of_many_refuse_bad_keys_as_one_run_does() -> None:
    good = _random_quats(3, seed=1)
    for bad in (np.zeros((2, 4)), np.array([[0.0, 0.0, np.nan, 1.0]]), np.ones((2, 3))):
        with pytest.raises(QuaternionError) as many:
            Q.squad_controls_many([good, bad], [False, True])
        with pytest.raises(QuaternionError) as one:
            Q.squad_controls(bad, closed=True)
        assert str(many.value) == str(one.value)


# ------------------------------------------------------------------ errors


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: Q.normalize([0, 0, 0, 0]), "zero"),
        (lambda: Q.normalize([0, 0, 0]), "shape (..., 4)"),
        (lambda: Q.normalize([0, 0, float("nan"), 1]), "NaN"),
        (lambda: Q.normalize("1,0,0,0"), "string"),
        (lambda: Q.inverse([0, 0, 0, 0]), "zero"),
        (lambda: Q.to_matrix([[0, 0, 0, 1], [0, 0, 0, 0]]), "at index (1,)"),
        (lambda: Q.slerp([0, 0, 0, 0], [0, 0, 0, 1], 0.5), "q0"),
        (lambda: Q.slerp([0, 0, 0, 1], [0, 0, 0, 1], float("nan")), "NaN"),
        (lambda: Q.from_axis_angle([0, 0, 0], 1.0), "axis is zero"),
        (lambda: Q.from_euler([1, 2, 3], "XXY"), "no two neighbours equal"),
        (lambda: Q.from_euler([1, 2, 3], "XyZ"), "upper case for intrinsic"),
        (lambda: Q.from_euler([1, 2], "XYZ"), "shape (..., 3)"),
        (lambda: Q.squad(np.zeros((0, 4)), 0.0), "N >= 1"),
        (lambda: Q.squad([[0, 0, 0, 1], [0, 0, 0, 0]], 0.5), "rotation key at index (1,)"),
        (lambda: Q.squad([[0, 0, 0, 1]], float("inf")), "NaN or inf"),
    ],
)
def test_errors_are_clear(call: object, needle: str) -> None:
    with pytest.raises(QuaternionError) as info:
        call()  # type: ignore[operator]
    assert needle in str(info.value)
