"""Shared helpers of the qmcsampling tests: the crate's fixture files, read in place."""

from __future__ import annotations

import pathlib

import pytest

DATA = pathlib.Path(__file__).resolve().parents[2] / "sampling" / "tests" / "data"


@pytest.fixture
def data_dir() -> pathlib.Path:
    return DATA
