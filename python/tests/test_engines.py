"""The engines against scipy.stats.qmc, QMCPy's fixtures and exact arithmetic."""

from __future__ import annotations

import contextlib
import copy
import pickle
import threading
import time
import warnings
from fractions import Fraction

import numpy as np
import pytest
from scipy.stats import qmc

import qmcsampling as qs

PRIMES = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37]


@pytest.mark.parametrize("d", [1, 2, 5, 32, 100])
@pytest.mark.parametrize("n", [1, 7, 256, 1000, 4096])
def test_unscrambled_sobol_equals_scipy_draw_by_draw(d, n):
    ours, theirs = qs.Sobol(d, scramble=False), qmc.Sobol(d, scramble=False)
    with pytest.warns(UserWarning) if n & (n - 1) else _no_warning():
        a = ours.random(n)
    with pytest.warns(UserWarning) if n & (n - 1) else _no_warning():
        b = theirs.random(n)
    assert a.dtype == np.float64 and a.flags.c_contiguous
    np.testing.assert_array_equal(a, b)
    # Continuing, after a fast-forward, and from reset: still scipy's points.
    np.testing.assert_array_equal(ours.random(5), theirs.random(5))
    np.testing.assert_array_equal(ours.fast_forward(1234).random(17), theirs.fast_forward(1234).random(17))
    np.testing.assert_array_equal(ours.reset().random_base2(6), theirs.reset().random_base2(6))


@contextlib.contextmanager
def _no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def _scipy_gray_point(sv: np.ndarray, position: int) -> np.ndarray:
    """scipy's own 64-bit direction numbers XORed over the bits of the Gray code of
    ``position`` (the definition of a digital sequence), rounded to float64 as scipy
    scales them; scipy's own fast_forward stops at 2**32 (uint32 arguments)."""
    g = position ^ (position >> 1)
    x = np.zeros(sv.shape[0], dtype=np.uint64)
    k = 0
    while g:
        if g & 1:
            x ^= sv[:, k]
        g >>= 1
        k += 1
    return np.minimum(x.astype(np.float64) * 2.0**-64, 1 - 2.0**-53)


def test_fast_forward_past_two_to_the_32_and_to_the_last_index_matches_scipys_direction_numbers():
    d = 12
    sv = qmc.Sobol(d, scramble=False, bits=64)._sv
    for start in [2**32 - 3, 2**32, 2**40 + 12345, 2**53 - 2, 2**63 - 1, 2**64 - 6]:
        got = qs.Sobol(d, scramble=False).fast_forward(start).random(6)
        want = np.array([_scipy_gray_point(sv, start + k) for k in range(6)])
        np.testing.assert_array_equal(got, want)
        assert ((got >= 0) & (got < 1)).all()
    s = qs.Sobol(d, scramble=False).fast_forward(2**64 - 1)
    assert s.random(1).shape == (1, d)
    assert s.random(0).shape == (0, d)  # at the end, an empty draw is still empty
    with pytest.raises(ValueError, match="At most"):
        s.random(1)


def test_sobol_in_21201_dimensions_equals_scipy():
    a = qs.Sobol(21201, scramble=False).random(64)
    b = qmc.Sobol(21201, scramble=False).random(64)
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="at most 21201"):
        qs.Sobol(21202)


def _radical_inverse(i: int, b: int) -> Fraction:
    f, w = Fraction(0), Fraction(1, b)
    while i:
        f += (i % b) * w
        w /= b
        i //= b
    return f


@pytest.mark.parametrize("d", [1, 4, 12])
def test_unscrambled_halton_is_the_correctly_rounded_radical_inverse_and_scipy_within_2_ulps(d):
    n = 600
    ours = qs.Halton(d, scramble=False).fast_forward(100).random(n)
    exact = np.array([[float(_radical_inverse(100 + i, PRIMES[j])) for j in range(d)] for i in range(n)])
    np.testing.assert_array_equal(ours, exact)
    # scipy sums the digits in floating point: equal in base 2, within 2 ulps elsewhere.
    theirs = qmc.Halton(d, scramble=False).fast_forward(100).random(n)
    np.testing.assert_array_equal(ours[:, 0], theirs[:, 0])
    assert (np.abs(ours - theirs) <= 2 * np.spacing(np.maximum(ours, theirs))).all()


