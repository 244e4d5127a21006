"""Core benchmarks: anim.curves (and arc length) against their peers, measured in the same run.

    python benchmarks/bench_core.py [--keys 64] [--repeat 7]

Prints one table: best-of-`repeat` wall time of ours and of the peer, the speed-up
(peer / ours) and the goal from issue 2. Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import platform
from functools import partial
from typing import Any

import numpy as np
from benchtools import best, fmt_time
from numpy.typing import NDArray
from scipy.interpolate import BSpline

from anim.arclength import ArcLength
from anim.curves import FAMILIES, make_curve

F64 = NDArray[np.float64]

# A small 3-D path for the arc-length and single-u latency cases.
_PATH_KEYS = np.array(
    [[0, 0, 0], [2, 1, 0.5], [4, 3, -0.5], [7, 2, 0], [8, -1, 1], [10, 0, 0]], dtype=float
)


class Table:
    """Rows of (case, ours, peer, goal); prints aligned with speed-up and a ✓/✗ per goal."""

    def __init__(self) -> None:
        self.rows: list[tuple[str, str, str, str, str, str]] = []

    def add(
        self, case: str, ours: float, peer: float | None, peer_name: str, goal: float | None
    ) -> None:
        ratio = "" if peer is None else f"{peer / ours:7.2f}×"
        verdict = ""
        if goal is not None and peer is not None:
            verdict = ("ok " if peer / ours >= goal else "MISS") + f" (≥{goal:g}×)"
        self.rows.append(
            (
                case,
                fmt_time(ours),
                "" if peer is None else fmt_time(peer),
                peer_name,
                ratio,
                verdict,
            )
        )

    def note(self, case: str, text: str) -> None:
        self.rows.append((case, text, "", "", "", ""))

    def print(self) -> None:
        head = ("case", "ours", "peer", "peer is", "speed-up", "goal")
        widths = [max(len(r[i]) for r in [head, *self.rows]) for i in range(6)]
        line = "  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))
        print(line)
        print("-" * len(line))
        for r in self.rows:
            print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))


def bench_bspline(table: Table, n: int, m: int, repeat: int, rng: np.random.Generator) -> None:
    keys = rng.normal(size=(n, 3))
    ours = make_curve("bspline", keys)
    peer = BSpline(np.arange(-3.0, n + 1.0), keys, 3)
    u = np.linspace(0.0, n - 3.0, m)
    us = rng.permutation(u)
    assert np.allclose(ours.evaluate(us[:1000]), peer(us[:1000]), atol=1e-12)
    for name, x, goal in (("sorted", u, 1.5), ("shuffled", us, 1.0)):
        t_ours = best(partial(ours.evaluate, x), repeat)
        t_peer = best(partial(peer, x), repeat)
        table.add(
            f"uniform cubic B-spline, {m:.0e} 3-D u, {name}", t_ours, t_peer, "scipy BSpline", goal
        )


def _nurbs_setup(n: int, rng: np.random.Generator) -> tuple[F64, F64, F64]:
    keys = rng.normal(size=(n, 3))
    w = rng.uniform(0.3, 3.0, n)
    inner = np.sort(rng.uniform(0.0, n - 3.0, n - 4))
    t = np.concatenate([[0.0] * 4, inner, [n - 3.0] * 4])
    return keys, w, t


def bench_nurbs(table: Table, n: int, m: int, repeat: int, rng: np.random.Generator) -> None:
    keys, w, t = _nurbs_setup(n, rng)
    ours = make_curve("nurbs", keys, weights=w, knots=t)
    hom = BSpline(t, np.hstack([keys * w[:, None], w[:, None]]), 3)

    def peer(x: F64) -> F64:
        a = hom(x)
        return a[:, :3] / a[:, 3:]

    u = np.linspace(0.0, n - 3.0, m)
    us = rng.permutation(u)
    assert np.allclose(ours.evaluate(us[:1000]), peer(us[:1000]), atol=1e-12)
    for name, x in (("sorted", u), ("shuffled", us)):
        t_ours = best(partial(ours.evaluate, x), repeat)
        t_peer = best(partial(peer, x), repeat)
        table.add(
            f"NURBS p=3 non-uniform, {m:.0e} u, {name}", t_ours, t_peer, "scipy homogeneous", 1.0
        )


def bench_geomdl(table: Table, n: int, m: int, rng: np.random.Generator) -> None:
    try:
        from geomdl import NURBS
    except ImportError:  # pragma: no cover - test extra not installed
        table.note(f"NURBS {m:.0e} u vs geomdl", "skipped: geomdl not installed")
        return
    keys, w, t = _nurbs_setup(n, rng)
    ours = make_curve("nurbs", keys, weights=w, knots=t)
    ref = NURBS.Curve()
    ref.degree = 3
    ref.ctrlpts = keys.tolist()
    ref.weights = w.tolist()
    ref.knotvector = t.tolist()
    u = rng.permutation(np.linspace(0.0, n - 3.0, m))
    un = (u / (n - 3.0)).tolist()
    t_peer = best(lambda: ref.evaluate_list(un), 1)
    t_ours = best(lambda: ours.evaluate(u), 7)
    got = np.array(ref.evaluate_list(un[:200]))
    assert np.allclose(ours.evaluate(u[:200]), got, atol=1e-9)
    table.add(f"NURBS p=3 non-uniform, {m:.0e} u", t_ours, t_peer, "geomdl", 100.0)


def bench_arclength(table: Table, m: int, repeat: int, rng: np.random.Generator) -> None:
    curve = make_curve("catmull-rom", _PATH_KEYS)
    gauss = ArcLength(curve)
    forward = ArcLength(curve, method="forward")
    s = rng.uniform(0.0, gauss.length, m)
    t_gauss = best(lambda: gauss.u(s), repeat)
    t_fwd = best(lambda: forward.u(s), repeat)
    case = f"ArcLength.u on {m:.0e} values, gauss default vs forward table"
    # Issue 2: the accurate default may cost at most about twice the plain table lookup.
    table.add(case, t_gauss, t_fwd, "forward table", 0.5)


def bench_scalar(table: Table, repeat: int) -> None:
    calls = 20_000
    for fam in FAMILIES:
        opts: dict[str, Any] = {"weights": [1, 2, 1, 0.5, 1, 1]} if fam == "nurbs" else {}
        c = make_curve(fam, _PATH_KEYS, **opts)
        mid = 0.37 * (c.domain[0] + c.domain[1])

        def loop(c: Any = c, mid: float = mid) -> None:
            for _ in range(calls):
                c.evaluate(mid)

        t = best(loop, max(2, repeat // 2)) / calls
        table.add(f"single-u evaluate latency, {fam}", t, None, "", None)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keys", type=int, default=64, help="control points for the big-M cases")
    ap.add_argument("--repeat", type=int, default=7, help="best of this many runs")
    ap.add_argument("--samples", type=int, default=1_000_000)
    args = ap.parse_args()
    rng = np.random.default_rng(2026)
    print(
        f"inbetween core benchmarks — numpy {np.__version__}, Python {platform.python_version()},"
        f" {args.keys} control points, best of {args.repeat}\n"
    )
    table = Table()
    bench_bspline(table, args.keys, args.samples, args.repeat, rng)
    bench_nurbs(table, args.keys, args.samples, args.repeat, rng)
    bench_geomdl(table, args.keys, 10_000, rng)
    bench_arclength(table, args.samples, args.repeat, rng)
    bench_scalar(table, args.repeat)
    table.print()


if __name__ == "__main__":
    main()
