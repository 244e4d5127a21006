"""Scenes: several ObjectTracks, a camera, fps and duration — loaded from TOML or JSON.

`load_scene(path)` reads and checks a file (anim.scene_schema) and builds the tracks; any
problem is one `SceneError` naming file, object and key. `Scene.evaluate(t)` evaluates all
objects at once through one batched engine (stacked coefficient tables), not a Python loop
per object.
"""

from __future__ import annotations

import importlib.resources
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.errors import AnimError, SceneError
from anim.scene_schema import CameraSpec, SceneSpec, parse_scene, parse_text, read_file
from anim.timing import check_times
from anim.track import ObjectTrack
from anim.track_engine import Engine, PolyBackend

F64 = NDArray[np.float64]

__all__ = [
    "DEFAULT_SCENE",
    "Camera",
    "Scene",
    "SceneError",
    "ScenePoses",
    "load_scene",
    "loads_scene",
    "scene_path",
]


def scene_path(name: str) -> Path:
    """Path of a bundled scene file (works from a checkout and from an installed wheel)."""
    res = importlib.resources.files("anim.scenes").joinpath(name)
    return Path(str(res))


DEFAULT_SCENE: Path = scene_path("lecture.toml")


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
    ) -> None:
        if not objects:
            raise SceneError("a scene needs at least one object")
        self.objects: list[ObjectTrack] = list(objects)
        self.fps = float(fps)
        if not self.fps > 0:
            raise SceneError(f"fps must be > 0, got {fps}")
        last = max(float(o.timing_times[-1]) / o.rate for o in self.objects)
        self.duration = float(duration) if duration is not None else last
        if not self.duration > 0:
            raise SceneError(f"duration must be > 0, got {self.duration}")
        self.title = title
        self.path = path
        self._engine_versions: list[int] = []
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
        self._engine_versions = [o.curve.version for o in self.objects]
        return Engine(self.objects, backend="poly")

    def _fresh_engine(self) -> Engine:
        """The batched engine, rebuilt if any object's curve was changed in place."""
        engine = self._engine
        for o, v in zip(self.objects, self._engine_versions, strict=True):
            if o.curve.version != v:
                for obj in self.objects:
                    obj.refresh()
                self.__dict__.pop("_engine", None)
                return self._engine
        return engine

    def evaluate(self, t: float) -> ScenePoses:
        """Every object at clock time t: positions (O, 3), quaternions (O, 4), u, s, speed (O,)."""
        r = self._fresh_engine().evaluate(check_times(t, "t"))
        return ScenePoses(self.names, r.position[0], r.quaternion[0], r.u[0], r.s[0],
                          r.speed[0], r.key_index[0])

    def evaluate_many(self, times: ArrayLike) -> ScenePoses:
        """Every object at T times: (T, O, 3), (T, O, 4), (T, O) …"""
        r = self._fresh_engine().evaluate(check_times(times))
        return ScenePoses(self.names, r.position, r.quaternion, r.u, r.s, r.speed, r.key_index)

    def frame_times(self, frames: range | None = None) -> F64:
        """Clock times n / fps for frame numbers (default: all frames)."""
        fr = range(self.frame_count) if frames is None else frames
        return np.asarray(fr, dtype=np.float64) / self.fps

    def with_options(self, **changes: Any) -> Scene:
        """A rebuilt scene with the same option change applied to every object."""
        return Scene([o.with_options(**changes) for o in self.objects], self.fps, self.duration,
                     self.camera, self.title, self.path)

    def replace(self, **fields: Any) -> Scene:
        """A copy with scene-level fields changed (fps, duration, camera, title, objects)."""
        args: dict[str, Any] = {"objects": self.objects, "fps": self.fps,
                                "duration": self.duration, "camera": self.camera,
                                "title": self.title, "path": self.path}
        args.update(fields)
        return Scene(**args)

    def bounds(self) -> tuple[F64, F64]:
        """(min (3,), max (3,)) over every curve and every control point."""
        backend = self._engine.backend
        assert isinstance(backend, PolyBackend)  # the scene's engine is always "poly"
        lo, hi = backend.bounds()
        pts = [lo[None], hi[None]]
        for o in self.objects:
            pts.append(np.asarray(o.curve.control_polygon().points, dtype=np.float64)[:, :3])
        allp = np.vstack(pts)
        return allp.min(axis=0), allp.max(axis=0)

    def _default_camera(self) -> Camera:
        lo, hi = self.bounds()
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        eye = centre + np.array([0.0, 0.5, 1.0]) / np.sqrt(1.25) * radius * 2.8
        return Camera(eye, centre, np.array([0.0, 1.0, 0.0]), 45.0)

    def __repr__(self) -> str:
        return (f"Scene({self.title!r}, {len(self.objects)} objects, {self.duration:g} s at "
                f"{self.fps:g} fps)")


def build_scene(spec: SceneSpec, where: str) -> Scene:
    """Tracks from a checked spec; AnimError from curves/easing becomes SceneError."""
    objects = []
    for o in spec.objects:
        try:
            objects.append(ObjectTrack(o))
        except AnimError as exc:
            msg = str(exc)
            prefix = f"object {o.name!r}: "
            if msg.startswith(prefix):
                msg = msg[len(prefix):]
            raise SceneError(f'{where}: object "{o.name}": {msg}') from None
    cam = Camera.from_spec(spec.camera) if spec.camera is not None else None
    return Scene(objects, spec.fps, spec.duration, cam, spec.title, spec.path)


def load_scene(path: str | Path) -> Scene:
    """Read, check and build a scene file (.toml or .json); raises SceneError."""
    data, where = read_file(path)
    spec = parse_scene(data, where, Path(path))
    return build_scene(spec, where)


def loads_scene(text: str, fmt: str = "toml", name: str = "<string>") -> Scene:
    """Like load_scene, from text (fmt 'toml' or 'json')."""
    data = parse_text(text, fmt, name)
    return build_scene(parse_scene(data, name, None), name)


