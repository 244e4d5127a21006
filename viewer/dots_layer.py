"""The frame dots on the GPU: one static buffer per stride, and a small buffer of the dots
near the current time, rewritten in place each frame.

The dot shader used to run for every dot of the scene (thousands in a crowd) and throw
away all but every stride-th. Here each stride of `STRIDES` has its own static buffer
holding only the dots it draws (all of them together are about 2.4 times the dots, built
once per scene), and the frames near the current time (larger, brighter) are gathered on
the CPU into a preallocated buffer of at most `NEAR_CAPACITY` dots. Per frame: two
instanced draws of only the dots on screen, no GPU allocation.
"""

from __future__ import annotations

from collections.abc import Sequence

import moderngl
import numpy as np
from numpy.typing import NDArray

from viewer.batches import DOT_ATTRS, DOT_FORMAT, Sprites, release_all
from viewer.scene_geometry import Dots

NEAR_CAPACITY = 8192  # dots near the current time drawn at most (64 objects x 2 x 64)
NO_WINDOW = (1.0, 0.0, 1.0, 0.0)  # an empty arc-length window: nothing is near
ALL_STRIDES = 1 << 30  # a stride no frame number reaches: only near dots are shown


class DotsLayer:
    """Static per-stride dot buffers plus the dynamic near-time buffer of one scene."""

    def __init__(
        self,
        ctx: moderngl.Context,
        prog: moderngl.Program,
        quad: moderngl.Buffer,
        dots: Dots,
        strides: Sequence[int],
    ) -> None:
        rows = dots.rows()
        frame = np.rint(dots.frame).astype(np.int64)
        layout = (DOT_FORMAT, DOT_ATTRS)
        self.by_stride: dict[int, Sprites | None] = {
            s: Sprites.build(ctx, prog, quad, rows[frame % s == 0], layout) for s in strides
        }
        self._rows = rows
        # dots sorted by (object, s) already (frame_dots appends objects in order, s grows
        # along each): one key per dot that keeps that order, for searchsorted
        span = float(dots.s.max()) * 2.0 + 1.0 if len(dots.s) else 1.0
        self._span = span
        self._key = dots.obj * span + dots.s
        self._near_rows = np.zeros((NEAR_CAPACITY, rows.shape[1] if rows.ndim == 2 else 7), "f4")
        self._near: Sprites | None = None
        if len(rows):
            self._near = Sprites.build(ctx, prog, quad, self._near_rows, layout)
        self.near_count = 0

    def write_near(self, windows: NDArray[np.float32]) -> None:
        """Gather the dots inside each object's arc-length windows (rows a0, a1, b0, b1 of
        `windows`, one per object) into the near buffer."""
        if self._near is None:
            self.near_count = 0
            return
        n = len(windows)
        base = np.arange(n, dtype=np.float64)[:, None] * self._span
        w = np.clip(windows.astype(np.float64), 0.0, self._span / 2.0)  # within its object
        lo = np.searchsorted(self._key, (base + w[:, [0, 2]]).ravel(), side="left")
        hi = np.searchsorted(self._key, (base + w[:, [1, 3]]).ravel(), side="right")
        keep = hi > lo
        idx = np.concatenate([np.arange(a, b) for a, b in zip(lo[keep], hi[keep], strict=True)]) \
            if keep.any() else np.zeros(0, np.intp)  # fmt: skip
        idx = np.unique(idx)[:NEAR_CAPACITY]  # a dot in both of its windows: once
        self.near_count = len(idx)
        if len(idx):
            self._near_rows[: len(idx)] = self._rows[idx]
            self._near.vbo.write(self._near_rows[: len(idx)].tobytes())

    def draw_stride(self, stride: int) -> None:
        batch = self.by_stride.get(stride)
        if batch is not None:
            batch.draw()

    def draw_near(self) -> None:
        if self._near is not None and self.near_count:
            self._near.vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=self.near_count)

    def release(self) -> None:
        release_all([*self.by_stride.values(), self._near])
