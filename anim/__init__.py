"""inbetween's interpolation core: curves, arc length, easing, quaternions, tracks, scenes.

Pure numpy (pyrr for a few conversions); no GL imports, usable as a library on its own.
"""

from __future__ import annotations

from anim.errors import (
    AnimError,
    ArcLengthError,
    CurveError,
    EasingError,
    QuaternionError,
    SceneError,
    TrackError,
)

__all__ = [
    "AnimError",
    "ArcLengthError",
    "CurveError",
    "EasingError",
    "QuaternionError",
    "SceneError",
    "TrackError",
]
__version__ = "0.1.0"
