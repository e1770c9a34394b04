"""Guaranteed cubature with QMCPy's stopping rules, and RQMC estimates with a Student-t
interval; the integrand is a vectorised Python callable or a built-in one run in Rust."""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import asdict, dataclass
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _core
from ._engines import QMCEngine, _count
from ._seed import seed_to_u64

Integrand = Union[str, Callable[[np.ndarray], Any]]

#: The built-in integrands, evaluated in Rust: Keister's and Genz's six families.
BUILTIN_INTEGRANDS = tuple(_core.builtin_names())

# QMCPy's n_limit; the rule keeps every value (8 bytes) plus half a transform (4).
_QMCPY_N_LIMIT = 2**35
_BYTES_PER_POINT = 12
_BLOCK = 1 << 16
# At most this many coordinates per integrand call (32 MiB of float64).
_BLOCK_COORDS = 1 << 22


def _block(d: int) -> int:
    """Points per integrand call: 65,536, fewer in high dimension."""
    return max(1, min(_BLOCK, _BLOCK_COORDS // max(d, 1)))


class BudgetWarning(UserWarning):
    """The tolerance was not met within ``n_max`` points (the result has ``met=False``)."""


@dataclass(frozen=True)
class IntegrationResult:
    """The outcome of `integrate`, with the fields of ``ir integrate --format json``.

    ``estimate`` and ``error_bound`` are the rule's (the bound is guaranteed for integrands
    in the rule's cone); ``n`` the points used; ``time_s`` the seconds the rule took
    (integrand calls included, the point set's construction not); ``met`` whether the
    tolerance was met; ``exact`` the exact integral of a built-in integrand.
    """

    estimate: float
    error_bound: float
    n: int
    time_s: float
    met: bool
    method: str
    d: int
    exact: Optional[float] = None

    def to_dict(self) -> dict:
        """The fields as a dict (what ``json.dumps`` takes)."""
        return asdict(self)


@dataclass(frozen=True)
class RQMCResult:
    """The outcome of `rqmc_estimate`: the mean of the replicate means, its standard
    error, and the two-sided Student-t interval at the requested confidence."""

    mean: float
    std_error: float
    ci_low: float
    ci_high: float
    repetitions: int
    n: int
    exact: Optional[float] = None

    def covers(self, value: float) -> bool:
        """Whether ``value`` lies in the interval."""
        return self.ci_low <= value <= self.ci_high


def _checked(f: Callable[[np.ndarray], Any]) -> Callable[[np.ndarray], np.ndarray]:
    """``f`` with its return checked: ``n`` finite values for ``n`` points."""

    def call(x: np.ndarray) -> np.ndarray:
        y = np.asarray(f(x), dtype=np.float64)
        n = x.shape[0]
        if y.shape != (n,):
            raise ValueError(
                f"the integrand must return {n} values for an array of {n} points "
                f"(shape {x.shape}); it returned an array of shape {y.shape}"
            )
        bad = ~np.isfinite(y)
        if bad.any():
            k = int(np.argmax(bad))
            raise ValueError(f"the integrand returned {y[k]} at the point {x[k].tolist()} (values must be finite)")
        return np.ascontiguousarray(y)

    return call


def _integrand(f: Integrand) -> tuple:
    if isinstance(f, str):
        return None, f
    if callable(f):
        return _checked(f), None
    raise TypeError(f"f must be a callable or the name of a built-in integrand (got {type(f).__name__})")


def _log2(n: Any, name: str) -> int:
    n = _count(n, name)
    if n < 1:
        raise ValueError(f"{name} must be at least 1")
    return n.bit_length() - 1


def _memory_bytes() -> Optional[int]:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        return None


def _default_n_max(method: str) -> int:
    if method == "lattice":
        return 1 << _core.LATTICE_MAX_LOG2_POINTS
    memory = _memory_bytes()
    if memory is None:  # pragma: no cover
        return 1 << 30
    fits = memory // 2 // _BYTES_PER_POINT
    return min(_QMCPY_N_LIMIT, 1 << (fits.bit_length() - 1))


def integrate(
    f: Integrand,
    d: int,
    *,
    abs_tol: float = 1e-2,
    rel_tol: float = 0.0,
    method: str = "net",
    n_init: int = 1024,
    n_max: Optional[int] = None,
    seed: Any = None,
    scramble: bool = True,
    ptransform: str = "baker",
) -> IntegrationResult:
    """Integrates ``f`` over ``[0, 1)^d`` until the guaranteed error bound is at most
    ``max(abs_tol, rel_tol * |integral|)``: QMCPy's ``CubQMCNetG`` (``method="net"``,
    Walsh coefficients of linearly scrambled, digitally shifted Sobol' points) or
    ``CubQMCLatticeG`` (``method="lattice"``, Fourier coefficients of the shifted
    Kuo–Nuyens lattice with the baker's ``ptransform``), doubling from ``n_init`` points.

    ``f`` is a vectorised callable (an ``(n, d)`` array in, ``n`` values out), called on
    blocks of at most 65,536 points; an exception it raises propagates unchanged. Or the
    name of a built-in integrand evaluated in Rust (``"keister"``, or a Genz family with
    parameters drawn from ``seed``; see ``BUILTIN_INTEGRANDS``).

    ``n_max`` is the budget (rounded down to a power of two): past it the result has
    ``met=False`` and a `BudgetWarning` is issued. Default: QMCPy's 2**35 for the net,
    lowered where the values (12 bytes a point) would not fit in half the memory; 2**20,
    the lattice's, for the lattice. ``seed`` randomises the points (any seed
    ``numpy.random.default_rng`` takes; for a built-in integrand it also draws the Genz
    parameters, and its default is 0, as ``ir integrate``'s); ``scramble=False`` uses the
    plain points. Ctrl-C interrupts it.

    >>> import numpy as np
    >>> from qmcsampling import integrate
    >>> r = integrate(lambda x: x.prod(axis=1), 3, abs_tol=1e-6, seed=7)
    >>> r.met and abs(r.estimate - 0.125) <= 1e-6
    True
    >>> k = integrate("keister", 4, abs_tol=1e-3, seed=1)
    >>> abs(k.estimate - k.exact) <= 1e-3
    True
    """
    func, name = _integrand(f)
    d = _count(d, "d")
    if method not in ("net", "lattice"):
        raise ValueError(f"method must be 'net' or 'lattice' (got {method!r})")
    if ptransform not in ("baker", "none"):
        raise ValueError(f"ptransform must be 'baker' or 'none' (got {ptransform!r})")
    if ptransform != "baker" and method != "lattice":
        raise ValueError("ptransform applies to method='lattice' only")
    abs_tol, rel_tol = float(abs_tol), float(rel_tol)
    m_init = _log2(n_init, "n_init")
    if 1 << m_init != n_init:
        raise ValueError(f"n_init must be a power of two (got {n_init})")
    limit = _default_n_max(method) if n_max is None else n_max
    m_limit = _log2(limit, "n_max")
    memory = _memory_bytes()
    if memory is not None and (_BYTES_PER_POINT << m_limit) > memory:
        raise MemoryError(
            f"n_max = 2**{m_limit}: the rule keeps every value, about "
            f"{(_BYTES_PER_POINT << m_limit) / 2**30:.0f} GiB at the limit, more than this machine's "
            f"{memory / 2**30:.0f} GiB"
        )
    genz_seed = seed_to_u64(0 if seed is None and name is not None else seed)
    estimate, bound, n, met, time_s, exact = _core.integrate(
        func, name, d, abs_tol, rel_tol, method, m_init, m_limit, genz_seed,
        bool(scramble), ptransform == "baker", _block(d),
    )
    if not met:
        warnings.warn(
            BudgetWarning(
                f"the tolerance was not met within n_max = {n} points "
                f"(estimate {estimate}, error bound {bound:.3g})"
            ),
            stacklevel=2,
        )
    return IntegrationResult(estimate, bound, n, time_s, met, method, d, exact)


def rqmc_estimate(
    f: Integrand,
    engine: QMCEngine,
    n: int,
    repetitions: int = 16,
    *,
    confidence: float = 0.95,
    seed: int = 0,
) -> RQMCResult:
    """The RQMC estimate of ``∫ f`` over ``[0, 1)^d`` from ``repetitions`` independent
    randomisations of ``engine`` (a scrambled engine of this package; replicate ``r`` is
    the engine reseeded with the crate's ``derive_seed(engine.seed_u64, r)``), each the
    mean of ``f`` over its first ``n`` points, with a two-sided Student-t interval at
    ``confidence``. ``f`` is a vectorised callable or a built-in name (Genz parameters
    drawn from ``seed``).

    >>> from qmcsampling import Sobol, rqmc_estimate
    >>> est = rqmc_estimate(lambda x: x.sum(axis=1), Sobol(2, randomization="owen", seed=3), 1024, 8)
    >>> est.covers(1.0) and est.std_error < 1e-4
    True
    """
    func, name = _integrand(f)
    if not isinstance(engine, QMCEngine):
        raise TypeError(f"engine must be an engine of qmcsampling (got {type(engine).__name__})")
    if engine._core is None:
        raise ValueError("an RQMC estimate needs at least one dimension (got d = 0)")
    n = _count(n)
    repetitions = _count(repetitions, "repetitions")
    if n > engine.max_points:
        raise ValueError(f"n = {n} is past the {engine.max_points} points of the engine")
    confidence = float(confidence)
    if math.isnan(confidence):
        raise ValueError("confidence must be inside (0, 1) (got nan)")
    mean, se, lo, hi, reps, points, exact = _core.rqmc_estimate(
        func, name, engine._core, n, repetitions, confidence, seed_to_u64(seed), _block(engine.d)
    )
    return RQMCResult(mean, se, lo, hi, reps, points, exact)
