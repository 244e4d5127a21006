"""Where key labels go on screen: off the curve, off the objects, off each other.

Pure numpy, in pixels (top-left origin). Each label tries spots around its key, nearest
first (right-up, right-down, left-up, ...), then the same at a longer reach with a leader
line back to the key; it takes the spot that covers the fewest curve points, never one
over an object's box, another label or the frame's edge if any other spot is free.

`LabelPlacer` gives the same placements with the per-view work done once (the window
and capture call it every frame with only the objects moving).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]

GAP = 5.0  # pixels between a key marker's edge and its label
REACHES = (0.0, 22.0, 44.0)  # extra distance of each ring of spots; beyond 0: leader line
CLEARANCE = 5.0  # curve points this close to a label's box count as covered
OBJECT_COST = 1e6  # a spot over an object's box
LABEL_COST = 1e5  # a spot over a label already placed
EDGE_COST = 1e4  # a spot partly outside the frame
RING_COST = 0.5  # prefer the near ring at equal cover (per ring)
# unit directions from the key to the label's near corner: right-up first (reading order)
DIRECTIONS = np.array(
    [[1, -1], [1, 1], [-1, -1], [-1, 1], [0, -1], [0, 1], [1, 0], [-1, 0]], dtype=np.float64
)


@dataclass(frozen=True)
class Placement:
    """Top-left corners (K, 2) of the labels, and for each whether it needs a leader line
    and where that line starts (at the key) and ends (at the label's box)."""

    corners: F64
    leader: NDArray[np.bool_]
    leader_from: F64
    leader_to: F64


def _ring_offsets(radius: float) -> tuple[F64, F64, F64]:
    """Per spot (S,): the corner's offset from the key (S, 2), which side of the box it
    is ((S, 2) in {0, 0.5, 1}: fraction of the box to the left / above the corner) and
    the ring index."""
    offsets, sides, rings = [], [], []
    for ring, reach in enumerate(REACHES):
        d = radius + GAP + reach
        for dx, dy in DIRECTIONS:
            offsets.append((dx * d * (0.7071 if dy else 1.0), dy * d * (0.7071 if dx else 1.0)))
            sides.append((1.0 if dx < 0 else 0.0 if dx > 0 else 0.5,
                          1.0 if dy < 0 else 0.0 if dy > 0 else 0.5))  # fmt: skip
            rings.append(ring)
    return np.array(offsets), np.array(sides), np.array(rings, dtype=np.float64)


def candidate_boxes(anchors: F64, sizes: F64, radius: float) -> tuple[F64, F64]:
    """(K, S, 4) boxes x0, y0, x1, y1 of every spot around every key, and each spot's
    ring index (S,)."""
    offsets, sides, rings = _ring_offsets(radius)
    corner = anchors[:, None, :] + offsets[None] - sides[None] * sizes[:, None, :]
    return np.concatenate([corner, corner + sizes[:, None, :]], axis=2), rings


def _overlaps(boxes: F64, others: F64) -> NDArray[np.bool_]:
    """(..., S) whether each box (..., S, 4) overlaps any of `others` (R, 4)."""
    if not len(others):
        return np.zeros(boxes.shape[:-1], bool)
    a, b = boxes[..., None, :], others
    hit = (a[..., 0] < b[:, 2]) & (b[:, 0] < a[..., 2])
    hit &= (a[..., 1] < b[:, 3]) & (b[:, 1] < a[..., 3])
    return np.asarray(hit.any(axis=-1))


def _covered(boxes: F64, points: F64) -> F64:
    """(K, S) how many points lie within CLEARANCE of each box (K, S, 4)."""
    if not len(points):
        return np.zeros(boxes.shape[:-1])
    x, y = points[:, 0], points[:, 1]
    b = boxes[..., None, :]
    inside = (x > b[..., 0] - CLEARANCE) & (x < b[..., 2] + CLEARANCE)
    inside &= (y > b[..., 1] - CLEARANCE) & (y < b[..., 3] + CLEARANCE)
    return np.asarray(inside.sum(axis=-1), dtype=np.float64)


def _spot_costs(anchors: F64, sizes: F64, radius: float, curve: F64,
                frame: tuple[int, int]) -> tuple[F64, F64, F64]:
    """Every spot's boxes (K, S, 4), ring indices (S,) and the part of its cost that does
    not depend on the objects: curve cover, ring, frame edge, other keys' markers."""
    boxes, rings = candidate_boxes(anchors, sizes, radius)
    markers = np.column_stack([anchors - radius, anchors + radius])
    w, h = frame
    outside = (boxes[..., 0] < 0) | (boxes[..., 1] < 0) | (boxes[..., 2] > w) | (boxes[..., 3] > h)
    cost = _covered(boxes, curve) + RING_COST * rings + EDGE_COST * outside
    cost += LABEL_COST * _overlaps(boxes, markers)
    return boxes, rings, cost


def _choose(anchors: F64, boxes: F64, rings: F64, cost: F64) -> Placement:
    """The greedy choice: label by label, the cheapest spot, clear of those before."""
    k = len(anchors)
    chosen = np.zeros((k, 4))
    best = np.zeros(k, dtype=np.intp)
    for i in range(k):  # in order: each label keeps clear of those placed before it
        c = cost[i] + LABEL_COST * _overlaps(boxes[i], chosen[:i])
        best[i] = int(np.argmin(c))
        chosen[i] = boxes[i, best[i]]
    leader = rings[best] > 0
    ends = np.clip(anchors, chosen[:, :2], chosen[:, 2:])  # the box's point nearest the key
    return Placement(chosen[:, :2], leader, anchors.copy(), ends)


def place_labels(
    anchors: F64,
    sizes: F64,
    radius: float,
    curve: F64,
    objects: F64,
    frame: tuple[int, int],
) -> Placement:
    """Place labels of `sizes` (K, 2) at keys `anchors` (K, 2) whose markers have
    `radius`, keeping clear of `curve` points (M, 2), object boxes (B, 4: x0, y0, x1,
    y1) and the edges of `frame` (width, height)."""
    if len(anchors) == 0:
        empty = np.zeros((0, 2))
        return Placement(empty, np.zeros(0, bool), empty, empty)
    boxes, rings, cost = _spot_costs(anchors, sizes, radius, curve, frame)
    return _choose(anchors, boxes, rings, cost + OBJECT_COST * _overlaps(boxes, objects))


PLACEMENTS_KEPT = 64  # placements per view remembered (one per pattern of spots an object covers)


class LabelPlacer:
    """`place_labels` for one view, with its work done once: the objects change a spot's
    cost only through which spots they cover, so each view keeps the spots' other costs
    and one placement per pattern of covered spots. Same answers as `place_labels`."""

    def __init__(self) -> None:
        self._key: tuple[object, ...] | None = None
        self._spots: tuple[F64, F64, F64] | None = None
        self._anchors: F64 = np.zeros((0, 2))
        self._by_cover: dict[bytes, Placement] = {}
        self.placements = 0  # greedy placements made so far (for tests)

    def place(self, anchors: F64, sizes: F64, radius: float, curve: F64, objects: F64,
              frame: tuple[int, int]) -> Placement:  # fmt: skip
        """As `place_labels(anchors, sizes, radius, curve, objects, frame)`."""
        if len(anchors) == 0:
            return place_labels(anchors, sizes, radius, curve, objects, frame)
        key = (anchors.tobytes(), sizes.tobytes(), float(radius), curve.tobytes(), tuple(frame))
        if key != self._key or self._spots is None:
            self._spots = _spot_costs(anchors, sizes, radius, curve, frame)
            self._anchors = anchors.copy()
            self._by_cover = {}
            self._key = key
        boxes, rings, cost = self._spots
        covered = _overlaps(boxes, objects)
        cover = covered.tobytes()
        got = self._by_cover.get(cover)
        if got is None:
            if len(self._by_cover) >= PLACEMENTS_KEPT:
                self._by_cover.clear()
            got = _choose(self._anchors, boxes, rings, cost + OBJECT_COST * covered)
            self._by_cover[cover] = got
            self.placements += 1
        return got
