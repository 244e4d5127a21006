"""The curve editor in the window, GL-free: a Session whose scene is an Editor's.

`EditSession` is the window's `Session` when the scene comes from a file: the Editor
(viewer.editor) owns the file, the edit history and the scene built from the current data;
after every call that changes the data the session shows the editor's scene through
`Session.set_base` (hotkey overrides applied again, `version` bumped so the renderer
rebuilds once, camera and clock kept). The window hands it the cursor in framebuffer
pixels (top-left origin) and an `EditView` of the frame it drew; the hotkey table's
editing verbs (undo, redo, save, delete_key, lock_axis, quit) land here.

While a hotkey shows another spline family than the file's, only the file's keys can be
dragged (handles and the curve belong to the family in the file): the HUD says so, and the
shown family's handles (Bézier, Hermite), which are no key of the file, are not drawn.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim import edit
from anim.edit_data import EditError, key_data
from viewer.editor import HANDLE_FAMILIES, Editor, Selection
from viewer.picking import Hit, Modifiers
from viewer.session import Session

F64 = NDArray[np.float64]
Rect = tuple[float, float, float, float]

__all__ = ["EditSession", "EditView"]


@dataclass(frozen=True)
class EditView:
    """What the mouse needs to know about the frame just drawn.

    `view_proj` is the renderer's world → clip matrix, `size` the framebuffer (pixels),
    `forward` the camera's unit view direction; `inset` the s(t) graph's axes rectangle
    (x, y, w, h; pixels, origin bottom left) and the first object's key-time range it
    spans, or None when the graph is hidden."""

    view_proj: F64
    size: tuple[int, int]
    forward: F64
    inset: tuple[Rect, tuple[float, float]] | None = None


class EditSession(Session):
    """The Session of a scene file open for editing (see the module docstring)."""

    def __init__(
        self,
        editor: Editor,
        *,
        now: Callable[[], float] = time.perf_counter,
        screenshot_dir: Path | None = None,
    ) -> None:
        super().__init__(editor.scene, editor.file.path, now=now,
                         screenshot_dir=screenshot_dir or Path.cwd())  # fmt: skip
        self.editor = editor
        self.saves = 0  # goes up on every save (the window stops watching its own writes)
        self.hovered: Hit | None = None
        self.axis: int | None = None
        self._last: tuple[F64, bool, bool] | None = None  # the drag's cursor, fine, snap
        self._reload_after_drag = False  # the file changed during a drag: look after it

    # -- state --------------------------------------------------------------------------
    @property
    def dragging(self) -> bool:
        return self.editor.dragging

    def file_family(self) -> str:
        """The first object's spline family as the file gives it."""
        return edit.family(self.editor.data, 0) if self.editor.data.get("objects") else ""

    def family_switched(self) -> bool:
        """True while a hotkey shows another family than the file's."""
        shown = self.overrides.get("spline")
        return shown is not None and shown != self.file_family()

    def _relay(self) -> None:
        """The editor's message, if any, to the HUD and stdout (once)."""
        text, self.editor.message = self.editor.message, ""
        if text:
            self.say(text)

    def _edited(self) -> None:
        """Show the editor's scene (after any call that changed the data)."""
        self.set_base(self.editor.scene)

    # -- mouse ----------------------------------------------------------------------------
    def press(self, cursor: ArrayLike, view: EditView, ctrl: bool = False) -> bool:
        """A left press: retime a key on the s(t) inset, drag a key / handle / tangent tip,
        or Ctrl+click the curve to insert a key. False when nothing is hit (orbit)."""
        ed = self.editor
        ed.keys_only = self.family_switched()
        at = np.asarray(cursor, dtype=np.float64)
        if view.inset is not None:
            rect, t_range = view.inset
            if ed.press_inset(at, rect, t_range, view.size[1]):
                return self._began(at)
        changed_before = ed.data
        if not ed.press(at, view.view_proj, view.size, view.forward, ctrl):
            self._relay()
            return False
        if ed.dragging:
            return self._began(at)
        if ed.data is not changed_before:  # Ctrl+click inserted a key
            self._edited()
        self._relay()
        return True

    def _began(self, cursor: F64) -> bool:
        self.axis, self.hovered = None, None
        self._last = (cursor, False, False)
        return True

    def drag_to(self, cursor: ArrayLike, fine: bool = False, snap: bool = False) -> bool:
        """Cursor motion during a drag (Shift = fine, Ctrl = snap): preview the edit."""
        if not self.editor.dragging:
            return False
        at = np.asarray(cursor, dtype=np.float64)
        self._last = (at, fine, snap)
        moved = self.editor.move(at, Modifiers(self.axis, fine, snap))
        if moved:
            self._edited()
        self._relay()
        return moved

    def release(self) -> bool:
        """The left button is up: the drag becomes one undo step."""
        if not self.editor.dragging:
            return False
        changed = self.editor.release()
        self._last = None
        self._relay()
        if self._reload_after_drag:
            self._reload_after_drag = False
            self.reload(automatic=True)
        return changed

    def cancel_drag(self) -> None:
        """Escape during a drag: everything back to where the drag started."""
        self.editor.cancel()
        self._last, self.axis = None, None
        self._edited()
        self.say("drag cancelled")

    def hover_at(self, cursor: ArrayLike, view: EditView) -> Hit | None:
        """What a click at the cursor would pick (drawn as the hover ring)."""
        if self.editor.dragging:
            return self.hovered
        self.editor.keys_only = self.family_switched()
        self.hovered = self.editor.hover(np.asarray(cursor, dtype=np.float64),
                                         view.view_proj, view.size)  # fmt: skip
        return self.hovered

    # -- hotkey verbs (viewer.hotkeys.Controls) ----------------------------------------------
    def lock_axis(self, axis: int) -> None:
        """X / Y / Z while dragging: lock to that world axis (again: unlock)."""
        if not self.editor.dragging or self._last is None:
            self.say("X / Y / Z lock a drag to an axis: press them while dragging")
            return
        self.axis = None if self.axis == axis else axis
        self.say(f"locked to the {'xyz'[axis]} axis" if self.axis is not None else "axis free")
        cursor, fine, snap = self._last
        self.drag_to(cursor, fine, snap)

    def undo(self) -> None:
        if self.editor.dragging:
            return
        if self.editor.undo():
            self._edited()
        self._relay()

    def redo(self) -> None:
        if self.editor.dragging:
            return
        if self.editor.redo():
            self._edited()
        self._relay()

    def delete_key(self) -> None:
        if self.editor.dragging:
            return
        if self.editor.delete_selected():
            self._edited()
        self._relay()

    def save(self) -> None:
        """Ctrl+S: write the edits back (anim.scene_write decides where, and says so)."""
        if self.editor.save():
            self.path = self.editor.file.path
            self.saves += 1
        self._relay()

    def quit(self) -> None:
        """Esc / Q: cancel a drag; else quit, asking once while edits are unsaved."""
        if self.editor.dragging:
            self.cancel_drag()
            return
        if self.editor.request_quit():
            self.should_quit = True
        else:
            self._relay()

    def reload(self, automatic: bool = False) -> bool:
        """R, or the file changed on disk: read it again unless edits are unsaved (then
        they are kept and the HUD says so)."""
        ed = self.editor
        if ed.dragging:  # not in the middle of a gesture: when the button is up
            self._reload_after_drag = True
            return False
        if ed.dirty:
            ed.reload()  # refuses, and says why
            self._relay()
            return False
        if not ed.reload():
            text, ed.message = ed.message, ""
            self.options.error = text
            print(text, file=sys.stderr, flush=True)
            return False
        self.take_reloaded(ed.scene, automatic)
        return True

    # -- per frame ---------------------------------------------------------------------------
    def refresh_hud(self, fps: float | None) -> None:
        """The Session's HUD state plus the editor's: selected key, unsaved changes, the
        hover ring and the selection mark, handles hidden while another family shows."""
        super().refresh_hud(fps)
        opts, ed = self.options, self.editor
        lines = ed.hud_lines()
        shown = str(self.overrides.get("spline", ""))
        hide = self.family_switched() and shown in HANDLE_FAMILIES  # handles of no file key
        if self.family_switched():
            lines.insert(0, f"editing the {self.file_family()} keys (shown as {shown}"
                            + ("; its handles hidden)" if hide else ")"))  # fmt: skip
        opts.edit_lines = lines
        opts.hide_handles = hide
        hover = self.hovered if not ed.dragging else None
        opts.hover_point = _point(hover.world) if hover is not None else None
        opts.selected_point = self._selected_point(ed.selected)

    def _selected_point(self, sel: Selection | None) -> tuple[float, float, float] | None:
        if sel is None:
            return None
        markers, _ = self.editor.pickables()
        for m in markers:
            for i, ident in enumerate(m.ids):
                if ident == sel:
                    return _point(m.points[i])
        try:
            return _point(key_data(self.editor.data, sel.obj, sel.key)["p"])
        except (EditError, KeyError, IndexError):
            return None


def _point(p: ArrayLike) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in np.asarray(p, dtype=np.float64).reshape(-1)[:3])
    return x, y, z
