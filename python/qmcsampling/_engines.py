"""The point engines, in the conventions of ``scipy.stats.qmc``.

With scipy installed, every engine is a subclass of ``scipy.stats.qmc.QMCEngine``, so it
goes wherever scipy takes one (``scipy.integrate.qmc_quad(..., qrng=engine)``,
``engine.integers``, ``optimization="random-cd"``); without scipy the same classes stand
on a small base with the same attributes and methods.
"""

from __future__ import annotations

import copy
import operator
import warnings
from typing import Any, Dict, Optional

import numpy as np

from . import _core
from ._seed import pick_seed, seed_to_u64

try:  # scipy is optional: the engines are QMCEngines where it is installed.
    from scipy.stats import qmc as _scipy_qmc
except ImportError:  # pragma: no cover - exercised by a subprocess test
    _scipy_qmc = None


class _FallbackEngine:
    """The part of ``scipy.stats.qmc.QMCEngine`` the engines use, for when scipy is absent."""

    def _initialize(self, d: int, *, optimization: Optional[str] = None, rng: Any = None) -> None:
        if optimization is not None:
            raise ValueError("optimization needs scipy (pip install scipy)")
        self.d = d
        self.rng = np.random.default_rng(rng)
        self.rng_seed = copy.deepcopy(self.rng)
        self.num_generated = 0
        self.optimization_method = None

    def reset(self) -> "_FallbackEngine":
        self.rng = copy.deepcopy(self.rng_seed)
        self.num_generated = 0
        return self

    def integers(
        self, l_bounds: Any, *, u_bounds: Any = None, n: int = 1, endpoint: bool = False, workers: int = 1
    ) -> np.ndarray:
        if u_bounds is None:
            u_bounds, l_bounds = l_bounds, 0
        lo, hi = np.atleast_1d(l_bounds), np.atleast_1d(u_bounds)
        if endpoint:
            hi = hi + 1
        if not (np.issubdtype(lo.dtype, np.integer) and np.issubdtype(hi.dtype, np.integer)):
            raise ValueError("'u_bounds' and 'l_bounds' must be integers or array-like of integers")
        sample = self.random(n)
        return np.floor(sample * (hi - lo) + lo).astype(np.int64)


_Base: Any = _scipy_qmc.QMCEngine if _scipy_qmc is not None else _FallbackEngine


def _index(value: Any, name: str) -> int:
    """An integer argument (``int``, numpy integer), a ``TypeError`` for anything else."""
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer (got {type(value).__name__})") from None


def _count(value: Any, name: str = "n") -> int:
    n = _index(value, name)
    if n < 0:
        raise ValueError(f"{name} must be non-negative (got {n})")
    return n


def _is_f32(dtype: Any) -> bool:
    dt = np.dtype(dtype)
    if dt == np.float64:
        return False
    if dt == np.float32:
        return True
    raise TypeError(f"dtype must be float64 or float32 (got {dt})")


def _rebuild(cls: type, kwargs: Dict[str, Any], seed: int, num_generated: int) -> "QMCEngine":
    engine = cls(seed=seed, **kwargs)
    engine.num_generated = num_generated
    return engine


