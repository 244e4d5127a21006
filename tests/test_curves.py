"""anim.curves: the Curve interface, shapes, clamping, update/version, polygons and errors."""

from __future__ import annotations

import numpy as np
import pytest

from anim.curves import FAMILIES, Curve, family_options, make_curve, normalize_family
from anim.curves.bspline import BSplineCurve
from anim.curves.cubic import BezierCurve
from anim.errors import AnimError, CurveError

# The lecture's six keys (times 0, 10, 35, 50, 55, 60 s), laid out in 3-D.
KEYS = np.array(
    [
        [0.0, 0.0, 0.0],
        [2.0, 1.0, 0.5],
        [4.0, 3.0, -0.5],
        [7.0, 2.0, 0.0],
        [8.0, -1.0, 1.0],
        [10.0, 0.0, 0.0],
    ]
)


@pytest.fixture(params=FAMILIES)
def curve(request: pytest.FixtureRequest) -> Curve:
    return make_curve(request.param, KEYS)


def test_families_listed_in_contract_order() -> None:
    assert FAMILIES == ("linear", "hermite", "catmull-rom", "bezier", "bspline", "nurbs")


def test_shapes_scalar_and_arrays(curve: Curve) -> None:
    u0, u1 = curve.domain
    assert curve.evaluate(0.5 * (u0 + u1)).shape == (3,)
    assert curve.evaluate(np.float32(u0)).shape == (3,)
    assert curve.evaluate(np.array(u1)).shape == (3,)
    assert curve.evaluate(np.linspace(u0, u1, 7)).shape == (7, 3)
    assert curve.evaluate(np.linspace(u0, u1, 12).reshape(3, 4)).shape == (3, 4, 3)
    assert curve.evaluate([]).shape == (0, 3)
    assert curve.derivative(u0).shape == (3,)
    assert curve.derivative([u0, u1]).shape == (2, 3)
    out = curve.evaluate(np.linspace(u0, u1, 200))
    assert out.dtype == np.float64 and out.flags.c_contiguous


def test_scalar_path_equals_vector_path(curve: Curve) -> None:
    u = np.linspace(*curve.domain, 41)
    many = curve.evaluate(u)
    one = np.array([curve.evaluate(float(x)) for x in u])
    np.testing.assert_allclose(one, many, rtol=0, atol=1e-13)
    dmany = curve.derivative(u)
    done = np.array([curve.derivative(float(x)) for x in u])
    np.testing.assert_allclose(done, dmany, rtol=0, atol=1e-12)


def test_sorted_and_shuffled_agree(curve: Curve) -> None:
    # Large sorted input takes the per-segment run kernel, shuffled the gather kernel.
    u = np.linspace(*curve.domain, 5000)
    perm = np.random.default_rng(3).permutation(u.size)
    np.testing.assert_allclose(curve.evaluate(u)[perm], curve.evaluate(u[perm]), atol=1e-13)
    np.testing.assert_allclose(curve.derivative(u)[perm], curve.derivative(u[perm]), atol=1e-12)


def test_parameters_outside_domain_are_clamped(curve: Curve) -> None:
    u0, u1 = curve.domain
    np.testing.assert_array_equal(curve.evaluate(u0 - 5.0), curve.evaluate(u0))
    np.testing.assert_array_equal(curve.evaluate([u1 + 1e9, -np.inf]), curve.evaluate([u1, u0]))


def test_nan_parameter_raises(curve: Curve) -> None:
    with pytest.raises(CurveError, match="NaN"):
        curve.evaluate(float("nan"))
    with pytest.raises(CurveError, match="NaN"):
        curve.derivative(np.array([0.0, np.nan]))
    with pytest.raises(CurveError, match="number"):
        curve.evaluate("half")


def test_domains_and_segment_counts() -> None:
    n = KEYS.shape[0]
    expect = {
        "linear": (n - 1, (0.0, n - 1.0)),
        "hermite": (n - 1, (0.0, n - 1.0)),
        "catmull-rom": (n - 1, (0.0, n - 1.0)),
        "bezier": (n - 1, (0.0, n - 1.0)),
        "bspline": (n - 3, (0.0, n - 3.0)),
        "nurbs": (n - 3, (0.0, n - 3.0)),
    }
    for fam, (s, dom) in expect.items():
        c = make_curve(fam, KEYS)
        assert c.segment_count == s, fam
        assert c.domain == dom, fam
        np.testing.assert_array_equal(c.breakpoints(), np.arange(s + 1.0))
        assert c.family == fam and c.dim == 3
    closed = make_curve("catmull-rom", KEYS, closed=True)
    assert closed.domain == (0.0, float(n)) and closed.segment_count == n
    np.testing.assert_allclose(closed.evaluate(float(n)), KEYS[0], atol=1e-14)


