"""Undo/redo over scene data: one edit or one whole gesture (a mouse drag) is one step.

The history holds scene data versions (shared, never mutated), not built scenes or GPU state.
A gesture: `begin()`, any number of `preview(data)` while the mouse moves (the current data
follows, no step is recorded), then `commit()` records one step from the data at `begin` (or
`cancel()` goes back to it). The depth is bounded: the oldest steps fall off.
"""

from __future__ import annotations

from collections import deque

from anim.edit_data import EditError, SceneData

__all__ = ["History"]

DEFAULT_DEPTH = 200


class History:
    """Current scene data with bounded undo and redo stacks and a 'saved' marker."""

    def __init__(self, data: SceneData, depth: int = DEFAULT_DEPTH) -> None:
        if depth < 1:
            raise EditError(f"history depth must be >= 1, got {depth}")
        self.current: SceneData = data
        self._undo: deque[SceneData] = deque(maxlen=depth)
        self._redo: list[SceneData] = []
        self._gesture_base: SceneData | None = None
        self._saved: SceneData | None = data

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    @property
    def in_gesture(self) -> bool:
        return self._gesture_base is not None

    @property
    def gesture_base(self) -> SceneData | None:
        """The data when the gesture began (previews are edits of it), or None."""
        return self._gesture_base

    @property
    def depth(self) -> int:
        """How many undo steps are kept."""
        return self._undo.maxlen or 1

    @property
    def dirty(self) -> bool:
        """True when the current data is not the version last marked saved (or loaded)."""
        return self.current is not self._saved

    def apply(self, data: SceneData) -> SceneData:
        """Record `data` as the new current version (one undo step; redo is cleared)."""
        if self.in_gesture:
            return self.preview(data)
        if data is not self.current:
            self._undo.append(self.current)
            self._redo.clear()
            self.current = data
        return data

    def begin(self) -> None:
        """Start a gesture: later previews are one step, recorded at `commit`."""
        if self.in_gesture:
            raise EditError("a gesture is already in progress; commit or cancel it first")
        self._gesture_base = self.current

    def preview(self, data: SceneData) -> SceneData:
        """During a gesture: show `data` as current without recording a step."""
        if not self.in_gesture:
            raise EditError("preview outside a gesture; call begin() first")
        self.current = data
        return data

    def commit(self) -> bool:
        """End the gesture; True if it changed anything (and so recorded one step)."""
        base = self._end()
        if self.current is base:
            return False
        self._undo.append(base)
        self._redo.clear()
        return True

    def cancel(self) -> SceneData:
        """End the gesture and go back to the data at `begin`."""
        self.current = self._end()
        return self.current

    def _end(self) -> SceneData:
        if self._gesture_base is None:
            raise EditError("no gesture in progress")
        base, self._gesture_base = self._gesture_base, None
        return base

    def undo(self) -> SceneData | None:
        """Step back; returns the restored data, or None when there is nothing to undo."""
        if self.in_gesture:
            self.cancel()
        if not self._undo:
            return None
        self._redo.append(self.current)
        self.current = self._undo.pop()
        return self.current

    def redo(self) -> SceneData | None:
        """Step forward again after an undo; None when there is nothing to redo."""
        if self.in_gesture or not self._redo:
            return None
        self._undo.append(self.current)
        self.current = self._redo.pop()
        return self.current

    def mark_saved(self, data: SceneData | None = None) -> None:
        """Remember the current (or given) version as the one on disk."""
        self._saved = self.current if data is None else data
