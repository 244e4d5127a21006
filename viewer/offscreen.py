"""Offscreen rendering on a headless EGL context: frame n of a scene → (H, W, 3) uint8.

Needs no display and no GPU (Mesa llvmpipe). Everything is allocated once: the context,
the renderer's static geometry, a plain (single-sample) framebuffer, and the readback
buffer. Per frame the renderer draws, the pixels are read with ``fbo.read_into`` and
flipped so row 0 is the top of the image.

Frames are repeatable: frame n is rendered at t = n / fps with the scene camera and
default view options (no measured-fps text), so the same frame gives the same pixels on
the same machine whatever range or process it is rendered in.
"""

from __future__ import annotations

from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from viewer.writers import CaptureError

if TYPE_CHECKING:
    from anim.scene import Scene
    from viewer.options import ViewOptions

__all__ = [
    "MAX_SIZE",
    "OffscreenRenderer",
    "OffscreenUnavailable",
    "check_size",
    "scene_at_rate",
    "supported_samples",
]

MAX_SIZE = 16384


class OffscreenUnavailable(RuntimeError):
    """No headless GL on this machine (a setup problem, not bad input)."""


def check_size(size: Any) -> tuple[int, int]:
    """(width, height) as positive ints no larger than MAX_SIZE, else CaptureError."""
    try:
        width, height = (int(v) for v in size)
        exact = all(float(v) == int(v) for v in size)
    except (TypeError, ValueError):
        raise CaptureError(f"size must be (width, height) in pixels, got {size!r}") from None
    if not exact or not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
        raise CaptureError(
            f"size must be whole pixels between 1 and {MAX_SIZE} on each side, got {size!r}"
        )
    return width, height


def scene_at_rate(scene: Scene, fps: float | None) -> tuple[Scene, float]:
    """``scene`` played at ``fps`` (None: its own rate), and that rate, checked finite and > 0.

    A new rate is put into the scene, so the HUD's frame numbers and the spacing dots follow it.
    """
    rate = float(scene.fps if fps is None else fps)
    if not np.isfinite(rate) or rate <= 0:
        raise CaptureError(f"fps must be a positive number, got {fps!r}")
    if rate != scene.fps and hasattr(scene, "replace"):
        scene = scene.replace(fps=rate)
    return scene, rate


def supported_samples(requested: int, max_samples: int) -> int:
    """The MSAA sample count to use: ``requested`` rounded down to 0 or a power of two
    and clamped to the context's maximum (llvmpipe: 4)."""
    if int(requested) != requested or requested < 0:
        raise CaptureError(f"samples must be a whole number >= 0, got {requested!r}")
    n = min(int(requested), max(int(max_samples), 0))
    if n <= 1:
        return 0
    return 1 << (n.bit_length() - 1)