class QMCEngine(_Base):
    """What the engines of this package share: ``random``, ``fast_forward``, ``reset``.

    Points are computed by the Rust crate straight into the returned C-ordered array
    (``float64``, or ``float32`` rounded once from the exact value), on several threads
    for large ``n``, with the GIL released; Ctrl-C interrupts a long ``random``.
    """

    _core: Optional[_core.Engine]
    _base2 = False  # Sobol-type balance warnings (power-of-two sample sizes)

    def _setup(self, d: Any, seed: Any, rng: Any, optimization: Optional[str], kwargs: Dict[str, Any], build: Any) -> None:
        d = _count(d, "d")
        self._seed = seed_to_u64(pick_seed(seed, rng))
        self._kwargs = dict(kwargs, d=d)
        # The numpy Generator that scipy's machinery reads (qmc_quad spawns replicates from
        # it) is seeded by the same 64-bit seed, so it is reproducible too.
        self._initialize(d, optimization=optimization, rng=np.random.default_rng(self._seed))
        # Used by scipy.integrate.qmc_quad to build independent replicates.
        self._init_quad = dict(self._kwargs, optimization=optimization)
        if self._kwargs.get("scramble") is not None:
            self._init_quad["scramble"] = True
        self._core = build(d, self._seed) if d > 0 else None

    @property
    def seed_u64(self) -> int:
        """The 64-bit seed the crate was given (see ``seed_to_u64``)."""
        return self._seed

    @property
    def max_points(self) -> int:
        """How many points the sequence has: 2**64 for the infinite sequences."""
        return 1 << 64 if self._core is None else int(self._core.limit)

    def _draw(self, start: int, n: int, dtype: Any) -> np.ndarray:
        f32 = _is_f32(dtype)
        if start + n > self.max_points:
            raise ValueError(
                f"At most {self.max_points} distinct points can be generated. {start} points have been "
                f"previously generated, then: n={start}+{n}={start + n}."
            )
        if self._core is None or n == 0:
            # Nothing to compute (and `start` may be 2**64, past every u64 index).
            return np.empty((n, self.d), dtype=np.float32 if f32 else np.float64)
        return self._core.fill(start, n, f32)

    def _draw_into(self, start: int, n: int, out: Any) -> np.ndarray:
        if not isinstance(out, np.ndarray):
            raise TypeError(f"out must be a numpy array (got {type(out).__name__})")
        if out.shape != (n, self.d):
            raise ValueError(f"out has shape {out.shape}; {n} points need shape {(n, self.d)}")
        _is_f32(out.dtype)
        if not (out.flags.c_contiguous and out.flags.writeable):
            raise ValueError("out must be a writable C-contiguous array")
        if start + n > self.max_points:
            self._draw(start, n, out.dtype)  # raises the range error
        if self._core is not None and n > 0:
            self._core.fill_out(start, out)
        return out

    def _random(self, n: int = 1, *, workers: int = 1) -> np.ndarray:
        return self._draw(self.num_generated, _count(n), np.float64)

    def random(
        self, n: int = 1, *, workers: int = 1, dtype: Any = np.float64, out: Optional[np.ndarray] = None
    ) -> np.ndarray:
        """The next ``n`` points, an ``(n, d)`` array in ``[0, 1)``.

        ``workers`` is accepted for scipy's signature; the points are always generated on
        the crate's thread pool for large ``n`` (set ``RAYON_NUM_THREADS`` to limit it).
        ``dtype=np.float32`` rounds each coordinate once from its exact value. ``out``, an
        existing writable C-contiguous ``(n, d)`` array of ``float64`` or ``float32``,
        receives the points instead of a new array (no allocation, as numpy's
        ``Generator.random(out=...)``).
        """
        n = _count(n)
        if out is not None:
            sample = self._draw_into(self.num_generated, n, out)
        else:
            sample = self._draw(self.num_generated, n, dtype)
        if self._base2 and self.num_generated == 0 and n & (n - 1) != 0:
            warnings.warn(
                f"The balance properties of {type(self).__name__} points require n to be a power of 2.",
                stacklevel=2,
            )
        if self.optimization_method is not None:
            sample = self.optimization_method(sample)
        self.num_generated += n
        return sample

    def fast_forward(self, n: int) -> "QMCEngine":
        """Skips the next ``n`` points, in constant time (any index up to 2**64)."""
        n = _count(n)
        if self.num_generated + n > self.max_points:
            raise ValueError(f"cannot fast-forward past the {self.max_points} points of the sequence")
        self.num_generated += n
        return self

    def reset(self) -> "QMCEngine":
        """Back to the first point (same randomisation)."""
        super().reset()
        return self

    def __reduce__(self) -> Any:
        kwargs = {k: v for k, v in self._kwargs.items()}
        return (_rebuild, (type(self), kwargs, self._seed, self.num_generated))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._kwargs.items())
        return f"{type(self).__name__}({args}, seed={self._seed})"


class _Base2Engine(QMCEngine):
    _base2 = True

    def random_base2(self, m: int, *, dtype: Any = np.float64) -> np.ndarray:
        """The next ``2**m`` points; like scipy, refuses a draw that leaves the total
        number of points not a power of two (which breaks the net's balance)."""
        m = _count(m, "m")
        n = 2**m
        total = self.num_generated + n
        if total & (total - 1) != 0:
            raise ValueError(
                "The balance properties of Sobol' points require n to be a power of 2. "
                f"{self.num_generated} points have been previously generated, then: "
                f"n={self.num_generated}+2**{m}={total}. If you still want to do this, "
                f"the function '{type(self).__name__}.random()' can be used."
            )
        return self.random(n, dtype=dtype)


def _randomization(scramble: bool, randomization: Optional[str], default: str, kinds: tuple) -> str:
    if not isinstance(scramble, (bool, np.bool_)):
        raise TypeError(f"scramble must be True or False (got {scramble!r})")
    if not scramble:
        return "none"
    r = default if randomization is None else randomization
    if r not in kinds:
        raise ValueError(f"randomization must be one of {', '.join(map(repr, kinds))} (got {r!r})")
    return r


