"""anim.curves against independent oracles: scipy BSpline / CubicHermiteSpline, closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.interpolate import BSpline, CubicHermiteSpline

from anim.curves import make_curve

coords = st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False)


@st.composite
def key_sets(draw: st.DrawFn, min_n: int = 2, max_n: int = 12) -> np.ndarray:
    n = draw(st.integers(min_n, max_n))
    d = draw(st.sampled_from([2, 3]))
    return draw(arrays(np.float64, (n, d), elements=coords))


def dense(curve_domain: tuple[float, float], m: int = 301) -> np.ndarray:
    return np.linspace(curve_domain[0], curve_domain[1], m)


def tol(keys: np.ndarray) -> float:
    return 1e-12 * max(1.0, float(np.abs(keys).max()))


@given(key_sets(min_n=4))
def test_open_uniform_bspline_matches_scipy(keys: np.ndarray) -> None:
    n = keys.shape[0]
    c = make_curve("bspline", keys)
    ref = BSpline(np.arange(-3.0, n + 1.0), keys, 3, extrapolate=False)
    u = dense(c.domain)
    np.testing.assert_allclose(c.evaluate(u), ref(u), rtol=0, atol=tol(keys))
    np.testing.assert_allclose(c.derivative(u), ref.derivative()(u), rtol=0, atol=10 * tol(keys))
    np.testing.assert_allclose(
        c.second_derivative(u), ref.derivative(2)(u), rtol=0, atol=100 * tol(keys)
    )


@given(key_sets(min_n=4))
def test_clamped_bspline_matches_scipy(keys: np.ndarray) -> None:
    n = keys.shape[0]
    t = np.concatenate([[0.0] * 4, np.arange(1.0, n - 3.0), [n - 3.0] * 4])
    c = make_curve("bspline", keys, ends="clamped")
    ref = BSpline(t, keys, 3)
    u = dense(c.domain)
    np.testing.assert_allclose(c.evaluate(u), ref(u), rtol=0, atol=tol(keys))
    np.testing.assert_allclose(c.derivative(u), ref.derivative()(u), rtol=0, atol=10 * tol(keys))


def _fd_tangents(keys: np.ndarray) -> np.ndarray:
    r = np.gradient(keys, axis=0)  # central (P+1 - P-1)/2 inside, one-sided at the ends
    return r


@given(key_sets())
def test_hermite_default_tangents_match_scipy(keys: np.ndarray) -> None:
    n = keys.shape[0]
    c = make_curve("hermite", keys)
    ref = CubicHermiteSpline(np.arange(n, dtype=float), keys, _fd_tangents(keys))
    u = dense(c.domain)
    np.testing.assert_allclose(c.evaluate(u), ref(u), rtol=0, atol=tol(keys))
    np.testing.assert_allclose(c.derivative(u), ref(u, 1), rtol=0, atol=10 * tol(keys))


@given(key_sets(), st.data())
def test_hermite_given_tangents_match_scipy(keys: np.ndarray, data: st.DataObject) -> None:
    tangents = data.draw(arrays(np.float64, keys.shape, elements=coords))
    c = make_curve("hermite", keys, tangents=tangents)
    ref = CubicHermiteSpline(np.arange(keys.shape[0], dtype=float), keys, tangents)
    u = dense(c.domain)
    scale = tol(np.vstack([keys, tangents]))
    np.testing.assert_allclose(c.evaluate(u), ref(u), rtol=0, atol=scale)
    np.testing.assert_allclose(c.derivative(u), ref(u, 1), rtol=0, atol=10 * scale)


@given(key_sets(), st.booleans())
def test_uniform_catmull_rom_matches_scipy_hermite(keys: np.ndarray, closed: bool) -> None:
    n = keys.shape[0]
    if closed and n < 3:
        closed = False
    c = make_curve("catmull-rom", keys, closed=closed)
    if closed:
        pts = np.vstack([keys, keys[:1]])
        ext = np.vstack([keys[-1:], keys, keys[:2]])
    else:
        pts = keys
        ext = np.vstack([2 * keys[0] - keys[1], keys, 2 * keys[-1] - keys[-2]])
    m = 0.5 * (ext[2:] - ext[:-2])  # Catmull-Rom tangents (P_i+1 - P_i-1)/2
    ref = CubicHermiteSpline(np.arange(pts.shape[0], dtype=float), pts, m[: pts.shape[0]])
    u = dense(c.domain)
    np.testing.assert_allclose(c.evaluate(u), ref(u), rtol=0, atol=tol(keys))
    np.testing.assert_allclose(c.derivative(u), ref(u, 1), rtol=0, atol=10 * tol(keys))


def _barry_goldman(ext: np.ndarray, alpha: float, u: np.ndarray) -> np.ndarray:
    """Non-uniform Catmull-Rom by the Barry–Goldman pyramid of linear interpolations."""
    out = np.empty((u.size, ext.shape[1]))
    s = ext.shape[0] - 3
    for j, x in enumerate(u):
        i = min(int(x), s - 1)
        w = x - i
        p = ext[i : i + 4]
        d = np.linalg.norm(np.diff(p, axis=0), axis=1) ** alpha
        t = np.concatenate([[0.0], np.cumsum(d)])
        tt = t[1] + w * (t[2] - t[1])

        def lerp(a: np.ndarray, b: np.ndarray, ta: float, tb: float, tt: float = tt) -> np.ndarray:
            return (tb - tt) / (tb - ta) * a + (tt - ta) / (tb - ta) * b

        a1 = lerp(p[0], p[1], t[0], t[1])
        a2 = lerp(p[1], p[2], t[1], t[2])
        a3 = lerp(p[2], p[3], t[2], t[3])
        b1 = lerp(a1, a2, t[0], t[2])
        b2 = lerp(a2, a3, t[1], t[3])
        out[j] = lerp(b1, b2, t[1], t[2])
    return out


@pytest.mark.parametrize("alpha", [0.5, 1.0, 0.25])
@pytest.mark.parametrize("closed", [False, True])
def test_centripetal_and_chordal_match_barry_goldman(alpha: float, closed: bool) -> None:
    rng = np.random.default_rng(11)
    keys = rng.normal(size=(7, 3)) * [3.0, 1.0, 0.2]
    c = make_curve("catmull-rom", keys, alpha=alpha, closed=closed)
    if closed:
        ext = np.vstack([keys[-1:], keys, keys[:2]])
    else:
        ext = np.vstack([2 * keys[0] - keys[1], keys, 2 * keys[-1] - keys[-2]])
    u = dense(c.domain, 157)
    np.testing.assert_allclose(c.evaluate(u), _barry_goldman(ext, alpha, u), rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.evaluate(np.arange(keys.shape[0], dtype=float)), keys, atol=1e-13)


def test_centripetal_has_no_cusp_where_uniform_does() -> None:
    # The classic case: a close pair of keys between far ones makes uniform CR loop/cusp;
    # centripetal never self-intersects within a segment, so the x-speed never reverses here.
    keys = np.array([[0.0, 0.0], [1.0, 1.0], [1.1, 1.0], [2.1, 0.0]])
    u = np.linspace(1.0, 2.0, 2001)
    dx_uniform = make_curve("catmull-rom", keys).derivative(u)[:, 0]
    dx_centripetal = make_curve("catmull-rom", keys, alpha=0.5).derivative(u)[:, 0]
    assert dx_uniform.min() < 0.0  # uniform doubles back along x in the short middle segment
    assert dx_centripetal.min() > 0.0


def test_repeated_keys_do_not_divide_by_zero() -> None:
    keys = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0], [2.0, 1.0]])
    for alpha in (0.0, 0.5, 1.0):
        c = make_curve("catmull-rom", keys, alpha=alpha)
        u = dense(c.domain, 101)
        assert np.isfinite(c.evaluate(u)).all() and np.isfinite(c.derivative(u)).all()
        np.testing.assert_allclose(c.evaluate(np.arange(5.0)), keys, atol=1e-12)
    same = np.zeros((4, 3))
    for fam in ("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs"):
        c = make_curve(fam, same, **({"alpha": 0.5} if fam == "catmull-rom" else {}))
        np.testing.assert_array_equal(c.evaluate(dense(c.domain, 11)), np.zeros((11, 3)))


def test_linear_is_piecewise_lerp() -> None:
    keys = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 4.0]])
    c = make_curve("linear", keys)
    u = np.array([0.0, 0.25, 1.0, 1.5, 2.0])
    x = np.interp(u, [0, 1, 2], keys[:, 0])
    y = np.interp(u, [0, 1, 2], keys[:, 1])
    np.testing.assert_allclose(c.evaluate(u), np.stack([x, y], 1), atol=1e-15)
    np.testing.assert_allclose(c.derivative([0.5, 1.5]), [[2.0, 0.0], [0.0, 4.0]], atol=1e-15)
    closed = make_curve("linear", keys, closed=True)
    np.testing.assert_allclose(closed.evaluate(2.5), [1.0, 2.0], atol=1e-15)


def test_bezier_single_segment_bernstein_closed_form() -> None:
    rng = np.random.default_rng(5)
    b = rng.normal(size=(4, 3))
    c = make_curve("bezier", b, raw=True)
    w = np.linspace(0, 1, 33)[:, None]
    ref = (
        (1 - w) ** 3 * b[0] + 3 * (1 - w) ** 2 * w * b[1] + 3 * (1 - w) * w**2 * b[2] + w**3 * b[3]
    )
    np.testing.assert_allclose(c.evaluate(w[:, 0]), ref, atol=1e-14)
    dref = 3 * (
        (1 - w) ** 2 * (b[1] - b[0]) + 2 * (1 - w) * w * (b[2] - b[1]) + w**2 * (b[3] - b[2])
    )
    np.testing.assert_allclose(c.derivative(w[:, 0]), dref, atol=1e-13)


@pytest.mark.parametrize("order", ["sorted", "shuffled"])
@pytest.mark.parametrize("n", [6, 40])
def test_large_inputs_cross_kernel_chunks(order: str, n: int) -> None:
    # 70k samples span several kernel chunks; sorted input takes the per-segment run path.
    rng = np.random.default_rng(n)
    keys = rng.normal(size=(n, 3))
    u = np.linspace(0.0, n - 3.0, 70_001)
    if order == "shuffled":
        u = rng.permutation(u)
    c = make_curve("bspline", keys)
    ref = BSpline(np.arange(-3.0, n + 1.0), keys, 3)
    np.testing.assert_allclose(c.evaluate(u), ref(u), rtol=0, atol=1e-13)
    np.testing.assert_allclose(c.derivative(u), ref.derivative()(u), rtol=0, atol=1e-12)
    w = rng.uniform(0.3, 3.0, n)
    t = np.concatenate([[0.0] * 3, np.arange(0.0, n - 2.0), [n - 3.0] * 3])
    nu = make_curve("nurbs", keys, weights=w)
    hom = BSpline(t, np.hstack([keys * w[:, None], w[:, None]]), 3)
    a, da = hom(u), hom.derivative()(u)
    np.testing.assert_allclose(nu.evaluate(u), a[:, :3] / a[:, 3:], rtol=0, atol=1e-13)
    ref_d = (da[:, :3] - a[:, :3] / a[:, 3:] * da[:, 3:]) / a[:, 3:]
    np.testing.assert_allclose(nu.derivative(u), ref_d, rtol=0, atol=1e-11)


@pytest.mark.parametrize("order", ["sorted", "shuffled"])
def test_large_inputs_non_uniform_knots(order: str) -> None:
    # Non-uniform breaks: sorted input takes runs cut by searchsorted, shuffled the grid lookup.
    rng = np.random.default_rng(42)
    n = 12
    keys = rng.normal(size=(n, 3))
    w = rng.uniform(0.3, 3.0, n)
    inner = np.sort(rng.uniform(0.1, 8.9, n - 4))
    t = np.concatenate([[0.1] * 4, inner, [8.9] * 4])
    u = np.concatenate([np.linspace(0.1, 8.9, 60_000), np.unique(t)])
    u.sort()
    if order == "shuffled":
        u = rng.permutation(u)
    c = make_curve("nurbs", keys, weights=w, knots=t)
    hom = BSpline(t, np.hstack([keys * w[:, None], w[:, None]]), 3)
    a = hom(u)
    np.testing.assert_allclose(c.evaluate(u), a[:, :3] / a[:, 3:], rtol=0, atol=1e-12)


def test_derivative_at_a_join_is_the_right_segments() -> None:
    keys = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 4.0]])
    c = make_curve("linear", keys)
    np.testing.assert_array_equal(c.derivative(1.0), [0.0, 4.0])
    np.testing.assert_array_equal(c.derivative(np.array([1.0, 2.0])), [[0.0, 4.0], [0.0, 4.0]])
    np.testing.assert_array_equal(c.derivative(float(np.nextafter(1.0, 0.0))), [2.0, 0.0])
