"""Named tolerances, each defined once and used wherever that comparison is made."""

from __future__ import annotations

__all__ = ["JOINT_MATCH", "KEY_ON_FRAME"]

KEY_ON_FRAME = 1e-9
"""A key time sits on frame n when |t·fps − n| ≤ KEY_ON_FRAME · max(1, t·fps) (rounding only)."""

JOINT_MATCH = 1e-9
"""Two one-sided derivatives at a curve joint are equal (C1) / parallel (G1) when they differ
by at most JOINT_MATCH times the larger one (relative: handles in any units)."""
