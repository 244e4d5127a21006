"""The `inbetween` console script: check, info and sample scenes; view and render them.

`check`, `info` and `sample` come from `anim.commands` (pure numpy). `view` and `render`
live in `viewer.view_cli` / `viewer.render_cli` (each exposes `add_arguments(parser)` and
`run(args) -> int`); they are imported only when named, so `check` never loads moderngl or
glfw. `inbetween` with no arguments opens the default (lecture) scene in the window.

Exit codes: 0 ok, 2 bad input or usage, 1 internal error, 130 interrupted. An error is one
line on stderr (`--debug` adds the traceback); so is every other message that is not a
command's output, through `logging`.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
import traceback
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

from anim import __version__
from anim.commands import add_commands
from anim.errors import AnimError
from viewer.errors import ViewerError

PROG = "inbetween"
VIEWER_COMMANDS = {
    "view": ("viewer.view_cli", "open a scene in the interactive window (default command)"),
    "render": ("viewer.render_cli", "render frames offscreen to PNG, GIF or MP4"),
}
DASH_VALUE_OPTIONS = ("--frames", "--at")
"""Options whose value may start with '-' (a negative frame or time)."""
LOGGERS = ("anim", "viewer", "inbetween")
"""Loggers whose messages the command line prints on stderr as `inbetween: message`."""
log = logging.getLogger(__name__)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of usage + message."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        raise SystemExit(2)


class _MissingViewer(Exception):
    """A viewer command whose module cannot be imported (exit 1)."""


class _StderrHandler(logging.StreamHandler):
    """Writes to whatever sys.stderr is at the time (tests swap it)."""

    def emit(self, record: logging.LogRecord) -> None:
        self.setStream(sys.stderr)
        super().emit(record)


def _viewer_module(name: str) -> ModuleType:
    module, _ = VIEWER_COMMANDS[name]
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is not None and (module == exc.name or module.startswith(exc.name + ".")):
            raise _MissingViewer(f"the {name!r} command needs {module}, which is not "
                                 "installed") from None
        raise


def _first_command(argv: Sequence[str]) -> str | None:
    return next((a for a in argv if not a.startswith("-")), None)


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The full parser; viewer subcommands get their real arguments only when named."""
    common = _Parser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback on errors")
    p = _Parser(prog=PROG, description="inbetween: keyframe animation — splines, arc length, "
                "easing and quaternions. With no command: view the lecture scene.",
                parents=[common])
    p.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    add_commands(sub, common)
    wanted = _first_command(argv)
    for name, (_module, help_text) in VIEWER_COMMANDS.items():
        v = sub.add_parser(name, parents=[common], help=help_text, description=help_text)
        if name == wanted:
            mod = _viewer_module(name)
            mod.add_arguments(v)
            v.set_defaults(func=mod.run)
        else:
            v.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
            v.set_defaults(func=None)
    return p


def attach_dash_values(argv: Sequence[str]) -> list[str]:
    """`--frames -5:2` → `--frames=-5:2` (also `--at`): argparse would take a value that
    starts with '-' for an option and say "expected one argument" instead of letting the
    option's own check name what is wrong with it."""
    out: list[str] = []
    for arg in argv:
        if out and out[-1] in DASH_VALUE_OPTIONS and arg.startswith("-") and arg != "--":
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def _run(argv: list[str]) -> int:
    argv = attach_dash_values(argv) if argv else ["view"]
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    if args.command == "view" and getattr(args, "scene", None) is None:
        from anim.scene import DEFAULT_SCENE

        args.scene = str(DEFAULT_SCENE)
    return int(args.func(args))


def _start_logging() -> logging.Handler:
    handler = _StderrHandler()
    handler.setFormatter(logging.Formatter(f"{PROG}: %(message)s"))
    for name in LOGGERS:
        logger = logging.getLogger(name)
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
    return handler


def _stop_logging(handler: logging.Handler) -> None:
    for name in LOGGERS:
        logging.getLogger(name).removeHandler(handler)


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point; returns the exit code (see module docstring)."""
    args = list(sys.argv[1:] if argv is None else argv)
    handler = _start_logging()
    try:
        return _guarded(args)
    finally:
        _stop_logging(handler)


def _guarded(args: list[str]) -> int:
    """Run, turning each error family into its one line and exit code."""
    debug = "--debug" in args
    try:
        return _run(args)
    except SystemExit as exc:
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else 2)
    except KeyboardInterrupt:
        log.error("interrupted")
        return 130
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except AnimError as exc:  # bad scene, curve, option ... (anim's family)
        return _input_error(exc, debug)
    except ViewerError as exc:  # bad capture, window, clock option (viewer's family)
        return _input_error(exc, debug)
    except _MissingViewer as exc:
        log.error("%s", exc)
        return 1
    except Exception as exc:  # an internal error: say so in one line unless --debug
        if debug:
            traceback.print_exc()
        log.error("internal error: %s: %s (run with --debug for the traceback)",
                  type(exc).__name__, exc)
        return 1


def _input_error(exc: Exception, debug: bool) -> int:
    if debug:
        traceback.print_exc()
    log.error("%s", exc)
    return 2


def _silence_stdout() -> None:
    """After a closed pipe (e.g. `| head`), stop Python complaining at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:
        pass
