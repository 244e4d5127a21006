"""What the viewer shows: toggles and overlay text, shared by the window and offscreen paths."""

from __future__ import annotations

from dataclasses import dataclass, field

TICK_MODES: tuple[str, ...] = ("arclength", "parameter")
HUD_MODES: tuple[str, ...] = ("full", "compact")  # the HUD's two forms; show_hud turns it off
DOT_COLORS: tuple[str, ...] = ("plain", "speed")


@dataclass
class ViewOptions:
    """Per-frame drawing options; the renderer reads them, never writes them.

    `help_lines` is the hotkey table shown when `show_help` is on, as (key, description)
    pairs (the window supplies its own table). `fps` is the measured frame rate shown in
    the HUD (None: not shown). `tick_ds` is the arc-length spacing of tick marks
    (None: a round number giving about 30 ticks on the longest curve). `show_polygon`
    is the control polygon and the handles (control points that are not keys);
    `show_keys` the key discs and their labels. `hud_mode` is "compact" (three lines)
    or "full"; `dot_colors` "plain" or "speed" (frame dots coloured slow to fast).
    """

    show_polygon: bool = True
    tick_mode: str = "arclength"  # "arclength" (equal s) or "parameter" (equal u)
    show_ticks: bool = True
    show_spacing: bool = True
    show_graph: bool = True
    show_hud: bool = True
    show_help: bool = False
    status: str = ""
    error: str | None = None
    playing: bool = True
    speed: float = 1.0
    # Beyond the contract's list (all optional, defaults keep the contract's behaviour):
    show_grid: bool = True
    show_axes: bool = True
    show_curve: bool = True
    show_object: bool = True
    show_triad: bool = True
    show_keys: bool = True
    hud_mode: str = "compact"
    dot_colors: str = "plain"
    fps: float | None = None
    tick_ds: float | None = None
    help_lines: list[tuple[str, str]] = field(default_factory=list)
    background: tuple[float, float, float] = (0.11, 0.12, 0.14)
    # The curve editor's marks (viewer.edit_session sets them; None / empty: not drawn):
    # the ring round what a click would pick, the selected key or handle (world points),
    # its HUD lines (selected key, unsaved changes), and the handles (with the polygon's
    # edges to them) hidden while the shown family's handles are not the file's.
    hover_point: tuple[float, float, float] | None = None
    selected_point: tuple[float, float, float] | None = None
    edit_lines: list[str] = field(default_factory=list)
    hide_handles: bool = False

    def __post_init__(self) -> None:
        for name, value, allowed in (
            ("tick_mode", self.tick_mode, TICK_MODES),
            ("hud_mode", self.hud_mode, HUD_MODES),
            ("dot_colors", self.dot_colors, DOT_COLORS),
        ):
            if value not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
        if self.tick_ds is not None and not self.tick_ds > 0.0:
            raise ValueError(f"tick_ds must be a positive distance or None, got {self.tick_ds!r}")
