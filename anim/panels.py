"""Kernels of the adaptive arc-length table (anim.arclength): the 8-point Gauss–Legendre rule
on part of a panel, its safeguarded Newton inverse, and the per-panel polynomial fits that
answer s(u) and u(s) without either.

A panel [u_a, u_e] of the table is accepted when the 8-point rule on it matches the rule on
its two halves to its share of the table's tolerance (anim.arclength). Inside such a panel
s(u) = s_a + ∫_{u_a}^u |P'| is smooth, and so is its inverse where |P'| stays away from 0.
`fit_panels` interpolates both at the FIT_DEGREE + 1 Chebyshev–Lobatto points of the panel

    s(u) ≈ Σ_k c_k x^k,   x = (u − u_a)/(u_e − u_a),
    u(s) ≈ Σ_k d_k t^k,   t = (s − s_a)/(s_e − s_a),

(Newton's divided differences, then the power form). It is done in two passes. At build,
`checked_lengths` measures every panel a second, independent way — the integral of the
Chebyshev interpolant of |P'| at _SAMPLES points of the panel — and halves and remeasures
panels where that disputes the 8-point length by more than the panel's share of the
tolerance (the adaptive rule's error estimate can be fooled by cancellation): this fixes s
and L. On the first lookup, `fit_panels` fits both polynomials, checks them against the
Chebyshev reference (tilted onto the panel's ends) at the FIT_DEGREE points between the
nodes to ARC_FIT_SHARE of the tolerance, and cuts panels that miss into as many pieces as
the miss predicts (a degree-9 interpolant's error falls as h¹⁰) without moving any existing
node's s; panels that still miss after _FIT_ROUNDS rounds are marked inexact, and only
their samples fall back to the quadrature and Newton. The fits are checked in s
(|δu|·|P'| for u(s)), so at a cusp, where u(s) has a square-root singularity, positions
stay exact. A lookup is one
search and one Horner pass (`horner_rows`), bit for bit the same whichever other samples are
evaluated with it. A length alone (`ArcLength.length`) needs only the first pass.

References: L. N. Trefethen, *Approximation Theory and Approximation Practice*, SIAM 2013
(ch. 2–8: interpolation in Chebyshev points, its convergence for smooth functions); the
check-between-nodes rule follows Chebfun's practice of sampling an interpolant on a finer
grid.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anim.tolerances import ARC_FIT_SHARE

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]
B = NDArray[np.bool_]
# |P'| at parameters u (k, M) of the panels `rows` (M,): the one thing a table asks of a curve.
SpeedFn = Callable[[I64, F64], F64]

__all__ = ["FIT_DEGREE", "FittedPanels", "PanelRules", "PanelTable", "checked_lengths",
           "fit_panels", "horner_rows", "invert_lengths", "panel_order", "partial_lengths"]

GL_ORDER = 8  # Gauss-Legendre points per panel
_GL_X, _GL_W = np.polynomial.legendre.leggauss(GL_ORDER)
X01 = 0.5 * (_GL_X + 1.0)  # nodes on [0, 1]
W01 = 0.5 * _GL_W
_NEWTON_MAX = 60  # safeguarded steps; bisection alone halves the bracket each time

FIT_DEGREE = 9
_NODES = 0.5 - 0.5 * np.cos(np.pi * np.arange(FIT_DEGREE + 1) / FIT_DEGREE)  # 0 … 1
_CHECKS = 0.5 - 0.5 * np.cos(np.pi * (np.arange(FIT_DEGREE) + 0.5) / FIT_DEGREE)
_FIT_ROUNDS = 8  # rounds of cutting a panel whose fits miss
_MAX_PIECES = 8  # a missing panel is cut into at most this many pieces per round
_MIN_NODE_GAP = 1e-9  # t nodes closer than this (|P'| ~ 0 in the panel): no u(s) fit
_SAMPLES = 24  # |P'| samples per panel (Chebyshev points of the first kind: no panel end)


def _chebyshev_maps() -> tuple[F64, F64, F64]:
    """Linear maps from |P'| at the _SAMPLES Chebyshev points of a panel (x in (0, 1)) to
    ∫₀ˣ of its interpolant at the fit's inner nodes, its check points and x = 1 (in units
    of the panel's Δu), and to the interpolant itself at the check points."""
    cheb = np.polynomial.chebyshev
    z = -np.cos(np.pi * (np.arange(_SAMPLES) + 0.5) / _SAMPLES)  # increasing in (-1, 1)
    coef = np.linalg.inv(cheb.chebvander(z, _SAMPLES - 1))  # values -> coefficients
    integral = cheb.chebint(coef, lbnd=-1.0, scl=0.5)  # d/dz = ½ d/dx
    where = np.concatenate([_NODES[1:-1], _CHECKS, [1.0]]) * 2.0 - 1.0
    # chebval(x, c) of a 2-D c is (columns of c, x): transpose to (x, samples)
    return (np.asarray(cheb.chebval(where, integral).T, dtype=np.float64),
            np.asarray(cheb.chebval(_CHECKS * 2.0 - 1.0, coef).T, dtype=np.float64),
            0.5 * (z + 1.0))


_INTEGRATE, _INTERPOLATE, _SAMPLE_X = _chebyshev_maps()
_WHERE = np.concatenate([_NODES[1:-1], _CHECKS])  # the x of _INTEGRATE's rows but the last


def _apply(m: F64, sp: F64) -> F64:
    """m @ sp for a map m (I, _SAMPLES) and samples (_SAMPLES, P), each column summed in one
    fixed order (BLAS's order depends on P: a panel must round the same in any batch)."""
    return np.einsum("ik,kp->ip", m, sp)


@dataclass(frozen=True)
class PanelRules:
    """Each table's thresholds, indexed by row key (what the speed function is given for a
    panel: its segment, or its curve), so the panels of many tables refine in one pass.

    tol: the table's |s| tolerance; tol_per_u: tol over the domain's width (a panel's share
    is ∝ Δu); min_width: panels are never cut narrower; still_speed: a panel slower than
    this on average stands still."""

    tol: F64
    tol_per_u: F64
    min_width: F64
    still_speed: F64


@dataclass(frozen=True)
class FittedPanels:
    """Fitted panels of one or more tables, in order of (row, start): row keys, starts in u
    and s, fits as fractions of the panel's Δs and Δu (K, P), and which fits passed."""

    rows: I64
    a: F64
    sa: F64
    s_frac: F64
    u_frac: F64
    exact: B


# ---------------------------------------------------------------------- quadrature


def partial_lengths(speed: SpeedFn, rows: I64, a: F64, u: F64) -> tuple[F64, F64]:
    """∫_a^u |P'| by the 8-point rule (M,), and |P'| at u (M,), for panels `rows`.

    Nodes are laid out node-major (k, M), so every step is one contiguous pass over the
    panels, and the weighted terms are summed pairwise in a fixed tree (a numpy reduction's
    order would depend on M, and one object must round exactly as in a batch; the tree is
    the one numpy uses for 8 terms, so a constant speed sums to exactly its value)."""
    h = u - a
    nodes = np.empty((GL_ORDER + 1, a.shape[0]))
    np.multiply(X01[:, None], h, out=nodes[:GL_ORDER])
    nodes[:GL_ORDER] += a
    nodes[GL_ORDER] = u
    sp = speed(rows, nodes)
    t = sp[:GL_ORDER] * W01[:, None]
    while t.shape[0] > 1:  # 8 → 4 → 2 → 1: ((t0 + t1) + (t2 + t3)) + ((t4 + t5) + (t6 + t7))
        t = t[0::2] + t[1::2]
    return t[0] * h, sp[GL_ORDER]


