"""Capture a range of frames to a sink, overlapping rendering with encoding.

The main thread renders frame n into one of a few preallocated buffers and queues it;
a writer thread (two for PNG folders) converts and encodes: PNG zlib, GIF quantisation,
swscale + x264 all run in C with the GIL released. A sink that takes RGBA frames
(``takes_rgba``: the MP4 sink) gets them from a source that can render them
(``render_rgba_into``): GL reads four channels as a plain copy, where RGB alone is
converted pixel by pixel. The queue is bounded, so memory stays flat however long the
capture is. Ctrl-C (or SIGTERM) stops rendering, lets the writers
finish every frame already rendered, and publishes a complete, shorter output
(`CaptureInterrupted`).
"""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, TextIO

import numpy as np
from numpy.typing import NDArray

from viewer.writers import CaptureError, FrameSink, describe_os_error, open_sink

if TYPE_CHECKING:
    from anim.scene import Scene

__all__ = [
    "CaptureError",
    "CaptureInterrupted",
    "CaptureResult",
    "FrameSource",
    "Progress",
    "capture",
    "check_frames",
    "render_to",
]


class FrameSource(Protocol):
    """Anything that can render frame n into a caller's (H, W, 3) uint8 buffer."""

    size: tuple[int, int]

    def render_into(self, n: int, out: NDArray[np.uint8]) -> None:
        """Fill ``out`` with frame ``n`` (top row first)."""


def _rgba_renderer(source: FrameSource, sink: FrameSink) -> Any:
    """The source's ``render_rgba_into`` if the sink takes RGBA frames, else None."""
    if not getattr(sink, "takes_rgba", False):
        return None
    return getattr(source, "render_rgba_into", None)


@dataclass(frozen=True)
class CaptureResult:
    """What a capture produced: where, how many frames, which, and whether it was cut short."""

    path: Path
    frames_written: int
    first: int | None
    last: int | None
    requested: range
    interrupted: bool
    published: bool
    seconds: float

    def summary(self) -> str:
        """One line for the terminal."""
        if self.frames_written == 0:
            return f"no frames written to {str(self.path)!r}"
        n = self.frames_written
        span = f"frame {self.first}" if n == 1 else f"frames {self.first}-{self.last}"
        rate = n / self.seconds if self.seconds > 0 else float("inf")
        text = f"wrote {n} frame{'' if n == 1 else 's'} ({span}) to {str(self.path)!r}"
        return f"{text} in {self.seconds:.1f} s ({rate:.1f} fps)"


class CaptureInterrupted(KeyboardInterrupt):
    """Ctrl-C during capture; the complete frames so far were published (see ``result``)."""

    def __init__(self, result: CaptureResult) -> None:
        super().__init__(result.summary())
        self.result = result


def check_frames(frames: range, frame_count: int) -> range:
    """Validate a frame range against the scene: step 1, non-empty, within [0, frame_count)."""
    if frames.step != 1:
        raise CaptureError(f"frame range must be consecutive (step 1), got step {frames.step}")
    if len(frames) == 0:
        raise CaptureError(
            f"frame range {frames.start}:{frames.stop} is empty; give A:B with A < B "
            f"inside 0:{frame_count}"
        )
    if frames.start < 0 or frames.stop > frame_count:
        raise CaptureError(
            f"frame range {frames.start}:{frames.stop} is outside the scene's frames "
            f"0:{frame_count} (0 <= A < B <= {frame_count})"
        )
    return frames


# --------------------------------------------------------------------------- progress


class Progress:
    """A one-line progress bar on a terminal (stderr); silent when not a TTY."""

    def __init__(self, total: int, stream: TextIO | None = None, enabled: bool | None = None):
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.total = total
        self._start = time.perf_counter()
        self._last = 0.0

    def update(self, done: int, force: bool = False) -> None:
        """Redraw at most ~10 times a second."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.1 and done < self.total:
            return
        self._last = now
        elapsed = now - self._start
        fps = done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - done) / fps if fps > 0 else 0.0
        width = 30
        filled = int(width * done / self.total) if self.total else width
        bar = "#" * filled + "." * (width - filled)
        self.stream.write(f"\r[{bar}] {done}/{self.total}  {fps:5.1f} fps  ETA {eta:4.0f} s ")
        self.stream.flush()

    def finish(self) -> None:
        """End the bar's line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


# --------------------------------------------------------------------------- pipeline


