"""Bake any object's motion into glTF CUBICSPLINE channels that replay it within 1e-3.

Samples at every frame and every key time (and just before it: where a loop wraps, the
value jumps), velocities by second-order one-sided differences inside each sample interval
(left → in-tangent, right → out-tangent, so kinks at keys stay sharp; step
`DERIVATIVE_STEP`, error ~1e-8), then refinement wherever the cubic through two samples
misses the object by more than `BAKE_TOLERANCE` at τ = ¼, ½ or ¾.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from anim.curves import make_curve
from anim.gltf_limits import (
    BAKE_TOLERANCE,
    DERIVATIVE_STEP,
    FLOAT32_GAP,
    MAX_REFINE_ROUNDS,
    SAME_TIME,
    SEAM_GAP,
)

if TYPE_CHECKING:
    from anim.scene import Scene

F64 = NDArray[np.float64]
PROBE_TIMES = 17  # times at which a track alone must agree with the scene to stand in
CHECK_FRACTIONS = (0.25, 0.5, 0.75)  # where baking checks each interval's cubic (τ)

__all__ = ["Baker", "ExportChannel", "Probe", "align_quaternions", "bake_times",
           "data_key_times", "f32_times", "object_sampler"]


@dataclass(frozen=True)
class ExportChannel:
    """One glTF channel: times (K,) and values (K, C); tangents for CUBICSPLINE."""

    object_index: int
    path: str  # translation | rotation | scale
    interpolation: str  # LINEAR | STEP | CUBICSPLINE
    times: F64
    values: F64
    in_tangents: F64 | None = None
    out_tangents: F64 | None = None
    exact: bool = False


Sampler = Callable[[F64], dict[str, F64]]


def object_sampler(scene: Scene, oi: int, probe: Probe) -> Sampler:
    """times (T,) → {"translation": (T, 3), "rotation": (T, 4)[, "scale": (T, 3)]} of one
    object in world space: from the track alone where that agrees with the scene at the
    probe times (far cheaper than evaluating the whole scene), else from the scene."""
    track = scene.objects[oi]

    def from_track(times: F64) -> dict[str, F64]:
        p = track.evaluate_many(times)
        return _pose_fields(p.position, p.quaternion, getattr(p, "scale", None))

    def from_scene(times: F64) -> dict[str, F64]:
        return _scene_fields(scene.evaluate_many(times), oi)

    if not hasattr(track, "evaluate_many") or getattr(track, "parent", None) is not None:
        return from_scene
    alone = from_track(probe.times)
    for path, want in _scene_fields(probe.poses, oi).items():
        got = alone.get(path)
        if got is None or got.shape != want.shape or not np.allclose(got, want, atol=1e-12):
            return from_scene
    return from_track


@dataclass(frozen=True)
class Probe:
    """The whole scene evaluated once at a few times, to check per-track shortcuts."""

    times: F64
    poses: Any

    @classmethod
    def of(cls, scene: Scene) -> Probe:
        times = np.linspace(0.0, scene.duration, PROBE_TIMES)
        return cls(times, scene.evaluate_many(times))


def _scene_fields(p: Any, oi: int) -> dict[str, F64]:
    """One object's fields out of ScenePoses with a leading time axis."""
    scale = getattr(p, "scale", None)
    return _pose_fields(p.positions[:, oi], p.quaternions[:, oi],
                        None if scale is None else np.asarray(scale)[:, oi])


def _pose_fields(position: Any, quaternion: Any, scale: Any) -> dict[str, F64]:
    out = {"translation": np.asarray(position, dtype=np.float64),
           "rotation": np.asarray(quaternion, dtype=np.float64)}
    if scale is not None:
        out["scale"] = np.asarray(scale, dtype=np.float64)
    return out


def f32_times(t: F64) -> F64:
    """Times as they will be stored (float32), strictly increasing."""
    t32 = np.unique(np.asarray(t, dtype=np.float32)).astype(np.float64)
    return t32[t32 >= 0.0]


def align_quaternions(q: F64) -> F64:
    """Flip signs so consecutive quaternions lie in one hemisphere (component continuity)."""
    d = np.einsum("ij,ij->i", q[1:], q[:-1])
    signs = np.cumprod(np.concatenate([[1.0], np.where(d < 0, -1.0, 1.0)]))
    return q * signs[:, None]


