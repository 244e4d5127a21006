"""glTF import benchmark: a generated 50 000-key clip, against peers in the same run.

    python benchmarks/bench_gltf.py [--keys 50000] [--repeat 5]

Rows: `import_gltf` (read + decode + check → scene data) of a .glb with one CUBICSPLINE
translation channel of `keys` keys; the same through `load_gltf` + first `evaluate` (needs
the per-channel engine, else "n/a"); and two peers: `json.loads` of the same keys written as
a JSON scene (what parsing our own format costs, no checks) and `np.frombuffer` of the raw
bytes (the I/O floor). The goal from issue 11: load and first frame in <= 2 s. Timings are
printed, never asserted.
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
from pathlib import Path

import numpy as np
import pygltflib as gl
from benchtools import best, fmt_time

from anim.errors import AnimError
from anim.gltf import import_gltf, load_gltf
from anim.gltf_document import glb_bytes


def write_clip(folder: Path, keys: int) -> tuple[Path, str]:
    """A .glb with `keys` CUBICSPLINE translation keys, and the same keys as JSON text."""
    t = (np.arange(keys) / 60.0).astype("<f4")
    p = np.stack([np.sin(t), np.cos(t), t / 10], axis=1).astype("<f4")
    v = np.stack([np.cos(t), -np.sin(t), np.full_like(t, 0.1)], axis=1).astype("<f4")
    out = np.stack([v, p, v], axis=1).reshape(-1, 3)
    blob = t.tobytes() + out.tobytes()
    doc = gl.GLTF2(asset=gl.Asset(version="2.0"), nodes=[gl.Node(name="Long")],
                   buffers=[gl.Buffer(byteLength=len(blob))],
                   bufferViews=[gl.BufferView(buffer=0, byteOffset=0, byteLength=t.nbytes),
                                gl.BufferView(buffer=0, byteOffset=t.nbytes,
                                              byteLength=out.nbytes)],
                   accessors=[gl.Accessor(bufferView=0, componentType=gl.FLOAT, count=keys,
                                          type=gl.SCALAR, min=[float(t[0])],
                                          max=[float(t[-1])]),
                              gl.Accessor(bufferView=1, componentType=gl.FLOAT,
                                          count=3 * keys, type=gl.VEC3)],
                   animations=[gl.Animation(
                       samplers=[gl.AnimationSampler(input=0, output=1,
                                                     interpolation="CUBICSPLINE")],
                       channels=[gl.AnimationChannel(
                           sampler=0, target=gl.AnimationChannelTarget(node=0,
                                                                       path="translation"))])])
    path = folder / "long.glb"
    path.write_bytes(glb_bytes(doc, blob))
    text = json.dumps({"objects": [{"name": "Long", "translation": {
        "times": t.tolist(), "values": p.tolist(), "interpolation": "cubicspline",
        "in_tangents": v.tolist(), "out_tangents": v.tolist()}}]})
    return path, text


def first_frame(path: Path) -> float | None:
    """load_gltf + evaluate(0) time, or None while the engine has no per-channel objects."""
    try:
        load_gltf(path).evaluate(0.0)
    except AnimError:
        return None
    return best(lambda: load_gltf(path).evaluate(0.0), 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--keys", type=int, default=50_000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path, text = write_clip(Path(tmp), a.keys)
        t_import = best(lambda: import_gltf(path), a.repeat)
        t_json = best(lambda: json.loads(text), a.repeat)
        t_bytes = best(lambda: np.frombuffer(path.read_bytes(), np.uint8).copy(), a.repeat)
        t_first = first_frame(path)
    rows = [
        (f"import_gltf, {a.keys} CUBICSPLINE keys (.glb)", fmt_time(t_import), "1.0x", ""),
        ("load_gltf + first evaluate (goal <= 2 s)",
         fmt_time(t_first) if t_first is not None else "        n/a",
         f"{t_first / t_import:5.1f}x" if t_first is not None else "needs engine",
         ("✓" if t_first <= 2.0 else "✗") if t_first is not None else ""),
        ("peer: json.loads of the same keys as a JSON scene", fmt_time(t_json),
         f"{t_json / t_import:5.1f}x", ""),
        ("peer: read bytes + np.frombuffer (I/O floor)", fmt_time(t_bytes),
         f"{t_bytes / t_import:5.2f}x", ""),
    ]
    w0 = max(len(r[0]) for r in rows)
    head = f"{'case':<{w0}}  {'time':>11}  {'vs import':<12} "
    print(f"inbetween bench_gltf — {platform.python_implementation()} "
          f"{platform.python_version()}, numpy {np.__version__}, {platform.machine()}")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r[0]:<{w0}}  {r[1]:>11}  {r[2]:<12} {r[3]}")


if __name__ == "__main__":
    main()
