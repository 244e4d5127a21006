"""Scenes: several ObjectTracks, a camera, fps and duration — loaded from TOML or JSON.

`load_scene(path)` reads and checks a file (anim.scene_schema) and builds the tracks; any
problem is one `SceneError` naming file, object and key. `Scene.evaluate(t)` evaluates all
objects at once through one batched engine (stacked coefficient tables), not a Python loop
per object.
"""

from __future__ import annotations

import dataclasses
import importlib.resources
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.curves import in_place_updates
from anim.engine import Engine, EngineResult
from anim.errors import AnimError, SceneError
from anim.file_read import is_gltf_path
from anim.hierarchy import Hierarchy, local_matrices
from anim.scene_schema import CameraSpec, SceneSpec, parse_scene, parse_text, read_file
from anim.timing import check_time, check_times
from anim.track import ObjectTrack

F64 = NDArray[np.float64]

__all__ = [
    "DEFAULT_SCENE",
    "Camera",
    "Scene",
    "SceneError",
    "ScenePoses",
    "load_scene",
    "load_scene_data",
    "loads_scene",
    "scene_path",
]


def scene_path(name: str) -> Path:
    """Path of a bundled scene file (works from a checkout and from an installed wheel).

    A checkout's own `scenes/` folder (beside `anim/`) comes first, so a worktree on the path
    uses its own scenes even where an editable install maps `anim.scenes` elsewhere.
    """
    local = Path(__file__).resolve().parent.parent / "scenes" / name
    if local.is_file():
        return local
    res = importlib.resources.files("anim.scenes").joinpath(name)
    return Path(str(res))


DEFAULT_SCENE: Path = scene_path("lecture.toml")
MESH_BOUND_SAMPLES = 33  # times the default camera poses a scene's meshes at to frame them
SAMPLES_PER_PASS = 262_144  # (time, object) samples per engine pass: ~100 MB of temporaries


@dataclass(frozen=True)
class Camera:
    """Where the scene is looked at from: eye, target, up (3,) and vertical fov in degrees."""

    eye: F64
    target: F64
    up: F64
    fov: float

    @classmethod
    def from_spec(cls, c: CameraSpec) -> Camera:
        return cls(np.array(c.eye), np.array(c.target), np.array(c.up), float(c.fov))


@dataclass(frozen=True)
class ScenePoses:
    """All objects at one time ((O, …) arrays) or at T times ((T, O, …))."""

    names: tuple[str, ...]
    positions: F64
    quaternions: F64
    u: F64
    s: F64
    speed: F64
    key_index: NDArray[np.intp]
    scale: F64 | None = None  # (…, O, 3) world scale; 1 where nothing scales
    matrices: F64 | None = None  # (…, O, 4, 4) world T·R·S when the scene has parents


