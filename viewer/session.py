"""The viewer's GL-free state and verbs: what is shown, the clock, the camera, the hotkeys.

`Session` holds the scene as loaded and as currently shown (with the user's hotkey
overrides), the playback clock, the orbit camera and the view options, and implements
the verbs the hotkey table calls (viewer.hotkeys.Controls). No GL and no window here,
so tests drive it directly; viewer.window wraps it in the GLFW loop.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from anim.errors import AnimError
from viewer import hotkeys
from viewer.camera import OrbitCamera
from viewer.clock import LOOP_MODES, Clock
from viewer.framing import scene_camera
from viewer.options import ViewOptions
from viewer.timeline import scene_loop

if TYPE_CHECKING:
    from anim.scene import Scene

__all__ = ["ALPHAS", "FAMILIES", "MESSAGE_SECONDS", "TIMINGS", "Session"]

FAMILIES: tuple[str, ...] = tuple(f for _, f, _ in hotkeys.FAMILY_KEYS)
ALPHAS: tuple[tuple[float, str], ...] = ((0.0, "uniform"), (0.5, "centripetal"), (1.0, "chordal"))
TIMINGS: tuple[str, ...] = ("keys", "arclength", "parametric")
"""The contract's timing modes; the T key cycles anim's full list when it has one."""
NOT_EDITABLE = "nothing to edit here: the curve editor edits TOML and JSON scene files"
MESSAGE_SECONDS = 3.0
"""How long a transient HUD message (reloaded, screenshot path, refused option) stays."""


def _easing_names() -> tuple[str, ...]:
    """Easing names in anim.easing's own order (the E key cycles through them)."""
    try:
        from anim.easing import EASINGS
    except ImportError:  # pragma: no cover - anim.easing is part of the package
        return ("linear",)
    return tuple(EASINGS)


def _timing_names() -> tuple[str, ...]:
    """Timing modes in anim's order (beyond the contract: keys-cubic, arclength-keys)."""
    try:
        from anim.scene_schema import TIMINGS as names
    except ImportError:  # not part of the contract: fall back to its three modes
        return TIMINGS
    return tuple(names) or TIMINGS


def _key_times(scene: Scene) -> np.ndarray:
    """Sorted distinct key times of all objects: where Up/Down jump to."""
    times = [np.asarray(obj.path_key_times, dtype=np.float64).reshape(-1)
             for obj in scene.objects]  # the real keys (no placeholder for a constant)
    if not times:
        return np.zeros(0)
    return np.unique(np.concatenate(times))


def _orbit_camera(scene: Scene) -> OrbitCamera:
    """The scene file's camera as an orbit camera.

    (cast: anim.scene.Camera is a frozen dataclass, viewer.camera.SceneCameraLike asks for
    settable attributes; the protocol is stricter than from_scene needs.)
    """
    return scene_camera(scene)


def _same_camera(a: Any, b: Any) -> bool:
    try:
        names = ("eye", "target", "up", "fov")
        return all(np.allclose(getattr(a, n), getattr(b, n)) for n in names)
    except (TypeError, ValueError, AttributeError):
        return False


