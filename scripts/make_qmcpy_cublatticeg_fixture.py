"""Makes sampling/tests/data/qmcpy_cublatticeg.txt: QMCPy 2.4's CubQMCLatticeG (default
baker's periodization) on shifted lattice points — Lattice(d, seed=s) with QMCPy's
built-in kuo.lattice-33002-1024-1048576.9125 vector in radical-inverse order, the one
the crate embeds, plus a random shift modulo one which the fixture records (as the
exact decimal of each f64) — for three smooth integrands at several tolerances: the N
it stops at, its estimate and its error bound, which the crate's Fourier-coefficient
rule must reproduce on the same points. Each line also records the first d components
of the generating vector, so that the test can check they are the crate's.

Run: python3 scripts/make_qmcpy_cublatticeg_fixture.py (a Python with QMCPy 2.4 and numpy).
"""
import warnings
import numpy as np
import qmcpy

warnings.simplefilter("ignore")


def expsum(x):
    c = 1.0 / np.arange(1, x.shape[-1] + 1)
    return np.exp(x @ c)


def poly(x):
    return np.prod(1.0 + (x - 0.5) ** 3 + x ** 2 - 1.0 / 3.0, axis=-1)


lines = ["# QMCPy %s CubQMCLatticeG(integrand(Lattice(d, seed)), ptransform='BAKER'): "
         "name d abs_tol rel_tol n met estimate bound | shifts | generating vector" % qmcpy.__version__]
cases = [("expsum", d) for d in (2, 5)] + [("poly", d) for d in (2, 5)] + [("keister", 3)]
for name, d in cases:
    for abs_tol, rel_tol in [(1e-3, 0), (1e-5, 0), (1e-7, 0), (0, 1e-6)]:
        lat = qmcpy.Lattice(d, seed=11 + d)
        assert lat.order == "RADICAL INVERSE" and lat.randomize == "SHIFT"
        if name == "keister":
            f = qmcpy.Keister(lat)
        else:
            f = qmcpy.CustomFun(qmcpy.Uniform(lat), expsum if name == "expsum" else poly)
        # QMCPy 2.4 does not cap its default n_limit (2^30) at the vector's 2^20 points (the
        # cap reads the integrand before it is set) and raises past them: cap it here.
        sc = qmcpy.CubQMCLatticeG(f, abs_tol=abs_tol, rel_tol=rel_tol, n_limit=2 ** 20)
        assert sc.ptransform == "BAKER"
        sol, data = sc.integrate()
        bound = (data.comb_bound_high - data.comb_bound_low) / 2
        shifts = " ".join(repr(float(v)) for v in lat.shift[0])
        gv = " ".join(str(int(v)) for v in lat.gen_vec[0])
        lines.append("%s %d %r %r %d %d %r %r | %s | %s" % (name, d, abs_tol, rel_tol, int(data.n_total), int(data.comb_flags),
                                                      float(sol), float(bound), shifts, gv))
open("sampling/tests/data/qmcpy_cublatticeg.txt", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
