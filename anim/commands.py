"""The GL-free commands of `inbetween`: check, info, sample and export (pure `anim`).

Each command is `cmd_<name>(args) -> exit code`; `add_commands(subparsers, common)`
registers the four on the application's parser (`inbetween.cli`, which also adds the
window and capture commands). Bad input raises an `AnimError` (`UsageError` for a bad
option value); the application prints it as one line with exit status 2.
"""

from __future__ import annotations

import argparse
import csv
import json
import logging
import math
import re
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np
from numpy.typing import NDArray

from anim.errors import AnimError
from anim.scene_schema import TIMINGS
from anim.tolerances import KEY_ON_FRAME

__all__ = [
    "COLUMNS",
    "UsageError",
    "add_animation_option",
    "add_commands",
    "add_override_options",
    "check_fps",
    "cmd_check",
    "cmd_export",
    "cmd_info",
    "cmd_sample",
    "key_frame_count",
    "load",
    "normalize_spline",
    "parse_frames",
    "parse_times",
    "sample_rows",
    "sample_rows_at",
    "scene_info",
    "write_rows",
]

COLUMNS = ("frame", "t", "object", "x", "y", "z", "qx", "qy", "qz", "qw", "sx", "sy", "sz",
           "u", "s", "speed")
MAX_FPS = 1000.0
_FRAMES = re.compile(r"^\s*(-?\d*)\s*:\s*(-?\d*)\s*$")
log = logging.getLogger(__name__)


class UsageError(AnimError):
    """A command-line option with a value that cannot be used (exit code 2)."""


# ----------------------------------------------------------------------------- inputs


def load(path: str | Path, animation: str | int | None = None) -> Any:
    """`load_scene` (a .gltf/.glb clip picked by `animation`, default the first), with a
    directory refused as such (and the files in it suggested)."""
    return load_with_data(path, animation)[0]


def load_with_data(path: str | Path, animation: str | int | None = None
                   ) -> tuple[Any, dict[str, Any]]:
    """`load`, also returning the scene data the scene was built from."""
    from anim.scene import load_scene_data

    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{path}: is a directory, not a scene file; give the scene files in "
                         f"it, e.g. {p / '*.toml'}")
    return load_scene_data(p, animation)


def normalize_spline(name: str | None) -> str | None:
    """A `--spline` value in the canonical spelling `make_curve` uses (None stays None)."""
    if name is None:
        return None
    from anim.curves import normalize_family

    try:
        return normalize_family(name)
    except AnimError as exc:
        raise UsageError(f"--spline: {exc}") from None


def check_fps(fps: float | None) -> None:
    """The one `--fps` refusal, shared by sample and render."""
    if fps is not None and not (math.isfinite(fps) and 0 < fps <= MAX_FPS):
        raise UsageError(f"--fps {fps:g}: must be a frame rate in (0, {MAX_FPS:g}], e.g. 30")


def parse_frames(text: str | None, count: int) -> range:
    """'A:B' half-open (either end optional), or 'N' for one frame; checked against count."""
    if text is None:
        return range(count)
    s = text.strip()
    if re.fullmatch(r"-?\d+", s):
        a, b = int(s), int(s) + 1
    else:
        m = _FRAMES.match(s)
        if not m:
            raise UsageError(f"--frames {text!r}: expected A:B (frames A to B-1), A:, :B or N")
        a = int(m[1]) if m[1] not in ("", "-") else 0
        b = int(m[2]) if m[2] not in ("", "-") else count
    if not 0 <= a < b <= count:
        raise UsageError(f"--frames {text!r}: the scene has frames 0:{count} "
                         f"(0 to {count - 1}); need 0 <= A < B <= {count}")
    return range(a, b)


def parse_times(text: str) -> NDArray[np.float64]:
    """'T1,T2,...' seconds (any finite value, negative too) → array; UsageError otherwise."""
    parts = [p.strip() for p in text.split(",")]
    try:
        times = np.array([float(p) for p in parts], dtype=np.float64)
    except ValueError:
        raise UsageError(f"--at {text!r}: expected times in seconds separated by commas, "
                         "e.g. --at 0,1.5,2 (negative: --at=-0.5,1)") from None
    if not np.all(np.isfinite(times)):
        raise UsageError(f"--at {text!r}: times must be finite numbers of seconds")
    return times


