"""glTF through the real command line: check / info / sample / render / view accept .gltf and
.glb (`--animation NAME|INDEX` picks the clip), and `inbetween export` writes files that
re-import equal to `sample` at frame times and pass the Khronos glTF-Validator."""

from __future__ import annotations

import csv
import io
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image
from test_gltf_export import validate  # noqa: F401  (the module's validator fixture)
from test_window import _viewer_env

from anim.curves import FAMILIES
from anim.gltf import import_gltf
from anim.scene import load_scene, scene_path
from viewer.session import Session

DATA = Path(__file__).parent / "data" / "gltf"
BOX = DATA / "BoxAnimated" / "glTF-Binary" / "BoxAnimated.glb"
INTERPOLATION = DATA / "InterpolationTest" / "glTF-Binary" / "InterpolationTest.glb"
LECTURE = scene_path("lecture.toml")
FRAME_TOL = 2e-5  # float32 storage of values up to ~100 units
POSE_COLUMNS = ("x", "y", "z", "sx", "sy", "sz")
QUAT_COLUMNS = ("qx", "qy", "qz", "qw")


def cli(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "inbetween", *map(str, args)],
                          capture_output=True, text=True, timeout=300, check=False, cwd=cwd)


def sample_table(*args: str | Path) -> dict[str, np.ndarray]:
    done = cli("sample", *args)
    assert done.returncode == 0, done.stderr
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    out: dict[str, np.ndarray] = {}
    for col in ("t", *POSE_COLUMNS, *QUAT_COLUMNS):
        out[col] = np.array([float(r[col]) for r in rows])
    out["object"] = np.array([r["object"] for r in rows])
    return out


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_exported_lecture_reimports_equal_to_sample_at_frame_times(tmp_path: Path,
                                                                   suffix: str) -> None:
    out = tmp_path / f"lecture{suffix}"
    done = cli("export", LECTURE, "--out", out)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"{out}: 1 node, 2 animated channels")
    assert '"starfighter" translation: exact CUBICSPLINE' in done.stdout
    frames = np.arange(0, load_scene(LECTURE).frame_count, 7) / 30.0
    at = "--at=" + ",".join(repr(float(t)) for t in frames)
    want, got = sample_table(LECTURE, at), sample_table(out, at)
    assert list(got["object"]) == list(want["object"]) == ["starfighter"] * frames.size
    for col in POSE_COLUMNS:
        np.testing.assert_allclose(got[col], want[col], atol=FRAME_TOL, err_msg=col)
    qa = np.stack([want[c] for c in QUAT_COLUMNS], axis=1)
    qb = np.stack([got[c] for c in QUAT_COLUMNS], axis=1)
    sign = np.where(np.einsum("ij,ij->i", qa, qb) < 0, -1.0, 1.0)[:, None]
    assert np.abs(qa - sign * qb).max() < FRAME_TOL


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_cli_exports_pass_the_khronos_validator(tmp_path: Path, validate: Any,  # noqa: F811
                                                suffix: str) -> None:
    for name, args in (("lecture", [LECTURE]), ("baked", [LECTURE, "--spline", "bspline",
                                                          "--timing", "arclength"]),
                       ("box", [BOX])):
        out = tmp_path / f"{name}{suffix}"
        done = cli("export", *args, "--out", out, "--fps", "24")
        assert done.returncode == 0, done.stderr
        issues = validate(out)
        assert issues["numErrors"] == 0, (name, issues["messages"])


def test_export_refusals_are_one_line_exit_2_and_write_nothing(tmp_path: Path) -> None:
    (tmp_path / "there.glb").write_bytes(b"keep")
    cases = [
        (["--out", tmp_path / "there.glb"], "already exists; pass --overwrite"),
        (["--out", tmp_path / "x.obj"], "needs a .gltf or .glb"),
        (["--out", tmp_path / "no" / "x.glb"], "cannot write there"),
        (["--out", tmp_path / "x.glb", "--fps", "0"], "--fps 0"),
        (["--out", tmp_path / "x.glb", "--timing", "sideways"], "timing 'sideways'"),
        (["--out", tmp_path / "x.glb", "--animation", "1"], "glTF files"),
    ]
    for extra, needle in cases:
        done = cli("export", LECTURE, *extra)
        assert done.returncode == 2, (extra, done.stdout, done.stderr)
        assert done.stderr.count("\n") == 1 and needle in done.stderr, (extra, done.stderr)
        assert done.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["there.glb"]
    assert (tmp_path / "there.glb").read_bytes() == b"keep"
    done = cli("export", LECTURE, "--out", tmp_path / "there.glb", "--overwrite")
    assert done.returncode == 0 and (tmp_path / "there.glb").read_bytes()[:4] == b"glTF"


