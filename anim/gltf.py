"""Import glTF 2.0 animation (.gltf with external or base64 buffers, .glb) as scene data.

`import_gltf(path, animation=None)` turns one clip into **scene data** — the plain dict a
scene file parses to (scenes/README.md, per-channel objects) — so it is loaded, edited and
rebuilt like any scene: `anim.scene_schema.parse_scene` + `anim.scene.build_scene`.

Mapping (DESIGN.md "Channels and glTF", glTF 2.0 §3.11 and Appendix C):
- one object per animated node, named after the node (unnamed: `node<index>`), one per
  static node with a mesh (constant channels: drawn at rest, so the whole model shows), plus
  every non-animated ancestor, so `parent` keeps the hierarchy (world = parent_world · T·R·S);
- channels translation / rotation / scale with the sampler's times and values; LINEAR
  translation/scale → "linear", LINEAR rotation → "slerp", STEP → "step", CUBICSPLINE →
  "cubicspline" with `in_tangents` / `out_tangents` exactly as stored (units per second);
- a channel the clip does not animate holds the node's rest value (its T/R/S, or its
  decomposed `matrix`) as a one-key constant; identity rotation/scale are left out;
- a node with a mesh takes its base colour factor as the object's `color`.

Meshes are not scene data: `GltfImport.meshes` maps object name → `NodeMesh` (a flat triangle
soup in the node's local frame plus base colours) for the drawing side, which draws them rigidly.
Morph-target weights and skins are not supported: they are listed in `GltfImport.notes` and
such nodes are drawn at rest.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from anim.gltf_channels import Channel, ChannelHeader, Clip, clip_headers, pick_animation, read_clip
from anim.gltf_io import GltfFile, is_gltf_path, read_gltf_file
from anim.gltf_mesh import NodeMesh, read_mesh
from anim.gltf_nodes import NodeInfo, read_nodes

if TYPE_CHECKING:
    from anim.scene import Scene

log = logging.getLogger(__name__)

SCENE_INTERPOLATION = {
    ("translation", "LINEAR"): "linear", ("scale", "LINEAR"): "linear",
    ("rotation", "LINEAR"): "slerp",
}
DEFAULT_FPS = 30.0
# Required extensions: compressed buffer views hide the animation data itself; compressed
# meshes only lose the mesh; quantised attributes are ordinary normalized accessors.
UNREADABLE_EXTENSIONS = ("EXT_meshopt_compression", "KHR_meshopt_compression")
MESH_ONLY_EXTENSIONS = ("KHR_draco_mesh_compression",)
HARMLESS_EXTENSIONS = ("KHR_mesh_quantization", "KHR_materials_unlit", "KHR_texture_transform")

__all__ = [
    "ClipInfo",
    "GltfImport",
    "build_gltf",
    "gltf_info",
    "import_gltf",
    "info_lines",
    "is_gltf_path",
    "load_gltf",
]


@dataclass(frozen=True)
class GltfImport:
    """One imported clip: scene data, meshes by object name, and what was not imported."""

    data: dict[str, Any]  # scene data (per-channel objects): parse_scene accepts it
    meshes: dict[str, NodeMesh]  # object name → rigid mesh (only nodes that have one)
    node_index: dict[str, int]  # object name → glTF node index
    animation: int
    animation_name: str
    notes: tuple[str, ...] = field(default=())  # e.g. 'node "Cube": morph weights not supported'


@dataclass(frozen=True)
class ClipInfo:
    """What `info` prints about one animation: its channels and their time range."""

    index: int
    name: str
    start: float
    end: float
    channels: tuple[ChannelHeader, ...]


def import_gltf(path: str | Path, animation: str | int | None = None,
                fps: float = DEFAULT_FPS) -> GltfImport:
    """Scene data for one clip of a .gltf/.glb (`animation`: name or index, default first)."""
    gf = read_gltf_file(path)
    notes = extension_notes(gf)
    nodes = read_nodes(gf)
    clip = read_clip(gf, pick_animation(gf, animation), nodes)
    by_node: dict[int, dict[str, Channel]] = {}
    for ch in clip.channels:
        by_node.setdefault(ch.node, {})[ch.path] = ch
    notes += [f'node "{h.node_name}": morph weights not supported (drawn at rest)'
              for h in clip.unsupported]
    animated = set(by_node) | {h.node for h in clip.unsupported if h.node is not None}
    included = _with_ancestors(animated | {n.index for n in nodes if n.mesh is not None}, nodes,
                               {n.index for n in _with_ancestors(animated, nodes)})
    objects, meshes = _objects(gf, included, nodes, by_node, notes)
    for note in notes:
        log.warning("%s: %s", gf.where, note)
    data = {"title": _title(gf, clip), "fps": float(fps), "duration": _duration(clip, fps),
            "objects": objects}
    return GltfImport(data, meshes, {n.name: n.index for n in included}, clip.index,
                      clip.name, tuple(notes))


def _objects(gf: GltfFile, included: list[NodeInfo], nodes: list[NodeInfo],
             by_node: dict[int, dict[str, Channel]], notes: list[str]
             ) -> tuple[list[dict[str, Any]], dict[str, NodeMesh]]:
    """Scene-data objects and rigid meshes of the included nodes (skins noted in `notes`)."""
    meshes: dict[str, NodeMesh] = {}
    objects = []
    for node in included:
        mesh = read_mesh(gf, node.mesh) if node.mesh is not None else None
        if mesh is not None:
            meshes[node.name] = mesh
        if isinstance(gf.items("nodes")[node.index].get("skin"), int):
            notes.append(f'node "{node.name}": skinning not supported (drawn rigid)')
        objects.append(_object(node, nodes, by_node.get(node.index, {}), mesh))
    return objects, meshes


def load_gltf(path: str | Path, animation: str | int | None = None,
              fps: float = DEFAULT_FPS) -> Scene:
    """The built `Scene` of one clip (import_gltf, then build_gltf)."""
    return build_gltf(import_gltf(path, animation, fps), path)


def build_gltf(imported: GltfImport, path: str | Path) -> Scene:
    """The `Scene` of imported scene data, through the ordinary parse_scene + build_scene.

    The scene carries the import's meshes and notes (`Scene.meshes`, `Scene.notes`: the
    drawing side draws both). Imported lazily:
    `anim.scene` may itself hand .gltf/.glb paths to this module.
    """
    from anim.scene import build_scene
    from anim.scene_schema import parse_scene

    spec = parse_scene(imported.data, str(path), Path(path))
    scene = build_scene(spec, str(path))
    # camera=None: the default camera again, now framing the meshes too (glTF scene data
    # has no camera of its own)
    return scene.replace(meshes=imported.meshes, notes=imported.notes, camera=None)


def extension_notes(gf: GltfFile) -> list[str]:
    """Notes on required extensions; those that hide animation data are refused outright."""
    required = gf.doc.get("extensionsRequired", [])
    if not isinstance(required, list):
        raise gf.fail("extensionsRequired must be an array of names")
    notes = []
    for name in required:
        if name in UNREADABLE_EXTENSIONS:
            raise gf.fail(f"requires extension {name!r}, which inbetween cannot read "
                          "(compressed buffer data); decompress the file first")
        if name in MESH_ONLY_EXTENSIONS:
            notes.append(f"extension {name!r}: compressed meshes not supported (drawn as darts)")
        elif name not in HARMLESS_EXTENSIONS:
            notes.append(f"extension {name!r} is required but not supported (ignored)")
    return notes


def _with_ancestors(animated: set[int], nodes: list[NodeInfo],
                    first: set[int] | None = None) -> list[NodeInfo]:
    """The given nodes (animated ones and those with a mesh, which are drawn even when
    static) and all their ancestors, parents before children: by depth, then those in
    `first` (the animated nodes and their ancestors, so the HUD describes a moving
    object first), then index."""
    keep: set[int] = set()
    for i in animated:
        j: int | None = i
        while j is not None and j not in keep:
            keep.add(j)
            j = nodes[j].parent
    lead = keep if first is None else first
    return sorted((nodes[i] for i in keep),
                  key=lambda n: (_depth(n, nodes), n.index not in lead, n.index))


def _depth(node: NodeInfo, nodes: list[NodeInfo]) -> int:
    d, j = 0, node.parent
    while j is not None:
        d, j = d + 1, nodes[j].parent
    return d


def _object(node: NodeInfo, nodes: list[NodeInfo], channels: dict[str, Channel],
            mesh: NodeMesh | None) -> dict[str, Any]:
    obj: dict[str, Any] = {"name": node.name}
    if node.parent is not None:
        obj["parent"] = nodes[node.parent].name
    rest = {"translation": node.translation, "rotation": node.rotation, "scale": node.scale}
    for path in ("translation", "rotation", "scale"):
        if path in channels:
            obj[path] = channel_data(channels[path])
        elif path == "translation" or not _is_identity(path, rest[path]):
            obj[path] = {"times": np.zeros(1), "values": rest[path][None, :].copy(),
                         "interpolation": "step"}
    if mesh is not None:
        obj["color"] = list(mesh.base_color[:3])
    return obj


def _is_identity(path: str, value: np.ndarray) -> bool:
    """Identity rotation (either sign: −w is the same rotation) or unit scale."""
    if path == "rotation":
        return bool(np.all(value[:3] == 0.0) and abs(value[3]) == 1.0)
    return bool(np.all(value == 1.0))


def channel_data(ch: Channel) -> dict[str, Any]:
    """A scene-data channel table from a decoded glTF channel (arrays, not copies)."""
    interp = SCENE_INTERPOLATION.get((ch.path, ch.interpolation), ch.interpolation.lower())
    out: dict[str, Any] = {"times": ch.times, "values": ch.values, "interpolation": interp}
    if ch.interpolation == "CUBICSPLINE":
        out["in_tangents"] = ch.in_tangents
        out["out_tangents"] = ch.out_tangents
    return out


def _title(gf: GltfFile, clip: Clip) -> str:
    label = clip.name or f"animation {clip.index}"
    return f"{gf.path.stem}: {label}"


def _duration(clip: Clip, fps: float) -> float:
    """The clip's length: the last key time over its channels (at least one frame)."""
    return max(clip.end, 1.0 / fps)


