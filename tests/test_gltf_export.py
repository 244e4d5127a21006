"""glTF export: Khronos glTF-Validator clean, exact where the math maps, baked within 1e-3.

Round trips are checked with the spec sampler of tests/gltf_oracle.py on the re-imported
channels, against the scene's own evaluation — at frame times (equal to float32 rounding)
and between frames (within 1e-3, the issue's bound).

The validator is the npm package `gltf-validator`, found in $GLTF_VALIDATOR_DIR or
~/.cache/inbetween/npm (installed there with `npm install --prefix DIR gltf-validator@...`
when npm is available); without node/npm these tests skip and say so — except in CI
(CI set, as .ci/run sets it), where a missing validator fails them.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from gltf_oracle import sample_channel

from anim.errors import SceneError
from anim.gltf import import_gltf
from anim.gltf_export import export_scene
from anim.scene import Scene, load_scene, loads_scene, scene_path

VALIDATE_JS = r"""
const fs = require('fs');
const validator = require(process.argv[2]);
const file = process.argv[3];
validator.validateBytes(new Uint8Array(fs.readFileSync(file)),
                        {uri: file, maxIssues: 0, writeTimestamp: false})
  .then((r) => console.log(JSON.stringify(r.issues)))
  .catch((e) => { console.error(String(e)); process.exit(3); });
"""
VALIDATOR_PACKAGE = "gltf-validator@2.0.0-dev.3.10"  # the Khronos release this was checked with
SCENES = ("lecture.toml", "bouncing_ball.toml", "catmull_rom_cusp.toml", "slerp_vs_squad.toml",
          "nurbs_circle.toml")
FRAME_TOL = 2e-5  # float32 storage of values up to ~100 units
BETWEEN_TOL = 1e-3  # the issue's bound for playback between samples


def unavailable(why: str) -> None:
    """Skip locally; in CI (CI set) the validator is required, so fail instead."""
    if os.environ.get("CI"):  # as tests/test_window.py: any non-empty CI
        pytest.fail(f"CI is set but {why}")
    pytest.skip(why)


def validator_dir() -> Path:
    return Path(os.environ.get("GLTF_VALIDATOR_DIR",
                               Path.home() / ".cache" / "inbetween" / "npm"))


@pytest.fixture(scope="module")
def validate(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """validate(path) -> the validator's issues dict (numErrors, messages, ...)."""
    node = shutil.which("node")
    if node is None:
        unavailable("node is not installed: cannot run the Khronos glTF-Validator (npm "
                    "package gltf-validator)")
        raise AssertionError  # not reached
    folder = validator_dir()
    package = folder / "node_modules" / "gltf-validator"
    if not package.is_dir():
        npm = shutil.which("npm")
        if npm is None:
            unavailable(f"gltf-validator is not in {folder} and npm is not installed")
            raise AssertionError  # not reached
        done = subprocess.run([npm, "install", "--prefix", str(folder), VALIDATOR_PACKAGE],
                              capture_output=True, text=True, timeout=300, check=False)
        if done.returncode != 0 or not package.is_dir():
            unavailable(f"npm could not install gltf-validator: {done.stderr.strip()[-300:]}")
    script = tmp_path_factory.mktemp("validator") / "validate.js"
    script.write_text(VALIDATE_JS)

    def run(path: Path) -> dict[str, Any]:
        done = subprocess.run([node, str(script), str(package), str(path)],
                              capture_output=True, text=True, timeout=300, check=False)
        assert done.returncode == 0, done.stderr
        issues: dict[str, Any] = json.loads(done.stdout)
        return issues

    return run


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
def test_exports_pass_the_khronos_validator(tmp_path: Path, validate: Any, name: str,
                                            suffix: str) -> None:
    out = export_scene(load_scene(scene_path(name)), tmp_path / f"x{suffix}").path
    issues = validate(out)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]


def test_the_validator_does_catch_a_broken_export(tmp_path: Path, validate: Any) -> None:
    out = export_scene(load_scene(scene_path("lecture.toml")), tmp_path / "x.gltf").path
    doc = json.loads(out.read_text())
    doc["accessors"][0]["min"] = [0.0, 0.0, 0.0]  # POSITION bounds no longer match the data
    out.write_text(json.dumps(doc))
    issues = validate(out)
    assert issues["numErrors"] > 0
    assert any(m["code"] == "ACCESSOR_MIN_MISMATCH" for m in issues["messages"])


# --------------------------------------------------------------------------- round trips


