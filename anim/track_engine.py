"""The batched evaluator behind ObjectTrack and Scene: many objects × many times at once.

`Engine(tracks, backend)` takes built tracks and evaluates clock times (T,) for all of
them, returning (T, O) arrays. Two position back-ends share all timing and orientation code:

* ``direct`` asks each object's own `Curve` and `ArcLength` (one track: exact by contract);
* ``poly`` stacks every object's power-basis coefficient table into one array and runs
  Horner, a Gauss–Legendre arc-length table and Newton's method for all objects together
  (a 100-object scene in well under a millisecond per frame).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from anim import orientation as orient
from anim.scene_schema import ORIENTATIONS
from anim.timing import (
    INTERVAL_TIMINGS,
    TIMING_MODES,
    EaseTable,
    clip,
    hermite_interval,
    key_interval,
    loop_code,
    pad_rows,
    wrap_time,
)

if TYPE_CHECKING:
    from anim.track import ObjectTrack

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]

ORIENT_CODES = {mode: i for i, mode in enumerate(ORIENTATIONS)}
GL_NODES = 8
SUB_PER_SEGMENT = 128
FRAME_SAMPLES_PER_SEGMENT = 32
NEWTON_STEPS = 8  # at most; stops once every |s(u) − s| is small enough that one more
NEWTON_TOL = 1e-8  # step (applied before stopping) leaves an error of order tol² · L


@dataclass(frozen=True)
class EngineResult:
    """Raw (T, O, …) arrays; ObjectTrack and Scene wrap them in their own pose types."""

    position: F64  # (T, O, 3)
    quaternion: F64  # (T, O, 4)
    u: F64  # (T, O)
    s: F64
    speed: F64
    key_index: I64


# ----------------------------------------------------------------------------- back-ends


class DirectBackend:
    """Per-object calls into each track's Curve and ArcLength (looping over objects)."""

    def __init__(self, tracks: Sequence[ObjectTrack]) -> None:
        self.curves = [t.curve for t in tracks]
        self.arcs = [t.arclength for t in tracks]

    def _groups(self, oi: I64) -> list[tuple[int, NDArray[np.bool_]]]:
        if len(self.curves) == 1:
            return [(0, np.ones(oi.shape, bool))]
        return [(int(o), oi == o) for o in np.unique(oi)]

    def eval(self, oi: I64, u: F64) -> tuple[F64, F64]:
        p = np.empty((*u.shape, 3))
        d = np.empty((*u.shape, 3))
        for o, m in self._groups(oi):
            p[m] = self.curves[o].evaluate(u[m])
            d[m] = self.curves[o].derivative(u[m])
        return p, d

    def s_of_u(self, oi: I64, u: F64) -> F64:
        out = np.empty(u.shape)
        for o, m in self._groups(oi):
            out[m] = self.arcs[o].s(u[m])
        return out

    def eval_with_s(self, oi: I64, u: F64, pick: I64) -> tuple[F64, F64, F64]:
        p, d = self.eval(oi, u)
        return p, d, self.s_of_u(oi[pick], u[pick])

    def u_of_s(self, oi: I64, s: F64) -> F64:
        out = np.empty(s.shape)
        for o, m in self._groups(oi):
            out[m] = self.arcs[o].u(s[m])
        return out


