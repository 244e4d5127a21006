"""The `inbetween` command line: check, info and sample scenes; view and render them.

`check`, `info` and `sample` are pure `anim` (no GL). `view` and `render` live in
`viewer.view_cli` / `viewer.render_cli` (each exposes `add_arguments(parser)` and
`run(args) -> int`); they are imported only when asked for, so nothing here loads
moderngl or glfw unless a window or a capture is wanted. `inbetween` with no arguments
opens the default (lecture) scene in the window.

Exit codes: 0 ok, 2 bad input or usage, 1 internal error, 130 interrupted. Errors are one
line on stderr; `--debug` adds the traceback.
"""

from __future__ import annotations

import argparse
import csv
import importlib
import json
import math
import re
import sys
import traceback
from collections.abc import Iterator, Sequence
from types import ModuleType
from typing import Any, NoReturn, TextIO

import numpy as np

from anim import __version__
from anim.errors import AnimError
from anim.scene_schema import TIMINGS

PROG = "inbetween"
COLUMNS = ("frame", "t", "object", "x", "y", "z", "qx", "qy", "qz", "qw", "u", "s", "speed")
VIEWER_COMMANDS = {
    "view": ("viewer.view_cli", "open a scene in the interactive window (default command)"),
    "render": ("viewer.render_cli", "render frames offscreen to PNG, GIF or MP4"),
}
_FRAMES = re.compile(r"^\s*(-?\d*)\s*:\s*(-?\d*)\s*$")


class UsageError(AnimError):
    """Bad command-line arguments (exit code 2)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of usage + message."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        raise SystemExit(2)


# ----------------------------------------------------------------------------- commands


def cmd_check(args: argparse.Namespace) -> int:
    """Validate every scene; `ok` per good file, one error line per bad one."""
    from anim.scene import load_scene

    bad = 0
    for path in args.scenes:
        try:
            scene = load_scene(path)
        except AnimError as exc:
            bad += 1
            print(f"{PROG}: {exc}", file=sys.stderr)
            continue
        print(f"{path}: ok ({len(scene.objects)} object{'s' * (len(scene.objects) != 1)}, "
              f"{scene.frame_count} frames)")
    return 2 if bad else 0


def _family_rows(obj: Any) -> list[dict[str, Any]]:
    """Path length and continuity of this object's keys under every spline family."""
    from anim.curves import FAMILIES

    rows: list[dict[str, Any]] = []
    for fam in FAMILIES:
        try:
            alt = obj if fam == obj.family else obj.with_options(spline=fam)
        except AnimError as exc:
            rows.append({"family": fam, "error": str(exc)})
            continue
        rows.append({"family": fam, "length": alt.length, "continuity": alt.curve.continuity,
                     "interpolates": bool(alt.curve.interpolates),
                     "describe": alt.curve.describe()})
    return rows


def scene_info(scene: Any) -> dict[str, Any]:
    """Everything `info` prints, as plain data."""
    # The lecture's count: 60 s at 30 fps = 1800 frames, 6 of them keys, 1794 inbetweens
    # (keys at distinct frame numbers within 0..duration, the last key included).
    frame_of_key = (round(float(t) / o.rate * scene.fps) for o in scene.objects
                    for t in o.key_times)
    keyframes = {n for n in frame_of_key if 0 <= n <= scene.frame_count}
    objects = []
    for o in scene.objects:
        objects.append({
            "name": o.name,
            "spline": o.family,
            "curve": o.curve.describe(),
            "keys": len(o.key_times),
            "times": [float(t) for t in o.key_times],
            "timing": o.timing,
            "ease": o.ease,
            "orientation": o.orientation,
            "rotation": o.rotation,
            "loop": o.loop,
            "rate": o.rate,
            "length": o.length,
            "families": _family_rows(o),
        })
    return {
        "file": str(scene.path) if scene.path is not None else None,
        "title": scene.title,
        "duration": scene.duration,
        "fps": scene.fps,
        "frames": scene.frame_count,
        "key_frames": len(keyframes),
        "inbetweens": scene.frame_count - len(keyframes),
        "objects": objects,
    }


