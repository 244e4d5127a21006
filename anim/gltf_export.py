"""Export a Scene as glTF 2.0 (.gltf with an embedded base64 buffer, or .glb).

One node per object, each carrying a small dart mesh (nose +x, top +y, as the viewer draws
it) in the object's colour, and one animation with translation and rotation channels (and
scale when it changes). Nodes are roots holding the object's world pose, so any glTF viewer
plays what inbetween shows.

Exact where the math maps (DESIGN.md "Channels and glTF"): a track with `keys` timing,
linear easing, `once` loop and an open path exports its key positions as LINEAR (family
`linear`) or as CUBICSPLINE (Hermite / Catmull-Rom / Bézier: every segment is a cubic in
τ, tangents per second = dP/du ÷ t_d, read from the curve's own coefficients); slerp key
rotations under the same conditions export as LINEAR. Everything else is baked: sampled at
every frame and every key time (and just before it), refined where the cubic misses, and
written as CUBICSPLINE whose tangents are the one-sided velocities there (left → in-tangent,
right → out-tangent, so a kink at a key stays sharp): playback between samples stays within
1e-3 of inbetween's own values. Velocities come from the scene's own evaluation by
second-order one-sided differences inside each sample interval (step `DERIVATIVE_STEP`,
error ~1e-8).

The file is written atomically (temporary file + rename) and never over an existing file
unless `overwrite=True`.
"""

from __future__ import annotations

import base64
import os
import struct
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pygltflib as gl
from numpy.typing import NDArray

from anim.errors import SceneError
from anim.gltf_io import CHUNK_BIN, CHUNK_JSON, GLB_HEADER, GLB_MAGIC, GLTF_SUFFIXES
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
F32 = NDArray[np.float32]
EXACT_FAMILIES = ("linear", "hermite", "catmull-rom", "bezier")
# The dart of viewer/mesh.py (length 1, origin on the wing's centre line); scaled per scene.
_NOSE, _TAIL = (0.6, 0.0, 0.0), (-0.25, 0.0, 0.0)
_LEFT, _RIGHT, _KEEL = (-0.4, 0.06, -0.42), (-0.4, 0.06, 0.42), (-0.3, -0.09, 0.0)
_FIN = ((-0.02, 0.0, 0.0), (-0.42, 0.0, 0.0), (-0.45, 0.34, 0.0))
DART_TRIANGLES = ((_NOSE, _LEFT, _TAIL), (_NOSE, _TAIL, _RIGHT), (_NOSE, _KEEL, _TAIL), _FIN)
DART_FRACTION = 0.06  # dart length as a fraction of the scene's bounding-box diagonal
PROBE_TIMES = 17  # times at which a track alone must agree with the scene to stand in
CHECK_FRACTIONS = (0.25, 0.5, 0.75)  # where baking checks each interval's cubic (τ)

__all__ = ["ExportChannel", "ExportResult", "export_scene", "scene_channels"]


@dataclass(frozen=True)
class ExportChannel:
    """One glTF channel: times (K,) and values (K, C); tangents for CUBICSPLINE."""

    object_index: int
    path: str  # translation | rotation | scale
    interpolation: str  # LINEAR | CUBICSPLINE
    times: F64
    values: F64
    in_tangents: F64 | None = None
    out_tangents: F64 | None = None
    exact: bool = False


@dataclass(frozen=True)
class ExportResult:
    path: Path
    names: tuple[str, ...]  # object (= node) names, by object index
    channels: tuple[ExportChannel, ...]
    static: dict[int, dict[str, F64]]  # object index → rest T/R/S written on the node

    def summary(self) -> list[str]:
        """One line per channel: object, path, exact or baked, interpolation, keys."""
        return [f'"{self.names[c.object_index]}" {c.path}: '
                f"{'exact' if c.exact else 'baked'} {c.interpolation}, "
                f"{c.times.shape[0]} keys" for c in self.channels]


def export_scene(scene: Scene, path: str | Path, *, overwrite: bool = False,
                 fps: float | None = None) -> ExportResult:
    """Write `scene` to `path` (.gltf or .glb); `fps` sets the baking rate (default scene's)."""
    out = Path(path)
    if out.suffix.lower() not in GLTF_SUFFIXES:
        raise SceneError(f"{out}: export needs a .gltf or .glb file name")
    if out.exists() and not overwrite:
        raise SceneError(f"{out}: already exists; pass overwrite (--force) to replace it")
    channels, static = scene_channels(scene, fps)
    doc, blob = build_document(scene, channels, static)
    data = glb_bytes(doc, blob) if out.suffix.lower() == ".glb" else gltf_bytes(doc, blob)
    write_atomic(out, data, overwrite)
    return ExportResult(out, tuple(scene.names), tuple(channels), static)


