"""The playback clock against closed forms: t = wall time × speed, whatever the frame rate."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from viewer.clock import SPEEDS, Clock
from viewer.errors import ViewerError


class FakeWall:
    """A wall clock the test moves by hand."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def make(duration: float = 60.0, fps: float = 30.0, **kw: object) -> tuple[Clock, FakeWall]:
    wall = FakeWall()
    clock = Clock(duration, fps, now=wall, **kw)  # type: ignore[arg-type]
    clock.next_frame()  # the first frame shows the start time, dt = 0
    return clock, wall


frame_times = st.lists(st.floats(min_value=0.0, max_value=0.5), min_size=1, max_size=60)


@given(dts=frame_times, speed=st.sampled_from(SPEEDS))
def test_playback_time_is_wall_time_times_speed_however_frames_fall(
    dts: list[float], speed: float
) -> None:
    """Slow and fast frames alike: t after the frames is the wall time played, × speed."""
    clock, wall = make(duration=1000.0, speed=speed)
    for dt in dts:
        wall.now += dt
        t, got_dt = clock.next_frame()
        assert got_dt == pytest.approx(dt, abs=1e-9)
    assert t == pytest.approx(math.fsum(dts) * speed, rel=1e-9, abs=1e-9)


@given(dts=frame_times)
def test_loop_wraps_at_duration_and_ping_pong_at_two_durations(dts: list[float]) -> None:
    for loop, period in (("loop", 2.0), ("ping-pong", 4.0)):
        clock, wall = make(duration=2.0, speed=4.0, loop=loop)
        for dt in dts:
            wall.now += dt
            t, _ = clock.next_frame()
            assert 0.0 <= t < period
        gap = abs(t - math.fmod(math.fsum(dts) * 4.0, period))
        assert min(gap, period - gap) < 1e-6  # circular distance: fmod may round either side


def test_once_holds_the_last_frame_and_play_restarts() -> None:
    clock, wall = make(duration=2.0, loop="once")
    wall.now += 5.0
    t, _ = clock.next_frame()
    assert t == 2.0 and not clock.playing
    wall.now += 1.0
    assert clock.next_frame()[0] == 2.0
    clock.play()
    assert clock.t == 0.0 and clock.playing


def test_paused_time_is_not_played_back() -> None:
    clock, wall = make()
    wall.now += 1.0
    clock.next_frame()
    clock.pause()
    wall.now += 10.0
    assert clock.next_frame()[0] == pytest.approx(1.0)
    clock.play()
    wall.now += 0.5
    assert clock.next_frame()[0] == pytest.approx(1.5)


def test_step_pauses_and_moves_on_the_frame_grid() -> None:
    clock, wall = make(fps=24.0)
    wall.now += 0.51  # between frames 12 and 13
    clock.next_frame()
    clock.step(+1)
    assert not clock.playing
    assert clock.t == pytest.approx(13 / 24) and clock.frame == 13
    clock.step(-3)
    assert clock.frame == 10
    clock.step(-100)
    assert clock.t == 0.0
    clock.to_end()  # looping: the last frame is the one before the wrap
    assert clock.t == 1439 / 24 and clock.frame == clock.last_frame == 1439
    assert clock.frame_count == 1440


@pytest.mark.parametrize(("loop", "frames"), [("once", 1441), ("loop", 1440),
                                              ("ping-pong", 1440)])
def test_a_once_timeline_ends_on_its_last_key_and_a_loop_before_the_wrap(
    loop: str, frames: int
) -> None:
    """Frames 0..round(duration·fps) inclusive for once (60 s at 24 fps: frame 1440 at t = 60
    is the last key); looping, frame 1440 would be frame 0 again."""
    clock, wall = make(fps=24.0, loop=loop)
    assert clock.frame_count == frames and clock.last_frame == frames - 1
    clock.to_end()
    assert clock.frame == clock.last_frame and clock.t == clock.last_frame / 24
    if loop == "once":
        clock.play()
        wall.now += 61.0
        clock.next_frame()
        assert clock.t == 60.0 and clock.frame == clock.last_frame == 1440


def test_speed_steps_through_the_table_and_stops_at_its_ends() -> None:
    clock, _ = make()
    seen = []
    for _ in range(len(SPEEDS) + 2):
        clock.faster()
        seen.append(clock.speed)
    assert seen[-1] == max(SPEEDS) and sorted(set(seen)) == [s for s in SPEEDS if s > 1.0]
    for _ in range(2 * len(SPEEDS)):
        clock.slower()
    assert clock.speed == min(SPEEDS)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"duration": 0.0},
        {"duration": float("nan")},
        {"fps": -1.0},
        {"speed": 0.0},
        {"loop": "bounce"},
    ],
)
def test_bad_settings_raise_one_clear_error(kwargs: dict[str, object]) -> None:
    args: dict[str, object] = {"duration": 10.0, "fps": 30.0, **kwargs}
    with pytest.raises(ViewerError) as err:
        Clock(**args)  # type: ignore[arg-type]
    text = str(err.value)
    assert any(word in text for word in ("duration", "fps", "speed", "loop"))


def test_seek_rejects_nan_and_clamps_to_the_timeline() -> None:
    clock, _ = make(duration=3.0)
    clock.seek(-1.0)
    assert clock.t == 0.0
    clock.seek(99.0)
    assert clock.t == 3.0
    with pytest.raises(ViewerError, match="finite"):
        clock.seek(float("nan"))
