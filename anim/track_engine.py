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
from anim.timing import (
    INTERVAL_TIMINGS,
    TIMING_MODES,
    EaseTable,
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

ORIENT_CODES = {"keys": 0, "path": 1, "look-at": 2, "fixed": 3}
GL_NODES = 8
SUB_PER_SEGMENT = 32
FRAME_SAMPLES_PER_SEGMENT = 32
NEWTON_STEPS = 8  # at most; stops as soon as every |s(u) − s| is at rounding level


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
        self._build_arclength()

    # ------------------------------------------------------------------ polynomial kernel
    def _locate(self, oi: I64, u: F64) -> tuple[I64, F64]:
        b = self.breaks[oi]  # (M, Smax+1)
        seg = np.sum(b <= u[:, None], axis=1) - 1
        seg = np.clip(seg, 0, self.seg_n[oi] - 1)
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
            return np.linalg.norm(self._eval_gw(g, w)[1], axis=1)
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
        g = np.repeat(np.arange(nseg), n * GL_NODES)
        sp = self._speed_gw(g, nodes.ravel()).reshape(nseg, n, GL_NODES)
        sub_len = (sp @ self._glw) * (self.seg_h[:, None] / n)  # (ΣS, n)
        self._sub_len = sub_len
        # ds/dw at both ends of every sub-interval, for a cubic first guess of u(s).
        ge = np.repeat(np.arange(nseg), n + 1)
        we = np.tile(np.linspace(0.0, 1.0, n + 1), nseg)
        edge_sp = (self._speed_gw(ge, we) * np.repeat(self.seg_h, n + 1)).reshape(nseg, n + 1)
        delta = 1.0 / n
        with np.errstate(divide="ignore", invalid="ignore"):
            m0 = sub_len / (delta * self.seg_h[:, None] * edge_sp[:, :-1] / self.seg_h[:, None])
            m1 = sub_len / (delta * self.seg_h[:, None] * edge_sp[:, 1:] / self.seg_h[:, None])
        self._m0 = np.nan_to_num(np.clip(m0, 0.0, 3.0), nan=1.0).ravel()
        self._m1 = np.nan_to_num(np.clip(m1, 0.0, 3.0), nan=1.0).ravel()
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
        j = np.clip(np.floor(w * n).astype(np.intp), 0, n - 1)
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

    def u_of_s(self, oi: I64, s: F64) -> F64:
        """Inverse arc length: table lookup, linear guess, then Newton (kept in the bracket)."""
        s = np.clip(s, 0.0, self.length[oi])
        idx = np.searchsorted(self._glob, s + self._base[oi], side="right") - 1
        lo = self._sub_off[oi]
        hi = lo + self.seg_n[oi] * SUB_PER_SEGMENT - 1
        sub = np.clip(idx, lo, hi)
        g = sub // SUB_PER_SEGMENT  # objects are concatenated in order: sub = seg·n + j
        wa = (sub % SUB_PER_SEGMENT) / SUB_PER_SEGMENT
        wb = wa + 1.0 / SUB_PER_SEGMENT
        s0 = self._cum[sub]
        ds = self._cum_end[sub] - s0
        x = np.clip(np.where(ds > 0, (s - s0) / np.where(ds > 0, ds, 1.0), 0.0), 0.0, 1.0)
        m0, m1 = self._m0[sub], self._m1[sub]
        x2 = x * x
        y = (x2 * x - 2 * x2 + x) * m0 + (3 * x2 - 2 * x2 * x) + (x2 * x - x2) * m1
        w = wa + np.clip(y, 0.0, 1.0) / SUB_PER_SEGMENT
        tol = 1e-10 * max(1.0, float(self.length.max()))  # the step after this is ~tol²
        for _ in range(NEWTON_STEPS):
            part, sp = self._partial_and_speed(g, wa, w)
            err = s0 + part - s
            sp = sp * self.seg_h[g]
            step = np.where(sp > 1e-300, err / np.where(sp > 1e-300, sp, 1.0), 0.0)
            w = np.clip(w - step, wa, wb)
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
        self.key_t = pad_rows([t.key_times for t in tracks])
        self.n_keys = np.array([t.key_times.shape[0] for t in tracks], dtype=np.intp)
        self.key_u = pad_rows([t.key_u for t in tracks], fill=np.nan)
        self.slopes = pad_rows([t.key_slopes for t in tracks], fill=np.nan)
        self.t0 = np.array([t.key_times[0] for t in tracks])
        self.t1 = np.array([t.key_times[-1] for t in tracks])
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
            self.ease_glob[o] = self.eases.add(gkey, gf, gd)
            for i, (k, f, d) in enumerate(t.interval_ease_funcs):
                self.ease_int[o, i] = self.eases.add(k, f, d)
        # s at each key, for the per-key arc-length timing.
        oi = np.repeat(np.arange(self.n), self.n_keys)
        ku = np.concatenate([np.clip(t.key_u, t.curve.domain[0], t.curve.domain[1])
                             for t in tracks])
        self.key_s = pad_rows(np.split(self.backend.s_of_u(oi, ku), np.cumsum(self.n_keys)[:-1]),
                              fill=np.nan)
        self._build_orientation(tracks)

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
            if t.rotations is not None:
                q, a = orient.squad_controls(t.rotations)
                self.rq[o, : q.shape[0]] = q
                self.ra[o, : a.shape[0]] = a if t.rotation == "squad" else q
        path = np.flatnonzero(self.orient == ORIENT_CODES["path"])
        self.frame_objs = path
        if path.size:
            g = [int(np.clip(FRAME_SAMPLES_PER_SEGMENT * tracks[int(o)].curve.segment_count,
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

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, times: F64, objects: I64 | None = None) -> EngineResult:
        """Evaluate clock times (T,) for every object → (T, O, …) arrays."""
        t = np.asarray(times, dtype=np.float64)
        T, O = t.shape[0], self.n  # noqa: E741
        tw, dtw = wrap_time(t, self.t0, self.t1, self.rate, self.loop)
        k, f = key_interval(tw, self.key_t, self.n_keys)
        cols = np.broadcast_to(np.arange(O)[None, :], (T, O))
        ta, tb = self.key_t[cols, k], self.key_t[cols, k + 1]
        dt = tb - ta
        span = self.t1 - self.t0
        tau = np.clip((tw - self.t0) / span, 0.0, 1.0)
        interval = np.broadcast_to(self.interval_based[None, :], (T, O))
        ids = np.where(interval, self.ease_int[cols, k], self.ease_glob[None, :])
        x = np.where(interval, f, tau)
        g, dg = self.eases.apply(ids, x)

        u = np.empty((T, O))
        dudt = np.zeros((T, O))
        s = np.full((T, O), np.nan)
        dsdt = np.zeros((T, O))
        mode = np.broadcast_to(self.timing[None, :], (T, O))
        ua, ub = self.key_u[cols, k], self.key_u[cols, k + 1]
        # keys: u linear in eased time between key parameters.
        m = mode == 0
        if m.any():
            u[m] = ua[m] + (ub[m] - ua[m]) * g[m]
            dudt[m] = (ub[m] - ua[m]) * dg[m] / dt[m] * dtw[m]
        # keys-cubic: monotone cubic u(t') with t' the eased time in the interval.
        m = mode == 1
        if m.any():
            da, db = self.slopes[cols, k][m], self.slopes[cols, k + 1][m]
            val, der = hermite_interval(ua[m], ub[m], da, db, dt[m], g[m])
            u[m] = val
            dudt[m] = der * dg[m] * dtw[m]
        # parametric: u proportional to (eased) time over the whole track.
        m = mode == 4
        if m.any():
            du = np.broadcast_to(self.u1 - self.u0, (T, O))
            u[m] = np.broadcast_to(self.u0, (T, O))[m] + du[m] * g[m]
            dudt[m] = du[m] * dg[m] / np.broadcast_to(span, (T, O))[m] * dtw[m]
        # arclength: distance s = L·ease(τ); per-key: s between key distances, eased.
        m2, m3 = mode == 2, mode == 3
        if m2.any():
            L = np.broadcast_to(self.length, (T, O))
            s[m2] = L[m2] * g[m2]
            dsdt[m2] = L[m2] * dg[m2] / np.broadcast_to(span, (T, O))[m2] * dtw[m2]
        if m3.any():
            sa, sb = self.key_s[cols, k], self.key_s[cols, k + 1]
            s[m3] = sa[m3] + (sb[m3] - sa[m3]) * g[m3]
            dsdt[m3] = (sb[m3] - sa[m3]) * dg[m3] / dt[m3] * dtw[m3]
        arc = m2 | m3
        oi = cols.ravel()
        u = np.clip(u, self.u0, self.u1)
        if arc.any():
            u[arc] = self.backend.u_of_s(cols[arc], s[arc])
        p, d = self.backend.eval(oi, u.ravel())
        p = p.reshape(T, O, 3)
        d = d.reshape(T, O, 3)
        notarc = ~arc
        if notarc.any():
            s[notarc] = self.backend.s_of_u(cols[notarc], u[notarc])
        speed = np.where(arc, np.abs(dsdt), np.linalg.norm(d, axis=2) * np.abs(dudt))
        h = np.where(interval, g, f)
        q = self._orientation(cols, k, h, u, p, d)
        return EngineResult(p, q, u, s, speed, k)

    def _orientation(self, cols: I64, k: I64, h: F64, u: F64, p: F64, d: F64) -> F64:
        T, O = u.shape  # noqa: E741
        q = np.zeros((T, O, 4))
        q[..., 3] = 1.0
        mode = np.broadcast_to(self.orient[None, :], (T, O))
        m = mode == ORIENT_CODES["keys"]
        if m.any():
            # slerp objects carry a = q, so one squad pass serves both (squad with a = q is slerp).
            c, kk, hh = cols[m], k[m], h[m]
            q[m] = orient.squad_eval(self.rq[c, kk], self.rq[c, kk + 1], self.ra[c, kk],
                                     self.ra[c, kk + 1], hh)
        m = mode == ORIENT_CODES["path"]
        if m.any():
            c = cols[m]
            slot = self.frame_slot[c]
            gn = self.frame_n[slot]
            x = (u[m] - self.u0[c]) / (self.u1[c] - self.u0[c]) * (gn - 1)
            j = np.clip(np.floor(x).astype(np.intp), 0, gn - 2)
            fr = np.clip(x - j, 0.0, 1.0)[:, None]
            nrm = (1 - fr) * self.frame_nrm[slot, j] + fr * self.frame_nrm[slot, j + 1]
            tt = (1 - fr) * self.frame_tan[slot, j] + fr * self.frame_tan[slot, j + 1]
            dv = d[m]
            ln = np.linalg.norm(dv, axis=1, keepdims=True)
            tan = np.where(ln > 1e-12, dv / np.where(ln > 1e-12, ln, 1.0), tt)
            tan /= np.linalg.norm(tan, axis=1, keepdims=True)
            q[m] = orient.path_frame(tan, nrm, self.up[c])
        m = mode == ORIENT_CODES["look-at"]
        if m.any():
            c = cols[m]
            fwd = self.look[c] - p[m]
            ln = np.linalg.norm(fwd, axis=1, keepdims=True)
            fwd = np.where(ln > 1e-12, fwd / np.where(ln > 1e-12, ln, 1.0), [1.0, 0.0, 0.0])
            q[m] = orient.look_at_frame(fwd, self.up[c])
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
        near = good[np.clip(np.searchsorted(good, idx), 0, good.size - 1)]
        out[o] = d[o, near] / ln[o, near][:, None]
    return out

