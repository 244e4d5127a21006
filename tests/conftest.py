"""Shared test configuration: hypothesis profiles (no wall-clock deadlines).

- "derandomized" (the default, also what the README's test command runs): the same
  examples on every run and every machine, so a green run stays green.
- "random" (`HYPOTHESIS_PROFILE=random`, the second pass of `.ci/run`): fresh random
  examples, a fixed number of them, and only the property (hypothesis) tests are run —
  the others already ran in the first pass. A failure prints the seed to reproduce it
  (`--hypothesis-seed=N`).
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

pytest_plugins = ["glsupport", "window_support"]

PROFILE_VARIABLE = "HYPOTHESIS_PROFILE"
DEFAULT_PROFILE = "derandomized"
RANDOM_PROFILE = "random"
EXAMPLES = 60
RANDOM_EXAMPLES = 100

settings.register_profile(
    DEFAULT_PROFILE,
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    RANDOM_PROFILE,
    max_examples=RANDOM_EXAMPLES,
    deadline=None,
    derandomize=False,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
PROFILE = os.environ.get(PROFILE_VARIABLE, DEFAULT_PROFILE)
settings.load_profile(PROFILE)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under the random profile, keep only the property tests."""
    if PROFILE != RANDOM_PROFILE:
        return
    keep, drop = [], []
    for item in items:
        is_property = getattr(getattr(item, "obj", None), "is_hypothesis_test", False)
        (keep if is_property else drop).append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep
