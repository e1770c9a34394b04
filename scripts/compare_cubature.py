#!/usr/bin/env python3
"""Guaranteed cubature, `ir integrate --method net|lattice` against QMCPy 2.4 on the same
problems: the Keister integrand in d = 3 and 8 and two Genz families (oscillatory,
product peak, with the parameters `ir` draws, passed to QMCPy), at absolute tolerances
1e-3 … 1e-6, over several seeds.

  --method net:     `ir integrate --method net` (linearly scrambled, digitally shifted
                    Sobol) vs QMCPy's CubQMCNetG on DigitalNetB2(d, seed) (LMS + DS).
  --method lattice: `ir integrate --method lattice` (randomly shifted Kuo–Nuyens lattice,
                    baker's periodization) vs QMCPy's CubQMCLatticeG on Lattice(d, seed)
                    (random shift, its default 'BAKER' periodization, n_limit = 2^20: QMCPy
                    2.4 raises instead of stopping past the vector's 2^20 points otherwise).

Prints, per problem and tolerance: how many runs met the tolerance (a run that exhausts
the sample budget reports so and counts as not met), the largest true error over the
runs that met it (every one must be within tolerance), the median N (all runs, an
exhausted one at its budget) and the median wall time of each, and their ratio. Wall times are of the adaptive loop alone on both sides:
ir's own `time_s` (measured inside ir around the cubature, so process start and argument
parsing and the point set's construction are excluded; with --repeat, the median of that
many runs in one process, every one giving the same result) and QMCPy's `integrate()` call
timed with perf_counter (the integrand and point-set objects are built before the clock
starts, and one untimed call warms the process first).

Run with a Python that has numpy and QMCPy 2.4 (python3, or a virtual environment's
path/to/venv/bin/python):

    python3 scripts/compare_cubature.py [--method net|lattice] [path/to/ir] [seeds]
        [integrand,…] [--tols 1e-3,1e-4] [--skip keister:8:1e-5,…] [--repeat K]
"""
import argparse
import json
import subprocess
import sys
import time
import warnings
import numpy as np
import qmcpy

warnings.simplefilter("ignore")
ap = argparse.ArgumentParser()
ap.add_argument("ir", nargs="?", default="target/debug/ir")
ap.add_argument("seeds", nargs="?", type=int, default=5)
ap.add_argument("only", nargs="?", default=None)
ap.add_argument("--method", choices=["net", "lattice"], default="net")
ap.add_argument("--tols", default="1e-3,1e-4,1e-5,1e-6")
ap.add_argument("--skip", default="", help="integrand:d:tol,… combinations not run")
ap.add_argument("--repeat", type=int, default=5,
                help="ir runs each cubature this many times in its process and reports the median (warm) time")
args = ap.parse_args()
ONLY = args.only.split(",") if args.only else None
TOLS = [float(t) for t in args.tols.split(",")]
SKIP = set(args.skip.split(",")) if args.skip else set()


def ours(integrand, d, tol, seed):
    out = subprocess.run([args.ir, "integrate", "--integrand", integrand, "--dims", str(d), "--abs-tol", repr(tol),
                          "--seed", str(seed), "--method", args.method, "--format", "json",
                          "--repeat", str(args.repeat)],
                         capture_output=True, text=True)
    r = json.loads(out.stdout)  # printed even when the budget is exhausted (then exit 1)
    assert (out.returncode == 0) == r["met"], out.stderr
    assert r["met"] or "budget exhausted" in out.stderr, out.stderr
    return r


def params_of(integrand, d, seed):
    # The Genz parameters and the exact value, from a run at a loose tolerance.
    out = subprocess.run([args.ir, "integrate", "--integrand", integrand, "--dims", str(d), "--abs-tol", "1",
                          "--seed", str(seed), "--format", "json"], capture_output=True, text=True, check=True)
    r = json.loads(out.stdout)
    return r["params"], r["exact"]


def qmcpy_run(integrand, d, tol, seed, params):
    if args.method == "net":
        dd = qmcpy.DigitalNetB2(d, seed=seed)  # LMS + digital shift, as ir's net method
    else:
        dd = qmcpy.Lattice(d, seed=seed)  # random shift, as ir's lattice method
    if integrand == "keister":
        f = qmcpy.Keister(dd)
    elif integrand == "oscillatory":
        a = np.array(params["a"])
        f = qmcpy.CustomFun(qmcpy.Uniform(dd), lambda x: np.cos(x @ a))
    else:
        a, u = np.array(params["a"]), np.array(params["u"])
        f = qmcpy.CustomFun(qmcpy.Uniform(dd), lambda x: np.prod(1.0 / (a ** -2.0 + (x - u) ** 2), axis=-1))
    if args.method == "net":
        sc = qmcpy.CubQMCNetG(f, abs_tol=tol)
    else:
        sc = qmcpy.CubQMCLatticeG(f, abs_tol=tol, n_limit=2 ** 20)
    t = time.perf_counter()
    sol, data = sc.integrate()
    return float(sol), int(data.n_total), bool(np.all(data.comb_flags)), time.perf_counter() - t


# One untimed call first, so that QMCPy's timed calls all run in a warm process, as ir's
# median of --repeat runs does.
qmcpy_run("keister", 3, 1e-2, 0, None)
print("method %s, %d seeds, %s, ir --repeat %d" % (args.method, args.seeds, args.ir, args.repeat))
print("| integrand | d | tol | met ir | met QMCPy | max error ir | max error QMCPy | median N ir | median N QMCPy | median time ir (s) | median time QMCPy (s) | time ratio |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for integrand, d in [("keister", 3), ("keister", 8), ("oscillatory", 4), ("product-peak", 4)]:
    if ONLY and integrand not in ONLY:
        continue
    for tol in TOLS:
        if "%s:%d:%g" % (integrand, d, tol) in SKIP:
            print("| %s | %d | %g | skipped (over a minute a run) |||||||||" % (integrand, d, tol))
            continue
        e_ir, e_q, n_ir, n_q, t_ir, t_q, met_ir, met_q = [], [], [], [], [], [], 0, 0
        for seed in range(args.seeds):
            params, exact = params_of(integrand, d, seed)
            r = ours(integrand, d, tol, seed)
            sol, n, met, t = qmcpy_run(integrand, d, tol, seed + 1, params)
            if r["met"]:
                met_ir += 1
                e_ir.append(abs(r["estimate"] - exact))
            n_ir.append(r["n"])
            t_ir.append(r["time_s"])
            if met:
                met_q += 1
                e_q.append(abs(sol - exact))
            n_q.append(n)
            t_q.append(t)

        def err(e):
            return "–" if not e else "%.1e%s" % (max(e), "" if max(e) <= tol else " (over)")

        print("| %s | %d | %g | %d/%d | %d/%d | %s | %s | %d | %d | %.4f | %.4f | %.0f× |" % (
            integrand, d, tol, met_ir, args.seeds, met_q, args.seeds, err(e_ir), err(e_q),
            np.median(n_ir), np.median(n_q), np.median(t_ir), np.median(t_q), np.median(t_q) / np.median(t_ir)))
        sys.stdout.flush()
