"""`inbetween view` options: parsing, refusals as AnimError / usage errors, --keys."""

from __future__ import annotations

import argparse

import pytest

from anim.errors import AnimError
from viewer import view_cli
from viewer.hotkeys import help_lines


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="inbetween view")
    view_cli.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_defaults_open_the_default_scene_at_1280x720_with_default_samples() -> None:
    args = parse()
    assert args.scene is None and args.size == (1280, 720) and args.samples is None
    assert args.max_frames is None and args.quit_after is None and not args.paused


def test_options_parse_to_what_the_window_needs() -> None:
    args = parse("scenes/x.toml", "--size", "640x360", "--at", "12.5", "--max-frames", "3",
                 "--quit-after", "2", "--samples", "4", "--paused", "--no-watch")  # fmt: skip
    assert (args.scene, args.size, args.at, args.max_frames, args.quit_after, args.samples) == (
        "scenes/x.toml", (640, 360), 12.5, 3, 2.0, 4)  # fmt: skip
    assert args.paused and args.no_watch


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (("--size", "big"), "1280x720"),
        (("--size", "8x8"), "16x16"),
        (("--at", "-1"), ">= 0"),
        (("--max-frames", "0"), ">= 1"),
        (("--samples", "3"), "choose from"),
    ],
)
def test_bad_options_are_usage_errors_that_say_what_would_do(
    argv: tuple[str, ...], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as stop:
        parse(*argv)
    assert stop.value.code == 2
    assert needle in capsys.readouterr().err


@pytest.mark.parametrize("speed", ["0", "-2", "nan", "inf"])
def test_a_speed_that_cannot_play_is_an_anim_error(speed: str) -> None:
    with pytest.raises(AnimError, match="--speed"):
        view_cli.run(parse("--speed", speed))


def test_keys_prints_the_table_without_opening_a_window(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    assert view_cli.run(parse("--keys")) == 0
    assert capsys.readouterr().out.splitlines() == help_lines()


def test_a_missing_scene_is_an_anim_error_before_any_window(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)  # the scene is checked first, display second
    with pytest.raises(AnimError, match=r"no-such-scene\.toml"):
        view_cli.run(parse("no-such-scene.toml"))
