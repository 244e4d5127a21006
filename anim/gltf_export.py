"""Export a Scene as glTF 2.0 (.gltf with an embedded base64 buffer, or .glb).

One node per object, each carrying a small dart mesh (nose +x, top +y, as inbetween draws
it) in the object's colour, and one animation with translation and rotation channels (and
scale when it changes). Nodes are roots holding the object's world pose, so any glTF player
shows what inbetween shows.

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

`export_data` writes per-channel scene data (what anim.gltf imports) without building a
Scene, every channel exact: glTF → scene data → glTF is lossless.

Modules: anim.gltf_exact (the exact mappings), anim.gltf_bake (sampling and refinement),
anim.gltf_document (nodes, dart mesh, buffer, .gltf/.glb bytes); this one decides per channel
and writes. The file is written atomically (temporary file + rename) and never over an existing file
unless `overwrite=True`.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from anim.errors import SceneError
from anim.gltf_bake import (
    Baker,
    ExportChannel,
    Probe,
    bake_times,
    data_key_times,
    object_sampler,
)
from anim.gltf_document import ExportNode, build_document, dart_size, glb_bytes, gltf_bytes
from anim.gltf_exact import channels_view, exact_from_data, exact_rotation, exact_translation
from anim.gltf_io import GLTF_SUFFIXES
from anim.scene_schema import PALETTE, check_option

if TYPE_CHECKING:
    from anim.scene import Scene

F64 = NDArray[np.float64]

__all__ = ["ExportChannel", "ExportResult", "export_data", "export_scene", "scene_channels"]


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
                 fps: float | None = None, data: Mapping[str, Any] | None = None
                 ) -> ExportResult:
    """Write `scene` to `path` (.gltf or .glb); `fps` sets the baking rate (default scene's).

    Per-channel objects export as their own channels, exactly, where nothing retimes them
    (no parent, loop, rate or easing): read from the built track, or from `data`, the scene
    data the scene was built from, unchanged (e.g. `import_gltf(...).data`), when given.
    """
    out = _destination(path, overwrite)
    channels, static = scene_channels(scene, fps, data)
    nodes = [ExportNode(o.name, _rgb(o.color)) for o in scene.objects]
    lo, hi = scene.bounds()
    _write(out, build_document(nodes, scene.title, dart_size(lo, hi), channels, static),
           overwrite)
    return ExportResult(out, tuple(scene.names), tuple(channels), static)


def export_data(data: Mapping[str, Any], path: str | Path, *, overwrite: bool = False
                ) -> ExportResult:
    """Write per-channel scene data straight to glTF, every channel exact (no Scene built).

    Every object must be channels only (no keys, parent, loop, rate or easing), as
    `anim.gltf.import_gltf` makes them: glTF → scene data → glTF is lossless.
    """
    out = _destination(path, overwrite)
    objs = data.get("objects")
    if not isinstance(objs, list | tuple) or not objs:
        raise SceneError(f"{out}: scene data needs a non-empty 'objects' list")
    nodes: list[ExportNode] = []
    channels: list[ExportChannel] = []
    static: dict[int, dict[str, F64]] = {}
    for oi, obj in enumerate(objs):
        name = str(obj.get("name", f"object {oi}"))
        exact = exact_from_data(obj, oi)
        if exact is None:
            raise SceneError(f'{out}: object "{name}" is more than its channels (keys, parent, '
                             "loop, rate or easing): export the built scene instead")
        _collect(exact.values(), channels, static)
        try:
            color = check_option("color", obj["color"], name, SceneError) if "color" in obj \
                else PALETTE[oi % len(PALETTE)]
        except SceneError as exc:
            raise SceneError(f"{out}: {exc}") from None
        nodes.append(ExportNode(name, _rgb(color)))
    if len({n.name for n in nodes}) != len(nodes):
        raise SceneError(f"{out}: object names must be unique")
    title = str(data.get("title", out.stem))
    _write(out, build_document(nodes, title, _data_dart_size(channels), channels, static),
           overwrite)
    return ExportResult(out, tuple(n.name for n in nodes), tuple(channels), static)


def _destination(path: str | Path, overwrite: bool) -> Path:
    out = Path(path)
    if out.suffix.lower() not in GLTF_SUFFIXES:
        raise SceneError(f"{out}: export needs a .gltf or .glb file name")
    if out.exists() and not overwrite:
        raise SceneError(f"{out}: already exists; pass --overwrite to replace it")
    return out


def _write(out: Path, document: tuple[Any, bytes], overwrite: bool) -> None:
    doc, blob = document
    raw = glb_bytes(doc, blob) if out.suffix.lower() == ".glb" else gltf_bytes(doc, blob)
    write_atomic(out, raw, overwrite)


def _rgb(color: Any) -> tuple[float, float, float]:
    r, g, b = (float(c) for c in color)
    return (r, g, b)


def _data_dart_size(channels: list[ExportChannel]) -> float:
    points = [c.values for c in channels if c.path == "translation"]
    if not points:
        return dart_size(np.zeros(3), np.ones(3))
    allp = np.vstack(points)
    return dart_size(allp.min(axis=0), allp.max(axis=0))


# --------------------------------------------------------------------------- channels


def scene_channels(scene: Scene, fps: float | None = None,
                   data: Mapping[str, Any] | None = None
                   ) -> tuple[list[ExportChannel], dict[int, dict[str, F64]]]:
    """Exact or baked channels for every object, and the constant parts as rest values."""
    rate = float(fps) if fps is not None else scene.fps
    if not rate > 0:
        raise SceneError(f"export fps must be > 0, got {fps}")
    by_name = {o.get("name"): o for o in (data or {}).get("objects", [])}
    channels: list[ExportChannel] = []
    static: dict[int, dict[str, F64]] = {}
    probe = Probe.of(scene)
    for oi, track in enumerate(scene.objects):
        given = by_name.get(track.name) or channels_view(track)
        from_data = exact_from_data(given, oi) if given is not None else None
        if from_data is not None:
            _collect(from_data.values(), channels, static)
            continue
        exact = {"translation": exact_translation(track, oi),
                 "rotation": exact_rotation(scene, track, oi)}
        baker: Baker | None = None
        found: list[ExportChannel] = []
        for path in ("translation", "rotation", "scale"):
            ch = exact.get(path)
            if ch is None:
                if baker is None:  # built once per object, only when something is baked
                    keys = data_key_times(by_name, track.name) if by_name else None
                    baker = Baker(object_sampler(scene, oi, probe),
                                  bake_times(scene, track, rate, keys))
                ch = baker.channel(oi, path)
            if ch is not None:
                found.append(ch)
        _collect(found, channels, static)
    return channels, static


def _collect(found: Iterable[ExportChannel], channels: list[ExportChannel],
             static: dict[int, dict[str, F64]]) -> None:
    """One-key channels become the node's rest value; the others are animated."""
    for ch in found:
        if ch.times.shape[0] == 1:
            static.setdefault(ch.object_index, {})[ch.path] = ch.values[0]
        else:
            channels.append(ch)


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
                raise SceneError(f"{path}: already exists; pass --overwrite to "
                                 "replace it") from None
    except OSError as exc:
        raise SceneError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
