"""Read a .gltf or .glb container: the JSON document and the bytes of the buffers it names.

Only what the file names is read, and only from the file's own folder: a buffer URI is a
base64 `data:` URI or a relative path resolved against the folder. Absolute paths, `..`
escapes (also through symlinks) and remote URIs are refused. Every problem is one
`SceneError` naming the file.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
import urllib.parse
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any

from anim.errors import SceneError
from anim.file_read import GLTF_SUFFIXES, is_gltf_path, read_bytes
from anim.gltf_limits import MAX_GLTF_BYTES, MAX_JSON_BYTES

GLB_MAGIC = b"glTF"
GLB_HEADER = struct.Struct("<4sII")
CHUNK_HEADER = struct.Struct("<II")
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942

__all__ = ["GLTF_SUFFIXES", "GltfFile", "is_gltf_path", "read_gltf_file"]


@dataclass
class GltfFile:
    """A parsed glTF document with lazy, checked access to its buffers."""

    path: Path
    where: str  # the name used in messages
    doc: dict[str, Any]
    glb_bin: bytes | None = None
    _buffers: dict[int, bytes] = field(default_factory=dict)

    def fail(self, what: str) -> SceneError:
        return SceneError(f"{self.where}: {what}")

    def items(self, kind: str) -> list[Any]:
        """A top-level array (accessors, nodes, ...), [] when absent; never another type."""
        value = self.doc.get(kind, [])
        if not isinstance(value, list):
            raise self.fail(f"'{kind}' must be an array, not {type(value).__name__}")
        return value

    def item(self, kind: str, index: Any, what: str) -> dict[str, Any]:
        """`kind[index]` as a dict; a bad or out-of-range index names `what` refers to it."""
        arr = self.items(kind)
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(arr):
            raise self.fail(f"{what} refers to {kind}[{index!r}], but the file has "
                            f"{len(arr)} {kind}")
        value = arr[index]
        if not isinstance(value, dict):
            raise self.fail(f"{kind}[{index}] must be an object")
        return value

    def buffer(self, index: Any, what: str) -> bytes:
        """The bytes of buffers[index] (read once), at least its declared byteLength long."""
        buf = self.item("buffers", index, what)
        if index not in self._buffers:
            data = self._load_buffer(index, buf)
            length = buf.get("byteLength")
            if isinstance(length, bool) or not isinstance(length, int) or length < 0:
                raise self.fail(f"buffers[{index}].byteLength must be a whole number >= 0")
            if len(data) < length:
                raise self.fail(f"buffers[{index}] has {len(data)} bytes, but byteLength "
                                f"says {length} (truncated buffer?)")
            self._buffers[index] = data
        return self._buffers[index]

    def _load_buffer(self, index: int, buf: dict[str, Any]) -> bytes:
        uri = buf.get("uri")
        if uri is None:
            if index == 0 and self.glb_bin is not None:
                return self.glb_bin
            raise self.fail(f"buffers[{index}] has no uri and there is no GLB binary chunk")
        if not isinstance(uri, str):
            raise self.fail(f"buffers[{index}].uri must be a string")
        if uri.startswith("data:"):
            return decode_data_uri(uri, f"{self.where}: buffers[{index}]")
        return read_relative(self.path.parent, uri, f"{self.where}: buffers[{index}]")


def decode_data_uri(uri: str, where: str) -> bytes:
    """The payload of a base64 `data:` URI (the only data URIs glTF buffers use)."""
    head, sep, payload = uri.partition(",")
    if not sep or not head.endswith(";base64"):
        raise SceneError(f"{where}: data URI is not base64 ('data:...;base64,...')")
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        raise SceneError(f"{where}: data URI holds invalid base64") from None


def read_relative(folder: Path, uri: str, where: str) -> bytes:
    """Read a relative URI inside `folder`; anything that would leave the folder is refused."""
    parsed = urllib.parse.urlsplit(uri)
    if parsed.scheme or parsed.netloc:
        raise SceneError(f"{where}: URI {uri!r} is remote or has a scheme; only relative "
                         "file names and data: URIs are read")
    rel = PurePosixPath(urllib.parse.unquote(parsed.path))
    if rel.is_absolute() or "\\" in str(rel) or ":" in str(rel):
        raise SceneError(f"{where}: URI {uri!r} is an absolute path; give it relative "
                         "to the file's folder")
    if ".." in rel.parts:
        raise SceneError(f"{where}: URI {uri!r} leaves the file's folder ('..')")
    base = folder.resolve()
    target = (base / Path(*rel.parts)).resolve()
    if not target.is_relative_to(base):
        raise SceneError(f"{where}: URI {uri!r} resolves outside the file's folder")
    try:
        size = target.stat().st_size
        if size > MAX_GLTF_BYTES:
            raise SceneError(f"{where}: {uri!r} is {size} bytes; at most {MAX_GLTF_BYTES}")
        return target.read_bytes()
    except FileNotFoundError:
        raise SceneError(f"{where}: buffer file {uri!r} not found next to the file") from None
    except OSError as exc:
        raise SceneError(f"{where}: cannot read {uri!r}: {exc.strerror or exc}") from None


def read_gltf_file(path: str | Path) -> GltfFile:
    """Read and parse a .gltf (JSON) or .glb (binary container) file."""
    p = Path(path)
    where = str(path)
    if not is_gltf_path(p):
        raise SceneError(f"{where}: not a glTF file name; use .gltf or .glb")
    raw = read_bytes(p, where, MAX_GLTF_BYTES, "glTF file")
    if raw[:4] == GLB_MAGIC:
        text, bin_chunk = split_glb(raw, where)
    elif p.suffix.lower() == ".glb":
        raise SceneError(f"{where}: broken GLB header: magic is {raw[:4]!r}, not b'glTF'")
    else:
        text, bin_chunk = _utf8(raw, where), None
    return GltfFile(p, where, parse_json(text, where), bin_chunk)


def split_glb(raw: bytes, where: str) -> tuple[str, bytes | None]:
    """The JSON text and the optional BIN chunk of a GLB container (glTF 2.0 §4.4)."""
    if len(raw) < GLB_HEADER.size + CHUNK_HEADER.size:
        raise SceneError(f"{where}: broken GLB header: only {len(raw)} bytes")
    _magic, version, length = GLB_HEADER.unpack_from(raw, 0)
    if version != 2:
        raise SceneError(f"{where}: broken GLB header: version {version}, expected 2")
    if length != len(raw):
        raise SceneError(f"{where}: broken GLB header: it declares {length} bytes, the file "
                         f"has {len(raw)} (truncated or padded file)")
    chunks: list[tuple[int, bytes]] = []
    offset = GLB_HEADER.size
    while offset < len(raw):
        if offset + CHUNK_HEADER.size > len(raw):
            raise SceneError(f"{where}: broken GLB: truncated chunk header at byte {offset}")
        clen, ctype = CHUNK_HEADER.unpack_from(raw, offset)
        start = offset + CHUNK_HEADER.size
        if start + clen > len(raw):
            raise SceneError(f"{where}: broken GLB: chunk at byte {offset} declares {clen} "
                             f"bytes, only {len(raw) - start} remain")
        chunks.append((ctype, raw[start:start + clen]))
        offset = start + clen
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise SceneError(f"{where}: broken GLB: the first chunk is not JSON")
    if len(chunks[0][1]) > MAX_JSON_BYTES:
        raise SceneError(f"{where}: JSON chunk larger than {MAX_JSON_BYTES} bytes")
    bin_chunk = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == CHUNK_BIN else None
    return _utf8(chunks[0][1], where), bin_chunk


def _utf8(raw: bytes, where: str) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SceneError(f"{where}: JSON is not UTF-8 text (byte {exc.start})") from None


def parse_json(text: str, where: str) -> dict[str, Any]:
    """The glTF JSON object; syntax errors (e.g. a truncated file) give line and column."""
    try:
        doc = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise SceneError(f"{where}: JSON syntax error at line {exc.lineno}, column "
                         f"{exc.colno}: {exc.msg} (truncated file?)") from None
    except ValueError as exc:
        raise SceneError(f"{where}: {exc}") from None
    except RecursionError:
        raise SceneError(f"{where}: JSON is nested too deeply") from None
    if not isinstance(doc, dict):
        raise SceneError(f"{where}: the glTF JSON must be an object")
    asset = doc.get("asset")
    version = asset.get("version") if isinstance(asset, dict) else None
    if not isinstance(version, str) or not version.startswith("2."):
        raise SceneError(f"{where}: asset.version is {version!r}; only glTF 2.x is read")
    return doc


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a valid JSON number")
