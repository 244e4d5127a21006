"""The HUD's text: what the frame shows, in words, as `hud.TextLine`s (no GL).

Two modes (`options.HUD_MODES`): "full" (a line per fact, a legend for every mark) and
"compact" (three lines: the object and its options, the time and where it is, what the
dots mean). The frame counter reads the scene's own frame count and the timeline's
frame (`viewer.timeline`), so it is right in every loop mode.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from anim.file_read import is_gltf_path
from viewer import hud
from viewer.options import ViewOptions
from viewer.scene_geometry import (
    HUD_OBJECTS,
    KEY_MARKER,
    SPACING_DOT,
    TICK_COLORS,
    ObjectInfo,
)
from viewer.timeline import timeline_frame

EDIT_COLOR: hud.RGBA = (255, 236, 160, 255)  # the editor's lines: selected key, unsaved


def rgba8(color: Sequence[float]) -> hud.RGBA:
    """A 0..1 colour as the HUD's 0..255 RGBA."""
    r, g, b = (round(255 * float(c)) for c in color[:3])
    return r, g, b, 255


@dataclass(frozen=True)
class HudFacts:
    """What the HUD needs to know about the frame besides the scene and the poses."""

    infos: Sequence[ObjectInfo]
    tick_ds: float | None
    dot_stride: int
    spacing_objects: int
    has_controls: bool


def frame_counter(t: float, scene: Any) -> str:
    """ "frame n / last": the timeline's frame and the scene's last frame number."""
    last = max(int(scene.frame_count) - 1, 0)
    return f"frame {timeline_frame(t, scene)} / {last}"


def dots_text(fps: float, stride: int) -> str:
    every = "every frame" if stride == 1 else f"every {stride} frames"
    return f"dots: {every} ({fps:g} fps) - close = slow, apart = fast"


def _objects_lines(scene: Any, poses: Any, facts: HudFacts) -> list[hud.TextLine]:
    us = np.asarray(poses.u).reshape(-1)
    ss = np.asarray(poses.s).reshape(-1)
    vs = np.asarray(poses.speed).reshape(-1)
    out = []
    for i in range(1, min(len(scene.objects), HUD_OBJECTS)):
        o, inf = scene.objects[i], facts.infos[i]
        pct = ss[i] / inf.length * 100.0 if inf.length > 0 else 0.0
        out.append(hud.TextLine(
            f"{o.name}: {o.family}  u = {us[i]:.3f}  s/L = {pct:5.1f} %  speed = {vs[i]:.3g}",
            hud.DIM_COLOR,
        ))  # fmt: skip
    return out


def _playback(options: ViewOptions) -> list[str]:
    extra = []
    if options.fps is not None:
        extra.append(f"{options.fps:5.1f} fps")
    if not options.playing:
        extra.append("paused")
    if options.speed != 1.0:
        extra.append(f"x{options.speed:g}")
    return extra


def _first(scene: Any, poses: Any, facts: HudFacts) -> tuple[Any, float, float, float, float]:
    """(track, u, s, speed, s/L in %) of the first object."""
    track, info = scene.objects[0], facts.infos[0]
    u = float(np.asarray(poses.u).reshape(-1)[0])
    s = float(np.asarray(poses.s).reshape(-1)[0])
    v = float(np.asarray(poses.speed).reshape(-1)[0])
    frac = s / info.length * 100.0 if info.length > 0 else 0.0
    return track, u, s, v, frac


def full_lines(
    t: float, scene: Any, poses: Any, options: ViewOptions, facts: HudFacts
) -> list[hud.TextLine]:
    """The full HUD: title, the first object line by line, the others briefly, legend."""
    lines = [hud.TextLine(str(getattr(scene, "title", "") or "inbetween"))]
    if scene.objects:
        track, u, s, speed, frac = _first(scene, poses, facts)
        hidden = len(scene.objects) - HUD_OBJECTS
        more = f"  (+{hidden} more objects)" if hidden > 0 else ""
        length = facts.infos[0].length
        lines += [
            hud.TextLine(f"{track.name}: {track.curve.describe()}{more}"),
            hud.TextLine(f"timing {track.timing}   easing {track.ease}   loop {track.loop}"),
            hud.TextLine(f"t = {t:8.3f} s   {frame_counter(t, scene)}"),
            hud.TextLine(f"u = {u:7.4f}   s = {s:.4g} / L = {length:.4g}  ({frac:5.1f} %)"),
            hud.TextLine(f"speed = {speed:.4g} units/s"),
        ]
        lines += _objects_lines(scene, poses, facts)
    extra = _playback(options)
    if extra:
        lines.append(hud.TextLine("   ".join(extra), hud.DIM_COLOR))
    lines += legend(scene, options, facts)
    if options.show_spacing and facts.spacing_objects < len(scene.objects):
        lines.append(hud.TextLine(
            f"frame dots: first {facts.spacing_objects} of {len(scene.objects)} objects",
            hud.DIM_COLOR,
        ))  # fmt: skip
    return lines + import_lines(scene) + messages(options)