def test_keys_and_coefficients_are_read_only(curve: Curve) -> None:
    with pytest.raises(ValueError):
        curve.keys[0, 0] = 1.0
    with pytest.raises(ValueError):
        curve.coefficients[0, 0, 0] = 1.0
    assert curve.coefficients.shape[0] == curve.segment_count


def test_keys_are_a_copy_of_the_input() -> None:
    keys = KEYS.copy()
    c = make_curve("catmull-rom", keys)
    before = c.evaluate(1.5)
    keys[1] += 100.0
    np.testing.assert_array_equal(c.evaluate(1.5), before)


def test_update_rebuilds_and_bumps_version() -> None:
    c = make_curve("catmull-rom", KEYS)
    v0 = c.version
    moved = KEYS.copy()
    moved[2] += [0.0, 0.0, 5.0]
    c.update(moved)
    assert c.version != v0
    np.testing.assert_allclose(c.evaluate(2.0), moved[2], atol=1e-14)
    v1 = c.version
    c.update(alpha=0.5)
    assert c.version != v1 and c.continuity == "G1" and "centripetal" in c.describe()
    np.testing.assert_array_equal(c.keys, moved)  # keys kept when only options change
    c.update(alpha=0.0)
    fresh = make_curve("catmull-rom", moved)
    np.testing.assert_array_equal(
        c.evaluate(np.linspace(0, 5, 11)), fresh.evaluate(np.linspace(0, 5, 11))
    )


def test_failed_update_leaves_curve_unchanged() -> None:
    c = make_curve("nurbs", KEYS)
    v = c.version
    before = c.evaluate(np.linspace(0, 3, 9))
    with pytest.raises(CurveError, match="weights"):
        c.update(weights=[1, 1, -1, 1, 1, 1])
    assert c.version == v
    np.testing.assert_array_equal(c.evaluate(np.linspace(0, 3, 9)), before)


def test_versions_unique_across_curves() -> None:
    a = make_curve("linear", KEYS)
    b = make_curve("linear", KEYS)
    assert a.version != b.version


def test_key_parameters() -> None:
    n = KEYS.shape[0]
    for fam in ("linear", "hermite", "catmull-rom", "bezier"):
        np.testing.assert_array_equal(make_curve(fam, KEYS).key_parameters(), np.arange(n))
    # open uniform B-spline: Greville k - 1, outer two clamped into [0, N-3]
    np.testing.assert_array_equal(
        make_curve("bspline", KEYS).key_parameters(), [0.0, 0.0, 1.0, 2.0, 3.0, 3.0]
    )
    # clamped cubic knots 0,0,0,0,1,2,3,3,3,3: Greville = means of three consecutive inner knots
    g = make_curve("bspline", KEYS, ends="clamped").key_parameters()
    np.testing.assert_allclose(g, [0.0, 1 / 3, 1.0, 2.0, 8 / 3, 3.0])
    np.testing.assert_allclose(make_curve("nurbs", KEYS).key_parameters(), g)


def test_interpolating_flags_and_describe(curve: Curve) -> None:
    text = curve.describe()
    assert curve.continuity in text
    assert ("interpolating" in text) == curve.interpolates
    assert curve.interpolates == (curve.family not in ("bspline", "nurbs"))
    assert (
        curve.continuity
        == {
            "linear": "C0",
            "hermite": "C1",
            "catmull-rom": "C1",
            "bezier": "C1",
            "bspline": "C2",
            "nurbs": "C2",
        }[curve.family]
    )
    assert repr(curve).startswith("<")


def test_control_polygons() -> None:
    n = KEYS.shape[0]
    bez = make_curve("bezier", KEYS).control_polygon()
    assert bez.points.shape == (3 * (n - 1) + 1, 3)
    np.testing.assert_array_equal(bez.points[bez.is_key], KEYS)
    assert bez.is_key.sum() == n and bez.edges.shape == (3 * (n - 1), 2)
    cr = make_curve("catmull-rom", KEYS, closed=True).control_polygon()
    assert cr.edges.shape == (n, 2) and cr.is_key.all()
    w = np.linspace(0.5, 2.0, n)
    nu = make_curve("nurbs", KEYS, weights=w).control_polygon()
    np.testing.assert_array_equal(nu.weights, w)
    np.testing.assert_array_equal(nu.points, KEYS)
    assert nu.edges.max() < nu.points.shape[0]
    herm = make_curve("hermite", KEYS).control_polygon()
    assert (~herm.is_key).sum() == 2 * (n - 1)


