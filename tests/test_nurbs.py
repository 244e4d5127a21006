"""NURBS against scipy (homogeneous BSpline) and geomdl; exact circles; knot/weight errors."""

from __future__ import annotations

import numpy as np
import pytest
from geomdl import NURBS
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.interpolate import BSpline

from anim.curves import NurbsCurve, make_curve
from anim.errors import CurveError

coords = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)


@st.composite
def nurbs_inputs(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Random control points, weights and a non-uniform knot vector (with a few repeats)."""
    p = draw(st.integers(1, 5))
    n = draw(st.integers(p + 1, p + 8))
    d = draw(st.sampled_from([2, 3]))
    pts = draw(arrays(np.float64, (n, d), elements=coords))
    w = draw(arrays(np.float64, n, elements=st.floats(0.1, 10.0)))
    gaps = draw(arrays(np.float64, n - p, elements=st.sampled_from([0.0, 0.3, 1.0, 2.5, 7.0])))
    gaps[0] = max(gaps[0], 0.5)  # non-empty domain
    gaps[-1] = max(gaps[-1], 0.5)  # end knot repeated exactly p + 1 times
    start = draw(st.floats(-5.0, 5.0))
    inner = start + np.cumsum(gaps)
    t = np.concatenate([[start] * (p + 1), inner[:-1], [inner[-1]] * (p + 1)])
    # keep interior multiplicities <= p (the curve stays connected)
    vals, counts = np.unique(t[p + 1 : n], return_counts=True)
    interior = (vals > t[p]) & (vals < t[n])
    if (counts[interior] > p).any():
        t = np.concatenate(
            [[start] * (p + 1), start + np.arange(1.0, n - p), [start + n - p] * (p + 1)]
        )
    return pts, w, t, p


def homogeneous_reference(
    pts: np.ndarray, w: np.ndarray, t: np.ndarray, p: int, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """P(u) and P'(u) from scipy BSpline on (w·P, w): divide, quotient rule."""
    spl = BSpline(t, np.hstack([pts * w[:, None], w[:, None]]), p)
    a = spl(u)
    da = spl.derivative()(u)
    val = a[:, :-1] / a[:, -1:]
    der = (da[:, :-1] - val * da[:, -1:]) / a[:, -1:]
    return val, der


@given(nurbs_inputs())
def test_matches_scipy_homogeneous(inp: tuple[np.ndarray, np.ndarray, np.ndarray, int]) -> None:
    pts, w, t, p = inp
    n = pts.shape[0]
    c = make_curve("nurbs", pts, degree=p, weights=w, knots=t)
    assert c.domain == (t[p], t[n])  # as given, not renormalised
    u = np.linspace(t[p], t[n], 203)
    val, der = homogeneous_reference(pts, w, t, p, u)
    s = max(1.0, np.abs(pts).max())
    np.testing.assert_allclose(c.evaluate(u), val, rtol=0, atol=1e-10 * s)
    np.testing.assert_allclose(c.derivative(u), der, rtol=1e-8, atol=1e-8 * s)


@pytest.mark.parametrize("degree", [2, 3, 4, 5])
def test_matches_geomdl_nonuniform_knots_and_weights(degree: int) -> None:
    rng = np.random.default_rng(100 + degree)
    n = degree + 6
    pts = rng.normal(size=(n, 3)) * 4.0
    w = rng.uniform(0.2, 4.0, n)
    inner = np.sort(rng.uniform(0.0, 9.0, n - degree - 1))
    inner[2] = inner[1]  # one double knot
    t = np.concatenate([[0.0] * (degree + 1), inner, [9.0] * (degree + 1)])
    c = make_curve("nurbs", pts, degree=degree, weights=w, knots=t)

    ref = NURBS.Curve()
    ref.degree = degree
    ref.ctrlpts = pts.tolist()
    ref.weights = w.tolist()
    ref.knotvector = t.tolist()  # geomdl normalises the knots to [0, 1]
    u = np.linspace(0.0, 9.0, 157)
    got = c.evaluate(u)
    dgot = c.derivative(u)
    for k, x in enumerate(u):
        p0, p1 = ref.derivatives(x / 9.0, order=1)
        np.testing.assert_allclose(got[k], p0, rtol=0, atol=1e-10)
        np.testing.assert_allclose(dgot[k], np.array(p1) / 9.0, rtol=1e-8, atol=1e-8)


def test_unit_weights_equal_scipy_bspline_and_clamped_bspline() -> None:
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(9, 3))
    t = np.array([0, 0, 0, 0, 0.5, 1.5, 1.7, 3.0, 3.1, 4, 4, 4, 4.0])
    c = make_curve("nurbs", pts, knots=t)
    u = np.linspace(0, 4, 301)
    np.testing.assert_allclose(c.evaluate(u), BSpline(t, pts, 3)(u), atol=1e-13)
    assert c.segment_count == 6  # non-empty spans between the 7 distinct knot values
    np.testing.assert_array_equal(c.breakpoints(), np.unique(t))
    np.testing.assert_allclose(
        make_curve("nurbs", pts).evaluate(np.linspace(0, 6, 99)),
        make_curve("bspline", pts, ends="clamped").evaluate(np.linspace(0, 6, 99)),
        atol=1e-13,
    )


def test_default_knots_clamped_uniform_reach_end_keys() -> None:
    pts = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0], [6.0, 1.0]])
    for p in (1, 2, 3, 4):
        c = make_curve("nurbs", pts, degree=p, weights=[1, 2, 3, 2, 1])
        assert c.domain == (0.0, float(pts.shape[0] - p))
        np.testing.assert_allclose(c.evaluate(list(c.domain)), pts[[0, -1]], atol=1e-14)
        assert c.continuity == f"C{p - 1}" and not c.interpolates
    lin = make_curve("nurbs", pts, degree=1, weights=[1, 2, 3, 2, 1])
    np.testing.assert_allclose(lin.evaluate(np.arange(5.0)), pts, atol=1e-14)


