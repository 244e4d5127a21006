"""The interactive window: a thin GLFW shell around the Renderer and a Session.

The viewer's state and hotkey verbs live GL-free in viewer.session (`Session`,
re-exported here). `run_window` opens a GLFW window with an OpenGL 3.3 core context,
puts moderngl on it and runs the loop `t, dt = clock.next_frame()` → render → swap,
feeding key presses through the hotkey table (viewer.hotkeys) and mouse drags to the
camera. glfw and moderngl are imported inside the functions that need them, so
importing this module needs no display."""

from __future__ import annotations

import logging
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from anim.errors import AnimError
from viewer import hotkeys
from viewer.edit_session import EditSession, EditView
from viewer.errors import ViewerError
from viewer.layout import Layout
from viewer.session import ALPHAS, FAMILIES, MESSAGE_SECONDS, TIMINGS, Session
from viewer.watch import FileWatcher

if TYPE_CHECKING:
    from anim.scene import Scene
    from viewer.renderer import Renderer

# ALPHAS, FAMILIES, MESSAGE_SECONDS, TIMINGS and Session live in viewer.session now; they
# stay importable from here, as before the split.
__all__ = [
    "ALPHAS", "DEFAULT_SAMPLES", "FAMILIES", "IDLE_WAIT", "MESSAGE_SECONDS", "NO_DISPLAY",
    "TIMINGS", "DisplayError", "FrameStats", "Session", "WindowConfig", "has_display",
    "import_glfw", "process_age", "read_framebuffer", "run_window", "save_png",
    "screenshot_folder",
]  # fmt: skip

NO_DISPLAY = 'no display: use "inbetween render" for offscreen capture'
IDLE_WAIT = 0.05
"""Seconds to sleep in GLFW's event wait when paused with nothing to redraw (or minimised)."""


class DisplayError(ViewerError):
    """No display to open a window on (or no OpenGL 3.3 core context on it)."""


@dataclass
class WindowConfig:
    """How to run the window (the CLI's options; defaults are the interactive ones)."""

    size: tuple[int, int] = (1280, 720)
    samples: int | None = None  # None: DEFAULT_SAMPLES
    start: float = 0.0
    paused: bool = False
    speed: float = 1.0
    max_frames: int | None = None
    quit_after: float | None = None
    screenshot: Path | None = None  # take one screenshot after the first frame, then quit
    screenshot_dir: Path | None = None  # where S puts its PNGs (None: screenshot_folder)
    watch: bool = True
    stats: bool = False
    vsync: bool = True
    animation: str | None = None  # a .gltf/.glb scene's clip, by name or index (None: first)


@dataclass
class FrameStats:
    """Wall time of every frame, for --stats and the benchmark.

    `cpu_ms` is the process CPU time per frame after the first (all threads, llvmpipe's
    included): unlike fps it hardly depends on what else the machine is running.
    """

    started: float
    first_frame: float | None = None
    first_cpu: float | None = None
    frame_times: list[float] = field(default_factory=list)

    def summary(self, since_process_start: float | None) -> str:
        ft = np.asarray(self.frame_times[1:] or [math.nan])
        total = float(np.sum(ft))
        fps = (len(ft) / total) if total > 0 else math.nan
        first = since_process_start if since_process_start is not None else math.nan
        ms = {name: 1e3 * float(np.percentile(ft, q)) for name, q in (("p50", 50), ("p99", 99))}
        frames_after = len(self.frame_times) - 1
        cpu_ms = (
            1e3 * (time.process_time() - self.first_cpu) / frames_after
            if self.first_cpu is not None and frames_after > 0
            else math.nan
        )
        return (
            f"stats: frames={len(self.frame_times)} fps={fps:.1f} "
            f"mean_ms={1e3 * float(np.mean(ft)):.2f} p50_ms={ms['p50']:.2f} "
            f"p99_ms={ms['p99']:.2f} max_ms={1e3 * float(np.max(ft)):.2f} "
            f"first_frame_s={first:.3f} cpu_ms={cpu_ms:.2f}"
        )


