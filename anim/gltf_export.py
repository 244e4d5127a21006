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

Modules: anim.gltf_exact (the exact mappings), anim.gltf_bake (sampling and refinement),
anim.gltf_document (nodes, dart mesh, buffer, .gltf/.glb bytes); this one decides per channel
and writes. The file is written atomically (temporary file + rename) and never over an existing file
unless `overwrite=True`.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from anim.errors import SceneError
from anim.gltf_bake import Baker, ExportChannel, Probe, bake_times, object_sampler
from anim.gltf_document import build_document, glb_bytes, gltf_bytes
from anim.gltf_exact import exact_rotation, exact_translation
from anim.gltf_io import GLTF_SUFFIXES

if TYPE_CHECKING:
    from anim.scene import Scene

F64 = NDArray[np.float64]

__all__ = ["ExportChannel", "ExportResult", "export_scene", "scene_channels"]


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
    probe = Probe.of(scene)
    for oi, track in enumerate(scene.objects):
        exact = {"translation": exact_translation(track, oi),
                 "rotation": exact_rotation(scene, track, oi)}
        baker: Baker | None = None
        for path in ("translation", "rotation", "scale"):
            ch = exact.get(path)
            if ch is None:
                if baker is None:  # built once per object, only when something is baked
                    baker = Baker(object_sampler(scene, oi, probe),
                                  bake_times(scene, track, rate))
                ch = baker.channel(oi, path)
            if ch is None:
                continue
            if ch.times.shape[0] == 1:
                static.setdefault(oi, {})[path] = ch.values[0]
            else:
                channels.append(ch)
    return channels, static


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