def bake_times(scene: Scene, track: Any, fps: float, extra: F64 | None = None) -> F64:
    """Every frame n / fps in [0, duration], the end, and every key time of the track (and
    its loop repeats, and the `extra` times given) inside that range with a sample
    `SEAM_GAP` before it, as float32-representable, strictly increasing times."""
    frames = np.arange(int(np.floor(scene.duration * fps + 1e-9)) + 1) / fps
    b = _breakpoints(track, scene.duration)
    if extra is not None:
        b = np.concatenate([b, np.asarray(extra, dtype=np.float64).reshape(-1)])
    # A sample just before each key too: where a loop wraps, the value jumps there, and the
    # pair (left limit, right value) keeps the jump out of the frame interval.
    before = b - np.maximum(SEAM_GAP, np.abs(b) * FLOAT32_GAP)
    t = np.concatenate([frames, [scene.duration], b, before])
    t = f32_times(t[(t >= 0) & (t <= scene.duration + SAME_TIME)])
    keep = np.concatenate([[True], np.diff(t) > SAME_TIME])
    return t[keep]


def _breakpoints(track: Any, duration: float) -> F64:
    """Times where a track's velocity may jump: its keys, repeated over loops."""
    raw = getattr(track, "timing_times", getattr(track, "key_times", None))
    if raw is None:
        return np.zeros(0)
    t = np.asarray(raw, dtype=np.float64) / float(getattr(track, "rate", 1.0))
    span = float(t[-1] - t[0])
    if getattr(track, "loop", "once") == "once" or span <= 0:
        return t
    reps = int(np.ceil(max(duration - t[0], 0.0) / span)) + 1
    n = np.arange(-1, reps + 1)[:, None] * span
    forward = t[None, :] + n
    mirrored = (t[0] + t[-1] - t)[None, :] + n  # ping-pong runs each pass backwards too
    return np.concatenate([forward.ravel(), mirrored.ravel()])


