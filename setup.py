"""Build of envcore's compiled kernels; everything else is configured in pyproject.toml.

``envcore._ckernels`` (envcore/_ckernels.c): C99 against the CPython buffer protocol only, so
building needs no numpy headers (docs/CONVENTIONS.md, "Compiled kernels"). -O2 without
-ffast-math: results must match the published reference values; -fno-math-errno only lets
sqrt vectorise (sqrt is exact either way). ``optional``: without a C compiler the install
still succeeds and envcore runs its numpy fallbacks (tests/magnetic/test_backends.py then
fails, saying so, unless ENVCORE_NO_CKERNELS=1).
"""
import sys

from setuptools import Extension, setup

_ARGS = [] if sys.platform == "win32" else ["-O2", "-fno-math-errno"]

setup(ext_modules=[Extension("envcore._ckernels", sources=["envcore/_ckernels.c"],
                             extra_compile_args=_ARGS, optional=True)])
