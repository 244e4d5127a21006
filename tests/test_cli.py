"""The `inbetween` command line: exit codes, one-line errors, sample output, viewer wiring."""

from __future__ import annotations

import argparse
import csv
import io
import json
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from anim import commands
from anim.scene import DEFAULT_SCENE, load_scene, scene_path
from inbetween import cli

LECTURE = str(DEFAULT_SCENE)
BAD = """
[[objects]]
name = "ship"
keys = [{ t = 0.0, p = [0, 0, 0] }, { t = 35.0, p = [1, 0, 0] }, { t = 12.0, p = [2, 0, 0] }]
"""


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = cli.main(args)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def bad_scene(tmp_path: Path) -> Path:
    p = tmp_path / "bad.toml"
    p.write_text(BAD)
    return p


def test_check_ok_and_bad(capsys: pytest.CaptureFixture[str], bad_scene: Path) -> None:
    code, out, err = run(["check", LECTURE, str(scene_path("crowd.json"))], capsys)
    assert code == 0 and err == ""
    assert out.count(": ok") == 2 and "1801 frames" in out
    code, out, err = run(["check", LECTURE, str(bad_scene)], capsys)
    assert code == 2
    assert out.count(": ok") == 1
    assert err.count("\n") == 1 and "Traceback" not in err
    assert 'object "ship", key 2: time 12.0 is not after key 1 (35.0)' in err


