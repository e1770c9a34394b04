"""Points per second of QMCPy 2.4's Lattice and DigitalNetB2(alpha=2), unrandomised and
randomised, at N = 2^16 and d = 2, 32 (the sizes of `cargo bench --bench lattice`):
the median of 15 timed calls, as ns per coordinate.

Run: python3 scripts/qmcpy_points_speed.py (a Python with QMCPy 2.4 and numpy).
"""
import time
import warnings
import numpy as np
import qmcpy

warnings.simplefilter("ignore")
N = 1 << 16
for d in [2, 32]:
    gens = {
        "lattice_radical_inverse": qmcpy.Lattice(d, randomize=False, order="RADICAL INVERSE"),
        "lattice_gray": qmcpy.Lattice(d, randomize=False, order="GRAY"),
        "lattice_shifted": qmcpy.Lattice(d, randomize="SHIFT", seed=1),
        "interlaced_sobol_a2": qmcpy.DigitalNetB2(d, randomize=False, alpha=2),
        "interlaced_sobol_a2_lms": qmcpy.DigitalNetB2(d, randomize="LMS DS", alpha=2, seed=1),
        "sobol": qmcpy.DigitalNetB2(d, randomize=False),
    }
    for name, g in gens.items():
        g.gen_samples(N, warn=False)
        ts = []
        for _ in range(15):
            t = time.perf_counter()
            g.gen_samples(N, warn=False)
            ts.append(time.perf_counter() - t)
        med = float(np.median(ts))
        print("%-26s d=%-3d %8.3f ns/coordinate" % (name, d, med / (N * d) * 1e9))