class _Writers:
    """Threads that drain the work queue into the sink and hand buffers back to the pool.

    One thread for ordered sinks (video); sinks whose frames are independent files say
    so with a ``writers`` attribute > 1 (PNG: zlib releases the GIL, so two threads
    encode two frames at once). The first error stops all writing; queued buffers are
    still returned so the renderer never blocks.
    """

    def __init__(
        self, sink: FrameSink, work: queue.Queue[Any], pool: queue.Queue[Any], count: int
    ) -> None:
        self.sink = sink
        self.work = work
        self.pool = pool
        self.error: BaseException | None = None
        self.written: list[int] = []
        self._threads = [
            threading.Thread(target=self._run, name=f"inbetween-capture-writer-{i}", daemon=True)
            for i in range(count)
        ]

    def start(self) -> None:
        for thread in self._threads:
            thread.start()

    def alive(self) -> bool:
        return any(thread.is_alive() for thread in self._threads)

    def stop(self) -> None:
        """Let every thread finish what is queued, then end it (one sentinel each)."""
        for thread in self._threads:
            if thread.is_alive():
                self.work.put(None)
        for thread in self._threads:
            thread.join()

    def _run(self) -> None:
        while True:
            item = self.work.get()
            if item is None:
                return
            index, buf = item
            if self.error is None:
                try:
                    self.sink.write(index, buf)
                    self.written.append(index)  # list.append is atomic under the GIL
                except BaseException as exc:  # reported by the main thread
                    if self.error is None:
                        self.error = exc
            self.pool.put(buf)


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Hold off Ctrl-C (and SIGTERM) while finishing the file, so it cannot be cut in half."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _as_capture_error(exc: BaseException, path: Path) -> BaseException:
    """OS failures while writing (disk full, permissions) become one clear CaptureError."""
    if isinstance(exc, OSError):
        error = CaptureError(f"writing {str(path)!r} failed: {describe_os_error(exc)}")
        error.__cause__ = exc
        return error
    return exc


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """During a capture SIGTERM (``kill``, ``timeout``, a farm's scheduler) acts like Ctrl-C:
    the frames finished so far are published."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def capture(
    source: FrameSource,
    sink: FrameSink,
    frames: range,
    progress: Progress | None = None,
    queue_depth: int = 3,
) -> CaptureResult:
    """Render ``frames`` from ``source`` into ``sink``; raises CaptureInterrupted on Ctrl-C.

    Buffers: ``queue_depth + 1 + writers`` frames in flight at most (one rendering, the
    queued ones, one per writer thread), all allocated up front.
    """
    width, height = source.size
    threads = max(1, int(getattr(sink, "writers", 1)))
    render = _rgba_renderer(source, sink)
    shape = (height, width, 4 if render is not None else 3)
    render = render or source.render_into
    pool: queue.Queue[NDArray[np.uint8]] = queue.Queue()
    for _ in range(queue_depth + 1 + threads):
        pool.put(np.empty(shape, np.uint8))
    work: queue.Queue[tuple[int, NDArray[np.uint8]] | None] = queue.Queue(maxsize=queue_depth)
    writers = _Writers(sink, work, pool, threads)
    start = time.perf_counter()
    interrupted = False
    writers.start()
    # moderngl holds the GIL inside every GL call; hand it over sooner between them so
    # the writer threads get to start their (GIL-free) encoding promptly. ~10 % faster.
    switch_interval = sys.getswitchinterval()
    sys.setswitchinterval(min(switch_interval, 0.0005))
    try:
        try:
            with _sigterm_as_interrupt():
                for n in frames:
                    buf = pool.get()
                    if writers.error is not None:
                        break
                    render(n, buf)
                    work.put((n, buf))
                    if progress is not None:
                        progress.update(len(writers.written))
        except KeyboardInterrupt:
            interrupted = True
        with _sigint_ignored():
            writers.stop()
            if progress is not None:
                progress.update(len(writers.written), force=True)
                progress.finish()
            if writers.error is not None:
                raise _as_capture_error(writers.error, sink.path)
            try:
                published = sink.close()
            except OSError as exc:
                raise _as_capture_error(exc, sink.path) from exc
    except BaseException:
        with _sigint_ignored():
            if writers.alive():  # let them finish what is queued, so nothing writes after abort
                writers.stop()
            sink.abort()
        raise
    finally:
        sys.setswitchinterval(switch_interval)
    written = sorted(writers.written)
    result = CaptureResult(
        path=sink.path,
        frames_written=len(written),
        first=written[0] if written else None,
        last=written[-1] if written else None,
        requested=frames,
        interrupted=interrupted,
        published=published,
        seconds=time.perf_counter() - start,
    )
    if interrupted:
        raise CaptureInterrupted(result)
    return result


def render_to(
    scene: Scene,
    out: str | os.PathLike[str],
    frames: range | tuple[int, int] | None = None,
    size: tuple[int, int] = (1280, 720),
    samples: int = 4,
    overwrite: bool = False,
    progress: bool | None = None,
    fps: float | None = None,
    **encoder: Any,
) -> int:
    """Render ``frames`` (default: all) of ``scene`` offscreen into ``out``; frames written.

    ``out`` is a folder (PNG sequence), ``*.gif`` or ``*.mp4``. Every check (size, range,
    existing output, extension) happens before the first frame is rendered. ``progress``
    None shows a bar only when stderr is a terminal. On Ctrl-C the frames finished so far
    are published and CaptureInterrupted (a KeyboardInterrupt) is raised.
    """
    return capture_scene(scene, out, frames, size, samples, overwrite, progress, fps, **encoder)[
        0
    ].frames_written


def capture_scene(
    scene: Scene,
    out: str | os.PathLike[str],
    frames: range | tuple[int, int] | None = None,
    size: tuple[int, int] = (1280, 720),
    samples: int = 4,
    overwrite: bool = False,
    progress: bool | None = None,
    fps: float | None = None,
    **encoder: Any,
) -> tuple[CaptureResult, int]:
    """Like ``render_to`` but returns the full CaptureResult and the MSAA samples used."""
    from viewer.offscreen import OffscreenRenderer, check_size, scene_at_rate

    width, height = check_size(size)
    scene, rate = scene_at_rate(scene, fps)
    frame_count = scene.frame_count
    if frames is None:
        wanted = range(frame_count)
    elif isinstance(frames, range):
        wanted = frames
    else:
        wanted = range(int(frames[0]), int(frames[1]))
    check_frames(wanted, frame_count)
    sink = open_sink(out, wanted, (width, height), rate, overwrite=overwrite, **encoder)
    try:
        renderer = OffscreenRenderer(scene, (width, height), samples=samples, fps=rate)
    except BaseException:
        sink.abort()
        raise
    with renderer:
        bar = Progress(len(wanted), enabled=progress)
        result = capture(renderer, sink, wanted, bar)
        return result, renderer.samples