# --------------------------------------------------------------------------- channels


def scene_channels(scene: Scene, fps: float | None = None
                   ) -> tuple[list[ExportChannel], dict[int, dict[str, F64]]]:
    """Exact or baked channels for every object, and the constant parts as rest values."""
    rate = float(fps) if fps is not None else scene.fps
    if not rate > 0:
        raise SceneError(f"export fps must be > 0, got {fps}")
    channels: list[ExportChannel] = []
    static: dict[int, dict[str, F64]] = {}
    probe_t = np.linspace(0.0, scene.duration, PROBE_TIMES)
    probe = _Probe(probe_t, scene.evaluate_many(probe_t))
    for oi, track in enumerate(scene.objects):
        exact = {"translation": exact_translation(track, oi),
                 "rotation": exact_rotation(scene, track, oi)}
        baker = None
        for path in ("translation", "rotation", "scale"):
            ch = exact.get(path)
            if ch is None:
                if baker is None:
                    baker = _Baker(_object_sampler(scene, oi, probe),
                                   bake_times(scene, track, rate))
                ch = baker.channel(oi, path)
            if ch is None:
                continue
            if ch.times.shape[0] == 1:
                static.setdefault(oi, {})[path] = ch.values[0]
            else:
                channels.append(ch)
    return channels, static


Sampler = Callable[[F64], dict[str, F64]]


def _object_sampler(scene: Scene, oi: int, probe: Any) -> Sampler:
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
class _Probe:
    """The whole scene evaluated once at a few times, to check per-track shortcuts."""

    times: F64
    poses: Any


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


def _f32_times(t: F64) -> F64:
    """Times as they will be stored (float32), strictly increasing."""
    t32 = np.unique(np.asarray(t, dtype=np.float32)).astype(np.float64)
    return t32[t32 >= 0.0]


def _is_linear_keys(track: Any) -> bool:
    """keys timing, linear easing everywhere, no loop, open path, rate-only time change."""
    spec = getattr(track, "spec", None)
    keys = getattr(spec, "keys", None)
    if spec is None or not keys or getattr(track, "timing", None) != "keys":
        return False
    eases = [spec.ease] + [k.ease for k in keys[:-1] if k.ease is not None]
    return (all(e.name == "linear" for e in eases) and track.loop == "once"
            and not getattr(track, "closed", False) and getattr(track, "parent", None) is None
            and float(track.key_times[0]) >= 0.0)


def exact_translation(track: Any, oi: int) -> ExportChannel | None:
    """LINEAR / CUBICSPLINE keys that reproduce the track exactly, or None (bake instead)."""
    if not _is_linear_keys(track) or track.family not in EXACT_FAMILIES:
        return None
    curve = track.curve
    n = track.key_times.shape[0]
    if curve.segment_count != n - 1 or not np.allclose(curve.breakpoints(), np.arange(n)) \
            or not np.allclose(curve.key_parameters(), np.arange(n)):
        return None
    times = np.asarray(track.key_times, dtype=np.float64) / track.rate
    if np.unique(times.astype(np.float32)).shape[0] != n:
        return None  # keys closer than float32 can tell apart
    coef = np.asarray(curve.coefficients, dtype=np.float64)  # (S, order, 3), highest first
    values = np.vstack([coef[:, -1], _poly_at_one(coef)[-1:]])
    if track.family == "linear":
        return ExportChannel(oi, "translation", "LINEAR", times, values, exact=True)
    td = np.diff(times)[:, None]
    right = coef[:, -2] / td  # dP/dτ at τ = 0, per second
    left = _derivative_at_one(coef) / td  # dP/dτ at τ = 1, per second
    zero = np.zeros((1, 3))
    return ExportChannel(oi, "translation", "CUBICSPLINE", times, values,
                         np.vstack([zero, left]), np.vstack([right, zero]), exact=True)


def _poly_at_one(coef: F64) -> F64:
    return coef.sum(axis=1)


def _derivative_at_one(coef: F64) -> F64:
    order = coef.shape[1]
    powers = np.arange(order - 1, -1, -1, dtype=np.float64)  # exponent of each row
    return np.einsum("j,sjd->sd", powers, coef)