def invert_lengths(speed: SpeedFn, rows: I64, s: F64, pa: F64, pe: F64, ps: F64,
                   guess: F64, tol: F64) -> F64:
    """u in [pa, pe] with ps + ∫_pa^u |P'| = s: safeguarded Newton from `guess`.

    Each entry iterates on its own (the active set only shrinks), so a result does not
    depend on which other entries were solved with it.
    """
    u = np.minimum(np.maximum(guess, pa), pe)
    lo, hi = pa.copy(), pe.copy()
    act = np.arange(u.shape[0])
    for _ in range(_NEWTON_MAX):
        if act.size == 0:
            break
        ua, la, ha = u[act], lo[act], hi[act]
        part, sp = partial_lengths(speed, rows[act], pa[act], ua)
        f = ps[act] + part - s[act]
        busy = np.abs(f) > tol[act]
        la = np.where(f < 0, ua, la)
        ha = np.where(f > 0, ua, ha)
        ok = sp > 1e-300
        step = ua - f / np.where(ok, sp, 1.0)
        inside = ok & (step > la) & (step < ha)
        nxt = np.where(inside, step, 0.5 * (la + ha))
        lo[act], hi[act] = la, ha
        # a converged entry still takes its (already computed) Newton step when that is a
        # small correction inside the bracket: |f| <= tol becomes about tol² for free
        small = inside & (np.abs(step - ua) <= 1e-6 * (pe[act] - pa[act]))
        u[act] = np.where(busy, nxt, np.where(small, step, ua))
        act = act[busy & (ha > la)]
    return u


# ---------------------------------------------------------------------- fits


_GATHER_MAX = 256  # up to this many samples gather their rows at once, then by column


def horner_rows(cols: F64, j: I64, x: F64) -> F64:
    """Σ_k cols[k, j] x^k per sample, for a table of coefficient columns (K, P) (Horner,
    elementwise: no reduction whose order could depend on the number of samples). Many
    samples take each column (cache-friendly), a few take all their columns at once, one
    runs on numpy scalars: the same steps, so the same rounding, in every case."""
    if j.shape[0] == 1:
        row = cols[:, j[0]]
        acc = row[FIT_DEGREE]
        x0 = x[0]
        for k in range(FIT_DEGREE - 1, -1, -1):
            acc = acc * x0 + row[k]
        return np.array([acc])
    if j.shape[0] <= _GATHER_MAX:
        c = cols.take(j, axis=1)
        r = c[FIT_DEGREE].copy()
        for k in range(FIT_DEGREE - 1, -1, -1):
            r *= x
            r += c[k]
        return r
    r = cols[FIT_DEGREE].take(j)
    for k in range(FIT_DEGREE - 1, -1, -1):
        r *= x
        r += cols[k].take(j)
    return r


def _horner_cols(coef: F64, x: F64) -> F64:
    """Σ_k coef[k, p] x[i, p]^k for columns p of a (K, P) coefficient block, x (I, P)."""
    r = np.broadcast_to(coef[FIT_DEGREE], x.shape).copy()
    for k in range(FIT_DEGREE - 1, -1, -1):
        r *= x
        r += coef[k]
    return r


def _interpolate(t: F64, y: F64) -> F64:
    """Power coefficients (K, P) of the polynomial through (t[:, p], y[:, p]) per column:
    Newton's divided differences, then the Newton form expanded (O(K²) array steps; a
    batched linear solve costs more than the whole fit)."""
    n = t.shape[0]
    a = y.copy()
    for j in range(1, n):
        a[j:] = (a[j:] - a[j - 1 : -1]) / (t[j:] - t[: n - j])
    c = np.zeros_like(a)
    c[0] = a[n - 1]
    for k in range(n - 2, -1, -1):  # c(t) ← c(t)·(t − t_k) + a_k
        nxt = -t[k] * c
        nxt[1:] += c[:-1]
        nxt[0] += a[k]
        c = nxt
    return c


def _inverse(x: F64, where: B) -> F64:
    return np.where(where, 1.0 / np.where(where, x, 1.0), 0.0)