class PolyBackend:
    """All objects' piecewise polynomials stacked into one table, evaluated together."""

    def __init__(self, tracks: Sequence[ObjectTrack]) -> None:
        curves = [t.curve for t in tracks]
        order = max(c.coefficients.shape[1] for c in curves)
        self.rational = any(c.coefficients.shape[2] == c.dim + 1 for c in curves)
        dh = 4 if self.rational else 3
        coefs, breaks, offsets, counts = [], [], [], []
        off = 0
        for c in curves:
            cf = np.asarray(c.coefficients, dtype=np.float64)
            s, k, d = cf.shape
            full = np.zeros((s, order, dh))
            full[:, order - k :, :3] = cf[:, :, :3]
            if d == 4:
                full[:, order - k :, 3] = cf[:, :, 3]
            elif self.rational:
                full[:, order - 1, 3] = 1.0
            coefs.append(full)
            b = np.asarray(c.breakpoints(), dtype=np.float64)
            if b.shape != (s + 1,):
                raise ValueError("curve breakpoints do not match its coefficient table")
            breaks.append(b)
            offsets.append(off)
            counts.append(s)
            off += s
        self.coef = np.concatenate(coefs)  # (ΣS, order, dh)
        pw = np.arange(order - 1, -1, -1, dtype=np.float64)
        self.dcoef = self.coef[:, :-1, :] * pw[None, :-1, None]  # d/dw
        self.order = order
        self.seg_off = np.asarray(offsets, dtype=np.intp)
        self.seg_n = np.asarray(counts, dtype=np.intp)
        self.breaks = pad_rows(breaks)  # (O, Smax+1), +inf padded
        flat_b0 = np.concatenate([b[:-1] for b in breaks])
        flat_h = np.concatenate([np.diff(b) for b in breaks])
        self.seg_b0 = flat_b0
        self.seg_h = flat_h
        self.newton_tol = NEWTON_TOL
        self._build_arclength()

    # ------------------------------------------------------------------ polynomial kernel
    def _locate(self, oi: I64, u: F64) -> tuple[I64, F64]:
        b = self.breaks[oi]  # (M, Smax+1)
        seg = np.sum(b <= u[:, None], axis=1) - 1
        seg = clip(seg, 0, self.seg_n[oi] - 1)
        g = self.seg_off[oi] + seg
        w = (u - self.seg_b0[g]) / self.seg_h[g]
        return g, w

    def _horner(self, table: F64, g: I64, w: F64) -> F64:
        c = table[g]  # (M, k, dh)
        acc = c[:, 0, :].copy()
        for j in range(1, c.shape[1]):
            acc = acc * w[:, None] + c[:, j, :]
        return acc

    def _eval_gw(self, g: I64, w: F64) -> tuple[F64, F64]:
        a = self._horner(self.coef, g, w)
        da = self._horner(self.dcoef, g, w) / self.seg_h[g][:, None]
        if not self.rational:
            return a, da
        wt = a[:, 3:4]
        p = a[:, :3] / wt
        d = (da[:, :3] - p * da[:, 3:4]) / wt
        return p, d

    def eval(self, oi: I64, u: F64) -> tuple[F64, F64]:
        g, w = self._locate(oi, u)
        return self._eval_gw(g, w)

    def _speed_gw(self, g: I64, w: F64) -> F64:
        """|dP/du| at (segment, local w); only the derivative table unless rational."""
        if self.rational:
            d = self._eval_gw(g, w)[1]
            return np.sqrt(orient.dot3(d, d))
        da = self._horner(self.dcoef, g, w)
        return np.sqrt(np.einsum("ij,ij->i", da, da)) / self.seg_h[g]

    def bounds(self) -> tuple[F64, F64]:
        """Exact (min, max) of every curve: segment ends plus the roots of dP/dw per axis.

        Polynomial pieces up to cubic get their interior extrema from the quadratic formula;
        rational pieces (NURBS with weights) and higher orders fall back to 256 samples per
        segment.
        """
        nseg = self.coef.shape[0]
        g = np.arange(nseg)
        w = [np.zeros(nseg), np.ones(nseg)]
        if not self.rational and self.order <= 4:
            c = np.zeros((nseg, 4, 3))
            c[:, 4 - self.order :] = self.coef[:, :, :3]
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
        p = self._eval_gw(np.tile(g, len(w)), np.nan_to_num(ww))[0]
        return p.min(axis=0), p.max(axis=0)

    # ------------------------------------------------------------------ arc length
    def _speed_grid(self, w: F64) -> F64:
        """|dP/du| of every segment at the same local parameters w (K,) → (ΣS, K).

        Build-time only: one power matrix times every segment's table (no per-sample gathers).
        """
        order = self.order
        pw = w[:, None] ** np.arange(order - 1, -1, -1, dtype=np.float64)[None, :]  # (K, order)
        da = np.einsum("kj,sjd->skd", pw[:, 1:], self.dcoef)
        if self.rational:
            a = np.einsum("kj,sjd->skd", pw, self.coef)
            wt = a[..., 3:4]
            d = (da[..., :3] - a[..., :3] / wt * da[..., 3:4]) / wt
        else:
            d = da
        return np.sqrt(np.einsum("skd,skd->sk", d, d)) / self.seg_h[:, None]

    def _build_arclength(self) -> None:
        x, wts = np.polynomial.legendre.leggauss(GL_NODES)
        self._glx = (x + 1.0) / 2.0
        self._glw = wts / 2.0
        n = SUB_PER_SEGMENT
        nseg = self.coef.shape[0]
        # Sub-interval edges in local w: (ΣS, n+1); lengths by Gauss–Legendre per sub-interval.
        edges = np.linspace(0.0, 1.0, n + 1)
        wa = np.repeat(edges[None, :-1], nseg, axis=0)  # (ΣS, n)
        nodes = wa[:, :, None] + (1.0 / n) * self._glx[None, None, :]
        sp = self._speed_grid(nodes[0].ravel()).reshape(nseg, n, GL_NODES)
        sub_len = (sp @ self._glw) * (self.seg_h[:, None] / n)  # (ΣS, n)
        self._sub_len = sub_len
        # ds/dw at both ends of every sub-interval, for a cubic first guess of u(s).
        edge_ds = self._speed_grid(edges) * self.seg_h[:, None] / n  # ds/dw times the width 1/n
        with np.errstate(divide="ignore", invalid="ignore"):
            m0 = sub_len / edge_ds[:, :-1]
            m1 = sub_len / edge_ds[:, 1:]
        self._m0 = np.nan_to_num(clip(m0, 0.0, 3.0), nan=1.0).ravel()
        self._m1 = np.nan_to_num(clip(m1, 0.0, 3.0), nan=1.0).ravel()
        cums, lengths = [], []
        for o in range(self.seg_off.shape[0]):
            a, b = self.seg_off[o], self.seg_off[o] + self.seg_n[o]
            c = np.concatenate([[0.0], np.cumsum(sub_len[a:b].ravel())])
            cums.append(c)
            lengths.append(c[-1])
        self.length = np.asarray(lengths)
        # Flat table of cumulative s per sub-interval start, with per-object offsets that keep
        # the concatenation increasing, so one searchsorted serves every object.
        self._sub_off = np.concatenate([[0], np.cumsum(self.seg_n * n)])[:-1].astype(np.intp)
        base = np.concatenate([[0.0], np.cumsum(self.length + 1.0)])[:-1]
        self._base = base
        self._cum = np.concatenate([c[:-1] for c in cums])  # (ΣS·n,) s at sub-interval start
        self._cum_end = np.concatenate([c[1:] for c in cums])
        glob = np.concatenate([c[:-1] + base[o] for o, c in enumerate(cums)])
        self._glob = glob

    def _sub_of(self, g: I64, w: F64) -> tuple[I64, F64]:
        n = SUB_PER_SEGMENT
        j = clip(np.floor(w * n).astype(np.intp), 0, n - 1)
        return g * n + j, j / n

    def _partial_and_speed(self, g: I64, wa: F64, w: F64) -> tuple[F64, F64]:
        """∫ |P'| du from local wa to w in segment g (Gauss–Legendre) and |P'| at w, one pass."""
        span = w - wa
        n = GL_NODES + 1
        nodes = np.empty((w.shape[0], n))
        nodes[:, :GL_NODES] = wa[:, None] + span[:, None] * self._glx[None, :]
        nodes[:, GL_NODES] = w
        sp = self._speed_gw(np.repeat(g, n), nodes.ravel()).reshape(-1, n)
        return (sp[:, :GL_NODES] @ self._glw) * span * self.seg_h[g], sp[:, GL_NODES]

    def s_of_u(self, oi: I64, u: F64) -> F64:
        g, w = self._locate(oi, u)
        sub, wa = self._sub_of(g, w)
        return self._cum[sub] + self._partial_and_speed(g, wa, w)[0]

    def eval_with_s(self, oi: I64, u: F64, pick: I64) -> tuple[F64, F64, F64]:
        """eval(oi, u) plus s(u) at the entries `pick`, sharing the segment lookup."""
        g, w = self._locate(oi, u)
        p, d = self._eval_gw(g, w)
        gs, ws = g[pick], w[pick]
        sub, wa = self._sub_of(gs, ws)
        return p, d, self._cum[sub] + self._partial_and_speed(gs, wa, ws)[0]

    def u_of_s(self, oi: I64, s: F64) -> F64:
        """Inverse arc length: table lookup, linear guess, then Newton (kept in the bracket)."""
        s = clip(s, 0.0, self.length[oi])
        idx = np.searchsorted(self._glob, s + self._base[oi], side="right") - 1
        lo = self._sub_off[oi]
        hi = lo + self.seg_n[oi] * SUB_PER_SEGMENT - 1
        sub = clip(idx, lo, hi)
        g = sub // SUB_PER_SEGMENT  # objects are concatenated in order: sub = seg·n + j
        wa = (sub % SUB_PER_SEGMENT) / SUB_PER_SEGMENT
        wb = wa + 1.0 / SUB_PER_SEGMENT
        s0 = self._cum[sub]
        ds = self._cum_end[sub] - s0
        x = clip(np.where(ds > 0, (s - s0) / np.where(ds > 0, ds, 1.0), 0.0), 0.0, 1.0)
        m0, m1 = self._m0[sub], self._m1[sub]
        x2 = x * x
        y = (x2 * x - 2 * x2 + x) * m0 + (3 * x2 - 2 * x2 * x) + (x2 * x - x2) * m1
        w = wa + clip(y, 0.0, 1.0) / SUB_PER_SEGMENT
        tol = self.newton_tol * max(1.0, float(self.length.max()))  # next error ~ tol²
        for _ in range(NEWTON_STEPS):
            part, sp = self._partial_and_speed(g, wa, w)
            err = s0 + part - s
            sp = sp * self.seg_h[g]
            step = np.where(sp > 1e-300, err / np.where(sp > 1e-300, sp, 1.0), 0.0)
            w = clip(w - step, wa, wb)
            if not np.any(np.abs(err) > tol):
                break
        return self.seg_b0[g] + w * self.seg_h[g]


