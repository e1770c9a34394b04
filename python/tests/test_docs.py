"""Every public name has a docstring with an example, and every example runs."""

from __future__ import annotations

import doctest
import importlib

import pytest

import qmcsampling as qs

MODULES = ["qmcsampling", "qmcsampling._engines", "qmcsampling._discrepancy", "qmcsampling._cubature", "qmcsampling._seed"]


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


# Names whose documentation is their class's or module's (data, exceptions, results).
NO_EXAMPLE = {"BUILTIN_INTEGRANDS", "HALTON_MAX_DIMS", "LATTICE_MAX_DIMS", "SOBOL_MAX_DIMS", "BudgetWarning",
              "IntegrationResult", "RQMCResult", "StarDiscrepancy", "QMCEngine"}


@pytest.mark.parametrize("name", qs.__all__)
def test_every_public_name_is_documented_with_an_example(name):
    obj = getattr(qs, name)
    if name in NO_EXAMPLE:
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__) > 40
        return
    assert obj.__doc__ and ">>>" in obj.__doc__, name
