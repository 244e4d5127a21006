"""One exception family for everything `viewer` rejects (its own, not anim's).

The `inbetween` command line catches `anim.errors.AnimError` and `ViewerError` separately,
each as one line with exit status 2; neither family needs to pretend to be the other.
A ViewerError is a ValueError, so callers may catch either.
"""

from __future__ import annotations

__all__ = ["ViewerError"]


class ViewerError(ValueError):
    """Base of all input errors raised by `viewer` (options, capture, clock, display)."""
