"""The batched evaluator behind ObjectTrack and Scene: many objects × many times at once.

`Engine(tracks)` stacks the library's own built pieces of every track — the curve's
`Piecewise` coefficient table (anim.curves), its `ArcLength` panels (anim.arclength), key
times, key parameters, rotation keys and path-frame tables — into flat ragged arrays
(memory O(total keys)), then evaluates clock times (T,) for all objects together:
per sample a few binary searches (O(log keys)), one Horner pass, and the arc-length
kernels, with a fixed number of numpy calls per scene (not per object).

The engine needs only what `EngineTrack` lists, so it never imports anim.track.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from anim import orientation as orient
from anim.arc_tables import PanelCurves
from anim.arclength import ArcLength, ArcLengthStack
from anim.curves import Curve
from anim.curves.piecewise import Piecewise
from anim.ragged import RaggedTable
from anim.scene_schema import ORIENTATIONS
from anim.timing import (
    INTERVAL_TIMINGS,
    TIMING_MODES,
    EaseTable,
    LoopTable,
    clip,
    hermite_interval,
    key_interval,
    loop_code,
)

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]
EaseFns = tuple[object, Callable[[F64], Any], Callable[[F64], Any]]

__all__ = ["Engine", "EngineResult", "EngineTrack", "PathFrames"]

ORIENT_CODES = {mode: i for i, mode in enumerate(ORIENTATIONS)}
ARC_TIMINGS = ("arclength", "arclength-keys")


@dataclass(frozen=True)
class PathFrames:
    """A track's rotation-minimising frame table: segment i has counts[i] samples at equal
    steps of its local w, starting at row starts[i]; one last row is the curve's end.
    normals and unit tangents are (Σ counts + 1, 3)."""

    counts: I64
    starts: I64
    normals: F64
    tangents: F64


class EngineTrack(Protocol):
    """What the engine reads from a built track (anim.track.ObjectTrack provides it)."""

    name: str
    curve: Curve
    timing_times: F64
    key_u: F64
    key_slopes: F64
    rate: float
    loop: str
    timing: str
    orientation: str
    rotation: str
    up: tuple[float, float, float]
    look_at: tuple[float, float, float] | None
    rotation_times: F64
    rotation_curve: Curve | None
    rotation_step: bool
    rotation_eased: bool
    scale_times: F64 | None
    scale_curve: Curve | None
    scale_step: bool
    span: tuple[float, float]
    ease_funcs: EaseFns
    interval_ease_funcs: list[EaseFns]

    @property
    def rotation_controls(self) -> tuple[F64, F64] | None: ...
    @property
    def arclength(self) -> ArcLength: ...
    @property
    def path_frames(self) -> PathFrames: ...


@dataclass(frozen=True)
class EngineResult:
    """Raw (T, O, …) arrays; ObjectTrack and Scene wrap them in their own pose types."""

    position: F64  # (T, O, 3)
    quaternion: F64  # (T, O, 4)
    u: F64  # (T, O)
    s: F64
    speed: F64
    key_index: I64
    scale: F64  # (T, O, 3), 1 where an object has no scale channel


def _presence(mask: NDArray[np.bool_]) -> str:
    """'all', 'none' or 'some' of a per-object flag."""
    return "all" if mask.all() else ("none" if not mask.any() else "some")


def _same(a: NDArray[Any]) -> NDArray[Any]:
    """A per-object table at the samples of one time (they are the objects, in order)."""
    return a


class _CurveChannels:
    """Rotation or scale curves of the objects that have one, stacked (key k at u = k)."""

    def __init__(self, times: Sequence[F64 | None], curves: Sequence[Curve | None],
                 step: Sequence[bool]) -> None:
        have = [c is not None for c in curves]
        self.has = np.array(have, dtype=bool)
        self.any = bool(self.has.any())
        self.keys = RaggedTable([t if t is not None else [0.0, 1.0] for t in times])
        self.step = np.array(step, dtype=bool)
        pieces = [c.piecewise for c in curves if c is not None]
        self.pp = Piecewise.stack(pieces) if pieces else None
        counts = np.array([c.piecewise.segments if c is not None else 0 for c in curves])
        self.seg_off = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)

    def value(self, oi: I64, tw: F64) -> F64:
        """Values (M, D) of objects oi (all with a curve) at track times tw: the interval's
        Hermite/linear piece at its local time (0 or 1 for a hold)."""
        assert self.pp is not None
        k, f, _, _ = key_interval(self.keys, oi, tw)
        w = np.where(self.step[oi], np.floor(f), f)
        return self.pp.value_at(self.seg_off[oi] + k, w)


class Engine:
    """Static per-object tables (stacked once) + the vectorised evaluation of (T, O) samples."""

    def __init__(self, tracks: Sequence[EngineTrack]) -> None:
        if not tracks:
            raise ValueError("Engine needs at least one track")
        self.n = len(tracks)
        self.names = tuple(t.name for t in tracks)
        self._tracks = list(tracks)
        self._build_curves(tracks)
        self._build_timing(tracks)
        self._build_rotations(tracks)
        self.scales = _CurveChannels([t.scale_times for t in tracks],
                                     [t.scale_curve for t in tracks],
                                     [t.scale_step for t in tracks])
        self._frames: tuple[I64, I64, F64, F64] | None = None

    # ------------------------------------------------------------------ tables
    def _build_curves(self, tracks: Sequence[EngineTrack]) -> None:
        pieces = [t.curve.piecewise for t in tracks]
        self.pp = Piecewise.stack(pieces)
        self._speeds = PanelCurves.of_stack(self.pp, pieces)  # |P'| by global segment
        self.seg_n = np.array([p.segments for p in pieces], dtype=np.intp)
        self.seg_off = np.concatenate([[0], np.cumsum(self.seg_n)[:-1]]).astype(np.intp)
        self._seg_last = self.seg_n - 1
        self.breaks = RaggedTable([p.breaks for p in pieces])
        self.u0 = np.array([p.u0 for p in pieces])
        self.u1 = np.array([p.u1 for p in pieces])
        self.arc = ArcLengthStack([t.arclength for t in tracks], self._panel_speed)
        self._panel_seg = self.seg_off[self.arc.owner] + self.arc.panel_segment(self.breaks)
        self.length = self.arc.length
        # Each segment's own panels (the last one's end sentinel included): s(u) of a sample
        # whose segment is known searches only those (short rows: a padded binary search).
        # rows run object by object, segment by segment: _panel_seg is already sorted
        cut = np.searchsorted(self._panel_seg, np.arange(self.pp.segments + 1))
        self._seg_panel_row = cut[:-1].astype(np.intp)
        self._seg_panels = RaggedTable.from_flat(self.arc.starts, np.diff(cut))

    def _build_timing(self, tracks: Sequence[EngineTrack]) -> None:
        self.keys = RaggedTable([t.timing_times for t in tracks])
        owner = np.repeat(np.arange(self.n, dtype=np.intp), self.keys.n)
        self.key_u = np.concatenate([t.key_u for t in tracks])
        self.slopes = np.concatenate([t.key_slopes for t in tracks])
        ku = clip(self.key_u, self.u0[owner], self.u1[owner])
        self.key_s = self.arc.s(owner, ku)
        self.t0, self.t1 = self.keys.lo, self.keys.hi  # the path's keys (whole-track timings)
        self.span0 = np.array([t.span[0] for t in tracks])  # the object's period (loops)
        self.span1 = np.array([t.span[1] for t in tracks])
        self.rate = np.array([t.rate for t in tracks], dtype=np.float64)
        self.loop = np.array([loop_code(t.loop) for t in tracks], dtype=np.intp)
        self._loops = LoopTable(self.span0, self.span1, self.rate, self.loop)
        self._once = LoopTable(self.span0, self.span1, self.rate, np.zeros_like(self.loop))
        self.timing = np.array([TIMING_MODES.index(t.timing) for t in tracks], dtype=np.intp)
        self.interval_based = np.isin(self.timing, [TIMING_MODES.index(m)
                                                    for m in INTERVAL_TIMINGS])
        self.arc_based = np.isin(self.timing, [TIMING_MODES.index(m) for m in ARC_TIMINGS])
        self.cubic = self.timing == TIMING_MODES.index("keys-cubic")
        self.span = self.t1 - self.t0
        # Which kinds are present, known once: the frame path skips a select where every
        # object is of one kind (same values: np.where would pick the same ones).
        self._ib = _presence(self.interval_based)
        self._arc = _presence(self.arc_based)
        self._arc_objects = np.flatnonzero(self.arc_based)
        self._plain_objects = np.flatnonzero(~self.arc_based)
        self._any_cubic = bool(self.cubic.any())
        self._cubic_objects = np.flatnonzero(self.cubic)
        # keys-cubic's interval ends per flat key ki: u_k, u_k+1, slope_k, slope_k+1 (one take)
        nxt = np.append(np.arange(1, self.key_u.shape[0]), self.key_u.shape[0] - 1)
        self._cubic_ends = np.stack([self.key_u, self.key_u[nxt], self.slopes,
                                     self.slopes[nxt]], axis=1)
        self._objects = np.arange(self.n, dtype=np.intp)
        # Per-object tables of the quantity each timing mode interpolates (u or s).
        self.key_y = np.where(self.arc_based[owner], self.key_s, self.key_u)
        self.y0 = np.where(self.arc_based, 0.0, self.u0)
        self.y1 = np.where(self.arc_based, self.length, self.u1)
        # what a frame adds to ya: yb − ya of each key interval (flat key k → k + 1; the last
        # key of an object starts none) and of each whole track, subtracted once
        self._key_dy = np.append(self.key_y[1:], self.key_y[-1]) - self.key_y
        self._dy = self.y1 - self.y0
        self.eases = EaseTable()
        self.ease_glob = np.zeros(self.n, dtype=np.intp)
        ints = []
        for o, t in enumerate(tracks):
            gkey, gf, gd = t.ease_funcs
            self.ease_glob[o] = self.eases.add(gkey, gf, gd, gkey == ("linear", ()))
            ids = [self.eases.add(k, f, d, k == ("linear", ())) for k, f, d in
                   t.interval_ease_funcs]
            ints.append([*ids, ids[0]])  # one entry per key (the last is never an interval)
        self.ease_int = np.concatenate(ints).astype(np.intp)
        self._ease_groups = self._static_ease_groups(ints)

    def _static_ease_groups(self, ints: list[list[int]]) -> list[tuple[int, I64]] | None:
        """(easing id, objects) when every object eases all its samples one way (its
        whole-track easing, or the same easing on every interval): the groups are then
        fixed at build and a frame eases each group by index, not by a mask per easing."""
        one = []
        for o in range(self.n):
            ids = set(ints[o][:-1]) if self.interval_based[o] else {int(self.ease_glob[o])}
            if len(ids) != 1:
                return None
            one.append(ids.pop())
        per = np.array(one, dtype=np.intp)
        return [(e, np.flatnonzero(per == e)) for e in sorted(set(one))]

    def _build_rotations(self, tracks: Sequence[EngineTrack]) -> None:
        self.orient = np.array([ORIENT_CODES[t.orientation] for t in tracks], dtype=np.intp)
        up = np.array([t.up for t in tracks], dtype=np.float64)
        self.up = up / np.linalg.norm(up, axis=1, keepdims=True)
        self.look = np.array([t.look_at if t.look_at is not None else (0.0, 0.0, 0.0)
                              for t in tracks], dtype=np.float64)
        # keys-form rotations sit on the path's key times: their interval is the path's
        self.rot_shared = all(t.rotation_times is t.timing_times for t in tracks)
        self.rkeys = self.keys if self.rot_shared else RaggedTable([t.rotation_times
                                                                     for t in tracks])
        self.rot_eased = np.array([t.rotation_eased for t in tracks], dtype=bool)
        # keys-form rotations follow the eased fraction where the timing is interval-based
        self._rot_use_g = self.rot_eased & self.interval_based
        self._rot_g = _presence(self._rot_use_g)
        self.rot_curves = _CurveChannels([t.rotation_times for t in tracks],
                                         [t.rotation_curve for t in tracks],
                                         [t.rotation_step for t in tracks])
        rq, ra = [], []
        for t, n in zip(tracks, self.rkeys.n.tolist(), strict=True):
            if t.rotation_controls is None:
                ident = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
                rq.append(ident)
                ra.append(ident)
            else:
                q, a = t.rotation_controls
                rq.append(q)
                ra.append(a if t.rotation == "squad" else q)  # squad with a = q is slerp
        self.rq = np.concatenate(rq)
        self.ra = np.concatenate(ra)
        # squad's ends and arcs per flat key index ki (the interval ki → ki + 1), once, as
        # (2, K, …): a frame takes column ki of each (one call, contiguous result)
        nxt = np.roll(np.arange(self.rq.shape[0]), -1)
        self.squad_ends = orient.squad_ends(self.rq, self.rq[nxt], self.ra, self.ra[nxt])
        # slerp objects (and those without rotation keys) take only the outer slerp's ends
        self._slerp_ends = tuple(np.ascontiguousarray(a[0]) for a in self.squad_ends)
        self._is_slerp = np.array([t.rotation != "squad" for t in tracks], dtype=bool)
        self._slerp = _presence(self._is_slerp)
        self.modes = [m for m in ORIENT_CODES.values() if np.any(self.orient == m)]
        self._mode_objects = [(m, np.flatnonzero(self.orient == m)) for m in self.modes]

    def _path_tables(self) -> tuple[I64, I64, F64, F64]:
        """Stacked frame tables of path-following objects, per global segment: sample count,
        first row; normals, tangents (built on first use)."""
        if self._frames is None:
            # other objects' segments keep (1, 0): never read, as they do not follow the path
            count = np.ones(self.pp.segments, dtype=np.intp)
            start = np.zeros(self.pp.segments, dtype=np.intp)
            nrm, tan = [], []
            at = 0
            for o in np.flatnonzero(self.orient == ORIENT_CODES["path"]).tolist():
                pf = self._tracks[o].path_frames
                a, b = int(self.seg_off[o]), int(self.seg_off[o] + self.seg_n[o])
                count[a:b], start[a:b] = pf.counts, pf.starts + at
                nrm.append(pf.normals)
                tan.append(pf.tangents)
                at += pf.normals.shape[0]
            one = len(nrm) == 1  # one path object: its own table, not a copy
            self._frames = (count, start, nrm[0] if one else np.concatenate(nrm),
                            tan[0] if one else np.concatenate(tan))
        return self._frames

    # ------------------------------------------------------------------ curve kernels
    def _panel_speed(self, obj: I64, rows: I64, u: F64) -> F64:
        """|P'| at u (k, M) inside the stacked arc-length panels `rows` (M,)."""
        return self._speeds.speed(self._panel_seg[rows], u)

    def _s_in_segments(self, oi: I64, gseg: I64, u: F64) -> F64:
        """s at clamped u of objects oi whose global segments gseg are known (one object:
        its single table is one plain binary search, cheaper than any split)."""
        if self.n == 1:  # u is already clamped: the panel row is one search of the starts
            return self.arc.s_in_rows(self.arc.starts.searchsorted(u, "right") - 1, u)
        rows = self._seg_panel_row[gseg] + self._seg_panels.search(gseg, u, "right") - 1
        return self.arc.s_in_rows(rows, u)

    def _segments(self, oi: I64, at: Callable[[NDArray[Any]], NDArray[Any]], u: F64
                  ) -> tuple[I64, F64]:
        """Global segment and local w of clamped parameters u of objects oi (`at` gives the
        per-object tables at the samples)."""
        seg = clip(self.breaks.search(oi, u, "right") - 1, 0, at(self._seg_last))
        g = seg if self.n == 1 else at(self.seg_off) + seg  # one object: its offset is 0
        return g, (u - self.pp.breaks[g]) * self.pp.inv_h[g]

    def bounds(self, objects: I64 | None = None) -> tuple[F64, F64]:
        """Exact (min, max) of every curve (or of `objects`' curves): segment ends plus the
        roots of dP/dw per axis.

        Polynomial pieces up to cubic get their interior extrema from the quadratic formula;
        rational pieces (NURBS with weights) and higher orders fall back to 256 samples per
        segment.
        """
        pp = self.pp
        g = np.arange(pp.segments)
        if objects is not None:
            owner = np.repeat(np.arange(self.n), self.seg_n)
            g = g[np.isin(owner, objects)]
        nseg = g.shape[0]
        w = [np.zeros(nseg), np.ones(nseg)]
        if not pp.rational and pp.order <= 4:
            c = np.zeros((nseg, 4, 3))
            c[:, 4 - pp.order :] = pp.coef[g, :, :3]
            a, b, cc = 3 * c[:, 0], 2 * c[:, 1], c[:, 2]  # dP/dw = a w² + b w + cc
            disc = b * b - 4 * a * cc
            sq = np.sqrt(np.maximum(disc, 0.0))
            with np.errstate(divide="ignore", invalid="ignore"):
                r1 = np.where(np.abs(a) > 1e-300, (-b + sq) / (2 * a), -cc / b)
                r2 = np.where(np.abs(a) > 1e-300, (-b - sq) / (2 * a), -cc / b)
            for r in (r1, r2):
                for ax in range(3):
                    w.append(np.where((disc[:, ax] >= 0) & (r[:, ax] > 0) & (r[:, ax] < 1),
                                      r[:, ax], 0.0))
        else:
            w.extend(np.full(nseg, x) for x in np.linspace(0.0, 1.0, 257)[1:-1])
        ww = np.concatenate(w)
        p = pp.value_at(np.tile(g, len(w)), np.nan_to_num(ww))
        return p.min(axis=0), p.max(axis=0)

    # ------------------------------------------------------------------ evaluation
    def _samples(self, T: int) -> I64:
        """Object index of each of the T·O samples (time-major)."""
        return self._objects if T == 1 else np.tile(self._objects, T)

    def evaluate(self, times: F64, orientation: bool = True, wrap: bool = True) -> EngineResult:
        """Evaluate clock times (T,) for every object → (T, O, …) arrays.

        `orientation=False` skips the quaternions (identity) when only positions, u, s and
        speed are wanted (frame dots, distance graphs): no frame tables are built for that.
        `wrap=False` evaluates one pass as if every loop mode were `once`, so the end of the
        pass is the last key's pose, not the wrapped start of the next period.
        """
        t = np.asarray(times, dtype=np.float64)
        T, O = t.shape[0], self.n  # noqa: E741
        tw2, dtw2 = (self._loops if wrap else self._once).wrap(t)
        oi = self._samples(T)
        # per-object tables at each sample: at one time the samples are the objects, in order
        at: Callable[[NDArray[Any]], NDArray[Any]] = _same if T == 1 else lambda a: a[oi]
        tw, dtw = tw2.reshape(-1), dtw2.reshape(-1)
        k, f, dt, ki = key_interval(self.keys, oi, tw)
        ib = None if self._ib != "some" else at(self.interval_based)
        x, ya, dy, H = self._timing_inputs(at, ib, tw, f, dt, ki)  # x in [0, 1]
        if self._ease_groups is not None:
            g2, dg2 = self.eases.apply_columns(self._ease_groups, x.reshape(T, O), clamped=True)
            g, dg = g2.reshape(-1), dg2.reshape(-1)
        else:
            ids = (self.ease_int[ki] if ib is None and self._ib == "all" else
                   at(self.ease_glob) if ib is None else
                   np.where(ib, self.ease_int[ki], at(self.ease_glob)))
            g, dg = self.eases.apply(ids, x, clamped=True)
        # One linear form for every mode: y = ya + (yb − ya)·g, dy/dt = (yb − ya)·g'/H·dtw,
        # with y = u (keys, keys-cubic, parametric) or s (arclength modes); interval modes
        # take ya, yb from the key tables, whole-track modes from (u0, u1) or (0, L).
        y = ya + dy * g
        dydt = dy * dg / H * dtw
        if self._any_cubic:  # keys-cubic: the monotone cubic through (t_k, u_k) at the eased time
            cc = self._cubic_objects if T == 1 else np.flatnonzero(self.cubic[oi])
            ends = self._cubic_ends.take(ki[cc], axis=0)
            val, der = hermite_interval(ends[:, 0], ends[:, 1], ends[:, 2], ends[:, 3],
                                        dt[cc], g[cc])
            y[cc] = val
            dydt[cc] = der * dg[cc] * dtw[cc]
        u, s, gseg, w = self._path_parameters(oi, at, y)
        p, d = self.pp.value_deriv_at(gseg, w)
        speed = np.abs(dydt)
        if self._arc != "all":
            along = np.sqrt(orient.dot3(d, d)) * speed
            speed = along if self._arc == "none" else np.where(at(self.arc_based), speed, along)
        if orientation:
            q = self._orientation(oi, tw, (g, f, ki), ib, gseg, w, p, d)
        else:
            q = np.zeros((T * O, 4))
            q[:, 3] = 1.0
        sc = np.empty((T * O, 3))
        sc.fill(1.0)
        if self.scales.any:
            c = np.flatnonzero(self.scales.has[oi])
            sc[c] = self.scales.value(oi[c], tw[c])
        return EngineResult(p.reshape(T, O, 3), q.reshape(T, O, 4), u.reshape(T, O),
                            s.reshape(T, O), speed.reshape(T, O), k.reshape(T, O),
                            sc.reshape(T, O, 3))

    def _timing_inputs(self, at: Callable[[NDArray[Any]], NDArray[Any]],
                       ib: NDArray[np.bool_] | None, tw: F64, f: F64, dt: F64, ki: I64
                       ) -> tuple[F64, F64, F64, F64]:
        """Per sample: the fraction x to ease, the start ya and change dy = yb − ya of the
        interpolated quantity and the time H they span: the key interval's (interval
        timings) or the whole track's.
        `ib` marks interval-timed samples when only some objects are (else None: the kind
        present everywhere was fixed at build)."""
        if self._ib == "all":
            return f, self.key_y[ki], self._key_dy[ki], dt
        span = at(self.span)
        whole = clip((tw - at(self.t0)) / span, 0.0, 1.0)
        if ib is None:
            return whole, at(self.y0), at(self._dy), span
        return (np.where(ib, f, whole), np.where(ib, self.key_y[ki], at(self.y0)),
                np.where(ib, self._key_dy[ki], at(self._dy)), np.where(ib, dt, span))

    def _path_parameters(self, oi: I64, at: Callable[[NDArray[Any]], NDArray[Any]], y: F64
                         ) -> tuple[F64, F64, I64, F64]:
        """u, s, global segment and local w of samples whose timing gave y (u or s)."""
        if self._arc == "all":
            u = self.arc.u(oi, y)
            gseg, w = self._segments(oi, at, u)
            return u, y, gseg, w
        if self._arc == "none":
            u = clip(y, at(self.u0), at(self.u1))
            gseg, w = self._segments(oi, at, u)
            return u, self._s_in_segments(oi, gseg, u), gseg, w
        if at is _same:  # one time: the arc-length and the other samples are fixed at build
            ac, nc = self._arc_objects, self._plain_objects
            oa, on = ac, nc
        else:
            arc = self.arc_based[oi]
            ac, nc = np.flatnonzero(arc), np.flatnonzero(~arc)
            oa, on = oi[ac], oi[nc]
        u = y.copy()
        s = y.copy()
        u[ac] = self.arc.u(oa, y[ac])
        u[nc] = clip(y[nc], self.u0[on], self.u1[on])
        gseg, w = self._segments(oi, at, u)
        s[nc] = self._s_in_segments(on, gseg[nc], u[nc])
        return u, s, gseg, w

    def _orientation(self, oi: I64, tw: F64, path_iv: tuple[F64, F64, I64],
                     ib: NDArray[np.bool_] | None, gseg: I64, w: F64, p: F64, d: F64) -> F64:
        """Quaternions per sample; `path_iv` is the path's key interval (eased fraction g,
        plain fraction f, flat key index): keys-form rotations follow g where their object's
        timing is interval-based (an overshooting easing takes it outside [0, 1]), f elsewhere;
        `ib` marks the interval-timed samples (None when that kind is all or none)."""
        g, f, ki = path_iv
        if self._rot_g == "some":
            use_g = self.rot_eased[oi] if ib is None else self.rot_eased[oi] & ib
            h = np.where(use_g, g, f)
        else:
            h = g if self._rot_g == "all" else f
        if len(self.modes) == 1:  # every object orients one way: no split, no copy
            return self._orient_mode(self.modes[0], oi, tw, (h, f, ki), gseg, w, p, d)
        q = np.empty((oi.shape[0], 4))
        T = oi.shape[0] // self.n
        for mode, objs in self._mode_objects:
            # the samples of this mode's objects, time-major (at one time: the objects)
            c = objs if T == 1 else (np.arange(T)[:, None] * self.n + objs).reshape(-1)
            q[c] = self._orient_mode(mode, oi[c], tw, (h, f, ki), gseg, w, p, d, c)
        return q

    def _orient_mode(self, mode: int, oi: I64, tw: F64, rot_iv: tuple[F64, F64, I64],
                     gseg: I64, w: F64, p: F64, d: F64, c: I64 | None = None) -> F64:
        """Quaternions of samples `c` (None: all), whose objects oi all orient by `mode`;
        the other arrays are per sample of all modes, each taken at c only if this mode
        reads it."""
        def at(a: NDArray[Any]) -> NDArray[Any]:
            return a if c is None else a.take(c, axis=0)  # take: rows, not a 2-D fancy index

        if mode == ORIENT_CODES["keys"]:
            return self._key_rotations(oi, at(tw), *(at(x) for x in rot_iv))
        if mode == ORIENT_CODES["path"]:
            return self._path_orientation(oi, at(gseg), at(w), at(d))
        if mode == ORIENT_CODES["look-at"]:
            fwd = self.look.take(oi, axis=0) - at(p)
            ln = np.sqrt(orient.dot3(fwd, fwd))[:, None]
            fwd = np.where(ln > 1e-12, fwd / np.where(ln > 1e-12, ln, 1.0), [1.0, 0.0, 0.0])
            return orient.look_at_frame(fwd, self.up.take(oi, axis=0))
        return np.tile([0.0, 0.0, 0.0, 1.0], (oi.shape[0], 1))

    def _key_rotations(self, oi: I64, tw: F64, h: F64, f: F64, ki: I64) -> F64:
        """Rotation keys on their own times: slerp/squad (keys form: through the eased key
        interval `h`, like the position), or a curve normalised (glTF STEP / CUBICSPLINE)."""
        if not self.rot_shared:
            _, f, _, ki = key_interval(self.rkeys, oi, tw)
            h = np.where(self._rot_use_g[oi], h, f)
        q = self._interval_rotations(oi, ki, h)
        if self.rot_curves.any:
            c = np.flatnonzero(self.rot_curves.has[oi])
            v = self.rot_curves.value(oi[c], tw[c])
            q[c] = v / np.sqrt(np.sum(v * v, axis=1))[:, None]
        return q

    def _interval_rotations(self, oi: I64, ki: I64, h: F64) -> F64:
        """slerp or squad (each object's own, fixed at build) through flat key intervals ki
        at fractions h: a slerp object never pays for squad's inner curve."""
        if self._slerp == "none":
            return self._squad(ki, h)
        if self._slerp == "all":
            return self._slerp_at(ki, h)
        m = self._is_slerp[oi]
        sl, sq = np.flatnonzero(m), np.flatnonzero(~m)
        q = np.empty((oi.shape[0], 4))
        q[sl] = self._slerp_at(ki[sl], h[sl])
        q[sq] = self._squad(ki[sq], h[sq])
        return q

    def _slerp_at(self, ki: I64, h: F64) -> F64:
        start, end, theta, inv = self._slerp_ends
        return orient.slerp_along(start.take(ki, axis=0), end.take(ki, axis=0), h,
                                  theta.take(ki), inv.take(ki))

    def _squad(self, ki: I64, h: F64) -> F64:
        start, end, theta, inv = (a.take(ki, axis=1) for a in self.squad_ends)
        return orient.squad_at(start, end, theta, inv, h)

    def _path_orientation(self, oi: I64, gseg: I64, w: F64, d: F64) -> F64:
        """Frame-table normal at (segment, w), re-orthogonalised against the exact tangent."""
        count, start, nrm_t, tan_t = self._path_tables()
        n = count[gseg]
        x = w * n
        j = clip(x.astype(np.intp), 0, n - 1)  # w >= 0: truncation is floor
        fr = clip(x - j, 0.0, 1.0)[:, None]
        i0 = start[gseg] + j
        n0 = nrm_t.take(i0, axis=0)  # rows by take (numpy's 2-D fancy index costs more)
        nrm = n0 + fr * (nrm_t.take(i0 + 1, axis=0) - n0)
        ln = np.sqrt(orient.dot3(d, d))[:, None]
        ok = ln > 1e-12
        tan = d / np.where(ok, ln, 1.0)
        if not ok.all():
            t0 = tan_t.take(i0, axis=0)
            tt = t0 + fr * (tan_t.take(i0 + 1, axis=0) - t0)
            tan = np.where(ok, tan, tt / np.sqrt(orient.dot3(tt, tt))[:, None])
        return orient.path_frame(tan, nrm, self.up.take(oi, axis=0))
