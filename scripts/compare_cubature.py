"""Guaranteed cubature, `ir integrate --method net` against QMCPy 2.4's CubQMCNetG on the
same problems: the Keister integrand in d = 3 and 8 and two Genz families (oscillatory,
product peak, with the parameters `ir` draws, passed to QMCPy), at absolute tolerances
1e-3 … 1e-6, over several seeds. Prints, per problem and tolerance: the largest true
error over the seeds (both must be within tolerance), the median N and the median wall
time of each, and their ratios.

Run: /work/venv/bin/python scripts/compare_cubature.py [path/to/ir] [seeds] [integrand,…]
"""
import json
import subprocess
import sys
import time
import warnings
import numpy as np
import qmcpy

warnings.simplefilter("ignore")
IR = sys.argv[1] if len(sys.argv) > 1 else "target/debug/ir"
SEEDS = int(sys.argv[2]) if len(sys.argv) > 2 else 5
ONLY = sys.argv[3].split(",") if len(sys.argv) > 3 else None


def ours(integrand, d, tol, seed):
    out = subprocess.run([IR, "integrate", "--integrand", integrand, "--dims", str(d), "--abs-tol", repr(tol),
                          "--seed", str(seed), "--format", "json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def qmcpy_run(integrand, d, tol, seed, params):
    dn = qmcpy.DigitalNetB2(d, seed=seed)  # LMS + digital shift, as ir's net method
    if integrand == "keister":
        f = qmcpy.Keister(dn)
    elif integrand == "oscillatory":
        a = np.array(params["a"])
        f = qmcpy.CustomFun(qmcpy.Uniform(dn), lambda x: np.cos(x @ a))
    else:
        a, u = np.array(params["a"]), np.array(params["u"])
        f = qmcpy.CustomFun(qmcpy.Uniform(dn), lambda x: np.prod(1.0 / (a ** -2.0 + (x - u) ** 2), axis=-1))
    t = time.perf_counter()
    sol, data = qmcpy.CubQMCNetG(f, abs_tol=tol).integrate()
    return float(sol), int(data.n_total), time.perf_counter() - t


print("| integrand | d | tol | max error ir | max error QMCPy | median N ir | median N QMCPy | median time ir (s) | median time QMCPy (s) | time ratio |")
print("|---|---|---|---|---|---|---|---|---|---|")
for integrand, d in [("keister", 3), ("keister", 8), ("oscillatory", 4), ("product-peak", 4)]:
    if ONLY and integrand not in ONLY:
        continue
    for tol in [1e-3, 1e-4, 1e-5, 1e-6]:
        e_ir, e_q, n_ir, n_q, t_ir, t_q = [], [], [], [], [], []
        for seed in range(SEEDS):
            r = ours(integrand, d, tol, seed)
            exact = r["exact"]
            sol, n, t = qmcpy_run(integrand, d, tol, seed + 1, r["params"])
            e_ir.append(abs(r["estimate"] - exact))
            e_q.append(abs(sol - exact))
            n_ir.append(r["n"])
            n_q.append(n)
            t_ir.append(r["time_s"])
            t_q.append(t)
        print("| %s | %d | %g | %.1e%s | %.1e%s | %d | %d | %.4f | %.4f | %.0f× |" % (
            integrand, d, tol, max(e_ir), "" if max(e_ir) <= tol else " (over)", max(e_q),
            "" if max(e_q) <= tol else " (over)", np.median(n_ir), np.median(n_q),
            np.median(t_ir), np.median(t_q), np.median(t_q) / np.median(t_ir)))
        sys.stdout.flush()
