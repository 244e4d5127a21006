"""Shared test configuration: hypothesis profiles (repeatable in CI, no wall-clock deadlines)."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

pytest_plugins = ["glsupport"]

settings.register_profile(
    "ci",
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev",
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))