def _fit_round(speed: SpeedFn, rows: I64, a: F64, e: F64, ds: F64, tol: F64,
               still_speed: F64) -> tuple[F64, F64, F64]:
    """Fit both polynomials on panels [a, e] of lengths ds; (s_coef, u_coef) as
    (K, P) fractions of the panel's Δs and Δu, and by how much each panel missed its check
    (error / tol, per panel: ≤ 1 passes; inf where no u(s) fit exists).

    The reference s inside a panel is the integral of the Chebyshev interpolant of |P'|
    at _SAMPLES points (spectrally accurate where |P'| is smooth), tilted linearly onto the
    table's ends (that difference is the table's own error, which `checked_lengths` has
    bounded). A panel that (all but) stands still — Δs at most still_speed · Δu, rounding
    noise — or is no longer than `tol` itself gets the straight line from (u_a, s_a) to
    (u_e, s_e) both ways: the line misses s, and u(s) measured in s, by at most Δs, so it
    passes the check by construction, and its u(s) keeps the order of s where a fit of
    u(s) ~ √s (a stop at the panel's start) could not."""
    p = a.shape[0]
    du = e - a
    sp = speed(rows, a[None, :] + du[None, :] * _SAMPLE_X[:, None])
    ref = _apply(_INTEGRATE, sp) * du  # s − s_a at inner nodes, check points, panel end
    sp_chk = _apply(_INTERPOLATE, sp)
    inner = FIT_DEGREE - 1
    tilt = ds - ref[-1]
    ref = ref[:-1] + _WHERE[:, None] * tilt
    sv = np.empty((FIT_DEGREE + 1, p))
    sv[0], sv[1:FIT_DEGREE], sv[FIT_DEGREE] = 0.0, ref[:inner], ds
    s_chk = ref[inner:]
    moving = ds > 0.0
    inv_ds = _inverse(ds, moving)
    t = sv * inv_ds  # the nodes' s fractions, increasing from 0 to 1 where s moves
    spread = moving & (np.diff(t, axis=0).min(axis=0) > _MIN_NODE_GAP)
    tt = np.where(spread, t, _NODES[:, None])  # a panel without a u(s) fit: any nodes
    # both fits in one pass, columns side by side (s of x | u of t): the same steps per column
    nodes = np.broadcast_to(_NODES[:, None], sv.shape)
    both = _interpolate(np.hstack([nodes, tt]), np.hstack([sv, nodes]))
    s_frac: F64 = both[:, :p] * inv_ds  # s − s_a = Δs · Σ c_k x^k
    u_frac: F64 = np.where(spread, both[:, p:], 0.0)
    at = np.hstack([np.broadcast_to(_CHECKS[:, None], (FIT_DEGREE, p)),
                    np.clip(s_chk * inv_ds, 0.0, 1.0)])
    fit = _horner_cols(np.hstack([s_frac, u_frac]), at)
    s_err = np.abs(fit[:, :p] * ds - s_chk).max(axis=0)
    u_err = (np.abs(fit[:, p:] - _CHECKS[:, None]) * du * np.abs(sp_chk)).max(axis=0)
    still = (ds <= still_speed * du) | (ds <= tol)
    line = np.zeros((FIT_DEGREE + 1, p))
    line[1] = np.where(moving, 1.0, 0.0)  # a flat panel: every s is s_a, u(s) is u_a
    s_frac = np.where(still, line, s_frac)
    u_frac = np.where(still, line, u_frac)
    miss = np.where(spread, np.maximum(s_err, u_err) / np.maximum(tol, 1e-300), np.inf)
    return s_frac, u_frac, np.where(still, 0.0, miss)


_CHUNK = 8192  # panels fitted per pass (bounded temporaries: ~30 rows of this many floats)


def _reference_lengths(speed: SpeedFn, rows: I64, a: F64, e: F64) -> F64:
    """Panel lengths by the Chebyshev quadrature (the second, independent rule)."""
    du = e - a
    out = np.empty(a.size)
    for i in range(0, a.size, _CHUNK):
        z = slice(i, i + _CHUNK)
        sp = speed(rows[z], a[None, z] + du[None, z] * _SAMPLE_X[:, None])
        out[z] = _apply(_INTEGRATE[-1:], sp)[0] * du[z]
    return out


def panel_order(rows: I64, a: F64) -> I64:
    """The order of panels by row key, then start (one table's panels: by start)."""
    return np.lexsort((a, rows))