def cmd_info(args: argparse.Namespace) -> int:
    """Objects, keys and times, per-family length/continuity, duration and frame count."""
    from anim.scene import load_scene

    scene = load_scene(args.scene)
    info = scene_info(scene)
    if args.json:
        json.dump(info, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    out = sys.stdout
    out.write(f"{info['title']}\n  file: {info['file']}\n")
    out.write(f"  duration {info['duration']:g} s at {info['fps']:g} fps: {info['frames']} "
              f"frames ({info['key_frames']} on keys, {info['inbetweens']} inbetweens)\n")
    for o in info["objects"]:
        times = ", ".join(f"{t:g}" for t in o["times"])
        out.write(f"\nobject {o['name']!r}: {o['curve']}\n")
        out.write(f"  {o['keys']} keys at t = {times}\n")
        rot = f" ({o['rotation']})" if o["orientation"] == "keys" else ""
        out.write(f"  timing {o['timing']}, ease {o['ease']}, orientation {o['orientation']}"
                  f"{rot}, loop {o['loop']}, rate {o['rate']:g}\n")
        out.write(f"  path length {o['length']:.6g}\n")
        out.write(f"  {'family':<12} {'length':>12}  continuity  interpolates\n")
        for r in o["families"]:
            mark = "*" if r["family"] == o["spline"] else " "
            if "error" in r:
                out.write(f" {mark}{r['family']:<12} {'-':>12}  ({r['error']})\n")
            else:
                out.write(f" {mark}{r['family']:<12} {r['length']:>12.6g}  {r['continuity']:<10}"
                          f"  {'yes' if r['interpolates'] else 'no'}\n")
    return 0


def parse_frames(text: str | None, count: int) -> range:
    """'A:B' half-open (either end optional), or 'N' for one frame; checked against count."""
    if text is None:
        return range(count)
    s = text.strip()
    if re.fullmatch(r"\d+", s):
        a, b = int(s), int(s) + 1
    else:
        m = _FRAMES.match(s)
        if not m:
            raise UsageError(f"--frames {text!r}: expected A:B (frames A to B-1), A:, :B or N")
        a = int(m[1]) if m[1] not in ("", "-") else 0
        b = int(m[2]) if m[2] not in ("", "-") else count
    if not 0 <= a < b <= count:
        raise UsageError(f"--frames {text!r}: the scene has frames 0:{count}; "
                         f"need 0 <= A < B <= {count}")
    return range(a, b)


def sample_rows(scene: Any, frames: range, fps: float, objects: Sequence[str] | None = None,
                chunk: int = 2048) -> Iterator[list[Any]]:
    """Rows frame,t,object,x,y,z,qx,qy,qz,qw,u,s,speed — evaluated in batches of frames."""
    names = scene.names
    pick = list(range(len(names))) if not objects else [names.index(n) for n in objects]
    for start in range(frames.start, frames.stop, chunk):
        idx = np.arange(start, min(start + chunk, frames.stop))
        t = idx / fps
        r = scene.evaluate_many(t)
        for i, n in enumerate(idx):
            for o in pick:
                p, q = r.positions[i, o], r.quaternions[i, o]
                yield [int(n), float(t[i]), names[o], float(p[0]), float(p[1]), float(p[2]),
                       float(q[0]), float(q[1]), float(q[2]), float(q[3]),
                       float(r.u[i, o]), float(r.s[i, o]), float(r.speed[i, o])]


def cmd_sample(args: argparse.Namespace) -> int:
    """One row per frame and object: the inbetweens as data (CSV or JSON)."""
    from anim.scene import load_scene

    scene = load_scene(args.scene)
    changes: dict[str, Any] = {}
    if args.spline is not None:
        changes["spline"] = args.spline
    if args.timing is not None:
        changes["timing"] = args.timing
    if args.ease is not None:
        changes["ease"] = args.ease
    if changes:
        scene = scene.with_options(**changes)
    fps = scene.fps if args.fps is None else args.fps
    if not (math.isfinite(fps) and 0 < fps <= 1000):
        raise UsageError(f"--fps must be a number in (0, 1000], got {args.fps}")
    count = round(scene.duration * fps)
    frames = parse_frames(args.frames, count)
    if args.object:
        for n in args.object:
            if n not in scene.names:
                raise UsageError(f"--object {n!r}: no such object; objects: "
                                 f"{', '.join(scene.names)}")
    rows = sample_rows(scene, frames, fps, args.object)
    write_rows(rows, args.format, sys.stdout)
    return 0


def write_rows(rows: Iterator[list[Any]], fmt: str, out: TextIO) -> None:
    if fmt == "csv":
        w = csv.writer(out, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([repr(x) if isinstance(x, float) else x for x in r])
        return
    out.write("[\n")
    first = True
    for r in rows:
        out.write(("" if first else ",\n") + json.dumps(dict(zip(COLUMNS, r, strict=True))))
        first = False
    out.write("\n]\n")


# ----------------------------------------------------------------------------- parser


def _viewer_module(name: str) -> ModuleType:
    module, _ = VIEWER_COMMANDS[name]
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is not None and (module == exc.name or module.startswith(exc.name + ".")):
            raise _MissingViewer(f"the {name!r} command needs {module}, which is not "
                                 "installed in this checkout yet") from None
        raise


class _MissingViewer(Exception):
    pass


def _first_command(argv: Sequence[str]) -> str | None:
    for a in argv:
        if not a.startswith("-"):
            return a
    return None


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

    c = sub.add_parser("check", parents=[common], help="validate scene files",
                       description="Validate scenes: prints 'ok' per good file; errors on "
                       "stderr, exit 2 if any file is bad.")
    c.add_argument("scenes", nargs="+", metavar="SCENE", help="scene files (.toml or .json)")
    c.set_defaults(func=cmd_check)

    i = sub.add_parser("info", parents=[common], help="describe a scene",
                       description="Objects, key counts and times, path length and continuity "
                       "per spline family, duration and frame count.")
    i.add_argument("scene", metavar="SCENE")
    i.add_argument("--json", action="store_true", help="print the information as JSON")
    i.set_defaults(func=cmd_info)

    s = sub.add_parser("sample", parents=[common], help="print the inbetweens as CSV or JSON",
                       description="One row per frame and object: " + ",".join(COLUMNS)
                       + ". Frame n is at t = n / fps.")
    s.add_argument("scene", metavar="SCENE")
    s.add_argument("--fps", type=float, default=None, help="frame rate (default: the scene's)")
    s.add_argument("--frames", default=None, metavar="A:B",
                   help="half-open range of frame numbers (default: all); also A:, :B or N")
    s.add_argument("--spline", default=None, metavar="FAMILY",
                   help="override every object's spline family")
    s.add_argument("--timing", default=None, metavar="MODE",
                   help="override timing: " + ", ".join(TIMINGS))
    s.add_argument("--ease", default=None, metavar="NAME", help="override the easing")
    s.add_argument("--object", action="append", default=None, metavar="NAME",
                   help="only this object (repeatable)")
    s.add_argument("--format", choices=("csv", "json"), default="csv", help="output format")
    s.set_defaults(func=cmd_sample)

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


def _run(argv: list[str]) -> int:
    if not argv:
        argv = ["view"]
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    if args.command == "view" and getattr(args, "scene", None) is None:
        from anim.scene import DEFAULT_SCENE

        args.scene = str(DEFAULT_SCENE)
    result: int = args.func(args)
    return int(result)


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point; returns the exit code (see module docstring)."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args
    try:
        return _run(args)
    except SystemExit as exc:
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else 2)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except AnimError as exc:
        if debug:
            traceback.print_exc()
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 2
    except _MissingViewer as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # an internal error: say so in one line unless --debug
        if debug:
            traceback.print_exc()
        print(f"{PROG}: internal error: {type(exc).__name__}: {exc} "
              "(run with --debug for the traceback)", file=sys.stderr)
        return 1


def _silence_stdout() -> None:
    """After a closed pipe (e.g. `| head`), stop Python complaining at exit."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:
        pass