@dataclass
class Session:
    """The viewer's state and the verbs the hotkeys call (viewer.hotkeys.Controls).

    `base` is the scene as the file says; `scene` is what is shown: `base` with the
    overrides the user picked by hotkey (spline family, alpha, timing, easing, loop),
    re-applied after every reload. `version` goes up whenever `scene` changes, so the
    window knows to rebuild the renderer's static geometry (once per change).
    """

    base: Scene
    path: Path | None = None
    now: Callable[[], float] = time.perf_counter
    screenshot_dir: Path = field(default_factory=Path.cwd)
    animation: str | None = None  # the glTF clip `path` was loaded with (reload keeps it)
    scene: Scene = field(init=False)
    clock: Clock = field(init=False)
    camera: OrbitCamera = field(init=False)
    options: ViewOptions = field(init=False)
    overrides: dict[str, Any] = field(default_factory=dict, init=False)
    version: int = field(default=0, init=False)
    should_quit: bool = field(default=False, init=False)
    screenshot_requested: bool = field(default=False, init=False)
    screenshots: list[Path] = field(default_factory=list, init=False)
    message: str = field(default="", init=False)
    _message_until: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        self.scene = self.base
        self.clock = Clock(self.base.duration, self.base.fps, loop=scene_loop(self.base),
                           now=self.now)  # fmt: skip
        self.camera = _orbit_camera(self.base)
        self.options = ViewOptions(help_lines=hotkeys.help_rows())

    # -- what is shown ----------------------------------------------------------------
    def current(self, option: str) -> Any:
        """The shown value of an option: the override if any, else the first object's."""
        if option in self.overrides:
            return self.overrides[option]
        obj = self.scene.objects[0] if self.scene.objects else None
        attr = {"spline": "family"}.get(option, option)
        if hasattr(obj, attr):
            return getattr(obj, attr)
        return getattr(getattr(obj, "spec", None), option, None)  # e.g. alpha: in the spec

    def _apply(self, **changes: Any) -> bool:
        """Show `base` with the overrides plus `changes`; refused changes leave it as it was."""
        wanted = {**self.overrides, **changes}
        try:
            scene = self.base.with_options(**wanted)
        except AnimError as err:
            self.say(f"cannot: {err}")
            return False
        self.overrides, self.scene = wanted, scene
        self.version += 1
        if "loop" in changes:
            self.clock.set_loop(scene_loop(scene))
        return True

    def say(self, text: str, *, error: bool = False) -> None:
        """A transient HUD message (and one line on stdout, or stderr for an error)."""
        self.message = text
        self._message_until = self.now() + MESSAGE_SECONDS
        print(text, file=sys.stderr if error else sys.stdout, flush=True)

    # -- hotkey verbs (viewer.hotkeys.Controls) ------------------------------------------
    def set_family(self, family: str) -> None:
        if self._apply(spline=family):
            self.say(f"spline: {family}")

    def cycle_family(self, step: int) -> None:
        self._cycle("spline", FAMILIES, step, "spline")

    def cycle_alpha(self) -> None:
        alphas = [a for a, _ in ALPHAS]
        now = self.current("alpha")
        i = alphas.index(now) if now in alphas else 0
        alpha, name = ALPHAS[(i + 1) % len(ALPHAS)]
        if self._apply(alpha=alpha):
            note = "" if self.current("spline") == "catmull-rom" else " (used by Catmull-Rom)"
            self.say(f"alpha: {name} ({alpha:g}){note}")

    def cycle_timing(self) -> None:
        self._cycle("timing", _timing_names(), 1, "timing")

    def cycle_easing(self, step: int) -> None:
        self._cycle("ease", _easing_names(), step, "easing")

    def cycle_loop(self) -> None:
        self._cycle("loop", LOOP_MODES, 1, "loop")

    def _cycle(self, option: str, names: Sequence[str], step: int, label: str) -> None:
        """Show the option's next (step > 0) or previous value in `names` and say so;
        from an unlisted value, step 1 gives the first."""
        now = self.current(option)
        i = names.index(now) if now in names else -1
        value = names[(i + step) % len(names)]
        if self._apply(**{option: value}):
            self.say(f"{label}: {value}")

    def jump_key(self, step: int) -> None:
        """Pause on the next (step > 0) or previous key time."""
        times = _key_times(self.scene)
        t = self.clock.t
        eps = 0.5 / self.clock.fps
        if step > 0:
            later = times[times > t + eps]
            target = float(later[0]) if later.size else self.clock.duration
        else:
            earlier = times[times < t - eps]
            target = float(earlier[-1]) if earlier.size else 0.0
        self.clock.pause()
        self.clock.seek(target)

    def frame_all(self) -> None:
        """Frame the content from the current direction: at once around the scene's
        bounds, then tightly by the renderer at the next frame, for the window's size
        (`viewer.framing`)."""
        lo, hi = self.scene.bounds()
        self.camera.frame(lo, hi)
        self.camera.fit_pending = True

    def reload(self, automatic: bool = False) -> bool:
        """Load the scene file again; on error keep the last good scene, error in the HUD."""
        if self.path is None:
            self.say("no scene file to reload (built-in scene)")
            return False
        from anim.scene import load_scene

        try:
            base = load_scene(self.path, self.animation)
        except (AnimError, OSError) as err:
            self.options.error = str(err)
            print(f"reload failed: {err}", file=sys.stderr, flush=True)
            return False
        self.take_reloaded(base, automatic)
        return True

    def take_reloaded(self, base: Scene, automatic: bool = False) -> None:
        """Show a scene read again from the file: the user's view stays unless the file
        moved the camera."""
        camera_moved = not _same_camera(base.camera, self.base.camera)
        self.set_base(base)
        self.options.error = None
        if camera_moved:
            self.camera = _orbit_camera(base)
        name = self.path.name if self.path is not None else "scene"
        self.say(f"reloaded {name}" + (" (changed on disk)" if automatic else ""))

    def set_base(self, base: Scene) -> None:
        """Replace the scene as the file says (a reload or an edit): the hotkey overrides
        are applied again (dropped if the new scene refuses them), `version` goes up, the
        camera and the clock's time stay."""
        self.base = base
        if not (self.overrides and self._apply()):  # no overrides: show it as it is
            self.overrides = {}
            self.scene = base
            self.version += 1
        self.clock.set_timeline(base.duration, base.fps)
        self.clock.set_loop(scene_loop(self.scene))

    def screenshot(self) -> None:
        self.screenshot_requested = True

    # Editing verbs (viewer.edit_session.EditSession implements them; a scene without a
    # file to write back has nothing to edit)
    def undo(self) -> None:
        self.say(NOT_EDITABLE)

    def redo(self) -> None:
        self.say(NOT_EDITABLE)

    def save(self) -> None:
        self.say(NOT_EDITABLE)

    def delete_key(self) -> None:
        self.say(NOT_EDITABLE)

    def lock_axis(self, axis: int) -> None:
        """X / Y / Z: lock a drag to a world axis (nothing to drag here)."""

    def quit(self) -> None:
        self.should_quit = True

    # -- per frame ------------------------------------------------------------------
    def next_screenshot_path(self) -> Path:
        stem = self.path.stem if self.path else "inbetween"
        n = len(self.screenshots) + 1
        return self.screenshot_dir / f"{stem}-f{self.clock.frame:05d}-{n:03d}.png"

    def refresh_hud(self, fps: float | None) -> None:
        """Hand the clock state and the transient message to the HUD (the renderer
        already prints family, timing, easing, loop, t and frame from the scene)."""
        opts, clock = self.options, self.clock
        opts.playing, opts.speed, opts.fps = clock.playing, clock.speed, fps
        active = self.message and self.now() < self._message_until
        opts.status = self.message if active else ""
