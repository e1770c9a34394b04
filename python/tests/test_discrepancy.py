"""The discrepancies against scipy.stats.qmc.discrepancy and closed forms."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.stats import qmc

import qmcsampling as qs

SAMPLES = [
    ("random", lambda n, d: np.random.default_rng(n * d).random((n, d))),
    ("sobol", lambda n, d: qmc.Sobol(d, seed=n).random(n)),
    ("halton", lambda n, d: qs.Halton(d, scramble=False).random(n)),
]


def _reference(x: np.ndarray, method: str) -> float:
    """scipy's formulas (Fang, Li & Sudjianto) evaluated in extended precision."""
    x = x.astype(np.longdouble)
    n, d = x.shape
    a = np.abs(x - np.longdouble(0.5))
    one = np.longdouble(1)
    if method == "CD":
        c, t = (one * 13 / 12) ** d, np.prod(1 + a / 2 - a * a / 2, axis=1)
        pair = lambda i: np.prod(1 + a[i] / 2 + a / 2 - np.abs(x[i] - x) / 2, axis=1)
    elif method == "WD":
        c, t = -((one * 4 / 3) ** d), np.zeros(n, dtype=np.longdouble)
        pair = lambda i: np.prod(one * 3 / 2 - np.abs(x[i] - x) * (1 - np.abs(x[i] - x)), axis=1)
    elif method == "MD":
        c, t = (one * 19 / 12) ** d, np.prod(one * 5 / 3 - a / 4 - a * a / 4, axis=1)
        u = lambda i: np.abs(x[i] - x)
        pair = lambda i: np.prod(one * 15 / 8 - a[i] / 4 - a / 4 - 3 * u(i) / 4 + u(i) ** 2 / 2, axis=1)
    else:
        c, t = (one / 3) ** d, np.prod((1 - x * x) / 2, axis=1)
        pair = lambda i: np.prod(1 - np.maximum(x[i], x), axis=1)
    s = sum(pair(i).sum() for i in range(n))
    if method == "L2-star":
        return float(np.sqrt(c - 2 * t.sum() / n + s / n / n))
    return float(c - 2 * t.sum() / n + s / n / n)


@pytest.mark.parametrize("method", ["CD", "WD", "MD", "L2-star"])
@pytest.mark.parametrize("n,d", [(1, 3), (7, 1), (20, 2), (40, 5), (60, 8)])
@pytest.mark.parametrize("kind,make", SAMPLES)
def test_the_four_discrepancies_equal_scipys_within_1e_12(method, n, d, kind, make):
    # Where scipy's double-precision sums are themselves accurate to 1e-12.
    x = make(n, d)
    ours = qs.discrepancy(x, method=method)
    theirs = qmc.discrepancy(x, method=method)
    assert abs(ours - theirs) <= 1e-12 * abs(theirs), (ours, theirs)


@pytest.mark.skipif(np.finfo(np.longdouble).eps > 1e-18, reason="needs an extended-precision long double")
@pytest.mark.parametrize("method", ["CD", "WD", "MD", "L2-star"])
@pytest.mark.parametrize("n,d", [(500, 5), (2000, 10), (4000, 3)])
def test_larger_sets_are_within_1e_12_of_extended_precision_where_scipy_drifts(method, n, d):
    # D² is O(1/N) while scipy's terms are O(c^d): scipy's plain sums lose digits as N
    # grows (1e-11 to 6e-9 relative here); the crate's double-double sums keep them, to
    # the rounding of the individual pair terms (a few 1e-12 of D² at these sizes).
    x = np.random.default_rng(n * d).random((n, d))
    ref = _reference(x, method)
    ours = qs.discrepancy(x, method=method)
    theirs = qmc.discrepancy(x, method=method)
    assert abs(ours - ref) <= 1e-11 * abs(ref), (ours, ref)
    assert abs(ours - ref) <= abs(theirs - ref) + 3e-12 * abs(ref)