def sampled(objects: dict[str, dict[str, Any]], name: str, path: str,
            times: np.ndarray) -> np.ndarray:
    return np.array([sample_channel(objects[name][path], path, float(t)) for t in times])


def same_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a − ±b| per row (q and −q are one rotation)."""
    sign = np.where(np.einsum("ij,ij->i", a, b) < 0, -1.0, 1.0)[:, None]
    return np.abs(a - sign * b).max(axis=1)


def round_trip_errors(scene: Scene, out: Path, times: np.ndarray) -> tuple[float, float]:
    objs = {o["name"]: o for o in import_gltf(out).data["objects"]}
    poses = scene.evaluate_many(times)
    ep = eq = 0.0
    for oi, name in enumerate(scene.names):
        p = sampled(objs, name, "translation", times)
        ep = max(ep, float(np.abs(p - poses.positions[:, oi]).max()))
        if "rotation" in objs[name]:
            q = sampled(objs, name, "rotation", times)
        else:
            q = np.tile([0.0, 0.0, 0.0, 1.0], (times.shape[0], 1))
        eq = max(eq, float(same_rotation(q, poses.quaternions[:, oi]).max()))
    return ep, eq


@pytest.mark.parametrize("name", SCENES)
def test_round_trip_equals_the_scene_at_frames_and_between(tmp_path: Path, name: str) -> None:
    scene = load_scene(scene_path(name))
    out = export_scene(scene, tmp_path / "x.glb").path
    frames = scene.frame_times()
    assert max(round_trip_errors(scene, out, frames)) < FRAME_TOL
    rng = np.random.default_rng(3)
    between = np.sort(np.concatenate([frames[:-1] + 0.5 / scene.fps,
                                      rng.uniform(0, scene.duration, 400)]))
    ep, eq = round_trip_errors(scene, out, between)
    assert ep < BETWEEN_TOL and eq < BETWEEN_TOL, (ep, eq)


EXACT_SCENE = """
fps = 10
duration = 3.0
[[objects]]
name = "{family}"
spline = "{family}"
orientation = "keys"
rotation = "slerp"
keys = [
  {{ t = 0.0, p = [0, 0, 0], euler = [0, 0, 0] }},
  {{ t = 0.7, p = [2, 1, 0], euler = [0, 90, 0] }},
  {{ t = 1.9, p = [3, -1, 1], euler = [0, 90, 120] }},
  {{ t = 3.0, p = [5, 0, 2], euler = [10, 0, 170] }},
]
"""


@pytest.mark.parametrize("family, mode", [("linear", "LINEAR"), ("catmull-rom", "CUBICSPLINE"),
                                          ("hermite", "CUBICSPLINE"), ("bezier", "CUBICSPLINE")])
def test_key_timed_linear_eased_tracks_export_exactly(tmp_path: Path, family: str,
                                                     mode: str) -> None:
    scene = loads_scene(EXACT_SCENE.format(family=family))
    result = export_scene(scene, tmp_path / "e.gltf")
    by_path = {c.path: c for c in result.channels}
    tr, rot = by_path["translation"], by_path["rotation"]
    assert tr.exact and tr.interpolation == mode and tr.times.shape == (4,)
    assert rot.exact and rot.interpolation == "LINEAR" and rot.times.shape == (4,)
    assert result.summary()[0] == f'"{family}" translation: exact {mode}, 4 keys'
    np.testing.assert_allclose(tr.values, [[0, 0, 0], [2, 1, 0], [3, -1, 1], [5, 0, 2]],
                               atol=1e-12)
    # exact: anywhere in between, not only near frames
    t = np.linspace(-0.5, 3.5, 397)
    ep, eq = round_trip_errors(scene, result.path, t)
    assert ep < FRAME_TOL and eq < FRAME_TOL, (ep, eq)


def test_cubicspline_tangents_are_per_second(tmp_path: Path) -> None:
    scene = loads_scene(EXACT_SCENE.format(family="catmull-rom"))
    tr = next(c for c in export_scene(scene, tmp_path / "e.glb").channels
              if c.path == "translation")
    track = scene.objects[0]
    td = np.diff(track.key_times)
    du = np.asarray(track.curve.derivative(np.arange(3.0)))  # right-hand dP/du at keys 0..2
    assert tr.out_tangents is not None
    np.testing.assert_allclose(tr.out_tangents[:3], du / td[:, None], atol=1e-12)


def test_dart_mesh_points_along_x_with_its_fin_up(tmp_path: Path) -> None:
    out = export_scene(load_scene(scene_path("lecture.toml")), tmp_path / "d.gltf").path
    doc = json.loads(out.read_text())
    pos = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    lo, hi = np.array(pos["min"]), np.array(pos["max"])
    assert hi[0] > -lo[0]  # the nose reaches further forward (+x) than the tail back
    assert hi[1] > -lo[1]  # the fin rises further (+y) than the keel drops
    scene = load_scene(scene_path("lecture.toml"))
    assert [n["name"] for n in doc["nodes"]] == list(scene.names)
    assert all(n["mesh"] == i for i, n in enumerate(doc["nodes"]))


def test_never_overwrites_without_the_flag_and_leaves_no_temp_files(tmp_path: Path) -> None:
    scene = load_scene(scene_path("bouncing_ball.toml"))
    out = tmp_path / "b.glb"
    out.write_bytes(b"precious")
    with pytest.raises(SceneError, match="already exists"):
        export_scene(scene, out)
    assert out.read_bytes() == b"precious"
    export_scene(scene, out, overwrite=True)
    assert out.read_bytes()[:4] == b"glTF"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.glb"]


def test_bad_destinations_are_one_clear_error(tmp_path: Path) -> None:
    scene = load_scene(scene_path("bouncing_ball.toml"))
    with pytest.raises(SceneError, match=r"needs a \.gltf or \.glb"):
        export_scene(scene, tmp_path / "x.obj")
    with pytest.raises(SceneError, match="cannot write there"):
        export_scene(scene, tmp_path / "missing" / "x.glb")
    assert list(tmp_path.iterdir()) == []


def test_baking_rate_follows_fps(tmp_path: Path) -> None:
    scene = load_scene(scene_path("bouncing_ball.toml"))
    slow = export_scene(scene, tmp_path / "a.glb", fps=10).channels[0].times.shape[0]
    fast = export_scene(scene, tmp_path / "b.glb", fps=60).channels[0].times.shape[0]
    assert fast > slow >= 10 * scene.duration


def test_a_failed_write_leaves_nothing_behind(tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    scene = load_scene(scene_path("bouncing_ball.toml"))

    def full_disk(*_: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "link", full_disk)
    with pytest.raises(SceneError, match="cannot write: No space left on device"):
        export_scene(scene, tmp_path / "x.glb")
    assert list(tmp_path.iterdir()) == []


INTERP = Path(__file__).parent / "data" / "gltf" / "InterpolationTest" / "glTF-Binary" / \
    "InterpolationTest.glb"
CLIPS = ("Step Scale", "Linear Scale", "CubicSpline Scale", "Step Rotation",
         "CubicSpline Rotation", "Linear Rotation", "Step Translation",
         "CubicSpline Translation", "Linear Translation")


@pytest.mark.parametrize("clip", CLIPS)
def test_gltf_to_scene_data_to_gltf_is_lossless(tmp_path: Path, clip: str) -> None:
    from anim.gltf_export import export_data

    data = import_gltf(INTERP, clip).data
    out = export_data(data, tmp_path / "again.gltf").path
    back = {o["name"]: o for o in import_gltf(out).data["objects"]}
    for obj in data["objects"]:
        for path in ("translation", "rotation", "scale"):
            if path not in obj:
                assert path not in back[obj["name"]]
                continue
            a, b = obj[path], back[obj["name"]][path]
            assert a["interpolation"] == b["interpolation"], (clip, path)
            for key in ("times", "values", "in_tangents", "out_tangents"):
                if key in a and len(a["times"]) == 1:  # a static node's rest value: its
                    # rotation is normalised in float64 on each import (last-bit changes)
                    np.testing.assert_allclose(a[key], b[key], rtol=0, atol=1e-15,
                                               err_msg=f"{clip} {key}")
                elif key in a:
                    np.testing.assert_array_equal(a[key], b[key], err_msg=f"{clip} {key}")


@pytest.mark.parametrize("clip", ["Step Rotation", "CubicSpline Translation"])
def test_lossless_exports_pass_the_validator(tmp_path: Path, validate: Any, clip: str) -> None:
    from anim.gltf_export import export_data

    out = export_data(import_gltf(INTERP, clip).data, tmp_path / "v.glb").path
    issues = validate(out)
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_data_with_parents_must_be_baked_from_a_scene(tmp_path: Path) -> None:
    from anim.gltf_export import export_data

    box = Path(__file__).parent / "data" / "gltf" / "BoxAnimated" / "glTF" / "BoxAnimated.gltf"
    with pytest.raises(SceneError, match='object "node1" is more than its channels'):
        export_data(import_gltf(box).data, tmp_path / "b.glb")
    assert list(tmp_path.iterdir()) == []
