"""qmcsampling against scipy.stats.qmc and QMCPy, in one Python process.

Each figure is the median of several warm repetitions (the first call of each engine,
which pays the thread pool's start and the first page faults, is left out); each ratio is
the peer's median over ours. Run from the repository root after `bash python/run-tests`
(whose virtual environment has scipy and QMCPy):

    python/.venv/bin/python python/bench/peers.py [--quick]

Prints a Markdown table (the one in docs/python.md) and the machine's load.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import warnings

import numpy as np
import qmcpy
import scipy
from scipy.special import ndtri
from scipy.stats import qmc

import qmcsampling as qs

warnings.simplefilter("ignore")


def median_time(fn, reps: int, warm: int = 1) -> float:
    for _ in range(warm):
        fn()
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def keister_numpy(x: np.ndarray) -> np.ndarray:
    """Keister's integrand on [0,1)^d with numpy: π^{d/2} cos(‖Φ⁻¹(u)‖/√2)."""
    d = x.shape[1]
    return np.pi ** (d / 2) * np.cos(np.sqrt((ndtri(x) ** 2).sum(axis=1) / 2))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args()
    reps = 3 if args.quick else 7
    d, m = 32, 20
    n = 2**m
    rows = []

    def row(what, ours, peer, peer_name, goal):
        rows.append((what, ours, peer, peer_name, peer / ours, goal))

    # 1. Linear matrix scramble + digital shift, new array per call (both allocate).
    ours = qs.Sobol(d, seed=1)
    theirs = qmc.Sobol(d, seed=1)
    t_ours = median_time(lambda: ours.reset().random(n), reps)
    t_scipy = median_time(lambda: theirs.reset().random(n), reps)
    row(f"Sobol LMS+shift d={d} n=2^{m}", t_ours, t_scipy, "scipy Sobol(scramble=True).random", 10)
    out = np.empty((n, d))
    t_out = median_time(lambda: ours.reset().random(n, out=out), reps)
    row(f"  … ours into an existing array (out=)", t_out, t_scipy, "scipy Sobol(scramble=True).random", 10)
    alloc = median_time(lambda: np.zeros((n, d)).fill(0.5), reps)

    # 2. Owen (nested uniform) scrambling against QMCPy's NUS, per coordinate: QMCPy's
    # NUS takes tens of microseconds a coordinate, so it runs on 2^10 points.
    owen = qs.Sobol(d, randomization="owen", seed=1)
    t_owen = median_time(lambda: owen.reset().random(n), reps)
    nq = 2**10
    dn = qmcpy.DigitalNetB2(d, randomize="NUS", seed=7)
    t_nus = median_time(lambda: dn.gen_samples(nq), max(1, reps // 3))
    row(
        f"Sobol Owen d={d}, per coordinate (ours n=2^{m}, QMCPy n=2^10)",
        t_owen / (n * d), t_nus / (nq * d), 'QMCPy DigitalNetB2(randomize="NUS")', 100,
    )

    # 3. Scrambled Halton (random digit permutations, scipy's scramble=True).
    hal = qs.Halton(d, seed=1)
    shal = qmc.Halton(d, seed=1)
    t_hal = median_time(lambda: hal.reset().random(n), reps)
    t_shal = median_time(lambda: shal.reset().random(n), max(1, reps // 2))
    row(f"Halton scrambled d={d} n=2^{m}", t_hal, t_shal, "scipy Halton(scramble=True).random", 10)

    # 4. Discrepancies, N = 10^4, d = 10.
    x = qmc.Sobol(10, seed=3).random(10_000)
    for method in ("CD", "L2-star"):
        t_q = median_time(lambda: qs.discrepancy(x, method=method), reps)
        t_s = median_time(lambda: qmc.discrepancy(x, method=method), max(1, reps // 2))
        t_s2 = median_time(lambda: qmc.discrepancy(x, method=method, workers=-1), max(1, reps // 2))
        row(f"discrepancy {method} N=10^4 d=10", t_q, t_s, "scipy qmc.discrepancy (workers=1)", 10)
        row(f"  … against scipy on all cores", t_q, t_s2, "scipy qmc.discrepancy (workers=-1)", None)

    # 5. Keister d = 8 to abs_tol = 1e-3 against QMCPy's CubQMCNetG (objects built
    # outside the clock on both sides; QMCPy warm).
    def qmcpy_keister():
        k = qmcpy.Keister(qmcpy.DigitalNetB2(8, seed=7))
        return qmcpy.CubQMCNetG(k, abs_tol=1e-3)

    stoppers = [qmcpy_keister() for _ in range(reps + 1)]
    it = iter(stoppers)
    t_qmcpy = median_time(lambda: next(it).integrate(), reps)
    t_np = median_time(lambda: qs.integrate(keister_numpy, 8, abs_tol=1e-3, seed=7), reps)
    t_bi = median_time(lambda: qs.integrate("keister", 8, abs_tol=1e-3, seed=7), reps)
    n_ours = qs.integrate("keister", 8, abs_tol=1e-3, seed=7).n
    _, data = qmcpy_keister().integrate()
    row(f"Keister d=8 abs_tol=1e-3, numpy integrand (n {n_ours} vs {int(data.n_total)})", t_np, t_qmcpy, "QMCPy CubQMCNetG", 10)
    row("Keister d=8 abs_tol=1e-3, built-in integrand", t_bi, t_qmcpy, "QMCPy CubQMCNetG", 20)

    print(f"numpy {np.__version__}, scipy {scipy.__version__}, qmcpy {qmcpy.__version__}, "
          f"qmcsampling {qs.__version__}, Python {platform.python_version()}, "
          f"{os.cpu_count()} logical cores, load average {os.getloadavg()}")
    print(f"(allocating and writing a new {n}x{d} float64 array alone: {alloc * 1e3:.1f} ms)\n")
    print("| measurement | qmcsampling | peer | peer call | ratio | goal |")
    print("|---|---|---|---|---|---|")
    for what, a, b, name, ratio, goal in rows:
        unit = (lambda t: f"{t * 1e9:.1f} ns") if a < 1e-6 else (lambda t: f"{t * 1e3:.2f} ms")
        g = f"≥ {goal}×" if goal else "—"
        print(f"| {what} | {unit(a)} | {unit(b)} | {name} | {ratio:.1f}× | {g} |")


if __name__ == "__main__":
    main()
