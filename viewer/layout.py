"""Where the 2-D overlays go and how big they are, from the frame's size alone.

Pure arithmetic, no GL. Text size, margins and the s(t) inset grow with the frame (text
readable at 640x360, no bigger than needed at 1920x1080); the HUD sits in the top-left
corner, the inset in the bottom-right one, and the 3-D view is framed in the band the HUD
leaves free (`free_rect`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from viewer.projection import ndc_window

COMPACT_LINES = 3
"""Lines of the compact HUD: the band at the top that the camera keeps free."""

FONT_PER_HEIGHT = 1.0 / 52.0  # HUD text size as a fraction of the frame height
FONT_RANGE = (10, 18)  # pixels: smallest readable, largest useful
GRAPH_WIDTH = 0.2  # the s(t) inset's width as a fraction of the frame width
GRAPH_WIDTH_RANGE = (110.0, 300.0)  # pixels
GRAPH_ASPECT = 0.55  # height / width of the inset's axes
TEXT_MIN_SIZE = (240, 135)  # below this frame size no text fits: HUD and labels are left out


def _clamp(v: float, lo: float, hi: float) -> float:
    return max(lo, min(hi, v))


@dataclass(frozen=True)
class Layout:
    """Sizes and places of the overlays for one frame size (pixels, top-left origin)."""

    size: tuple[int, int]

    @property
    def has_text(self) -> bool:
        """Whether the frame is big enough for text (HUD, key labels, titles)."""
        return self.size[0] >= TEXT_MIN_SIZE[0] and self.size[1] >= TEXT_MIN_SIZE[1]

    @property
    def font(self) -> int:
        """HUD text size in pixels."""
        return round(_clamp(self.size[1] * FONT_PER_HEIGHT, *FONT_RANGE))

    @property
    def small_font(self) -> int:
        """Key labels and the inset's title: a little smaller than the HUD."""
        return max(FONT_RANGE[0], self.font - 2)

    @property
    def help_font(self) -> int:
        return min(self.font + 1, FONT_RANGE[1])

    @property
    def margin(self) -> int:
        """Gap between the overlays and the frame's edges."""
        return round(_clamp(self.size[1] / 60.0, 6.0, 16.0))

    @property
    def pad(self) -> int:
        """Padding inside a text panel."""
        return max(4, round(0.45 * self.font))

    @property
    def line_step(self) -> int:
        """Pixels from one text line to the next."""
        return self.font + max(2, self.font // 4)

    def panel_height(self, lines: int) -> int:
        """Height of a text panel of `lines` lines."""
        return lines * self.line_step + 2 * self.pad if lines else 0

    @property
    def hud_origin(self) -> tuple[int, int]:
        return self.margin, self.margin

    def graph_rect(self) -> tuple[float, float, float, float]:
        """(x, y, w, h) of the inset graph's axes, origin bottom left."""
        vw, vh = self.size
        w = _clamp(GRAPH_WIDTH * vw, *GRAPH_WIDTH_RANGE)
        w = min(w, max(vw / 3.0, 40.0))
        h = min(GRAPH_ASPECT * w, max(vh / 3.0, 30.0))
        pad = self.graph_pad
        return vw - self.margin - pad - w, float(self.margin + pad), w, h

    @property
    def graph_pad(self) -> int:
        """Panel margin around the inset's axes."""
        return max(6, round(0.6 * self.font))

    @property
    def graph_title(self) -> int:
        """Height of the title band on top of the inset's panel."""
        return self.small_font + 2 * max(3, self.small_font // 3)

    def graph_panel_rect(self) -> tuple[float, float, float, float]:
        """(x, y, w, h), origin bottom left, of the panel behind the inset: axes, padding
        on every side and the title band on top."""
        x, y, w, h = self.graph_rect()
        p = float(self.graph_pad)
        return x - p, y - p, w + 2 * p, h + 2 * p + self.graph_title

    def free_rect(self, hud_on: bool) -> tuple[float, float, float, float]:
        """(x, y, w, h), top-left origin: the part of the frame the compact HUD's band
        leaves free, where the camera's view is framed."""
        vw, vh = self.size
        top = self.margin + self.panel_height(COMPACT_LINES) if hud_on and self.has_text else 0
        top = min(top, vh // 3)
        return 0.0, float(top), float(vw), float(vh - top)


def framed_view_projection(
    camera: Any, size: tuple[int, int], hud_on: bool
) -> NDArray[np.float64]:
    """World → clip space for a frame of `size`: the camera's (an OrbitCamera), framed in
    the part of the frame the HUD leaves free. The renderer draws with it; the editor
    picks with it."""
    w, h = size
    vp = np.asarray(camera.view_projection(w / h), dtype=np.float64)
    layout = Layout(size)
    if not (hud_on and layout.has_text):
        return vp
    return ndc_window(layout.free_rect(True), size) @ vp
