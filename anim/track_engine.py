"""Old name of anim.engine (kept as an alias module; import from anim.engine)."""

from anim.engine import Engine, EngineResult, EngineTrack, PathFrames

__all__ = ["Engine", "EngineResult", "EngineTrack", "PathFrames"]
