"""GPU batches: static vertex data uploaded once per scene and drawn in one call each.

`Lines` (thick screen-space lines, indexed quads), `Sprites` (instanced markers and
tick marks) and `Dots` (instanced frame dots, filtered and highlighted in the shader).
Each `build` returns None for empty data, so the renderer skips empty layers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import moderngl
import numpy as np
from numpy.typing import NDArray

from viewer import geometry as geo

DOT_FORMAT = "3f 1f 1f 1f 1f/i"
DOT_ATTRS = ("in_center", "in_frame", "in_object", "in_s", "in_speed")


@dataclass
class Batch:
    """One static batch: its vertex buffer, vertex array and size."""

    vbo: moderngl.Buffer
    vao: moderngl.VertexArray
    count: int

    def release(self) -> None:
        self.vao.release()
        self.vbo.release()


@dataclass
class Lines(Batch):
    """One batch of thick lines: vertex + index buffer and its vertex array."""

    ibo: moderngl.Buffer

    @classmethod
    def build(
        cls,
        ctx: moderngl.Context,
        prog: moderngl.Program,
        data: tuple[NDArray[np.float32], NDArray[np.uint32]],
    ) -> Lines | None:
        verts, idx = data
        if len(idx) == 0:
            return None
        vbo = ctx.buffer(np.ascontiguousarray(verts, "f4").tobytes())
        ibo = ctx.buffer(np.ascontiguousarray(idx, "u4").tobytes())
        vao = ctx.vertex_array(
            prog, [(vbo, geo.LINE_FORMAT, *geo.LINE_ATTRS)], index_buffer=ibo, index_element_size=4
        )
        return cls(vbo, vao, len(idx), ibo)

    def draw(self) -> None:
        self.vao.render(moderngl.TRIANGLES, vertices=self.count)

    def release(self) -> None:
        super().release()
        self.ibo.release()


@dataclass
class Sprites(Batch):
    """One batch of instanced quads (markers, tick marks, frame dots)."""

    @classmethod
    def build(
        cls,
        ctx: moderngl.Context,
        prog: moderngl.Program,
        quad: moderngl.Buffer,
        inst: NDArray[np.float32],
        layout: tuple[str, Sequence[str]] = (geo.SPRITE_FORMAT, geo.SPRITE_ATTRS),
    ) -> Sprites | None:
        if len(inst) == 0:
            return None
        vbo = ctx.buffer(np.ascontiguousarray(inst, "f4").tobytes())
        fmt, attrs = layout
        vao = ctx.vertex_array(prog, [(quad, "2f", "in_corner"), (vbo, fmt, *attrs)])
        return cls(vbo, vao, len(inst))

    def draw(self) -> None:
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=self.count)


class Scratch:
    """A small dynamic line buffer written each frame (label leader lines): allocated once
    at `capacity` segments, drawn for as many as were written."""

    def __init__(self, ctx: moderngl.Context, prog: moderngl.Program, capacity: int) -> None:
        self.capacity = capacity
        self.vbo = ctx.buffer(reserve=capacity * 4 * geo.LINE_STRIDE * 4)
        blank = np.zeros((capacity, 3))
        idx = geo.segment_vertices(blank, blank + 1.0, 1.0, (1, 1, 1))[1]
        self.ibo = ctx.buffer(idx.tobytes())
        self.vao = ctx.vertex_array(
            prog, [(self.vbo, geo.LINE_FORMAT, *geo.LINE_ATTRS)], index_buffer=self.ibo,
            index_element_size=4,
        )  # fmt: skip
        self.count = 0

    def write(self, verts: NDArray[np.float32]) -> None:
        n = min(len(verts) // 4, self.capacity)
        if n:
            self.vbo.write(np.ascontiguousarray(verts[: 4 * n], "f4").tobytes())
        self.count = 6 * n

    def draw(self) -> None:
        if self.count:
            self.vao.render(moderngl.TRIANGLES, vertices=self.count)

    def release(self) -> None:
        for obj in (self.vao, self.vbo, self.ibo):
            obj.release()


def release_all(items: Sequence[Batch | None]) -> None:
    for item in items:
        if item is not None:
            item.release()
