"""glTF animations: pick a clip, read its channels and check them (glTF 2.0 §3.11).

A channel is a sampler (input times, output values, interpolation) aimed at one node's
translation, rotation, scale or morph weights. Every check names the file, the animation,
the channel (with its node and path) and the problem, in one `SceneError` line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.gltf_accessors import accessor_info, read_accessor
from anim.gltf_io import GltfFile
from anim.gltf_limits import QUANTISED_ROTATION_STEPS, UNIT_QUATERNION_TOLERANCE
from anim.gltf_nodes import NodeInfo

F64 = NDArray[np.float64]
PATH_SIZES = {"translation": 3, "rotation": 4, "scale": 3, "weights": 1}
INTERPOLATIONS = ("LINEAR", "STEP", "CUBICSPLINE")

__all__ = ["Channel", "ChannelHeader", "Clip", "clip_headers", "pick_animation", "read_clip"]


@dataclass(frozen=True)
class ChannelHeader:
    """What `info` lists about one channel, read from accessor headers only (no decoding)."""

    node: int | None
    node_name: str
    path: str
    interpolation: str
    keys: int
    sampler: dict[str, Any]
    where: str  # 'animation "x" (#0), channel 1 (node "Box" rotation)' for messages


@dataclass(frozen=True)
class Channel:
    """One decoded, checked channel. For CUBICSPLINE, tangents are as stored (per second)."""

    node: int
    path: str
    interpolation: str  # LINEAR | STEP | CUBICSPLINE
    times: F64  # (K,)
    values: F64  # (K, C)
    in_tangents: F64 | None = None  # (K, C) a_k
    out_tangents: F64 | None = None  # (K, C) b_k


@dataclass(frozen=True)
class Clip:
    index: int
    name: str  # "" when the file gives none
    channels: tuple[Channel, ...]
    unsupported: tuple[ChannelHeader, ...]  # weights channels: not supported, listed
    end: float  # the last key time over every channel, unsupported ones included


def animation_label(anim: dict[str, Any], index: int) -> str:
    name = anim.get("name")
    return f'animation "{name}" (#{index})' if isinstance(name, str) and name else (
        f"animation #{index}")


def pick_animation(gf: GltfFile, animation: str | int | None) -> int:
    """Index of the clip named or numbered by `animation` (default: the first)."""
    anims = gf.items("animations")
    if not anims:
        raise gf.fail("has no animations; inbetween needs at least one animated node")
    if animation is None:
        return 0
    names = [a.get("name") if isinstance(a, dict) else None for a in anims]
    if isinstance(animation, str):
        if animation in names:
            return names.index(animation)
        if not animation.strip().lstrip("-").isdigit():
            listed = ", ".join(repr(n) if n else f"#{i}" for i, n in enumerate(names))
            raise gf.fail(f"no animation named {animation!r}; animations: {listed}")
        animation = int(animation)
    if isinstance(animation, bool) or not 0 <= animation < len(anims):
        raise gf.fail(f"animation index {animation} is out of range; the file has "
                      f"{len(anims)} (0..{len(anims) - 1})")
    return animation


def clip_headers(gf: GltfFile, index: int, nodes: list[NodeInfo]) -> list[ChannelHeader]:
    """The channels of animations[index], checked structurally (targets, samplers, counts)."""
    anim = gf.item("animations", index, "an animation")
    label = animation_label(anim, index)
    channels, samplers = anim.get("channels"), anim.get("samplers")
    if not isinstance(channels, list) or not isinstance(samplers, list):
        raise gf.fail(f"{label}: needs 'channels' and 'samplers' arrays")
    out, seen = [], set()
    for ci, ch in enumerate(channels):
        where = f"{label}, channel {ci}"
        header = _header(gf, ch, samplers, nodes, where)
        if header is None:
            continue
        if (header.node, header.path) in seen:
            raise gf.fail(f"{where} (node \"{header.node_name}\" {header.path}): a second "
                          "channel for the same node and path")
        seen.add((header.node, header.path))
        out.append(header)
    return out


def _header(gf: GltfFile, ch: Any, samplers: list[Any], nodes: list[NodeInfo],
            where: str) -> ChannelHeader | None:
    if not isinstance(ch, dict) or not isinstance(ch.get("target"), dict):
        raise gf.fail(f"{where}: a channel needs a 'target' object")
    target = ch["target"]
    path = target.get("path")
    if path not in PATH_SIZES:
        raise gf.fail(f"{where}: target.path {path!r} is not one of {', '.join(PATH_SIZES)}")
    node = target.get("node")
    if node is None:  # allowed by the spec (extensions): the channel is ignored
        return None
    if isinstance(node, bool) or not isinstance(node, int) or not 0 <= node < len(nodes):
        raise gf.fail(f"{where} ({path}): targets node {node!r}, but the file has "
                      f"{len(nodes)} nodes")
    where = f"{where} (node \"{nodes[node].name}\" {path})"
    si = ch.get("sampler")
    if isinstance(si, bool) or not isinstance(si, int) or not 0 <= si < len(samplers) \
            or not isinstance(samplers[si], dict):
        raise gf.fail(f"{where}: sampler {si!r} does not exist ({len(samplers)} samplers)")
    sampler = samplers[si]
    interp = sampler.get("interpolation", "LINEAR")
    if interp not in INTERPOLATIONS:
        raise gf.fail(f"{where}: interpolation {interp!r} is not one of "
                      f"{', '.join(INTERPOLATIONS)}")
    inp = accessor_info(gf, sampler.get("input"), f"{where}: input")
    outp = accessor_info(gf, sampler.get("output"), f"{where}: output")
    if inp.type != "SCALAR":
        raise gf.fail(f"{where}: input {inp.label} must be SCALAR times, not {inp.type}")
    _check_output_shape(gf, inp.count, outp.count, outp.type, path, interp, where)
    return ChannelHeader(node, nodes[node].name, path, interp, inp.count, sampler, where)


def _check_output_shape(gf: GltfFile, keys: int, count: int, atype: str, path: str,
                        interp: str, where: str) -> None:
    want = {"translation": "VEC3", "rotation": "VEC4", "scale": "VEC3", "weights": "SCALAR"}
    if atype != want[path]:
        raise gf.fail(f"{where}: output must be {want[path]}, not {atype}")
    per_key = 3 if interp == "CUBICSPLINE" else 1
    if path == "weights":
        if count % (keys * per_key):
            raise gf.fail(f"{where}: {count} weights do not divide into {keys} keys")
        return
    if count != keys * per_key:
        detail = (f"CUBICSPLINE needs 3 x {keys} = {3 * keys} (in-tangent, value, "
                  f"out-tangent per key)" if per_key == 3 else f"{interp} needs {keys}")
        raise gf.fail(f"{where}: output has {count} values for {keys} key times; {detail}")


def read_clip(gf: GltfFile, index: int, nodes: list[NodeInfo]) -> Clip:
    """Decode and check every translation/rotation/scale channel of animations[index]."""
    anim = gf.item("animations", index, "an animation")
    headers = clip_headers(gf, index, nodes)
    channels = tuple(_decode(gf, h) for h in headers if h.path != "weights")
    unsupported = tuple(h for h in headers if h.path == "weights")
    ends = [float(ch.times[-1]) for ch in channels]
    for h in unsupported:
        times = read_accessor(gf, h.sampler["input"], f"{h.where}: input")[:, 0]
        _check_times(gf, times, h.where)
        ends.append(float(times[-1]))
    name = anim.get("name") if isinstance(anim.get("name"), str) else ""
    return Clip(index, str(name), channels, unsupported, max(ends, default=0.0))


def _decode(gf: GltfFile, h: ChannelHeader) -> Channel:
    where = h.where
    times = read_accessor(gf, h.sampler["input"], f"{where}: input")[:, 0]
    _check_times(gf, times, where)
    out = read_accessor(gf, h.sampler["output"], f"{where}: output")
    if not np.isfinite(out).all():
        bad = int(np.argmax(~np.isfinite(out).all(axis=1)))
        raise gf.fail(f"{where}: output value {bad} is not finite")
    assert h.node is not None
    size = PATH_SIZES[h.path]
    if h.interpolation == "CUBICSPLINE":
        triple = out.reshape(times.shape[0], 3, size)
        ch = Channel(h.node, h.path, h.interpolation, times, triple[:, 1].copy(),
                     triple[:, 0].copy(), triple[:, 2].copy())
    else:
        ch = Channel(h.node, h.path, h.interpolation, times, out)
    if h.path == "rotation":
        step = accessor_info(gf, h.sampler["output"], where).quantisation_step()
        _check_unit(gf, ch.values, where, step)
    return ch


def _check_times(gf: GltfFile, times: F64, where: str) -> None:
    if not np.isfinite(times).all():
        raise gf.fail(f"{where}: key time {int(np.argmax(~np.isfinite(times)))} is not finite")
    bad = np.flatnonzero(np.diff(times) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        now, before = float(times[k]), float(times[k - 1])
        raise gf.fail(f"{where}: key times are not strictly increasing: key {k} at "
                      f"{now!r} s is not after key {k - 1} at {before!r} s")


def _check_unit(gf: GltfFile, q: F64, where: str, step: float) -> None:
    norms = np.linalg.norm(q, axis=1)
    tol = max(UNIT_QUATERNION_TOLERANCE, QUANTISED_ROTATION_STEPS * step)
    bad = np.flatnonzero(np.abs(norms - 1.0) > tol)
    if bad.size:
        k = int(bad[0])
        raise gf.fail(f"{where}: rotation key {k} has length {norms[k]:.6g}, not 1 "
                      "(glTF rotations are unit quaternions)")
