"""Editor rebuild latency: move one key of a 200-key track, rebuild, evaluate — per family.

    python benchmarks/bench_edit.py [--repeat 15] [--keys 200]

For each spline family a one-object scene with `--keys` keys is written to a temporary TOML
file. "edit" is `anim.edit.move_key` (which checks the result as a file is checked), "rebuild"
the Scene built from the edited data (`anim.edit_data.build`: parse + build), "first eval" the
first `Scene.evaluate` (which builds the batched tables). The peer is a full `load_scene` of
the same file plus its first evaluate. Median of `repeat` runs per stage; the goal (issue 12):
edit + rebuild + first evaluate <= 8 ms. Timings are printed, never asserted.

The rows use `orientation = "fixed"`; the last row repeats Catmull-Rom with the default
`orientation = "path"` (its rotation-minimising frames are built on the first evaluate), which
dominates while that build is a Python loop (`--path-repeat` runs, default 3).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from benchtools import fmt_time

from anim.edit import move_key
from anim.edit_data import build
from anim.scene import load_scene
from anim.scene_write import SceneFile

FAMILIES = ("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs")
GOAL_S = 8e-3


def scene_text(family: str, n: int, orientation: str = "fixed") -> str:
    """A one-object scene of n keys on a wavy helix, one key per second."""
    rng = np.random.default_rng(12)
    lines = ['title = "bench"', "fps = 30", "", "[[objects]]", 'name = "track"',
             f'spline = "{family}"', f'orientation = "{orientation}"', "keys = ["]
    for k in range(n):
        a = 0.35 * k
        p = [6 * np.cos(a) + rng.normal(0, 0.3), 0.05 * k, 6 * np.sin(a) + rng.normal(0, 0.3)]
        lines.append(f"  {{ t = {float(k)}, p = [{p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}] }},")
    lines.append("]")
    return "\n".join(lines) + "\n"


def _stages(fns: list[Callable[[Any], Any]], repeat: int) -> list[float]:
    """Median wall time of each stage of a pipeline (each stage takes the previous result),
    over `repeat` runs after one warm-up run."""
    runs: list[list[float]] = []
    for r in range(repeat + 1):
        value: Any = None
        times = []
        for fn in fns:
            a = time.perf_counter()
            value = fn(value)
            times.append(time.perf_counter() - a)
        if r:
            runs.append(times)
    return [statistics.median(col) for col in zip(*runs, strict=True)]


def family_row(path: Path, repeat: int) -> tuple[float, float, float, float]:
    """(edit, rebuild, first evaluate, peer load+evaluate) medians for the scene at `path`."""
    data = SceneFile.load(path).data
    mid = len(data["objects"][0]["keys"]) // 2
    p0 = np.array(data["objects"][0]["keys"][mid]["p"])
    step = iter(range(1, 10**9))

    def edit(_: Any) -> Any:
        return move_key(data, 0, mid, p0 + np.array([0.01 * next(step), 0.0, 0.0]))

    e, b, v = _stages([edit, build, lambda scene: scene.evaluate(1.5)], repeat)
    peer = sum(_stages([lambda _: load_scene(path), lambda scene: scene.evaluate(1.5)], repeat))
    return e, b, v, peer


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--keys", type=int, default=200)
    ap.add_argument("--path-repeat", type=int, default=3)
    a = ap.parse_args()
    print(f"inbetween bench_edit — {platform.python_implementation()} "
          f"{platform.python_version()}, numpy {np.__version__}, {platform.machine()}; "
          f"move one key of a {a.keys}-key track, median of {a.repeat}")
    head = (f"{'family':<22} {'edit':>11} {'rebuild':>11} {'first eval':>11} {'total':>11} "
            f"{'load_scene peer':>15} {'total/peer':>10}  goal <= 8 ms")
    print(head)
    print("-" * len(head))
    with tempfile.TemporaryDirectory() as tmp:
        cases = [(f, "fixed", a.repeat) for f in FAMILIES]
        cases.append(("catmull-rom", "path", a.path_repeat))
        for fam, orientation, repeat in cases:
            path = Path(tmp) / f"{fam}-{orientation}.toml"
            path.write_text(scene_text(fam, a.keys, orientation))
            e, b, v, peer = family_row(path, repeat)
            total = e + b + v
            ok = "✓" if total <= GOAL_S else "✗"
            label = fam if orientation == "fixed" else f"{fam} (path frames)"
            print(f"{label:<22} {fmt_time(e):>11} {fmt_time(b):>11} {fmt_time(v):>11} "
                  f"{fmt_time(total):>11} {fmt_time(peer):>15} {total / peer:>9.2f}x  {ok}")


if __name__ == "__main__":
    main()
