"""`inbetween render`: real scenes, real EGL frames, outputs decoded by independent readers.

In-process runs go through `inbetween.cli.main` (the real subcommand wiring); the range-split
and Ctrl-C tests use separate processes, as a render farm or a user at a terminal would.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import av
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.typing import NDArray
from PIL import Image

from anim.commands import UsageError, parse_frames
from anim.scene import DEFAULT_SCENE
from inbetween.cli import main
from viewer.render_cli import parse_size
from viewer.writers import CaptureError, frame_filename

SCENE = str(DEFAULT_SCENE)


def run_cli(*args: str) -> int:
    return main(["render", SCENE, *args])


def png_frames(folder: Path) -> dict[str, NDArray[np.uint8]]:
    out = {}
    for path in sorted(folder.glob("frame_*.png")):
        with Image.open(path) as im:
            out[path.name] = np.asarray(im.convert("RGB"))
    return out


def mp4_frames(path: Path) -> tuple[list[NDArray[np.uint8]], str, str]:
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        frames = [
            np.asarray(f.to_ndarray(format="rgb24"), np.uint8) for f in container.decode(stream)
        ]
        return frames, str(stream.codec_context.name), str(stream.codec_context.pix_fmt)


def no_temp_files(folder: Path) -> bool:
    return not any(p.name.endswith(".part") for p in folder.rglob("*"))


def cli_subprocess(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "inbetween", "render", SCENE, *args],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


# --------------------------------------------------------------------------- parsing


def test_parse_size() -> None:
    assert parse_size("1280x720") == (1280, 720)
    assert parse_size(" 64 X 48 ") == (64, 48)
    for bad in ("1280", "x720", "12.5x10", "0x10", "-4x4", "axb"):
        with pytest.raises(CaptureError, match="--size"):
            parse_size(bad)


@given(st.integers(1, 5000).flatmap(lambda n: st.tuples(st.just(n), st.integers(0, n - 1))))
def test_parse_frames_accepts_every_valid_range(case: tuple[int, int]) -> None:
    n, a = case
    b = n  # any stop in (a, n]
    assert parse_frames(f"{a}:{b}", n) == range(a, b)
    assert parse_frames(f"{a}:", n) == range(a, n)
    assert parse_frames(f":{a + 1}", n) == range(0, a + 1)
    assert parse_frames(str(a), n) == range(a, a + 1)
    assert parse_frames(None, n) == range(n)


@pytest.mark.parametrize("bad", ["5:5", "7:3", "0:1801", "-1:4", "a:b", "1:2:3", "1800"])
def test_parse_frames_rejects(bad: str) -> None:
    with pytest.raises(UsageError, match=r"--frames.*0:1800|--frames.*expected"):
        parse_frames(bad, 1800)


# --------------------------------------------------------------------------- outputs


def test_png_sequence_one_summary_line_and_no_bar_when_not_a_terminal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "seq"
    assert run_cli("--out", str(out), "--size", "48x28", "--frames", "100:104") == 0
    frames = png_frames(out)
    assert list(frames) == [frame_filename(n) for n in range(100, 104)]
    assert all(f.shape == (28, 48, 3) for f in frames.values())
    captured = capsys.readouterr()
    assert captured.err == ""  # no progress bar when stderr is not a terminal
    summary = re.fullmatch(r"wrote 4 frames \(frames 100-103\) to '(.+)' in ([\d.]+) s "
                           r"\(([\d.]+|inf) fps\)\n", captured.out)
    assert summary and Path(summary[1]) == out, captured.out


def test_gif_and_mp4(tmp_path: Path) -> None:
    gif, mp4 = tmp_path / "a.gif", tmp_path / "a.mp4"
    assert run_cli("--out", str(gif), "--size", "64x36", "--frames", "0:12") == 0
    assert run_cli("--out", str(mp4), "--size", "64x36", "--frames", "0:12") == 0
    with Image.open(gif) as im:
        assert getattr(im, "n_frames", 1) == 12 and im.size == (64, 36)
    frames, codec, pix_fmt = mp4_frames(mp4)
    assert len(frames) == 12 and frames[0].shape == (36, 64, 3)
    assert (codec, pix_fmt) == ("h264", "yuv420p")
    assert no_temp_files(tmp_path)


def test_mp4_matches_the_png_frames(tmp_path: Path) -> None:
    """The video shows the same pictures as the lossless frames (up to H.264 loss)."""
    seq, mp4 = tmp_path / "seq", tmp_path / "v.mp4"
    args = ("--size", "128x72", "--frames", "900:906", "--samples", "0")
    assert run_cli("--out", str(seq), *args) == 0
    assert run_cli("--out", str(mp4), "--crf", "12", *args) == 0
    decoded, _, _ = mp4_frames(mp4)
    for png, video in zip(png_frames(seq).values(), decoded, strict=True):
        assert np.abs(png.astype(int) - video.astype(int)).mean() < 4


def test_gif_matches_the_png_frames(tmp_path: Path) -> None:
    """256 colours per frame, composited rectangles: still the same pictures as the PNGs."""
    seq, gif = tmp_path / "seq", tmp_path / "v.gif"
    args = ("--size", "160x90", "--frames", "1200:1206")
    assert run_cli("--out", str(seq), *args) == 0
    assert run_cli("--out", str(gif), *args) == 0
    with Image.open(gif) as im:
        decoded = []
        for i in range(getattr(im, "n_frames", 1)):
            im.seek(i)
            decoded.append(np.asarray(im.convert("RGB")).astype(int))
    pngs = list(png_frames(seq).values())
    assert len(decoded) == len(pngs) == 6
    for png, frame in zip(pngs, decoded, strict=True):
        assert np.abs(png.astype(int) - frame).mean() < 3


def test_range_split_equals_one_full_run(tmp_path: Path) -> None:
    full, split = tmp_path / "full", tmp_path / "split"
    common = ("--size", "96x54")
    runs = [
        cli_subprocess("--out", str(full), "--frames", "600:612", *common),
        cli_subprocess("--out", str(split), "--frames", "600:605", *common),
        cli_subprocess("--out", str(split), "--frames", "605:612", *common),
    ]
    for r in runs:
        assert r.returncode == 0, r.stderr
    a, b = png_frames(full), png_frames(split)
    assert list(a) == list(b) == [frame_filename(n) for n in range(600, 612)]
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert not np.array_equal(a[frame_filename(600)], a[frame_filename(611)])


def test_fps_override_changes_the_frame_count(tmp_path: Path) -> None:
    out = tmp_path / "slow"
    assert run_cli("--out", str(out), "--size", "32x18", "--fps", "0.5", "--samples", "0") == 0
    assert len(png_frames(out)) == 31  # 60 s at 0.5 fps: frames 0..30, the last key at 60 s


@pytest.mark.parametrize(
    ("option", "value", "frame", "changed"),
    [
        ("--spline", "bspline", 450, 50),
        # keys timing vs constant speed along the path: the dart is elsewhere mid-way
        ("--timing", "arclength", 200, 20),
    ],
)
def test_an_override_changes_the_picture(
    tmp_path: Path, option: str, value: str, frame: int, changed: int
) -> None:
    default, override = tmp_path / "default", tmp_path / "override"
    args = ("--size", "96x54", "--frames", str(frame))
    assert run_cli("--out", str(default), *args) == 0
    assert run_cli("--out", str(override), option, value, *args) == 0
    a = png_frames(default)[frame_filename(frame)]
    b = png_frames(override)[frame_filename(frame)]
    assert np.count_nonzero(np.any(a != b, axis=2)) > changed


# --------------------------------------------------------------------------- refusals


def one_line_error(capsys: pytest.CaptureFixture[str], *words: str) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    for word in words:
        assert word in err, err
    return err


@pytest.mark.parametrize("name", ["keep.gif", "keep.mp4"])
def test_refuses_to_overwrite(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    out = tmp_path / name
    out.write_bytes(b"precious")
    assert run_cli("--out", str(out), "--size", "32x18", "--frames", "0:2") == 2
    one_line_error(capsys, "already exists", "--overwrite")
    assert out.read_bytes() == b"precious"
    assert run_cli("--out", str(out), "--size", "32x18", "--frames", "0:2", "--overwrite") == 0
    assert out.read_bytes() != b"precious"


def test_refuses_to_overwrite_png_frames(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "seq"
    assert run_cli("--out", str(out), "--size", "32x18", "--frames", "0:3") == 0
    stamp = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert run_cli("--out", str(out), "--size", "32x18", "--frames", "2:5") == 2
    one_line_error(capsys, "frame_00002.png", "--overwrite")
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == stamp


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("--out", "x.avi"), ("unknown extension", ".gif", ".mp4")),
        (("--out", "x.mp4", "--size", "65x36"), ("even width and height",)),
        (("--out", "d", "--size", "big"), ("--size", "WIDTHxHEIGHT")),
        (("--out", "d", "--frames", "10:2"), ("--frames", "0:1801")),
        (("--out", "d", "--frames", "0:5000"), ("--frames", "0:1801")),
        (("--out", "d", "--samples", "-2"), ("--samples",)),
        (("--out", "d", "--fps", "0"), ("--fps",)),
        (("--out", "x.mp4", "--crf", "99"), ("--crf",)),
        (("--out", "d", "--spline", "wiggly"), ("wiggly",)),
        (("--out", "d", "--timing", "sometimes"), ("sometimes",)),
        (("--out", "x.gif", "--fps", "60"), ("at most 50 fps",)),
    ],
)
def test_bad_input_is_one_line_exit_2(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    args: tuple[str, ...],
    words: tuple[str, ...],
) -> None:
    monkeypatch.chdir(tmp_path)
    assert run_cli(*args) == 2
    one_line_error(capsys, *words)
    assert list(tmp_path.iterdir()) == []  # nothing was created


def test_bad_scene_is_one_line_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("fps = 30\n[[objects]]\nname = 'x'\n")
    assert main(["render", str(bad), "--out", str(tmp_path / "o")]) == 2
    one_line_error(capsys, "bad.toml")


# --------------------------------------------------------------------------- Ctrl-C


def test_ctrl_c_leaves_a_playable_shorter_mp4(tmp_path: Path) -> None:
    out = tmp_path / "cut.mp4"
    proc = subprocess.Popen(
        [sys.executable, "-m", "inbetween", "render", SCENE, "--out", str(out), "--size", "128x72"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    # Wait until encoded data reaches the temporary file: frames are really flowing.
    while time.monotonic() < deadline and proc.poll() is None:
        parts = [p for p in tmp_path.iterdir() if p.name.endswith(".part")]
        if parts and parts[0].stat().st_size > 0:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "render finished before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    match = re.search(r"interrupted.*wrote (\d+) frames \(frames 0-(\d+)\)", err)
    assert match, err
    written = int(match[1])
    assert 0 < written < 1800 and int(match[2]) == written - 1
    frames, codec, _ = mp4_frames(out)
    assert codec == "h264" and len(frames) == written
    assert no_temp_files(tmp_path)
    assert os.listdir(tmp_path) == ["cut.mp4"]


def test_progress_bar_on_a_terminal(tmp_path: Path) -> None:
    """stderr a pseudo-terminal: a redrawn bar there; the one-line summary on stdout."""
    import pty

    leader, follower = pty.openpty()
    out = tmp_path / "seq"
    args = ["--out", str(out), "--size", "32x18", "--frames", "0:40", "--samples", "0"]
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "inbetween", "render", SCENE, *args],
            stdout=subprocess.PIPE,
            stderr=follower,
            timeout=120,
            check=False,
            text=True,
        )
        os.close(follower)
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # EIO: the terminal's other end is closed and drained
                break
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(leader)
    text = b"".join(chunks).decode()
    assert proc.returncode == 0, text
    assert "\r[" in text and "40/40" in text
    assert "wrote" not in text  # the summary is the command's output, on stdout
    assert re.fullmatch(r"wrote 40 frames \(frames 0-39\) to .* s \(.* fps\)\n", proc.stdout)
    assert len(png_frames(out)) == 40


def test_the_lecture_renders_its_last_key_frame(tmp_path: Path) -> None:
    """Frame 1800 (t = 60 s, key P6) is a frame of the once-scene; 1801 is not."""
    out = tmp_path / "end"
    assert run_cli("--out", str(out), "--size", "32x18", "--samples", "0", "--frames",
                   "1799:") == 0
    assert list(png_frames(out)) == [frame_filename(1799), frame_filename(1800)]
    assert run_cli("--out", str(out), "--frames", "1801") == 2


def test_no_headless_gl_is_one_line_saying_what_to_install(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import viewer.offscreen

    def no_egl(*args: object, **kwargs: object) -> None:
        raise viewer.offscreen.OffscreenUnavailable(
            "offscreen rendering needs an EGL OpenGL 3.3 driver (on Debian/Ubuntu: "
            "libegl1 libegl-mesa0 libgl1-mesa-dri); creating the context failed: no EGL")

    monkeypatch.setattr(viewer.offscreen, "OffscreenRenderer", no_egl)
    assert run_cli("--out", str(tmp_path / "o"), "--frames", "0:2") == 1
    err = one_line_error(capsys, "libegl-mesa0")
    assert "internal error" not in err and err.startswith("inbetween: offscreen rendering")
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())
