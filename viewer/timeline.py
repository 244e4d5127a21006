"""The scene's timeline as the viewer plays it: which loop mode the clock runs and which
frame a clock time shows. GL-free; the window's clock and the HUD's counter share it."""

from __future__ import annotations

import math
from typing import Any

FRAME_EPS = 1e-6  # a clock time this close below a frame's time counts as that frame


def scene_loop(scene: Any) -> str:
    """The timeline mode the clock needs for a scene's objects' loop modes: ping-pong if
    any object ping-pongs, else loop if any loops, else once."""
    loops = {getattr(obj, "loop", "once") for obj in scene.objects}
    for mode in ("ping-pong", "loop"):
        if mode in loops:
            return mode
    return "once"


def timeline_frame(t: float, scene: Any) -> int:
    """The frame number (0 .. scene.frame_count - 1) the clock time t shows: wrapped for
    loop, reflected on the way back for ping-pong, held at the last frame for once, so
    the HUD never counts past the end. The frame count is the scene's own."""
    last = max(int(scene.frame_count) - 1, 0)
    fps, duration = float(scene.fps), float(scene.duration)
    mode = scene_loop(scene)
    t = max(float(t), 0.0)
    if mode == "ping-pong" and duration > 0:
        t = math.fmod(t, 2.0 * duration)
        t = 2.0 * duration - t if t > duration else t
    elif mode == "loop" and duration > 0:
        t = math.fmod(t, duration)
    n = math.floor(t * fps + FRAME_EPS)
    return min(max(n, 0), last)