class Baker:
    """One object's values and one-sided velocities at its bake times.

    The sample set starts at `bake_times` and is refined: wherever the cubic through two
    neighbouring samples misses the object by more than `BAKE_TOLERANCE` at τ = ¼, ½ or ¾
    (fast path-following turns, loop seams), those points become samples too, for at most
    `MAX_REFINE_ROUNDS` rounds.
    """

    def __init__(self, sample: Sampler, times: F64) -> None:
        self.sample = sample
        self.times = np.zeros(0)
        self.stencil: dict[str, F64] = {}  # path → (5, T, C): centre, +h, +2h, −h, −2h
        self.steps = np.zeros((2, 0))  # (right, left) step per sample
        self._add(times)
        for _ in range(MAX_REFINE_ROUNDS):
            extra = self._failing_points()
            if extra.size == 0:
                break
            self._add(extra)

    def _add(self, new: F64) -> None:
        """Merge samples at `new` times; each new stencil spans at most a quarter of its gaps."""
        times = np.concatenate([self.times, new])
        order = np.argsort(times, kind="stable")
        sorted_t = times[order]
        gaps = np.diff(sorted_t)
        right = np.minimum(DERIVATIVE_STEP, np.append(gaps, np.inf) / 4)
        left = np.minimum(DERIVATIVE_STEP, np.insert(gaps, 0, np.inf) / 4)
        fresh = order >= self.times.shape[0]
        hr, hl, nt = right[fresh], left[fresh], sorted_t[fresh]
        values = self.sample(np.concatenate([nt, nt + hr, nt + 2 * hr, nt - hl, nt - 2 * hl]))
        steps = np.concatenate([self.steps, np.stack([hr, hl])], axis=1)
        for path, v in values.items():
            v = v.reshape(5, nt.shape[0], v.shape[-1])
            old = self.stencil.get(path)
            both = v if old is None else np.concatenate([old, v], axis=1)
            self.stencil[path] = both[:, order]
        self.steps = steps[:, order]
        self.times = sorted_t

    def values(self, path: str) -> tuple[F64, F64, F64]:
        """Values (T, C) and left / right velocities (T, C) of one path."""
        f = self.stencil[path].copy()
        if path == "rotation":
            f[0] = align_quaternions(f[0])
            f[1:] *= np.where(np.einsum("stc,tc->st", f[1:], f[0]) < 0, -1.0, 1.0)[..., None]
        hr, hl = self.steps[0][:, None], self.steps[1][:, None]
        right = (-3 * f[0] + 4 * f[1] - f[2]) / (2 * hr)
        left = (3 * f[0] - 4 * f[3] + f[4]) / (2 * hl)
        return f[0], left, right

    def _failing_points(self) -> F64:
        """Quarter points of intervals whose cubic misses the object by > BAKE_TOLERANCE."""
        td = np.diff(self.times)
        if td.size == 0:
            return td
        probes = np.stack([self.times[:-1] + f * td for f in CHECK_FRACTIONS])  # (3, I)
        truth = self.sample(probes.ravel())
        bad = np.zeros(td.shape[0], dtype=bool)
        for path, actual in truth.items():
            actual = actual.reshape(len(CHECK_FRACTIONS), td.shape[0], actual.shape[-1])
            bad |= _misses(*self.values(path), td, actual, path == "rotation")
        fine = td > 4 * SAME_TIME + np.abs(self.times[1:]) * FLOAT32_GAP
        return f32_times(probes[:, bad & fine].ravel())

    def channel(self, oi: int, path: str) -> ExportChannel | None:
        """Baked CUBICSPLINE for one path; one key when it never changes; None for scale 1."""
        if path not in self.stencil:
            return None
        v, left, right = self.values(path)
        spread = np.abs(self.stencil[path] - v[0]).max()
        if path == "rotation":
            spread = min(spread, np.abs(self.stencil[path] + v[0]).max())
        if spread <= 1e-12:
            if path == "scale" and np.allclose(v[0], 1.0, rtol=0, atol=1e-12):
                return None
            return ExportChannel(oi, path, "LINEAR", self.times[:1], v[:1])
        return ExportChannel(oi, path, "CUBICSPLINE", self.times, v, left, right)


def _misses(v: F64, left: F64, right: F64, td: F64, want: F64, rotation: bool
            ) -> NDArray[np.bool_]:
    """Per interval: does the baked cubic miss `want` (F, I, C), the object at τ =
    CHECK_FRACTIONS, by more than BAKE_TOLERANCE?

    The cubic is the one the exported keys play: glTF CUBICSPLINE, which is the library's
    Hermite curve with out/in tangents × t_d (as the engine builds cubicspline channels),
    normalised for rotations.
    """
    out_dt = np.append(td, td[-1])[:, None]
    in_dt = np.insert(td, 0, td[0])[:, None]
    curve = make_curve("hermite", v, tangents=right * out_dt, in_tangents=left * in_dt)
    u = np.arange(td.shape[0])[None, :] + np.asarray(CHECK_FRACTIONS)[:, None]  # (F, I)
    guess = np.asarray(curve.evaluate(u.ravel()), dtype=np.float64).reshape(want.shape)
    if rotation:
        guess /= np.linalg.norm(guess, axis=-1, keepdims=True)
        flip = np.einsum("fic,fic->fi", guess, want) < 0
        want = np.where(flip[..., None], -want, want)
    return np.asarray((np.abs(guess - want).max(axis=-1) > BAKE_TOLERANCE).any(axis=0))


def data_key_times(objects: Mapping[str, Mapping[str, Any]], name: str) -> F64:
    """Key times of an object's channels and of its parents' (scene data, by name): where
    its world motion may jump or kink."""
    out: list[F64] = []
    seen: set[str] = set()
    obj = objects.get(name)
    while obj is not None and name not in seen:
        seen.add(name)
        for path in ("translation", "rotation", "scale"):
            ch = obj.get(path)
            if isinstance(ch, Mapping) and "times" in ch:
                out.append(np.asarray(ch["times"], dtype=np.float64).reshape(-1))
        parent = obj.get("parent")
        name = parent if isinstance(parent, str) else ""
        obj = objects.get(name) if name else None
    return np.concatenate(out) if out else np.zeros(0)
