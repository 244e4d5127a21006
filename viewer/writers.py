"""Frame sinks for capture: a PNG sequence, an animated GIF, an H.264 MP4.

Every sink takes (H, W, 3) uint8 RGB frames, top row first, one at a time, and keeps
memory flat (nothing is collected per frame). Outputs are *safe*: each file is written
under a hidden temporary name in its destination folder and renamed into place only
when complete, and an existing file is never replaced unless ``overwrite`` is set (the
no-overwrite publish is a hard link, so it also loses no race against another writer).

``close()`` finishes and publishes what was written so far (also after Ctrl-C: a
shorter but complete video); ``abort()`` throws the unfinished file away.
"""

from __future__ import annotations

import contextlib
import os
import threading
from fractions import Fraction
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from viewer.errors import ViewerError

if TYPE_CHECKING:
    from PIL import Image as PILImage

__all__ = [
    "MAX_GIF_FPS",
    "VIDEO_KINDS",
    "CaptureError",
    "FrameSink",
    "GifSink",
    "Mp4Sink",
    "PngSequenceSink",
    "describe_os_error",
    "frame_filename",
    "open_sink",
    "output_kind",
    "publish",
    "temp_path",
]

VIDEO_KINDS = ("gif", "mp4")
MAX_GIF_FPS = 50.0  # 2 cs per frame: the shortest delay browsers honour
PNG_PATTERN = "frame_{:05d}.png"


class CaptureError(ViewerError):
    """Bad capture request: output path, size, frame range, existing output, encoder."""


class FrameSink(Protocol):
    """Where captured frames go; see the module docstring for the contract."""

    path: Path
    frames_written: int
    writers: int  # threads that may call write() at once (1: frames arrive in order)

    def write(self, index: int, frame: NDArray[np.uint8]) -> None:
        """Store frame ``index`` (absolute frame number of the scene)."""

    def close(self) -> bool:
        """Finish and publish; False if there was nothing to publish."""

    def abort(self) -> None:
        """Discard the unfinished output (temporary files are removed)."""


# --------------------------------------------------------------------------- paths


def output_kind(path: Path) -> str:
    """The output kind judged from the path: "png" (a folder), "gif" or "mp4"; else CaptureError."""
    suffix = path.suffix.lower()
    if path.is_dir():
        return "png"
    if suffix[1:] in VIDEO_KINDS:
        return suffix[1:]
    if suffix == "":
        return "png"
    raise CaptureError(
        f"output {str(path)!r}: unknown extension {path.suffix!r}; use a folder (PNG "
        "sequence frame_00000.png ...), a *.gif or a *.mp4 path"
    )


def frame_filename(index: int) -> str:
    """File name of frame ``index`` in a PNG sequence (absolute frame number)."""
    return PNG_PATTERN.format(index)


def temp_path(final: Path) -> Path:
    """Hidden temporary sibling of ``final`` (same folder, so the rename is atomic)."""
    return final.with_name(f".{final.name}.{os.getpid()}.part")


def publish(tmp: Path, final: Path, overwrite: bool) -> None:
    """Move the complete file ``tmp`` to ``final`` atomically.

    Without ``overwrite`` an existing ``final`` is never replaced: the file is hard-linked
    into place (which fails if the name exists) and the temporary name removed.
    """
    if overwrite:
        os.replace(tmp, final)
        return
    try:
        os.link(tmp, final)
    except FileExistsError:
        _unlink_quietly(tmp)
        raise CaptureError(
            f"output {str(final)!r} appeared while rendering; not overwritten "
            "(pass --overwrite to replace it)"
        ) from None
    except OSError:
        # File system without hard links: check, then rename (a small race remains).
        if final.exists():
            _unlink_quietly(tmp)
            raise _exists_error(final) from None
        os.replace(tmp, final)
        return
    _unlink_quietly(tmp)


