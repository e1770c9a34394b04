"""Makes sampling/tests/data/qmcpy_lattice.txt and qmcpy_interlaced.txt from QMCPy 2.4.

Lattice: `Lattice(dims, randomize=False, order=…)` with QMCPy's built-in
kuo.lattice-33002-1024-1048576.9125 vector, orders RADICAL INVERSE, GRAY and LINEAR
(QMCPy's LINEAR with n = 2^20 is frac(i z / 2^20)), over the indices 0 … 2^20 − 1.
Every coordinate is k / 2^20 exactly; the fixture holds, per dimension, the checksum
Σ_i h(k_i ^ h(i)) mod 2^64 of the exact numerators over all 2^20 indices (h the
SplitMix64 finaliser, `sampling::scramble::splitmix64`), and the numerators at a
sample of indices.

Interlaced Sobol: `DigitalNetB2(d, randomize=False, alpha=α, order='RADICAL INVERSE')`
for α = 2, 3: the exact 63-bit integers (return_binary=True) — checksums over all 2^20
indices and the integers and the f64 values at the sampled indices.

Run: python3 scripts/make_qmcpy_lattice_fixture.py (a Python with QMCPy 2.4 and numpy).
"""
import warnings
import numpy as np
import qmcpy

warnings.simplefilter("ignore")
N = 1 << 20
LAT_DIMS = list(range(12)) + [99, 999, 4999, 9124]
NET_DIMS = 8
rng = np.random.default_rng(20)
SAMPLE = np.unique(np.concatenate([np.arange(64), N - 1 - np.arange(16),
                                   rng.integers(0, N, 400)]))


def splitmix64(x):
    # uint64 arithmetic wraps modulo 2^64, as the Rust code does.
    x = x + np.uint64(0x9E3779B97F4A7C15)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


with np.errstate(over="ignore"):
    HI = splitmix64(np.arange(N, dtype=np.uint64))


def checksum(num):
    with np.errstate(over="ignore"):
        return [int(np.sum(splitmix64(num[:, j] ^ HI), dtype=np.uint64)) for j in range(num.shape[1])]


def lattice():
    out = ["# QMCPy %s Lattice(randomize=False), kuo.lattice-33002-1024-1048576.9125, N = 2^20" % qmcpy.__version__,
           "dims " + " ".join(map(str, LAT_DIMS))]
    for order in ["RADICAL INVERSE", "GRAY", "LINEAR"]:
        lat = qmcpy.Lattice(np.array(LAT_DIMS), randomize=False, order=order)
        x = lat.gen_samples(n_min=0, n_max=N, warn=False)
        num = x * N
        assert np.all(num == np.floor(num)), "not multiples of 2^-20"
        num = num.astype(np.uint64)
        tag = order.replace(" ", "-").lower()
        out.append("order %s" % tag)
        out.append("checksum " + " ".join(map(str, checksum(num))))
        for i in SAMPLE:
            out.append("%d %s" % (i, " ".join(map(str, num[i]))))
    open("sampling/tests/data/qmcpy_lattice.txt", "w").write("\n".join(out) + "\n")


def interlaced():
    out = ["# QMCPy %s DigitalNetB2(%d, randomize=False, alpha=a, order='RADICAL INVERSE'), N = 2^20, 63-bit integers"
           % (qmcpy.__version__, NET_DIMS)]
    for alpha in [2, 3]:
        net = qmcpy.DigitalNetB2(NET_DIMS, randomize=False, alpha=alpha, order="RADICAL INVERSE")
        assert net.t == 63
        xb = net.gen_samples(n_min=0, n_max=N, return_binary=True, warn=False).astype(np.uint64)
        x = net.gen_samples(n_min=0, n_max=N, warn=False)
        out.append("alpha %d" % alpha)
        out.append("checksum " + " ".join(map(str, checksum(xb))))
        for i in SAMPLE:
            # the integers, then the f64 values as their exact bit patterns
            out.append("%d %s | %s" % (i, " ".join(map(str, xb[i])),
                                       " ".join("%016x" % v for v in x[i].view(np.uint64))))
    open("sampling/tests/data/qmcpy_interlaced.txt", "w").write("\n".join(out) + "\n")


lattice()
interlaced()
