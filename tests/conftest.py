"""Fixtures shared by every test directory."""
from __future__ import annotations

import importlib

import pytest


@pytest.fixture
def ckernels():
    """The compiled extension ``envcore._ckernels``. A build without it fails here (the numpy
    path still works) unless the compiled kernels are disabled on purpose with
    ENVCORE_NO_CKERNELS=1, which skips."""
    from envcore import _compiled
    if _compiled.disabled():
        pytest.skip("ENVCORE_NO_CKERNELS is set")
    try:
        return importlib.import_module("envcore._ckernels")
    except ImportError as exc:
        pytest.fail(f"envcore._ckernels is not built ({exc}); reinstall with `pip install -e .` "
                    "(needs a C compiler) or set ENVCORE_NO_CKERNELS=1 to test without it")
