"""Pytest plugin for the real-window tests: the DISPLAY fixture every window test module uses.

Without Xvfb / xdotool the tests are skipped locally and fail when CI is set
(`.ci/run` installs both)."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator

import pytest
from xvfb import Xvfb

CI = bool(os.environ.get("CI"))


def require_tool(tool: str) -> None:
    """Skip (locally) or fail (in CI) when a command the window tests need is missing."""
    if shutil.which(tool) is None:
        if CI:
            pytest.fail(f"{tool} is required for the window tests in CI (.ci/run installs it)")
        pytest.skip(f"{tool} is not installed")


@pytest.fixture(scope="module")
def display() -> Iterator[str]:
    """A DISPLAY to open windows on: the one set, else a private Xvfb for this module."""
    require_tool("xdotool")
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    require_tool("Xvfb")
    with Xvfb() as name:
        yield name
