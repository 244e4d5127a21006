"""The playback clock: scene time follows wall time × speed, whatever the frame rate.

A slow frame makes the next `next_frame()` jump further ahead (frames are dropped), it
never slows the animation. Pausing, stepping by frames and seeking act on the same
time value. The clock knows the scene's timeline, not its objects: `loop` decides what
happens at the end of it ("once" holds the last frame, "loop" wraps to 0, "ping-pong"
runs a period of two durations so that ping-ponging tracks are seen coming back).
GL-free and driven by an injectable time source, so it is tested without a window.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from viewer.errors import ViewerError

LOOP_MODES: tuple[str, ...] = ("once", "loop", "ping-pong")
SPEEDS: tuple[float, ...] = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
"""Playback speeds that `faster()` / `slower()` step through."""


class ClockError(ViewerError):
    """Bad clock settings (duration, fps, speed or loop mode)."""


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ClockError(f"clock {name} must be a finite number > 0, got {value!r}")
    return value


class Clock:
    """Playback time t in [0, period] driven by a wall clock.

    `now` is the wall-time source in seconds (time.perf_counter by default; tests pass
    a fake). `next_frame()` is called once per drawn frame and returns (t, dt): the
    scene time to show and the wall seconds since the previous frame.
    """

    loop: str  # set (and checked) by set_loop
    speed: float  # set (and checked) by set_speed

    def __init__(
        self,
        duration: float,
        fps: float,
        *,
        loop: str = "loop",
        speed: float = 1.0,
        playing: bool = True,
        start: float = 0.0,
        now: Callable[[], float] = time.perf_counter,
    ) -> None:
        self._now = now
        self.duration = _positive("duration", duration)
        self.fps = _positive("fps", fps)
        self._t = 0.0
        self.set_loop(loop)
        self.set_speed(speed)
        self.playing = bool(playing)
        self.seek(start)
        self._last: float | None = None

    # -- the frame loop -------------------------------------------------------------
    def next_frame(self) -> tuple[float, float]:
        """Advance by the wall time since the last call (× speed, if playing)."""
        wall = self._now()
        dt = 0.0 if self._last is None else max(0.0, wall - self._last)
        self._last = wall
        if self.playing:
            self._advance(dt * self.speed)
        return self._t, dt

    def _advance(self, delta: float) -> None:
        t = self._t + delta
        period = self.period
        if self.loop == "once":
            if t >= period:
                t = period
                self.playing = False  # held on the last frame; play() restarts
        elif t >= period:
            t = math.fmod(t, period)
        self._t = t

    # -- properties -----------------------------------------------------------------
    @property
    def t(self) -> float:
        """Current playback time in seconds (what the next frame shows if paused)."""
        return self._t

    @property
    def period(self) -> float:
        """Length of the timeline: duration, or two durations for ping-pong."""
        return 2.0 * self.duration if self.loop == "ping-pong" else self.duration

    @property
    def frame(self) -> int:
        """Index of the frame at the current time (frame n shows t = n / fps)."""
        return math.floor(self._t * self.fps + 1e-6)

    @property
    def frame_count(self) -> int:
        """Frames on the timeline, as Scene.frame_count counts them: 0 … round(duration·fps)
        inclusive for "once" (the last key is a frame); one less when looping (the last
        frame is the one before the wrap)."""
        return round(self.duration * self.fps) + (1 if self.loop == "once" else 0)

    @property
    def last_frame(self) -> int:
        """Number of the last frame (what `to_end` shows)."""
        return self.frame_count - 1

    # -- controls -------------------------------------------------------------------
    def play(self) -> None:
        """Start playing; at the end of a "once" timeline, start again from 0."""
        if self.loop == "once" and self._t >= self.period:
            self._t = 0.0
        self.playing = True
        self._last = self._now()  # time spent paused is not played back

    def pause(self) -> None:
        """Stop advancing; the current time stays on screen."""
        self.playing = False

    def toggle(self) -> None:
        """Play if paused, pause if playing."""
        if self.playing:
            self.pause()
        else:
            self.play()

    def seek(self, t: float) -> None:
        """Jump to time t (clamped to the timeline [0, period])."""
        t = float(t)
        if not math.isfinite(t):
            raise ClockError(f"cannot seek to {t!r}: give a finite time in seconds")
        self._t = min(max(t, 0.0), self.period)

    def step(self, frames: int) -> None:
        """Pause and move by whole frames on the fps grid (negative steps back)."""
        self.pause()
        n = round(self._t * self.fps) + int(frames)
        self.seek(n / self.fps)

    def to_start(self) -> None:
        """Jump to t = 0 (keeps playing or paused as before)."""
        self.seek(0.0)

    def to_end(self) -> None:
        """Jump to the last frame (t = duration for "once", the frame before the wrap when
        looping) and pause there."""
        self.pause()
        self.seek(min(self.last_frame / self.fps, self.duration))

    def set_speed(self, speed: float) -> None:
        """Set the playback speed factor (> 0)."""
        self.speed = _positive("speed", speed)

    def faster(self) -> None:
        """Next speed up in SPEEDS (stays at the top)."""
        self.set_speed(next((s for s in SPEEDS if s > self.speed * (1 + 1e-9)), SPEEDS[-1]))

    def slower(self) -> None:
        """Next speed down in SPEEDS (stays at the bottom)."""
        lower = [s for s in SPEEDS if s < self.speed * (1 - 1e-9)]
        self.set_speed(lower[-1] if lower else SPEEDS[0])

    def set_loop(self, loop: str) -> None:
        """Change what happens at the end of the timeline (see LOOP_MODES)."""
        if loop not in LOOP_MODES:
            raise ClockError(f"unknown loop mode {loop!r}; use one of {', '.join(LOOP_MODES)}")
        self.loop = loop
        self.seek(self._t)

    def set_timeline(self, duration: float, fps: float) -> None:
        """Adopt a reloaded scene's duration and fps, keeping the current time if it fits."""
        self.duration = _positive("duration", duration)
        self.fps = _positive("fps", fps)
        self.seek(self._t)
