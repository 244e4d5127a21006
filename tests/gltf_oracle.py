"""An independent glTF 2.0 sampler, written from the spec text for the tests only.

glTF 2.0 §3.11 and Appendix C "Animation Sampler Interpolation Modes" (paraphrased):
- times t_0 < t_1 < ... < t_{n-1}; for t < t_0 the value is v_0, for t >= t_{n-1} it is
  v_{n-1} (clamped); otherwise find k with t_k <= t < t_{k+1}, t_d = t_{k+1} - t_k and
  τ = (t - t_k) / t_d;
- STEP: v_k;
- LINEAR: (1 - τ) v_k + τ v_{k+1}; for rotations the spherical linear interpolation
  slerp(v_k, v_{k+1}, τ) = sin((1-τ)θ)/sin θ · v_k + s·sin(τθ)/sin θ · v_{k+1} with
  cos θ = |v_k · v_{k+1}| and s = sign(v_k · v_{k+1}) (the shorter arc);
- CUBICSPLINE with in-tangent a_k, value v_k, out-tangent b_k per key:
  v(τ) = (2τ³ - 3τ² + 1) v_k + t_d (τ³ - 2τ² + τ) b_k + (-2τ³ + 3τ²) v_{k+1}
         + t_d (τ³ - τ²) a_{k+1}; a rotation result is then normalised.
Deliberately scalar loops over sample times (no shared code with anim).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


def _slerp(a: np.ndarray, b: np.ndarray, tau: float) -> np.ndarray:
    d = float(np.dot(a, b))
    s = 1.0 if d >= 0 else -1.0
    d = abs(d)
    if d > 1.0 - 1e-12:
        out = (1 - tau) * a + tau * s * b
        return out / np.linalg.norm(out)
    theta = math.acos(min(d, 1.0))
    return (math.sin((1 - tau) * theta) * a + s * math.sin(tau * theta) * b) / math.sin(theta)


def sample_channel(channel: Mapping[str, Any], path: str, t: float) -> np.ndarray:
    """The channel's value at time t, per the spec (interpolation names as in scene data)."""
    times = np.asarray(channel["times"], dtype=np.float64)
    values = np.asarray(channel["values"], dtype=np.float64)
    mode = channel["interpolation"]
    if path == "rotation" and mode != "cubicspline":
        # Rotation keys are unit quaternions by the spec; a file's slightly-off keys
        # (AnimatedTriangle stores 0.707 for sqrt(1/2)) are normalised before use.
        values = values / np.linalg.norm(values, axis=1, keepdims=True)
    if t <= times[0] or len(times) == 1:
        return values[0].copy()
    if t >= times[-1]:
        return values[-1].copy()
    k = 0
    while not (times[k] <= t < times[k + 1]):
        k += 1
    td = times[k + 1] - times[k]
    tau = (t - times[k]) / td
    if mode == "step":
        return values[k].copy()
    if mode in ("linear", "slerp"):
        if path == "rotation":
            return _slerp(values[k], values[k + 1], tau)
        return (1 - tau) * values[k] + tau * values[k + 1]
    assert mode == "cubicspline", mode
    a = np.asarray(channel["in_tangents"], dtype=np.float64)
    b = np.asarray(channel["out_tangents"], dtype=np.float64)
    t2, t3 = tau * tau, tau * tau * tau
    v = ((2 * t3 - 3 * t2 + 1) * values[k] + td * (t3 - 2 * t2 + tau) * b[k]
         + (-2 * t3 + 3 * t2) * values[k + 1] + td * (t3 - t2) * a[k + 1])
    if path == "rotation":
        v = v / np.linalg.norm(v)
    return v


def local_matrix(obj: Mapping[str, Any], t: float) -> np.ndarray:
    """T·R·S of one scene-data object at time t (absent channels: identity)."""
    tr = sample_channel(obj["translation"], "translation", t) if "translation" in obj \
        else np.zeros(3)
    q = sample_channel(obj["rotation"], "rotation", t) if "rotation" in obj \
        else np.array([0.0, 0, 0, 1])
    s = sample_channel(obj["scale"], "scale", t) if "scale" in obj else np.ones(3)
    x, y, z, w = q / np.linalg.norm(q)
    r = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    m = np.eye(4)
    m[:3, :3] = r * s[None, :]
    m[:3, 3] = tr
    return m


def world_matrix(objects: Sequence[Mapping[str, Any]], name: str, t: float) -> np.ndarray:
    """parent_world · local, following `parent` names."""
    by_name = {o["name"]: o for o in objects}
    obj = by_name[name]
    m = local_matrix(obj, t)
    while obj.get("parent") is not None:
        obj = by_name[obj["parent"]]
        m = local_matrix(obj, t) @ m
    return m


def quat_of(m: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix (w >= 0)."""
    r = m[:3, :3] / np.linalg.norm(m[:3, :3], axis=0)
    w = math.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)