def test_unclamped_knots_domain_is_tp_to_tn() -> None:
    pts = np.random.default_rng(2).normal(size=(6, 2))
    t = np.arange(10.0) * 0.5 + 3.0
    c = make_curve("nurbs", pts, knots=t)
    assert c.domain == (t[3], t[6])
    u = np.linspace(t[3], t[6], 50)
    np.testing.assert_allclose(c.evaluate(u), BSpline(t, pts, 3)(u), atol=1e-13)
    g = c.key_parameters()
    assert g.min() >= t[3] and g.max() <= t[6] and np.all(np.diff(g) >= 0)


def _arc(center: np.ndarray, r: float, a0: float, sweep: float) -> tuple[np.ndarray, np.ndarray]:
    """Rational quadratic arc: 3 control points, middle weight cos(sweep/2)."""
    am = a0 + sweep / 2
    p0 = center + r * np.array([np.cos(a0), np.sin(a0)])
    p2 = center + r * np.array([np.cos(a0 + sweep), np.sin(a0 + sweep)])
    p1 = center + r / np.cos(sweep / 2) * np.array([np.cos(am), np.sin(am)])
    return np.array([p0, p1, p2]), np.array([1.0, np.cos(sweep / 2), 1.0])


def test_full_circle_has_constant_radius() -> None:
    s = np.sqrt(0.5)
    pts = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0.0]])
    w = np.array([1, s, 1, s, 1, s, 1, s, 1])
    t = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4.0])
    c = make_curve("nurbs", pts, degree=2, weights=w, knots=t)
    u = np.linspace(0, 4, 100_001)
    r = np.linalg.norm(c.evaluate(u), axis=1)
    assert np.abs(r - 1.0).max() <= 1e-12
    d = c.derivative(u)
    # tangent is perpendicular to the radius everywhere
    assert np.abs(np.einsum("ij,ij->i", c.evaluate(u), d)).max() <= 1e-12 * np.abs(d).max()
    assert c.continuity == "C0"  # double knots: only C0 guaranteed by the knots ...
    joins = np.array([1.0, 2.0, 3.0])
    left = c.derivative(np.nextafter(joins, -np.inf))
    np.testing.assert_allclose(left, c.derivative(joins), atol=1e-12)  # ... C1 by symmetry
    np.testing.assert_allclose(c.evaluate(2.0), [-1.0, 0.0], atol=1e-15)


@given(
    arrays(np.float64, 2, elements=st.floats(-100, 100)),
    st.floats(1e-3, 1e3),
    st.floats(-np.pi, np.pi),
    st.floats(0.05, 0.95 * np.pi),
)
def test_arc_has_constant_radius(center: np.ndarray, r: float, a0: float, sweep: float) -> None:
    pts, w = _arc(center, r, a0, sweep)
    c = make_curve("nurbs", pts, degree=2, weights=w)
    u = np.linspace(*c.domain, 1001)
    dist = np.linalg.norm(c.evaluate(u) - center, axis=1)
    assert np.abs(dist / r - 1.0).max() <= 1e-12 * max(1.0, np.abs(center).max() / r)


# ----------------------------------------------------------------------------- errors
PTS = np.random.default_rng(0).normal(size=(6, 3))


def test_weight_errors() -> None:
    with pytest.raises(CurveError, match=r"weights must all be > 0, entry 2 is 0"):
        make_curve("nurbs", PTS, weights=[1, 1, 0, 1, 1, 1])
    with pytest.raises(CurveError, match=r"weights must have shape \(6,\)"):
        make_curve("nurbs", PTS, weights=[1, 1, 1])
    with pytest.raises(CurveError, match="finite"):
        make_curve("nurbs", PTS, weights=[1, 1, np.nan, 1, 1, 1])


def test_knot_errors() -> None:
    with pytest.raises(CurveError, match=r"N \+ degree \+ 1 = 6 \+ 3 \+ 1 = 10"):
        make_curve("nurbs", PTS, knots=np.arange(9.0))
    with pytest.raises(CurveError, match=r"non-decreasing.*knot 5"):
        make_curve("nurbs", PTS, knots=[0, 0, 0, 0, 2, 1, 3, 3, 3, 3])
    with pytest.raises(CurveError, match="empty"):
        make_curve("nurbs", PTS, knots=[0, 0, 0, 1, 1, 1, 1, 2, 2, 2])
    with pytest.raises(CurveError, match="repeated 4 times"):
        make_curve("nurbs", np.vstack([PTS, PTS[:2]]), knots=[0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2])


def test_degree_errors() -> None:
    with pytest.raises(CurveError, match="degree-5 NURBS needs at least 6 keys, got 5"):
        make_curve("nurbs", PTS[:5], degree=5)
    for bad in (0, 2.5, "3", True):
        with pytest.raises(CurveError, match="degree must be an integer"):
            make_curve("nurbs", PTS, degree=bad)


def test_knots_and_weights_exposed_read_only() -> None:
    c = NurbsCurve(PTS, degree=2, weights=np.linspace(1, 2, 6))
    np.testing.assert_array_equal(c.knots, [0, 0, 0, 1, 2, 3, 4, 4, 4])
    np.testing.assert_array_equal(c.weights, np.linspace(1, 2, 6))
    assert c.degree == 2
    with pytest.raises(ValueError):
        c.knots[0] = 1.0
    c.update(degree=3)
    assert c.knots.shape == (10,) and c.domain == (0.0, 3.0)
