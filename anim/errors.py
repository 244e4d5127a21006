"""One exception family for everything `anim` rejects.

Every message is meant for the person who wrote the input: it says what is wrong and,
where it can, where (object, key, option) and what would be accepted instead.
"""

from __future__ import annotations


class AnimError(ValueError):
    """Base of all input errors raised by `anim` (a ValueError, so callers may catch either)."""


class CurveError(AnimError):
    """Bad keys, options or parameters for a curve family."""


class ArcLengthError(AnimError):
    """Bad arguments to an arc-length table or lookup."""


class EasingError(AnimError):
    """Unknown easing name or parameters out of range."""


class QuaternionError(AnimError):
    """Zero, non-finite or mis-shaped quaternions, unknown Euler orders."""


class TrackError(AnimError):
    """Bad key times, timing modes, orientation or loop settings of a track."""


class SceneError(AnimError):
    """A scene file that cannot be used; the message names file, object, key and problem."""