# --------------------------------------------------------------------------- info


def gltf_info(path: str | Path) -> list[ClipInfo]:
    """Every clip's channels, interpolations and key counts (headers only: fast)."""
    from anim.gltf_accessors import accessor_info

    gf = read_gltf_file(path)
    nodes = read_nodes(gf)
    pick_animation(gf, None)  # no animations → the one clear error
    out = []
    for i, anim in enumerate(gf.items("animations")):
        headers = clip_headers(gf, i, nodes)
        lo, hi = [], []
        for h in headers:
            acc = accessor_info(gf, h.sampler["input"], h.where).raw
            if isinstance(acc.get("min"), list) and isinstance(acc.get("max"), list):
                lo.append(float(acc["min"][0]))
                hi.append(float(acc["max"][0]))
        name = anim.get("name") if isinstance(anim.get("name"), str) else ""
        out.append(ClipInfo(i, str(name), min(lo, default=0.0), max(hi, default=0.0),
                            tuple(headers)))
    return out


def info_lines(path: str | Path) -> list[str]:
    """Human-readable lines for `inbetween info FILE.gltf`."""
    lines = []
    for clip in gltf_info(path):
        label = f'"{clip.name}"' if clip.name else "(unnamed)"
        lines.append(f"animation {clip.index} {label}: {len(clip.channels)} channels, "
                     f"t = {clip.start:g}..{clip.end:g} s")
        for h in clip.channels:
            extra = "  (morph weights: not supported)" if h.path == "weights" else ""
            lines.append(f"  node \"{h.node_name}\" {h.path}: {h.interpolation}, "
                         f"{h.keys} keys{extra}")
    return lines
