"""The curve editor's interaction state, GL-free: what the mouse picks, drags, inserts, deletes.

`Editor` owns the scene file (anim.scene_write.SceneFile), the edit history
(anim.edit_history.History) and the Scene built from the current data. The window calls
`hover` / `press` / `move` / `release` with the cursor (pixels, top-left origin) and the
camera's view-projection, the key verbs `delete_selected`, `undo`, `redo`, `save`,
`request_quit`, and after every call that returns True shows `editor.scene` (re-applying its
hotkey overrides). One drag is one undo step; every edit is rebuilt through the same path as
loading a file (anim.edit_data.build).

Draggable: key discs (every family), Bézier handles and Hermite tangent tips (drawn as the
equivalent Bézier handles P ± R/3), and key markers on the s(t) inset (retime).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim import edit
from anim.edit_data import EditError, SceneData, build, key_data, object_label
from anim.edit_history import History
from anim.edit_insert import insert_key
from anim.errors import AnimError
from anim.scene import Scene
from anim.scene_write import SceneFile
from viewer.picking import (
    NO_MODIFIERS,
    CurveSamples,
    Drag,
    Hit,
    Markers,
    Modifiers,
    curve_samples,
    pick,
    pick_inset_key,
    retime_drag,
)

F64 = NDArray[np.float64]

__all__ = ["Editor", "Selection"]

HANDLE_FAMILIES = ("bezier", "hermite")


@dataclass(frozen=True)
class Selection:
    """The selected key (obj, key) and, for a handle, its side (0 in, 1 out)."""

    obj: int
    key: int
    side: int | None = None


@dataclass
class _Gesture:
    """A drag in progress: what is dragged, and how the cursor maps to a new value."""

    target: Selection
    drag: Drag | None = None             # 3-D drags
    inset: tuple[float, tuple[float, float, float, float], tuple[float, float]] | None = None
    cursor: F64 | None = None            # the cursor at the start (inset drags)
    modifiers: Modifiers = NO_MODIFIERS


class Editor:
    """Editing state for one scene file (see the module docstring for the calls)."""

    def __init__(self, file: SceneFile, grid: float = 1.0) -> None:
        self.file = file
        self.history = History(file.data)
        self.scene: Scene = build(file.data, str(file.path))
        self.grid = grid
        self.selected: Selection | None = None
        self.message = ""
        self._gesture: _Gesture | None = None
        self._quit_asked = False
        self._pickables: tuple[SceneData, list[Markers], list[CurveSamples]] | None = None
        self.keys_only = False
        """Pick key discs only (no handles, no curve to insert on): the window sets it while
        a hotkey shows another spline family than the file's."""

    @classmethod
    def open(cls, path: str | Path, packaged: bool | None = None) -> Editor:
        return cls(SceneFile.load(path, packaged=packaged))

    # -- state ------------------------------------------------------------------------
    @property
    def data(self) -> SceneData:
        return self.history.current

    @property
    def dirty(self) -> bool:
        return self.history.dirty

    @property
    def dragging(self) -> bool:
        return self._gesture is not None

    def _show(self, data: SceneData) -> None:
        """Rebuild the scene from `data` (the same path as loading a file)."""
        self.scene = build(data, str(self.file.path))

    def _say(self, text: str) -> None:
        self.message = text
        self._quit_asked = False

    # -- picking ----------------------------------------------------------------------
    def pickables(self) -> tuple[list[Markers], list[CurveSamples]]:
        """Key discs, handles and curve samples of the current data (built once per change)."""
        cached = self._pickables
        if cached is not None and cached[0] is self.data:
            return cached[1], cached[2]
        keys_pts, keys_ids, h_pts, h_ids, curves = [], [], [], [], []
        for i, obj in enumerate(self.scene.objects):
            curve = obj.curve
            for k, key in enumerate(self.data["objects"][i].get("keys") or ()):
                keys_pts.append(np.asarray(key["p"], dtype=np.float64))
                keys_ids.append(Selection(i, k))
            if edit.family(self.data, i) in HANDLE_FAMILIES:
                ctrl = np.asarray(curve.control_polygon().points, dtype=np.float64)
                for c in range(1, len(ctrl) - 1):
                    if c % 3:
                        key, side = (c + 1) // 3, 0 if c % 3 == 2 else 1
                        h_pts.append(ctrl[c, :3])
                        h_ids.append(Selection(i, key, side))
            curves.append(curve_samples(i, curve))
        markers = [Markers("key", np.array(keys_pts).reshape(-1, 3), keys_ids),
                   Markers("handle", np.array(h_pts).reshape(-1, 3), h_ids)]
        self._pickables = (self.data, markers, curves)
        return markers, curves

    def hover(self, cursor: ArrayLike, view_proj: ArrayLike, viewport: tuple[int, int]
              ) -> Hit | None:
        """What a click at the cursor would pick (for the hover highlight)."""
        markers, curves = self.pickables()
        if self.keys_only:
            markers, curves = markers[:1], []
        return pick(cursor, markers, curves, view_proj, viewport)

    # -- mouse ------------------------------------------------------------------------
    def press(self, cursor: ArrayLike, view_proj: ArrayLike, viewport: tuple[int, int],
              forward: ArrayLike, ctrl: bool = False) -> bool:
        """A left press: start dragging what is picked, or Ctrl+click the curve to insert a
        key. False when nothing is picked (the window orbits instead)."""
        hit = self.hover(cursor, view_proj, viewport)
        if hit is None:
            return False
        if hit.kind == "curve":
            if ctrl:
                return self._insert(int(hit.id), float(hit.u or 0.0))
            return False
        self.selected = hit.id
        self.history.begin()
        drag = Drag.begin(hit.world, cursor, view_proj, viewport, forward, self.grid)
        self._gesture = _Gesture(hit.id, drag=drag)
        return True

    def press_inset(self, cursor: ArrayLike, rect: tuple[float, float, float, float],
                    t_range: tuple[float, float], viewport_height: int, obj: int = 0) -> bool:
        """A left press on the s(t) inset: start retiming the key marker under the cursor."""
        times = [float(k["t"]) for k in self.data["objects"][obj]["keys"]]
        k = pick_inset_key(cursor, times, rect, t_range, viewport_height)
        if k is None:
            return False
        self.selected = Selection(obj, k)
        self.history.begin()
        self._gesture = _Gesture(Selection(obj, k), inset=(times[k], rect, t_range),
                                 cursor=np.asarray(cursor, dtype=np.float64))
        return True

    def move(self, cursor: ArrayLike, modifiers: Modifiers = NO_MODIFIERS) -> bool:
        """Cursor motion during a drag: preview the edit (True if the scene changed)."""
        g = self._gesture
        if g is None:
            return False
        if g.drag is not None and modifiers.fine != g.modifiers.fine:
            # Shift slows the motion from here on (no jump); axis lock and snap apply to the
            # whole drag from its start, as in Blender.
            g.drag = g.drag.rebased(cursor, g.modifiers)
        g.modifiers = modifiers
        base = self._gesture_base()
        try:
            new = self._edited(base, g, cursor)
        except EditError as err:
            self._say(str(err))
            return False
        self.history.preview(new)
        self._show(new)
        return True

    def _gesture_base(self) -> SceneData:
        base = self.history.gesture_base  # the data at press: every preview starts from it
        assert base is not None
        return base

    def _edited(self, base: SceneData, g: _Gesture, cursor: ArrayLike) -> SceneData:
        t = g.target
        if g.inset is not None:
            assert g.cursor is not None
            start_t, rect, t_range = g.inset
            keys = base["objects"][t.obj]["keys"]
            prev = float(keys[t.key - 1]["t"]) if t.key > 0 else None
            nxt = float(keys[t.key + 1]["t"]) if t.key + 1 < len(keys) else None
            dx = float(np.asarray(cursor, dtype=np.float64)[0] - g.cursor[0])
            return edit.retime_key(base, t.obj, t.key, retime_drag(start_t, dx, rect, t_range,
                                                                  prev, nxt))
        assert g.drag is not None
        pos = g.drag.position(cursor, g.modifiers)
        if t.side is None:
            return edit.move_key(base, t.obj, t.key, pos)
        if edit.family(base, t.obj) == "hermite":
            p = np.asarray(key_data(base, t.obj, t.key)["p"], dtype=np.float64)
            r = 3.0 * (pos - p) if t.side == 1 else 3.0 * (p - pos)
            return edit.set_tangent(base, t.obj, t.key, r)
        return edit.set_handle(base, t.obj, t.key, t.side, pos)

    def release(self) -> bool:
        """End the drag: one undo step if anything moved."""
        if self._gesture is None:
            return False
        self._gesture = None
        changed = self.history.commit()
        if changed:
            self._say("")
        return changed

    def cancel(self) -> None:
        """Escape during a drag: back to where it started."""
        if self._gesture is not None:
            self._gesture = None
            self._show(self.history.cancel())

    # -- key verbs --------------------------------------------------------------------
    def _apply(self, new: SceneData, message: str) -> bool:
        self.history.apply(new)
        self._show(new)
        self._say(message)
        return True

    def _insert(self, obj: int, u: float) -> bool:
        try:
            ins = insert_key(self.data, obj, u)
        except EditError as err:
            self._say(str(err))
            return False
        self.selected = Selection(obj, ins.key)
        return self._apply(ins.data, ins.message)

    def delete_selected(self) -> bool:
        """Delete / Backspace: remove the selected key (refused below the family minimum)."""
        s = self.selected
        if s is None:
            self._say("no key selected")
            return False
        try:
            new = edit.delete_key(self.data, s.obj, s.key)
        except EditError as err:
            self._say(str(err))
            return False
        self.selected = None
        return self._apply(new, f"deleted key {s.key} of object {object_label(self.data, s.obj)}")

    def undo(self) -> bool:
        restored = self.history.undo()
        if restored is None:
            self._say("nothing to undo")
            return False
        self._show(restored)
        self._say("undo")
        return True

    def redo(self) -> bool:
        restored = self.history.redo()
        if restored is None:
            self._say("nothing to redo")
            return False
        self._show(restored)
        self._say("redo")
        return True

    def save(self) -> bool:
        """Ctrl+S: write the edits back (see anim.scene_write for where and why)."""
        try:
            saved = self.file.save(self.data)
        except AnimError as err:
            self._say(f"not saved: {err}")
            return False
        self.file = saved.file
        self.history.mark_saved()
        self._say(saved.message)
        return True

    def request_quit(self) -> bool:
        """Q: True to quit now; with unsaved changes the first Q only asks."""
        if not self.dirty or self._quit_asked:
            return True
        self.message = "unsaved changes: press Q again to quit without saving, Ctrl+S to save"
        self._quit_asked = True
        return False

    def reload(self) -> bool:
        """The file changed on disk: reload it when nothing is unsaved, else keep the edits."""
        if self.dirty:
            self._say(f"{self.file.path.name} changed on disk; your edits are kept and Ctrl+S "
                      "saves them beside it")
            return False
        try:
            self.file = SceneFile.load(self.file.path, packaged=self.file.packaged)
            scene = build(self.file.data, str(self.file.path))
        except AnimError as err:
            self._say(f"reload failed: {err}")
            return False
        self.history = History(self.file.data, self.history.depth)
        self.scene, self.selected = scene, None
        return True

    # -- HUD --------------------------------------------------------------------------
    def hud_lines(self) -> list[str]:
        """The selected key (index, time, position, handle type), unsaved state, message."""
        out: list[str] = []
        s = self.selected
        if s is not None:
            try:
                out.append(self._describe(s))
            except EditError:
                self.selected = None
        if self.dirty:
            out.append("* unsaved changes (Ctrl+S saves)")  # ASCII: the HUD font has no dot
        if self.message:
            out.append(self.message)
        return out

    def _describe(self, s: Selection) -> str:
        k = key_data(self.data, s.obj, s.key)
        x, y, z = (float(v) for v in k["p"])
        text = (f"{object_label(self.data, s.obj)} key {s.key} (P{s.key + 1}): "
                f"t = {float(k['t']):.3f} s, "
                f"p = ({x:.3f}, {y:.3f}, {z:.3f})")
        if edit.family(self.data, s.obj) == "bezier":
            text += f", handles {edit.handle_type(self.data, s.obj, s.key)}"
        return text

    def describe_state(self) -> dict[str, Any]:
        """A summary for tests and logs: path, dirty, undo/redo depth, selection."""
        return {"path": str(self.file.path), "dirty": self.dirty,
                "can_undo": self.history.can_undo, "can_redo": self.history.can_redo,
                "selected": self.selected}
