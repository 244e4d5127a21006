"""Key-label placement: `LabelPlacer` (per-view work done once, placements remembered per
pattern of covered spots) gives exactly what `place_labels` computes from scratch."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from viewer.labels import LabelPlacer, Placement, place_labels

FRAME = (640, 360)


def same(a: Placement, b: Placement) -> bool:
    return all(np.array_equal(x, y) for x, y in
               ((a.corners, b.corners), (a.leader, b.leader), (a.leader_from, b.leader_from),
                (a.leader_to, b.leader_to)))  # fmt: skip


def view(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Keys along a wavy curve, label sizes, the curve's points."""
    rng = np.random.default_rng(seed)
    x = np.linspace(60, 580, 200)
    curve = np.column_stack([x, 180 + 90 * np.sin(x / 70 + seed)])
    anchors = curve[np.sort(rng.choice(200, 6, replace=False))]
    sizes = np.column_stack([rng.uniform(40, 90, 6), np.full(6, 14.0)])
    return anchors, sizes, curve


BOXES = st.lists(st.tuples(st.floats(0, 600), st.floats(0, 330), st.floats(8, 60)),
                 min_size=1, max_size=30)  # fmt: skip


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 3), path=BOXES)
def test_placer_equals_placing_from_scratch(
    seed: int, path: list[tuple[float, float, float]]
) -> None:
    """An object moving anywhere (over labels too), frame after frame, and a second view in
    between: every placement is the one computed from scratch."""
    placer = LabelPlacer()
    anchors, sizes, curve = view(seed)
    other = view(seed + 1)
    for i, (x, y, r) in enumerate(path):
        objects = np.array([[x, y, x + r, y + r], [0, 0, 320, 40]])
        a, s, c = other if i % 7 == 3 else (anchors, sizes, curve)
        got = placer.place(a, s, 9.0, c, objects, FRAME)
        assert same(got, place_labels(a, s, 9.0, c, objects, FRAME))


def test_placer_places_once_while_nothing_reaches_a_spot() -> None:
    anchors, sizes, curve = view(0)
    placer = LabelPlacer()
    far = np.array([[630.0, 350.0, 639.0, 359.0]])  # a corner no spot reaches
    for _ in range(5):
        placer.place(anchors, sizes, 9.0, curve, far, FRAME)
    assert placer.placements == 1
    near = np.column_stack([anchors[:1] - 5, anchors[:1] + 5])  # on the first key: moves labels
    placer.place(anchors, sizes, 9.0, curve, near, FRAME)
    assert placer.placements == 2