def test_hammersley_is_exact_and_finite():
    h = qs.Hammersley(3, 10)
    x = h.random(10)
    want = [[i / 10, float(_radical_inverse(i, 2)), float(_radical_inverse(i, 3))] for i in range(10)]
    np.testing.assert_array_equal(x, want)
    with pytest.raises(ValueError, match="At most 10"):
        h.random(1)


def test_interlaced_sobol_equals_qmcpys_fixture(data_dir):
    alpha, rows = None, {}
    for line in (data_dir / "qmcpy_interlaced.txt").read_text().splitlines():
        f = line.split()
        if not f or line.startswith("#") or f[0] == "checksum":
            continue
        if f[0] == "alpha":
            alpha = int(f[1])
            continue
        ints = line.split("|")[0].split()
        rows.setdefault(alpha, []).append((int(ints[0]), [int(v) for v in ints[1:]]))
    assert set(rows) >= {2, 3}
    for alpha, points in rows.items():
        engine = qs.InterlacedSobol(8, alpha, scramble=False)
        for index, ints in points[:60]:
            got = engine.reset().fast_forward(index).random(1)[0]
            np.testing.assert_array_equal(got, np.array(ints, dtype=np.float64) * 2.0**-63)


def test_lattice_equals_qmcpys_fixture_and_every_power_of_two_prefix_is_a_lattice(data_dir):
    dims, rows, order = None, [], None
    for line in (data_dir / "qmcpy_lattice.txt").read_text().splitlines():
        f = line.split()
        if line.startswith("#") or f[0] == "checksum":
            continue
        if f[0] == "dims":
            dims = [int(v) for v in f[1:]]
        elif f[0] == "order":
            order = f[1]
        elif order == "radical-inverse":
            rows.append((int(f[0]), [int(v) for v in f[1:]]))
    lat = qs.Lattice(9125, scramble=False)
    for index, ks in rows[:80]:
        got = lat.reset().fast_forward(index).random(1)[0, dims]
        np.testing.assert_array_equal(got, np.array(ks) / 2.0**20)
    # The first 2^m points are a group under addition modulo one.
    x = qs.Lattice(5, scramble=False).random_base2(6)
    k = np.rint(x * 64).astype(int)
    group = {tuple(r) for r in k}
    assert len(group) == 64
    assert all(tuple((k[3] + r) % 64) in group for r in k)
    with pytest.raises(ValueError, match="At most 1048576"):
        qs.Lattice(2).fast_forward(2**20).random(1)


def _elementary_counts(x: np.ndarray, a: int, b: int) -> np.ndarray:
    i = np.floor(x[:, 0] * 2**a).astype(int)
    j = np.floor(x[:, 1] * 2**b).astype(int)
    return np.bincount(i * 2**b + j, minlength=2 ** (a + b))


@pytest.mark.parametrize("randomization", ["owen", "lms", "shift"])
def test_scrambled_sobol_points_are_still_0_m_2_nets(randomization):
    m = 10
    for seed in range(5):
        x = qs.Sobol(2, randomization=randomization, seed=seed).random_base2(m)
        for a in range(m + 1):
            assert (_elementary_counts(x, a, m - a) == 1).all(), (randomization, seed, a)


def test_scrambled_halton_points_stratify_mixed_radix_boxes():
    for randomization in ["permutation", "owen"]:
        x = qs.Halton(2, randomization=randomization, seed=3).random(2**4 * 3**3)
        i = np.floor(x[:, 0] * 16).astype(int)
        j = np.floor(x[:, 1] * 27).astype(int)
        assert (np.bincount(i * 27 + j, minlength=432) == 1).all(), randomization


