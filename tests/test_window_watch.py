"""The scene-file watcher on real files: edits, atomic renames, missing files, settling."""

from __future__ import annotations

import os
from pathlib import Path

from viewer.watch import FileWatcher


class Ticker:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def polls(w: FileWatcher, tick: Ticker, n: int) -> list[bool]:
    out = []
    for _ in range(n):
        tick.now += w.interval
        out.append(w.changed())
    return out


def touch(path: Path, text: str, mtime_ns: int) -> None:
    path.write_text(text)
    os.utime(path, ns=(mtime_ns, mtime_ns))


def test_an_edit_is_reported_once_after_it_settles(tmp_path: Path) -> None:
    scene = tmp_path / "s.toml"
    touch(scene, "a = 1\n", 1_000_000_000)
    tick = Ticker()
    w = FileWatcher(scene, now=tick)
    assert polls(w, tick, 3) == [False, False, False]
    touch(scene, "a = 2\n", 2_000_000_000)
    assert polls(w, tick, 4) == [False, True, False, False]


def test_polls_are_rate_limited_by_the_interval(tmp_path: Path) -> None:
    scene = tmp_path / "s.toml"
    touch(scene, "a = 1\n", 1_000_000_000)
    tick = Ticker()
    w = FileWatcher(scene, interval=0.5, settle=False, now=tick)
    touch(scene, "a = 22\n", 2_000_000_000)
    tick.now = 0.1
    assert not w.changed()  # too early to look
    tick.now = 0.6
    assert w.changed()


def test_same_mtime_but_new_size_or_inode_counts(tmp_path: Path) -> None:
    scene = tmp_path / "s.toml"
    touch(scene, "a = 1\n", 5_000_000_000)
    tick = Ticker()
    w = FileWatcher(scene, settle=False, now=tick)
    touch(scene, "a = 100\n", 5_000_000_000)  # coarse-mtime filesystems: only size moves
    assert polls(w, tick, 1) == [True]
    tmp = tmp_path / "s.toml.new"
    touch(tmp, "a = 200\n", 5_000_000_000)  # same size and mtime, renamed over: new inode
    os.replace(tmp, scene)
    assert polls(w, tick, 1) == [True]


def test_a_file_missing_mid_save_is_reported_when_it_is_back(tmp_path: Path) -> None:
    scene = tmp_path / "s.toml"
    touch(scene, "a = 1\n", 1_000_000_000)
    tick = Ticker()
    w = FileWatcher(scene, settle=False, now=tick)
    scene.unlink()
    assert polls(w, tick, 2) == [False, False]
    touch(scene, "a = 3\n", 3_000_000_000)
    assert polls(w, tick, 2) == [True, False]


def test_mark_seen_swallows_changes_already_handled(tmp_path: Path) -> None:
    scene = tmp_path / "s.toml"
    touch(scene, "a = 1\n", 1_000_000_000)
    tick = Ticker()
    w = FileWatcher(scene, now=tick)
    touch(scene, "a = 4\n", 4_000_000_000)
    w.mark_seen()
    assert polls(w, tick, 3) == [False, False, False]