def checked_lengths(speed: SpeedFn, rows: I64, a: F64, e: F64, ds: F64,
                    rules: PanelRules) -> tuple[I64, F64, F64]:
    """Panels [a, e] (row keys `rows`) and lengths where the 8-point lengths ds agree with
    the Chebyshev quadrature to the panel's share of the tolerance: a panel they dispute (the
    adaptive rule's error estimate fooled by cancellation) is halved and its halves measured
    afresh, until they agree or _FIT_ROUNDS halvings are spent. This fixes s and L; the fits
    come later. Returns (rows, starts, lengths) in order of (row, start)."""
    keep: list[tuple[I64, F64, F64]] = []
    for r in range(_FIT_ROUNDS + 1):
        du = e - a
        tol = ARC_FIT_SHARE * rules.tol[rows]
        ok = (np.abs(_reference_lengths(speed, rows, a, e) - ds)
              <= 2.0 * rules.tol_per_u[rows] * du + tol)
        ok |= ((ds <= rules.still_speed[rows] * du) | (du <= 2.0 * rules.min_width[rows])
               | (r == _FIT_ROUNDS))
        keep.append((rows[ok], a[ok], ds[ok]))
        if ok.all():
            break
        rows, a, e = rows[~ok], a[~ok], e[~ok]
        m = 0.5 * (a + e)
        rows, a, e = np.concatenate([rows, rows]), np.concatenate([a, m]), np.concatenate([m, e])
        ds = np.maximum(partial_lengths(speed, rows, a, e)[0], 0.0)
    if len(keep) == 1:
        return keep[0]
    kr = np.concatenate([k[0] for k in keep])
    ka, kd = np.concatenate([k[1] for k in keep]), np.concatenate([k[2] for k in keep])
    order = panel_order(kr, ka)
    return kr[order], ka[order], kd[order]


def _fit_chunked(speed: SpeedFn, rows: I64, a: F64, e: F64, ds: F64, tol: F64,
                 still_speed: F64) -> tuple[F64, F64, F64]:
    """`_fit_round` over panels in chunks of _CHUNK."""
    if a.size <= _CHUNK:
        return _fit_round(speed, rows, a, e, ds, tol, still_speed)
    parts = [_fit_round(speed, rows[z], a[z], e[z], ds[z], tol[z], still_speed[z])
             for z in (slice(i, i + _CHUNK) for i in range(0, a.size, _CHUNK))]
    return (np.concatenate([q[0] for q in parts], axis=1),
            np.concatenate([q[1] for q in parts], axis=1), np.concatenate([q[2] for q in parts]))


def _pieces(miss: F64) -> I64:
    """Pieces to cut a missing panel into: a degree-9 fit's error falls as h¹⁰, so
    (miss)^(1/10) with a margin, 2 to _MAX_PIECES (2 where the miss is unknown: inf)."""
    want = np.ceil(1.25 * np.minimum(miss, 1e30) ** (1.0 / (FIT_DEGREE + 1)))
    return np.where(np.isfinite(miss), np.clip(want, 2, _MAX_PIECES), 2).astype(np.intp)


def _split(speed: SpeedFn, rows: I64, a: F64, e: F64, sa: F64, se: F64,
           k: I64) -> tuple[I64, F64, F64, F64, F64]:
    """Panels [a, e] cut into k equal pieces each (row keys kept); s at each new node is the
    panel's start plus the 8-point rule up to it (bounded by the panel's ends, so s keeps
    its order and every existing node its value)."""
    owner = np.repeat(np.arange(a.size), k)
    first = np.repeat(np.cumsum(k) - k, k)
    frac = (np.arange(owner.size) - first) / k[owner]  # 0, 1/k, … per panel
    starts = a[owner] + (e - a)[owner] * frac
    s_at = sa[owner] + partial_lengths(speed, rows[owner], a[owner], starts)[0]
    s_at = np.minimum(np.maximum(s_at, sa[owner]), se[owner])
    s_at[frac == 0.0] = sa[owner][frac == 0.0]
    last = np.append(first[1:], owner.size) - 1 == np.arange(owner.size)  # each panel's last
    ends = np.where(last, e[owner], np.append(starts[1:], 0.0))
    s_end = np.where(last, se[owner], np.append(s_at[1:], 0.0))
    return rows[owner], starts, ends, s_at, np.maximum(s_end, s_at)


