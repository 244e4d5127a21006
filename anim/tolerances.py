"""Named tolerances, each defined once and used wherever that comparison is made."""

from __future__ import annotations

__all__ = [
    "ARC_FIT_SHARE",
    "DEVIATION_SAMPLES",
    "HANDLE_COLLINEAR_SINE",
    "INSERT_MIN_DU",
    "JOINT_MATCH",
    "KEY_ON_FRAME",
    "NEAREST_NEWTON_STEPS",
]

ARC_FIT_SHARE = 1e-2
"""An arc-length panel answers s(u) and u(s) by its polynomial fits when both agree with the
8-point quadrature to ARC_FIT_SHARE of the table's tolerance (in s) at the check points
between the fit's nodes (anim.panels); otherwise the panel is halved and refitted."""

KEY_ON_FRAME = 1e-9
"""A key time sits on frame n when |t·fps − n| ≤ KEY_ON_FRAME · max(1, t·fps) (rounding only)."""

JOINT_MATCH = 1e-9
"""Two one-sided derivatives at a curve joint are equal (C1) / parallel (G1) when they differ
by at most JOINT_MATCH times the larger one (relative: handles in any units)."""

# The curve editor (anim.edit, anim.edit_insert).
HANDLE_COLLINEAR_SINE = 1e-6
"""Two Bézier handles count as collinear through their key when sin(angle) is below this."""

INSERT_MIN_DU = 1e-6
"""A new key closer than this (in curve parameter u) to an existing key is refused."""

DEVIATION_SAMPLES = 64
"""Samples per curve segment when measuring how far an insertion moved the curve."""

NEAREST_NEWTON_STEPS = 4
"""Gauss-Newton steps refining a nearest point on a curve (from its polyline guess)."""
