"""The frame's static picture, drawn once per view: grid, axes, the polygon's edges, the
curves, the strided frame dots, the tick marks, control points and keys, on the
background.

What it shows depends only on the scene, the view (camera and frame size) and a few
options, all named in the key the renderer gives `valid`; a frame whose key differs
draws the picture anew. Per frame the picture is copied into the target, which costs a
memcpy for a target of the same format (offscreen: 0.14 ms at 1280×720 where the lines
of a 100-object crowd take ~7 ms to rasterise) and a full-frame draw for the window's
own framebuffer (1.5-2 ms: worth it for a crowd only; see `Renderer._use_backdrop`).
"""

from __future__ import annotations

import moderngl


class Backdrop:
    """A colour texture of the frame's size and the key of the picture it holds (the
    frame's static picture; the s(t) inset's kept layer is one too)."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.size = (0, 0)
        self.key: tuple[object, ...] | None = None
        self._texture: moderngl.Texture | None = None
        self.fbo: moderngl.Framebuffer | None = None
        self.draws = 0  # pictures drawn so far (for tests)

    def resize(self, size: tuple[int, int]) -> None:
        """New buffers for a new frame size (the picture is gone)."""
        if size == self.size and self.fbo is not None:
            return
        self.release()
        self.size = size
        self._texture = self.ctx.texture(size, 4)
        self.fbo = self.ctx.framebuffer([self._texture])

    def valid(self, key: tuple[object, ...]) -> bool:
        """Whether the picture held is the one for `key`."""
        return self.fbo is not None and self.key == key

    @property
    def texture(self) -> moderngl.Texture:
        """The picture as a texture (to lay it over a frame)."""
        assert self._texture is not None
        return self._texture

    def begin(self, key: tuple[object, ...], background: tuple[float, float, float],
              alpha: float = 1.0) -> None:
        """Bind the picture's framebuffer, cleared to the background, to draw `key`'s."""
        assert self.fbo is not None
        self.fbo.scissor = None  # type: ignore[assignment]  # moderngl accepts None
        self.fbo.use()
        self.ctx.viewport = (0, 0, *self.size)
        self.fbo.clear(*background, alpha)
        self.key = key
        self.draws += 1

    def copy_into(self, target: moderngl.Framebuffer) -> None:
        """Copy the picture into the target (whole frame), which stays bound."""
        assert self.fbo is not None
        target.scissor = None  # type: ignore[assignment]
        target.use()  # moderngl re-binds the framebuffer bound before the copy
        self.ctx.copy_framebuffer(target, self.fbo)
        target.use()

    def release(self) -> None:
        for obj in (self.fbo, self._texture):
            if obj is not None:
                obj.release()
        self.fbo = self._texture = None
        self.key = None
