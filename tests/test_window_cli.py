"""`inbetween view` options: parsing, refusals as ViewerError / usage errors, --keys; and the
parsers and stand-alone entry both CLIs share (viewer.cli_args)."""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable

import pytest
from hypothesis import given
from hypothesis import strategies as st

from anim.errors import AnimError
from viewer import cli_args, render_cli, view_cli
from viewer.errors import ViewerError
from viewer.hotkeys import help_lines
from viewer.writers import CaptureError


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
    with pytest.raises(ViewerError, match="--speed"):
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


# ------------------------------------------------- the shared parsers (viewer.cli_args)

sides = st.integers(1, 20000)
separators = st.sampled_from(["x", "X", "×", " x ", "x "])


@given(sides, sides, separators)
def test_sizes_in_range_parse_to_their_sides_and_others_are_refused_with_the_range(
    w: int, h: int, sep: str
) -> None:
    text = f"{w}{sep}{h}"
    if 16 <= min(w, h) and max(w, h) <= 16384:
        assert cli_args.parse_size(text, smallest=16, largest=16384) == (w, h)
    else:
        with pytest.raises(cli_args.ArgumentError) as err:
            cli_args.parse_size(text, smallest=16, largest=16384)
        assert str(err.value) == f"--size {text!r}: size must be 16x16 to 16384x16384"
    assert cli_args.parse_size(text) == (w, h)  # no upper bound unless asked


@pytest.mark.parametrize("bad", ["1280", "x720", "12.5x10", "-4x4", "axb", "1x2x3", ""])
def test_a_size_that_is_not_w_x_h_names_the_form(bad: str) -> None:
    with pytest.raises(cli_args.ArgumentError, match=r"WIDTHxHEIGHT.*1280x720") as err:
        cli_args.parse_size(bad)
    assert str(err.value).startswith(f"--size {bad!r}: ")
    with pytest.raises(CaptureError, match="--size"):  # render's own error class, same words
        cli_args.parse_size(bad, error=CaptureError)


def test_a_size_below_the_minimum_names_the_minimum_and_the_option() -> None:
    with pytest.raises(
        cli_args.ArgumentError, match=r"^--out-size '0x10': size must be at least 1x1$"
    ):
        cli_args.parse_size("0x10", option="--out-size")
    with pytest.raises(cli_args.ArgumentError, match=r"^size must be at least 1x1, got '0x10'$"):
        cli_args.parse_size("0x10", option=None)


@given(st.floats(min_value=0, max_value=1e9, allow_nan=False))
def test_seconds_accept_every_finite_non_negative_number(value: float) -> None:
    assert cli_args.parse_seconds(repr(value)) == value


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("-1", "expected seconds >= 0, got '-1'"),
        ("inf", "expected seconds >= 0, got 'inf'"),
        ("nan", "expected seconds >= 0, got 'nan'"),
        ("soon", "expected seconds (a number), got 'soon'"),
    ],
)
def test_bad_seconds_say_what_would_do(text: str, message: str) -> None:
    with pytest.raises(cli_args.ArgumentError) as err:
        cli_args.parse_seconds(text)
    assert str(err.value) == message
    with pytest.raises(cli_args.ArgumentError, match=rf"^--at {text!r}: "):
        cli_args.parse_seconds(text, option="--at")


@given(st.integers(-1000, 1000))
def test_positive_ints_are_the_whole_numbers_from_one(n: int) -> None:
    if n >= 1:
        assert cli_args.parse_positive_int(str(n)) == n
    else:
        with pytest.raises(cli_args.ArgumentError, match=rf"^expected a number >= 1, got '{n}'$"):
            cli_args.parse_positive_int(str(n))


@pytest.mark.parametrize("text", ["2.5", "three", ""])
def test_a_positive_int_that_is_not_whole_says_so(text: str) -> None:
    with pytest.raises(cli_args.ArgumentError, match=rf"^expected a whole number, got {text!r}$"):
        cli_args.parse_positive_int(text)


def test_argparse_shows_the_parsers_own_message_as_a_usage_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as stop:
        parse("--max-frames", "2.5")
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "argument --max-frames: expected a whole number, got '2.5'" in err


@pytest.mark.parametrize(
    ("entry", "argv", "line"),
    [
        (view_cli.main, ["no-such-scene.toml"], r"^inbetween: .*no-such-scene\.toml"),
        (render_cli.main, ["--out", "x.gif", "--size", "0x5"],
         r"^inbetween render: error: --size '0x5': size must be 16x16 to 16384x16384$"),
    ],
)  # fmt: skip
def test_each_cli_run_on_its_own_prints_one_line_and_exits_2(
    entry: Callable[[list[str]], int],
    argv: list[str],
    line: str,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    assert entry(argv) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and re.match(line, err[0]), err


@pytest.mark.parametrize("size", ["8x8", "15x600", "16385x16"])
def test_view_and_render_accept_the_same_sizes(
    size: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """One range for both commands: 16x16 to 16384x16384 (render took 1x1 before)."""
    with pytest.raises(SystemExit):
        parse("--size", size)
    view_err = capsys.readouterr().err
    with pytest.raises(CaptureError) as render_err:
        render_cli.parse_size(size)
    assert "16x16 to 16384x16384" in view_err and "16x16 to 16384x16384" in str(render_err.value)
    assert parse("--size", "16x16").size == render_cli.parse_size("16x16") == (16, 16)