def process_age() -> float | None:
    """Seconds since this process started (Linux /proc), None where unknown."""
    try:
        with open("/proc/self/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        with open("/proc/uptime") as f:
            uptime = float(f.read().split()[0])
        return uptime - int(fields[19]) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def has_display() -> bool:
    """True if a window system is named (X11 DISPLAY or Wayland); always on macOS/Windows."""
    if sys.platform.startswith(("win", "darwin")):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def screenshot_folder(scene: Path | None) -> Path:
    """Where `S` puts its PNGs by default: `screenshots/` beside the scene file, or in the
    current folder for a bundled scene (an installed package is no place for them)."""
    from anim.scene import DEFAULT_SCENE

    folder = Path(scene).resolve().parent if scene is not None else None
    if folder is None or folder == DEFAULT_SCENE.resolve().parent:
        return Path.cwd() / "screenshots"
    return folder / "screenshots"


def save_png(path: Path, rgb: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image, top row first."""
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8)).save(path)


def read_framebuffer(fb: Any, size: tuple[int, int]) -> np.ndarray:
    """The window framebuffer's pixels as (H, W, 3) uint8, top row first."""
    w, h = size
    data = fb.read(viewport=(0, 0, w, h), components=3, alignment=1)
    return np.frombuffer(data, np.uint8).reshape(h, w, 3)[::-1].copy()


def run_window(
    scene_path: str | os.PathLike[str] | None,
    config: WindowConfig | None = None,
    *,
    scene: Scene | None = None,
) -> int:
    """Open the window on a scene file and play it until quit; returns the exit code.

    Raises SceneError for a bad scene file and DisplayError when there is no display
    or no OpenGL 3.3 core context (the CLI prints the message and exits 2).
    """
    cfg = config or WindowConfig()
    path = Path(scene_path) if scene_path is not None else None
    if scene is None:
        from anim.scene import DEFAULT_SCENE

        path = path or Path(DEFAULT_SCENE)
    shots = cfg.screenshot_dir or screenshot_folder(path)
    session: Session
    if scene is None:
        session = _editing_session(path, shots, cfg.animation)
    else:
        session = Session(scene, path, screenshot_dir=shots, animation=cfg.animation)
    if not has_display():
        raise DisplayError(NO_DISPLAY)
    session.clock.set_speed(cfg.speed)
    session.clock.seek(cfg.start)
    if cfg.paused:
        session.clock.pause()
    return _Window(session, cfg).run()


def _editing_session(path: Path | None, shots: Path, animation: str | None = None) -> Session:
    """The scene file open in the curve editor (viewer.edit_session). The default scene
    (no path) is the one packaged with inbetween: Ctrl+S saves a copy into the current
    folder. A glTF clip is shown, not edited (the editor writes TOML and JSON). A bad file
    raises load_scene's SceneError, as without the editor."""
    from anim.file_read import is_gltf_path
    from anim.scene import DEFAULT_SCENE, load_scene
    from viewer.edit_session import EditSession
    from viewer.editor import Editor

    path = path or Path(DEFAULT_SCENE)
    if animation is not None or is_gltf_path(path):
        return Session(load_scene(path, animation), path, screenshot_dir=shots,
                       animation=animation)  # fmt: skip
    packaged = path.resolve() == Path(DEFAULT_SCENE).resolve()
    try:
        return EditSession(Editor.open(path, packaged=packaged), screenshot_dir=shots)
    except (AnimError, UnicodeDecodeError) as err:
        scene = load_scene(path)  # the file's own error, in load_scene's words
        logging.getLogger(__name__).warning("%s: opened without editing: %s", path, err)
        return Session(scene, path, screenshot_dir=shots)


class _Window:
    """GLFW window + moderngl context + Renderer; owns the frame loop and input."""

    def __init__(self, session: Session, cfg: WindowConfig) -> None:
        self.session = session
        self.cfg = cfg
        self.stats = FrameStats(started=time.perf_counter())
        self._drag: int | None = None  # GLFW mouse button being dragged
        self._cursor: tuple[float, float] | None = None
        self._keys: dict[int, str] = {}
        self._dirty = True  # input arrived since the last frame: draw even when paused
        self._samples = 0
        self._exit_code = 0
        self._renderer: Renderer | None = None
        self._editing = False  # the left drag edits (a key, handle or s(t) key), no orbit
        self._edit_to: tuple[float, float] | None = None  # drag motion not yet applied
        self._hover_stale = False  # the cursor moved: pick the hover again next frame

    # -- setup ------------------------------------------------------------------------
    def _open(self) -> Any:
        glfw = import_glfw()

        errors: list[str] = []
        glfw.ERROR_REPORTING = "ignore"
        glfw.set_error_callback(lambda code, text: errors.append(_text(text)))
        if not glfw.init():
            raise DisplayError(NO_DISPLAY)  # the one line the issue asks for, no GLFW detail
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.SCALE_TO_MONITOR, True)  # HiDPI: window grows, fb in pixels
        # The Renderer needs no depth or multisampling in the window: lines are drawn
        # straight into it, back to front, and the objects come from its own MSAA layer,
        # composited as colour only. A plain colour window keeps every blit cheap.
        glfw.window_hint(glfw.SAMPLES, 0)
        glfw.window_hint(glfw.DEPTH_BITS, 0)
        glfw.window_hint(glfw.STENCIL_BITS, 0)
        win = glfw.create_window(*self.cfg.size, _title(self.session.scene), None, None)
        if not win:
            glfw.terminate()
            reason = errors[-1] if errors else "unknown reason"
            raise DisplayError(
                f"cannot open an OpenGL 3.3 core window ({reason}): "
                'use "inbetween render" for offscreen capture'
            )
        glfw.make_context_current(win)
        glfw.swap_interval(1 if self.cfg.vsync else 0)
        self._keys = {getattr(glfw, f"KEY_{h.key}"): h.key for h in hotkeys.HOTKEYS}
        glfw.set_key_callback(win, self._on_key)
        glfw.set_mouse_button_callback(win, self._on_button)
        glfw.set_cursor_pos_callback(win, self._on_cursor)
        glfw.set_scroll_callback(win, self._on_scroll)
        return win

    # -- input ------------------------------------------------------------------------
    def _on_key(self, win: Any, key: int, scancode: int, action: int, mods: int) -> None:
        import glfw

        name = self._keys.get(key)
        if name is None or action == glfw.RELEASE:
            return
        shift = bool(mods & glfw.MOD_SHIFT)
        ctrl = bool(mods & glfw.MOD_CONTROL)
        self._apply_edit_motion(win)  # a key acts on the drag as far as the mouse went
        hotkeys.dispatch(self.session, name, shift=shift, repeat=action == glfw.REPEAT,
                         ctrl=ctrl)  # fmt: skip
        self._dirty = True
        if self.session.should_quit:
            glfw.set_window_should_close(win, True)

    def _on_button(self, win: Any, button: int, action: int, mods: int) -> None:
        import glfw

        self._dirty = True
        if action == glfw.PRESS and self._drag is None:
            self._drag = button
            # Where the pointer was when this press was queued (the last motion event),
            # not where it is now: querying would race a fast drag.
            if self._cursor is None:
                self._cursor = glfw.get_cursor_pos(win)
            if button == glfw.MOUSE_BUTTON_LEFT:
                self._editing = self._press_edit(win, bool(mods & glfw.MOD_CONTROL))
        elif action == glfw.RELEASE and button == self._drag:
            self._drag = None
            if self._editing:
                self._apply_edit_motion(win)
                self._editing = False
                session = self.session
                if isinstance(session, EditSession):
                    session.release()

    # -- editing (viewer.edit_session) ------------------------------------------------------
    def _fb_cursor(self, win: Any, cursor: tuple[float, float]) -> tuple[float, float]:
        """Window cursor → framebuffer pixels (HiDPI: the framebuffer's scale)."""
        import glfw

        ww, wh = glfw.get_window_size(win)
        fw, fh = glfw.get_framebuffer_size(win)
        return cursor[0] * fw / max(ww, 1), cursor[1] * fh / max(wh, 1)

    def _edit_view(self) -> EditView | None:
        """This frame's view for picking: the renderer's own view-projection and inset."""
        renderer, session = self._renderer, self.session
        if renderer is None:
            return None
        vp = renderer.view_projection(session.camera, session.options)
        camera = session.camera
        forward = np.asarray(camera.target, dtype=np.float64) - camera.eye
        infos = renderer.geometry.infos
        inset = None
        if session.options.show_graph and infos and infos[0].t_range[1] > infos[0].t_range[0]:
            t0, t1 = infos[0].t_range
            inset = (Layout(renderer.size).graph_rect(), (t0 * infos[0].rate, t1 * infos[0].rate))
        return EditView(vp, renderer.size, forward, inset)

    def _press_edit(self, win: Any, ctrl: bool) -> bool:
        """A left press: True if the editor took it (drag or insert), False to orbit."""
        session, view = self.session, self._edit_view()
        if not isinstance(session, EditSession) or view is None or self._cursor is None:
            return False
        return session.press(self._fb_cursor(win, self._cursor), view, ctrl)

    def _apply_edit_motion(self, win: Any) -> None:
        """The drag's latest cursor, once per frame however many motion events came, with
        Shift (fine) and Ctrl (snap) as they are now."""
        import glfw

        session, to = self.session, self._edit_to
        self._edit_to = None
        if to is None or not isinstance(session, EditSession):
            return

        def held(*keys: int) -> bool:
            return any(glfw.get_key(win, k) == glfw.PRESS for k in keys)

        fine = held(glfw.KEY_LEFT_SHIFT, glfw.KEY_RIGHT_SHIFT)
        snap = held(glfw.KEY_LEFT_CONTROL, glfw.KEY_RIGHT_CONTROL)
        session.drag_to(self._fb_cursor(win, to), fine, snap)

    def _update_hover(self, win: Any) -> None:
        session = self.session
        if not self._hover_stale or not isinstance(session, EditSession):
            return
        self._hover_stale = False
        view = self._edit_view()
        if view is not None and self._cursor is not None and self._drag is None:
            before = session.hovered
            hit = session.hover_at(self._fb_cursor(win, self._cursor), view)
            if (hit is None) != (before is None) or (hit is not None and before is not None
                                                     and hit.id != before.id):  # fmt: skip
                self._dirty = True

    def _on_cursor(self, win: Any, x: float, y: float) -> None:
        import glfw

        last, self._cursor = self._cursor, (x, y)
        if self._editing:
            self._edit_to, self._dirty = (x, y), True
            return
        if self._drag is None or last is None:
            self._hover_stale = True
            return
        dx, dy = x - last[0], y - last[1]
        self._dirty = True
        height = max(glfw.get_window_size(win)[1], 1)  # window units, not pixels (HiDPI)
        camera = self.session.camera
        if self._drag == glfw.MOUSE_BUTTON_LEFT:
            camera.orbit(-dx * 180.0 / height, dy * 180.0 / height)
        else:
            camera.pan(dx / height, dy / height)

    def _on_scroll(self, win: Any, dx: float, dy: float) -> None:
        self.session.camera.zoom(dy)
        self._dirty = self._hover_stale = True

    # -- the loop ---------------------------------------------------------------------
    def run(self) -> int:
        glfw = import_glfw()
        import moderngl

        from viewer.renderer import Renderer

        win = self._open()
        renderer: Renderer | None = None
        try:
            ctx = moderngl.create_context(require=330)
            fb_size = _fb_size(glfw, win)
            self._samples = DEFAULT_SAMPLES if self.cfg.samples is None else self.cfg.samples
            renderer = Renderer(ctx, self.session.scene, fb_size, samples=self._samples)
            self._renderer = renderer
            saves = 0
            built, shown = self.session.version, self.session.scene
            screen = ctx.detect_framebuffer(0)
            watcher = (
                FileWatcher(self.session.path)
                if self.cfg.watch and self.session.path is not None
                else None
            )
            fps: float | None = None
            mean_dt: float | None = None
            last_drawn: tuple[Any, ...] = ()
            quit_after = self.cfg.quit_after
            deadline = None if quit_after is None else self.stats.started + quit_after
            may_idle = self.cfg.max_frames is None  # --max-frames counts drawn frames
            while not glfw.window_should_close(win):
                if deadline is not None and time.perf_counter() >= deadline:
                    break
                glfw.poll_events()
                size = _fb_size(glfw, win)
                if size[0] <= 0 or size[1] <= 0 or glfw.get_window_attrib(win, glfw.ICONIFIED):
                    glfw.wait_events_timeout(IDLE_WAIT)  # minimised: sleep until something happens
                    continue
                if size != fb_size:
                    fb_size = size
                    renderer.resize(size)
                    screen = ctx.detect_framebuffer(0)
                self._apply_edit_motion(win)
                self._update_hover(win)
                if isinstance(self.session, EditSession) and self.session.saves != saves:
                    saves = self.session.saves  # our own write: watch the file from here on
                    if watcher is not None and self.session.path is not None:
                        watcher = FileWatcher(self.session.path)
                if watcher is not None and watcher.changed():
                    self.session.reload(automatic=True)
                if self.session.version != built:
                    try:
                        renderer.set_scene(self.session.scene)
                        shown = self.session.scene
                        glfw.set_window_title(win, _title(shown))
                    except (AnimError, ValueError) as err:  # anim took it, the renderer not
                        self.session.scene = shown
                        self.session.say(f"cannot draw that: {err}", error=True)
                        renderer.set_scene(shown)
                    built = self.session.version
                clock = self.session.clock
                if not clock.playing:
                    fps = mean_dt = None  # no frame rate to speak of while idle
                self.session.refresh_hud(fps)
                drawn = (self.session.version, self.session.options.status,
                         self.session.options.error, fb_size)  # fmt: skip
                if may_idle and not (clock.playing or self._dirty or drawn != last_drawn):
                    clock.next_frame()  # keep the wall clock current, time stays put
                    glfw.wait_events_timeout(IDLE_WAIT)  # paused and unchanged: no redraw
                    continue
                self._dirty, last_drawn = False, drawn
                t, dt = clock.next_frame()
                if self.stats.first_frame is not None and dt > 0 and clock.playing:
                    mean_dt = dt if mean_dt is None else 0.9 * mean_dt + 0.1 * dt
                    fps = 1.0 / mean_dt
                    self.session.options.fps = fps
                screen.viewport = (0, 0, *fb_size)
                renderer.render(screen, t, self.session.camera, self.session.options)
                if self.session.screenshot_requested or (
                    self.cfg.screenshot is not None and self.stats.first_frame is None
                ):
                    self._screenshot(screen, fb_size)
                glfw.swap_buffers(win)
                self._count_frame(dt, fb_size, win, glfw)
                if self.cfg.screenshot is not None:
                    break
                if self._done():
                    break
        finally:
            self._renderer = None
            if renderer is not None:
                renderer.release()
            glfw.destroy_window(win)
            glfw.terminate()
        if self.cfg.stats:
            print(self.stats.summary(self._first_frame_age), flush=True)
        return self._exit_code

    _first_frame_age: float | None = None

    def _done(self) -> bool:
        limit = self.cfg.max_frames
        return limit is not None and len(self.stats.frame_times) >= limit

    def _count_frame(self, dt: float, fb_size: tuple[int, int], win: Any, glfw: Any) -> None:
        self.stats.frame_times.append(dt)
        if self.stats.first_frame is None:
            self.stats.first_frame = time.perf_counter()
            self.stats.first_cpu = time.process_time()
            self._first_frame_age = process_age()
            wid = _window_id(glfw, win)
            ws = glfw.get_window_size(win)
            age = self._first_frame_age
            print(
                f"first frame: window {wid} {ws[0]}x{ws[1]} framebuffer {fb_size[0]}x{fb_size[1]}"
                f" samples {self._samples}" + (f" after {age:.3f} s" if age is not None else ""),
                flush=True,
            )

    def _screenshot(self, screen: Any, fb_size: tuple[int, int]) -> None:
        session = self.session
        session.screenshot_requested = False
        path = self.cfg.screenshot or session.next_screenshot_path()
        try:
            save_png(path, read_framebuffer(screen, fb_size))
        except (OSError, ValueError) as err:  # unwritable directory, bad extension, disk full
            session.say(f"screenshot failed: {path}: {err}", error=True)
            self._exit_code = 2 if self.cfg.screenshot is not None else self._exit_code
            return
        session.screenshots.append(path)
        session.say(f"screenshot: {path.resolve()}")


def import_glfw() -> Any:
    """Import glfw, pointing it straight at its bundled library on Linux.

    Left to itself, pyGLFW checks each candidate library's version in a child Python
    process (about 0.2 s of start-up). PYGLFW_LIBRARY skips that search; we name the
    same file it would pick (its x11 or wayland build, by its own rule), and only if
    the user has not named one and the file is there.
    """
    import importlib.util

    if sys.platform.startswith("linux") and not os.environ.get("PYGLFW_LIBRARY"):
        spec = importlib.util.find_spec("glfw")
        dirs = list(spec.submodule_search_locations or []) if spec else []
        variant = os.environ.get("PYGLFW_LIBRARY_VARIANT", "").lower()
        if variant not in ("x11", "wayland"):
            variant = "wayland" if os.environ.get("XDG_SESSION_TYPE") == "wayland" else "x11"
        for d in dirs:
            lib = Path(d) / variant / "libglfw.so"
            if lib.is_file():
                os.environ["PYGLFW_LIBRARY"] = str(lib)
                try:
                    import glfw
                finally:
                    del os.environ["PYGLFW_LIBRARY"]
                return glfw
    import glfw

    return glfw


def _title(scene: Scene) -> str:
    return f"inbetween — {getattr(scene, 'title', '') or 'scene'}"


def _text(text: Any) -> str:
    return text.decode(errors="replace") if isinstance(text, bytes) else str(text)


def _fb_size(glfw: Any, win: Any) -> tuple[int, int]:
    w, h = glfw.get_framebuffer_size(win)
    return int(w), int(h)


def _window_id(glfw: Any, win: Any) -> str:
    try:
        return hex(glfw.get_x11_window(win))
    except Exception:  # not on X11 (Wayland, macOS, Windows)
        return "?"


# MSAA for the window when not asked. The renderer multisamples only the objects' screen box
# (lines carry their own anti-aliasing), so 4x costs ~8 % on llvmpipe (bench_window.py) and
# is the default everywhere; the renderer clamps it to the context's maximum.
DEFAULT_SAMPLES = 4