def test_export_of_a_gltf_keeps_its_channels_exact(tmp_path: Path) -> None:
    done = cli("export", INTERPOLATION, "--animation", "CubicSpline Rotation",
               "--out", tmp_path / "r.gltf")
    assert done.returncode == 0, done.stderr
    assert "rotation: exact CUBICSPLINE, 5 keys" in done.stdout
    want = sample_table(INTERPOLATION, "--animation", "4", "--at=-0.5,0.3,1.1,2.7,9")
    got = sample_table(tmp_path / "r.gltf", "--at=-0.5,0.3,1.1,2.7,9")
    for col in (*POSE_COLUMNS, *QUAT_COLUMNS):
        np.testing.assert_allclose(got[col], want[col], atol=1e-6, err_msg=col)


def test_check_info_and_sample_read_gltf_and_pick_clips() -> None:
    done = cli("check", BOX, LECTURE)
    assert done.returncode == 0, done.stderr
    assert f"{BOX}: ok (4 objects" in done.stdout  # the outer box is static
    info = cli("info", INTERPOLATION, "--animation", "Step Translation")
    assert info.returncode == 0, info.stderr
    assert 'animation 6 "Step Translation": 1 channels' in info.stdout
    assert 'node "Cube.006" translation: STEP, 5 keys' in info.stdout
    assert "InterpolationTest: Step Translation" in info.stdout  # the picked clip's title
    by_index = cli("info", INTERPOLATION, "--animation", "6")
    assert by_index.stdout == info.stdout
    bad = cli("sample", INTERPOLATION, "--animation", "Bounce")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1
    assert "no animation named 'Bounce'; animations: 'Step Scale'" in bad.stderr
    out = cli("info", BOX, "--json")
    assert out.returncode == 0 and '"gltf": [' in out.stdout


def test_sample_of_a_gltf_is_world_space_under_its_parents() -> None:
    table = sample_table(BOX, "--at=1.5")
    x = {n: table["y"][i] for i, n in enumerate(table["object"])}
    assert x["node1"] == pytest.approx(x["node0"]) and x["node0"] > 0  # child rides the parent


def test_every_family_builds_on_imported_channels_and_hotkeys_switch_them() -> None:
    keys = import_gltf(BOX).data["objects"][0]["translation"]  # node0, the animated root
    session = Session(load_scene(BOX), BOX)
    for family in FAMILIES:
        session.set_family(family)
        assert session.current("spline") == family, session.message
        assert not session.message.startswith("cannot"), session.message
        poses = session.scene.evaluate_many(np.asarray(keys["times"], dtype=np.float64))
        if family in ("linear", "hermite", "catmull-rom", "bezier"):  # interpolating
            np.testing.assert_allclose(poses.positions[:, 0], keys["values"], atol=1e-6)


def test_render_a_gltf_offscreen(tmp_path: Path) -> None:
    done = cli("render", BOX, "--animation", "0", "--frames", "30:31", "--size", "160x90",
               "--out", tmp_path / "png")
    if done.returncode == 1 and "EGL" in done.stderr:
        pytest.skip(done.stderr)
    assert done.returncode == 0, done.stderr
    frames = sorted((tmp_path / "png").glob("*.png"))
    assert len(frames) == 1
    img = np.asarray(Image.open(frames[0]).convert("RGB"), dtype=np.int32)
    assert img.shape == (90, 160, 3) and np.ptp(img.reshape(-1, 3), axis=0).max() > 40


def test_view_opens_a_glb_in_a_real_window(tmp_path: Path, display: str) -> None:
    shot = tmp_path / "box.png"
    done = subprocess.run([sys.executable, "-m", "inbetween", "view", str(BOX), "--animation",
                           "0", "--size", "160x90", "--no-watch", "--screenshot", str(shot)],
                          env=_viewer_env(display), capture_output=True, text=True,
                          timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    img = np.asarray(Image.open(shot).convert("RGB"), dtype=np.int32)
    assert np.ptp(img.reshape(-1, 3), axis=0).max() > 40


def test_ci_fails_rather_than_skips_without_the_validator() -> None:
    env = {**os.environ, "CI": "true", "PATH": "/nonexistent"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           str(Path(__file__).parent / "test_gltf_export.py"), "-k",
                           "validator_does_catch"], env=env, capture_output=True, text=True,
                          timeout=300, check=False, cwd=Path(__file__).parent.parent)
    assert done.returncode == 1 and "1 error" in done.stdout, done.stdout[-800:]


def test_check_applies_animation_to_gltf_files_only() -> None:
    done = cli("check", INTERPOLATION, LECTURE, "--animation", "Linear Translation")
    assert done.returncode == 0, done.stderr
    assert f"{INTERPOLATION}: ok (10 objects" in done.stdout and f"{LECTURE}: ok" in done.stdout


def test_the_window_reloads_the_clip_it_was_opened_with() -> None:
    scene = load_scene(INTERPOLATION, "Step Rotation")
    session = Session(scene, INTERPOLATION, animation="Step Rotation")
    assert session.reload()
    assert session.base.title == scene.title == "InterpolationTest: Step Rotation"
