"""Argument parsers and the stand-alone entry shared by `inbetween view` and `inbetween render`.

GL-free and import-light. Each parser takes the text the user typed and returns the value,
or raises one `ArgumentError` (a ViewerError) naming the option, what was given and what
would be accepted. `argparse_type` turns a parser into an argparse `type=` (argparse then
prints `argument --size: ...` and exits 2); `standalone_main` is the `python -m` entry
both CLIs had written out by hand.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Callable, Sequence
from typing import TypeVar

from anim.errors import AnimError
from viewer.errors import ViewerError

__all__ = [
    "MAX_SIZE",
    "MIN_SIZE",
    "ArgumentError",
    "argparse_type",
    "parse_positive_int",
    "parse_seconds",
    "parse_size",
    "standalone_main",
]

T = TypeVar("T")

MIN_SIZE = 16
"""Smallest picture side `view` and `render` accept (a HUD line needs some room)."""
MAX_SIZE = 16384
"""Largest side (a common GL texture limit)."""

_SIZE = re.compile(r"^\s*(\d+)\s*[xX×]\s*(\d+)\s*$")


class ArgumentError(ViewerError):
    """A command-line value that cannot be used (the message says what would do)."""


def _refuse(
    option: str | None, text: str, what: str, error: type[ViewerError] = ArgumentError
) -> ViewerError:
    """The one exception for a bad value: "--size 'big': expected ..." (or "..., got 'big'")."""
    return error(f"{option} {text!r}: {what}" if option else f"{what}, got {text!r}")


def parse_size(
    text: str,
    *,
    option: str | None = "--size",
    smallest: int = 1,
    largest: int | None = None,
    error: type[ViewerError] = ArgumentError,
) -> tuple[int, int]:
    """Parse "1280x720" (also "1280 X 720", "1280×720") → (1280, 720).

    Both sides at least `smallest` and, if given, at most `largest`; `error` is the
    ViewerError subclass to raise (render raises its CaptureError).
    """
    match = _SIZE.match(text)
    if not match:
        raise _refuse(option, text, "expected WIDTHxHEIGHT in pixels, e.g. 1280x720", error)
    width, height = int(match[1]), int(match[2])
    if min(width, height) < smallest or (largest is not None and max(width, height) > largest):
        span = (
            f"{smallest}x{smallest} to {largest}x{largest}"
            if largest is not None
            else f"at least {smallest}x{smallest}"
        )
        raise _refuse(option, text, f"size must be {span}", error)
    return width, height


def parse_seconds(text: str, *, option: str | None = None) -> float:
    """A finite time in seconds, >= 0 ("2", "12.5")."""
    try:
        value = float(text)
    except ValueError:
        raise _refuse(option, text, "expected seconds (a number)") from None
    if not math.isfinite(value) or value < 0:
        raise _refuse(option, text, "expected seconds >= 0")
    return value


def parse_positive_int(text: str, *, option: str | None = None) -> int:
    """A whole number >= 1 ("3")."""
    try:
        value = int(text)
    except ValueError:
        raise _refuse(option, text, "expected a whole number") from None
    if value < 1:
        raise _refuse(option, text, "expected a number >= 1")
    return value


def argparse_type(parse: Callable[[str], T], name: str) -> Callable[[str], T]:
    """`parse` as an argparse `type=`: its ViewerError becomes argparse's usage error.

    (argparse shows an ArgumentTypeError's own message; for any other ValueError, which
    ViewerError is, it would print only "invalid <name> value".) `name` is what argparse
    calls the type in its messages.
    """

    def convert(text: str) -> T:
        try:
            return parse(text)
        except ViewerError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    convert.__name__ = name
    return convert


def standalone_main(
    prog: str,
    description: str | None,
    add_arguments: Callable[[argparse.ArgumentParser], None],
    run: Callable[[argparse.Namespace], int],
    argv: Sequence[str] | None,
    *,
    error_prefix: str,
) -> int:
    """Parse `argv`, run, and print an anim or viewer error as one line with exit 2 (as
    `inbetween` does).

    For a subcommand run on its own (`python -m viewer.view_cli`, which the window tests
    use); usage errors exit 2 through argparse.
    """
    parser = argparse.ArgumentParser(prog=prog, description=description)
    add_arguments(parser)
    args = parser.parse_args(None if argv is None else list(argv))
    try:
        return run(args)
    except (AnimError, ViewerError) as err:
        print(f"{error_prefix}{err}", file=sys.stderr)
        return 2
