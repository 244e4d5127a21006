"""Capture pipeline and sinks, driven by a stand-in frame source (no GL needed).

Outputs are checked by decoding them with independent readers (Pillow for PNG/GIF,
PyAV/FFmpeg's H.264 decoder for MP4) and comparing with the frames that went in.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import av
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.typing import NDArray
from PIL import Image

from viewer.capture import CaptureInterrupted, Progress, capture, check_frames
from viewer.errors import ViewerError
from viewer.writers import (
    CaptureError,
    GifSink,
    Mp4Sink,
    PngSequenceSink,
    frame_filename,
    gif_delays_cs,
    open_sink,
    output_kind,
    publish,
    temp_path,
)

W, H = 96, 64
PALETTE = np.array(
    [[20, 24, 30], [230, 80, 40], [40, 200, 90], [250, 250, 250], [60, 90, 220]], np.uint8
)


def fake_frame(n: int, size: tuple[int, int] = (W, H)) -> NDArray[np.uint8]:
    """A frame that depends only on n: a moving block, and n written in binary on row 0."""
    w, h = size
    img = np.empty((h, w, 3), np.uint8)
    img[:] = PALETTE[0]
    x = (5 * n) % (w - 16)
    img[h // 3 : h // 3 + 16, x : x + 16] = PALETTE[1 + n % 3]
    bits = (n >> np.arange(16)) & 1
    img[0, :16] = np.where(bits[:, None] == 1, PALETTE[3], PALETTE[4])
    return img


class FakeSource:
    """FrameSource stand-in; optionally raises at one frame or checks a path stays absent."""

    def __init__(
        self,
        size: tuple[int, int] = (W, H),
        fail_at: int | None = None,
        absent: Path | None = None,
    ) -> None:
        self.size = size
        self.fail_at = fail_at
        self.absent = absent
        self.rendered: list[int] = []

    def render_into(self, n: int, out: NDArray[np.uint8]) -> None:
        if n == self.fail_at:
            raise RuntimeError(f"source failed at frame {n}")
        if self.absent is not None:
            assert not self.absent.exists(), "output visible before it is complete"
        np.copyto(out, fake_frame(n, self.size))
        self.rendered.append(n)


def leftovers(folder: Path) -> list[str]:
    """Temporary files left in a folder (there must never be any after a capture)."""
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".part"))


def decode_mp4(path: Path) -> tuple[list[NDArray[np.uint8]], dict[str, object]]:
    """All frames (RGB) decoded by FFmpeg's H.264 decoder, and the stream's properties."""
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        frames = [
            np.asarray(f.to_ndarray(format="rgb24"), np.uint8) for f in container.decode(stream)
        ]
        info: dict[str, object] = {
            "codec": stream.codec_context.name,
            "pix_fmt": stream.codec_context.pix_fmt,
            "rate": stream.average_rate,
            "format": container.format.name,
        }
        return frames, info


def gif_frames(path: Path) -> tuple[list[NDArray[np.uint8]], list[int]]:
    frames, durations = [], []
    with Image.open(path) as im:
        for i in range(getattr(im, "n_frames", 1)):
            im.seek(i)
            frames.append(np.asarray(im.convert("RGB")))
            durations.append(im.info["duration"])
    return frames, durations


# --------------------------------------------------------------------------- paths


@pytest.mark.parametrize(
    ("name", "kind"),
    [("out", "png"), ("frames/", "png"), ("a.gif", "gif"), ("A.GIF", "gif"), ("b.mp4", "mp4")],
)
def test_output_kind(tmp_path: Path, name: str, kind: str) -> None:
    assert output_kind(tmp_path / name) == kind


@pytest.mark.parametrize("name", ["clip.avi", "frame.png", "movie.mkv"])
def test_unknown_extension_is_one_clear_error(tmp_path: Path, name: str) -> None:
    with pytest.raises(CaptureError, match=r"unknown extension.*folder.*gif.*mp4"):
        output_kind(tmp_path / name)
    assert issubclass(CaptureError, ViewerError)


def test_existing_folder_with_dot_is_png(tmp_path: Path) -> None:
    (tmp_path / "v1.0").mkdir()
    assert output_kind(tmp_path / "v1.0") == "png"


def test_trailing_slash_names_a_folder(tmp_path: Path) -> None:
    sink = open_sink(f"{tmp_path / 'renders.v2'}/", range(2), (W, H), 30.0)
    assert isinstance(sink, PngSequenceSink) and (tmp_path / "renders.v2").is_dir()


def test_check_frames() -> None:
    assert check_frames(range(3, 9), 10) == range(3, 9)
    for bad in (range(5, 5), range(-1, 3), range(0, 11), range(0, 10, 2)):
        with pytest.raises(CaptureError):
            check_frames(bad, 10)


# --------------------------------------------------------------------------- GIF timing


@given(
    fps=st.floats(1.0, 120.0),
    start=st.integers(0, 5000),
    count=st.integers(1, 400),
)
def test_gif_delays_track_real_time(fps: float, start: int, count: int) -> None:
    delays = gif_delays_cs(count, fps, start)
    assert len(delays) == count
    assert min(delays) >= 1
    # The running sum stays within half a centisecond of the true elapsed time.
    elapsed = np.cumsum(delays)
    true = (np.arange(start + 1, start + count + 1) - start) * 100.0 / fps
    offset = round(start * 100.0 / fps) - start * 100.0 / fps
    if fps <= 100:  # above 100 fps the 1 cs minimum makes GIF slower than real time
        assert np.all(np.abs(elapsed - true + offset) <= 0.5 + 1e-9)


# --------------------------------------------------------------------------- round trips


def test_png_sequence_round_trip_exact(tmp_path: Path) -> None:
    out = tmp_path / "seq"
    frames = range(7, 19)
    sink = open_sink(out, frames, (W, H), 30.0)
    assert isinstance(sink, PngSequenceSink)
    result = capture(FakeSource(), sink, frames)
    assert result.frames_written == 12 and (result.first, result.last) == (7, 18)
    assert not result.interrupted and result.published
    names = sorted(p.name for p in out.iterdir())
    assert names == [frame_filename(n) for n in frames]
    assert frame_filename(7) == "frame_00007.png"
    for n in frames:
        with Image.open(out / frame_filename(n)) as im:
            assert im.mode == "RGB" and im.size == (W, H)
            np.testing.assert_array_equal(np.asarray(im), fake_frame(n))


def test_gif_round_trip(tmp_path: Path) -> None:
    out = tmp_path / "clip.gif"
    frames = range(3, 33)
    fps = 30.0
    sink = open_sink(out, frames, (W, H), fps)
    assert isinstance(sink, GifSink)
    capture(FakeSource(absent=out), sink, frames)
    decoded, durations = gif_frames(out)
    assert len(decoded) == len(frames)
    assert decoded[0].shape == (H, W, 3)
    # Few colours in, so the palette is exact: every frame decodes to what went in,
    # including the partial (changed-rectangle) frames composited over the previous one.
    for n, img in zip(frames, decoded, strict=True):
        np.testing.assert_array_equal(img, fake_frame(n))
    assert sum(durations) == pytest.approx(1000.0 * len(frames) / fps, abs=10)
    with Image.open(out) as im:
        assert im.info.get("loop") == 0
    assert leftovers(tmp_path) == []


def test_gif_many_colours_stays_close(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    base = rng.integers(0, 256, (H, W, 3), dtype=np.uint8)
    base = np.sort(base, axis=1)  # a smooth-ish, many-colour picture
    sink = GifSink(tmp_path / "c.gif", (W, H), 10.0)
    sink.write(0, base)
    sink.write(1, base[::-1].copy())
    assert sink.close()
    decoded, _ = gif_frames(tmp_path / "c.gif")
    assert len(decoded) == 2
    for got, want in zip(decoded, [base, base[::-1]], strict=True):
        assert np.abs(got.astype(int) - want.astype(int)).mean() < 12


def test_mp4_round_trip(tmp_path: Path) -> None:
    out = tmp_path / "clip.mp4"
    size = (128, 72)
    frames = range(0, 45)
    sink = open_sink(out, frames, size, 30.0)
    assert isinstance(sink, Mp4Sink)
    capture(FakeSource(size=size, absent=out), sink, frames)
    decoded, info = decode_mp4(out)
    assert len(decoded) == len(frames)
    assert decoded[0].shape == (72, 128, 3)
    assert info["codec"] == "h264"
    assert info["pix_fmt"] == "yuv420p"
    assert info["rate"] == 30
    assert "mp4" in str(info["format"])
    # Lossy, but close to the source, and in the right order (the block moves 5 px/frame).
    for n, img in zip(frames, decoded, strict=True):
        want = fake_frame(n, size).astype(int)
        assert np.abs(img.astype(int) - want).mean() < 6, n
    assert leftovers(tmp_path) == []


def test_gif_refuses_more_than_50_fps(tmp_path: Path) -> None:
    with pytest.raises(CaptureError, match=r"at most 50 fps.*--fps 50 or less"):
        open_sink(tmp_path / "fast.gif", range(3), (W, H), 60.0)
    assert list(tmp_path.iterdir()) == []
    sink = open_sink(tmp_path / "ok.gif", range(3), (W, H), 50.0)
    capture(FakeSource(), sink, range(3))
    assert gif_frames(tmp_path / "ok.gif")[1] == [20, 20, 20]


def test_mp4_needs_even_size(tmp_path: Path) -> None:
    with pytest.raises(CaptureError, match=r"even width and height.*--size 96x64"):
        open_sink(tmp_path / "x.mp4", range(3), (97, 65), 30.0)
    assert list(tmp_path.iterdir()) == []


def test_mp4_fractional_fps(tmp_path: Path) -> None:
    out = tmp_path / "ntsc.mp4"
    sink = open_sink(out, range(10), (64, 48), 30000 / 1001)
    capture(FakeSource(size=(64, 48)), sink, range(10))
    decoded, info = decode_mp4(out)
    assert len(decoded) == 10
    assert float(info["rate"]) == pytest.approx(30000 / 1001, rel=1e-6)  # type: ignore[arg-type]


# --------------------------------------------------------------------------- safety


@pytest.mark.parametrize("name", ["a.gif", "a.mp4"])
def test_existing_file_is_not_overwritten(tmp_path: Path, name: str) -> None:
    out = tmp_path / name
    out.write_bytes(b"precious")
    with pytest.raises(CaptureError, match=r"already exists.*--overwrite"):
        open_sink(out, range(4), (W, H), 30.0)
    assert out.read_bytes() == b"precious"
    sink = open_sink(out, range(4), (W, H), 30.0, overwrite=True)
    capture(FakeSource(), sink, range(4))
    assert out.read_bytes() != b"precious"
    assert leftovers(tmp_path) == []


def test_png_refuses_only_clashing_frames(tmp_path: Path) -> None:
    out = tmp_path / "seq"
    capture(FakeSource(), open_sink(out, range(0, 5), (W, H), 30.0), range(0, 5))
    before = (out / frame_filename(4)).read_bytes()
    with pytest.raises(CaptureError, match=r"frame_00004\.png' already exists \(.*it\)$"):
        open_sink(out, range(4, 8), (W, H), 30.0)
    with pytest.raises(CaptureError, match=r"frame_00003\.png' and 1 more frame already "
                       r"exist \(.*them\)$"):
        open_sink(out, range(3, 8), (W, H), 30.0)
    with pytest.raises(CaptureError, match=r"frame_00002\.png' and 2 more frames already"):
        open_sink(out, range(2, 8), (W, H), 30.0)
    assert (out / frame_filename(4)).read_bytes() == before
    assert not (out / frame_filename(5)).exists()
    # A disjoint range may go into the same folder (how a render farm splits a job).
    capture(FakeSource(), open_sink(out, range(5, 8), (W, H), 30.0), range(5, 8))
    assert sorted(p.name for p in out.iterdir()) == [frame_filename(n) for n in range(8)]


def test_png_folder_that_is_a_file(tmp_path: Path) -> None:
    (tmp_path / "seq").write_text("not a folder")
    with pytest.raises(CaptureError, match="is a file"):
        open_sink(tmp_path / "seq", range(2), (W, H), 30.0)


def test_missing_parent_folder(tmp_path: Path) -> None:
    with pytest.raises(CaptureError, match="does not exist"):
        open_sink(tmp_path / "no" / "such" / "a.gif", range(2), (W, H), 30.0)


def test_publish_loses_no_race(tmp_path: Path) -> None:
    out = tmp_path / "race.mp4"
    sink = open_sink(out, range(3), (64, 48), 30.0)
    for n in range(3):
        sink.write(n, fake_frame(n, (64, 48)))
    out.write_bytes(b"someone else's")  # appears while we were rendering
    with pytest.raises(CaptureError, match="appeared while rendering"):
        sink.close()
    assert out.read_bytes() == b"someone else's"
    assert leftovers(tmp_path) == []


def test_publish_replaces_with_overwrite(tmp_path: Path) -> None:
    final, tmp = tmp_path / "f.bin", temp_path(tmp_path / "f.bin")
    final.write_bytes(b"old")
    tmp.write_bytes(b"new")
    publish(tmp, final, overwrite=True)
    assert final.read_bytes() == b"new" and not tmp.exists()


@pytest.mark.parametrize("name", ["fail.gif", "fail.mp4"])
def test_failure_mid_capture_leaves_nothing(tmp_path: Path, name: str) -> None:
    out = tmp_path / name
    sink = open_sink(out, range(20), (64, 48), 30.0)
    with pytest.raises(RuntimeError, match="failed at frame 9"):
        capture(FakeSource(size=(64, 48), fail_at=9), sink, range(20))
    assert list(tmp_path.iterdir()) == []


def test_failure_mid_png_capture_keeps_only_complete_frames(tmp_path: Path) -> None:
    out = tmp_path / "seq"
    with pytest.raises(RuntimeError):
        capture(FakeSource(fail_at=6), open_sink(out, range(10), (W, H), 30.0), range(10))
    assert sorted(p.name for p in out.iterdir()) == [frame_filename(n) for n in range(6)]


class BrokenSink:
    """A sink whose encoder fails on the third frame."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.frames_written = 0
        self.writers = 1
        self.aborted = False

    def write(self, index: int, frame: NDArray[np.uint8]) -> None:
        if self.frames_written == 2:
            raise OSError("disk full")
        self.frames_written += 1

    def close(self) -> bool:
        raise AssertionError("a failed capture must not be published")

    def abort(self) -> None:
        self.aborted = True


