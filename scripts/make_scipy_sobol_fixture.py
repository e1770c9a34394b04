"""Writes sampling/tests/data/scipy_sobol.csv: unscrambled Sobol points from scipy
(an independent implementation of the Joe–Kuo construction) for the sequence tests.

    python3 -m venv /tmp/pyref && /tmp/pyref/bin/pip install numpy scipy
    /tmp/pyref/bin/python scripts/make_scipy_sobol_fixture.py
"""
import scipy
from scipy.stats import qmc

DIMS = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 31, 99, 999, 9999, 21200]
N = 256

pts = qmc.Sobol(d=max(DIMS) + 1, scramble=False).random(N)
with open("sampling/tests/data/scipy_sobol.csv", "w") as f:
    f.write(f"# scipy {scipy.__version__} qmc.Sobol(d={max(DIMS) + 1}, scramble=False).random({N}); columns are these dimensions (0-based):\n")
    f.write(",".join(map(str, DIMS)) + "\n")
    for p in pts:
        f.write(",".join(repr(float(p[d])) for d in DIMS) + "\n")