def exact_rotation(scene: Scene, track: Any, oi: int) -> ExportChannel | None:
    """LINEAR (slerp) key rotations when the track slerps its keys on key timing, else None."""
    if not _is_linear_keys(track) or getattr(track, "orientation", None) != "keys" \
            or getattr(track, "rotation", None) != "slerp":
        return None
    times = np.asarray(track.key_times, dtype=np.float64) / track.rate
    q = np.asarray(scene.evaluate_many(times).quaternions[:, oi], dtype=np.float64)
    return ExportChannel(oi, "rotation", "LINEAR", times, align_quaternions(q), exact=True)


def align_quaternions(q: F64) -> F64:
    """Flip signs so consecutive quaternions lie in one hemisphere (component continuity)."""
    d = np.einsum("ij,ij->i", q[1:], q[:-1])
    signs = np.cumprod(np.concatenate([[1.0], np.where(d < 0, -1.0, 1.0)]))
    return q * signs[:, None]


def bake_times(scene: Scene, track: Any, fps: float) -> F64:
    """Every frame n / fps in [0, duration], the end, and every key time of the track (and
    its loop repeats) inside that range with a sample `SEAM_GAP` before it, as
    float32-representable, strictly increasing times."""
    frames = np.arange(int(np.floor(scene.duration * fps + 1e-9)) + 1) / fps
    b = _breakpoints(track, scene.duration)
    # A sample just before each key too: where a loop wraps, the value jumps there, and the
    # pair (left limit, right value) keeps the jump out of the frame interval.
    before = b - np.maximum(SEAM_GAP, np.abs(b) * FLOAT32_GAP)
    t = np.concatenate([frames, [scene.duration], b, before])
    t = _f32_times(t[(t >= 0) & (t <= scene.duration + SAME_TIME)])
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


class _Baker:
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
            v, left, right = self.values(path)
            for j, frac in enumerate(CHECK_FRACTIONS):
                bad |= _misses(v, left, right, td, frac, actual[j], path == "rotation")
        fine = td > 4 * SAME_TIME + np.abs(self.times[1:]) * FLOAT32_GAP
        return _f32_times(probes[:, bad & fine].ravel())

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


def _misses(v: F64, left: F64, right: F64, td: F64, frac: float, want: F64,
            rotation: bool) -> NDArray[np.bool_]:
    """Per interval: does the glTF cubic at τ = frac miss `want` by > BAKE_TOLERANCE?

    An error estimate for baking only (playback of the exported file is the viewer's job):
    the Appendix C Hermite basis with tangents × t_d, normalised for rotations.
    """
    t2, t3 = frac * frac, frac ** 3
    d = td[:, None]
    guess = ((2 * t3 - 3 * t2 + 1) * v[:-1] + d * (t3 - 2 * t2 + frac) * right[:-1]
             + (3 * t2 - 2 * t3) * v[1:] + d * (t3 - t2) * left[1:])
    if rotation:
        guess /= np.linalg.norm(guess, axis=1, keepdims=True)
        want = want * np.where(np.einsum("tc,tc->t", guess, want) < 0, -1.0, 1.0)[:, None]
    return np.asarray(np.abs(guess - want).max(axis=1) > BAKE_TOLERANCE)


# --------------------------------------------------------------------------- document


class _Buffer:
    """One binary buffer of 4-byte aligned float32 views; accessors appended as they come."""

    def __init__(self, doc: gl.GLTF2) -> None:
        self.doc = doc
        self.parts: list[bytes] = []
        self.length = 0

    def add(self, array: F64, atype: str, target: int | None = None,
            bounds: bool = False) -> int:
        data: F32 = np.ascontiguousarray(array, dtype="<f4")
        raw = data.tobytes()
        self.doc.bufferViews.append(gl.BufferView(buffer=0, byteOffset=self.length,
                                                  byteLength=len(raw), target=target))
        self.parts.append(raw + b"\0" * (-len(raw) % 4))
        self.length += len(raw) + (-len(raw) % 4)
        rows = data.reshape(data.shape[0], -1)
        acc = gl.Accessor(bufferView=len(self.doc.bufferViews) - 1, componentType=gl.FLOAT,
                          count=rows.shape[0], type=atype)
        if bounds:
            acc.min = [float(v) for v in rows.min(axis=0)]
            acc.max = [float(v) for v in rows.max(axis=0)]
        self.doc.accessors.append(acc)
        return len(self.doc.accessors) - 1

    def blob(self) -> bytes:
        return b"".join(self.parts)


def dart_geometry(size: float) -> tuple[F64, F64]:
    """Flat-shaded dart (non-indexed): positions (12, 3) scaled to `size`, unit normals."""
    tri = np.array(DART_TRIANGLES, dtype=np.float64)  # (4, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return (tri * size).reshape(-1, 3), np.repeat(n, 3, axis=0)


