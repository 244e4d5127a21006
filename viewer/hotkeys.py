"""The one table of hotkeys: key → action → description.

The window dispatches key presses through `lookup()`, the help overlay (H / F1) shows
`help_lines()`, and the README's table is `markdown_table()` — all three read HOTKEYS,
so they cannot drift apart. Keys are named as GLFW names them without the `KEY_`
prefix ("1", "TAB", "LEFT_BRACKET"), which keeps this module free of GL imports.
Actions are plain functions of the viewer's `Controls` (the window's session object).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from viewer.clock import Clock
    from viewer.options import ViewOptions

FAMILY_KEYS: tuple[tuple[str, str, str], ...] = (
    ("1", "linear", "linear"),
    ("2", "hermite", "Hermite"),
    ("3", "catmull-rom", "Catmull-Rom"),
    ("4", "bezier", "Bezier"),
    ("5", "bspline", "B-spline"),
    ("6", "nurbs", "NURBS"),
)
"""(key, family name in anim.curves.FAMILIES, display name), in the issue's order."""


class Controls(Protocol):
    """What an action may touch: the clock, the view options and the session's verbs."""

    clock: Clock
    options: ViewOptions

    def set_family(self, family: str) -> None: ...
    def cycle_family(self, step: int) -> None: ...
    def cycle_alpha(self) -> None: ...
    def cycle_timing(self) -> None: ...
    def cycle_easing(self, step: int) -> None: ...
    def cycle_loop(self) -> None: ...
    def jump_key(self, step: int) -> None: ...
    def frame_all(self) -> None: ...
    def reload(self) -> object: ...
    def screenshot(self) -> None: ...
    def quit(self) -> None: ...
    def undo(self) -> None: ...
    def redo(self) -> None: ...
    def save(self) -> None: ...
    def delete_key(self) -> None: ...
    def lock_axis(self, axis: int) -> None: ...


Action = Callable[[Controls], None]


@dataclass(frozen=True)
class Hotkey:
    """One binding. `shift` / `ctrl` bindings need Shift / Ctrl; `repeat` ones also fire
    on key repeat.

    Neighbouring bindings with the same `row` share one line of the help (e.g. "Left /
    Right  one frame back / forward"), which keeps the overlay short.
    """

    key: str
    action: Action
    description: str
    shift: bool = False
    repeat: bool = False
    label: str = ""
    row: str = ""
    ctrl: bool = False

    @property
    def shown(self) -> str:
        """The key as a person reads it, e.g. "Shift+Left", "Ctrl+Shift+Z"."""
        name = self.label or _LABELS.get(self.key, self.key)
        return ("Ctrl+" if self.ctrl else "") + ("Shift+" if self.shift else "") + name


_LABELS = {
    "TAB": "Tab", "SPACE": "Space", "LEFT": "Left", "RIGHT": "Right", "UP": "Up", "DOWN": "Down",
    "LEFT_BRACKET": "[", "RIGHT_BRACKET": "]", "HOME": "Home", "ESCAPE": "Esc",
    "DELETE": "Delete", "BACKSPACE": "Backspace",
}  # fmt: skip
"""Key labels in plain ASCII: the HUD's bitmap font has no arrow glyphs."""


# -- actions -----------------------------------------------------------------------
def _family(family: str) -> Action:
    def choose_family(c: Controls) -> None:
        c.set_family(family)

    choose_family.__name__ = f"family_{family}"
    return choose_family


def next_family(c: Controls) -> None:
    """Tab: the next spline family, wrapping around."""
    c.cycle_family(+1)


def previous_family(c: Controls) -> None:
    """Shift+Tab: the previous spline family."""
    c.cycle_family(-1)


def cycle_alpha(c: Controls) -> None:
    c.cycle_alpha()


def cycle_timing(c: Controls) -> None:
    c.cycle_timing()


def next_easing(c: Controls) -> None:
    c.cycle_easing(+1)


def previous_easing(c: Controls) -> None:
    c.cycle_easing(-1)


def play_pause(c: Controls) -> None:
    c.clock.toggle()


def frame_back(c: Controls) -> None:
    c.clock.step(-1)


def frame_forward(c: Controls) -> None:
    c.clock.step(+1)


def to_start(c: Controls) -> None:
    c.clock.to_start()


def to_end(c: Controls) -> None:
    c.clock.to_end()


def next_key(c: Controls) -> None:
    c.jump_key(+1)


def previous_key(c: Controls) -> None:
    c.jump_key(-1)


def slower(c: Controls) -> None:
    c.clock.slower()


def faster(c: Controls) -> None:
    c.clock.faster()


