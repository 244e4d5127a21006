"""anim.orientation and orientation tracks: frames, path following, slerp vs squad, look-at."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from anim.errors import QuaternionError
from anim.orientation import (
    check_unit_quaternions,
    frame_quat,
    look_at_frame,
    matrix_to_quat,
    path_normals,
)
from anim.quaternion import angle_between, rotate
from anim.track import ObjectTrack

X = np.array([1.0, 0.0, 0.0])
Y = np.array([0.0, 1.0, 0.0])


def test_matrix_to_quat_matches_scipy_for_random_rotations() -> None:
    rot = Rotation.random(2000, random_state=11)
    q = matrix_to_quat(rot.as_matrix())
    ref = rot.as_quat()
    ref *= np.where(ref[:, 3:] < 0, -1.0, 1.0)
    assert np.abs(q - ref).max() < 1e-14
    # Near-180° rotations (w ≈ 0) are where naive formulas lose accuracy.
    axes = Rotation.random(200, random_state=2).apply(X)
    flip = Rotation.from_rotvec(axes * np.pi)
    q = matrix_to_quat(flip.as_matrix())
    assert angle_between(q, flip.as_quat()).max() < 1e-7


@given(st.lists(st.floats(-1, 1), min_size=6, max_size=6))
def test_frame_quat_maps_x_to_forward_and_y_to_normal(v: list[float]) -> None:
    f = np.array(v[:3])
    if np.linalg.norm(f) < 1e-3:
        return
    f /= np.linalg.norm(f)
    n = np.array(v[3:]) - np.dot(v[3:], f) * f
    if np.linalg.norm(n) < 1e-3:
        return
    n /= np.linalg.norm(n)
    q = frame_quat(f[None], n[None])[0]
    assert np.linalg.norm(q) == pytest.approx(1.0)
    assert rotate(q, X) == pytest.approx(f, abs=1e-12)
    assert rotate(q, Y) == pytest.approx(n, abs=1e-12)


def _vertical_loop_track(**opts: object) -> ObjectTrack:
    """A path that climbs straight up through vertical and comes back down the other way."""
    pts = [[-6, 0, 0], [-2, 0, 0], [0, 2, 0], [0, 6, 0], [0, 10, 0], [2, 12, 0.5], [6, 12, 1]]
    return ObjectTrack.from_keys(np.arange(len(pts), dtype=float) * 2.0, pts, spline="catmull-rom",
                                 orientation="path", **opts)


def test_path_frame_follows_tangent_and_never_flips_through_vertical() -> None:
    tr = _vertical_loop_track()
    t = np.linspace(0, 12, 4001)
    poses = tr.evaluate_many(t)
    d = tr.curve.derivative(poses.u)
    tangent = d / np.linalg.norm(d, axis=1, keepdims=True)
    nose = rotate(poses.quaternion, X)
    assert np.abs(nose - tangent).max() < 1e-9
    # Vertical is really reached (tangent parallel to up) ...
    assert np.max(tangent @ Y) > 0.999
    # ... and between consecutive samples the frame turns only a little: no flip anywhere.
    step = angle_between(poses.quaternion[1:], poses.quaternion[:-1])
    assert step.max() < np.radians(2.0)
    # Far from vertical the up vector is respected: top of the model stays in the up plane.
    top = rotate(poses.quaternion, Y)
    level = np.abs(tangent @ Y) < 0.3
    side = np.cross(tangent[level], Y)
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    assert np.abs(np.sum(top[level] * side, axis=1)).max() < 1e-6
    assert np.all(top[level] @ Y > 0)


def test_path_normals_stay_orthonormal_on_a_helix() -> None:
    s = np.linspace(0, 6 * np.pi, 600)
    pts = np.stack([np.cos(s), 0.3 * s, np.sin(s)], axis=1)[None]
    tan = np.stack([-np.sin(s), np.full_like(s, 0.3), np.cos(s)], axis=1)[None]
    tan /= np.linalg.norm(tan, axis=2, keepdims=True)
    n = path_normals(pts, tan, np.array([[0.0, 1.0, 0.0]]))
    assert np.abs(np.sum(n * tan, axis=2)).max() < 1e-12
    assert np.abs(np.linalg.norm(n, axis=2) - 1).max() < 1e-12
    assert np.all(np.sum(n[0, 1:] * n[0, :-1], axis=1) > 0.99)


def _angular_speed(tr: ObjectTrack, t: np.ndarray, h: float = 1e-5) -> np.ndarray:
    qa = tr.evaluate_many(t - h).quaternion
    qb = tr.evaluate_many(t + h).quaternion
    return angle_between(qa, qb) / (2 * h)


def test_squad_is_c1_across_keys_where_slerp_is_not() -> None:
    rots = Rotation.from_euler("XYZ", [[0, 0, 0], [90, 0, 0], [90, 90, 0], [0, 90, 120],
                                       [0, 0, 170]], degrees=True).as_quat()
    times = np.array([0.0, 2.0, 4.0, 6.0, 8.0])
    pts = np.stack([times, np.zeros(5), np.zeros(5)], axis=1)
    slerp = ObjectTrack.from_keys(times, pts, rots, spline="linear", rotation="slerp")
    squad = slerp.with_options(rotation="squad")
    for k in (2.0, 4.0, 6.0):
        eps = 1e-3
        # Angular velocity vectors just before and after the key (world frame).
        def omega(tr: ObjectTrack, t: float) -> np.ndarray:
            q0, q1 = tr.evaluate_many([t - 1e-6, t + 1e-6]).quaternion
            r = Rotation.from_quat(q1) * Rotation.from_quat(q0).inv()
            return r.as_rotvec() / 2e-6

        jump_slerp = np.linalg.norm(omega(slerp, k - eps) - omega(slerp, k + eps))
        jump_squad = np.linalg.norm(omega(squad, k - eps) - omega(squad, k + eps))
        assert jump_slerp > 0.2  # rad/s: the axis changes abruptly at the key
        assert jump_squad < 0.01
    # Both pass through every key orientation at its time.
    for tr in (slerp, squad):
        q = tr.evaluate_many(times).quaternion
        assert angle_between(q, rots).max() < 1e-9
    # And they differ visibly in between.
    mid = np.array([1.0, 3.0, 5.0, 7.0])
    assert np.degrees(angle_between(slerp.evaluate_many(mid).quaternion,
                             squad.evaluate_many(mid).quaternion)).max() > 5.0


def test_slerp_orientation_has_constant_angular_speed_inside_an_interval() -> None:
    rots = Rotation.from_euler("Y", [[0], [120]], degrees=True).as_quat()
    tr = ObjectTrack.from_keys([0.0, 4.0], [[0, 0, 0], [1, 0, 0]], rots, spline="linear")
    w = _angular_speed(tr, np.linspace(0.5, 3.5, 7))
    assert w == pytest.approx(np.radians(120) / 4.0, rel=1e-6)


def test_look_at_points_the_nose_at_the_target() -> None:
    target = np.array([1.0, 2.0, -3.0])
    pts = [[-5, 0, 0], [0, 0, 5], [5, 0, 0], [0, 0, -5]]
    tr = ObjectTrack.from_keys([0, 1, 2, 3], pts, orientation="look-at",
                               look_at=tuple(target))
    poses = tr.evaluate_many(np.linspace(0, 3, 31))
    want = target - poses.position
    want /= np.linalg.norm(want, axis=1, keepdims=True)
    assert np.abs(rotate(poses.quaternion, X) - want).max() < 1e-12
    # The top (+y) is `up` with its component along the nose removed, for either up.
    for up in ((0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (1.0, 0.0, 0.0)):
        q = tr.with_options(up=up).evaluate_many(np.linspace(0, 3, 31)).quaternion
        u = np.array(up)
        top = u - (want @ u)[:, None] * want
        top /= np.linalg.norm(top, axis=1, keepdims=True)
        assert np.abs(rotate(q, np.array([0.0, 1.0, 0.0])) - top).max() < 1e-12, up
    # Straight above: still a valid unit frame, not NaN.
    q = look_at_frame(np.array([[0.0, 1.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    assert np.isfinite(q).all() and np.linalg.norm(q) == pytest.approx(1.0)


def test_fixed_orientation_is_identity() -> None:
    tr = ObjectTrack.from_keys([0, 1], [[0, 0, 0], [1, 1, 1]], orientation="fixed")
    assert tr.evaluate(0.5).quaternion == pytest.approx([0, 0, 0, 1])


def test_check_unit_quaternions() -> None:
    assert check_unit_quaternions([0, 0, 0, 2]) == pytest.approx([0, 0, 0, 1])
    with pytest.raises(QuaternionError, match="non-zero"):
        check_unit_quaternions([0, 0, 0, 0])
    with pytest.raises(QuaternionError, match="4 components"):
        check_unit_quaternions([0, 0, 1])


def test_batched_key_orientation_is_anim_quaternion_and_scipy_slerp() -> None:
    """The per-frame path (Engine, several objects at once) gives the same rotations as
    anim.quaternion.squad at the local key parameter, and slerp objects agree with scipy's
    Slerp over the key times, open and closed."""
    from scipy.spatial.transform import Slerp

    from anim.engine import Engine
    from anim.quaternion import squad

    times = np.array([0.0, 1.0, 2.5, 3.0, 4.5])
    pts = np.array([[0, 0, 0], [2, 1, 0], [3, 2, 1], [1, 3, 2], [-1, 1, 1]], float)
    keys = Rotation.random(5, random_state=8).as_quat()
    keys[1] *= -1.0  # signs must not matter
    keys[3] = keys[2] + 1e-9  # nearly equal neighbours
    keys /= np.linalg.norm(keys, axis=1, keepdims=True)
    opts = {"spline": "catmull-rom", "period": 6.0, "loop": "once"}
    tracks = [ObjectTrack.from_keys(times, pts, keys, rotation=r, closed=c, **opts)
              for r in ("squad", "slerp") for c in (False, True)]
    t = np.linspace(0.0, 6.0, 241)
    q = Engine(tracks).evaluate(t).quaternion
    tt = np.append(times, 6.0)
    k = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, 4)
    u = k + (t - tt[k]) / np.diff(tt)[k]
    open_u = np.clip(np.where(t <= 4.5, u, 4.0), 0, 4)
    assert angle_between(q[:, 0], squad(keys, open_u)).max() < 1e-12
    assert angle_between(q[:, 1], squad(keys, u, closed=True)).max() < 1e-12
    ref_open = Slerp(times, Rotation.from_quat(keys))(np.minimum(t, 4.5)).as_quat()
    assert angle_between(q[:, 2], ref_open).max() < 1e-9
    loop = Slerp(tt, Rotation.from_quat(np.vstack([keys, keys[:1]])))(t).as_quat()
    assert angle_between(q[:, 3], loop).max() < 1e-9


def test_path_frames_converge_as_the_sampling_is_refined(monkeypatch: pytest.MonkeyPatch) -> None:
    """Path orientation is a sampled method: refining the frame table converges (second
    order: the pull towards up is a rate per unit u, split around each transport step)."""
    import anim.track as track_mod

    times = [0.0, 10.0, 35.0, 50.0, 55.0, 60.0]
    keys = [[-12, 0, 0], [-6, 3, -6], [2, 5, -3], [8, 2, 2], [4, 1, 7], [-4, 0, 5]]
    t = np.linspace(0.0, 60.0, 601)
    monkeypatch.setattr(track_mod, "FRAME_BUDGET", 10_000)

    def frames(fine: int) -> np.ndarray:
        monkeypatch.setattr(track_mod, "FRAME_SAMPLES_FINE", fine)
        tr = ObjectTrack.from_keys(times, keys, orientation="path", up=(1.0, 0.0, 0.0))
        return tr.evaluate_many(t).quaternion

    ref = frames(2048)
    errs = []
    for fine in (64, 128, 256, 512):
        q = frames(fine)
        errs.append(float(np.abs(angle_between(q, ref)).max()))
    assert all(b < a / 2.5 for a, b in itertools.pairwise(errs)), errs
    assert errs[3] < 1e-4  # the default fine sampling (512 per segment, within the budget)


def test_frame_tables_are_the_same_whatever_the_chunk_size(monkeypatch: pytest.MonkeyPatch) -> None:
    """rmf_normals works in bounded chunks; the chunking must not show in the result."""
    import anim.orientation as orient_mod

    th = np.linspace(0.0, 6.0 * np.pi, 500)
    pts = np.stack([np.cos(th), 0.3 * th, np.sin(th)], axis=1)
    tan = np.gradient(pts, axis=0)
    tan /= np.linalg.norm(tan, axis=1, keepdims=True)
    up = np.array([0.0, 1.0, 0.0])
    du = np.full(499, 0.01)
    whole = orient_mod.rmf_normals(pts, tan, up, du)
    monkeypatch.setattr(orient_mod, "RMF_CHUNK", 7)
    assert np.array_equal(orient_mod.rmf_normals(pts, tan, up, du), whole)
