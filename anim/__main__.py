"""`python -m anim` is the `inbetween` command line."""

from __future__ import annotations

import sys

from anim.cli import main

if __name__ == "__main__":
    sys.exit(main())
