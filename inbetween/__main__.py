"""`python -m inbetween` is the `inbetween` command line."""

from __future__ import annotations

import sys

from inbetween.cli import main

if __name__ == "__main__":
    sys.exit(main())