def build_document(scene: Scene, channels: list[ExportChannel],
                   static: dict[int, dict[str, F64]]) -> tuple[gl.GLTF2, bytes]:
    """The glTF document (pygltflib) and its single binary buffer."""
    doc = gl.GLTF2(asset=gl.Asset(version="2.0", generator="inbetween"), scene=0)
    buf = _Buffer(doc)
    lo, hi = scene.bounds()
    size = max(float(np.linalg.norm(hi - lo)) * DART_FRACTION, 1e-3)
    pos, nrm = dart_geometry(size)
    pos_acc = buf.add(pos, gl.VEC3, gl.ARRAY_BUFFER, bounds=True)
    nrm_acc = buf.add(nrm, gl.VEC3, gl.ARRAY_BUFFER)
    for oi, track in enumerate(scene.objects):
        color = [float(c) for c in track.color] + [1.0]
        doc.materials.append(gl.Material(
            name=track.name, doubleSided=True,
            pbrMetallicRoughness=gl.PbrMetallicRoughness(
                baseColorFactor=color, metallicFactor=0.0, roughnessFactor=0.7)))
        doc.meshes.append(gl.Mesh(name=f"{track.name} dart", primitives=[gl.Primitive(
            attributes=gl.Attributes(POSITION=pos_acc, NORMAL=nrm_acc), material=oi)]))
        rest = static.get(oi, {})
        doc.nodes.append(gl.Node(name=track.name, mesh=oi, **{
            k: [float(x) for x in v] for k, v in rest.items()}))
    doc.scenes.append(gl.Scene(name=scene.title, nodes=list(range(len(scene.objects)))))
    if channels:
        doc.animations.append(_animation(scene, channels, buf))
    doc.buffers.append(gl.Buffer(byteLength=buf.length))
    return doc, buf.blob()


def _animation(scene: Scene, channels: list[ExportChannel], buf: _Buffer) -> gl.Animation:
    anim = gl.Animation(name=scene.title)
    inputs: dict[bytes, int] = {}  # baked channels share one time accessor
    for ch in channels:
        key = ch.times.astype("<f4").tobytes()
        if key not in inputs:
            inputs[key] = buf.add(ch.times, gl.SCALAR, bounds=True)
        atype = gl.VEC4 if ch.path == "rotation" else gl.VEC3
        if ch.interpolation == "CUBICSPLINE":
            assert ch.in_tangents is not None and ch.out_tangents is not None
            out = np.stack([ch.in_tangents, ch.values, ch.out_tangents], axis=1)
            out = out.reshape(-1, ch.values.shape[1])
        else:
            out = ch.values
        output = buf.add(out, atype)
        anim.samplers.append(gl.AnimationSampler(input=inputs[key], output=output,
                                                 interpolation=ch.interpolation))
        anim.channels.append(gl.AnimationChannel(
            sampler=len(anim.samplers) - 1,
            target=gl.AnimationChannelTarget(node=ch.object_index, path=ch.path)))
    return anim


# --------------------------------------------------------------------------- writing


def gltf_bytes(doc: gl.GLTF2, blob: bytes) -> bytes:
    """A .gltf: JSON with the buffer embedded as a base64 data URI."""
    doc.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(
        blob).decode("ascii")
    return doc.gltf_to_json(indent=None).encode("utf-8")


def glb_bytes(doc: gl.GLTF2, blob: bytes) -> bytes:
    """A .glb: 12-byte header, JSON chunk (space-padded), BIN chunk (zero-padded)."""
    text = doc.gltf_to_json(separators=(",", ":"), indent=None).encode("utf-8")
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    total = GLB_HEADER.size + 8 + len(text) + 8 + len(blob)
    return b"".join([GLB_HEADER.pack(GLB_MAGIC, 2, total),
                     struct.pack("<II", len(text), CHUNK_JSON), text,
                     struct.pack("<II", len(blob), CHUNK_BIN), blob])


def write_atomic(path: Path, data: bytes, overwrite: bool) -> None:
    """Write to a temporary file beside `path`, then rename (or hard-link: no clobber)."""
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise SceneError(f"{path}: cannot write there: {exc.strerror or exc}") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        if overwrite:
            os.replace(tmp, path)
        else:
            try:
                os.link(tmp, path)
            except FileExistsError:
                raise SceneError(f"{path}: already exists; pass overwrite (--force) to "
                                 "replace it") from None
    except OSError as exc:
        raise SceneError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
