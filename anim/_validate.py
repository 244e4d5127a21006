"""Shared input checks for `anim`: user input -> clean float64 arrays, or one clear error.

Every checker takes the error class to raise (a subclass of `AnimError`) and a `what` label that
names the input in the message, so a scene loader, a track or a curve can all reuse them and still
say *which* thing is wrong and what would be accepted.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from anim.errors import AnimError, CurveError

__all__ = [
    "as_bool",
    "as_finite_array",
    "as_points",
    "as_positive_array",
    "as_real",
    "check_options",
    "did_you_mean",
]


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """Return ' (did you mean 'x'?)' for the closest choice, or '' when nothing is close."""
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.5)
    return f" (did you mean {close[0]!r}?)" if close else ""


def unknown_field(table: Iterable[str], allowed: Sequence[str], what: str) -> str | None:
    """The message for the first field of `table` not in `allowed` (did-you-mean), or None."""
    for name in table:
        if name not in allowed:
            hint = difflib.get_close_matches(str(name), allowed, n=1, cutoff=0.6)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
            return f"unknown {what} field {name!r}{extra} (known: {', '.join(allowed)})"
    return None


def _as_float_array(value: Any, what: str, error: type[AnimError]) -> NDArray[np.float64]:
    """np.asarray(value, float64) with a readable message for ragged or non-numeric input."""
    if isinstance(value, str | bytes):
        raise error(f"{what} must be numbers, got the string {value!r}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise error(
            f"{what} must be an array of numbers (a list of equal-length rows), "
            f"got {type(value).__name__}: {exc}"
        ) from None
    return arr


def _check_finite(arr: NDArray[np.float64], what: str, error: type[AnimError]) -> None:
    """Raise naming the first NaN/inf entry (row index for 2-D input)."""
    if arr.size and not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        if arr.ndim == 2:
            where = f" in row {int(bad[0])} (value {arr[tuple(bad)]})"
        elif arr.ndim == 1:
            where = f" at index {bad[0]}"
        else:  # 3-D and up: the full index; a 0-d scalar has none to name
            where = f" at index {tuple(int(i) for i in bad)}" if arr.ndim else ""
        raise error(f"{what} must be finite numbers, found NaN or inf{where}")


def _finite_copy(
    arr: NDArray[np.float64], what: str, error: type[AnimError]
) -> NDArray[np.float64]:
    """`arr` checked finite, as a fresh C-ordered float64 copy the caller may keep."""
    _check_finite(arr, what, error)
    return np.array(arr, dtype=np.float64, order="C", copy=True)


def as_points(
    value: ArrayLike, what: str = "keys", *, error: type[AnimError] = CurveError
) -> NDArray[np.float64]:
    """Return `value` as a fresh finite float64 array of shape (N, D), N >= 1, D >= 1."""
    arr = _as_float_array(value, what, error)
    if arr.ndim != 2:
        raise error(
            f"{what} must be a 2-D array of shape (N, D), one row per point; got shape {arr.shape}"
        )
    n, d = arr.shape
    if d < 1:
        raise error(f"{what} must have at least one coordinate per point, got shape {arr.shape}")
    if n < 1:
        raise error(f"{what} needs at least 1 points, got {n}")
    return _finite_copy(arr, what, error)


def as_finite_array(
    value: ArrayLike,
    what: str,
    *,
    error: type[AnimError] = CurveError,
    shape: tuple[int | None, ...] | None = None,
) -> NDArray[np.float64]:
    """Return a fresh finite float64 array; a None entry in `shape` accepts any length."""
    arr = _as_float_array(value, what, error)
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            want is None or want == got for want, got in zip(shape, arr.shape, strict=True)
        )
        if not ok:
            expected = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
            if len(shape) == 1:
                expected = expected[:-1] + ",)"
            raise error(f"{what} must have shape {expected}, got {arr.shape}")
    return _finite_copy(arr, what, error)


def as_positive_array(
    value: ArrayLike,
    what: str,
    *,
    error: type[AnimError] = CurveError,
    shape: tuple[int | None, ...] | None = None,
) -> NDArray[np.float64]:
    """Like `as_finite_array`, and every entry must be > 0 (weights, durations)."""
    arr = as_finite_array(value, what, error=error, shape=shape)
    if arr.size and not (arr > 0).all():
        i = int(np.argmax(~(arr.ravel() > 0)))
        raise error(f"{what} must all be > 0, entry {i} is {arr.ravel()[i]}")
    return arr


def as_real(
    value: Any,
    what: str,
    *,
    error: type[AnimError] = CurveError,
    low: float | None = None,
    high: float | None = None,
) -> float:
    """Return a finite Python float in [low, high] (bounds inclusive, None = unbounded)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise error(f"{what} must be a number, got {value!r}")
    x = float(value)
    if not np.isfinite(x):
        raise error(f"{what} must be a finite number, got {x}")
    if (low is not None and x < low) or (high is not None and x > high):
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        raise error(f"{what} must be in [{lo}, {hi}], got {x:g}")
    return x


def as_bool(value: Any, what: str, *, error: type[AnimError] = CurveError) -> bool:
    """Accept real booleans only (a string 'false' is truthy, so it is refused)."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise error(f"{what} must be true or false, got {value!r}")


def check_options(
    given: dict[str, Any],
    accepted: Iterable[str],
    owner: str,
    *,
    error: type[AnimError] = CurveError,
) -> None:
    """Raise for the first option name not in `accepted`, suggesting the closest one."""
    names = list(accepted)
    for key in given:
        if key not in names:
            listed = ", ".join(names) if names else "none"
            raise error(
                f"unknown option {key!r} for {owner}{did_you_mean(key, names)}; accepted: {listed}"
            )
