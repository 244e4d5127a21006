"""Load GLSL files from `shaders/` (a checkout) or package `viewer.shaders` (a wheel).

Programs are compiled once per context and cached; a compile or link error becomes a
`ShaderError` that names the shader file and line, e.g. ``line.vert:12: error: ...``.

(This module is not called `viewer/shaders.py` because `viewer.shaders` is the name the
pyproject gives the shader *folder*; a module of the same name would shadow it.)
"""

from __future__ import annotations

import importlib.resources
import re
import weakref
from pathlib import Path

import moderngl

_CHECKOUT_DIR = Path(__file__).resolve().parent.parent / "shaders"
_STAGES = {"vertex_shader": 0, "fragment_shader": 1, "geometry_shader": 2}
# Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error ..."; AMD/Intel: "ERROR: 0:12: ..."
_LINE_RE = re.compile(r"(?:ERROR:\s*)?\d+[:(](\d+)[):]?(?:\(\d+\))?\s*:?\s*(.*)")

_cache: weakref.WeakKeyDictionary[moderngl.Context, dict[tuple[str, ...], moderngl.Program]] = (
    weakref.WeakKeyDictionary()
)


class ShaderError(RuntimeError):
    """A shader file that is missing or does not compile/link; the message names file and line."""


def shader_dir() -> Path:
    """Where the shader files are: the checkout's `shaders/` next to this code if it is
    there (an editable install may map `viewer.shaders` to another tree), else the
    installed package."""
    if any(_CHECKOUT_DIR.glob("*.vert")):
        return _CHECKOUT_DIR
    try:
        root = importlib.resources.files("viewer.shaders")
        path = Path(str(root))
        if path.is_dir() and any(path.glob("*.vert")):
            return path
    except (ModuleNotFoundError, TypeError):
        pass
    return _CHECKOUT_DIR


def shader_source(name: str) -> str:
    """The text of one shader file, e.g. ``shader_source("line.vert")`` (from
    `shader_dir()`: the checkout first, then the installed package)."""
    checkout = _CHECKOUT_DIR / name
    if checkout.is_file():
        return checkout.read_text(encoding="utf-8")
    try:
        root = importlib.resources.files("viewer.shaders")
        res = root.joinpath(name)
        if res.is_file():
            return res.read_text(encoding="utf-8")
    except (ModuleNotFoundError, TypeError):
        pass
    have = sorted(p.name for p in shader_dir().glob("*.*") if p.suffix != ".py")
    raise ShaderError(f"shader file {name!r} not found; available: {', '.join(have)}")


def _explain(err: Exception, files: tuple[str, ...]) -> str:
    """Turn moderngl's compiler log into 'file:line: message' lines."""
    text = str(err)
    current: str | None = None
    out: list[str] = []
    for line in text.splitlines():
        stripped = line.strip()
        if stripped in _STAGES:
            idx = _STAGES[stripped]
            current = files[idx] if idx < len(files) else stripped
            continue
        if not stripped or set(stripped) == {"="}:
            continue
        m = _LINE_RE.match(stripped)
        if m and current is not None:
            out.append(f"{current}:{m.group(1)}: {m.group(2)}")
        elif stripped != "GLSL Compiler failed":
            out.append(f"{current or ' + '.join(files)}: {stripped}")
    return "\n".join(out) if out else f"{' + '.join(files)}: {text.strip()}"


def compile_program(
    ctx: moderngl.Context, vertex: str, fragment: str, *, sources: dict[str, str] | None = None
) -> moderngl.Program:
    """Compile vertex + fragment files (names in `shaders/`) without caching.

    `sources` maps file names to text to use instead of the files (tests use it to feed
    broken shaders through the same error path).
    """
    srcs = sources or {}
    vs = srcs.get(vertex) or shader_source(vertex)
    fs = srcs.get(fragment) or shader_source(fragment)
    try:
        return ctx.program(vertex_shader=vs, fragment_shader=fs)
    except moderngl.Error as exc:
        raise ShaderError(_explain(exc, (vertex, fragment))) from None


def get_program(ctx: moderngl.Context, vertex: str, fragment: str) -> moderngl.Program:
    """The program for (vertex, fragment) on `ctx`, compiled on first use and cached."""
    per_ctx = _cache.setdefault(ctx, {})
    key = (vertex, fragment)
    prog = per_ctx.get(key)
    if prog is None:
        prog = compile_program(ctx, vertex, fragment)
        per_ctx[key] = prog
    return prog


def forget(ctx: moderngl.Context) -> None:
    """Release and drop the cached programs of a context (before the context goes away)."""
    for prog in _cache.pop(ctx, {}).values():
        prog.release()