def fit_panels(speed: SpeedFn, rows: I64, a: F64, e: F64, sa: F64, se: F64,
               rules: PanelRules) -> FittedPanels:
    """Fits of s(u) and u(s) on every panel [a, e] (s from sa to se; row keys `rows`),
    cutting panels whose fits miss ARC_FIT_SHARE · tol — their lengths passed
    `checked_lengths` first — into as many pieces as the miss predicts (`_pieces`) until
    they pass, are narrower than the table's min_width, or _FIT_ROUNDS rounds are spent
    (then they are marked inexact). A cut panel keeps its ends: s at a new node is the
    start's plus the 8-point rule up to it, so s at every existing node, and L, stay
    exactly as given. Panels slower than the table's still_speed on average stand still,
    and panels no longer than the fit tolerance need no more: both get straight-line fits.
    Every step is per panel: a table's fits do not depend on the other tables fitted with
    it."""
    parts: list[tuple[I64, F64, F64, F64, F64, B]] = []
    for r in range(_FIT_ROUNDS + 1):
        sf, uf, miss = _fit_chunked(speed, rows, a, e, se - sa, ARC_FIT_SHARE * rules.tol[rows],
                                    rules.still_speed[rows])
        ok = miss <= 1.0
        keep = ok | (r == _FIT_ROUNDS) | (e - a <= 2.0 * rules.min_width[rows])
        if keep.all():
            parts.append((rows, a, sa, sf, uf, ok))
            break
        parts.append((rows[keep], a[keep], sa[keep], sf[:, keep], uf[:, keep], ok[keep]))
        cut = ~keep
        rows, a, e, sa, se = _split(speed, rows[cut], a[cut], e[cut], sa[cut], se[cut],
                                    _pieces(miss[cut]))
    if len(parts) == 1:  # every panel passed at once: already in order
        return FittedPanels(*parts[0])
    pr, pa = np.concatenate([q[0] for q in parts]), np.concatenate([q[1] for q in parts])
    order = panel_order(pr, pa)
    return FittedPanels(pr[order], pa[order], np.concatenate([q[2] for q in parts])[order],
                        np.concatenate([q[3] for q in parts], axis=1).take(order, axis=1),
                        np.concatenate([q[4] for q in parts], axis=1).take(order, axis=1),
                        np.concatenate([q[5] for q in parts])[order])