def _unlink_quietly(path: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        path.unlink()


def _exists_error(final: Path) -> CaptureError:
    return CaptureError(f"output {str(final)!r} already exists (pass --overwrite to replace it)")


def _ensure_parent(final: Path) -> None:
    parent = final.parent
    if not parent.is_dir():
        raise CaptureError(
            f"output {str(final)!r}: folder {str(parent)!r} does not exist; create it first"
        )


# --------------------------------------------------------------------------- PNG


class PngSequenceSink:
    """A folder of ``frame_00000.png`` ... numbered by absolute frame number.

    Each frame file is complete or absent. Ranges can be rendered separately into the
    same folder; only the files of the requested range must be new (or ``overwrite``).
    """

    def __init__(
        self,
        folder: Path,
        frames: range,
        overwrite: bool = False,
        compress_level: int = 1,
    ) -> None:
        if folder.exists() and not folder.is_dir():
            raise CaptureError(
                f"output {str(folder)!r} is a file, not a folder; a PNG sequence needs a folder "
                "(or use a *.gif / *.mp4 path)"
            )
        if not overwrite and folder.is_dir():
            clash = [frame_filename(n) for n in frames if (folder / frame_filename(n)).exists()]
            if clash:
                first = repr(str(folder / clash[0]))
                if len(clash) == 1:
                    raise CaptureError(f"output {first} already exists (pass --overwrite "
                                       "to replace it)")
                more = len(clash) - 1
                raise CaptureError(f"output {first} and {more} more frame{'s' * (more > 1)} "
                                   "already exist (pass --overwrite to replace them)")
        _ensure_parent(folder)
        folder.mkdir(exist_ok=True)
        self.path = folder
        self.frames_written = 0
        self.writers = 2  # every frame is its own file: two can be encoded at once
        self._count_lock = threading.Lock()
        self._overwrite = overwrite
        self._compress_level = compress_level

    def write(self, index: int, frame: NDArray[np.uint8]) -> None:
        """Encode one PNG under a temporary name, then rename it into place."""
        from PIL import Image

        final = self.path / frame_filename(index)
        tmp = temp_path(final)
        try:
            Image.fromarray(frame, "RGB").save(
                tmp, format="PNG", compress_level=self._compress_level
            )
            publish(tmp, final, self._overwrite)
        except BaseException:
            _unlink_quietly(tmp)
            raise
        with self._count_lock:
            self.frames_written += 1

    def close(self) -> bool:
        """Nothing to finish: every frame was published as it was written."""
        return self.frames_written > 0

    def abort(self) -> None:
        """Frames already written are complete and stay; nothing else is pending."""


# --------------------------------------------------------------------------- GIF


def gif_delays_cs(count: int, fps: float, start: int = 0) -> list[int]:
    """Per-frame GIF delays in centiseconds whose running sum tracks ``n / fps`` exactly.

    GIF delays are whole centiseconds, so 30 fps becomes 3, 3, 4, 3, 3, 4 ... cs rather
    than a uniform 3 cs that would play 11 % fast.
    """
    edges = np.round(np.arange(start, start + count + 1, dtype=np.float64) * 100.0 / fps)
    return [max(1, int(d)) for d in np.diff(edges)]


class GifSink:
    """Animated GIF written frame by frame (constant memory), looping forever.

    Every frame gets its own 256-colour palette (a local colour table, fast octree
    quantisation, no dithering: flat colours stay flat); after the first, only the
    rectangle that changed since the previous frame is stored.
    """

    def __init__(self, path: Path, size: tuple[int, int], fps: float, overwrite: bool = False):
        if fps > MAX_GIF_FPS:
            raise CaptureError(
                f"GIF frames last whole centiseconds and browsers slow anything under 2 cs "
                f"down to 10 cs, so a GIF plays at most {MAX_GIF_FPS:g} fps; got --fps {fps:g}. "
                "Use --fps 50 or less, or an *.mp4"
            )
        if path.exists() and not overwrite:
            raise _exists_error(path)
        _ensure_parent(path)
        self.path = path
        self.frames_written = 0
        self.writers = 1
        self._fps = fps
        self._overwrite = overwrite
        self._tmp = temp_path(path)
        self._fp: IO[bytes] | None = open(self._tmp, "wb")
        width, height = size
        self._previous = np.zeros((height, width, 3), np.uint8)

    def _quantize(self, rgb: NDArray[np.uint8]) -> PILImage.Image:
        from PIL import Image

        return Image.fromarray(np.ascontiguousarray(rgb), "RGB").quantize(
            256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE
        )

    def write(self, index: int, frame: NDArray[np.uint8]) -> None:
        """Append one frame (its changed rectangle) with the delay its index calls for."""
        from PIL import GifImagePlugin

        assert self._fp is not None, "GifSink.write after close"
        first = self.frames_written == 0
        delay_cs = gif_delays_cs(1, self._fps, start=index)[0]
        if first:
            x0, y0, x1, y1 = 0, 0, frame.shape[1], frame.shape[0]
        else:
            changed = np.any(frame != self._previous, axis=2)
            rows = np.flatnonzero(changed.any(axis=1))
            cols = np.flatnonzero(changed.any(axis=0))
            if rows.size == 0:  # identical frame: store one pixel, keep the timing
                x0, y0, x1, y1 = 0, 0, 1, 1
            else:
                y0, y1 = int(rows[0]), int(rows[-1]) + 1
                x0, x1 = int(cols[0]), int(cols[-1]) + 1
        image = self._quantize(frame[y0:y1, x0:x1])
        params: dict[str, Any] = {
            "duration": delay_cs * 10,
            "disposal": 1,
            "include_color_table": True,
        }
        chunks: list[bytes] = []
        if first:
            header, _ = GifImagePlugin.getheader(image, info={"loop": 0, "duration": 1})
            chunks.extend(header)
        chunks.extend(GifImagePlugin.getdata(image, offset=(x0, y0), **params))
        self._fp.write(b"".join(chunks))
        np.copyto(self._previous, frame)
        self.frames_written += 1

    def close(self) -> bool:
        """Write the trailer and publish; an empty GIF is discarded instead."""
        if self._fp is None:
            return False
        if self.frames_written == 0:
            self.abort()
            return False
        self._fp.write(b";")
        self._fp.flush()
        os.fsync(self._fp.fileno())
        self._fp.close()
        self._fp = None
        publish(self._tmp, self.path, self._overwrite)
        return True

    def abort(self) -> None:
        """Close and delete the temporary file."""
        if self._fp is not None:
            self._fp.close()
            self._fp = None
        _unlink_quietly(self._tmp)


# --------------------------------------------------------------------------- MP4


def _check_libx264() -> None:
    import av

    if "libx264" not in av.codecs_available:
        raise CaptureError(
            "MP4 output needs the libx264 encoder, which this PyAV build lacks; "
            "write a PNG folder or a *.gif instead"
        )


class Mp4Sink:
    """H.264 (libx264) in MP4, yuv420p, BT.709 tagged, ``+faststart``: plays anywhere.

    Colour conversion (swscale) and encoding run in PyAV/FFmpeg C code, which releases
    the GIL, so the capture pipeline overlaps them with rendering. It also takes (H, W, 4)
    RGBA frames (``takes_rgba``; alpha ignored), which swscale converts faster than RGB
    and GL reads faster. ``preset`` and ``crf`` trade speed for size; the defaults keep
    1280×720 well above real time on two cores.
    """

    def __init__(
        self,
        path: Path,
        size: tuple[int, int],
        fps: float,
        overwrite: bool = False,
        preset: str = "veryfast",
        crf: int = 20,
        threads: int = 0,
    ) -> None:
        width, height = size
        if width % 2 or height % 2:
            raise CaptureError(
                f"MP4 (H.264, yuv420p) needs an even width and height, got {width}x{height}; "
                f"use e.g. --size {width - width % 2}x{height - height % 2}"
            )
        if path.exists() and not overwrite:
            raise _exists_error(path)
        _ensure_parent(path)
        _check_libx264()
        import av
        from av.video.reformatter import Colorspace

        self.path = path
        self.frames_written = 0
        self.writers = 1
        self.takes_rgba = True
        self._overwrite = overwrite
        self._tmp = temp_path(path)
        self._first_index: int | None = None
        self._colorspace = Colorspace.ITU709
        rate = Fraction(fps).limit_denominator(1001)
        self._container: Any = None
        with open(self._tmp, "wb"):  # fail now, before rendering, if we cannot write here
            pass
        try:
            self._container = av.open(
                str(self._tmp), mode="w", format="mp4", options={"movflags": "+faststart"}
            )
            stream = self._container.add_stream("libx264", rate=rate)
            stream.width = width
            stream.height = height
            stream.pix_fmt = "yuv420p"
            cc = stream.codec_context
            cc.options = {"preset": preset, "crf": str(crf)}
            cc.thread_count = threads
            cc.colorspace = 1  # AVCOL_SPC_BT709
            cc.color_primaries = 1  # AVCOL_PRI_BT709
            cc.color_trc = 1  # AVCOL_TRC_BT709
            cc.color_range = 1  # MPEG / limited ("tv") range, what players expect
        except BaseException:
            self.abort()
            raise
        self._stream: Any = stream
        self._av: Any = av

    def write(self, index: int, frame: NDArray[np.uint8]) -> None:
        """Convert an (H, W, 3) RGB or (H, W, 4) RGBA frame to yuv420p (BT.709) and
        encode it; pts counts from the first frame."""
        if self._first_index is None:
            self._first_index = index
        # A view of the caller's buffer, no copy: swscale reads it once, right here.
        buf = np.ascontiguousarray(frame)
        fmt = "rgba" if buf.shape[-1] == 4 else "rgb24"
        rgb = self._av.VideoFrame.from_numpy_buffer(buf, format=fmt)
        yuv = rgb.reformat(format="yuv420p", dst_colorspace=self._colorspace)
        yuv.pts = index - self._first_index
        for packet in self._stream.encode(yuv):
            self._container.mux(packet)
        self.frames_written += 1

    def close(self) -> bool:
        """Flush the encoder, finish the container and publish; empty video is discarded."""
        if self._container is None:
            return False
        if self.frames_written == 0:
            self.abort()
            return False
        try:
            for packet in self._stream.encode(None):
                self._container.mux(packet)
            self._container.close()
        except BaseException:
            self.abort()
            raise
        self._container = None
        with open(self._tmp, "rb+") as fp:
            os.fsync(fp.fileno())
        publish(self._tmp, self.path, self._overwrite)
        return True

    def abort(self) -> None:
        """Close the container without publishing and delete the temporary file."""
        if self._container is not None:
            with contextlib.suppress(Exception):
                self._container.close()
            self._container = None
        _unlink_quietly(self._tmp)


# --------------------------------------------------------------------------- factory


def open_sink(
    path: str | os.PathLike[str],
    frames: range,
    size: tuple[int, int],
    fps: float,
    overwrite: bool = False,
    **encoder: Any,
) -> FrameSink:
    """The sink for ``path`` (folder → PNG, ``*.gif``, ``*.mp4``), checked before rendering."""
    target = Path(path)
    # "renders.v2/" names a folder even though Path() drops the trailing slash.
    kind = "png" if str(path).endswith(("/", os.sep)) else output_kind(target)
    try:
        if kind == "png":
            return PngSequenceSink(target, frames, overwrite=overwrite, **encoder)
        if kind == "gif":
            return GifSink(target, size, fps, overwrite=overwrite)
        return Mp4Sink(target, size, fps, overwrite=overwrite, **encoder)
    except OSError as exc:  # permissions, read-only file system, ...
        raise CaptureError(
            f"output {str(target)!r}: cannot write there: {describe_os_error(exc)}"
        ) from exc


def describe_os_error(exc: OSError) -> str:
    """The OS's reason ("No space left on device") without the noise of the repr."""
    return str(exc.strerror or exc)
