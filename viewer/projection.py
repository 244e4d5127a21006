"""World → pixel projection: the one place the renderer turns world points into pixels.

Pure numpy. Pixels are measured from the top-left corner of the frame, x right, y down
(as images and the HUD are laid out); `w` is the clip-space w of each point (its depth
in front of the eye; <= 0 means behind it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

F64 = NDArray[np.float64]

IN_FRONT = 1e-6
"""Clip w below which a point counts as behind the eye."""


@dataclass(frozen=True)
class Projected:
    """Points in pixels (N, 2), their clip w (N,) and whether each is in front of the eye."""

    xy: F64
    w: F64

    @property
    def in_front(self) -> NDArray[np.bool_]:
        return np.asarray(self.w > IN_FRONT) & np.all(np.isfinite(self.xy), axis=1)


def project(vp: ArrayLike, points: ArrayLike, size: tuple[int, int]) -> Projected:
    """Project world points (N, 3) with the view-projection `vp` (column vectors) into
    a frame of `size` = (width, height) pixels."""
    m = np.asarray(vp, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clip = np.column_stack([p, np.ones(len(p))]) @ m.T
    w = clip[:, 3]
    safe = np.where(np.abs(w) > IN_FRONT, w, IN_FRONT)
    ndc = clip[:, :2] / safe[:, None]
    width, height = size
    xy = np.column_stack([(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height])
    return Projected(xy, w)


def pixels_per_unit(vp: ArrayLike, points: ArrayLike, height: int, focal: float) -> F64:
    """Pixels one world unit spans at each point's depth, for a perspective projection
    whose vertical focal factor (the projection's [1, 1] entry, times any window scale)
    is `focal`; 0 behind the eye."""
    m = np.asarray(vp, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    w = np.column_stack([p, np.ones(len(p))]) @ m[3]
    return np.where(w > IN_FRONT, focal * 0.5 * height / np.where(w > IN_FRONT, w, 1.0), 0.0)


def ndc_window(
    rect: tuple[float, float, float, float], size: tuple[int, int]
) -> NDArray[np.float64]:
    """A (4, 4) matrix applied after the projection that maps the whole frame onto the
    pixel rectangle `rect` = (x, y, w, h), top-left origin, keeping the aspect ratio
    (uniform scale, centred): how the camera frames the content in the free part of the
    frame."""
    width, height = size
    x, y, w, h = rect
    s = min(w / width, h / height)
    cx = (x + w / 2.0) / width * 2.0 - 1.0
    cy = 1.0 - (y + h / 2.0) / height * 2.0
    m = np.eye(4)
    m[0, 0] = m[1, 1] = s
    m[0, 3], m[1, 3] = cx, cy
    return m