# ----------------------------------------------------------------------------- engine


class Engine:
    """Static per-object tables (built once) + the vectorised evaluation of (T, O) samples."""

    def __init__(self, tracks: Sequence[ObjectTrack], backend: str = "direct") -> None:
        if not tracks:
            raise ValueError("Engine needs at least one track")
        self.n = len(tracks)
        if backend == "poly":
            self.backend: DirectBackend | PolyBackend = PolyBackend(tracks)
            lengths = self.backend.length
        else:
            self.backend = DirectBackend(tracks)
            lengths = np.array([t.arclength.length for t in tracks], dtype=np.float64)
        self.length = lengths
        self.names = tuple(t.name for t in tracks)
        self.key_t = pad_rows([t.timing_times for t in tracks])
        self.n_keys = np.array([t.timing_times.shape[0] for t in tracks], dtype=np.intp)
        self.key_u = pad_rows([t.key_u for t in tracks], fill=np.nan)
        self.slopes = pad_rows([t.key_slopes for t in tracks], fill=np.nan)
        self.t0 = np.array([t.timing_times[0] for t in tracks])
        self.t1 = np.array([t.timing_times[-1] for t in tracks])
        self.rate = np.array([t.rate for t in tracks], dtype=np.float64)
        self.loop = np.array([loop_code(t.loop) for t in tracks], dtype=np.intp)
        self.u0 = np.array([t.curve.domain[0] for t in tracks])
        self.u1 = np.array([t.curve.domain[1] for t in tracks])
        self.timing = np.array([TIMING_MODES.index(t.timing) for t in tracks], dtype=np.intp)
        self.interval_based = np.isin(
            self.timing, [TIMING_MODES.index(m) for m in INTERVAL_TIMINGS]
        )
        self.eases = EaseTable()
        kmax = self.key_t.shape[1]
        self.ease_int = np.zeros((self.n, max(kmax - 1, 1)), dtype=np.intp)
        self.ease_glob = np.zeros(self.n, dtype=np.intp)
        for o, t in enumerate(tracks):
            gkey, gf, gd = t.ease_funcs
            self.ease_glob[o] = self.eases.add(gkey, gf, gd, gkey == ("linear", ()))
            for i, (k, f, d) in enumerate(t.interval_ease_funcs):
                self.ease_int[o, i] = self.eases.add(k, f, d, k == ("linear", ()))
            self.ease_int[o, len(t.interval_ease_funcs):] = self.ease_int[o, 0]
        # The common case: every object eases all its intervals alike -> group by column.
        uniform = bool(np.all(self.ease_int == self.ease_int[:, :1])) and bool(
            np.all(self.ease_int[:, 0] == self.ease_glob))
        self.ease_groups = (
            [(e, np.flatnonzero(self.ease_glob == e)) for e in sorted(set(self.ease_glob.tolist()))]
            if uniform else None
        )
        # s at each key, for the per-key arc-length timing.
        oi = np.repeat(np.arange(self.n), self.n_keys)
        ku = np.concatenate([clip(t.key_u, t.curve.domain[0], t.curve.domain[1])
                             for t in tracks])
        self.key_s = pad_rows(np.split(self.backend.s_of_u(oi, ku), np.cumsum(self.n_keys)[:-1]),
                              fill=np.nan)
        self._build_orientation(tracks)
        self._columns()

    # ------------------------------------------------------------------ orientation tables
    def _build_orientation(self, tracks: Sequence[ObjectTrack]) -> None:
        self.orient = np.array([ORIENT_CODES[t.orientation] for t in tracks], dtype=np.intp)
        self.up = np.array([t.up for t in tracks], dtype=np.float64)
        self.up /= np.linalg.norm(self.up, axis=1, keepdims=True)
        self.look = np.array([t.look_at if t.look_at is not None else (0.0, 0.0, 0.0)
                              for t in tracks], dtype=np.float64)
        kmax = self.key_t.shape[1]
        self.rq = np.zeros((self.n, kmax, 4))
        self.ra = np.zeros((self.n, kmax, 4))
        self.rq[..., 3] = 1.0
        self.ra[..., 3] = 1.0
        for o, t in enumerate(tracks):
            if t.rotation_controls is not None:
                q, a = t.rotation_controls
                self.rq[o, : q.shape[0]] = q
                self.ra[o, : a.shape[0]] = a if t.rotation == "squad" else q
        self.rq_flat = self.rq.reshape(-1, 4)
        self.ra_flat = self.ra.reshape(-1, 4)
        self.rq_off = np.arange(self.n, dtype=np.intp) * kmax
        self._tracks = list(tracks)
        self._frames_ready = False

    def _build_path_frames(self) -> None:
        """Rotation-minimising frame tables of path-following objects (built on first use)."""
        tracks = self._tracks
        path = np.flatnonzero(self.orient == ORIENT_CODES["path"])
        self.frame_objs = path
        self._frames_ready = True
        if path.size:
            g = [int(clip(FRAME_SAMPLES_PER_SEGMENT * tracks[int(o)].curve.segment_count,
                             64, 4096)) for o in path]
            gmax = max(g)
            self.frame_n = np.array(g, dtype=np.intp)
            uu = np.empty((path.size, gmax))
            for j, oj in enumerate(path):
                uu[j, : g[j]] = np.linspace(self.u0[oj], self.u1[oj], g[j])
                uu[j, g[j]:] = self.u1[oj]
            oi = np.repeat(path, gmax)
            p, d = self.backend.eval(oi, uu.ravel())
            p = p.reshape(path.size, gmax, 3)
            tan = _fill_tangents(d.reshape(path.size, gmax, 3))
            self.frame_tan = tan
            self.frame_nrm = orient.path_normals(p, tan, self.up[path])
            self.frame_slot = np.full(self.n, -1, dtype=np.intp)
            self.frame_slot[path] = np.arange(path.size)
            # Flat copies plus per-object constants, so a lookup is one 1-D gather.
            g_arr = np.array(g, dtype=np.intp)
            self.pf_off = np.concatenate([[0], np.cumsum(g_arr)[:-1]]).astype(np.intp)
            self.pf_nrm = np.concatenate([self.frame_nrm[j, : g[j]] for j in range(path.size)])
            self.pf_tan = np.concatenate([self.frame_tan[j, : g[j]] for j in range(path.size)])
            self.pf_u0 = self.u0[path]
            self.pf_scale = (g_arr - 1) / (self.u1[path] - self.u0[path])
            self.pf_jmax = g_arr - 2
            self.pf_up = self.up[path]

    # ------------------------------------------------------------------ evaluation
    def _columns(self) -> None:
        """Object indices per timing mode and per orientation mode (only the modes in use)."""
        self.timing_cols = {m: np.flatnonzero(self.timing == m)
                            for m in range(len(TIMING_MODES)) if np.any(self.timing == m)}
        self.orient_cols = {m: np.flatnonzero(self.orient == m)
                            for m in ORIENT_CODES.values() if np.any(self.orient == m)}
        arc = np.isin(self.timing, [TIMING_MODES.index("arclength"),
                                    TIMING_MODES.index("arclength-keys")])
        self.arc_cols = np.flatnonzero(arc)
        self.nonarc_cols = np.flatnonzero(~arc)
        self.all_interval = bool(self.interval_based.all())
        self.no_interval = not bool(self.interval_based.any())
        self.cubic_cols = np.flatnonzero(self.timing == TIMING_MODES.index("keys-cubic"))
        # Per-object tables of the quantity each timing mode interpolates (u or s).
        self.key_y = np.where(arc[:, None], self.key_s, self.key_u)
        self.y0 = np.where(arc, 0.0, self.u0)
        self.y1 = np.where(arc, self.length, self.u1)

    def evaluate(self, times: F64, orientation: bool = True, wrap: bool = True) -> EngineResult:
        """Evaluate clock times (T,) for every object → (T, O, …) arrays.

        `orientation=False` skips the quaternions (identity) when only positions, u, s and
        speed are wanted (frame dots, distance graphs): no frame tables are built for that.
        `wrap=False` evaluates one pass as if every loop mode were `once`, so the end of the
        pass is the last key's pose, not the wrapped start of the next period.
        """
        t = np.asarray(times, dtype=np.float64)
        T, O = t.shape[0], self.n  # noqa: E741
        loop = self.loop if wrap else np.zeros_like(self.loop)
        tw, dtw = wrap_time(t, self.t0, self.t1, self.rate, loop)
        k, f = key_interval(tw, self.key_t, self.n_keys)
        cols = np.arange(O)[None, :]
        k1 = k + 1
        dt = self.key_t[cols, k1] - self.key_t[cols, k]
        span = self.t1 - self.t0
        tau = clip((tw - self.t0) / span, 0.0, 1.0)
        if self.all_interval:
            x = f
        elif self.no_interval:
            x = tau
        else:
            x = np.where(self.interval_based, f, tau)
        if self.ease_groups is not None:
            g, dg = self.eases.apply_columns(self.ease_groups, x)
        else:
            ids = np.where(self.interval_based, self.ease_int[cols, k], self.ease_glob)
            g, dg = self.eases.apply(ids, x)

        # One linear form for every mode: y = ya + (yb − ya)·g, dy/dt = (yb − ya)·g'/H·dtw, with
        # y = u (keys, keys-cubic, parametric) or s (arclength modes); interval modes take
        # ya, yb from the key tables, whole-track modes from (u0, u1) or (0, L).
        if self.all_interval:
            ya, yb, H = self.key_y[cols, k], self.key_y[cols, k1], dt
        elif self.no_interval:
            ya, yb, H = self.y0, self.y1, span
        else:
            ib = self.interval_based
            ya = np.where(ib, self.key_y[cols, k], self.y0)
            yb = np.where(ib, self.key_y[cols, k1], self.y1)
            H = np.where(ib, dt, span)
        dy = yb - ya
        y = ya + dy * g
        dydt = dy * dg / H * dtw
        cc = self.cubic_cols
        if cc.size:  # keys-cubic: the monotone cubic through (t_k, u_k) at the eased time
            kc = k[:, cc]
            val, der = hermite_interval(self.key_u[cc, kc], self.key_u[cc, kc + 1],
                                        self.slopes[cc, kc], self.slopes[cc, kc + 1],
                                        dt[:, cc], g[:, cc])
            y[:, cc] = val
            dydt[:, cc] = der * dg[:, cc] * dtw[:, cc]
        u = y.copy()
        s = y
        dudt = dsdt = dydt
        ac, nc = self.arc_cols, self.nonarc_cols
        if ac.size:
            u[:, ac] = self.backend.u_of_s(np.tile(ac, T), s[:, ac].ravel()).reshape(T, -1)
        if nc.size:
            u[:, nc] = clip(u[:, nc], self.u0[nc], self.u1[nc])
        pick = (np.arange(T)[:, None] * O + nc[None, :]).ravel()
        p, d, s_nc = self.backend.eval_with_s(np.tile(np.arange(O), T), u.ravel(), pick)
        p = p.reshape(T, O, 3)
        d = d.reshape(T, O, 3)
        speed = np.empty((T, O))
        if nc.size:
            s[:, nc] = s_nc.reshape(T, -1)
            dn = d[:, nc]
            speed[:, nc] = np.sqrt(orient.dot3(dn, dn)) * np.abs(dudt[:, nc])
        if ac.size:
            speed[:, ac] = np.abs(dsdt[:, ac])
        h = g if self.all_interval else (f if self.no_interval else
                                         np.where(self.interval_based, g, f))
        if orientation:
            if not self._frames_ready:
                self._build_path_frames()
            q = self._orientation(k, h, u, p, d)
        else:
            q = np.zeros((T, O, 4))
            q[..., 3] = 1.0
        return EngineResult(p, q, u, s, speed, k)

    def _orientation(self, k: I64, h: F64, u: F64, p: F64, d: F64) -> F64:
        T, O = u.shape  # noqa: E741
        q = np.empty((T, O, 4))
        for mode, c in self.orient_cols.items():
            if mode == ORIENT_CODES["keys"]:
                # slerp objects carry a = q: one squad pass serves both (squad, a = q, is slerp).
                i0 = self.rq_off[c] + k[:, c]
                i1 = i0 + 1
                q[:, c] = orient.squad_eval(self.rq_flat[i0], self.rq_flat[i1], self.ra_flat[i0],
                                            self.ra_flat[i1], h[:, c])
            elif mode == ORIENT_CODES["path"]:
                x = (u[:, c] - self.pf_u0) * self.pf_scale
                j = clip(x.astype(np.intp), 0, self.pf_jmax)  # x >= 0: truncation is floor
                fr = clip(x - j, 0.0, 1.0)[..., None]
                i0 = self.pf_off + j
                n0 = self.pf_nrm[i0]
                nrm = n0 + fr * (self.pf_nrm[i0 + 1] - n0)
                dv = d[:, c]
                ln = np.sqrt(orient.dot3(dv, dv))[..., None]
                ok = ln > 1e-12
                tan = dv / np.where(ok, ln, 1.0)
                if not ok.all():
                    t0 = self.pf_tan[i0]
                    tt = t0 + fr * (self.pf_tan[i0 + 1] - t0)
                    tan = np.where(ok, tan, tt)
                    tan /= np.sqrt(orient.dot3(tan, tan))[..., None]
                q[:, c] = orient.path_frame(tan, nrm, self.pf_up)
            elif mode == ORIENT_CODES["look-at"]:
                fwd = self.look[c] - p[:, c]
                ln = np.sqrt(orient.dot3(fwd, fwd))[..., None]
                fwd = np.where(ln > 1e-12, fwd / np.where(ln > 1e-12, ln, 1.0), [1.0, 0.0, 0.0])
                q[:, c] = orient.look_at_frame(fwd, self.up[c])
            else:
                q[:, c] = (0.0, 0.0, 0.0, 1.0)
        return q


def _fill_tangents(d: F64) -> F64:
    """Unit tangents along each row; zero-length derivatives borrow the nearest valid one."""
    ln = np.linalg.norm(d, axis=2)
    out = np.empty_like(d)
    for o in range(d.shape[0]):
        ok = ln[o] > 1e-12
        if not ok.any():
            out[o] = [1.0, 0.0, 0.0]
            continue
        idx = np.arange(d.shape[1])
        good = idx[ok]
        near = good[clip(np.searchsorted(good, idx), 0, good.size - 1)]
        out[o] = d[o, near] / ln[o, near][:, None]
    return out

