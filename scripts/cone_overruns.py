"""How far the guaranteed cubature rules overrun their error bounds when the integrand is
outside their cone: `ir integrate --method net|lattice` against QMCPy's CubQMCNetG and
CubQMCLatticeG on Genz's corner peak (1 + a·x)^-(d+1) in d = 64, relative tolerance 1e-2,
seeds 0-2 (ir's Genz parameters, which its JSON prints, passed to QMCPy).

For each run: the sample size at the stop, whether the tolerance was reported met, the
bound, the true error against ir's exact value (computed by one-dimensional quadrature of
the Laplace-transform form; checked against inclusion-exclusion and Monte Carlo in the
sampling tests) and the ratio error / bound: above 1 the reported bound is wrong. ir also
prints what its cone check found; QMCPy is run with check_cone=True where it has it.

Run: .venv-peers/bin/python scripts/cone_overruns.py [path/to/ir] [seeds]
(a virtual environment with qmcpy 2.4 and scipy; the build: cargo build --bin ir)
"""
import json
import subprocess
import sys
import warnings

import numpy as np
import qmcpy

IR = sys.argv[1] if len(sys.argv) > 1 else "target/debug/ir"
SEEDS = int(sys.argv[2]) if len(sys.argv) > 2 else 3
D, REL = 64, 1e-2


def ours(method, seed):
    out = subprocess.run(
        [IR, "integrate", "--integrand", "corner-peak", "--dims", str(D), "--rel-tol",
         repr(REL), "--method", method, "--seed", str(seed), "--format", "json"],
        capture_output=True, text=True)
    return json.loads(out.stdout), out.returncode, out.stderr.strip()


def peer(method, seed, a):
    if method == "net":
        dd = qmcpy.DigitalNetB2(D, seed=seed)
    else:
        dd = qmcpy.Lattice(D, seed=seed)
    f = qmcpy.CustomFun(qmcpy.Uniform(dd), lambda x: (1.0 + x @ a) ** (-(D + 1)))
    if method == "net":
        sc = qmcpy.CubQMCNetG(f, abs_tol=0.0, rel_tol=REL, check_cone=True)
    else:
        sc = qmcpy.CubQMCLatticeG(f, abs_tol=0.0, rel_tol=REL, n_limit=2**20, check_cone=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sol, data = sc.integrate()
    bound = float(np.squeeze(data.comb_bound_diff)) / 2.0
    cone = [str(w.message) for w in caught if "one" in str(w.message).lower()]
    return float(np.squeeze(sol)), int(np.squeeze(data.n_total)), bound, cone


print(f"corner peak, d = {D}, rel-tol {REL}: error / bound (> 1: the bound is wrong)")
print(f"{'method':8} {'seed':>4} | {'ir n':>8} {'ir err/bound':>12} {'ir cone check':28} | "
      f"{'QMCPy n':>8} {'QMCPy err/bound':>15} {'QMCPy cone warning':18}")
for method in ["net", "lattice"]:
    for seed in range(SEEDS):
        r, rc, err = ours(method, seed)
        exact = r["exact"]
        a = np.array(r["params"]["a"])
        ratio = abs(r["estimate"] - exact) / r["error_bound"]
        check = "bound jumped" if r["cone_condition"]["bound_jumped"] else (
            "level sums" if r["cone_condition"]["violated"] else "nothing found")
        est, n, bound, cone = peer(method, seed, a)
        pratio = abs(est - exact) / bound
        print(f"{method:8} {seed:>4} | {r['n']:>8} {ratio:>12.2f} {check:28} | "
              f"{n:>8} {pratio:>15.2f} {'yes' if cone else 'no':18}")
