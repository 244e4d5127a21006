"""Regenerate crowd.json: 100 objects on their own looping paths (deterministic, seed 7).

Run `python -m anim.scenes.make_crowd > scenes/crowd.json`. The mix of families, timings,
easings, loop modes and orientations exercises every batched code path of Scene.evaluate.
"""

from __future__ import annotations

import json

import numpy as np

FAMILIES = ("catmull-rom", "bspline", "bezier", "hermite", "linear", "nurbs")
TIMINGS = ("keys", "arclength", "keys-cubic", "arclength-keys", "parametric")
EASES = ("linear", "sine", "quad-in-out", "smoothstep")


def crowd(n: int = 100, seed: int = 7) -> dict[str, object]:
    """The crowd scene as a JSON-ready dict."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    objects = []
    for i in range(n):
        cx, cz = (i % side - (side - 1) / 2) * 6.0, (i // side - (side - 1) / 2) * 6.0
        k = 7
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        rad = rng.uniform(1.0, 2.6, k)
        y = rng.uniform(0.0, 2.0, k)
        pts = np.stack([cx + rad * np.cos(ang), y, cz + rad * np.sin(ang)], axis=1)
        times = np.concatenate([[0.0], np.cumsum(rng.uniform(1.0, 3.0, k - 1))])
        family = FAMILIES[i % len(FAMILIES)]
        obj: dict[str, object] = {
            "name": f"walker {i:03d}",
            "spline": family,
            "timing": TIMINGS[i % len(TIMINGS)],
            "ease": EASES[i % len(EASES)],
            "loop": "ping-pong" if i % 3 == 0 else "loop",
            "rate": round(float(rng.uniform(0.6, 1.5)), 3),
        }
        if family in ("catmull-rom", "linear") and i % 2 == 0:
            # Closed loops: round and round, the closing segment takes one more interval.
            obj["closed"] = True
            obj["period"] = round(float(times[-1] + rng.uniform(1.0, 3.0)), 3)
            obj["loop"] = "loop"
        keys: list[dict[str, object]] = [
            {"t": round(float(t), 3), "p": [round(float(c), 3) for c in p]}
            for t, p in zip(times, pts, strict=True)
        ]
        if i % 4 == 0:
            obj["orientation"] = "keys"
            obj["rotation"] = "squad" if i % 8 == 0 else "slerp"
            for key in keys:
                key["euler"] = [round(float(a)) for a in rng.uniform(-180, 180, 3)]
        else:
            obj["orientation"] = "path"
        obj["keys"] = keys
        objects.append(obj)
    return {
        "title": f"Crowd: {n} objects on their own paths",
        "fps": 30,
        "duration": 20.0,
        "objects": objects,
    }


def dumps(scene: dict[str, object]) -> str:
    """JSON with one object per line: diff-friendly, still plain JSON."""
    head = {k: v for k, v in scene.items() if k != "objects"}
    objs = scene["objects"]
    assert isinstance(objs, list)
    body = ",\n  ".join(json.dumps(o, separators=(", ", ": ")) for o in objs)
    return json.dumps(head)[:-1] + ',\n "objects": [\n  ' + body + "\n ]\n}\n"


if __name__ == "__main__":
    print(dumps(crowd()), end="")