def cycle_loop(c: Controls) -> None:
    c.cycle_loop()


def toggle_polygon(c: Controls) -> None:
    """P: the control polygon and the handles (keys stay: see N)."""
    c.options.show_polygon = not c.options.show_polygon


def toggle_keys(c: Controls) -> None:
    """N: the key discs and their labels."""
    c.options.show_keys = not c.options.show_keys


def toggle_dot_colors(c: Controls) -> None:
    """C: frame dots in one colour / coloured by speed (slow blue, fast red)."""
    c.options.dot_colors = "plain" if c.options.dot_colors == "speed" else "speed"


def toggle_tick_mode(c: Controls) -> None:
    """K: ticks at equal arc length ↔ at equal parameter u (shows that u is not distance)."""
    c.options.tick_mode = "parameter" if c.options.tick_mode == "arclength" else "arclength"


def toggle_spacing(c: Controls) -> None:
    c.options.show_spacing = not c.options.show_spacing


def toggle_graph(c: Controls) -> None:
    c.options.show_graph = not c.options.show_graph


def cycle_hud(c: Controls) -> None:
    """I: HUD full -> compact -> off -> full."""
    o = c.options
    if not o.show_hud:
        o.show_hud, o.hud_mode = True, "full"
    elif o.hud_mode == "full":
        o.hud_mode = "compact"
    else:
        o.show_hud = False


def toggle_help(c: Controls) -> None:
    c.options.show_help = not c.options.show_help


def frame_all(c: Controls) -> None:
    c.frame_all()


def reload(c: Controls) -> None:
    c.reload()


def screenshot(c: Controls) -> None:
    c.screenshot()


def quit_viewer(c: Controls) -> None:
    """Esc / Q: quit (while dragging: cancel the drag; with unsaved edits: ask once)."""
    c.quit()


def undo(c: Controls) -> None:
    c.undo()


def redo(c: Controls) -> None:
    c.redo()


def save(c: Controls) -> None:
    """Ctrl+S: write the edits back to the scene file (S alone is the screenshot)."""
    c.save()


def delete_key(c: Controls) -> None:
    c.delete_key()


def _lock(axis: int) -> Action:
    def lock_axis(c: Controls) -> None:
        c.lock_axis(axis)

    lock_axis.__name__ = f"lock_axis_{'xyz'[axis]}"
    return lock_axis


_FAMILY_ROW = "spline: " + " / ".join(shown for _, _, shown in FAMILY_KEYS)

HOTKEYS: tuple[Hotkey, ...] = (
    *(Hotkey(k, _family(f), f"{shown} spline", row=_FAMILY_ROW) for k, f, shown in FAMILY_KEYS),
    Hotkey("TAB", next_family, "next spline family", row="next / previous spline family"),
    Hotkey("TAB", previous_family, "previous spline family", shift=True,
           row="next / previous spline family"),
    Hotkey("A", cycle_alpha, "Catmull-Rom alpha: uniform / centripetal / chordal"),
    Hotkey("T", cycle_timing, "timing mode: keys / arc length / parametric / ..."),
    Hotkey("E", next_easing, "next easing", row="next / previous easing"),
    Hotkey("E", previous_easing, "previous easing", shift=True, row="next / previous easing"),
    Hotkey("SPACE", play_pause, "play / pause"),
    Hotkey("LEFT", frame_back, "one frame back", repeat=True, row="one frame back / forward"),
    Hotkey("RIGHT", frame_forward, "one frame forward", repeat=True,
           row="one frame back / forward"),
    Hotkey("LEFT", to_start, "to the start", shift=True, row="to the start / end"),
    Hotkey("RIGHT", to_end, "to the end", shift=True, row="to the start / end"),
    Hotkey("UP", next_key, "next key", repeat=True, row="next / previous key"),
    Hotkey("DOWN", previous_key, "previous key", repeat=True, row="next / previous key"),
    Hotkey("LEFT_BRACKET", slower, "slower playback (halve speed)", repeat=True,
           row="playback speed: halve / double"),
    Hotkey("RIGHT_BRACKET", faster, "faster playback (double speed)", repeat=True,
           row="playback speed: halve / double"),
    Hotkey("L", cycle_loop, "loop mode: once / loop / ping-pong"),
    Hotkey("P", toggle_polygon, "control polygon and handles on / off",
           row="control polygon + handles / key discs on / off"),
    Hotkey("N", toggle_keys, "key discs and labels on / off",
           row="control polygon + handles / key discs on / off"),
    Hotkey("K", toggle_tick_mode, "ticks at equal arc length / at equal u"),
    Hotkey("D", toggle_spacing, "spacing dots (the inbetweens) on / off",
           row="spacing dots (the inbetweens) on / off, by speed"),
    Hotkey("C", toggle_dot_colors, "spacing dots: one colour / by speed",
           row="spacing dots (the inbetweens) on / off, by speed"),
    Hotkey("G", toggle_graph, "distance-time graph s(t) on / off"),
    Hotkey("I", cycle_hud, "HUD: full / compact / off"),
    Hotkey("HOME", frame_all, "frame everything", row="frame everything / reload the file"),
    Hotkey("R", reload, "reload the scene file", row="frame everything / reload the file"),
    Hotkey("S", screenshot, "screenshot to PNG in screenshots/ beside the scene (path printed)",
           row="screenshot to PNG / save the edited scene"),
    Hotkey("S", save, "save the edited scene file", ctrl=True,
           row="screenshot to PNG / save the edited scene"),
    Hotkey("Z", undo, "undo", ctrl=True, repeat=True, row="undo / redo"),
    Hotkey("Z", redo, "redo", ctrl=True, shift=True, repeat=True, row="undo / redo"),
    Hotkey("Y", redo, "redo", ctrl=True, repeat=True, row="undo / redo"),
    Hotkey("DELETE", delete_key, "delete the selected key", row="delete the selected key"),
    Hotkey("BACKSPACE", delete_key, "delete the selected key", row="delete the selected key"),
    *(Hotkey(a.upper(), _lock(i), f"while dragging: lock to the {a} axis",
             row="while dragging: lock to that axis (Shift fine, Ctrl snap)")
      for i, a in enumerate("xyz")),
    Hotkey("H", toggle_help, "help overlay on / off", row="help overlay on / off"),
    Hotkey("F1", toggle_help, "help overlay on / off", row="help overlay on / off"),
    Hotkey("ESCAPE", quit_viewer, "quit", row="quit (asks once if unsaved; cancels a drag)"),
    Hotkey("Q", quit_viewer, "quit", row="quit (asks once if unsaved; cancels a drag)"),
)  # fmt: skip

