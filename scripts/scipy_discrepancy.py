#!/usr/bin/env python3
"""Time scipy.stats.qmc.discrepancy on the inputs of `cargo bench --bench discrepancy`.

scipy cannot run inside criterion, so run this on the same machine right after the
bench and quote both medians:

    cargo bench --bench discrepancy -- l2_n10000_d10
    python3 -m venv /tmp/scipy-venv && /tmp/scipy-venv/bin/pip install numpy scipy
    /tmp/scipy-venv/bin/python scripts/scipy_discrepancy.py [--ir target/release/ir] [--repeat 5]

The points are the first 10,000 points of the unscrambled 10-D Sobol sequence, written
by `ir points` (the bench's input) when the binary exists, else scipy's own unscrambled
Sobol (the same Joe-Kuo points). With the binary it also prints the values of
`ir discrepancy` next to scipy's for the same file (the precision comparison against
exact rational arithmetic is in sampling/tests/sampling/discrepancy.rs).

Remember which are squared: scipy returns CD, WD and MD squared but L2-star not;
`ir discrepancy --squared` matches the first three, plain `ir discrepancy` the last.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy
from scipy.stats import qmc

METHODS = [("CD", "centered", True), ("WD", "wrap-around", True), ("MD", "mixture", True), ("L2-star", "l2-star", False)]


def points(ir, n, d, path):
    if ir and os.path.exists(ir):
        subprocess.run([ir, "points", "-s", "sobol", "-d", str(d), "-n", str(n), "-o", path], check=True)
        return np.load(path), "ir points -s sobol"
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # n is not a power of two
        return qmc.Sobol(d, scramble=False).random(n), "scipy qmc.Sobol(scramble=False)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ir", default="target/release/ir")
    ap.add_argument("-n", type=int, default=10_000)
    ap.add_argument("-d", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "points.npy")
        x, source = points(a.ir, a.n, a.d, path)
        print(f"scipy {scipy.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}")
        print(f"N = {a.n}, d = {a.d}, points from {source}; median of {a.repeat} runs")
        for sm, ours, squared in METHODS:
            times = []
            for _ in range(a.repeat):
                t = time.perf_counter()
                v = qmc.discrepancy(x, method=sm)
                times.append(time.perf_counter() - t)
            line = f"{sm:8s} scipy {statistics.median(times):8.3f} s  value {v!r}"
            if os.path.exists(a.ir) and os.path.exists(path):
                cmd = [a.ir, "discrepancy", "-m", ours] + (["--squared"] if squared else []) + [path]
                t = time.perf_counter()
                out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip()
                line += f"   | ir discrepancy {time.perf_counter() - t:6.3f} s (whole process)  value {out}"
            print(line, flush=True)


if __name__ == "__main__":
    main()
