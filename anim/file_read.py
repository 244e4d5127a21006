"""Reading a named input file whole, with one clear message for each way it can fail.

Scene files and glTF files are read the same way: size-checked before reading, so a
huge file is refused instead of exhausting memory, and every OS error becomes one
`SceneError` line naming the file.
"""

from __future__ import annotations

from pathlib import Path

from anim.errors import SceneError

GLTF_SUFFIXES = (".gltf", ".glb")


def is_gltf_path(path: str | Path) -> bool:
    """True for names ending in .gltf or .glb (any case): those load as glTF, not as scenes."""
    return Path(path).suffix.lower() in GLTF_SUFFIXES


def read_bytes(path: Path, where: str, limit: int, kind: str) -> bytes:
    """The bytes of `path`; `kind` names the file in messages ("scene file", "glTF file")."""
    try:
        size = path.stat().st_size
        if size > limit:
            raise SceneError(f"{where}: file is {size} bytes; a {kind} may have at most "
                             f"{limit} bytes")
        return path.read_bytes()
    except FileNotFoundError:
        raise SceneError(f"{where}: no such {kind}") from None
    except IsADirectoryError:
        raise SceneError(f"{where}: is a directory, not a {kind}") from None
    except OSError as exc:
        raise SceneError(f"{where}: cannot read: {exc.strerror or exc}") from None