class Sobol(_Base2Engine):
    """Sobol' points (Joe–Kuo direction numbers, up to 21,201 dimensions, every ``u64`` index).

    Parameters
    ----------
    d : int
        Dimension (at most 21,201).
    scramble : bool
        ``False`` is the plain sequence, identical to ``scipy.stats.qmc.Sobol(d, scramble=False)``.
    randomization : {"lms", "owen", "shift"}
        With ``scramble=True``: ``"lms"`` (the default) is Matoušek's random linear matrix
        scramble plus a digital shift, the randomisation of scipy's ``scramble=True`` and of
        QMCPy's ``DigitalNetB2``; ``"owen"`` is nested uniform (Owen) scrambling; ``"shift"``
        a random digital shift. All keep every projection's t-value.
    order : {"gray", "natural"}
        ``"gray"`` (scipy's order) or ``"natural"`` (index order, QMCPy's and the crate's);
        every aligned block of ``2**m`` points is the same set in both.
    bits : int, optional
        As scipy's: at most ``2**bits`` points can be drawn. The coordinates always carry
        the crate's 64 digits (the unscrambled points equal scipy's at any ``bits``).
        Default: no limit below 2**64.
    seed, rng : optional
        Any seed ``numpy.random.default_rng`` takes (see ``seed_to_u64``).
    optimization : optional
        scipy's post-processing (``"random-cd"``, ``"lloyd"``), with scipy installed.

    Examples
    --------
    >>> from qmcsampling import Sobol
    >>> Sobol(2, scramble=False).random(4)
    array([[0.  , 0.  ],
           [0.5 , 0.5 ],
           [0.75, 0.25],
           [0.25, 0.75]])
    >>> s = Sobol(3, scramble=False).fast_forward(2**40)
    >>> s.random(1).shape
    (1, 3)
    >>> x = Sobol(5, randomization="owen", seed=1).random_base2(10)
    >>> bool(((0 <= x) & (x < 1)).all())
    True
    """

    def __init__(
        self,
        d: int,
        *,
        scramble: bool = True,
        randomization: Optional[str] = None,
        order: str = "gray",
        bits: Optional[int] = None,
        optimization: Optional[str] = None,
        seed: Any = None,
        rng: Any = None,
    ) -> None:
        r = _randomization(scramble, randomization, "lms", ("lms", "owen", "shift"))
        if order not in ("gray", "natural"):
            raise ValueError(f"order must be 'gray' or 'natural' (got {order!r})")
        if bits is not None:
            bits = _index(bits, "bits")
            if not 1 <= bits <= 64:
                raise ValueError("Maximum supported 'bits' is 64 (and at least 1)")
        self.bits = bits
        self.scramble = bool(scramble)
        self.randomization = r
        kwargs = dict(scramble=bool(scramble), randomization=randomization, order=order, bits=bits)
        self._setup(d, seed, rng, optimization, kwargs, lambda d, s: _core.Engine.sobol(d, r, s, order == "gray"))

    @property
    def max_points(self) -> int:
        return 1 << (64 if self.bits is None else self.bits)


class Halton(QMCEngine):
    """Halton points (bases 2, 3, 5, …, up to 10,000 dimensions), exact at every index.

    Parameters
    ----------
    d : int
        Dimension (at most 10,000).
    scramble : bool
        ``False`` is the plain sequence: each coordinate the correctly rounded radical
        inverse (scipy's ``Halton(scramble=False)`` sums digits in floating point and is
        up to 2 ulps away from it).
    randomization : {"permutation", "owen"}
        With ``scramble=True``: ``"permutation"`` (the default) is one uniform random digit
        permutation per dimension and digit position, the randomisation of scipy's
        ``scramble=True``; ``"owen"`` is nested uniform scrambling.
    leap : int or bool, optional
        Leaped Halton (Kocis & Whiten): point ``i`` is plain point ``i * leap``; ``True``
        picks their recommended leap. Unscrambled sequences only.
    skip : int
        Drop the first ``skip`` points (``reset`` returns to point ``skip``).
    seed, rng, optimization :
        As for `Sobol`.

    Examples
    --------
    >>> from qmcsampling import Halton
    >>> Halton(2, scramble=False).random(3)
    array([[0.        , 0.        ],
           [0.5       , 0.33333333],
           [0.25      , 0.66666667]])
    >>> leaped = Halton(2, scramble=False, leap=409).random(2)
    >>> bool(leaped[1, 0] == Halton(1, scramble=False).fast_forward(409).random(1)[0, 0])
    True
    """

    def __init__(
        self,
        d: int,
        *,
        scramble: bool = True,
        randomization: Optional[str] = None,
        leap: Any = None,
        skip: int = 0,
        optimization: Optional[str] = None,
        seed: Any = None,
        rng: Any = None,
    ) -> None:
        r = _randomization(scramble, randomization, "permutation", ("permutation", "owen"))
        skip = _count(skip, "skip")
        if leap is None or leap is False:
            step = 1
        elif leap is True:
            step = 0  # resolved below, once d is known
        else:
            step = _count(leap, "leap")
            if step == 0:
                raise ValueError("leap must be at least 1")
        self.scramble = bool(scramble)
        self.randomization = r

        def build(d: int, s: int) -> _core.Engine:
            return _core.Engine.halton(d, r, s, step or _core.Engine.halton_default_leap(d), skip)

        kwargs = dict(scramble=bool(scramble), randomization=randomization, leap=leap, skip=skip)
        self._setup(d, seed, rng, optimization, kwargs, build)


