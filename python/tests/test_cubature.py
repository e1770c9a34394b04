"""The cubature against QMCPy 2.4's fixtures (the crate's), its guarantee, and RQMC."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ndtri

import qmcsampling as qs


def expsum(x):
    return np.exp(x @ (1.0 / np.arange(1, x.shape[1] + 1)))


def poly(x):
    return np.prod(1.0 + (x - 0.5) ** 3 + x**2 - 1.0 / 3.0, axis=1)


def keister(x):
    d = x.shape[1]
    return np.pi ** (d / 2) * np.cos(np.sqrt((ndtri(x) ** 2).sum(axis=1) / 2))


FUNCS = {"expsum": expsum, "poly": poly, "keister": keister}


def _fixture(path):
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            yield line.split(" | ")


def test_net_rule_stops_where_qmcpys_cubqmcnetg_stops(data_dir):
    # QMCPy ran on Sobol' points XORed with recorded 63-bit shifts; the same points come
    # from the plain net with the shift applied to the exact 63-bit integers of each point.
    cases = 0
    for head, shifts in _fixture(data_dir / "qmcpy_cubnetg.txt"):
        name, d, abs_tol, rel_tol, n, est, _bound = head.split()
        d, n, est = int(d), int(n), float(est)
        shift = np.array([int(s) for s in shifts.split()], dtype=np.uint64)
        g = FUNCS[name]

        def shifted(x, g=g, shift=shift):
            k = (x * 2.0**63).astype(np.uint64) ^ shift
            return g(k.astype(np.float64) * 2.0**-63)

        r = qs.integrate(shifted, d, abs_tol=float(abs_tol), rel_tol=float(rel_tol), scramble=False)
        assert r.n == n, head
        assert abs(r.estimate - est) <= 1e-12 * abs(est), (head, r.estimate)
        cases += 1
    assert cases == 16


def test_lattice_rule_stops_where_qmcpys_cublatticeg_stops(data_dir):
    cases = 0
    for head, shifts, _z in _fixture(data_dir / "qmcpy_cublatticeg.txt"):
        name, d, abs_tol, rel_tol, n, met, est, _bound = head.split()
        d, n, est = int(d), int(n), float(est)
        shift = np.array([float(s) for s in shifts.split()])
        g = FUNCS[name]

        def periodized(x, g=g, shift=shift):
            # QMCPy's float shift modulo one, then its baker's transform.
            return g(1.0 - 2.0 * np.abs((x + shift) % 1.0 - 0.5))

        with pytest.warns(qs.BudgetWarning) if met == "0" else _quiet():
            r = qs.integrate(
                periodized, d, abs_tol=float(abs_tol), rel_tol=float(rel_tol),
                method="lattice", scramble=False, ptransform="none",
            )
        assert r.n == n and r.met == (met == "1"), head
        assert abs(r.estimate - est) <= 1e-12 * abs(est), (head, r.estimate)
        cases += 1
    assert cases >= 8


class _quiet:
    def __enter__(self):
        import warnings

        self._c = warnings.catch_warnings()
        self._c.__enter__()
        warnings.simplefilter("error", qs.BudgetWarning)

    def __exit__(self, *exc):
        return self._c.__exit__(*exc)


@pytest.mark.parametrize("method", ["net", "lattice"])
def test_built_in_and_numpy_keister_give_the_same_result(method):
    a = qs.integrate("keister", 4, abs_tol=1e-3, method=method, seed=5)
    b = qs.integrate(keister, 4, abs_tol=1e-3, method=method, seed=5)
    assert a.n == b.n and abs(a.estimate - b.estimate) <= 1e-12 * abs(a.estimate)
    assert abs(a.estimate - a.exact) <= 1e-3 and b.exact is None
    assert a.met and a.time_s > 0 and a.method == method and a.d == 4
    assert set(a.to_dict()) == {"estimate", "error_bound", "n", "time_s", "met", "method", "d", "exact"}


@pytest.mark.parametrize("method", ["net", "lattice"])
def test_the_error_is_within_tolerance_for_every_seed(method):
    exact = np.prod([j * (np.exp(1 / j) - 1) for j in range(1, 4)])
    for seed in range(8):
        r = qs.integrate(expsum, 3, abs_tol=1e-5, method=method, seed=seed)
        assert r.met and abs(r.estimate - exact) <= 1e-5, (seed, r)


def test_genz_built_ins_and_the_budget():
    r = qs.integrate("gaussian", 3, abs_tol=1e-4, seed=2)
    assert abs(r.estimate - r.exact) <= 1e-4
    with pytest.warns(qs.BudgetWarning, match="not met"):
        r = qs.integrate("discontinuous", 4, abs_tol=1e-9, n_max=2**14)
    assert not r.met and r.n == 2**14
    assert set(qs.BUILTIN_INTEGRANDS) >= {"keister", "oscillatory", "c0"}


def test_rqmc_interval_covers_and_replicates_are_independent():
    exact = np.prod([j * (np.exp(1 / j) - 1) for j in range(1, 4)])
    covered = 0
    for seed in range(20):
        est = qs.rqmc_estimate(expsum, qs.Sobol(3, randomization="owen", seed=seed), 256, 8, confidence=0.9)
        covered += est.covers(exact)
        assert est.repetitions == 8 and est.n == 256 and est.std_error > 0
    assert covered >= 13  # 90% intervals: 18 expected, P(fewer than 13) < 1e-3
    a = qs.rqmc_estimate("keister", qs.Halton(3, seed=1), 500, 4)
    b = qs.rqmc_estimate(keister, qs.Halton(3, seed=1), 500, 4)
    assert a.mean == pytest.approx(b.mean, rel=1e-13) and a.exact is not None


def test_integrand_errors_propagate_unchanged():
    class Mine(Exception):
        pass

    boom = Mine("from the integrand")

    def f(x):
        raise boom

    with pytest.raises(Mine) as info:
        qs.integrate(f, 2)
    assert info.value is boom
    with pytest.raises(Mine):
        qs.rqmc_estimate(f, qs.Sobol(2, seed=1), 16, 4)


@pytest.mark.parametrize(
    "f,match",
    [
        (lambda x: x, "shape"),
        (lambda x: x.sum(), "shape"),
        (lambda x: np.ones(x.shape[0] + 1), "shape"),
        (lambda x: np.where(x[:, 0] > 0.5, np.nan, 1.0), "finite"),
        (lambda x: ["a"] * x.shape[0], "could not convert"),
    ],
)
def test_wrong_returns_are_value_errors(f, match):
    with pytest.raises(ValueError, match=match):
        qs.integrate(f, 2)
