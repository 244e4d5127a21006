"""Hypothesis properties of anim.curves: interpolation, continuity at joins, local control,
auto-Bézier = Catmull-Rom, analytic derivatives vs finite differences."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from anim.curves import FAMILIES, make_curve

coords = st.floats(-20.0, 20.0, allow_nan=False, allow_infinity=False)


@st.composite
def key_sets(draw: st.DrawFn, min_n: int = 2, max_n: int = 10) -> np.ndarray:
    n = draw(st.integers(min_n, max_n))
    d = draw(st.sampled_from([2, 3]))
    return draw(arrays(np.float64, (n, d), elements=coords))


def scale(keys: np.ndarray) -> float:
    return max(1.0, float(np.abs(keys).max()))


def left(u: float) -> float:
    """The largest double below u: evaluates the segment on the left of a join at w = 1 - ulp."""
    return float(np.nextafter(u, -np.inf))


INTERPOLATING = [
    ("linear", {}),
    ("hermite", {}),
    ("catmull-rom", {}),
    ("catmull-rom", {"alpha": 0.5}),
    ("catmull-rom", {"alpha": 1.0}),
    ("catmull-rom", {"closed": True}),
    ("bezier", {}),
]


@given(key_sets(min_n=3), st.sampled_from(INTERPOLATING))
def test_interpolating_families_hit_every_key(keys: np.ndarray, spec: tuple[str, dict]) -> None:
    family, options = spec
    c = make_curve(family, keys, **options)
    assert c.interpolates
    kp = c.key_parameters()
    np.testing.assert_array_equal(kp, np.arange(keys.shape[0]))
    np.testing.assert_allclose(c.evaluate(kp), keys, rtol=0, atol=1e-12 * scale(keys))


@given(key_sets(min_n=3), st.sampled_from([("catmull-rom", {}), ("hermite", {}), ("bezier", {})]))
def test_c1_at_joins(keys: np.ndarray, spec: tuple[str, dict]) -> None:
    family, options = spec
    c = make_curve(family, keys, **options)
    joins = c.breakpoints()[1:-1]
    for u in joins:
        np.testing.assert_allclose(
            c.evaluate(left(u)), c.evaluate(u), rtol=0, atol=1e-12 * scale(keys)
        )
        np.testing.assert_allclose(
            c.derivative(left(u)), c.derivative(u), rtol=0, atol=1e-11 * scale(keys)
        )


@given(key_sets(min_n=4), st.sampled_from(["open", "clamped"]))
def test_bspline_is_c2_at_joins(keys: np.ndarray, ends: str) -> None:
    c = make_curve("bspline", keys, ends=ends)
    for u in c.breakpoints()[1:-1]:
        for f, eps in ((c.evaluate, 1e-12), (c.derivative, 1e-11), (c.second_derivative, 1e-10)):
            np.testing.assert_allclose(f(left(u)), f(u), rtol=0, atol=eps * scale(keys))


@given(key_sets(min_n=3))
def test_centripetal_is_g1_at_joins(keys: np.ndarray) -> None:
    c = make_curve("catmull-rom", keys, alpha=0.5)
    gaps = np.linalg.norm(np.diff(keys, axis=0), axis=1)
    assume(gaps.min() > 1e-3 * scale(keys))
    for u in c.breakpoints()[1:-1]:
        a, b = c.derivative(left(u)), c.derivative(u)
        na, nb = np.linalg.norm(a), np.linalg.norm(b)
        assume(na > 1e-6 * scale(keys) and nb > 1e-6 * scale(keys))
        np.testing.assert_allclose(a / na, b / nb, rtol=0, atol=1e-8)


@given(key_sets(min_n=4, max_n=12), st.data(), st.sampled_from(["open", "clamped"]))
def test_moving_one_bspline_point_changes_at_most_four_segments(
    keys: np.ndarray, data: st.DataObject, ends: str
) -> None:
    j = data.draw(st.integers(0, keys.shape[0] - 1))
    delta = data.draw(arrays(np.float64, keys.shape[1], elements=st.floats(0.5, 5.0)))
    moved = keys.copy()
    moved[j] += delta
    a = make_curve("bspline", keys, ends=ends)
    b = make_curve("bspline", moved, ends=ends)
    changed = []
    for i in range(a.segment_count):
        u = np.linspace(i + 0.01, i + 0.99, 17)
        if np.abs(a.evaluate(u) - b.evaluate(u)).max() > 1e-12 * scale(moved):
            changed.append(i)
    assert len(changed) <= 4
    # exactly the segments whose four control points include P_j
    assert changed == [i for i in range(a.segment_count) if i <= j <= i + 3]


@given(key_sets(min_n=2))
def test_auto_bezier_equals_uniform_catmull_rom(keys: np.ndarray) -> None:
    bez = make_curve("bezier", keys)
    cr = make_curve("catmull-rom", keys)
    u = np.linspace(*bez.domain, 97)
    np.testing.assert_allclose(bez.evaluate(u), cr.evaluate(u), rtol=0, atol=1e-12 * scale(keys))
    np.testing.assert_allclose(
        bez.derivative(u), cr.derivative(u), rtol=0, atol=1e-11 * scale(keys)
    )


@given(key_sets(min_n=4), st.sampled_from(FAMILIES), st.data())
def test_derivative_matches_finite_differences(
    keys: np.ndarray, family: str, data: st.DataObject
) -> None:
    options: dict[str, object] = {}
    if family == "nurbs":
        options["weights"] = data.draw(
            arrays(np.float64, keys.shape[0], elements=st.floats(0.2, 5.0))
        )
    if family == "catmull-rom":
        options["alpha"] = data.draw(st.sampled_from([0.0, 0.5, 1.0]))
        gaps = np.linalg.norm(np.diff(keys, axis=0), axis=1)
        assume(gaps.min() > 1e-2 * scale(keys))
    c = make_curve(family, keys, **options)
    # interior points of segments, away from joins (where one-sided limits differ)
    seg = data.draw(st.integers(0, c.segment_count - 1))
    frac = data.draw(st.floats(0.05, 0.95))
    b = c.breakpoints()
    u = b[seg] + frac * (b[seg + 1] - b[seg])
    h = 1e-5 * (b[seg + 1] - b[seg])
    fd = (c.evaluate(u + h) - c.evaluate(u - h)) / (2 * h)
    d = c.derivative(u)
    np.testing.assert_allclose(d, fd, rtol=0, atol=1e-5 * scale(keys) * (1 + np.abs(d).max()))


@given(
    st.floats(-1e3, 1e3),
    st.lists(st.sampled_from([1e-9, 1e-4, 0.01, 0.3, 1.0, 7.3, 100.0]), min_size=1, max_size=40),
    st.data(),
)
def test_segment_lookup_matches_searchsorted(
    start: float, gaps: list[float], data: st.DataObject
) -> None:
    """The grid-accelerated lookup for non-uniform breaks agrees with np.searchsorted exactly,
    also at the breaks themselves and one ulp either side."""
    from anim.curves.piecewise import Piecewise

    b = start + np.concatenate([[0.0], np.cumsum(gaps)])
    assume(np.all(np.diff(b) > 0))
    pp = Piecewise(b, np.zeros((b.size - 1, 2, 1)))
    extra = data.draw(arrays(np.float64, 50, elements=st.floats(0.0, 1.0)))
    u = np.concatenate(
        [b, np.nextafter(b, np.inf), np.nextafter(b, -np.inf), b[0] + extra * (b[-1] - b[0])]
    )
    u = np.clip(u, b[0], b[-1])
    idx, w = pp.locate(u)
    np.testing.assert_array_equal(idx, np.searchsorted(b[1:-1], u, side="right"))
    assert np.all((w >= -1e-12) & (w <= 1 + 1e-12))


@st.composite
def bezier_joints(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, str]:
    """Keys with handles built to be C1 (mirrored), G1 (out handle scaled) or C0 (bent)."""
    keys = draw(key_sets(min_n=3, max_n=6))
    n, d = keys.shape
    assume(np.all(np.linalg.norm(np.diff(keys, axis=0), axis=1) > 1e-3 * scale(keys)))
    step = draw(arrays(np.float64, (n, d), elements=st.floats(0.2, 2.0)))
    want = draw(st.sampled_from(["C1", "G1", "C0"]))
    h_in = keys - step  # the handle before each key
    factor = {"C1": 1.0, "G1": draw(st.floats(1.5, 3.0))}.get(want, 1.0)
    h_out = keys + factor * step  # mirrored (C1) or the same direction, longer (G1)
    if want == "C0":
        h_out[1] = keys[1] + np.roll(step[1], 1) + 1.0  # bent at key 1
    handles = np.stack([h_out[:-1], h_in[1:]], axis=1)  # (S, 2, D): after key i, before i+1
    return keys, handles, want


def _joint_label(d_left: np.ndarray, d_right: np.ndarray, tol: float) -> str | None:
    """The oracle's label for one join from the two one-sided derivatives (None: too close
    to a boundary between labels to call)."""
    gap = float(np.linalg.norm(d_left - d_right))
    if gap <= tol:
        return "C1"
    nl, nr = float(np.linalg.norm(d_left)), float(np.linalg.norm(d_right))
    off = float(np.linalg.norm(d_right - (d_right @ d_left) / (nl * nl) * d_left)) if nl else nr
    if nl > tol and nr > tol and d_right @ d_left > 0 and off <= tol:
        return "G1"
    return "C0" if off > 1e3 * tol or d_right @ d_left < 0 else None


@given(bezier_joints())
def test_bezier_continuity_label_follows_the_handles(
    case: tuple[np.ndarray, np.ndarray, str],
) -> None:
    """The label is what the one-sided derivatives at the joins show (oracle: `derivative`
    just left and at each join): equal → C1, parallel → G1, else C0; the weakest join wins."""
    keys, handles, want = case
    c = make_curve("bezier", keys, handles=handles)
    joins = np.arange(1, keys.shape[0] - 1, dtype=np.float64)
    d_left = c.derivative(np.array([left(u) for u in joins]))
    d_right = c.derivative(joins)
    tol = 1e-6 * scale(keys)
    labels = [_joint_label(a, b, tol) for a, b in zip(d_left, d_right, strict=True)]
    assume(None not in labels)
    expected = min(labels, key=["C0", "G1", "C1"].index)
    assert c.continuity == expected and expected in c.describe()
    if want != "C0":
        assert expected == want  # the strategy built what it meant to


@given(key_sets(min_n=4), st.sampled_from(FAMILIES), st.sampled_from([1, 2, 7, 300, 2049]),
       st.data())
def test_fused_value_and_derivative_equal_the_separate_kernels(
    keys: np.ndarray, family: str, m: int, data: st.DataObject
) -> None:
    """value_deriv_at (one Horner pass over both tables) gives value_at and deriv_at bit for
    bit, for plain and rational pieces, stacked or alone, few samples or many."""
    from anim.curves.piecewise import Piecewise

    options: dict[str, object] = {}
    if family == "nurbs":
        options["weights"] = data.draw(
            arrays(np.float64, keys.shape[0], elements=st.floats(0.2, 5.0))
        )
    pp = make_curve(family, keys, **options).piecewise
    if data.draw(st.booleans()):  # stacked with a cubic of another order / rationality
        pp = Piecewise.stack([pp, make_curve("linear", keys).piecewise])
    idx = data.draw(arrays(np.intp, m, elements=st.integers(0, pp.segments - 1)))
    w = data.draw(arrays(np.float64, m, elements=st.floats(0.0, 1.0)))
    p, d = pp.value_deriv_at(idx, w)
    assert p.flags.c_contiguous and d.flags.c_contiguous
    np.testing.assert_array_equal(p, pp.value_at(idx, w))
    np.testing.assert_array_equal(d, pp.deriv_at(idx, w))
    # and d is dP/du: a central difference of the fused values inside the segment
    h = 1e-6
    wi = np.clip(w, 0.1, 0.9)
    fd = (pp.value_deriv_at(idx, wi + h)[0] - pp.value_deriv_at(idx, wi - h)[0]) / (
        2 * h * pp.h[idx][:, None])
    got = pp.value_deriv_at(idx, wi)[1]
    np.testing.assert_allclose(got, fd, rtol=0, atol=1e-5 * scale(keys) * (1 + np.abs(got).max()))
