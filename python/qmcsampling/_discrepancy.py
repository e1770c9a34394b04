"""Discrepancies with ``scipy.stats.qmc.discrepancy``'s definitions and return values, and
the crate's exact or bracketed star discrepancy."""

from __future__ import annotations

import operator
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from . import _core

# scipy's names -> (the crate's measure, whether scipy returns it squared).
_METHODS = {
    "CD": ("centered", True),
    "WD": ("wrap-around", True),
    "MD": ("mixture", True),
    "L2-star": ("l2-star", False),
    "SD": ("symmetric", True),
}


def _sample(sample: Any) -> np.ndarray:
    x = np.ascontiguousarray(sample, dtype=np.float64)
    if x.ndim != 2:
        raise ValueError("Sample is not a 2D array")
    return x


def discrepancy(sample: Any, *, iterative: bool = False, method: str = "CD", workers: int = 1) -> float:
    """The L2 discrepancy of ``sample`` (an ``(n, d)`` array in ``[0, 1]``), as scipy's.

    ``method`` is scipy's: ``"CD"`` (centered), ``"WD"`` (wrap-around), ``"MD"``
    (mixture) or ``"L2-star"`` (Warnock's), plus ``"SD"`` (symmetric). **Like scipy, CD,
    WD, MD (and SD) are returned squared (``D²``) and L2-star is not (``D``).** The sums
    run in double-double on all cores, so the value keeps its digits where ``D²`` is far
    below the ``O(c^d)`` terms it is the difference of. ``workers`` is accepted for
    scipy's signature (all cores are used); ``iterative=True`` (scipy's intermediate value
    for ``update_discrepancy``) is not offered. Ctrl-C interrupts a long computation.

    >>> import numpy as np
    >>> from qmcsampling import discrepancy
    >>> space = np.array([[1, 3], [2, 6], [3, 2], [4, 5], [5, 1], [6, 4]])
    >>> space = (space - 0.5) / 6
    >>> abs(discrepancy(space) - 0.008142039609053464) < 1e-15  # scipy's docstring value
    True
    >>> round(discrepancy(space, method="L2-star"), 12)
    0.068336062126
    """
    if method not in _METHODS:
        raise ValueError(f"{method!r} is not a valid method. It must be one of {set(_METHODS)!r}")
    if iterative:
        raise NotImplementedError(
            "iterative=True (scipy's value for update_discrepancy) is not offered: "
            "compute the discrepancy of the extended sample instead"
        )
    workers = operator.index(workers)
    if workers != -1 and workers < 1:
        raise ValueError("Invalid number of workers: must be -1 or > 0")
    name, squared = _METHODS[method]
    return _core.l2_discrepancy(_sample(sample), name, squared)


@dataclass(frozen=True)
class StarDiscrepancy:
    """The star discrepancy ``D*`` of a point set: exact (``lower == upper``) or bracketed.

    ``corner``, ``closed`` and ``count`` describe the anchored box ``[0, corner)`` (or
    ``[0, corner]`` when ``closed``) holding ``count`` points whose local discrepancy
    ``|count/n − volume|`` is ``lower``.
    """

    lower: float
    upper: float
    exact: bool
    corner: np.ndarray
    count: int
    closed: bool

    @property
    def value(self) -> Optional[float]:
        """``D*`` when exact, else ``None`` (the value lies in ``[lower, upper]``)."""
        return self.lower if self.exact else None


def star_discrepancy(
    sample: Any, *, exact_work: float = 2e9, max_cells: int = 200_000, tolerance: float = 0.0
) -> StarDiscrepancy:
    """The star discrepancy of ``sample``: exact in one and two dimensions and when the
    critical-grid enumeration costs at most ``exact_work`` steps, else a rigorous interval
    from a branch-and-bound over at most ``max_cells`` boxes (stopping once it is at most
    ``tolerance`` wide). scipy has no star discrepancy.

    >>> from qmcsampling import star_discrepancy
    >>> s = star_discrepancy([[0.25], [0.75]])
    >>> s.exact, s.value
    (True, 0.25)
    """
    x = _sample(sample)
    lower, upper, exact, corner, count, closed = _core.star_discrepancy(
        x, float(exact_work), operator.index(max_cells), float(tolerance)
    )
    return StarDiscrepancy(lower, upper, exact, np.asarray(corner), count, closed)
