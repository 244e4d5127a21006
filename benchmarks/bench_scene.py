"""Scene benchmarks: batched Scene.evaluate vs a naive per-object loop, load and sample times.

    python benchmarks/bench_scene.py [--repeat 7] [--frames 200]

Prints one table (best-of-`repeat` wall time per call, median over `frames` distinct times
where it says "per frame"). The goal from issue 3: the 100-object crowd evaluates in
<= 1 ms per frame. Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import platform
import statistics
from collections.abc import Callable
from typing import Any

import numpy as np
from benchtools import best, fmt_time

from anim.scene import Scene, load_scene, scene_path


def per_frame(fn: Callable[[float], Any], times: np.ndarray, repeat: int) -> float:
    """Median over frames of the best-of-`repeat` time of fn(t)."""
    out = []
    for t in times:
        out.append(best(lambda t=float(t): fn(t), repeat))
    return statistics.median(out)


def naive_loop(scene: Scene) -> Callable[[float], Any]:
    """What batching replaces: one ObjectTrack.evaluate per object per frame."""
    objs = scene.objects
    for o in objs:
        o.evaluate(0.0)  # build each object's own engine outside the timing

    def run(t: float) -> list[Any]:
        return [o.evaluate(t) for o in objs]

    return run


def direct_loop(scene: Scene) -> Callable[[float], Any]:
    """Per-object reference: each object's own Curve and ArcLength, one object at a time."""
    objs = scene.objects

    def run(t: float) -> list[Any]:
        out = []
        for o in objs:
            u = o.evaluate(t).u
            out.append((o.curve.evaluate(u), o.arclength.s(u)))
        return out

    return run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--frames", type=int, default=200, help="distinct times per 'per frame' row")
    a = ap.parse_args()
    rows: list[tuple[str, str, str, str]] = []

    for name in ("crowd.json", "lecture.toml"):
        path = scene_path(name)
        t_load = best(lambda path=path: load_scene(path), max(1, a.repeat // 3))
        sc = load_scene(path)
        t_build = best(lambda path=path: load_scene(path).evaluate(0.0), 1) - t_load
        n = len(sc.objects)
        times = np.linspace(0.0, sc.duration, a.frames)
        batched = per_frame(sc.evaluate, times, a.repeat)
        naive = per_frame(naive_loop(sc), times, a.repeat)
        direct = per_frame(direct_loop(sc), times[:: max(1, a.frames // 50)], a.repeat)
        all_t = sc.frame_times()
        many = best(lambda sc=sc, all_t=all_t: sc.evaluate_many(all_t), a.repeat) / len(all_t)
        goal = "<= 1 ms" if n >= 100 else ""
        ok = ("✓" if batched <= 1e-3 else "✗") if goal else ""
        rows += [
            (f"{name} ({n} obj): load_scene", fmt_time(t_load), "", ""),
            (f"{name}: first evaluate (builds batched tables)", fmt_time(max(t_build, 0.0)),
             "", ""),
            (f"{name}: Scene.evaluate(t), per frame", fmt_time(batched), goal, ok),
            (f"{name}: naive loop of ObjectTrack.evaluate, per frame", fmt_time(naive),
             f"{naive / batched:5.1f}x slower", ""),
            (f"{name}: per-object Curve+ArcLength reference, per frame", fmt_time(direct),
             f"{direct / batched:5.1f}x slower", ""),
            (f"{name}: evaluate_many(all {len(all_t)} frames), per frame", fmt_time(many), "", ""),
        ]

    w0 = max(len(r[0]) for r in rows)
    head = f"{'case':<{w0}}  {'time':>11}  {'vs batched / goal':<18} "
    print(f"inbetween bench_scene — {platform.python_implementation()} "
          f"{platform.python_version()}, numpy {np.__version__}, {platform.machine()}")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r[0]:<{w0}}  {r[1]:>11}  {r[2]:<18} {r[3]}")


if __name__ == "__main__":
    main()