MOUSE: tuple[tuple[str, str], ...] = (
    ("left drag", "a key / handle / s(t) key: move it; elsewhere orbit"),
    ("Ctrl+click on the curve", "insert a key there"),
    ("right / middle drag, wheel", "pan, zoom"),
)

_TABLE: dict[tuple[str, bool, bool], Hotkey] = {(h.key, h.shift, h.ctrl): h for h in HOTKEYS}


def lookup(
    key: str, shift: bool = False, repeat: bool = False, ctrl: bool = False
) -> Hotkey | None:
    """The binding for a key press; with Shift and no Shift binding, the plain one.
    Ctrl reaches only Ctrl bindings (Ctrl+S saves, it is not the S screenshot).

    Key repeats only reach bindings marked `repeat` (stepping, speed), so holding `P`
    does not flicker the polygon.
    """
    hotkey = _TABLE.get((key, shift, ctrl)) or (_TABLE.get((key, False, ctrl)) if shift else None)
    if hotkey is None or (repeat and not hotkey.repeat):
        return None
    return hotkey


def dispatch(
    controls: Controls, key: str, shift: bool = False, repeat: bool = False, ctrl: bool = False
) -> bool:
    """Run the action bound to a key on `controls`; False if the key is not bound."""
    hotkey = lookup(key, shift, repeat, ctrl)
    if hotkey is None:
        return False
    hotkey.action(controls)
    return True


def help_rows() -> list[tuple[str, str]]:
    """(keys, description) rows, bindings sharing a `row` merged: ViewOptions.help_lines."""
    groups: list[list[Hotkey]] = []
    for h in HOTKEYS:
        if groups and h.row and groups[-1][0].row == h.row:
            groups[-1].append(h)
        else:
            groups.append([h])
    rows: list[tuple[str, str]] = []
    for g in groups:
        if len(g) > 2 and all(h.key.isdigit() for h in g):
            keys = f"{g[0].shown}-{g[-1].shown}"
        else:
            keys = " / ".join(h.shown for h in g)
        rows.append((keys, g[0].row or g[0].description))
    return rows + list(MOUSE)


def help_lines() -> list[str]:
    """The help overlay's text, one binding per line, keys left-aligned in a column."""
    rows = help_rows()
    width = max(len(k) for k, _ in rows)
    return [f"{k.ljust(width)}  {d}" for k, d in rows]


def markdown_table() -> str:
    """The README's hotkey table (Markdown)."""
    lines = ["| key | action |", "|---|---|"]
    lines += [f"| `{k}` | {d} |" for k, d in help_rows()]
    return "\n".join(lines)