class OffscreenRenderer:
    """Render frames of ``scene`` at ``size`` = (width, height) with up to ``samples`` MSAA.

    ``fps`` overrides the scene's frame rate for the frame → time mapping; ``options``
    (ViewOptions) and the camera default to what the scene file says. Use as a context
    manager or call ``close()``.
    """

    def __init__(
        self,
        scene: Scene,
        size: tuple[int, int] = (1280, 720),
        samples: int = 4,
        fps: float | None = None,
        options: ViewOptions | None = None,
    ) -> None:
        import moderngl

        from viewer.framing import scene_camera
        from viewer.options import ViewOptions
        from viewer.renderer import Renderer

        self.size = check_size(size)
        scene, self.fps = scene_at_rate(scene, fps)
        self.scene = scene
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl")  # type: ignore[arg-type]
        except Exception as exc:
            raise OffscreenUnavailable(
                "offscreen rendering needs an EGL OpenGL 3.3 driver (on Debian/Ubuntu: "
                f"libegl1 libegl-mesa0 libgl1-mesa-dri); creating the context failed: {exc}"
            ) from exc
        try:
            limit = int(self.ctx.info.get("GL_MAX_RENDERBUFFER_SIZE", MAX_SIZE))
            if max(self.size) > limit:
                raise CaptureError(
                    f"size {self.size[0]}x{self.size[1]} exceeds this GL's limit of {limit} pixels"
                )
            wanted = supported_samples(samples, self.ctx.max_samples)
            # a scene without a camera is framed for this size at the first frame
            self.camera = scene_camera(scene)
            self.options = options if options is not None else ViewOptions()
            # Colour only: the renderer resolves into it with a blit, and a depth
            # attachment here would make that blit resolve depth too (several ms).
            self._color = self.ctx.renderbuffer(self.size, components=4)
            self.fbo = self.ctx.framebuffer(color_attachments=[self._color])
            self._readbacks: dict[int, NDArray[np.uint8]] = {}  # per channel count, kept
            self.renderer = Renderer(self.ctx, scene, self.size, samples=wanted)
            self.samples: int = self.renderer.samples
        except BaseException:
            self.ctx.release()
            raise
        self._closed = False

    # ----------------------------------------------------------------- rendering

    def draw_time(self, t: float) -> None:
        """Draw the scene at time ``t`` into the offscreen framebuffer (no readback)."""
        if self._closed:
            raise CaptureError("OffscreenRenderer is closed")
        with self.ctx:  # make our context current (another renderer may have been used)
            self.renderer.render(self.fbo, float(t), self.camera, self.options)

    def read_into(self, out: NDArray[np.uint8]) -> None:
        """Copy the framebuffer into ``out`` ((H, W, 3) uint8), top row first."""
        self._read(out, 3)

    def render_into(self, n: int, out: NDArray[np.uint8]) -> None:
        """Render frame ``n`` (t = n / fps) into the caller's buffer ``out``."""
        self.draw_time(n / self.fps)
        self.read_into(out)

    def read_rgba_into(self, out: NDArray[np.uint8]) -> None:
        """Copy the framebuffer into ``out`` ((H, W, 4) uint8 RGBA, alpha opaque), top row
        first. Reading all four channels is a plain copy in Mesa (RGB alone is converted
        pixel by pixel, ten times slower): video capture reads this way."""
        self._read(out, 4)

    def _read(self, out: NDArray[np.uint8], components: int) -> None:
        """GL's bottom-up rows of `components` channels into ``out``, top row first, through
        one kept buffer per channel count."""
        width, height = self.size
        shape = (height, width, components)
        if out.shape != shape or out.dtype != np.uint8:
            raise CaptureError(f"frame buffer must be {shape} uint8, got {out.shape} {out.dtype}")
        buf = self._readbacks.get(components)
        if buf is None:
            buf = self._readbacks[components] = np.empty(shape, np.uint8)
        with self.ctx:
            self.fbo.read_into(buf, components=components, alignment=1)
        np.copyto(out, buf[::-1])

    def render_rgba_into(self, n: int, out: NDArray[np.uint8]) -> None:
        """Render frame ``n`` into ``out`` as RGBA ((H, W, 4) uint8, top row first)."""
        self.draw_time(n / self.fps)
        self.read_rgba_into(out)

    def render_time(self, t: float) -> NDArray[np.uint8]:
        """The image at time ``t`` as a new (H, W, 3) uint8 array, top row first."""
        self.draw_time(t)
        width, height = self.size
        out = np.empty((height, width, 3), np.uint8)
        self.read_into(out)
        return out

    def render_frame(self, n: int) -> NDArray[np.uint8]:
        """Frame ``n`` of the scene (t = n / fps) as a new (H, W, 3) uint8 array."""
        return self.render_time(n / self.fps)

    def set_scene(self, scene: Scene) -> None:
        """Swap in an edited scene (static geometry is rebuilt once, here)."""
        with self.ctx:
            self.renderer.set_scene(scene)
        self.scene = scene

    # ----------------------------------------------------------------- lifetime

    def close(self) -> None:
        """Release every GL object and the context (idempotent)."""
        if self._closed:
            return
        self._closed = True
        with self.ctx:
            self.renderer.release()
            self.fbo.release()
            self._color.release()
        self.ctx.release()

    def gl_error(self) -> str:
        """This context's GL error state ("GL_NO_ERROR" when all is well)."""
        with self.ctx:
            return str(self.ctx.error)

    def __enter__(self) -> OffscreenRenderer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