ENGINES = [
    lambda s: qs.Sobol(3, randomization="owen", seed=s),
    lambda s: qs.Sobol(3, randomization="lms", seed=s),
    lambda s: qs.Sobol(3, randomization="shift", seed=s),
    lambda s: qs.Halton(3, randomization="permutation", seed=s),
    lambda s: qs.Halton(3, randomization="owen", seed=s),
    lambda s: qs.Lattice(3, seed=s),
    lambda s: qs.InterlacedSobol(3, 2, seed=s),
]


@pytest.mark.parametrize("make", ENGINES)
def test_randomised_points_are_uniform_so_means_over_seeds_are_unbiased(make):
    # Each randomised point is uniform on the cube: over 400 seeds the mean of a point's
    # coordinate is 1/2 with standard error sqrt(1/12/400) = 0.0144 (5 sigma here), and the
    # mean of a 16-point estimate of the integral of x0 x1 x2 is 1/8.
    seeds = range(400)
    first = np.array([make(s).random(16) for s in seeds])
    assert abs(first[:, 5, :].mean() - 0.5) < 5 * np.sqrt(1 / 12 / 1200)
    est = first.prod(axis=2).mean(axis=1)
    assert abs(est.mean() - 0.125) < 5 * est.std() / np.sqrt(len(est)) + 1e-12


def test_edge_indices_stay_strictly_inside_the_cube_in_float64_and_float32():
    for e in [qs.Sobol(40, randomization=r, seed=1) for r in ("owen", "lms", "shift")]:
        for start in [2**32 - 2, 2**53 - 2, 2**64 - 4]:
            for dtype in (np.float64, np.float32):
                x = e.reset().fast_forward(start).random(4, dtype=dtype)
                assert x.dtype == dtype and ((x >= 0) & (x < 1)).all()
    x = qs.Halton(30, randomization="owen", seed=2).fast_forward(2**64 - 5).random(5, dtype=np.float32)
    assert ((x >= 0) & (x < 1)).all()


def test_float32_is_the_float64_rounded_once_where_the_float64_is_exact():
    x64 = qs.Sobol(8, scramble=False).random(4096)
    x32 = qs.Sobol(8, scramble=False).random(4096, dtype=np.float32)
    np.testing.assert_array_equal(x32, x64.astype(np.float32))  # dyadic values below 2^-24 steps
    h64 = qs.Halton(6, seed=1).random(2000)
    h32 = qs.Halton(6, seed=1).random(2000, dtype=np.float32)
    assert (np.abs(h32 - h64) <= np.spacing(h32.astype(np.float32))).all()


def test_large_draws_on_threads_equal_small_sequential_draws():
    for make in ENGINES + [lambda s: qs.Sobol(7, seed=s, order="natural")]:
        big = make(9).random(50_000)
        e = make(9)
        parts = np.vstack([e.random(k) for k in (1, 999, 20_000, 29_000)])
        np.testing.assert_array_equal(big, parts)


def test_out_fills_an_existing_array():
    e = qs.Sobol(5, seed=4)
    out = np.full((1024, 5), -1.0)
    assert e.random(1024, out=out) is out
    np.testing.assert_array_equal(out, qs.Sobol(5, seed=4).random(1024))
    out32 = np.empty((8, 5), dtype=np.float32)
    e.random(8, out=out32)
    with pytest.raises(ValueError, match="shape"):
        e.random(3, out=np.empty((4, 5)))
    with pytest.raises(ValueError, match="contiguous"):
        e.random(4, out=np.empty((5, 4)).T)
    with pytest.raises(TypeError):
        e.random(4, out=np.empty((4, 5), dtype=np.int64))