def test_explicit_bezier_handles_are_absolute_positions() -> None:
    keys = np.array([[0.0, 0.0], [3.0, 0.0]])
    handles = np.array([[[1.0, 2.0], [2.0, 2.0]]])
    c = make_curve("bezier", keys, handles=handles)
    # cubic Bézier at w = 1/2: (B0 + 3B1 + 3B2 + B3) / 8
    np.testing.assert_allclose(c.evaluate(0.5), [1.5, 1.5], atol=1e-15)
    np.testing.assert_allclose(c.derivative(0.0), 3 * (handles[0, 0] - keys[0]), atol=1e-14)
    assert c.continuity == "C1"  # one segment: no joint where a derivative could jump
    np.testing.assert_array_equal(c.control_polygon().points[1:3], handles[0])


def test_bezier_from_raw_control_points() -> None:
    pts = np.array(
        [[0.0, 0.0], [1.0, 2.0], [2.0, 2.0], [3.0, 0.0], [4.0, -1.0], [5.0, 0.0], [6.0, 1.0]]
    )
    c = BezierCurve.from_control_points(pts)
    assert c.segment_count == 2 and not c.interpolates
    np.testing.assert_allclose(c.evaluate([0.0, 1.0, 2.0]), pts[::3], atol=1e-15)
    np.testing.assert_allclose(c.key_parameters(), np.arange(7) / 3)
    with pytest.raises(CurveError, match=r"3·S \+ 1"):
        make_curve("bezier", pts[:6], raw=True)


def test_hermite_explicit_tangents_used() -> None:
    keys = np.array([[0.0, 0.0], [1.0, 0.0]])
    c = make_curve("hermite", keys, tangents=[[0.0, 4.0], [0.0, -4.0]])
    np.testing.assert_allclose(c.derivative([0.0, 1.0]), [[0.0, 4.0], [0.0, -4.0]], atol=1e-14)
    np.testing.assert_allclose(c.evaluate(0.5), [0.5, 1.0], atol=1e-15)  # 4/8 + 4/8


def test_clamped_bspline_reaches_ends_open_does_not() -> None:
    c = make_curve("bspline", KEYS, ends="clamped")
    np.testing.assert_allclose(c.evaluate([0.0, 3.0]), KEYS[[0, -1]], atol=1e-14)
    o = make_curve("bspline", KEYS)
    np.testing.assert_allclose(o.evaluate(0.0), (KEYS[0] + 4 * KEYS[1] + KEYS[2]) / 6, atol=1e-15)
    assert isinstance(o, BSplineCurve)


def test_two_dimensional_keys_work_for_every_family() -> None:
    keys = KEYS[:, :2]
    for fam in FAMILIES:
        c = make_curve(fam, keys)
        assert c.dim == 2 and c.evaluate(np.linspace(*c.domain, 5)).shape == (5, 2)


# ----------------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    ("family", "count", "need"),
    [
        ("linear", 1, "2"),
        ("hermite", 1, "2"),
        ("catmull-rom", 1, "2"),
        ("bezier", 1, "2"),
        ("bspline", 3, "4"),
        ("nurbs", 3, "4"),
    ],
)
def test_too_few_keys_says_how_many(family: str, count: int, need: str) -> None:
    with pytest.raises(CurveError, match=rf"at least {need} keys, got {count}"):
        make_curve(family, KEYS[:count])


def test_closed_catmull_rom_needs_three() -> None:
    with pytest.raises(CurveError, match="at least 3 keys"):
        make_curve("catmull-rom", KEYS[:2], closed=True)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_keys(bad: float) -> None:
    keys = KEYS.copy()
    keys[3, 1] = bad
    for fam in FAMILIES:
        with pytest.raises(CurveError, match="row 3"):
            make_curve(fam, keys)


def test_bad_key_shapes() -> None:
    with pytest.raises(CurveError, match=r"\(N, D\)"):
        make_curve("linear", [1.0, 2.0, 3.0])
    with pytest.raises(CurveError, match="numbers"):
        make_curve("linear", [[0, 0], [1]])
    with pytest.raises(CurveError, match="numbers"):
        make_curve("linear", [["a", "b"], ["c", "d"]])