@pytest.mark.parametrize("threads", [1, 2])
def test_writer_error_reaches_the_caller(tmp_path: Path, threads: int) -> None:
    sink = BrokenSink(tmp_path / "x")
    sink.writers = threads
    source = FakeSource()
    with pytest.raises(CaptureError, match="disk full"):
        capture(source, sink, range(1000), queue_depth=2)
    assert sink.aborted
    assert len(source.rendered) < 50  # the capture stopped soon after the failure


# --------------------------------------------------------------------------- progress


def test_progress_quiet_without_terminal() -> None:
    import io

    stream = io.StringIO()
    bar = Progress(10, stream=stream)
    bar.update(5, force=True)
    bar.finish()
    assert stream.getvalue() == ""
    bar = Progress(10, stream=stream, enabled=True)
    bar.update(10)
    bar.finish()
    assert "10/10" in stream.getvalue() and stream.getvalue().endswith("\n")


# --------------------------------------------------------------------------- Ctrl-C

SCRIPT = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    from viewer.capture import CaptureInterrupted, capture
    from viewer.writers import open_sink

    out, total = sys.argv[1], int(sys.argv[2])
    W, H = 64, 48

    class Slow:
        size = (W, H)
        def render_into(self, n, buf):
            time.sleep(0.004)
            buf[:] = 30
            buf[10:20, n % (W - 10):n % (W - 10) + 10] = (250, 120, 0)
            if n == 3:
                print("rendering", flush=True)

    try:
        capture(Slow(), open_sink(out, range(total), (W, H), 30.0), range(total))
    except CaptureInterrupted as stop:
        print("interrupted:", stop.result.frames_written, stop.result.last, file=sys.stderr)
        sys.exit(130)
    print("finished", file=sys.stderr)
    """
)


def interrupt_capture(
    tmp_path: Path, out: Path, total: int, sig: int = signal.SIGINT
) -> tuple[int, str]:
    """Start a capture in a subprocess, wait until it renders, send it ``sig``."""
    script = tmp_path / "slow_capture.py"
    script.write_text(SCRIPT)
    proc = subprocess.Popen(
        [sys.executable, str(script), str(out), str(total)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "rendering"
    time.sleep(0.3)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


@pytest.mark.parametrize(
    ("name", "sig"),
    [("cut.mp4", signal.SIGINT), ("cut.gif", signal.SIGINT), ("term.mp4", signal.SIGTERM)],
)
def test_ctrl_c_leaves_a_playable_shorter_video(tmp_path: Path, name: str, sig: int) -> None:
    out = tmp_path / name
    total = 100_000
    code, err = interrupt_capture(tmp_path, out, total, sig)
    assert code == 130, err
    words = err.split()
    assert words[0] == "interrupted:"
    written, last = int(words[1]), int(words[2])
    assert 0 < written < total and last == written - 1
    if name.endswith(".mp4"):
        decoded, _ = decode_mp4(out)
    else:
        decoded, _ = gif_frames(out)
    assert len(decoded) == written
    assert decoded[-1].shape == (48, 64, 3)
    assert leftovers(tmp_path) == []


def test_ctrl_c_png_keeps_only_complete_frames(tmp_path: Path) -> None:
    out = tmp_path / "seq"
    code, err = interrupt_capture(tmp_path, out, 100_000)
    assert code == 130, err
    written = int(err.split()[1])
    names = sorted(os.listdir(out))
    assert names == [frame_filename(n) for n in range(written)]
    for name in names[-3:]:
        with Image.open(out / name) as im:
            im.load()
            assert im.size == (64, 48)


def test_capture_interrupted_is_a_keyboard_interrupt() -> None:
    assert issubclass(CaptureInterrupted, KeyboardInterrupt)


def test_unwritable_output_is_a_capture_error() -> None:
    """/proc accepts no new files, not even from root."""
    for name in ("inbetween-test.mp4", "inbetween-test.gif"):
        with pytest.raises(CaptureError, match="cannot write there"):
            open_sink(Path("/proc") / name, range(3), (64, 48), 30.0)


class FullDiskSink(BrokenSink):
    def write(self, index: int, frame: NDArray[np.uint8]) -> None:
        raise OSError(28, "No space left on device")


def test_disk_full_is_one_clear_error(tmp_path: Path) -> None:
    sink = FullDiskSink(tmp_path / "x.mp4")
    with pytest.raises(CaptureError, match=r"writing .*x\.mp4.* failed: No space left on device"):
        capture(FakeSource(), sink, range(10))
    assert sink.aborted


class InterruptAt(FakeSource):
    """Behaves as if Ctrl-C arrived while frame ``at`` was rendering."""

    def __init__(self, at: int, size: tuple[int, int] = (64, 48)) -> None:
        super().__init__(size=size)
        self.at = at

    def render_into(self, n: int, out: NDArray[np.uint8]) -> None:
        if n == self.at:
            raise KeyboardInterrupt
        super().render_into(n, out)


@pytest.mark.parametrize("name", ["k.mp4", "k.gif", "kseq"])
def test_interrupt_publishes_exactly_the_finished_frames(tmp_path: Path, name: str) -> None:
    out = tmp_path / name
    frames = range(10, 40)
    with pytest.raises(CaptureInterrupted) as info:
        capture(InterruptAt(23), open_sink(out, frames, (64, 48), 30.0), frames)
    result = info.value.result
    assert result.interrupted and result.published
    assert (result.frames_written, result.first, result.last) == (13, 10, 22)
    assert "wrote 13 frames (frames 10-22)" in result.summary()
    if name.endswith(".mp4"):
        assert len(decode_mp4(out)[0]) == 13
    elif name.endswith(".gif"):
        decoded, _ = gif_frames(out)
        assert len(decoded) == 13
        np.testing.assert_array_equal(decoded[-1], fake_frame(22, (64, 48)))
    else:
        assert sorted(os.listdir(out)) == [frame_filename(n) for n in range(10, 23)]
    assert leftovers(tmp_path) == [] and leftovers(out.parent) == []


@pytest.mark.parametrize("name", ["none.mp4", "none.gif"])
def test_interrupt_before_any_frame_creates_no_file(tmp_path: Path, name: str) -> None:
    out = tmp_path / name
    with pytest.raises(CaptureInterrupted) as info:
        capture(InterruptAt(0), open_sink(out, range(5), (64, 48), 30.0), range(5))
    assert info.value.result.frames_written == 0 and not info.value.result.published
    assert "no frames written" in info.value.result.summary()
    assert list(tmp_path.iterdir()) == []


def mp4_top_level_boxes(path: Path) -> list[str]:
    """Box types at the top of an ISO-BMFF file, read by hand (size + type headers)."""
    data = path.read_bytes()
    boxes, pos = [], 0
    while pos + 8 <= len(data):
        size = int.from_bytes(data[pos : pos + 4], "big")
        kind = data[pos + 4 : pos + 8].decode("latin-1")
        if size == 1:
            size = int.from_bytes(data[pos + 8 : pos + 16], "big")
        boxes.append(kind)
        if size < 8:
            break
        pos += size
    return boxes


def test_mp4_is_made_for_ordinary_players(tmp_path: Path) -> None:
    """faststart (index before data, so it streams), H.264 High, BT.709, right duration."""
    out = tmp_path / "play.mp4"
    frames = range(0, 60)
    capture(FakeSource(size=(128, 72)), open_sink(out, frames, (128, 72), 30.0), frames)
    boxes = mp4_top_level_boxes(out)
    assert boxes[0] == "ftyp"
    assert boxes.index("moov") < boxes.index("mdat")
    with av.open(str(out)) as container:
        stream = container.streams.video[0]
        cc = stream.codec_context
        assert cc.profile in ("High", "Constrained Baseline", "Main")
        assert (cc.width, cc.height, cc.pix_fmt) == (128, 72, "yuv420p")
        assert stream.duration is not None and stream.time_base is not None
        assert float(stream.duration * stream.time_base) == pytest.approx(2.0, abs=1 / 30)
        assert stream.frames == 60
        colorspace = next(iter(container.decode(stream))).colorspace
    assert colorspace == 1  # BT.709, tagged as written


def test_capture_restores_the_switch_interval(tmp_path: Path) -> None:
    before = sys.getswitchinterval()
    capture(FakeSource(), open_sink(tmp_path / "a.gif", range(3), (W, H), 30.0), range(3))
    assert sys.getswitchinterval() == before
    with pytest.raises(RuntimeError):
        capture(FakeSource(fail_at=1), open_sink(tmp_path / "b", range(3), (W, H), 30.0), range(3))
    assert sys.getswitchinterval() == before


class Stopwatch:
    """Records (start, end) of every call, on the monotonic clock."""

    def __init__(self) -> None:
        self.spans: list[tuple[float, float]] = []

    def run(self, seconds: float) -> None:
        start = time.monotonic()
        time.sleep(seconds)  # releases the GIL, like GL/encoder work in C
        self.spans.append((start, time.monotonic()))


def test_rendering_and_writing_overlap(tmp_path: Path) -> None:
    """While frame n is being written, frame n + 1 is already being rendered."""
    render_clock, write_clock = Stopwatch(), Stopwatch()

    class SlowSource(FakeSource):
        def render_into(self, n: int, out: NDArray[np.uint8]) -> None:
            render_clock.run(0.02)
            super().render_into(n, out)

    class SlowSink(BrokenSink):
        def write(self, index: int, frame: NDArray[np.uint8]) -> None:
            write_clock.run(0.02)
            self.frames_written += 1

        def close(self) -> bool:
            return True

    capture(SlowSource(), SlowSink(tmp_path / "x"), range(12))
    overlaps = sum(
        1
        for r0, r1 in render_clock.spans
        for w0, w1 in write_clock.spans
        if min(r1, w1) > max(r0, w0)
    )
    assert len(write_clock.spans) == 12
    assert overlaps >= 6  # a serial pipeline would have none


def test_summary_counts_one_frame_in_the_singular(tmp_path: Path) -> None:
    from viewer.capture import CaptureResult

    def result(first: int, last: int) -> CaptureResult:
        return CaptureResult(path=tmp_path / "o", frames_written=last - first + 1, first=first,
                             last=last, requested=range(first, last + 1), interrupted=False,
                             published=True, seconds=2.0)

    assert result(700, 700).summary().startswith("wrote 1 frame (frame 700) to ")
    assert result(5, 6).summary().startswith("wrote 2 frames (frames 5-6) to ")


class RgbaSource(FakeSource):
    """A source that can also render RGBA frames (as the offscreen renderer can)."""

    def __init__(self, size: tuple[int, int] = (W, H)) -> None:
        super().__init__(size)
        self.rgba: list[int] = []

    def render_rgba_into(self, n: int, out: NDArray[np.uint8]) -> None:
        out[..., :3] = fake_frame(n, self.size)
        out[..., 3] = 255
        self.rgba.append(n)


@pytest.mark.parametrize("name", ["clip.mp4", "frames/"])
def test_rgba_frames_go_only_to_a_sink_that_takes_them(tmp_path: Path, name: str) -> None:
    """MP4 gets RGBA frames (GL reads them as a plain copy), PNG keeps getting RGB; the
    video shows the same pictures either way."""
    size, frames = (128, 72), range(0, 20)
    source = RgbaSource(size)
    out = tmp_path / name
    capture(source, open_sink(out, frames, size, 30.0), frames)
    if name.endswith(".mp4"):
        assert source.rgba == list(frames) and source.rendered == []
        decoded, _ = decode_mp4(out)
        for n, img in zip(frames, decoded, strict=True):
            assert np.abs(img.astype(int) - fake_frame(n, size).astype(int)).mean() < 6, n
    else:
        assert source.rgba == [] and sorted(source.rendered) == list(frames)
