"""Window benchmark: fps, frame times and start-up of `inbetween view` under Xvfb (llvmpipe).

Runs the real viewer (python -m viewer.view_cli) in subprocesses on a private Xvfb (or
the DISPLAY already set) and prints a table:
  fps / mean / p50 / p99 frame time over a timed run of the default scene (the lecture)
  and of the 100-object crowd (scenes/crowd.json) at 1280×720, time from process start
  to the first frame on screen — measured from outside (Popen until the viewer prints
  "first frame") and inside (/proc start time, as the viewer reports it).
Goals (issue 10): lecture ≥ 120 fps, crowd ≥ 60 fps; start-up ≤ 1.5 s (issue 5).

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

STATS_FIELDS = ("frames", "fps", "mean_ms", "p50_ms", "p99_ms", "max_ms", "first_frame_s",
                "cpu_ms")  # fmt: skip
"""The fields of the viewer's --stats line (viewer.window.FrameStats.summary), in order."""
STATS = re.compile("stats: " + " ".join(rf"{name}=([\d.na]+)" for name in STATS_FIELDS))


CROWD = str(ROOT / "scenes" / "crowd.json")


def one_run(
    display: str, size: str, seconds: float, samples: int | None, vsync: bool,
    scene: str | None = None,
) -> dict[str, float]:
    """Start the viewer, time its first frame from outside, parse its own stats line."""
    env = {**os.environ, "DISPLAY": display}
    env.pop("WAYLAND_DISPLAY", None)
    cmd = [sys.executable, "-m", "viewer.view_cli", *([scene] if scene else []), "--size", size,
           "--quit-after", str(seconds), "--stats", "--no-watch"]  # fmt: skip
    if samples is not None:
        cmd += ["--samples", str(samples)]
    if not vsync:
        cmd.append("--no-vsync")
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True, cwd=ROOT)
    assert proc.stdout is not None
    outside = float("nan")
    stats: re.Match[str] | None = None
    samples_used = float("nan")
    for line in proc.stdout:
        if line.startswith("first frame") and math.isnan(outside):
            outside = time.perf_counter() - start
            found = re.search(r"samples (\d+)", line)
            samples_used = float(found.group(1)) if found else samples_used
        stats = STATS.search(line) or stats
    proc.wait(timeout=seconds + 60)
    if proc.returncode != 0 or stats is None:
        raise SystemExit(f"viewer run failed (exit {proc.returncode}): {' '.join(cmd)}")
    out = {n: float(v) for n, v in zip(STATS_FIELDS, stats.groups(), strict=True)}
    out["outside_s"] = outside
    out["samples"] = samples_used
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
        configs: list[tuple[str, int | None, bool, str | None]] = [
            ("lecture (4x MSAA objects)", None, True, None),
            ("lecture, no MSAA", 0, True, None),
            ("lecture, no MSAA, swap 0", 0, False, None),
            ("crowd (4x MSAA objects)", None, True, CROWD),
        ]
        print(f"inbetween view, lecture and crowd, {args.size}, {args.seconds:g} s per run, "
              f"{args.runs} runs each, DISPLAY={display}, {os.cpu_count()} CPUs")  # fmt: skip
        cols = ("configuration", "MSAA", "fps", "mean ms", "p50 ms", "p99 ms", "max ms",
                "CPU ms/frame", "1st frame (in)", "1st frame (out)")  # fmt: skip
        widths = (26, 4, 7, 8, 7, 7, 7, 12, 15, 16)
        header = " ".join(c.rjust(w) if i else c.ljust(w)
                          for i, (c, w) in enumerate(zip(cols, widths, strict=True)))  # fmt: skip
        print(header)
        print("-" * len(header))
        for name, samples, vsync, scene in configs:
            runs = [one_run(display, args.size, args.seconds, samples, vsync, scene)
                    for _ in range(args.runs)]  # fmt: skip

            def med(key: str, rs: list[dict[str, float]] = runs) -> float:
                return statistics.median(r[key] for r in rs)

            cells = [f"{med('samples'):.0f}", f"{med('fps'):.1f}", f"{med('mean_ms'):.2f}",
                     f"{med('p50_ms'):.2f}", f"{med('p99_ms'):.2f}", f"{med('max_ms'):.2f}",
                     f"{med('cpu_ms'):.2f}",
                     f"{med('first_frame_s'):.3f} s", f"{med('outside_s'):.3f} s"]  # fmt: skip
            row = [c.rjust(w) for c, w in zip(cells, widths[1:], strict=True)]
            print(" ".join([name.ljust(widths[0]), *row]))
        print("medians over runs; goals: lecture >= 120 fps, crowd >= 60 fps, "
              "first frame <= 1.5 s; "
              f"load average now {os.getloadavg()[0]:.2f} (others' work slows these runs)")
    finally:
        if xvfb is not None:
            xvfb.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
