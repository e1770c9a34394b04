"""Writes the scipy Sobol fixtures of the sequence tests (scipy is an independent
implementation of the Joe–Kuo construction):

* sampling/tests/data/scipy_sobol.csv: the first 256 unscrambled points in 15 dimensions
  up to 21,200.
* sampling/tests/data/scipy_sobol_64d.csv: the first 2^16 points in the first 64
  dimensions, kept small: per dimension two checksums of the exact integers
  (`k_n = x_n · 2^16`, n the Gray-code position as scipy lists them), the sums
  `Σ n · k_n` (exact) and `Σ k_n · B^n mod 2^61 − 1` (B = 1,000,003), plus 128 sampled
  rows in full; and points at natural indices past 2^32 (up to u64::MAX) as exact 64-bit
  integers, computed from scipy's own 64-bit direction numbers (`bits=64`) by XOR over the
  index bits, the definition of a digital sequence. Before writing, the script checks
  those XOR sums against scipy's own `random()` output for all 2^16 points.

    python3 -m venv /tmp/pyref && /tmp/pyref/bin/pip install numpy scipy
    /tmp/pyref/bin/python scripts/make_scipy_sobol_fixture.py
"""
import numpy as np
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

# ---- 2^16 points in 64 dimensions, and indices past 2^32
D, M = 64, 16
n_points = 1 << M
P = (1 << 61) - 1
B = 1_000_003
sv = qmc.Sobol(d=D, scramble=False, bits=64)._sv  # (D, 64) uint64: v_1 … v_64 per dimension


def point(index):
    """The unscrambled point of natural index `index` as 64-bit integers."""
    x = [0] * D
    k = 0
    while index:
        if index & 1:
            x = [a ^ int(sv[d, k]) for d, a in enumerate(x)]
        index >>= 1
        k += 1
    return x


# Gray-code order, one XOR per step: position n is natural index n ^ (n >> 1).
state = np.zeros(D, dtype=np.uint64)
ks = np.zeros((n_points, D), dtype=np.int64)
for n in range(n_points):
    if n:
        state = state ^ sv[:, (n & -n).bit_length() - 1]
    assert not np.any(state & np.uint64((1 << (64 - M)) - 1)), "more than 16 bits"
    ks[n] = (state >> np.uint64(64 - M)).astype(np.int64)
ref = qmc.Sobol(d=D, scramble=False).random(n_points)  # scipy's own points, 30 bits
assert np.array_equal(ks.astype(np.float64) / n_points, ref), "XOR sums differ from scipy"

weighted = [sum(n * int(ks[n, d]) for n in range(n_points)) for d in range(D)]
poly = []
for d in range(D):
    h, w = 0, 1
    for n in range(n_points):
        h = (h + int(ks[n, d]) * w) % P
        w = w * B % P
    poly.append(h)

rng = np.random.default_rng(20)
rows = sorted(set([0, 1, n_points - 1] + list(rng.choice(n_points, 125, replace=False))))
far = sorted(set(
    [(1 << 32) + j for j in range(-3, 5)]
    + [(1 << 32) + (1 << 16) - 1, (1 << 33) + 5, (1 << 40) + 12345, (1 << 53) - 1, 1 << 53,
       (1 << 53) + 1, (1 << 63) - 1, 1 << 63, (1 << 64) - 2, (1 << 64) - 1]
    + [int(i) for i in rng.integers(1 << 32, 1 << 63, 6)]
))

with open("sampling/tests/data/scipy_sobol_64d.csv", "w") as f:
    f.write(f"# scipy {scipy.__version__} qmc.Sobol(d={D}, scramble=False): first 2^{M} points "
            f"(Gray-code positions n), k = x * 2^{M}; see scripts/make_scipy_sobol_fixture.py\n")
    f.write("weighted," + ",".join(map(str, weighted)) + "\n")
    f.write(f"poly{B}," + ",".join(map(str, poly)) + "\n")
    for n in rows:
        f.write(f"row{n}," + ",".join(str(int(k)) for k in ks[n]) + "\n")
    for i in far:
        f.write(f"index{i}," + ",".join(str(a) for a in point(i)) + "\n")
