"""qmcsampling: quasi-Monte Carlo from the Rust crate ``sampling``, in scipy.stats.qmc's
conventions.

Engines (subclasses of ``scipy.stats.qmc.QMCEngine`` where scipy is installed):
`Sobol`, `Halton`, `Lattice`, `InterlacedSobol`, `Hammersley`. Discrepancies:
`discrepancy` (scipy's CD/WD/MD/L2-star with scipy's return values) and
`star_discrepancy`. Cubature: `integrate` (QMCPy's guaranteed stopping rules) and
`rqmc_estimate`. Every number is computed by the crate.

>>> import qmcsampling as qs
>>> x = qs.Sobol(4, seed=1).random_base2(8)
>>> x.shape, x.dtype
((256, 4), dtype('float64'))
>>> qs.discrepancy(x) < qs.discrepancy(qs.Sobol(4, scramble=False).random(256)) * 10
True
"""

from ._core import HALTON_MAX_DIMS, LATTICE_MAX_DIMS, SOBOL_MAX_DIMS
from ._cubature import (
    BUILTIN_INTEGRANDS,
    BudgetWarning,
    IntegrationResult,
    RQMCResult,
    integrate,
    rqmc_estimate,
)
from ._discrepancy import StarDiscrepancy, discrepancy, star_discrepancy
from ._engines import Halton, Hammersley, InterlacedSobol, Lattice, QMCEngine, Sobol
from ._seed import seed_to_u64

__version__ = "0.1.0"

__all__ = [
    "BUILTIN_INTEGRANDS",
    "BudgetWarning",
    "HALTON_MAX_DIMS",
    "Halton",
    "Hammersley",
    "IntegrationResult",
    "InterlacedSobol",
    "LATTICE_MAX_DIMS",
    "Lattice",
    "QMCEngine",
    "RQMCResult",
    "SOBOL_MAX_DIMS",
    "Sobol",
    "StarDiscrepancy",
    "discrepancy",
    "integrate",
    "rqmc_estimate",
    "seed_to_u64",
    "star_discrepancy",
]