class Scene:
    """An immutable set of tracks with camera and timing; `with_options` rebuilds."""

    def __init__(
        self,
        objects: Sequence[ObjectTrack],
        fps: float = 30.0,
        duration: float | None = None,
        camera: Camera | None = None,
        title: str = "untitled",
        path: Path | None = None,
        source: str | None = None,
        meshes: Mapping[str, Any] | None = None,
        notes: Sequence[str] = (),
    ) -> None:
        if not objects:
            raise SceneError("a scene needs at least one object")
        self.objects: list[ObjectTrack] = list(objects)
        self.fps = float(fps)
        if not self.fps > 0:
            raise SceneError(f"fps must be > 0, got {fps}")
        last = max(float(o.span[1]) / o.rate for o in self.objects)
        self.duration = float(duration) if duration is not None else last
        if not self.duration > 0:
            raise SceneError(f"duration must be > 0, got {self.duration}")
        self.title = title
        self.path = path
        # how messages name this scene: the file (or the name given to loads_scene)
        self.source = source if source is not None else (str(path) if path else title)
        self.hierarchy = _hierarchy(self.objects)
        # What a glTF import brings besides the tracks (anim.gltf): object name → rigid mesh
        # (`anim.gltf_mesh.NodeMesh`: node-local triangles and base colours), and the notes
        # on what was not imported (e.g. morph weights). Empty for TOML/JSON scenes.
        self.meshes: Mapping[str, Any] = dict(meshes or {})
        self.notes: tuple[str, ...] = tuple(notes)
        self._curves = [o.curve for o in self.objects]
        self._versions = [o._built_version for o in self.objects]
        self._updates_seen = in_place_updates()
        self.camera = camera if camera is not None else self._default_camera()

    @property
    def frame_count(self) -> int:
        """Frames n = 0 … frame_count − 1, frame n at t = n / fps (see `frame_count_at`)."""
        return self.frame_count_at(self.fps)

    @property
    def last_frame(self) -> int:
        """Number of the last frame: round(duration · fps) for `once`, one less if looping."""
        return self.frame_count - 1

    def frame_count_at(self, fps: float) -> int:
        """Frames at `fps`: 0 … round(duration · fps) inclusive when every object plays
        `once` (the last key is a frame); when any object loops, the last frame is the one
        before the wrap, round(duration · fps) − 1."""
        looping = any(o.loop != "once" for o in self.objects)
        return round(self.duration * fps) + (0 if looping else 1)

    @cached_property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    def object(self, name: str) -> ObjectTrack:
        for o in self.objects:
            if o.name == name:
                return o
        raise SceneError(f"no object named {name!r}; objects: {', '.join(self.names)}")

    @cached_property
    def _engine(self) -> Engine:
        """The batched engine over every object (built on first use)."""
        ObjectTrack.prepare(self.objects)
        return Engine(self.objects)

    def _current_engine(self) -> Engine:
        """The engine, after checking no object's curve was changed in place (tracks and
        scenes are immutable: an edit builds a new scene)."""
        if in_place_updates() != self._updates_seen:  # some curve was updated: which?
            if [c.version for c in self._curves] != self._versions:
                for o in self.objects:
                    o.check_current()
            self._updates_seen = in_place_updates()
        return self._engine

    def evaluate(self, t: float) -> ScenePoses:
        """Every object at clock time t: positions (O, 3), quaternions (O, 4), u, s, speed (O,),
        scale (O, 3); world space (parents applied) where objects have parents."""
        r, pos, quat, sc, mats = self._world(check_time(t, "t"), True)
        return ScenePoses(self.names, pos[0], quat[0], r.u[0], r.s[0], r.speed[0],
                          r.key_index[0], sc[0], None if mats is None else mats[0])

    def evaluate_many(self, times: ArrayLike, *, wrap: bool = True) -> ScenePoses:
        """Every object at T times: (T, O, 3), (T, O, 4), (T, O) … (`wrap=False`: one pass
        as if every loop mode were once)."""
        r, pos, quat, sc, mats = self._world(check_times(times), wrap)
        return ScenePoses(self.names, pos, quat, r.u, r.s, r.speed, r.key_index, sc, mats)

    def _world(self, t: F64, wrap: bool
               ) -> tuple[EngineResult, F64, F64, F64, F64 | None]:
        """The engine's result at checked times, and its positions, quaternions, scales and
        (with parents) matrices in world space."""
        engine = self._current_engine()
        step = max(1, SAMPLES_PER_PASS // len(self.objects))  # bounded working memory
        try:
            if t.size <= step:
                r = engine.evaluate(t, wrap=wrap)
            else:
                parts = [engine.evaluate(t[a : a + step], wrap=wrap)
                         for a in range(0, t.size, step)]
                r = EngineResult(*(np.concatenate([getattr(p, f.name) for p in parts])
                                   for f in dataclasses.fields(EngineResult)))
        except MemoryError:
            n, m = t.shape[0], len(self.objects)
            raise SceneError(f"{self.source}: {n} time{'s' * (n != 1)} × {m} "
                             f"object{'s' * (m != 1)} do not fit in memory; evaluate fewer "
                             "times at once") from None
        if self.hierarchy.has_parents:
            return r, *self.hierarchy.world(r.position, r.quaternion, r.scale)
        return r, r.position, r.quaternion, r.scale, None

    def path_points(self, name: str, samples: int = 512) -> F64:
        """(M, 3) the object's path in world space, for drawing.

        For an object without a parent this is its curve (`ObjectTrack.polyline`); under a
        parent (animated or not) it is the object's traced world position at `samples`
        times over one pass of it and its ancestors (first to last key of any of them).
        """
        o = self.names.index(self.object(name).name)
        chain = self.hierarchy.chain(o)
        if len(chain) == 1:
            return self.objects[o].polyline()
        objs = [self.objects[i] for i in chain]  # the object's and its ancestors' periods
        t0 = min(x.span[0] / x.rate for x in objs)
        t1 = max(x.span[1] / x.rate for x in objs)
        t = np.linspace(t0, t1, max(int(samples), 2))
        return self.evaluate_many(t, wrap=False).positions[:, o]

    def frame_times(self, frames: range | None = None) -> F64:
        """Clock times n / fps for frame numbers (default: all frames)."""
        fr = range(self.frame_count) if frames is None else frames
        return np.asarray(fr, dtype=np.float64) / self.fps

    def with_options(self, **changes: Any) -> Scene:
        """A rebuilt scene with the same option change applied to every object.

        A refusal (e.g. spline='bspline' on an object with 3 keys) is a SceneError naming
        the file and the object, like every other scene error.
        """
        objects = []
        for o in self.objects:
            try:
                objects.append(o.with_options(**changes))
            except AnimError as exc:
                raise object_error(self.source, o.name, exc) from None
        return Scene(objects, self.fps, self.duration, self.camera, self.title, self.path,
                     self.source, self.meshes, self.notes)

    def replace(self, **fields: Any) -> Scene:
        """A copy with scene-level fields changed (fps, duration, camera, title, objects,
        meshes, notes)."""
        args: dict[str, Any] = {"objects": self.objects, "fps": self.fps,
                                "duration": self.duration, "camera": self.camera,
                                "title": self.title, "path": self.path, "source": self.source,
                                "meshes": self.meshes, "notes": self.notes}
        args.update(fields)
        return Scene(**args)

    def bounds(self) -> tuple[F64, F64]:
        """(min (3,), max (3,)) over every curve and every control point."""
        roots = np.flatnonzero(self.hierarchy.parent < 0)
        lo, hi = self._engine.bounds(roots)
        pts = [lo[None], hi[None]]
        for lev in self.hierarchy.levels:  # children: their world paths
            pts += [self.path_points(self.names[int(o)]) for o in lev]
        for o in roots.tolist():
            poly = self.objects[o].curve.control_polygon().points
            pts.append(np.asarray(poly, dtype=np.float64)[:, :3])
        allp = np.vstack(pts)
        return allp.min(axis=0), allp.max(axis=0)

    def default_camera(self) -> Camera:
        """The camera used when the scene gives none (a drawing tool may frame it better)."""
        return self._default_camera()

    def mesh_corners(self, samples: int = MESH_BOUND_SAMPLES) -> F64:
        """(n, 3) world points bounding every mesh over the scene: each mesh's node-local box
        corners posed at `samples` times ((0, 3) without meshes). What framing must show."""
        index = {n: i for i, n in enumerate(self.names)}
        drawn = [(index[n], m) for n, m in self.meshes.items()
                 if n in index and len(m.triangles)]
        if not drawn:
            return np.zeros((0, 3))
        r = self.evaluate_many(np.linspace(0.0, self.duration, samples))
        mats = r.matrices if r.matrices is not None else local_matrices(
            r.positions, r.quaternions, r.scale if r.scale is not None
            else np.ones_like(r.positions))
        pts = []
        for o, mesh in drawn:
            tri = np.asarray(mesh.triangles, dtype=np.float64).reshape(-1, 3)
            lo, hi = tri.min(axis=0), tri.max(axis=0)
            corners = np.where(((np.arange(8)[:, None] >> np.arange(3)) & 1) == 1, hi, lo)
            m = mats[:, o]
            pts.append((np.einsum("tij,cj->tci", m[:, :3, :3], corners)
                        + m[:, None, :3, 3]).reshape(-1, 3))
        return np.vstack(pts)

    def _default_camera(self) -> Camera:
        lo, hi = self.bounds()
        mesh = self.mesh_corners()
        if len(mesh):
            lo, hi = np.minimum(lo, mesh.min(axis=0)), np.maximum(hi, mesh.max(axis=0))
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        eye = centre + np.array([0.0, 0.5, 1.0]) / np.sqrt(1.25) * radius * 2.8
        return Camera(eye, centre, np.array([0.0, 1.0, 0.0]), 45.0)

    def __repr__(self) -> str:
        return (f"Scene({self.title!r}, {len(self.objects)} objects, {self.duration:g} s at "
                f"{self.fps:g} fps)")


def _hierarchy(objects: Sequence[ObjectTrack]) -> Hierarchy:
    """Parent indices of the objects; SceneError for a missing parent or a loop."""
    index = {o.name: i for i, o in enumerate(objects)}
    parents = []
    for o in objects:
        if o.parent is not None and o.parent not in index:
            raise SceneError(f'object "{o.name}": parent {o.parent!r} is not in the scene')
        parents.append(-1 if o.parent is None else index[o.parent])
    for i in range(len(parents)):
        seen, at = {i}, parents[i]
        while at >= 0:
            if at in seen:
                raise SceneError(f'object "{objects[i].name}": parent chain loops')
            seen.add(at)
            at = parents[at]
    return Hierarchy(parents)


def object_error(where: str, name: str, exc: AnimError) -> SceneError:
    """`where: object "name": problem` from an error raised while building one object."""
    msg = str(exc)
    for prefix in (f"object {name!r}: ", f'object "{name}": ', f": object {json.dumps(name)}: "):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    return SceneError(f'{where}: object "{name}": {msg}')


def build_scene(spec: SceneSpec, where: str) -> Scene:
    """Tracks from a checked spec; AnimError from curves/easing becomes SceneError."""
    objects = []
    for o in spec.objects:
        try:
            objects.append(ObjectTrack(o))
        except AnimError as exc:
            raise object_error(where, o.name, exc) from None
    cam = Camera.from_spec(spec.camera) if spec.camera is not None else None
    return Scene(objects, spec.fps, spec.duration, cam, spec.title, spec.path, where)


def load_scene(path: str | Path, animation: str | int | None = None) -> Scene:
    """Read, check and build a scene file (.toml or .json, or a .gltf/.glb clip: `animation`
    names or numbers it, default the first); raises SceneError (also for a scene too large
    for this machine's memory: one line, never a MemoryError traceback)."""
    return load_scene_data(path, animation)[0]


def load_scene_data(path: str | Path, animation: str | int | None = None
                    ) -> tuple[Scene, dict[str, Any]]:
    """`load_scene`, also returning the scene data it was built from (for export)."""
    try:
        if is_gltf_path(path):
            from anim.gltf import build_gltf, import_gltf

            imported = import_gltf(path, animation)
            return build_gltf(imported, path), imported.data
        if animation is not None:
            raise SceneError(f"{path}: --animation applies to glTF files (.gltf, .glb) only")
        data, where = read_file(path)
        spec = parse_scene(data, where, Path(path))
        return build_scene(spec, where), data
    except MemoryError:
        raise SceneError(f"{path}: the scene does not fit in memory") from None


def loads_scene(text: str, fmt: str = "toml", name: str = "<string>") -> Scene:
    """Like load_scene, from text (fmt 'toml' or 'json')."""
    data = parse_text(text, fmt, name)
    return build_scene(parse_scene(data, name, None), name)


