"""Named tolerances and size limits of the glTF importer and exporter (one place each).

At integration these may move into `anim/tolerances.py`; the names stay.
"""

from __future__ import annotations

# A stored rotation may be off unit length by this much (float32 round-off of real files is
# ~1e-7; exporters that write 6 digits reach ~1e-6). Larger is a broken file, not noise.
UNIT_QUATERNION_TOLERANCE = 1e-3
# Normalized integer rotations are quantised: allow a few quantisation steps on top.
QUANTISED_ROTATION_STEPS = 3.0

# A .gltf/.glb and each buffer it names are refused beyond these sizes (bytes).
MAX_GLTF_BYTES = 512_000_000
MAX_JSON_BYTES = 64_000_000

# Export: baked channels are sampled at every frame and every key time; the one-sided
# difference step (seconds) for velocities is at most this, and at most a quarter of the
# gap to the next sample, so a stencil never straddles a key (where velocity may jump).
DERIVATIVE_STEP = 1e-4
# Two sample times closer than this are the same time (frame times that fall on keys).
SAME_TIME = 1e-9
# Baked channels also get a sample this long (seconds) before every key and loop seam, so a
# jump where a loop wraps stays inside this short window instead of a whole frame; at large
# times at least FLOAT32_GAP × t, so float32 storage still tells the two samples apart.
SEAM_GAP = 1e-4
FLOAT32_GAP = 64 * 2.0**-23
# Baking refines a sample interval while its cubic misses the scene at the midpoint by more
# than this (export promises 1e-3 between samples), halving at most MAX_REFINE_ROUNDS times.
BAKE_TOLERANCE = 1e-4
MAX_REFINE_ROUNDS = 12
