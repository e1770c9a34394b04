"""Makes sampling/tests/data/qmcpy_cubnetg.txt: QMCPy 2.4's CubQMCNetG on digitally
shifted Sobol points (DigitalNetB2(d, randomize='DS', seed=s): the Joe–Kuo numbers the
crate embeds, each point XORed with a 63-bit shift, which the fixture records) for two
smooth integrands at several tolerances: the N it stops at, its estimate and its error
bound, which the crate's Walsh-coefficient rule must reproduce on the same points.

Run: python3 scripts/make_qmcpy_cubature_fixture.py (a Python with QMCPy 2.4 and numpy).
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


lines = ["# QMCPy %s CubQMCNetG(CustomFun(Uniform(DigitalNetB2(d, randomize='DS', seed)))): name d abs_tol rel_tol n estimate bound | 63-bit shifts"
         % qmcpy.__version__]
for name, g in [("expsum", expsum), ("poly", poly)]:
    for d in [2, 5]:
        for abs_tol, rel_tol in [(1e-3, 0), (1e-5, 0), (1e-7, 0), (0, 1e-6)]:
            dn = qmcpy.DigitalNetB2(d, randomize="DS", seed=7 + d)
            assert dn.t == 63 and dn._t_curr == 32
            f = qmcpy.CustomFun(qmcpy.Uniform(dn), g)
            sc = qmcpy.CubQMCNetG(f, abs_tol=abs_tol, rel_tol=rel_tol)
            sol, data = sc.integrate()
            bound = (data.comb_bound_high - data.comb_bound_low) / 2
            shifts = " ".join(str(int(v)) for v in dn.rshift[0])
            lines.append("%s %d %r %r %d %r %r | %s" % (name, d, abs_tol, rel_tol, int(data.n_total), float(sol), float(bound), shifts))
open("sampling/tests/data/qmcpy_cubnetg.txt", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