def test_unknown_family_suggests() -> None:
    with pytest.raises(CurveError, match="did you mean 'catmull-rom'"):
        make_curve("catmul-rom", KEYS)
    with pytest.raises(CurveError, match="choose one of"):
        make_curve("spaghetti", KEYS)
    assert normalize_family("B-Spline") == "bspline"
    assert normalize_family("Catmull_Rom") == "catmull-rom"


def test_unknown_option_suggests() -> None:
    with pytest.raises(CurveError, match="did you mean 'alpha'"):
        make_curve("catmull-rom", KEYS, alpah=0.5)
    with pytest.raises(CurveError, match="unknown option 'weights' for bspline"):
        make_curve("bspline", KEYS, weights=np.ones(6))
    assert family_options("nurbs") == ("degree", "weights", "knots")


def test_bad_option_values() -> None:
    with pytest.raises(CurveError, match="tangents must have shape"):
        make_curve("hermite", KEYS, tangents=np.zeros((5, 3)))
    with pytest.raises(CurveError, match="handles must have shape"):
        make_curve("bezier", KEYS, handles=np.zeros((5, 3, 3)))
    with pytest.raises(CurveError, match="handles"):
        make_curve("bezier", KEYS, handles=np.full((5, 2, 3), np.nan))
    with pytest.raises(CurveError, match="alpha"):
        make_curve("catmull-rom", KEYS, alpha=2.0)
    with pytest.raises(CurveError, match="true or false"):
        make_curve("catmull-rom", KEYS, closed="yes")
    with pytest.raises(CurveError, match="'open' or 'clamped'"):
        make_curve("bspline", KEYS, ends="periodic")


def test_curve_error_is_an_anim_error_and_value_error() -> None:
    with pytest.raises(AnimError):
        make_curve("linear", KEYS[:1])
    with pytest.raises(ValueError):
        make_curve("linear", KEYS[:1])


def test_closed_curves_join_smoothly_at_the_wrap() -> None:
    c = make_curve("catmull-rom", KEYS, closed=True)
    n = float(KEYS.shape[0])
    np.testing.assert_allclose(c.evaluate(n), c.evaluate(0.0), atol=1e-14)
    np.testing.assert_allclose(c.derivative(n), c.derivative(0.0), atol=1e-13)
    lin = make_curve("linear", KEYS, closed=True)
    assert lin.segment_count == KEYS.shape[0]
    np.testing.assert_allclose(lin.evaluate(n - 0.5), 0.5 * (KEYS[-1] + KEYS[0]), atol=1e-15)


def test_update_changes_coefficients_and_breakpoints() -> None:
    c = make_curve("bspline", KEYS)
    before = c.coefficients.copy()
    c.update(np.vstack([KEYS, [[12.0, 1.0, 0.0]]]))
    assert c.segment_count == 4 and c.breakpoints()[-1] == 4.0
    assert c.coefficients.shape == (4, 4, 3)
    np.testing.assert_array_equal(c.coefficients[:3], before)  # local control: old spans kept
    c.update(ends="clamped")
    np.testing.assert_allclose(c.evaluate(4.0), [12.0, 1.0, 0.0], atol=1e-14)


def test_rational_scalar_path_equals_vector_path() -> None:
    c = make_curve("nurbs", KEYS, degree=2, weights=[1.0, 3.0, 0.5, 2.0, 1.0, 0.7])
    u = np.linspace(*c.domain, 29)
    np.testing.assert_allclose([c.evaluate(float(x)) for x in u], c.evaluate(u), atol=1e-13)
    np.testing.assert_allclose([c.derivative(float(x)) for x in u], c.derivative(u), atol=1e-12)


def test_update_draws_a_version_larger_than_any_before() -> None:
    """The documented rule: not "+1" (other curves draw from the same counter), but larger
    than every version handed out so far, and unchanged by a refused update."""
    c = make_curve("catmull-rom", KEYS)
    alone = c.version
    c.update(KEYS * 2)
    assert c.version == alone + 1  # nothing else was built in between
    other = make_curve("linear", KEYS)
    c.update(KEYS * 3)
    assert c.version > other.version > alone + 1
    before = c.version
    with pytest.raises(CurveError):
        c.update(alpha=7.0)
    assert c.version == before
