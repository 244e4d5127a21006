"""A test scene: two nested closed loops (radius 8 and 2, one inside the other), no
camera given (the automatic one). Before issue 10 the inner loop's dart was a few pixels."""

from __future__ import annotations

import math
from typing import Any


def nested_loops_toml(outer: float = 8.0, inner: float = 2.0, keys: int = 8) -> str:
    """The scene as TOML text: each loop a closed Catmull-Rom through `keys` points."""
    parts = ['title = "two nested loops"', "fps = 30", "duration = 12.0", ""]
    for name, radius, color, period in (("outer", outer, "#e69f00", 12.0),
                                        ("inner", inner, "#56b4e9", 6.0)):  # fmt: skip
        parts += ["[[objects]]", f'name = "{name}"', 'spline = "catmull-rom"', "closed = true",
                  f"period = {period}", 'loop = "loop"', 'orientation = "path"',
                  f'color = "{color}"', ""]  # fmt: skip
        for k in range(keys):
            a = 2.0 * math.pi * k / keys
            t = period * k / keys
            x, z = radius * math.cos(a), radius * math.sin(a)
            parts += ["[[objects.keys]]", f"t = {t!r}", f"p = [{x!r}, 0.0, {z!r}]", ""]
    return "\n".join(parts)


def nested_loops() -> Any:
    from anim.scene import loads_scene

    return loads_scene(nested_loops_toml(), "toml", "nested_loops.toml")
