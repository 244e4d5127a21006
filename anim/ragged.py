"""Ragged tables: one sorted 1-D table per object, concatenated, searched all at once.

Key times, segment breaks and arc-length panels of many objects live in one flat array
(memory O(total entries), never O(objects × longest table)). `RaggedTable.search` answers
`np.searchsorted(table_o, x, side)` for many (object, value) pairs with one global binary
search on shifted copies plus an exact correction on the unshifted values, so the answer is
the same bit for bit whichever other objects share the table. When every row is short
(< 128 entries: key times, segment breaks and arc-length panels of typical objects) a
+inf-padded copy is searched instead by a branchless binary search, a few gathers per pair.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

F64 = NDArray[np.float64]
I64 = NDArray[np.intp]

__all__ = ["RaggedTable", "sorted_distinct"]

_PAD_MAX_WIDTH = 128  # rows up to 127 entries are searched in a padded copy
# Up to this many (pair × padded entry) comparisons a search compares each value with its
# whole padded row and counts (three numpy calls); beyond, the binary search's log2 W
# passes over the pairs cost less. Both count exactly, so the answer is the same.
_COUNT_MAX = 8192


def sorted_distinct(x: ArrayLike) -> tuple[F64, I64]:
    """The sorted distinct values of x and how often each occurs: np.unique(x,
    return_counts=True) without its first call's import of numpy.ma (~10–20 ms of a
    first frame)."""
    v = np.sort(np.asarray(x, dtype=np.float64).reshape(-1))
    starts = np.flatnonzero(np.concatenate([[True], v[1:] > v[:-1]]))
    return v[starts], np.diff(np.append(starts, v.size)).astype(np.intp)


class RaggedTable:
    """Sorted rows of different lengths: `values` flat, row o at off[o] : off[o] + n[o]."""

    def __init__(self, rows: Sequence[ArrayLike]) -> None:
        arrs = [np.asarray(r, dtype=np.float64).reshape(-1) for r in rows]
        self._setup(np.concatenate(arrs) if arrs else np.zeros(0),
                    np.array([a.size for a in arrs], dtype=np.intp))

    @classmethod
    def from_flat(cls, values: F64, n: ArrayLike) -> RaggedTable:
        """The table whose rows are values cut into runs of n[o] entries (no copy of the rows
        one by one: for tables of many short rows)."""
        out = cls.__new__(cls)
        out._setup(np.asarray(values, dtype=np.float64), np.asarray(n, dtype=np.intp))
        return out

    def _setup(self, values: F64, n: I64) -> None:
        if n.size == 0 or np.any(n <= 0) or int(n.sum()) != values.size:
            raise ValueError("RaggedTable needs at least one non-empty row")
        self.n = n
        self.off = np.concatenate([[0], np.cumsum(self.n)[:-1]]).astype(np.intp)
        self.values = values
        self.lo = values[self.off]
        self.hi = values[self.off + self.n - 1]
        # Row o is shifted to start where row o − 1 ended, plus one, so shifted rows increase.
        width = self.hi - self.lo
        start = np.concatenate([[0.0], np.cumsum(width + 1.0)[:-1]])
        self.shift = start - self.lo
        self._shifted = self.values + np.repeat(self.shift, self.n)
        self._padded = self._pad_rows()

    def _pad_rows(self) -> tuple[F64, int] | None:
        """Rows padded with +inf to one power-of-two width W, flat (O·W,), when every row is
        short (then a branchless binary search of log2 W gathers beats a global search)."""
        width = 1 << int(self.n.max()).bit_length()  # > n: every row ends in +inf
        if self.n.shape[0] == 1 or width > _PAD_MAX_WIDTH:
            return None
        pad = np.full((self.n.shape[0], width), np.inf)
        pad[np.repeat(np.arange(self.n.shape[0]), self.n),
            np.arange(self.values.size) - np.repeat(self.off, self.n)] = self.values
        return pad.reshape(-1), width

    @cached_property
    def steps(self) -> F64:
        """values[i + 1] − values[i] of each flat entry (a row's last entry: the step into the
        next row, or +inf), subtracted once for the per-frame interval lookups."""
        return np.append(np.diff(self.values), np.inf)

    def row(self, o: int) -> F64:
        """Row o (a view)."""
        a = int(self.off[o])
        return self.values[a : a + int(self.n[o])]

    def gather(self, oi: I64, j: I64) -> F64:
        """values of row oi at local index j (no bounds check beyond the flat array)."""
        return self.values[self.off[oi] + j]

    def search(self, oi: I64, x: F64, side: str = "right") -> I64:
        """Local np.searchsorted(row_oi, x, side) for each pair, exactly."""
        if self.n.shape[0] == 1:  # one row: no shifting needed
            return self.values.searchsorted(x, side=side)  # type: ignore[call-overload]
        if self._padded is not None:
            return self._search_padded(oi, x, side)
        lo, hi = self.lo[oi], self.hi[oi]
        xs = np.minimum(np.maximum(x, lo), hi) + self.shift[oi]
        off = self.off[oi]
        n = self.n[oi]
        j = np.searchsorted(self._shifted, xs, side=side) - off  # type: ignore[call-overload]
        j = np.where(x < lo, 0, np.where(x > hi, n, np.minimum(np.maximum(j, 0), n)))
        v = self.values
        last = v.size - 1
        # Adding the same shift rounds monotonically (a <= b ⇒ fl(a + c) <= fl(b + c)), so
        # the shifted search can only count a few values that tie with x after rounding:
        # 'right' may land past them (step down), 'left' before them (step up).
        if side == "right":
            while True:
                down = (j > 0) & (v[np.maximum(off + j - 1, 0)] > x)
                if not down.any():
                    return j.astype(np.intp)
                j = j - down
        while True:
            up = (j < n) & (v[np.minimum(off + j, last)] < x)
            if not up.any():
                return j.astype(np.intp)
            j = j + up

    def _search_padded(self, oi: I64, x: F64, side: str) -> I64:
        """`search` in the padded rows: for few pairs the count of row entries <= x
        ('right') or < x ('left'); else pos walks down the powers of two, stepping past
        such entries (exact, O(log W) per pair)."""
        assert self._padded is not None
        flat, width = self._padded
        if oi.shape[0] * width <= _COUNT_MAX:  # count the entries passed, row by row
            rows = flat.reshape(-1, width).take(oi, axis=0)
            passed = (rows <= x[:, None]) if side == "right" else (rows < x[:, None])
            return passed.sum(axis=1, dtype=np.intp)
        base = oi * width - 1
        pos = base.copy()  # index of the last entry known to be passed
        step = width >> 1
        while step:
            here = flat[pos + step]
            go = (here <= x) if side == "right" else (here < x)
            pos += go * step
            step >>= 1
        return pos - base  # intp: oi is intp, and so is bool · int