def compact_lines(
    t: float, scene: Any, poses: Any, options: ViewOptions, facts: HudFacts
) -> list[hud.TextLine]:
    """The compact HUD: three lines, then any message."""
    lines = []
    if scene.objects:
        track, _, _, speed, frac = _first(scene, poses, facts)
        hidden = len(scene.objects) - 1
        more = f"  +{hidden}" if hidden > 0 else ""
        lines.append(hud.TextLine(
            f"{track.name}{more}: {track.family}   {track.timing}   {track.ease}   {track.loop}"
        ))  # fmt: skip
        now = f"t = {t:.2f} s   {frame_counter(t, scene)}   s/L {frac:4.1f} %   v {speed:.3g}"
        lines.append(hud.TextLine("   ".join([now, *_playback(options)])))
    else:
        lines.append(hud.TextLine(f"t = {t:.2f} s   {frame_counter(t, scene)}"))
    if options.show_spacing and facts.spacing_objects:
        lines.append(hud.TextLine(
            dots_text(float(scene.fps), facts.dot_stride), rgba8(SPACING_DOT)
        ))  # fmt: skip
    return lines + import_lines(scene) + messages(options)


GLTF_LIMITS = "glTF: meshes drawn rigid, base colour only - no skinning or morphing"
MAX_NOTES = 3  # import notes shown in the HUD (the rest: "+N more", all of them on stderr)


def import_lines(scene: Any) -> list[hud.TextLine]:
    """For a scene read from glTF: what is not drawn as in the file, and the import's notes
    (e.g. 'morph weights not supported')."""
    path = getattr(scene, "path", None)
    if path is None or not is_gltf_path(path):
        return []
    notes = list(getattr(scene, "notes", ()))
    out = [hud.TextLine(GLTF_LIMITS, hud.DIM_COLOR)]
    out += [hud.TextLine(n, hud.STATUS_COLOR) for n in notes[:MAX_NOTES]]
    if len(notes) > MAX_NOTES:
        out.append(hud.TextLine(f"(+{len(notes) - MAX_NOTES} more notes)", hud.DIM_COLOR))
    return out


def legend(scene: Any, options: ViewOptions, facts: HudFacts) -> list[hud.TextLine]:
    """What the marks mean, each line in the colour of what it explains."""
    out = []
    if options.show_ticks:
        if options.tick_mode == "arclength":
            ds = f" = {facts.tick_ds:.4g}" if facts.tick_ds else ""
            text = f"ticks: every ds{ds} along the curve (equal arc length)"
        else:
            text = "ticks: equal steps of u - bunched where u runs slow"
        out.append(hud.TextLine(text, rgba8(TICK_COLORS[options.tick_mode])))
    if options.show_spacing and facts.spacing_objects:
        text = dots_text(float(scene.fps), facts.dot_stride)
        out.append(hud.TextLine(text, rgba8(SPACING_DOT)))
        if options.dot_colors == "speed":
            out.append(hud.TextLine("dot colour: blue = slow, red = fast", hud.DIM_COLOR))
    if options.show_keys and len(facts.infos) > HUD_OBJECTS:
        out.append(hud.TextLine("keys: discs in each object's colour", hud.STATUS_COLOR))
    elif options.show_keys:
        out.append(hud.TextLine("keys: yellow discs", rgba8(KEY_MARKER)))
    if options.show_polygon and facts.has_controls:
        out.append(hud.TextLine("control points and handles: blue diamonds", hud.STATUS_COLOR))
    return out


def messages(options: ViewOptions) -> list[hud.TextLine]:
    out = [hud.TextLine(text, EDIT_COLOR) for text in options.edit_lines]
    if options.status:
        out.append(hud.TextLine(options.status, hud.STATUS_COLOR))
    if options.error:
        out.extend(hud.TextLine(e, hud.ERROR_COLOR) for e in options.error.splitlines()[:3])
    return out


def hud_lines(
    t: float, scene: Any, poses: Any, options: ViewOptions, facts: HudFacts
) -> list[hud.TextLine]:
    """The HUD's lines in the options' mode."""
    make = compact_lines if options.hud_mode == "compact" else full_lines
    return make(t, scene, poses, options, facts)