# ----------------------------------------------------------------------------- check


def cmd_check(args: argparse.Namespace) -> int:
    """Validate every scene; `ok` per good file, one error line per bad one."""
    from anim.file_read import is_gltf_path

    bad = 0
    for path in args.scenes:
        try:
            scene = load(path, args.animation if is_gltf_path(path) else None)
        except AnimError as exc:
            bad += 1
            log.error("%s", exc)
            continue
        print(f"{path}: ok ({len(scene.objects)} object{'s' * (len(scene.objects) != 1)}, "
              f"{scene.frame_count} frames)")
    return 2 if bad else 0


# ----------------------------------------------------------------------------- info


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


def key_frame_count(scene: Any) -> int:
    """Frames whose time is a key time of some object (to rounding), among the scene's frames.

    A key at 10.01 s at 30 fps (frame 300.3) or at 1.8 s at 24 fps (43.2) is on no frame.
    """
    times = np.concatenate([np.asarray(o.path_key_times, dtype=np.float64) / o.rate
                            for o in scene.objects])
    at = times * scene.fps
    nearest = np.rint(at)
    on = np.abs(at - nearest) <= KEY_ON_FRAME * np.maximum(1.0, np.abs(at))
    frames = nearest[on & (nearest >= 0) & (nearest < scene.frame_count)]
    return int(np.unique(frames).size)


def _is_static(scene: Any, obj: Any) -> bool:
    """The object never moves: it and its ancestors have at most one key per channel."""
    while obj is not None:
        if not obj.is_constant:
            return False
        obj = None if obj.parent is None else scene.object(obj.parent)
    return True


