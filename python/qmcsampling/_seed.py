"""Seeds: every seed numpy's ``default_rng`` takes, turned into the crate's 64-bit seed."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

_U64 = 1 << 64


def seed_to_u64(seed: Any) -> int:
    """The crate's 64-bit seed for ``seed``.

    * a non-negative ``int`` below 2**64 is the crate's seed itself, so ``Sobol(d, seed=5)``
      gives the points of ``ir points -s lms-sobol --seed 5``; a larger one is hashed by
      ``numpy.random.SeedSequence``;
    * a ``numpy.random.Generator`` (or ``RandomState``, or ``BitGenerator``) gives one
      64-bit draw, which *advances* it: engines built one after the other from the same
      generator are independent, and the same generator seed reproduces them all;
    * ``None`` draws fresh entropy from the operating system;
    * a ``SeedSequence`` or a sequence of ints is expanded by ``SeedSequence``.

    Negative integers are refused, as ``numpy.random.default_rng`` refuses them.

    >>> seed_to_u64(7)
    7
    >>> import numpy as np
    >>> g = np.random.default_rng(1)
    >>> seed_to_u64(g) != seed_to_u64(g)  # the generator advanced
    True
    """
    if seed is None:
        return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])
    if isinstance(seed, numbers.Integral):
        s = int(seed)
        if s < 0:
            raise ValueError(f"a seed must be a non-negative integer (got {s}), as for numpy.random.default_rng")
        if s < _U64:
            return s
        return int(np.random.SeedSequence(s).generate_state(1, np.uint64)[0])
    if isinstance(seed, np.random.Generator):
        return int(seed.integers(0, _U64, dtype=np.uint64))
    if isinstance(seed, np.random.RandomState):
        return int(seed.randint(0, _U64, dtype=np.uint64))
    if isinstance(seed, np.random.SeedSequence):
        return int(seed.generate_state(1, np.uint64)[0])
    # BitGenerators and sequences of ints, with numpy's own checks and messages.
    return int(np.random.default_rng(seed).integers(0, _U64, dtype=np.uint64))


def pick_seed(seed: Any, rng: Any) -> Any:
    """scipy's engines take ``rng`` (SPEC 7) and the older ``seed``: either, not both."""
    if seed is not None and rng is not None:
        raise TypeError("give either seed or rng, not both")
    return rng if rng is not None else seed
