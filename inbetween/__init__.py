"""The `inbetween` application: one command line over `anim` (data) and `viewer` (pictures).

A thin top layer: `anim` and `viewer` never import it. See `inbetween.cli`.
"""

from __future__ import annotations

from anim import __version__

__all__ = ["__version__"]