class PanelTable:
    """Fitted panels of one table, or of several side by side (`stack`), each table followed
    by a sentinel row at its end (s(u₁) = L and u(L) = u₁ exactly). Coefficients are kept
    absolute, by column (K, rows): s(u) = Σ s_cols[k, j] x^k, u(s) = Σ u_cols[k, j] t^k.
    Callers find the rows (a search over `u_start` with side='right' for s(u), over `s_start`
    with side='left' for u(s): the first u reaching s); the lookups are the same for one
    curve and for many objects."""

    _ROWS = ("u_start", "s_start", "u_end", "s_end", "s_snap", "inv_du", "inv_ds", "exact")

    def __init__(self, rows: dict[str, NDArray[Any]], s_cols: F64, u_cols: F64,
                 whole: tuple[PanelTable, int, int] | None = None) -> None:
        """A table from its per-row arrays (the names in _ROWS) and coefficient columns;
        `whole`: the stack this table is rows a:b of (see `parts`)."""
        self.u_start: F64 = rows["u_start"]
        self.s_start: F64 = rows["s_start"]
        self.u_end: F64 = rows["u_end"]
        self.s_end: F64 = rows["s_end"]
        self.s_snap: F64 = rows["s_snap"]
        self.inv_du: F64 = rows["inv_du"]
        self.inv_ds: F64 = rows["inv_ds"]
        self.exact: B = rows["exact"]
        self.s_cols, self.u_cols = s_cols, u_cols
        self.any_inexact = not bool(self.exact.all())
        self._whole = whole

    @property
    def length(self) -> float:
        """L: s at the table's end (the last table's, for a stack)."""
        return float(self.s_start[-1])

    @classmethod
    def of_tables(cls, f: FittedPanels, counts: I64, u1: F64, s1: F64) -> PanelTable:
        """Tables from their fitted panels `f` (table after table; table i has counts[i]
        panels and ends at u1[i], s1[i]), stacked, each followed by a sentinel row at its
        end; every step is per row, so a table's rows do not depend on the others."""
        n = f.a.size + counts.size
        last = np.cumsum(counts + 1) - 1  # each table's sentinel row
        panel = np.ones(n, dtype=bool)
        panel[last] = False
        r: dict[str, NDArray[Any]] = {name: np.zeros(n) for name in ("u_start", "s_start",
                                                                      "inv_du", "inv_ds")}
        u, s = r["u_start"], r["s_start"]
        u[panel], u[last] = f.a, u1
        s[panel], s[last] = f.sa, s1
        r["u_end"], r["s_end"] = np.append(u[1:], 0.0), np.append(s[1:], 0.0)
        r["u_end"][last], r["s_end"][last] = u1, s1
        du, ds = (r["u_end"] - u)[panel], (r["s_end"] - s)[panel]
        # where u(s) snaps to the panel's end: s at its end, never on a flat panel (there
        # the first u reaching s is the start)
        r["s_snap"] = np.where(r["s_end"] > s, r["s_end"], np.inf)
        r["inv_du"][panel], r["inv_ds"][panel] = _inverse(du, du > 0.0), _inverse(ds, ds > 0.0)
        r["exact"] = np.ones(n, dtype=bool)
        r["exact"][panel] = f.exact
        s_cols, u_cols = np.zeros((FIT_DEGREE + 1, n)), np.zeros((FIT_DEGREE + 1, n))
        s_cols[:, panel], u_cols[:, panel] = f.s_frac * ds, f.u_frac * du
        s_cols[0], u_cols[0] = s, u  # c₀: the panel's start (the sentinel's: L and u₁)
        return cls(r, s_cols, u_cols)

    def parts(self, counts: I64) -> list[PanelTable]:
        """The tables of a stack from `of_tables` (counts: their panels), each a view of
        its rows; `stack` of all of them, in order, is this table again (no copy)."""
        if counts.size == 1:
            return [self]
        ends = np.cumsum(counts + 1).tolist()
        return [PanelTable({name: getattr(self, name)[a:b] for name in self._ROWS},
                           self.s_cols[:, a:b], self.u_cols[:, a:b], (self, a, b))
                for a, b in zip([0, *ends[:-1]], ends, strict=True)]

    @classmethod
    def stack(cls, tables: list[PanelTable]) -> PanelTable:
        """Several tables' rows one after another (one table: itself; all the `parts` of
        one stack, in order: that stack; neither is a copy)."""
        if len(tables) == 1:
            return tables[0]
        whole = tables[0]._whole
        if whole is not None and _covers(whole[0], tables):
            return whole[0]
        return cls({name: np.concatenate([getattr(t, name) for t in tables])
                    for name in cls._ROWS},
                   np.hstack([t.s_cols for t in tables]), np.hstack([t.u_cols for t in tables]))

    def s(self, speed: SpeedFn, rows: I64, u: F64) -> F64:
        """s at u inside panels `rows` (the panel's fit; the quadrature where it is inexact)."""
        x = (u - self.u_start[rows]) * self.inv_du[rows]
        # never past the panel's end (a fit's rounding must not break s's order there)
        out = np.minimum(horner_rows(self.s_cols, rows, x), self.s_end[rows])
        if self.any_inexact:
            bad = np.flatnonzero(~self.exact[rows])
            if bad.size:
                r = rows[bad]
                part = partial_lengths(speed, r, self.u_start[r], u[bad])[0]
                out[bad] = np.minimum(self.s_start[r] + part, self.s_end[r])
        return out

    def u(self, speed: SpeedFn, rows: I64, s: F64, tol: F64) -> F64:
        """u at s inside panels `rows` (the fit; Newton from it where the fit is inexact,
        to |s(u) − s| <= tol per sample)."""
        t = np.minimum((s - self.s_start[rows]) * self.inv_ds[rows], 1.0)
        end = self.u_end[rows]
        out = np.minimum(horner_rows(self.u_cols, rows, t), end)  # u's order kept, as s's
        out = np.where(s >= self.s_snap[rows], end, out)
        if self.any_inexact:
            bad = np.flatnonzero(~self.exact[rows])
            if bad.size:
                r = rows[bad]
                out[bad] = invert_lengths(speed, r, s[bad], self.u_start[r], self.u_end[r],
                                          self.s_start[r], out[bad], tol[bad])
        return out


def _covers(whole: PanelTable, tables: list[PanelTable]) -> bool:
    """Whether `tables` are the parts of `whole`, in order, end to end."""
    at = 0
    for t in tables:
        w = t._whole
        if w is None or w[0] is not whole or w[1] != at:
            return False
        at = w[2]
    return at == whole.u_start.size
