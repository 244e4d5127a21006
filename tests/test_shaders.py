"""Shader files: found from the package and the checkout, compile, cache, and name file:line."""

from __future__ import annotations

import importlib.resources
from collections.abc import Iterator
from pathlib import Path

import moderngl
import pytest

from viewer import shaderlib
from viewer.shaderlib import ShaderError, compile_program, get_program, shader_source

CHECKOUT = Path(__file__).resolve().parent.parent / "shaders"
PAIRS = [
    ("line.vert", "line.frag"),
    ("sprite.vert", "sprite.frag"),
    ("mesh.vert", "mesh.frag"),
    ("text.vert", "text.frag"),
    ("dots.vert", "sprite.frag"),
    ("resolve.vert", "resolve.frag"),
    ("resolve.vert", "resolve_ms.frag"),
    ("node_mesh.vert", "node_mesh.frag"),
]


@pytest.fixture(scope="module")
def ctx() -> Iterator[moderngl.Context]:
    c = moderngl.create_standalone_context(backend="egl")
    yield c
    assert c.error == "GL_NO_ERROR"
    shaderlib.forget(c)
    c.release()


@pytest.fixture(autouse=True)
def _no_gl_error(request: pytest.FixtureRequest) -> Iterator[None]:
    yield
    if "ctx" in request.fixturenames:
        assert request.getfixturevalue("ctx").error == "GL_NO_ERROR"


def test_every_shader_file_is_in_the_package_and_packaged_patterns() -> None:
    import fnmatch
    import tomllib

    files = sorted(p.name for p in CHECKOUT.iterdir() if p.suffix in {".vert", ".frag"})
    assert {n for pair in PAIRS for n in pair} == set(files)
    project = tomllib.loads((CHECKOUT.parent / "pyproject.toml").read_text(encoding="utf-8"))
    tool = project["tool"]["setuptools"]
    assert tool["package-dir"]["viewer.shaders"] == "shaders"
    patterns = tool["package-data"]["viewer.shaders"]
    for name in files:
        assert any(fnmatch.fnmatch(name, p) for p in patterns), name
        # what the renderer loads is this checkout's file
        assert shader_source(name) == (CHECKOUT / name).read_text(encoding="utf-8")
        assert shader_source(name).startswith("#version 330 core")
    root = Path(str(importlib.resources.files("viewer.shaders")))
    if root.resolve() == CHECKOUT.resolve():  # installed from this checkout: the same files
        assert sorted(p.name for p in root.iterdir() if p.suffix in {".vert", ".frag"}) == files


@pytest.mark.parametrize(("vert", "frag"), PAIRS)
def test_programs_compile_and_are_cached_per_context(ctx, vert, frag) -> None:
    p1 = get_program(ctx, vert, frag)
    p2 = get_program(ctx, vert, frag)
    assert p1 is p2
    other = moderngl.create_standalone_context(backend="egl")
    try:
        assert get_program(other, vert, frag) is not p1
    finally:
        shaderlib.forget(other)
        other.release()
        ctx.__enter__()  # make the module's context current again
    assert ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("target", ["line.vert", "line.frag"])
def test_compile_error_names_the_file_and_line(ctx, target) -> None:
    src = shader_source(target).splitlines()
    # break the line after `void main() {`: its 1-based number is what the error must say
    at = next(i for i, s in enumerate(src) if s.startswith("void main()")) + 1
    src.insert(at, "    this_is_not_glsl;")
    with pytest.raises(ShaderError) as info:
        compile_program(ctx, "line.vert", "line.frag", sources={target: "\n".join(src)})
    msg = str(info.value)
    assert f"{target}:{at + 1}:" in msg, msg
    assert "this_is_not_glsl" in msg
    assert ctx.error == "GL_NO_ERROR"


def test_missing_shader_file_lists_what_exists() -> None:
    with pytest.raises(ShaderError, match=r"'nope\.vert' not found; available: .*line\.vert"):
        shader_source("nope.vert")


def test_explain_understands_other_drivers_formats() -> None:
    nv = "GLSL Compiler failed\n\nfragment_shader\n===============\n0(17) : error C1008: undefined"
    amd = "GLSL Compiler failed\n\nvertex_shader\n=============\nERROR: 0:9: 'x' : undeclared"
    assert "b.frag:17: error C1008" in shaderlib._explain(Exception(nv), ("a.vert", "b.frag"))
    assert "a.vert:9:" in shaderlib._explain(Exception(amd), ("a.vert", "b.frag"))