def test_seeds_reproduce_and_generators_advance():
    a = qs.Sobol(4, seed=123).random(8)
    np.testing.assert_array_equal(a, qs.Sobol(4, seed=123).random(8))
    assert not np.array_equal(a, qs.Sobol(4, seed=124).random(8))
    g = np.random.default_rng(5)
    x, y = qs.Halton(3, seed=g).random(4), qs.Halton(3, seed=g).random(4)
    assert not np.array_equal(x, y)  # the generator advanced: independent replicates
    g = np.random.default_rng(5)
    np.testing.assert_array_equal(x, qs.Halton(3, seed=g).random(4))
    np.testing.assert_array_equal(y, qs.Halton(3, seed=g).random(4))
    big = qs.Sobol(2, seed=2**200 + 1).random(4)  # any Python int
    np.testing.assert_array_equal(big, qs.Sobol(2, seed=2**200 + 1).random(4))
    np.testing.assert_array_equal(qs.Sobol(2, rng=7).random(2), qs.Sobol(2, seed=7).random(2))
    assert qs.Sobol(2, seed=np.uint64(2**64 - 1)).seed_u64 == 2**64 - 1
    assert not np.array_equal(qs.Sobol(2).random(4), qs.Sobol(2).random(4))


def test_scipy_takes_the_engines():
    from scipy.integrate import qmc_quad

    e = qs.Sobol(3, seed=11)
    assert isinstance(e, qmc.QMCEngine)
    r = qmc_quad(lambda x: x.prod(axis=0), [0, 0, 0], [1, 1, 2], qrng=e, n_points=1024)
    assert abs(r.integral - 0.5) < 1e-4 and r.standard_error < 1e-4
    r = qmc_quad(lambda x: x.sum(axis=0), [0, 0], [1, 1], qrng=qs.Halton(2, seed=1))
    assert abs(r.integral - 1.0) < 1e-3
    x = qmc.scale(qs.Lattice(2, seed=1).random(8), [0, 2], [10, 5])
    assert ((x[:, 0] >= 0) & (x[:, 0] < 10) & (x[:, 1] >= 2) & (x[:, 1] < 5)).all()
    k = qs.Sobol(2, seed=1).integers([0, 0], u_bounds=[3, 4], n=64)
    assert k.dtype == np.int64 and (k >= 0).all() and (k < [3, 4]).all()
    opt = qs.Halton(3, seed=2, optimization="random-cd").random(32)
    assert qmc.discrepancy(opt) <= qmc.discrepancy(qs.Halton(3, seed=2).random(32))


def test_edge_cases_behave_as_scipys():
    assert qs.Sobol(3).random(0).shape == (0, 3)
    assert qs.Sobol(0).random(5).shape == (5, 0) == qmc.Sobol(0).random(5).shape
    assert qs.Halton(0).random(2).shape == (2, 0)
    with pytest.raises(ValueError, match="power of 2"):
        qs.Sobol(2).fast_forward(3).random_base2(2)
    e = qs.Sobol(2, scramble=False, bits=4)
    e.random(16)
    with pytest.raises(ValueError, match="At most 16"):
        e.random(1)


def test_copies_and_pickles_continue_the_sequence():
    e = qs.Sobol(4, randomization="owen", seed=8)
    e.random(10)
    for c in (copy.deepcopy(e), pickle.loads(pickle.dumps(e))):
        np.testing.assert_array_equal(c.random(6), qs.Sobol(4, randomization="owen", seed=8).fast_forward(10).random(6))


def test_the_gil_is_released_while_points_are_generated():
    # The main thread keeps running Python while another thread is inside `random`:
    # it records times strictly inside the call, which it could not if the call held the GIL.
    e = qs.Sobol(128, randomization="owen", seed=1)
    span = []

    def work():
        span.append(time.perf_counter())
        e.random(2**18)
        span.append(time.perf_counter())

    stamps = []
    t = threading.Thread(target=work)
    t.start()
    while t.is_alive() and len(stamps) < 10_000_000:
        stamps.append(time.perf_counter())
    t.join()
    t0, t1 = span
    assert t1 - t0 > 0.02, "the call is too short to tell"
    inside = [s for s in stamps if t0 + 0.01 < s < t1 - 0.01]
    assert len(inside) > 100
