"""Named tolerances of the editor (to fold into anim/tolerances.py when that module lands)."""

from __future__ import annotations

# Two Bézier handles count as collinear through their key when sin(angle) is below this.
HANDLE_COLLINEAR_SINE = 1e-6
# A new key closer than this (in curve parameter u) to an existing key is refused.
INSERT_MIN_DU = 1e-6
# Samples per curve segment when measuring how far an insertion moved the curve.
DEVIATION_SAMPLES = 64
# Gauss-Newton steps refining a nearest point on a curve (from its polyline guess).
NEAREST_NEWTON_STEPS = 4
