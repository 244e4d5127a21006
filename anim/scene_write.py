"""Save edited scene data back to its file: only what was edited changes, atomically, safely.

`SceneFile.load(path)` remembers the text, the data it parses to and a stamp of the file
(mtime, size, SHA-256). `SceneFile.save(data)` patches the original text (TOML through tomlkit,
JSON by spans, see `anim.toml_patch` / `anim.json_patch`), checks that the new text parses to
exactly the edited data, and writes it through a temporary file in the same folder renamed over
the target. It never overwrites a file that changed on disk since it was loaded: the edits go to
``NAME.edited.toml`` beside it instead. A scene inside the installed package is never written:
a copy goes to the current folder. The returned `Saved` says where and why.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.resources
import json
import logging
import os
import tempfile
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from anim.edit_data import SceneData, plain
from anim.errors import SceneError
from anim.json_patch import patch_json
from anim.toml_patch import patch_toml

__all__ = ["FileStamp", "Saved", "SceneFile", "deep_plain", "is_packaged", "render"]

log = logging.getLogger(__name__)

FORMATS = {".toml": "toml", ".json": "json"}
EDITED_SUFFIX = ".edited"


@dataclass(frozen=True)
class FileStamp:
    """What a file looked like when read: any change of mtime, size or content shows."""

    mtime_ns: int
    size: int
    sha256: str

    @classmethod
    def of(cls, path: Path) -> FileStamp | None:
        """The stamp of `path` now, or None if it does not exist."""
        try:
            st = path.stat()
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
        except FileNotFoundError:
            return None
        return cls(st.st_mtime_ns, st.st_size, digest)


def deep_plain(value: Any) -> Any:
    """Scene data with numpy arrays/scalars and tuples as plain lists and numbers, copied."""
    value = plain(value)
    if isinstance(value, Mapping):
        return {str(k): deep_plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [deep_plain(v) for v in value]
    return value


def _parse(text: str, fmt: str, where: str) -> dict[str, Any]:
    try:
        data = tomllib.loads(text) if fmt == "toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise SceneError(f"{where}: cannot parse: {exc}") from None
    if not isinstance(data, dict):
        raise SceneError(f"{where}: the top level must be a table/object")
    return data


def render(text: str, fmt: str, old: SceneData, new: SceneData) -> str:
    """The file text for `new`, made by patching `text` (which holds `old`)."""
    new_plain = deep_plain(new)
    out = patch_toml(text, old, new_plain) if fmt == "toml" else patch_json(text, old, new_plain)
    if _parse(out, fmt, "<rendered>") != new_plain:
        raise SceneError("internal error: the patched scene text does not read back as the "
                         "edited data; nothing was written")
    return out


def is_packaged(path: Path) -> bool:
    """True for a scene file inside the installed `anim.scenes` package (site-packages)."""
    pkg = Path(str(importlib.resources.files("anim.scenes"))).resolve()
    installed = any(part in ("site-packages", "dist-packages") for part in pkg.parts)
    return installed and path.resolve().is_relative_to(pkg)


def _atomic_write(path: Path, text: str) -> None:
    """Write `text` to a temporary file beside `path`, then rename it over `path`."""
    mode = path.stat().st_mode & 0o777 if path.exists() else None
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def edited_name(path: Path) -> Path:
    """``NAME.edited.toml`` beside ``NAME.toml`` (or stays the same for an .edited file)."""
    if path.stem.endswith(EDITED_SUFFIX):
        return path
    return path.with_name(path.stem + EDITED_SUFFIX + path.suffix)


@dataclass(frozen=True)
class Saved:
    """The outcome of a save: the file now in use (target, text, data, stamp) and a message."""

    file: SceneFile
    message: str
    redirected: bool  # True when the edits went somewhere other than the loaded file

    @property
    def path(self) -> Path:
        return self.file.path


@dataclass(frozen=True)
class SceneFile:
    """A loaded scene file: its text, the data it parses to, and its stamp at load time."""

    path: Path
    fmt: str
    text: str
    data: dict[str, Any]
    stamp: FileStamp | None
    packaged: bool = False

    @classmethod
    def load(cls, path: str | Path, packaged: bool | None = None) -> SceneFile:
        """Read `path` (.toml or .json); `packaged` None = detect (see `is_packaged`)."""
        p = Path(path)
        fmt = FORMATS.get(p.suffix.lower())
        if fmt is None:
            raise SceneError(f"{p}: unknown scene file type {p.suffix!r}; use .toml or .json")
        try:
            raw = p.read_bytes()
        except OSError as exc:
            raise SceneError(f"{p}: cannot read: {exc.strerror or exc}") from None
        text = raw.decode("utf-8")
        stamp = FileStamp(p.stat().st_mtime_ns, len(raw), hashlib.sha256(raw).hexdigest())
        return cls(p, fmt, text, _parse(text, fmt, str(p)), stamp,
                   is_packaged(p) if packaged is None else packaged)

    def changed_on_disk(self) -> bool:
        """True when the file is no longer what was loaded (edited elsewhere, or gone)."""
        return FileStamp.of(self.path) != self.stamp

    def _target(self) -> tuple[Path, str]:
        if self.packaged:
            dest = Path.cwd() / self.path.name
            if dest.exists():
                dest = edited_name(dest)
            return dest, (f"{self.path.name} is the scene packaged with inbetween; saved a copy "
                          f"to {dest}")
        if self.changed_on_disk():
            dest = edited_name(self.path)
            return dest, (f"{self.path} changed on disk since it was loaded; it was left as it "
                          f"is and the edits were saved to {dest}")
        return self.path, f"saved {self.path}"

    def save(self, data: SceneData) -> Saved:
        """Write `data` (edited from `self.data`); the returned file is the one to save to next."""
        text = render(self.text, self.fmt, self.data, data)
        dest, message = self._target()
        try:
            _atomic_write(dest, text)
        except OSError as exc:
            raise SceneError(f"{dest}: cannot save: {exc.strerror or exc}") from None
        log.info("%s", message)
        saved = SceneFile(dest, self.fmt, text, deep_plain(data), FileStamp.of(dest))
        return Saved(saved, message, dest != self.path)