def test_debug_adds_the_traceback(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    p = tmp_path / "x.toml"
    p.write_text("fps = -1\n")
    code, _, err = run(["info", str(p)], capsys)
    assert code == 2 and err.count("\n") == 1 and "fps must be > 0" in err
    code, _, err = run(["--debug", "info", str(p)], capsys)
    assert code == 2 and "Traceback" in err and "fps must be > 0" in err
    code, _, err = run(["info", "--debug", str(p)], capsys)
    assert code == 2 and "Traceback" in err


def test_info_reports_objects_keys_families_and_the_lecture_count(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, _ = run(["info", LECTURE], capsys)
    assert code == 0
    assert "1801 frames (6 on keys, 1795 inbetweens)" in out
    assert "6 keys at t = 0, 10, 35, 50, 55, 60" in out
    for fam in ("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs"):
        assert fam in out
    code, out, _ = run(["info", "--json", LECTURE], capsys)
    info = json.loads(out)
    ship = info["objects"][0]
    assert info["frames"] == 1801 and info["inbetweens"] == 1795
    lengths = {r["family"]: r["length"] for r in ship["families"]}
    sc = load_scene(DEFAULT_SCENE)
    assert lengths["bspline"] == pytest.approx(
        sc.objects[0].with_options(spline="bspline").arclength.length)
    assert {r["family"]: r["continuity"] for r in ship["families"]}["linear"] == "C0"


def test_sample_csv_columns_and_half_open_frames(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["sample", LECTURE, "--frames", "298:302"], capsys)
    assert code == 0 and err == ""
    rows = list(csv.reader(io.StringIO(out)))
    assert tuple(rows[0]) == commands.COLUMNS
    assert [int(r[0]) for r in rows[1:]] == [298, 299, 300, 301]
    r300 = rows[3]
    assert float(r300[1]) == 10.0 and r300[2] == "starfighter"
    # Frame 300 is key P2 at t = 10 s: exactly the key's position.
    assert [float(x) for x in r300[3:6]] == pytest.approx([-6.0, 3.0, -6.0], abs=1e-12)
    sc = load_scene(DEFAULT_SCENE)
    ref = sc.evaluate(10.0)
    assert [float(x) for x in r300[6:16]] == pytest.approx(
        [*ref.quaternions[0], 1.0, 1.0, 1.0, ref.u[0], ref.s[0], ref.speed[0]], rel=1e-15)


SCALED = """
fps = 10
[[objects]]
name = "box"
[objects.scale]
times = [0.0, 1.0]
values = [[1.0, 1.0, 1.0], [3.0, 2.0, 1.0]]
interpolation = "linear"
"""


def test_sample_scale_columns_follow_a_scale_channel(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "scaled.toml"
    path.write_text(SCALED)
    code, out, err = run(["sample", str(path), "--at", "0,0.25,1,2", "--format", "json"], capsys)
    assert code == 0 and err == ""
    rows = json.loads(out)
    got = np.array([[r["sx"], r["sy"], r["sz"]] for r in rows])
    # LINEAR scale (glTF Appendix C): (1 - tau) v0 + tau v1, clamped after the last key.
    want = [[1, 1, 1], [1.5, 1.25, 1], [3, 2, 1], [3, 2, 1]]
    assert np.allclose(got, want, rtol=0, atol=1e-12)


def test_sample_options_json_fps_and_objects(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(["sample", LECTURE, "--fps", "2", "--frames", ":3", "--format", "json",
                        "--spline", "bspline", "--timing", "arclength"], capsys)
    assert code == 0
    rows = json.loads(out)
    assert [r["frame"] for r in rows] == [0, 1, 2] and rows[1]["t"] == 0.5
    sc = load_scene(DEFAULT_SCENE).with_options(spline="bspline", timing="arclength")
    assert rows[2]["s"] == pytest.approx(sc.evaluate(1.0).s[0])
    code, out, _ = run(["sample", str(scene_path("bouncing_ball.toml")), "--frames", "5",
                        "--object", "ball (linear)"], capsys)
    lines = out.strip().split("\n")
    assert len(lines) == 2 and lines[1].startswith("5,")
    code, out, _ = run(["sample", LECTURE], capsys)
    assert code == 0 and out.count("\n") == 1 + 1801  # frames 0..1800: P6 at 60 s too


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["sample", LECTURE, "--frames", "0:2000"], "need 0 <= A < B <= 1801"),
        (["sample", LECTURE, "--frames", "a:b"], "expected A:B"),
        (["sample", LECTURE, "--spline", "bsplin"], "did you mean 'bspline'"),
        (["sample", LECTURE, "--timing", "fast"], "timing 'fast'"),
        (["sample", LECTURE, "--fps", "0"], "--fps"),
        (["sample", LECTURE, "--object", "nobody"], "no such object"),
        (["sample", LECTURE, "--format", "xml"], "invalid choice"),
        (["frobnicate"], "invalid choice"),
        (["check"], "required"),
        (["info", "/does/not/exist.toml"], "no such scene file"),
    ],
)
def test_bad_input_and_usage_exit_2_with_one_line(
    capsys: pytest.CaptureFixture[str], args: list[str], needle: str
) -> None:
    code, _, err = run(args, capsys)
    assert code == 2
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_help_everywhere(capsys: pytest.CaptureFixture[str]) -> None:
    for args in (["--help"], ["check", "--help"], ["info", "--help"], ["sample", "--help"]):
        code, out, _ = run(args, capsys)
        assert code == 0 and "usage:" in out
    code, out, _ = run(["--version"], capsys)
    assert code == 0 and "inbetween" in out


def _fake_viewer(monkeypatch: pytest.MonkeyPatch, name: str) -> list[argparse.Namespace]:
    calls: list[argparse.Namespace] = []
    mod = types.ModuleType(name)

    def add_arguments(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("scene", nargs="?", default=None)
        parser.add_argument("--size", default="640x360")

    def run_(args: argparse.Namespace) -> int:
        calls.append(args)
        return 0

    mod.add_arguments = add_arguments  # type: ignore[attr-defined]
    mod.run = run_  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, name, mod)
    return calls


def test_no_arguments_views_the_default_scene(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    calls = _fake_viewer(monkeypatch, "viewer.view_cli")
    code, _, _ = run([], capsys)
    assert code == 0 and len(calls) == 1
    assert Path(calls[0].scene) == DEFAULT_SCENE
    calls.clear()
    run(["view", LECTURE, "--size", "320x200"], capsys)
    assert calls[0].size == "320x200"


def test_render_subcommand_dispatches_to_viewer(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    calls = _fake_viewer(monkeypatch, "viewer.render_cli")
    code, _, _ = run(["render", LECTURE], capsys)
    assert code == 0 and calls[0].scene == LECTURE


def test_viewer_anim_errors_exit_2_and_missing_viewer_exits_1(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from anim.errors import AnimError

    mod = types.ModuleType("viewer.render_cli")
    mod.add_arguments = lambda p: p.add_argument("scene", nargs="?")  # type: ignore[attr-defined]

    def boom(args: argparse.Namespace) -> int:
        raise AnimError("--out: the file exists; use --overwrite")

    mod.run = boom  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "viewer.render_cli", mod)
    code, _, err = run(["render"], capsys)
    assert code == 2 and err == "inbetween: --out: the file exists; use --overwrite\n"
    monkeypatch.setitem(cli.VIEWER_COMMANDS, "view", ("viewer.no_such_module", "x"))
    code, _, err = run([], capsys)
    assert code == 1 and "viewer.no_such_module" in err and err.count("\n") == 1


def test_internal_errors_exit_1_and_interrupts_130(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def crash(args: argparse.Namespace) -> int:
        raise RuntimeError("kaboom")

    monkeypatch.setattr(commands, "cmd_info", crash)
    code, _, err = run(["info", LECTURE], capsys)
    assert code == 1 and "internal error: RuntimeError: kaboom" in err and err.count("\n") == 1
    code, _, err = run(["--debug", "info", LECTURE], capsys)
    assert code == 1 and "Traceback" in err

    def interrupt(args: argparse.Namespace) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(commands, "cmd_info", interrupt)
    code, _, _ = run(["info", LECTURE], capsys)
    assert code == 130


def test_real_process_exit_codes_and_no_gl_imports(bad_scene: Path) -> None:
    code = (
        "import sys\n"
        "from inbetween.cli import main\n"
        f"rc = main(['check', {LECTURE!r}])\n"
        f"rc2 = main(['sample', {LECTURE!r}, '--frames', '0:2'])\n"
        "assert 'moderngl' not in sys.modules and 'glfw' not in sys.modules, 'GL imported'\n"
        "sys.exit(rc + rc2)\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    p = subprocess.run([sys.executable, "-m", "inbetween", "check", str(bad_scene)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.count("\n") == 1


def test_sample_rows_match_scene_evaluate_many() -> None:
    sc = load_scene(scene_path("slerp_vs_squad.toml"))
    rows = list(commands.sample_rows(sc, range(10, 20), sc.fps, chunk=3))
    assert len(rows) == 20
    r = sc.evaluate_many(np.arange(10, 20) / sc.fps)
    got = np.array([row[3:6] for row in rows]).reshape(10, 2, 3)
    assert np.array_equal(got, r.positions)


def test_anim_never_names_viewer_and_the_console_script_is_inbetween() -> None:
    """`anim` is the room below: no import of `viewer`, not even by string."""
    import tomllib

    root = Path(commands.__file__).resolve().parent
    naming = [str(p.relative_to(root)) for p in root.rglob("*.py")
              if "viewer" in p.read_text(encoding="utf-8").lower()]
    assert naming == []
    project = tomllib.loads((root.parent / "pyproject.toml").read_text())
    assert project["project"]["scripts"] == {"inbetween": "inbetween.cli:main"}
    assert "inbetween" in project["tool"]["setuptools"]["packages"]
    assert "inbetween" in project["tool"]["mypy"]["packages"]


def test_viewer_errors_are_their_own_family_and_exit_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from anim.errors import AnimError
    from viewer.clock import ClockError
    from viewer.errors import ViewerError
    from viewer.view_cli import ViewArgumentError
    from viewer.writers import CaptureError

    for err in (CaptureError, ClockError, ViewArgumentError):
        assert issubclass(err, ViewerError) and not issubclass(err, AnimError)
    mod = types.ModuleType("viewer.render_cli")
    mod.add_arguments = lambda p: p.add_argument("scene", nargs="?")  # type: ignore[attr-defined]

    def boom(args: argparse.Namespace) -> int:
        raise CaptureError("output 'x.gif' already exists (pass --overwrite to replace it)")

    mod.run = boom  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "viewer.render_cli", mod)
    code, _, err = run(["render"], capsys)
    assert code == 2 and err == "inbetween: output 'x.gif' already exists (pass --overwrite " \
        "to replace it)\n"


def _keys_scene(tmp_path: Path, times: list[float], fps: float, loop: str = "once") -> str:
    keys = ", ".join(f"{{ t = {t!r}, p = [{i}, {i % 2}, 0] }}" for i, t in enumerate(times))
    p = tmp_path / f"keys_{fps:g}_{loop}.toml"
    p.write_text(f'fps = {fps}\n[[objects]]\nname = "k"\nloop = "{loop}"\nkeys = [{keys}]\n')
    return str(p)


def test_info_counts_frames_that_sit_on_a_key_time(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Keys at 0, 10.01, 35, 50, 55, 60 s at 30 fps: 5 frames on keys (10.01 s is frame
    300.3); at 24 fps a key at 1.8 s (frame 43.2) is on no frame."""
    scene = _keys_scene(tmp_path, [0.0, 10.01, 35.0, 50.0, 55.0, 60.0], 30.0)
    code, out, _ = run(["info", "--json", scene], capsys)
    info = json.loads(out)
    assert code == 0 and info["key_frames"] == 5 and info["frames"] == 1801
    assert info["inbetweens"] == 1801 - 5
    scene = _keys_scene(tmp_path, [0.0, 1.8, 3.0], 24.0)
    info = json.loads(run(["info", "--json", scene], capsys)[1])
    assert info["key_frames"] == 2 and info["frames"] == 73


def test_the_last_key_of_a_once_track_is_a_frame_and_a_loop_ends_before_the_wrap(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = run(["sample", LECTURE, "--frames", "1800"], capsys)
    assert code == 0, err
    (row,) = list(csv.reader(io.StringIO(out)))[1:]
    assert int(row[0]) == 1800 and float(row[1]) == 60.0
    p6 = load_scene(DEFAULT_SCENE).objects[0].curve.keys[-1]  # P6 at t = 60 s
    assert [float(x) for x in row[3:6]] == pytest.approx(list(p6), abs=1e-12)
    assert run(["sample", LECTURE, "--frames", "1801"], capsys)[0] == 2
    looping = _keys_scene(tmp_path, [0.0, 1.0, 2.0], 30.0, loop="loop")
    assert load_scene(looping).frame_count == 60  # frame 60 would be frame 0 again
    code, out, _ = run(["sample", looping, "--frames", "59:"], capsys)
    assert code == 0 and [r[0] for r in csv.reader(io.StringIO(out))][1:] == ["59"]
    code, out, _ = run(["sample", LECTURE, "--fps", "2"], capsys)
    assert out.count("\n") == 1 + 121  # frames 0..120 at 2 fps


def test_check_a_directory_says_so_and_suggests_its_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for command in (["check", str(tmp_path)], ["info", str(tmp_path)],
                    ["sample", str(tmp_path)]):
        code, _, err = run(command, capsys)
        assert code == 2 and err.count("\n") == 1
        assert "is a directory" in err and str(tmp_path / "*.toml") in err
        assert "file type" not in err


@pytest.mark.parametrize("frames", [["--frames", "-5:2"], ["--frames=-5:2"], ["--frames", "-3"]])
def test_negative_frames_get_the_frames_message(
    capsys: pytest.CaptureFixture[str], frames: list[str]
) -> None:
    code, _, err = run(["sample", LECTURE, *frames], capsys)
    assert code == 2 and err.count("\n") == 1
    assert "--frames '-" in err and "need 0 <= A < B <= 1801" in err
    assert "expected one argument" not in err


def test_fps_refusals_read_the_same_in_sample_and_render(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    for bad in ("0", "-2", "nan", "5000"):
        _, _, sample_err = run(["sample", LECTURE, f"--fps={bad}"], capsys)
        code, _, render_err = run(["render", LECTURE, "--out", str(tmp_path / "o"),
                                   f"--fps={bad}"], capsys)
        assert code == 2 and sample_err == render_err and "--fps" in sample_err
    assert not (tmp_path / "o").exists()


def test_info_labels_bezier_continuity_from_the_handles(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Mirrored handles at the middle key: C1 (the derivatives match); the out handle
    longer but in line: G1; bent: C0 — in info and in describe() (which the HUD shows)."""
    def scene(out: str) -> str:
        p = tmp_path / f"bezier_{len(list(tmp_path.iterdir()))}.toml"
        p.write_text(f"""
[[objects]]
name = "b"
spline = "bezier"
keys = [{{ t = 0.0, p = [0, 0, 0] }},
        {{ t = 1.0, p = [2, 0, 0], handles = [[1, -1, 0], {out}] }},
        {{ t = 2.0, p = [4, 0, 0] }}]
""")
        return str(p)

    for out, label in (("[3, 1, 0]", "C1"), ("[4, 2, 0]", "G1"), ("[3, 0, 0]", "C0")):
        code, text, err = run(["info", "--json", scene(out)], capsys)
        assert code == 0, err
        (obj,) = json.loads(text)["objects"]
        bezier = {r["family"]: r for r in obj["families"]}["bezier"]
        assert bezier["continuity"] == label and f", {label}, " in obj["curve"]


@pytest.mark.parametrize("spelling", ["catmullrom", "Catmull-Rom", "catmull_rom", "B-Spline"])
def test_spline_option_takes_every_spelling_make_curve_takes(
    spelling: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from anim.curves import make_curve, normalize_family

    canonical = normalize_family(spelling)
    assert make_curve(spelling, [[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 0, 0]]).family == canonical
    code, out, err = run(["sample", LECTURE, "--spline", spelling, "--frames", "300"], capsys)
    assert code == 0, err
    ref = load_scene(DEFAULT_SCENE).with_options(spline=canonical).evaluate(10.0)
    row = list(csv.reader(io.StringIO(out)))[1]
    assert [float(x) for x in row[3:6]] == pytest.approx(ref.positions[0].tolist(), rel=1e-15)


def test_render_and_sample_help_list_the_spline_and_timing_values(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from anim.curves import FAMILIES
    from anim.scene_schema import TIMINGS

    for command in ("render", "sample"):
        code, out, _ = run([command, "--help"], capsys)
        flat = " ".join(out.split())
        assert code == 0
        assert ", ".join(FAMILIES) in flat and ", ".join(TIMINGS) in flat, flat


@pytest.mark.parametrize("at", [["--at=-0.5,1,10,60.25"], ["--at", "-0.5,1,10,60.25"]])
def test_sample_at_times_rows_equal_evaluate_many_with_no_frame_number(
    capsys: pytest.CaptureFixture[str], at: list[str]
) -> None:
    times = [-0.5, 1.0, 10.0, 60.25]
    code, out, err = run(["sample", LECTURE, *at], capsys)
    assert code == 0, err
    rows = list(csv.reader(io.StringIO(out)))[1:]
    assert [r[0] for r in rows] == [""] * 4 and [float(r[1]) for r in rows] == times
    ref = load_scene(DEFAULT_SCENE).evaluate_many(np.array(times))
    got = np.array([[float(x) for x in r[3:16]] for r in rows])
    want = np.hstack([ref.positions[:, 0], ref.quaternions[:, 0], np.ones((4, 3)),
                      ref.u[:, :1], ref.s[:, :1], ref.speed[:, :1]])
    assert np.array_equal(got, want)


def test_sample_at_times_json_any_scene_and_objects(capsys: pytest.CaptureFixture[str]) -> None:
    crowd = scene_path("crowd.json")
    sc = load_scene(crowd)
    pick = [sc.names[3], sc.names[0]]
    code, out, err = run(["sample", str(crowd), "--at", "0.3,7", "--format", "json",
                          "--object", pick[0], "--object", pick[1]], capsys)
    assert code == 0, err
    rows = json.loads(out)
    assert [(r["frame"], r["t"], r["object"]) for r in rows] == [
        (None, 0.3, pick[0]), (None, 0.3, pick[1]), (None, 7.0, pick[0]), (None, 7.0, pick[1])]
    ref = sc.evaluate(7.0)
    assert [rows[2][k] for k in ("x", "y", "z")] == ref.positions[3].tolist()


@pytest.mark.parametrize(
    ("args", "needle"),
    [(["--at", "1,x"], "--at '1,x': expected times"), (["--at", "1,nan"], "finite"),
     (["--at", ""], "expected times"), (["--at", "1", "--frames", "2"], "give one of them"),
     (["--at", "1", "--fps", "24"], "no frame rate applies")],
)
def test_sample_at_refusals(
    capsys: pytest.CaptureFixture[str], args: list[str], needle: str
) -> None:
    code, out, err = run(["sample", LECTURE, *args], capsys)
    assert code == 2 and needle in err and err.count("\n") == 1 and out == ""
