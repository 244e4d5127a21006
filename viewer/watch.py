"""Scene-file watcher: polls the file's stat so saved edits reach the window within a second.

Polling (mtime_ns, size, inode) is portable and cheap at a few checks per second.
Editors that save by writing a new file and renaming it over the old one change the
inode; a file that is briefly missing mid-save is not reported until it is back.
A change is reported once the stat has been seen unchanged for one poll (`settle`),
so a half-written file is not loaded while the editor is still writing it.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

Signature = tuple[int, int, int]


def _signature(path: Path) -> Signature | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size, st.st_ino)


class FileWatcher:
    """`changed()` is True once per completed change of `path` (polled every `interval` s)."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        interval: float = 0.25,
        *,
        settle: bool = True,
        now: Callable[[], float] = time.monotonic,
    ) -> None:
        self.path = Path(path)
        self.interval = float(interval)
        self.settle = settle
        self._now = now
        self._seen = _signature(self.path)
        self._pending: Signature | None = None
        self._next = now() + self.interval

    def changed(self) -> bool:
        """Poll (at most once per interval); True when a finished edit has been seen."""
        now = self._now()
        if now < self._next:
            return False
        self._next = now + self.interval
        sig = _signature(self.path)
        if sig is None or sig == self._seen:
            self._pending = None
            return False
        if self.settle and sig != self._pending:
            self._pending = sig  # report it next poll if nothing moves in between
            return False
        self._seen, self._pending = sig, None
        return True

    def mark_seen(self) -> None:
        """Forget changes up to now (after an explicit reload, say)."""
        self._seen = _signature(self.path)
        self._pending = None
