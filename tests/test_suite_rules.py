"""Rules the test suite holds itself to: nothing of this project is skipped for being
missing (a rename must fail, not skip), and the default hypothesis profile is repeatable."""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import settings

TESTS = Path(__file__).resolve().parent
HIDING = re.compile(r"importorskip|not there yet|not available yet")


def test_no_test_hides_a_missing_module_behind_a_skip() -> None:
    others = [p for p in sorted(TESTS.glob("*.py")) if p.name != Path(__file__).name]
    offenders = [f"{p.name}:{n}" for p in others
                 for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
                 if HIDING.search(line)]
    assert offenders == []


def test_the_default_profile_is_derandomised_and_the_random_one_has_a_fixed_count() -> None:
    import conftest

    if conftest.PROFILE == conftest.DEFAULT_PROFILE:
        assert settings.default.derandomize
    random = settings.get_profile(conftest.RANDOM_PROFILE)
    assert not random.derandomize and random.max_examples == conftest.RANDOM_EXAMPLES
    ci = (TESTS.parent / ".ci" / "run").read_text()
    assert "\npython3 -m pytest -q\n" in ci  # the README's command, as is
    assert f"HYPOTHESIS_PROFILE={conftest.RANDOM_PROFILE} python3 -m pytest" in ci
