"""Scaling benchmark: build (load + first frame), per-frame cost and peak memory vs key count
and object count, today's code against the code before the one-engine rework (commit 394dea4)
in the same run, plus three.js AnimationMixer as the peer a user would pick instead.

    python benchmarks/bench_scale.py [--quick] [--old 394dea4] [--no-old] [--no-three]

Every measurement runs in a fresh worker process (`--worker`), so peak memory is that of the
case alone (ru_maxrss, interpreter included). The old code is exported from git into a
temporary folder and imported there (PYTHONPATH); cases it cannot finish within the time
limit print "—". The three.js peer runs when `node` and an `npm install three` (into a
temporary folder) work, and is skipped otherwise. Prints one table; the slope column is the
log-log slope of the cost against the key or object count (1 = linear). Under it, numpy's
cost of one call on small arrays in the same run, and the shipped scenes' frames counted in
such calls: the floor a frame made of numpy calls cannot go below.

Each cost is a best of repeats (FRAME_REPEAT, BUILD_REPEAT below), for every column: on a
shared machine other processes only add time, so the best is the estimate of the code's own
cost that varies least from run to run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
import timeit
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from benchtools import best

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
LIMIT_S = 120.0  # per worker
# Neighbours on a shared machine only ever add time, so each cost is the best of repeats
# (as timeit advises), for today's code and the old code alike: a frame is the best of
# FRAME_REPEAT calls per time (median over the times), a build or command the best of
# BUILD_REPEAT fresh processes where one takes under REPEAT_BELOW_S.
FRAME_REPEAT = 5
BUILD_REPEAT = 3
REPEAT_BELOW_S = 2.0
LIMIT_BYTES = 8 << 30  # address space per worker: the old code needs GBs at 20k keys


# ----------------------------------------------------------------------------- scenes


def write_scene(path: Path, keys: int, objects: int, spline: str, orientation: str,
                seed: int = 0) -> Path:
    """A JSON scene: `objects` random walks of `keys` keys (rotation keys for orientation
    'keys'), looping, 30 fps."""
    rng = np.random.default_rng(seed)
    objs = []
    for o in range(objects):
        t = np.cumsum(rng.uniform(0.5, 1.5, keys))
        p = np.cumsum(rng.normal(size=(keys, 3)), axis=0)
        q = rng.normal(size=(keys, 4))
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        ks = []
        for i in range(keys):
            k: dict[str, Any] = {"t": round(float(t[i]), 6), "p": [round(float(x), 6)
                                                                   for x in p[i]]}
            if orientation == "keys":
                k["q"] = [float(x) for x in q[i]]
            ks.append(k)
        objs.append({"name": f"o{o}", "spline": spline, "orientation": orientation,
                     "loop": "loop", "keys": ks})
    path.write_text(json.dumps({"fps": 30, "objects": objs}))
    return path


# ----------------------------------------------------------------------------- workers


def worker(case: dict[str, Any]) -> dict[str, Any]:
    """Run one case in this process; report seconds and peak memory (MB)."""
    from anim.scene import load_scene

    kind = case["kind"]
    out: dict[str, Any] = {}
    if kind == "build":
        a = time.perf_counter()
        sc = load_scene(case["file"])
        sc.evaluate(0.5)
        out["seconds"] = time.perf_counter() - a
    elif kind == "frame":
        sc = load_scene(case["file"])
        times = np.linspace(0.0, sc.duration, 97)
        sc.evaluate(float(times[1]))
        def at(t: float) -> Callable[[], object]:
            return lambda: sc.evaluate(t)

        out["seconds"] = float(np.median([best(at(float(t)), FRAME_REPEAT) for t in times]))
    elif kind == "floor":
        out.update(numpy_floor())
    elif kind == "cli":
        try:  # the old code kept the console script in anim (and the new `inbetween`
            # package, installed editable, would import the new code's names from it)
            from anim import cli  # type: ignore[attr-defined]
        except ImportError:
            from inbetween import cli  # type: ignore[no-redef]

        argv = [case["command"], case["file"], *case.get("args", [])]
        devnull = open(os.devnull, "w")
        saved = sys.stdout
        a = time.perf_counter()
        try:
            sys.stdout = devnull
            rc = cli.main(argv)
        finally:
            sys.stdout = saved
        out["seconds"] = time.perf_counter() - a
        out["rc"] = rc
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return out


def numpy_floor() -> dict[str, float]:
    """Seconds of one numpy multiply on small arrays, the unit a frame's cost is made of:
    same shape (1,), a column view of (100, 3), and (100, 1) broadcast against (100, 3)."""
    one = np.ones(1)
    rows = np.ones((100, 3))
    col = rows[:, 0]
    wide = np.ones((100, 1))
    cases = {"same": lambda: one * one, "column": lambda: col * col,
             "broadcast": lambda: wide * rows}
    return {k: min(timeit.repeat(f, number=10_000, repeat=5)) / 10_000
            for k, f in cases.items()}


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_BYTES, LIMIT_BYTES))


def run_worker(case: dict[str, Any], pythonpath: str) -> dict[str, Any] | None:
    """The case's best time over fresh processes (one if it is slow; see BUILD_REPEAT) and
    the largest peak memory of them; None if a process failed or timed out. A frame or the
    numpy floor repeats inside its one process."""
    first = _run_once(case, pythonpath)
    if first is None or case["kind"] in ("frame", "floor") or first["seconds"] >= REPEAT_BELOW_S:
        return first
    runs = [first]
    for _ in range(BUILD_REPEAT - 1):
        r = _run_once(case, pythonpath)
        if r is None:
            return None
        runs.append(r)
    return {"seconds": min(r["seconds"] for r in runs),
            "peak_mb": max(r["peak_mb"] for r in runs)}


def _run_once(case: dict[str, Any], pythonpath: str) -> dict[str, Any] | None:
    env = dict(os.environ, PYTHONPATH=pythonpath)
    try:
        r = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker",
                            json.dumps(case)], capture_output=True, text=True, env=env,
                           timeout=LIMIT_S, check=False, preexec_fn=_limit_memory)
    except subprocess.TimeoutExpired:
        return None
    if r.returncode != 0:
        return None
    out: dict[str, Any] = json.loads(r.stdout.strip().splitlines()[-1])
    return None if out.get("rc", 0) != 0 else out  # a refused command has no time to report


def old_tree(commit: str, where: Path) -> Path | None:
    """The old code exported from git into `where` (None if git cannot)."""
    try:
        data = subprocess.run(["git", "-C", str(ROOT), "archive", commit], capture_output=True,
                              check=True, timeout=60).stdout
        subprocess.run(["tar", "-x", "-C", str(where)], input=data, check=True, timeout=60)
    except (subprocess.SubprocessError, OSError):
        return None
    # the old tree's anim.scenes maps to its scenes/ folder only when installed: link it
    (where / "anim" / "scenes").symlink_to(where / "scenes")
    return where


# ----------------------------------------------------------------------------- three.js

THREE_JS = r"""
const THREE = require('three');
const n = parseInt(process.argv[2]);
const root = new THREE.Object3D();
const clips = [];
for (let o = 0; o < n; o++) {
  const obj = new THREE.Object3D(); obj.name = 'o' + o; root.add(obj);
  const times = [], pos = [], quat = [];
  for (let k = 0; k < 8; k++) {
    times.push(k); pos.push(Math.random(), Math.random(), Math.random());
    const q = new THREE.Quaternion(Math.random(), Math.random(), Math.random(), 1).normalize();
    quat.push(q.x, q.y, q.z, q.w);
  }
  clips.push(new THREE.VectorKeyframeTrack('o' + o + '.position', times, pos,
                                           THREE.InterpolateSmooth));
  clips.push(new THREE.QuaternionKeyframeTrack('o' + o + '.quaternion', times, quat));
}
const mixer = new THREE.AnimationMixer(root);
mixer.clipAction(new THREE.AnimationClip('all', 7, clips)).play();
for (let i = 0; i < 2000; i++) mixer.update(1 / 60);
const runs = [];
for (let r = 0; r < 5; r++) {
  const m = 2000, a = process.hrtime.bigint();
  for (let i = 0; i < m; i++) mixer.update(1 / 61);
  runs.push(Number(process.hrtime.bigint() - a) / 1e9 / m);
}
console.log(Math.min(...runs));  // best, as for ours
"""


def three_peer(counts: list[int], where: Path) -> dict[int, float] | None:
    node = shutil.which("node")
    npm = shutil.which("npm")
    if node is None or npm is None:
        return None
    try:
        subprocess.run([npm, "install", "--no-audit", "--no-fund", "--silent", "three"],
                       cwd=where, capture_output=True, check=True, timeout=180)
    except (subprocess.SubprocessError, OSError):
        return None
    script = where / "mixer.js"
    script.write_text(THREE_JS)
    out = {}
    for n in counts:
        r = subprocess.run([node, str(script), str(n)], cwd=where, capture_output=True,
                           text=True, timeout=LIMIT_S, check=False)
        if r.returncode == 0:
            out[n] = float(r.stdout.strip())
    return out


# ----------------------------------------------------------------------------- table


def fmt(sec: float | None) -> str:
    if sec is None:
        return "—"
    if sec < 1e-3:
        return f"{sec * 1e6:.1f} µs"
    if sec < 1.0:
        return f"{sec * 1e3:.1f} ms"
    return f"{sec:.2f} s"


def slope(xs: list[float], ys: list[float | None]) -> str:
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys, strict=True) if y]
    if len(pts) < 2:
        return ""
    (x0, y0), (x1, y1) = pts[-2], pts[-1]
    return f"{(y1 - y0) / (x1 - x0):.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="fewer, smaller cases")
    ap.add_argument("--old", default="394dea4", help="commit of the code to compare against")
    ap.add_argument("--no-old", action="store_true")
    ap.add_argument("--no-three", action="store_true")
    a = ap.parse_args()
    if a.worker:
        print(json.dumps(worker(json.loads(a.worker))))
        return
    tmp = Path(tempfile.mkdtemp(prefix="bench_scale_"))
    try:
        run(a, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run(a: argparse.Namespace, tmp: Path) -> None:
    new_path = str(ROOT)
    old = None if a.no_old else old_tree(a.old, Path(tempfile.mkdtemp(dir=tmp)))
    old_path = None if old is None else str(old)
    keys = [10, 100, 1000, 10_000] if a.quick else [10, 100, 200, 1000, 2000, 10_000, 100_000]
    objs = [1, 10, 100] if a.quick else [1, 10, 100, 1000]
    rows: list[list[str]] = []

    def both(case: dict[str, Any], old_ok: bool = True) -> tuple[dict | None, dict | None]:
        n = run_worker(case, new_path)
        o = run_worker(case, old_path) if old_path and old_ok else None
        return n, o

    def add(label: str, n: dict | None, o: dict | None, slope_new: str = "") -> None:
        ns = None if n is None else n["seconds"]
        os_ = None if o is None else o["seconds"]
        ratio = f"{os_ / ns:.1f}×" if ns and os_ else ""
        rows.append([label, fmt(ns), fmt(os_), ratio, slope_new,
                     "" if n is None else f"{n['peak_mb']:.0f}",
                     "" if o is None else f"{o['peak_mb']:.0f}"])

    for orientation in ("path", "keys"):
        built: list[float | None] = []
        for k in keys:
            f = write_scene(tmp / f"k{k}_{orientation}.json", k, 1, "catmull-rom", orientation)
            n, o = both({"kind": "build", "file": str(f)}, old_ok=k <= 10_000)
            built.append(None if n is None else n["seconds"])
            add(f"build, 1 object, {k} keys, orientation {orientation}", n, o,
                slope([float(x) for x in keys[: len(built)]], built))
    for fam in ("linear", "hermite", "bezier", "bspline", "nurbs"):
        f = write_scene(tmp / f"fam_{fam}.json", 200, 1, fam, "path")
        add(f"build, 1 object, 200 keys, {fam}, orientation path",
            *both({"kind": "build", "file": str(f)}))
    per: list[float | None] = []
    for k in keys:
        f = write_scene(tmp / f"k{k}_keys.json", k, 1, "catmull-rom", "keys")
        n, o = both({"kind": "frame", "file": str(f)}, old_ok=k <= 10_000)
        per.append(None if n is None else n["seconds"])
        add(f"Scene.evaluate(t), 1 object, {k} keys", n, o,
            slope([float(x) for x in keys[: len(per)]], per))
    per_o: list[float | None] = []
    built_o: list[float | None] = []
    for m in objs:
        f = write_scene(tmp / f"o{m}.json", 8, m, "catmull-rom", "keys")
        n, o = both({"kind": "build", "file": str(f)})
        built_o.append(None if n is None else n["seconds"])
        what = f"{m} object{'s' * (m != 1)} of 8 keys"
        add(f"build, {what}", n, o,
            slope([float(x) for x in objs[: len(built_o)]], built_o))
        n, o = both({"kind": "frame", "file": str(f)})
        per_o.append(None if n is None else n["seconds"])
        add(f"Scene.evaluate(t), {what}", n, o,
            slope([float(x) for x in objs[: len(per_o)]], per_o))
    shipped: dict[str, float] = {}  # the shipped scenes' frame times, for the floor's count
    for name in ("lecture.toml", "crowd.json"):
        f = ROOT / "scenes" / name
        n, o = both({"kind": "frame", "file": str(f)})
        add(f"Scene.evaluate(t), {name}", n, o)
        if n is not None:
            shipped[name] = n["seconds"]
    big = write_scene(tmp / "big.json", 2000 if a.quick else 20_000, 1, "catmull-rom", "path")
    for cmd, args in (("check", []), ("info", []), ("sample", ["--frames", "0:300"])):
        add(f"inbetween {cmd} {' '.join(args)} ({'2k' if a.quick else '20k'} keys)".replace(
            "  ", " "), *both({"kind": "cli", "command": cmd, "file": str(big), "args": args}))
    floor = run_worker({"kind": "floor"}, new_path)
    three = None if a.no_three else three_peer(objs, tmp)
    header = ["case", "now", f"before ({a.old})", "speed-up", "slope", "MB now", "MB before"]
    print_table(header, rows)
    if three:
        print("\nthree.js AnimationMixer.update (8-key smooth position + slerp rotation per "
              "object, node):")
        for m, sec in three.items():
            print(f"  {m:5d} objects: {fmt(sec)}")
    else:
        print("\nthree.js peer skipped (no node, or `npm install three` failed)")
    if floor:
        print_floor(floor, shipped)
    print(f"load average: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} "
          f"{os.getloadavg()[2]:.2f}")


def print_floor(floor: dict[str, float], frames: dict[str, float]) -> None:
    """numpy's cost per call in this run, and the shipped scenes' frames counted in such calls."""
    us = {k: f"{floor[k] * 1e6:.2f} µs" for k in ("same", "column", "broadcast")}
    print(f"\nnumpy, one multiply (the unit a frame is made of): {us['same']} on (1,) arrays, "
          f"{us['column']} on a column view, {us['broadcast']} broadcast")
    for name, sec in frames.items():
        print(f"  Scene.evaluate(t), {name}: {sec / floor['same']:.0f} calls on (1,) arrays")


def print_table(header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    line = " | ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))
    print(line)
    print("-" * len(line))
    for r in rows:
        print(" | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))


if __name__ == "__main__":
    main()
