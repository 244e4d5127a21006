"""The hotkey table: every binding of issue 5 is there, unique, dispatches to the right verb."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from viewer import hotkeys
from viewer.clock import Clock
from viewer.hotkeys import HOTKEYS, dispatch, help_lines, help_rows, lookup, markdown_table
from viewer.options import ViewOptions

# Issue 5's list, as (key, shift): each must be bound.
ISSUE_KEYS = [
    *((str(n), False) for n in range(1, 7)),
    ("TAB", False), ("A", False), ("T", False), ("E", False), ("SPACE", False),
    ("LEFT", False), ("RIGHT", False), ("LEFT", True), ("RIGHT", True),
    ("UP", False), ("DOWN", False), ("LEFT_BRACKET", False), ("RIGHT_BRACKET", False),
    ("L", False), ("P", False), ("K", False), ("D", False), ("G", False), ("HOME", False),
    ("N", False), ("C", False), ("I", False),  # issue 10: keys, dot colours, HUD modes
    ("R", False), ("S", False), ("ESCAPE", False), ("Q", False), ("H", False), ("F1", False),
]  # fmt: skip


@dataclass
class Recorder:
    """A Controls that records which verbs the actions called."""

    clock: Clock = field(default_factory=lambda: Clock(60.0, 30.0, now=lambda: 0.0))
    options: ViewOptions = field(default_factory=ViewOptions)
    calls: list[tuple[str, object]] = field(default_factory=list)

    def set_family(self, family: str) -> None:
        self.calls.append(("set_family", family))

    def cycle_family(self, step: int) -> None:
        self.calls.append(("cycle_family", step))

    def cycle_alpha(self) -> None:
        self.calls.append(("cycle_alpha", None))

    def cycle_timing(self) -> None:
        self.calls.append(("cycle_timing", None))

    def cycle_easing(self, step: int) -> None:
        self.calls.append(("cycle_easing", step))

    def cycle_loop(self) -> None:
        self.calls.append(("cycle_loop", None))

    def jump_key(self, step: int) -> None:
        self.calls.append(("jump_key", step))

    def frame_all(self) -> None:
        self.calls.append(("frame_all", None))

    def reload(self) -> None:
        self.calls.append(("reload", None))

    def screenshot(self) -> None:
        self.calls.append(("screenshot", None))

    def quit(self) -> None:
        self.calls.append(("quit", None))

    def undo(self) -> None:
        self.calls.append(("undo", None))

    def redo(self) -> None:
        self.calls.append(("redo", None))

    def save(self) -> None:
        self.calls.append(("save", None))

    def delete_key(self) -> None:
        self.calls.append(("delete_key", None))

    def lock_axis(self, axis: int) -> None:
        self.calls.append(("lock_axis", axis))


@pytest.mark.parametrize(("key", "shift"), ISSUE_KEYS)
def test_every_key_the_issue_lists_is_bound(key: str, shift: bool) -> None:
    hotkey = lookup(key, shift)
    assert hotkey is not None and hotkey.shift == shift


def test_bindings_are_unique_and_named_as_glfw_names_them() -> None:
    import glfw  # a dependency: a rename or a missing install must fail here, not skip

    pairs = [(h.key, h.shift, h.ctrl) for h in HOTKEYS]
    assert len(pairs) == len(set(pairs))
    for h in HOTKEYS:
        assert isinstance(getattr(glfw, f"KEY_{h.key}"), int), h.key


def test_family_keys_follow_the_contract_order() -> None:
    from anim.curves import FAMILIES

    assert tuple(f for _, f, _ in hotkeys.FAMILY_KEYS) == FAMILIES
    rec = Recorder()
    for n, family in enumerate(FAMILIES, start=1):
        assert dispatch(rec, str(n))
        assert rec.calls[-1] == ("set_family", family)


def test_actions_reach_the_right_verbs() -> None:
    rec = Recorder()
    expect = {
        ("TAB", False): ("cycle_family", 1), ("TAB", True): ("cycle_family", -1),
        ("A", False): ("cycle_alpha", None), ("T", False): ("cycle_timing", None),
        ("E", False): ("cycle_easing", 1), ("E", True): ("cycle_easing", -1),
        ("L", False): ("cycle_loop", None), ("UP", False): ("jump_key", 1),
        ("DOWN", False): ("jump_key", -1), ("HOME", False): ("frame_all", None),
        ("R", False): ("reload", None), ("S", False): ("screenshot", None),
        ("ESCAPE", False): ("quit", None), ("Q", False): ("quit", None),
    }  # fmt: skip
    for (key, shift), call in expect.items():
        assert dispatch(rec, key, shift)
        assert rec.calls[-1] == call, key


def test_clock_and_option_keys_change_state() -> None:
    rec = Recorder()
    clock, opts = rec.clock, rec.options
    dispatch(rec, "SPACE")
    assert not clock.playing
    dispatch(rec, "RIGHT")
    dispatch(rec, "RIGHT", repeat=True)
    assert clock.frame == 2
    dispatch(rec, "LEFT")
    assert clock.frame == 1
    dispatch(rec, "RIGHT", shift=True)
    assert clock.frame == clock.last_frame  # looping clock: the frame before the wrap
    dispatch(rec, "LEFT", shift=True)
    assert clock.t == 0.0
    dispatch(rec, "RIGHT_BRACKET")
    assert clock.speed == 2.0
    dispatch(rec, "LEFT_BRACKET")
    dispatch(rec, "LEFT_BRACKET")
    assert clock.speed == 0.5
    for key, attr in (("P", "show_polygon"), ("N", "show_keys"), ("D", "show_spacing"),
                      ("G", "show_graph")):  # fmt: skip
        before = getattr(opts, attr)
        dispatch(rec, key)
        assert getattr(opts, attr) is (not before)
    dispatch(rec, "C")
    assert opts.dot_colors == "speed"
    dispatch(rec, "C")
    assert opts.dot_colors == "plain"
    dispatch(rec, "K")
    assert opts.tick_mode == "parameter"
    dispatch(rec, "K")
    assert opts.tick_mode == "arclength"
    dispatch(rec, "H")
    assert opts.show_help
    dispatch(rec, "F1")
    assert not opts.show_help


def test_repeats_only_reach_repeatable_keys_and_unbound_keys_are_ignored() -> None:
    rec = Recorder()
    assert not dispatch(rec, "P", repeat=True)
    assert rec.options.show_polygon
    assert not dispatch(rec, "M")
    assert not dispatch(rec, "P", ctrl=True)  # Ctrl reaches only Ctrl bindings
    assert dispatch(rec, "Q", shift=True)  # no Shift+Q binding: falls back to Q
    assert rec.calls == [("quit", None)]


def test_help_and_readme_show_every_binding() -> None:
    text = "\n".join(help_lines())
    table = markdown_table()
    for h in HOTKEYS:
        shown = "1-6" if h.key.isdigit() else h.shown  # the family keys share one row
        assert shown in text and (h.row or h.description) in text, h
        assert shown in table
    assert "Shift+Left" in text and "F1" in text and "wheel" in table
    assert len(help_rows()) == len(help_lines()) <= 26  # fits the overlay
    assert all(line.isascii() for line in help_lines())  # the HUD font has ASCII only


def test_the_readme_lists_the_same_table() -> None:
    """The README's hotkey table is `markdown_table()`, row for row (N and C included)."""
    from pathlib import Path

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    for row in markdown_table().splitlines():
        assert row in readme, row


def test_editing_keys_reach_the_editing_verbs_and_s_stays_the_screenshot() -> None:
    rec = Recorder()
    expect = [
        (("Z", False, True), ("undo", None)),
        (("Z", True, True), ("redo", None)),
        (("Y", False, True), ("redo", None)),
        (("S", False, True), ("save", None)),
        (("S", False, False), ("screenshot", None)),
        (("DELETE", False, False), ("delete_key", None)),
        (("BACKSPACE", False, False), ("delete_key", None)),
        (("X", False, False), ("lock_axis", 0)),
        (("Y", False, False), ("lock_axis", 1)),
        (("Z", False, False), ("lock_axis", 2)),
    ]
    for (key, shift, ctrl), call in expect:
        assert dispatch(rec, key, shift, ctrl=ctrl)
        assert rec.calls[-1] == call, (key, shift, ctrl)
    assert dispatch(rec, "Z", ctrl=True, repeat=True)  # holding Ctrl+Z walks back
    assert not dispatch(rec, "S", ctrl=True, repeat=True)  # holding Ctrl+S saves once
    redo = lookup("Z", True, ctrl=True)
    assert redo is not None and redo.shown == "Ctrl+Shift+Z"
