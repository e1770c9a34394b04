"""Type stubs of the compiled module ``qmcsampling._core`` (the Rust bindings)."""

from typing import Any, Callable, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

SOBOL_MAX_DIMS: int
HALTON_MAX_DIMS: int
LATTICE_MAX_DIMS: int
LATTICE_MAX_LOG2_POINTS: int
INTERLACED_MAX_ALPHA: int

class Engine:
    """One sequence of the crate, filling numpy arrays in place."""

    @staticmethod
    def sobol(d: int, randomization: str, seed: int, gray: bool) -> Engine: ...
    @staticmethod
    def halton(d: int, randomization: str, seed: int, leap: int, skip: int) -> Engine: ...
    @staticmethod
    def halton_default_leap(d: int) -> int: ...
    @staticmethod
    def lattice(d: int, shift: bool, seed: int, baker: bool) -> Engine: ...
    @staticmethod
    def interlaced(d: int, alpha: int, randomization: str, seed: int) -> Engine: ...
    @staticmethod
    def hammersley(d: int, n: int) -> Engine: ...
    def reseeded(self, seed: int) -> Engine: ...
    @property
    def d(self) -> int: ...
    @property
    def limit(self) -> int: ...
    @property
    def randomized(self) -> bool: ...
    @property
    def seed(self) -> int: ...
    def fill(self, start: int, n: int, f32: bool = False) -> npt.NDArray[Any]: ...
    def fill_out(self, start: int, out: npt.NDArray[Any]) -> None: ...

def l2_discrepancy(sample: npt.NDArray[np.float64], method: str, squared: bool) -> float: ...
def star_discrepancy(
    sample: npt.NDArray[np.float64], exact_work: float, max_cells: int, tolerance: float
) -> Tuple[float, float, bool, List[float], int, bool]: ...
def builtin_names() -> List[str]: ...
def integrate(
    func: Optional[Callable[[npt.NDArray[np.float64]], npt.NDArray[np.float64]]],
    name: Optional[str],
    d: int,
    abs_tol: float,
    rel_tol: float,
    method: str,
    m_init: int,
    m_limit: int,
    seed: int,
    scramble: bool,
    baker: bool,
    block: int,
) -> Tuple[float, float, int, bool, float, Optional[float]]: ...
def rqmc_estimate(
    func: Optional[Callable[[npt.NDArray[np.float64]], npt.NDArray[np.float64]]],
    name: Optional[str],
    engine: Engine,
    n: int,
    repetitions: int,
    confidence: float,
    genz_seed: int,
    block: int,
) -> Tuple[float, float, float, float, int, int, Optional[float]]: ...