class Lattice(_Base2Engine):
    """The Kuo–Nuyens rank-1 lattice (up to 9,125 dimensions, 2**20 points), extensible:
    point ``i`` is ``frac(φ₂(i) z + Δ)``, so every first ``2**m`` points are a full lattice.

    Parameters
    ----------
    d : int
        Dimension (at most 9,125).
    scramble : bool
        ``True`` adds a random shift modulo one (64-bit, so the points stay exact).
    baker : bool
        Apply the baker's (tent) transform ``1 − |2x − 1|`` after the shift, which lets a
        lattice integrate non-periodic smooth functions at the periodic rate.
    seed, rng, optimization :
        As for `Sobol`.

    Examples
    --------
    >>> from qmcsampling import Lattice
    >>> Lattice(2, scramble=False).random(4)
    array([[0.  , 0.  ],
           [0.5 , 0.5 ],
           [0.25, 0.75],
           [0.75, 0.25]])
    """

    def __init__(
        self,
        d: int,
        *,
        scramble: bool = True,
        baker: bool = False,
        optimization: Optional[str] = None,
        seed: Any = None,
        rng: Any = None,
    ) -> None:
        _randomization(scramble, None, "shift", ("shift",))
        self.scramble = bool(scramble)
        self.baker = bool(baker)
        kwargs = dict(scramble=bool(scramble), baker=bool(baker))
        self._setup(d, seed, rng, optimization, kwargs, lambda d, s: _core.Engine.lattice(d, bool(scramble), s, bool(baker)))


class InterlacedSobol(_Base2Engine):
    """Dick's higher-order digital net: the digit interlacing of order ``alpha`` of
    ``alpha * d`` Sobol' dimensions (QMCPy's ``DigitalNetB2(d, alpha=...)``), natural order.

    Parameters
    ----------
    d : int
        Dimension (at most 21,201 // alpha).
    alpha : int
        Interlacing factor, 1 to 8 (1 is Sobol' itself, 63 digits).
    scramble : bool
        ``False`` is the plain net, identical to QMCPy's unrandomised ``DigitalNetB2``.
    randomization : {"lms", "shift"}
        With ``scramble=True``: ``"lms"`` (the default, QMCPy's) scrambles the ``alpha * d``
        Sobol' dimensions linearly before interlacing and shifts digitally after; ``"shift"``
        only shifts.
    seed, rng, optimization :
        As for `Sobol`.

    Examples
    --------
    >>> from qmcsampling import InterlacedSobol
    >>> InterlacedSobol(2, alpha=2, scramble=False).random(2)
    array([[0.  , 0.  ],
           [0.75, 0.75]])
    """

    def __init__(
        self,
        d: int,
        alpha: int = 2,
        *,
        scramble: bool = True,
        randomization: Optional[str] = None,
        optimization: Optional[str] = None,
        seed: Any = None,
        rng: Any = None,
    ) -> None:
        r = _randomization(scramble, randomization, "lms", ("lms", "shift"))
        alpha = _count(alpha, "alpha")
        self.alpha = alpha
        self.scramble = bool(scramble)
        self.randomization = r
        kwargs = dict(alpha=alpha, scramble=bool(scramble), randomization=randomization)
        self._setup(d, seed, rng, optimization, kwargs, lambda d, s: _core.Engine.interlaced(d, alpha, r, s))


class Hammersley(QMCEngine):
    """The ``n``-point Hammersley set ``(i/n, Φ₂(i), Φ₃(i), …)``, exact rationals correctly
    rounded; ``random`` draws from it in order and refuses to go past its ``n`` points.

    Examples
    --------
    >>> from qmcsampling import Hammersley
    >>> Hammersley(2, 4).random(4)
    array([[0.  , 0.  ],
           [0.25, 0.5 ],
           [0.5 , 0.25],
           [0.75, 0.75]])
    """

    def __init__(
        self, d: int, n: int, *, optimization: Optional[str] = None, seed: Any = None, rng: Any = None
    ) -> None:
        n = _count(n, "n")
        self.n = n
        self._setup(d, seed, rng, optimization, dict(n=n), lambda d, s: _core.Engine.hammersley(d, n))

    @property
    def max_points(self) -> int:
        return self.n