def scene_info(scene: Any) -> dict[str, Any]:
    """Everything `info` prints, as plain data."""
    keyframes = key_frame_count(scene)
    objects = []
    for o in scene.objects:
        objects.append({
            "name": o.name,
            "spline": o.family,
            "curve": o.curve.describe(),
            "keys": len(o.path_key_times),
            "times": [float(t) for t in o.path_key_times],
            "static": _is_static(scene, o),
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
        "key_frames": keyframes,
        "inbetweens": scene.frame_count - keyframes,
        "objects": objects,
    }


def _write_info(info: dict[str, Any], out: TextIO) -> None:
    out.write(f"{info['title']}\n  file: {info['file']}\n")
    out.write(f"  duration {info['duration']:g} s at {info['fps']:g} fps: {info['frames']} "
              f"frames ({info['key_frames']} on keys, {info['inbetweens']} inbetweens)\n")
    for o in info["objects"]:
        times = ", ".join(f"{t:g}" for t in o["times"])
        out.write(f"\nobject {o['name']!r}: {o['curve']}\n")
        out.write(f"  {o['keys']} key{'' if o['keys'] == 1 else 's'} at t = {times}\n")
        if o["static"]:
            out.write("  static: never moves (one key per channel, parents too)\n")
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


def cmd_info(args: argparse.Namespace) -> int:
    """Objects, keys and times, per-family length/continuity, duration and frame count."""
    from anim.file_read import is_gltf_path

    info = scene_info(load(args.scene, args.animation))
    if is_gltf_path(args.scene):
        from anim.gltf import info_lines

        info["gltf"] = info_lines(args.scene)
    if args.json:
        json.dump(info, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    if "gltf" in info:
        sys.stdout.write("glTF clips (--animation NAME|INDEX picks one; default the first):\n")
        sys.stdout.write("".join(f"  {line}\n" for line in info["gltf"]) + "\n")
    _write_info(info, sys.stdout)
    return 0


# ----------------------------------------------------------------------------- sample


def _rows(scene: Any, frames: Sequence[int | None], times: NDArray[np.float64],
          pick: Sequence[int]) -> Iterator[list[Any]]:
    names = scene.names
    r = scene.evaluate_many(times)
    scale = r.scale if r.scale is not None else np.ones_like(r.positions)
    for i, n in enumerate(frames):
        for o in pick:
            p, q, sc = r.positions[i, o], r.quaternions[i, o], scale[i, o]
            yield [n, float(times[i]), names[o], float(p[0]), float(p[1]), float(p[2]),
                   float(q[0]), float(q[1]), float(q[2]), float(q[3]),
                   float(sc[0]), float(sc[1]), float(sc[2]),
                   float(r.u[i, o]), float(r.s[i, o]), float(r.speed[i, o])]


def _picked(scene: Any, objects: Sequence[str] | None) -> list[int]:
    names = scene.names
    return list(range(len(names))) if not objects else [names.index(n) for n in objects]


def sample_rows(scene: Any, frames: range, fps: float, objects: Sequence[str] | None = None,
                chunk: int = 2048) -> Iterator[list[Any]]:
    """Rows frame,t,object,x,y,z,qx,qy,qz,qw,sx,sy,sz,u,s,speed — evaluated in batches of frames."""
    pick = _picked(scene, objects)
    for start in range(frames.start, frames.stop, chunk):
        idx = range(start, min(start + chunk, frames.stop))
        yield from _rows(scene, idx, np.asarray(idx, dtype=np.float64) / fps, pick)


def sample_rows_at(scene: Any, times: NDArray[np.float64], objects: Sequence[str] | None = None,
                   chunk: int = 2048) -> Iterator[list[Any]]:
    """Rows at given clock times (seconds); the frame column is None (no frame number)."""
    pick = _picked(scene, objects)
    for start in range(0, len(times), chunk):
        part = times[start:start + chunk]
        yield from _rows(scene, [None] * len(part), part, pick)


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The --spline / --timing / --ease values given (ease only where the command has it)."""
    return {k: v for k, v in (("spline", normalize_spline(args.spline)),
                              ("timing", args.timing), ("ease", getattr(args, "ease", None)))
            if v is not None}


def _with_overrides(scene: Any, args: argparse.Namespace) -> Any:
    changes = _overrides(args)
    return scene.with_options(**changes) if changes else scene


def cmd_sample(args: argparse.Namespace) -> int:
    """One row per frame (or per `--at` time) and object: the inbetweens as data."""
    check_fps(args.fps)
    if args.at is not None and args.frames is not None:
        raise UsageError("--at and --frames: give one of them (times or frame numbers)")
    if args.at is not None and args.fps is not None:
        raise UsageError("--at and --fps: --at takes times in seconds, no frame rate applies")
    times = parse_times(args.at) if args.at is not None else None
    scene = _with_overrides(load(args.scene, args.animation), args)
    for n in args.object or ():
        if n not in scene.names:
            raise UsageError(f"--object {n!r}: no such object; objects: {', '.join(scene.names)}")
    static = [o.name for o in scene.objects
              if _is_static(scene, o) and (not args.object or o.name in args.object)]
    if static:
        log.info("%s: static (never move, same row at every time): %s", args.scene,
                 ", ".join(static))
    if times is not None:
        rows = sample_rows_at(scene, times, args.object)
    else:
        fps = scene.fps if args.fps is None else args.fps
        frames = parse_frames(args.frames, scene.frame_count_at(fps))
        rows = sample_rows(scene, frames, fps, args.object)
    write_rows(rows, args.format, sys.stdout)
    return 0


def write_rows(rows: Iterator[list[Any]], fmt: str, out: TextIO) -> None:
    """CSV (floats exactly, as repr; no frame number: empty) or a JSON list of objects."""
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


# ----------------------------------------------------------------------------- export


def cmd_export(args: argparse.Namespace) -> int:
    """Write the scene as glTF 2.0 (.gltf or .glb): exact where the math maps, else baked."""
    from anim.gltf_export import export_scene

    check_fps(args.fps)
    scene, data = load_with_data(args.scene, args.animation)
    changes = _overrides(args)
    if changes:  # the file's data no longer describes what is exported
        result = export_scene(scene.with_options(**changes), args.out,
                              overwrite=args.overwrite, fps=args.fps)
    else:
        result = export_scene(scene, args.out, overwrite=args.overwrite, fps=args.fps,
                              data=data)
    exact = sum(c.exact for c in result.channels)
    print(f"{result.path}: {len(result.names)} node{'s' * (len(result.names) != 1)}, "
          f"{len(result.channels)} animated channels ({exact} exact, "
          f"{len(result.channels) - exact} baked)")
    for line in result.summary():
        print(f"  {line}")
    return 0


# ----------------------------------------------------------------------------- parser


def add_commands(sub: Any, common: argparse.ArgumentParser) -> None:
    """Register check, info and sample on `sub` (an argparse subparsers object)."""
    c = sub.add_parser("check", parents=[common], help="validate scene files",
                       description="Validate scenes: prints 'ok' per good file; errors on "
                       "stderr, exit 2 if any file is bad.")
    c.add_argument("scenes", nargs="+", metavar="SCENE",
                   help="scene files (.toml, .json, .gltf or .glb)")
    add_animation_option(c)
    c.set_defaults(func=cmd_check)

    i = sub.add_parser("info", parents=[common], help="describe a scene",
                       description="Objects, key counts and times, path length and continuity "
                       "per spline family, duration and frame count.")
    i.add_argument("scene", metavar="SCENE")
    i.add_argument("--json", action="store_true", help="print the information as JSON")
    add_animation_option(i)
    i.set_defaults(func=cmd_info)

    s = sub.add_parser("sample", parents=[common], help="print the inbetweens as CSV or JSON",
                       description="One row per frame and object: " + ",".join(COLUMNS)
                       + ". Frame n is at t = n / fps; a 'once' scene's last frame is at "
                       "its duration.")
    s.add_argument("scene", metavar="SCENE")
    s.add_argument("--fps", type=float, default=None, help="frame rate (default: the scene's)")
    s.add_argument("--frames", default=None, metavar="A:B",
                   help="half-open range of frame numbers (default: all); also A:, :B or N")
    s.add_argument("--at", default=None, metavar="T1,T2,...",
                   help="rows at these times in seconds instead of frames (frame column "
                   "empty in CSV, null in JSON); negative times: --at=-0.5,1")
    add_override_options(s)
    s.add_argument("--ease", default=None, metavar="NAME", help="override the easing")
    s.add_argument("--object", action="append", default=None, metavar="NAME",
                   help="only this object (repeatable)")
    s.add_argument("--format", choices=("csv", "json"), default="csv", help="output format")
    add_animation_option(s)
    s.set_defaults(func=cmd_sample)

    e = sub.add_parser("export", parents=[common], help="write a scene as glTF 2.0",
                       description="Write SCENE as glTF 2.0 (.gltf with an embedded buffer, "
                       "or .glb): one node per object with a dart mesh, translation/rotation "
                       "(and scale) channels. Exact where the math maps (keys timing, linear "
                       "easing: linear, Hermite, Catmull-Rom, Bezier); otherwise baked per "
                       "frame as CUBICSPLINE, within 1e-3 between frames.")
    e.add_argument("scene", metavar="SCENE")
    e.add_argument("--out", "-o", required=True, metavar="FILE",
                   help="the glTF file to write: FILE.gltf or FILE.glb")
    add_override_options(e)
    e.add_argument("--fps", type=float, default=None,
                   help="baking rate in frames per second (default: the scene's)")
    e.add_argument("--overwrite", action="store_true", help="replace an existing file")
    add_animation_option(e)
    e.set_defaults(func=cmd_export)


def add_animation_option(parser: argparse.ArgumentParser) -> None:
    """`--animation NAME|INDEX`: which clip of a .gltf/.glb (check, info, sample, export,
    render, view). Kept as text: a clip's name is tried first, then a number as an index."""
    parser.add_argument("--animation", default=None, metavar="NAME|INDEX",
                        help="glTF files: the clip to load, by name or index (default: the "
                        "first)")


def add_override_options(parser: argparse.ArgumentParser) -> None:
    """`--spline` and `--timing`, with the accepted values in the help (sample and render)."""
    from anim.curves import FAMILIES

    parser.add_argument("--spline", default=None, metavar="FAMILY",
                        help="override every object's spline family: " + ", ".join(FAMILIES))
    parser.add_argument("--timing", default=None, metavar="MODE",
                        help="override every object's timing: " + ", ".join(TIMINGS))
