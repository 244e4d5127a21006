"""The documents a fresh clone needs are in it, and say what the set-up needs."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _ci_apt_packages() -> list[str]:
    text = (ROOT / ".ci" / "run").read_text()
    (loop,) = re.findall(r"for pkg in ([^;]+); do", text)
    return ["xvfb", "xdotool", *loop.split()]


def test_every_linked_document_is_inside_the_repository() -> None:
    for doc in (ROOT / "README.md", ROOT / "docs" / "INTERFACES.md"):
        text = doc.read_text(encoding="utf-8")
        assert "../shared" not in text, doc
        assert "DESIGN.md" in text
    assert (ROOT / "docs" / "DESIGN.md").is_file()
    assert "[`DESIGN.md`](DESIGN.md)" in (ROOT / "docs" / "INTERFACES.md").read_text()
    design = (ROOT / "docs" / "DESIGN.md").read_text(encoding="utf-8")
    for convention in ("phantom", "(x, y, z, w)", "Channels and glTF"):
        assert convention in design


def test_the_readme_says_what_a_fresh_machine_needs() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    setup = readme[readme.index("## Set-up"):readme.index("## What it computes")]
    assert "Python ≥ 3.11" in setup
    assert "python3 -m venv .venv" in setup
    apt = re.search(r"apt-get install -y ([^\n]+)", setup)
    assert apt and sorted(apt.group(1).split()) == sorted(_ci_apt_packages())
    assert "Without a display" in setup and "exits 2" in setup
    assert 'no display: use "inbetween render" for offscreen capture' in setup