def test_cd_wd_md_are_squared_and_l2_star_is_not_as_in_scipy():
    # One point at the centre in 1-D: L2-star² = 1/3 - (1 - 1/4) + (1 - 1/2) = 1/12,
    # centred² = 13/12 - 2 (1 + 0 - 0) + (1 + 0) = 1/12 (Fang, Li & Sudjianto's formulas).
    x = np.array([[0.5]])
    assert qs.discrepancy(x, method="L2-star") == pytest.approx(np.sqrt(1 / 12), rel=1e-15)
    assert qs.discrepancy(x, method="CD") == pytest.approx(1 / 12, rel=1e-15)


def _symmetric_squared(x: np.ndarray) -> float:
    """Hickernell's symmetric L2 discrepancy, D² = (4/3)^d − (2/N) Σ Π (1 + 2x − 2x²)
    + (2^d/N²) Σ Σ Π (1 − |x − y|), directly."""
    n, d = x.shape
    a = np.prod(1 + 2 * x - 2 * x**2, axis=1).sum()
    b = np.prod(1 - np.abs(x[:, None, :] - x[None, :, :]), axis=2).sum()
    return (4 / 3) ** d - 2 / n * a + 2**d / n**2 * b


def test_the_symmetric_discrepancy_matches_its_formula():
    x = np.random.default_rng(3).random((300, 4))
    assert qs.discrepancy(x, method="SD") == pytest.approx(_symmetric_squared(x), rel=1e-10)


def test_star_discrepancy_in_one_dimension_is_the_closed_form():
    x = np.sort(np.random.default_rng(1).random(200))
    i = np.arange(1, 201)
    closed = max((i / 200 - x).max(), (x - (i - 1) / 200).max())
    s = qs.star_discrepancy(x[:, None])
    assert s.exact and s.value == pytest.approx(closed, rel=1e-14)


def test_star_discrepancy_in_two_dimensions_equals_brute_force():
    x = qs.Halton(2, seed=4).random(40)
    grid = [np.append(np.unique(x[:, j]), 1.0) for j in range(2)]
    best = 0.0
    for a, b in itertools.product(*grid):
        open_ = np.mean((x[:, 0] < a) & (x[:, 1] < b))
        closed = np.mean((x[:, 0] <= a) & (x[:, 1] <= b))
        best = max(best, a * b - open_, closed - a * b)
    s = qs.star_discrepancy(x)
    assert s.exact and s.value == pytest.approx(best, abs=1e-15)
    box = s.corner
    inside = (x <= box).all(axis=1) if s.closed else (x < box).all(axis=1)
    assert inside.sum() == s.count
    assert abs(s.count / 40 - np.prod(box)) == pytest.approx(s.lower, abs=1e-15)


def test_star_discrepancy_brackets_in_higher_dimension():
    x = qs.Sobol(6, seed=2).random(512)
    s = qs.star_discrepancy(x, exact_work=1.0, max_cells=2000)
    assert not s.exact and s.value is None and 0 < s.lower <= s.upper


@pytest.mark.parametrize(
    "bad,error,match",
    [
        (np.array([0.1, 0.2]), ValueError, "2D"),
        (np.array([[0.1, np.nan]]), ValueError, "NaN"),
        (np.array([[0.1, 1.5]]), ValueError, "1.5"),
        (np.empty((0, 3)), ValueError, "point"),
        ([["a", "b"]], ValueError, "convert"),
    ],
)
def test_bad_samples_are_value_errors(bad, error, match):
    with pytest.raises(error, match=match):
        qs.discrepancy(bad)
    with pytest.raises(error, match=match):
        qs.star_discrepancy(bad)


def test_unknown_methods_and_iterative():
    x = np.full((4, 2), 0.5)
    with pytest.raises(ValueError, match="not a valid method"):
        qs.discrepancy(x, method="cd")
    with pytest.raises(NotImplementedError):
        qs.discrepancy(x, iterative=True)
