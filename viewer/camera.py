"""An orbit camera: eye on a sphere around a target, perspective projection.

Pure math, no GL. Matrices come from pyrr, whose functions build matrices for *row*
vectors (v @ M); this module returns them transposed, for column vectors (M @ v), which
is the convention of the rest of the project. Upload with `gl_bytes(m)` (column-major
order, what GLSL's `mat4` expects).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Protocol

import numpy as np
import pyrr
from numpy.typing import ArrayLike, NDArray

_MAX_PITCH = math.radians(89.0)


class SceneCameraLike(Protocol):
    """What `OrbitCamera.from_scene` reads from `anim.scene.Camera`."""

    eye: Any
    target: Any
    up: Any
    fov: float


def gl_bytes(m: ArrayLike) -> bytes:
    """A (4, 4) column-vector matrix as float32 bytes in column-major order (GLSL mat4)."""
    return np.asarray(m, dtype="f4").tobytes(order="F")


def _vec3(v: ArrayLike, what: str) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"camera {what} must be 3 finite numbers, got {v!r}")
    return a


def _basis(up: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """Orthonormal (a, b, up) with a x b = up: the frame yaw and pitch are measured in."""
    n = up / np.linalg.norm(up)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    # For y-up this gives a = +z, b = +x, so yaw 0 looks from +z like OpenGL's default.
    a = np.cross(helper, n)
    a /= np.linalg.norm(a)
    b = np.cross(n, a)
    return a, b, n


@dataclass
class OrbitCamera:
    """Eye = target + distance * (direction given by yaw and pitch about `up`).

    `orbit` takes degrees, `pan` takes fractions of the view height, `zoom` takes wheel
    steps (each step scales the distance by 0.9, negative steps move away). With
    `fit_pending` the renderer fits target and distance to the content for its frame size
    before drawing (`viewer.framing`), then clears the flag.
    """

    target: NDArray[np.float64]
    distance: float
    yaw: float  # radians, about up
    pitch: float  # radians, elevation above the plane perpendicular to up
    up: NDArray[np.float64]
    fov: float = 45.0  # degrees, vertical
    near: float | None = None  # None: derived from distance
    far: float | None = None
    fit_pending: bool = False  # frame the content at the next render, for that frame's size

    @classmethod
    def from_scene(cls, camera: SceneCameraLike) -> OrbitCamera:
        """The camera a scene file asks for (its eye, target, up and fov), as an orbit camera."""
        return cls.look_at(camera.eye, camera.target, camera.up, float(camera.fov))

    @classmethod
    def look_at(
        cls, eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 1.0, 0.0), fov: float = 45.0
    ) -> OrbitCamera:
        """An orbit camera whose eye sits exactly at `eye`, looking at `target`."""
        e, t, u = _vec3(eye, "eye"), _vec3(target, "target"), _vec3(up, "up")
        if np.linalg.norm(u) == 0.0:
            raise ValueError("camera up must not be the zero vector, e.g. (0, 1, 0)")
        if not 1.0 <= fov <= 170.0:
            raise ValueError(f"camera fov must be between 1 and 170 degrees, got {fov}")
        offset = e - t
        dist = float(np.linalg.norm(offset))
        if dist == 0.0:
            raise ValueError("camera eye and target must differ")
        a, b, n = _basis(u)
        d = offset / dist
        pitch = math.asin(float(np.clip(d @ n, -1.0, 1.0)))
        yaw = math.atan2(float(d @ b), float(d @ a))
        pitch = float(np.clip(pitch, -_MAX_PITCH, _MAX_PITCH))
        return cls(target=t, distance=dist, yaw=yaw, pitch=pitch, up=n, fov=float(fov))

    def copy(self) -> OrbitCamera:
        """An independent copy (arrays copied too)."""
        return replace(self, target=self.target.copy(), up=self.up.copy())

    @property
    def eye(self) -> NDArray[np.float64]:
        """The eye position in world space."""
        a, b, n = _basis(self.up)
        cp = math.cos(self.pitch)
        d = cp * math.cos(self.yaw) * a + cp * math.sin(self.yaw) * b + math.sin(self.pitch) * n
        return np.asarray(self.target + self.distance * d, dtype=np.float64)

    def view_matrix(self) -> NDArray[np.float32]:
        """World → eye space, (4, 4) float32 for column vectors."""
        m = pyrr.matrix44.create_look_at(self.eye, self.target, self.up, dtype=np.float64)
        return np.ascontiguousarray(m.T, dtype=np.float32)

    def clip_planes(self) -> tuple[float, float]:
        """(near, far): explicit values, else 1/100 and 100x of the orbit distance."""
        near = self.near if self.near is not None else self.distance * 0.01
        far = self.far if self.far is not None else self.distance * 100.0
        return float(near), float(far)

    def projection_matrix(self, aspect: float) -> NDArray[np.float32]:
        """Eye → clip space (OpenGL, z in [-1, 1]), (4, 4) float32 for column vectors."""
        if not aspect > 0.0:
            raise ValueError(f"aspect ratio must be positive (width / height), got {aspect}")
        near, far = self.clip_planes()
        m = pyrr.matrix44.create_perspective_projection(
            self.fov, aspect, near, far, dtype=np.float64
        )
        return np.ascontiguousarray(m.T, dtype=np.float32)

    def view_projection(self, aspect: float) -> NDArray[np.float64]:
        """projection @ view in float64 (for projecting points in tests and picking)."""
        p = self.projection_matrix(aspect).astype(np.float64)
        return np.asarray(p @ self.view_matrix().astype(np.float64), dtype=np.float64)

    def orbit(self, dx: float, dy: float) -> None:
        """Turn the eye about the target: dx degrees of yaw, dy degrees of pitch (clamped)."""
        self.yaw = (self.yaw + math.radians(dx)) % (2.0 * math.pi)
        self.pitch = float(np.clip(self.pitch + math.radians(dy), -_MAX_PITCH, _MAX_PITCH))

    def pan(self, dx: float, dy: float) -> None:
        """Slide target and eye in the view plane, by fractions of the visible height."""
        view = self.view_matrix().astype(np.float64)
        right, upv = view[0, :3], view[1, :3]
        height = 2.0 * self.distance * math.tan(math.radians(self.fov) / 2.0)
        self.target = self.target + height * (-dx * right + dy * upv)

    def zoom(self, steps: float) -> None:
        """Move towards the target (positive steps) or away; each step is a factor 0.9."""
        self.distance = float(np.clip(self.distance * 0.9**steps, 1e-6, 1e9))

    def frame(self, bounds_min: ArrayLike, bounds_max: ArrayLike) -> None:
        """Aim at the centre of a box and back off until its bounding sphere fits the view."""
        lo, hi = _vec3(bounds_min, "bounds_min"), _vec3(bounds_max, "bounds_max")
        self.target = (lo + hi) / 2.0
        radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-6)
        self.distance = radius / math.sin(math.radians(self.fov) / 2.0) * 1.05
