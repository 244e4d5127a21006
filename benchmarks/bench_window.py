"""Window benchmark: fps, frame times and start-up of `inbetween view` under Xvfb (llvmpipe).

Runs the real viewer (python -m viewer.view_cli) in subprocesses on a private Xvfb (or
the DISPLAY already set) and prints a table:
  fps / mean / p50 / p99 frame time over a timed run of the default scene at 1280×720,
  time from process start to the first frame on screen — measured from outside (Popen
  until the viewer prints "first frame") and inside (/proc start time, as the viewer
  reports it).
Goals (issue 5): fps ≥ 60, start-up ≤ 1.5 s.

    python benchmarks/bench_window.py [--seconds 5] [--runs 3] [--size 1280x720]
"""

from __future__ import annotations

import argparse
import math
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from xvfb import Xvfb  # noqa: E402  (the test helper, found next to the tests)

STATS = re.compile(r"stats: frames=(\d+) fps=([\d.na]+) mean_ms=([\d.na]+) p50_ms=([\d.na]+) "
                   r"p99_ms=([\d.na]+) max_ms=([\d.na]+) first_frame_s=([\d.na]+)")  # fmt: skip


def one_run(display: str, size: str, seconds: float, samples: int, vsync: bool) -> dict[str, float]:
    """Start the viewer, time its first frame from outside, parse its own stats line."""
    env = {**os.environ, "DISPLAY": display}
    env.pop("WAYLAND_DISPLAY", None)
    cmd = [sys.executable, "-m", "viewer.view_cli", "--size", size, "--samples", str(samples),
           "--quit-after", str(seconds), "--stats", "--no-watch"]  # fmt: skip
    if not vsync:
        cmd.append("--no-vsync")
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True, cwd=ROOT)
    assert proc.stdout is not None
    outside = float("nan")
    stats: re.Match[str] | None = None
    for line in proc.stdout:
        if line.startswith("first frame") and math.isnan(outside):
            outside = time.perf_counter() - start
        stats = STATS.search(line) or stats
    proc.wait(timeout=seconds + 60)
    if proc.returncode != 0 or stats is None:
        raise SystemExit(f"viewer run failed (exit {proc.returncode}): {' '.join(cmd)}")
    names = ("frames", "fps", "mean_ms", "p50_ms", "p99_ms", "max_ms", "first_frame_s")
    out = {n: float(v) for n, v in zip(names, stats.groups(), strict=True)}
    out["outside_s"] = outside
    return out


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--seconds", type=float, default=5.0, help="wall seconds per run")
    parser.add_argument("--runs", type=int, default=3, help="runs per configuration")
    parser.add_argument("--size", default="1280x720")
    args = parser.parse_args()

    xvfb = None
    display = os.environ.get("DISPLAY")
    if not display:
        xvfb = Xvfb(screen="1920x1080x24")
        display = xvfb.start()
    try:
        configs = [("swap interval 1, 4x MSAA", 4, True), ("swap interval 0, 4x MSAA", 4, False),
                   ("swap interval 1, no MSAA", 0, True)]  # fmt: skip
        print(f"inbetween view, default scene, {args.size}, {args.seconds:g} s per run, "
              f"{args.runs} runs each, DISPLAY={display}, {os.cpu_count()} CPUs")  # fmt: skip
        header = (f"{'configuration':<26} {'fps':>7} {'mean ms':>8} {'p50 ms':>7} {'p99 ms':>7} "
                  f"{'max ms':>7} {'1st frame (in)':>15} {'1st frame (out)':>16}")  # fmt: skip
        print(header)
        print("-" * len(header))
        for name, samples, vsync in configs:
            runs = [one_run(display, args.size, args.seconds, samples, vsync)
                    for _ in range(args.runs)]  # fmt: skip

            def med(key: str, rs: list[dict[str, float]] = runs) -> float:
                return statistics.median(r[key] for r in rs)

            print(f"{name:<26} {med('fps'):7.1f} {med('mean_ms'):8.2f} {med('p50_ms'):7.2f} "
                  f"{med('p99_ms'):7.2f} {med('max_ms'):7.2f} {med('first_frame_s'):13.3f} s "
                  f"{med('outside_s'):14.3f} s")  # fmt: skip
        print("medians over runs; goals: fps >= 60, first frame <= 1.5 s")
    finally:
        if xvfb is not None:
            xvfb.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
