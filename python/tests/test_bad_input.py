"""Every entry point driven with bad arguments: a Python exception with a clear message,
never a crash and never pyo3's PanicException."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import qmcsampling as qs

x2 = np.full((8, 2), 0.5)
NAN = float("nan")

CASES = [
    (lambda: qs.Sobol(21202), ValueError, "at most 21201"),
    (lambda: qs.Sobol(-1), ValueError, "non-negative"),
    (lambda: qs.Sobol(2.5), TypeError, "integer"),
    (lambda: qs.Sobol(2**70), OverflowError, ""),
    (lambda: qs.Sobol(2, randomization="nus"), ValueError, "randomization"),
    (lambda: qs.Sobol(2, scramble="yes"), TypeError, "scramble"),
    (lambda: qs.Sobol(2, order="reversed"), ValueError, "order"),
    (lambda: qs.Sobol(2, bits=65), ValueError, "bits"),
    (lambda: qs.Sobol(2, seed=-1), ValueError, "non-negative"),
    (lambda: qs.Sobol(2, seed=1.5), TypeError, ""),
    (lambda: qs.Sobol(2, seed=1, rng=2), TypeError, "not both"),
    (lambda: qs.Sobol(2).random(-1), ValueError, "non-negative"),
    (lambda: qs.Sobol(2).random(2.0), TypeError, "integer"),
    (lambda: qs.Sobol(2).random(4, dtype=np.int32), TypeError, "dtype"),
    (lambda: qs.Sobol(2).random(2**65), ValueError, "At most"),
    (lambda: qs.Sobol(2).fast_forward(-3), ValueError, "non-negative"),
    (lambda: qs.Sobol(2).fast_forward(2**64 + 1), ValueError, "past"),
    (lambda: qs.Sobol(2).random_base2(-1), ValueError, "non-negative"),
    (lambda: qs.Sobol(2).random(2**40), MemoryError, "allocate"),
    (lambda: qs.Sobol(2).random(2**62), OverflowError, "memory"),
    (lambda: qs.Halton(10_001), ValueError, "at most 10000"),
    (lambda: qs.Halton(2, randomization="lms"), ValueError, "randomization"),
    (lambda: qs.Halton(2, leap=409), ValueError, "leaped"),
    (lambda: qs.Halton(2, scramble=False, leap=3), ValueError, "bases"),
    (lambda: qs.Halton(2, scramble=False, leap=0), ValueError, "at least 1"),
    (lambda: qs.Halton(2, skip=-1), ValueError, "non-negative"),
    (lambda: qs.Lattice(9126), ValueError, "at most 9125"),
    (lambda: qs.Lattice(2).random(2**20 + 1), ValueError, "At most"),
    (lambda: qs.InterlacedSobol(2, 0), ValueError, "alpha"),
    (lambda: qs.InterlacedSobol(2, 9), ValueError, "alpha"),
    (lambda: qs.InterlacedSobol(10_601, 2), ValueError, "at most 10600"),
    (lambda: qs.InterlacedSobol(2, 2, randomization="owen"), ValueError, "randomization"),
    (lambda: qs.Hammersley(2, 0), ValueError, "at least one point"),
    (lambda: qs.Hammersley(2, 4).random(5), ValueError, "At most 4"),
    (lambda: qs.discrepancy(x2, method="XD"), ValueError, "valid method"),
    (lambda: qs.discrepancy(x2, workers=0), ValueError, "workers"),
    (lambda: qs.discrepancy([[2.0, 0.1]]), ValueError, "outside the unit cube"),
    (lambda: qs.star_discrepancy(x2, max_cells=-1), OverflowError, ""),
    (lambda: qs.star_discrepancy(x2, exact_work=NAN), ValueError, ""),
    (lambda: qs.integrate("keister", 2, abs_tol=NAN), ValueError, "tolerances"),
    (lambda: qs.integrate("keister", 2, abs_tol=-1.0), ValueError, "tolerances"),
    (lambda: qs.integrate("keister", 2, abs_tol=0.0, rel_tol=0.0), ValueError, "tolerances"),
    (lambda: qs.integrate("keister", 2, abs_tol="small"), ValueError, ""),
    (lambda: qs.integrate("keister", 0), ValueError, "dimension"),
    (lambda: qs.integrate("keister", -2), ValueError, "non-negative"),
    (lambda: qs.integrate("kiester", 2), ValueError, "unknown integrand"),
    (lambda: qs.integrate(42, 2), TypeError, "callable"),
    (lambda: qs.integrate("keister", 2, method="mc"), ValueError, "method"),
    (lambda: qs.integrate("keister", 2, n_init=1000), ValueError, "power of two"),
    (lambda: qs.integrate("keister", 2, n_init=16), ValueError, "m_init"),
    (lambda: qs.integrate("keister", 2, n_max=512), ValueError, "m_init"),
    (lambda: qs.integrate("keister", 2, n_max=2**60), MemoryError, "GiB"),
    (lambda: qs.integrate("keister", 2, method="lattice", n_max=2**21), ValueError, "past"),
    (lambda: qs.integrate("keister", 9126, method="lattice"), ValueError, "at most 9125"),
    (lambda: qs.integrate("keister", 2, ptransform="tent"), ValueError, "ptransform"),
    (lambda: qs.rqmc_estimate("keister", qs.Sobol(2, scramble=False), 16, 4), ValueError, "randomised"),
    (lambda: qs.rqmc_estimate("keister", qs.Sobol(2, seed=1), 16, 1), ValueError, "2 replicates"),
    (lambda: qs.rqmc_estimate("keister", qs.Sobol(2, seed=1), 0, 4), ValueError, "at least one point"),
    (lambda: qs.rqmc_estimate("keister", qs.Sobol(2, seed=1), 16, 4, confidence=NAN), ValueError, "confidence"),
    (lambda: qs.rqmc_estimate("keister", qs.Sobol(2, seed=1), 16, 4, confidence=1.5), ValueError, "confidence"),
    (lambda: qs.rqmc_estimate("keister", "sobol", 16, 4), TypeError, "engine"),
    (lambda: qs.rqmc_estimate("keister", qs.Lattice(2, seed=1), 2**21, 4), ValueError, "past"),
]


@pytest.mark.parametrize("call,error,match", CASES)
def test_bad_arguments_raise_python_exceptions(call, error, match):
    try:
        call()
    except BaseException as e:  # noqa: BLE001 - a PanicException is a BaseException
        assert type(e).__name__ != "PanicException", e
        assert isinstance(e, error), (type(e), e)
        assert match.lower() in str(e).lower(), str(e)
    else:
        pytest.fail("no exception")


def _run(code: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=timeout)


@pytest.mark.skipif(os.name != "posix", reason="SIGINT from a POSIX parent")
@pytest.mark.parametrize(
    "call",
    [
        "qs.integrate('c0', 1000, abs_tol=1e-12, n_max=2**24)",
        "qs.Halton(1000, randomization='owen', seed=1).random(500_000, dtype=np.float32)",
        "qs.discrepancy(np.random.default_rng(0).random((60_000, 20)))",
    ],
)
def test_ctrl_c_interrupts_long_calls(call):
    code = f"""
        import signal, sys, time, numpy as np, qmcsampling as qs
        # A shell that starts the tests in the background leaves SIGINT ignored, and Python
        # then keeps it so: give the child the handler an interactive Python has.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        print('ready', flush=True)
        t = time.perf_counter()
        try:
            {call}
        except KeyboardInterrupt:
            print('interrupted after', time.perf_counter() - t, flush=True)
            sys.exit(3)
        print('finished', flush=True)
    """
    p = subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    import time

    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    try:
        out, _ = p.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("not interrupted within 20 s")
    assert p.returncode == 3, out
    assert "interrupted" in out


def test_the_engines_work_without_scipy():
    r = _run(
        """
        import sys
        sys.modules['scipy'] = None  # import scipy now fails
        import numpy as np, qmcsampling as qs
        e = qs.Sobol(2, scramble=False)
        assert not any(c.__module__.startswith('scipy') for c in type(e).__mro__)
        assert e.random(4).tolist() == [[0, 0], [0.5, 0.5], [0.75, 0.25], [0.25, 0.75]]
        assert e.reset().fast_forward(2).random(1).tolist() == [[0.75, 0.25]]
        assert qs.Halton(2, seed=1).integers([4, 4], n=8).max() < 4
        try:
            qs.Sobol(2, optimization='random-cd')
        except ValueError as err:
            assert 'scipy' in str(err)
        print('ok')
        """
    )
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr
