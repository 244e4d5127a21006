"""The objects' own layer: a (multisampled) colour + depth framebuffer of the frame's
size, used only inside the box the objects cover, resolved and laid over the target in
one pass.

Lines and marks carry their own anti-aliasing and go straight into the target; only the
lit meshes need depth and gain from MSAA, so only their box pays for it (on llvmpipe a
full-frame 4x MSAA clear and resolve alone costs more than the rest of the frame).
"""

from __future__ import annotations

from typing import cast

import moderngl

Box = tuple[int, int, int, int]  # x, y, w, h in pixels, origin bottom left


def clamp_samples(ctx: moderngl.Context, samples: int) -> int:
    """MSAA samples the context can do: 0 (off) or 2..max_samples."""
    s = min(int(samples), int(ctx.max_samples))
    return s if s >= 2 else 0


class ObjectLayer:
    """Framebuffers for the objects' pass, re-created only when the frame size changes."""

    def __init__(self, ctx: moderngl.Context, samples: int, resolve: moderngl.Program,
                 resolve_ms: moderngl.Program | None = None) -> None:  # fmt: skip
        self.ctx = ctx
        self.samples = clamp_samples(ctx, samples)
        self.size = (0, 0)
        self._resolve = resolve_ms if self.samples and resolve_ms is not None else resolve
        self._resolve_vao = ctx.vertex_array(self._resolve, [])
        self._objects: list[moderngl.Framebuffer | moderngl.Renderbuffer | moderngl.Texture] = []
        self.fbo: moderngl.Framebuffer | None = None
        self._layer: moderngl.Texture | None = None

    def resize(self, size: tuple[int, int]) -> None:
        if size == self.size and self.fbo is not None:
            return
        self._release_buffers()
        self.size = size
        ctx = self.ctx
        depth = ctx.depth_renderbuffer(size, samples=self.samples)
        if self.samples:
            # a multisampled colour texture the composite resolves as it reads it (a
            # resolving blit would wait for the frame's rendering so far: ~2.5 ms)
            self._layer = ctx.texture(size, 4, samples=self.samples)
            self.fbo = ctx.framebuffer([self._layer], depth)
            self._objects = [self.fbo, depth, self._layer]
        else:
            self._layer = ctx.texture(size, 4)
            self.fbo = ctx.framebuffer([self._layer], depth)
            self._objects = [self.fbo, depth, self._layer]

    def begin(self, box: Box) -> None:
        """Bind the layer and clear it (colour to transparent, depth to far) inside box."""
        assert self.fbo is not None
        self.fbo.scissor = box
        self.fbo.use()
        self.ctx.viewport = (0, 0, *self.size)
        self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)

    def composite(self, target: moderngl.Framebuffer, box: Box) -> None:
        """Lay the box over the target with premultiplied "over" (resolving the samples
        in the same pass), so pixels outside the objects stay exactly the target's."""
        ctx = self.ctx
        if self.samples:
            cast(moderngl.Uniform, self._resolve["u_samples"]).value = self.samples
        target.scissor = box
        target.use()
        ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        assert self._layer is not None
        self._layer.use(0)
        cast(moderngl.Uniform, self._resolve["u_layer"]).value = 0
        self._resolve_vao.render(moderngl.TRIANGLES, vertices=3)
        target.scissor = None  # type: ignore[assignment]  # moderngl accepts None
        target.use()

    def _release_buffers(self) -> None:
        for obj in self._objects:
            obj.release()
        self._objects = []
        self.fbo = self._layer = None

    def release(self) -> None:
        self._release_buffers()
        self._resolve_vao.release()
