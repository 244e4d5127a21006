"""What the viewer shows: toggles and overlay text, shared by the window and offscreen paths."""

from __future__ import annotations

from dataclasses import dataclass, field

TICK_MODES: tuple[str, ...] = ("arclength", "parameter")


@dataclass
class ViewOptions:
    """Per-frame drawing options; the renderer reads them, never writes them.

    `help_lines` is the hotkey table shown when `show_help` is on, as (key, description)
    pairs (the window supplies its own table). `fps` is the measured frame rate shown in
    the HUD (None: not shown). `tick_ds` is the arc-length spacing of tick marks
    (None: a round number giving about 30 ticks on the longest curve).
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
    fps: float | None = None
    tick_ds: float | None = None
    help_lines: list[tuple[str, str]] = field(default_factory=list)
    background: tuple[float, float, float] = (0.11, 0.12, 0.14)

    def __post_init__(self) -> None:
        if self.tick_mode not in TICK_MODES:
            raise ValueError(
                f"tick_mode must be one of {', '.join(TICK_MODES)}, got {self.tick_mode!r}"
            )
        if self.tick_ds is not None and not self.tick_ds > 0.0:
            raise ValueError(f"tick_ds must be a positive distance or None, got {self.tick_ds!r}")
